//! The linear algebra of an implicit (stiff) integrator on the arm: the Jacobian of the
//! first-order equations and O(N) solves with γI − J, for real and complex γ.
//!
//! # The Newton matrix
//! The state is y = (q, v, W, A) with q = (q1, d), v = (q̇1, ḋ) (n entries each) and the
//! two quadratures W, A of [`simulate`](super::simulate). Its right-hand side is
//! f = (v, a(q, v), Ẇ, τ), the accelerations a solving R(q, v, a) = 0 with the residual
//! of Lagrange's equations ([`equations`](super::equations), A = 0, M_w or M_w − K_G by
//! model, δ = dᵀA d):
//!
//!   R₀ = (J0 + δ) a₀ + cᵀa_e − τ(q1, q̇1) + 2 q̇1 (A d)ᵀḋ
//!   R_e = c a₀ + M_w a_e + K d + C ḋ − q̇1² A d.
//!
//! With K_q = ∂R/∂q and C_v = ∂R/∂v at the current accelerations (so the ∂M/∂q·a term of
//! the configuration-dependent hub entry is in K_q), ∂a/∂q = −M⁻¹K_q and
//! ∂a/∂v = −M⁻¹C_v. In relative coordinates:
//!
//!   K_q: row 0 = (−τ_q, 2 a₀ (A d)ᵀ + 2 q̇1 (A ḋ)ᵀ), rows e = (0, K − q̇1² A);
//!   C_v: row 0 = (2 (A d)ᵀḋ − τ_v, 2 q̇1 (A d)ᵀ),   rows e = (−2 q̇1 A d, C),
//!
//! τ_q = ∂τ/∂q1 (the PD stiffness, negated), τ_v = ∂τ/∂q̇1 (PD damping and viscous friction,
//! negated). Writing x = (x_q, x_v, x_W, x_A) and r likewise, (γI − J)x = r reads
//! γ x_q − x_v = r_q and M⁻¹K_q x_q + (γ + M⁻¹C_v) x_v = r_v; eliminating x_v:
//!
//!   G(γ) x_q = M r_v + (γ M + C_v) r_q,   G(γ) = γ² M + γ C_v + K_q,   x_v = γ x_q − r_q,
//!
//! an n×n matrix with a banded elastic block G_ee = γ²M_w + γC + K − q̇1²A (symmetric,
//! half-bandwidth that of the FE matrices) bordered by one dense row and column (the hub).
//! It is solved by bordering: G_ee⁻¹ on the hub column once per factorization, then per
//! solve one banded solve and a scalar Schur complement, O(N) in all. The banded block is
//! factorized as L D Lᵀ without pivoting. For real γ > 0 and small steps it is dominated by
//! γ² M_w (symmetric positive definite); for RADAU5's complex γ = α + iβ (α, β > 0) its
//! imaginary part 2αβ M_w + βC is positive definite, and elimination without pivoting is
//! then stable (Higham, "Factorizing complex symmetric matrices with positive definite real
//! and imaginary parts", Math. Comp. 67 (1998) 1591–1599). A zero or non-finite pivot is
//! reported as singular (the integrator then shortens the step).
//!
//! A stuck joint or a prescribed hub motion fixes a₀: the hub rows of J are (e_{v1}ᵀ, 0),
//! so x_{v1} = r_{v1}/γ, x_{q1} = (r_{q1} + x_{v1})/γ, and the elastic rows alone remain:
//! G_ee x_{q,e} = M_w r_{v,e} + (γ M_w + C) r_{q,e} + 2 q̇1 (A d) x_{v1}.
//!
//! The quadratures do not feed back: x_W = (r_W + ∇Ẇ·(x_q, x_v))/γ and x_A likewise,
//! with Ẇ = τ q̇1 − ḋᵀCḋ and τ differentiated where it is a law of the state (control,
//! slip friction); the holding torque of a stuck or driven joint is treated as constant
//! (a simplified Newton iteration needs only an approximate Jacobian).
//!
//! Checked in the tests against a dense Jacobian by central differences of the
//! right-hand side and a dense LU solve, for every model and joint mode.

use super::cable::{CableDrive, CableSystem};
use super::equations::{ArmEquations, Model};
use super::settings::HubMotion;
use super::simulate::{ArmSystem, Emitted, Joint, PropagateError, Propagator};
use crate::friction::JointMode;
use crate::integrate::{
    Direction, OdeSystem, Radau5Options, Radau5Stepper, SampleClock, SingularMatrix, Stats,
    StiffSystem, Stop,
};
use nalgebra::Complex;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// A zero or non-finite pivot in the factorization of the Newton matrix.
type Singular = SingularMatrix;

