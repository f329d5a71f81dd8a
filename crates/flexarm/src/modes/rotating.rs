//! In-plane natural frequencies of the arm spinning steadily, hub driven.
//!
//! # Model
//!
//! The arm turns at a constant rate `Ω` (rad/s) with the hub driven, so in the rotating frame
//! the beam is clamped at `x = 0`; `w(x, t)` is the in-plane bending deflection in that frame.
//! The beam is inextensible, so the centrifugal axial force
//! `P(x) = Ω² P̂(x)`, `P̂(x) = ρA (l² − x²)/2 + m_tip l`, stiffens it (geometric stiffness),
//! and the in-plane centrifugal force on a deflected element softens it. The model is defined
//! by the Rayleigh quotient (the same form the finite-element model discretises as
//! `(K + Ω² K_G − Ω² M) d = ω² M d`)
//!
//! ```text
//! ω² = [∫EI w''² + Ω² ∫P̂ w'² − Ω² (∫ρA w² + m_tip w(l)²)] / [∫ρA w² + m_tip w(l)²]
//! on w(0) = w'(0) = 0.
//! ```
//!
//! # Euler–Lagrange equation and natural boundary conditions
//!
//! Stationarity, `∫EI w''δw'' + Ω² ∫P̂ w'δw' − (ω² + Ω²)(∫ρA w δw + m_tip w(l) δw(l)) = 0`,
//! integrated by parts (`∫EI w''δw'' = [EI w''δw']₀ˡ − [EI w'''δw]₀ˡ + ∫EI w''''δw`,
//! `∫P̂ w'δw' = [P̂ w'δw]₀ˡ − ∫(P̂ w')'δw`, and `δw(0) = δw'(0) = 0`):
//!
//! ```text
//! EI w'''' − Ω² (P̂ w')' − ρA Ω² w = ρA ω² w                        0 < x < l
//! δw'(l):  EI w''(l) = 0
//! δw(l):   EI w'''(l) − Ω² P̂(l) w'(l) + m_tip (ω² + Ω²) w(l) = 0,   P̂(l) = m_tip l
//! ```
//!
//! At `Ω = 0` these are the clamped beam with tip mass of [`super::continuous`]
//! (`EI w'''(l) = −m_tip ω² w(l)`). The tip condition says that the transverse shear
//! `EI w''' − P w'` accelerates the tip mass, whose in-plane centrifugal force `m_tip Ω² w(l)`
//! adds to its inertia.
//!
//! The quotient is the flapwise one less `Ω²` (its softening term is `Ω²` times the
//! denominator), so `ω_in-plane² = ω_flap² − Ω²` exactly, tip mass or not. And every `ω²` is
//! positive: for `w(0) = 0`, Cauchy–Schwarz gives `w(x)² ≤ x ∫₀ˣ w'²`, hence
//! `∫ρA w² + m_tip w(l)² ≤ ∫(ρA (l² − s²)/2 + m_tip l) w'(s)² ds = ∫P̂ w'²`, and the numerator is
//! at least `∫EI w''² > 0`. (Equality holds for a rigid pinned rotation `w = x`: a hinged blade
//! flaps at exactly `Ω`.)
//!
//! # Dimensionless form
//!
//! With `ξ = x/l`, spin `λ = Ω sqrt(ρA l⁴/EI)`, `ω̄ = ω sqrt(ρA l⁴/EI) = s²` (so `s = βl` at
//! `λ = 0`), `μ = m_tip/(ρA l)` and `p(ξ) = P̂/(ρA l²) = (1 − ξ²)/2 + μ`:
//!
//! ```text
//! w'''' = λ² p(ξ) w'' − λ² ξ w' + (λ² + s⁴) w
//! w(0) = w'(0) = 0,   w''(1) = 0,   w'''(1) − λ² μ w'(1) + μ (s⁴ + λ²) w(1) = 0
//! ```
//!
//! # Method
//!
//! Shooting: the two solutions with `w(0) = w'(0) = 0` and `(w'', w''') = (1, 0), (0, 1)` are
//! carried to `ξ = 1` by local Taylor series on `N` equal sub-intervals (the coefficients are
//! polynomials in `ξ`, so the recurrence of the Taylor coefficients is exact and the solution
//! is entire). `N` is chosen so that `κ h ≤ 1/2`, with `κ` a bound on the local exponential
//! growth rate of the solutions, and 28 terms are summed (truncation below 1e-25). The state
//! is scaled, `z_k = w^{(k)} / κ^k`, and the pair is orthonormalised (Gram–Schmidt) after every
//! sub-interval (Godunov–Conte), so the exponentially growing solution never swamps the
//! oscillating one — a single power series or plain shooting would lose `e^{βl}` in
//! cancellation. The characteristic function is the 2×2 determinant of the tip conditions
//! applied to the orthonormal pair; it differs from the exact determinant by the positive
//! factor `det R` of the accumulated triangular factors, so it has the same roots and signs.
//! Roots are bracketed on a grid of `Δs = 0.05` from `s = 0` (no root there, by the
//! positivity above) and polished by Brent's method with `N` and `κ` fixed per bracket.
//!
//! # Checks (`tests/modes_reference.rs`)
//!
//! `λ = 0` reproduces [`super::continuous::natural_frequencies`] with [`Root::Locked`];
//! the uniform cantilever (`μ = 0`) reproduces the published flapwise first frequencies
//! 3.5160 … 11.2023 for `λ = 0 … 10` (Wright et al. 1982, "Vibration modes of centrifugally
//! stiffened beams", J. Appl. Mech. 49) through `ω_flap² = ω_in-plane² + λ²`, to their four
//! decimals (the λ = 1 entry, 3.6817, is 5e-5 above the 3.681647 found here and below); an
//! independent Rayleigh–Ritz solution of the quotient with 40 integrated-Legendre functions
//! agrees to 1e-9 (5e-13 observed) for `λ` up to 20, with and without the paper's tip masses;
//! a global power series in 60-digit arithmetic (mpmath) agrees to 1e-12 (3e-14 observed).
//!
//! [`Root::Locked`]: super::continuous::Root::Locked

