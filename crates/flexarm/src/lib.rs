//! flexarm: impulsive and finite motion of a flexible arm on a revolute joint.
#![deny(clippy::float_cmp)]

pub mod integrate;
pub mod modes;
