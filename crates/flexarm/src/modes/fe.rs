//! Finite-element natural frequencies and mode shapes of the arm: the discrete counterpart
//! of [`super::continuous`] and [`super::rotating`], on the cubic Hermite mesh of
//! [`crate::beam`].
//!
//! # Eigenproblems
//!
//! With the mesh of [`Mesh`] (n = 2N + 1 nodal values; index 0 the root slope, 2j − 1 and 2j
//! the displacement and slope of node j, the tip displacement at `tip = 2N − 1`), the link's
//! consistent mass `M_b = ∫ρA NNᵀ`, the bending stiffness `K = ∫EI N''N''ᵀ` and the geometric
//! stiffness `K_G = ∫P̂ N'N'ᵀ` of the centrifugal axial force per unit `Ω²`,
//! `P̂(x) = ρA (l² − x²)/2 + m_tip l` (the `stiffened` model of [`crate::dynamics`]):
//!
//! ```text
//! M_w = M_b + m_tip e_tip e_tipᵀ                        (link and tip mass)
//!
//! Locked   (joint held, elastic DOFs 1..2N):       K d = ω² M_w d
//! Free     (all DOFs 0..2N, absolute coordinates,  K U = ω² (M_w + J_r e₀e₀ᵀ) U
//!           index 0 = hub angle = root slope)
//! Spinning (hub driven at Ω, clamped in the        (K + Ω² K_G − Ω² M_w) d = ω² M_w d
//!           rotating frame, DOFs 1..2N)
//! ```
//!
//! The free problem has the rigid rotation `U = r` (w = x; `K r = 0`) as its zero mode; it is
//! computed, checked (see [`RigidMode`]) and left out of the returned list. The spinning
//! problem's softening term is the exact shift `ω² = ω_flap² − Ω²` of the flapwise problem
//! `(K + Ω² K_G) d = ω_flap² M_w d`, and is applied that way. These are the Rayleigh–Ritz
//! discretisations, on the Hermite space, of the Rayleigh quotients of the continuous models
//! (module docs of [`super::continuous`] and [`super::rotating`]): every FE frequency is an
//! upper bound of the exact one of the same index, and converges at the rate `O(h⁴)`
//! (`h = l/N`; eigenvalue error `O(h^{2(p−1)})` for degree-`p = 3` elements of a fourth-order
//! problem — Strang & Fix, *An Analysis of the Finite Element Method*, 1973, Thm. 6.1).
//!
//! # Method
//!
//! 1. *Scaled coordinates.* The slopes are multiplied by h (`u = S ũ`, `S = diag(1, 1/h)`
//!    on (displacement, slope)), i.e. the matrices are assembled on a mesh of unit element
//!    length, where `S K S = (EI/h³) K₁` with `K₁` the assembled matrix of the integers
//!    `[12, 6, −12, 6; 6, 4, −6, 2; …]` — exact in floating point — and `S M_b S = ρA h M₁`,
//!    `S K_G S` = the unit mesh's geometric stiffness of `P̂(h s)/h`, `J_r → J_r/h²`. The slopes and displacements then have the same
//!    scale, and the stiffness has no rounding error at all.
//! 2. *Reduction.* `(A, B) = (K₁ + (Ω²/κ) K_G + (σ/κ) M, M/κ)` with `κ = EI/h³` and a shift
//!    `σ = 3EI/(l³(m_tip + ρA l/4))` (the static-deflection estimate of the locked `ω₁²`; it
//!    makes `A` positive definite for the free joint too). `A = L Lᵀ` by Cholesky (nalgebra);
//!    `C = L⁻¹ B L⁻ᵀ` by banded triangular solves (L has the half-bandwidth 3 of A, no fill),
//!    O(n²); `C y = ν y` by nalgebra's [`SymmetricEigen`] (Householder tridiagonalisation
//!    and implicit QR), `ν = 1/(ω_flap² + σ)`: the low modes are the *largest* ν, which a
//!    backward-stable eigen-solver delivers to relative accuracy (see below for the
//!    alternative).
//! 3. *Back-transformation and refinement.* `φ = L⁻ᵀ y` (banded). The reduction still
//!    carries the usual `ε κ(A)` round-off, which grows like `N⁴` (2e-7 relative in f₁ of
//!    the paper's arm at 200 elements, the mode shapes mixed at the same level, the free
//!    joint's zero eigenvalue a few 1e-5 s⁻² instead of 0). So the dense eigenvectors are only a
//!    basis: a Rayleigh–Ritz step on their span (for the free joint with the exact rigid
//!    rotation `r` in place of the computed zero mode, after checking that mode — see
//!    [`RigidMode`]) uses the projected stiffness from the exact `K₁` and a compensated
//!    product (`SymBand::residual_compensated`), in the same shift-invert form; the Ritz
//!    vectors are M-orthonormalised by modified Gram–Schmidt (twice, lowest mode first) and
//!    each frequency is the Rayleigh quotient of its final vector, whose error is quadratic
//!    in the vector's. The shapes are returned in physical coordinates, `φᵀ M φ = 1`,
//!    `w(l) ≥ 0`.
//!
//! The result: the error against the exact frequencies falls as `h⁴` down to about 1e-13
//! (f₁ of the paper's arm: 9e-14 at 200 elements, 1e-13 at 1000, where the discretisation
//! error is 1e-16 — the refined values' round-off), M-orthonormality to 1e-15, and flexible
//! modes of the free joint M-orthogonal to the rigid rotation (no angular momentum) to
//! 1e-15. Reducing instead with the Cholesky factor of M (`L_M⁻¹ K L_M⁻ᵀ`, the textbook
//! form) puts an absolute error `ε ω_max²` on the low eigenvalues (`ω_max² ≈ 3·10¹⁴ s⁻²` at
//! 200 elements for the paper's arm): 8e-7 relative in f₁ at 200 elements, and values
//! *below* the exact ones (breaking the Rayleigh–Ritz bound) at 40 and 500 elements, were
//! observed that way.
//!
//! # Cost and limit
//!
//! Dense `n × n` matrices (n ≤ 2N + 1): memory O(n²) (a few copies of `8n²` bytes), forming
//! C O(n²), the dense Cholesky factorisation and the eigen-solver O(n³); the refinement
//! O(n·count²). Measured for one problem (test profile, opt-level 2, one core of the
//! development machine): 0.26 s at 250 elements, 1.9 s at 500, 11–17 s at 1000. [`fe_modes`]
//! refuses more than [`MAX_MODAL_ELEMENTS`] elements rather than run for minutes; the first
//! five frequencies are converged to 1e-8 at 200 elements already, and at 1000 the rigid-mode
//! check still holds with a margin of several hundred.
//!
//! # Checks
//!
//! Unit tests here: the scaled matrices equal `S(·)S` of the physical ones, `K₁` is exact and
//! annihilates the rigid rotation exactly, the banded triangular solves agree with
//! nalgebra's dense ones, the refined values agree with the dense ones to their round-off,
//! bad input is an error. `tests/modes_fe.rs`: convergence to
//! [`super::natural_frequencies`] (locked and free, the paper's arm with 0.55 and 1.05 kg at
//! the tip) at observed orders 3.94–4.00 for N = 10 → 20 → 40 → 80; the first five within
//! 1e-7 at 200 elements (1.5e-8 observed); upper bounds on meshes of 3 to 55 elements;
//! M-orthonormality and K-orthogonality with the physical matrices; the rigid mode and zero
//! angular momentum of the flexible ones; the mode shapes converging to
//! [`super::mode_shape`] at order 4; convergence to [`super::rotating_frequencies`] for
//! `λ = Ω sqrt(ρA l⁴/EI)` = 0, 1, 2, 5, 10 with tip masses 0, 0.55 and 1.05 kg (orders
//! 3.94–4.00, within 1e-6 at 100 elements: 2.8e-7 observed); `Ω = 0` reproducing the
//! locked problem bit for bit, and the sign of Ω not mattering.

