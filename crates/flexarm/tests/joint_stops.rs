//! Hard stops of the hub angle (`[[stop]] kind = "joint"`, issue 10 part 2): the rigid-arm
//! closed form of an accumulating impact series, energy and balances across elastic
//! impacts, the exact propagator against DOP853, flexible captures ending in persistent
//! contact or separation for every model, and the input errors.

use flexarm::dynamics::stops::{ImpactRegime, MIN_IMPACT_INTERVAL, MIN_REBOUND_EXCURSION};
use flexarm::dynamics::{SimulationRun, simulate};
use flexarm::scenario::{PAPER_SCENARIO, Scenario};

fn run(text: &str) -> SimulationRun {
    let s = Scenario::from_toml_str(text, "test").unwrap_or_else(|e| panic!("{e}"));
    simulate(&s.problem, s.elements, &s.motion, &mut |_| {}).expect("runs")
}

/// A nearly rigid arm: a heavy hub (1 kg m²) and a light, very stiff link (ρA = 1e-6 kg/m,
/// EI ×1e6 the paper's), at rest, driven by a constant torque τ = 1 N m against the
/// upper stop at 0.1 rad. The link's share of the inertia is r = ρAl³/(3J) = 1.3e-7: a
/// stop on the hub rebounds the hub alone ((M⁻¹)₁₁ = 1/J_r), so the whole arm's
/// restitution is e − (1 + e) r (module docs of `dynamics::stops`).
fn rigid(restitution: f64, beta: f64, integrator: &str, extra: &str) -> String {
    format!(
        r#"
[arm]
length = 0.725
linear_density = 1e-6
youngs_modulus = 6.5e16
area_moment = 2.67e-10
hub_inertia = 1.0
tip_mass = 0.0

[object]
mass = 0.0
velocity = [0.0, 0.0]

[event]
type = "impulse"

[discretization]
elements = 1

[simulation]
duration = 2.0
integrator = "{integrator}"
{extra}

[control]
torque = 1.0

[damping]
stiffness_coefficient = {beta}

[[stop]]
kind = "joint"
max_angle = 0.1
restitution = {restitution}
"#
    )
}

const TORQUE: f64 = 1.0;
const THETA: f64 = 0.1;

/// The arm's inertia about the joint, kg m².
fn inertia() -> f64 {
    1.0 + 1e-6 * 0.725f64.powi(3) / 3.0
}

