#!/usr/bin/env bash
# Every check CI runs, runnable locally: green here means green in CI.
set -euo pipefail
cd "$(dirname "$0")"

step() { printf '\n== %s\n' "$*"; }

step "format"
cargo fmt --all -- --check

step "clippy (all targets, warnings are errors)"
cargo clippy --workspace --all-targets --locked -- -D warnings

step "documentation (warnings are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --locked

step "tests (the README's test command)"
cargo test --workspace --locked

step "benchmarks compile"
cargo bench --workspace --locked --no-run

step "every shipped scenario runs (impulse and finite motion)"
cargo build --release --locked -p flexarm-cli
out=$(mktemp -d)
for f in scenarios/*.toml; do
  ./target/release/flexarm impulse "$f" --json > /dev/null
  ./target/release/flexarm simulate "$f" --quiet --out "$out/$(basename "$f" .toml)" > /dev/null
done
rm -rf "$out"

step "Python package (crates/flexarm-py, outside the workspace): fmt, clippy, then pip install into a fresh venv and pytest"
py=crates/flexarm-py/Cargo.toml
cargo fmt --manifest-path "$py" -- --check
cargo clippy --manifest-path "$py" --all-targets --locked -- -D warnings
venv=$(mktemp -d)
python3 -m venv "$venv"
"$venv/bin/pip" install --quiet pytest numpy
# PEP 517 through maturin from PyPI, as a user installs it (release build, abi3 wheel).
"$venv/bin/pip" install --quiet ./crates/flexarm-py
# The CLI's outputs are the reference: the release binary built above.
FLEXARM_CLI="$PWD/target/release/flexarm" FLEXARM_REQUIRE_CLI=1 \
  "$venv/bin/python" -m pytest -q crates/flexarm-py/tests
rm -rf "$venv"
echo "ok"