use nalgebra::DMatrix;
use nalgebra::linalg::{Cholesky, SymmetricEigen};
use std::f64::consts::TAU;
use thiserror::Error;

use super::continuous::{ModalBeam, ModesError};
use crate::beam::mesh::HALF_BANDWIDTH;
use crate::beam::{Mesh, SymBand};
use crate::model::Polynomial;

/// Largest element count accepted by [`fe_modes`]: 2001 degrees of freedom, about 150 MB of
/// dense matrices and 11–17 s per problem on the development machine (2000 elements would
/// take about 8 times as long, for the first five frequencies converged to 1e-8 at 200
/// elements and to 2e-11 at 1000).
pub const MAX_MODAL_ELEMENTS: usize = 1000;

/// Which eigenproblem (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FeProblem {
    /// Joint held: the link clamped at the hub, elastic DOFs 1..2N.
    Locked,
    /// Joint free: all DOFs 0..2N in absolute coordinates, hub inertia on the root slope; the
    /// rigid mode is left out (and checked).
    Free,
    /// Spinning steadily with the hub driven, in-plane modes in the rotating frame (root
    /// clamped; the hub inertia is not used).
    Spinning {
        /// Spin rate Ω, rad/s; finite (its sign does not matter).
        spin_rate: f64,
    },
}