#[test]
fn rigid_arm_impacts_follow_the_geometric_series_and_end_held_at_its_limit() {
    let e = 0.5;
    let r = run(&rigid(e, 1e-6, "exact", ""));
    let s = &r.summary;
    assert!(s.failure.is_none(), "{:?}", s.failure);
    let times: Vec<f64> = s.impacts.iter().map(|i| i.time).collect();
    let j = inertia();
    // The stop rebounds the hub alone: the arm's rate after an impact is
    // (J_r(−e) + J_link)/J v = −e' v with e' = e − (1 + e) J_link/J (module docs of
    // `dynamics::stops`). Measured before using it: the interval ratios are e − 1.886e-7,
    // and (1 + e) J_link/J = 1.886e-7.
    let link = 1.0 - 1.0 / j;
    let e_arm = e - (1.0 + e) * link;
    // Rigid closed form: t1 = sqrt(2θJ/τ), v1 = τ t1/J, intervals Δk = 2 e' v_k J/τ with
    // v_{k+1} = e' v_k: t_k = t1 + Δ1 (1 − e'^{k−1})/(1 − e'), t∞ = t1 + Δ1/(1 − e').
    let t1 = (2.0 * THETA * j / TORQUE).sqrt();
    let v1 = TORQUE * t1 / j;
    let d1 = 2.0 * e_arm * v1 * j / TORQUE;
    let t_inf = t1 + d1 / (1.0 - e_arm);
    // The link relaxes after each impact in about β = 1 µs (its overdamped mode): the
    // rigid form holds while the intervals are long against it (≥ 1e-4 s, 13 impacts).
    // Measured there: interval ratios e' + 1.905e-9 (1 % of the link's share (1 + e)r left
    // by the flexible link's relaxation), impact times within 6.8e-9 s of the closed
    // form; the tolerances (1e-8) are 19 times tighter than the rigid arm's e − e' =
    // 1.9e-7, so that the hub-only impulse is what is checked.
    let mut checked = 0;
    for (k, w) in times.windows(2).enumerate() {
        if w[1] - w[0] < 1e-4 {
            break;
        }
        let predicted = t1 + d1 * (1.0 - e_arm.powi(k as i32)) / (1.0 - e_arm);
        assert!(
            (w[0] - predicted).abs() < 1e-8,
            "impact {k}: {} vs {predicted}",
            w[0]
        );
        if k >= 1 {
            let ratio = (w[1] - w[0]) / (w[0] - times[k - 1]);
            assert!((ratio - e_arm).abs() < 1e-8, "interval ratio {k}: {ratio}");
        }
        checked += 1;
    }
    assert!(checked >= 12, "{checked} impacts checked");
    let last = s.impacts.last().unwrap();
    assert_eq!(last.regime, ImpactRegime::Held);
    assert!(
        s.impacts[..s.impacts.len() - 1]
            .iter()
            .all(|i| i.regime == ImpactRegime::Rebound)
    );
    assert_eq!(s.held_from, Some(last.time));
    // The series is cut where the rebound rate e v falls below rest_rate = 1e-6 rad/s: the
    // impacts left out take 2 J e' v/(τ(1 − e')) < 2 J rest_rate/(τ(1 − e')) = 4e-6 s.
    // Measured: held 3.4e-6 s before t∞, 18 rebounds and one plastic impact.
    let cut = 2.0 * j * 1e-6 / (TORQUE * (1.0 - e_arm));
    assert!(last.time <= t_inf, "{} after t∞ = {t_inf}", last.time);
    assert!(
        t_inf - last.time <= cut,
        "{} s before t∞",
        t_inf - last.time
    );
    // Held: the stop's reaction balances the motor torque.
    let held: Vec<_> = r
        .samples
        .iter()
        .filter(|x| x.t > last.time + 1e-3)
        .collect();
    assert!(held.len() > 300);
    for x in &held {
        assert!((x.stop_torque + TORQUE).abs() < 1e-9, "{}", x.stop_torque);
        assert!(
            x.joint_rate.to_bits() == 0.0f64.to_bits() && (x.joint_angle - THETA).abs() < 1e-12
        );
        assert_eq!(x.impacts, s.impacts.len());
        assert!(!x.stuck);
    }
    // Impulses and energy lost: ι = −(1 + e) J_r v⁻, ½(1 − e²) J_r (v⁻)² (J_r = 1 kg m²),
    // so E_lost = (1 − e) ι² (M⁻¹)₁₁/(2 (1 + e)); v⁻ = v1 e'^k to 1e-7. Measured:
    // (M⁻¹)₁₁ J_r = 1 − 1.3e-9 on this one-element mesh: the root element's share
    // ‖x − Px‖²_M = J_l/100 turns with the hub (`dynamics::stops`), the same 1 % of
    // (1 + e) r as the interval ratios' offset from e'.
    for (k, i) in s.impacts.iter().enumerate().take(checked) {
        let v = v1 * e_arm.powi(k as i32);
        assert!((i.normal_impulse + (1.0 + e) * v).abs() < 1e-7 * v, "{k}");
        let lost = (1.0 - e) * i.normal_impulse.powi(2) / (2.0 * (1.0 + e));
        assert!(
            (i.energy_lost - lost).abs() < 1e-8 * lost,
            "{k}: {} {lost}",
            i.energy_lost
        );
        assert_eq!(i.tangential_impulse.to_bits(), 0.0f64.to_bits());
    }
    assert!(s.energy_balance_error < 1e-12 && s.momentum_balance_error < 1e-12);
    println!(
        "held {:e} s before t∞; balances {:e} {:e}",
        t_inf - last.time,
        s.energy_balance_error,
        s.momentum_balance_error
    );
}

/// The paper's capture (10 elements unless changed) with `edit` applied to its text and a
/// lower stop just beyond the initial angle, in the direction the hub turns after it.
fn paper_with(min_angle: f64, restitution: f64, edits: &[(&str, &str)]) -> String {
    let mut text = PAPER_SCENARIO.to_string();
    for (from, to) in edits {
        assert!(text.contains(from), "{from}");
        text = text.replacen(from, to, 1);
    }
    format!(
        "{text}\n[[stop]]\nkind = \"joint\"\nmin_angle = {min_angle}\nrestitution = {restitution}\n"
    )
}

