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
echo "ok"
