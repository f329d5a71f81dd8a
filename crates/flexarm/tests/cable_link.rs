//! The geometrically exact link (`dynamics::cable`, issue 12) against independent
//! references: the conservation laws of a free hub, the `stiffened` model on the
//! Kane–Ryan–Banerjee spin-up, integrated directly (RADAU5 on `CableSystem`). The
//! comparisons with `linear` on captures run through the driver, in
//! `tests/geometrically_exact.rs`.
//!
//! Long runs: `cargo test -p flexarm --test cable_link --release -- --nocapture`
//! (the measurements print their numbers).

use flexarm::dynamics::cable::{CableDrive, CableEquations, CableOptions, CableSystem};
use flexarm::dynamics::{HubMotion, Integrator, Model, SimulationRun, initial_state, simulate};
use flexarm::integrate::{Radau5Options, Radau5Stepper, SampleClock, Stats, Stop};
use flexarm::scenario::Scenario;

fn kane() -> Scenario {
    Scenario::from_path(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/kane-spin-up.toml"
    )))
    .unwrap()
}

/// A RADAU5 run of the cable from (p, ṗ) at t = 0 to `t_end`, sampled every `dt`:
/// the sampled states and the statistics. atol = rtol/100, per component as
/// [`CableSystem::state_tolerances`] gives it (atol/h for the slopes and their rates).
fn run_cable(
    sys: &mut CableSystem,
    p: &[f64],
    v: &[f64],
    t_end: f64,
    dt: f64,
    rtol: f64,
) -> (Vec<(f64, Vec<f64>)>, Stats) {
    run_cable_with(sys, p, v, t_end, dt, rtol, true)
}

/// [`run_cable`], with one atol for every entry when `per_component` is false (the
/// tolerances before the rounding floor was measured; diagnosis only).
fn run_cable_with(
    sys: &mut CableSystem,
    p: &[f64],
    v: &[f64],
    t_end: f64,
    dt: f64,
    rtol: f64,
    per_component: bool,
) -> (Vec<(f64, Vec<f64>)>, Stats) {
    let mut y0 = p.to_vec();
    y0.extend_from_slice(v);
    let atol = rtol / 100.0;
    let opts = Radau5Options {
        max_steps: 50_000_000,
        atol_vec: per_component.then(|| sys.state_tolerances(atol)),
        ..Radau5Options::new(rtol, atol)
    };
    let mut stepper = Radau5Stepper::new(opts, sys, 0.0, &y0, t_end).unwrap();
    let mut clock = SampleClock::new(0.0, dt, t_end).unwrap();
    let mut out = Vec::new();
    loop {
        let stop = stepper
            .advance(sys, &mut clock, &mut |t, y| out.push((t, y.to_vec())))
            .unwrap();
        if matches!(stop, Stop::Finished) {
            break;
        }
    }
    (out, stepper.stats())
}

/// The FE model's run with the given model and integrator.
fn run_fe(s: &Scenario, elements: usize, model: Model) -> SimulationRun {
    let mut m = s.motion;
    m.settings.model = model;
    let r = simulate(&s.problem, elements, &m, &mut |_| {}).unwrap();
    assert!(r.summary.failure.is_none(), "{:?}", r.summary.failure);
    r
}

/// Largest |Δw_tip| between the cable's samples and the FE run's at equal times, and the
/// FE run's largest |w_tip|.
fn compare_tip(
    eq: &CableEquations,
    cable: &[(f64, Vec<f64>)],
    fe: &SimulationRun,
) -> (f64, f64, f64) {
    let n = eq.dofs();
    let mut diff = 0.0f64;
    let mut peak_fe = 0.0f64;
    let mut peak_cable = 0.0f64;
    let mut matched = 0;
    for s in &fe.samples {
        let Some((_, y)) = cable.iter().find(|(t, _)| (t - s.t).abs() < 1e-9) else {
            continue;
        };
        matched += 1;
        let w = eq.tip_deflection(&y[..n]);
        diff = diff.max((w - s.tip_deflection).abs());
        peak_fe = peak_fe.max(s.tip_deflection.abs());
        peak_cable = peak_cable.max(w.abs());
    }
    assert!(
        matched + 2 >= fe.samples.len(),
        "{matched} of {}",
        fe.samples.len()
    );
    (diff, peak_fe, peak_cable)
}