/// The paper's text without its friction and damping sections.
fn frictionless_undamped() -> Vec<(&'static str, &'static str)> {
    let start = PAPER_SCENARIO.find("[friction]").unwrap();
    let tail: &'static str = &PAPER_SCENARIO[start..];
    vec![(tail, "")]
}

/// A run that ends in persistent contact (held to the end) or separated from the stops
/// (away from them), without a failure, a passed stop or a stalled integration.
fn ends_held_or_separated(r: &SimulationRun, stop_angle: f64) {
    let s = &r.summary;
    assert!(s.failure.is_none(), "{:?}", s.failure);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    assert!(!s.impacts.is_empty());
    let last = r.samples.last().unwrap();
    assert!((last.t - s.final_time).abs() < 1e-9);
    let held = s.held_from.is_some();
    let separated = last.joint_angle - stop_angle > 1e-9;
    assert!(
        held != separated,
        "held {held}, gap {}",
        last.joint_angle - stop_angle
    );
    // Never beyond the stop (to the rounding the located impacts leave).
    assert!(
        r.samples
            .iter()
            .all(|x| x.joint_angle >= stop_angle - 1e-12)
    );
}

#[test]
fn a_rebound_below_the_angles_resolution_ends_the_series_when_the_rest_rate_does_not() {
    // Regression (found while writing this test): with rest_rate = 1e-12 rad/s the
    // series ran past t∞ into a steady chatter, 1.3e-8 s between impacts, each rebound
    // moving the hub by ~1e-16 rad (the rounding of q1 = 0.1) — 100 000 impacts and a
    // failure. A rebound whose predicted excursion (q̇1⁺)²/(2|q̈1⁺|) is below 100 ulps of
    // the angle (MIN_REBOUND_EXCURSION) is now plastic: here at a rebound rate
    // sqrt(2 · 2.2e-14 rad · 1 rad/s²) = 2.1e-7 rad/s, so that what is left of the series
    // takes at most 2 · 2.1e-7/(1 − e') = 8.4e-7 s.
    let e = 0.5;
    let r = run(&rigid(e, 1e-6, "exact", "")
        .replace("restitution = 0.5", "restitution = 0.5\nrest_rate = 1e-12"));
    let s = &r.summary;
    assert!(s.failure.is_none(), "{:?}", s.failure);
    let last = s.impacts.last().unwrap();
    assert_eq!(last.regime, ImpactRegime::Held);
    assert!(s.held_from == Some(last.time));
    let before = &s.impacts[s.impacts.len() - 2];
    assert!(last.time - before.time > MIN_IMPACT_INTERVAL);
    let j = inertia();
    let e_arm = e - (1.0 + e) * (1.0 - 1.0 / j);
    let t1 = (2.0 * THETA * j / TORQUE).sqrt();
    let t_inf = t1 + 2.0 * e_arm * t1 / (1.0 - e_arm);
    let resolution = MIN_REBOUND_EXCURSION * THETA.max(1.0);
    let cut = 2.0 * (2.0 * resolution * TORQUE / j).sqrt() / (1.0 - e_arm);
    println!(
        "{} impacts, held {:e} s before t∞ (cut ≤ {cut:e}), last interval {:e} s",
        s.impacts.len(),
        t_inf - last.time,
        last.time - before.time
    );
    // (The impact times run up to 6.8e-9 s behind the closed form: first test.)
    assert!(s.impacts.len() > 19);
    assert!(t_inf - last.time < cut + 1e-8 && last.time < t_inf + 1e-8);
}

