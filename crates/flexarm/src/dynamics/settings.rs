//! Parameters of the finite motion (plain structs; SI units; validated by
//! [`crate::scenario`]).

use super::equations::{Damping, Model};
use crate::friction::Friction;
use crate::integrate::Method;
use serde::{Deserialize, Serialize};

/// Where the finite motion's initial velocities come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum InitialState {
    /// The analytical post-event velocities interpolated onto the nodes (the paper's
    /// choice): q̇1⁺, ẇ⁺(x_j), ẇ⁺'(x_j) at interior nodes, and q̇6⁺ at the tip node. Its
    /// finite motion converges only at first order in N (the tip's velocity jump spread
    /// over the last element adds angular momentum: +0.75 % at 40 elements in the paper's
    /// capture; its final joint angle is 4 % off at 10 elements — the report's Section 7).
    Continuous,
    /// The FE impulsive solution with the same mesh.
    FiniteElement,
    /// The analytical post-event velocities projected onto the FE space in the
    /// kinetic-energy norm ([`super::ArmEquations::project_velocities`]): the angular
    /// momentum of the event carries over exactly, which interpolation does not (the tip's
    /// velocity jump spread over the last element adds its mass's momentum).
    /// The default: its finite motion converges at order ≈ 4 in N (0.012 % at 10 elements
    /// in the paper's capture, where it equals the FE impulsive solution).
    #[default]
    Projected,
}

/// How the finite motion is computed (`[simulation] integrator`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// [`Integrator::Exact`] whenever the scenario allows it
    /// ([`FiniteMotion::exact_unsupported`] is `None`), RADAU5 otherwise (the default): the
    /// nonlinear models and prescribed hub motions, whose explicit step is bounded by the
    /// highest FE frequency (measured: 57× faster than DOP853 on the Kane spin-up at 10
    /// elements, `tests/stiff_finite_motion.rs` and `benches/finite_motion.rs`).
    #[default]
    Auto,
    /// Closed-form propagation of the piecewise linear time-invariant equations between
    /// located events ([`crate::dynamics::exact`]): `model = "linear"` and a free hub.
    Exact,
    /// Dormand–Prince 5(4) (Hairer's `dopri5.f`).
    Dopri5,
    /// Dormand–Prince 8(5,3) (Hairer's `dop853.f`).
    Dop853,
    /// Radau IIA of order 5 (Hairer's `radau5.f`), implicit: its step follows the motion,
    /// not the highest FE frequency ([`crate::integrate::Radau5Stepper`], with the arm's
    /// O(N) Newton solves).
    Radau5,
}

impl Integrator {
    /// The scenario-file name of the integrator.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Auto => "auto",
            Integrator::Exact => "exact",
            Integrator::Dopri5 => "dopri5",
            Integrator::Dop853 => "dop853",
            Integrator::Radau5 => "radau5",
        }
    }
}

/// The method a run actually uses (after resolving [`Integrator::Auto`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Propagation {
    /// The exact propagator.
    Exact,
    /// An explicit Runge–Kutta pair with error control.
    Explicit(Method),
    /// RADAU5 with error control.
    Radau5,
}

impl Propagation {
    /// Name as in `summary.json` ("exact", "dopri5", "dop853").
    pub fn name(self) -> &'static str {
        match self {
            Propagation::Exact => "exact",
            Propagation::Explicit(Method::Dopri5) => "dopri5",
            Propagation::Explicit(Method::Dop853) => "dop853",
            Propagation::Radau5 => "radau5",
        }
    }
}

/// Integration and output settings (`[simulation]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimulationSettings {
    /// Simulated time after the event, s. Default 10.
    pub duration: f64,
    /// Output samples per second (through the dense output), 1/s. Default 500.
    pub sample_rate: f64,
    /// Integrator. Default [`Integrator::Auto`].
    pub integrator: Integrator,
    /// Relative tolerance of the integrators (not used by `exact`). Default 1e-8.
    pub rtol: f64,
    /// Absolute tolerance of the integrators (not used by `exact`): m for the nodal
    /// deflections, rad for the joint angle, and per second for their rates; a nodal slope
    /// gets atol/h (h the element length), so that atol bounds the deflection field on
    /// every mesh (see `state_tolerances` in the driver). Default 1e-10.
    pub atol: f64,
    /// Kinetic-energy model. Default `linear`.
    pub model: Model,
    /// Initial velocities. Default `projected` (the paper's scenario states `continuous`).
    pub initial_state: InitialState,
    /// Largest step, s (None: the whole span).
    pub max_step: Option<f64>,
    /// Step budget of the integrators for the whole run (accepted and rejected steps over
    /// every phase; not used by `exact`): a run that needs more stops with a failure naming
    /// `simulation.max_steps`. Default [`DEFAULT_MAX_STEPS`].
    #[serde(default = "default_max_steps")]
    pub max_steps: u64,
    /// Flexible modes the exact propagator keeps per joint mode (None: every mode up to
    /// [`FULL_BASIS_MAX_ELEMENTS`] elements, the lowest [`TRUNCATED_MODES`] beyond).
    pub modes: Option<usize>,
}

