//! Exact (continuous) natural frequencies and mode shapes of the non-rotating arm.
//!
//! # Model
//!
//! A uniform Euler–Bernoulli beam of length `l`, linear density `ρA` and flexural rigidity
//! `EI`, clamped to a rigid hub of inertia `J_r` that turns on a revolute joint, with a point
//! tip mass `m_tip` (no rotary inertia) at `x = l`. `W(x, t)` is the *absolute* transverse
//! displacement (small motion about the undeformed line), so the hub angle is
//! `θ(t) = W'(0, t)` — the beam is clamped to the hub.
//!
//! ```text
//! T = ½ J_r θ̇² + ½ ∫₀ˡ ρA Ẇ² dx + ½ m_tip Ẇ(l)²,      θ = W'(0)
//! V = ½ ∫₀ˡ EI W''² dx
//! ```
//!
//! Hamilton's principle `δ∫(T − V) dt = 0`, after integrating `∫EI W'' δW''` by parts twice,
//!
//! ```text
//! δ∫(T−V)dt = ∫dt { −∫ρA Ẅ δW dx − m_tip Ẅ(l) δW(l) − J_r Ẅ'(0) δW'(0)
//!                   − [EI W'' δW']₀ˡ + [EI W''' δW]₀ˡ − ∫EI W'''' δW dx } = 0,
//! ```
//!
//! gives the field equation `ρA Ẅ + EI W'''' = 0` and, collecting the boundary variations
//! (`δW(0) = 0` always),
//!
//! ```text
//! x = 0:  W(0) = 0
//!         Locked (joint held):  W'(0) = 0
//!         Free (joint free):    J_r θ̈ = EI W''(0)          [coefficient of δW'(0)]
//! x = l:  EI W''(l) = 0                                      [coefficient of δW'(l)]
//!         EI W'''(l) = m_tip Ẅ(l)                            [coefficient of δW(l)]
//! ```
//!
//! The moment the beam exerts on the hub is `+EI W''(0)`. For harmonic motion
//! `W(x, t) = W(x) cos ωt`, with `β⁴ = ρA ω² / EI`:
//!
//! ```text
//! W'''' = β⁴ W,   W = A cos βx + B sin βx + C cosh βx + D sinh βx
//! Free hub:  EI W''(0) = −J_r ω² W'(0)
//! Tip:       EI W'''(l) = −m_tip ω² W(l)
//! ```
//!
//! The signs are checked by energy: multiplying `EI W'''' = ρA ω² W` by `W` and integrating by
//! parts twice with these conditions gives the Rayleigh quotient
//! `∫EI W''² = ω² (∫ρA W² + m_tip W(l)² + J_r W'(0)²)`, whose right side is the kinetic energy
//! (positive inertia of hub and tip). The same computation with two modes gives the
//! orthogonality relation `(ω_i² − ω_j²) ⟨W_i, W_j⟩ = 0` for the mass inner product
//!
//! ```text
//! ⟨U, W⟩ = ∫₀ˡ ρA U W dx + m_tip U(l) W(l) + J_r U'(0) W'(0)     (J_r term: free joint only)
//! ```
//!
//! which [`ModeShape::mass_inner_product`] evaluates. A wrong hub sign would make the modes
//! orthogonal with `−J_r` instead, and would raise the free-joint frequencies above those of the
//! pinned beam instead of lowering them; both are tested.
//!
//! # Frequency equations
//!
//! With `ξ = x/l`, `b = βl`, tip mass ratio `μ = m_tip/(ρA l)` and hub inertia ratio
//! `η = J_r/(ρA l³)`, the conditions read `W''(0) + η b³ W'(0) = 0` and
//! `W'''(1) + μ b W(1) = 0` (derivatives in `ξ` divided by `b^k`). The 4×4 determinants in
//! the basis `cos, sin, cosh, sinh`, halved, are (derived symbolically and checked against the
//! numerical 4×4 determinant in the unit tests)
//!
//! ```text
//! Locked:  Δ_L(b) = 1 + cos b cosh b + μ b (cos b sinh b − sin b cosh b)
//! Free:    Δ_F(b) = sin b cosh b − cos b sinh b + 2 μ b sin b sinh b + η b³ Δ_L(b)
//! ```
//!
//! `μ = 0` gives the cantilever `1 + cos b cosh b = 0`; `η → ∞` gives `Δ_F/(η b³) → Δ_L`
//! (joint held); `η = 0` gives the pinned beam with a tip mass, and `η = μ = 0` the pinned–free
//! `tan b = tanh b` (first nonzero root 3.926602312…).
//!
//! Both grow like `cosh b`; they are evaluated in the scaled forms (positive factors, so the
//! roots and signs are unchanged)
//!
//! ```text
//! F_L(b) = Δ_L / (cosh b (1 + μ b))
//!        = [sech b + cos b + μ b (cos b tanh b − sin b)] / (1 + μ b)
//! F_F(b) = Δ_F (1 + b³) / (b³ cosh b (1 + η b³)(1 + μ b))
//!        = (1 + b³) [s₃(b) + 2 μ s₂(b) + η F_L(b)(1 + μ b)] / ((1 + η b³)(1 + μ b))
//! s₃ = (sin b cosh b − cos b sinh b)/(b³ cosh b) = Σ (−1)ᵏ 4ᵏ⁺¹ b⁴ᵏ/(4k+3)! / cosh b
//! s₂ = sin b sinh b / (b² cosh b)                = Σ (−1)ᵏ 2²ᵏ⁺¹ b⁴ᵏ/(4k+2)! / cosh b
//! ```
//!
//! which stay of order one for `b` up to thousands (no overflow, no cancellation between
//! hyperbolic terms; the series are used for `b < 1`). The division by `b³` removes the
//! trivial root `b = 0` of the free joint: `F_F(0) = 2/3 + 2μ + 2η > 0`.
//!
//! # The rigid mode
//!
//! With the joint free, `ω = 0` has the solution `W = θ x` (no curvature, no shear, no hub
//! moment). It is not in the list returned by [`natural_frequencies`]; [`mode_shape`] at
//! `0 Hz` with [`Root::Free`] returns it (`W = x/l`). A flexible mode is orthogonal to it:
//! `⟨x, W⟩ = ∫ρA x W + m_tip l W(l) + J_r W'(0) = 0` is the conservation of angular momentum.
//!
//! # Root finding
//!
//! The roots are scanned on a grid of `Δb = 0.05` from `b = 0` and each sign change is polished
//! by Brent's method to a few ulps. Adding a tip mass lowers every eigenvalue and a point mass
//! is a rank-one change, so the `n`-th locked root lies between the `(n−1)`-th clamped–pinned
//! and the `n`-th cantilever root: consecutive locked roots are at least ≈ 2 apart in `b`
//! (≈ 3π/4 asymptotically). The `n`-th free-joint root lies between the `n`-th locked root and
//! the `n`-th root with `J_r = 0` (tested); a unit test sweeps `μ, η` over eight decades and
//! finds consecutive roots at least 1.85 apart, so the grid cannot step over a pair.
//!
//! # Checks (see the tests here and in `tests/modes_reference.rs`)
//!
//! Cantilever, pinned–free and tip-mass `βl` tables and their asymptotes up to `βl ≈ 100`; the
//! limits `J_r → ∞` and `J_r → 0`; the free-joint roots lying between the locked and the pinned
//! ones; for the paper's arm, agreement with an independent Rayleigh–Ritz solution (Legendre
//! basis, energy functional written directly, so it checks the boundary conditions and their
//! signs) to 1e-10 and with the roots of `Δ_L`, `Δ_F` found in 40-digit arithmetic (mpmath) to
//! 1e-14; orthogonality (with the rigid mode too) and Rayleigh quotients of the mode shapes to
//! 1e-11; the closed forms against the numerical 4×4 boundary determinant.

