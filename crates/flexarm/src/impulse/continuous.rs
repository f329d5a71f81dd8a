//! The analytical solution of the impulsive motion of the continuous beam
//! (Eqs. 20–25), in closed form, for every contact law and impressed impulse.
//!
//! With the notation of the [module docs](super): D = J_r + ρA∫w² + m_e q6², the
//! object's velocity and impulse in rotating components v = (v_t, v_n),
//! I_ob = (I_t, I_n), the tip's transverse velocity u = l q̇1 + q̇6 and the
//! relative velocity g = v_ob − v_tip = (v_t + q6 q̇1, v_n − u). The tangential pair
//! (q̇1, v_t) and the normal pair (u, v_n) decouple, because the continuous arm's
//! tip mobility is diagonal.
//!
//! Tangential, constrained to g_t⁺ = r_t (capture, stick: r_t = 0). Eliminating
//! Λ_t from D Δq̇1 = J + q6 Λ_t and m_ob Δv_t = Λ_t + I_t with v_t⁺ = r_t − q6 q̇1⁺:
//!
//!   q̇1⁺ = [D q̇1⁻ + J − q6 (m_ob v_t⁻ + I_t) + q6 m_ob r_t] / (D + m_ob q6²).    (23)
//!
//! This is the paper's Eq. (23) (its numerator term I_q1 − l I_q6 − ∫x I_w is our J,
//! and v_t = cos q1 q̇2 + sin q1 q̇3). Unconstrained (frictionless, free): q̇1⁺ = q̇1⁻ + J/D.
//!
//! Normal, constrained to g_n⁺ = r_n (capture: 0; collision: −e g_n⁻). Momentum
//! m_e u + m_ob v_n changes by I_tip + I_n, and v_n⁺ = u⁺ + r_n:
//!
//!   u⁺ = [m_e u⁻ + m_ob v_n⁻ + I_tip + I_n − m_ob r_n] / (m_e + m_ob),  q̇6⁺ = u⁺ − l q̇1⁺.  (24)
//!
//! **The printed Eq. (24) has three sign errors.** Expanding ours for the capture
//! (D′ = D + m_ob q6², the paper's generalized I_q6 = I_tip and I_q1 − ∫x I_w = J + l I_tip):
//! the coefficient of (q̇3⁻ + I_q3/m_ob) is +m_ob cos q1/(m_e + m_ob) + m_ob q6 l sin q1/D′
//! (printed with −m_ob cos q1/(m_e + m_ob)), that of I_q6 is 1/(m_e + m_ob) + l²/D′ (printed
//! − l²/D′), and that of (I_q1 − ∫x I_w) is −l/D′ (printed +l/D′). The printed form
//! contradicts the paper's own special case Eq. (26), q̇6⁺ = m_ob q̇3⁻/(m_e + m_ob), which
//! ours reproduces. Checked three ways in tests: this closed form, a direct dense solve
//! of the impulse–momentum equations in the inertial frame with the paper's constraint
//! forms (`tests/impulse_reference.rs`, which also evaluates Eq. 23 as printed and Eq. 24
//! printed and corrected), and the limit of the finite-element solution as elements grow
//! (`tests/fe_convergence.rs`).
//!
//! Both pairs are evaluated in the mass-fraction form (M1)–(M3) of the
//! [module docs](super) (section *Mass ratios and mobilities*), algebraically the same
//! as the two formulas above but accurate for every m_ob ∈ [0, ∞], m_e ≥ 0 and J_r ≥ 0.
//!
//! Interior, Eq. (25): ẇ⁺(x) = ẇ⁻(x) + I_w(x)/ρA − x (q̇1⁺ − q̇1⁻): the velocity field
//! jumps away from the tip too whenever q̇1 jumps (the paper's "non-trivial
//! phenomenon"), and q̇6⁺ generally differs from ẇ⁺(l) — the tip's velocity is
//! discontinuous, which is why the FE tip rate converges only at O(h).

use super::contact::{Lever, LeverOutcome, lever};
use super::process::{CoulombInput, solve_coulomb};
use super::{
    Impact, ImpulseError, ImpulseProblem, Outcome, contact_targets, coulomb, with_detachment,
};
use crate::model::{ObjectInertia, Polynomial, to_inertial, to_rotating};

