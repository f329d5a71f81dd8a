//! The finite-motion driver: initial state from the impulsive solution, the joint's
//! stick–slip state machine, event location and restarts, fixed-rate sampling through
//! the dense output, and the run's diagnostics.
//!
//! State vector y = (q, v, W, A): q = (q1, d) and v = (q̇1, ḋ) in the paper's
//! coordinates (n = 2N + 1 each), then two quadratures: W = ∫(τ_hub q̇1 − ḋᵀCḋ) dt, the
//! work of the hub torque minus the damping loss, and A = ∫τ_hub dt, the angular
//! impulse of the hub torque. They make two exact balances available as diagnostics of
//! the integration: E(t) − W(t) = E(0) and H(t) − A(t) = H(0), for every model and with
//! friction, damping and control on (a stick reset adds its own impulse and energy
//! change to A and W).
//!
//! Joint modes (when `[friction]` is given): `Slip(±1)` with Coulomb + viscous torque,
//! events g₀ = s·q̇1 − Δ and g₁ = s·q̇1 (falling): the rate enters the band or reverses;
//! `Stick` with q̈1 = 0, event g₀ = |τ_hold| − τ_s (rising): breakaway. On entering the
//! band the residual rate is removed by a friction impulse (a [`ArmEquations::hub_velocity_reset`]);
//! each switch restarts the integrator at the located event, so the step-size control
//! never has to grind through a discontinuity of the right-hand side. A prescribed hub
//! motion restarts at its switch time (end of the spin-up).
//!
//! Joint stops (`[[stop]]`, [`crate::dynamics::stops`]): in every moving mode the gaps
//! g₃ = θ_max − q1 and g₄ = q1 − θ_min (falling) locate the impacts, applied by the same
//! hub reset to the rate −e q̇1⁻ (or 0 for a plastic one) and booked in A and W; the mode
//! `Held(side)` is the stuck mode with the stop holding the hub (q̈1 = 0, the stop's
//! reaction R = τ_hold − τ_motor, friction none), left at its event g₅ = σR (rising) for
//! the Karnopp mode at rest, or free without friction. A breakaway or a band entry at a
//! stop the arm pushes into holds the joint at once. One state machine serves every
//! propagator: each only locates the driver's events.
//!
//! A wall ([`crate::dynamics::walls`]) adds the event g₆ = g + c on the tip's gap
//! (falling: an impact, solved by the impact process and booked in A and W) and, while the
//! tip is held on it, g₇ = λ (falling: the wall's force would pull, the tip leaves); the
//! held tip's normal force enters every joint mode's accelerations.
//!
//! Re-contact with the free object ([`crate::dynamics::recontact`]) extends the state by
//! the object's centre and velocity (c, ċ) — y = (q, v, W, A, c, ċ) — and adds the event
//! g₈ = g + c on the object's gap to the end effector's face (falling: an impact with the
//! event's contact law, its energy loss booked in W; the pair's impulse is internal) and,
//! while the object is held on the face, g₉ = λ (falling: the face would pull).
//!
//! Held contacts under the exact propagation: a phase with the tip held on the wall or the
//! object held on the face is not linear time-invariant (the constraint depends on the
//! configuration), so with `integrator = "exact"` (or `auto` resolved to it) the driver runs
//! it on RADAU5 (`Radau5Propagator`, the scenario's rtol/atol) and returns to
//! the exact propagator at the release event (g₇, g₉); the free phases locate the gaps g₆,
//! g₈ in closed form (`dynamics/exact/contacts.rs`). The state machine is the same: at
//! every restart the driver picks the propagator for the new phase (`held_on_radau5`) and
//! keeps the other one (its decompositions, RADAU5's step size) for the next switch; the
//! summary reports `integrator = "exact"`, the phases run on RADAU5 (`radau5_phases`) and
//! both propagators' work counters summed. With a modal truncation the state handed back
//! to the exact propagator is projected again (its loss booked as at every phase start).

use super::cable::{CableEquations, CableError, CableOptions};
use super::equations::{ArmEquations, Hub, HubResult, Model};
use super::exact::{ExactError, ExactPropagator};
use super::newton::Radau5Propagator;
use super::peaks::{MARGIN, PeakSearch, TipTerms};
use super::recontact::{self, Flight, OBJECT_EVENT, OBJECT_RELEASE_EVENT};
use super::settings::{Control, FiniteMotion, HubMotion, InitialState, JointStop, Propagation};
use super::settings::{ObjectContact, Wall};
use super::stops::{
    self, GAP_MAX_EVENT, GAP_MIN_EVENT, Impact, ImpactRegime, MAX_IMPACTS, MIN_IMPACT_INTERVAL,
    MIN_REBOUND_EXCURSION, RELEASE_EVENT, StopSide,
};
use super::walls::{self, Tip, WALL_EVENT, WALL_RELEASE_EVENT};
use crate::beam::BandedError;
use crate::friction::{Friction, JointMode};
use crate::impulse::{
    Contact, ImpulseError, ImpulseProblem, Outcome, Regime, solve_cable_event, solve_continuous,
    solve_fe,
};
use crate::integrate::{
    Direction, IntegrateError, Method, OdeSystem, Options, Radau5Options, SampleClock, Stats,
    Stepper, Stop,
};
use crate::model::{ObjectInertia, rotate_to_inertial, to_inertial};
use serde::Serialize;
use std::time::Instant;
use thiserror::Error;

/// Largest ratio of the tip mass during the motion (end effector plus a captured object) to
/// the link's mass ρAl for which the finite motion is computed. Measured on the paper's
/// capture (10 elements, 10 s): up to a ratio of 1.6e6 the exact propagator's energy balance
/// stays at 5e-14 and RADAU5 agrees; at 1.6e9 the balance is 2e-10; at 1.6e12 the final
/// joint angle is 5e-3 rad off the heavy-object limit; at 1.6e20 the modal decomposition
/// returns growing modes and RADAU5's Newton matrix is singular. (DOP853 works, but its step
/// follows the light hub's fast oscillation against the heavy tip: 1.2 M steps for 10 s at
/// 1e3 kg.)
pub const MAX_TIP_MASS_RATIO: f64 = 1e8;

/// Shortest wall time between two progress reports inside a phase, s (a report follows
/// every phase as well).
pub const PROGRESS_INTERVAL: f64 = 0.1;

/// Largest number of joint-mode switches in one run before it is declared chattering.
pub const MAX_SWITCHES: usize = 1_000_000;

/// The model's range of validity in the tip deflection: a run whose |q6| exceeds this
/// fraction of the link length (10 %) gets a warning in [`Summary::warnings`]. The
/// equations keep the deflection to first order in the rotating frame (Eq. 15 and the
/// stiffened model's foreshortening are second-order corrections), so beyond a small
/// fraction of the length the figures are no longer the arm's.
pub const DEFLECTION_WARNING_FRACTION: f64 = 0.1;

/// The nonlinear models' hub inertia term J_r + dᵀ(M_w − K_G)d relative to the undeformed
/// arm's ([`ArmEquations::hub_inertia_ratio`]): a run in which the ratio falls below this
/// (0.1) gets a warning — the mass matrix approaches singularity (≤ 0: it has lost its
/// definiteness, and the joint acceleration its meaning).
pub const HUB_INERTIA_WARNING_RATIO: f64 = 0.1;

/// A hub angle beyond a joint stop by more than this at a sample (rad) gets a warning in
/// [`Summary::warnings`]: the located impacts leave it within rounding of the stop.
pub const PENETRATION_WARNING: f64 = 1e-9;

/// Errors that prevent a simulation from starting. Each message includes its cause's
/// text (none is a `source()`, so that a printed error chain says it once and a plain
/// `to_string()` loses nothing).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimulationError {
    /// The impulsive event could not be solved.
    #[error("impulsive event: {0}")]
    Impulse(ImpulseError),
    /// The mass matrix could not be factorized.
    #[error("mass matrix: {0}")]
    Banded(BandedError),
    /// The integrator refused its options.
    #[error("integrator: {0}")]
    Integrate(IntegrateError),
    /// The exact propagator could not decompose the equations.
    #[error("exact propagator: {0}")]
    Exact(ExactError),
    /// The scenario cannot be simulated.
    #[error("{0}")]
    Unsupported(String),
}

impl From<ImpulseError> for SimulationError {
    fn from(e: ImpulseError) -> Self {
        Self::Impulse(e)
    }
}

impl From<BandedError> for SimulationError {
    fn from(e: BandedError) -> Self {
        Self::Banded(e)
    }
}

impl From<IntegrateError> for SimulationError {
    fn from(e: IntegrateError) -> Self {
        Self::Integrate(e)
    }
}

impl From<ExactError> for SimulationError {
    fn from(e: ExactError) -> Self {
        Self::Exact(e)
    }
}

