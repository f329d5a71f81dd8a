//! A geometrically exact link (issue 12): a planar ANCF cable clamped to the rigid hub.
//!
//! The link is described by the absolute (inertial) positions r(x) of its axis, x ∈ [0, l]
//! the reference arc length, with no small-deflection truncation: large rotations of the
//! cross-sections, the exact kinetic energy of every point, axial stretch with the real EA.
//! This is the element of the geometrically exact peer of the issue (Exudyn `ANCFCable2D`,
//! Gerstmayr & Irschik, J. Sound Vib. 318 (2008) 461–487).
//!
//! `model = "geometrically_exact"` runs it through the shared finite-motion driver
//! ([`crate::dynamics::simulate()`]: Karnopp friction with the stick reset
//! [`CableEquations::hub_velocity_reset`], control, prescribed hub motion, sampling, the
//! W and A balances, RADAU5 with the O(N) solves below) after an event solved on the cable
//! itself ([`crate::impulse::cable`]); `tests/geometrically_exact.rs` checks it there. Its
//! modes about the spinning, stretched state are [`crate::modes::cable`].
//!
//! # Kinematics
//! N cubic Hermite elements of length h = l/N; per node i the position r_i and the slope
//! r'_i (2 + 2 inertial coordinates), interpolated by the shape functions of the FE link
//! ([`element::shape`]): r(x) = Σ_a S_a(x) q_a on each element, q = (r_e, r'_e, r_{e+1},
//! r'_{e+1}) — the interpolation of Exudyn's `ANCFCable2D` docs, Eq. (eq-cable2d-shapefunctions),
//! the same S_1..S_4. The inertial coordinate vector is
//!
//!   X = (r'_0, r_1, r'_1, …, r_N, r'_N)  (n = 4N + 2 entries: r'_i at 4i, r_i at 4i − 2).
//!
//! The root position is pinned at the joint, r_0 = 0 (not a coordinate).
//!
//! # The clamp: root parametrization
//! The link is clamped to the hub: the root tangent turns with the hub, r'_0 ∥ (cos q1, sin q1).
//! Its length λ = |r'_0| (the axial stretch at the root, 1 + ε(0)) stays free, so the clamp
//! needs no algebraic constraint: the generalized coordinates are
//!
//!   p = (λ, q1, r_1, r'_1, …, r_N, r'_N),  r'_0 = λ e(q1),  e = (cos q1, sin q1), e⊥ = (−sin q1, cos q1).
//!
//! Velocities Ẋ = J(p) ṗ with J the identity except the root block B = [e, λ e⊥] (2×2), and
//! Ẍ = J p̈ + c̄ with c̄ nonzero at the root only: c = 2 λ̇ q̇1 e⊥ − λ q̇1² e.
//!
//! # Energies
//! * Kinetic: T = ½ ẊᵀM̄Ẋ + ½ J_r q̇1², with the **constant** banded (half-bandwidth 7) mass
//!   matrix M̄ = Σ_e ∫ρA SᵀS ⊗ I₂ + m_tip at r_N (the FE link's consistent mass
//!   [`element::mass`] per component; Exudyn's "mass matrix is constant").
//! * Strain: V = Σ_e ∫(½ EA ε² + ½ EI K²) dx with the axial strain ε = |r'| − 1 and the
//!   material curvature K = (r' × r'')/|r'|² — the definitions of Exudyn's `ANCFCable2D`
//!   ("Elastic forces": ε = ‖r'‖ − 1, K = e₃ᵀ(r' × r'')/‖r'‖², N = EA ε, M = EI K; checked
//!   against its docs with the search tool), integrated like its default
//!   (`useReducedOrderIntegration = 0`): 5 Gauss points for the axial term, 3 for bending.
//!   Gradients and Hessians are written out in `axial_point` and `bending_point` and
//!   checked against central differences in the tests.
//! * Damping (optional): Kelvin–Voigt strain-rate damping, the dissipation function
//!   D = β Σ∫(½ EA ε̇² + ½ EI K̇²) (Exudyn's δW_v with d_ε = β EA, d_K = β EI). At the
//!   straight configuration its matrix is β·K of the FE link, i.e. the stiffness part of
//!   the Rayleigh damping of `linear`. It is objective (no moment about the joint), so the
//!   angular momentum stays conserved. Mass-proportional damping (α) is not offered:
//!   [`CableError::MassProportionalDamping`].
//!
//! # Equations of motion
//! With F̄(X, Ẋ) = −∂V/∂X − ∂D/∂Ẋ the elastic and damping forces in inertial coordinates,
//! Lagrange's equations in p are
//!
//!   R(p, ṗ, p̈) = Jᵀ(M̄ Ẍ − F̄) + (J_r q̈1 − τ) e_{q1} = 0,  Ẍ = J p̈ + c̄,
//!
//! τ the hub torque. They are solved for the inertial accelerations ā = Ẍ: the rows of the
//! nodes read (M̄ā − F̄)_i = 0; the two root rows Bᵀ(M̄ā − F̄)_0 + (J_r q̈1 − τ)(0, 1) = 0
//! say that (M̄ā − F̄)_0 = μ e⊥, and with q̈1 = (e⊥·ā_0 − 2λ̇q̇1)/λ they give
//!
//!   (M̄ + κ u uᵀ) ā = F̄ + β u,  κ = J_r/λ²,  β = τ/λ + 2 J_r λ̇ q̇1/λ²,
//!
//! u = e⊥ placed at the root-slope entries. Writing s = uᵀā and y = M̄⁻¹F̄, w = M̄⁻¹u,
//! ω = uᵀw: ā = y + (β − κ s) w, and
//!
//! * a free hub (known τ): s = (uᵀy + β ω)/(1 + κ ω);
//! * a prescribed hub (known q̈1 = α): s = λ α + 2 λ̇ q̇1, then β follows and τ = λβ − 2J_rλ̇q̇1/λ.
//!
//! Back in p: q̈1 = (s − 2λ̇q̇1)/λ, λ̈ = e·ā_0 + λ q̇1², the node rows are ā.
//!
//! # O(N)
//! M̄ is constant: it is factorized once (banded Cholesky, O(N)); w = −sin q1 M̄⁻¹e_x +
//! cos q1 M̄⁻¹e_y from two stored solves. Each right-hand side is one elastic-force sweep
//! over the elements and one banded solve: O(N).
//!
//! For RADAU5 ([`CableSystem`], a [`StiffSystem`]): with K_p = ∂R/∂p and C_v = ∂R/∂ṗ at the
//! current accelerations, the Newton matrix γI − ∂f/∂y of the first-order system
//! y = (p, ṗ), f = (ṗ, p̈) reduces, as in `dynamics::newton`, to
//!
//!   G(γ) x_p = M r_v + (γ M + C_v) r_p,  G(γ) = γ² M + γ C_v + K_p,  x_v = γ x_p − r_p,
//!
//! with M(p) = JᵀM̄J + J_r e_{q1}e_{q1}ᵀ. Here every matrix is banded in p (the hub angle is
//! just the second coordinate, coupled through the root element only), half-bandwidth 7:
//! G is factorized by a banded LU without pivoting (real and complex γ; a zero or
//! non-finite pivot is reported as [`SingularMatrix`]), O(N) per factorization and solve —
//! no border is needed. The pieces:
//!
//!   K_p = Jᵀ(H J + M̄ D + C̄ D_d) + [[0, e⊥·W₀], [e⊥·W₀, −λ e·W₀]] (root 2×2),
//!   C_v = Jᵀ(C̄ J + M̄ D_v),
//!
//! H = ∂²V/∂X² (banded), C̄ = ∂²D/∂Ẋ², W = M̄Ẍ − F̄ (W₀ its root entries), D = ∂Ẍ/∂p,
//! D_v = ∂Ẍ/∂ṗ, D_d = ∂Ẋ/∂p (nonzero in the root columns only):
//! ∂Ẍ₀/∂λ = a_{q1} e⊥ − q̇1² e, ∂Ẍ₀/∂q1 = a_λ e⊥ − (λ a_{q1} + 2λ̇q̇1) e − λq̇1² e⊥,
//! ∂Ẍ₀/∂λ̇ = 2q̇1 e⊥, ∂Ẍ₀/∂q̇1 = 2λ̇ e⊥ − 2λq̇1 e, ∂Ẋ₀/∂λ = q̇1 e⊥, ∂Ẋ₀/∂q1 = λ̇ e⊥ − λq̇1 e.
//! The only term left out is ∂C̄/∂X (damped runs: a simplified Newton iteration needs only
//! an approximate Jacobian). A prescribed hub removes the q1 row: x_{v1} = r_{v1}/γ,
//! x_{p1} = (r_{p1} + x_{v1})/γ, and the q1 columns of K_p, C_v go to the right-hand side.
//! Checked in the tests against central differences of the accelerations and a dense LU.
//!
//! # Reduction to the other models
//! At the straight configuration at rest (λ = 1, q1 = 0) the p-coordinates of the y
//! components are the FE link's (q1, w_j, w'_j): M restricted to them is `linear`'s M₀
//! (absolute coordinates) and K_p is its K; ε_X is along x only and K_X along y only, so
//! the axial–transverse coupling vanishes (test `linearisation_matches_the_linear_fe_model`).
//! For a spinning hub the axial force N = EA ε balances the centrifugal load, and its
//! geometric stiffness ∫N w'² is `stiffened`'s ∫P̂ q̇1² w'² up to O(ε) (measured on the
//! Kane spin-up in `tests/cable_link.rs`).
//!
//! # Measured (N = 10 unless said; `tests/cable_link.rs`, RADAU5)
//! | case | result |
//! |---|---|
//! | Kane spin-up, peak tip deflection (peer, converged: 0.573787 m) | 0.573738 m (−0.008 %); `stiffened` 0.574372 m; max \|Δw\| to `stiffened` 0.11 % of peak |
//! | capture 0.1 m/s, 1 s, vs `linear` | max \|Δw\| = 0.0071 % of the peak |
//! | capture 0.76 m/s, 1 s, vs `linear` | 0.411 % (the issue: `linear` is 0.41 % off the peer) |
//! | free hub, w_max/l = 0.15, N = 4, 0.5 s (2 s) | \|ΔE\|/E = 2.0e-12 (1.1e-12), \|ΔL\|/L = 1.4e-13 (1.9e-13) |
//!
//! An undamped capture excites every FE mode; RADAU5 resolves the highest (≈ 3e4 rad/s at
//! N = 10), so its steps there are µs long (as for any model integrated without damping to
//! a tight tolerance); strain-rate damping (β = 1e-5 s) cuts the steps four-fold.
//!
//! Cost (release, on a loaded 2-core machine, so ratios rather than times): one right-hand
//! side 25 µs at N = 10 and 228 µs at N = 100 (3.5× and 3.1× `stiffened`'s, linear in N);
//! one linearization [`CableEquations::tangent`] ≈ 13× a right-hand side. RADAU5 over the
//! first 2 s of the spin-up at N = 10, rtol 1e-8: 0.11 s (108 steps) against `stiffened`'s
//! 0.25 s with RADAU5.
//!
//! # Rounding floor of the Newton iteration (measured; tolerances per component)
//! RADAU5 on `CableSystem` used to stall when the axial stiffness dominates: Kane's beam
//! (real EA = 1.08e8 N), the first 0.05 s of the spin-up, rtol 1e-8 and atol 1e-10 for
//! every entry of y, took 9 steps at N = 30, 433 (762 attempts) at N = 50 and 42 125
//! (68 136 attempts, 350 s) at N = 100, against 8, 12 and 13 with EA/10. Measured
//! (`tests::rounding_floor_of_the_newton_iteration`, `tests/cable_link.rs::kane_n100_steps`):
//!
//! * Not the linear algebra: at the state of the spin-up at 2 ms and h = 1e-5 s, the banded
//!   LU without pivoting solves γI − J to 1e-13 (RADAU5's norm) of a dense LU with full
//!   pivoting, N = 30 … 200. A dense LU with partial pivoting, and a dense LU of a
//!   finite-difference Jacobian, reproduce the stalled run step for step (N = 50, 4 ms: 431
//!   accepted, 760 attempts, every counter equal), so neither the LU nor K_p is the cause.
//! * The cause: the Newton increments do not contract but level off at about 1e-2 of the
//!   norm (FNEWT = 6.8e-4), in the rates of the axial (x) slope components near the tip.
//!   RADAU5 evaluates f at the stage states y + Z rounded to the grid of the absolute
//!   positions (ulp(10 m) = 1.8e-15 m, a strain of ulp/h): EA times it is a force noise,
//!   which the stiff axial and slope modes (ω up to ~1e6 rad/s) pass into the slope rates
//!   with E⁻¹'s gain γ/(γ² + ω²), largest when γ = u1/h meets ω, h ≈ 1e-6 … 1e-4 s. With
//!   atol for every entry the scale of a slope rate is atol' = 4.6e-9 1/s (the rates are ≈ 0
//!   early in the spin-up), below that noise: ‖E⁻¹(f(ỹ) − f(y))‖, ỹ = y rounded anew, peaks
//!   at 2.6e-3 (N = 30), 4.6e-3 (50), 1.5e-2 (100), 4.2e-2 (200), 2.2e-3 (N = 100, EA/10),
//!   against FNEWT 6.8e-4: θ ≈ 1, the step is halved until γ is far above the axial
//!   frequencies. The floor grows with N and √EA, hence the pattern.
//! * The fix: [`CableSystem::state_tolerances`] gives λ, the slopes and their rates atol/h
//!   (as the FE driver does for its slopes, for the same reason: atol/h bounds the field by
//!   atol). The floor's peak drops to 9.4e-4 (N = 30), 9.7e-4 (50), 1.6e-3 (100), 2.2e-3
//!   (200), and the runs no longer meet it: 8, 9 and 10 steps at N = 30, 50, 100 (EA/10:
//!   8, 8, 8), 0.03 s at N = 100 (regression test `tests::stiff_axial_mode_does_not_stall_radau5`).
//!
//! The floor still exceeds FNEWT at its peak for N ≥ 50 with the real EA: a run whose
//! steps must stay near 1e-5 s (a capture that excites the axial modes) can still meet it;
//! a looser atol on the rates lifts it further. Removing it altogether would need f
//! evaluated from y and Z separately (the element differences of y + Z without rounding),
//! an extension of [`StiffSystem`] not made here.