/// The default step budget of the integrators (`simulation.max_steps`): 10⁷ steps, a few
/// minutes of DOP853 on a fine mesh; the shipped scenarios need at most a few 10⁵.
pub const DEFAULT_MAX_STEPS: u64 = 10_000_000;

/// Largest `simulation.max_steps` accepted.
pub const MAX_STEPS_LIMIT: u64 = 1_000_000_000_000;

fn default_max_steps() -> u64 {
    DEFAULT_MAX_STEPS
}

/// Largest mesh on which the exact propagator keeps every mode by default.
pub const FULL_BASIS_MAX_ELEMENTS: usize = 20;

/// Flexible modes the exact propagator keeps by default on finer meshes.
pub const TRUNCATED_MODES: usize = 40;

impl SimulationSettings {
    /// The number of flexible modes kept on a mesh of `elements` elements (None: all).
    pub fn kept_modes(&self, elements: usize) -> Option<usize> {
        let available = 2 * elements;
        match self.modes {
            Some(m) if m < available => Some(m),
            Some(_) => None,
            None if elements > FULL_BASIS_MAX_ELEMENTS => Some(TRUNCATED_MODES.min(available)),
            None => None,
        }
    }
}

impl Default for SimulationSettings {
    fn default() -> Self {
        Self {
            duration: 10.0,
            sample_rate: 500.0,
            integrator: Integrator::Auto,
            rtol: 1e-8,
            atol: 1e-10,
            model: Model::Linear,
            initial_state: InitialState::Projected,
            max_step: None,
            max_steps: DEFAULT_MAX_STEPS,
            modes: None,
        }
    }
}

/// How the hub moves (`[hub]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub enum HubMotion {
    /// Free to turn under friction and control torques (the default).
    #[default]
    Free,
    /// Prescribed spin-up of Kane, Ryan & Banerjee (1987): θ(t) = (Ω/T)[t²/2 +
    /// (T/2π)²(cos(2πt/T) − 1)] for t ≤ T, then Ω(t − T/2). The joint equation then gives
    /// the driving torque. The impulsive event sees the hub held.
    SpinUp {
        /// Final spin rate Ω, rad/s.
        spin_rate: f64,
        /// Spin-up time T, s (> 0).
        spin_up_time: f64,
    },
}

impl HubMotion {
    /// (θ, θ̇, θ̈) at time t for a prescribed motion (None for a free hub).
    pub fn prescribed(&self, t: f64) -> Option<(f64, f64, f64)> {
        match *self {
            HubMotion::Free => None,
            HubMotion::SpinUp {
                spin_rate: w,
                spin_up_time: tt,
            } => Some(if t <= tt {
                let k = 2.0 * std::f64::consts::PI / tt;
                (
                    w / tt * (t * t / 2.0 + ((k * t).cos() - 1.0) / (k * k)),
                    w / tt * (t - (k * t).sin() / k),
                    w / tt * (1.0 - (k * t).cos()),
                )
            } else {
                (w * (t - tt / 2.0), w, 0.0)
            }),
        }
    }

    /// Time at which the prescribed acceleration changes law, s (restart there).
    pub fn switch_time(&self) -> Option<f64> {
        match *self {
            HubMotion::Free => None,
            HubMotion::SpinUp { spin_up_time, .. } => Some(spin_up_time),
        }
    }
}

/// A motor torque on the hub (`[control]`): τ = torque + stiffness·(set_angle − q1) −
/// damping·q̇1 (a constant torque, a PD law, or both).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Control {
    /// Constant torque, N m.
    pub torque: f64,
    /// Proportional gain, N m/rad.
    pub stiffness: f64,
    /// Derivative gain, N m s/rad.
    pub damping: f64,
    /// Set angle of the PD law, rad.
    pub set_angle: f64,
}