/// A failure while the motion is propagated (reported in [`Failure::reason`]).
#[derive(Debug, Error, Clone, PartialEq)]
pub(crate) enum PropagateError {
    #[error(transparent)]
    Integrate(#[from] IntegrateError),
    #[error(transparent)]
    Exact(#[from] ExactError),
}

/// One way of propagating the finite motion between joint-mode switches: the explicit
/// Dormand–Prince [`Stepper`] or the [`ExactPropagator`]. The driver ([`simulate`]) owns the
/// joint-mode state machine, the resets, the sampling and the balances; a propagator only
/// advances the state y = (q, v, W, A) of [`ArmSystem`] in the system's current joint mode
/// to the end or to the first event of [`ArmSystem::events`], emitting the sample times it
/// passes, and restarts from a state the driver gives it.
pub(crate) trait Propagator {
    /// Advances to the end of the run or the first event (which it locates), emitting every
    /// sample time passed through `on_sample(t, …)` — the state y(t), or the sampled
    /// quantities themselves ([`Emitted::Outputs`]) where the propagator has them more
    /// cheaply than the state; stops at the event with the state there.
    fn advance(
        &mut self,
        sys: &mut ArmSystem,
        clock: &mut SampleClock,
        on_sample: &mut dyn FnMut(f64, Emitted<'_>),
    ) -> Result<Stop, PropagateError>;
    /// Current time, s.
    fn time(&self) -> f64;
    /// Current state y.
    fn state(&self) -> &[f64];
    /// Restarts at (t, y) in the system's (possibly changed) joint mode.
    fn restart(&mut self, sys: &mut ArmSystem, t: f64, y: &[f64]) -> Result<(), PropagateError>;
    /// Work counters: steps (phases for the exact propagator) and evaluations.
    fn stats(&self) -> Stats;
    /// A modal truncation: (flexible modes kept, energy J and angular momentum kg m²/s
    /// dropped so far by projecting onto them). None when the motion is not truncated.
    fn truncation(&self) -> Option<(usize, f64, f64)> {
        None
    }
    /// The arm's outputs at any time t (s) of the phase the last
    /// [`advance`](Self::advance) went through (from its start to [`time`](Self::time)),
    /// from the same continuous representation as its samples: where the driver locates
    /// the extremes between the samples ([`peak_quantities`]: the energies, the work and
    /// the angular impulse may be left NaN). None for a propagator that shows its steps
    /// instead ([`Emitted::Step`]).
    fn phase_outputs(&mut self, _sys: &ArmSystem, _t: f64) -> Option<ArmOutputs> {
        None
    }
    /// The tip deflection of that phase on [t0, t1] as a closed form's terms: (a_j, |λ_j|)
    /// with q6 = (a polynomial of degree ≤ 2) + Σ (a term of size ≤ a_j whose n-th
    /// derivative is ≤ a_j |λ_j|ⁿ on [t0, t1]), and tip_rate, tip_acceleration its first two
    /// derivatives: the extremes search's bounds (`dynamics::peaks::TipTerms`). None where
    /// [`phase_outputs`](Self::phase_outputs) is None.
    fn phase_tip_terms(&self, _t0: f64, _t1: f64) -> Option<Vec<(f64, f64)>> {
        None
    }
    /// The steps the next [`advance`](Self::advance) may take (the rest of the run's
    /// `simulation.max_steps`); a no-op for the exact propagator, which does not step.
    fn set_step_budget(&mut self, _steps: u64) {}
}

/// What a propagator emits at a sample time (or, for [`Emitted::Step`], at a step start).
pub(crate) enum Emitted<'a> {
    /// The state y = (q, v, W, A).
    State(&'a [f64]),
    /// The arm's sampled quantities (a propagator in modal coordinates).
    Outputs(ArmOutputs),
    /// An accepted step of an integrator from the emitted time to `end` (a located event's
    /// time, or the step's end), with its continuous extension `dense(t, y)` on it: where
    /// the driver looks for the extremes between the samples.
    Step {
        end: f64,
        dense: &'a dyn Fn(f64, &mut [f64]),
    },
}

/// The arm's quantities at one instant, from which a [`Sample`] is assembled (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ArmOutputs {
    pub joint_angle: f64,
    pub joint_rate: f64,
    pub tip_deflection: f64,
    pub tip_rate: f64,
    /// Joint acceleration q̈1, rad/s², and the tip's d̈ (rotating frame), m/s².
    pub joint_acceleration: f64,
    /// (For the geometrically exact link: the tip's inertial acceleration along e⊥(q1).)
    pub tip_acceleration: f64,
    /// The tip's coordinate along the hub axis, m: the link length for the FE models.
    pub tip_axial: f64,
    /// Kinetic energy of the arm, J; strain energy, J; p1, kg m²/s.
    pub kinetic_energy: f64,
    pub strain_energy: f64,
    pub angular_momentum: f64,
    /// Hub torque acting (all of it), its friction, motor and stop parts, N m.
    pub hub_torque: f64,
    pub friction_torque: f64,
    pub motor_torque: f64,
    pub stop_torque: f64,
    /// The quadratures W, J, and A, N m s.
    pub work: f64,
    pub angular_impulse: f64,
    /// The free object in the state (re-contact on), m and m/s.
    pub object: Option<Flight>,
}

impl Propagator for Stepper {
    fn advance(
        &mut self,
        sys: &mut ArmSystem,
        clock: &mut SampleClock,
        on_sample: &mut dyn FnMut(f64, Emitted<'_>),
    ) -> Result<Stop, PropagateError> {
        let on_sample = std::cell::RefCell::new(on_sample);
        Ok(Stepper::advance_observed(
            self,
            sys,
            clock,
            &mut |t, y| (*on_sample.borrow_mut())(t, Emitted::State(y)),
            &mut |t0, end, dense| (*on_sample.borrow_mut())(t0, Emitted::Step { end, dense }),
        )?)
    }
    fn time(&self) -> f64 {
        Stepper::time(self)
    }
    fn set_step_budget(&mut self, steps: u64) {
        self.set_max_steps(steps);
    }
    fn state(&self) -> &[f64] {
        Stepper::state(self)
    }
    fn restart(&mut self, sys: &mut ArmSystem, t: f64, y: &[f64]) -> Result<(), PropagateError> {
        Ok(Stepper::restart(self, sys, t, y)?)
    }
    fn stats(&self) -> Stats {
        Stepper::stats(self)
    }
}

/// One output sample (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    /// Time after the event, s.
    pub t: f64,
    /// Joint angle q1, rad.
    pub joint_angle: f64,
    /// Joint rate q̇1, rad/s.
    pub joint_rate: f64,
    /// Tip deflection q6 (rotating frame), m.
    pub tip_deflection: f64,
    /// Tip deflection rate q̇6, m/s.
    pub tip_rate: f64,
    /// Kinetic energy of arm (and free object), J.
    pub kinetic_energy: f64,
    /// Strain energy of the link, J.
    pub strain_energy: f64,
    /// Angular momentum about the joint (arm's p1 plus free object), kg m²/s.
    pub angular_momentum: f64,
    /// Friction torque on the hub, N m.
    pub friction_torque: f64,
    /// Motor torque on the hub (control law, or the torque driving a prescribed motion), N m.
    pub motor_torque: f64,
    /// True while the joint is stuck.
    pub stuck: bool,
    /// Root bending moment M(0) = EI w''(0), from the hub's equilibrium J_r q̈1 = τ + M(0), N m.
    pub root_moment: f64,
    /// Transverse force of the link on the tip mass (its mass × transverse acceleration), N.
    pub tip_shear: f64,
    /// Object position (inertial), m: carried by the tip after a capture, in free flight otherwise.
    pub object_position: [f64; 2],
    /// E(t) − W(t) − E(0), J: zero up to integration error.
    pub energy_balance: f64,
    /// H(t) − A(t) − H(0), kg m²/s: zero up to integration error.
    pub momentum_balance: f64,
    /// Impacts on the joint stops and the wall so far (`[[stop]]`; 0 without stops).
    pub impacts: usize,
    /// Reaction torque of a joint stop on the hub while it holds the joint (persistent
    /// contact, [`crate::dynamics::stops`]), plus the moment λ a1 of the wall's force about
    /// the joint while it holds the tip ([`crate::dynamics::walls`]), N m; 0 otherwise.
    pub stop_torque: f64,
}

impl Sample {
    /// The columns of a trajectory table (the CLI's `trajectory.csv`, the Python
    /// package's arrays), in order; units as in the field docs.
    pub const COLUMNS: [&'static str; 19] = [
        "t",
        "joint_angle",
        "joint_rate",
        "tip_deflection",
        "tip_rate",
        "kinetic_energy",
        "strain_energy",
        "angular_momentum",
        "friction_torque",
        "stuck",
        "motor_torque",
        "root_moment",
        "tip_shear",
        "object_x",
        "object_y",
        "energy_balance",
        "momentum_balance",
        "impacts",
        "stop_torque",
    ];

    /// The index of the one non-numeric column, `stuck` (0/1), in [`Sample::COLUMNS`].
    pub const STUCK_COLUMN: usize = 9;

    /// The numeric columns' values: [`Sample::COLUMNS`] without `stuck`, in order.
    pub fn numbers(&self) -> [f64; 18] {
        [
            self.t,
            self.joint_angle,
            self.joint_rate,
            self.tip_deflection,
            self.tip_rate,
            self.kinetic_energy,
            self.strain_energy,
            self.angular_momentum,
            self.friction_torque,
            self.motor_torque,
            self.root_moment,
            self.tip_shear,
            self.object_position[0],
            self.object_position[1],
            self.energy_balance,
            self.momentum_balance,
            self.impacts as f64,
            self.stop_torque,
        ]
    }
}

/// Where and why a run stopped early.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Failure {
    /// Time reached, s.
    pub time: f64,
    /// Reason.
    pub reason: String,
}

/// Statistics and extremes of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Method used: "exact", "dopri5", "dop853" or "radau5" (`integrator = "auto"` resolved).
    pub integrator: &'static str,
    /// What the tolerances meant: `rtol`/`atol` are the explicit integrators' error
    /// control and are not used by the exact propagator.
    pub tolerances: &'static str,
    /// Kinetic-energy model.
    pub model: Model,
    /// Number of elements.
    pub elements: usize,
    /// Tip mass during the motion, kg.
    pub tip_mass: f64,
    /// Accepted steps (the integrators; 0 for the exact propagator, but for the steps of
    /// its held-contact phases on RADAU5).
    pub accepted_steps: u64,
    /// Rejected steps (the integrators).
    pub rejected_steps: u64,
    /// Right-hand-side evaluations (including event checks; the integrators).
    pub rhs_evaluations: u64,
    /// Jacobian evaluations (RADAU5; 0 otherwise).
    pub jacobian_evaluations: u64,
    /// Factorizations of the Newton matrices, one per real–complex pair (RADAU5).
    pub factorizations: u64,
    /// Simplified Newton iterations, each one real and one complex solve (RADAU5).
    pub linear_solves: u64,
    /// Phases of constant joint mode propagated (one more than the restarts).
    pub phases: u64,
    /// Located events (joint-mode switches and hub-law switches).
    pub events: u64,
    /// Phases that the exact propagation handed to RADAU5: those with the tip held on the
    /// wall or the object held on the face (0 for the other methods).
    pub radau5_phases: u64,
    /// Flexible modes the exact propagator kept per joint mode (None: all of them; see
    /// `[simulation] modes`).
    pub modes: Option<usize>,
    /// Energy dropped by the modal truncation (the part of the state outside the kept
    /// modes at each phase start), J; 0 without truncation. The balances discount it.
    pub truncated_energy: f64,
    /// Angular momentum dropped by the modal truncation, kg m²/s.
    pub truncated_momentum: f64,
    /// Wall time of the integration, s.
    pub wall_time_s: f64,
    /// Number of samples written.
    pub samples: usize,
    /// Time reached, s.
    pub final_time: f64,
    /// Post-event joint rate used as initial value, rad/s.
    pub initial_joint_rate: f64,
    /// Post-event tip rate used as initial value, m/s.
    pub initial_tip_rate: f64,
    /// max |q6(t)| over the run, m: the continuous-time extreme, located on the dense
    /// output or the closed form between the samples (`dynamics::peaks`).
    pub peak_tip_deflection: f64,
    /// max |M(0)(t)| over the run (root bending moment), N m, continuous-time.
    pub peak_root_moment: f64,
    /// max |tip shear(t)| over the run, N, continuous-time.
    pub peak_tip_shear: f64,
    /// max |q6| over the output samples only, m (≤ `peak_tip_deflection`).
    pub peak_tip_deflection_sampled: f64,
    /// max |M(0)| over the output samples only, N m.
    pub peak_root_moment_sampled: f64,
    /// max |tip shear| over the output samples only, N.
    pub peak_tip_shear_sampled: f64,
    /// Final joint angle, rad.
    pub final_joint_angle: f64,
    /// Final joint rate, rad/s.
    pub final_joint_rate: f64,
    /// Time of the last stick if the joint ends the run stuck, s.
    pub settle_time: Option<f64>,
    /// Number of stick/slip transitions.
    pub stick_slip_switches: usize,
    /// Number of stick resets (band entries).
    pub stick_resets: usize,
    /// Sum of |reset impulse|, N m s.
    pub reset_impulse_total: f64,
    /// The impacts on the joint stops and the wall, in time order
    /// ([`crate::dynamics::stops`], [`crate::dynamics::walls`]): the last one of an
    /// accumulating series is plastic, regime "held".
    pub impacts: Vec<Impact>,
    /// Time from which the joint stays held at a stop to the end, s (None: it does not
    /// end held).
    pub held_from: Option<f64>,
    /// Time from which the tip stays held on the wall to the end, s (None: it does not end
    /// held; [`crate::dynamics::walls`]).
    pub tip_held_from: Option<f64>,
    /// Time from which the free object stays held on the end effector's face to the end, s
    /// (None: it does not end held; [`crate::dynamics::recontact`]).
    pub object_held_from: Option<f64>,
    /// E(0), J.
    pub initial_energy: f64,
    /// E at the end, J.
    pub final_energy: f64,
    /// max over the samples of |E(t) − E(0)|, divided by the energy scale
    /// max(|E(0)|, max over the samples of E) (E: kinetic + strain energy of the arm and
    /// the free object): the drift of E, an integration-error measure only without
    /// friction, damping, control or a prescribed hub.
    pub energy_drift: f64,
    /// max over the samples of |E(t) − W(t) − E(0)| (the `energy_balance` column), divided
    /// by the same energy scale: the integration error of the energy balance.
    pub energy_balance_error: f64,
    /// H(0), kg m²/s.
    pub initial_angular_momentum: f64,
    /// max over the samples of |H(t) − H(0)|, divided by max over the samples of |H|: the
    /// drift of the angular momentum, an integration-error measure only without hub
    /// torques.
    pub momentum_drift: f64,
    /// max over the samples of |H(t) − A(t) − H(0)| (the `momentum_balance` column),
    /// divided by max over the samples of |H|: the integration error of the momentum
    /// balance.
    pub momentum_balance_error: f64,
    /// Set when the integration stopped before the end.
    pub failure: Option<Failure>,
    /// The ways the run left the model's range of validity, one sentence each (empty for a
    /// run inside it): a tip deflection beyond [`DEFLECTION_WARNING_FRACTION`] of the link
    /// length; for `paper`/`stiffened`, a hub inertia ratio below
    /// [`HUB_INERTIA_WARNING_RATIO`] at the samples.
    pub warnings: Vec<String>,
}

/// The samples and summary of a run (possibly cut short: see `summary.failure`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimulationRun {
    /// Samples at the scenario's sample rate.
    pub samples: Vec<Sample>,
    /// Statistics.
    pub summary: Summary,
}

/// The joint's state in the right-hand side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Joint {
    /// No friction: the hub turns freely under the control torque.
    Free,
    /// Karnopp mode.
    Friction(JointMode),
    /// Prescribed motion.
    Driven,
    /// Held at a joint stop (persistent contact): q1 fixed, q̇1 = 0, the stop's reaction
    /// holds it ([`crate::dynamics::stops`]).
    Held(StopSide),
}

impl Joint {
    /// Whether the hub is at rest with q1 fixed (stuck by friction or held by a stop).
    pub(crate) fn is_locked(self) -> bool {
        matches!(self, Joint::Friction(JointMode::Stick) | Joint::Held(_))
    }
}

/// The arm as an ODE system.
///
/// The link is the FE model `eq` (`linear`, `paper`, `stiffened`), or, for
/// `geometrically_exact`, the cable `cable` (`eq` is then its linearization, the `linear`
/// FE model on the same mesh, kept for the mesh and the arm's constants). Its coordinates
/// are those of the link in use: (q1, d) for the FE models, the cable's
/// p = (λ, q1, r_1, r'_1, …) otherwise; the hub angle is entry `joint_index` of them.
#[derive(Clone)]
pub(crate) struct ArmSystem {
    pub(crate) eq: ArmEquations,
    pub(crate) cable: Option<CableEquations>,
    /// Index of the hub angle q1 among the link's coordinates (0 FE, 1 cable).
    pub(crate) joint_index: usize,
    /// Number of the link's coordinates.
    pub(crate) n: usize,
    pub(crate) friction: Option<Friction>,
    pub(crate) control: Option<Control>,
    pub(crate) hub: HubMotion,
    pub(crate) joint: Joint,
    /// The joint stops (None: none).
    pub(crate) stop: Option<JointStop>,
    /// The wall (None: none), and whether the tip is held on it (persistent contact,
    /// [`crate::dynamics::walls`]).
    pub(crate) wall: Option<Wall>,
    pub(crate) on_wall: bool,
    /// c of the wall's event function g + c, set where the tip leaves the wall
    /// ([`ArmSystem::rebase_wall_event`]).
    pub(crate) wall_offset: f64,
    /// The same for the joint stops' gaps (upper, lower; [`ArmSystem::rebase_stop_events`]).
    stop_offset: [f64; 2],
    /// The free object as a contact partner (re-contact on; its centre and velocity are
    /// the state's entries 2n + 2 …), whether it is held on the face, the offset c of its
    /// event function, and whether it has passed beside the face (no longer checked).
    pub(crate) object: Option<ObjectContact>,
    pub(crate) on_object: bool,
    pub(crate) object_offset: f64,
    pub(crate) object_gone: bool,
    /// The held object's acceleration c̈ = λ n/m, m/s² (0 in flight).
    object_acc: [f64; 2],
    acc: Vec<f64>,
    /// Scratch of the coordinates' length (the wall's force response).
    response: Vec<f64>,
}