/// The scalars of the two factorizations (real, complex).
pub(crate) trait Field:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Mul<f64, Output = Self>
    + AddAssign
    + SubAssign
    + From<f64>
{
    /// Whether this pivot is usable (finite and not negligible against `scale`).
    fn usable_pivot(self, scale: f64) -> bool;
}

impl Field for f64 {
    fn usable_pivot(self, scale: f64) -> bool {
        self.is_finite() && self.abs() > 1e-300_f64.max(scale * f64::EPSILON * 1e-3)
    }
}

impl Field for Complex<f64> {
    fn usable_pivot(self, scale: f64) -> bool {
        let m = self.norm();
        m.is_finite() && m > 1e-300_f64.max(scale * f64::EPSILON * 1e-3)
    }
}

/// L D Lᵀ of a symmetric band matrix (no pivoting), stored by rows of its lower band:
/// `band[i*(kd+1) + t]` holds entry (i, i−t); after factoring, L(i, i−t) for t ≥ 1 and
/// D(i) at t = 0.
#[derive(Debug, Clone)]
pub(crate) struct BandLdl<T> {
    n: usize,
    kd: usize,
    band: Vec<T>,
}

impl<T: Field> BandLdl<T> {
    fn new(n: usize, kd: usize) -> Self {
        Self {
            n,
            kd,
            band: vec![T::from(0.0); n * (kd + 1)],
        }
    }

    /// Factorizes in place the matrix held in `band`; `scale` is its largest magnitude.
    fn factor(&mut self, scale: f64) -> Result<(), Singular> {
        let (n, kd) = (self.n, self.kd);
        let w = kd + 1;
        for j in 0..n {
            let lo = j.saturating_sub(kd);
            // L(j, k) for k in lo..j, by rows: s = A(j,k) − Σ_m L(j,m) D(m) L(k,m).
            for k in lo..j {
                let mut s = self.band[j * w + (j - k)];
                for m in lo.max(k.saturating_sub(kd))..k {
                    s -= self.band[j * w + (j - m)] * self.band[m * w] * self.band[k * w + (k - m)];
                }
                self.band[j * w + (j - k)] = s / self.band[k * w];
            }
            let mut d = self.band[j * w];
            for m in lo..j {
                let l = self.band[j * w + (j - m)];
                d -= l * l * self.band[m * w];
            }
            if !d.usable_pivot(scale) {
                return Err(SingularMatrix);
            }
            self.band[j * w] = d;
        }
        Ok(())
    }

    /// Solves L D Lᵀ x = b in place.
    fn solve(&self, b: &mut [T]) {
        let (n, kd) = (self.n, self.kd);
        let w = kd + 1;
        for i in 0..n {
            let mut s = b[i];
            for k in i.saturating_sub(kd)..i {
                s -= self.band[i * w + (i - k)] * b[k];
            }
            b[i] = s;
        }
        for i in 0..n {
            b[i] = b[i] / self.band[i * w];
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for m in i + 1..n.min(i + kd + 1) {
                s -= self.band[m * w + (m - i)] * b[m];
            }
            b[i] = s;
        }
    }
}

/// One factorization of G(γ): the banded block, and for a free hub the bordering data.
#[derive(Debug, Clone)]
pub(crate) struct Factor<T> {
    gamma: T,
    ldl: BandLdl<T>,
    /// Free hub: G_ee⁻¹w (the hub column solved), the Schur complement g₀₀ − uᵀG_ee⁻¹w,
    /// and the hub row u.
    border: Option<(Vec<T>, T, Vec<T>)>,
    /// Scratch of the solves (n, n − 1, n − 1 entries): no allocation per solve.
    scratch: (Vec<T>, Vec<T>, Vec<T>),
}

/// The linearization of the arm at one state; factorizations of G(γ) and solves with
/// γI − J (see the module docs).
#[derive(Debug, Clone)]
pub(crate) struct ArmNewton {
    n: usize,
    kd: usize,
    /// Elastic blocks (size n − 1, lower band storage): M_w, K, and A (zero for `linear`).
    mw: Vec<f64>,
    k: Vec<f64>,
    a: Vec<f64>,
    /// Damping coefficients (α 1/s, β s) of C = α M_w + β K.
    alpha: f64,
    beta: f64,
    /// c (elastic entries of the hub column of M) and J0 = rᵀM₀r.
    c: Vec<f64>,
    j0: f64,
    // The linearization point.
    locked: bool,
    q1dot: f64,
    a0: f64,
    delta: f64,
    ddot: Vec<f64>,
    ad: Vec<f64>,
    adot: Vec<f64>,
    cddot: Vec<f64>,
    tau: f64,
    tau_q: f64,
    tau_v: f64,
    scratch: Vec<f64>,
    pub(crate) real: Option<Factor<f64>>,
    pub(crate) complex: Option<Factor<Complex<f64>>>,
    complex_rhs: Vec<Complex<f64>>,
}