#[test]
fn an_impact_due_back_sooner_than_the_events_resolve_ends_the_series() {
    // The third criterion on its own: τ = 1e7 N m into the stop makes the intervals
    // 2 e v J/τ reach MIN_IMPACT_INTERVAL (1e-9 s) while the rebound rate (2.7e-3 rad/s)
    // is far above the rest rate (1e-6 rad/s) and the excursion e²v²J/(2τ) (3.6e-13 rad)
    // above 100 ulps of the angle (2.2e-14 rad): measured, 19 impacts, the last (plastic)
    // due back after 5.4e-10 s, the one before after 1.08e-9 s.
    let torque = 1e7;
    let r = run(&rigid(0.5, 1e-6, "exact", "").replace("torque = 1.0", "torque = 1e7"));
    let s = &r.summary;
    assert!(s.failure.is_none(), "{:?}", s.failure);
    let j = inertia();
    let e = 0.5;
    // v⁻ = |ι| (M⁻¹)₁₁/(1 + e) for a rebound, |ι| (M⁻¹)₁₁ for the plastic one; (M⁻¹)₁₁ = 1/J
    // to the link's share (1.3e-7).
    let returns = |i: &flexarm::dynamics::stops::Impact, plastic: bool| {
        let v = i.normal_impulse.abs() / if plastic { 1.0 } else { 1.0 + e };
        2.0 * e * v / torque
    };
    let n = s.impacts.len();
    let (last, before) = (&s.impacts[n - 1], &s.impacts[n - 2]);
    assert_eq!(last.regime, ImpactRegime::Held);
    assert!(
        s.impacts[..n - 1]
            .iter()
            .all(|i| i.regime == ImpactRegime::Rebound)
    );
    let v_last = last.normal_impulse.abs();
    assert!(v_last * e > 1e3 * 1e-6, "rest rate not the cause: {v_last}");
    assert!((e * v_last).powi(2) * j / (2.0 * torque) > 10.0 * MIN_REBOUND_EXCURSION);
    assert!(
        returns(last, true) < MIN_IMPACT_INTERVAL,
        "{}",
        returns(last, true)
    );
    assert!(returns(before, false) >= MIN_IMPACT_INTERVAL * 0.99);
    assert!(s.held_from == Some(last.time) && n > 10, "{n} impacts");
}

#[test]
fn elastic_impacts_conserve_energy_and_the_balances_close() {
    // e = 1, no friction, no damping. The rigid arm returns to the stop every 2 t1...
    let r = run(&rigid(1.0, 0.0, "exact", ""));
    let s = &r.summary;
    assert!(s.failure.is_none());
    let t1 = (2.0 * THETA * inertia() / TORQUE).sqrt();
    assert_eq!(s.impacts.len(), 2);
    for (k, i) in s.impacts.iter().enumerate() {
        assert!(
            (i.time - (1.0 + 2.0 * k as f64) * t1).abs() < 1e-6,
            "{}",
            i.time
        );
    }
    // ... and the flexible paper arm against a stop 0.05 rad beyond its start: 300 impacts
    // (sub-impacts of the hub on the stop while the link swings) in 0.3 s.
    let mut edits = frictionless_undamped();
    edits.push(("duration = 10.0", "duration = 0.3"));
    let flexible = run(&paper_with(-0.05, 1.0, &edits));
    for r in [&r, &flexible] {
        let s = &r.summary;
        assert!(s.failure.is_none(), "{:?}", s.failure);
        let scale = s.initial_energy.abs().max(s.final_energy.abs());
        for i in &s.impacts {
            assert_eq!(i.regime, flexarm::dynamics::stops::ImpactRegime::Rebound);
            assert!(i.energy_lost.abs() <= 1e-14 * scale, "{}", i.energy_lost);
        }
        // E − W = E(0) and H − A = H(0) hold through every impact (W, A carry them).
        assert!(s.energy_balance_error < 1e-11, "{}", s.energy_balance_error);
        assert!(
            s.momentum_balance_error < 1e-11,
            "{}",
            s.momentum_balance_error
        );
        // No work is done on the undamped, unforced flexible arm: E itself is constant.
        println!(
            "{} impacts, balances {:e} {:e}, drift {:e}",
            s.impacts.len(),
            s.energy_balance_error,
            s.momentum_balance_error,
            s.energy_drift
        );
    }
    assert!(flexible.summary.impacts.len() > 100);
    assert!(flexible.summary.energy_drift < 1e-11);
}

