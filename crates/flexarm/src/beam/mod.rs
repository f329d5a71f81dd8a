//! The discretized link: cubic Hermite elements with consistent mass, banded
//! assembly and banded Cholesky solves.

pub mod banded;
pub mod element;
pub mod mesh;
pub mod quadrature;

pub use banded::{BandCholesky, BandedError, DiaMatrix, SymBand};
pub use mesh::Mesh;