use std::f64::consts::PI;

use thiserror::Error;

/// Beam and end masses (SI). Validated by [`ModalBeam::validate`] at every entry point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalBeam {
    /// Beam length `l`, m. Positive.
    pub length: f64,
    /// Linear density `ρA`, kg/m. Positive.
    pub linear_density: f64,
    /// Flexural rigidity `EI`, N m². Positive.
    pub flexural_rigidity: f64,
    /// Hub (rotor) inertia `J_r` about the joint axis, kg m². Non-negative; `0` is a pinned root.
    /// Used by [`Root::Free`] only.
    pub hub_inertia: f64,
    /// Point tip mass `m_tip` at `x = l`, kg. Non-negative; `0` is a free tip.
    pub tip_mass: f64,
}

/// How the beam root is held.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Root {
    /// Joint held: the beam is clamped at `x = 0` (`W(0) = W'(0) = 0`).
    Locked,
    /// Joint free: `W(0) = 0` and the hub inertia `J_r` acts on the root slope,
    /// `EI W''(0) = −J_r ω² W'(0)`.
    Free,
}

/// Errors of the modal analysis.
#[derive(Debug, Clone, Error)]
pub enum ModesError {
    /// A beam parameter is out of its range.
    #[error("beam parameter `{name}` = {value} must be {requirement}")]
    InvalidParameter {
        /// Field name in [`ModalBeam`].
        name: &'static str,
        /// Offending value.
        value: f64,
        /// What was expected.
        requirement: &'static str,
    },
    /// `count = 0` frequencies were requested.
    #[error("the number of frequencies requested must be at least 1")]
    ZeroCount,
    /// The spin rate is not finite.
    #[error("spin rate {spin_rate} rad/s must be finite")]
    InvalidSpinRate {
        /// Offending value, rad/s.
        spin_rate: f64,
    },
    /// The frequency given to [`mode_shape`] is not (close to) a natural frequency.
    #[error(
        "{frequency_hz} Hz is not a natural frequency of the beam with the {root:?} joint \
         (to {tolerance:e} relative)"
    )]
    NotANaturalFrequency {
        /// Offending frequency, Hz.
        frequency_hz: f64,
        /// Root condition asked for.
        root: Root,
        /// Relative tolerance used.
        tolerance: f64,
    },
    /// The computed mode has no tip displacement, so it cannot be normalised to `W(l) = 1`.
    #[error("the mode at {frequency_hz} Hz has no tip displacement to normalise by")]
    ZeroTipDisplacement {
        /// Frequency of the mode, Hz.
        frequency_hz: f64,
    },
    /// Two mode shapes of different beams or root conditions were paired.
    #[error("mode shapes of different beams or root conditions cannot be paired")]
    MismatchedModes,
}

