//! The linear algebra of RADAU5's simplified Newton iteration, supplied by the system, and a
//! dense adapter for small systems.
//!
//! Each simplified Newton iteration of RADAU5 (see [`Radau5Stepper`](super::Radau5Stepper))
//! solves one real system with E1 = (u1/h)·I − J and one complex system with
//! E2 = ((α + iβ)/h)·I − J, where J = ∂f/∂y is kept over several steps. How J is stored and
//! factored is the system's business ([`StiffSystem`]): a flexible arm with thousands of
//! degrees of freedom has a banded Jacobian plus a rank-one hub coupling and solves both
//! systems in O(n) (banded LU plus Sherman–Morrison), where a dense LU would cost O(n³).
//! Small systems wrap themselves in [`DenseJacobian`] and need no linear algebra of their own.
//!
//! (A mass matrix M, M·y' = f, would replace I by M in E1, E2, in the Newton right-hand sides
//! and in the error estimate, as `radau5.f` does for IMAS = 1; it can be added as a further
//! trait method with the identity as default.)

use nalgebra::{Complex, DMatrix, DVector, DVectorViewMut, Dyn, LU};

use super::{Direction, OdeSystem};

/// A factorization met an exactly singular matrix (a zero pivot). RADAU5 then halves the
/// step and tries again, as `radau5.f` does (IER ≠ 0); the fifth time it gives up with
/// [`IntegrateError::SingularMatrix`](super::IntegrateError::SingularMatrix).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, thiserror::Error)]
#[error("the Newton matrix is singular")]
pub struct SingularMatrix;

/// The linear algebra of RADAU5's simplified Newton iteration, supplied by the system.
///
/// RADAU5 calls, in this order: [`jacobian`](Self::jacobian) (at the start of a step, when
/// the old J is not good enough), then [`factor_real`](Self::factor_real) and
/// [`factor_complex`](Self::factor_complex) (whenever h changed or J is new), then per Newton
/// iteration one [`solve_real`](Self::solve_real) and one
/// [`solve_complex`](Self::solve_complex), and one or two more `solve_real` per step for the
/// error estimate. The solves always use the most recent successful factorizations; those
/// always use the most recent Jacobian. Nothing here may allocate if the integration is to be
/// allocation-free.
pub trait StiffSystem: OdeSystem {
    /// Evaluates and keeps J = ∂f/∂y at (t, y); `fy` = f(t, y) (already computed, for finite
    /// differences).
    fn jacobian(&mut self, t: f64, y: &[f64], fy: &[f64]);

    /// Factors E1 = fac·I − J (fac = u1/h, real) and keeps the factors.
    ///
    /// # Errors
    /// [`SingularMatrix`] if E1 is singular (then no solve follows before the next
    /// successful factorization).
    fn factor_real(&mut self, fac: f64) -> Result<(), SingularMatrix>;

    /// Factors E2 = (alpha + i·beta)·I − J and keeps the factors.
    ///
    /// # Errors
    /// [`SingularMatrix`] if E2 is singular.
    fn factor_complex(&mut self, alpha: f64, beta: f64) -> Result<(), SingularMatrix>;

    /// Solves E1·x = b in place (`b` has length n).
    fn solve_real(&mut self, b: &mut [f64]);

    /// Solves E2·x = b in place, b = re + i·im (each of length n).
    fn solve_complex(&mut self, re: &mut [f64], im: &mut [f64]);
}

impl<S: StiffSystem + ?Sized> StiffSystem for &mut S {
    fn jacobian(&mut self, t: f64, y: &[f64], fy: &[f64]) {
        (**self).jacobian(t, y, fy)
    }
    fn factor_real(&mut self, fac: f64) -> Result<(), SingularMatrix> {
        (**self).factor_real(fac)
    }
    fn factor_complex(&mut self, alpha: f64, beta: f64) -> Result<(), SingularMatrix> {
        (**self).factor_complex(alpha, beta)
    }
    fn solve_real(&mut self, b: &mut [f64]) {
        (**self).solve_real(b)
    }
    fn solve_complex(&mut self, re: &mut [f64], im: &mut [f64]) {
        (**self).solve_complex(re, im)
    }
}