/// Free hub, no damping, a large-amplitude motion (the post-capture state of a 10 m/s
/// capture, w_max/l ≈ 0.2): energy and angular momentum about the joint are conserved to
/// the integrator's tolerance.
#[test]
fn free_hub_conserves_energy_and_angular_momentum() {
    let mut s = Scenario::paper();
    s.problem.object.velocity = [0.0, -10.0];
    s.motion.friction = None;
    s.motion.damping = None;
    // Few elements: the highest undamped mode, which RADAU5 resolves, scales with N².
    let elements = 4;
    let (q, v) = initial_state(&s.problem, elements, &s.motion).unwrap();
    let tip_mass = s.problem.arm.tip_mass + s.problem.object.mass().unwrap_or(0.0);
    let eq =
        CableEquations::new(&s.problem.arm, tip_mass, elements, CableOptions::default()).unwrap();
    let n = eq.dofs();
    let (p, pv) = eq.state_from_linear(&q, &v).unwrap();
    let mut sys = CableSystem::new(eq.clone(), CableDrive::Torque(0.0));
    // (Measured over 2 s at rtol 1e-10: |ΔE|/E = 1.1e-12, |ΔL|/|L| = 1.9e-13, 2.4e6 steps
    // in 7 min; the default run is shorter.)
    let (samples, stats) = run_cable(&mut sys, &p, &pv, 0.5, 0.01, 1e-9);
    let energy = |y: &[f64]| eq.kinetic_energy(&y[..n], &y[n..]) + eq.strain_energy(&y[..n]);
    let e0 = energy(&samples[0].1);
    let l0 = eq.angular_momentum(&samples[0].1[..n], &samples[0].1[n..]);
    let (mut de, mut dl, mut wmax) = (0.0f64, 0.0f64, 0.0f64);
    for (_, y) in &samples {
        de = de.max((energy(y) - e0).abs());
        dl = dl.max((eq.angular_momentum(&y[..n], &y[n..]) - l0).abs());
        wmax = wmax.max(eq.tip_deflection(&y[..n]).abs());
    }
    eprintln!(
        "free hub 0.5 s, w_max/l = {:.3}: |ΔE|/E = {:.2e}, |ΔL|/|L| = {:.2e} (E = {e0:.4e} J, L = {l0:.4e} kg m²/s); steps {} f {}",
        wmax / s.problem.arm.length,
        de / e0,
        dl / l0.abs(),
        stats.accepted,
        stats.evaluations
    );
    assert!(wmax / s.problem.arm.length > 0.05);
    assert!(de / e0 < 1e-6, "{:e}", de / e0);
    assert!(dl / l0.abs() < 1e-6, "{:e}", dl / l0.abs());
}

/// The Kane–Ryan–Banerjee spin-up against `stiffened` (which the peer measured at
/// 0.10 % of its converged peak 0.573787 m).
#[test]
#[ignore = "measurement (minutes on 2 cores): the driver's checks of the same physics are in tests/geometrically_exact.rs"]
fn kane_spin_up_agrees_with_stiffened() {
    let mut s = kane();
    s.motion.settings.sample_rate = 200.0;
    let elements = 10;
    let (peak, diff, peak_fe, stats) = kane_cable(&s, elements, None);
    eprintln!(
        "Kane N = {elements}: cable peak {peak:.6} m ({:+.3} % vs the peer's 0.573787), stiffened peak {peak_fe:.6} m, max |Δw| to stiffened {diff:.3e} m = {:.3} % of peak; radau5 steps {} rejected {} f {} jac {}",
        100.0 * (peak / 0.573787 - 1.0),
        100.0 * diff / peak_fe,
        stats.accepted,
        stats.rejected,
        stats.evaluations,
        stats.jacobians
    );
    assert!((peak / 0.573787 - 1.0).abs() < 5e-3);
    assert!(diff / peak_fe < 5e-3);
}

