//! Reference checks of the finite motion: conservation laws, modal frequencies of the
//! simulated response against the exact characteristic equations, Karnopp stick–slip,
//! agreement of the two integrators, the paper's experiment with friction, and the
//! Kane–Ryan–Banerjee spin-up benchmark.

use flexarm::dynamics::{HubMotion, Model, SimulationRun, simulate};
use flexarm::modes::{ModalBeam, Root, natural_frequencies};
use flexarm::scenario::{PAPER_SCENARIO, Scenario};

/// The paper's scenario with [friction] and [damping] removed, the [simulation] keys
/// replaced (tolerance `rtol`, atol = rtol/100) and `extra` appended.
fn conservative(duration: f64, rate: f64, rtol: f64, extra: &str) -> Scenario {
    let base = PAPER_SCENARIO.split("# ---- Finite motion").next().unwrap();
    let atol = rtol / 100.0;
    let text = format!(
        "{base}\n[simulation]\nduration = {duration}\nsample_rate = {rate}\nrtol = {rtol:e}\natol = {atol:e}\n{extra}\n"
    );
    Scenario::from_toml_str(&text, "test").unwrap()
}

fn run(s: &Scenario) -> SimulationRun {
    let r = simulate(&s.problem, s.elements, &s.motion, &mut |_| {}).unwrap();
    assert!(r.summary.failure.is_none(), "{:?}", r.summary.failure);
    r
}

#[test]
fn momentum_and_energy_are_conserved_without_friction_and_damping() {
    // Five elements keep the highest mode (and so the step count) low; the nonlinear
    // models need the tight tolerance for their (non-linear) momentum invariant.
    // Each model with the integrator `auto` gives it (exact, RADAU5) and with DOP853. The
    // bound is 100 times the tolerance the code works with: RADAU5 controls Hairer's
    // rtol' = 0.1 rtol^(2/3) (2.2e-8 for 1e-10; observed energy drift 3.0e-8).
    for (model, rtol, integrator) in [
        ("linear", 1e-8, "auto"),
        ("paper", 1e-10, "dop853"),
        ("stiffened", 1e-10, "dop853"),
        ("paper", 1e-10, "auto"),
        ("stiffened", 1e-10, "auto"),
    ] {
        let mut s = conservative(
            10.0,
            50.0,
            rtol,
            &format!("model = \"{model}\"\nintegrator = \"{integrator}\""),
        );
        s.elements = 5;
        let r = run(&s);
        let m = &r.summary;
        let model = format!("{model} ({})", m.integrator);
        let rtol = if m.integrator == "radau5" {
            0.1 * rtol.powf(2.0 / 3.0)
        } else {
            rtol
        };
        // Angular momentum: a linear invariant for the linear model (kept to round-off by
        // any Runge–Kutta method), a nonlinear one otherwise.
        assert!(
            m.momentum_drift < 1e-10,
            "{model}: momentum drift {:e}",
            m.momentum_drift
        );
        assert!(
            m.energy_drift < 100.0 * rtol,
            "{model}: energy drift {:e}",
            m.energy_drift
        );
        assert!(m.energy_balance_error < 100.0 * rtol && m.momentum_balance_error < 1e-10);
        // The hub turns freely with the captured momentum.
        assert!(
            m.final_joint_angle.abs() > 0.5,
            "{model}: {}",
            m.final_joint_angle
        );
    }
}

/// Frequency (Hz) of the largest peak of |Σ x_k w_k e^{−iωt_k}| (Hann window), refined
/// by golden-section search around the best grid point.
fn dominant_frequency(t: &[f64], x: &[f64], f_max: f64) -> f64 {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let amp = |f: f64| {
        let (mut re, mut im) = (0.0, 0.0);
        for k in 0..n {
            let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / (n - 1) as f64).cos();
            let ph = 2.0 * std::f64::consts::PI * f * t[k];
            re += w * (x[k] - mean) * ph.cos();
            im -= w * (x[k] - mean) * ph.sin();
        }
        re.hypot(im)
    };
    let span = t[n - 1] - t[0];
    let df = 0.25 / span;
    let mut best = (df, amp(df));
    let mut f = df;
    while f < f_max {
        let a = amp(f);
        if a > best.1 {
            best = (f, a);
        }
        f += df;
    }
    let (mut a, mut b) = (best.0 - df, best.0 + df);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if amp(c) > amp(d) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}

fn modal_beam(s: &Scenario, tip_mass: f64) -> ModalBeam {
    let arm = &s.problem.arm;
    ModalBeam {
        length: arm.length,
        linear_density: arm.linear_density,
        flexural_rigidity: arm.flexural_rigidity(),
        hub_inertia: arm.hub_inertia,
        tip_mass,
    }
}

