//! Impulsive events (Sections 3–4 of the paper): capture, collision with Newton
//! restitution, and impressed impulses, solved as impulsive constraints with
//! Jourdain's principle — in closed form for the continuous beam ([`continuous`])
//! and for the finite-element model ([`fe`]).
//!
//! # Formulation (derived here; the paper's printed equations are checked against it)
//!
//! Configuration is frozen during the event; only velocities jump. Work in the
//! rotating frame at the pre-impact angle q1, with t = e_x (along the link) and
//! n = e_y (the tip's normal). Kinetic energy of the arm, Eq. (15) (with the printed
//! `q̇1² q̇6²` read as `q̇1² q6²`):
//!
//!   T = ½ D q̇1² + ½ ∫ρA (x q̇1 + ẇ)² dx + ½ m_e u²,   D = J_r + ρA∫w² dx + m_e q6²,
//!
//! where u = l q̇1 + q̇6 is the tip's absolute transverse velocity; the tip moves with
//! velocity (−q6 q̇1, u) in (t, n). The generalized momentum conjugate to q1 is the
//! angular momentum about the joint,
//!   p1 = D q̇1 + ∫ρA x (x q̇1 + ẇ) dx + m_e l u.
//!
//! An impulse P = (P_t, P_n) applied at the tip does virtual power P·δv_tip =
//! (−q6 P_t + l P_n) δq̇1 + P_n δq̇6, a physical distributed impulse I_w(x) (N s/m)
//! along n does ∫I_w (x δq̇1 + δẇ) dx, and the joint impulse J (N m s) does J δq̇1.
//! Jourdain's principle with independent variations δq̇1, δẇ(x), δq̇6 then gives
//!   Eq. (21):  ρA (x Δq̇1 + Δẇ) = I_w(x)
//!   Eq. (22):  m_e Δu = P_n
//!   Eq. (20):  D Δq̇1 = J − q6 P_t        (after eliminating Δẇ and Δu)
//! so that the arm's tip has the *diagonal* mobility diag(q6²/D, 1/m_e) in (t, n):
//! in the continuous model the link's interior never transmits the tip impulse.
//! The object obeys m_ob Δv_ob = Λ + I_ob, where Λ is the contact impulse on the
//! object and P = −Λ + I_tip n.
//!
//! Contact laws, on the relative velocity g = v_ob − v_tip (object minus tip):
//! * capture (Eqs. 7–8 with k = 0): g⁺ = 0;
//! * collision, Newton restitution e along n: g_n⁺ = −e g_n⁻, with
//!   `frictionless` (Λ_t = 0) or `stick` (g_t⁺ = 0) tangentially. This is the
//!   general form of Eqs. (9)–(10), which as printed are exact only at q1 = 0;
//! * collision with Coulomb friction (`coulomb`, friction coefficient μ): not a
//!   velocity target but a process in the normal impulse, with Newton's, Poisson's
//!   or Stronge's energetic restitution, solved in closed form in [`process`]
//!   (slip, stick and slip reversal during the impact).
//!
//! The impressed joint impulse here is the motor's torque impulse alone; the
//! paper's generalized I_q1 is J + l I_tip + ∫x I_w dx in these terms.
//!
//! # Mass ratios and mobilities: every m_ob in [0, ∞]
//!
//! The paper's closed forms (Eqs. 23, 24, 26, 27) carry m_ob in numerator and
//! denominator and form the contact impulse as m_ob Δv_ob. In double precision that
//! fails at both ends: for m_ob ≫ m_e the object's velocity change m_e v/(m_e + m_ob)
//! falls below the ulp of v_ob, and m_ob Δv_ob came out 0 for m_ob ≥ 1e16 kg (6 % off
//! at 1e15), where a fixed object gives m_e |v| = 0.418 N s for the paper's capture.
//! The solvers therefore use forms in which m_ob and 1/m_ob only appear inside
//! bounded fractions, so that m_ob → ∞ is `ObjectInertia::Fixed` and m_ob → 0 a
//! massless object, without a special case between them.
//!
//! **Continuous arm ([`continuous`], [`contact`]'s `lever`).** The tip mobility is diagonal,
//! so each direction is one arm coordinate x of inertia D ≥ 0 whose contact point
//! moves at λ x against the object's velocity v along that direction: tangential
//! x = q̇1, D = J_r + ρA∫w² + m_e q6², λ = −q6 (Eq. 20); normal x = u = l q̇1 + q̇6,
//! D = m_e, λ = 1 (Eq. 22). With the arm's generalized impressed impulse J (the joint
//! impulse, resp. I_tip), the object's I, the contact law's target r for
//! g⁺ = v⁺ − λ x⁺ and e = r − g⁻, the equations D Δx = J − λ Λ, m_ob Δv = Λ + I give
//!
//!   Λ  = m_ob A e − A I + c J,                               (M1)
//!   Δx = −c e + (J + λ I)/(D + m_ob λ²),                     (M2)
//!   Δv = A e + λ (J + λ I)/(D + m_ob λ²),                    (M3)
//!
//! with the arm's share A = D/(D + m_ob λ²) ∈ [0, 1] and c = m_ob λ/(D + m_ob λ²).
//! Every term is a product and quotient of positive numbers except the inputs' own
//! differences e and J + λ I, so each is accurate to a few ulps for any m_ob; at
//! m_ob = ∞ they become A = 0, c = 1/λ, m_ob A = D/λ² (the fixed object: Δx = −e/λ,
//! Λ = D e/λ² + J/λ), at m_ob = 0 they become A = 1, c = 0 (Λ = −I: a massless object
//! passes its impulse on), and D = 0 (no tip mass) gives A = 0, c = 1/λ (Λ = J).
//! (M2) for the tangential pair is Eq. (23) divided through by m_ob; (M2) and (M3) for
//! the normal pair are the corrected Eq. (24) ([`continuous`]) with the fractions
//! m_e/(m_e + m_ob) and m_ob/(m_e + m_ob) kept whole; (M1) is m_ob Δv − I rewritten.
//! A fixed object with λ = 0 (straight link, tangential) is the one singular case:
//! the constraint must already hold.
//!
//! **Finite-element arm ([`fe`], [`contact`]'s `solve`).** With the 2×2 tip mobility W and
//! the constrained directions C, g⁺_C = r_C reads (β I + W_CC) Λ_C = e_C − β I_C with
//! β = 1/m_ob and e = r − (v_ob⁻ − v*). Which form is accurate depends on m_ob ‖W‖:
//!
//!   light, m_ob ‖W‖ ≤ 1:  (I + m_ob W_CC) Λ_C = m_ob e_C − I_C,
//!                         Δv_C = (I + m_ob W_CC)⁻¹ (e_C + W_CC I_C);        (M4)
//!   heavy, m_ob ‖W‖ > 1:  (β I + W_CC) Λ_C = e_C − β I_C,  Δv_C = β (Λ_C + I_C).  (M5)
//!
//! (M4) is (M5) multiplied by m_ob, with Λ + I = m_ob (I + m_ob W)⁻¹ (e + W I) formed
//! without the cancellation of Λ ≈ −I (det(I + m_ob W) ≥ 1 for W ≥ 0); (M5) at β = 0
//! is the fixed object. Only there can W_CC be singular (straight link, tangential),
//! handled as in the continuous case.
//!
//! **How this was checked** (`tests/impulse_limits.rs`): m_ob = 1e20 against
//! `Fixed` and m_ob = 1e-20 against `Mass(0)`, for both solvers over 40 random deflected,
//! moving, rotated states, every contact law and impressed arm impulses — largest
//! relative error measured 4e-16 (continuous) and 2e-16 (FE), 1.7e-16 and 5e-17 at the
//! light end; the deviation from `Fixed` decays exactly as 1/m_ob over 24 decades with
//! no jump near 1e15; J_r = 1e20 against a locked joint solved independently (dense
//! solves of the inertial-frame equations and of the FE equations without the hub row,
//! 4e-16 and 8e-16), and J_r = 1e-20 against J_r = 0 (5e-14, 2e-14). The ordinary
//! range stays as before: the closed form still matches the direct inertial solve and
//! the printed Eq. (23) (`tests/impulse_reference.rs`) and the invariants hold
//! (`tests/impulse_invariants.rs`).
//!
//! A fixed object keeps its velocity (the m_ob → ∞ limit of a moving body, which is
//! also why it ignores an impressed impulse); scenario files, which describe an
//! immovable environment, require its velocity to be zero.