/// The paper's capture (friction, damping) against a lower stop 0.05 rad beyond the
/// start, e = 0.3, 2 s: edits for each propagator.
fn flexible(edits: &[(&str, &str)]) -> SimulationRun {
    let mut all = vec![("duration = 10.0", "duration = 2.0")];
    all.extend_from_slice(edits);
    run(&paper_with(-0.05, 0.3, &all))
}

#[test]
fn exact_propagator_and_dop853_agree_on_impacts_and_state() {
    let exact = flexible(&[]);
    let dop = flexible(&[
        ("integrator = \"auto\"", "integrator = \"dop853\""),
        ("rtol = 1e-8", "rtol = 1e-12"),
        ("atol = 1e-10", "atol = 1e-14"),
    ]);
    let (a, b) = (&exact.summary, &dop.summary);
    assert_eq!(a.integrator, "exact");
    assert_eq!(b.integrator, "dop853");
    assert_eq!(a.impacts.len(), b.impacts.len());
    assert_eq!(a.events, b.events);
    let dt = a
        .impacts
        .iter()
        .zip(&b.impacts)
        .map(|(x, y)| {
            assert_eq!((x.partner, x.regime), (y.partner, y.regime));
            (x.time - y.time).abs()
        })
        .fold(0.0, f64::max);
    let di = a
        .impacts
        .iter()
        .zip(&b.impacts)
        .map(|(x, y)| (x.normal_impulse - y.normal_impulse).abs())
        .fold(0.0, f64::max);
    let dq = (a.final_joint_angle - b.final_joint_angle).abs();
    let dr = (a.final_joint_rate - b.final_joint_rate).abs();
    let tip = exact
        .samples
        .iter()
        .zip(&dop.samples)
        .map(|(x, y)| (x.tip_deflection - y.tip_deflection).abs())
        .fold(0.0, f64::max);
    println!(
        "impact times {dt:e} s, impulses {di:e} N m s, final q1 {dq:e} rad, rate {dr:e}, tip {tip:e} m"
    );
    // Measured: 5 impacts (the last plastic, then released), times to 2e-15 s, impulses to
    // 8e-16 N m s, the final angle to 2e-14 rad, the tip to 1e-13 m.
    assert!(dt < 1e-11 && di < 1e-12 && dq < 1e-11 && dr < 1e-10 && tip < 1e-10);
    ends_held_or_separated(&exact, -0.05);
    ends_held_or_separated(&dop, -0.05);
}

#[test]
fn flexible_captures_end_held_or_separated_for_every_model() {
    // The last impact of the series at 0.1145 s is plastic, the link's swing releases the
    // hub and the arm turns away; with the paper's friction it sticks later (10 s).
    let full = run(&paper_with(-0.05, 0.3, &[]));
    ends_held_or_separated(&full, -0.05);
    assert_eq!(full.summary.final_joint_rate.to_bits(), 0.0f64.to_bits());
    assert!(full.summary.settle_time.is_some());
    // (At the paper's 0.76 m/s the stop bends the link so far that the stiffened model's
    // hub inertia term collapses, its known limit (README): a slower capture.)
    let stiffened = flexible(&[
        ("model = \"linear\"", "model = \"stiffened\""),
        ("velocity = [0.0, -0.76]", "velocity = [0.0, -0.3]"),
    ]);
    assert_eq!(stiffened.summary.integrator, "radau5");
    ends_held_or_separated(&stiffened, -0.05);
    // A plastic stop (e = 0) holds the hub at the first impact.
    let plastic = run(&paper_with(
        -0.05,
        0.0,
        &[("duration = 10.0", "duration = 2.0")],
    ));
    ends_held_or_separated(&plastic, -0.05);
    assert_eq!(
        plastic.summary.impacts[0].regime,
        flexarm::dynamics::stops::ImpactRegime::Held
    );
    // A motor torque of 10 N m into the stop: held to the end (from 0.517 s, after 21
    // rebounds; a smaller torque, 2 N m, is released again by the link's swing).
    let pushed = run(&paper_with(
        -0.05,
        0.3,
        &[
            ("duration = 10.0", "duration = 2.0"),
            ("[damping]", "[control]\ntorque = -10.0\n\n[damping]"),
        ],
    ));
    ends_held_or_separated(&pushed, -0.05);
    let from = pushed.summary.held_from.expect("held");
    // Held, the hub's equilibrium J_r q̈1 = τ_motor + R + M(0) = 0: the stop's reaction R
    // balances the motor and the link's root moment (which vibrates about zero).
    let held: Vec<_> = pushed.samples.iter().filter(|x| x.t > from).collect();
    assert!(held.len() > 500);
    for x in held {
        let residual = x.stop_torque + x.motor_torque + x.root_moment;
        assert!(residual.abs() < 1e-9, "{residual}");
        assert!(
            x.stop_torque > 0.0
                && x.friction_torque.to_bits() == 0.0f64.to_bits()
                && x.joint_rate.to_bits() == 0.0f64.to_bits()
        );
    }
    for r in [&full, &stiffened, &plastic, &pushed] {
        let s = &r.summary;
        println!(
            "{}: {} impacts, held_from {:?}, final {} rad, balances {:e} {:e}",
            s.integrator,
            s.impacts.len(),
            s.held_from,
            s.final_joint_angle,
            s.energy_balance_error,
            s.momentum_balance_error
        );
    }
}

