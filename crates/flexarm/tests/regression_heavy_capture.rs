//! Regression (issues 7 and 11): capturing a very heavy object. At 1e20 kg the exact event
//! search marched for 93 s and stopped with "t = 0.00000000888189307878545 s"; at 1e12 kg it
//! ended 5e-3 rad off the heavy-object limit without a word. Now a tip mass beyond
//! `MAX_TIP_MASS_RATIO` link masses is refused at once, naming the keys, and a heavy but
//! resolvable one is computed accurately.

use flexarm::dynamics::{Integrator, MAX_TIP_MASS_RATIO, SimulationError, simulate};
use flexarm::model::ObjectInertia;
use flexarm::scenario::Scenario;

fn heavy(mass: f64, duration: f64) -> Scenario {
    let mut s = Scenario::paper();
    s.problem.object.inertia = ObjectInertia::Mass(mass);
    s.motion.settings.duration = duration;
    s
}

#[test]
fn a_tip_mass_beyond_the_resolvable_ratio_is_refused_by_name() {
    let s = heavy(1e20, 10.0);
    let link = s.problem.arm.linear_density * s.problem.arm.length;
    assert!(1e20 > MAX_TIP_MASS_RATIO * link);
    let e = simulate(&s.problem, s.elements, &s.motion, &mut |_| {}).unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, SimulationError::Unsupported(_)), "{text}");
    assert!(
        text.contains("object.mass") && text.contains("1e20 kg"),
        "{text}"
    );
}

#[test]
fn a_heavy_capture_follows_the_heavy_object_limit() {
    // 1e6 kg (1.6e6 link masses): the captured object keeps its speed v = 0.76 m/s, so the
    // hub turns at v/l (the arm's own momentum and friction change that by less than
    // 1e-5 over 2 s), and the exact propagator agrees with RADAU5.
    let duration = 2.0;
    let s = heavy(1e6, duration);
    let exact = simulate(&s.problem, s.elements, &s.motion, &mut |_| {}).unwrap();
    assert_eq!(exact.summary.integrator, "exact");
    assert!(exact.summary.failure.is_none());
    assert!(exact.summary.energy_balance_error < 1e-12);
    let limit = -0.76 / s.problem.arm.length * duration;
    let q1 = exact.summary.final_joint_angle;
    assert!((q1 - limit).abs() < 1e-4 * limit.abs(), "{q1} vs {limit}");

    let mut r = s.clone();
    r.motion.settings.integrator = Integrator::Radau5;
    r.motion.settings.rtol = 1e-10;
    r.motion.settings.atol = 1e-12;
    let radau = simulate(&r.problem, r.elements, &r.motion, &mut |_| {}).unwrap();
    assert!(radau.summary.failure.is_none());
    let d = (radau.summary.final_joint_angle - q1).abs();
    assert!(
        d < 1e-8,
        "exact {q1} vs radau5 {}: {d:e}",
        radau.summary.final_joint_angle
    );
}
