//! Issue 11, class 3: the impulsive solutions tend smoothly to their limits.
//!
//! Bug: the continuous contact impulse of a capture collapsed to 0 for an object of
//! m_ob ≥ 1e16 kg (the FE one gave 0.42 N s, a fixed object 0.418 N s), and was 6 % off
//! at 1e15: it was formed as m_ob Δv_ob, where Δv_ob = m_e v/(m_e + m_ob) is below the
//! ulp of v_ob. Both solvers now work in mass fractions and mobilities (module docs of
//! `flexarm::impulse`), and the limits are checked here against independent answers:
//!
//! * m_ob → ∞ against `ObjectInertia::Fixed` (relative error ≤ 1e-12 at m_ob = 1e20);
//! * m_ob → 0 against `ObjectInertia::Mass(0.0)`;
//! * J_r → ∞ against a locked joint, solved independently: a dense solve of the
//!   inertial-frame impulse–momentum equations (continuous) and of the FE equations
//!   without the hub row (FE);
//! * J_r → 0 against J_r = 0 (a deflected link keeps the hub row regular).

mod common;

use common::{Rng, dense_solve, random_problem};
use flexarm::impulse::fe::FrozenArm;
use flexarm::impulse::{Contact, ImpulseProblem, Outcome, Tangential, solve_continuous, solve_fe};
use flexarm::model::{ObjectInertia, to_inertial, to_rotating};

/// The limit's tolerance: relative to the size of each group of quantities.
const TOL: f64 = 1e-12;

/// ‖a − b‖∞/‖b‖∞ over the velocities (the joint rate times l) and, separately, over the
/// impulses of two outcomes; the larger of the two.
fn rel_error(a: &Outcome, b: &Outcome, l: f64) -> f64 {
    let velocities = |o: &Outcome| {
        [
            o.joint_rate * l,
            o.tip_rate,
            o.object_velocity[0],
            o.object_velocity[1],
        ]
    };
    let impulses = |o: &Outcome| {
        [
            o.contact_impulse[0],
            o.contact_impulse[1],
            o.joint_reaction_impulse[0],
            o.joint_reaction_impulse[1],
        ]
    };
    let group = |x: [f64; 4], y: [f64; 4]| {
        let norm = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let diff = x
            .iter()
            .zip(&y)
            .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
        if norm == 0.0 { diff } else { diff / norm }
    };
    group(velocities(a), velocities(b)).max(group(impulses(a), impulses(b)))
}

/// Relative error of two coefficient or nodal vectors.
fn rel_error_vec(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().max(b.len());
    let at = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(0.0);
    let norm = (0..n).fold(0.0f64, |m, i| m.max(at(b, i).abs()));
    let diff = (0..n).fold(0.0f64, |m, i| m.max((at(a, i) - at(b, i)).abs()));
    if norm == 0.0 { diff } else { diff / norm }
}

/// Problems that engage every direction: random deflected, moving, rotated arms with
/// impressed impulses on the arm, under each contact law (and the paper's capture).
fn problems(seed: u64, count: usize) -> Vec<ImpulseProblem> {
    let mut rng = Rng::new(seed);
    let mut out = vec![ImpulseProblem::paper()];
    while out.len() < count {
        let mut p = random_problem(&mut rng, common::Impulses::All);
        // A fixed object takes no impressed impulse (its limit m → ∞ ignores it).
        p.event.impulses.object = [0.0, 0.0];
        out.push(p);
    }
    out
}

fn with_object(p: &ImpulseProblem, inertia: ObjectInertia) -> ImpulseProblem {
    let mut q = p.clone();
    q.object.inertia = inertia;
    q
}

fn with_hub(p: &ImpulseProblem, hub_inertia: f64) -> ImpulseProblem {
    let mut q = p.clone();
    q.arm.hub_inertia = hub_inertia;
    q
}

