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
//!   general form of Eqs. (9)–(10), which as printed are exact only at q1 = 0.
//!
//! The impressed joint impulse here is the motor's torque impulse alone; the
//! paper's generalized I_q1 is J + l I_tip + ∫x I_w dx in these terms.

pub mod contact;
pub mod continuous;
pub mod convergence;
pub mod fe;

use crate::beam::BandedError;
use crate::model::{Arm, ArmState, Object, Polynomial};
use serde::{Deserialize, Serialize};
use thiserror::Error;

pub use continuous::{ContinuousSolution, solve_continuous};
pub use fe::{FeSolution, solve_fe};

/// Tangential behaviour of a collision.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Tangential {
    /// No tangential impulse: only the normal constraint.
    Frictionless,
    /// Tangential relative velocity zero after the event (the paper's two-constraint form).
    Stick,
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
    /// The constraints cannot be satisfied with finite impulses.
    #[error("the constraints cannot be satisfied: {0}")]
    Inconsistent(String),
    /// The mesh has no element.
    #[error("the finite-element model needs at least one element")]
    NoElements,
    /// The FE mass matrix could not be factorized.
    #[error("finite-element mass matrix: {0}")]
    Banded(#[from] BandedError),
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
                Tangential::Frictionless => [None, normal],
                Tangential::Stick => [Some(0.0), normal],
            }
        }
        Contact::Free => [None, None],
    }
}
