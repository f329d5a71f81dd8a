//! RADAU5 on the finite motion: against DOP853 at tight tolerances on the nonlinear
//! models, and against the exact propagator on the linear one.

use flexarm::dynamics::{Integrator, Model, SimulationRun, simulate};
use flexarm::scenario::Scenario;

fn run(s: &Scenario, elements: usize, integrator: Integrator, rtol: f64) -> SimulationRun {
    let mut m = s.motion;
    m.settings.integrator = integrator;
    m.settings.rtol = rtol;
    m.settings.atol = rtol / 100.0;
    let r = simulate(&s.problem, elements, &m, &mut |_| {}).unwrap();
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
            (
                q.max((x.joint_angle - y.joint_angle).abs()),
                w.max((x.tip_deflection - y.tip_deflection).abs()),
            )
        })
}

/// The `linear` model, where the exact propagator is the reference: the paper's experiment
/// (friction, damping), every sample and every stick/slip switch. Measured at rtol 1e-8:
/// 3.1e-10 rad, 2.4e-10 m.
#[test]
fn radau5_matches_the_exact_propagation() {
    let s = Scenario::paper();
    let exact = run(&s, 10, Integrator::Exact, 1e-12);
    let r = run(&s, 10, Integrator::Radau5, 1e-8);
    let (dq, dw) = max_diff(&exact, &r);
    assert_eq!(r.summary.integrator, "radau5");
    assert_eq!(
        r.summary.stick_slip_switches,
        exact.summary.stick_slip_switches
    );
    assert!(dq < 3e-9 && dw < 3e-9, "{dq:e} rad, {dw:e} m");
    assert!(
        r.summary.energy_balance_error < 1e-7,
        "{:e}",
        r.summary.energy_balance_error
    );
    assert!(r.summary.momentum_balance_error < 1e-7);
}

/// The `stiffened` model (configuration-dependent mass matrix, centrifugal and Coriolis
/// terms): RADAU5 at rtol 1e-9 against DOP853 at rtol 1e-12 over the first 1.5 s of the
/// paper's experiment, through its first stick/slip switches.
#[test]
fn radau5_matches_dop853_on_the_stiffened_model() {
    let mut s = Scenario::paper();
    s.motion.settings.model = Model::Stiffened;
    s.motion.settings.duration = 1.5;
    let reference = run(&s, 10, Integrator::Dop853, 1e-12);
    let r = run(&s, 10, Integrator::Radau5, 1e-9);
    let (dq, dw) = max_diff(&reference, &r);
    eprintln!(
        "stiffened 1.5 s: {dq:e} rad, {dw:e} m, switches {} / {}",
        r.summary.stick_slip_switches, reference.summary.stick_slip_switches
    );
    assert!(reference.summary.stick_slip_switches >= 2);
    assert_eq!(
        r.summary.stick_slip_switches,
        reference.summary.stick_slip_switches
    );
    assert!(dq < 1e-9 && dw < 1e-9, "{dq:e} rad, {dw:e} m");
}

/// A prescribed hub motion (Kane, Ryan & Banerjee's spin-up, `stiffened`): the driven
/// joint's Newton rows. Against DOP853 at rtol 1e-12 over the first 5 s.
#[test]
fn radau5_matches_dop853_on_the_spin_up() {
    let mut s = Scenario::from_path(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/kane-spin-up.toml"
    )))
    .unwrap();
    s.motion.settings.duration = 5.0;
    let reference = run(&s, 10, Integrator::Dop853, 1e-12);
    let r = run(&s, 10, Integrator::Radau5, 1e-9);
    let (dq, dw) = max_diff(&reference, &r);
    eprintln!("spin-up 5 s: {dq:e} rad, {dw:e} m");
    assert!(dw < 1e-7, "{dw:e} m");
}

#[test]
#[ignore = "measurement"]
fn radau5_table() {
    let kane = Scenario::from_path(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/kane-spin-up.toml"
    )))
    .unwrap();
    let reference = run(&kane, 10, Integrator::Dop853, 1e-12);
    for integrator in [Integrator::Dop853, Integrator::Radau5] {
        for rtol in [1e-6, 1e-8, 1e-10] {
            let r = run(&kane, 10, integrator, rtol);
            let (dq, dw) = max_diff(&reference, &r);
            eprintln!(
                "Kane {integrator:?} rtol {rtol:e}: |Δw| {dw:.2e} (|Δq1| {dq:.1e}), wall {:.3} s (ref {:.3}), steps {} f {}",
                r.summary.wall_time_s,
                reference.summary.wall_time_s,
                r.summary.accepted_steps,
                r.summary.rhs_evaluations
            );
        }
    }
    for model in [Model::Linear, Model::Stiffened] {
        let mut s = Scenario::paper();
        s.motion.settings.model = model;
        let reference = if model == Model::Linear {
            run(&s, 10, Integrator::Exact, 1e-12)
        } else {
            run(&s, 10, Integrator::Dop853, 1e-12)
        };
        for rtol in [1e-6, 1e-8, 1e-10] {
            let r = run(&s, 10, Integrator::Radau5, rtol);
            let (dq, dw) = max_diff(&reference, &r);
            let sm = &r.summary;
            eprintln!(
                "{model:?} rtol {rtol:e}: |Δq1| {dq:.2e}, |Δw| {dw:.2e}, switches {} vs {}, wall {:.3} s (ref {:.3}), steps {} rej {} f {}, balance {:.1e}",
                sm.stick_slip_switches,
                reference.summary.stick_slip_switches,
                sm.wall_time_s,
                reference.summary.wall_time_s,
                sm.accepted_steps,
                sm.rejected_steps,
                sm.rhs_evaluations,
                sm.energy_balance_error
            );
        }
    }
}

