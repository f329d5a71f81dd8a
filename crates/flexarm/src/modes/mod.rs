//! Modal analysis of the arm: the continuous (distributed-parameter) model and its
//! finite-element discretisation.
//!
//! - [`continuous`]: exact natural frequencies and mode shapes of the arm at rest, with the
//!   joint held ([`Root::Locked`]) or free ([`Root::Free`], hub inertia on the root slope),
//!   from the closed-form frequency equations.
//! - [`rotating`]: in-plane frequencies of the arm spinning steadily with the hub driven
//!   (centrifugal stiffening and in-plane softening), by Taylor-series shooting.
//! - [`fe`]: the same three problems on the cubic Hermite mesh ([`fe_modes`] with
//!   [`FeProblem::Locked`], [`FeProblem::Free`], [`FeProblem::Spinning`]), a generalized
//!   symmetric eigenproblem solved densely with nalgebra and refined, checked against the two
//!   modules above.
//! - [`cable`]: the geometrically exact link (ANCF cable) about its steadily spinning,
//!   stretched state, hub driven or free: bending and axial modes with the Coriolis coupling.
//! - [`compare`]: the modes study, FE against exact frequencies with errors and observed
//!   orders (`flexarm modes` and the Python `flexarm.modes`).
//!
//! The first two are references for the finite-element model of the library; each module's
//! docs derive its boundary conditions (or eigenproblems) and say how they were checked.
//!
//! ```
//! use flexarm::modes::{FeProblem, ModalBeam, Root, fe_modes, natural_frequencies};
//! // The paper's arm with the end effector only.
//! let beam = ModalBeam {
//!     length: 0.725,
//!     linear_density: 0.874,
//!     flexural_rigidity: 6.5e10 * 2.67e-10,
//!     hub_inertia: 1.3233e-4,
//!     tip_mass: 0.55,
//! };
//! let f = natural_frequencies(&beam, Root::Locked, 3)?;
//! assert!((f[0] - 2.2230).abs() < 1e-4);
//! // The finite-element model with 40 elements: the same first frequency to 1e-9.
//! let fe = fe_modes(&beam, FeProblem::Locked, 40, 3)?.frequencies_hz();
//! assert!((fe[0] - f[0]).abs() < 1e-9 * f[0] && fe[0] >= f[0]);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod cable;
pub mod compare;
pub mod continuous;
pub mod fe;
pub(crate) mod lanczos;
pub mod rotating;

pub use continuous::{
    ModalBeam, ModeShape, ModesError, Root, beta_l_roots, characteristic, mode_shape,
    natural_frequencies,
};
pub use fe::{
    FeModes, FeModesError, FeProblem, MAX_MODAL_ELEMENTS, RIGID_MODE_TOLERANCE, RigidMode, fe_modes,
};
pub use rotating::rotating_frequencies;