/// Torques and accelerations at one state.
#[derive(Debug, Clone, Copy)]
struct Evaluation {
    result: HubResult,
    friction: f64,
    motor: f64,
    /// The stop's reaction torque (held joint), N m, plus the moment of the wall's force
    /// on a held tip about the joint.
    stop: f64,
    /// The wall's force on a held tip λ, N (0 when not held), and its power λ ġ, W.
    contact: f64,
    contact_power: f64,
    /// The wall's moment about the joint λ a1, N m.
    contact_moment: f64,
}

impl ArmSystem {
    /// The arm with its joint laws, in joint mode `joint`.
    pub(crate) fn new(
        eq: ArmEquations,
        friction: Option<Friction>,
        control: Option<Control>,
        hub: HubMotion,
        joint: Joint,
    ) -> Self {
        let n = eq.dofs();
        Self {
            eq,
            cable: None,
            joint_index: 0,
            n,
            friction,
            control,
            hub,
            joint,
            stop: None,
            wall: None,
            on_wall: false,
            wall_offset: 0.0,
            stop_offset: [0.0; 2],
            object: None,
            on_object: false,
            object_offset: 0.0,
            object_gone: false,
            object_acc: [0.0; 2],
            acc: vec![0.0; n],
            response: vec![0.0; n],
        }
    }

    /// The same arm with the wall `wall`.
    pub(crate) fn with_wall(mut self, wall: Option<Wall>) -> Self {
        self.wall = wall;
        self
    }

    /// The same arm with the free object `object` as a contact partner (when re-contact
    /// is on: [`ObjectContact::active`]).
    pub(crate) fn with_object(mut self, object: Option<ObjectContact>) -> Self {
        self.object = object.filter(|c| c.active());
        self
    }

    /// The object's centre and velocity in a state y (re-contact on).
    pub(crate) fn flight(&self, y: &[f64]) -> Option<Flight> {
        self.object.map(|_| {
            let b = 2 * self.n + 2;
            Flight {
                position: [y[b], y[b + 1]],
                velocity: [y[b + 2], y[b + 3]],
            }
        })
    }

    /// The held object's contact at state y (re-contact on).
    fn object_held(&self, y: &[f64], contact: &ObjectContact) -> walls::Held {
        let flight = self.flight(y).expect("re-contact on");
        recontact::held(&self.tip(y), contact, &flight, y[self.n])
    }

    /// The same arm with the joint stops `stop`.
    pub(crate) fn with_stop(mut self, stop: Option<JointStop>) -> Self {
        self.stop = stop;
        self
    }

    /// The same arm with the geometrically exact link `cable` in place of the FE one.
    pub(crate) fn with_cable(mut self, cable: CableEquations) -> Self {
        self.n = cable.dofs();
        self.joint_index = 1;
        self.acc = vec![0.0; self.n];
        self.response = vec![0.0; self.n];
        self.cable = Some(cable);
        self
    }

    fn control_torque(&self, q1: f64, q1dot: f64) -> f64 {
        self.control.map_or(0.0, |c| c.torque(q1, q1dot))
    }

    /// The joint rate q̇1 in a state y, rad/s.
    pub(crate) fn joint_rate(&self, y: &[f64]) -> f64 {
        y[self.n + self.joint_index]
    }

    /// Kinetic energy of the arm at (q, v), J.
    pub(crate) fn kinetic_energy(&mut self, q: &[f64], v: &[f64]) -> f64 {
        match &self.cable {
            Some(c) => c.kinetic_energy(q, v),
            None => self.eq.kinetic_energy(q, v),
        }
    }

    /// Strain energy of the link at q, J.
    pub(crate) fn strain_energy(&mut self, q: &[f64]) -> f64 {
        match &self.cable {
            Some(c) => c.strain_energy(q),
            None => self.eq.strain_energy(q),
        }
    }

    /// Angular momentum of the arm about the joint at (q, v), kg m²/s.
    pub(crate) fn angular_momentum(&mut self, q: &[f64], v: &[f64]) -> f64 {
        match &self.cable {
            Some(c) => c.angular_momentum(q, v),
            None => self.eq.angular_momentum(q, v),
        }
    }

    /// Brings the joint rate to `target` (rad/s) with a hub impulse (the stick reset:
    /// target 0; a stop impact: −e q̇1⁻); returns the impulse, N m s.
    fn hub_velocity_reset(&mut self, q: &[f64], v: &mut [f64], target: f64) -> f64 {
        match &self.cable {
            // Lengths match by construction (the state is the cable's).
            Some(c) => c.hub_velocity_reset(q, v, target).unwrap_or(0.0),
            None => self.eq.hub_velocity_reset(q, v, target),
        }
    }

    /// Accelerations into `self.acc` and the torques, in joint mode `joint`.
    fn evaluate(&mut self, t: f64, y: &[f64], joint: Joint) -> Evaluation {
        let n = self.n;
        let (q, v) = (&y[..n], &y[n..2 * n]);
        let j = self.joint_index;
        let motor = self.control_torque(q[j], v[j]);
        let (hub, slip) = match joint {
            Joint::Free => (Hub::Torque(motor), 0.0),
            Joint::Driven => {
                let (_, _, acc) = self.hub.prescribed(t).unwrap_or((0.0, 0.0, 0.0));
                (Hub::Acceleration(acc), 0.0)
            }
            Joint::Friction(JointMode::Stick) | Joint::Held(_) => (Hub::Acceleration(0.0), 0.0),
            Joint::Friction(JointMode::Slip(s)) => {
                let f = self.friction.map_or(0.0, |f| f.slip_torque(s, v[j]));
                (Hub::Torque(motor + f), f)
            }
        };
        let mut result = match &mut self.cable {
            Some(c) => c.accelerations(q, v, hub, &mut self.acc),
            None => self.eq.accelerations(q, v, hub, &mut self.acc),
        };
        // A tip held on the wall: its normal force keeps g̈ = 0 (the FE models only; a
        // locked or driven hub keeps its prescribed q̈1, the holding torque changes).
        let (mut contact, mut contact_power, mut contact_moment) = (0.0, 0.0, 0.0);
        if let (true, Some(wall), None) = (self.on_wall, self.wall, &self.cable) {
            let locked = matches!(hub, Hub::Acceleration(_));
            let (lambda, moment, torque, power) = walls::holding_force(
                &mut self.eq,
                &wall,
                q,
                v,
                &mut self.acc,
                locked,
                &mut self.response,
            );
            result.torque += torque;
            (contact, contact_power, contact_moment) = (lambda, power, moment);
        }
        // The object held on the face: λ n on it, −λ n on the arm at r_c (internal: no
        // moment about the joint in A; the pair's power λ ġ in W).
        self.object_acc = [0.0; 2];
        if let (true, Some(object)) = (self.on_object, self.object) {
            let locked = matches!(hub, Hub::Acceleration(_));
            let held = self.object_held(y, &object);
            let (lambda, torque) = walls::hold(
                &mut self.eq,
                &held,
                q,
                &mut self.acc,
                locked,
                &mut self.response,
            );
            result.torque += torque;
            let tip = self.tip(y);
            let flight = self.flight(y).expect("re-contact on");
            let rate = recontact::gap_rate(&tip, &flight, v[0], v[self.eq.mesh().tip()]);
            let a = lambda / object.mass;
            self.object_acc = [a * tip.transverse[0], a * tip.transverse[1]];
            contact = lambda;
            contact_power = lambda * rate;
        }
        let (friction, motor, stop) = match joint {
            Joint::Driven => (0.0, result.torque, 0.0),
            Joint::Friction(JointMode::Stick) => (result.torque - motor, motor, 0.0),
            // The stop carries the whole holding torque (held has priority over friction).
            Joint::Held(_) => (0.0, motor, result.torque - motor),
            _ => (slip, motor, 0.0),
        };
        Evaluation {
            result,
            friction,
            motor,
            stop: stop + contact_moment,
            contact,
            contact_power,
            contact_moment,
        }
    }

    /// Rebases the wall's event function g + c at a state y where the tip leaves the wall
    /// (a rebound, a release): c = δ − g(y) with δ = [`walls::EVENT_MARGIN`] l, so that
    /// the event function starts at +δ. The located impact leaves g on the far side of
    /// its root (slightly negative, Brent's method); without the rebase a rebound that
    /// returns within the integrator's next step would start and end that step below 0
    /// and its return would not be seen (found on a 0.76 m/s strike whose 13th
    /// sub-impact returned 2e-5 s later: the tip passed the wall by 5 cm). The return is
    /// then located at g = −c, within 2δ of the wall.
    pub(crate) fn rebase_wall_event(&mut self, y: &[f64]) {
        if let Some(wall) = self.wall {
            let tip = self.tip(y);
            self.wall_offset = walls::EVENT_MARGIN * tip.length - tip.gap(&wall);
        }
    }

    /// Rebases the object's event function g + c at a state y where it leaves the face, as
    /// [`rebase_wall_event`](Self::rebase_wall_event) for the wall.
    pub(crate) fn rebase_object_event(&mut self, y: &[f64]) {
        if let (Some(object), Some(flight)) = (self.object, self.flight(y)) {
            let tip = self.tip(y);
            self.object_offset =
                walls::EVENT_MARGIN * tip.length - recontact::gap(&tip, &object, flight.position);
        }
    }

    /// Rebases the joint stops' event functions g + c at a state y where the hub leaves a
    /// stop (a rebound, a release), as [`rebase_wall_event`](Self::rebase_wall_event) for
    /// the wall: c = δ − g on a side whose gap g is below δ = [`walls::EVENT_MARGIN`]
    /// max(1, |θ|), else 0. (The integrators only: the exact propagator's march bounds the
    /// gap's closed form and finds the return after any start.)
    pub(crate) fn rebase_stop_events(&mut self, y: &[f64]) {
        let Some(stop) = self.stop else {
            return;
        };
        let q1 = y[self.joint_index];
        for (k, side) in [StopSide::Max, StopSide::Min].into_iter().enumerate() {
            self.stop_offset[k] = match (stop.gap(side, q1), stop.bound(side)) {
                (Some(gap), Some(bound)) => {
                    let delta = walls::EVENT_MARGIN * bound.abs().max(1.0);
                    if gap < delta { delta - gap } else { 0.0 }
                }
                _ => 0.0,
            };
        }
    }

    /// The tip's position and axes at state y (the FE models).
    pub(crate) fn tip(&self, y: &[f64]) -> Tip {
        let mesh = self.eq.mesh();
        Tip::new(mesh.length, y[0], y[mesh.tip()])
    }

    /// Whether the end effector is held on `partner`.
    pub(crate) fn held_on(&self, partner: Partner) -> bool {
        match partner {
            Partner::Wall => self.on_wall,
            Partner::Object => self.on_object,
        }
    }

    fn set_held(&mut self, partner: Partner, held: bool) {
        match partner {
            Partner::Wall => self.on_wall = held,
            Partner::Object => self.on_object = held,
        }
    }

    /// Rebases the event function of `partner` (the end effector leaves it).
    fn rebase_partner(&mut self, partner: Partner, y: &[f64]) {
        match partner {
            Partner::Wall => self.rebase_wall_event(y),
            Partner::Object => self.rebase_object_event(y),
        }
    }

    /// The held contact with `partner` at state y (the FE models; `partner` present).
    fn held_contact(&self, partner: Partner, y: &[f64]) -> walls::Held {
        let n = self.n;
        let tip = self.tip(y);
        match partner {
            Partner::Wall => walls::Held::wall(
                &tip,
                &self.wall.expect("a wall"),
                y[n],
                y[n + self.eq.mesh().tip()],
            ),
            Partner::Object => self.object_held(y, &self.object.expect("re-contact on")),
        }
    }

    /// The gap rate ġ and acceleration g̈ to `partner` at state y in joint mode `joint`
    /// (the FE models; the contact's own force included when held).
    fn partner_rates(&mut self, t: f64, y: &[f64], joint: Joint, partner: Partner) -> (f64, f64) {
        let n = self.n;
        let tip_index = self.eq.mesh().tip();
        self.evaluate(t, y, joint);
        let held = self.held_contact(partner, y);
        let (a1, a2) = held.jacobian;
        let (q1dot, q6dot) = (y[n], y[n + tip_index]);
        let (own_rate, own_acc) = match partner {
            Partner::Wall => (0.0, 0.0),
            Partner::Object => {
                let tip = self.tip(y);
                let flight = self.flight(y).expect("re-contact on");
                let normal = tip.transverse;
                (
                    normal[0] * flight.velocity[0] + normal[1] * flight.velocity[1],
                    normal[0] * self.object_acc[0] + normal[1] * self.object_acc[1],
                )
            }
        };
        (
            a1 * q1dot + a2 * q6dot + own_rate,
            a1 * self.acc[0] + a2 * self.acc[tip_index] + held.curvature + own_acc,
        )
    }

    /// The friction torque that would hold the joint at this state, N m.
    pub(crate) fn holding_torque(&mut self, t: f64, y: &[f64]) -> f64 {
        self.evaluate(t, y, Joint::Friction(JointMode::Stick))
            .friction
    }
}

impl OdeSystem for ArmSystem {
    fn dim(&self) -> usize {
        2 * self.n + 2 + if self.object.is_some() { 4 } else { 0 }
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let n = self.n;
        let e = self.evaluate(t, y, self.joint);
        dydt[..n].copy_from_slice(&y[n..2 * n]);
        dydt[n..2 * n].copy_from_slice(&self.acc);
        let q1dot = self.joint_rate(y);
        dydt[2 * n] = e.result.torque * q1dot - e.result.damping_power + e.contact_power;
        dydt[2 * n + 1] = e.result.torque + e.contact_moment;
        if self.object.is_some() {
            let b = 2 * n + 2;
            dydt[b] = y[b + 2];
            dydt[b + 1] = y[b + 3];
            dydt[b + 2] = self.object_acc[0];
            dydt[b + 3] = self.object_acc[1];
        }
    }