#[test]
fn held_joint_oscillates_at_the_clamped_mass_frequency() {
    // A static torque no response can overcome holds the joint.
    let s = conservative(
        12.0,
        200.0,
        1e-8,
        "[friction]\ncoulomb_torque = 0.0\nstatic_torque = 1e9",
    );
    let r = run(&s);
    assert!(r.samples.iter().all(|x| x.stuck && x.joint_angle == 0.0));
    let t: Vec<f64> = r.samples.iter().map(|x| x.t).collect();
    let w: Vec<f64> = r.samples.iter().map(|x| x.tip_deflection).collect();
    let f = dominant_frequency(&t, &w, 10.0);
    let exact = natural_frequencies(&modal_beam(&s, 1.05), Root::Locked, 1).unwrap()[0];
    assert!(
        (f / exact - 1.0).abs() < 2e-3,
        "simulated {f} Hz vs clamped–mass {exact} Hz"
    );
}

#[test]
fn free_joint_oscillates_at_the_pinned_hub_frequency() {
    let s = conservative(3.0, 2000.0, 1e-8, "");
    let r = run(&s);
    let t: Vec<f64> = r.samples.iter().map(|x| x.t).collect();
    let w: Vec<f64> = r.samples.iter().map(|x| x.tip_deflection).collect();
    let f = dominant_frequency(&t, &w, 40.0);
    let exact = natural_frequencies(&modal_beam(&s, 1.05), Root::Free, 1).unwrap()[0];
    assert!(
        (f / exact - 1.0).abs() < 2e-3,
        "simulated {f} Hz vs pinned-hub {exact} Hz"
    );
}

fn at_rest_with_torque(torque: f64) -> Scenario {
    // No object, arm at rest: only the motor torque against the friction.
    let text = format!(
        "[arm]\nlength = 0.725\nlinear_density = 0.874\nyoungs_modulus = 6.5e10\narea_moment = 2.67e-10\nhub_inertia = 1.3233e-4\ntip_mass = 0.55\n\
         [object]\nmass = 0.0\nvelocity = [0.0, 0.0]\n[event]\ntype = \"impulse\"\n\
         [simulation]\nduration = 2.0\nsample_rate = 100.0\n\
         [friction]\ncoulomb_torque = 0.08\nstatic_torque = 0.1\nviscous = 0.005\n\
         [control]\ntorque = {torque}\n"
    );
    Scenario::from_toml_str(&text, "test").unwrap()
}

#[test]
fn torque_below_breakaway_keeps_the_joint_exactly_stuck() {
    let r = run(&at_rest_with_torque(0.099));
    for x in &r.samples {
        assert!(
            x.stuck && x.joint_angle == 0.0 && x.joint_rate == 0.0,
            "{x:?}"
        );
        assert!((x.friction_torque + 0.099).abs() < 1e-9);
    }
    assert_eq!(r.summary.stick_slip_switches, 0);
}

#[test]
fn torque_above_breakaway_slips_immediately() {
    // The light hub breaks away at once; the link's inertia then pulls it back into the
    // band and it sticks and slips again in turn (the hub carries 1e-4 of the inertia).
    let r = run(&at_rest_with_torque(0.101));
    assert!(r.samples[1].joint_angle > 0.0, "{:?}", r.samples[1]);
    assert!(r.summary.stick_slip_switches >= 1);
    let slipping: Vec<_> = r.samples.iter().filter(|x| !x.stuck).collect();
    assert!(!slipping.is_empty());
    for x in slipping {
        // Coulomb + viscous friction opposes the motion.
        let sign = if x.friction_torque < 0.0 { 1.0 } else { -1.0 };
        assert!(
            (x.friction_torque + sign * 0.08 + 0.005 * x.joint_rate).abs() < 1e-9,
            "{x:?}"
        );
    }
}

#[test]
fn paper_experiment_slips_decelerates_sticks_and_settles() {
    let s = Scenario::paper();
    let r = run(&s);
    let m = &r.summary;
    let settle = m.settle_time.expect("the joint ends stuck");
    assert!(settle > 0.5 && settle < 9.0, "settle time {settle}");
    // It slipped first, with the joint turning in the direction of the object's push.
    assert!(r.samples.iter().any(|x| !x.stuck && x.joint_rate < -0.1));
    // After sticking the joint angle stays fixed and the tip keeps oscillating, decaying
    // only by Rayleigh damping.
    let after: Vec<_> = r.samples.iter().filter(|x| x.t > settle + 1e-9).collect();
    assert!(
        after
            .iter()
            .all(|x| x.stuck && x.joint_angle.to_bits() == m.final_joint_angle.to_bits())
    );
    let amplitude = |a: f64, b: f64| {
        after
            .iter()
            .filter(|x| x.t >= a && x.t < b)
            .map(|x| x.tip_deflection.abs())
            .fold(0.0, f64::max)
    };
    let (early, late) = (amplitude(settle, settle + 1.5), amplitude(10.0 - 1.5, 10.0));
    assert!(
        late < early && late > 0.2 * early,
        "early {early}, late {late}"
    );
    assert!(
        m.energy_balance_error < 1e-8 && m.momentum_balance_error < 1e-10,
        "{m:?}"
    );
}

