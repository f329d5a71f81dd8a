"""The impulsive solutions: the paper's Table 1, and the CLI's JSON objects."""

import json
from decimal import Decimal

import pytest

import flexarm
from conftest import PAPER_TOML, ROOT

#: Table 1 of Kövecses & Cleghorn (2004) as printed (crates/flexarm/src/reference).
TABLE_1 = [
    (5, "-0.002694259", "-0.356824511"),
    (10, "-1.34875e-6", "-0.360333552"),
    (15, "-1.10525e-9", "-0.360856424"),
    (20, "-1.73e-12", "-0.361117939"),
]
#: The paper's 15- and 20-element joint rates are at its solver's round-off.
ROUND_OFF_ROWS = (15, 20)
#: The exact FE joint rates there (exact rational arithmetic, crates/flexarm/tests/table1.rs).
EXACT_JOINT_RATE = {15: (-1.1059100261e-9, 1e-18), 20: (-1.1387708517e-12, 1e-21)}


def agrees_in_printed_digits(ours: float, printed: str) -> bool:
    """`ours`, rounded or truncated to the printed digits, gives the printed value
    (the library's `reference::agrees_in_printed_digits`)."""
    p = Decimal(printed)
    unit = Decimal(1).scaleb(p.as_tuple().exponent)
    scaled = Decimal(ours) / unit
    target = p / unit
    return scaled.to_integral_value() == target or int(scaled) == target


def test_table_1_every_printed_digit():
    s = flexarm.Scenario.paper()
    study = flexarm.convergence(s, elements=[5, 10, 15, 20])
    rows = {r["elements"]: r for r in study["finite_element"]}
    for n, joint, tip in TABLE_1:
        assert agrees_in_printed_digits(rows[n]["tip_rate"], tip), (n, rows[n]["tip_rate"])
        if n in ROUND_OFF_ROWS:
            exact, tol = EXACT_JOINT_RATE[n]
            assert abs(rows[n]["joint_rate"] - exact) < tol
        else:
            assert agrees_in_printed_digits(rows[n]["joint_rate"], joint), n
    c = study["continuous"]
    assert agrees_in_printed_digits(c["tip_rate"], "-0.361904762")
    assert abs(c["joint_rate"]) < 2.3e-308
    assert [r["elements"] for r in study["paper_table_1"]] == [5, 10, 15, 20]


def test_three_lines_print_eq_26():
    s = flexarm.Scenario.paper()
    assert f"{flexarm.impulse(s)['continuous']['tip_rate']:.10f}" == "-0.3619047619"


def test_impulse_is_the_cli_json(cli):
    for args, kwargs in [((), {}), (("--elements", "37"), {"elements": 37})]:
        ours = flexarm.impulse(flexarm.Scenario.paper(), **kwargs)
        theirs = json.loads(cli("impulse", "--json", *args).stdout)
        assert ours == theirs
    path = ROOT / "scenarios" / "oblique-collision.toml"
    ours = flexarm.impulse(flexarm.Scenario.from_toml(path))
    assert ours == json.loads(cli("impulse", path, "--json").stdout)


def test_convergence_is_the_cli_json(cli):
    ours = flexarm.convergence(flexarm.Scenario.paper(), elements=[4, 8, 16, 32])
    theirs = json.loads(cli("convergence", "--json", "--elements", "4,8,16,32").stdout)
    assert ours == theirs
    # A file (not the built-in scenario): no paper_table_1 in the CLI either.
    s = flexarm.Scenario.from_toml(PAPER_TOML)
    s["object.mass"] = 0.25
    ours = flexarm.convergence(s)
    assert "paper_table_1" not in ours
    assert ours["continuous"]["tip_rate"] != theirs["continuous"]["tip_rate"]


def test_modes_is_the_cli_json(cli):
    s = flexarm.Scenario.paper()
    ours = flexarm.modes(s, count=4, elements=20, spin_rate=5.0)
    theirs = json.loads(
        cli("modes", "--json", "--count", "4", "--elements", "20", "--spin-rate", "5").stdout
    )
    assert ours == theirs
    ours = flexarm.modes(s, without_object=True)
    assert ours == json.loads(cli("modes", "--json", "--without-object").stdout)
    assert ours["tip_mass"] == 0.55 and not ours["object_carried"]


def test_solver_failures_raise_solver_error():
    s = flexarm.Scenario.paper()
    s["object.mass"] = 0.0
    s["event"] = {"type": "impulse", "impulses": {"object": [0.1, 0.0]}}
    with pytest.raises(flexarm.SolverError, match="massless object") as e:
        flexarm.impulse(s)
    assert isinstance(e.value, RuntimeError)
    assert str(e.value).startswith("built-in paper scenario: continuous solution: ")


def test_modes_refuses_a_fixed_environment():
    s = flexarm.Scenario.paper()
    with pytest.raises(ValueError, match="required unless|missing"):
        del s["object.mass"]  # alone: a movable object needs its mass
    s["object"] = {"fixed": True, "velocity": [0.0, 0.0]}
    with pytest.raises(ValueError, match="fixed environment"):
        flexarm.modes(s)
    assert flexarm.modes(s, without_object=True)["tip_mass"] == 0.55
