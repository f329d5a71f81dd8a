//! Standard problems with known solutions, for tests, examples and benchmarks.
//!
//! | problem | equation | exact solution | events |
//! |---|---|---|---|
//! | [`Arenstorf`] | restricted three-body problem (HNW 1993, Eq. II.0.1) | periodic: y(T) = y0 | — |
//! | [`Kepler`] | two-body problem q'' = −q/|q|³ (HNW 1993, Eq. II.10.6 / I.2) | periodic: y(2π) = y0 | — |
//! | [`Decay`] | y' = −λ y | y0 e^(−λt) | — |
//! | [`Harmonic`] | x'' = −ω² x | x0 cos ωt + (v0/ω) sin ωt | g = x |
//! | [`FallingBody`] | h'' = −g | h0 + v0 t − g t²/2 | g = h (falling) |
//! | [`Blowup`] | y' = y² | y0 / (1 − y0 t), singular at t = 1/y0 | — |
//! | [`NanAfter`] | y' = 1, then NaN | t | — |
//! | [`VanDerPol`] | stiff Van der Pol, y2' = ((1 − y1²) y2 − y1)/ε (HW 1996, Eq. IV.1.5') | — (relaxation oscillation) | — |
//! | [`Robertson`] | stiff chemical kinetics (HW 1996, Eq. IV.1.4) | — (y1 + y2 + y3 = 1) | — |
//! | [`ProtheroRobinson`] | y' = λ (y − sin t) + cos t (HW 1996, Eq. IV.15.8') | sin t | — |

use nalgebra::DMatrix;

use super::{Direction, OdeSystem};

/// The Arenstorf orbit: a periodic solution of the restricted three-body problem (earth,
/// moon, satellite) in rotating coordinates (Hairer, Nørsett & Wanner 1993, Sect. II.0,
/// Eq. (0.1); the test problem of Hairer's drivers `dr_dopri5.f`, `dr_dop853.f`).
///
/// y = (y1, y2, y1', y2'), μ' = 1 − μ, D1 = ((y1 + μ)² + y2²)^(3/2),
/// D2 = ((y1 − μ')² + y2²)^(3/2):
/// y1'' = y1 + 2 y2' − μ' (y1 + μ)/D1 − μ (y1 − μ')/D2,
/// y2'' = y2 − 2 y1' − μ' y2/D1 − μ y2/D2.
/// The right-hand side is written as in Hairer's `FAREN` (same floating-point operations).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arenstorf {
    /// Reduced mass μ of the moon (dimensionless).
    pub mu: f64,
}

impl Arenstorf {
    /// μ of Hairer's drivers.
    pub const MU: f64 = 0.012277471;
    /// Initial value of Hairer's drivers (at t = 0), digits as in `dr_dop853.f`.
    #[allow(clippy::excessive_precision)]
    pub const Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.00158510637908252240537862224];
    /// Period T of the orbit (Hairer's XEND); y(T) = y0.
    pub const PERIOD: f64 = 17.0652165601579625588917206249;

    /// The problem of Hairer's drivers.
    pub fn new() -> Self {
        Arenstorf { mu: Self::MU }
    }
}

impl Default for Arenstorf {
    fn default() -> Self {
        Self::new()
    }
}

impl OdeSystem for Arenstorf {
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        let amu = self.mu;
        let amup = 1.0 - amu;
        f[0] = y[2];
        f[1] = y[3];
        let mut r1 = (y[0] + amu) * (y[0] + amu) + y[1] * y[1];
        r1 *= r1.sqrt();
        let mut r2 = (y[0] - amup) * (y[0] - amup) + y[1] * y[1];
        r2 *= r2.sqrt();
        f[2] = y[0] + 2.0 * y[3] - amup * (y[0] + amu) / r1 - amu * (y[0] - amup) / r2;
        f[3] = y[1] - 2.0 * y[2] - amup * y[1] / r1 - amu * y[1] / r2;
    }
}

/// The Kepler (two-body) problem q'' = −q/|q|³, y = (q1, q2, q1', q2'), started at the
/// pericentre of an orbit of eccentricity e: q = (1 − e, 0), q' = (0, sqrt((1 + e)/(1 − e)))
/// (HNW 1993, Sect. II.10, problem (10.6); Sect. I.2). The orbit has period 2π: y(2π) = y0.
/// Nonlinear, with growing derivatives near the pericentre for e → 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kepler {
    /// Eccentricity e in [0, 1).
    pub eccentricity: f64,
}

impl Kepler {
    /// Period of every orbit (semi-major axis 1).
    pub const PERIOD: f64 = 2.0 * std::f64::consts::PI;

    /// The initial value at the pericentre.
    pub fn initial(&self) -> [f64; 4] {
        let e = self.eccentricity;
        [1.0 - e, 0.0, 0.0, ((1.0 + e) / (1.0 - e)).sqrt()]
    }

