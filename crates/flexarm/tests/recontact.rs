//! Re-contact with the free object after a collision (issue 10, part 3;
//! `dynamics::recontact`): a nearly rigid arm catching the object again at the rigid
//! closed form's time, its impacts shrinking by the effective restitution's geometric
//! series to a held contact at the series' limit; elastic re-contacts conserving energy
//! and the angular momentum of arm and object; the same impact train from two
//! integrators; an object passing beside the face; the input errors.

mod common;

use common::{run, scenario};
use flexarm::dynamics::stops::ImpactRegime;
use flexarm::dynamics::walls::DEFAULT_REST_SPEED;
use flexarm::dynamics::{ArmEquations, Model};
use flexarm::scenario::Scenario;

const LENGTH: f64 = 0.725;
const TIP_MASS: f64 = 1.0;
const HUB: f64 = 1e-3;
const TORQUE: f64 = 1.0;
const OBJECT: f64 = 0.5;
const RATE: f64 = 0.2;

/// A nearly rigid arm (as in `tests/walls.rs`: a 1 kg end effector on a light, very stiff
/// link, a 1e-3 kg m² hub) turning at 0.2 rad/s strikes a 0.5 kg object at rest (e = 0.5,
/// frictionless) and is then driven by τ = 1 N m after it: the object outruns the tip
/// at first, the tip catches it again.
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
face_half_width = 0.05

[object]
mass = {OBJECT}
velocity = [0.0, 0.0]

[pre_impact]
joint_rate = {RATE}

[event]
type = "collision"
restitution = 0.5

[discretization]
elements = 1

[simulation]
duration = 0.3
integrator = "radau5"
initial_state = "finite_element"
rtol = 1e-10
atol = 1e-12

[control]
torque = {TORQUE}

[damping]
stiffness_coefficient = 1e-6
{extra}
"#
    )
}

/// The first root t > 0 of f by bisection on a bracket found by stepping `dt`.
fn first_root(f: impl Fn(f64) -> f64, dt: f64) -> f64 {
    let mut a = dt;
    while f(a + dt) * f(a) > 0.0 {
        a += dt;
        assert!(a < 10.0, "no root");
    }
    let mut b = a + dt;
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if f(a) * f(m) <= 0.0 {
            b = m;
        } else {
            a = m;
        }
    }
    0.5 * (a + b)
}

