//! The impulsive motion of the geometrically exact link ([`CableEquations`], an ANCF
//! cable clamped to the hub) at any configuration, deformed or not.
//!
//! # Formulation
//! The same impulsive constraints and impressed impulses as the FE model
//! ([`super::fe`]), applied to the cable's exact kinetic energy. With p the cable's
//! generalized coordinates (λ, q1, r_1, r'_1, …) frozen during the event, Lagrange's
//! impulsive equations are M(p) Δṗ = JᵀF_X + ι e_{q1}: F_X the impulses on the inertial
//! nodal coordinates, ι the hub's torque impulse; [`CableEquations::impulse_response`]
//! solves them in O(N).
//!
//! * Pre-event state: the FE state of the problem (`state.deflection`, `state.deflection_rate`,
//!   the joint angle and rate, Hermite-interpolated on the mesh) mapped to the cable by
//!   [`CableEquations::state_from_linear`] — nodes at (x_j, w_j), slopes (1, w'_j) in the hub
//!   frame, their inertial velocities. Exact at the straight configuration; for a deformed
//!   one, the FE state's first-order kinematics.
//! * Impressed impulses: `joint` on the hub; `tip` along the hub frame's e⊥(q1) on the tip
//!   node; the distributed `I_w(x)` along e⊥ through the consistent load vector (the Hermite
//!   shape functions are the cable's, so the load vector's entry k acts on the k-th
//!   nodal pair of X).
//! * Contact: the tip velocity in the hub frame's (t, n) = (e, e⊥) components is
//!   G ṗ (G the rows e·ṙ_N, e⊥·ṙ_N), the arm's tip mobility W = G M⁻¹ Gᵀ (two impulse
//!   responses, 2×2 symmetric), and the contact problem is the FE model's (the same
//!   `solve_contact` of the [module](super): the velocity targets of the contact law, or
//!   the Coulomb impact process of [`super::process`] with this W). Unlike the FE model
//!   the tangential direction is mobile at the straight configuration too (the link's
//!   axial coordinates are free during the impulse: W_tt ≈ 1/(ρAl + m_e)), and it couples
//!   to the normal one when the link is bent (`tests/geometrically_exact.rs` measures
//!   what that does to a stick collision).
//! * Joint reaction: the change of the arm's linear momentum P = Σ_k (∫ρA S_k) Ẋ_k +
//!   m_e ṙ_N minus the external impulses on it (−Λ at the tip, the impressed tip and
//!   distributed impulses).
//!
//! # Checks
//! At the straight configuration the transverse block of M(p) is the `linear` FE model's
//! (the cable's module docs) and a transverse event leaves the axial coordinates at rest,
//! so every reported quantity equals [`super::solve_fe`]'s to rounding
//! (`tests/cable_link.rs`, capture and collision); angular momentum about the joint is
//! conserved without external impulse, and energy is conserved by an elastic
//! frictionless collision (tested at a bent configuration).

use super::{ImpulseError, ImpulseProblem, Outcome, solve_contact, with_detachment};
use crate::beam::Mesh;
use crate::dynamics::cable::CableEquations;
use crate::model::{ObjectInertia, Polynomial, to_inertial};

/// The event on the cable.
#[derive(Debug, Clone, PartialEq)]
pub struct CableEventSolution {
    /// The reported quantities (the FE solution's meaning, the cable's values).
    pub outcome: Outcome,
    /// The cable's configuration p during the event.
    pub positions: Vec<f64>,
    /// The post-event velocities ṗ⁺.
    pub velocities: Vec<f64>,
}

/// Solves the event of `problem` on the cable `eq` (built with the pre-event tip mass,
/// the end effector alone).
pub fn solve_cable_event(
    problem: &ImpulseProblem,
    eq: &CableEquations,
) -> Result<CableEventSolution, ImpulseError> {
    with_detachment(
        problem,
        |p| solve_without_detachment(p, eq),
        |s| s.outcome.contact_impulse,
    )
}

fn link(e: crate::dynamics::cable::CableError) -> ImpulseError {
    ImpulseError::Indeterminate(format!("geometrically exact link: {e}"))
}

