//! # flexarm
//!
//! Impulsive and finite motion of a flexible robot arm: a rigid hub on a revolute
//! joint, a uniform Euler–Bernoulli link clamped to it, an end-effector point mass and
//! an object that the arm captures or hits — the system of J. Kövecses and
//! W. L. Cleghorn, *Impulsive dynamics of a flexible arm: analytical and numerical
//! solutions*, Journal of Sound and Vibration 269 (2004) 183–195.
//!
//! ## What it computes
//! * [`impulse`]: the velocity jumps of an impulsive event (capture, collision with
//!   Newton restitution — frictionless or sticking — and impressed impulses on the
//!   joint, the tip, the object and along the link) for any pre-impact state, both in
//!   closed form for the continuous beam ([`impulse::solve_continuous`], the paper's
//!   Eqs. 20–25 rederived; the printed Eq. 24 has three sign errors) and for the
//!   finite-element model ([`impulse::solve_fe`], cubic Hermite elements with
//!   consistent mass, an O(N) banded solve that is accurate even where the paper's
//!   solver hit round-off);
//! * [`impulse::convergence`]: FE → continuous convergence studies (the paper's Table 1);
//! * [`dynamics`]: the finite motion after the event — Lagrange's equations of the FE
//!   arm with three kinetic-energy models (`linear`, the paper's Eq. 15, and Eq. 15 with
//!   geometric stiffening), Karnopp stick–slip joint friction ([`friction`]), Rayleigh
//!   damping, motor torques or a prescribed hub motion, hard stops of the hub angle
//!   with their impacts and persistent contact ([`dynamics::stops`]), integrated by
//!   [`integrate`] (Hairer-faithful DOPRI5 and DOP853 with dense output and event
//!   location);
//! * [`modes`]: natural frequencies and mode shapes, exact (characteristic equations of
//!   the beam with hub inertia and tip mass; the rotating beam) and FE;
//! * [`scenario`]: TOML scenario files, validated with errors that name the key;
//! * [`sweep`]: the grid and the row columns of parameter sweeps.
//!
//! ## Model assumptions
//! Planar (horizontal) motion; the link is inextensible along its axis and bends
//! in the plane (Euler–Bernoulli, no shear, no rotary inertia); the end effector and
//! the object are point masses; the configuration is frozen during an event, whose
//! kinetic energy is the paper's Eq. (15) at the pre-impact configuration. After a
//! capture the object moves with the tip; after a collision it flies free.
//!
//! ## Units
//! SI throughout: lengths m, masses kg, times s, angles rad, impulses N s (torque
//! impulses N m s), energies J, angular momenta kg m²/s.
//!
//! ## Example
//! ```
//! use flexarm::impulse::{ImpulseProblem, solve_continuous, solve_fe};
//!
//! let paper = ImpulseProblem::paper(); // capture of 0.5 kg at −0.76 m/s
//! let exact = solve_continuous(&paper).unwrap().outcome;
//! assert!((exact.tip_rate - -0.361904762).abs() < 1e-9); // Eq. (26)
//! let fe = solve_fe(&paper, 5).unwrap().outcome;
//! assert!((fe.tip_rate - -0.356824511).abs() < 1e-9); // Table 1, 5 elements
//! ```
#![deny(clippy::float_cmp)]
#![warn(missing_docs)]

pub mod beam;
pub mod dynamics;
pub mod friction;
pub mod impulse;
pub mod integrate;
pub mod model;
pub mod modes;
pub mod reference;
pub mod scenario;
pub mod sweep;

/// The README's Rust snippets, compiled as doctests.
#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