/// The cable's spin-up at N elements and axial rigidity `ea` (None: the default):
/// (peak |w_tip|, max |Δw| to stiffened's samples, stiffened's peak, stats).
fn kane_cable(s: &Scenario, elements: usize, ea: Option<f64>) -> (f64, f64, f64, Stats) {
    let stiffened = run_fe(s, elements, Model::Stiffened);
    let opts = CableOptions {
        axial_rigidity: ea,
        damping: None,
    };
    let eq = CableEquations::new(&s.problem.arm, s.problem.arm.tip_mass, elements, opts).unwrap();
    let n = eq.dofs();
    let p = eq.straight(0.0);
    let v = vec![0.0; n];
    assert!(matches!(s.motion.hub, HubMotion::SpinUp { .. }));
    let mut sys = CableSystem::new(eq.clone(), CableDrive::Prescribed(s.motion.hub));
    let dt = 1.0 / s.motion.settings.sample_rate;
    let (samples, stats) = run_cable(&mut sys, &p, &v, s.motion.settings.duration, dt, 1e-9);
    let (diff, peak_fe, peak) = compare_tip(&eq, &samples, &stiffened);
    (peak, diff, peak_fe, stats)
}

/// How the spin-up depends on EA and N (measurement).
#[test]
#[ignore = "measurement"]
fn kane_axial_rigidity_and_mesh() {
    let mut s = kane();
    s.motion.settings.sample_rate = 200.0;
    // Kane et al.'s beam: A = 4e-4 m² (ρ = 3000 kg/m³), EA = 2.8e7 N; the default √(12 I).
    for ea in [Some(2.8e6), Some(2.8e7), None, Some(2.8e9)] {
        let (peak, diff, peak_fe, _) = kane_cable(&s, 10, ea);
        eprintln!(
            "Kane N = 10, EA = {ea:?}: peak {peak:.6} m ({:+.4} % vs 0.573787), vs stiffened {:.3} %",
            100.0 * (peak / 0.573787 - 1.0),
            100.0 * diff / peak_fe
        );
    }
    for n in [5, 20] {
        let (peak, diff, peak_fe, _) = kane_cable(&s, n, Some(2.8e7));
        eprintln!(
            "Kane N = {n}, EA = 2.8e7: peak {peak:.6} m ({:+.4} % vs 0.573787), vs stiffened {:.3} %",
            100.0 * (peak / 0.573787 - 1.0),
            100.0 * diff / peak_fe
        );
    }
    let _ = Integrator::Radau5;
}

#[test]
#[ignore = "diagnosis"]
fn capture_step_counts() {
    let mut s = Scenario::paper();
    s.problem.object.velocity = [0.0, -0.1];
    s.motion.friction = None;
    s.motion.damping = None;
    let elements = 10;
    let (q, v) = initial_state(&s.problem, elements, &s.motion).unwrap();
    let tip_mass = s.problem.arm.tip_mass + s.problem.object.mass().unwrap_or(0.0);
    for (beta, ea, rtol) in [
        (0.0, None, 1e-6),
        (0.0, None, 1e-9),
        (1e-5, None, 1e-9),
        (0.0, Some(1e4), 1e-9),
    ] {
        let opts = CableOptions {
            axial_rigidity: ea,
            damping: (beta > 0.0).then_some(flexarm::dynamics::Damping {
                mass_coefficient: 0.0,
                stiffness_coefficient: beta,
            }),
        };
        let eq = CableEquations::new(&s.problem.arm, tip_mass, elements, opts).unwrap();
        let (p, pv) = eq.state_from_linear(&q, &v).unwrap();
        let mut sys = CableSystem::new(eq.clone(), CableDrive::Torque(0.0));
        let (_, st) = run_cable(&mut sys, &p, &pv, 0.02, 0.002, rtol);
        eprintln!("beta {beta:e} ea {ea:?} rtol {rtol:e}: {st:?}");
    }
}