pub mod cable;
pub mod contact;
pub mod continuous;
pub mod convergence;
pub mod fe;
pub mod process;

use crate::beam::BandedError;
use crate::model::{Arm, ArmState, Object, Polynomial};
use serde::{Deserialize, Serialize};
use thiserror::Error;

pub use cable::{CableEventSolution, solve_cable_event};
pub use continuous::{ContinuousSolution, solve_continuous};
pub use fe::{FeSolution, solve_fe};
pub use process::{Process, Regime, RestitutionLaw, impact_process};

/// Tangential behaviour of a collision.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tangential {
    /// No tangential impulse: only the normal constraint.
    Frictionless,
    /// Tangential relative velocity zero after the event (the paper's two-constraint form).
    Stick,
    /// Coulomb friction during the impact, resolved as a process in the normal impulse
    /// ([`process`]); the collision's restitution coefficient is then meant in the sense
    /// of `law`. The object must approach the tip (g_n⁻ < 0).
    Coulomb {
        /// Friction coefficient μ ≥ 0 (−).
        friction_coefficient: f64,
        /// How the normal impulse ends.
        law: RestitutionLaw,
    },
}

/// The kind of interaction at the tip.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Contact {
    /// The end effector captures the object: equal velocities after the event.
    Capture,
    /// Single-point collision with Newton's restitution coefficient e ∈ [0, 1] along the tip normal.
    Collision {
        /// Coefficient of restitution e (−).
        restitution: f64,
        /// Tangential law.
        tangential: Tangential,
    },
    /// No contact: only the impressed impulses act (e.g. a hammer blow).
    Free,
}

