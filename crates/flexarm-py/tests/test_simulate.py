"""The finite motion: the CLI's trajectory.csv bit for bit, summary.json, failures."""

import csv
import json
import math

import numpy as np
import pytest

import flexarm
from conftest import ROOT


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def bits(a):
    return np.asarray(a, dtype=np.float64).view(np.uint64)


def assert_trajectory_is_the_csv(traj, path):
    header, rows = read_csv(path)
    assert tuple(header) == traj.columns == flexarm.COLUMNS
    assert len(rows) == len(traj)
    for k, name in enumerate(header):
        column = [r[k] for r in rows]
        if name == "stuck":
            assert traj.stuck.dtype == np.bool_
            assert [int(x) for x in column] == traj.stuck.astype(int).tolist()
        else:
            parsed = np.array([float(x) for x in column])
            mismatch = np.flatnonzero(bits(parsed) != bits(traj[name]))
            assert mismatch.size == 0, f"{name}: first differing row {mismatch[:1]}"


def assert_summary_is_the_json(traj, path):
    theirs = json.loads(path.read_text())
    ours = dict(traj.summary)
    for wall in ("wall_time_s", "command_wall_time_s"):
        assert wall in ours
        ours.pop(wall), theirs.pop(wall)
    assert ours == theirs


def test_the_paper_scenario_bit_for_bit(cli, tmp_path):
    traj = flexarm.simulate(flexarm.Scenario.paper())
    cli("simulate", "--quiet", "--out", tmp_path / "out")
    assert_trajectory_is_the_csv(traj, tmp_path / "out" / "trajectory.csv")
    assert_summary_is_the_json(traj, tmp_path / "out" / "summary.json")
    assert traj.summary["integrator"] == "exact"
    assert len(traj) == traj.summary["samples"] == 5001
    assert 3.0 < traj.summary["settle_time"] < 4.0  # the hub sticks at 3.54 s


def test_an_explicit_integrator_on_an_edited_scenario_bit_for_bit(cli, tmp_path):
    s = flexarm.Scenario.paper()
    s["simulation.duration"] = 0.5
    s["object.velocity.1"] = -1.0
    path = tmp_path / "short.toml"
    path.write_text(s.to_toml())
    traj = flexarm.simulate(s, elements=6, integrator="dopri5")
    cli("simulate", path, "--quiet", "--elements", "6", "--integrator", "dopri5", "--out", tmp_path / "o")
    assert_trajectory_is_the_csv(traj, tmp_path / "o" / "trajectory.csv")
    theirs = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert traj.summary["integrator"] == theirs["integrator"] == "dopri5"
    assert traj.summary["accepted_steps"] == theirs["accepted_steps"]


def test_arrays_are_plain_numpy():
    traj = flexarm.simulate(flexarm.Scenario.paper(), elements=5)
    assert traj.t.dtype == np.float64 and traj.t.flags.writeable
    assert traj.t[1] == 0.002
    assert set(traj.to_dict()) == set(flexarm.COLUMNS)
    assert np.all(np.abs(traj.energy_balance) < 1e-9)
    traj.t[0] = 1.0  # the arrays are the caller's
    assert "Trajectory(5001 samples" in repr(traj)


def test_to_pandas():
    pd = pytest.importorskip("pandas")
    traj = flexarm.simulate(flexarm.Scenario.paper(), elements=5)
    df = traj.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == list(flexarm.COLUMNS)
    assert df["tip_deflection"].to_numpy().tobytes() == traj.tip_deflection.tobytes()


def cut_short():
    """A hub driven to 10⁴ rad/s in 10 ms with the `paper` model: the deflection grows
    like e^(Ωt) until the step size underflows (the CLI's test of a run cut short)."""
    s = flexarm.Scenario.paper()
    s["simulation.duration"] = 1.0
    s["simulation.sample_rate"] = 10000.0
    s["simulation.model"] = "paper"
    del s["friction"]  # a prescribed hub takes no friction torque: refused with it
    s["hub"] = {"motion": "spin_up", "spin_rate": 1e4, "spin_up_time": 0.01}
    return s


def test_a_run_cut_short_raises_with_the_partial_trajectory(cli, tmp_path):
    s = cut_short()
    with pytest.raises(flexarm.SimulationError) as e:
        flexarm.simulate(s)
    err = e.value
    assert isinstance(err, RuntimeError)
    assert 0.0 < err.time < 1.0 and err.reason
    assert f"integration stopped at t = {err.time:g} s: {err.reason}" in str(err)
    traj = err.trajectory
    assert len(traj) >= 2 and traj.t[-1] <= err.time
    assert traj.summary["failure"] == {"time": err.time, "reason": err.reason}
    path = tmp_path / "cut.toml"
    path.write_text(s.to_toml())
    out = cli("simulate", path, "--out", tmp_path / "cut", check=False)
    assert out.returncode == 1
    assert_trajectory_is_the_csv(traj, tmp_path / "cut" / "trajectory.csv")


def test_progress_is_reported():
    seen = []
    flexarm.simulate(flexarm.Scenario.paper(), progress=seen.append)
    assert seen == sorted(seen) and len(seen) >= 12  # one per stick/slip switch, and the end
    assert seen[-1] == 10.0
    assert math.isclose(seen[0], 0.0, abs_tol=1.0)


def shipped_bit_for_bit(cli, tmp_path, name, duration):
    """scenarios/NAME.toml cut to `duration` s, run here and by the CLI: the same
    trajectory and summary, bit for bit."""
    s = flexarm.Scenario.from_toml(ROOT / "scenarios" / f"{name}.toml")
    s["simulation.duration"] = duration
    short = tmp_path / f"{name}.toml"
    short.write_text(s.to_toml())
    traj = flexarm.simulate(flexarm.Scenario.from_toml(short))
    cli("simulate", short, "--quiet", "--out", tmp_path / "o")
    assert_trajectory_is_the_csv(traj, tmp_path / "o" / "trajectory.csv")
    assert_summary_is_the_json(traj, tmp_path / "o" / "summary.json")
    return traj


def test_a_wall_strike_bit_for_bit_with_its_impacts(cli, tmp_path):
    # scenarios/wall-strike.toml: the tip strikes a wall at 0.76 m/s in trains of
    # sub-impacts, each ending held on the wall (persistent contact).
    traj = shipped_bit_for_bit(cli, tmp_path, "wall-strike", 0.3)
    impacts = traj.summary["impacts"]
    # ("auto": the exact propagator, the phases held on the wall on RADAU5.)
    assert traj.summary["integrator"] == "exact"
    assert traj.summary["radau5_phases"] >= 1
    assert len(impacts) > 10
    assert {i["partner"] for i in impacts} == {"wall"}
    assert {i["regime"] for i in impacts} <= {"slip", "stick", "reversal", "held"}
    assert sum(i["regime"] == "held" for i in impacts) >= 1
    assert traj.impacts[-1] == len(impacts)


def test_a_re_contact_bit_for_bit_with_its_impacts_on_the_object(cli, tmp_path):
    # scenarios/recontact.toml: a plastic strike on a free ball, which the link's
    # vibration brings back onto the end effector's face in trains of sub-impacts.
    traj = shipped_bit_for_bit(cli, tmp_path, "recontact", 0.1)
    impacts = traj.summary["impacts"]
    assert len(impacts) > 10
    assert {i["partner"] for i in impacts} == {"object"}
    assert sum(i["regime"] == "held" for i in impacts) >= 1
    assert traj.impacts[-1] == len(impacts)
    # The ball's centre is in the trajectory, and no moment acts on arm and ball.
    assert traj.summary["momentum_drift"] < 1e-12