impl ModalBeam {
    /// Checks that `l, ρA, EI` are positive and finite and `J_r, m_tip` non-negative and finite.
    pub fn validate(&self) -> Result<(), ModesError> {
        let positive = [
            ("length", self.length),
            ("linear_density", self.linear_density),
            ("flexural_rigidity", self.flexural_rigidity),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(ModesError::InvalidParameter {
                    name,
                    value,
                    requirement: "positive and finite",
                });
            }
        }
        let non_negative = [
            ("hub_inertia", self.hub_inertia),
            ("tip_mass", self.tip_mass),
        ];
        for (name, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ModesError::InvalidParameter {
                    name,
                    value,
                    requirement: "non-negative and finite",
                });
            }
        }
        Ok(())
    }

    /// Tip mass ratio `μ = m_tip / (ρA l)`.
    pub fn tip_mass_ratio(&self) -> f64 {
        self.tip_mass / (self.linear_density * self.length)
    }

    /// Hub inertia ratio `η = J_r / (ρA l³)`.
    pub fn hub_inertia_ratio(&self) -> f64 {
        self.hub_inertia / (self.linear_density * self.length.powi(3))
    }

    /// Frequency scale `sqrt(EI / (ρA l⁴))`, rad/s: `ω = (βl)² × scale`.
    pub fn frequency_scale(&self) -> f64 {
        (self.flexural_rigidity / self.linear_density).sqrt() / (self.length * self.length)
    }

    /// Natural frequency in Hz for a dimensionless root `βl`: `f = (βl)² scale / 2π`.
    pub fn frequency_hz(&self, beta_l: f64) -> f64 {
        beta_l * beta_l * self.frequency_scale() / (2.0 * PI)
    }

    /// Inverse of [`ModalBeam::frequency_hz`]: `βl = sqrt(2π f / scale)`.
    pub fn beta_l(&self, frequency_hz: f64) -> f64 {
        (2.0 * PI * frequency_hz / self.frequency_scale()).sqrt()
    }
}

/// Grid step of the root scan in `βl` (roots are at least ≈ 2 apart; see the module docs).
const SCAN_STEP: f64 = 0.05;

/// Relative tolerance on the frequency accepted by [`mode_shape`].
const MODE_FREQUENCY_TOLERANCE: f64 = 1e-6;

/// Scaled frequency equation `F_L(b)` or `F_F(b)` of the module docs, for tip mass ratio `μ`
/// and hub inertia ratio `η` (used by [`Root::Free`] only). Its zeros for `b > 0` are the roots
/// `βl`; it is of order one for all `b ≥ 0` and has no zero at `b = 0`.
pub fn characteristic(root: Root, tip_mass_ratio: f64, hub_inertia_ratio: f64, b: f64) -> f64 {
    let mu = tip_mass_ratio;
    let eta = hub_inertia_ratio;
    let locked_scaled = |b: f64| {
        let (sin, cos) = b.sin_cos();
        let tanh = b.tanh();
        // Δ_L / cosh b
        1.0 / b.cosh() + cos + mu * b * (cos * tanh - sin)
    };
    match root {
        Root::Locked => locked_scaled(b) / (1.0 + mu * b),
        Root::Free => {
            let (s3, s2) = pinned_terms(b);
            let b3 = b * b * b;
            (1.0 + b3) * (s3 + 2.0 * mu * s2 + eta * locked_scaled(b))
                / ((1.0 + eta * b3) * (1.0 + mu * b))
        }
    }
}