#[test]
#[ignore = "measurement"]
fn radau5_meshes() {
    let mut s = Scenario::paper();
    s.motion.settings.model = Model::Stiffened;
    let list: Vec<usize> = std::env::var("MESHES")
        .map(|v| v.split(",").map(|x| x.parse().unwrap()).collect())
        .unwrap_or(vec![10, 20, 40]);
    let atol: f64 = std::env::var("ATOL").map_or(1e-10, |v| v.parse().unwrap());
    for elements in list {
        let mut m = s.motion;
        m.settings.integrator = Integrator::Radau5;
        m.settings.rtol = 1e-8;
        m.settings.atol = atol;
        let r = simulate(&s.problem, elements, &m, &mut |_| {}).unwrap();
        let sm = &r.summary;
        eprintln!(
            "N={elements}: wall {:.3} s, steps {} rej {} f {} jac {} fac {}, q1 {:.9}, switches {}, balance {:.1e}",
            sm.wall_time_s,
            sm.accepted_steps,
            sm.rejected_steps,
            sm.rhs_evaluations,
            sm.jacobian_evaluations,
            sm.factorizations,
            sm.final_joint_angle,
            sm.stick_slip_switches,
            sm.energy_balance_error
        );
    }
}

/// RADAU5's step follows the physics, not the mesh: on the `stiffened` capture (friction,
/// damping) the accepted steps and Jacobians stay flat from 10 to 160 elements. Before the
/// elastic forces were taken in strain form (`Mesh::bending_forces`) and the slopes'
/// tolerance scaled by the element length (`atol/h`), rounding in K d put a floor under
/// Newton's iteration that grew like N³: at 100 elements 19.9 k steps and 11.7 k Jacobians
/// over 10 s against 8.3 k and 627 at 10 elements, at 200 elements 143 k steps.
#[test]
fn radau5_steps_follow_the_physics_not_the_mesh() {
    let mut s = Scenario::paper();
    s.motion.settings.model = Model::Stiffened;
    s.motion.settings.duration = 2.0;
    let counts: Vec<(u64, u64)> = [10, 160]
        .iter()
        .map(|&elements| {
            let r = run(&s, elements, Integrator::Radau5, 1e-8);
            (r.summary.accepted_steps, r.summary.jacobian_evaluations)
        })
        .collect();
    let (steps, jacobians) = (
        counts[1].0 as f64 / counts[0].0 as f64,
        counts[1].1 as f64 / counts[0].1 as f64,
    );
    assert!(steps < 1.25 && jacobians < 1.5, "{counts:?}");
}

/// Issue 8's remaining cases: the undamped chattering run (the paper's scenario without
/// `[damping]`) with DOP853, the exact propagator and RADAU5, and the Kane spin-up on 100
/// elements with RADAU5.
#[test]
#[ignore = "measurement"]
fn chattering_and_fine_spin_up() {
    let mut s = Scenario::paper();
    s.motion.damping = None;
    let reference = run(&s, 10, Integrator::Exact, 1e-12);
    // RADAU5 (measured: 70 s at rtol 1e-8 with 4 564 switches, 190 s at 1e-10 with 4 566
    // and the final angle 5.6e-10 rad from the exact one) only with RADAU5=1.
    let mut cases = vec![(Integrator::Dop853, 1e-8)];
    if std::env::var_os("RADAU5").is_some() {
        cases.extend([(Integrator::Radau5, 1e-8), (Integrator::Radau5, 1e-10)]);
    }
    for (integrator, rtol) in cases {
        let r = run(&s, 10, integrator, rtol);
        let (dq, dw) = max_diff(&reference, &r);
        eprintln!(
            "undamped {integrator:?} rtol {rtol:e}: switches {} vs {}, final {:.12} vs {:.12}, max |Δq1| {dq:.1e} |Δw| {dw:.1e}, wall {:.3} s (exact {:.4} s), steps {}",
            r.summary.stick_slip_switches,
            reference.summary.stick_slip_switches,
            r.summary.final_joint_angle,
            reference.summary.final_joint_angle,
            r.summary.wall_time_s,
            reference.summary.wall_time_s,
            r.summary.accepted_steps
        );
    }
    let kane = Scenario::from_path(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/kane-spin-up.toml"
    )))
    .unwrap();
    for elements in [10, 100] {
        let r = run(&kane, elements, Integrator::Radau5, 1e-8);
        eprintln!(
            "Kane {elements}: wall {:.3} s, steps {}, jac {}, peak tip {:.9}",
            r.summary.wall_time_s,
            r.summary.accepted_steps,
            r.summary.jacobian_evaluations,
            r.summary.peak_tip_deflection
        );
    }
}