use super::continuous::{ModalBeam, ModesError, brent, scan_brackets};

/// Grid step of the root scan in `s = sqrt(ω̄)`.
const SCAN_STEP: f64 = 0.05;

/// Number of Taylor terms per sub-interval (`κ h ≤ 1/2`).
const TAYLOR_TERMS: usize = 28;

impl ModalBeam {
    /// Dimensionless spin `λ = Ω sqrt(ρA l⁴ / EI)` for a spin rate `Ω` in rad/s.
    pub fn spin_parameter(&self, spin_rate: f64) -> f64 {
        spin_rate / self.frequency_scale()
    }
}

/// The first `count` in-plane natural frequencies (Hz, in the rotating frame, ascending) of the
/// arm spinning at `spin_rate` rad/s with the hub driven (root clamped; `hub_inertia` unused).
/// The sign of `spin_rate` does not matter.
pub fn rotating_frequencies(
    beam: &ModalBeam,
    spin_rate: f64,
    count: usize,
) -> Result<Vec<f64>, ModesError> {
    beam.validate()?;
    if !spin_rate.is_finite() {
        return Err(ModesError::InvalidSpinRate { spin_rate });
    }
    if count == 0 {
        return Err(ModesError::ZeroCount);
    }
    let lambda = beam.spin_parameter(spin_rate);
    let mu = beam.tip_mass_ratio();
    let brackets = scan_brackets(
        |s| Shooter::new(lambda, mu, s).characteristic(s),
        0.0,
        SCAN_STEP,
        count,
    );
    Ok(brackets
        .into_iter()
        .map(|(a, b)| {
            let shooter = Shooter::new(lambda, mu, b);
            let s = brent(|s| shooter.characteristic(s), a, b);
            // ω = s² × scale
            beam.frequency_hz(s)
        })
        .collect())
}

/// Shooting for the dimensionless problem of the module docs, with the sub-interval count and
/// the state scaling fixed (valid for `s` up to the `s_max` it was built with).
struct Shooter {
    lambda2: f64,
    mu: f64,
    /// Bound on the local growth rate; state scaling `z_k = w^{(k)} / κ^k`.
    kappa: f64,
    steps: usize,
}