/// The continuous solution: the reported outcome and the post-event velocity field.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuousSolution {
    /// The reported quantities.
    pub outcome: Outcome,
    /// Post-event deflection rate ẇ⁺(x) of the interior of the link (Eq. 25), m/s.
    pub deflection_rate: Polynomial,
    /// Pre-event tip rate q̇6⁻ = ẇ⁻(l), m/s.
    pub tip_rate_before: f64,
}

/// Mechanical state of the continuous arm and the object at the frozen configuration,
/// used to evaluate energy and angular momentum.
struct Inertia<'a> {
    problem: &'a ImpulseProblem,
    /// D = J_r + ρA∫w² + m_e q6², kg m².
    d: f64,
    /// q6 = w(l), m.
    q6: f64,
}

impl Inertia<'_> {
    /// Kinetic energy of arm and object, J: ½Dq̇1² + ½∫ρA(xq̇1 + ẇ)² + ½m_e u² + ½m_ob|v|².
    fn energy(&self, q1dot: f64, wdot: &Polynomial, u: f64, v_ob: [f64; 2]) -> f64 {
        let arm = &self.problem.arm;
        let abs = wdot.add(&Polynomial::new(vec![0.0, q1dot]));
        let field = arm.linear_density * abs.mul(&abs).integral(arm.length);
        let object = match self.problem.object.inertia {
            ObjectInertia::Mass(m) => m * (v_ob[0] * v_ob[0] + v_ob[1] * v_ob[1]),
            ObjectInertia::Fixed => 0.0,
        };
        0.5 * (self.d * q1dot * q1dot + field + arm.tip_mass * u * u + object)
    }

    /// Angular momentum about the joint, kg m²/s: p1 + m_ob (l v_n − q6 v_t) (rotating components).
    fn angular_momentum(&self, q1dot: f64, wdot: &Polynomial, u: f64, v_rot: [f64; 2]) -> f64 {
        let arm = &self.problem.arm;
        let l = arm.length;
        let abs = wdot.add(&Polynomial::new(vec![0.0, q1dot]));
        let p1 =
            self.d * q1dot + arm.linear_density * abs.times_x().integral(l) + arm.tip_mass * l * u;
        let object = match self.problem.object.inertia {
            ObjectInertia::Mass(m) => m * (l * v_rot[1] - self.q6 * v_rot[0]),
            ObjectInertia::Fixed => 0.0,
        };
        p1 + object
    }
}

/// The continuous arm in a Coulomb collision: its tip mobility is diagonal,
/// W_arm = diag(q6²/D, 1/m_e) (Eqs. 20 and 22 with the tip impulse −Λ).
struct CoulombArm {
    /// D = J_r + ρA∫w² + m_e q6², kg m².
    d: f64,
    /// q6, m.
    q6: f64,
    /// m_e, kg.
    m_e: f64,
    /// q̇1⁻, rad/s.
    joint_rate: f64,
    /// u⁻ = l q̇1⁻ + q̇6⁻, m/s.
    tip_velocity: f64,
    /// J, N m s.
    joint_impulse: f64,
    /// I_tip, N s.
    tip_impulse: f64,
}

