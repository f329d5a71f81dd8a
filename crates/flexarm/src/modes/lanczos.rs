//! The lowest modes of a large banded generalized eigenproblem K x = ω² M x by
//! shift-and-invert Lanczos: O(N) per step instead of the dense solver's O(N³).
//!
//! K is symmetric positive definite and banded (factorized once by band Cholesky); M is
//! symmetric positive definite, given by its product (banded, or banded plus a rank-one
//! term, as the free hub's condensed mass M_w − c cᵀ/J₀). The operator K⁻¹M is
//! self-adjoint in the M inner product with eigenvalues θ = 1/ω², the largest of which
//! (the lowest frequencies) Lanczos finds first. The recurrence
//!
//!   w = K⁻¹M q_j − α_j q_j − β_{j−1} q_{j−1},  α_j = q_jᵀM K⁻¹M q_j,  β_j = ‖w‖_M,
//!   q_{j+1} = w/β_j,
//!
//! builds the tridiagonal T_j = tridiag(β, α, β) with K⁻¹M Q_j = Q_j T_j + β_j q_{j+1} e_jᵀ.
//! Every new vector is M-reorthogonalized twice against all previous ones ("twice is
//! enough", Parlett, *The Symmetric Eigenvalue Problem*, 1998, Sect. 6.9), so no spurious
//! copies appear. A Ritz pair (θ, Q s) of T_j has the residual norm ‖K⁻¹M x − θ x‖_M =
//! β_j |s_j| (Parlett, Sect. 13.2); the iteration stops when that is below 1e-13 θ for the
//! wanted pairs. The frequencies returned are the Rayleigh quotients xᵀKx / xᵀMx of the
//! M-normalized Ritz vectors, accurate to the square of the residual.
//!
//! Checked in the tests against the dense solver ([`super::fe_modes`]) on the clamped and
//! the free-hub problems: frequencies to 1e-12 relative, shapes to 1e-9.

use crate::beam::{BandedError, SymBand};
use nalgebra::{DMatrix, SymmetricEigen};

/// Lowest eigenpairs found.
#[derive(Debug, Clone)]
pub(crate) struct LowestModes {
    /// ω², ascending.
    pub omega2: Vec<f64>,
    /// M-orthonormal shapes, one per ω².
    pub shapes: Vec<Vec<f64>>,
}

/// Why the Lanczos iteration failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub(crate) enum LanczosError {
    /// K is not positive definite.
    #[error("stiffness matrix: {0}")]
    Stiffness(#[from] BandedError),
    /// More modes asked than the problem has.
    #[error("{requested} modes asked of a problem of size {size}")]
    TooManyModes { requested: usize, size: usize },
    /// The iteration did not converge within its step budget.
    #[error("Lanczos did not converge for {count} modes in {steps} steps")]
    NoConvergence { count: usize, steps: usize },
}

/// The `count` lowest eigenpairs of K x = ω² M x, with `mass(x, y)` writing y = M x.
pub(crate) fn lowest_modes(
    stiffness: &SymBand,
    mass: &dyn Fn(&[f64], &mut [f64]),
    count: usize,
) -> Result<LowestModes, LanczosError> {
    let n = stiffness.n();
    if count > n || count == 0 {
        return Err(LanczosError::TooManyModes {
            requested: count,
            size: n,
        });
    }
    let chol = stiffness.cholesky()?;
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    // A start vector with a component in every mode: a smooth ramp plus an irregular
    // pattern (deterministic, so runs are repeatable).
    let mut q: Vec<f64> = (0..n)
        .map(|i| {
            1.0 + (i as f64 + 1.0) / n as f64 + 0.1 * ((i * 7919 % 104_729) as f64 / 104_729.0)
        })
        .collect();
    let mut mq = vec![0.0; n];
    mass(&q, &mut mq);
    let norm = dot(&q, &mq).sqrt();
    q.iter_mut().for_each(|v| *v /= norm);
    mq.iter_mut().for_each(|v| *v /= norm);
    let max_steps = n.min(3 * count + 40);
    let (mut qs, mut mqs) = (vec![q], vec![mq]);
    let (mut alpha, mut beta): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    let mut w = vec![0.0; n];
    let mut mw = vec![0.0; n];
    loop {
        let j = alpha.len();
        w.copy_from_slice(&mqs[j]);
        chol.solve_in_place(&mut w);
        let a = dot(&mqs[j], &w);
        for (wi, qi) in w.iter_mut().zip(&qs[j]) {
            *wi -= a * qi;
        }
        if j > 0 {
            let b = beta[j - 1];
            for (wi, qi) in w.iter_mut().zip(&qs[j - 1]) {
                *wi -= b * qi;
            }
        }
        for _ in 0..2 {
            for (qi, mqi) in qs.iter().zip(&mqs) {
                let c = dot(mqi, &w);
                for (wi, qv) in w.iter_mut().zip(qi) {
                    *wi -= c * qv;
                }
            }
        }
        alpha.push(a);
        mass(&w, &mut mw);
        let b = dot(&w, &mw).max(0.0).sqrt();
        let steps = j + 1;
        let exhausted = steps == n || b <= 1e-14 * alpha[0].abs();
        if exhausted && steps < count {
            // An invariant subspace smaller than the count: the start vector misses modes.
            return Err(LanczosError::NoConvergence { count, steps });
        }
        if steps >= count && (steps % 5 == 0 || steps >= max_steps || exhausted) {
            let mut t = DMatrix::zeros(steps, steps);
            for i in 0..steps {
                t[(i, i)] = alpha[i];
                if i + 1 < steps {
                    t[(i, i + 1)] = beta[i];
                    t[(i + 1, i)] = beta[i];
                }
            }
            let eig = SymmetricEigen::new(t);
            let mut order: Vec<usize> = (0..steps).collect();
            order.sort_by(|&x, &y| eig.eigenvalues[y].total_cmp(&eig.eigenvalues[x]));
            let wanted = &order[..count];
            let converged = exhausted
                || wanted.iter().all(|&i| {
                    let theta = eig.eigenvalues[i];
                    b * eig.eigenvectors[(steps - 1, i)].abs() <= 1e-13 * theta.abs()
                });
            if converged {
                let mut modes: Vec<(f64, Vec<f64>)> = wanted
                    .iter()
                    .map(|&i| {
                        let mut x = vec![0.0; n];
                        for (l, ql) in qs.iter().enumerate().take(steps) {
                            let s = eig.eigenvectors[(l, i)];
                            for (xv, qv) in x.iter_mut().zip(ql) {
                                *xv += s * qv;
                            }
                        }
                        let mut mx = vec![0.0; n];
                        mass(&x, &mut mx);
                        let norm = dot(&x, &mx).sqrt();
                        x.iter_mut().for_each(|v| *v /= norm);
                        let mut kx = vec![0.0; n];
                        stiffness.mul_vec(&x, &mut kx);
                        (dot(&x, &kx), x)
                    })
                    .collect();
                modes.sort_by(|a, b| a.0.total_cmp(&b.0));
                return Ok(LowestModes {
                    omega2: modes.iter().map(|m| m.0).collect(),
                    shapes: modes.into_iter().map(|m| m.1).collect(),
                });
            }
            if steps >= max_steps || exhausted {
                return Err(LanczosError::NoConvergence { count, steps });
            }
        }
        beta.push(b);
        let qn: Vec<f64> = w.iter().map(|v| v / b).collect();
        let mqn: Vec<f64> = mw.iter().map(|v| v / b).collect();
        qs.push(qn);
        mqs.push(mqn);
    }
}