fn solve_without_detachment(
    problem: &ImpulseProblem,
    eq: &CableEquations,
) -> Result<CableEventSolution, ImpulseError> {
    let arm = &problem.arm;
    let state = &problem.state;
    let imp = &problem.event.impulses;
    let n = eq.dofs();
    let mesh = Mesh::new(arm.length, eq.elements());
    let q1 = state.joint_angle;
    let (s, c) = q1.sin_cos();
    let (e, e_perp) = ([c, s], [-s, c]);

    // Pre-event state from the FE interpolation of w and ẇ.
    let mut q = mesh.interpolate(&state.deflection);
    q[0] = q1;
    let mut v = mesh.interpolate(&state.deflection_rate);
    v[0] = state.joint_rate;
    let (p, v_m) = eq.state_from_linear(&q, &v).map_err(link)?;

    // Impressed impulses on X: the tip's along e⊥, the distributed one's load vector.
    let mut f = vec![0.0; n];
    let load = mesh.load_vector(&imp.distributed);
    for (k, lk) in load.iter().enumerate() {
        f[2 * k] += lk * e_perp[0];
        f[2 * k + 1] += lk * e_perp[1];
    }
    f[n - 4] += imp.tip * e_perp[0];
    f[n - 3] += imp.tip * e_perp[1];
    let v_star: Vec<f64> = if imp.joint == 0.0 && f.iter().all(|x| *x == 0.0) {
        v_m.clone()
    } else {
        let dv = eq.impulse_response(&p, imp.joint, &f).map_err(link)?;
        v_m.iter().zip(&dv).map(|(a, b)| a + b).collect()
    };

    // Tip mobility in (t, n): responses to unit tip impulses along e and e⊥.
    let unit = |d: [f64; 2]| {
        let mut g = vec![0.0; n];
        g[n - 4] = d[0];
        g[n - 3] = d[1];
        eq.impulse_response(&p, 0.0, &g).map_err(link)
    };
    let (y_t, y_n) = (unit(e)?, unit(e_perp)?);
    let tip = |u: &[f64]| {
        let r = [u[n - 4], u[n - 3]];
        [
            e[0] * r[0] + e[1] * r[1],
            e_perp[0] * r[0] + e_perp[1] * r[1],
        ]
    };
    let (wt, wn) = (tip(&y_t), tip(&y_n));
    let coupling = 0.5 * (wt[1] + wn[0]);
    let mobility = [[wt[0], coupling], [coupling, wn[1]]];
    let tip_velocity = tip(&v_star);
    let tip_velocity_m = tip(&v_m);

    let (_, out, impact) = solve_contact(problem, mobility, tip_velocity, tip_velocity_m)?;
    let lambda = out.impulse;
    // ṗ⁺ = ṗ* − M⁻¹Gᵀ Λ (the tip receives −Λ).
    let v_p: Vec<f64> = (0..n)
        .map(|i| v_star[i] - lambda[0] * y_t[i] - lambda[1] * y_n[i])
        .collect();

    // Joint reaction: ΔP of the arm minus the external impulses on it (inertial).
    let density = mesh.load_vector(&Polynomial::new(vec![arm.linear_density]));
    let x_m = eq.inertial_velocities(&p, &v_m);
    let x_p = eq.inertial_velocities(&p, &v_p);
    let momentum = |xd: &[f64]| {
        let mut m = [0.0; 2];
        for (k, rho) in density.iter().enumerate() {
            m[0] += rho * xd[2 * k];
            m[1] += rho * xd[2 * k + 1];
        }
        m[0] += eq.tip_mass() * xd[n - 4];
        m[1] += eq.tip_mass() * xd[n - 3];
        m
    };
    let (p_m, p_p) = (momentum(&x_m), momentum(&x_p));
    let lambda_i = to_inertial(q1, lambda);
    let applied = imp.tip + imp.distributed.integral(arm.length);
    let reaction = [
        p_p[0] - p_m[0] + lambda_i[0] - applied * e_perp[0],
        p_p[1] - p_m[1] + lambda_i[1] - applied * e_perp[1],
    ];

    let r_tip = eq.tip_position(&p);
    let object_energy = |v: [f64; 2]| match problem.object.inertia {
        ObjectInertia::Mass(m) => 0.5 * m * (v[0] * v[0] + v[1] * v[1]),
        ObjectInertia::Fixed => 0.0,
    };
    let object_moment = |v: [f64; 2]| match problem.object.inertia {
        ObjectInertia::Mass(m) => m * (r_tip[0] * v[1] - r_tip[1] * v[0]),
        ObjectInertia::Fixed => 0.0,
    };
    let v_ob_p = to_inertial(q1, out.object_velocity);
    let outcome = Outcome {
        joint_rate: v_p[1],
        tip_rate: eq.tip_deflection_rate(&p, &v_p),
        object_velocity: v_ob_p,
        contact_impulse: lambda_i,
        joint_reaction_impulse: reaction,
        energy_before: eq.kinetic_energy(&p, &v_m) + object_energy(problem.object.velocity),
        energy_after: eq.kinetic_energy(&p, &v_p) + object_energy(v_ob_p),
        angular_momentum_before: eq.angular_momentum(&p, &v_m)
            + object_moment(problem.object.velocity),
        angular_momentum_after: eq.angular_momentum(&p, &v_p) + object_moment(v_ob_p),
        impact,
    };
    Ok(CableEventSolution {
        outcome: outcome.finite()?,
        positions: p,
        velocities: v_p,
    })
}