impl CoulombArm {
    /// Applies the impressed impulses, runs the impact process from the velocities they
    /// leave, and returns the tangential pair (q̇1⁺, v_t⁺, Λ_t), the normal pair
    /// (u⁺, v_n⁺, Λ_n) and the impact report. `input`'s arm fields are filled here.
    fn solve(
        &self,
        input: &CoulombInput,
    ) -> Result<(LeverOutcome, LeverOutcome, Option<Impact>), ImpulseError> {
        let (d, q6, m_e) = (self.d, self.q6, self.m_e);
        if m_e <= 0.0 {
            // 1/m_e = ∞: the tip takes no normal impulse, so no friction either, and the
            // restitution laws (which compare impulses or their work) are undefined.
            return Err(ImpulseError::Indeterminate(
                "a Coulomb collision of the continuous arm needs a tip mass (m_e > 0): a massless tip takes no normal impulse".into(),
            ));
        }
        // D ≥ m_e q6² > 0 unless q6 = 0, where the hub does not see the tip's impulse.
        let joint_rate = if d > 0.0 {
            self.joint_rate + self.joint_impulse / d
        } else if self.joint_impulse == 0.0 {
            self.joint_rate
        } else {
            return Err(ImpulseError::MasslessImpulse("hub"));
        };
        let u = self.tip_velocity + self.tip_impulse / m_e;
        let w_tt = if q6 == 0.0 { 0.0 } else { q6 * q6 / d };
        let c = solve_coulomb(&CoulombInput {
            arm_mobility: [[w_tt, 0.0], [0.0, 1.0 / m_e]],
            tip_velocity: [-q6 * joint_rate, u],
            ..*input
        })?;
        let [lt, ln] = c.impulse;
        // Eq. (20): D Δq̇1 = J + q6 Λ_t; Eq. (22): m_e Δu = I_tip − Λ_n.
        let joint_rate_p = if q6 == 0.0 {
            joint_rate
        } else {
            joint_rate + q6 * lt / d
        };
        Ok((
            LeverOutcome {
                coordinate: joint_rate_p,
                object_velocity: c.object_velocity[0],
                impulse: lt,
            },
            LeverOutcome {
                coordinate: u - ln / m_e,
                object_velocity: c.object_velocity[1],
                impulse: ln,
            },
            Some(c.report(input.law)),
        ))
    }
}

/// Solves the event for the continuous beam in closed form (Eqs. 23–25, corrected).
pub fn solve_continuous(problem: &ImpulseProblem) -> Result<ContinuousSolution, ImpulseError> {
    with_detachment(problem, solve_without_detachment, |s| {
        s.outcome.contact_impulse
    })
}

