//! Walls (`[[stop]] kind = "wall"`, issue 10): the rigid-link closed form of an
//! accumulating impact series and its persistent contact, energy across elastic impacts,
//! flexible strikes that end held or separated for every FE model, and the input errors.

mod common;

use common::{run, scenario};
use flexarm::dynamics::stops::ImpactRegime;
use flexarm::dynamics::walls::DEFAULT_REST_SPEED;
use flexarm::dynamics::{ArmEquations, Model, simulate};
use flexarm::scenario::Scenario;

const LENGTH: f64 = 0.725;
const TIP_MASS: f64 = 1.0;
const HUB: f64 = 1e-3;
const TORQUE: f64 = 1.0;
/// The wall y = D ahead of the link (normal (0, −1)), m.
const D: f64 = 0.01;

/// A nearly rigid arm: a 1 kg end effector on a light (ρA = 1e-6 kg/m), very stiff
/// (EI ×1e6 the paper's) link with a 1e-3 kg m² hub, at rest, driven by τ = 1 N m towards
/// the wall y = 0.01 m (e = 0.5, frictionless).
fn rigid(extra: &str) -> String {
    format!(
        r#"
[arm]
length = {LENGTH}
linear_density = 1e-6
youngs_modulus = 6.5e16
area_moment = 2.67e-10
hub_inertia = {HUB}
tip_mass = {TIP_MASS}

[object]
mass = 0.0
velocity = [0.0, 0.0]

[event]
type = "impulse"

[discretization]
elements = 1

[simulation]
duration = 0.6
integrator = "radau5"
rtol = 1e-10
atol = 1e-12

[control]
torque = {TORQUE}

[damping]
stiffness_coefficient = 1e-6

[[stop]]
kind = "wall"
point = [0.0, {D}]
normal = [0.0, -1.0]
restitution = 0.5
{extra}
"#
    )
}