impl Shooter {
    fn new(lambda: f64, mu: f64, s_max: f64) -> Self {
        let lambda2 = lambda * lambda;
        // Growth rates r solve r⁴ = A r² + B r + C with A ≤ λ²(½ + μ), |B| ≤ λ², C = λ² + s⁴;
        // each r is below the largest of sqrt(3A), (3|B|)^{1/3}, (3C)^{1/4}.
        let a = lambda2 * (0.5 + mu);
        let c = lambda2 + s_max.powi(4);
        let kappa = 1.0 + (3.0 * a).sqrt() + (3.0 * lambda2).cbrt() + (3.0 * c).powf(0.25);
        let steps = (2.0 * kappa).ceil() as usize;
        Self {
            lambda2,
            mu,
            kappa,
            steps,
        }
    }

    /// Scaled determinant of the tip conditions on the orthonormalised root solutions.
    fn characteristic(&self, s: f64) -> f64 {
        let s4 = s.powi(4);
        let h = 1.0 / self.steps as f64;
        // (w, w', w'', w''') scaled: w''(0) = 1 and w'''(0) = 1 respectively.
        let mut q1 = [0.0, 0.0, 1.0, 0.0];
        let mut q2 = [0.0, 0.0, 0.0, 1.0];
        for i in 0..self.steps {
            let xi0 = i as f64 * h;
            q1 = self.step(xi0, h, s4, q1);
            q2 = self.step(xi0, h, s4, q2);
            orthonormalise(&mut q1, &mut q2);
        }
        let k = self.kappa;
        // w''(1) = 0, divided by κ².
        let r1 = [0.0, 0.0, 1.0, 0.0];
        // w'''(1) − λ²μ w'(1) + μ(s⁴ + λ²) w(1) = 0, divided by κ³ and normalised.
        let raw = [
            self.mu * (s4 + self.lambda2) / k.powi(3),
            -self.lambda2 * self.mu / (k * k),
            0.0,
            1.0,
        ];
        let norm = raw.iter().map(|x| x.abs()).sum::<f64>();
        let r2 = raw.map(|x| x / norm);
        let dot = |r: &[f64; 4], q: &[f64; 4]| r.iter().zip(q).map(|(a, b)| a * b).sum::<f64>();
        dot(&r1, &q1) * dot(&r2, &q2) - dot(&r1, &q2) * dot(&r2, &q1)
    }

    /// Carries the scaled state `z` from `ξ0` to `ξ0 + h` by the Taylor series of `w`.
    ///
    /// In `τ = (ξ − ξ0)/h` the equation is `w_ττττ = h² A w_ττ + h³ B w_τ + h⁴ C w` with
    /// `A = A0 + A1 h τ + A2 h² τ²`, `B = B0 + B1 h τ`, and the coefficients `a_n` of
    /// `w = Σ a_n τⁿ` obey
    /// `(n+1)(n+2)(n+3)(n+4) a_{n+4} = h²(A0 D2_n + A1 h D2_{n−1} + A2 h² D2_{n−2})
    ///  + h³(B0 D1_n + B1 h D1_{n−1}) + h⁴ C a_n`, `D2_n = (n+2)(n+1) a_{n+2}`,
    /// `D1_n = (n+1) a_{n+1}`.
    fn step(&self, xi0: f64, h: f64, s4: f64, z: [f64; 4]) -> [f64; 4] {
        let l2 = self.lambda2;
        let a0 = l2 * (0.5 * (1.0 - xi0 * xi0) + self.mu);
        let a1 = -l2 * xi0;
        let a2 = -0.5 * l2;
        let b0 = -l2 * xi0;
        let b1 = -l2;
        let c = l2 + s4;
        let kh = self.kappa * h;
        let mut a = [0.0; TAYLOR_TERMS];
        a[0] = z[0];
        a[1] = kh * z[1];
        a[2] = kh * kh * z[2] / 2.0;
        a[3] = kh.powi(3) * z[3] / 6.0;
        let d2 = |a: &[f64; TAYLOR_TERMS], n: usize| ((n + 2) * (n + 1)) as f64 * a[n + 2];
        let d1 = |a: &[f64; TAYLOR_TERMS], n: usize| (n + 1) as f64 * a[n + 1];
        let (h2, h3, h4) = (h * h, h * h * h, h * h * h * h);
        for n in 0..TAYLOR_TERMS - 4 {
            let mut rhs = h2 * a0 * d2(&a, n) + h3 * b0 * d1(&a, n) + h4 * c * a[n];
            if n >= 1 {
                rhs += h3 * a1 * d2(&a, n - 1) + h4 * b1 * d1(&a, n - 1);
            }
            if n >= 2 {
                rhs += h4 * a2 * d2(&a, n - 2);
            }
            a[n + 4] = rhs / ((n + 1) * (n + 2) * (n + 3) * (n + 4)) as f64;
        }
        // h^k w^{(k)}(ξ0 + h) = Σ n(n−1)…(n−k+1) a_n, then scale by (κh)^k.
        let mut sums = [0.0; 4];
        for (n, an) in a.iter().enumerate().rev() {
            let nf = n as f64;
            sums[0] += an;
            sums[1] += nf * an;
            sums[2] += nf * (nf - 1.0) * an;
            sums[3] += nf * (nf - 1.0) * (nf - 2.0) * an;
        }
        [
            sums[0],
            sums[1] / kh,
            sums[2] / (kh * kh),
            sums[3] / kh.powi(3),
        ]
    }
}