/// `s₃ = (sin b cosh b − cos b sinh b)/(b³ cosh b)` and `s₂ = sin b sinh b/(b² cosh b)`,
/// by their power series for `b < 1` (the closed forms cancel there), in closed form above.
fn pinned_terms(b: f64) -> (f64, f64) {
    if b < 1.0 {
        // Σ (−1)ᵏ 4ᵏ⁺¹ b⁴ᵏ/(4k+3)!  and  Σ (−1)ᵏ 2²ᵏ⁺¹ b⁴ᵏ/(4k+2)!; 8 terms reach 1e-30 at b = 1.
        let b4 = b.powi(4);
        let (mut t3, mut t2) = (4.0 / 6.0, 1.0);
        let (mut s3, mut s2) = (0.0, 0.0);
        for k in 0..8 {
            s3 += t3;
            s2 += t2;
            let n = 4.0 * k as f64;
            t3 *= -4.0 * b4 / ((n + 4.0) * (n + 5.0) * (n + 6.0) * (n + 7.0));
            t2 *= -4.0 * b4 / ((n + 3.0) * (n + 4.0) * (n + 5.0) * (n + 6.0));
        }
        let cosh = b.cosh();
        (s3 / cosh, s2 / cosh)
    } else {
        let (sin, cos) = b.sin_cos();
        let tanh = b.tanh();
        ((sin - cos * tanh) / b.powi(3), sin * tanh / (b * b))
    }
}

/// The first `count` nonzero roots `βl` of the frequency equation, ascending.
pub fn beta_l_roots(beam: &ModalBeam, root: Root, count: usize) -> Result<Vec<f64>, ModesError> {
    beam.validate()?;
    if count == 0 {
        return Err(ModesError::ZeroCount);
    }
    let (mu, eta) = (beam.tip_mass_ratio(), beam.hub_inertia_ratio());
    let f = |b: f64| characteristic(root, mu, eta, b);
    Ok(scan_brackets(f, 0.0, SCAN_STEP, count)
        .into_iter()
        .map(|(a, b)| brent(f, a, b))
        .collect())
}

/// The first `count` nonzero natural frequencies in Hz, ascending (the rigid mode of the free
/// joint, 0 Hz, excluded), each root `βl` polished to a few ulps.
pub fn natural_frequencies(
    beam: &ModalBeam,
    root: Root,
    count: usize,
) -> Result<Vec<f64>, ModesError> {
    Ok(beta_l_roots(beam, root, count)?
        .into_iter()
        .map(|b| beam.frequency_hz(b))
        .collect())
}

/// Brackets `[a, b]` of the first `count` sign changes of `f` on the grid `start + k·step`
/// (a grid point where `f` is exactly zero gives the bracket `[x, x]`).
pub(crate) fn scan_brackets(
    mut f: impl FnMut(f64) -> f64,
    start: f64,
    step: f64,
    count: usize,
) -> Vec<(f64, f64)> {
    let mut brackets = Vec::with_capacity(count);
    let mut a = start;
    let mut fa = f(a);
    if fa == 0.0 {
        brackets.push((a, a));
    }
    let mut k = 1_u64;
    while brackets.len() < count {
        let b = start + k as f64 * step;
        let fb = f(b);
        if fb == 0.0 {
            brackets.push((b, b));
        } else if fa * fb < 0.0 {
            brackets.push((a, b));
        }
        (a, fa, k) = (b, fb, k + 1);
    }
    brackets
}

/// Brent's root finder on a bracket `[a, b]` with `f(a) f(b) ≤ 0`, to about 4 ε max(|x|, 1):
/// the integrator's event locator (Brent 1973, *Algorithms for Minimization without
/// Derivatives*, ch. 4, procedure `zero`; netlib `zeroin.f`) with no absolute tolerance.
pub(crate) fn brent(mut f: impl FnMut(f64) -> f64, a: f64, b: f64) -> f64 {
    let fa = f(a);
    if fa == 0.0 {
        // also the degenerate bracket [x, x] of an exact zero on the scan grid
        return a;
    }
    let fb = f(b);
    if fb == 0.0 {
        return b;
    }
    crate::integrate::events::brent(f, a, b, fa, fb, 0.0)
}