/// y = B x for a band block B in lower band storage (size len(x)).
fn band_mul<T: Field>(band: &[f64], kd: usize, x: &[T], y: &mut [T]) {
    let n = x.len();
    let w = kd + 1;
    for i in 0..n {
        let mut s = x[i] * band[i * w];
        for t in 1..=kd.min(i) {
            s += x[i - t] * band[i * w + t];
        }
        for t in 1..=kd.min(n - 1 - i) {
            s += x[i + t] * band[(i + t) * w + t];
        }
        y[i] = s;
    }
}

/// y = A x + β B z for band blocks A, B of the same shape (one pass over both).
fn band_mul2<T: Field>(a: &[f64], bm: &[f64], kd: usize, x: &[T], z: &[T], beta: f64, y: &mut [T]) {
    let n = x.len();
    let w = kd + 1;
    for i in 0..n {
        let (ai, bi) = (&a[i * w..(i + 1) * w], &bm[i * w..(i + 1) * w]);
        let mut s = x[i] * ai[0];
        let mut u = z[i] * bi[0];
        for t in 1..=kd.min(i) {
            s += x[i - t] * ai[t];
            u += z[i - t] * bi[t];
        }
        for t in 1..=kd.min(n - 1 - i) {
            s += x[i + t] * a[(i + t) * w + t];
            u += z[i + t] * bm[(i + t) * w + t];
        }
        y[i] = s + u * beta;
    }
}

fn dot<T: Field>(a: &[f64], x: &[T]) -> T {
    a.iter().zip(x).fold(T::from(0.0), |s, (p, q)| s + *q * *p)
}

impl ArmNewton {
    /// The constant parts, from the assembled equations.
    pub(crate) fn new(eq: &ArmEquations) -> Self {
        let n = eq.dofs();
        let ne = n - 1;
        let base = eq.base_mass();
        let kd = base.kd();
        let w = kd + 1;
        let (mut mw, mut k, mut a) = (vec![0.0; ne * w], vec![0.0; ne * w], vec![0.0; ne * w]);
        for i in 0..ne {
            for t in 0..=kd.min(i) {
                let (gi, gj) = (i + 1, i + 1 - t);
                // M₀ restricted to the elastic coordinates is M_w (M_b and the tip mass).
                let m = base.get(gi, gj);
                mw[i * w + t] = m;
                k[i * w + t] = eq.stiffness().get(gi, gj);
                a[i * w + t] = match eq.model() {
                    Model::Linear | Model::GeometricallyExact => 0.0,
                    Model::Paper => m,
                    Model::Stiffened => m - eq.geometric().map_or(0.0, |g| g.get(gi, gj)),
                };
            }
        }
        // In relative coordinates the hub column of M is M₀ r (T e₀ = r), its hub entry J0.
        let r = eq.rigid_rotation();
        let mut m0r = vec![0.0; n];
        base.mul_vec(r, &mut m0r);
        let j0 = r.iter().zip(&m0r).map(|(a, b)| a * b).sum();
        let (alpha, beta) = eq.damping().map_or((0.0, 0.0), |c| {
            (c.mass_coefficient, c.stiffness_coefficient)
        });
        Self {
            n,
            kd,
            mw,
            k,
            a,
            alpha,
            beta,
            c: m0r[1..].to_vec(),
            j0,
            locked: false,
            q1dot: 0.0,
            a0: 0.0,
            delta: 0.0,
            ddot: vec![0.0; ne],
            ad: vec![0.0; ne],
            adot: vec![0.0; ne],
            cddot: vec![0.0; ne],
            tau: 0.0,
            tau_q: 0.0,
            tau_v: 0.0,
            scratch: vec![0.0; ne],
            real: None,
            complex: None,
            complex_rhs: Vec::new(),
        }
    }

