//! Modal analysis of the continuous (distributed-parameter) arm.
//!
//! - [`continuous`]: exact natural frequencies and mode shapes of the arm at rest, with the
//!   joint held ([`Root::Locked`]) or free ([`Root::Free`], hub inertia on the root slope),
//!   from the closed-form frequency equations.
//! - [`rotating`]: in-plane frequencies of the arm spinning steadily with the hub driven
//!   (centrifugal stiffening and in-plane softening), by Taylor-series shooting.
//!
//! Both are references for the finite-element model of the library; each module's docs derive
//! its boundary conditions and say how they were checked.
//!
//! ```
//! use flexarm::modes::{ModalBeam, Root, natural_frequencies};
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
//! # Ok::<(), flexarm::modes::ModesError>(())
//! ```

pub mod continuous;
pub mod rotating;

pub use continuous::{
    ModalBeam, ModeShape, ModesError, Root, beta_l_roots, characteristic, mode_shape,
    natural_frequencies,
};
pub use rotating::rotating_frequencies;