/// A mode shape `W(x)` of the non-rotating arm, normalised to unit tip displacement
/// `W(l) = 1` (the rigid mode of the free joint is `W = x/l`).
///
/// Flexible modes are stored in the basis `cos bξ, sin bξ, e^{−bξ}, e^{−b(1−ξ)}` (`ξ = x/l`,
/// `b = βl`), whose coefficients stay of order one for any `b`, so `W` and its derivatives are
/// evaluated without overflow or cancellation. (As `b → 0`, i.e. a tip mass or hub inertia
/// much heavier than the beam, the basis degenerates and about `3 log₁₀(1/b)` digits are lost.)
#[derive(Debug, Clone, PartialEq)]
pub struct ModeShape {
    beam: ModalBeam,
    root: Root,
    beta_l: f64,
    /// Coefficients in the basis above; `None` for the rigid mode.
    coefficients: Option<[f64; 4]>,
}

/// Scaled derivatives `d^k/dξ^k / b^k` (k = 0..3) of the four basis functions at `ξ`.
fn basis(b: f64, xi: f64) -> [[f64; 4]; 4] {
    let (sin, cos) = (b * xi).sin_cos();
    let left = (-b * xi).exp();
    let right = (-b * (1.0 - xi)).exp();
    [
        [cos, sin, left, right],
        [-sin, cos, -left, right],
        [-cos, -sin, left, right],
        [sin, -cos, -left, right],
    ]
}

/// The boundary-condition matrix in the basis of [`basis`], rows scaled to order one.
fn boundary_matrix(root: Root, mu: f64, eta: f64, b: f64) -> [[f64; 4]; 4] {
    let at_root = basis(b, 0.0);
    let at_tip = basis(b, 1.0);
    let combine = |u: [f64; 4], v: [f64; 4], weight: f64| -> [f64; 4] {
        std::array::from_fn(|j| (u[j] + weight * v[j]) / (1.0 + weight))
    };
    let second = match root {
        // W'(0) = 0
        Root::Locked => at_root[1],
        // W''(0) + η b³ W'(0) = 0
        Root::Free => combine(at_root[2], at_root[1], eta * b.powi(3)),
    };
    [
        at_root[0],                            // W(0) = 0
        second,                                // locked or hub condition
        at_tip[2],                             // W''(1) = 0
        combine(at_tip[3], at_tip[0], mu * b), // W'''(1) + μ b W(1) = 0
    ]
}

