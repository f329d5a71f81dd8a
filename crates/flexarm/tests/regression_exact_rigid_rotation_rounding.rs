//! Regression: with a free hub, Rayleigh damping and no friction or control, the exact
//! propagator refused the run ("damping on a polynomial rate"). The rigid rotation's
//! relative elastic part, x_j/√J₀ − x_j·(1/√J₀), was round-off instead of zero, so the
//! α-damping form coupled the hub rate — which is a pure polynomial there — to the link.

use flexarm::dynamics::{Integrator, simulate};
use flexarm::scenario::Scenario;

#[test]
fn free_hub_with_damping_and_no_friction_runs_exactly() {
    let mut s = Scenario::paper();
    s.motion.friction = None;
    s.motion.settings.duration = 1.0;
    let mut runs = Vec::new();
    for integrator in [Integrator::Exact, Integrator::Dop853] {
        s.motion.settings.integrator = integrator;
        s.motion.settings.rtol = 1e-12;
        s.motion.settings.atol = 1e-14;
        let r = simulate(&s.problem, s.elements, &s.motion, &mut |_| {}).unwrap();
        assert!(r.summary.failure.is_none(), "{:?}", r.summary.failure);
        runs.push(r);
    }
    let worst = runs[0]
        .samples
        .iter()
        .zip(&runs[1].samples)
        .map(|(a, b)| (a.joint_angle - b.joint_angle).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-11, "{worst:e} rad");
    // The hub turns freely: its momentum is conserved.
    assert!(
        runs[0].summary.momentum_drift < 1e-12,
        "{:e}",
        runs[0].summary.momentum_drift
    );
}