use super::equations::{Damping, Hub, HubResult};
use super::newton::Field;
use super::settings::HubMotion;
use crate::beam::{BandCholesky, BandedError, SymBand, element, quadrature::gauss_legendre_unit};
use crate::integrate::{OdeSystem, SingularMatrix, StiffSystem};
use crate::model::Arm;
use nalgebra::Complex;

/// Half-bandwidth of the cable's matrices (in X and in p): an element couples 8 coordinates.
pub const CABLE_HALF_BANDWIDTH: usize = 7;
/// Gauss points per element for the axial strain energy (Exudyn's default, order 9).
pub const AXIAL_GAUSS_POINTS: usize = 5;
/// Gauss points per element for the bending energy (Exudyn's default, order 5).
pub const BENDING_GAUSS_POINTS: usize = 3;

/// Errors building the cable equations.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum CableError {
    /// A physical parameter was not positive and finite.
    #[error("{name} must be positive and finite, got {value}")]
    NotPositive {
        /// Parameter name.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// Mass-proportional Rayleigh damping has no objective counterpart here.
    #[error(
        "mass-proportional damping (alpha = {coefficient} 1/s) is not available for the \
         geometrically exact link; use the stiffness (strain-rate) coefficient"
    )]
    MassProportionalDamping {
        /// The rejected α, 1/s.
        coefficient: f64,
    },
    /// A state vector had the wrong length.
    #[error("state has {got} entries, expected {expected}")]
    Dimension {
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// The mass matrix could not be factorized.
    #[error(transparent)]
    Banded(#[from] BandedError),
}

/// Options of the cable beyond the arm's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CableOptions {
    /// Axial rigidity EA, N. Default (None): E·A with the arm's `area`; without an area,
    /// A = √(12 I) (a solid square section of the given I). The results depend on EA only
    /// through the axial strain, O(ρA l² q̇1²/EA) (measured in `tests/cable_link.rs`).
    pub axial_rigidity: Option<f64>,
    /// Damping of the link (None: undamped). Only the stiffness coefficient β (s) is used,
    /// as strain-rate damping; a nonzero mass coefficient is an error.
    pub damping: Option<Damping>,
}

/// The default axial rigidity of an arm, N (see [`CableOptions::axial_rigidity`]).
pub fn default_axial_rigidity(arm: &Arm) -> f64 {
    let area = arm.area.unwrap_or_else(|| (12.0 * arm.area_moment).sqrt());
    arm.youngs_modulus * area
}

/// Shape-function derivatives at one Gauss point of an element.
#[derive(Debug, Clone, Copy)]
struct GaussPoint {
    /// Weight times h, m.
    weight: f64,
    /// dS_a/dx, 1/m (and 1 for slopes).
    d1: [f64; 4],
    /// d²S_a/dx², 1/m².
    d2: [f64; 4],
}

fn rule(points: usize, h: f64) -> Vec<GaussPoint> {
    gauss_legendre_unit(points)
        .into_iter()
        .map(|(s, w)| GaussPoint {
            weight: w * h,
            d1: element::shape_dx(h, s),
            d2: element::shape_dxx(h, s),
        })
        .collect()
}

/// Axial term at one point: ε = |u| − 1 (u = r'); returns (ε, ε_u, ε_uu).
fn axial_point(u: [f64; 2]) -> (f64, [f64; 2], [[f64; 2]; 2]) {
    let len = (u[0] * u[0] + u[1] * u[1]).sqrt();
    let t = [u[0] / len, u[1] / len];
    // ε_uu = (I − t tᵀ)/|u|.
    let hess = [
        [(1.0 - t[0] * t[0]) / len, -t[0] * t[1] / len],
        [-t[0] * t[1] / len, (1.0 - t[1] * t[1]) / len],
    ];
    (len - 1.0, t, hess)
}

/// Bending term at one point: K = (u × w)/|u|² (u = r', w = r''); returns K, K_u, K_w,
/// K_uu and K_uw (K_ww = 0).
///
/// With c = u × w, g = |u|², c_u = (w_y, −w_x), c_w = (−u_y, u_x):
/// K_u = c_u/g − 2c u/g², K_w = c_w/g, K_uu = −2(c_u uᵀ + u c_uᵀ)/g² − 2c I/g² + 8c uuᵀ/g³,
/// K_uw = P/g − 2 u c_wᵀ/g² with P = ∂c_u/∂w = [[0, 1], [−1, 0]].
#[allow(clippy::type_complexity)]
fn bending_point(
    u: [f64; 2],
    w: [f64; 2],
) -> (f64, [f64; 2], [f64; 2], [[f64; 2]; 2], [[f64; 2]; 2]) {
    let c = u[0] * w[1] - u[1] * w[0];
    let g = u[0] * u[0] + u[1] * u[1];
    let cu = [w[1], -w[0]];
    let cw = [-u[1], u[0]];
    let k = c / g;
    let g2 = g * g;
    let ku = [
        cu[0] / g - 2.0 * c * u[0] / g2,
        cu[1] / g - 2.0 * c * u[1] / g2,
    ];
    let kw = [cw[0] / g, cw[1] / g];
    let mut kuu = [[0.0; 2]; 2];
    let mut kuw = [[0.0; 2]; 2];
    let p = [[0.0, 1.0], [-1.0, 0.0]];
    for i in 0..2 {
        for j in 0..2 {
            let delta = if i == j { 1.0 } else { 0.0 };
            kuu[i][j] = -2.0 * (cu[i] * u[j] + u[i] * cu[j]) / g2 - 2.0 * c * delta / g2
                + 8.0 * c * u[i] * u[j] / (g2 * g);
            kuw[i][j] = p[i][j] / g - 2.0 * u[i] * cw[j] / g2;
        }
    }
    (k, ku, kw, kuu, kuw)
}

/// Global X index of local node-dof `a` (0..4: r_e, r'_e, r_{e+1}, r'_{e+1}) of element e,
/// component 0; None for the pinned root position.
#[inline]
fn global(e: usize, a: usize) -> Option<usize> {
    (4 * e + 2 * a).checked_sub(2)
}

/// A general (non-symmetric) band matrix of half-bandwidth kd, by rows:
/// `a[i*(2kd+1) + (j + kd − i)]` holds A(i, j).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Band<T> {
    n: usize,
    kd: usize,
    a: Vec<T>,
}

impl<T: Field> Band<T> {
    fn zeros(n: usize, kd: usize) -> Self {
        Self {
            n,
            kd,
            a: vec![T::from(0.0); n * (2 * kd + 1)],
        }
    }

    #[inline]
    fn idx(&self, i: usize, j: usize) -> usize {
        i * (2 * self.kd + 1) + (j + self.kd - i)
    }

    /// A(i, j) (zero outside the band).
    pub(crate) fn get(&self, i: usize, j: usize) -> T {
        if i.abs_diff(j) > self.kd || i >= self.n || j >= self.n {
            T::from(0.0)
        } else {
            self.a[self.idx(i, j)]
        }
    }

    fn set(&mut self, i: usize, j: usize, v: T) {
        let k = self.idx(i, j);
        self.a[k] = v;
    }

    fn add(&mut self, i: usize, j: usize, v: T) {
        let k = self.idx(i, j);
        self.a[k] += v;
    }

    /// The band's column range of row i.
    #[inline]
    fn cols(&self, i: usize) -> std::ops::Range<usize> {
        i.saturating_sub(self.kd)..(i + self.kd + 1).min(self.n)
    }

    /// LU without pivoting in place (Doolittle; L unit lower, kept below the diagonal).
    fn factor(&mut self, scale: f64) -> Result<(), SingularMatrix> {
        let (n, kd) = (self.n, self.kd);
        for k in 0..n {
            let pivot = self.a[self.idx(k, k)];
            if !pivot.usable_pivot(scale) {
                return Err(SingularMatrix);
            }
            let hi = (k + kd + 1).min(n);
            for i in k + 1..hi {
                let ik = self.idx(i, k);
                let l = self.a[ik] / pivot;
                self.a[ik] = l;
                for j in k + 1..hi {
                    let kj = self.a[self.idx(k, j)];
                    let ij = self.idx(i, j);
                    self.a[ij] -= l * kj;
                }
            }
        }
        Ok(())
    }