#[test]
fn regression_heavy_object_capture_keeps_its_contact_impulse() {
    // The numbers: the paper's capture with m_ob = 1e15 … 1e20 kg. Λ_y0 must be
    // m_e m_ob v/(m_e + m_ob) → m_e·0.76 = 0.418 N s (continuous), and the FE one its
    // fixed-object value 0.42148 N s at N = 10.
    let fixed = with_object(&ImpulseProblem::paper(), ObjectInertia::Fixed);
    let fixed_c = solve_continuous(&fixed).unwrap().outcome;
    let fixed_f = solve_fe(&fixed, 10).unwrap().outcome;
    assert!((fixed_c.contact_impulse[1] - 0.418).abs() <= 4.0 * f64::EPSILON);
    for m in [1e15, 1e16, 1e17, 1e20] {
        let p = with_object(&ImpulseProblem::paper(), ObjectInertia::Mass(m));
        let c = solve_continuous(&p).unwrap().outcome;
        let exact = 0.55 * 0.76 * (m / (m + 0.55));
        assert!(
            (c.contact_impulse[1] - exact).abs() <= 4.0 * f64::EPSILON * exact,
            "m_ob = {m:e}: Λ = {}",
            c.contact_impulse[1]
        );
        let f = solve_fe(&p, 10).unwrap().outcome;
        let err = (f.contact_impulse[1] - fixed_f.contact_impulse[1]).abs();
        assert!(err <= 0.55 / m + 1e-15, "m_ob = {m:e}: FE Λ off by {err:e}");
    }
}

#[test]
fn heavy_object_tends_to_the_fixed_object() {
    let mut worst = [0.0f64; 2];
    for (i, p) in problems(11, 40).iter().enumerate() {
        let l = p.arm.length;
        let fixed = with_object(p, ObjectInertia::Fixed);
        let heavy = with_object(p, ObjectInertia::Mass(1e20));
        let (cf, ch) = (
            solve_continuous(&fixed).unwrap(),
            solve_continuous(&heavy).unwrap(),
        );
        let e = rel_error(&ch.outcome, &cf.outcome, l).max(rel_error_vec(
            &ch.deflection_rate.coefficients,
            &cf.deflection_rate.coefficients,
        ));
        assert!(
            e <= TOL,
            "case {i} continuous: {e:e}\n{:?}\n{:?}",
            ch.outcome,
            cf.outcome
        );
        worst[0] = worst[0].max(e);
        for n in [1, 4, 10] {
            let (ff, fh) = (solve_fe(&fixed, n).unwrap(), solve_fe(&heavy, n).unwrap());
            let e = rel_error(&fh.outcome, &ff.outcome, l)
                .max(rel_error_vec(&fh.velocities, &ff.velocities));
            assert!(e <= TOL, "case {i} FE N = {n}: {e:e}");
            worst[1] = worst[1].max(e);
        }
    }
    eprintln!(
        "m_ob = 1e20 against fixed: continuous {:.1e}, FE {:.1e}",
        worst[0], worst[1]
    );
}

#[test]
fn the_approach_to_the_fixed_object_is_smooth() {
    // The deviation from the fixed object decays like 1/m_ob down to rounding, with no
    // jump where the old formula lost its digits (1e15 … 1e16): once m_ob outweighs the
    // arm (error < 1 %), each decade divides the error by 10, down to rounding.
    for p in &problems(5, 6)[1..] {
        let l = p.arm.length;
        let fixed = with_object(p, ObjectInertia::Fixed);
        let (fixed_c, fixed_f) = (
            solve_continuous(&fixed).unwrap().outcome,
            solve_fe(&fixed, 6).unwrap().outcome,
        );
        let mut last = [f64::INFINITY; 2];
        for k in 0..=24 {
            let q = with_object(p, ObjectInertia::Mass(10f64.powi(k)));
            let errors = [
                rel_error(&solve_continuous(&q).unwrap().outcome, &fixed_c, l),
                rel_error(&solve_fe(&q, 6).unwrap().outcome, &fixed_f, l),
            ];
            for (s, e) in errors.iter().enumerate() {
                if last[s] >= 1e-2 {
                    // m_ob not yet large against the arm's effective masses: monotone.
                    assert!(*e <= last[s], "{s}: 1e{k}: {e:e} after {:e}", last[s]);
                } else {
                    // 1/m_ob, down to rounding.
                    let bound = 0.12 * last[s] + 2e-15;
                    assert!(*e <= bound, "{s}: 1e{k}: {e:e} after {:e}", last[s]);
                }
            }
            last = errors;
        }
    }
}

