"""Scenarios: built-in, TOML and dict round trips, dotted-key access, validation."""

import copy
import pickle

import numpy as np
import pytest

import flexarm
from conftest import PAPER_TOML


def test_the_paper_scenario_is_the_shipped_file():
    s = flexarm.Scenario.paper()
    assert s == flexarm.Scenario.from_toml(PAPER_TOML)
    assert s == flexarm.Scenario.from_toml(str(PAPER_TOML))
    assert s == flexarm.Scenario.from_toml(flexarm.PAPER_SCENARIO)
    assert s.source_name == "built-in paper scenario"
    assert flexarm.Scenario.from_toml(PAPER_TOML).source_name == str(PAPER_TOML)
    assert (s.elements, s.duration, s.sample_rate) == (10, 10.0, 500.0)


def test_dict_and_toml_round_trips_keep_every_value():
    s = flexarm.Scenario.paper()
    s["pre_impact.deflection"] = [0.0, 0.0, 1e-3, -2.5e-4]
    s["event.detachment"] = {"impulse": 0.01}
    d = s.to_dict()
    assert d["arm"]["youngs_modulus"] == 6.5e10
    assert d["object"]["velocity"] == [0.0, -0.76]
    assert d["discretization"]["elements"] == 10 and isinstance(d["discretization"]["elements"], int)
    assert flexarm.Scenario.from_dict(d) == s
    text = s.to_toml()
    back = flexarm.Scenario.from_toml(text)
    assert back == s
    assert back.to_dict() == d
    # The same doubles, bit for bit.
    assert back["arm.area_moment"].hex() == (2.67e-10).hex()
    # Dicts are copies: editing one does not touch the scenario.
    d["arm"]["length"] = 99.0
    assert s["arm.length"] == 0.725


def test_items_by_dotted_keys_as_sweep_set():
    s = flexarm.Scenario.paper()
    assert s["object.velocity.1"] == -0.76
    assert s["event.type"] == "capture"
    assert s["friction"]["coulomb_torque"] == 0.08
    s["object.velocity.1"] = -1.2
    assert s["object.velocity"] == [0.0, -1.2]
    s["discretization.elements"] = 20
    assert s.elements == 20 and s["discretization.elements"] == 20
    s["discretization.elements"] = np.int64(15)
    assert s.elements == 15
    s["arm.length"] = np.float64(0.8)
    assert s["arm.length"] == 0.8
    # Missing tables and keys are created.
    s["control.stiffness"] = 2.0
    assert s["control"] == {"stiffness": 2.0}
    s["event"] = {"type": "collision", "restitution": 0.5}
    assert s["event.restitution"] == 0.5
    assert "event.impulses" not in s
    del s["friction"]
    assert "friction" not in s and "damping" in s
    with pytest.raises(KeyError):
        s["friction.coulomb_torque"]
    with pytest.raises(KeyError):
        del s["friction"]


def test_changes_follow_into_the_computations():
    s = flexarm.Scenario.paper()
    s["object.velocity.1"] = -1.52
    tip = flexarm.impulse(s)["continuous"]["tip_rate"]
    assert tip == pytest.approx(2 * -0.3619047619047619, rel=1e-15)


def test_copies_are_independent():
    s = flexarm.Scenario.paper()
    for c in (s.copy(), copy.copy(s), copy.deepcopy(s), pickle.loads(pickle.dumps(s))):
        assert c == s
        c["arm.tip_mass"] = 0.3
        assert s["arm.tip_mass"] == 0.55 and c != s


@pytest.mark.parametrize(
    "key, value, says",
    [
        ("arm.lenght", 1.0, "unknown key"),
        ("arm.length", float("nan"), "must be a finite number"),
        ("arm.length", -1.0, "must be > 0"),
        ("event.restitution", 1.5, "must be in [0, 1]"),
        ("event.type", "hit", 'must be one of "capture", "collision", "impulse"'),
        ("discretization.elements", 12.5, "expected an integer"),
        ("object.velocity.2", 1.0, "index 2 is past the end of object.velocity"),
        ("simulation.integrator", "exact", "needs"),
    ],
)
def test_invalid_values_raise_value_error_naming_the_key(key, value, says):
    s = flexarm.Scenario.paper()
    before = s.to_dict()
    if key == "simulation.integrator":
        s["simulation.model"] = "paper"
        before = s.to_dict()
        says = 'model = "paper"'
    with pytest.raises(ValueError) as e:
        s[key] = value
    assert e.value.key == key
    assert key in str(e.value) and says in str(e.value)
    assert s.to_dict() == before, "a rejected value left the scenario changed"


@pytest.mark.parametrize(
    "key, value",
    [
        ("arm.length", "0.7"),
        ("arm.length", [0.7]),
        ("event.type", 1.0),
        ("object.velocity", 5.0),
        ("arm.length", None),
        ("arm.length", object()),
        ("arm", 3.0),
    ],
)
def test_values_of_the_wrong_type_raise_type_error_naming_the_key(key, value):
    s = flexarm.Scenario.paper()
    with pytest.raises(TypeError) as e:
        s[key] = value
    assert key in str(e.value)
    assert s == flexarm.Scenario.paper()


def test_bad_files_and_dicts():
    with pytest.raises(ValueError, match=r"<string>: arm: invalid TOML \(line 1\)"):
        flexarm.Scenario.from_toml("[arm\nlength = 1")
    with pytest.raises(FileNotFoundError):
        flexarm.Scenario.from_toml("/nonexistent/scenario.toml")
    with pytest.raises(ValueError) as e:
        flexarm.Scenario.from_dict({"arm": {"length": 1.0}})
    assert e.value.key.startswith("arm.")
    with pytest.raises(ValueError) as e:
        flexarm.Scenario.from_dict({**flexarm.Scenario.paper().to_dict(), "extra": {}})
    assert e.value.key == "extra"
    with pytest.raises(TypeError, match="keys must be strings"):
        flexarm.Scenario.from_dict({1: 2})
    with pytest.raises(TypeError):
        flexarm.Scenario.from_dict([("arm", {})])
    with pytest.raises(TypeError):
        flexarm.Scenario.from_toml(3)


def test_arguments_are_checked():
    s = flexarm.Scenario.paper()
    with pytest.raises(ValueError, match=r"elements: = 0: must be an integer in \[1, 10000000\]"):
        flexarm.impulse(s, elements=0)
    with pytest.raises(TypeError):
        flexarm.impulse(s, elements="10")
    with pytest.raises(TypeError):
        flexarm.impulse("paper")
    with pytest.raises(ValueError, match="at least one element count"):
        flexarm.convergence(s, elements=[])
    with pytest.raises(ValueError) as e:
        flexarm.simulate(s, integrator="rk4")
    assert e.value.key == "simulation.integrator"
    with pytest.raises(ValueError, match="spin_rate"):
        flexarm.modes(s, spin_rate=-1.0)