    /// Solves L U x = b in place after [`Self::factor`].
    fn solve(&self, b: &mut [T]) {
        let n = self.n;
        for i in 0..n {
            let mut s = b[i];
            for j in i.saturating_sub(self.kd)..i {
                s -= self.a[self.idx(i, j)] * b[j];
            }
            b[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for j in i + 1..(i + self.kd + 1).min(n) {
                s -= self.a[self.idx(i, j)] * b[j];
            }
            b[i] = s / self.a[self.idx(i, i)];
        }
    }
}

impl Band<f64> {
    /// y = A x for a real band and x in any field.
    fn mul<T: Field>(&self, x: &[T], y: &mut [T]) {
        for (i, yi) in y.iter_mut().enumerate().take(self.n) {
            let mut s = T::from(0.0);
            for j in self.cols(i) {
                s += x[j] * self.a[self.idx(i, j)];
            }
            *yi = s;
        }
    }

    /// The dense matrix (tests and diagnostics).
    pub(crate) fn to_dense(&self) -> nalgebra::DMatrix<f64> {
        nalgebra::DMatrix::from_fn(self.n, self.n, |i, j| self.get(i, j))
    }
}

/// The p-space matrices of one linearization: M(p), K_p = ∂R/∂p, C_v = ∂R/∂ṗ.
#[derive(Debug, Clone, PartialEq)]
pub struct Tangent {
    /// M(p) = JᵀM̄J + J_r e_{q1}e_{q1}ᵀ.
    pub(crate) mass: Band<f64>,
    /// K_p = ∂R/∂p at the accelerations given.
    pub(crate) stiffness: Band<f64>,
    /// C_v = ∂R/∂ṗ.
    pub(crate) damping: Band<f64>,
}

impl Tangent {
    /// M(p) = JᵀM̄J + J_r e_{q1}e_{q1}ᵀ (dense copy of the band), kg and kg m².
    pub fn mass(&self) -> nalgebra::DMatrix<f64> {
        self.mass.to_dense()
    }

    /// K_p = ∂R/∂p (dense copy of the band).
    pub fn stiffness(&self) -> nalgebra::DMatrix<f64> {
        self.stiffness.to_dense()
    }

    /// C_v = ∂R/∂ṗ (dense copy of the band).
    pub fn damping(&self) -> nalgebra::DMatrix<f64> {
        self.damping.to_dense()
    }
}

#[derive(Debug, Clone)]
struct Work {
    x: Vec<f64>,
    xd: Vec<f64>,
    f: Vec<f64>,
    y: Vec<f64>,
}

/// The equations of motion of the arm with a geometrically exact (ANCF cable) link.
///
/// Generalized coordinates p = (λ, q1, r_1, r'_1, …, r_N, r'_N) (n = 4N + 2, see the
/// module docs) and velocities ṗ; the state of [`CableSystem`] is (p, ṗ).
#[derive(Debug, Clone)]
pub struct CableEquations {
    elements: usize,
    length: f64,
    linear_density: f64,
    flexural_rigidity: f64,
    axial_rigidity: f64,
    hub_inertia: f64,
    tip_mass: f64,
    strain_rate_damping: f64,
    axial_rule: Vec<GaussPoint>,
    bending_rule: Vec<GaussPoint>,
    mass: SymBand,
    factor: BandCholesky,
    zx: Vec<f64>,
    zy: Vec<f64>,
    work: Work,
}

/// Which ∂²(·) the element sweep accumulates.
struct Sweep<'a> {
    force: &'a mut [f64],
    hessian: Option<&'a mut SymBand>,
    damping_matrix: Option<&'a mut SymBand>,
}