/// How [`DenseJacobian`] obtains J = ∂f/∂y.
pub trait JacobianSource<S> {
    /// Writes ∂f_i/∂y_j at (t, y) into `jac[(i, j)]`; `fy` = f(t, y). Returns the number of
    /// evaluations of f it made (0 for an analytic Jacobian).
    fn evaluate(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        fy: &[f64],
        jac: &mut DMatrix<f64>,
    ) -> u64;
}

/// Hairer's finite differences (`radau5.f`, IJAC = 0, full Jacobian): column j is
/// (f(t, y + δ_j e_j) − f(t, y)) / δ_j with δ_j = sqrt(uround · max(1e-5, |y_j|)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FiniteDifferences {
    /// The rounding unit in δ_j (radau5.f's UROUND). Default 1e-16.
    pub uround: f64,
}

impl Default for FiniteDifferences {
    fn default() -> Self {
        FiniteDifferences { uround: 1e-16 }
    }
}

impl<S: OdeSystem> JacobianSource<S> for FiniteDifferences {
    fn evaluate(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        fy: &[f64],
        jac: &mut DMatrix<f64>,
    ) -> u64 {
        let n = y.len();
        let mut yp = y.to_vec();
        let mut fp = vec![0.0; n];
        for j in 0..n {
            let ysafe = y[j];
            let delt = (self.uround * 1e-5_f64.max(ysafe.abs())).sqrt();
            yp[j] = ysafe + delt;
            sys.rhs(t, &yp, &mut fp);
            for i in 0..n {
                jac[(i, j)] = (fp[i] - fy[i]) / delt;
            }
            yp[j] = ysafe;
        }
        n as u64
    }
}

/// An analytic Jacobian: `jac(sys, t, y, J)` writes ∂f_i/∂y_j into `J[(i, j)]` (radau5.f's
/// IJAC = 1).
impl<S, F: FnMut(&mut S, f64, &[f64], &mut DMatrix<f64>)> JacobianSource<S> for F {
    fn evaluate(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        _fy: &[f64],
        jac: &mut DMatrix<f64>,
    ) -> u64 {
        self(sys, t, y, jac);
        0
    }
}

/// A small system with a dense Jacobian, factored by nalgebra's LU with partial pivoting:
/// the [`StiffSystem`] for test problems and small models.
///
/// Wraps an [`OdeSystem`] (its `rhs` and events are passed through) and a
/// [`JacobianSource`]: [`FiniteDifferences`] ([`DenseJacobian::finite_differences`]) or an
/// analytic closure ([`DenseJacobian::analytic`]). Each factorization allocates its n×n
/// matrix (nalgebra's LU takes ownership); O(n³) per factorization, so for large systems
/// implement [`StiffSystem`] directly.
///
/// ```
/// use flexarm::integrate::{DenseJacobian, Radau5Options, solve_radau5, samples::Decay};
///
/// let mut sys = DenseJacobian::analytic(Decay { lambda: 1e4 }, |s: &mut Decay, _t, _y, jac| {
///     jac[(0, 0)] = -s.lambda;
/// });
/// let (y, stats) = solve_radau5(Radau5Options::new(1e-8, 1e-8), &mut sys, 0.0, &[1.0], 1.0)?;
/// assert!(y[0].abs() < 1e-8);
/// assert!(stats.accepted < 100); // a stiff problem: no step-size limit by stability
/// # Ok::<(), flexarm::integrate::IntegrateError>(())
/// ```
#[derive(Debug)]
pub struct DenseJacobian<S, J = FiniteDifferences> {
    /// The wrapped system.
    pub system: S,
    source: J,
    jac: DMatrix<f64>,
    real: Option<LU<f64, Dyn, Dyn>>,
    complex: Option<LU<Complex<f64>, Dyn, Dyn>>,
    buffer: DVector<Complex<f64>>,
    fd_evaluations: u64,
}

impl<S: OdeSystem> DenseJacobian<S, FiniteDifferences> {
    /// J by Hairer's finite differences (uround = 1e-16, radau5.f's default).
    pub fn finite_differences(system: S) -> Self {
        Self::with_source(system, FiniteDifferences::default())
    }
}