/// Impulses of impressed forces, applied during the event.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ImpressedImpulses {
    /// Torque impulse of the motor on the hub, N m s.
    pub joint: f64,
    /// Transverse impulse on the tip along the rotating y axis, N s.
    pub tip: f64,
    /// Impulse on the object, inertial (x0, y0), N s (the detachment impulse of Eq. 27 is one).
    pub object: [f64; 2],
    /// Distributed transverse impulse along the link I_w(x), N s/m.
    pub distributed: Polynomial,
}

impl ImpressedImpulses {
    /// True when no impressed impulse acts.
    pub fn is_zero(&self) -> bool {
        self.joint == 0.0
            && self.tip == 0.0
            && self.object == [0.0, 0.0]
            && self.distributed.is_zero()
    }
}

/// The detachment impulse of Eq. (27): the rail car that delivered the object
/// exerts an impulse on it, along the object's approach velocity, while the object
/// is wrenched off it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Detachment {
    /// A given impulse magnitude, N s.
    Impulse {
        /// |I_det|, N s.
        magnitude: f64,
    },
    /// Impulsive Coulomb friction at the car–object interface (Stronge, *Impact
    /// Mechanics*, 2000, §4.1): the car can deliver a tangential impulse of at most
    /// μ_s times the impulse pressing the object against it. The model assumed here
    /// is that the capture impulse Λ on the object is that pressing impulse (the
    /// car's support reacts the capture while the object slides off), so
    /// |I_det| = μ_s |Λ|. Λ itself depends on I_det; the fixed point is found by
    /// iteration (a contraction, factor ≈ μ_s m_e/(m_e + m_ob)). The paper assumed
    /// μ_s = 0.05 and gave no further detail.
    Friction {
        /// Static friction coefficient μ_s (−).
        coefficient: f64,
    },
}

