//! Modal truncation of the exact propagator on fine meshes: the lowest modes from
//! shift-and-invert Lanczos against the full dense basis, and the error of keeping only
//! some of them, measured on the paper's experiment (friction, damping).

use flexarm::dynamics::{InitialState, Integrator, SimulationRun, simulate};
use flexarm::scenario::Scenario;

fn run(s: &Scenario, elements: usize, modes: Option<usize>) -> SimulationRun {
    let mut m = s.motion;
    m.settings.integrator = Integrator::Exact;
    m.settings.modes = modes;
    let r = simulate(&s.problem, elements, &m, &mut |_| {}).unwrap();
    assert!(r.summary.failure.is_none(), "{:?}", r.summary.failure);
    r
}

/// Largest sample differences: joint angle rad, tip deflection m, root moment N m.
fn max_diff(a: &SimulationRun, b: &SimulationRun) -> (f64, f64, f64) {
    assert_eq!(a.samples.len(), b.samples.len());
    a.samples
        .iter()
        .zip(&b.samples)
        .fold((0.0f64, 0.0f64, 0.0f64), |(q, w, m), (x, y)| {
            (
                q.max((x.joint_angle - y.joint_angle).abs()),
                w.max((x.tip_deflection - y.tip_deflection).abs()),
                m.max((x.root_moment - y.root_moment).abs()),
            )
        })
}

/// Keeping 20 or 30 of the 60 flexible modes of a 30-element mesh against keeping all:
/// the paper's experiment (interpolated initial state, friction, damping). Measured: 20
/// modes |Δq1| 2.2e-8 rad, |Δw_tip| 2.4e-9 m; 30 modes 7.5e-10 rad, 8.4e-11 m; balances
/// 1e-13 once the dropped energy (2.5e-5 and 1.3e-5 J of 0.069 J) is booked.
#[test]
fn truncated_motion_converges_to_the_full_one() {
    let s = Scenario::paper();
    let elements = 30;
    let full = run(&s, elements, Some(2 * elements));
    assert_eq!(full.summary.modes, None);
    let mut previous = (f64::INFINITY, f64::INFINITY);
    for (modes, bound_q, bound_w) in [(20, 1e-7, 1e-8), (30, 1e-8, 1e-9)] {
        let t = run(&s, elements, Some(modes));
        let (dq, dw, _) = max_diff(&full, &t);
        let sm = &t.summary;
        eprintln!(
            "{modes} modes: |Δq1| {dq:e}, |Δw| {dw:e}, dropped {:e} J, balances {:e} {:e}",
            sm.truncated_energy, sm.energy_balance_error, sm.momentum_balance_error
        );
        assert_eq!(sm.modes, Some(modes));
        assert_eq!(sm.stick_slip_switches, full.summary.stick_slip_switches);
        assert!(
            dq < bound_q && dw < bound_w,
            "{modes} modes: {dq:e} rad, {dw:e} m"
        );
        assert!(dq < previous.0 && dw < previous.1);
        previous = (dq, dw);
        // The energy outside the kept modes is dropped at the phase starts and booked:
        // the balances then measure the propagation alone.
        assert!(sm.truncated_energy > 0.0 && sm.truncated_energy < 1e-3 * sm.initial_energy);
        assert!(
            sm.energy_balance_error < 1e-10,
            "{:e}",
            sm.energy_balance_error
        );
        assert!(
            sm.momentum_balance_error < 1e-12,
            "{:e}",
            sm.momentum_balance_error
        );
    }
}