    /// The exact state at time t: solves Kepler's equation E − e sin E = t by Newton's
    /// method, then q = (cos E − e, √(1−e²) sin E), q' = (−sin E, √(1−e²) cos E)/(1 − e cos E).
    pub fn exact(&self, t: f64) -> [f64; 4] {
        let e = self.eccentricity;
        let mut big_e = t + e * t.sin();
        for _ in 0..50 {
            let step = (big_e - e * big_e.sin() - t) / (1.0 - e * big_e.cos());
            big_e -= step;
            if step.abs() <= 4.0 * f64::EPSILON * big_e.abs().max(1.0) {
                break;
            }
        }
        let (s, c) = big_e.sin_cos();
        let w = (1.0 - e * e).sqrt();
        let d = 1.0 - e * c;
        [c - e, w * s, -s / d, w * c / d]
    }

    /// The energy H = |p|²/2 − 1/|q| (conserved; −1/2 for every orbit here).
    pub fn energy(y: &[f64]) -> f64 {
        0.5 * (y[2] * y[2] + y[3] * y[3]) - 1.0 / (y[0] * y[0] + y[1] * y[1]).sqrt()
    }
}

impl OdeSystem for Kepler {
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        let r2 = y[0] * y[0] + y[1] * y[1];
        let r3 = r2 * r2.sqrt();
        f[0] = y[2];
        f[1] = y[3];
        f[2] = -y[0] / r3;
        f[3] = -y[1] / r3;
    }
}

/// Exponential decay y' = −λ y (dimension 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decay {
    /// Rate λ (1/units of t).
    pub lambda: f64,
}

impl Decay {
    /// The exact solution y(t) from y(t0) = y0.
    pub fn exact(&self, t0: f64, y0: f64, t: f64) -> f64 {
        y0 * (-self.lambda * (t - t0)).exp()
    }
}

impl OdeSystem for Decay {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = -self.lambda * y[0];
    }
}

/// Harmonic oscillator x'' = −ω² x as y = (x, v); one event function g = x (the position
/// crosses zero), with a selectable direction. From y0 = (0, 1), ω = 1: x = sin t.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonic {
    /// Angular frequency ω (rad per unit of t).
    pub omega: f64,
    /// Which zero crossings of x stop the integration.
    pub direction: Direction,
}

impl Harmonic {
    /// ω = 1, events in either direction.
    pub fn unit() -> Self {
        Harmonic {
            omega: 1.0,
            direction: Direction::Either,
        }
    }

    /// The exact solution (x, v) at t from y(t0) = y0.
    pub fn exact(&self, t0: f64, y0: &[f64], t: f64) -> [f64; 2] {
        let w = self.omega;
        let (s, c) = (w * (t - t0)).sin_cos();
        [y0[0] * c + y0[1] / w * s, -y0[0] * w * s + y0[1] * c]
    }
}

impl OdeSystem for Harmonic {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = y[1];
        f[1] = -self.omega * self.omega * y[0];
    }
    fn event_count(&self) -> usize {
        1
    }
    fn events(&mut self, _t: f64, y: &[f64], g: &mut [f64]) {
        g[0] = y[0];
    }
    fn event_direction(&self, _index: usize) -> Direction {
        self.direction
    }
}

/// A body falling under constant gravity, y = (height, velocity), h'' = −g; event 0 is the
/// impact h = 0 (direction [`Direction::Falling`]). Bounces are the caller's impulsive reset
/// ([`FallingBody::bounce`]): this is the pattern of an impact in the arm model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FallingBody {
    /// Gravitational acceleration g (length/time²), > 0.
    pub gravity: f64,
    /// Coefficient of restitution e of [`bounce`](FallingBody::bounce), in [0, 1].
    pub restitution: f64,
}

impl FallingBody {
    /// The time after t0 at which a body at height h0 > 0 with velocity v0 hits h = 0:
    /// (v0 + sqrt(v0² + 2 g h0)) / g.
    pub fn impact_time(&self, t0: f64, h0: f64, v0: f64) -> f64 {
        t0 + (v0 + (v0 * v0 + 2.0 * self.gravity * h0).sqrt()) / self.gravity
    }

    /// The exact state (h, v) at t from (h0, v0) at t0 (free flight).
    pub fn exact(&self, t0: f64, y0: &[f64], t: f64) -> [f64; 2] {
        let dt = t - t0;
        [
            y0[0] + y0[1] * dt - 0.5 * self.gravity * dt * dt,
            y0[1] - self.gravity * dt,
        ]
    }

    /// The impulsive reset at an impact: h = 0, v ← −e·v.
    pub fn bounce(&self, y: &mut [f64]) {
        y[0] = 0.0;
        y[1] *= -self.restitution;
    }
}