/// Gram–Schmidt (twice, for orthogonality to rounding) with positive diagonal of `R`.
fn orthonormalise(q1: &mut [f64; 4], q2: &mut [f64; 4]) {
    let dot = |u: &[f64; 4], v: &[f64; 4]| u.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
    let n1 = dot(q1, q1).sqrt();
    q1.iter_mut().for_each(|x| *x /= n1);
    for _ in 0..2 {
        let p = dot(q1, q2);
        q2.iter_mut().zip(q1.iter()).for_each(|(x, y)| *x -= p * y);
    }
    let n2 = dot(q2, q2).sqrt();
    q2.iter_mut().for_each(|x| *x /= n2);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// At λ = 0 one Taylor step reproduces the exact solution w = cosh(bξ) − cos(bξ)
    /// (w'' = 2b² at 0): the series recurrence and the derivative sums are right.
    #[test]
    fn taylor_step_matches_closed_form_without_spin() {
        let b: f64 = 3.7;
        let shooter = Shooter::new(0.0, 0.0, b);
        let (xi0, h) = (0.0, 0.1);
        let kappa = shooter.kappa;
        // state of w = cosh bξ − cos bξ at 0: (0, 0, 2b², 0)
        let z = [0.0, 0.0, 2.0 * b * b / (kappa * kappa), 0.0];
        let out = shooter.step(xi0, h, b.powi(4), z);
        let x = b * h;
        let exact = [
            x.cosh() - x.cos(),
            b * (x.sinh() + x.sin()),
            b * b * (x.cosh() + x.cos()),
            b.powi(3) * (x.sinh() - x.sin()),
        ];
        for k in 0..4 {
            let got = out[k] * kappa.powi(k as i32);
            assert!(
                (got - exact[k]).abs() < 1e-14 * exact[k].abs().max(1.0),
                "k={k}: {got} vs {}",
                exact[k]
            );
        }
    }

    #[test]
    fn rejects_bad_spin_and_count() {
        let beam = ModalBeam {
            length: 1.0,
            linear_density: 1.0,
            flexural_rigidity: 1.0,
            hub_inertia: 0.0,
            tip_mass: 0.0,
        };
        assert!(matches!(
            rotating_frequencies(&beam, f64::NAN, 1),
            Err(ModesError::InvalidSpinRate { .. })
        ));
        assert!(matches!(
            rotating_frequencies(&beam, 1.0, 0),
            Err(ModesError::ZeroCount)
        ));
        let bad = ModalBeam {
            length: -1.0,
            ..beam
        };
        assert!(matches!(
            rotating_frequencies(&bad, 1.0, 1),
            Err(ModesError::InvalidParameter { .. })
        ));
    }
}