/// An impulsive event: the contact law plus impressed impulses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// The contact law at the tip.
    pub contact: Contact,
    /// Impressed impulses acting during the event.
    pub impulses: ImpressedImpulses,
    /// Detachment impulse on the object (Eq. 27), if any; added to `impulses.object`.
    pub detachment: Option<Detachment>,
}

impl Event {
    /// The paper's event: capture, no impressed impulses.
    pub fn capture() -> Self {
        Self {
            contact: Contact::Capture,
            impulses: ImpressedImpulses::default(),
            detachment: None,
        }
    }
}

/// Everything an impulsive solve needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImpulseProblem {
    /// The arm.
    pub arm: Arm,
    /// The object.
    pub object: Object,
    /// The pre-impact state of the arm.
    pub state: ArmState,
    /// The event.
    pub event: Event,
}

impl ImpulseProblem {
    /// The paper's experiment: capture of a 0.5 kg object approaching at −0.76 m/s.
    pub fn paper() -> Self {
        Self {
            arm: Arm::paper(),
            object: Object::paper(),
            state: ArmState::at_rest(),
            event: Event::capture(),
        }
    }
}

/// The reported result of an impulsive solve (both solutions report the same).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Post-event joint rate q̇1⁺, rad/s.
    pub joint_rate: f64,
    /// Post-event tip rate q̇6⁺ (transverse, relative to the rotating frame), m/s.
    pub tip_rate: f64,
    /// Post-event object velocity, inertial (x0, y0), m/s.
    pub object_velocity: [f64; 2],
    /// Contact impulse Λ exerted by the arm on the object, inertial, N s.
    pub contact_impulse: [f64; 2],
    /// Impulse exerted by the joint's bearing on the arm, inertial, N s.
    pub joint_reaction_impulse: [f64; 2],
    /// Kinetic energy of arm and object before the event, J (a fixed object carries none).
    pub energy_before: f64,
    /// Kinetic energy after the event, J.
    pub energy_after: f64,
    /// Angular momentum of arm and object about the joint axis before the event, kg m²/s.
    pub angular_momentum_before: f64,
    /// Angular momentum about the joint axis after the event, kg m²/s.
    pub angular_momentum_after: f64,
    /// The impact process of a Coulomb collision (`None` for the other events).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub impact: Option<Impact>,
}

/// What happened during a Coulomb collision ([`process`]), for the reports.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Impact {
    /// Tangential history: slip, stick or reversal.
    pub regime: Regime,
    /// The restitution law used.
    pub restitution_law: RestitutionLaw,
    /// Normal contact impulse Λ_n on the object, along the tip normal e_y, N s (≥ 0).
    pub normal_impulse: f64,
    /// Tangential (friction) impulse Λ_t on the object, along the link e_x, N s.
    pub tangential_impulse: f64,
    /// Normal impulse at the end of compression, N s.
    pub compression_impulse: f64,
    /// Kinetic energy dissipated by the contact impulse, J (the impressed impulses'
    /// work is not included; without them it is `energy_before − energy_after`).
    pub energy_lost: f64,
}