/// Cost per right-hand side and per RADAU5 run against `stiffened` (measurement; the
/// numbers are in the module docs of `dynamics::cable`).
#[test]
#[ignore = "measurement"]
fn costs() {
    use flexarm::dynamics::{ArmEquations, Hub};
    use std::time::Instant;
    let s = kane();
    let arm = &s.problem.arm;
    for elements in [10, 100] {
        let mut cable = CableEquations::new(arm, 0.0, elements, CableOptions::default()).unwrap();
        let mut fe = ArmEquations::new(arm, 0.0, elements, Model::Stiffened, None).unwrap();
        let n = cable.dofs();
        let mut p = cable.straight(0.3);
        let mut v = vec![0.0; n];
        for i in 2..n {
            p[i] += 1e-3 * ((i * 7 % 5) as f64 - 2.0);
            v[i] = 1e-2 * ((i * 3 % 7) as f64 - 3.0);
        }
        v[1] = 1.0;
        let mut a = vec![0.0; n];
        let reps = 200_000 / elements;
        let t0 = Instant::now();
        for _ in 0..reps {
            cable.accelerations(&p, &v, Hub::Torque(0.1), &mut a);
        }
        let t_cable = t0.elapsed().as_secs_f64() / reps as f64;
        let nf = fe.dofs();
        let q: Vec<f64> = (0..nf).map(|i| 1e-3 * ((i * 7 % 5) as f64 - 2.0)).collect();
        let w: Vec<f64> = (0..nf).map(|i| 1e-2 * ((i * 3 % 7) as f64 - 3.0)).collect();
        let mut af = vec![0.0; nf];
        let t0 = Instant::now();
        for _ in 0..reps {
            fe.accelerations(&q, &w, Hub::Torque(0.1), &mut af);
        }
        let t_fe = t0.elapsed().as_secs_f64() / reps as f64;
        let t0 = Instant::now();
        for _ in 0..reps / 10 {
            std::hint::black_box(cable.tangent(&p, &v, &a));
        }
        let t_jac = t0.elapsed().as_secs_f64() / (reps / 10) as f64;
        eprintln!(
            "N = {elements}: RHS cable {:.2} µs, stiffened {:.2} µs (×{:.1}); cable Jacobian (tangent) {:.1} µs",
            1e6 * t_cable,
            1e6 * t_fe,
            t_cable / t_fe,
            1e6 * t_jac
        );
        // RADAU5 runs: the first 2 s of the spin-up, rtol 1e-8.
        let mut m = s.motion;
        m.settings.duration = 2.0;
        m.settings.integrator = Integrator::Radau5;
        m.settings.rtol = 1e-8;
        m.settings.atol = 1e-10;
        m.settings.model = Model::Stiffened;
        let t0 = Instant::now();
        let r = simulate(&s.problem, elements, &m, &mut |_| {}).unwrap();
        let t_fe_run = t0.elapsed().as_secs_f64();
        let mut sys = CableSystem::new(cable.clone(), CableDrive::Prescribed(s.motion.hub));
        let p0 = cable.straight(0.0);
        let t0 = Instant::now();
        let (_, st) = run_cable(&mut sys, &p0, &vec![0.0; n], 2.0, 0.02, 1e-8);
        let t_cable_run = t0.elapsed().as_secs_f64();
        eprintln!(
            "N = {elements}: RADAU5 2 s spin-up: cable {t_cable_run:.3} s ({} steps, {} f, {} jac), stiffened {t_fe_run:.3} s ({} steps, {} f) (×{:.1})",
            st.accepted,
            st.evaluations,
            st.jacobians,
            r.summary.accepted_steps,
            r.summary.rhs_evaluations,
            t_cable_run / t_fe_run
        );
    }
}

/// RADAU5 on the first 0.05 s of Kane's spin-up (rtol 1e-8, atol 1e-10) with the real EA
/// and EA/10, N = 30, 50, 100: with the per-component tolerances of
/// [`CableSystem::state_tolerances`] and with one atol for every entry (the Newton
/// iteration stalls on its rounding floor there: module docs of `dynamics::cable`; N = 100
/// with the real EA then takes 42 125 steps, minutes of wall time).
#[test]
#[ignore = "diagnosis"]
fn kane_n100_steps() {
    let s = kane();
    let ea0 = flexarm::dynamics::cable::default_axial_rigidity(&s.problem.arm);
    for per_component in [true, false] {
        for elements in [30usize, 50, 100] {
            for ea in [ea0, ea0 / 10.0] {
                let opts = CableOptions {
                    axial_rigidity: Some(ea),
                    damping: None,
                };
                let cable = CableEquations::new(&s.problem.arm, 0.0, elements, opts).unwrap();
                let n = cable.dofs();
                let mut sys = CableSystem::new(cable.clone(), CableDrive::Prescribed(s.motion.hub));
                let p0 = cable.straight(0.0);
                let t0 = std::time::Instant::now();
                let (_, st) = run_cable_with(
                    &mut sys,
                    &p0,
                    &vec![0.0; n],
                    0.05,
                    0.01,
                    1e-8,
                    per_component,
                );
                eprintln!(
                    "N = {elements} EA {ea:.3e} per-component atol {per_component}: {:.3} s wall, {st:?}",
                    t0.elapsed().as_secs_f64()
                );
            }
        }
    }
}