impl CableEquations {
    /// Assembles the cable for `arm` (its ρA, EI, J_r, length), `tip_mass` kg at the tip (the
    /// end effector plus a captured object) and `elements` elements.
    ///
    /// # Errors
    /// [`CableError::NotPositive`] for a non-positive length, ρA, EI, EA or element count,
    /// [`CableError::MassProportionalDamping`] for α ≠ 0.
    pub fn new(
        arm: &Arm,
        tip_mass: f64,
        elements: usize,
        options: CableOptions,
    ) -> Result<Self, CableError> {
        let ea = options
            .axial_rigidity
            .unwrap_or_else(|| default_axial_rigidity(arm));
        for (name, value) in [
            ("link length", arm.length),
            ("linear density", arm.linear_density),
            ("flexural rigidity", arm.flexural_rigidity()),
            ("axial rigidity", ea),
            ("elements", elements as f64),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(CableError::NotPositive { name, value });
            }
        }
        if !(tip_mass.is_finite() && tip_mass >= 0.0) {
            return Err(CableError::NotPositive {
                name: "tip mass",
                value: tip_mass,
            });
        }
        let beta = match options.damping {
            None => 0.0,
            Some(d) if d.mass_coefficient != 0.0 => {
                return Err(CableError::MassProportionalDamping {
                    coefficient: d.mass_coefficient,
                });
            }
            Some(d) => d.stiffness_coefficient,
        };
        let h = arm.length / elements as f64;
        let n = 4 * elements + 2;
        let me = element::mass(arm.linear_density, h);
        let mut mass = SymBand::zeros(n, CABLE_HALF_BANDWIDTH);
        for e in 0..elements {
            for a in 0..4 {
                let Some(ga) = global(e, a) else { continue };
                for b in 0..=a {
                    let Some(gb) = global(e, b) else { continue };
                    for c in 0..2 {
                        mass.add(ga + c, gb + c, me[a][b]);
                    }
                }
            }
        }
        mass.add(n - 4, n - 4, tip_mass);
        mass.add(n - 3, n - 3, tip_mass);
        let factor = mass.cholesky()?;
        let mut zx = vec![0.0; n];
        zx[0] = 1.0;
        factor.solve_in_place(&mut zx);
        let mut zy = vec![0.0; n];
        zy[1] = 1.0;
        factor.solve_in_place(&mut zy);
        Ok(Self {
            elements,
            length: arm.length,
            linear_density: arm.linear_density,
            flexural_rigidity: arm.flexural_rigidity(),
            axial_rigidity: ea,
            hub_inertia: arm.hub_inertia,
            tip_mass,
            strain_rate_damping: beta,
            axial_rule: rule(AXIAL_GAUSS_POINTS, h),
            bending_rule: rule(BENDING_GAUSS_POINTS, h),
            mass,
            factor,
            zx,
            zy,
            work: Work {
                x: vec![0.0; n],
                xd: vec![0.0; n],
                f: vec![0.0; n],
                y: vec![0.0; n],
            },
        })
    }

    /// Number of generalized coordinates n = 4N + 2.
    pub fn dofs(&self) -> usize {
        4 * self.elements + 2
    }

    /// Number of elements N.
    pub fn elements(&self) -> usize {
        self.elements
    }

    /// Link length l, m.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Linear density ρA, kg/m.
    pub fn linear_density(&self) -> f64 {
        self.linear_density
    }

    /// Flexural rigidity EI, N m².
    pub fn flexural_rigidity(&self) -> f64 {
        self.flexural_rigidity
    }

    /// Axial rigidity EA, N.
    pub fn axial_rigidity(&self) -> f64 {
        self.axial_rigidity
    }

    /// Hub inertia J_r, kg m².
    pub fn hub_inertia(&self) -> f64 {
        self.hub_inertia
    }

    /// Tip mass m_tip, kg.
    pub fn tip_mass(&self) -> f64 {
        self.tip_mass
    }

    /// The constant banded inertial mass matrix M̄ (coordinates X, tip mass included).
    pub fn inertial_mass(&self) -> &SymBand {
        &self.mass
    }

    /// The straight, unstretched link at hub angle q1 at rest: p.
    pub fn straight(&self, q1: f64) -> Vec<f64> {
        let n = self.dofs();
        let h = self.length / self.elements as f64;
        let (s, c) = q1.sin_cos();
        let mut p = vec![0.0; n];
        p[0] = 1.0;
        p[1] = q1;
        for j in 1..=self.elements {
            let x = j as f64 * h;
            p[4 * j - 2] = x * c;
            p[4 * j - 1] = x * s;
            p[4 * j] = c;
            p[4 * j + 1] = s;
        }
        p
    }

    /// The cable state (p, ṗ) of a state of the FE models, q = (q1, d), v = (q̇1, ḋ) in the
    /// layout of [`Mesh`](crate::beam::Mesh) (n_fe = 2N + 1 each, the same N): node j at
    /// (x_j, w_j) with slope (1, w'_j) in the hub frame, rotated by q1; velocities the
    /// inertial ones of those points, λ = 1, λ̇ = 0. Exact at the straight configuration;
    /// in general the FE state's first-order kinematics (the axis is not inextensible).
    ///
    /// # Errors
    /// [`CableError::Dimension`] if q or v does not have 2N + 1 entries.
    pub fn state_from_linear(
        &self,
        q: &[f64],
        v: &[f64],
    ) -> Result<(Vec<f64>, Vec<f64>), CableError> {
        let nfe = 2 * self.elements + 1;
        for len in [q.len(), v.len()] {
            if len != nfe {
                return Err(CableError::Dimension {
                    expected: nfe,
                    got: len,
                });
            }
        }
        let n = self.dofs();
        let h = self.length / self.elements as f64;
        let (s, c) = q[0].sin_cos();
        let rot = |a: f64, b: f64| [c * a - s * b, s * a + c * b];
        let qd = v[0];
        let mut p = vec![0.0; n];
        let mut pv = vec![0.0; n];
        p[0] = 1.0;
        p[1] = q[0];
        pv[1] = qd;
        for j in 1..=self.elements {
            let x = if j == self.elements {
                self.length
            } else {
                j as f64 * h
            };
            let (w, ws) = (q[2 * j - 1], q[2 * j]);
            let (wd, wsd) = (v[2 * j - 1], v[2 * j]);
            let r = rot(x, w);
            let rs = rot(1.0, ws);
            let rd = rot(-qd * w, wd + qd * x);
            let rsd = rot(-qd * ws, wsd + qd);
            p[4 * j - 2..4 * j].copy_from_slice(&r);
            p[4 * j..4 * j + 2].copy_from_slice(&rs);
            pv[4 * j - 2..4 * j].copy_from_slice(&rd);
            pv[4 * j..4 * j + 2].copy_from_slice(&rsd);
        }
        Ok((p, pv))
    }

    /// X(p) and Ẋ = J ṗ.
    fn inertial(p: &[f64], v: &[f64], x: &mut [f64], xd: &mut [f64]) {
        let (lam, q1) = (p[0], p[1]);
        let (s, c) = q1.sin_cos();
        x[0] = lam * c;
        x[1] = lam * s;
        x[2..].copy_from_slice(&p[2..]);
        xd[0] = v[0] * c - lam * v[1] * s;
        xd[1] = v[0] * s + lam * v[1] * c;
        xd[2..].copy_from_slice(&v[2..]);
    }

    /// The inertial velocities Ẋ = J(p) ṗ (the layout of [`Self::inertial_coordinates`]).
    pub fn inertial_velocities(&self, p: &[f64], v: &[f64]) -> Vec<f64> {
        let mut x = vec![0.0; self.dofs()];
        let mut xd = vec![0.0; self.dofs()];
        Self::inertial(p, v, &mut x, &mut xd);
        xd
    }

    /// The inertial coordinates X(p) (the root slope r'_0 = λ e(q1), then the nodes).
    pub fn inertial_coordinates(&self, p: &[f64]) -> Vec<f64> {
        let mut x = vec![0.0; self.dofs()];
        let mut xd = vec![0.0; self.dofs()];
        Self::inertial(p, &vec![0.0; self.dofs()], &mut x, &mut xd);
        x
    }

    #[inline]
    fn local(x: &[f64], e: usize) -> [[f64; 2]; 4] {
        let mut q = [[0.0; 2]; 4];
        for (a, qa) in q.iter_mut().enumerate() {
            if let Some(g) = global(e, a) {
                *qa = [x[g], x[g + 1]];
            }
        }
        q
    }

    /// One sweep over the elements: F̄ = −∂V/∂X − ∂D/∂Ẋ (into `sweep.force`, overwritten),
    /// optionally H = ∂²V/∂X² and C̄ = ∂²D/∂Ẋ² (added). Returns (V, 2D) = (strain energy J,
    /// dissipated power W).
    fn elastic(&self, x: &[f64], xd: &[f64], sweep: Sweep<'_>) -> (f64, f64) {
        let Sweep {
            force,
            mut hessian,
            mut damping_matrix,
        } = sweep;
        force.fill(0.0);
        let (ea, ei, beta) = (
            self.axial_rigidity,
            self.flexural_rigidity,
            self.strain_rate_damping,
        );
        let damped = beta != 0.0;
        let mut energy = 0.0;
        let mut power = 0.0;
        for e in 0..self.elements {
            // Positions relative to the element's first node: r' and r'' are unchanged
            // (S'_1 + S'_3 = 0, S''_1 + S''_3 = 0) and the sums no longer cancel terms of
            // size x/h — the rounding of ε, amplified by EA, drops by l/h.
            let mut q = Self::local(x, e);
            let origin = q[0];
            q[0] = [0.0; 2];
            q[2] = [q[2][0] - origin[0], q[2][1] - origin[1]];
            let qd = Self::local(xd, e);
            let mut fl = [[0.0; 2]; 4];
            let mut hl = [[0.0; 8]; 8];
            let mut cl = [[0.0; 8]; 8];
            for gp in &self.axial_rule {
                let mut u = [0.0; 2];
                for a in 0..4 {
                    u[0] += gp.d1[a] * q[a][0];
                    u[1] += gp.d1[a] * q[a][1];
                }
                let (eps, eu, euu) = axial_point(u);
                let wt = gp.weight;
                energy += 0.5 * wt * ea * eps * eps;
                // ε_X = ε_u S'_a.
                let mut eps_dot = 0.0;
                if damped {
                    for a in 0..4 {
                        eps_dot += gp.d1[a] * (eu[0] * qd[a][0] + eu[1] * qd[a][1]);
                    }
                    power += wt * beta * ea * eps_dot * eps_dot;
                }
                let n_force = ea * eps + beta * ea * eps_dot;
                for a in 0..4 {
                    for i in 0..2 {
                        fl[a][i] -= wt * n_force * eu[i] * gp.d1[a];
                    }
                }
                if hessian.is_some() || damping_matrix.is_some() {
                    for a in 0..4 {
                        for i in 0..2 {
                            for b in 0..4 {
                                for j in 0..2 {
                                    let dd = gp.d1[a] * gp.d1[b];
                                    let gn = eu[i] * eu[j] * dd;
                                    hl[2 * a + i][2 * b + j] +=
                                        wt * ea * (gn + eps * euu[i][j] * dd);
                                    cl[2 * a + i][2 * b + j] += wt * beta * ea * gn;
                                }
                            }
                        }
                    }
                }
            }
            for gp in &self.bending_rule {
                let mut u = [0.0; 2];
                let mut w = [0.0; 2];
                for a in 0..4 {
                    for i in 0..2 {
                        u[i] += gp.d1[a] * q[a][i];
                        w[i] += gp.d2[a] * q[a][i];
                    }
                }
                let (k, ku, kw, kuu, kuw) = bending_point(u, w);
                let wt = gp.weight;
                energy += 0.5 * wt * ei * k * k;
                // K_X at (a, i) = S'_a K_u[i] + S''_a K_w[i].
                let mut kx = [[0.0; 2]; 4];
                let mut k_dot = 0.0;
                for a in 0..4 {
                    for i in 0..2 {
                        kx[a][i] = gp.d1[a] * ku[i] + gp.d2[a] * kw[i];
                        k_dot += kx[a][i] * qd[a][i];
                    }
                }
                if damped {
                    power += wt * beta * ei * k_dot * k_dot;
                }
                let moment = ei * k + beta * ei * k_dot;
                for a in 0..4 {
                    for i in 0..2 {
                        fl[a][i] -= wt * moment * kx[a][i];
                    }
                }
                if hessian.is_some() || damping_matrix.is_some() {
                    for a in 0..4 {
                        for i in 0..2 {
                            for b in 0..4 {
                                for j in 0..2 {
                                    let gn = kx[a][i] * kx[b][j];
                                    let second = gp.d1[a] * gp.d1[b] * kuu[i][j]
                                        + gp.d1[a] * gp.d2[b] * kuw[i][j]
                                        + gp.d2[a] * gp.d1[b] * kuw[j][i];
                                    hl[2 * a + i][2 * b + j] += wt * ei * (gn + k * second);
                                    cl[2 * a + i][2 * b + j] += wt * beta * ei * gn;
                                }
                            }
                        }
                    }
                }
            }
            for a in 0..4 {
                let Some(ga) = global(e, a) else { continue };
                force[ga] += fl[a][0];
                force[ga + 1] += fl[a][1];
            }
            for (mat, local) in [
                (hessian.as_deref_mut(), &hl),
                (damping_matrix.as_deref_mut(), &cl),
            ] {
                let Some(mat) = mat else { continue };
                for ra in 0..8 {
                    let Some(ga) = global(e, ra / 2) else {
                        continue;
                    };
                    for rb in 0..=ra {
                        let Some(gb) = global(e, rb / 2) else {
                            continue;
                        };
                        mat.add(ga + ra % 2, gb + rb % 2, local[ra][rb]);
                    }
                }
            }
        }
        (energy, power)
    }

    /// Accelerations p̈ for the state (p, ṗ) (n entries each) and the hub condition, into
    /// `acc`: a torque τ on a free joint, or a prescribed q̈1 (then the torque that produces
    /// it is returned). One element sweep and one banded solve (module docs).
    pub fn accelerations(&mut self, p: &[f64], v: &[f64], hub: Hub, acc: &mut [f64]) -> HubResult {
        let mut work = std::mem::replace(
            &mut self.work,
            Work {
                x: Vec::new(),
                xd: Vec::new(),
                f: Vec::new(),
                y: Vec::new(),
            },
        );
        Self::inertial(p, v, &mut work.x, &mut work.xd);
        let (_, power) = self.elastic(
            &work.x,
            &work.xd,
            Sweep {
                force: &mut work.f,
                hessian: None,
                damping_matrix: None,
            },
        );
        work.y.copy_from_slice(&work.f);
        self.factor.solve_in_place(&mut work.y);
        let result = self.finish(p, v, hub, &work.y, acc);
        self.work = work;
        HubResult {
            damping_power: power,
            ..result
        }
    }

    /// The root-row algebra after y = M̄⁻¹F̄ (module docs).
    fn finish(&self, p: &[f64], v: &[f64], hub: Hub, y: &[f64], acc: &mut [f64]) -> HubResult {
        let (lam, q1, ld, qd) = (p[0], p[1], v[0], v[1]);
        let (s, c) = q1.sin_cos();
        let jr = self.hub_inertia;
        let (zx, zy) = (&self.zx, &self.zy);
        let omega = s * s * zx[0] - s * c * (zx[1] + zy[0]) + c * c * zy[1];
        let kappa = jr / (lam * lam);
        let tb = -s * y[0] + c * y[1];
        let coriolis = 2.0 * jr * ld * qd / (lam * lam);
        let (sv, coef, torque) = match hub {
            Hub::Torque(tau) => {
                let beta = tau / lam + coriolis;
                let sv = (tb + beta * omega) / (1.0 + kappa * omega);
                (sv, beta - kappa * sv, tau)
            }
            Hub::Acceleration(alpha) => {
                let sv = lam * alpha + 2.0 * ld * qd;
                let coef = (sv - tb) / omega;
                let beta = coef + kappa * sv;
                (sv, coef, lam * (beta - coriolis))
            }
        };
        for i in 2..acc.len() {
            acc[i] = y[i] + coef * (-s * zx[i] + c * zy[i]);
        }
        let a0 = [
            y[0] + coef * (-s * zx[0] + c * zy[0]),
            y[1] + coef * (-s * zx[1] + c * zy[1]),
        ];
        acc[1] = (sv - 2.0 * ld * qd) / lam;
        acc[0] = c * a0[0] + s * a0[1] + lam * qd * qd;
        HubResult {
            torque,
            joint_acceleration: acc[1],
            damping_power: 0.0,
        }
    }

    /// Kinetic energy ½ẊᵀM̄Ẋ + ½J_r q̇1², J.
    pub fn kinetic_energy(&self, p: &[f64], v: &[f64]) -> f64 {
        let n = self.dofs();
        let (mut x, mut xd) = (vec![0.0; n], vec![0.0; n]);
        Self::inertial(p, v, &mut x, &mut xd);
        0.5 * self.mass.bilinear(&xd, &xd) + 0.5 * self.hub_inertia * v[1] * v[1]
    }

    /// Strain energy ∫(½EAε² + ½EIK²), J.
    pub fn strain_energy(&self, p: &[f64]) -> f64 {
        let n = self.dofs();
        let (mut x, mut xd) = (vec![0.0; n], vec![0.0; n]);
        Self::inertial(p, &vec![0.0; n], &mut x, &mut xd);
        let mut f = vec![0.0; n];
        self.elastic(
            &x,
            &xd,
            Sweep {
                force: &mut f,
                hessian: None,
                damping_matrix: None,
            },
        )
        .0
    }

    /// Angular momentum about the joint (inertial z), kg m²/s: J_r q̇1 + ∫ρA r × ṙ +
    /// m_tip r_N × ṙ_N = J_r q̇1 + Σ_a X_a × (M̄Ẋ)_a (exact: r = Σ S_a X_a and M̄ = ∫ρA SᵀS).
    /// The momentum conjugate to the rotation of everything, conserved for a free hub.
    pub fn angular_momentum(&self, p: &[f64], v: &[f64]) -> f64 {
        let n = self.dofs();
        let (mut x, mut xd) = (vec![0.0; n], vec![0.0; n]);
        Self::inertial(p, v, &mut x, &mut xd);
        let mut m = vec![0.0; n];
        self.mass.mul_vec(&xd, &mut m);
        let mut l = self.hub_inertia * v[1];
        for k in 0..n / 2 {
            l += x[2 * k] * m[2 * k + 1] - x[2 * k + 1] * m[2 * k];
        }
        l
    }

    /// Tip position r_N (inertial), m.
    pub fn tip_position(&self, p: &[f64]) -> [f64; 2] {
        let n = self.dofs();
        [p[n - 4], p[n - 3]]
    }

    /// Tip velocity ṙ_N (inertial), m/s.
    pub fn tip_velocity(&self, v: &[f64]) -> [f64; 2] {
        let n = self.dofs();
        [v[n - 4], v[n - 3]]
    }

    /// Tip deflection in the hub frame, m: the component of r_N along e⊥(q1), normal to the
    /// hub's axis (the quantity the FE models call q6).
    pub fn tip_deflection(&self, p: &[f64]) -> f64 {
        let (s, c) = p[1].sin_cos();
        let r = self.tip_position(p);
        -s * r[0] + c * r[1]
    }

    /// Rate of [`Self::tip_deflection`], m/s.
    pub fn tip_deflection_rate(&self, p: &[f64], v: &[f64]) -> f64 {
        let (s, c) = p[1].sin_cos();
        let r = self.tip_position(p);
        let rd = self.tip_velocity(v);
        -s * rd[0] + c * rd[1] - v[1] * (c * r[0] + s * r[1])
    }

    /// Per-component absolute tolerances of the state y = (p, ṗ) for RADAU5's error and
    /// Newton norms ([`Radau5Options::atol_vec`](crate::integrate::Radau5Options)), from
    /// the user's `atol` (m for the positions, rad for q1, per second for the rates): the
    /// slopes r'_i and the root stretch λ (dimensionless) and their rates get atol/h, h the
    /// element length; q1, the positions and their rates keep atol.
    ///
    /// As for the FE models' nodal slopes (`state_tolerances` of `dynamics::simulate`): an
    /// error δ in a slope moves the axis by at most (4/27)·h·δ, so atol/h bounds the field
    /// by atol on every mesh. Here it also keeps the slope rates above the rounding floor of
    /// the Newton iteration (module docs, "Rounding floor of the Newton iteration"): with
    /// atol for every entry, RADAU5's Newton iteration stalls on fine meshes with the real
    /// EA (Kane's beam, N = 100: 42 125 steps for the first 0.05 s instead of 10).
    pub fn state_tolerances(&self, atol: f64) -> Vec<f64> {
        let n = self.dofs();
        let slope = atol / (self.length / self.elements as f64);
        (0..2 * n)
            .map(|i| {
                // Index within p or ṗ: λ at 0, r'_j at 4j and 4j + 1, q1 at 1, r_j at 4j − 2
                // and 4j − 1.
                let k = i % n;
                if k == 0 || (k >= 4 && k % 4 <= 1) {
                    slope
                } else {
                    atol
                }
            })
            .collect()
    }

    /// The tip's coordinate along the hub axis e(q1), m (the link length for a straight,
    /// unstretched link; less when it bends).
    pub fn tip_axial(&self, p: &[f64]) -> f64 {
        let (s, c) = p[1].sin_cos();
        let r = self.tip_position(p);
        c * r[0] + s * r[1]
    }

    /// The tip's inertial acceleration along e⊥(q1), m/s², from the accelerations p̈ — the
    /// transverse acceleration whose product with the tip mass is the tip shear.
    pub fn tip_transverse_acceleration(&self, p: &[f64], acc: &[f64]) -> f64 {
        let (s, c) = p[1].sin_cos();
        let n = self.dofs();
        -s * acc[n - 4] + c * acc[n - 3]
    }

    /// The velocity jump Δṗ = M(p)⁻¹ f of an impulse at configuration p: `hub_impulse`
    /// N m s on the hub and `impulses` N s on the inertial coordinates X (n entries, the
    /// layout of [`Self::inertial_coordinates`]: an impulse at node i on entries 4i − 2,
    /// 4i − 1). Lagrange's impulsive equations M(p)Δṗ = JᵀF_X + ι e_{q1}, M(p) = JᵀM̄J +
    /// J_r e_{q1}e_{q1}ᵀ, are the equations of motion of the module docs with the
    /// accelerations replaced by the velocity jump and every force but the impulses (and
    /// every velocity term) dropped: the same root algebra solves them, O(N). Checked
    /// against a dense solve with M(p) in the tests.
    ///
    /// # Errors
    /// [`CableError::Dimension`] if p or `impulses` does not have n entries.
    pub fn impulse_response(
        &self,
        p: &[f64],
        hub_impulse: f64,
        impulses: &[f64],
    ) -> Result<Vec<f64>, CableError> {
        let n = self.dofs();
        for len in [p.len(), impulses.len()] {
            if len != n {
                return Err(CableError::Dimension {
                    expected: n,
                    got: len,
                });
            }
        }
        let mut y = impulses.to_vec();
        self.factor.solve_in_place(&mut y);
        let mut dv = vec![0.0; n];
        self.finish(p, &vec![0.0; n], Hub::Torque(hub_impulse), &y, &mut dv);
        Ok(dv)
    }

    /// Brings the hub rate to `target` (rad/s) with an impulse on the hub at configuration
    /// p, changing ṗ in place (the stick reset of a Karnopp joint); returns the impulse,
    /// N m s: ι = (target − q̇1)/(M⁻¹)_{q1 q1}.
    ///
    /// # Errors
    /// [`CableError::Dimension`] if p or v does not have n entries.
    pub fn hub_velocity_reset(
        &self,
        p: &[f64],
        v: &mut [f64],
        target: f64,
    ) -> Result<f64, CableError> {
        let n = self.dofs();
        if v.len() != n {
            return Err(CableError::Dimension {
                expected: n,
                got: v.len(),
            });
        }
        let unit = self.impulse_response(p, 1.0, &vec![0.0; n])?;
        let impulse = (target - v[1]) / unit[1];
        for (vi, ui) in v.iter_mut().zip(&unit) {
            *vi += impulse * ui;
        }
        v[1] = target;
        Ok(impulse)
    }

    /// Root bending moment M(0) = EI K(0), N m (K the material curvature at x = 0; equals
    /// the FE models' EI w''(0) to first order).
    pub fn root_moment(&self, p: &[f64]) -> f64 {
        let x = self.inertial_coordinates(p);
        let h = self.length / self.elements as f64;
        let (d1, d2) = (element::shape_dx(h, 0.0), element::shape_dxx(h, 0.0));
        let q = Self::local(&x, 0);
        let mut u = [0.0; 2];
        let mut w = [0.0; 2];
        for a in 0..4 {
            for i in 0..2 {
                u[i] += d1[a] * q[a][i];
                w[i] += d2[a] * q[a][i];
            }
        }
        self.flexural_rigidity * bending_point(u, w).0
    }

    /// Axial strain at the root, λ − 1.
    pub fn root_strain(&self, p: &[f64]) -> f64 {
        p[0] - 1.0
    }

    /// The linearization of R(p, ṗ, p̈) = 0 at (p, ṗ) and accelerations `a`: M(p), K_p, C_v
    /// (module docs). O(N).
    pub fn tangent(&self, p: &[f64], v: &[f64], a: &[f64]) -> Tangent {
        let n = self.dofs();
        let kd = CABLE_HALF_BANDWIDTH;
        let (lam, q1, ld, qd) = (p[0], p[1], v[0], v[1]);
        let (al, aq) = (a[0], a[1]);
        let (s, c) = q1.sin_cos();
        let e = [c, s];
        let ep = [-s, c];
        let (mut x, mut xd) = (vec![0.0; n], vec![0.0; n]);
        Self::inertial(p, v, &mut x, &mut xd);
        let mut hess = SymBand::zeros(n, kd);
        let mut cbar = SymBand::zeros(n, kd);
        let mut f = vec![0.0; n];
        self.elastic(
            &x,
            &xd,
            Sweep {
                force: &mut f,
                hessian: Some(&mut hess),
                damping_matrix: Some(&mut cbar),
            },
        );
        // Ẍ and W = M̄Ẍ − F̄ (only its root entries are needed).
        let mut xdd = a.to_vec();
        let cc = [
            2.0 * ld * qd * ep[0] - lam * qd * qd * e[0],
            2.0 * ld * qd * ep[1] - lam * qd * qd * e[1],
        ];
        xdd[0] = al * e[0] + lam * aq * ep[0] + cc[0];
        xdd[1] = al * e[1] + lam * aq * ep[1] + cc[1];
        let w0: [f64; 2] = std::array::from_fn(|i| {
            (0..=kd.min(n - 1))
                .map(|j| self.mass.get(i, j) * xdd[j])
                .sum::<f64>()
                - f[i]
        });
        let b = [e, [lam * ep[0], lam * ep[1]]];
        let comb = |u: [f64; 2], v: [f64; 2], ka: f64, kb: f64| {
            [ka * u[0] + kb * v[0], ka * u[1] + kb * v[1]]
        };
        let d_acc = [
            comb(ep, e, aq, -qd * qd),
            comb(ep, e, al - lam * qd * qd, -(lam * aq + 2.0 * ld * qd)),
        ];
        let d_vel = [
            comb(ep, e, 2.0 * qd, 0.0),
            comb(ep, e, 2.0 * ld, -2.0 * lam * qd),
        ];
        let d_pos_rate = [comb(ep, e, qd, 0.0), comb(ep, e, ld, -lam * qd)];
        let mass = pull_back(n, &[(&self.mass, None)], b, Some(self.hub_inertia));
        let mut stiffness = pull_back(
            n,
            &[
                (&hess, None),
                (&self.mass, Some(d_acc)),
                (&cbar, Some(d_pos_rate)),
            ],
            b,
            None,
        );
        let t = ep[0] * w0[0] + ep[1] * w0[1];
        stiffness.add(0, 1, t);
        stiffness.add(1, 0, t);
        stiffness.add(1, 1, -lam * (e[0] * w0[0] + e[1] * w0[1]));
        let damping = pull_back(n, &[(&cbar, None), (&self.mass, Some(d_vel))], b, None);
        Tangent {
            mass,
            stiffness,
            damping,
        }
    }
}

