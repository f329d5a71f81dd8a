//! `model = "geometrically_exact"` through the shared finite-motion driver and the impulse
//! solvers (issue 12): the event on the cable against the FE solution and the
//! conservation laws, the finite motion against `linear` where the regimes join, the
//! Karnopp joint and damping through the driver's balances, and the Kane spin-up against
//! the geometrically exact peer's converged peak.
//!
//! `cargo test -p flexarm --test geometrically_exact --release -- --nocapture` prints the
//! measured numbers.

use flexarm::dynamics::cable::{CableEquations, CableOptions};
use flexarm::dynamics::{Damping, InitialState, Integrator, Model, SimulationRun, simulate};
use flexarm::impulse::{
    Contact, ImpulseProblem, Outcome, RestitutionLaw, Tangential, solve_cable_event, solve_fe,
};
use flexarm::model::Polynomial;
use flexarm::scenario::Scenario;

fn cable(problem: &ImpulseProblem, elements: usize) -> CableEquations {
    CableEquations::new(
        &problem.arm,
        problem.arm.tip_mass,
        elements,
        CableOptions::default(),
    )
    .unwrap()
}

fn close(a: f64, b: f64, scale: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * scale
}

fn assert_outcomes_agree(cable: &Outcome, fe: &Outcome, what: &str) {
    let qc = cable.quantities();
    let qf = fe.quantities();
    let scale = qf.iter().map(|(_, v)| v.abs()).fold(0.0, f64::max);
    for ((name, a), (_, b)) in qc.iter().zip(&qf) {
        assert!(
            close(*a, *b, scale.max(b.abs()), 1e-11),
            "{what}: {name} cable {a:e} vs FE {b:e}"
        );
    }
}

/// At the straight configuration the cable's transverse mass block is the `linear` FE
/// model's and a normal event leaves the axial coordinates at rest: every reported
/// quantity of the event equals the FE solution's, for every contact law.
#[test]
fn event_on_the_straight_cable_equals_the_fe_solution() {
    let elements = 8;
    let mut cases: Vec<(&str, ImpulseProblem)> = vec![("capture", ImpulseProblem::paper())];
    for (name, tangential, e) in [
        ("frictionless e = 1", Tangential::Frictionless, 1.0),
        ("stick e = 0.5", Tangential::Stick, 0.5),
        (
            "coulomb μ = 0.3",
            Tangential::Coulomb {
                friction_coefficient: 0.3,
                law: RestitutionLaw::Energetic,
            },
            0.7,
        ),
    ] {
        let mut p = ImpulseProblem::paper();
        p.event.contact = Contact::Collision {
            restitution: e,
            tangential,
        };
        cases.push((name, p));
    }
    // Impressed impulses with the joint turning: hub, tip and distributed impulses.
    let mut p = ImpulseProblem::paper();
    p.state.joint_rate = 0.7;
    p.state.joint_angle = 0.4;
    p.object.velocity = [0.76 * 0.4f64.sin(), -0.76 * 0.4f64.cos()];
    p.event.impulses.joint = 0.02;
    p.event.impulses.tip = -0.05;
    p.event.impulses.distributed = Polynomial::new(vec![0.1, -0.2]);
    cases.push(("capture with impressed impulses, turning", p));
    for (name, p) in &cases {
        let c = solve_cable_event(p, &cable(p, elements)).unwrap();
        let f = solve_fe(p, elements).unwrap();
        assert_outcomes_agree(&c.outcome, &f.outcome, name);
        assert_eq!(
            c.outcome.impact.is_some(),
            f.outcome.impact.is_some(),
            "{name}"
        );
    }
}

