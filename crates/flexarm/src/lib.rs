//! flexarm: impulsive and finite motion of a flexible arm on a revolute joint.
#![deny(clippy::float_cmp)]

pub mod beam;
pub mod impulse;
pub mod integrate;
pub mod model;
pub mod modes;
pub mod reference;
pub mod scenario;