    fn event_count(&self) -> usize {
        if self.object.is_some() {
            10
        } else if self.wall.is_some() {
            8
        } else if self.stop.is_some() {
            6
        } else {
            3
        }
    }

    fn events(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
        g.fill(1.0);
        let q1dot = self.joint_rate(y);
        match (self.joint, self.friction) {
            (Joint::Friction(JointMode::Slip(s)), Some(f)) => {
                g[0] = s as f64 * q1dot - f.stick_band;
                g[1] = s as f64 * q1dot;
            }
            (Joint::Friction(JointMode::Stick), Some(f)) => {
                g[0] = self.holding_torque(t, y).abs() - f.static_torque;
            }
            _ => {}
        }
        if let Some(ts) = self.hub.switch_time() {
            g[2] = t - ts;
        }
        if let Some(stop) = self.stop {
            // Gaps (an impact: falling through 0), and a held joint's release σR (rising).
            let q1 = y[self.joint_index];
            match self.joint {
                Joint::Held(side) => {
                    g[RELEASE_EVENT] = side.sign() * self.holding_torque(t, y);
                }
                _ => {
                    if let Some(gap) = stop.gap(StopSide::Max, q1) {
                        g[GAP_MAX_EVENT] = gap + self.stop_offset[0];
                    }
                    if let Some(gap) = stop.gap(StopSide::Min, q1) {
                        g[GAP_MIN_EVENT] = gap + self.stop_offset[1];
                    }
                }
            }
        }
        if let Some(wall) = self.wall {
            if self.on_wall {
                // Release: the wall's force falling through 0.
                g[WALL_RELEASE_EVENT] = self.evaluate(t, y, self.joint).contact;
            } else {
                g[WALL_EVENT] = self.tip(y).gap(&wall) + self.wall_offset;
            }
        }
        if let (Some(object), false) = (self.object, self.object_gone) {
            if self.on_object {
                // Release: the face's force falling through 0.
                g[OBJECT_RELEASE_EVENT] = self.evaluate(t, y, self.joint).contact;
            } else {
                let flight = self.flight(y).expect("re-contact on");
                g[OBJECT_EVENT] =
                    recontact::gap(&self.tip(y), &object, flight.position) + self.object_offset;
            }
        }
    }

    fn event_direction(&self, index: usize) -> Direction {
        match (index, self.joint) {
            (
                GAP_MAX_EVENT | GAP_MIN_EVENT | WALL_EVENT | WALL_RELEASE_EVENT | OBJECT_EVENT
                | OBJECT_RELEASE_EVENT,
                _,
            ) => Direction::Falling,
            (RELEASE_EVENT, _) => Direction::Rising,
            (2, _) => Direction::Rising,
            (_, Joint::Friction(JointMode::Stick)) => Direction::Rising,
            _ => Direction::Falling,
        }
    }
}

/// The event solved for the finite motion's initial velocities, and the arm after it.
struct Start {
    outcome: Outcome,
    /// Velocities v (paper's coordinates) at t = 0⁺.
    velocities: Vec<f64>,
    /// Tip mass during the motion, kg.
    tip_mass: f64,
    /// Free-flying object: (mass, position at t = 0, velocity), inertial.
    object: Option<(f64, [f64; 2], [f64; 2])>,
}

/// Tip mass during the motion and the free-flying object, from the contact law.
#[allow(clippy::type_complexity)]
fn after_event(
    problem: &ImpulseProblem,
    motion: &FiniteMotion,
    object_velocity: [f64; 2],
) -> Result<(f64, Option<(f64, [f64; 2], [f64; 2])>), SimulationError> {
    let l = problem.arm.length;
    let q6 = problem.state.deflection.eval(l);
    // The object's centre: on the face's normal e⊥ at its radius R from the tip.
    let radius = motion.object_contact.map_or(0.0, |c| c.radius);
    let tip_position = to_inertial(problem.state.joint_angle, [l, q6 + radius]);
    Ok(match (problem.event.contact, problem.object.inertia) {
        (Contact::Capture, ObjectInertia::Mass(m)) => (problem.arm.tip_mass + m, None),
        (Contact::Capture, ObjectInertia::Fixed) => {
            return Err(SimulationError::Unsupported(
                "the finite motion after capturing a fixed object (the arm welded to a wall) is not modelled".into(),
            ));
        }
        (_, ObjectInertia::Mass(m)) => (
            problem.arm.tip_mass,
            Some((m, tip_position, object_velocity)),
        ),
        (_, ObjectInertia::Fixed) => (problem.arm.tip_mass, None),
    })
}

fn start(
    problem: &ImpulseProblem,
    motion: &FiniteMotion,
    eq: &mut ArmEquations,
    q: &[f64],
) -> Result<Start, SimulationError> {
    let p = motion.event_problem(problem);
    let mesh = *eq.mesh();
    let (outcome, mut velocities) = match motion.settings.initial_state {
        InitialState::FiniteElement => {
            let s = solve_fe(&p, mesh.elements)?;
            (s.outcome, s.velocities)
        }
        InitialState::Continuous => {
            let s = solve_continuous(&p)?;
            // Interior nodes from ẇ⁺(x); the tip node takes the tip's own rate q̇6⁺.
            let mut v = mesh.interpolate(&s.deflection_rate);
            v[0] = s.outcome.joint_rate;
            v[mesh.tip()] = s.outcome.tip_rate;
            (s.outcome, v)
        }
        InitialState::Projected => {
            let s = solve_continuous(&p)?;
            let rate = s.outcome.joint_rate;
            let field = s
                .deflection_rate
                .add(&crate::model::Polynomial::new(vec![0.0, rate]));
            let u_tip = mesh.length * rate + s.outcome.tip_rate;
            let v = eq.project_velocities(q, rate, &field, u_tip);
            (s.outcome, v)
        }
    };
    if let Some((_, rate, _)) = motion.hub.prescribed(0.0) {
        velocities[0] = rate;
    }
    let (tip_mass, object) = after_event(problem, motion, outcome.object_velocity)?;
    Ok(Start {
        outcome,
        velocities,
        tip_mass,
        object,
    })
}

/// The geometrically exact link after the event and its state (p, ṗ) at t = 0⁺. With
/// `initial_state = "finite_element"` the event is solved on the cable itself, at the
/// pre-event configuration ([`solve_cable_event`]; `st.outcome` becomes its outcome);
/// otherwise the FE velocities of `st` (continuous or projected) are mapped to the cable
/// ([`CableEquations::state_from_linear`], exact at the straight configuration). A driven
/// hub takes its prescribed rate through a hub impulse.
fn cable_start(
    problem: &ImpulseProblem,
    elements: usize,
    motion: &FiniteMotion,
    q: &[f64],
    st: &mut Start,
) -> Result<(CableEquations, Vec<f64>, Vec<f64>), SimulationError> {
    let options = CableOptions {
        axial_rigidity: None,
        damping: motion.damping,
    };
    let link =
        |e: CableError| SimulationError::Unsupported(format!("geometrically exact link: {e}"));
    let cable = CableEquations::new(&problem.arm, st.tip_mass, elements, options).map_err(link)?;
    let (p, mut pv) = match motion.settings.initial_state {
        InitialState::FiniteElement => {
            let before = CableEquations::new(&problem.arm, problem.arm.tip_mass, elements, options)
                .map_err(link)?;
            let s = solve_cable_event(&motion.event_problem(problem), &before)?;
            st.outcome = s.outcome;
            if let Some((m, _, _)) = st.object {
                st.object = Some((
                    m,
                    cable.tip_position(&s.positions),
                    st.outcome.object_velocity,
                ));
            }
            (s.positions, s.velocities)
        }
        _ => cable.state_from_linear(q, &st.velocities).map_err(link)?,
    };
    if let Some((_, rate, _)) = motion.hub.prescribed(0.0) {
        // (A no-op when the rate already holds: the impulse is then zero.)
        cable.hub_velocity_reset(&p, &mut pv, rate).map_err(link)?;
    }
    Ok((cable, p, pv))
}

/// Per-component absolute tolerances of the state y = (q, v, W, A) for the integrators'
/// error norms, from the user's `atol` (m for deflections, rad for the joint angle, and
/// per second for the rates).
///
/// A nodal slope (rad) has no length of its own: an error δθ at a node moves the Hermite
/// deflection field by at most (4/27)·h·δθ inside its elements (the slope shape function
/// h·ξ(1 − ξ)² peaks at ξ = 1/3), so the slopes and their rates get atol/h, which bounds
/// the deflection *field* by atol like the nodal deflections, on every mesh. With one
/// atol for all entries the slope tolerance would tighten relative to the field like 1/N
/// and put the step-size control at the mercy of rounding on fine meshes (measured with
/// RADAU5, `stiffened`, 100 elements: 9.2 k steps with atol for every entry, 6.2 k with
/// atol/h for the slopes, the same switches and final angle to 1e-9 rad). The joint angle,
/// the deflections, the quadratures W, A keep atol. The geometrically exact link's
/// coordinates likewise ([`CableEquations::state_tolerances`]).
pub(crate) fn state_tolerances(sys: &ArmSystem, atol: f64, dim: usize) -> Vec<f64> {
    if let Some(c) = &sys.cable {
        let mut tol = c.state_tolerances(atol);
        tol.resize(dim, atol);
        return tol;
    }
    let n = sys.n;
    let slope = atol / sys.eq.mesh().h();
    (0..dim)
        .map(|i| {
            // Index within q or v; slopes are the even entries from 2 on (Mesh layout).
            let k = if i < 2 * n { i % n } else { 1 };
            if k >= 2 && k % 2 == 0 { slope } else { atol }
        })
        .collect()
}

/// The state just after the event from which [`simulate`] starts the finite motion:
/// (q, v) in the paper's coordinates (q1, d) and (q̇1, ḋ), n = 2N + 1 entries each, before a
/// stick reset of a joint that starts inside the friction band.
pub fn initial_state(
    problem: &ImpulseProblem,
    elements: usize,
    motion: &FiniteMotion,
) -> Result<(Vec<f64>, Vec<f64>), SimulationError> {
    let (eq, q) = equations_for(problem, elements, motion)?;
    let mut eq = eq;
    let st = start(problem, motion, &mut eq, &q)?;
    Ok((q, st.velocities))
}

/// The equations of the arm after the event and the configuration q at t = 0.
fn equations_for(
    problem: &ImpulseProblem,
    elements: usize,
    motion: &FiniteMotion,
) -> Result<(ArmEquations, Vec<f64>), SimulationError> {
    let mesh = crate::beam::Mesh::new(problem.arm.length, elements.max(1));
    let (tip_mass, _) = after_event(problem, motion, problem.object.velocity)?;
    let link_mass = problem.arm.linear_density * problem.arm.length;
    if tip_mass > MAX_TIP_MASS_RATIO * link_mass {
        return Err(SimulationError::Unsupported(format!(
            "object.mass, arm.tip_mass: the tip carries {} kg during the motion, more than {} times the link's mass ρAl = {} kg; beyond that the mass matrix is too ill-conditioned for double precision (the motion is then that of a tip moving at constant velocity, which is not modelled)",
            crate::scenario::shown(tip_mass),
            crate::scenario::shown(MAX_TIP_MASS_RATIO),
            crate::scenario::shown(link_mass),
        )));
    }
    let eq = ArmEquations::new(
        &problem.arm,
        tip_mass,
        elements,
        motion.settings.model,
        motion.damping,
    )?;
    let mut q = mesh.interpolate(&problem.state.deflection);
    q[0] = problem.state.joint_angle;
    Ok((eq, q))
}

