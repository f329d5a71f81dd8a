"""model = "geometrically_exact" from Python: the same engine, the same checks."""

import numpy as np
import pytest

import flexarm


def short_paper(model):
    s = flexarm.Scenario.paper()
    s["damping.mass_coefficient"] = 0.0  # the cable takes strain-rate damping only
    s["simulation.duration"] = 0.2
    s["simulation.model"] = model
    return s


def test_mass_proportional_damping_is_refused_by_name():
    s = flexarm.Scenario.paper()
    before = s.to_dict()
    with pytest.raises(ValueError) as e:
        s["simulation.model"] = "geometrically_exact"
    assert e.value.key == "damping.mass_coefficient"
    assert "geometrically_exact" in str(e.value)
    assert s.to_dict() == before


def test_the_exact_link_joins_linear_at_the_papers_speed():
    exact = flexarm.simulate(short_paper("geometrically_exact"))
    linear = flexarm.simulate(short_paper("linear"))
    assert exact.summary["model"] == "geometrically_exact"
    assert exact.summary["integrator"] == "radau5"
    assert len(exact) == len(linear) == 101
    peak = np.abs(linear.tip_deflection).max()
    # w/l ≈ 0.014 at 0.76 m/s: the models differ by the geometric nonlinearity, a
    # fraction of a percent of the peak.
    assert np.abs(exact.tip_deflection - linear.tip_deflection).max() < 0.01 * peak
    assert exact.summary["energy_balance_error"] < 1e-6
    assert exact.summary["warnings"] == []


def test_modes_of_the_exact_link_come_with_its_model():
    s = short_paper("geometrically_exact")
    m = flexarm.modes(s, count=3, spin_rate=20.0)
    c = m["geometrically_exact"]
    assert c["axial_rigidity"] == pytest.approx(6.5e10 * 3.175e-4, rel=1e-12)
    # at rest the bending modes are the FE link's, spinning they soften a little
    assert np.abs(c["joint_locked"]["bending_vs_finite_element"]).max() < 3e-11
    assert np.all(np.array(c["spinning"]["bending_vs_finite_element"]) < 0.0)
    assert c["spinning"]["root_strain"] > 0.0
    assert len(c["joint_free"]["axial"]) == 3
    assert "geometrically_exact" not in flexarm.modes(short_paper("linear"), count=2)