/// P = Jᵀ(Σ_k A_k T_k) with T_k = J (None) or D_k (Some: columns λ, q1 only): the p-space
/// band of X-space symmetric bands; `b` the root block's columns; `hub` adds J_r at (1, 1).
#[allow(clippy::type_complexity)]
fn pull_back(
    n: usize,
    terms: &[(&SymBand, Option<[[f64; 2]; 2]>)],
    b: [[f64; 2]; 2],
    hub: Option<f64>,
) -> Band<f64> {
    let kd = CABLE_HALF_BANDWIDTH;
    let mut out = Band::<f64>::zeros(n, kd);
    // T(iX, j): column-transformed entry.
    let col = |ix: usize, j: usize| -> f64 {
        let mut s = 0.0;
        for (a, d) in terms {
            match d {
                None => {
                    if j >= 2 {
                        s += a.get(ix, j);
                    } else {
                        s += a.get(ix, 0) * b[j][0] + a.get(ix, 1) * b[j][1];
                    }
                }
                Some(d) => {
                    if j < 2 {
                        s += a.get(ix, 0) * d[j][0] + a.get(ix, 1) * d[j][1];
                    }
                }
            }
        }
        s
    };
    for i in 0..n {
        for j in out.cols(i) {
            let v = if i >= 2 {
                col(i, j)
            } else {
                b[i][0] * col(0, j) + b[i][1] * col(1, j)
            };
            out.set(i, j, v);
        }
    }
    if let Some(jr) = hub {
        out.add(1, 1, jr);
    }
    out
}