/// Runs the finite motion of `problem` with `elements` elements and the `motion`
/// settings. `progress` is called with the time reached (s) as the run advances: after
/// every phase (joint-mode switch) and, within one, at most every [`PROGRESS_INTERVAL`]
/// of wall time (a caller may unwind out of it to stop the run; nothing is left behind).
/// An integration failure does not lose the samples computed so far: it is reported in
/// `summary.failure`.
pub fn simulate(
    problem: &ImpulseProblem,
    elements: usize,
    motion: &FiniteMotion,
    progress: &mut dyn FnMut(f64),
) -> Result<SimulationRun, SimulationError> {
    let settings = motion.settings;
    let (mut eq, q) = equations_for(problem, elements, motion)?;
    let mut st = start(problem, motion, &mut eq, &q)?;
    let joint = if motion.hub != HubMotion::Free {
        Joint::Driven
    } else if motion.friction.is_some() {
        Joint::Friction(JointMode::Stick)
    } else {
        Joint::Free
    };
    let mut sys = ArmSystem::new(eq, motion.friction, motion.control, motion.hub, joint)
        .with_stop(motion.joint_stop)
        .with_wall(motion.wall);
    if settings.model != Model::GeometricallyExact && st.object.is_some_and(|o| o.0 > 0.0) {
        sys = sys.with_object(motion.object_contact);
    }
    let (q, v) = match settings.model {
        Model::GeometricallyExact => {
            let (cable, p, pv) = cable_start(problem, elements, motion, &q, &mut st)?;
            sys = sys.with_cable(cable);
            (p, pv)
        }
        _ => (q, std::mem::take(&mut st.velocities)),
    };
    let n = sys.n;

    // y0 = (q, v, W = 0, A = 0), and the object's (c, ċ) with re-contact on.
    let mut y = vec![0.0; 2 * n + 2];
    y[..n].copy_from_slice(&q);
    y[n..2 * n].copy_from_slice(&v);
    if let (Some(_), Some((_, c, u))) = (sys.object, st.object) {
        y.extend_from_slice(&[c[0], c[1], u[0], u[1]]);
    }

    let mut resets = 0usize;
    let mut reset_total = 0.0;
    let mut switches = 0usize;
    let mut settle: Option<f64> = None;

    // Initial joint mode.
    if let (Joint::Friction(_), Some(f)) = (sys.joint, motion.friction) {
        if sys.joint_rate(&y).abs() < f.stick_band {
            let (i, _) = reset_hub(&mut sys, &mut y, 0.0);
            if i != 0.0 {
                resets += 1;
                reset_total += i.abs();
            }
            let hold = sys.holding_torque(0.0, &y);
            sys.joint = Joint::Friction(f.mode_for(0.0, hold));
        } else {
            sys.joint = Joint::Friction(f.mode_for(sys.joint_rate(&y), 0.0));
        }
        if sys.joint == Joint::Friction(JointMode::Stick) {
            settle = Some(0.0);
        }
    }

    let energy0 = energy(&mut sys, &y, &st, 0.0);
    let momentum0 = momentum(&mut sys, &y, &st, 0.0);

    // A hub starting against a stop: an impact at t = 0 if it moves into it, else held
    // there if the arm pushes into it (after E(0), H(0): the impact is booked in W, A).
    let mut impacts: Vec<Impact> = Vec::new();
    let mut held_from: Option<f64> = None;
    if let Some(side) = contact(&sys, &y) {
        let rate = sys.joint_rate(&y);
        if side.sign() * rate > 0.0 {
            impacts.push(stop_impact(&mut sys, 0.0, &mut y, side));
            sys.rebase_stop_events(&y);
        } else if rate == 0.0 {
            sys.joint = at_rest_mode(&mut sys, 0.0, &y);
        }
        settle = (sys.joint == Joint::Friction(JointMode::Stick)).then_some(0.0);
        held_from = matches!(sys.joint, Joint::Held(_)).then_some(0.0);
    }
    // A tip starting on the wall: an impact at t = 0 if it moves into it, else held there
    // if the arm pushes into it.
    let mut tip_held_from: Option<f64> = None;
    let mut failure = None;
    if let Some(wall) = sys.wall {
        let tip = sys.tip(&y);
        if tip.gap(&wall) <= walls::CONTACT_GAP * tip.length {
            let (rate, _) = sys.partner_rates(0.0, &y, sys.joint, Partner::Wall);
            if rate < 0.0 {
                failure = record_contact_impact(
                    &mut sys,
                    Partner::Wall,
                    0.0,
                    &mut y,
                    &mut impacts,
                    (&mut resets, &mut reset_total),
                )
                .err();
            } else if rate == 0.0 {
                sys.on_wall = true;
                if sys.evaluate(0.0, &y, sys.joint).contact.partial_cmp(&0.0)
                    != Some(std::cmp::Ordering::Greater)
                {
                    sys.on_wall = false;
                }
            }
            settle = (sys.joint == Joint::Friction(JointMode::Stick)).then_some(0.0);
            tip_held_from = sys.on_wall.then_some(0.0);
        }
    }

    // The object on the face at t = 0 (re-contact on): an impact at once if the FE arm's
    // velocities bring them together faster than `rest_speed` (the event's FE solution
    // separates them; the continuous or projected states may not, by their
    // discretization error), held if they move together and the arm pushes it, else in
    // flight (a slower approach is then located as an impact).
    let mut object_held_from: Option<f64> = None;
    let mut passed_beside: Option<(f64, f64)> = None;
    if sys.object.is_some() && failure.is_none() {
        let (rate, _) = sys.partner_rates(0.0, &y, sys.joint, Partner::Object);
        let rest_speed = sys.object.map_or(0.0, |c| c.rest_speed);
        // (A plastic event leaves ġ = 0 to rounding: moving together, not an impact.)
        if rate <= -rest_speed {
            failure = record_contact_impact(
                &mut sys,
                Partner::Object,
                0.0,
                &mut y,
                &mut impacts,
                (&mut resets, &mut reset_total),
            )
            .err();
        } else if rate.abs() < rest_speed {
            sys.on_object = true;
            if sys.evaluate(0.0, &y, sys.joint).contact.partial_cmp(&0.0)
                != Some(std::cmp::Ordering::Greater)
            {
                sys.on_object = false;
            }
        }
        if !sys.on_object {
            sys.rebase_object_event(&y);
        }
        settle = (sys.joint == Joint::Friction(JointMode::Stick)).then_some(0.0);
        object_held_from = sys.on_object.then_some(0.0);
    }

    let propagation = motion.propagation().map_err(|reason| {
        SimulationError::Unsupported(format!("integrator = \"exact\": {reason}"))
    })?;
    let clock_start = Instant::now();
    let radau5_options = Radau5Options {
        max_step: settings.max_step,
        max_steps: settings.max_steps,
        atol_vec: Some(state_tolerances(&sys, settings.atol, y.len())),
        ..Radau5Options::new(settings.rtol, settings.atol)
    };
    // The exact propagation hands the phases with a held contact to RADAU5 ("Held contacts
    // under the exact propagation" in the module docs): `held_on_radau5` says which one is
    // running, `spare` keeps the other between its phases.
    let mut held_on_radau5 = propagation == Propagation::Exact && holds_contact(&sys);
    let mut spare: Option<Box<dyn Propagator>> = None;
    let mut radau5_phases = u64::from(held_on_radau5);
    let mut propagator: Box<dyn Propagator> = match propagation {
        Propagation::Exact if held_on_radau5 => Box::new(Radau5Propagator::new(
            radau5_options.clone(),
            &mut sys,
            0.0,
            &y,
            settings.duration,
        )?),
        Propagation::Explicit(method) => {
            let options = Options {
                max_step: settings.max_step,
                max_steps: settings.max_steps,
                atol_vec: Some(state_tolerances(&sys, settings.atol, y.len())),
                ..match method {
                    Method::Dopri5 => Options::dopri5(settings.rtol, settings.atol),
                    Method::Dop853 => Options::dop853(settings.rtol, settings.atol),
                }
            };
            Box::new(Stepper::new(options, &mut sys, 0.0, &y, settings.duration)?)
        }
        Propagation::Radau5 => Box::new(Radau5Propagator::new(
            radau5_options.clone(),
            &mut sys,
            0.0,
            &y,
            settings.duration,
        )?),
        Propagation::Exact => Box::new(ExactPropagator::new(
            &mut sys,
            motion,
            1.0 / settings.sample_rate,
            0.0,
            &y,
            settings.duration,
        )?),
    };
    let mut clock = SampleClock::new(0.0, 1.0 / settings.sample_rate, settings.duration)?;
    let mut log = SampleLog {
        samples: Vec::with_capacity((settings.duration * settings.sample_rate) as usize + 2),
        reference: (energy0, momentum0),
        ..SampleLog::default()
    };
    // The sample times and states (flat: no allocation per sample) of one `advance` of an
    // integrator, whose outputs need `sys` (lent to the propagator meanwhile).
    let mut raw_t: Vec<f64> = Vec::new();
    let mut raw_y: Vec<f64> = Vec::new();
    let dim = y.len();
    let mut events = 0u64;
    // A copy of the system evaluates the outputs on the integrators' steps (the
    // continuous-time extremes, `dynamics::peaks`) and assembles the samples a propagator
    // emits as outputs (the exact one) while `sys` is lent to the propagator.
    let mut probe = sys.clone();
    let mut probe_y = vec![0.0; dim];
    // The smallest hub inertia ratio at a sample, and its time (the nonlinear models).
    let mut lowest_inertia_ratio = (1.0f64, 0.0f64);
    let mut last_progress = Instant::now();
    let mut reached = 0.0f64;

    while failure.is_none() {
        raw_t.clear();
        raw_y.clear();
        probe.joint = sys.joint;
        probe.on_wall = sys.on_wall;
        probe.on_object = sys.on_object;
        probe.object_gone = sys.object_gone;
        propagator.set_step_budget(settings.max_steps.saturating_sub(propagator.stats().steps));
        let phase_start = propagator.time();
        let first_sample = log.samples.len();
        // What a truncation dropped (booked at the phase start, before these samples)
        // counts as removed from E(0) and H(0) in the balances.
        let (lost_e, lost_h) =
            truncation_of(&*propagator, &spare).map_or((0.0, 0.0), |(_, e, h)| (e, h));
        let base = (energy0 - lost_e, momentum0 - lost_h);
        let impact_count = impacts.len();
        let mut emitted = 0u32;
        let stop = propagator.advance(&mut sys, &mut clock, &mut |t, e| {
            // Progress inside a phase too (a long run may have one), at most every
            // PROGRESS_INTERVAL of wall time: where a caller can also stop the run.
            emitted = emitted.wrapping_add(1);
            // (A step's record carries its start, which may precede samples already
            // emitted: the report never goes back.)
            reached = reached.max(t);
            if emitted % 64 == 0 && last_progress.elapsed().as_secs_f64() >= PROGRESS_INTERVAL {
                last_progress = Instant::now();
                progress(reached);
            }
            match e {
                Emitted::State(yy) => {
                    raw_t.push(t);
                    raw_y.extend_from_slice(yy);
                }
                Emitted::Outputs(o) => {
                    // (An `advance` emits states or outputs, never both: the samples stay
                    // in time order.)
                    debug_assert!(raw_t.is_empty());
                    log.take(&probe, t, &o, &st, base, impact_count);
                }
                Emitted::Step { end, dense } => {
                    step_peaks(&mut log.peaks, &mut probe, &mut probe_y, t, end, dense);
                }
            }
        });
        for (&t, y) in raw_t.iter().zip(raw_y.chunks_exact(dim)) {
            let ratio = if sys.cable.is_some() {
                1.0
            } else {
                sys.eq.hub_inertia_ratio(&y[..n])
            };
            if ratio < lowest_inertia_ratio.0 || ratio.is_nan() {
                lowest_inertia_ratio = (ratio, t);
            }
            let o = arm_outputs(&mut sys, t, y);
            log.take(&sys, t, &o, &st, base, impact_count);
        }
        phase_peaks(
            &mut log.peaks,
            &mut *propagator,
            &sys,
            phase_start,
            &log.samples[first_sample..],
        );
        progress(propagator.time());
        // The step budget counts every phase: each advance may take what is left of it.
        let over_budget = matches!(
            stop,
            Err(PropagateError::Integrate(
                IntegrateError::TooManySteps { .. }
            ))
        );
        if over_budget && (propagation != Propagation::Exact || held_on_radau5) {
            failure = Some(Failure {
                time: propagator.time(),
                reason: format!(
                    "the integrator needed more than {} steps (the step budget \
                     `simulation.max_steps`; raise it, or check the scenario for a time scale \
                     far below the duration)",
                    settings.max_steps
                ),
            });
            break;
        }
        match stop {
            Ok(Stop::Finished) => break,
            Ok(Stop::Event { index, time, .. }) => {
                events += 1;
                let mut ye = propagator.state().to_vec();
                // A return of the object beside the face (|s| > b): it goes by the arm.
                let beside = (index == OBJECT_EVENT)
                    .then(|| {
                        let tip = sys.tip(&ye);
                        let flight = sys.flight(&ye).expect("re-contact on");
                        let contact = sys.object.expect("re-contact on");
                        let (_, offset) = recontact::face_coordinates(&tip, flight.position);
                        (!recontact::on_face(&contact, offset)).then_some(offset)
                    })
                    .flatten();
                if let Some(offset) = beside {
                    sys.object_gone = true;
                    passed_beside = Some((time, offset));
                } else if [GAP_MAX_EVENT, GAP_MIN_EVENT, WALL_EVENT, OBJECT_EVENT].contains(&index)
                {
                    let partner = match index {
                        WALL_EVENT => Some(Partner::Wall),
                        OBJECT_EVENT => Some(Partner::Object),
                        _ => None,
                    };
                    if let Some(partner) = partner {
                        let recorded = record_contact_impact(
                            &mut sys,
                            partner,
                            time,
                            &mut ye,
                            &mut impacts,
                            (&mut resets, &mut reset_total),
                        );
                        if let Err(f) = recorded {
                            failure = Some(f);
                            break;
                        }
                    } else {
                        let side = if index == GAP_MAX_EVENT {
                            StopSide::Max
                        } else {
                            StopSide::Min
                        };
                        impacts.push(stop_impact(&mut sys, time, &mut ye, side));
                        sys.rebase_stop_events(&ye);
                    }
                    if impacts.len() > MAX_IMPACTS {
                        failure = Some(Failure {
                            time,
                            reason: format!(
                                "more than {MAX_IMPACTS} impacts on the {} (chattering)",
                                if partner == Some(Partner::Object) {
                                    "object"
                                } else {
                                    "stops"
                                }
                            ),
                        });
                        break;
                    }
                    settle = (sys.joint == Joint::Friction(JointMode::Stick)).then_some(time);
                } else if index == OBJECT_RELEASE_EVENT {
                    // The face would pull: the object leaves it.
                    sys.on_object = false;
                    sys.rebase_object_event(&ye);
                } else if index == WALL_RELEASE_EVENT {
                    // The wall's force would pull: the tip leaves it.
                    sys.on_wall = false;
                    sys.rebase_wall_event(&ye);
                } else if index == RELEASE_EVENT {
                    // The stop's reaction would pull: the joint leaves it at rest.
                    sys.rebase_stop_events(&ye);
                    sys.joint = match sys.friction {
                        Some(f) => Joint::Friction(f.mode_for(0.0, sys.holding_torque(time, &ye))),
                        None => Joint::Free,
                    };
                    settle = (sys.joint == Joint::Friction(JointMode::Stick)).then_some(time);
                } else if index != 2 {
                    debug_assert!(motion.friction.is_some(), "friction events need friction");
                    switches += 1;
                    if switches > MAX_SWITCHES {
                        failure = Some(Failure {
                            time,
                            reason: format!(
                                "more than {MAX_SWITCHES} stick/slip switches (chattering)"
                            ),
                        });
                        break;
                    }
                    match sys.joint {
                        Joint::Friction(JointMode::Slip(_)) => {
                            let (i, _) = reset_hub(&mut sys, &mut ye, 0.0);
                            resets += 1;
                            reset_total += i.abs();
                            sys.joint = at_rest_mode(&mut sys, time, &ye);
                        }
                        _ => {
                            let hold = sys.holding_torque(time, &ye);
                            let direction: i8 = if hold < 0.0 { 1 } else { -1 };
                            sys.joint = Joint::Friction(JointMode::Slip(direction));
                            // A breakaway into a stop the hub rests against: held at once.
                            if let Some(side) = contact(&sys, &ye) {
                                if side.sign() * f64::from(direction) > 0.0 {
                                    sys.joint = Joint::Held(side);
                                }
                            }
                        }
                    }
                    settle = (sys.joint == Joint::Friction(JointMode::Stick)).then_some(time);
                }
                held_from = match sys.joint {
                    Joint::Held(_) => held_from.or(Some(time)),
                    _ => None,
                };
                tip_held_from = if sys.on_wall {
                    tip_held_from.or(Some(time))
                } else {
                    None
                };
                object_held_from = if sys.on_object {
                    object_held_from.or(Some(time))
                } else {
                    None
                };
                // Under the exact propagation a held contact runs on RADAU5, a free phase on
                // the exact propagator: switch where that changes.
                let want_radau5 = propagation == Propagation::Exact && holds_contact(&sys);
                let mut fresh = false;
                if want_radau5 != held_on_radau5 {
                    let next = match spare.take() {
                        Some(p) => Ok(p),
                        None => {
                            fresh = true;
                            new_hybrid_propagator(
                                want_radau5,
                                &radau5_options,
                                &mut sys,
                                motion,
                                time,
                                &ye,
                            )
                        }
                    };
                    match next {
                        Ok(next) => spare = Some(std::mem::replace(&mut propagator, next)),
                        Err(e) => {
                            failure = Some(Failure {
                                time,
                                reason: e.to_string(),
                            });
                            break;
                        }
                    }
                    held_on_radau5 = want_radau5;
                }
                radau5_phases += u64::from(want_radau5);
                if !fresh {
                    if let Err(e) = propagator.restart(&mut sys, time, &ye) {
                        failure = Some(Failure {
                            time,
                            reason: e.to_string(),
                        });
                        break;
                    }
                }
            }
            Err(e) => {
                failure = Some(Failure {
                    time: propagator.time(),
                    reason: e.to_string(),
                });
                break;
            }
        }
    }
    // A nonlinear FE model that stops where its hub inertia term has collapsed stopped
    // because of it (its mass matrix is near-singular or indefinite there): say so.
    if let Some(f) = failure.as_mut() {
        if sys.cable.is_none() && settings.model != Model::Linear {
            let y = propagator.state();
            let ratio = sys.eq.hub_inertia_ratio(&y[..n]);
            if ratio < lowest_inertia_ratio.0 || ratio.is_nan() {
                lowest_inertia_ratio = (ratio, propagator.time());
            }
            if ratio < HUB_INERTIA_WARNING_RATIO || ratio.is_nan() {
                f.reason = format!(
                    "the `{}` model's hub inertia term J_r + dᵀ(M_w − K_G)d fell to {} times \
                     its undeformed value at t = {} s ({}): a truncated expansion outside its \
                     range of validity, not a solver failure; use model = \"geometrically_exact\" \
                     (the integrator reported: {})",
                    settings.model.name(),
                    sig(ratio),
                    sig(propagator.time()),
                    if ratio <= 0.0 {
                        "the mass matrix is no longer positive definite"
                    } else {
                        "the mass matrix is nearly singular"
                    },
                    f.reason
                );
            }
        }
    }
    let wall = clock_start.elapsed().as_secs_f64();
    let stats = match &spare {
        Some(other) => add_stats(propagator.stats(), other.stats()),
        None => propagator.stats(),
    };
    let truncation = truncation_of(&*propagator, &spare);
    let SampleLog {
        samples,
        peaks,
        deepest_penetration,
        deepest_wall,
        deepest_object,
        maxima,
        ..
    } = log;
    let last = samples.last().copied();
    let e_scale = energy0.abs().max(maxima.energy).max(f64::MIN_POSITIVE);
    let h_scale = maxima.momentum.max(f64::MIN_POSITIVE);
    let sampled_peaks = maxima.peaks;
    // Every sample is a value of the continuous motion: the extremes are never below them.
    let true_peaks: [f64; 3] = std::array::from_fn(|k| peaks.value[k].max(sampled_peaks[k]));
    let mut warnings = Vec::new();
    let length = problem.arm.length;
    // The geometrically exact link has no small-deflection truncation.
    if sys.cable.is_none() && true_peaks[0] > DEFLECTION_WARNING_FRACTION * length {
        warnings.push(format!(
            "the tip deflection reaches {} m ({} % of the link length {} m) at t = {} s: beyond \
             the model's range of validity (|q6| ≤ {} % of the length)",
            sig(true_peaks[0]),
            sig(100.0 * true_peaks[0] / length),
            sig(length),
            sig(peaks.time[0]),
            100.0 * DEFLECTION_WARNING_FRACTION,
        ));
    }
    let (ratio, at) = lowest_inertia_ratio;
    if ratio < HUB_INERTIA_WARNING_RATIO || ratio.is_nan() {
        warnings.push(format!(
            "the hub inertia term J_r + dᵀ(M_w − K_G)d of the `{}` model falls to {} times its \
             undeformed value at t = {} s{}: outside the model's range of validity (ratio ≥ {})",
            settings.model.name(),
            sig(ratio),
            sig(at),
            if ratio <= 0.0 {
                " (the mass matrix is no longer positive definite)"
            } else {
                ""
            },
            HUB_INERTIA_WARNING_RATIO,
        ));
    }
    if let (Some((t, s)), Some(c)) = (passed_beside, sys.object) {
        warnings.push(format!(
            "the object passes beside the end effector's face at t = {} s ({} m from the tip \
             along the link, the face's half-width {} m): it goes by the arm, and is not \
             checked against it after that",
            sig(t),
            sig(s),
            sig(c.face_half_width)
        ));
    }
    if deepest_object.0 > PENETRATION_WARNING * length {
        warnings.push(format!(
            "the object passes the end effector's face by {} m at t = {} s: an impact the \
             event search did not locate (a grazing contact), or the held contact's drift, \
             beyond the {} m per m of length the located impacts leave",
            sig(deepest_object.0),
            sig(deepest_object.1),
            PENETRATION_WARNING
        ));
    }
    if deepest_wall.0 > PENETRATION_WARNING * length {
        warnings.push(format!(
            "the tip passes the wall by {} m at t = {} s: an impact the event search did not \
             locate (a grazing contact), or the held contact's drift, beyond the {} m per m of \
             length the located impacts leave",
            sig(deepest_wall.0),
            sig(deepest_wall.1),
            PENETRATION_WARNING
        ));
    }
    if deepest_penetration.0 > PENETRATION_WARNING {
        warnings.push(format!(
            "the hub angle passes a joint stop by {} rad at t = {} s: an impact the event \
             search did not locate (a grazing contact), beyond the {} rad the located impacts \
             leave",
            sig(deepest_penetration.0),
            sig(deepest_penetration.1),
            PENETRATION_WARNING
        ));
    }
    let summary = Summary {
        integrator: propagation.name(),
        tolerances: match propagation {
            Propagation::Exact if radau5_phases > 0 => {
                "not used by the exact propagation; rtol, atol for its held-contact phases on RADAU5 (rtol' = 0.1 rtol^(2/3), atol' = rtol' atol/rtol)"
            }
            Propagation::Exact => "not used (exact propagation)",
            Propagation::Explicit(_) => "rtol, atol",
            Propagation::Radau5 => {
                "rtol, atol (RADAU5 works with rtol' = 0.1 rtol^(2/3), atol' = rtol' atol/rtol)"
            }
        },
        model: settings.model,
        elements,
        tip_mass: st.tip_mass,
        accepted_steps: stats.accepted,
        rejected_steps: stats.rejected,
        rhs_evaluations: stats.evaluations,
        jacobian_evaluations: stats.jacobians,
        factorizations: stats.factorizations,
        linear_solves: stats.linear_solves,
        phases: events + 1,
        events,
        radau5_phases,
        modes: truncation.map(|t| t.0),
        truncated_energy: truncation.map_or(0.0, |t| t.1),
        truncated_momentum: truncation.map_or(0.0, |t| t.2),
        wall_time_s: wall,
        samples: samples.len(),
        final_time: last.map_or(0.0, |s| s.t).max(if failure.is_none() {
            settings.duration
        } else {
            0.0
        }),
        initial_joint_rate: st.outcome.joint_rate,
        initial_tip_rate: st.outcome.tip_rate,
        peak_tip_deflection: true_peaks[0],
        peak_root_moment: true_peaks[1],
        peak_tip_shear: true_peaks[2],
        peak_tip_deflection_sampled: sampled_peaks[0],
        peak_root_moment_sampled: sampled_peaks[1],
        peak_tip_shear_sampled: sampled_peaks[2],
        final_joint_angle: last.map_or(problem.state.joint_angle, |s| s.joint_angle),
        final_joint_rate: last.map_or(0.0, |s| s.joint_rate),
        settle_time: if matches!(sys.joint, Joint::Friction(JointMode::Stick)) {
            settle
        } else {
            None
        },
        stick_slip_switches: switches,
        stick_resets: resets,
        reset_impulse_total: reset_total,
        tip_held_from: if sys.on_wall { tip_held_from } else { None },
        object_held_from: if sys.on_object {
            object_held_from
        } else {
            None
        },
        held_from: if matches!(sys.joint, Joint::Held(_)) {
            held_from
        } else {
            None
        },
        impacts,
        initial_energy: energy0,
        final_energy: last.map_or(energy0, |s| s.kinetic_energy + s.strain_energy),
        energy_drift: maxima.energy_drift / e_scale,
        energy_balance_error: maxima.energy_balance / e_scale,
        initial_angular_momentum: momentum0,
        momentum_drift: maxima.momentum_drift / h_scale,
        momentum_balance_error: maxima.momentum_balance / h_scale,
        failure,
        warnings,
    };
    Ok(SimulationRun { samples, summary })
}