/// A thousand elements by default (the lowest 40 modes): the run converges in N at the
/// rate of its initial state — `projected`: order ≈ 4; measured |q1(1000) − q1(250)| =
/// 2.6e-8 rad — and keeps its balances (measured 8e-14, 6e-14).
#[test]
fn a_thousand_elements() {
    let mut s = Scenario::paper();
    s.motion.settings.initial_state = InitialState::Projected;
    let fine = run(&s, 1000, None);
    let coarse = run(&s, 250, None);
    let (sf, sc) = (&fine.summary, &coarse.summary);
    eprintln!(
        "N = 1000: {:.3} s, q1 {:.12}; N = 250: q1 {:.12}; balances {:e} {:e}",
        sf.wall_time_s,
        sf.final_joint_angle,
        sc.final_joint_angle,
        sf.energy_balance_error,
        sf.momentum_balance_error
    );
    assert_eq!(sf.modes, Some(flexarm::dynamics::settings::TRUNCATED_MODES));
    assert!((sf.final_joint_angle - sc.final_joint_angle).abs() < 1e-6);
    assert!(sf.energy_balance_error < 1e-10 && sf.momentum_balance_error < 1e-12);
}

#[test]
#[ignore = "measurement"]
fn truncation_error_table() {
    for initial in [InitialState::Continuous, InitialState::Projected] {
        let mut s = Scenario::paper();
        s.motion.settings.initial_state = initial;
        eprintln!("{initial:?}");
        for elements in [20usize, 40] {
            let full = run(&s, elements, None);
            for modes in [5usize, 10, 20, 30, 39] {
                let t = run(&s, elements, Some(modes));
                let (dq, dw, dm) = max_diff(&full, &t);
                let (tmax, _) =
                    full.samples
                        .iter()
                        .zip(&t.samples)
                        .fold((0.0, 0.0f64), |(tm, m), (x, y)| {
                            let d = (x.root_moment - y.root_moment).abs();
                            if d > m { (x.t, d) } else { (tm, m) }
                        });
                let rms = (full
                    .samples
                    .iter()
                    .zip(&t.samples)
                    .map(|(x, y)| (x.root_moment - y.root_moment).powi(2))
                    .sum::<f64>()
                    / full.samples.len() as f64)
                    .sqrt();
                eprintln!(
                    "   max ΔM0 at t = {tmax}, rms ΔM0 {rms:.2e}, peak M0 {:.6} vs {:.6}",
                    t.summary.peak_root_moment, full.summary.peak_root_moment
                );
                eprintln!(
                    "N={elements} modes={modes}: |Δq1| {dq:.2e} rad, |Δw_tip| {dw:.2e} m, |ΔM0| {dm:.2e} N m, switches {} vs {}, wall {:.3} vs {:.3} s, balance {:.1e} momentum {:.1e}, dropped {:.2e} J of {:.3e}",
                    t.summary.stick_slip_switches,
                    full.summary.stick_slip_switches,
                    t.summary.wall_time_s,
                    full.summary.wall_time_s,
                    t.summary.energy_balance_error,
                    t.summary.momentum_balance_error,
                    t.summary.truncated_energy,
                    t.summary.initial_energy
                );
            }
        }
    }
}

#[test]
#[ignore = "measurement"]
fn fine_mesh_timing() {
    let s = Scenario::paper();
    let mut prev: Option<SimulationRun> = None;
    for elements in [40usize, 80, 160, 320, 1000] {
        let t0 = std::time::Instant::now();
        let r = run(&s, elements, None);
        let d = prev.as_ref().map(|p| max_diff(p, &r));
        eprintln!(
            "N={elements}: total {:.3} s (solve {:.3} s), final q1 {:.12}, switches {}, peak M0 {:.6}, diff to previous {d:?}",
            t0.elapsed().as_secs_f64(),
            r.summary.wall_time_s,
            r.summary.final_joint_angle,
            r.summary.stick_slip_switches,
            r.summary.peak_root_moment
        );
        prev = Some(r);
    }
}

#[test]
#[ignore = "measurement"]
fn fine_mesh_profile() {
    let s = Scenario::paper();
    let r = run(&s, 1000, None);
    eprintln!("solve {:.3} s", r.summary.wall_time_s);
}
