//! The impulsive motion of the finite-element model (Section 5): N cubic Hermite
//! elements with consistent mass, the same impulsive constraints and Jourdain's
//! principle applied to the discretized kinetic energy (Eq. 15 with w = Nᵀd).
//!
//! # A well-conditioned formulation
//! In the paper's coordinates (q1 and the elastic nodal values d) the mass matrix
//! is an arrow matrix whose hub row couples to every node, and q̇1⁺ comes out as a
//! small difference of large numbers: the printed 15- and 20-element joint rates
//! (−1.10525e-9, −1.73e-12) are dominated by round-off (the exact FE values are
//! ≈ −1.1059e-9 and ≈ −1.1388e-12; `tests/table1.rs` establishes them in exact
//! rational arithmetic).
//!
//! We solve in *absolute* transverse velocities instead, U = v + q̇1·(r − e₀)
//! ([`Mesh`]): because the Hermite cubics reproduce the rigid rotation x·q̇1, the
//! link's kinetic energy is ½ Uᵀ M_b U with the plain consistent mass M_b, and the
//! clamp makes the root slope equal to q̇1. The mass matrix becomes banded
//! (half-bandwidth 3):
//!
//!   M = M_b + D e₀e₀ᵀ + m_e e_tip e_tipᵀ,   D = J_r + dᵀM_b d + m_e q6²  (Eq. 15's extra hub terms),
//!
//! which is the same matrix as the paper's up to a congruence, so the solution is
//! identical in exact arithmetic. A banded Cholesky factorization and solve (O(N))
//! then gives even the exponentially small q̇1⁺ to full precision: measured against
//! the exact rational FE solution, the relative error of q̇1⁺ is ≤ 1.2e-14 for
//! N = 5…40 without iterative refinement (`tests/table1.rs`), whereas a dense
//! double-precision solve in the paper's coordinates gives −1.10552e-9 at N = 15
//! (3.6e-4 relative error) and −1.016e-12 at N = 20 (11 %). [`SymBand`]'s
//! compensated-residual refinement is available but not needed here.
//!
//! The tip velocity in (t, n) is G U with G = [−q6 e₀ᵀ; e_tipᵀ], the arm's tip
//! mobility is W = G M⁻¹ Gᵀ (two banded solves), and the contact problem is solved
//! by [`super::contact`] — or, for Coulomb friction, as the impact process of
//! [`super::process`] with this full (non-diagonal when q6 ≠ 0) W.

use super::{ImpulseError, ImpulseProblem, Outcome, solve_contact, with_detachment};
use crate::beam::{Mesh, SymBand};
use crate::model::{ObjectInertia, Polynomial, to_inertial};

/// The FE solution.
#[derive(Debug, Clone, PartialEq)]
pub struct FeSolution {
    /// Number of elements N.
    pub elements: usize,
    /// The reported quantities.
    pub outcome: Outcome,
    /// Post-event velocities in the paper's (relative) coordinates, layout of
    /// [`Mesh`]: index 0 is q̇1⁺ (rad/s), then ẇ, ẇ' at nodes 1..N (m/s, rad/s).
    pub velocities: Vec<f64>,
    /// The nodal deflections d used (Hermite interpolation of w), m and rad.
    pub deflection: Vec<f64>,
}

/// The discretized arm frozen at the pre-impact configuration.
pub struct FrozenArm {
    /// The mesh.
    pub mesh: Mesh,
    /// Link mass M_b alone (absolute coordinates).
    pub link_mass: SymBand,
    /// Full mass matrix M in absolute coordinates.
    pub mass: SymBand,
    /// Its Cholesky factor.
    pub factor: crate::beam::BandCholesky,
    /// Nodal deflections d (relative), m and rad.
    pub deflection: Vec<f64>,
    /// Tip deflection q6, m.
    pub q6: f64,
}

impl FrozenArm {
    /// Assembles and factorizes the mass matrix at deflection w(x).
    pub fn new(
        arm: &crate::model::Arm,
        deflection: &Polynomial,
        elements: usize,
    ) -> Result<Self, ImpulseError> {
        if elements == 0 {
            return Err(ImpulseError::NoElements);
        }
        let mesh = Mesh::new(arm.length, elements);
        let link_mass = mesh.mass_matrix(arm.linear_density);
        let d = mesh.interpolate(deflection);
        let mut d_rel = d.clone();
        d_rel[0] = 0.0; // clamp: the relative root slope is zero
        let q6 = d_rel[mesh.tip()];
        let hub = arm.hub_inertia + link_mass.bilinear(&d_rel, &d_rel) + arm.tip_mass * q6 * q6;
        let mut mass = link_mass.clone();
        mass.add(0, 0, hub);
        mass.add(mesh.tip(), mesh.tip(), arm.tip_mass);
        let factor = mass.cholesky()?;
        Ok(Self {
            mesh,
            link_mass,
            mass,
            factor,
            deflection: d_rel,
            q6,
        })
    }

    /// M⁻¹ b.
    pub fn solve(&self, b: &[f64]) -> Vec<f64> {
        self.factor.solve(b)
    }

    /// Kinetic energy ½ Uᵀ M U of the arm, J.
    pub fn energy(&self, u: &[f64]) -> f64 {
        0.5 * self.mass.bilinear(u, u)
    }