impl Control {
    /// The control torque at joint angle q1 and rate q̇1, N m.
    pub fn torque(&self, q1: f64, q1dot: f64) -> f64 {
        self.torque + self.stiffness * (self.set_angle - q1) - self.damping * q1dot
    }
}

/// A hard stop of the hub angle q1 (`[[stop]] kind = "joint"`): the unilateral
/// constraints q1 ≤ `max_angle` and q1 ≥ `min_angle`, with Newton's restitution on the hub
/// rate at each impact ([`crate::dynamics::stops`]). At least one bound is given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JointStop {
    /// Lower bound of q1, rad (None: no lower stop).
    pub min_angle: Option<f64>,
    /// Upper bound of q1, rad (None: no upper stop). Above `min_angle`.
    pub max_angle: Option<f64>,
    /// Newton's coefficient e on the hub rate, q̇1⁺ = −e q̇1⁻, in [0, 1].
    pub restitution: f64,
    /// Rebound rate below which an impact is taken as plastic and the joint held at the
    /// stop, rad/s (> 0; with `[friction]` at least its stick band). Default: `friction.stick_band` with `[friction]`, else
    /// [`DEFAULT_REST_RATE`] (see [`crate::dynamics::stops`], "Persistent contact").
    pub rest_rate: f64,
}

/// A wall (`[[stop]] kind = "wall"`): the half-plane n·(r − p) ≥ 0 that the tip r must
/// not leave, with the impact process of the collisions (Coulomb friction μ, restitution
/// e under `restitution_law`) at each impact ([`crate::dynamics::walls`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    /// A point p of the wall, m (inertial x0, y0).
    pub point: [f64; 2],
    /// Unit normal n of the wall towards the side where the tip stays (inertial).
    pub normal: [f64; 2],
    /// Coefficient of restitution e ∈ [0, 1] in the sense of `restitution_law`.
    pub restitution: f64,
    /// Coulomb coefficient μ ≥ 0 of the tip on the wall.
    pub friction_coefficient: f64,
    /// How the normal impulse ends (`energetic` by default).
    pub restitution_law: crate::impulse::RestitutionLaw,
    /// Rebound speed along n below which an impact is taken as plastic and the tip held
    /// on the wall, m/s (> 0). Default [`DEFAULT_REST_SPEED`].
    pub rest_speed: f64,
}

/// Re-contact of the arm with the free object after a collision (`[arm] face_half_width`,
/// `[object] radius`; [`crate::dynamics::recontact`]): the object is a sphere of radius R
/// flying freely, the end effector a flat face through the tip along the link (its
/// normal the collision's normal e⊥), of half-width b along e∥; a later return of the
/// sphere onto the face is an impact solved with the event's contact law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObjectContact {
    /// The object's mass m, kg (> 0).
    pub mass: f64,
    /// The sphere's radius R, m (≥ 0; 0: a point).
    pub radius: f64,
    /// The face's half-width b along the link, m (≥ 0; 0: a point tip, which a point
    /// object never meets again — re-contact is then not modelled).
    pub face_half_width: f64,
    /// Coefficient of restitution e ∈ [0, 1] (the event's), in the sense of
    /// `restitution_law`.
    pub restitution: f64,
    /// Coulomb coefficient μ ≥ 0 (the event's: 0 frictionless, 10⁶ for stick).
    pub friction_coefficient: f64,
    /// How the normal impulse ends.
    pub restitution_law: crate::impulse::RestitutionLaw,
    /// Rebound speed below which an impact is taken as plastic and the object held on the
    /// face, m/s. [`DEFAULT_REST_SPEED`].
    pub rest_speed: f64,
}

impl ObjectContact {
    /// Whether re-contact is modelled (a face of positive half-width).
    pub fn active(&self) -> bool {
        self.face_half_width > 0.0
    }
}

/// Rebound speed of the tip off a wall below which it is held on the wall, m/s (the
/// default of `stop.rest_speed`).
pub const DEFAULT_REST_SPEED: f64 = 1e-6;

/// Rebound rate below which a frictionless joint is held at its stop, rad/s (the
/// default of `stop.rest_rate` without `[friction]`; with it, the Karnopp band).
pub const DEFAULT_REST_RATE: f64 = 1e-6;