#[test]
fn the_geometrically_exact_link_meets_the_stop_too() {
    let r = flexible(&[
        ("duration = 2.0", "duration = 1.0"),
        ("model = \"linear\"", "model = \"geometrically_exact\""),
        ("mass_coefficient = 0.2", "mass_coefficient = 0.0"),
    ]);
    assert_eq!(r.summary.integrator, "radau5");
    ends_held_or_separated(&r, -0.05);
    assert!(r.summary.momentum_balance_error < 1e-9);
}

fn error_of(text: &str) -> flexarm::scenario::ScenarioError {
    Scenario::from_toml_str(text, "bad.toml").expect_err("refused")
}

#[test]
fn bad_stops_are_refused_naming_the_key() {
    let with = |stop: &str| format!("{PAPER_SCENARIO}\n[[stop]]\n{stop}\n");
    for (stop, key, says) in [
        (
            "kind = \"joint\"\nmax_angle = 1.0\nrestitution = 1.5",
            "stop[0].restitution",
            "[0, 1]",
        ),
        (
            "kind = \"joint\"\nmax_angle = 1.0\nrestitution = -0.1",
            "stop[0].restitution",
            "[0, 1]",
        ),
        (
            "kind = \"joint\"\nmax_angle = 1.0\nrestitution = nan",
            "stop[0].restitution",
            "finite",
        ),
        (
            "kind = \"joint\"\nmax_angle = inf\nrestitution = 0.5",
            "stop[0].max_angle",
            "finite",
        ),
        (
            "kind = \"joint\"\nmax_angle = 1.0",
            "stop[0].restitution",
            "missing",
        ),
        (
            "kind = \"joint\"\nmin_angle = 1.0\nmax_angle = 1.0\nrestitution = 0.5",
            "stop[0].max_angle",
            "> min_angle",
        ),
        (
            "kind = \"joint\"\nmin_angle = 2.0\nmax_angle = 1.0\nrestitution = 0.5",
            "stop[0].max_angle",
            "> min_angle",
        ),
        (
            "kind = \"joint\"\nrestitution = 0.5",
            "stop[0].max_angle",
            "min_angle, max_angle or both",
        ),
        (
            "kind = \"joint\"\nmax_angle = -0.1\nrestitution = 0.5",
            "stop[0].max_angle",
            "starts beyond",
        ),
        (
            "kind = \"joint\"\nmin_angle = 0.1\nrestitution = 0.5",
            "stop[0].min_angle",
            "starts beyond",
        ),
        (
            "kind = \"wall\"\nrestitution = 0.5",
            "stop[0].point",
            "missing",
        ),
        (
            "kind = \"hinge\"\nrestitution = 0.5",
            "stop[0].kind",
            "\"joint\"",
        ),
        (
            "max_angle = 1.0\nrestitution = 0.5",
            "stop[0].kind",
            "missing",
        ),
        (
            "kind = \"joint\"\nmax_angle = 1.0\nrestitution = 0.5\nnormal = [0.0, 1.0]",
            "stop[0].normal",
            "unknown key",
        ),
        (
            "kind = \"joint\"\nmax_angle = 1.0\nrestitution = 0.5\nrest_rate = 0.0",
            "stop[0].rest_rate",
            "> 0",
        ),
        (
            "kind = \"joint\"\nmax_angle = 1.0\nrestitution = 0.5\nrest_rate = 1e-4",
            "stop[0].rest_rate",
            "stick_band",
        ),
        (
            "kind = \"joint\"\nmax_angle = 1.0\nrestitution = 0.5\n[[stop]]\nkind = \"joint\"\nmin_angle = -1.0\nrestitution = 0.5",
            "stop[1].kind",
            "second joint stop",
        ),
    ] {
        let e = error_of(&with(stop));
        assert_eq!(e.key, key, "{stop}: {e}");
        assert!(e.message.contains(says), "{stop}: {e}");
        assert!(e.to_string().starts_with("bad.toml: "), "{e}");
    }
    // Not a table.
    let e = error_of(&format!("stop = 3\n{PAPER_SCENARIO}"));
    assert_eq!(e.key, "stop");
    // A driven hub takes no stop.
    let spin = include_str!("../../../scenarios/kane-spin-up.toml");
    let e = error_of(&format!(
        "{spin}\n[[stop]]\nkind = \"joint\"\nmax_angle = 100.0\nrestitution = 0.5\n"
    ));
    assert_eq!(e.key, "stop[0].kind", "{e}");
    // The bounds themselves (inclusive) are allowed: the hub may start at a stop.
    let ok = with("kind = \"joint\"\nmin_angle = 0.0\nmax_angle = 0.0001\nrestitution = 0.5");
    let s = Scenario::from_toml_str(&ok, "ok.toml").unwrap();
    let stop = s.motion.joint_stop.unwrap();
    assert!(
        stop.min_angle == Some(0.0)
            && stop.max_angle == Some(0.0001)
            && (stop.restitution - 0.5).abs() < 1e-16
    );
    // The rest rate defaults to the Karnopp band with friction.
    assert_eq!(stop.rest_rate.to_bits(), 1e-3f64.to_bits());
}

