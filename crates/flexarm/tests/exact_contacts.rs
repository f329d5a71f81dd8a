//! The exact propagator with the end effector's contacts (`linear` model): the wall
//! (`[[stop]] kind = "wall"`) and re-contact with the free object (`arm.face_half_width`),
//! against DOP853 at rtol 1e-12. The free phases are in closed form (the gaps located by
//! the safe-step march of `dynamics/exact/contacts.rs`), the held ones on RADAU5.

mod common;

use common::run;
use flexarm::dynamics::SimulationRun;

fn shipped(name: &str) -> String {
    let path = format!("{}/../../scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// `text` with `[simulation] integrator`, rtol and atol replaced.
fn with_integrator(text: &str, integrator: &str) -> String {
    let mut out = String::new();
    for line in text.lines() {
        let key = line.split('=').next().unwrap_or("").trim();
        match key {
            "integrator" => out.push_str(&format!("integrator = \"{integrator}\"\n")),
            "rtol" => out.push_str("rtol = 1e-12\n"),
            "atol" => out.push_str("atol = 1e-14\n"),
            _ => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    out
}

/// The paper's link on a 0.5 kg m² rotor striking the wall y = 0.01 m
/// (`scenarios/wall-strike.toml`) for `duration` s.
fn wall_strike(duration: f64) -> String {
    shipped("wall-strike.toml").replace("duration = 1.0 ", &format!("duration = {duration} "))
}

/// Compares an exact run with DOP853's on the first `first` impacts (times to `time_tol`)
/// and the balances; returns both.
fn compare(text: &str, first: usize, time_tol: f64) -> (SimulationRun, SimulationRun) {
    let exact = run(&with_integrator(text, "exact"));
    let dop = run(&with_integrator(text, "dop853"));
    let (se, sd) = (&exact.summary, &dop.summary);
    assert_eq!(se.integrator, "exact");
    assert!(se.failure.is_none(), "exact: {:?}", se.failure);
    assert!(sd.failure.is_none(), "dop853: {:?}", sd.failure);
    eprintln!(
        "impacts exact {} dop853 {}; RADAU5 phases {}; balances exact {:e} {:e}, dop853 {:e} {:e}; warnings {:?}",
        se.impacts.len(),
        sd.impacts.len(),
        se.radau5_phases,
        se.energy_balance_error,
        se.momentum_balance_error,
        sd.energy_balance_error,
        sd.momentum_balance_error,
        se.warnings
    );
    assert!(se.impacts.len() >= first && sd.impacts.len() >= first);
    for (k, (a, b)) in se.impacts.iter().zip(&sd.impacts).take(first).enumerate() {
        eprintln!(
            "impact {k}: {} {:.15} vs {:.15} ({:e}), impulse {:e} vs {:e}, {:?}/{:?}",
            a.partner,
            a.time,
            b.time,
            a.time - b.time,
            a.normal_impulse,
            b.normal_impulse,
            a.regime,
            b.regime
        );
        assert_eq!(a.partner, b.partner);
        assert!(
            (a.time - b.time).abs() < time_tol,
            "impact {k}: {} vs {}",
            a.time,
            b.time
        );
        assert!(
            (a.normal_impulse - b.normal_impulse).abs() < 1e-5 * b.normal_impulse.abs().max(1e-12),
            "impact {k}: impulse {} vs {}",
            a.normal_impulse,
            b.normal_impulse
        );
    }
    assert!(
        se.energy_balance_error < 1e-9,
        "{}",
        se.energy_balance_error
    );
    assert!(
        se.momentum_balance_error < 1e-9,
        "{}",
        se.momentum_balance_error
    );
    assert!(se.warnings.is_empty(), "{:?}", se.warnings);
    (exact, dop)
}

#[test]
fn the_wall_strike_matches_dop853() {
    let (exact, dop) = compare(&wall_strike(0.3), 4, 1e-8);
    let (se, sd) = (&exact.summary, &dop.summary);
    assert!(se.radau5_phases > 0, "the train ends held");
    // The samples agree up to the fourth impact.
    let fourth = se.impacts[3].time;
    let worst = exact
        .samples
        .iter()
        .zip(&dop.samples)
        .take_while(|(a, _)| a.t < fourth)
        .map(|(a, b)| (a.tip_deflection - b.tip_deflection).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "{worst:e}");
    assert!((se.final_joint_angle - sd.final_joint_angle).abs() < 1e-4);
}

#[test]
fn the_shipped_re_contact_matches_dop853() {
    // Plastic (e = 0): trains of re-contacts ending with the ball held on the face.
    let text = shipped("recontact.toml").replace("duration = 0.3 ", "duration = 0.1 ");
    let (exact, _) = compare(&text, 3, 1e-8);
    assert!(exact.summary.impacts.iter().all(|i| i.partner == "object"));
}

#[test]
fn re_contact_with_restitution_matches_dop853() {
    // e = 0.3: the ball leaves faster than the face; the link's swing brings the face back
    // onto it twice in 0.3 s (rebounds, never held).
    let text = shipped("recontact.toml").replace("restitution = 0.0 ", "restitution = 0.3 ");
    let (exact, _) = compare(&text, 2, 1e-8);
    assert_eq!(exact.summary.radau5_phases, 0);
}

/// A rigidly turning link (free hub, no torque: the `linear` model keeps q6 = 0) and a
/// wall tangent to the tip's circle at θ* = 0.3 rad, `clearance` beyond it (m): the gap
/// g = l + ε − l cos(q1 − θ*) has its minimum ε at q1 = θ*, t = 0.3 s.
fn tangent_wall(clearance: f64) -> String {
    let (s, c) = 0.3f64.sin_cos();
    let r = 0.725 + clearance;
    format!(
        r#"
{arm}
[simulation]
duration = 0.5
integrator = "exact"
rtol = 1e-12
atol = 1e-14

[[stop]]
kind = "wall"
point = [{px:e}, {py:e}]
normal = [{nx:e}, {ny:e}]
restitution = 0.5
friction_coefficient = 0.0
"#,
        arm = common::impulse_rotor(0.5, "1.0"),
        px = r * c,
        py = r * s,
        nx = -c,
        ny = -s,
    )
}

#[test]
fn a_grazing_wall_is_passed_or_struck_once() {
    // 1e-9 m of clearance at the tangency: no impact (the march's steps shrink towards the
    // touch and pass it).
    for integrator in ["exact", "dop853"] {
        let r = run(&with_integrator(&tangent_wall(1e-9), integrator));
        assert!(r.summary.failure.is_none(), "{:?}", r.summary.failure);
        assert!(
            r.summary.impacts.is_empty(),
            "{integrator}: {:?}",
            r.summary.impacts
        );
    }
    // A dip of 1e-9 m below it (the tip inside the wall for 105 µs without the impact):
    // found, at the closed form's time t = 0.3 − δ/ω with l(1 − cos δ) = 1e-9, and the
    // same train as DOP853's (the wall's normal is nearly the link's axis, along which the
    // link is rigid: the grazing impact reverses the hub, 21 impacts in both runs).
    let (exact, dop) = compare(&tangent_wall(-1e-9), 1, 1e-10);
    let first = &exact.summary.impacts[0];
    let delta = (1.0 - 1e-9 / 0.725f64).acos();
    eprintln!("closed form {:.15}", 0.3 - delta);
    assert!((first.time - (0.3 - delta)).abs() < 1e-9, "{}", first.time);
    assert_eq!(
        exact.summary.impacts.len(),
        dop.summary.impacts.len(),
        "{:?}\n{:?}",
        exact.summary.impacts,
        dop.summary.impacts
    );
}

#[test]
fn the_wall_strike_on_40_elements_passes_a_grazing_touch() {
    // At 40 elements the exact march finds, at t = 0.2387 s, a root of the gap where the
    // tip no longer approaches the wall (3.5e-10 m/s away: a grazing touch within
    // rounding): no impact, the run goes on (as RADAU5's, 33 impacts in 0.3 s, the first
    // four at the same times to 1e-11 s).
    let text = wall_strike(0.3).replace("elements = 10\n", "elements = 40\n");
    let r = run(&text);
    let s = &r.summary;
    assert_eq!(s.integrator, "exact");
    assert!(s.failure.is_none(), "{:?}", s.failure);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    assert!(s.impacts.len() >= 30, "{}", s.impacts.len());
    let expected = [
        0.013158311987,
        0.080662239864,
        0.121225151672,
        0.138087283811,
    ];
    for (i, t) in s.impacts.iter().zip(expected) {
        assert!((i.time - t).abs() < 1e-10, "{} vs {t}", i.time);
    }
    assert!(s.energy_balance_error < 1e-9 && s.momentum_balance_error < 1e-12);
}

/// A random wall strike: rotor J ∈ [0.05, 1] kg m², tip speed 0.2–0.8 m/s, a wall
/// 2–20 mm ahead tilted by up to 0.3 rad, e ∈ [0, 1], μ ∈ [0, 0.6] under a random
/// restitution law, 3 to 10 elements, Rayleigh damping and joint friction each half the
/// time.
fn random_wall(rng: &mut common::Rng) -> String {
    let l = 0.725;
    let d = rng.uniform(0.002, 0.02);
    // (Tilted so that the joint stays on the side the normal points to.)
    let beta = rng.uniform(-0.3, 0.0);
    let rate = rng.uniform(0.2, 0.8) / l;
    let law = rng.pick(&["newton", "poisson", "energetic"]);
    let damping = if rng.uniform(0.0, 1.0) < 0.5 {
        "[damping]\nmass_coefficient = 0.2\nstiffness_coefficient = 2e-5\n"
    } else {
        ""
    };
    let friction = if rng.uniform(0.0, 1.0) < 0.5 {
        "[friction]\ncoulomb_torque = 0.02\nstatic_torque = 0.03\nviscous = 0.005\n"
    } else {
        ""
    };
    // (The order of the draws fixes the cases the test's comments describe.)
    let hub = rng.uniform(0.05, 1.0);
    format!(
        r#"
{arm}
[discretization]
elements = {elements}

[simulation]
duration = 0.08
sample_rate = 2000.0
integrator = "exact"
rtol = 1e-12
atol = 1e-14

{damping}{friction}
[[stop]]
kind = "wall"
point = [{l}, {d}]
normal = [{nx:e}, {ny:e}]
restitution = {e}
friction_coefficient = {mu}
restitution_law = "{law}"
"#,
        arm = common::impulse_rotor(hub, &rate.to_string()),
        elements = rng.pick(&[3usize, 4, 6, 10]),
        nx = beta.sin(),
        ny = -beta.cos(),
        e = rng.uniform(0.0, 1.0),
        mu = rng.uniform(0.0, 0.6),
    )
}

#[test]
fn random_wall_strikes_match_dop853_on_their_first_impacts() {
    // The safe-step march must find the same first impacts as DOP853's dense output (a
    // missed or spurious root shows as a different time or count); later sub-impacts part
    // by ~10× per impact (module docs of `dynamics::recontact`), so two are compared.
    let mut rng = common::Rng::new(0x5eed_0a11);
    let mut trains = 0;
    for case in 0..24 {
        let text = random_wall(&mut rng);
        eprintln!("case {case}");
        let (exact, dop) = compare(&text, 1, 1e-12);
        let (ie, id) = (&exact.summary.impacts, &dop.summary.impacts);
        // (Measured: the first impacts 6e-15 s apart at most, the counts equal in every
        // case — 1 to 54 impacts, some trains ending held on RADAU5.)
        assert_eq!(ie.len(), id.len(), "case {case}");
        if ie.len() >= 2 {
            trains += 1;
            assert!(
                (ie[1].time - id[1].time).abs() < 1e-9,
                "case {case}: second impact {} vs {}",
                ie[1].time,
                id[1].time
            );
        }
    }
    assert!(trains >= 4, "{trains} cases with more than one impact");
}

#[test]
fn random_re_contacts_match_dop853_on_their_first_impacts() {
    // `scenarios/recontact.toml` with a random ball (0.1–2 kg, radius 0–5 mm), restitution
    // e ∈ [0, 0.8], tip speed 0.3–1 m/s, rotor 0.1–1 kg m², face 5–20 mm, 4 to 10 elements,
    // for 0.1 s: the first re-contact at the same time as DOP853's (measured: 1e-13 s apart).
    let base = shipped("recontact.toml").replace("duration = 0.3 ", "duration = 0.1 ");
    let mut rng = common::Rng::new(0xba11);
    let mut struck = 0;
    for case in 0..12 {
        // (key, its value in the file, the drawn one), drawn in this order.
        let draws = [
            ("mass", "0.5 ", rng.uniform(0.1, 2.0).to_string() + " "),
            ("radius", "0.0 ", rng.uniform(0.0, 0.005).to_string() + " "),
            (
                "restitution",
                "0.0 ",
                rng.uniform(0.0, 0.8).to_string() + " ",
            ),
            (
                "joint_rate",
                "1.0482758620689655 ",
                (rng.uniform(0.3, 1.0) / 0.725).to_string() + " ",
            ),
            (
                "hub_inertia",
                "0.5 ",
                rng.uniform(0.1, 1.0).to_string() + " ",
            ),
            (
                "face_half_width",
                "0.01 ",
                rng.uniform(0.005, 0.02).to_string() + " ",
            ),
            (
                "elements",
                "10\n",
                rng.pick(&[4usize, 6, 10]).to_string() + "\n",
            ),
        ];
        let text = draws.iter().fold(base.clone(), |t, (key, old, new)| {
            let from = format!("{key} = {old}");
            assert!(t.contains(&from), "recontact.toml has no `{from}`");
            t.replace(&from, &format!("{key} = {new}"))
        });
        eprintln!("case {case}");
        let exact = run(&with_integrator(&text, "exact"));
        let dop = run(&with_integrator(&text, "dop853"));
        let (se, sd) = (&exact.summary, &dop.summary);
        assert!(se.failure.is_none() && sd.failure.is_none(), "case {case}");
        assert!(
            se.energy_balance_error < 1e-9,
            "case {case}: {}",
            se.energy_balance_error
        );
        assert!(se.momentum_balance_error < 1e-9, "case {case}");
        eprintln!(
            "impacts exact {} dop853 {}",
            se.impacts.len(),
            sd.impacts.len()
        );
        assert_eq!(se.impacts.is_empty(), sd.impacts.is_empty(), "case {case}");
        if let (Some(a), Some(b)) = (se.impacts.first(), sd.impacts.first()) {
            struck += 1;
            eprintln!("first {:.15} vs {:.15}", a.time, b.time);
            assert!(
                (a.time - b.time).abs() < 1e-11,
                "case {case}: {} vs {}",
                a.time,
                b.time
            );
            assert!(
                (a.normal_impulse - b.normal_impulse).abs() < 1e-6 * b.normal_impulse.abs(),
                "case {case}"
            );
        }
    }
    assert!(struck >= 4, "{struck} cases with a re-contact");
}

#[test]
fn re_contact_on_40_elements_with_every_mode_matches_dop853() {
    // Beyond 20 elements the exact propagator keeps the lowest 40 modes by default. Its
    // projection of the state after the plastic strike is the reduced model's (Galerkin)
    // state, whose face moves 1.6e-3 m/s towards the ball: the reduced model strikes it
    // again at once (1.7e-12 s, Λn = 3.9e-4 N s, where the FE model's first return comes at
    // 4.0e-8 s with 5.1e-8 N s), and its later sub-impacts differ (module docs of
    // `dynamics::exact`, "Fine meshes"). With every mode kept the exact propagation gives
    // DOP853's own train.
    let text = shipped("recontact.toml")
        .replace("duration = 0.3 ", "duration = 0.002 ")
        .replace("elements = 10\n", "elements = 40\n");
    let full = text.replace("[simulation]\n", "[simulation]\nmodes = 100000\n");
    let exact = run(&with_integrator(&full, "exact"));
    let dop = run(&with_integrator(&text, "dop853"));
    assert_eq!(exact.summary.modes, None);
    let pairs = exact.summary.impacts.iter().zip(&dop.summary.impacts);
    for (k, (a, b)) in pairs.take(3).enumerate() {
        eprintln!("impact {k}: {:e} vs {:e} s", a.time, b.time);
        // (Measured: 1e-15 s at the first, 3e-12 s after the held phases on RADAU5.)
        assert!(
            (a.time - b.time).abs() < 1e-10,
            "impact {k}: {a:?} vs {b:?}"
        );
        assert!(
            (a.normal_impulse - b.normal_impulse).abs() < 1e-5 * b.normal_impulse,
            "impact {k}: {a:?} vs {b:?}"
        );
    }
}