/// Everything about the finite motion in a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct FiniteMotion {
    /// Integration and output.
    pub settings: SimulationSettings,
    /// Joint friction (None: frictionless joint).
    pub friction: Option<Friction>,
    /// Rayleigh damping (None: undamped link).
    pub damping: Option<Damping>,
    /// Hub motion.
    pub hub: HubMotion,
    /// Motor torque (None: no motor torque).
    pub control: Option<Control>,
    /// Hard stops of the hub angle (None: the joint turns without limit).
    #[serde(default)]
    pub joint_stop: Option<JointStop>,
    /// A wall the tip must not cross (None: none).
    #[serde(default)]
    pub wall: Option<Wall>,
    /// The free object after a collision as a contact partner of the arm (None: no free
    /// object, or the cable).
    #[serde(default)]
    pub object_contact: Option<ObjectContact>,
}

impl FiniteMotion {
    /// The impulsive problem as the event meets it under this motion: a driven hub
    /// ([`HubMotion`] other than `Free`) is held during the event — a prescribed motion
    /// cannot take a velocity jump — as a hub inertia 10²⁰ times the arm's rigid inertia
    /// (the locked-joint limit, which the impulse solvers take smoothly; issue 11's
    /// mass-ratio limits). Every command that solves the event uses it, so that
    /// `flexarm impulse` reports the jump `flexarm simulate` starts from.
    pub fn event_problem(
        &self,
        problem: &crate::impulse::ImpulseProblem,
    ) -> crate::impulse::ImpulseProblem {
        let mut p = problem.clone();
        if self.hub != HubMotion::Free {
            p.arm.hub_inertia = 1e20 * p.arm.rigid_inertia().max(1.0);
        }
        p
    }

    /// Why the exact propagator cannot compute this motion (None: it can). The equations are
    /// piecewise linear time-invariant — and so solvable in closed form between joint-mode
    /// switches — for the `linear` model with any friction, damping and constant or PD
    /// control, and a free hub. A wall and re-contact with the free object are served too:
    /// their gaps are located in closed form in the free phases (`dynamics/exact/contacts.rs`),
    /// and the driver hands the phases with the end effector held on its partner (not LTI:
    /// a configuration-dependent constraint) to RADAU5 ([`mod@crate::dynamics::simulate`]).
    pub fn exact_unsupported(&self) -> Option<String> {
        if self.settings.model != Model::Linear {
            return Some(format!(
                "model = \"{}\" has a configuration-dependent mass matrix (its equations are not linear); use model = \"linear\" or an explicit integrator",
                self.settings.model.name()
            ));
        }
        if self.hub != HubMotion::Free {
            return Some(
                "a prescribed hub motion ([hub] spin-up) is not piecewise polynomial; use an explicit integrator".into(),
            );
        }
        None
    }

    /// The method this motion is computed with: [`Integrator::Auto`] resolved, or the
    /// reason why [`Integrator::Exact`] cannot serve it.
    pub fn propagation(&self) -> Result<Propagation, String> {
        match self.settings.integrator {
            Integrator::Auto => Ok(match self.exact_unsupported() {
                None => Propagation::Exact,
                Some(_) => Propagation::Radau5,
            }),
            Integrator::Exact => match self.exact_unsupported() {
                None => Ok(Propagation::Exact),
                Some(reason) => Err(reason),
            },
            Integrator::Dopri5 => Ok(Propagation::Explicit(Method::Dopri5)),
            Integrator::Dop853 => Ok(Propagation::Explicit(Method::Dop853)),
            Integrator::Radau5 => Ok(Propagation::Radau5),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spin_up_profile_is_smooth_and_matches_its_derivatives() {
        let hub = HubMotion::SpinUp {
            spin_rate: 6.0,
            spin_up_time: 15.0,
        };
        let h = 1e-5;
        for t in [0.0, 1.0, 7.5, 14.9, 15.0, 20.0] {
            let (a, b, c) = hub.prescribed(t).unwrap();
            let (ap, bp, _) = hub.prescribed(t + h).unwrap();
            let (am, bm, _) = hub.prescribed((t - h).max(0.0)).unwrap();
            let span = if t == 0.0 { h } else { 2.0 * h };
            assert!(((ap - am) / span - b).abs() < 1e-4, "θ' at {t}");
            assert!(((bp - bm) / span - c).abs() < 1e-4, "θ'' at {t}");
            assert!(a.is_finite());
        }
        let (theta, rate, acc) = hub.prescribed(15.0).unwrap();
        assert!((theta - 45.0).abs() < 1e-12 && (rate - 6.0).abs() < 1e-12 && acc.abs() < 1e-12);
    }
}
