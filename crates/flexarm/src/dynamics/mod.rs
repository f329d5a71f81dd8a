//! Finite motion after the event (Section 5): the nonlinear FE equations of motion,
//! joint friction, Rayleigh damping, and their integration.

pub mod equations;

pub use equations::{ArmEquations, Damping, Hub, HubResult, Model};