/// Whether the end effector is held on the wall or the object on the face: a phase the
/// exact propagation hands to RADAU5.
fn holds_contact(sys: &ArmSystem) -> bool {
    sys.on_wall || sys.on_object
}

/// A new propagator for the exact propagation's hybrid at (t, y): RADAU5 for a held
/// contact (`radau5`), else the exact propagator.
fn new_hybrid_propagator(
    radau5: bool,
    options: &Radau5Options,
    sys: &mut ArmSystem,
    motion: &FiniteMotion,
    t: f64,
    y: &[f64],
) -> Result<Box<dyn Propagator>, SimulationError> {
    let settings = motion.settings;
    Ok(if radau5 {
        Box::new(Radau5Propagator::new(
            options.clone(),
            sys,
            t,
            y,
            settings.duration,
        )?)
    } else {
        Box::new(ExactPropagator::new(
            sys,
            motion,
            1.0 / settings.sample_rate,
            t,
            y,
            settings.duration,
        )?)
    })
}

/// The modal truncation of the exact propagator, whichever of the hybrid's two runs.
fn truncation_of(
    active: &dyn Propagator,
    spare: &Option<Box<dyn Propagator>>,
) -> Option<(usize, f64, f64)> {
    active
        .truncation()
        .or_else(|| spare.as_ref().and_then(|s| s.truncation()))
}

/// The work counters of two propagators added.
fn add_stats(a: Stats, b: Stats) -> Stats {
    Stats {
        accepted: a.accepted + b.accepted,
        rejected: a.rejected + b.rejected,
        evaluations: a.evaluations + b.evaluations,
        steps: a.steps + b.steps,
        event_evaluations: a.event_evaluations + b.event_evaluations,
        jacobians: a.jacobians + b.jacobians,
        factorizations: a.factorizations + b.factorizations,
        linear_solves: a.linear_solves + b.linear_solves,
    }
}

/// x to 4 significant digits, in positional notation between 1e-3 and 1e6.
fn sig(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || !a.is_finite() {
        return format!("{x}");
    }
    if (1e-3..1e6).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}

/// Brings the joint rate to `target` with a hub impulse — the Karnopp stick reset
/// (target 0: the residual rate removed by friction) or a stop impact (target −e q̇1⁻,
/// [`crate::dynamics::stops`]); books the impulse and the energy change into the A and W
/// quadratures. Returns (impulse N m s, ΔE J).
#[allow(clippy::float_cmp)] // the rate already at its target: nothing to do
pub(crate) fn reset_hub(sys: &mut ArmSystem, y: &mut [f64], target: f64) -> (f64, f64) {
    let n = sys.n;
    if sys.joint_rate(y) == target {
        return (0.0, 0.0);
    }
    for partner in [Partner::Wall, Partner::Object] {
        if sys.held_on(partner) && sys.cable.is_none() {
            if let Some(done) = reset_hub_held(sys, y, target, partner) {
                return done;
            }
        }
    }
    let (q, rest) = y.split_at_mut(n);
    let v = &mut rest[..n];
    let before = sys.kinetic_energy(q, v);
    let impulse = sys.hub_velocity_reset(q, v, target);
    let after = sys.kinetic_energy(q, v);
    y[2 * n] += after - before;
    y[2 * n + 1] += impulse;
    (impulse, after - before)
}