#[test]
fn rigid_link_impacts_follow_the_geometric_series_and_end_held_at_its_limit() {
    let e = 0.5;
    let r = run(&rigid(""));
    let s = &r.summary;
    assert!(s.failure.is_none(), "{:?}", s.failure);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let arm = scenario(&rigid("")).problem.arm;
    let j = arm.rigid_inertia();
    // First contact, the rigid closed form: θ(t) = ½(τ/J)t² reaches asin(D/l). (The
    // link's lag under the torque, F l³/(3EI) ≈ 1e-8 m, shifts it by ~1e-8 s.)
    let t1 = (2.0 * (D / LENGTH).asin() * j / TORQUE).sqrt();
    let times: Vec<f64> = s.impacts.iter().map(|i| i.time).collect();
    assert!((times[0] - t1).abs() < 1e-7, "{} vs {t1}", times[0]);
    // A tip impulse moves the end effector (and the link's tip node) impulsively, not the
    // hub: the arm's rebound is e' = (1 + e) a1²/(J W_nn) − 1, with W_nn the tip's normal
    // mobility and a1 = (r × n)_z (module docs of `dynamics::walls`). Here W_nn from the
    // FE mass matrix at the contact (straight link); and the tip-mass-only closed form
    // e' ≈ e − (1 + e)(J_r + J_l)/J to the link's mass coupling.
    let mut eq = ArmEquations::new(&arm, arm.tip_mass, 1, Model::Linear, None).unwrap();
    let theta = (D / LENGTH).asin();
    let (st, ct) = theta.sin_cos();
    let q = [theta, 0.0, 0.0];
    let normal_rot = [-st, -ct]; // n = (0, −1) along (e∥, e⊥)
    let mut dv = [0.0; 3];
    eq.tip_force_response(&q, normal_rot, false, &mut dv);
    let a1 = -LENGTH * ct;
    let w_nn = a1 * dv[0] + normal_rot[1] * dv[eq.mesh().tip()];
    let e_arm = (1.0 + e) * a1 * a1 / (j * w_nn) - 1.0;
    let e_closed = e - (1.0 + e) * (HUB + arm.link_inertia()) / j;
    assert!((e_arm - e_closed).abs() < 1e-6, "{e_arm} vs {e_closed}");
    // The series: intervals and impulses shrink by e' (the centripetal term ω² l sin θ
    // perturbs the first ones by 4e-4, decaying as e'^2k; the residual vibration of the
    // link the late ones). Measured: 0.497151403 from the third impact on, e' =
    // 0.4971514.
    for k in 2..8 {
        let ratio = (times[k] - times[k - 1]) / (times[k - 1] - times[k - 2]);
        assert!(
            (ratio - e_arm).abs() < 2e-8,
            "interval ratio {k}: {ratio} vs {e_arm}"
        );
        let impulse = s.impacts[k].normal_impulse / s.impacts[k - 1].normal_impulse;
        assert!(
            (impulse - e_arm).abs() < 2e-8,
            "impulse ratio {k}: {impulse}"
        );
    }
    // Held at the end, just before the series' limit t∞ = t_k + Δ_k e'/(1 − e'): the
    // plastic impact comes when the rebound would be below rest_speed, and the rigid
    // series from there lasts 2 v/(a (1 − e')) with the tip's normal deceleration
    // a = |a1| τ/J.
    let last = s.impacts.last().unwrap();
    assert_eq!(last.regime, ImpactRegime::Held);
    assert!(
        s.impacts[..s.impacts.len() - 1]
            .iter()
            .all(|i| i.regime != ImpactRegime::Held)
    );
    let k = 7;
    let t_inf = times[k] + (times[k] - times[k - 1]) * e_arm / (1.0 - e_arm);
    let held = s.tip_held_from.expect("held at the end");
    assert_eq!(held.to_bits(), last.time.to_bits());
    let a = a1.abs() * TORQUE / j;
    let bound = 2.0 * DEFAULT_REST_SPEED / (a * (1.0 - e_arm));
    assert!(
        held < t_inf && t_inf - held < bound,
        "held at {held}, t∞ = {t_inf}, bound {bound}"
    );
    // Held, the wall carries the torque: its moment λ a1 = −τ (the stop_torque column),
    // the hub at rest.
    let tail: Vec<_> = r.samples.iter().filter(|p| p.t > held + 0.01).collect();
    assert!(!tail.is_empty());
    for p in tail {
        assert!((p.stop_torque + TORQUE).abs() < 1e-6, "{}", p.stop_torque);
        assert!(p.joint_rate.abs() < 1e-6);
    }
    assert!(s.energy_balance_error < 1e-8 && s.momentum_balance_error < 1e-12);
}

/// The paper's link and end effector on a 0.5 kg m² rotor turning at 1.0483 rad/s (the
/// tip at 0.76 m/s) towards the wall y = 0.01 m, with the paper's assumed damping
/// (`scenarios/wall-strike.toml`).
fn strike(model: &str, integrator: &str, wall: &str) -> String {
    format!(
        r#"
{arm}
[simulation]
duration = 0.4
model = "{model}"
integrator = "{integrator}"
rtol = 1e-10
atol = 1e-12

[damping]
mass_coefficient = 0.2
stiffness_coefficient = 2e-5

[[stop]]
kind = "wall"
point = [0.0, 0.01]
normal = [0.0, -1.0]
{wall}
"#,
        arm = common::impulse_rotor(0.5, "1.0482758620689655")
    )
}

#[test]
fn elastic_frictionless_impacts_conserve_energy_and_the_balances_close() {
    // Undamped, e = 1, μ = 0: each impact conserves the energy, and the balances close.
    let text = strike("linear", "dop853", "restitution = 1.0").replace(
        "[damping]\nmass_coefficient = 0.2\nstiffness_coefficient = 2e-5\n",
        "",
    );
    let r = run(&text);
    let s = &r.summary;
    assert!(s.failure.is_none(), "{:?}", s.failure);
    assert!(s.impacts.len() >= 3, "{} impacts", s.impacts.len());
    for i in &s.impacts {
        assert!(
            i.energy_lost.abs() < 1e-13 * s.initial_energy,
            "{} J at {}",
            i.energy_lost,
            i.time
        );
    }
    assert!(s.energy_balance_error < 1e-9, "{}", s.energy_balance_error);
    assert!(
        s.momentum_balance_error < 1e-12,
        "{}",
        s.momentum_balance_error
    );
}