/// At a bent, moving configuration (the oblique-collision scenario's pre-impact state)
/// without impressed impulses: angular momentum about the joint is conserved by every
/// event, kinetic energy by an elastic frictionless collision, and a capture or a
/// collision with restitution dissipates; the contact law holds on the cable's own tip
/// velocity after the event. A normal (frictionless) event is the FE model's to O(w/l).
/// A tangential constraint is not: the cable's tip is mobile along the link (its axial
/// coordinates are free during the impulse, W_tt ≈ 1/(ρAl + m_e)), where the
/// inextensible FE model's tip moves tangentially only through the hub (W_tt = q6²(M⁻¹)₀₀),
/// so the FE stick spins the light hub backwards (q̇1⁺ = −0.136 rad/s) and the cable's
/// leaves it turning (q̇1⁺ ≈ 0.400 rad/s).
#[test]
fn event_on_a_bent_cable_conserves_momentum_and_energy() {
    let s = Scenario::from_path(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/oblique-collision.toml"
    )))
    .unwrap();
    let elements = 10;
    for (name, contact) in [
        (
            "frictionless e = 1",
            Contact::Collision {
                restitution: 1.0,
                tangential: Tangential::Frictionless,
            },
        ),
        (
            "stick e = 0.6",
            Contact::Collision {
                restitution: 0.6,
                tangential: Tangential::Stick,
            },
        ),
        ("capture", Contact::Capture),
    ] {
        let mut p = s.problem.clone();
        p.event.contact = contact;
        let eq = cable(&p, elements);
        let sol = solve_cable_event(&p, &eq).unwrap();
        let c = sol.outcome.clone();
        let f = solve_fe(&p, elements).unwrap().outcome;
        // The contact law on the cable's tip: (t, n) = hub frame, g = v_ob − v_tip.
        let n = eq.dofs();
        let (sn, cs) = p.state.joint_angle.sin_cos();
        let g = |vo: [f64; 2], vt: [f64; 2]| {
            let d = [vo[0] - vt[0], vo[1] - vt[1]];
            [cs * d[0] + sn * d[1], -sn * d[0] + cs * d[1]]
        };
        let (_, before) = eq
            .state_from_linear(
                &{
                    let mesh = flexarm::beam::Mesh::new(p.arm.length, elements);
                    let mut q = mesh.interpolate(&p.state.deflection);
                    q[0] = p.state.joint_angle;
                    q
                },
                &{
                    let mesh = flexarm::beam::Mesh::new(p.arm.length, elements);
                    let mut v = mesh.interpolate(&p.state.deflection_rate);
                    v[0] = p.state.joint_rate;
                    v
                },
            )
            .unwrap();
        let g_m = g(p.object.velocity, [before[n - 4], before[n - 3]]);
        let v = &sol.velocities;
        let g_p = g(c.object_velocity, [v[n - 4], v[n - 3]]);
        let scale = g_m[1].abs();
        match contact {
            Contact::Capture => {
                assert!(
                    g_p[0].abs() < 1e-12 * scale && g_p[1].abs() < 1e-12 * scale,
                    "{g_p:?}"
                )
            }
            Contact::Collision {
                restitution,
                tangential,
            } => {
                assert!(
                    close(g_p[1], -restitution * g_m[1], scale, 1e-12),
                    "{name}: {g_p:?}"
                );
                if tangential == Tangential::Stick {
                    assert!(g_p[0].abs() < 1e-12 * scale, "{name}: {g_p:?}");
                }
            }
            Contact::Free => unreachable!(),
        }
        let h = c.angular_momentum_before.abs();
        assert!(
            close(
                c.angular_momentum_after,
                c.angular_momentum_before,
                h,
                1e-13
            ),
            "{name}: L {} → {}",
            c.angular_momentum_before,
            c.angular_momentum_after
        );
        let de = (c.energy_after - c.energy_before) / c.energy_before;
        if name.starts_with("frictionless") {
            assert!(de.abs() < 1e-13, "{name}: ΔE/E = {de:e}");
        } else {
            assert!(de < 0.0, "{name}: ΔE/E = {de:e}");
        }
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        eprintln!(
            "{name}: cable q̇1⁺ {:.6} vs FE {:.6} ({:.2e}), q̇6⁺ {:.6} vs {:.6}, ΔE/E {de:.4}",
            c.joint_rate,
            f.joint_rate,
            rel(c.joint_rate, f.joint_rate),
            c.tip_rate,
            f.tip_rate
        );
        if name.starts_with("frictionless") {
            // A normal event: the FE model's to within w/l ≈ 0.006 here.
            assert!(rel(c.joint_rate, f.joint_rate) < 1e-4, "{name}");
            assert!(rel(c.tip_rate, f.tip_rate) < 1e-2, "{name}");
        }
    }
}