    /// Linearizes at y with f(t, y) = `fy`, in the system's current joint mode. Drops
    /// the factorizations of the previous linearization.
    pub(crate) fn linearize(&mut self, sys: &ArmSystem, y: &[f64], fy: &[f64]) {
        let n = self.n;
        let (q, v) = (&y[..n], &y[n..2 * n]);
        let d = &q[1..];
        self.ddot.copy_from_slice(&v[1..]);
        self.q1dot = v[0];
        self.a0 = fy[n];
        band_mul(&self.a, self.kd, d, &mut self.ad);
        band_mul(&self.a, self.kd, &self.ddot, &mut self.adot);
        self.delta = dot(d, &self.ad);
        band_mul(&self.mw, self.kd, &self.ddot, &mut self.cddot);
        band_mul(&self.k, self.kd, &self.ddot, &mut self.scratch);
        for (c, kk) in self.cddot.iter_mut().zip(&self.scratch) {
            *c = self.alpha * *c + self.beta * kk;
        }
        let (kp, kv) = sys.control.map_or((0.0, 0.0), |c| (c.stiffness, c.damping));
        let (locked, viscous) = match sys.joint {
            Joint::Free => (false, 0.0),
            Joint::Friction(JointMode::Slip(_)) => (false, sys.friction.map_or(0.0, |f| f.viscous)),
            Joint::Friction(JointMode::Stick) | Joint::Held(_) | Joint::Driven => (true, 0.0),
        };
        self.locked = locked;
        self.tau_q = if locked { 0.0 } else { -kp };
        self.tau_v = if locked { 0.0 } else { -kv - viscous };
        self.tau = fy[2 * n + 1];
    }

    /// Factorizes G(γ) at the current linearization.
    pub(crate) fn factor<T: Field>(
        &self,
        gamma: T,
        gamma_abs: f64,
        previous: Option<Factor<T>>,
    ) -> Result<Factor<T>, Singular> {
        let (n, kd) = (self.n, self.kd);
        let ne = n - 1;
        let w = kd + 1;
        let w2 = self.q1dot * self.q1dot;
        let g2 = gamma * gamma;
        let zero = T::from(0.0);
        let (mut ldl, old_border, scratch) = match previous {
            Some(f) => (f.ldl, f.border, f.scratch),
            None => (
                BandLdl::new(ne, kd),
                None,
                (vec![zero; n], vec![zero; ne], vec![zero; ne]),
            ),
        };
        let mut scale = 0.0f64;
        for i in 0..ne {
            for t in 0..=kd.min(i) {
                let idx = i * w + t;
                let (m, k) = (self.mw[idx], self.k[idx]);
                let damp = self.alpha * m + self.beta * k;
                let stiff = k - w2 * self.a[idx];
                ldl.band[idx] = g2 * m + gamma * damp + T::from(stiff);
                scale = scale
                    .max(gamma_abs * gamma_abs * m.abs() + gamma_abs * damp.abs() + stiff.abs());
            }
        }
        ldl.factor(scale)?;
        let border = if self.locked {
            None
        } else {
            // Hub column w = γ²c − 2γq̇1 A d; row u = γ²c + (2γq̇1 + 2a₀) A d + 2q̇1 Aḋ.
            let two_w = gamma * (2.0 * self.q1dot);
            let (mut col, mut row) = match old_border {
                Some((c, _, r)) => (c, r),
                None => (vec![zero; ne], vec![zero; ne]),
            };
            for i in 0..ne {
                col[i] = g2 * self.c[i] - two_w * self.ad[i];
                row[i] = g2 * self.c[i]
                    + (two_w + T::from(2.0 * self.a0)) * self.ad[i]
                    + T::from(2.0 * self.q1dot * self.adot[i]);
            }
            ldl.solve(&mut col);
            let ad_ddot: f64 = dot(&self.ad, &self.ddot);
            let g00 = g2 * (self.j0 + self.delta) + gamma * (2.0 * ad_ddot - self.tau_v)
                - T::from(self.tau_q);
            let schur = row.iter().zip(&col).fold(g00, |s, (u, y)| s - *u * *y);
            let hub_scale = gamma_abs * gamma_abs * (self.j0 + self.delta.abs())
                + gamma_abs * (2.0 * ad_ddot - self.tau_v).abs()
                + self.tau_q.abs();
            if !schur.usable_pivot(hub_scale) {
                return Err(SingularMatrix);
            }
            Some((col, schur, row))
        };
        Ok(Factor {
            gamma,
            ldl,
            border,
            scratch,
        })
    }