#[test]
fn flexible_strikes_end_held_or_separated_for_every_fe_model() {
    for (model, integrator) in [
        ("linear", "dop853"),
        ("linear", "radau5"),
        ("paper", "dop853"),
        ("stiffened", "radau5"),
    ] {
        let r = run(&strike(
            model,
            integrator,
            "restitution = 0.5\nfriction_coefficient = 0.3",
        ));
        let s = &r.summary;
        assert!(s.failure.is_none(), "{model} {integrator}: {:?}", s.failure);
        assert!(
            s.warnings.is_empty(),
            "{model} {integrator}: {:?}",
            s.warnings
        );
        // Trains of sub-impacts, each ending held (persistent contact), released by the
        // link's swing; the energetic law never gains energy.
        let held = s
            .impacts
            .iter()
            .filter(|i| i.regime == ImpactRegime::Held)
            .count();
        assert!(
            s.impacts.len() > 10 && held >= 1,
            "{model}: {:?}",
            s.impacts.len()
        );
        for i in &s.impacts {
            assert!(i.energy_lost >= -1e-12 * s.initial_energy, "{model}: {i:?}");
            assert!(i.normal_impulse >= 0.0);
            assert_eq!(i.partner, "wall");
        }
        // The gap is never negative beyond the located impacts' rounding.
        let wall_gap = |p: &flexarm::dynamics::Sample| {
            let (sn, cs) = p.joint_angle.sin_cos();
            0.01 - (0.725 * sn + p.tip_deflection * cs)
        };
        let deepest = r.samples.iter().map(wall_gap).fold(f64::INFINITY, f64::min);
        assert!(deepest > -1e-9, "{model}: {deepest}");
        let tol = if integrator == "radau5" { 1e-6 } else { 1e-9 };
        assert!(
            s.energy_balance_error < tol,
            "{model}: {}",
            s.energy_balance_error
        );
        assert!(
            s.momentum_balance_error < 1e-9,
            "{model}: {}",
            s.momentum_balance_error
        );
        let last = r.samples.last().unwrap();
        assert_eq!(last.impacts, s.impacts.len());
    }
}

#[test]
fn bad_walls_are_refused_by_key() {
    let base = strike("linear", "dop853", "restitution = 0.5");
    let cases = [
        (
            base.replace(
                "restitution = 0.5",
                "restitution = 0.5\nfriction_coefficient = -0.1",
            ),
            "stop[0].friction_coefficient",
        ),
        (
            base.replace("normal = [0.0, -1.0]", "normal = [0.0, 0.0]"),
            "stop[0].normal",
        ),
        // Through the joint: the origin on the wrong side.
        (
            base.replace("point = [0.0, 0.01]", "point = [0.0, -0.01]"),
            "stop[0].point",
        ),
        // The tip beyond the wall at the start (the link crossed by it).
        (
            base.replace("normal = [0.0, -1.0]", "normal = [-1.0, 0.0]")
                .replace("point = [0.0, 0.01]", "point = [0.5, 0.0]"),
            "stop[0].point",
        ),
        // The exact propagator serves walls for `linear` only.
        (
            base.replace("integrator = \"dop853\"", "integrator = \"exact\"")
                .replace("model = \"linear\"", "model = \"paper\""),
            "simulation.integrator",
        ),
        (
            base.replace("model = \"linear\"", "model = \"geometrically_exact\""),
            "stop[0].kind",
        ),
        (
            base.replace("restitution = 0.5", "restitution = 0.5\nrest_speed = 0.0"),
            "stop[0].rest_speed",
        ),
        (
            base.replace("restitution = 0.5", "restitution = 1.5"),
            "stop[0].restitution",
        ),
        (
            base.replace(
                "restitution = 0.5",
                "restitution = 0.5\nrestitution_law = \"hertz\"",
            ),
            "stop[0].restitution_law",
        ),
    ];
    for (text, key) in cases {
        let err = Scenario::from_toml_str(&text, "test.toml").expect_err(key);
        let msg = err.to_string();
        assert!(msg.contains(key), "{key}: {msg}");
        assert!(msg.contains("test.toml"), "{msg}");
    }
}