fn paper(speed: f64, duration: f64) -> Scenario {
    let mut s = Scenario::paper();
    s.problem.object.velocity = [0.0, -speed];
    s.motion.settings.duration = duration;
    s
}

fn run(s: &Scenario, model: Model) -> SimulationRun {
    let mut m = s.motion;
    m.settings.model = model;
    let r = simulate(&s.problem, s.elements, &m, &mut |_| {}).unwrap();
    assert!(r.summary.failure.is_none(), "{:?}", r.summary.failure);
    r
}

/// Largest |Δ| of a sampled quantity between two runs, relative to the second's peak.
fn max_diff(a: &SimulationRun, b: &SimulationRun, f: fn(&flexarm::dynamics::Sample) -> f64) -> f64 {
    assert_eq!(a.samples.len(), b.samples.len());
    let peak = b.samples.iter().map(|s| f(s).abs()).fold(0.0, f64::max);
    a.samples
        .iter()
        .zip(&b.samples)
        .map(|(x, y)| (f(x) - f(y)).abs())
        .fold(0.0, f64::max)
        / peak
}

/// At small amplitude (0.1 m/s, w_max/l ≈ 0.002) the cable and `linear` agree to 0.05 %
/// (the bound) over the first second, no friction, from the same event (the FE
/// solution on the cable and on `linear`), with the same stiffness-proportional damping
/// (the cable's strain-rate damping is β K at the straight configuration; without it
/// RADAU5 resolves every undamped FE mode the capture excites: 3e5 steps).
#[test]
fn slow_capture_joins_linear() {
    let mut s = paper(0.1, 1.0);
    s.motion.friction = None;
    s.motion.damping = Some(Damping {
        mass_coefficient: 0.0,
        stiffness_coefficient: 2e-5,
    });
    s.motion.settings.initial_state = InitialState::FiniteElement;
    s.motion.settings.rtol = 1e-7;
    let lin = run(&s, Model::Linear);
    let ge = run(&s, Model::GeometricallyExact);
    let d = max_diff(&ge, &lin, |s| s.tip_deflection);
    let e = ge.summary.energy_balance_error;
    eprintln!(
        "0.1 m/s, 1 s: max |Δw|/peak = {:.4} %; cable radau5 {} steps, {} Jacobians, {:.3} s; energy balance {e:.2e}, momentum {:.2e}",
        100.0 * d,
        ge.summary.accepted_steps,
        ge.summary.jacobian_evaluations,
        ge.summary.wall_time_s,
        ge.summary.momentum_balance_error
    );
    assert!(d < 5e-4, "{:.4} %", 100.0 * d);
    let q1 = lin.summary.initial_joint_rate;
    assert!(close(ge.summary.initial_joint_rate, q1, q1.abs(), 1e-12));
    assert!(e < 1e-6 && ge.summary.momentum_balance_error < 1e-8);
}

/// The paper's run (friction, strain-rate damping) on the cable through the driver: the
/// Karnopp state machine switches as on `linear` (the same number of switches in 1 s, the
/// same angle to 1e-4 rad), and the energy and momentum balances — which book the
/// friction work, the damping loss and the stick-reset impulses — close to the
/// integrator's tolerance.
#[test]
fn karnopp_joint_and_damping_on_the_cable() {
    let mut s = paper(0.76, 1.0);
    s.motion.damping = Some(Damping {
        mass_coefficient: 0.0,
        stiffness_coefficient: 2e-5,
    });
    let lin = run(&s, Model::Linear);
    let ge = run(&s, Model::GeometricallyExact);
    let (g, l) = (&ge.summary, &lin.summary);
    eprintln!(
        "paper 1 s: switches {} vs {}, resets {} vs {}, final angle {:.6} vs {:.6}; balances E {:.2e} H {:.2e}; {} steps {} Jacobians {:.3} s",
        g.stick_slip_switches,
        l.stick_slip_switches,
        g.stick_resets,
        l.stick_resets,
        g.final_joint_angle,
        l.final_joint_angle,
        g.energy_balance_error,
        g.momentum_balance_error,
        g.accepted_steps,
        g.jacobian_evaluations,
        g.wall_time_s
    );
    assert_eq!(g.stick_slip_switches, l.stick_slip_switches);
    assert!((g.final_joint_angle - l.final_joint_angle).abs() < 1e-4);
    assert!(
        g.energy_balance_error < 1e-6,
        "{:e}",
        g.energy_balance_error
    );
    assert!(
        g.momentum_balance_error < 1e-8,
        "{:e}",
        g.momentum_balance_error
    );
    // The difference at the paper's speed is the geometric nonlinearity, O((w/l)²)…O(w/l).
    let d = max_diff(&ge, &lin, |s| s.tip_deflection);
    assert!(d > 1e-5 && d < 0.02, "{d:e}");
}