/// Errors of the FE modal analysis.
#[derive(Debug, Clone, Error)]
pub enum FeModesError {
    /// An invalid beam parameter, `count = 0` or a non-finite spin rate.
    #[error(transparent)]
    Beam(#[from] ModesError),
    /// The mesh has no element.
    #[error("the mesh needs at least one element")]
    NoElements,
    /// More elements than the dense eigen-solver is allowed.
    #[error(
        "{elements} elements exceed the limit of {limit} for the dense modal analysis \
         (O(N³) time, O(N²) memory)"
    )]
    TooManyElements {
        /// Requested element count.
        elements: usize,
        /// [`MAX_MODAL_ELEMENTS`].
        limit: usize,
    },
    /// More modes than the mesh has.
    #[error("{requested} modes requested but the {elements}-element mesh has only {available}")]
    TooManyModes {
        /// Requested count.
        requested: usize,
        /// Element count.
        elements: usize,
        /// Number of (flexible) modes of the mesh.
        available: usize,
    },
    /// The shifted stiffness matrix failed to factor (cannot happen for a validated beam).
    #[error("the shifted stiffness matrix is not positive definite")]
    NotPositiveDefinite,
    /// The symmetric eigen-solver hit its iteration limit.
    #[error("the symmetric eigen-solver did not converge in {iterations} iterations")]
    NoConvergence {
        /// The limit, 30 per row (as LAPACK's `dsteqr`).
        iterations: usize,
    },
    /// The free joint's lowest mode is not the rigid rotation with `ω² ≈ 0`.
    #[error(
        "the free joint's rigid mode is not recovered: ω₀² = {eigenvalue:e} rad²/s² \
         ({ratio:e} of ω₁²), alignment with the rigid rotation {alignment}"
    )]
    RigidModeNotFound {
        /// Rayleigh quotient of the lowest eigenvector, rad²/s².
        eigenvalue: f64,
        /// `|ω₀²| / ω₁²`.
        ratio: f64,
        /// `|φ₀ᵀ M r| / sqrt(rᵀ M r)` (1 for the rigid rotation).
        alignment: f64,
    },
}

/// The free joint's zero mode, as computed (it is not in the list of [`FeModes`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidMode {
    /// `ω₀²` from the dense eigen-solver, rad²/s²: zero to its round-off, which grows like `N⁴`
    /// (a few 1e-5 s⁻² at 200 elements for the paper's arm, 4e-9 of ω₁²; 0.02 s⁻² at 1000).
    pub dense_eigenvalue: f64,
    /// `ω₀²` as the Rayleigh quotient of the computed eigenvector with the exact stiffness,
    /// rad²/s² (2e-17 of ω₁² at 200 elements for the paper's arm, 2e-11 at 1000).
    pub eigenvalue: f64,
    /// `|ω₀²| / ω₁²` of the Rayleigh quotient; checked below [`RIGID_MODE_TOLERANCE`].
    pub ratio: f64,
    /// `|φ₀ᵀ M r| / sqrt(rᵀ M r)` for the M-normalised eigenvector φ₀ and the rigid rotation r
    /// (w = x): 1 when φ₀ is the rigid rotation; checked to within [`RIGID_MODE_TOLERANCE`].
    pub alignment: f64,
}

/// Largest `|ω₀²|/ω₁²` and `1 − alignment` accepted for the free joint's rigid mode
/// ([`RigidMode`]); about the square root of the machine epsilon, far above the observed
/// values and far below any elastic mode.
pub const RIGID_MODE_TOLERANCE: f64 = 1e-8;

/// FE natural frequencies and M-normalised mode shapes of one eigenproblem.
#[derive(Debug, Clone)]
pub struct FeModes {
    beam: ModalBeam,
    problem: FeProblem,
    mesh: Mesh,
    mass: SymBand,
    stiffness: SymBand,
    dense_eigenvalues: Vec<f64>,
    eigenvalues: Vec<f64>,
    shapes: Vec<Vec<f64>>,
    rigid_mode: Option<RigidMode>,
}

impl FeModes {
    /// The beam.
    pub fn beam(&self) -> &ModalBeam {
        &self.beam
    }

    /// The eigenproblem.
    pub fn problem(&self) -> FeProblem {
        self.problem
    }

    /// The mesh of the link (physical lengths).
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// Number of modes computed.
    pub fn len(&self) -> usize {
        self.eigenvalues.len()
    }

    /// Whether no mode was computed (never, for a successful [`fe_modes`]).
    pub fn is_empty(&self) -> bool {
        self.eigenvalues.is_empty()
    }

    /// `ω²`, rad²/s², ascending (Rayleigh quotients of the eigenvectors; module docs).
    pub fn eigenvalues(&self) -> &[f64] {
        &self.eigenvalues
    }

    /// `ω²` straight from the dense eigen-solver, rad²/s² (round-off `ε κ`, module docs).
    pub fn dense_eigenvalues(&self) -> &[f64] {
        &self.dense_eigenvalues
    }