#[test]
fn a_tip_starting_on_the_wall_strikes_it_at_once() {
    // The tip on a tilted wall at t = 0, moving into it: the first impact at t = 0.
    let text = strike("linear", "dop853", "restitution = 0.5")
        .replace("point = [0.0, 0.01]", "point = [0.725, 0.0]")
        .replace("normal = [0.0, -1.0]", "normal = [-0.1, -1.0]");
    let r = run(&text);
    let s = &r.summary;
    assert!(s.failure.is_none(), "{:?}", s.failure);
    assert!(s.impacts[0].time.abs() < 1e-300);
    // The rebound reverses the normal rate: the tip moves away at first.
    assert!(r.samples[1].tip_deflection < 0.0 || r.samples[1].joint_rate < 0.0);
}

#[test]
fn a_fixed_object_struck_by_the_tip_becomes_a_wall_for_the_finite_motion() {
    // The rotor-driven arm strikes a fixed object at t = 0 (the event, e = 0.5); the
    // object is then a wall at the tip (normal −e⊥), so the link's vibration and the
    // rotor bring the tip back onto it in later impacts instead of through it.
    let text = strike("linear", "auto", "restitution = 0.5")
        .replace(
            "[object]\nmass = 0.0\nvelocity = [0.0, 0.0]",
            "[object]\nfixed = true",
        )
        .replace(
            "[event]\ntype = \"impulse\"",
            "[event]\ntype = \"collision\"\nrestitution = 0.5",
        );
    let text = text[..text.find("[[stop]]").unwrap()].to_string();
    let s = scenario(&text);
    let wall = s.motion.wall.expect("the fixed object is a wall");
    assert!((wall.point[0] - 0.725).abs() < 1e-15 && wall.point[1].abs() < 1e-15);
    assert!(wall.normal[0].abs() < 1e-15 && (wall.normal[1] + 1.0).abs() < 1e-15);
    let r = simulate(&s.problem, s.elements, &s.motion, &mut |_| {}).unwrap();
    let summary = &r.summary;
    // (`auto` takes the exact propagator for `linear`, its held phases on RADAU5.)
    assert_eq!(summary.integrator, "exact");
    assert!(summary.failure.is_none(), "{:?}", summary.failure);
    assert!(!summary.impacts.is_empty());
    assert!(
        summary
            .impacts
            .iter()
            .all(|i| i.partner == "wall" && i.time > 0.0)
    );
    let deepest = r
        .samples
        .iter()
        .map(|p| {
            let (sn, cs) = p.joint_angle.sin_cos();
            -(0.725 * sn + p.tip_deflection * cs)
        })
        .fold(f64::INFINITY, f64::min);
    assert!(deepest > -1e-9, "{deepest}");
    // With its own wall as well: refused (one wall per scenario); exact: served.
    let both = format!(
        "{text}\n[[stop]]\nkind = \"wall\"\npoint = [0.0, -0.5]\nnormal = [0.0, 1.0]\nrestitution = 0.5\n"
    );
    let err = Scenario::from_toml_str(&both, "t.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("stop.kind") && err.contains("fixed"), "{err}");
    let exact = text.replace("integrator = \"auto\"", "integrator = \"exact\"");
    let s = Scenario::from_toml_str(&exact, "t.toml").expect("exact serves the wall");
    assert_eq!(
        s.motion.propagation(),
        Ok(flexarm::dynamics::Propagation::Exact)
    );
    let paper = exact.replace("model = \"linear\"", "model = \"paper\"");
    let err = Scenario::from_toml_str(&paper, "t.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("simulation.integrator"), "{err}");
}