fn det3(m: [[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// Null vector of a (numerically) singular 4×4 matrix: the signed 3×3 minors of the three
/// rows that give the largest such vector.
fn null_vector(m: [[f64; 4]; 4]) -> [f64; 4] {
    let mut best = [0.0; 4];
    let mut best_norm = -1.0;
    for dropped in 0..4 {
        let rows: Vec<[f64; 4]> = (0..4).filter(|&r| r != dropped).map(|r| m[r]).collect();
        let v: [f64; 4] = std::array::from_fn(|j| {
            let minor: [[f64; 3]; 3] = std::array::from_fn(|r| {
                let cols: Vec<f64> = (0..4).filter(|&c| c != j).map(|c| rows[r][c]).collect();
                [cols[0], cols[1], cols[2]]
            });
            if j % 2 == 0 {
                det3(minor)
            } else {
                -det3(minor)
            }
        });
        let norm = v.iter().map(|x| x * x).sum::<f64>();
        if norm > best_norm {
            best_norm = norm;
            best = v;
        }
    }
    best
}

/// The mode shape for a natural frequency returned by [`natural_frequencies`] (within `1e-6`
/// relative; the root `βl` is re-polished), normalised to `W(l) = 1`. With [`Root::Free`],
/// `0 Hz` gives the rigid mode `W = x/l`.
pub fn mode_shape(
    beam: &ModalBeam,
    root: Root,
    frequency_hz: f64,
) -> Result<ModeShape, ModesError> {
    beam.validate()?;
    let not_natural = || ModesError::NotANaturalFrequency {
        frequency_hz,
        root,
        tolerance: MODE_FREQUENCY_TOLERANCE,
    };
    if !(frequency_hz.is_finite() && frequency_hz >= 0.0) {
        return Err(not_natural());
    }
    if frequency_hz == 0.0 {
        return match root {
            Root::Free => Ok(ModeShape {
                beam: *beam,
                root,
                beta_l: 0.0,
                coefficients: None,
            }),
            Root::Locked => Err(not_natural()),
        };
    }
    let (mu, eta) = (beam.tip_mass_ratio(), beam.hub_inertia_ratio());
    let f = |b: f64| characteristic(root, mu, eta, b);
    // frequency ∝ b², so a relative change δ in frequency is δ/2 in b.
    let b0 = beam.beta_l(frequency_hz);
    let (lo, hi) = (
        b0 * (1.0 - 0.5 * MODE_FREQUENCY_TOLERANCE),
        b0 * (1.0 + 0.5 * MODE_FREQUENCY_TOLERANCE),
    );
    if f(lo) * f(hi) > 0.0 {
        return Err(not_natural());
    }
    let b = brent(f, lo, hi);
    let v = null_vector(boundary_matrix(root, mu, eta, b));
    let tip = basis(b, 1.0)[0]
        .iter()
        .zip(&v)
        .map(|(p, c)| p * c)
        .sum::<f64>();
    let scale = v.iter().fold(0.0_f64, |m, c| m.max(c.abs()));
    if tip.abs() <= 1e-8 * scale {
        return Err(ModesError::ZeroTipDisplacement { frequency_hz });
    }
    Ok(ModeShape {
        beam: *beam,
        root,
        beta_l: b,
        coefficients: Some(v.map(|c| c / tip)),
    })
}

impl ModeShape {
    /// The beam this mode belongs to.
    pub fn beam(&self) -> &ModalBeam {
        &self.beam
    }

    /// The root condition of this mode.
    pub fn root(&self) -> Root {
        self.root
    }

    /// Dimensionless root `βl` (0 for the rigid mode).
    pub fn beta_l(&self) -> f64 {
        self.beta_l
    }

    /// Natural frequency, Hz (0 for the rigid mode).
    pub fn frequency_hz(&self) -> f64 {
        self.beam.frequency_hz(self.beta_l)
    }

    /// `[W, W', W'', W''']` at `x` (m; derivatives in 1/m, 1/m², 1/m³), `0 ≤ x ≤ l`.
    pub fn derivatives(&self, x: f64) -> [f64; 4] {
        let l = self.beam.length;
        match self.coefficients {
            None => [x / l, 1.0 / l, 0.0, 0.0],
            Some(c) => {
                let b = self.beta_l;
                let phi = basis(b, x / l);
                let k = b / l;
                let mut factor = 1.0;
                std::array::from_fn(|n| {
                    let value = factor * phi[n].iter().zip(&c).map(|(p, c)| p * c).sum::<f64>();
                    factor *= k;
                    value
                })
            }
        }
    }

    /// Displacement `W(x)`.
    pub fn displacement(&self, x: f64) -> f64 {
        self.derivatives(x)[0]
    }

    /// Slope `W'(x)`.
    pub fn slope(&self, x: f64) -> f64 {
        self.derivatives(x)[1]
    }

    /// Curvature `W''(x)` (bending moment / EI).
    pub fn curvature(&self, x: f64) -> f64 {
        self.derivatives(x)[2]
    }

    fn check_pair(&self, other: &ModeShape) -> Result<(), ModesError> {
        if self.beam == other.beam && self.root == other.root {
            Ok(())
        } else {
            Err(ModesError::MismatchedModes)
        }
    }

    /// Mass inner product `∫ρA Wᵢ Wⱼ dx + m_tip Wᵢ(l) Wⱼ(l) + J_r Wᵢ'(0) Wⱼ'(0)` (hub term
    /// for [`Root::Free`] only), kg; zero between distinct modes.
    pub fn mass_inner_product(&self, other: &ModeShape) -> Result<f64, ModesError> {
        self.check_pair(other)?;
        Ok(self.mass_product(other))
    }

    fn mass_product(&self, other: &ModeShape) -> f64 {
        let beam = &self.beam;
        let field = self.integrate(other, |u, v| u[0] * v[0]) * beam.linear_density;
        let tip = beam.tip_mass * self.displacement(beam.length) * other.displacement(beam.length);
        let hub = match self.root {
            Root::Free => beam.hub_inertia * self.slope(0.0) * other.slope(0.0),
            Root::Locked => 0.0,
        };
        field + tip + hub
    }

    /// Stiffness inner product `∫EI Wᵢ'' Wⱼ'' dx`, N m; equals `ω² × mass` for `i = j`.
    pub fn stiffness_inner_product(&self, other: &ModeShape) -> Result<f64, ModesError> {
        self.check_pair(other)?;
        Ok(self.integrate(other, |u, v| u[2] * v[2]) * self.beam.flexural_rigidity)
    }

    /// Generalised (modal) mass `⟨W, W⟩`, kg; `W / sqrt(modal_mass)` is mass-normalised.
    pub fn modal_mass(&self) -> f64 {
        self.mass_product(self)
    }

    /// `∫₀ˡ g(derivatives of self, of other) dx` by composite 16-point Gauss–Legendre on
    /// panels short enough (`b Δξ ≤ 1`) to be exact to rounding.
    fn integrate(&self, other: &ModeShape, g: impl Fn([f64; 4], [f64; 4]) -> f64) -> f64 {
        let l = self.beam.length;
        let panels = self.beta_l.max(other.beta_l).ceil() as usize + 1;
        let (nodes, weights) = gauss_legendre(16);
        let h = l / panels as f64;
        let mut sum = 0.0;
        for p in 0..panels {
            let mid = (p as f64 + 0.5) * h;
            for (t, w) in nodes.iter().zip(&weights) {
                let x = mid + 0.5 * h * t;
                sum += w * g(self.derivatives(x), other.derivatives(x));
            }
        }
        0.5 * h * sum
    }
}

/// Gauss–Legendre nodes and weights on `[−1, 1]`, by Newton's method on `P_n` from the
/// Tricomi initial guesses (Abramowitz & Stegun 25.4.29–30).
pub(crate) fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = vec![0.0; n];
    let mut weights = vec![0.0; n];
    let nf = n as f64;
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            // P_n(x) and P_n'(x) by the three-term recurrence.
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let kf = k as f64;
                (p0, p1) = (p1, ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf);
            }
            let (p, pm1) = if n == 1 { (x, 1.0) } else { (p1, p0) };
            dp = nf * (x * p - pm1) / (x * x - 1.0);
            let dx = p / dp;
            x -= dx;
            if dx.abs() <= 1e-16 {
                break;
            }
        }
        nodes[i] = x;
        weights[i] = 2.0 / ((1.0 - x * x) * dp * dp);
    }
    (nodes, weights)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_beam(tip_mass_ratio: f64, hub_inertia_ratio: f64) -> ModalBeam {
        ModalBeam {
            length: 1.0,
            linear_density: 1.0,
            flexural_rigidity: 1.0,
            hub_inertia: hub_inertia_ratio,
            tip_mass: tip_mass_ratio,
        }
    }

    fn det4(m: [[f64; 4]; 4]) -> f64 {
        (0..4)
            .map(|j| {
                let minor: [[f64; 3]; 3] = std::array::from_fn(|r| {
                    let cols: Vec<f64> = (0..4).filter(|&c| c != j).map(|c| m[r + 1][c]).collect();
                    [cols[0], cols[1], cols[2]]
                });
                let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
                sign * m[0][j] * det3(minor)
            })
            .sum()
    }

    /// The closed-form determinants agree with the numerical 4×4 determinant of the boundary
    /// conditions: the ratio is a positive factor that is smooth in b (same roots and signs).
    #[test]
    fn closed_form_matches_boundary_matrix_determinant() {
        for root in [Root::Locked, Root::Free] {
            for (mu, eta) in [(0.0, 0.0), (0.7, 0.3), (2.0, 1e-3)] {
                for k in 1..200 {
                    let b = 0.1 * k as f64;
                    let closed = characteristic(root, mu, eta, b);
                    let numeric = det4(boundary_matrix(root, mu, eta, b));
                    // Exact positive factor (basis change e^{-b} cosh b, row scalings).
                    let basis_factor = 0.5 * (1.0 + (-2.0 * b).exp());
                    let expected = 4.0
                        * basis_factor
                        * closed
                        * match root {
                            Root::Locked => 1.0,
                            Root::Free => b.powi(3) / (1.0 + b.powi(3)),
                        };
                    let tol = 1e-13 * (1.0 + expected.abs());
                    assert!(
                        (numeric - expected).abs() < tol,
                        "{root:?} mu={mu} eta={eta} b={b}: {numeric} vs {expected}"
                    );
                }
            }
        }
    }

    /// Consecutive roots stay far apart compared with the scan step over a wide sweep of tip
    /// mass and hub inertia (the scan cannot step over a pair; see the module docs).
    #[test]
    fn roots_are_well_separated_compared_with_the_scan_step() {
        let ratios = [0.0, 1e-4, 1e-3, 1e-2, 0.1, 0.3, 1.0, 3.0, 10.0, 100.0, 1e4];
        let mut closest = f64::INFINITY;
        for &mu in &ratios {
            for &eta in &ratios {
                for root in [Root::Locked, Root::Free] {
                    let roots = beta_l_roots(&unit_beam(mu, eta), root, 12).unwrap();
                    for pair in roots.windows(2) {
                        closest = closest.min(pair[1] - pair[0]);
                    }
                }
            }
        }
        assert!(closest > 1.8, "closest pair {closest}");
    }

    #[test]
    fn series_and_closed_form_meet_at_one() {
        let (s3, s2) = pinned_terms(1.0 - 1e-15);
        let (c3, c2) = pinned_terms(1.0);
        assert!((s3 - c3).abs() < 1e-14 && (s2 - c2).abs() < 1e-14);
        // and the series is right well inside: b = 0.5 against the closed form
        let b: f64 = 0.5;
        let (s3, s2) = pinned_terms(b);
        let direct3 = (b.sin() * b.cosh() - b.cos() * b.sinh()) / (b.powi(3) * b.cosh());
        let direct2 = b.sin() * b.sinh() / (b * b * b.cosh());
        assert!((s3 - direct3).abs() < 1e-13 && (s2 - direct2).abs() < 1e-15);
    }

    #[test]
    fn brent_finds_known_roots_to_full_precision() {
        let x = brent(|x| x * x - 2.0, 1.0, 2.0);
        assert!((x - std::f64::consts::SQRT_2).abs() <= 2.0 * f64::EPSILON * x);
        let x = brent(|x: f64| x.cos() - x, 0.0, 1.0);
        assert!((x - 0.739_085_133_215_160_6).abs() <= 4.0 * f64::EPSILON);
        assert_eq!(brent(|x| x, 0.0, 1.0).to_bits(), 0.0_f64.to_bits());
    }

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        let (x, w) = gauss_legendre(16);
        for k in 0..32 {
            let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(k)).sum();
            let exact = if k % 2 == 0 {
                2.0 / (k as f64 + 1.0)
            } else {
                0.0
            };
            assert!((q - exact).abs() < 1e-15, "degree {k}: {q} vs {exact}");
        }
    }

    #[test]
    fn mode_shape_satisfies_boundary_conditions() {
        for root in [Root::Locked, Root::Free] {
            let beam = unit_beam(0.8, 0.05);
            let (mu, eta) = (beam.tip_mass_ratio(), beam.hub_inertia_ratio());
            for f in natural_frequencies(&beam, root, 6).unwrap() {
                let mode = mode_shape(&beam, root, f).unwrap();
                let b = mode.beta_l();
                let [w0, d0, h, _] = mode.derivatives(0.0);
                let [w1, _, c1, s1] = mode.derivatives(1.0);
                let scale = 1.0 + b.powi(3);
                assert!(w0.abs() < 1e-13);
                assert!((w1 - 1.0).abs() < 1e-13);
                assert!(c1.abs() < 1e-12 * scale);
                assert!((s1 + mu * b.powi(4) * w1).abs() < 1e-12 * scale * (1.0 + mu * b));
                match root {
                    Root::Locked => assert!(d0.abs() < 1e-12 * scale),
                    Root::Free => assert!((h + eta * b.powi(4) * d0).abs() < 1e-11 * scale),
                }
            }
        }
    }

    #[test]
    fn validation_rejects_bad_input() {
        let good = unit_beam(1.0, 1.0);
        for bad in [
            ModalBeam {
                length: 0.0,
                ..good
            },
            ModalBeam {
                linear_density: -1.0,
                ..good
            },
            ModalBeam {
                flexural_rigidity: f64::NAN,
                ..good
            },
            ModalBeam {
                hub_inertia: -1e-9,
                ..good
            },
            ModalBeam {
                tip_mass: f64::INFINITY,
                ..good
            },
        ] {
            assert!(matches!(
                natural_frequencies(&bad, Root::Locked, 1),
                Err(ModesError::InvalidParameter { .. })
            ));
        }
        assert!(matches!(
            natural_frequencies(&good, Root::Free, 0),
            Err(ModesError::ZeroCount)
        ));
        assert!(matches!(
            mode_shape(&good, Root::Locked, 0.0),
            Err(ModesError::NotANaturalFrequency { .. })
        ));
        assert!(matches!(
            mode_shape(&good, Root::Locked, f64::NAN),
            Err(ModesError::NotANaturalFrequency { .. })
        ));
        let f1 = natural_frequencies(&good, Root::Locked, 1).unwrap()[0];
        assert!(matches!(
            mode_shape(&good, Root::Locked, 1.01 * f1),
            Err(ModesError::NotANaturalFrequency { .. })
        ));
        assert!(mode_shape(&good, Root::Locked, f1 * (1.0 + 1e-7)).is_ok());
    }
}