    /// Natural frequencies `ω/2π`, Hz, ascending.
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.eigenvalues
            .iter()
            .map(|w2| w2.max(0.0).sqrt() / TAU)
            .collect()
    }

    /// Nodal vector of mode `mode` (0-based) in the layout of [`Mesh`] (n = 2N + 1 entries,
    /// physical units; entry 0 is 0 for the clamped problems and the hub angle for the free
    /// joint), normalised to `φᵀ M φ = 1` (kg^-½ for displacements) with `w(l) ≥ 0`.
    /// Panics if `mode ≥ len()`.
    pub fn shape(&self, mode: usize) -> &[f64] {
        &self.shapes[mode]
    }

    /// `w(x)` of mode `mode` (through [`Mesh::eval_field`]).
    pub fn displacement(&self, mode: usize, x: f64) -> f64 {
        self.mesh.eval_field(&self.shapes[mode], x).0
    }

    /// `w'(x)` of mode `mode`.
    pub fn slope(&self, mode: usize, x: f64) -> f64 {
        self.mesh.eval_field(&self.shapes[mode], x).1
    }

    /// The mass matrix of the eigenproblem on all n DOFs, physical units: `M_w`, plus `J_r` at
    /// (0, 0) for the free joint (row 0 is unused by the clamped problems, whose shapes
    /// have entry 0 equal to 0).
    pub fn mass_matrix(&self) -> &SymBand {
        &self.mass
    }

    /// The stiffness matrix of the eigenproblem on all n DOFs, physical units: `K`, or
    /// `K + Ω²K_G − Ω²M_w` when spinning.
    pub fn stiffness_matrix(&self) -> &SymBand {
        &self.stiffness
    }

    /// `φᵢᵀ M φⱼ` with the physical mass matrix (δᵢⱼ up to round-off).
    pub fn mass_inner_product(&self, i: usize, j: usize) -> f64 {
        self.mass.bilinear(&self.shapes[i], &self.shapes[j])
    }

    /// `φᵢᵀ K φⱼ` with the physical stiffness matrix (`ωᵢ² δᵢⱼ` up to round-off).
    pub fn stiffness_inner_product(&self, i: usize, j: usize) -> f64 {
        self.stiffness.bilinear(&self.shapes[i], &self.shapes[j])
    }

    /// The free joint's rigid mode as computed (None for the clamped problems).
    pub fn rigid_mode(&self) -> Option<&RigidMode> {
        self.rigid_mode.as_ref()
    }
}

/// The centrifugal axial force per unit `Ω²`, `P̂(x) = ρA (l² − x²)/2 + m_tip l`, N s² (as
/// in [`crate::dynamics`]; derived in [`super::rotating`]).
fn centrifugal_axial_force(beam: &ModalBeam) -> Polynomial {
    crate::model::centrifugal_axial_force(beam.length, beam.linear_density, beam.tip_mass)
}

/// Shift σ, rad²/s²: `3EI/(l³(m_tip + ρA l/4))`, the static-deflection (Rayleigh) estimate of
/// the locked arm's `ω₁²`. Any positive value of that order serves.
fn shift(beam: &ModalBeam) -> f64 {
    let l = beam.length;
    3.0 * beam.flexural_rigidity / (l.powi(3) * (beam.tip_mass + 0.25 * beam.linear_density * l))
}

/// The matrices of the eigenproblem in the scaled coordinates (slopes × h; module docs).
struct Scaled {
    /// Exact integer bending stiffness of the unit-length mesh, `S K S / (EI/h³)`.
    bending: SymBand,
    /// `Ω² S K_G S`, N/m (zero when not spinning).
    geometric: SymBand,
    /// `S M S`, kg.
    mass: SymBand,
    /// `κ = EI/h³`, N/m.
    stiffness_scale: f64,
    /// `Ω²`, rad²/s².
    spin2: f64,
    /// The rigid rotation of the unit mesh (w = s, slopes 1; exact integers): `K₁ r = 0`.
    rigid: Vec<f64>,
}

impl Scaled {
    fn new(beam: &ModalBeam, problem: FeProblem, elements: usize) -> Self {
        let h = beam.length / elements as f64;
        // Element length exactly 1 (N/N), nodes at the integers.
        let unit = Mesh::new(elements as f64, elements);
        let bending = unit.stiffness_matrix(1.0);
        let mut mass = unit.mass_matrix(beam.linear_density * h);
        mass.add(unit.tip(), unit.tip(), beam.tip_mass);
        if problem == FeProblem::Free {
            mass.add(0, 0, beam.hub_inertia / (h * h));
        }
        let spin2 = match problem {
            FeProblem::Spinning { spin_rate } => spin_rate * spin_rate,
            _ => 0.0,
        };
        let geometric = if spin2 > 0.0 {
            // S K_G S = ∫ P̂(h s)/h N_s N_sᵀ ds on the unit mesh.
            let p = centrifugal_axial_force(beam);
            let ps = Polynomial::new(
                (0..=p.degree())
                    .map(|k| spin2 * p.coefficient(k) * h.powi(k as i32) / h)
                    .collect(),
            );
            unit.geometric_stiffness_matrix(&ps)
        } else {
            SymBand::zeros(unit.dofs(), HALF_BANDWIDTH)
        };
        Self {
            bending,
            geometric,
            mass,
            stiffness_scale: beam.flexural_rigidity / h.powi(3),
            spin2,
            rigid: unit.rigid_rotation(),
        }
    }