/// The Kane–Ryan–Banerjee spin-up through the driver (prescribed hub): the peak tip
/// deflection against the geometrically exact peer's converged 0.573787 m (Exudyn ANCF,
/// `tools/reference`), at N = 10 and N = 20.
#[test]
fn kane_spin_up_matches_the_peer() {
    let mut s = Scenario::from_path(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/kane-spin-up.toml"
    )))
    .unwrap();
    s.motion.settings.integrator = Integrator::Radau5;
    // (Measured: N = 10 −0.0085 %, N = 20 −0.0048 %; the peer's N = 20 is its converged
    // value. The issue asks for 0.02 % at N = 20.)
    let elements = 20;
    s.elements = elements;
    let r = run(&s, Model::GeometricallyExact);
    let peak = r.summary.peak_tip_deflection;
    let rel = peak / 0.573787 - 1.0;
    eprintln!(
        "Kane N = {elements}: peak {peak:.6} m ({:+.4} %), {} steps, {:.3} s",
        100.0 * rel,
        r.summary.accepted_steps,
        r.summary.wall_time_s
    );
    assert!(rel.abs() < 2e-4, "N = {elements}: {:+.4} %", 100.0 * rel);
    assert!(r.summary.warnings.is_empty(), "{:?}", r.summary.warnings);
}

/// `stiffened` above about 1.4 m/s: its hub inertia term collapses on the motion and its
/// mass matrix becomes singular. The run stops with that cause named (not "step size too
/// small") and a warning; the geometrically exact link runs through the same capture.
#[test]
fn stiffened_names_its_collapse_and_the_exact_link_runs_through() {
    let mut s = paper(3.0, 0.02);
    s.motion.damping = Some(Damping {
        mass_coefficient: 0.0,
        stiffness_coefficient: 2e-5,
    });
    let mut m = s.motion;
    m.settings.model = Model::Stiffened;
    let r = simulate(&s.problem, s.elements, &m, &mut |_| {}).unwrap();
    let f = r.summary.failure.as_ref().expect("stiffened stops");
    assert!(
        f.reason.contains("hub inertia term") && f.reason.contains("geometrically_exact"),
        "{}",
        f.reason
    );
    assert!(f.time < 0.01, "{}", f.time);
    assert!(
        r.summary
            .warnings
            .iter()
            .any(|w| w.contains("hub inertia term")),
        "{:?}",
        r.summary.warnings
    );
    let ge = run(&s, Model::GeometricallyExact);
    assert!(
        ge.summary.peak_tip_deflection > 0.02,
        "{}",
        ge.summary.peak_tip_deflection
    );
    assert!(ge.summary.energy_balance_error < 1e-6);
}

/// The peer's capture record at `speed` m/s (`tests/data/exudyn`, `tools/reference`):
/// (t, w of the reference run with flexarm's `continuous` initial state, 10 elements).
fn peer_capture(speed: f64) -> Vec<(f64, f64)> {
    let path = format!(
        "{}/tests/data/exudyn/capture_v{speed}.csv",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|h| *h == "w_n10_continuous")
        .unwrap();
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[0], v[col])
        })
        .collect()
}

/// The undamped capture of the peer's table (no friction, no damping, `continuous`
/// initial state, 10 elements) over `duration` s.
fn peer_scenario(speed: f64, duration: f64) -> Scenario {
    let mut s = paper(speed, duration);
    s.motion.friction = None;
    s.motion.damping = None;
    s.motion.settings.initial_state = InitialState::Continuous;
    s.motion.settings.rtol = 1e-7;
    s.elements = 10;
    s
}