/// [`reset_hub`] with the end effector held on `partner`: the hub impulse ι and the
/// contact's impulse P together bring q̇1 to `target` and keep ġ = 0 (two linear
/// conditions on the responses M⁻¹e₀ and b = M⁻¹Jᵀf̂, the partner's mobility adding to
/// ġ's share of P). ι, and P's moment P a1 on a wall (the object takes the opposite
/// moment: internal), are booked into A, ΔT of arm and object into W. None when P would
/// pull (P < 0): the end effector then leaves the partner (its event rebased) and the
/// plain hub reset applies.
fn reset_hub_held(
    sys: &mut ArmSystem,
    y: &mut [f64],
    target: f64,
    partner: Partner,
) -> Option<(f64, f64)> {
    let n = sys.n;
    let tip_index = sys.eq.mesh().tip();
    let held = sys.held_contact(partner, y);
    let (a1, a2) = held.jacobian;
    let q = y[..n].to_vec();
    let mut hub = vec![0.0; n];
    let unit = sys.eq.hub_velocity_reset(&q, &mut hub, 1.0);
    for h in hub.iter_mut() {
        *h /= unit;
    }
    let mut normal = vec![0.0; n];
    sys.eq
        .contact_force_response(&q, held.force, held.offset, false, &mut normal);
    let (rate0, _) = sys.partner_rates(0.0, y, sys.joint, partner);
    let v0 = y[n];
    // [h₀ w₀; a·h a·w + 1/m] (ι, P) = (target − q̇1, −ġ)
    let (m00, m01) = (hub[0], normal[0]);
    let (m10, m11) = (
        a1 * hub[0] + a2 * hub[tip_index],
        a1 * normal[0] + a2 * normal[tip_index] + held.partner_mobility,
    );
    let det = m00 * m11 - m01 * m10;
    let (r0, r1) = (target - v0, -rate0);
    let iota = (r0 * m11 - m01 * r1) / det;
    let p = (m00 * r1 - m10 * r0) / det;
    if p.is_nan() || p < 0.0 || !iota.is_finite() {
        sys.set_held(partner, false);
        sys.rebase_partner(partner, y);
        return None;
    }
    let mut before = sys.kinetic_energy(&q, &y[n..2 * n]);
    for i in 0..n {
        y[n + i] += iota * hub[i] + p * normal[i];
    }
    y[n] = target;
    let mut after = sys.kinetic_energy(&q, &y[n..2 * n]);
    let mut moment = p * a1;
    if let (Partner::Object, Some(object)) = (partner, sys.object) {
        // P e⊥ on the object: its velocity changes by P e⊥/m.
        let e = sys.tip(y).transverse;
        let b = 2 * n + 2;
        let old = sys.flight(y).expect("re-contact on");
        before += recontact::kinetic_energy(object.mass, &old);
        y[b + 2] += p * e[0] / object.mass;
        y[b + 3] += p * e[1] / object.mass;
        after += recontact::kinetic_energy(object.mass, &sys.flight(y).expect("re-contact on"));
        moment = 0.0;
    }
    y[2 * n] += after - before;
    y[2 * n + 1] += iota + moment;
    Some((iota, after - before))
}

/// [`contact_impact`] recorded: the impact into `impacts`, a stick reset into the counts
/// (resets, |impulse| total); a failure naming the time otherwise. Ok(false) for a
/// grazing touch (no impact).
fn record_contact_impact(
    sys: &mut ArmSystem,
    partner: Partner,
    t: f64,
    y: &mut [f64],
    impacts: &mut Vec<Impact>,
    (resets, reset_total): (&mut usize, &mut f64),
) -> Result<bool, Failure> {
    let found = contact_impact(sys, partner, t, y).map_err(|e| Failure {
        time: t,
        reason: format!(
            "the impact on the {} at t = {} s: {e}",
            partner.name(),
            sig(t)
        ),
    })?;
    let Some((impact, reset)) = found else {
        return Ok(false);
    };
    impacts.push(impact);
    if let Some(i) = reset {
        *resets += 1;
        *reset_total += i.abs();
    }
    Ok(true)
}

/// The end effector's contact partners besides the joint stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Partner {
    /// The wall (`[[stop]] kind = "wall"`, or a fixed object).
    Wall,
    /// The free object after a collision (re-contact).
    Object,
}

impl Partner {
    /// The name in `summary.json`'s impacts and in messages.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Partner::Wall => "wall",
            Partner::Object => "object",
        }
    }
}

/// The impact on `partner` solved at state y (not changed): the state after it, the
/// process and the kinetic energy change ΔT (arm and object), booked in W (and, on a
/// wall, the impulse's moment in A).
fn solve_contact(
    sys: &mut ArmSystem,
    partner: Partner,
    y: &[f64],
    restitution: f64,
) -> Result<(Vec<f64>, crate::impulse::Process, f64), ImpulseError> {
    let n = sys.n;
    let (q, v) = (&y[..n], &y[n..2 * n]);
    let mut after = y.to_vec();
    let (impact, object) = match partner {
        Partner::Wall => {
            let wall = sys.wall.expect("a wall impact needs a wall");
            (
                walls::wall_impact(&mut sys.eq, &wall, q, v, restitution)?,
                None,
            )
        }
        Partner::Object => {
            let contact = sys.object.expect("re-contact on");
            let flight = sys.flight(y).expect("re-contact on");
            let i = recontact::object_impact(&mut sys.eq, &contact, &flight, q, v, restitution)?;
            (
                i.arm,
                Some((contact.mass, flight, i.object_velocity_change)),
            )
        }
    };
    for (a, d) in after[n..2 * n].iter_mut().zip(&impact.velocity_change) {
        *a += d;
    }
    let before = sys.kinetic_energy(q, v);
    let mut de = sys.kinetic_energy(&after[..n], &after[n..2 * n]) - before;
    match object {
        None => after[2 * n + 1] += impact.moment,
        Some((m, flight, du)) => {
            let b = 2 * n + 2;
            after[b + 2] += du[0];
            after[b + 3] += du[1];
            let new = Flight {
                velocity: [after[b + 2], after[b + 3]],
                ..flight
            };
            de += recontact::kinetic_energy(m, &new) - recontact::kinetic_energy(m, &flight);
        }
    }
    after[2 * n] += de;
    Ok((after, impact.process, de))
}

/// The impact of the end effector on `partner` at time t, state y (changed in place), and
/// the modes after it (set in `sys`): the impact process with the partner's restitution,
/// or a plastic one (e = 0) when the rebound is slower than `rest_speed`, would return
/// sooner than [`MIN_IMPACT_INTERVAL`] or go less far than [`walls::MIN_GAP_EXCURSION`] —
/// the end effector is then held on the partner if the contact force is compressive
/// ([`crate::dynamics::walls`], [`crate::dynamics::recontact`]). Returns the impact and
/// the stick reset's impulse when the joint's rate fell into the Karnopp band; None for a
/// grazing touch, located where the end effector no longer approaches the partner (the
/// normal relative velocity ≥ 0 at the start of contact: a dip of the gap below 0 within
/// rounding), which is no impact: the partner's event is rebased and y is not changed.
fn contact_impact(
    sys: &mut ArmSystem,
    partner: Partner,
    t: f64,
    y: &mut [f64],
) -> Result<Option<(Impact, Option<f64>)>, ImpulseError> {
    let (restitution, rest_speed) = match partner {
        Partner::Wall => {
            let w = sys.wall.expect("a wall impact needs a wall");
            (w.restitution, w.rest_speed)
        }
        Partner::Object => {
            let c = sys.object.expect("re-contact on");
            (c.restitution, c.rest_speed)
        }
    };
    sys.set_held(partner, false);
    let (mut after, mut process, mut de) = match solve_contact(sys, partner, y, restitution) {
        Err(ImpulseError::Separating { .. }) => {
            sys.rebase_partner(partner, y);
            return Ok(None);
        }
        solved => solved?,
    };
    let speed = process.velocity[1];
    let mut plastic = speed < rest_speed;
    if !plastic {
        // Decelerated back onto the partner by g̈⁺: the next impact after 2ġ⁺/|g̈⁺|, at
        // most (ġ⁺)²/(2|g̈⁺|) from it in between.
        let rate = sys.joint_rate(&after);
        let mode = match (sys.joint, sys.friction) {
            (Joint::Driven, _) => Joint::Driven,
            (_, Some(f)) if rate.abs() < f.stick_band => Joint::Friction(JointMode::Stick),
            _ => moving_mode(sys, rate),
        };
        let (_, acc) = sys.partner_rates(t, &after, mode, partner);
        let resolution = walls::MIN_GAP_EXCURSION * sys.eq.mesh().length;
        if acc < 0.0
            && (2.0 * speed < MIN_IMPACT_INTERVAL * acc.abs()
                || speed * speed < 2.0 * resolution * acc.abs())
        {
            plastic = true;
        }
    }
    if plastic {
        (after, process, de) = solve_contact(sys, partner, y, 0.0)?;
    }
    y.copy_from_slice(&after);
    if plastic {
        sys.set_held(partner, true);
    }
    // The joint after the jump: stuck (with the band's reset) or slipping, free, driven.
    let rate = sys.joint_rate(y);
    let mut reset = None;
    match (sys.joint, sys.friction) {
        (Joint::Driven, _) => {}
        (_, Some(f)) if rate.abs() < f.stick_band => {
            let (i, _) = reset_hub(sys, y, 0.0);
            reset = (i != 0.0).then_some(i);
            sys.joint = at_rest_mode(sys, t, y);
        }
        _ if rate == 0.0 => sys.joint = at_rest_mode(sys, t, y),
        _ => sys.joint = moving_mode(sys, rate),
    }
    if sys.held_on(partner)
        && sys.evaluate(t, y, sys.joint).contact.partial_cmp(&0.0)
            != Some(std::cmp::Ordering::Greater)
    {
        sys.set_held(partner, false);
    }
    sys.rebase_partner(partner, y);
    let regime = if sys.held_on(partner) {
        ImpactRegime::Held
    } else {
        match process.regime {
            Regime::Slip => ImpactRegime::Slip,
            Regime::Stick => ImpactRegime::Stick,
            Regime::Reversal => ImpactRegime::Reversal,
        }
    };
    Ok(Some((
        Impact {
            time: t,
            partner: partner.name(),
            normal_impulse: process.impulse[1],
            tangential_impulse: process.impulse[0],
            energy_lost: -de,
            regime,
        },
        reset,
    )))
}

/// The stop side the hub rests against (its gap closed, `stops::CONTACT_GAP`), if any.
fn contact(sys: &ArmSystem, y: &[f64]) -> Option<StopSide> {
    sys.stop.and_then(|s| s.in_contact(y[sys.joint_index]))
}

/// The joint mode of a hub at rest (q̇1 = 0) at time t: held if it rests against a stop
/// that its arm pushes into (σR < 0, R the holding torque less the motor's), else the
/// Karnopp mode for its holding torque (stuck, or a breakaway), or free without friction.
fn at_rest_mode(sys: &mut ArmSystem, t: f64, y: &[f64]) -> Joint {
    let hold = sys.holding_torque(t, y);
    if let Some(side) = contact(sys, y) {
        if side.sign() * hold < 0.0 {
            return Joint::Held(side);
        }
    }
    match sys.friction {
        Some(f) => Joint::Friction(f.mode_for(0.0, hold)),
        None => Joint::Free,
    }
}

/// The joint mode of a hub leaving a stop at rate q̇1 ≠ 0: slipping (friction) or free.
fn moving_mode(sys: &ArmSystem, rate: f64) -> Joint {
    match sys.friction {
        Some(_) => Joint::Friction(JointMode::Slip(if rate > 0.0 { 1 } else { -1 })),
        None => Joint::Free,
    }
}

/// The impact of the hub on the stop `side` at time t, state y (changed in place), and the
/// joint mode after it (set in `sys`): Newton's law q̇1⁺ = −e q̇1⁻ through the impulsive
/// hub reset, or a plastic impact and persistent contact when the rebound is slower than
/// the rest rate, would return sooner than [`MIN_IMPACT_INTERVAL`] or go less far than
/// [`MIN_REBOUND_EXCURSION`] (module
/// [`crate::dynamics::stops`], "Persistent contact").
fn stop_impact(sys: &mut ArmSystem, t: f64, y: &mut [f64], side: StopSide) -> Impact {
    let stop = sys.stop.expect("an impact needs a stop");
    let before = sys.joint_rate(y);
    let target = stops::rebound_rate(stop.restitution, before);
    // (With friction rest_rate ≥ the Karnopp band, validated: a slower rebound would be
    // stuck by friction at once.)
    let mut plastic = target.abs() < stop.rest_rate;
    let mut rebound = None;
    if !plastic {
        let mut trial = y.to_vec();
        let (impulse, de) = reset_hub(sys, &mut trial, target);
        let mode = moving_mode(sys, target);
        let acc = sys.evaluate(t, &trial, mode).result.joint_acceleration;
        // Decelerated back into the stop by q̈1⁺: the next impact after 2|q̇1⁺|/|q̈1⁺|, the
        // hub at most (q̇1⁺)²/(2|q̈1⁺|) away from the stop in between.
        let bound = stop.bound(side).unwrap_or(0.0);
        let resolution = MIN_REBOUND_EXCURSION * bound.abs().max(1.0);
        if side.sign() * acc > 0.0
            && (2.0 * target.abs() < MIN_IMPACT_INTERVAL * acc.abs()
                || target * target < 2.0 * resolution * acc.abs())
        {
            plastic = true;
        } else {
            rebound = Some((trial, impulse, de, mode));
        }
    }
    let (impulse, de, regime) = match rebound {
        Some((trial, impulse, de, mode)) => {
            y.copy_from_slice(&trial);
            sys.joint = mode;
            (impulse, de, ImpactRegime::Rebound)
        }
        None => {
            debug_assert!(plastic);
            let (impulse, de) = reset_hub(sys, y, 0.0);
            sys.joint = at_rest_mode(sys, t, y);
            let regime = if matches!(sys.joint, Joint::Held(_)) {
                ImpactRegime::Held
            } else {
                ImpactRegime::Rebound
            };
            (impulse, de, regime)
        }
    };
    Impact {
        time: t,
        partner: side.partner(),
        normal_impulse: impulse,
        tangential_impulse: 0.0,
        energy_lost: -de,
        regime,
    }
}