    /// Solves (γI − J) x = r in place (r = (r_q, r_v, r_W, r_A), length 2n + 2, and the
    /// object's (r_c, r_ċ) with re-contact on, length 2n + 6).
    pub(crate) fn solve<T: Field>(&self, f: &mut Factor<T>, r: &mut [T]) {
        let n = self.n;
        let ne = n - 1;
        let g = f.gamma;
        let (rq, rest) = r.split_at_mut(n);
        let (rv, rwa) = rest.split_at_mut(n);
        let (s, b, t) = &mut f.scratch;
        // s = r_v + γ r_q; b_e = M_w (s_e + α r_q,e) + K β r_q,e = M_w s_e + C r_q,e (+ hub
        // terms below), one pass over both bands.
        for ((si, v), q) in s.iter_mut().zip(rv.iter()).zip(rq.iter()) {
            *si = *v + g * *q;
        }
        for (ti, (si, q)) in t.iter_mut().zip(s[1..].iter().zip(&rq[1..])) {
            *ti = *si + *q * self.alpha;
        }
        band_mul2(&self.mw, &self.k, self.kd, t, &rq[1..], self.beta, b);
        let (s, b) = (&*s, &mut *b);
        let (xq0, xv0);
        match &f.border {
            None => {
                xv0 = rv[0] / g;
                xq0 = (rq[0] + xv0) / g;
                let k = xv0 * (2.0 * self.q1dot);
                for (bi, a) in b.iter_mut().zip(&self.ad) {
                    *bi += k * *a;
                }
                f.ldl.solve(b);
            }
            Some((col, schur, row)) => {
                let ad_ddot: f64 = dot(&self.ad, &self.ddot);
                let k = rq[0] * (-2.0 * self.q1dot);
                for ((bi, a), c) in b.iter_mut().zip(&self.ad).zip(&self.c) {
                    *bi += s[0] * *c + k * *a;
                }
                let b0 = s[0] * (self.j0 + self.delta)
                    + dot(&self.c, &s[1..])
                    + rq[0] * (2.0 * ad_ddot - self.tau_v)
                    + dot(&self.ad, &rq[1..]) * (2.0 * self.q1dot);
                f.ldl.solve(b);
                let ub = row
                    .iter()
                    .zip(b.iter())
                    .fold(T::from(0.0), |acc, (u, y)| acc + *u * *y);
                xq0 = (b0 - ub) / *schur;
                for (bi, ci) in b.iter_mut().zip(col.iter()) {
                    *bi -= xq0 * *ci;
                }
                xv0 = g * xq0 - rq[0];
            }
        }
        // x_q = (xq0, b); x_v = γ x_q − r_q.
        let mut grad_w =
            xq0 * (self.tau_q * self.q1dot) + xv0 * (self.tau + self.tau_v * self.q1dot);
        for i in 0..ne {
            let xv = g * b[i] - rq[i + 1];
            grad_w -= xv * (2.0 * self.cddot[i]);
            rv[i + 1] = xv;
            rq[i + 1] = b[i];
        }
        rq[0] = xq0;
        rv[0] = xv0;
        rwa[0] = (rwa[0] + grad_w) / g;
        rwa[1] = (rwa[1] + xq0 * self.tau_q + xv0 * self.tau_v) / g;
        // The free object's (c, ċ) with re-contact on (`dynamics::recontact`): ċ' = c̈ is 0
        // in flight (its dependence on the state while held is left to the simplified
        // Newton iteration), c' = ċ.
        if rwa.len() == 6 {
            for k in 0..2 {
                let xv = rwa[4 + k] / g;
                rwa[4 + k] = xv;
                rwa[2 + k] = (rwa[2 + k] + xv) / g;
            }
        }
    }

    /// Factorizes fac·I − J (real).
    pub(crate) fn factor_real(&mut self, fac: f64) -> Result<(), Singular> {
        let previous = self.real.take();
        self.real = Some(self.factor(fac, fac.abs(), previous)?);
        Ok(())
    }

    /// Factorizes (α + iβ)I − J.
    pub(crate) fn factor_complex(&mut self, alpha: f64, beta: f64) -> Result<(), Singular> {
        let g = Complex::new(alpha, beta);
        let previous = self.complex.take();
        self.complex = Some(self.factor(g, g.norm(), previous)?);
        Ok(())
    }

    /// Solves with the real factor in place.
    pub(crate) fn solve_real(&mut self, b: &mut [f64]) {
        let mut f = self.real.take().expect("factor_real before solve_real");
        self.solve(&mut f, b);
        self.real = Some(f);
    }

    /// Solves with the complex factor in place, b = re + i·im.
    pub(crate) fn solve_complex(&mut self, re: &mut [f64], im: &mut [f64]) {
        let mut f = self
            .complex
            .take()
            .expect("factor_complex before solve_complex");
        let mut b = std::mem::take(&mut self.complex_rhs);
        b.clear();
        b.extend(re.iter().zip(im.iter()).map(|(a, b)| Complex::new(*a, *b)));
        self.solve(&mut f, &mut b);
        for ((r, i), z) in re.iter_mut().zip(im.iter_mut()).zip(&b) {
            *r = z.re;
            *i = z.im;
        }
        self.complex = Some(f);
        self.complex_rhs = b;
    }
}