#[test]
fn a_rigid_arm_catches_the_object_at_the_closed_form_time_and_ends_pushing_it() {
    let e = 0.5;
    let r = run(&rigid(""));
    let s = &r.summary;
    assert!(s.failure.is_none(), "{:?}", s.failure);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    assert!(s.impacts.iter().all(|i| i.partner == "object"));
    let arm = scenario(&rigid("")).problem.arm;
    let j = arm.rigid_inertia();
    // After the event the object flies along e⊥(0) = ŷ from the tip (l, 0) at v_o (read
    // off two samples: its flight is straight); the arm's rigid motion carries the
    // angular momentum left to it, ω̄ = (H − m l v_o)/J, accelerated by τ/J.
    let (p0, p1) = (&r.samples[0], &r.samples[1]);
    let vo = (p1.object_position[1] - p0.object_position[1]) / (p1.t - p0.t);
    assert!(p1.object_position[0] == LENGTH && vo > 0.0);
    let omega = (s.initial_angular_momentum - OBJECT * LENGTH * vo) / j;
    let alpha = TORQUE / j;
    // The object's gap to the face of the rigid arm, e⊥(q1)·(c − r) with c = (l, v_o t),
    // r = l e∥(q1): zero again at the re-contact.
    let gap = |t: f64| {
        let q1 = omega * t + 0.5 * alpha * t * t;
        vo * t * q1.cos() - LENGTH * q1.sin()
    };
    // (Measured: 2.3e-10 s apart; the link's lag under the torque is ~1e-8 m.)
    let t1 = first_root(gap, 1e-4);
    let times: Vec<f64> = s.impacts.iter().map(|i| i.time).collect();
    assert!(
        (times[0] - t1).abs() < 1e-8,
        "re-contact at {} vs the closed form {t1}",
        times[0]
    );
    // The series: the contact point's normal acceleration a = (l + s)τ/J against the
    // object in free flight, each impact with the effective restitution e' = (1 + e)
    // (a1²/J + 1/m)/W_nn − 1 (the impulse moves the end effector impulsively, the rigid
    // motion carries it on; `tests/walls.rs` for the wall, 1/m = 0), W_nn the FE
    // mobility of arm and object at the contact.
    // The face's offset s of the contact moves (the object flies straight, the face
    // turns), and the hub's share s²/J_h of the mobility matters (J_h is light): e' is
    // taken at each impact's offset, from the sample just before it.
    let mut eq = ArmEquations::new(&arm, arm.tip_mass, 1, Model::Linear, None).unwrap();
    let restitution_at = |eq: &mut ArmEquations, t: f64| {
        let p = &r.samples[r.samples.partition_point(|p| p.t < t) - 1];
        let (sn, cs) = p.joint_angle.sin_cos();
        let c = p.object_position;
        let offset = cs * (c[0] - LENGTH * cs) + sn * (c[1] - LENGTH * sn);
        let q = [p.joint_angle, 0.0, 0.0];
        let mut dv = [0.0; 3];
        eq.contact_force_response(&q, [0.0, 1.0], offset, false, &mut dv);
        let a1 = LENGTH + offset;
        let w_nn = a1 * dv[0] + dv[eq.mesh().tip()] + 1.0 / OBJECT;
        (1.0 + e) * (a1 * a1 / j + 1.0 / OBJECT) / w_nn - 1.0
    };
    // Interval k + 1 over interval k is the rebound of impact k. (The face turns during
    // an interval, so the normal acceleration a of the contact point drifts: the first
    // ratios are off e' by a part ∝ the interval, halving with it; intervals below the
    // link's first period, 0.54 ms, feel its residual vibration.) Measured: 6.6e-4 at the
    // first, 2e-6 to 1.3e-5 at impacts 7–10 (intervals 3.3–0.4 ms); e' − e = −1.4e-4.
    assert!(times.len() > 12, "{} impacts", times.len());
    let deviation: Vec<f64> = (1..=10)
        .map(|k| {
            let ratio = (times[k + 1] - times[k]) / (times[k] - times[k - 1]);
            let e_k = restitution_at(&mut eq, times[k]);
            eprintln!("impact {k}: interval ratio {ratio}, e' {e_k}");
            ratio - e_k
        })
        .collect();
    for k in 1..6 {
        assert!(
            deviation[k].abs() < 0.7 * deviation[k - 1].abs(),
            "{deviation:?}"
        );
    }
    for d in &deviation[6..] {
        assert!(d.abs() < 2e-5, "{deviation:?}");
    }
    let e_eff = restitution_at(&mut eq, times[times.len() - 1]);
    assert!((e_eff - e).abs() > 1e-4);
    // Held at the end, just before the series' limit.
    let last = s.impacts.last().unwrap();
    assert_eq!(last.regime, ImpactRegime::Held);
    let held = s.object_held_from.expect("held at the end");
    assert_eq!(held.to_bits(), last.time.to_bits());
    let k = 10;
    let t_inf = times[k] + (times[k] - times[k - 1]) * e_eff / (1.0 - e_eff);
    eprintln!("held at {held}, t∞ = {t_inf}");
    let a = LENGTH * TORQUE / j;
    let bound = 2.0 * DEFAULT_REST_SPEED / (a * (1.0 - e_eff));
    assert!(
        (held - t_inf).abs() < 1e-5 && held < t_inf + bound,
        "held at {held}, t∞ = {t_inf}, bound {bound}"
    );
    // Pushed, the object moves with the face: its gap stays closed, and (no external
    // moment but the motor's) the angular momentum of arm and object grows by τ t.
    for p in r.samples.iter().filter(|p| p.t > held + 0.01) {
        let (sn, cs) = p.joint_angle.sin_cos();
        let c = p.object_position;
        let tip = [
            LENGTH * cs - p.tip_deflection * sn,
            LENGTH * sn + p.tip_deflection * cs,
        ];
        let h = -sn * (c[0] - tip[0]) + cs * (c[1] - tip[1]);
        assert!(h.abs() < 1e-9, "gap {h} at {}", p.t);
    }
    // (RADAU5 at rtol 1e-10 works with rtol' = 2.2e-8; measured 2.5e-10 for H.)
    assert!(s.energy_balance_error < 1e-8, "{}", s.energy_balance_error);
    assert!(
        s.momentum_balance_error < 1e-9,
        "{}",
        s.momentum_balance_error
    );
}

/// The paper's link and end effector on a 0.5 kg m² rotor turning at 1.0483 rad/s (the
/// tip at 0.76 m/s) strike an object of `mass` kg at rest (`scenarios/recontact.toml`
/// with a heavier object): the link's vibration brings the tip back onto it.
fn strike(integrator: &str, event: &str) -> String {
    strike_mass(integrator, event, 2.0)
}

fn strike_mass(integrator: &str, event: &str, mass: f64) -> String {
    format!(
        r#"
{arm}
[object]
mass = {mass}
velocity = [0.0, 0.0]

[pre_impact]
joint_rate = 1.0482758620689655

[event]
type = "collision"
{event}

[simulation]
duration = 0.3
integrator = "{integrator}"
initial_state = "finite_element"
rtol = 1e-10
atol = 1e-12
"#,
        arm = common::paper_link(0.5, 0.05)
    )
}