#[test]
fn light_object_tends_to_the_massless_object() {
    let mut worst = [0.0f64; 2];
    for (i, p) in problems(12, 40).iter().enumerate() {
        let l = p.arm.length;
        // A massless object may carry an impressed impulse only along a constrained
        // direction (a capture passes it on to the tip).
        let mut p = p.clone();
        if p.event.contact == Contact::Capture {
            p.event.impulses.object = [0.03, -0.02];
        }
        let zero = with_object(&p, ObjectInertia::Mass(0.0));
        let light = with_object(&p, ObjectInertia::Mass(1e-20));
        let (cz, cl) = (
            solve_continuous(&zero).unwrap(),
            solve_continuous(&light).unwrap(),
        );
        let e = rel_error(&cl.outcome, &cz.outcome, l).max(rel_error_vec(
            &cl.deflection_rate.coefficients,
            &cz.deflection_rate.coefficients,
        ));
        assert!(e <= TOL, "case {i} continuous: {e:e}");
        worst[0] = worst[0].max(e);
        for n in [1, 4, 10] {
            let (fz, fl) = (solve_fe(&zero, n).unwrap(), solve_fe(&light, n).unwrap());
            let e = rel_error(&fl.outcome, &fz.outcome, l)
                .max(rel_error_vec(&fl.velocities, &fz.velocities));
            assert!(e <= TOL, "case {i} FE N = {n}: {e:e}");
            worst[1] = worst[1].max(e);
        }
    }
    eprintln!(
        "m_ob = 1e-20 against 0: continuous {:.1e}, FE {:.1e}",
        worst[0], worst[1]
    );
}

#[test]
fn vanishing_hub_inertia_tends_to_a_massless_hub() {
    let mut worst = [0.0f64; 2];
    for (i, p) in problems(13, 40).iter().enumerate().skip(1) {
        // (The paper's straight link has no hub inertia left at J_r = 0: q̇1 is then
        // undetermined in the continuous model; the random links are deflected.)
        let l = p.arm.length;
        let (zero, small) = (with_hub(p, 0.0), with_hub(p, 1e-20));
        let (cz, cs) = (
            solve_continuous(&zero).unwrap(),
            solve_continuous(&small).unwrap(),
        );
        let e = rel_error(&cs.outcome, &cz.outcome, l).max(rel_error_vec(
            &cs.deflection_rate.coefficients,
            &cz.deflection_rate.coefficients,
        ));
        assert!(e <= TOL, "case {i} continuous: {e:e}");
        worst[0] = worst[0].max(e);
        for n in [1, 4, 10] {
            let (fz, fs) = (solve_fe(&zero, n).unwrap(), solve_fe(&small, n).unwrap());
            let e = rel_error(&fs.outcome, &fz.outcome, l)
                .max(rel_error_vec(&fs.velocities, &fz.velocities));
            assert!(e <= TOL, "case {i} FE N = {n}: {e:e}");
            worst[1] = worst[1].max(e);
        }
    }
    eprintln!(
        "J_r = 1e-20 against 0: continuous {:.1e}, FE {:.1e}",
        worst[0], worst[1]
    );
}

/// The contact law's targets for g⁺ in rotating (t, n) components (None: free).
fn targets(contact: Contact, g_minus: [f64; 2]) -> [Option<f64>; 2] {
    match contact {
        Contact::Capture => [Some(0.0), Some(0.0)],
        Contact::Collision {
            restitution,
            tangential,
        } => [
            (tangential == Tangential::Stick).then_some(0.0),
            Some(-restitution * g_minus[1]),
        ],
        Contact::Free => [None, None],
    }
}

/// The rows of the contact law: for each direction c, either g⁺_c = target (`rel` is
/// the row of the unknowns' part of g⁺_c, `known` its known part) or Λ_c = 0 (`lambda`
/// is the column of Λ_c).
fn contact_rows(
    p: &ImpulseProblem,
    g_minus: [f64; 2],
    rel: [Vec<f64>; 2],
    known: [f64; 2],
    lambda: [usize; 2],
) -> Vec<(Vec<f64>, f64)> {
    let size = rel[0].len();
    targets(p.event.contact, g_minus)
        .iter()
        .enumerate()
        .map(|(c, t)| match t {
            Some(r) => (rel[c].clone(), r - known[c]),
            None => {
                let mut row = vec![0.0; size];
                row[lambda[c]] = 1.0;
                (row, 0.0)
            }
        })
        .collect()
}