#[test]
fn dop853_and_dopri5_agree_on_the_arm_trajectory() {
    let mut s = Scenario::paper();
    s.motion.settings.duration = 2.0;
    s.motion.settings.rtol = 1e-10;
    s.motion.settings.atol = 1e-12;
    s.motion.settings.integrator = flexarm::dynamics::Integrator::Dop853;
    let a = run(&s);
    s.motion.settings.integrator = flexarm::dynamics::Integrator::Dopri5;
    let b = run(&s);
    assert_eq!(a.samples.len(), b.samples.len());
    let peak = a.summary.peak_tip_deflection;
    for (x, y) in a.samples.iter().zip(&b.samples) {
        assert!(
            (x.tip_deflection - y.tip_deflection).abs() < 1e-6 * peak,
            "t = {}",
            x.t
        );
        assert!((x.joint_angle - y.joint_angle).abs() < 1e-7);
    }
    assert!(a.summary.rhs_evaluations > 0 && b.summary.rhs_evaluations > 0);
}

#[test]
fn kane_spin_up_diverges_without_geometric_stiffening_and_not_with_it() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/kane-spin-up.toml");
    let mut s = Scenario::from_path(&path).unwrap();
    assert!(matches!(s.motion.hub, HubMotion::SpinUp { .. }));
    s.motion.settings.model = Model::Stiffened;
    let stiff = run(&s);
    s.motion.settings.model = Model::Paper;
    let paper = run(&s);
    // The first cantilever frequency 3.52·sqrt(EI/ρAl⁴) = 3.80 rad/s is below Ω = 6 rad/s.
    assert!(
        stiff.summary.peak_tip_deflection < 1.0,
        "stiffened {}",
        stiff.summary.peak_tip_deflection
    );
    assert!(
        paper.summary.peak_tip_deflection > 1e3,
        "paper {}",
        paper.summary.peak_tip_deflection
    );
    // The stiffened model settles to a small quasi-static lag after the spin-up.
    let late = stiff
        .samples
        .iter()
        .filter(|x| x.t > 16.0)
        .map(|x| x.tip_deflection.abs())
        .fold(0.0, f64::max);
    assert!(late < 0.1, "late stiffened tip deflection {late}");
    assert!(stiff.summary.energy_balance_error < 1e-8);
}

#[test]
fn projected_initial_state_carries_the_events_momentum_over_exactly() {
    use flexarm::dynamics::InitialState;
    use flexarm::impulse::solve_continuous;
    let mut s = Scenario::paper();
    s.motion.settings.duration = 0.01;
    // Without friction: a stuck joint would first remove the projection's small hub rate.
    s.motion.friction = None;
    let event = solve_continuous(&s.problem).unwrap().outcome;
    s.motion.settings.initial_state = InitialState::Projected;
    let projected = run(&s).summary;
    s.motion.settings.initial_state = InitialState::Continuous;
    let interpolated = run(&s).summary;
    let h = event.angular_momentum_after;
    assert!(
        (projected.initial_angular_momentum - h).abs() < 1e-13 * h.abs(),
        "{} vs {h}",
        projected.initial_angular_momentum
    );
    // The projection minimizes the kinetic-energy error, so it never adds energy; the
    // paper's interpolation gives the tip node's velocity to a whole element of mass.
    assert!(projected.initial_energy <= event.energy_after * (1.0 + 1e-14));
    assert!((interpolated.initial_angular_momentum - h).abs() > 1e-2 * h.abs());
    assert!(interpolated.initial_energy > event.energy_after);
}

/// Progress is reported inside a phase too (a frictionless run is one phase), and never
/// goes back: an integrator's step record carries its start, earlier than samples already
/// emitted. The last report is the duration.
#[test]
fn progress_within_one_phase_never_goes_back() {
    let mut s = Scenario::paper();
    s.motion.friction = None;
    s.motion.settings.duration = 0.5;
    s.motion.settings.integrator = flexarm::dynamics::Integrator::Dop853;
    let mut seen = Vec::new();
    let r = simulate(&s.problem, s.elements, &s.motion, &mut |t| seen.push(t)).unwrap();
    assert!(r.summary.failure.is_none());
    assert_eq!(r.summary.phases, 1);
    assert!(seen.windows(2).all(|w| w[0] <= w[1]), "{seen:?}");
    assert_eq!(seen.last().copied(), Some(0.5));
}