/// Errors of the impulsive solvers.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ImpulseError {
    /// The event leaves a velocity undetermined (no mass on either side of a constraint).
    #[error("the event is indeterminate: {0}")]
    Indeterminate(String),
    /// An impressed impulse acts on a body without mass and nothing carries it.
    #[error("impressed impulse on a massless {0} that no contact carries")]
    MasslessImpulse(&'static str),
    /// A Coulomb collision whose object does not approach the tip: no contact process.
    #[error(
        "no collision: the object does not approach the tip (normal relative velocity {normal_velocity} m/s ≥ 0 at the start of contact)"
    )]
    Separating {
        /// g_n at the start of contact, m/s.
        normal_velocity: f64,
    },
    /// The constraints cannot be satisfied with finite impulses.
    #[error("the constraints cannot be satisfied: {0}")]
    Inconsistent(String),
    /// The mesh has no element.
    #[error("the finite-element model needs at least one element")]
    NoElements,
    /// The FE mass matrix could not be factorized. Its text is in this error's own
    /// message (not a `source()`), so that an error chain prints it once.
    #[error("finite-element mass matrix: {0}")]
    Banded(BandedError),
    /// A reported quantity came out infinite or NaN: the inputs' magnitudes exceed what
    /// double precision represents (the scenario reader refuses such inputs by name).
    #[error(
        "{quantity} = {value}: not a finite number (the inputs' magnitudes exceed the range of double precision)"
    )]
    NonFinite {
        /// The [`Outcome`] field.
        quantity: &'static str,
        /// Its value (±inf or NaN).
        value: f64,
    },
}

impl From<BandedError> for ImpulseError {
    fn from(e: BandedError) -> Self {
        Self::Banded(e)
    }
}