/// The continuous arm with its joint locked (q̇1⁺ = q̇1⁻), from the impulse–momentum
/// equations in rotating components: unknowns [u⁺, v_t⁺, v_n⁺, Λ_t, Λ_n]. The joint and
/// the tangential tip impulse go into the bearing; the normal pair is Eq. (22).
fn continuous_locked(p: &ImpulseProblem) -> (f64, [f64; 2], [f64; 2]) {
    let ObjectInertia::Mass(m) = p.object.inertia else {
        unreachable!()
    };
    let (arm, st, imp) = (&p.arm, &p.state, &p.event.impulses);
    let l = arm.length;
    let q6 = st.deflection.eval(l);
    let u_m = l * st.joint_rate + st.deflection_rate.eval(l);
    let v = to_rotating(st.joint_angle, p.object.velocity);
    let i_ob = to_rotating(st.joint_angle, imp.object);
    let tip_t = -q6 * st.joint_rate; // the locked tip's tangential velocity
    let mut a = vec![vec![0.0; 5]; 5];
    let mut b = vec![0.0; 5];
    // m_e Δu = I_tip − Λ_n.
    a[0] = vec![arm.tip_mass, 0.0, 0.0, 0.0, 1.0];
    b[0] = arm.tip_mass * u_m + imp.tip;
    // m Δv = Λ + I.
    a[1] = vec![0.0, m, 0.0, -1.0, 0.0];
    b[1] = m * v[0] + i_ob[0];
    a[2] = vec![0.0, 0.0, m, 0.0, -1.0];
    b[2] = m * v[1] + i_ob[1];
    let g = [v[0] - tip_t, v[1] - u_m];
    let rel = [
        vec![0.0, 1.0, 0.0, 0.0, 0.0],
        vec![-1.0, 0.0, 1.0, 0.0, 0.0],
    ];
    // g⁺_t = v_t⁺ − tip_t, g⁺_n = v_n⁺ − u⁺.
    for (k, (row, r)) in contact_rows(p, g, rel, [-tip_t, 0.0], [3, 4])
        .into_iter()
        .enumerate()
    {
        a[3 + k] = row;
        b[3 + k] = r;
    }
    let x = dense_solve(a, b);
    let tip_rate = x[0] - l * st.joint_rate;
    (tip_rate, [x[1], x[2]], [x[3], x[4]])
}

/// The FE arm with its joint locked: the FE impulse–momentum equations in absolute
/// coordinates without the hub row (U₀ = q̇1 fixed), solved densely with the object and
/// the contact law. Returns (tip rate, v_ob⁺, Λ) in rotating components.
fn fe_locked(p: &ImpulseProblem, n_el: usize) -> (f64, [f64; 2], [f64; 2]) {
    let ObjectInertia::Mass(m) = p.object.inertia else {
        unreachable!()
    };
    let frozen = FrozenArm::new(&p.arm, &p.state.deflection, n_el).unwrap();
    let mesh = &frozen.mesh;
    let (n, tip, q6) = (mesh.dofs(), mesh.tip(), frozen.q6);
    let st = &p.state;
    let imp = &p.event.impulses;
    let mut v_rel = mesh.interpolate(&st.deflection_rate);
    v_rel[0] = st.joint_rate;
    let u_m = mesh.relative_to_absolute(&v_rel);
    let mut f = mesh.load_vector(&imp.distributed);
    f[tip] += imp.tip;
    let v = to_rotating(st.joint_angle, p.object.velocity);
    let i_ob = to_rotating(st.joint_angle, imp.object);
    // Unknowns: U_1 … U_{n−1}, v_t, v_n, Λ_t, Λ_n.
    let r = n - 1;
    let size = r + 4;
    let mut a = vec![vec![0.0; size]; size];
    let mut b = vec![0.0; size];
    for i in 1..n {
        for j in 1..n {
            a[i - 1][j - 1] = frozen.mass.get(i, j);
            b[i - 1] += frozen.mass.get(i, j) * u_m[j];
        }
        b[i - 1] += f[i];
    }
    a[tip - 1][r + 3] = 1.0; // the arm receives −Λ_n at the tip
    a[r][r] = m;
    a[r][r + 2] = -1.0;
    b[r] = m * v[0] + i_ob[0];
    a[r + 1][r + 1] = m;
    a[r + 1][r + 3] = -1.0;
    b[r + 1] = m * v[1] + i_ob[1];
    let tip_t = -q6 * u_m[0];
    let g = [v[0] - tip_t, v[1] - u_m[tip]];
    let mut rel_t = vec![0.0; size];
    rel_t[r] = 1.0;
    let mut rel_n = vec![0.0; size];
    rel_n[r + 1] = 1.0;
    rel_n[tip - 1] = -1.0;
    let rows = contact_rows(p, g, [rel_t, rel_n], [-tip_t, 0.0], [r + 2, r + 3]);
    for (k, (row, target)) in rows.into_iter().enumerate() {
        a[r + 2 + k] = row;
        b[r + 2 + k] = target;
    }
    let x = dense_solve(a, b);
    let tip_rate = x[tip - 1] - p.arm.length * st.joint_rate;
    (tip_rate, [x[r], x[r + 1]], [x[r + 2], x[r + 3]])
}