    /// Angular momentum of the arm about the joint, rᵀ M U, kg m²/s.
    pub fn angular_momentum(&self, u: &[f64]) -> f64 {
        self.mass.bilinear(&self.mesh.rigid_rotation(), u)
    }
}

/// Solves the event for the FE model with `elements` elements.
pub fn solve_fe(problem: &ImpulseProblem, elements: usize) -> Result<FeSolution, ImpulseError> {
    with_detachment(
        problem,
        |p| solve_without_detachment(p, elements),
        |s| s.outcome.contact_impulse,
    )
}

fn solve_without_detachment(
    problem: &ImpulseProblem,
    elements: usize,
) -> Result<FeSolution, ImpulseError> {
    let arm = &problem.arm;
    let state = &problem.state;
    let imp = &problem.event.impulses;
    let q1 = state.joint_angle;
    let frozen = FrozenArm::new(arm, &state.deflection, elements)?;
    let mesh = frozen.mesh;
    let n = mesh.dofs();
    let tip = mesh.tip();
    let q6 = frozen.q6;

    // Pre-event velocities: Hermite interpolation of ẇ⁻, then absolute coordinates.
    let mut v_rel = mesh.interpolate(&state.deflection_rate);
    v_rel[0] = state.joint_rate;
    let u_m = mesh.relative_to_absolute(&v_rel);

    // Impressed impulses: J on the hub (root slope), I_tip on the tip, ∫N I_w.
    let mut f = mesh.load_vector(&imp.distributed);
    f[0] += imp.joint;
    f[tip] += imp.tip;
    let u_star: Vec<f64> = if f.iter().all(|v| *v == 0.0) {
        u_m.clone()
    } else {
        let du = frozen.solve(&f);
        u_m.iter().zip(&du).map(|(a, b)| a + b).collect()
    };

    // Tip mobility W = G M⁻¹ Gᵀ from y0 = M⁻¹e₀ and yt = M⁻¹e_tip.
    let mut e0 = vec![0.0; n];
    e0[0] = 1.0;
    let mut et = vec![0.0; n];
    et[tip] = 1.0;
    let y0 = frozen.solve(&e0);
    let yt = frozen.solve(&et);
    let coupling = 0.5 * (yt[0] + y0[tip]);
    let mobility = [[q6 * q6 * y0[0], -q6 * coupling], [-q6 * coupling, yt[tip]]];
    let tip_velocity = [-q6 * u_star[0], u_star[tip]];
    let tip_velocity_m = [-q6 * u_m[0], u_m[tip]];

    let (v_ob_m, out, impact) = solve_contact(problem, mobility, tip_velocity, tip_velocity_m)?;
    let lambda = out.impulse;

    // U⁺ = U* − M⁻¹Gᵀ Λ = U* + q6 Λ_t y0 − Λ_n yt.
    let u_p: Vec<f64> = (0..n)
        .map(|i| u_star[i] + q6 * lambda[0] * y0[i] - lambda[1] * yt[i])
        .collect();
    let v_p = mesh.absolute_to_relative(&u_p);

    // Joint reaction = change of the arm's linear momentum − external impulses on the arm.
    let density = mesh.load_vector(&Polynomial::new(vec![arm.linear_density]));
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let first_moment = dot(&density, &frozen.deflection) + arm.tip_mass * q6;
    let momentum = |u: &[f64]| {
        [
            -u[0] * first_moment,
            dot(&density, u) + arm.tip_mass * u[tip],
        ]
    };
    let (p_m, p_p) = (momentum(&u_m), momentum(&u_p));
    let applied_n = imp.tip + imp.distributed.integral(arm.length);
    let reaction = [
        p_p[0] - p_m[0] + lambda[0],
        p_p[1] - p_m[1] + lambda[1] - applied_n,
    ];

    let object_energy = |v: [f64; 2]| match problem.object.inertia {
        ObjectInertia::Mass(m) => 0.5 * m * (v[0] * v[0] + v[1] * v[1]),
        ObjectInertia::Fixed => 0.0,
    };
    let object_moment = |v: [f64; 2]| match problem.object.inertia {
        ObjectInertia::Mass(m) => m * (arm.length * v[1] - q6 * v[0]),
        ObjectInertia::Fixed => 0.0,
    };
    let outcome = Outcome {
        joint_rate: u_p[0],
        tip_rate: v_p[tip],
        object_velocity: to_inertial(q1, out.object_velocity),
        contact_impulse: to_inertial(q1, lambda),
        joint_reaction_impulse: to_inertial(q1, reaction),
        energy_before: frozen.energy(&u_m) + object_energy(v_ob_m),
        energy_after: frozen.energy(&u_p) + object_energy(out.object_velocity),
        angular_momentum_before: frozen.angular_momentum(&u_m) + object_moment(v_ob_m),
        angular_momentum_after: frozen.angular_momentum(&u_p) + object_moment(out.object_velocity),
        impact,
    };
    Ok(FeSolution {
        elements,
        outcome: outcome.finite()?,
        velocities: v_p,
        deflection: frozen.deflection,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn five_elements_match_table_1_printed_digits() {
        let s = solve_fe(&ImpulseProblem::paper(), 5).unwrap();
        assert!((s.outcome.joint_rate - -0.002694259).abs() < 1e-9);
        assert!((s.outcome.tip_rate - -0.356824511).abs() < 1e-9);
    }
}
