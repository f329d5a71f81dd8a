//! Finite motion after the event (Section 5): the nonlinear FE equations of motion
//! ([`equations`]), joint friction ([`crate::friction`]), Rayleigh damping, and their
//! integration with event location ([`simulate()`](simulate::simulate)).

pub mod cable;
pub mod equations;
pub mod exact;
pub(crate) mod newton;
pub(crate) mod peaks;
pub mod recontact;
pub mod settings;
pub mod simulate;
pub mod stops;
pub mod walls;

pub use equations::{ArmEquations, Damping, Hub, HubResult, Model};
pub use settings::{
    Control, FiniteMotion, HubMotion, InitialState, Integrator, JointStop, ObjectContact,
    Propagation, SimulationSettings, Wall,
};
pub use simulate::{
    Failure, MAX_TIP_MASS_RATIO, Sample, SimulationError, SimulationRun, Summary, initial_state,
    simulate,
};