    /// `u ↦ −K₁u` to about one rounding of each entry (compensated; K₁ is exact).
    fn minus_bending_times(&self, u: &[f64]) -> Vec<f64> {
        let mut r = vec![0.0; u.len()];
        self.bending
            .residual_compensated(u, &vec![0.0; u.len()], &mut r);
        r
    }

    /// Flapwise stiffness form `κ uᵀK₁v + Ω² uᵀK_G v`, with `mkv = −K₁v`.
    fn flap_form(&self, u: &[f64], v: &[f64], mkv: &[f64]) -> f64 {
        let bending = -self.stiffness_scale * neumaier_dot(u, mkv);
        if self.spin2 > 0.0 {
            bending + self.geometric.bilinear(u, v)
        } else {
            bending
        }
    }

    /// Rayleigh–Ritz on the span of `basis` (scaled coordinates, all n entries), in the same
    /// shift-invert form as the dense solve, with the projected stiffness from the exact
    /// `K₁`; the Ritz vectors, ascending, are then M-orthonormalised (modified Gram–Schmidt,
    /// twice, lowest first, so the low modes are barely touched), and their Rayleigh
    /// quotients `ω²` returned. With `exact_first` (the rigid rotation of the free joint, an
    /// exact eigenvector of eigenvalue 0) the first Ritz vector is `basis[0]` itself, so the
    /// others come out M-orthogonal to it to rounding.
    fn rayleigh_ritz(
        &self,
        basis: &[Vec<f64>],
        sigma: f64,
        exact_first: bool,
    ) -> Result<(Vec<f64>, Vec<Vec<f64>>), FeModesError> {
        let k = basis.len();
        let basis: Vec<Vec<f64>> = basis
            .iter()
            .map(|u| {
                let norm = self.mass.bilinear(u, u).sqrt();
                u.iter().map(|x| x / norm).collect()
            })
            .collect();
        let mk: Vec<Vec<f64>> = basis.iter().map(|u| self.minus_bending_times(u)).collect();
        let stiff = DMatrix::from_fn(k, k, |i, j| self.flap_form(&basis[i], &basis[j], &mk[j]));
        let mass = DMatrix::from_fn(k, k, |i, j| self.mass.bilinear(&basis[i], &basis[j]));
        let a = DMatrix::from_fn(k, k, |i, j| {
            0.5 * (stiff[(i, j)] + stiff[(j, i)]) + sigma * mass[(i, j)]
        });
        let (_, z) = shift_invert(a, mass, k, k)?;
        let n = basis[0].len();
        let mut vectors: Vec<Vec<f64>> = (0..k)
            .map(|c| {
                let mut v = vec![0.0; n];
                for (j, u) in basis.iter().enumerate() {
                    let zj = z[(j, c)];
                    v.iter_mut().zip(u).for_each(|(vi, ui)| *vi += zj * ui);
                }
                v
            })
            .collect();
        if exact_first {
            vectors[0].clone_from(&basis[0]);
        }
        for i in 0..k {
            let (done, rest) = vectors.split_at_mut(i);
            let v = &mut rest[0];
            for _ in 0..2 {
                for u in done.iter() {
                    let p = self.mass.bilinear(u, v);
                    v.iter_mut().zip(u).for_each(|(vi, ui)| *vi -= p * ui);
                }
                let norm = self.mass.bilinear(v, v).sqrt();
                v.iter_mut().for_each(|vi| *vi /= norm);
            }
        }
        let eigenvalues = vectors.iter().map(|v| self.rayleigh_quotient(v)).collect();
        Ok((eigenvalues, vectors))
    }

    /// `ω²` as the Rayleigh quotient of `u` (scaled coordinates, all n entries), with the
    /// bending term `uᵀK₁u` from a compensated product (exact matrix, error-free products).
    fn rayleigh_quotient(&self, u: &[f64]) -> f64 {
        let mku = self.minus_bending_times(u);
        self.flap_form(u, u, &mku) / self.mass.bilinear(u, u) - self.spin2
    }
}

/// Σ aᵢbᵢ with Neumaier's compensated summation.
fn neumaier_dot(a: &[f64], b: &[f64]) -> f64 {
    let (mut sum, mut err) = (0.0_f64, 0.0_f64);
    for (x, y) in a.iter().zip(b) {
        let t = x * y;
        let s = sum + t;
        err += if sum.abs() >= t.abs() {
            (sum - s) + t
        } else {
            (t - s) + sum
        };
        sum = s;
    }
    sum + err
}

