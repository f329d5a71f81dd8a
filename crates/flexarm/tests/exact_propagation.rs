//! The exact propagator of the `linear` model against DOP853 at tight tolerances: the
//! paper's experiment (friction, damping), every sample and every stick/slip switch.

use flexarm::dynamics::{Integrator, SimulationRun, simulate};
use flexarm::scenario::Scenario;

fn run(s: &Scenario, integrator: Integrator, rtol: f64) -> SimulationRun {
    let mut m = s.motion;
    m.settings.integrator = integrator;
    m.settings.rtol = rtol;
    m.settings.atol = rtol / 100.0;
    let r = simulate(&s.problem, s.elements, &m, &mut |_| {}).unwrap();
    assert!(r.summary.failure.is_none(), "{:?}", r.summary.failure);
    r
}

/// Largest sample differences (joint angle rad, tip deflection m).
fn max_diff(a: &SimulationRun, b: &SimulationRun) -> (f64, f64) {
    assert_eq!(a.samples.len(), b.samples.len());
    a.samples
        .iter()
        .zip(&b.samples)
        .fold((0.0f64, 0.0f64), |(q, w), (x, y)| {
            assert_eq!(x.t.to_bits(), y.t.to_bits());
            (
                q.max((x.joint_angle - y.joint_angle).abs()),
                w.max((x.tip_deflection - y.tip_deflection).abs()),
            )
        })
}

#[test]
fn paper_experiment_matches_dop853() {
    let s = Scenario::paper();
    let exact = run(&s, Integrator::Exact, 1e-12);
    let reference = run(&s, Integrator::Dop853, 1e-12);
    let (dq, dw) = max_diff(&exact, &reference);
    let (e, r) = (&exact.summary, &reference.summary);
    eprintln!(
        "exact: {} phases, {} switches, wall {:.3e} s; dop853 {} switches, wall {:.3e} s; max |Δq1| {dq:e}, |Δq6| {dw:e}; balance {:e} / {:e}, dop853 balance {:e} / {:e}",
        e.phases,
        e.stick_slip_switches,
        e.wall_time_s,
        r.stick_slip_switches,
        r.wall_time_s,
        e.energy_balance_error,
        e.momentum_balance_error,
        r.energy_balance_error,
        r.momentum_balance_error
    );
    assert_eq!(e.integrator, "exact");
    assert_eq!(e.stick_slip_switches, r.stick_slip_switches);
    assert!(dq < 1e-9, "{dq:e}");
    assert!(dw < 1e-10, "{dw:e}");
    // Observed 3.9e-12 (DOP853 at rtol 1e-12: 1.1e-13); momentum 3.7e-14.
    assert!(
        e.energy_balance_error < 1e-11,
        "{:e}",
        e.energy_balance_error
    );
    assert!(
        e.momentum_balance_error < 1e-12,
        "{:e}",
        e.momentum_balance_error
    );
}
