//! The closed-form continuous solution against independent computations:
//! * a direct dense solve of the impulse–momentum (Jourdain) equations written in the
//!   *inertial* frame with the paper's constraint forms (Eqs. 7–8 and 20–22);
//! * the paper's Eq. (23) as printed, and Eq. (24) with its sign errors corrected —
//!   and a check that the printed Eq. (24) contradicts Eq. (26).

mod common;

use common::{Impulses, Rng, close, dense_solve, random_problem};
use flexarm::impulse::{Contact, ImpulseProblem, Tangential, solve_continuous};
use flexarm::model::ObjectInertia;

/// Unknowns [q̇1⁺, q̇6⁺, q̇2⁺, q̇3⁺, Λ_x0, Λ_y0] from the inertial-frame equations.
fn direct_solve(p: &ImpulseProblem) -> [f64; 6] {
    let arm = &p.arm;
    let (l, me, rho_a) = (arm.length, arm.tip_mass, arm.linear_density);
    let ObjectInertia::Mass(m) = p.object.inertia else {
        unreachable!()
    };
    let st = &p.state;
    let q1 = st.joint_angle;
    let (s, c) = q1.sin_cos();
    let q6 = st.deflection.eval(l);
    // ŵ² by 12-point midpoint-free Simpson on a fine grid (independent of Polynomial::integral).
    let k = 2000;
    let hs = l / k as f64;
    let w_sq: f64 = (0..=k)
        .map(|i| {
            let x = i as f64 * hs;
            let wt = if i == 0 || i == k {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            wt * st.deflection.eval(x).powi(2)
        })
        .sum::<f64>()
        * hs
        / 3.0;
    let d = arm.hub_inertia + rho_a * w_sq + me * q6 * q6;
    // Tip velocity Jacobian in inertial components, from Eqs. (7)–(8).
    let a1 = [-q6 * c - l * s, -q6 * s + l * c];
    let a6 = [-s, c];
    let n = [-s, c];
    let t = [c, s];
    let q1m = st.joint_rate;
    let q6m = st.deflection_rate.eval(l);
    let v = p.object.velocity;
    let imp = &p.event.impulses;
    let vtip_m = [a1[0] * q1m + a6[0] * q6m, a1[1] * q1m + a6[1] * q6m];
    let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
    let mut a = vec![vec![0.0; 6]; 6];
    let mut b = vec![0.0; 6];
    // Hub, Eq. (20): D Δq̇1 + m_e l (l Δq̇1 + Δq̇6) + Λ·a1 = J + I_tip n·a1.
    a[0] = vec![d + me * l * l, me * l, 0.0, 0.0, a1[0], a1[1]];
    b[0] = (d + me * l * l) * q1m + me * l * q6m + imp.joint + imp.tip * dot(n, a1);
    // Tip, Eq. (22): m_e (l Δq̇1 + Δq̇6) + Λ·a6 = I_tip.
    a[1] = vec![me * l, me, 0.0, 0.0, a6[0], a6[1]];
    b[1] = me * l * q1m + me * q6m + imp.tip;
    // Object: m Δq̇2 − Λ_x = I_x, m Δq̇3 − Λ_y = I_y.
    a[2] = vec![0.0, 0.0, m, 0.0, -1.0, 0.0];
    b[2] = m * v[0] + imp.object[0];
    a[3] = vec![0.0, 0.0, 0.0, m, 0.0, -1.0];
    b[3] = m * v[1] + imp.object[1];
    // Relative velocity rows: dir·(v_ob⁺ − v_tip⁺).
    let rel_row = |dir: [f64; 2]| vec![-dot(dir, a1), -dot(dir, a6), dir[0], dir[1], 0.0, 0.0];
    let g_m = [v[0] - vtip_m[0], v[1] - vtip_m[1]];
    match p.event.contact {
        Contact::Capture => {
            // Eqs. (7)–(8) with k = 0.
            a[4] = rel_row([1.0, 0.0]);
            a[5] = rel_row([0.0, 1.0]);
        }
        Contact::Collision {
            restitution,
            tangential,
        } => {
            a[4] = rel_row(n);
            b[4] = -restitution * dot(n, g_m);
            match tangential {
                Tangential::Stick => a[5] = rel_row(t),
                Tangential::Frictionless => a[5] = vec![0.0, 0.0, 0.0, 0.0, t[0], t[1]],
                Tangential::Coulomb { .. } => {
                    unreachable!("the reference covers the velocity-target laws")
                }
            }
        }
        Contact::Free => {
            a[4] = vec![0.0, 0.0, 0.0, 0.0, 1.0, 0.0];
            a[5] = vec![0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        }
    }
    let x = dense_solve(a, b);
    [x[0], x[1], x[2], x[3], x[4], x[5]]
}

#[test]
fn closed_form_equals_direct_solve_of_the_inertial_equations() {
    let mut rng = Rng::new(2004);
    for case in 0..400 {
        let p = random_problem(&mut rng, Impulses::All);
        let ours = solve_continuous(&p).unwrap().outcome;
        let x = direct_solve(&p);
        let tol = 1e-9;
        let ok = close(ours.joint_rate, x[0], tol)
            && close(ours.tip_rate, x[1], tol)
            && close(ours.object_velocity[0], x[2], tol)
            && close(ours.object_velocity[1], x[3], tol)
            && close(ours.contact_impulse[0], x[4], tol)
            && close(ours.contact_impulse[1], x[5], tol);
        assert!(
            ok,
            "case {case}: {:?}\nours {:?}\ndirect {x:?}",
            p.event.contact, ours
        );
    }
}

/// The paper's Eq. (23) as printed (capture, k = 0), with I_q1 − l I_q6 − ∫x I_w = J.
fn eq23(p: &ImpulseProblem) -> f64 {
    let (arm, st) = (&p.arm, &p.state);
    let l = arm.length;
    let ObjectInertia::Mass(mob) = p.object.inertia else {
        unreachable!()
    };
    let me = arm.tip_mass;
    let q6 = st.deflection.eval(l);
    let w2 = arm.linear_density * st.deflection.mul(&st.deflection).integral(l);
    let (s, c) = st.joint_angle.sin_cos();
    let den = (me + mob) * q6 * q6 + arm.hub_inertia + w2;
    let imp = &p.event.impulses;
    (me * q6 * q6 + arm.hub_inertia + w2) / den * st.joint_rate
        - mob * q6 * c / den * (p.object.velocity[0] + imp.object[0] / mob)
        - mob * q6 * s / den * (p.object.velocity[1] + imp.object[1] / mob)
        + imp.joint / den
}

/// Eq. (24) for the capture, as printed (`corrected = false`) or with its three sign
/// errors fixed: the sign of m_ob cos q1/(m_e + m_ob), of l²/D′ and of l/D′.
fn eq24(p: &ImpulseProblem, corrected: bool) -> f64 {
    let (arm, st) = (&p.arm, &p.state);
    let l = arm.length;
    let ObjectInertia::Mass(mob) = p.object.inertia else {
        unreachable!()
    };
    let me = arm.tip_mass;
    let q6 = st.deflection.eval(l);
    let w2 = arm.linear_density * st.deflection.mul(&st.deflection).integral(l);
    let (s, c) = st.joint_angle.sin_cos();
    let den = (me + mob) * q6 * q6 + arm.hub_inertia + w2;
    let m = me + mob;
    let imp = &p.event.impulses;
    let x2 = p.object.velocity[0] + imp.object[0] / mob;
    let x3 = p.object.velocity[1] + imp.object[1] / mob;
    // The paper's generalized impulses for a joint impulse J and a physical tip impulse:
    // I_q6 = I_tip and I_q1 − ∫x I_w = J + l I_tip.
    let i_q6 = imp.tip;
    let i_q1_minus_xiw = imp.joint + l * imp.tip;
    let flip = if corrected { -1.0 } else { 1.0 };
    (me * l / m - (me * q6 * q6 + arm.hub_inertia + w2) * l / den) * st.joint_rate
        + me / m * st.deflection_rate.eval(l)
        - (mob * s / m - mob * q6 * l * c / den) * x2
        - (flip * mob * c / m - mob * q6 * l * s / den) * x3
        + (1.0 / m - flip * l * l / den) * i_q6
        + flip * l / den * i_q1_minus_xiw
}

#[test]
fn paper_eq_23_and_corrected_eq_24_match_the_closed_form_for_captures() {
    let mut rng = Rng::new(23);
    let mut n = 0;
    while n < 200 {
        let mut p = random_problem(&mut rng, Impulses::All);
        if p.event.contact != Contact::Capture {
            continue;
        }
        p.event.impulses.distributed = flexarm::model::Polynomial::zero();
        n += 1;
        let ours = solve_continuous(&p).unwrap().outcome;
        assert!(
            close(ours.joint_rate, eq23(&p), 1e-11),
            "Eq. 23: {} vs {}",
            ours.joint_rate,
            eq23(&p)
        );
        assert!(
            close(ours.tip_rate, eq24(&p, true), 1e-11),
            "Eq. 24: {} vs {}",
            ours.tip_rate,
            eq24(&p, true)
        );
    }
}

#[test]
fn printed_eq_24_contradicts_eq_26() {
    // At rest, undeformed, q1 = 0: Eq. (26) says q̇6⁺ = m_ob q̇3⁻/(m_e + m_ob) > 0 for q̇3⁻ > 0 ...
    let mut p = ImpulseProblem::paper();
    let ours = solve_continuous(&p).unwrap().outcome.tip_rate;
    assert!(close(ours, 0.5 * -0.76 / 1.05, 1e-15));
    assert!(close(eq24(&p, true), ours, 1e-15));
    // ... while the printed signs give the opposite velocity.
    assert!(close(eq24(&p, false), -ours, 1e-15));
    p.object.velocity = [0.0, 0.3];
    assert!(eq24(&p, false) < 0.0 && solve_continuous(&p).unwrap().outcome.tip_rate > 0.0);
}