/// The physical matrices of the eigenproblem on all n DOFs (for [`FeModes`]).
fn physical_matrices(beam: &ModalBeam, problem: FeProblem, mesh: &Mesh) -> (SymBand, SymBand) {
    let mut mass = mesh.mass_matrix(beam.linear_density);
    mass.add(mesh.tip(), mesh.tip(), beam.tip_mass);
    let mut stiffness = mesh.stiffness_matrix(beam.flexural_rigidity);
    match problem {
        FeProblem::Free => mass.add(0, 0, beam.hub_inertia),
        FeProblem::Spinning { spin_rate } => {
            let omega2 = spin_rate * spin_rate;
            let kg = mesh.geometric_stiffness_matrix(&centrifugal_axial_force(beam));
            for i in 0..mesh.dofs() {
                for j in i.saturating_sub(HALF_BANDWIDTH)..=i {
                    stiffness.add(i, j, omega2 * (kg.get(i, j) - mass.get(i, j)));
                }
            }
        }
        FeProblem::Locked => {}
    }
    (mass, stiffness)
}

/// The first `count` FE modes (flexible modes, ascending) of `problem` on `elements` uniform
/// cubic Hermite elements; the beam's `tip_mass` is the point mass carried at the tip (end
/// effector, plus the object after a capture). Module docs for the method and accuracy.
pub fn fe_modes(
    beam: &ModalBeam,
    problem: FeProblem,
    elements: usize,
    count: usize,
) -> Result<FeModes, FeModesError> {
    beam.validate()?;
    if count == 0 {
        return Err(ModesError::ZeroCount.into());
    }
    if let FeProblem::Spinning { spin_rate } = problem {
        if !spin_rate.is_finite() {
            return Err(ModesError::InvalidSpinRate { spin_rate }.into());
        }
    }
    if elements == 0 {
        return Err(FeModesError::NoElements);
    }
    if elements > MAX_MODAL_ELEMENTS {
        return Err(FeModesError::TooManyElements {
            elements,
            limit: MAX_MODAL_ELEMENTS,
        });
    }
    let mesh = Mesh::new(beam.length, elements);
    let n = mesh.dofs();
    // Clamped problems drop DOF 0 (root slope); the free one keeps it and has a rigid mode.
    let first = usize::from(problem != FeProblem::Free);
    let rigid = 1 - first;
    let m = n - first;
    let available = m - rigid;
    if count > available {
        return Err(FeModesError::TooManyModes {
            requested: count,
            elements,
            available,
        });
    }
    let scaled = Scaled::new(beam, problem, elements);
    let sigma = shift(beam);
    let kappa = scaled.stiffness_scale;

    // Dense shift-invert solve on the retained DOFs: A = K₁ + (Ω²K_G + σM)/κ, B = M/κ.
    let sub = |a: &SymBand, i: usize, j: usize| a.get(i + first, j + first);
    let a = DMatrix::from_fn(m, m, |i, j| {
        sub(&scaled.bending, i, j)
            + (sub(&scaled.geometric, i, j) + sigma * sub(&scaled.mass, i, j)) / kappa
    });
    let b = DMatrix::from_fn(m, m, |i, j| sub(&scaled.mass, i, j) / kappa);
    let wanted = count + rigid;
    let (nu, y) = shift_invert(a, b, HALF_BANDWIDTH, wanted)?;
    let mut dense_eigenvalues: Vec<f64> =
        nu.iter().map(|v| 1.0 / v - sigma - scaled.spin2).collect();
    let mut basis: Vec<Vec<f64>> = (0..wanted)
        .map(|k| {
            let mut u = vec![0.0; n];
            for i in 0..m {
                u[i + first] = y[(i, k)];
            }
            u
        })
        .collect();

    let rigid_mode = if rigid == 1 {
        // Check the dense solver's zero mode, then put the exact rigid rotation in its place.
        let eigenvalue = scaled.rayleigh_quotient(&basis[0]);
        let ratio = eigenvalue.abs() / scaled.rayleigh_quotient(&basis[1]);
        let r = &scaled.rigid;
        let alignment = scaled.mass.bilinear(&basis[0], r).abs()
            / (scaled.mass.bilinear(&basis[0], &basis[0]) * scaled.mass.bilinear(r, r)).sqrt();
        if !(ratio <= RIGID_MODE_TOLERANCE && (1.0 - alignment).abs() <= RIGID_MODE_TOLERANCE) {
            return Err(FeModesError::RigidModeNotFound {
                eigenvalue,
                ratio,
                alignment,
            });
        }
        basis[0].clone_from(r);
        Some(RigidMode {
            dense_eigenvalue: dense_eigenvalues.remove(0),
            eigenvalue,
            ratio,
            alignment,
        })
    } else {
        None
    };

    let (mut eigenvalues, mut vectors) = scaled.rayleigh_ritz(&basis, sigma, rigid == 1)?;
    if rigid == 1 {
        // The exact rigid rotation has a zero Ritz value: first, and dropped.
        eigenvalues.remove(0);
        vectors.remove(0);
    }
    let h = mesh.h();
    let shapes = vectors
        .into_iter()
        .map(|mut u| {
            let sign = if u[mesh.tip()] < 0.0 { -1.0 } else { 1.0 };
            let norm = sign / scaled.mass.bilinear(&u, &u).sqrt();
            // Back to physical slopes (u = S ũ: slopes / h).
            for (i, v) in u.iter_mut().enumerate() {
                *v *= if i % 2 == 0 { norm / h } else { norm };
            }
            u
        })
        .collect();
    let (mass, stiffness) = physical_matrices(beam, problem, &mesh);
    Ok(FeModes {
        beam: *beam,
        problem,
        mesh,
        mass,
        stiffness,
        dense_eigenvalues,
        eigenvalues,
        shapes,
        rigid_mode,
    })
}