/// The Newton linear algebra of the link in use: the FE models' (this module), or the
/// geometrically exact link's ([`CableSystem`], its O(N) banded solves in p). For the
/// cable the quadratures W, A are solved as x = r/γ: they do not feed back, so a simplified
/// Newton iteration needs no more (their rows lag one iteration behind the state's).
/// Its hub law enters as a constant torque (the PD and viscous gains are left out of its
/// Jacobian: an approximate one, which only slows the iteration where they dominate).
pub(crate) enum LinkNewton {
    Fe(Box<ArmNewton>),
    Cable {
        system: Box<CableSystem>,
        real_gamma: f64,
        complex_gamma: Complex<f64>,
    },
}

impl LinkNewton {
    pub(crate) fn new(sys: &ArmSystem) -> Self {
        match &sys.cable {
            Some(c) => LinkNewton::Cable {
                system: Box::new(CableSystem::new(c.clone(), CableDrive::Torque(0.0))),
                real_gamma: 1.0,
                complex_gamma: Complex::new(1.0, 0.0),
            },
            None => LinkNewton::Fe(Box::new(ArmNewton::new(&sys.eq))),
        }
    }
}

/// The arm with its Newton linear algebra, as RADAU5 sees it.
pub(crate) struct StiffArm<'a> {
    pub sys: &'a mut ArmSystem,
    pub newton: &'a mut LinkNewton,
}

impl OdeSystem for StiffArm<'_> {
    fn dim(&self) -> usize {
        self.sys.dim()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        self.sys.rhs(t, y, dydt)
    }
    fn event_count(&self) -> usize {
        self.sys.event_count()
    }
    fn events(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
        self.sys.events(t, y, g)
    }
    fn event_direction(&self, index: usize) -> Direction {
        self.sys.event_direction(index)
    }
}

impl StiffSystem for StiffArm<'_> {
    fn jacobian(&mut self, t: f64, y: &[f64], fy: &[f64]) {
        match self.newton {
            LinkNewton::Fe(nw) => nw.linearize(self.sys, y, fy),
            LinkNewton::Cable { system, .. } => {
                let m = 2 * self.sys.n;
                system.drive = match self.sys.joint {
                    Joint::Free | Joint::Friction(JointMode::Slip(_)) => CableDrive::Torque(0.0),
                    // A held hub: q̈1 is given (its value does not enter the Jacobian).
                    Joint::Friction(JointMode::Stick) | Joint::Held(_) | Joint::Driven => {
                        CableDrive::Prescribed(HubMotion::Free)
                    }
                };
                system.jacobian(t, &y[..m], &fy[..m]);
            }
        }
    }
    fn factor_real(&mut self, fac: f64) -> Result<(), SingularMatrix> {
        match self.newton {
            LinkNewton::Fe(nw) => nw.factor_real(fac),
            LinkNewton::Cable {
                system, real_gamma, ..
            } => {
                *real_gamma = fac;
                system.factor_real(fac)
            }
        }
    }
    fn factor_complex(&mut self, alpha: f64, beta: f64) -> Result<(), SingularMatrix> {
        match self.newton {
            LinkNewton::Fe(nw) => nw.factor_complex(alpha, beta),
            LinkNewton::Cable {
                system,
                complex_gamma,
                ..
            } => {
                *complex_gamma = Complex::new(alpha, beta);
                system.factor_complex(alpha, beta)
            }
        }
    }
    fn solve_real(&mut self, b: &mut [f64]) {
        match self.newton {
            LinkNewton::Fe(nw) => nw.solve_real(b),
            LinkNewton::Cable {
                system, real_gamma, ..
            } => {
                let m = 2 * self.sys.n;
                system.solve_real(&mut b[..m]);
                for x in &mut b[m..] {
                    *x /= *real_gamma;
                }
            }
        }
    }
    fn solve_complex(&mut self, re: &mut [f64], im: &mut [f64]) {
        match self.newton {
            LinkNewton::Fe(nw) => nw.solve_complex(re, im),
            LinkNewton::Cable {
                system,
                complex_gamma,
                ..
            } => {
                let m = 2 * self.sys.n;
                system.solve_complex(&mut re[..m], &mut im[..m]);
                for (r, i) in re[m..].iter_mut().zip(&mut im[m..]) {
                    let z = Complex::new(*r, *i) / *complex_gamma;
                    (*r, *i) = (z.re, z.im);
                }
            }
        }
    }
}