/// How the hub of a [`CableSystem`] moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CableDrive {
    /// Free joint under a constant torque, N m (0: a free hub).
    Torque(f64),
    /// Prescribed hub motion (its q̈1(t)); [`HubMotion::Free`] is a locked hub (q̈1 = 0).
    Prescribed(HubMotion),
}

impl CableDrive {
    fn hub(&self, t: f64) -> Hub {
        match self {
            CableDrive::Torque(tau) => Hub::Torque(*tau),
            CableDrive::Prescribed(m) => Hub::Acceleration(m.prescribed(t).map_or(0.0, |x| x.2)),
        }
    }

    fn prescribed(&self) -> bool {
        matches!(self, CableDrive::Prescribed(_))
    }
}

#[derive(Debug, Clone)]
struct Newton {
    tangent: Option<Tangent>,
    /// Column q1 of K_p and C_v before a prescribed hub removed it.
    k_col: Vec<f64>,
    c_col: Vec<f64>,
    real: Band<f64>,
    real_gamma: f64,
    complex: Band<Complex<f64>>,
    complex_gamma: Complex<f64>,
    rhs_r: Vec<f64>,
    tmp_r: Vec<f64>,
    rp_c: Vec<Complex<f64>>,
    rv_c: Vec<Complex<f64>>,
    rhs_c: Vec<Complex<f64>>,
    tmp_c: Vec<Complex<f64>>,
}

/// The cable as a first-order system y = (p, ṗ) (2n entries) for RADAU5, with the O(N)
/// Newton solves of the module docs.
#[derive(Debug, Clone)]
pub struct CableSystem {
    /// The equations.
    pub equations: CableEquations,
    /// The hub condition.
    pub drive: CableDrive,
    /// Torque of the last right-hand side, N m.
    pub last_torque: f64,
    newton: Newton,
}

impl CableSystem {
    /// Wraps the equations with a hub condition.
    pub fn new(equations: CableEquations, drive: CableDrive) -> Self {
        let n = equations.dofs();
        let kd = CABLE_HALF_BANDWIDTH;
        let zc = Complex::new(0.0, 0.0);
        Self {
            equations,
            drive,
            last_torque: 0.0,
            newton: Newton {
                tangent: None,
                k_col: vec![0.0; n],
                c_col: vec![0.0; n],
                real: Band::zeros(n, kd),
                real_gamma: 0.0,
                complex: Band::zeros(n, kd),
                complex_gamma: zc,
                rhs_r: vec![0.0; n],
                tmp_r: vec![0.0; n],
                rp_c: vec![zc; n],
                rv_c: vec![zc; n],
                rhs_c: vec![zc; n],
                tmp_c: vec![zc; n],
            },
        }
    }

    /// The p-space matrices of the last Jacobian (with the q1 row and column removed for a
    /// prescribed hub).
    pub fn tangent(&self) -> Option<&Tangent> {
        self.newton.tangent.as_ref()
    }

    /// Per-component absolute tolerances of the state y = (p, ṗ):
    /// [`CableEquations::state_tolerances`].
    pub fn state_tolerances(&self, atol: f64) -> Vec<f64> {
        self.equations.state_tolerances(atol)
    }

    fn build<T: Field>(t: &Tangent, gamma: T, prescribed: bool, out: &mut Band<T>) -> f64 {
        let mut scale = 0.0f64;
        for k in 0..out.a.len() {
            let g =
                gamma * gamma * t.mass.a[k] + gamma * t.damping.a[k] + T::from(t.stiffness.a[k]);
            out.a[k] = g;
            scale = scale.max(t.mass.a[k].abs().max(t.stiffness.a[k].abs()));
        }
        if prescribed {
            out.set(1, 1, T::from(1.0));
        }
        scale
    }

    /// G x_p = M r_v + (γM + C) r_p (− the q1 column terms), x_v = γ x_p − r_p.
    #[allow(clippy::too_many_arguments)]
    fn solve<T: Field>(
        t: &Tangent,
        lu: &Band<T>,
        gamma: T,
        prescribed: bool,
        k_col: &[f64],
        c_col: &[f64],
        rp: &mut [T],
        rv: &mut [T],
        rhs: &mut [T],
        tmp: &mut [T],
    ) {
        let n = rp.len();
        t.mass.mul(rv, rhs);
        t.mass.mul(rp, tmp);
        for i in 0..n {
            rhs[i] += gamma * tmp[i];
        }
        t.damping.mul(rp, tmp);
        for i in 0..n {
            rhs[i] += tmp[i];
        }
        if prescribed {
            let xv1 = rv[1] / gamma;
            let xp1 = (rp[1] + xv1) / gamma;
            for i in 0..n {
                rhs[i] -= xp1 * k_col[i] + xv1 * c_col[i];
            }
            rhs[1] = xp1;
        }
        lu.solve(rhs);
        for i in 0..n {
            rv[i] = gamma * rhs[i] - rp[i];
            rp[i] = rhs[i];
        }
    }
}

impl OdeSystem for CableSystem {
    fn dim(&self) -> usize {
        2 * self.equations.dofs()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let n = self.equations.dofs();
        let (p, v) = y.split_at(n);
        let (dp, dv) = dydt.split_at_mut(n);
        dp.copy_from_slice(v);
        let hub = self.drive.hub(t);
        self.last_torque = self.equations.accelerations(p, v, hub, dv).torque;
    }
}

impl StiffSystem for CableSystem {
    fn jacobian(&mut self, _t: f64, y: &[f64], fy: &[f64]) {
        let n = self.equations.dofs();
        let mut t = self.equations.tangent(&y[..n], &y[n..], &fy[n..]);
        let nw = &mut self.newton;
        for i in 0..n {
            nw.k_col[i] = t.stiffness.get(i, 1);
            nw.c_col[i] = t.damping.get(i, 1);
        }
        if self.drive.prescribed() {
            for m in [&mut t.mass, &mut t.stiffness, &mut t.damping] {
                for j in m.cols(1) {
                    m.set(1, j, 0.0);
                    m.set(j, 1, 0.0);
                }
            }
            nw.k_col[1] = 0.0;
            nw.c_col[1] = 0.0;
        }
        nw.tangent = Some(t);
    }

    fn factor_real(&mut self, fac: f64) -> Result<(), SingularMatrix> {
        let prescribed = self.drive.prescribed();
        let nw = &mut self.newton;
        let t = nw.tangent.as_ref().ok_or(SingularMatrix)?;
        let scale = Self::build(t, fac, prescribed, &mut nw.real);
        nw.real_gamma = fac;
        nw.real.factor(scale * fac.abs().max(1.0))
    }

    fn factor_complex(&mut self, alpha: f64, beta: f64) -> Result<(), SingularMatrix> {
        let prescribed = self.drive.prescribed();
        let nw = &mut self.newton;
        let t = nw.tangent.as_ref().ok_or(SingularMatrix)?;
        let gamma = Complex::new(alpha, beta);
        let scale = Self::build(t, gamma, prescribed, &mut nw.complex);
        nw.complex_gamma = gamma;
        nw.complex.factor(scale * gamma.norm().max(1.0))
    }

    fn solve_real(&mut self, b: &mut [f64]) {
        let prescribed = self.drive.prescribed();
        let nw = &mut self.newton;
        let Some(t) = nw.tangent.as_ref() else { return };
        let n = b.len() / 2;
        let (rp, rv) = b.split_at_mut(n);
        Self::solve(
            t,
            &nw.real,
            nw.real_gamma,
            prescribed,
            &nw.k_col,
            &nw.c_col,
            rp,
            rv,
            &mut nw.rhs_r,
            &mut nw.tmp_r,
        );
    }