/// The `wanted` largest eigenvalues ν (descending) and eigenvectors x of `B x = ν A x` for
/// symmetric positive definite A (half-bandwidth `kd`; any `kd ≥ m − 1` for a full matrix)
/// and symmetric B: `A = LLᵀ`, `C = L⁻¹BL⁻ᵀ`, `C y = ν y`, `x = L⁻ᵀ y` (so `xᵀ A x = 1`).
fn shift_invert(
    a: DMatrix<f64>,
    mut c: DMatrix<f64>,
    kd: usize,
    wanted: usize,
) -> Result<(Vec<f64>, DMatrix<f64>), FeModesError> {
    let m = a.nrows();
    let lower = Cholesky::new(a)
        .ok_or(FeModesError::NotPositiveDefinite)?
        .unpack();
    solve_lower_band(&lower, kd, &mut c); // L⁻¹B
    c.transpose_mut(); // (L⁻¹B)ᵀ = BL⁻ᵀ
    solve_lower_band(&lower, kd, &mut c); // L⁻¹BL⁻ᵀ
    let c = DMatrix::from_fn(m, m, |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
    let iterations = 30 * m;
    let eigen = SymmetricEigen::try_new(c, f64::EPSILON, iterations)
        .ok_or(FeModesError::NoConvergence { iterations })?;
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&p, &q| eigen.eigenvalues[q].total_cmp(&eigen.eigenvalues[p]));
    let mut x = DMatrix::from_fn(m, wanted, |i, k| eigen.eigenvectors[(i, order[k])]);
    solve_upper_band_transposed(&lower, kd, &mut x);
    Ok((
        order[..wanted]
            .iter()
            .map(|&k| eigen.eigenvalues[k])
            .collect(),
        x,
    ))
}

/// Solves `L X = B` in place (B becomes X) for lower-triangular L whose entries below the
/// half-bandwidth `kd` are zero: O(m·kd) per column.
fn solve_lower_band(l: &DMatrix<f64>, kd: usize, x: &mut DMatrix<f64>) {
    let m = l.nrows();
    for mut col in x.column_iter_mut() {
        for i in 0..m {
            let mut s = col[i];
            for k in i.saturating_sub(kd)..i {
                s -= l[(i, k)] * col[k];
            }
            col[i] = s / l[(i, i)];
        }
    }
}