#[test]
fn elastic_re_contacts_conserve_energy_and_the_angular_momentum_of_arm_and_object() {
    // (A 5 kg object: struck twice in 0.3 s, at 0.131 and 0.196 s.)
    let r = run(&strike_mass("dop853", "restitution = 1.0", 5.0));
    let s = &r.summary;
    assert!(s.failure.is_none(), "{:?}", s.failure);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    assert!(s.impacts.len() >= 2, "{} impacts", s.impacts.len());
    for i in &s.impacts {
        assert!(
            i.energy_lost.abs() < 1e-12 * s.initial_energy,
            "{} J lost at {}",
            i.energy_lost,
            i.time
        );
    }
    // No external moment about the joint: H = H_arm + m (c × ċ)_z is conserved through
    // every impact, and E with it (undamped, no friction).
    assert!(s.momentum_drift < 1e-12, "{}", s.momentum_drift);
    assert!(s.energy_drift < 2e-9, "{}", s.energy_drift);
    assert!(s.energy_balance_error < 1e-9, "{}", s.energy_balance_error);
}

#[test]
fn two_integrators_give_the_same_first_impacts() {
    // A train of sub-impacts is sensitive to small perturbations (measured: DOP853 at rtol
    // 1e-10 and 1e-13 agree on the first three impact times to 1e-10 s, then part by 1e-9 s
    // at the fourth — a grazing one of 1.5e-3 N s — and by about ten times more at each
    // impact after it), so the integrators are compared on the first four.
    let event = "restitution = 0.3";
    let a = run(&strike("dop853", event)).summary;
    let b = run(&strike("radau5", event)).summary;
    assert!(a.failure.is_none() && b.failure.is_none());
    assert!(a.impacts.len() > 4 && b.impacts.len() > 4);
    for (k, (x, y)) in a.impacts.iter().zip(&b.impacts).take(4).enumerate() {
        let tol = if k < 3 { 1e-9 } else { 2e-8 };
        assert!(
            (x.time - y.time).abs() < tol,
            "{k}: {} vs {}",
            x.time,
            y.time
        );
        assert!(
            (x.normal_impulse - y.normal_impulse).abs() < 1e-3 * x.normal_impulse,
            "{k}: {} vs {}",
            x.normal_impulse,
            y.normal_impulse
        );
    }
}

#[test]
fn the_default_face_is_a_point_and_the_object_flies_through_unchanged() {
    // Without face_half_width (a point tip) there is no re-contact: the run is the
    // exact propagator's, as before the keys existed.
    let text = strike("auto", "restitution = 0.3").replace("face_half_width = 0.05\n", "");
    let s = run(&text).summary;
    assert_eq!(s.integrator, "exact");
    assert!(s.impacts.is_empty());
}

#[test]
fn a_sphere_starts_its_radius_off_the_face_and_is_struck_on_its_surface() {
    let radius: f64 = 0.02;
    let text = strike_mass("dop853", "restitution = 1.0", 5.0)
        .replace("[object]\n", &format!("[object]\nradius = {radius}\n"));
    let r = run(&text);
    let s = &r.summary;
    assert!(s.failure.is_none() && s.warnings.is_empty(), "{s:?}");
    // At the event (q1 = 0, a straight link) the centre is R along e⊥ = ŷ from the tip.
    let c0 = r.samples[0].object_position;
    assert!(c0[0].to_bits() == 0.725f64.to_bits() && c0[1].to_bits() == radius.to_bits());
    assert_eq!(s.impacts.len(), 2);
    // At each impact the surface touches the face: e⊥·(c − r) = R (the sample nearest the
    // impact, the gap closing at most |ġ| × 1 ms from it).
    for i in &s.impacts {
        let p = r
            .samples
            .iter()
            .min_by(|a, b| (a.t - i.time).abs().total_cmp(&(b.t - i.time).abs()))
            .unwrap();
        let (sn, cs) = p.joint_angle.sin_cos();
        let c = p.object_position;
        let tip = [
            0.725 * cs - p.tip_deflection * sn,
            0.725 * sn + p.tip_deflection * cs,
        ];
        let h = -sn * (c[0] - tip[0]) + cs * (c[1] - tip[1]);
        assert!((h - radius).abs() < 1e-3, "{h} at {}", p.t);
    }
    assert!(s.momentum_drift < 1e-12, "{}", s.momentum_drift);
}