/// Largest |Δw| of a run against the peer's record over the run's samples, relative to
/// the peer's peak over the same span.
fn against_peer(r: &SimulationRun, peer: &[(f64, f64)]) -> f64 {
    let end = r.samples.last().map_or(0.0, |s| s.t);
    let peak = peer
        .iter()
        .filter(|(t, _)| *t <= end + 1e-9)
        .map(|(_, w)| w.abs())
        .fold(0.0, f64::max);
    let mut diff = 0.0f64;
    for s in &r.samples {
        let k = (s.t * 500.0).round() as usize;
        if let Some(&(t, w)) = peer.get(k) {
            assert!((t - s.t).abs() < 1e-9);
            diff = diff.max((s.tip_deflection - w).abs());
        }
    }
    diff / peak
}

/// The first 0.1 s of the paper's capture (0.76 m/s) against the peer: within 0.5 % of
/// its peak (the peer's own step error is ≈ 0.2 % of the peak over 1 s, its h/2h
/// difference 0.65 %). The whole speed scan is `peer_speed_scan` (ignored: minutes).
#[test]
fn paper_capture_matches_the_peer() {
    let s = peer_scenario(0.76, 0.1);
    let r = run(&s, Model::GeometricallyExact);
    let d = against_peer(&r, &peer_capture(0.76));
    eprintln!(
        "0.76 m/s, 0.1 s: max |Δw| to the peer {:.3} % of its peak; E balance {:.2e}, H {:.2e}",
        100.0 * d,
        r.summary.energy_balance_error,
        r.summary.momentum_balance_error
    );
    assert!(d < 5e-3, "{:.3} %", 100.0 * d);
    assert!(
        r.summary.energy_drift < 1e-5,
        "{:e}",
        r.summary.energy_drift
    );
    assert!(
        r.summary.momentum_drift < 1e-9,
        "{:e}",
        r.summary.momentum_drift
    );
}

/// The speed scan of the table, measured: each model against the peer and against
/// `geometrically_exact` (max |Δw| over 1 s in % of the reference's peak), undamped.
/// `cargo test --release -p flexarm --test geometrically_exact -- --ignored --nocapture`.
#[test]
#[ignore = "measurement: several minutes (undamped RADAU5 runs resolve every FE mode)"]
fn peer_speed_scan() {
    eprintln!(
        "| speed m/s | w_max/l | geometrically_exact vs peer | linear vs GE | stiffened vs GE | paper vs GE | GE steps, wall s, E drift, H drift |"
    );
    for speed in [0.1, 0.76, 1.5, 3.0, 10.0] {
        let s = peer_scenario(speed, 1.0);
        let peer = peer_capture(speed);
        let ge = run(&s, Model::GeometricallyExact);
        let vs_peer = against_peer(&ge, &peer);
        let ge_peak = ge
            .samples
            .iter()
            .map(|x| x.tip_deflection.abs())
            .fold(0.0, f64::max);
        let mut cells = Vec::new();
        for model in [Model::Linear, Model::Stiffened, Model::Paper] {
            let mut m = s.motion;
            m.settings.model = model;
            let r = simulate(&s.problem, s.elements, &m, &mut |_| {}).unwrap();
            let d = r
                .samples
                .iter()
                .zip(&ge.samples)
                .map(|(a, b)| (a.tip_deflection - b.tip_deflection).abs())
                .fold(0.0, f64::max)
                / ge_peak;
            cells.push(match &r.summary.failure {
                None => format!("{:.2} %", 100.0 * d),
                Some(f) => format!("stops at {:.1} ms", 1e3 * f.time),
            });
        }
        eprintln!(
            "| {speed} | {:.3} | {:.3} % | {} | {} | {} | {} steps, {:.1} s, {:.1e}, {:.1e} |",
            ge_peak / s.problem.arm.length,
            100.0 * vs_peer,
            cells[0],
            cells[1],
            cells[2],
            ge.summary.accepted_steps,
            ge.summary.wall_time_s,
            ge.summary.energy_drift,
            ge.summary.momentum_drift
        );
    }
}
