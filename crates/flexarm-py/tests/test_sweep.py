"""Sweeps: the rows of the CLI's sweep.csv, the grid's order, errors."""

import csv
import math

import numpy as np
import pytest

import flexarm
from conftest import PAPER_TOML

SPEEDS = [-0.76, -0.5, -0.1]
TIP_MASSES = [0.3, 0.55]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def assert_rows_are_the_csv(ours, path):
    header, rows = read_csv(path)
    assert list(ours) == header
    for k, name in enumerate(header):
        cells = [r[k] for r in rows]
        column = ours[name]
        assert len(column) == len(rows), name
        if name in ("point", "fe_elements"):
            assert column.dtype == np.int64
            assert column.tolist() == [int(c) for c in cells], name
        elif name == "simulation_failure":
            assert [x or "" for x in column] == cells
        else:
            parsed = np.array([float(c) if c else math.nan for c in cells])
            same = (parsed.view(np.uint64) == column.view(np.uint64)) | (
                np.isnan(parsed) & np.isnan(column)
            )
            assert same.all(), f"{name}: rows {np.flatnonzero(~same)}"


def test_rows_are_the_cli_sweep_csv(cli, tmp_path):
    s = flexarm.Scenario.from_toml(PAPER_TOML)
    grid = {"object.velocity.1": SPEEDS, "arm.tip_mass": np.array(TIP_MASSES)}
    ours = flexarm.sweep(s, grid, simulate=True, threads=2)
    cli(
        "sweep", PAPER_TOML,
        "--set", "object.velocity.1=" + ",".join(map(str, SPEEDS)),
        "--set", "arm.tip_mass=" + ",".join(map(str, TIP_MASSES)),
        "--simulate", "--quiet", "--out", tmp_path / "sweep",
    )
    assert_rows_are_the_csv(ours, tmp_path / "sweep" / "sweep.csv")
    # The first key varies slowest.
    assert ours["object.velocity.1"].tolist() == [v for v in SPEEDS for _ in TIP_MASSES]
    assert ours["arm.tip_mass"].tolist() == TIP_MASSES * len(SPEEDS)
    assert all(f is None for f in ours["simulation_failure"])


def test_impulsive_sweep_with_elements_is_the_cli_csv(cli, tmp_path):
    s = flexarm.Scenario.from_toml(PAPER_TOML)
    masses = [0.0, 0.25, 1.5]
    ours = flexarm.sweep(s, {"object.mass": masses}, elements=17, threads=1)
    cli(
        "sweep", PAPER_TOML, "--set", "object.mass=" + ",".join(map(str, masses)),
        "--elements", "17", "--quiet", "--out", tmp_path / "sweep",
    )
    assert_rows_are_the_csv(ours, tmp_path / "sweep" / "sweep.csv")
    assert "peak_tip_deflection" not in ours


def test_threads_do_not_change_the_rows():
    s = flexarm.Scenario.paper()
    grid = {"object.velocity.1": np.linspace(-1.5, -0.1, 40)}
    one = flexarm.sweep(s, grid, threads=1)
    two = flexarm.sweep(s, grid, threads=2)
    for name in one:
        assert one[name].tobytes() == two[name].tobytes(), name
    # The tip rate is linear in the approach speed (Eq. 26).
    c = one["continuous_tip_rate"] / one["object.velocity.1"]
    assert np.allclose(c, c[0], rtol=1e-14, atol=0)


def test_progress_counts_points():
    seen = []
    flexarm.sweep(
        flexarm.Scenario.paper(), {"arm.tip_mass": [0.1, 0.2, 0.3]},
        progress=lambda done, total: seen.append((done, total)),
    )
    assert seen[-1] == (3, 3)


def test_invalid_points_and_arguments():
    s = flexarm.Scenario.paper()
    with pytest.raises(ValueError) as e:
        flexarm.sweep(s, {"object.mass": [0.5, 1.0, -1.0, -2.0]})
    assert e.value.key == "object.mass"
    assert "point 2 (object.mass = -1): object.mass: = -1: must be ≥ 0 (kg)" in str(e.value)
    with pytest.raises(ValueError) as e:
        flexarm.sweep(s, {"arm.lenght": [1.0]})
    assert e.value.key == "arm.lenght"
    with pytest.raises(TypeError, match="arm.length"):
        flexarm.sweep(s, {"arm.length": ["long"]})
    with pytest.raises(TypeError, match="event.type"):
        flexarm.sweep(s, {"event.type": [1.0]})
    with pytest.raises(ValueError, match="arm.length: NaN is not a finite number"):
        flexarm.sweep(s, {"arm.length": [0.5, float("nan")]})
    with pytest.raises(ValueError, match="no values"):
        flexarm.sweep(s, {"arm.length": []})
    with pytest.raises(ValueError, match="at least one key"):
        flexarm.sweep(s, {})
    with pytest.raises(ValueError, match="give one of them"):
        flexarm.sweep(s, {"discretization.elements": [5, 10]}, elements=10)
    with pytest.raises(ValueError, match="threads"):
        flexarm.sweep(s, {"arm.length": [1.0]}, threads=0)
    with pytest.raises(TypeError):
        flexarm.sweep(s, [("arm.length", [1.0])])