#[test]
fn an_object_passing_beside_the_face_is_not_struck() {
    // The object, struck along e⊥ and sliding fast along the link (its own axial
    // velocity: frictionless), is far off the tip when the face comes back: beside a
    // 1 mm face it goes by.
    let text = strike("dop853", "restitution = 0.0")
        .replace("face_half_width = 0.05", "face_half_width = 0.001")
        .replace("velocity = [0.0, 0.0]", "velocity = [2.0, 0.0]");
    let r = run(&text);
    let s = &r.summary;
    assert!(s.failure.is_none(), "{:?}", s.failure);
    assert!(
        s.warnings.iter().any(|w| w.contains("passes beside")),
        "{:?}",
        s.warnings
    );
}

#[test]
fn bad_input_names_the_key() {
    let cases: Vec<(String, &str)> = vec![
        (
            strike("dop853", "restitution = 0.3").replace("face_half_width = 0.05", "face_half_width = -0.1"),
            "arm.face_half_width",
        ),
        (
            strike("dop853", "restitution = 0.3").replace("[object]\n", "[object]\nradius = -1.0\n"),
            "object.radius",
        ),
        (
            strike("dop853", "restitution = 0.3\ntangential = \"stick\"")
                .replace("[object]\n", "[object]\nradius = 0.02\n"),
            "object.radius",
        ),
        (
            strike("dop853", "restitution = 0.3").replace("type = \"collision\"", "type = \"capture\"").replace("restitution = 0.3", ""),
            "arm.face_half_width",
        ),
        // The exact propagator serves re-contact for `linear` only.
        (
            strike("exact", "restitution = 0.3")
                .replace("[simulation]", "[simulation]\nmodel = \"paper\""),
            "simulation.integrator",
        ),
        (
            strike("dop853", "restitution = 0.3").replace(
                "[simulation]",
                "[[stop]]\nkind = \"wall\"\npoint = [0.0, 0.05]\nnormal = [0.0, -1.0]\nrestitution = 0.5\n\n[simulation]",
            ),
            "arm.face_half_width",
        ),
        (
            strike("dop853", "restitution = 0.3").replace("[simulation]", "[simulation]\nmodel = \"geometrically_exact\""),
            "arm.face_half_width",
        ),
    ];
    for (text, key) in cases {
        let e = Scenario::from_toml_str(&text, "test").expect_err(key);
        assert_eq!(e.key, key, "{e}");
    }
}

#[test]
fn random_re_contact_runs_close_their_balances_and_never_pass_the_face() {
    // Random arms turning into a free object (mass, restitution, face, motor torque,
    // damping, joint friction, tangential law), a short motion each: the run completes,
    // no impact gains energy, the object never passes through the face (no penetration
    // warning), and the balances close to the integrator's tolerance.
    let mut rng = common::Rng::new(0x5eed_0b1ec7);
    for case in 0..32 {
        let mass = 10f64.powf(rng.uniform(-1.5, 0.7));
        let e = rng.uniform(0.0, 1.0);
        let width = rng.uniform(0.005, 0.05);
        let torque = rng.uniform(-0.5, 2.0);
        let rate = rng.uniform(0.3, 2.0);
        let tangential = rng.pick(&[
            "\"frictionless\"",
            "\"stick\"",
            "\"coulomb\"\nfriction_coefficient = 0.3",
        ]);
        let friction = if rng.uniform(0.0, 1.0) < 0.5 {
            "[friction]\ncoulomb_torque = 0.02\nviscous = 0.01\n"
        } else {
            ""
        };
        let text = format!(
            r#"
{arm}
[object]
mass = {mass}
velocity = [0.0, 0.0]

[pre_impact]
joint_rate = {rate}

[event]
type = "collision"
restitution = {e}
tangential = {tangential}

[discretization]
elements = 3

[simulation]
duration = 0.25
integrator = "dop853"
rtol = 1e-10
atol = 1e-12

[control]
torque = {torque}

[damping]
mass_coefficient = 0.2
stiffness_coefficient = 2e-5

{friction}"#,
            arm = common::paper_link(0.05, width)
        );
        let r = run(&text);
        let s = &r.summary;
        let what = format!("case {case}: m {mass} e {e} b {width} τ {torque} {tangential}");
        assert!(s.failure.is_none(), "{what}: {:?}", s.failure);
        // (An object the turning arm meets off its face goes by it: a warning, and physics.)
        assert!(
            s.warnings.iter().all(|w| w.contains("passes beside")),
            "{what}: {:?}",
            s.warnings
        );
        let scale = s.initial_energy.abs().max(s.final_energy.abs());
        for i in &s.impacts {
            assert!(i.energy_lost >= -1e-12 * scale, "{what}: {i:?}");
        }
        assert!(
            s.energy_balance_error < 1e-7,
            "{what}: {}",
            s.energy_balance_error
        );
        assert!(
            s.momentum_balance_error < 1e-7,
            "{what}: {}",
            s.momentum_balance_error
        );
        eprintln!("{what}: {} impacts", s.impacts.len());
    }
}