#[test]
fn heavy_hub_tends_to_a_locked_joint() {
    let mut worst = [0.0f64; 2];
    let mut cases = problems(14, 40);
    // Both tangential laws and a frictionless collision are among the random cases;
    // make sure of a stick collision too.
    cases[1].event.contact = Contact::Collision {
        restitution: 0.5,
        tangential: Tangential::Stick,
    };
    for (i, p) in cases.iter().enumerate() {
        let mut p = p.clone();
        p.event.impulses.object = [0.01, -0.02];
        let heavy = with_hub(&p, 1e20);
        let q1 = p.state.joint_angle;
        let compare = |o: &Outcome, (tip_rate, v, lambda): (f64, [f64; 2], [f64; 2])| {
            let reference = Outcome {
                joint_rate: p.state.joint_rate,
                tip_rate,
                object_velocity: to_inertial(q1, v),
                contact_impulse: to_inertial(q1, lambda),
                // (The bearing's reaction is not part of the locked reference.)
                joint_reaction_impulse: o.joint_reaction_impulse,
                ..o.clone()
            };
            rel_error(o, &reference, p.arm.length)
        };
        let c = solve_continuous(&heavy).unwrap().outcome;
        let e = compare(&c, continuous_locked(&p));
        assert!(e <= TOL, "case {i} continuous: {e:e}");
        worst[0] = worst[0].max(e);
        for n in [1, 4, 10] {
            let f = solve_fe(&heavy, n).unwrap().outcome;
            let e = compare(&f, fe_locked(&p, n));
            assert!(e <= TOL, "case {i} FE N = {n}: {e:e}");
            worst[1] = worst[1].max(e);
        }
    }
    eprintln!(
        "J_r = 1e20 against a locked joint: continuous {:.1e}, FE {:.1e}",
        worst[0], worst[1]
    );
}

#[test]
fn the_locked_references_are_the_solvers_at_an_ordinary_hub() {
    // The dense references above, with the hub row restored, would be the solvers
    // themselves; without it, they agree with the solvers at a hub 1e12 times the arm's
    // inertia to about that ratio — a check of the references, not of the limit.
    let p = &problems(15, 5)[3];
    let heavy = with_hub(p, 1e12 * p.arm.rigid_inertia());
    let c = solve_continuous(&heavy).unwrap().outcome;
    let (tip_rate, v, _) = continuous_locked(p);
    assert!((c.tip_rate - tip_rate).abs() <= 1e-9 * (1.0 + tip_rate.abs()));
    assert!((to_rotating(p.state.joint_angle, c.object_velocity)[1] - v[1]).abs() <= 1e-9);
    let f = solve_fe(&heavy, 4).unwrap().outcome;
    let (tip_rate, _, _) = fe_locked(p, 4);
    assert!((f.tip_rate - tip_rate).abs() <= 1e-9 * (1.0 + tip_rate.abs()));
}