/// Regression: the paper's arm (bare hub) turning at 1.05 rad/s into a stop 0.02 rad ahead
/// under 0.5 N m, e = 0.5. With DOP853 the hub's return after one sub-impact fell within
/// the integrator's next step while the located impact had left the gap on the far side of
/// its root (−1e-17 rad): the step started and ended below 0, the return was not seen,
/// and the hub passed the stop by 0.67 rad. The gap's event function is now rebased where
/// the hub leaves the stop (`ArmSystem::rebase_stop_events`).
#[test]
fn a_quick_return_after_a_rebound_is_not_missed_by_the_integrators() {
    let text = r#"
[arm]
length = 0.725
linear_density = 0.874
youngs_modulus = 6.5e10
area_moment = 2.67e-10
hub_inertia = 1.3233e-4
tip_mass = 0.55

[object]
mass = 0.0
velocity = [0.0, 0.0]

[pre_impact]
joint_rate = 1.0482758620689655

[event]
type = "impulse"

[simulation]
duration = 0.5
integrator = "INTEGRATOR"

[damping]
mass_coefficient = 0.2
stiffness_coefficient = 2e-5

[control]
torque = 0.5

[[stop]]
kind = "joint"
max_angle = 0.02
restitution = 0.5
"#;
    let dop = run(&text.replace("INTEGRATOR", "dop853"));
    let exact = run(&text.replace("INTEGRATOR", "exact"));
    let (d, x) = (&dop.summary, &exact.summary);
    assert!(d.warnings.is_empty(), "{:?}", d.warnings);
    assert!(d.failure.is_none() && x.failure.is_none());
    assert!(dop.samples.iter().all(|s| s.joint_angle <= 0.02 + 1e-9));
    // The first train (17 impacts, the last plastic) agrees; the exact propagator also
    // finds four grazing contacts of 1e-13 N m s later on, below DOP853's resolution.
    assert!(d.impacts.len() >= 17 && x.impacts.len() >= 17);
    for (a, b) in d.impacts.iter().zip(&x.impacts).take(12) {
        assert!((a.time - b.time).abs() < 1e-9, "{} vs {}", a.time, b.time);
    }
    assert!((d.final_joint_angle - x.final_joint_angle).abs() < 1e-9);
}