impl<S: OdeSystem, F: FnMut(&mut S, f64, &[f64], &mut DMatrix<f64>)> DenseJacobian<S, F> {
    /// J from an analytic closure `jac(sys, t, y, J)` that writes ∂f_i/∂y_j into `J[(i, j)]`
    /// (J is n×n and zero before the first call; entries not written keep their values).
    pub fn analytic(system: S, jac: F) -> Self {
        Self::with_source(system, jac)
    }
}

impl<S: OdeSystem, J: JacobianSource<S>> DenseJacobian<S, J> {
    /// J from any [`JacobianSource`].
    pub fn with_source(system: S, source: J) -> Self {
        let n = system.dim();
        DenseJacobian {
            system,
            source,
            jac: DMatrix::zeros(n, n),
            real: None,
            complex: None,
            buffer: DVector::zeros(n),
            fd_evaluations: 0,
        }
    }

    /// The Jacobian of the last [`jacobian`](StiffSystem::jacobian) call.
    pub fn jacobian_matrix(&self) -> &DMatrix<f64> {
        &self.jac
    }

    /// Evaluations of f spent on finite differences (not in RADAU5's NFCN, as in
    /// `radau5.f`).
    pub fn fd_evaluations(&self) -> u64 {
        self.fd_evaluations
    }
}

impl<S: OdeSystem, J> OdeSystem for DenseJacobian<S, J> {
    fn dim(&self) -> usize {
        self.system.dim()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        self.system.rhs(t, y, dydt)
    }
    fn event_count(&self) -> usize {
        self.system.event_count()
    }
    fn events(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
        self.system.events(t, y, g)
    }
    fn event_direction(&self, index: usize) -> Direction {
        self.system.event_direction(index)
    }
}

impl<S: OdeSystem, J: JacobianSource<S>> StiffSystem for DenseJacobian<S, J> {
    fn jacobian(&mut self, t: f64, y: &[f64], fy: &[f64]) {
        self.fd_evaluations += self
            .source
            .evaluate(&mut self.system, t, y, fy, &mut self.jac);
    }

    fn factor_real(&mut self, fac: f64) -> Result<(), SingularMatrix> {
        let n = self.jac.nrows();
        // radau5.f, DECOMR (IJOB = 1): E1(i, j) = −J(i, j), E1(j, j) += FAC1.
        let e1 = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                -self.jac[(i, j)] + fac
            } else {
                -self.jac[(i, j)]
            }
        });
        let lu = LU::new(e1);
        let ok = lu.is_invertible();
        self.real = ok.then_some(lu);
        if ok { Ok(()) } else { Err(SingularMatrix) }
    }

    fn factor_complex(&mut self, alpha: f64, beta: f64) -> Result<(), SingularMatrix> {
        let n = self.jac.nrows();
        // DECOMC (IJOB = 1): E2R = −J + ALPHN·I, E2I = BETAN·I.
        let e2 = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                Complex::new(-self.jac[(i, j)] + alpha, beta)
            } else {
                Complex::new(-self.jac[(i, j)], 0.0)
            }
        });
        let lu = LU::new(e2);
        let ok = lu.is_invertible();
        self.complex = ok.then_some(lu);
        if ok { Ok(()) } else { Err(SingularMatrix) }
    }

    fn solve_real(&mut self, b: &mut [f64]) {
        let lu = self
            .real
            .as_ref()
            .expect("solve_real before a successful factor_real");
        let n = b.len();
        let mut v = DVectorViewMut::from_slice(b, n);
        lu.solve_mut(&mut v);
    }

    fn solve_complex(&mut self, re: &mut [f64], im: &mut [f64]) {
        let lu = self
            .complex
            .as_ref()
            .expect("solve_complex before a successful factor_complex");
        for (k, (r, i)) in re.iter().zip(im.iter()).enumerate() {
            self.buffer[k] = Complex::new(*r, *i);
        }
        lu.solve_mut(&mut self.buffer);
        for (k, (r, i)) in re.iter_mut().zip(im.iter_mut()).enumerate() {
            *r = self.buffer[k].re;
            *i = self.buffer[k].im;
        }
    }
}