impl OdeSystem for FallingBody {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = y[1];
        f[1] = -self.gravity;
    }
    fn event_count(&self) -> usize {
        1
    }
    fn events(&mut self, _t: f64, y: &[f64], g: &mut [f64]) {
        g[0] = y[0];
    }
    fn event_direction(&self, _index: usize) -> Direction {
        Direction::Falling
    }
}

/// y' = y²: from y(0) = 1 the solution 1/(1 − t) blows up at t = 1.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Blowup;

impl Blowup {
    /// The exact solution y0 / (1 − y0 (t − t0)).
    pub fn exact(t0: f64, y0: f64, t: f64) -> f64 {
        y0 / (1.0 - y0 * (t - t0))
    }
}

impl OdeSystem for Blowup {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = y[0] * y[0];
    }
}

/// y' = 1 until t = `at`, NaN afterwards: a right-hand side that fails.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NanAfter {
    /// Time from which f returns NaN.
    pub at: f64,
}

impl OdeSystem for NanAfter {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, _y: &[f64], f: &mut [f64]) {
        f[0] = if t < self.at { 1.0 } else { f64::NAN };
    }
}

/// Van der Pol's equation in the scaling of Hairer & Wanner (1996, Sect. IV.1, Eq. (1.5')),
/// the problem of Hairer's driver `dr1_radau5.f`:
/// y1' = y2, y2' = ((1 − y1²) y2 − y1)/ε; stiff for small ε (ε = 1e-6 in the driver, from
/// [`VanDerPol::Y0`] on [0, 2]). Written as Hairer's `FVPOL` / `JVPOL` (same operations).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VanDerPol {
    /// The stiffness parameter ε (dimensionless), > 0.
    pub epsilon: f64,
}

impl VanDerPol {
    /// Initial value of Hairer's driver: (2, −0.66) at t = 0.
    pub const Y0: [f64; 2] = [2.0, -0.66];

    /// The Jacobian ∂f/∂y at y (Hairer's `JVPOL`).
    pub fn jacobian(&self, y: &[f64], jac: &mut DMatrix<f64>) {
        jac[(0, 0)] = 0.0;
        jac[(0, 1)] = 1.0;
        jac[(1, 0)] = (-2.0 * y[0] * y[1] - 1.0) / self.epsilon;
        jac[(1, 1)] = (1.0 - y[0] * y[0]) / self.epsilon;
    }
}

impl OdeSystem for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = y[1];
        f[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / self.epsilon;
    }
}

/// Robertson's chemical reaction (Hairer & Wanner 1996, Sect. IV.1, Eq. (1.4)):
/// y1' = −0.04 y1 + 1e4 y2 y3, y3' = 3e7 y2², y2' = −y1' − y3', from (1, 0, 0); very stiff,
/// on [0, 1e11] in Hairer's tests; y1 + y2 + y3 = 1 is conserved. Written as Hairer's test
/// set (`F(2) = −F(1) − F(3)`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Robertson;

impl Robertson {
    /// Initial value (1, 0, 0) at t = 0.
    pub const Y0: [f64; 3] = [1.0, 0.0, 0.0];

    /// The Jacobian ∂f/∂y at y.
    pub fn jacobian(y: &[f64], jac: &mut DMatrix<f64>) {
        let prod1 = 1.0e4 * y[1];
        let prod2 = 1.0e4 * y[2];
        let prod3 = 6.0e7 * y[1];
        jac[(0, 0)] = -0.04;
        jac[(0, 1)] = prod2;
        jac[(0, 2)] = prod1;
        jac[(1, 0)] = 0.04;
        jac[(1, 1)] = -prod2 - prod3;
        jac[(1, 2)] = -prod1;
        jac[(2, 0)] = 0.0;
        jac[(2, 1)] = prod3;
        jac[(2, 2)] = 0.0;
    }
}

impl OdeSystem for Robertson {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = -0.04 * y[0] + 1.0e4 * y[1] * y[2];
        f[2] = 3.0e7 * y[1] * y[1];
        f[1] = -f[0] - f[2];
    }
}

/// The Prothero–Robinson problem y' = λ (y − φ(t)) + φ'(t) with φ = sin (Hairer & Wanner
/// 1996, Sect. IV.15, Eq. (15.8')): y = sin t from y(0) = 0, stiff for λ ≪ 0. The test of
/// the stage order (order reduction) of implicit Runge–Kutta methods.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProtheroRobinson {
    /// λ (1/units of t), < 0 for a stiff problem.
    pub lambda: f64,
}

impl ProtheroRobinson {
    /// The exact solution sin t (from y(0) = 0).
    pub fn exact(t: f64) -> f64 {
        t.sin()
    }

    /// The Jacobian ∂f/∂y = λ.
    pub fn jacobian(&self, jac: &mut DMatrix<f64>) {
        jac[(0, 0)] = self.lambda;
    }
}

impl OdeSystem for ProtheroRobinson {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
        f[0] = self.lambda * (y[0] - t.sin()) + t.cos();
    }
}