fn solve_without_detachment(problem: &ImpulseProblem) -> Result<ContinuousSolution, ImpulseError> {
    let arm = &problem.arm;
    let state = &problem.state;
    let imp = &problem.event.impulses;
    let (l, rho_a, m_e) = (arm.length, arm.linear_density, arm.tip_mass);
    let q1 = state.joint_angle;

    let q6 = state.deflection.eval(l);
    let w_sq = rho_a * state.deflection.mul(&state.deflection).integral(l);
    let d = arm.hub_inertia + w_sq + m_e * q6 * q6;
    let inertia = Inertia { problem, d, q6 };

    let q1dot_m = state.joint_rate;
    let tip_rate_m = state.deflection_rate.eval(l);
    let u_m = l * q1dot_m + tip_rate_m;
    let v_m = to_rotating(q1, problem.object.velocity);
    let i_ob = to_rotating(q1, imp.object);
    let (j, i_tip) = (imp.joint, imp.tip);

    let g_m = [v_m[0] + q6 * q1dot_m, v_m[1] - u_m];
    let targets = contact_targets(problem.event.contact, g_m);
    let object = problem.object.inertia;

    let (tangential, normal, impact) = match coulomb(problem.event.contact) {
        Some((friction, restitution, law)) => {
            let arm = CoulombArm {
                d,
                q6,
                m_e,
                joint_rate: q1dot_m,
                tip_velocity: u_m,
                joint_impulse: j,
                tip_impulse: i_tip,
            };
            arm.solve(&CoulombInput {
                arm_mobility: [[0.0; 2]; 2],
                tip_velocity: [0.0; 2],
                object_velocity: v_m,
                object_impulse: i_ob,
                object,
                friction,
                restitution,
                law,
            })?
        }
        None => {
            // Tangential pair (q̇1, v_t), Eq. (23) in the mass-fraction form (M1)–(M3): the
            // coordinate q̇1 of inertia D moves the tip along t at −q6 q̇1.
            let tangential = lever(&Lever {
                inertia: d,
                lever: -q6,
                coordinate: q1dot_m,
                impulse: j,
                object_velocity: v_m[0],
                object_impulse: i_ob[0],
                object,
                target: targets[0],
                body: "hub",
                direction: "tangential",
            })?;
            // Normal pair (u, v_n), Eq. (24) corrected, in the same form: u of inertia m_e.
            let normal = lever(&Lever {
                inertia: m_e,
                lever: 1.0,
                coordinate: u_m,
                impulse: i_tip,
                object_velocity: v_m[1],
                object_impulse: i_ob[1],
                object,
                target: targets[1],
                body: "end effector",
                direction: "normal",
            })?;
            (tangential, normal, None)
        }
    };
    let (q1dot_p, v_t_p, lambda_t) = (
        tangential.coordinate,
        tangential.object_velocity,
        tangential.impulse,
    );
    let (u_p, v_n_p, lambda_n) = (normal.coordinate, normal.object_velocity, normal.impulse);

    let dq1 = q1dot_p - q1dot_m;
    // Eq. (25): ẇ⁺ = ẇ⁻ + I_w/ρA − x Δq̇1.
    let wdot_p = state
        .deflection_rate
        .add(&imp.distributed.scale(1.0 / rho_a))
        .add(&Polynomial::new(vec![0.0, -dq1]));
    let tip_rate_p = u_p - l * q1dot_p;

    // Joint reaction: change of the arm's linear momentum minus the external impulses.
    // Along n it vanishes identically (Eqs. 21–22); along t the rigid link carries it.
    let first_moment = rho_a * state.deflection.integral(l) + m_e * q6;
    let reaction = [lambda_t - dq1 * first_moment, 0.0];

    let v_p = [v_t_p, v_n_p];
    let outcome = Outcome {
        joint_rate: q1dot_p,
        tip_rate: tip_rate_p,
        object_velocity: to_inertial(q1, v_p),
        contact_impulse: to_inertial(q1, [lambda_t, lambda_n]),
        joint_reaction_impulse: to_inertial(q1, reaction),
        energy_before: inertia.energy(q1dot_m, &state.deflection_rate, u_m, v_m),
        energy_after: inertia.energy(q1dot_p, &wdot_p, u_p, v_p),
        angular_momentum_before: inertia.angular_momentum(
            q1dot_m,
            &state.deflection_rate,
            u_m,
            v_m,
        ),
        angular_momentum_after: inertia.angular_momentum(q1dot_p, &wdot_p, u_p, v_p),
        impact,
    };
    Ok(ContinuousSolution {
        outcome: outcome.finite()?,
        deflection_rate: wdot_p,
        tip_rate_before: tip_rate_m,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::impulse::{Contact, Event, ImpulseProblem, Tangential};

    #[test]
    fn paper_capture_reduces_to_eq_26() {
        // Eq. (26): q̇1⁺ = 0, q̇6⁺ = m_ob q̇3⁻/(m_e + m_ob) = 0.5·(−0.76)/1.05.
        let s = solve_continuous(&ImpulseProblem::paper()).unwrap();
        assert!(s.outcome.joint_rate.abs() < 1e-300);
        let expected = 0.5 * -0.76 / 1.05;
        assert!((s.outcome.tip_rate - expected).abs() < 1e-16);
        assert!((s.outcome.tip_rate - -0.361904762).abs() < 5e-10);
        assert!(s.deflection_rate.is_zero());
        // Perfectly plastic: energy lost = ½ μ v², μ = m_e m_ob/(m_e + m_ob).
        let mu = 0.55 * 0.5 / 1.05;
        let lost = s.outcome.energy_before - s.outcome.energy_after;
        assert!((lost - 0.5 * mu * 0.76 * 0.76).abs() < 1e-15);
    }

    #[test]
    fn detachment_impulse_reproduces_eq_27() {
        let mut p = ImpulseProblem::paper();
        p.event.impulses.object = [0.0, -0.02];
        let s = solve_continuous(&p).unwrap();
        let expected = 0.5 / 1.05 * (-0.76 + -0.02 / 0.5);
        assert!((s.outcome.tip_rate - expected).abs() < 1e-16);
    }

    #[test]
    fn elastic_frictionless_collision_of_two_point_masses() {
        // Undeformed arm at rest: the tip behaves as a free point mass m_e along n.
        let mut p = ImpulseProblem::paper();
        p.event = Event {
            contact: Contact::Collision {
                restitution: 1.0,
                tangential: Tangential::Frictionless,
            },
            ..Event::capture()
        };
        let s = solve_continuous(&p).unwrap();
        let (m1, m2, v) = (0.55, 0.5, -0.76);
        assert!((s.outcome.tip_rate - 2.0 * m2 * v / (m1 + m2)).abs() < 1e-15);
        assert!((s.outcome.object_velocity[1] - (m2 - m1) * v / (m1 + m2)).abs() < 1e-15);
        assert!((s.outcome.energy_before - s.outcome.energy_after).abs() < 1e-15);
    }
}