/// The free object at time t (mass kg, centre and velocity): from the state when
/// re-contact is on (`flight`), else its straight flight from the event.
fn object_at(sys: &ArmSystem, flight: Option<Flight>, st: &Start, t: f64) -> Option<(f64, Flight)> {
    match (sys.object, flight) {
        (Some(c), Some(f)) => Some((c.mass, f)),
        _ => st.object.map(|(m, r, v)| {
            (
                m,
                Flight {
                    position: [r[0] + v[0] * t, r[1] + v[1] * t],
                    velocity: v,
                },
            )
        }),
    }
}

/// The free object's (kinetic energy J, angular momentum about the joint kg m²/s).
fn object_terms(object: Option<(f64, Flight)>) -> (f64, f64) {
    object.map_or((0.0, 0.0), |(m, f)| {
        (
            recontact::kinetic_energy(m, &f),
            recontact::angular_momentum(m, &f),
        )
    })
}

fn energy(sys: &mut ArmSystem, y: &[f64], st: &Start, t: f64) -> f64 {
    let n = sys.n;
    let (object, _) = object_terms(object_at(sys, sys.flight(y), st, t));
    sys.kinetic_energy(&y[..n], &y[n..2 * n]) + sys.strain_energy(&y[..n]) + object
}

fn momentum(sys: &mut ArmSystem, y: &[f64], st: &Start, t: f64) -> f64 {
    let n = sys.n;
    let (_, object) = object_terms(object_at(sys, sys.flight(y), st, t));
    sys.angular_momentum(&y[..n], &y[n..2 * n]) + object
}

/// The arm's sampled quantities at state y.
fn arm_outputs(sys: &mut ArmSystem, t: f64, y: &[f64]) -> ArmOutputs {
    let n = sys.n;
    let ev = sys.evaluate(t, y, sys.joint);
    let (q, v) = (&y[..n], &y[n..2 * n]);
    let j = sys.joint_index;
    let (tip_deflection, tip_rate, tip_acceleration, tip_axial) = match &sys.cable {
        Some(c) => (
            c.tip_deflection(q),
            c.tip_deflection_rate(q, v),
            c.tip_transverse_acceleration(q, &sys.acc),
            c.tip_axial(q),
        ),
        None => {
            let tip = sys.eq.mesh().tip();
            (q[tip], v[tip], sys.acc[tip], sys.eq.mesh().length)
        }
    };
    ArmOutputs {
        joint_angle: q[j],
        joint_rate: v[j],
        tip_deflection,
        tip_rate,
        joint_acceleration: ev.result.joint_acceleration,
        tip_acceleration,
        tip_axial,
        kinetic_energy: sys.kinetic_energy(q, v),
        strain_energy: sys.strain_energy(q),
        angular_momentum: sys.angular_momentum(q, v),
        hub_torque: ev.result.torque,
        friction_torque: ev.friction,
        motor_torque: ev.motor,
        stop_torque: ev.stop,
        work: y[2 * n],
        angular_impulse: y[2 * n + 1],
        object: sys.flight(y),
    }
}

/// The quantities whose extremes the summary reports: (tip deflection q6 m, root bending
/// moment M(0) = J_r q̈1 − τ N m, tip shear m_tip a_tip N), with the tip's transverse
/// acceleration a_tip = l q̈1 + q̈6 (− q̇1² q6 for the nonlinear models).
fn peak_quantities(sys: &ArmSystem, o: &ArmOutputs) -> [f64; 3] {
    let l = sys.eq.mesh().length;
    let a_tip = if sys.cable.is_some() {
        o.tip_acceleration
    } else if sys.eq.model() != Model::Linear {
        l * o.joint_acceleration + o.tip_acceleration
            - o.joint_rate * o.joint_rate * o.tip_deflection
    } else {
        l * o.joint_acceleration + o.tip_acceleration
    };
    [
        o.tip_deflection,
        sys.eq.hub_inertia() * o.joint_acceleration - o.hub_torque,
        sys.eq.tip_mass() * a_tip,
    ]
}

/// Steps quartered for the extremes search; the interior is looked at only where an end
/// value is within the search's margin of the largest value so far (module `peaks`).
const STEP_GRID: usize = 4;

/// The extremes on one integrator step [t0, t1] with continuous extension `dense`.
fn step_peaks(
    peaks: &mut PeakSearch,
    probe: &mut ArmSystem,
    y: &mut [f64],
    t0: f64,
    t1: f64,
    dense: &dyn Fn(f64, &mut [f64]),
) {
    if t1 <= t0 {
        return;
    }
    let mut eval = |t: f64| {
        dense(t, y);
        let o = arm_outputs(probe, t, y);
        peak_quantities(probe, &o)
    };
    let (x0, x1) = (eval(t0), eval(t1));
    peaks.record(t0, x0);
    peaks.record(t1, x1);
    let near = (0..3).any(|k| x0[k].abs().max(x1[k].abs()) >= (1.0 - MARGIN) * peaks.value[k]);
    if !near {
        return;
    }
    let mut grid = [(t0, x0); STEP_GRID + 1];
    for (i, g) in grid.iter_mut().enumerate().skip(1) {
        let t = if i == STEP_GRID {
            t1
        } else {
            t0 + (t1 - t0) * i as f64 / STEP_GRID as f64
        };
        *g = (t, if i == STEP_GRID { x1 } else { eval(t) });
    }
    peaks.span(&grid, &mut eval);
}

/// The extremes on one phase of a propagator with [`Propagator::phase_outputs`] (the exact
/// one): the grid is the phase's ends and the samples taken in it; where the propagator
/// bounds the tip deflection's closed form ([`Propagator::phase_tip_terms`]), its extreme
/// is searched with its rates (`dynamics::peaks`).
fn phase_peaks(
    peaks: &mut PeakSearch,
    propagator: &mut dyn Propagator,
    sys: &ArmSystem,
    t0: f64,
    phase_samples: &[Sample],
) {
    let t1 = propagator.time();
    let terms = propagator.phase_tip_terms(t0, t1).map(TipTerms::new);
    let mut eval = |t: f64| {
        propagator
            .phase_outputs(sys, t)
            .map(|o| (peak_quantities(sys, &o), o.tip_rate, o.tip_acceleration))
    };
    let Some((x0, d0, a0)) = eval(t0) else {
        return;
    };
    let mut grid = Vec::with_capacity(phase_samples.len() + 2);
    let mut tip = Vec::with_capacity(phase_samples.len() + 2);
    grid.push((t0, x0));
    tip.push((d0, Some(a0)));
    for s in phase_samples {
        if s.t > grid[grid.len() - 1].0 {
            grid.push((s.t, [s.tip_deflection, s.root_moment, s.tip_shear]));
            tip.push((s.tip_rate, None));
        }
    }
    if t1 > grid[grid.len() - 1].0 {
        if let Some((x1, d1, a1)) = eval(t1) {
            grid.push((t1, x1));
            tip.push((d1, Some(a1)));
        }
    }
    match terms {
        Some(terms) => peaks.span_with_tip(&grid, &tip, &terms, &mut |t| {
            eval(t).unwrap_or(([0.0; 3], 0.0, 0.0))
        }),
        None => peaks.span(&grid, &mut |t| eval(t).map_or([0.0; 3], |v| v.0)),
    }
}

/// The samples of a run and what the driver watches at them.
#[derive(Debug, Default)]
struct SampleLog {
    samples: Vec<Sample>,
    /// The continuous-time extremes (`dynamics::peaks`).
    peaks: PeakSearch,
    /// The largest overshoot of a joint stop at a sample, rad, and its time.
    deepest_penetration: (f64, f64),
    /// The deepest penetration of the wall by the tip at a sample, m, and its time; the
    /// same for the object and the face.
    deepest_wall: (f64, f64),
    deepest_object: (f64, f64),
    /// The last joint angle a sample turned by, with its (sin, cos): a stuck joint keeps
    /// its angle over many samples.
    turn: Option<(f64, (f64, f64))>,
    /// E(0) (J) and H(0) (kg m²/s) of the drifts.
    reference: (f64, f64),
    maxima: Maxima,
}

/// The summary's maxima over the samples, taken as they come (one pass, while each
/// sample is in cache).
#[derive(Debug, Default, Clone, Copy)]
struct Maxima {
    /// max |E| (kinetic + strain), J; max |H|, kg m²/s.
    energy: f64,
    momentum: f64,
    /// max |x| of the tip deflection, the root moment and the tip shear.
    peaks: [f64; 3],
    /// max |E − E(0)|, |H − H(0)|, and of the balance columns.
    energy_drift: f64,
    momentum_drift: f64,
    energy_balance: f64,
    momentum_balance: f64,
}

impl SampleLog {
    /// Takes the sample at t with outputs `o` (`sys` in the phase's contact state; `base`
    /// the balances' E(0) and H(0), `impacts` the impacts so far).
    fn take(
        &mut self,
        sys: &ArmSystem,
        t: f64,
        o: &ArmOutputs,
        st: &Start,
        base: (f64, f64),
        impacts: usize,
    ) {
        let q1 = o.joint_angle;
        let turn = match self.turn {
            Some((angle, sc)) if angle.to_bits() == q1.to_bits() => sc,
            _ => {
                let sc = q1.sin_cos();
                self.turn = Some((q1, sc));
                sc
            }
        };
        let s = sample(sys, t, o, st, base, impacts, turn);
        if let Some(stop) = sys.stop {
            // A stop the hub has passed (an impact the event search missed).
            for side in [StopSide::Max, StopSide::Min] {
                if let Some(gap) = stop.gap(side, s.joint_angle) {
                    if -gap > self.deepest_penetration.0 {
                        self.deepest_penetration = (-gap, t);
                    }
                }
            }
        }
        if let Some(wall) = sys.wall {
            let gap = Tip::new(o.tip_axial, s.joint_angle, s.tip_deflection).gap(&wall);
            if -gap > self.deepest_wall.0 {
                self.deepest_wall = (-gap, t);
            }
        }
        if let (Some(c), Some(f), false) = (sys.object, o.object, sys.object_gone) {
            let tip = Tip::new(o.tip_axial, s.joint_angle, s.tip_deflection);
            let (_, along) = recontact::face_coordinates(&tip, f.position);
            let gap = recontact::gap(&tip, &c, f.position);
            if recontact::on_face(&c, along) && -gap > self.deepest_object.0 {
                self.deepest_object = (-gap, t);
            }
        }
        self.peaks
            .record(t, [s.tip_deflection, s.root_moment, s.tip_shear]);
        let m = &mut self.maxima;
        let (e0, h0) = self.reference;
        let energy = s.kinetic_energy + s.strain_energy;
        m.energy = m.energy.max(energy.abs());
        m.momentum = m.momentum.max(s.angular_momentum.abs());
        for (p, x) in m
            .peaks
            .iter_mut()
            .zip([s.tip_deflection, s.root_moment, s.tip_shear])
        {
            *p = p.max(x.abs());
        }
        m.energy_drift = m.energy_drift.max((energy - e0).abs());
        m.momentum_drift = m.momentum_drift.max((s.angular_momentum - h0).abs());
        m.energy_balance = m.energy_balance.max(s.energy_balance.abs());
        m.momentum_balance = m.momentum_balance.max(s.momentum_balance.abs());
        self.samples.push(s);
    }
}

fn sample(
    sys: &ArmSystem,
    t: f64,
    o: &ArmOutputs,
    st: &Start,
    (e0, h0): (f64, f64),
    impacts: usize,
    turn: (f64, f64),
) -> Sample {
    let object = object_at(sys, o.object, st, t);
    let (object_energy, object_momentum) = object_terms(object);
    let kinetic = o.kinetic_energy + object_energy;
    let h = o.angular_momentum + object_momentum;
    let [_, root_moment, tip_shear] = peak_quantities(sys, o);
    let object_position = match object {
        Some((_, f)) => f.position,
        None => rotate_to_inertial(turn, [o.tip_axial, o.tip_deflection]),
    };
    Sample {
        t,
        joint_angle: o.joint_angle,
        joint_rate: o.joint_rate,
        tip_deflection: o.tip_deflection,
        tip_rate: o.tip_rate,
        kinetic_energy: kinetic,
        strain_energy: o.strain_energy,
        angular_momentum: h,
        friction_torque: o.friction_torque,
        motor_torque: o.motor_torque,
        stuck: sys.joint == Joint::Friction(JointMode::Stick),
        root_moment,
        tip_shear,
        object_position,
        energy_balance: kinetic + o.strain_energy - o.work - e0,
        momentum_balance: h - o.angular_impulse - h0,
        impacts,
        stop_torque: o.stop_torque,
    }
}