    fn solve_complex(&mut self, re: &mut [f64], im: &mut [f64]) {
        let prescribed = self.drive.prescribed();
        let nw = &mut self.newton;
        let Some(t) = nw.tangent.as_ref() else { return };
        let n = re.len() / 2;
        for i in 0..n {
            nw.rp_c[i] = Complex::new(re[i], im[i]);
            nw.rv_c[i] = Complex::new(re[n + i], im[n + i]);
        }
        Self::solve(
            t,
            &nw.complex,
            nw.complex_gamma,
            prescribed,
            &nw.k_col,
            &nw.c_col,
            &mut nw.rp_c,
            &mut nw.rv_c,
            &mut nw.rhs_c,
            &mut nw.tmp_c,
        );
        for i in 0..n {
            re[i] = nw.rp_c[i].re;
            im[i] = nw.rp_c[i].im;
            re[n + i] = nw.rv_c[i].re;
            im[n + i] = nw.rv_c[i].im;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::equations::{ArmEquations, Model};
    use nalgebra::{DMatrix, DVector};

    fn arm() -> Arm {
        Arm::paper()
    }

    /// A curved, stretched, moving state (deterministic pseudo-random).
    fn deformed(eq: &CableEquations) -> (Vec<f64>, Vec<f64>) {
        let n = eq.dofs();
        let mut p = eq.straight(0.4);
        let mut v = vec![0.0; n];
        p[0] = 1.003;
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for i in 2..n {
            let scale = if (i / 2) % 2 == 1 { 0.02 } else { 0.1 };
            p[i] += scale * rnd();
        }
        for vi in v.iter_mut() {
            *vi = rnd();
        }
        v[0] = 0.01;
        v[1] = 2.0;
        (p, v)
    }

    fn tol(scale: f64) -> f64 {
        1e-6 * scale
    }

    #[test]
    fn linearisation_matches_the_linear_fe_model() {
        // At the straight state at rest: M and K_p restricted to the transverse coordinates
        // (q1, y-components) are linear's M₀ and K; their coupling to λ and the x-components
        // vanishes. Entries are sums of a few products of O(1) terms: 64·eps relative.
        let a = arm();
        let n_el = 6;
        let eq = CableEquations::new(&a, 1.05, n_el, CableOptions::default()).unwrap();
        let lin = ArmEquations::new(&a, 1.05, n_el, Model::Linear, None).unwrap();
        let n = eq.dofs();
        let p = eq.straight(0.0);
        let t = eq.tangent(&p, &vec![0.0; n], &vec![0.0; n]);
        // p index of FE index k: 0 → 1 (q1), 2j−1 (w_j) → 4j − 1, 2j (w'_j) → 4j + 1.
        let map = |k: usize| if k == 0 { 1 } else { 2 * k + 1 };
        let transverse: Vec<usize> = (0..lin.dofs()).map(map).collect();
        // Rounding of ε at the straight state (a few eps) times EA/h enters K as a prestress.
        let mscale = t.mass.to_dense().abs().max();
        let h = a.length / n_el as f64;
        let kscale = (0..lin.dofs())
            .map(|i| lin.stiffness().get(i, i).abs())
            .fold(0.0, f64::max)
            + eq.axial_rigidity() / h;
        for i in 0..lin.dofs() {
            for j in 0..lin.dofs() {
                let (pi, pj) = (map(i), map(j));
                let dm = (t.mass.get(pi, pj) - lin.base_mass().get(i, j)).abs();
                let dk = (t.stiffness.get(pi, pj) - lin.stiffness().get(i, j)).abs();
                assert!(
                    dm <= 64.0 * f64::EPSILON * mscale,
                    "M({i},{j}) off by {dm:e}"
                );
                assert!(
                    dk <= 64.0 * f64::EPSILON * kscale,
                    "K({i},{j}) off by {dk:e}"
                );
            }
        }
        for i in 0..n {
            if transverse.contains(&i) {
                continue;
            }
            for &j in &transverse {
                assert!(t.mass.get(i, j).abs() <= 64.0 * f64::EPSILON * mscale);
                assert!(t.stiffness.get(i, j).abs() <= 64.0 * f64::EPSILON * kscale);
            }
        }
    }

    #[test]
    fn elastic_hessian_matches_central_differences() {
        // EA chosen so that axial (EA/h) and bending (EI/h³) entries are of one size.
        let opts = CableOptions {
            axial_rigidity: Some(2e3),
            damping: None,
        };
        let eq = CableEquations::new(&arm(), 0.3, 3, opts).unwrap();
        let n = eq.dofs();
        let (p, _) = deformed(&eq);
        let x = eq.inertial_coordinates(&p);
        let xd = vec![0.0; n];
        let mut hess = SymBand::zeros(n, CABLE_HALF_BANDWIDTH);
        let mut f = vec![0.0; n];
        let energy = eq
            .elastic(
                &x,
                &xd,
                Sweep {
                    force: &mut f,
                    hessian: Some(&mut hess),
                    damping_matrix: None,
                },
            )
            .0;
        let force_at = |x: &[f64]| {
            let mut f = vec![0.0; n];
            let e = eq
                .elastic(
                    x,
                    &xd,
                    Sweep {
                        force: &mut f,
                        hessian: None,
                        damping_matrix: None,
                    },
                )
                .0;
            (e, f)
        };
        let hscale = (0..n).map(|i| hess.get(i, i).abs()).fold(0.0, f64::max);
        let fscale = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for j in 0..n {
            let d = 1e-6;
            let mut xp = x.clone();
            xp[j] += d;
            let (ep, fp) = force_at(&xp);
            xp[j] -= 2.0 * d;
            let (em, fm) = force_at(&xp);
            // Gradient: −F̄ = ∂V/∂X.
            let g = (ep - em) / (2.0 * d);
            assert!(
                (g + f[j]).abs() <= tol(fscale + energy),
                "grad {j}: {g} vs {}",
                -f[j]
            );
            for i in 0..n {
                let fd = -(fp[i] - fm[i]) / (2.0 * d);
                assert!(
                    (fd - hess.get(i, j)).abs() <= tol(hscale),
                    "H({i},{j}) {} vs fd {fd}",
                    hess.get(i, j)
                );
            }
        }
    }

    /// ∂a/∂(p, ṗ) by central differences of the accelerations against −M⁻¹K_p, −M⁻¹C_v.
    fn check_tangent(drive: CableDrive, damping: Option<Damping>) {
        let opts = CableOptions {
            axial_rigidity: Some(2e4),
            damping,
        };
        let mut eq = CableEquations::new(&arm(), 0.3, 3, opts).unwrap();
        let n = eq.dofs();
        let (p, v) = deformed(&eq);
        let hub = drive.hub(0.3);
        let mut a = vec![0.0; n];
        eq.accelerations(&p, &v, hub, &mut a);
        let t = eq.tangent(&p, &v, &a);
        let m = t.mass.to_dense();
        let mut k = t.stiffness.to_dense();
        let mut c = t.damping.to_dense();
        let prescribed = drive.prescribed();
        let mut fd_p = DMatrix::zeros(n, n);
        let mut fd_v = DMatrix::zeros(n, n);
        for j in 0..n {
            for (which, fd) in [(0, &mut fd_p), (1, &mut fd_v)] {
                let d = 1e-6 * (1.0 + if which == 0 { p[j].abs() } else { v[j].abs() });
                let (mut pp, mut vv) = (p.clone(), v.clone());
                let target = if which == 0 { &mut pp } else { &mut vv };
                target[j] += d;
                let mut ap = vec![0.0; n];
                eq.accelerations(&pp, &vv, hub, &mut ap);
                let target = if which == 0 { &mut pp } else { &mut vv };
                target[j] -= 2.0 * d;
                let mut am = vec![0.0; n];
                eq.accelerations(&pp, &vv, hub, &mut am);
                for i in 0..n {
                    fd[(i, j)] = (ap[i] - am[i]) / (2.0 * d);
                }
            }
        }
        // Residual rows: M ∂a/∂p + K_p = 0 (rows other than q1 when prescribed; there the
        // q1 row of ∂a is zero).
        let mut rk = &m * &fd_p + &k;
        let mut rc = &m * &fd_v + &c;
        if prescribed {
            for j in 0..n {
                assert!(fd_p[(1, j)].abs() < 1e-6 && fd_v[(1, j)].abs() < 1e-6);
                rk[(1, j)] = 0.0;
                rc[(1, j)] = 0.0;
                k[(1, j)] = 0.0;
                c[(1, j)] = 0.0;
            }
        }
        let ks = k.abs().max();
        let cs = c.abs().max().max(m.abs().max());
        if damping.is_none() {
            assert!(
                rk.abs().max() <= 1e-5 * ks,
                "K_p residual {:e} of {ks:e}",
                rk.abs().max()
            );
        }
        assert!(
            rc.abs().max() <= 1e-5 * cs,
            "C_v residual {:e} of {cs:e}",
            rc.abs().max()
        );
    }

    #[test]
    fn tangent_matches_central_differences_free_hub() {
        check_tangent(CableDrive::Torque(0.7), None);
    }

    #[test]
    fn tangent_matches_central_differences_prescribed_hub() {
        check_tangent(
            CableDrive::Prescribed(HubMotion::SpinUp {
                spin_rate: 6.0,
                spin_up_time: 1.0,
            }),
            None,
        );
    }

    #[test]
    fn damping_tangent_matches_central_differences() {
        let d = Some(Damping {
            mass_coefficient: 0.0,
            stiffness_coefficient: 1e-3,
        });
        check_tangent(CableDrive::Torque(0.0), d);
    }

    #[test]
    fn prescribed_and_free_hub_agree_on_the_torque() {
        // The torque a prescribed q̈1 needs, applied to a free hub, gives that q̈1 back.
        let mut eq = CableEquations::new(&arm(), 0.3, 4, CableOptions::default()).unwrap();
        let n = eq.dofs();
        let (p, v) = deformed(&eq);
        let mut a1 = vec![0.0; n];
        let r = eq.accelerations(&p, &v, Hub::Acceleration(3.0), &mut a1);
        assert!((a1[1] - 3.0).abs() < 1e-12);
        let mut a2 = vec![0.0; n];
        eq.accelerations(&p, &v, Hub::Torque(r.torque), &mut a2);
        let scale = a1.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for i in 0..n {
            assert!(
                (a1[i] - a2[i]).abs() <= 1e-9 * scale,
                "{i}: {} vs {}",
                a1[i],
                a2[i]
            );
        }
    }

    /// The O(N) Newton solves against a dense LU of γI − J, J = [[0, I], [−M⁻¹K, −M⁻¹C]].
    /// The first-order Jacobian J = [[0, I], [−M⁻¹K, −M⁻¹C]] of a tangent, dense; with a
    /// prescribed hub the q1 row of the accelerations is zero (M's q1 row and column the
    /// identity's, K's and C's q1 row zero).
    fn dense_jacobian(t: &Tangent, prescribed: bool) -> DMatrix<f64> {
        let mut mm = t.mass.to_dense();
        let n = mm.nrows();
        let mut kk = t.stiffness.to_dense();
        let mut cc = t.damping.to_dense();
        if prescribed {
            for j in 0..n {
                mm[(1, j)] = if j == 1 { 1.0 } else { 0.0 };
                mm[(j, 1)] = if j == 1 { 1.0 } else { 0.0 };
                kk[(1, j)] = 0.0;
                cc[(1, j)] = 0.0;
            }
        }
        let mk = -mm.clone().lu().solve(&kk).unwrap();
        let mc = -mm.lu().solve(&cc).unwrap();
        let mut jac = DMatrix::<f64>::zeros(2 * n, 2 * n);
        for i in 0..n {
            jac[(i, n + i)] = 1.0;
            for j in 0..n {
                jac[(n + i, j)] = mk[(i, j)];
                jac[(n + i, n + j)] = mc[(i, j)];
            }
        }
        jac
    }

    fn check_newton(drive: CableDrive) {
        let opts = CableOptions {
            axial_rigidity: Some(2e4),
            damping: Some(Damping {
                mass_coefficient: 0.0,
                stiffness_coefficient: 1e-3,
            }),
        };
        let eq = CableEquations::new(&arm(), 0.3, 3, opts).unwrap();
        let n = eq.dofs();
        let (p, v) = deformed(&eq);
        let mut sys = CableSystem::new(eq, drive);
        let mut y = p.clone();
        y.extend_from_slice(&v);
        let mut fy = vec![0.0; 2 * n];
        sys.rhs(0.3, &y, &mut fy);
        sys.jacobian(0.3, &y, &fy);
        let t = sys.equations.tangent(&p, &v, &fy[n..]);
        let jac = dense_jacobian(&t, drive.prescribed());
        let b: Vec<f64> = (0..2 * n)
            .map(|i| ((i * 7 + 3) % 11) as f64 - 5.0)
            .collect();
        let gamma = 37.0;
        sys.factor_real(gamma).unwrap();
        let mut x = b.clone();
        sys.solve_real(&mut x);
        let e1 = DMatrix::<f64>::identity(2 * n, 2 * n) * gamma - &jac;
        let xd = e1.lu().solve(&DVector::from_vec(b.clone())).unwrap();
        let scale = xd.abs().max();
        for i in 0..2 * n {
            assert!(
                (x[i] - xd[i]).abs() <= 1e-9 * scale,
                "real {i}: {} vs {}",
                x[i],
                xd[i]
            );
        }
        let (al, be) = (30.0, 25.0);
        sys.factor_complex(al, be).unwrap();
        let mut re = b.clone();
        let mut im: Vec<f64> = b.iter().map(|x| 0.5 * x).collect();
        let bc = DVector::from_fn(2 * n, |i, _| Complex::new(re[i], im[i]));
        sys.solve_complex(&mut re, &mut im);
        let e2 = DMatrix::from_fn(2 * n, 2 * n, |i, j| {
            let d = if i == j {
                Complex::new(al, be)
            } else {
                Complex::new(0.0, 0.0)
            };
            d - Complex::new(jac[(i, j)], 0.0)
        });
        let xc = e2.lu().solve(&bc).unwrap();
        let scale = xc.iter().fold(0.0f64, |m, z| m.max(z.norm()));
        for i in 0..2 * n {
            let dz = (Complex::new(re[i], im[i]) - xc[i]).norm();
            assert!(dz <= 1e-9 * scale, "complex {i}: {dz:e}");
        }
    }

    #[test]
    fn newton_solves_match_a_dense_lu_free_hub() {
        check_newton(CableDrive::Torque(0.2));
    }

    #[test]
    fn newton_solves_match_a_dense_lu_prescribed_hub() {
        check_newton(CableDrive::Prescribed(HubMotion::SpinUp {
            spin_rate: 6.0,
            spin_up_time: 1.0,
        }));
    }

    #[test]
    fn linear_state_map_is_exact_at_the_straight_configuration() {
        // A rigid rotation at rate Ω: every point moves at Ω k × r; kinetic energy and
        // angular momentum equal the rigid arm's (J_r + J_l + m l²) values.
        let a = arm();
        let eq = CableEquations::new(&a, 0.55, 5, CableOptions::default()).unwrap();
        let nfe = 11;
        let mut q = vec![0.0; nfe];
        q[0] = 0.7;
        let mut v = vec![0.0; nfe];
        v[0] = 1.3;
        let (p, pv) = eq.state_from_linear(&q, &v).unwrap();
        let j = a.rigid_inertia();
        let ke = eq.kinetic_energy(&p, &pv);
        let l = eq.angular_momentum(&p, &pv);
        assert!((ke - 0.5 * j * 1.3 * 1.3).abs() < 1e-13 * ke);
        assert!((l - j * 1.3).abs() < 1e-13 * l);
        assert!(eq.tip_deflection(&p).abs() < 1e-15);
        assert!(eq.strain_energy(&p).abs() < 1e-20);
        assert!(eq.root_moment(&p).abs() < 1e-12);
    }

    #[test]
    fn impulse_response_solves_the_generalized_mass_matrix() {
        // M(p) Δṗ = JᵀF_X + ι e_{q1} with the dense M(p) of the tangent, at a curved,
        // stretched, moving configuration; then the stick reset brings q̇1 to its target and
        // changes the kinetic energy by ι (q̇1⁺ + q̇1⁻)/2 (an impulse on one coordinate).
        let eq = CableEquations::new(&arm(), 0.55, 4, CableOptions::default()).unwrap();
        let n = eq.dofs();
        let (p, v) = deformed(&eq);
        let mut f = vec![0.0; n];
        for (i, fi) in f.iter_mut().enumerate() {
            *fi = ((i as f64) * 0.37).sin();
        }
        let hub = 0.8;
        let dv = eq.impulse_response(&p, hub, &f).unwrap();
        let m = eq.tangent(&p, &v, &vec![0.0; n]).mass();
        let lhs = &m * DVector::from_column_slice(&dv);
        let (lam, q1) = (p[0], p[1]);
        let (s, c) = q1.sin_cos();
        let mut rhs = DVector::from_column_slice(&f);
        rhs[0] = c * f[0] + s * f[1];
        rhs[1] = lam * (-s * f[0] + c * f[1]) + hub;
        let scale = rhs.amax();
        assert!((lhs - &rhs).amax() < 1e-12 * scale, "M Δṗ ≠ f");

        let mut w = v.clone();
        let e0 = eq.kinetic_energy(&p, &w);
        let (before, target) = (w[1], 0.25);
        let iota = eq.hub_velocity_reset(&p, &mut w, target).unwrap();
        assert!((w[1] - target).abs() <= f64::EPSILON * target);
        let de = eq.kinetic_energy(&p, &w) - e0;
        let expected = iota * 0.5 * (target + before);
        assert!(
            (de - expected).abs() < 1e-12 * e0.abs().max(1.0),
            "{de} vs {expected}"
        );
    }
    /// Kane's beam (`scenarios/kane-spin-up.toml`): 10 m, ρA = 1.2 kg/m, EI = 1.4e4 N m²,
    /// the default EA = 1.08e8 N.
    fn kane_arm() -> Arm {
        Arm {
            length: 10.0,
            linear_density: 1.2,
            youngs_modulus: 7.0e10,
            area_moment: 2.0e-7,
            area: None,
            hub_inertia: 1.0,
            tip_mass: 0.0,
        }
    }

    fn kane_drive() -> CableDrive {
        CableDrive::Prescribed(HubMotion::SpinUp {
            spin_rate: 6.0,
            spin_up_time: 15.0,
        })
    }

    fn kane_run(elements: usize, t_end: f64, per_component: bool) -> crate::integrate::Stats {
        use crate::integrate::{Radau5Options, solve_radau5};
        let eq = CableEquations::new(&kane_arm(), 0.0, elements, CableOptions::default()).unwrap();
        let n = eq.dofs();
        let mut y0 = eq.straight(0.0);
        y0.extend(vec![0.0; n]);
        let mut sys = CableSystem::new(eq, kane_drive());
        let atol = 1e-10;
        let opts = Radau5Options {
            max_steps: 100_000,
            atol_vec: per_component.then(|| sys.state_tolerances(atol)),
            ..Radau5Options::new(1e-8, atol)
        };
        solve_radau5(opts, &mut sys, 0.0, &y0, t_end).unwrap().1
    }

    #[test]
    fn stiff_axial_mode_does_not_stall_radau5() {
        // Kane's beam, real EA, N = 50, the first 4 ms: with the per-component tolerances
        // 7 steps; with atol for every entry the Newton iteration stalls on its rounding
        // floor in the slope rates (431 steps; module docs).
        let st = kane_run(50, 0.004, true);
        assert!(st.accepted <= 30, "{st:?}");
        assert!(st.steps <= st.accepted + 5, "Newton failures: {st:?}");
        // The layout: λ and the slopes (and their rates) get atol/h, q1 and the positions atol.
        let eq = CableEquations::new(&kane_arm(), 0.0, 2, CableOptions::default()).unwrap();
        let tol = CableSystem::new(eq, kane_drive()).state_tolerances(1.0);
        let slope = 2.0 / 10.0;
        let want = [slope, 1.0, 1.0, 1.0, slope, slope, 1.0, 1.0, slope, slope];
        assert_eq!(tol.len(), 20);
        for (i, t) in tol.iter().enumerate() {
            assert!((t - want[i % 10]).abs() <= 1e-15, "{i}: {t}");
        }
    }

    /// The measurements of the module docs' "Rounding floor of the Newton iteration": at the
    /// state of Kane's spin-up at 2 ms, (1) the banded LU without pivoting against a dense
    /// LU with full pivoting of γI − J, (2) the Newton increment that rounding of the stage
    /// state alone produces, E⁻¹ (f(ỹ) − f(y)) with ỹ = y rounded anew, in RADAU5's norm
    /// (rtol 1e-8, atol 1e-10) against FNEWT, with atol and with the per-component
    /// tolerances, for step sizes h from 1e-3 to 1e-7 s.
    #[test]
    #[ignore = "measurement"]
    fn rounding_floor_of_the_newton_iteration() {
        use crate::integrate::radau5::{ALPH, BETA, U1};
        use crate::integrate::{Radau5Options, solve_radau5};
        let rtol: f64 = 1e-8;
        let atol = 1e-10;
        let rt = 0.1 * rtol.powf(2.0 / 3.0);
        let fnewt = rt.sqrt().min(0.03);
        for (ne, eaf) in [
            (30usize, 1.0),
            (50, 1.0),
            (100, 1.0),
            (100, 0.1),
            (200, 1.0),
        ] {
            let ea = default_axial_rigidity(&kane_arm()) * eaf;
            let opts = CableOptions {
                axial_rigidity: Some(ea),
                damping: None,
            };
            let eq = CableEquations::new(&kane_arm(), 0.0, ne, opts).unwrap();
            let n = eq.dofs();
            let mut sys = CableSystem::new(eq.clone(), kane_drive());
            let av = sys.state_tolerances(atol);
            let mut y0 = eq.straight(0.0);
            y0.extend(vec![0.0; n]);
            let ropts = Radau5Options {
                max_steps: 100_000,
                atol_vec: Some(av.clone()),
                ..Radau5Options::new(rtol, atol)
            };
            let t = 0.002;
            let (y, _) = solve_radau5(ropts, &mut sys, 0.0, &y0, t).unwrap();
            let mut fy = vec![0.0; 2 * n];
            sys.rhs(t, &y, &mut fy);
            sys.jacobian(t, &y, &fy);
            // RADAU5's scale sc_i = atol'_i + rtol' |y_i|, atol' = rtol' atol_i / rtol.
            let sc_u: Vec<f64> = y.iter().map(|v| rt * atol / rtol + rt * v.abs()).collect();
            let sc_s: Vec<f64> = y
                .iter()
                .zip(&av)
                .map(|(v, a)| rt * a / rtol + rt * v.abs())
                .collect();
            let norm = |v: &[f64], sc: &[f64]| {
                v.iter().zip(sc).map(|(a, s)| (a / s).powi(2)).sum::<f64>() / v.len() as f64
            };
            // (1) The banded LU against a dense one with full pivoting, at h = 1e-5.
            let h = 1e-5;
            let gamma = U1 / h;
            // J = [[0, I], [−M⁻¹K, −M⁻¹C]], the q1 row prescribed (as in `check_newton`).
            let tg = sys.equations.tangent(&y[..n], &y[n..], &fy[n..]);
            let jac = dense_jacobian(&tg, true);
            let e1 = DMatrix::<f64>::identity(2 * n, 2 * n) * gamma - &jac;
            let b: Vec<f64> = (0..2 * n)
                .map(|i| sc_u[i] * (((i * 7 + 3) % 11) as f64 - 5.0))
                .collect();
            sys.factor_real(gamma).unwrap();
            let mut x = b.clone();
            sys.solve_real(&mut x);
            let xf = e1
                .full_piv_lu()
                .solve(&DVector::from_vec(b.clone()))
                .unwrap();
            let dx: Vec<f64> = (0..2 * n).map(|i| x[i] - xf[i]).collect();
            let xs: Vec<f64> = xf.iter().copied().collect();
            eprintln!(
                "N = {ne}, EA = {ea:.3e}: banded LU vs full pivoting, h = 1e-5: {:.1e} of the \
                 solution (RADAU5 norm)",
                (norm(&dx, &sc_u) / norm(&xs, &sc_u)).sqrt()
            );
            // (2) The rounding floor.
            let samples: Vec<Vec<f64>> = (0..4)
                .map(|k| {
                    let mut yr = y.clone();
                    for (i, v) in yr.iter_mut().enumerate().take(n).skip(2) {
                        let d = 1e-9 * (1.0 + ((i * 13 + 5 * k) % 7) as f64);
                        *v = (*v + d) - d;
                    }
                    let mut fr = vec![0.0; 2 * n];
                    sys.rhs(t, &yr, &mut fr);
                    (0..2 * n).map(|i| fr[i] - fy[i]).collect()
                })
                .collect();
            let mut line = format!("   floor (atol / per-component), FNEWT {fnewt:.1e}:");
            for h in [1e-3, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7] {
                sys.factor_real(U1 / h).unwrap();
                sys.factor_complex(ALPH / h, BETA / h).unwrap();
                let (mut nu, mut ns) = (0.0f64, 0.0f64);
                for df in &samples {
                    let mut x = df.clone();
                    sys.solve_real(&mut x);
                    let mut re = df.clone();
                    let mut im = vec![0.0; 2 * n];
                    sys.solve_complex(&mut re, &mut im);
                    let u = (norm(&x, &sc_u) + norm(&re, &sc_u) + norm(&im, &sc_u)) / 3.0;
                    let s = (norm(&x, &sc_s) + norm(&re, &sc_s) + norm(&im, &sc_s)) / 3.0;
                    nu = nu.max(u.sqrt());
                    ns = ns.max(s.sqrt());
                }
                line += &format!(" {h:.0e}: {nu:.1e}/{ns:.1e}");
            }
            eprintln!("{line}");
        }
    }
}
