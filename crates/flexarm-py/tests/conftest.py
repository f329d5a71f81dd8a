"""Shared fixtures: the repository root and the `flexarm` CLI, whose outputs the
Python package must reproduce.

The CLI binary is `$FLEXARM_CLI` when set (CI sets it to the release build of
ci-checks.sh), else `target/release/flexarm` under `$CARGO_TARGET_DIR` or the
repository's `target/`, built with cargo when missing. Without a binary and without
cargo the comparisons are skipped, unless `FLEXARM_REQUIRE_CLI=1` (CI) makes that a
failure.
"""

from __future__ import annotations

import os
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
PAPER_TOML = ROOT / "scenarios" / "paper-capture.toml"


def _cli_path() -> pathlib.Path | None:
    explicit = os.environ.get("FLEXARM_CLI")
    if explicit:
        return pathlib.Path(explicit)
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    binary = target / "release" / "flexarm"
    if not binary.exists():
        if shutil.which("cargo") is None:
            return None
        subprocess.run(
            ["cargo", "build", "--release", "--locked", "-p", "flexarm-cli"],
            cwd=ROOT,
            check=True,
        )
    return binary


@pytest.fixture(scope="session")
def cli():
    """Runs the CLI: `cli("simulate", "--out", d)` returns the completed process."""
    path = _cli_path()
    if path is None or not path.exists():
        if os.environ.get("FLEXARM_REQUIRE_CLI") == "1":
            pytest.fail("the flexarm CLI is required (FLEXARM_REQUIRE_CLI=1) but not found")
        pytest.skip("no flexarm CLI binary and no cargo to build it")

    def run(*args: str, check: bool = True) -> subprocess.CompletedProcess:
        return subprocess.run(
            [str(path), *map(str, args)],
            cwd=ROOT,
            check=check,
            capture_output=True,
            text=True,
        )

    return run