impl Outcome {
    /// The outcome's quantities by name, in the order of the struct's fields.
    pub fn quantities(&self) -> [(&'static str, f64); 12] {
        [
            ("joint_rate", self.joint_rate),
            ("tip_rate", self.tip_rate),
            ("object_velocity.x0", self.object_velocity[0]),
            ("object_velocity.y0", self.object_velocity[1]),
            ("contact_impulse.x0", self.contact_impulse[0]),
            ("contact_impulse.y0", self.contact_impulse[1]),
            ("joint_reaction_impulse.x0", self.joint_reaction_impulse[0]),
            ("joint_reaction_impulse.y0", self.joint_reaction_impulse[1]),
            ("energy_before", self.energy_before),
            ("energy_after", self.energy_after),
            ("angular_momentum_before", self.angular_momentum_before),
            ("angular_momentum_after", self.angular_momentum_after),
        ]
    }

    /// Errs on the first quantity that is not finite ([`ImpulseError::NonFinite`]):
    /// both solvers return only finite outcomes.
    pub fn finite(self) -> Result<Self, ImpulseError> {
        let impact = self.impact.map(|i| {
            [
                ("impact.normal_impulse", i.normal_impulse),
                ("impact.tangential_impulse", i.tangential_impulse),
                ("impact.compression_impulse", i.compression_impulse),
                ("impact.energy_lost", i.energy_lost),
            ]
        });
        let mut all = self
            .quantities()
            .into_iter()
            .chain(impact.into_iter().flatten());
        match all.find(|(_, v)| !v.is_finite()) {
            Some((quantity, value)) => Err(ImpulseError::NonFinite { quantity, value }),
            None => Ok(self),
        }
    }
}

/// Solves `problem` with `solve`, first resolving its detachment impulse into an
/// impressed object impulse (Eq. 27). `contact_impulse` reads Λ from a solution.
pub(crate) fn with_detachment<T>(
    problem: &ImpulseProblem,
    solve: impl Fn(&ImpulseProblem) -> Result<T, ImpulseError>,
    contact_impulse: impl Fn(&T) -> [f64; 2],
) -> Result<T, ImpulseError> {
    let Some(detachment) = problem.event.detachment else {
        return solve(problem);
    };
    let v = problem.object.velocity;
    let speed = v[0].hypot(v[1]);
    if speed == 0.0 {
        return Err(ImpulseError::Indeterminate(
            "a detachment impulse needs a moving object (it acts along its velocity)".into(),
        ));
    }
    let dir = [v[0] / speed, v[1] / speed];
    let mut p = problem.clone();
    p.event.detachment = None;
    let base = problem.event.impulses.object;
    let apply = |p: &mut ImpulseProblem, magnitude: f64| {
        p.event.impulses.object = [base[0] + magnitude * dir[0], base[1] + magnitude * dir[1]];
    };
    match detachment {
        Detachment::Impulse { magnitude } => {
            apply(&mut p, magnitude);
            solve(&p)
        }
        Detachment::Friction { coefficient } => {
            let mut magnitude = 0.0;
            for _ in 0..200 {
                apply(&mut p, magnitude);
                let s = solve(&p)?;
                let lambda = contact_impulse(&s);
                let next = coefficient * lambda[0].hypot(lambda[1]);
                if (next - magnitude).abs() <= 4.0 * f64::EPSILON * next.abs() {
                    return Ok(s);
                }
                magnitude = next;
            }
            Err(ImpulseError::Indeterminate(
                "the detachment friction impulse did not converge".into(),
            ))
        }
    }
}

/// The contact problem at the tip of a discretized arm (the FE model's and the
/// geometrically exact link's), in the hub frame's rotating (t, n) components: the arm's
/// tip `mobility` W (2×2), the tip velocity with the impressed impulses applied
/// `tip_velocity` and without them `tip_velocity_before` (m/s); the object's velocity and
/// impressed impulse are taken from `problem` and rotated. Coulomb friction is the impact
/// process of [`process`] with the full W; every other law is [`contact::solve`] with its
/// velocity targets. Returns the object's pre-event velocity (rotating), the contact
/// impulse on the object and its velocity after the event, and the impact's report.
pub(crate) fn solve_contact(
    problem: &ImpulseProblem,
    mobility: [[f64; 2]; 2],
    tip_velocity: [f64; 2],
    tip_velocity_before: [f64; 2],
) -> Result<([f64; 2], contact::ContactOutput, Option<Impact>), ImpulseError> {
    let q1 = problem.state.joint_angle;
    let object_velocity = crate::model::to_rotating(q1, problem.object.velocity);
    let g_minus = [
        object_velocity[0] - tip_velocity_before[0],
        object_velocity[1] - tip_velocity_before[1],
    ];
    let object_impulse = crate::model::to_rotating(q1, problem.event.impulses.object);
    let (out, impact) = match coulomb(problem.event.contact) {
        Some((friction, restitution, law)) => {
            let c = process::solve_coulomb(&process::CoulombInput {
                arm_mobility: mobility,
                tip_velocity,
                object_velocity,
                object_impulse,
                object: problem.object.inertia,
                friction,
                restitution,
                law,
            })?;
            let impact = c.report(law);
            (
                contact::ContactOutput {
                    impulse: c.impulse,
                    object_velocity: c.object_velocity,
                },
                Some(impact),
            )
        }
        None => (
            contact::solve(&contact::ContactInput {
                mobility,
                tip_velocity,
                object_velocity,
                object_impulse,
                object: problem.object.inertia,
                targets: contact_targets(problem.event.contact, g_minus),
            })?,
            None,
        ),
    };
    Ok((object_velocity, out, impact))
}

/// (μ, e, law) of a Coulomb collision, `None` for every other contact.
pub(crate) fn coulomb(contact: Contact) -> Option<(f64, f64, RestitutionLaw)> {
    match contact {
        Contact::Collision {
            restitution,
            tangential:
                Tangential::Coulomb {
                    friction_coefficient,
                    law,
                },
        } => Some((friction_coefficient, restitution, law)),
        _ => None,
    }
}

/// Velocity targets of the contact law for the relative velocity g⁺ = v_ob⁺ − v_tip⁺,
/// in rotating (t, n) components: `None` means that direction is unconstrained
/// (its contact impulse is zero).
pub(crate) fn contact_targets(contact: Contact, g_minus: [f64; 2]) -> [Option<f64>; 2] {
    match contact {
        Contact::Capture => [Some(0.0), Some(0.0)],
        Contact::Collision {
            restitution,
            tangential,
        } => {
            let normal = Some(-restitution * g_minus[1]);
            match tangential {
                // A Coulomb collision is solved as a process (`process`), not by targets;
                // its μ = 0 limit is this frictionless form.
                Tangential::Frictionless | Tangential::Coulomb { .. } => [None, normal],
                Tangential::Stick => [Some(0.0), normal],
            }
        }
        Contact::Free => [None, None],
    }
}
