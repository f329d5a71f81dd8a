"""The examples run (and, with matplotlib installed, draw their figures)."""

import subprocess
import sys

import pytest

from conftest import ROOT


@pytest.mark.parametrize("script", ["paper.py", "approach_speed.py"])
def test_example_runs(script, tmp_path):
    out = subprocess.run(
        [sys.executable, str(ROOT / "examples" / script), str(tmp_path)],
        capture_output=True, text=True, timeout=300,
    )
    assert out.returncode == 0, out.stderr
    if script == "paper.py":
        assert "-0.3568245108" in out.stdout  # Table 1, 5 elements
        assert "q6_dot+ = -0.3619047619 m/s" in out.stdout