/// Solves `Lᵀ X = Y` in place for the banded lower-triangular L of [`solve_lower_band`].
fn solve_upper_band_transposed(l: &DMatrix<f64>, kd: usize, x: &mut DMatrix<f64>) {
    let m = l.nrows();
    for mut col in x.column_iter_mut() {
        for i in (0..m).rev() {
            let mut s = col[i];
            for k in i + 1..=(i + kd).min(m - 1) {
                s -= l[(k, i)] * col[k];
            }
            col[i] = s / l[(i, i)];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_arm(tip_mass: f64) -> ModalBeam {
        ModalBeam {
            length: 0.725,
            linear_density: 0.874,
            flexural_rigidity: 6.5e10 * 2.67e-10,
            hub_inertia: 1.3233e-4,
            tip_mass,
        }
    }

    /// Entry (i, j) of `S P S` for a physical matrix P, `S = diag(1 on displacements, 1/h on
    /// slopes)` (`u = S ũ`).
    fn scale(a: &SymBand, h: f64, i: usize, j: usize) -> f64 {
        let s = |i: usize| if i % 2 == 0 { 1.0 / h } else { 1.0 };
        a.get(i, j) * s(i) * s(j)
    }

    #[test]
    fn scaled_matrices_are_the_physical_ones_in_scaled_coordinates() {
        let beam = paper_arm(1.05);
        let n_el = 7;
        let h = beam.length / n_el as f64;
        for problem in [
            FeProblem::Locked,
            FeProblem::Free,
            FeProblem::Spinning { spin_rate: 30.0 },
        ] {
            let scaled = Scaled::new(&beam, problem, n_el);
            let mesh = Mesh::new(beam.length, n_el);
            let (mass, stiffness) = physical_matrices(&beam, problem, &mesh);
            for i in 0..mesh.dofs() {
                for j in i.saturating_sub(HALF_BANDWIDTH)..=i {
                    let m = scale(&mass, h, i, j);
                    assert!(
                        (scaled.mass.get(i, j) - m).abs() < 1e-14 * (1.0 + m.abs()),
                        "{problem:?} M({i},{j})"
                    );
                    let k = scale(&stiffness, h, i, j);
                    let ks = scaled.stiffness_scale * scaled.bending.get(i, j)
                        + scaled.geometric.get(i, j)
                        - scaled.spin2 * scaled.mass.get(i, j);
                    assert!(
                        (ks - k).abs() < 1e-12 * scaled.stiffness_scale,
                        "{problem:?} K({i},{j}): {ks} vs {k}"
                    );
                }
            }
        }
    }

    #[test]
    fn unit_bending_matrix_is_exact_and_annihilates_the_rigid_rotation() {
        let n_el = 9;
        let unit = Mesh::new(n_el as f64, n_el);
        let k = unit.stiffness_matrix(1.0);
        for i in 0..unit.dofs() {
            for j in i.saturating_sub(HALF_BANDWIDTH)..=i {
                let v = k.get(i, j);
                assert!(v.fract().abs() < f64::MIN_POSITIVE, "K₁({i},{j}) = {v}");
            }
        }
        let r = unit.rigid_rotation();
        let mut kr = vec![1.0; unit.dofs()];
        k.mul_vec(&r, &mut kr);
        assert!(kr.iter().all(|v| v.abs() < f64::MIN_POSITIVE), "{kr:?}");
    }

    #[test]
    fn banded_triangular_solves_match_dense_ones() {
        let m = 12;
        let a = DMatrix::from_fn(m, m, |i, j| {
            let d = i.abs_diff(j);
            if d == 0 {
                10.0 + i as f64
            } else if d <= 3 {
                ((i * 7 + j * 3) % 5) as f64 * 0.3 - 0.6
            } else {
                0.0
            }
        });
        let l = Cholesky::new(a).unwrap().unpack();
        let b = DMatrix::from_fn(m, 3, |i, j| ((i + 2 * j) as f64).sin());
        let mut x = b.clone();
        solve_lower_band(&l, 3, &mut x);
        let dense = l.solve_lower_triangular(&b).unwrap();
        assert!((&x - &dense).amax() < 1e-14);
        let mut z = b.clone();
        solve_upper_band_transposed(&l, 3, &mut z);
        let dense = l.tr_solve_lower_triangular(&b).unwrap();
        assert!((&z - &dense).amax() < 1e-14);
    }

    #[test]
    fn rayleigh_quotients_refine_the_dense_eigenvalues() {
        // The dense values carry the ε κ round-off; the quotients agree with them to it.
        let modes = fe_modes(&paper_arm(1.05), FeProblem::Locked, 200, 5).unwrap();
        for (q, d) in modes.eigenvalues().iter().zip(modes.dense_eigenvalues()) {
            let rel = (q - d).abs() / q;
            assert!(rel < 1e-5, "{q} vs {d}");
        }
        // The physical stiffness gives the same quotient to its own (cruder) round-off.
        for i in 0..5 {
            let k = modes.stiffness_inner_product(i, i) / modes.mass_inner_product(i, i);
            assert!((k - modes.eigenvalues()[i]).abs() < 1e-5 * k);
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        let beam = paper_arm(0.55);
        assert!(matches!(
            fe_modes(&beam, FeProblem::Locked, 0, 1),
            Err(FeModesError::NoElements)
        ));
        assert!(matches!(
            fe_modes(&beam, FeProblem::Locked, MAX_MODAL_ELEMENTS + 1, 1),
            Err(FeModesError::TooManyElements { .. })
        ));
        assert!(matches!(
            fe_modes(&beam, FeProblem::Locked, 3, 0),
            Err(FeModesError::Beam(ModesError::ZeroCount))
        ));
        assert!(matches!(
            fe_modes(&beam, FeProblem::Locked, 3, 7),
            Err(FeModesError::TooManyModes { available: 6, .. })
        ));
        assert!(fe_modes(&beam, FeProblem::Locked, 3, 6).is_ok());
        assert!(matches!(
            fe_modes(&beam, FeProblem::Free, 3, 7),
            Err(FeModesError::TooManyModes { available: 6, .. })
        ));
        assert!(matches!(
            fe_modes(
                &beam,
                FeProblem::Spinning {
                    spin_rate: f64::INFINITY
                },
                3,
                1
            ),
            Err(FeModesError::Beam(ModesError::InvalidSpinRate { .. }))
        ));
        let bad = ModalBeam {
            flexural_rigidity: -1.0,
            ..beam
        };
        assert!(matches!(
            fe_modes(&bad, FeProblem::Free, 3, 1),
            Err(FeModesError::Beam(ModesError::InvalidParameter { .. }))
        ));
    }
}