/// RADAU5 on the arm: the stepper and the arm's Newton linear algebra.
pub(crate) struct Radau5Propagator {
    stepper: Radau5Stepper,
    newton: LinkNewton,
}

impl Radau5Propagator {
    pub(crate) fn new(
        options: Radau5Options,
        sys: &mut ArmSystem,
        t0: f64,
        y0: &[f64],
        t_end: f64,
    ) -> Result<Self, crate::integrate::IntegrateError> {
        let mut newton = LinkNewton::new(sys);
        let stepper = Radau5Stepper::new(
            options,
            &mut StiffArm {
                sys,
                newton: &mut newton,
            },
            t0,
            y0,
            t_end,
        )?;
        Ok(Self { stepper, newton })
    }
}

impl Propagator for Radau5Propagator {
    fn advance(
        &mut self,
        sys: &mut ArmSystem,
        clock: &mut SampleClock,
        on_sample: &mut dyn FnMut(f64, Emitted<'_>),
    ) -> Result<Stop, PropagateError> {
        let mut arm = StiffArm {
            sys,
            newton: &mut self.newton,
        };
        let on_sample = std::cell::RefCell::new(on_sample);
        Ok(self.stepper.advance_observed(
            &mut arm,
            clock,
            &mut |t, y| (*on_sample.borrow_mut())(t, Emitted::State(y)),
            &mut |t0, end, dense| (*on_sample.borrow_mut())(t0, Emitted::Step { end, dense }),
        )?)
    }
    fn time(&self) -> f64 {
        self.stepper.time()
    }
    fn set_step_budget(&mut self, steps: u64) {
        self.stepper.set_max_steps(steps);
    }
    fn state(&self) -> &[f64] {
        self.stepper.state()
    }
    fn restart(&mut self, sys: &mut ArmSystem, t: f64, y: &[f64]) -> Result<(), PropagateError> {
        let mut arm = StiffArm {
            sys,
            newton: &mut self.newton,
        };
        Ok(self.stepper.restart(&mut arm, t, y)?)
    }
    fn stats(&self) -> Stats {
        self.stepper.stats()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::equations::Damping;
    use crate::dynamics::settings::{Control, HubMotion};
    use crate::friction::Friction;
    use crate::integrate::OdeSystem;
    use crate::model::Arm;
    use nalgebra::{DMatrix, DVector};

    fn system(model: Model, joint: Joint, elements: usize) -> ArmSystem {
        let damping = Some(Damping {
            mass_coefficient: 0.3,
            stiffness_coefficient: 2e-4,
        });
        let eq = ArmEquations::new(&Arm::paper(), 0.2, elements, model, damping).unwrap();
        let friction = Some(Friction {
            coulomb_torque: 0.08,
            static_torque: 0.1,
            viscous: 0.02,
            stick_band: 1e-3,
        });
        let control = Some(Control {
            torque: 0.05,
            stiffness: 0.7,
            set_angle: 0.1,
            damping: 0.3,
        });
        let hub = match joint {
            Joint::Driven => HubMotion::SpinUp {
                spin_rate: 3.0,
                spin_up_time: 2.0,
            },
            _ => HubMotion::Free,
        };
        ArmSystem::new(eq, friction, control, hub, joint)
    }

    /// A state with deflections and rates of realistic size (m, rad, m/s, rad/s).
    fn state(n: usize) -> Vec<f64> {
        let mut y = vec![0.0; 2 * n + 2];
        for i in 0..n {
            let s = (i as f64 * 0.7).sin();
            y[i] = if i == 0 { 0.3 } else { 0.01 * s };
            y[n + i] = if i == 0 {
                1.7
            } else {
                0.05 * (i as f64 * 1.3).cos()
            };
        }
        y
    }

    /// ∂f/∂y by central differences.
    fn dense_jacobian(sys: &mut ArmSystem, t: f64, y: &[f64]) -> DMatrix<f64> {
        let m = y.len();
        let mut j = DMatrix::zeros(m, m);
        let (mut fp, mut fm) = (vec![0.0; m], vec![0.0; m]);
        for c in 0..m {
            let h = 1e-5 * y[c].abs().max(1e-2);
            let (mut yp, mut ym) = (y.to_vec(), y.to_vec());
            yp[c] += h;
            ym[c] -= h;
            sys.rhs(t, &yp, &mut fp);
            sys.rhs(t, &ym, &mut fm);
            for r in 0..m {
                j[(r, c)] = (fp[r] - fm[r]) / (2.0 * h);
            }
        }
        j
    }

    fn check(model: Model, joint: Joint) {
        let mut sys = system(model, joint, 6);
        let n = sys.n;
        let y = state(n);
        let t = 0.7;
        let mut fy = vec![0.0; 2 * n + 2];
        sys.rhs(t, &y, &mut fy);
        let jac = dense_jacobian(&mut sys, t, &y);
        let mut newton = ArmNewton::new(&sys.eq);
        newton.linearize(&sys, &y, &fy);
        let locked = matches!(joint, Joint::Driven | Joint::Friction(JointMode::Stick));
        // The quadratures' rows are exact only where the torque is a law of the state.
        let compared = if locked { 2 * n } else { 2 * n + 2 };
        let r: Vec<f64> = (0..2 * n + 2)
            .map(|i| ((i * 7 % 11) as f64 - 5.0) * 0.1)
            .collect();
        let m = r.len();
        // Backward error of the structured solution in the differenced equations, row by
        // row: |((γI − J)x − r)_i| ≤ tol (|γ||x_i| + Σ_j |J_ij||x_j| + |r_i|) (the forward
        // error of the dense solve would be amplified by the condition of γI − J).
        let check_rows = |g: Complex<f64>, x: &[Complex<f64>], r: &[Complex<f64>], what: &str| {
            for i in 0..compared {
                let mut res = g * x[i] - r[i];
                let mut size = g.norm() * x[i].norm() + r[i].norm();
                for j in 0..m {
                    res -= x[j] * jac[(i, j)];
                    size += jac[(i, j)].abs() * x[j].norm();
                }
                assert!(
                    res.norm() <= 1e-6 * size,
                    "{model:?} {joint:?} {what}: row {i}: residual {} of {size}",
                    res.norm()
                );
            }
        };
        let complex = |v: &[f64]| v.iter().map(|a| Complex::new(*a, 0.0)).collect::<Vec<_>>();
        for fac in [30.0, 3.0e3] {
            newton.factor_real(fac).unwrap();
            let mut x = r.clone();
            newton.solve_real(&mut x);
            check_rows(Complex::new(fac, 0.0), &complex(&x), &complex(&r), "real");
        }
        for (al, be) in [(20.0, 25.0), (2.0e3, 3.1e3)] {
            newton.factor_complex(al, be).unwrap();
            let (mut re, mut im) = (r.clone(), r.iter().map(|v| 0.5 - v).collect::<Vec<_>>());
            let rc: Vec<_> = re
                .iter()
                .zip(&im)
                .map(|(a, b)| Complex::new(*a, *b))
                .collect();
            newton.solve_complex(&mut re, &mut im);
            let x: Vec<_> = re
                .iter()
                .zip(&im)
                .map(|(a, b)| Complex::new(*a, *b))
                .collect();
            check_rows(Complex::new(al, be), &x, &rc, "complex");
        }
    }

    #[test]
    fn structured_solve_matches_a_dense_solve_with_the_differenced_jacobian() {
        for model in [Model::Linear, Model::Paper, Model::Stiffened] {
            for joint in [
                Joint::Free,
                Joint::Friction(JointMode::Slip(1)),
                Joint::Friction(JointMode::Slip(-1)),
                Joint::Friction(JointMode::Stick),
                Joint::Driven,
            ] {
                check(model, joint);
            }
        }
    }

    #[test]
    fn band_ldl_solves_a_complex_symmetric_system() {
        let (n, kd) = (9, 3);
        let mut f = BandLdl::<Complex<f64>>::new(n, kd);
        let entry = |i: usize, j: usize| {
            let d = i.abs_diff(j) as f64;
            Complex::new(4.0 / (1.0 + d) - 1.5, 2.0 / (1.0 + d * d))
        };
        let mut dense = DMatrix::<Complex<f64>>::zeros(n, n);
        for i in 0..n {
            for j in i.saturating_sub(kd)..=i {
                f.band[i * (kd + 1) + (i - j)] = entry(i, j);
                dense[(i, j)] = entry(i, j);
                dense[(j, i)] = entry(i, j);
            }
        }
        f.factor(4.0).unwrap();
        let b: Vec<Complex<f64>> = (0..n).map(|i| Complex::new(i as f64, 1.0)).collect();
        let mut x = b.clone();
        f.solve(&mut x);
        let want = dense.lu().solve(&DVector::from_vec(b)).unwrap();
        for i in 0..n {
            assert!((x[i] - want[i]).norm() < 1e-12, "{i}");
        }
    }
}
