//! LU factorization with partial pivoting of a complex square matrix, stored as split real
//! and imaginary parts: the algorithm of nalgebra's `LU` (pivot by the largest
//! |Re| + |Im|, the first on ties; a zero column skipped; multipliers by the pivot's
//! reciprocal; column-wise updates) and of its `solve`, operation for operation, so that
//! the values are nalgebra's to the bit, up to the sign of a zero (nalgebra's complex
//! arithmetic also multiplies by the zero imaginary parts of 1, which can only flip the
//! sign of an exact zero). Checked so in `tests` on random matrices.
//!
//! Why not nalgebra's: its generic complex kernels took about four instructions per flop;
//! the paper run's slip-matrix eigenvectors (41 × 41) and the Newton refinements'
//! bordered matrices (42 × 42) were 3.7 M of a cold run's 40 M instructions, 2.5 M now.

use super::modal::C64;

/// P A = L U of an n × n complex matrix (L unit lower triangular).
#[derive(Debug, Clone)]
pub(super) struct ComplexLu {
    n: usize,
    /// L below the diagonal and U on and above it, by columns.
    re: Vec<f64>,
    im: Vec<f64>,
    /// The row swaps (i, pivot) in the order they were made.
    swaps: Vec<(usize, usize)>,
}

impl ComplexLu {
    /// Factors the n × n matrix `a(r, c)`.
    pub fn new(n: usize, a: impl Fn(usize, usize) -> C64) -> Self {
        let mut re = vec![0.0; n * n];
        let mut im = vec![0.0; n * n];
        for c in 0..n {
            for r in 0..n {
                let z = a(r, c);
                re[c * n + r] = z.re;
                im[c * n + r] = z.im;
            }
        }
        let mut swaps = Vec::new();
        for i in 0..n {
            let (col_re, col_im) = (&re[i * n..(i + 1) * n], &im[i * n..(i + 1) * n]);
            let mut piv = i;
            let mut best = col_re[i].abs() + col_im[i].abs();
            for r in i + 1..n {
                let v = col_re[r].abs() + col_im[r].abs();
                if v > best {
                    best = v;
                    piv = r;
                }
            }
            let (dr, di) = (col_re[piv], col_im[piv]);
            if dr == 0.0 && di == 0.0 {
                continue;
            }
            if piv != i {
                swaps.push((i, piv));
                // The whole rows: L's part, the pivot column and U's part.
                for c in 0..n {
                    re.swap(c * n + i, c * n + piv);
                    im.swap(c * n + i, c * n + piv);
                }
            }
            // 1/d as (1 + 0i)/d, then the multipliers l = a · (1/d).
            let norm = dr * dr + di * di;
            let (vr, vi) = (dr / norm, -di / norm);
            for r in i + 1..n {
                let (a, b) = (re[i * n + r], im[i * n + r]);
                re[i * n + r] = a * vr - b * vi;
                im[i * n + r] = b * vr + a * vi;
            }
            // Column k > i: rows below i += (−u_ik) l.
            let (left, right) = (re.split_at_mut((i + 1) * n), im.split_at_mut((i + 1) * n));
            let (l_re, l_im) = (&left.0[i * n + i + 1..], &right.0[i * n + i + 1..]);
            for (c_re, c_im) in left.1.chunks_exact_mut(n).zip(right.1.chunks_exact_mut(n)) {
                let (pr, pi) = (-c_re[i], -c_im[i]);
                axpy(&mut c_re[i + 1..], &mut c_im[i + 1..], l_re, l_im, pr, pi);
            }
        }
        Self { n, re, im, swaps }
    }

    /// x with A x = b, or None if U has a zero on its diagonal.
    pub fn solve(&self, b: &[C64]) -> Option<Vec<C64>> {
        let n = self.n;
        let (mut xr, mut xi): (Vec<f64>, Vec<f64>) = b.iter().map(|z| (z.re, z.im)).unzip();
        for &(i, p) in &self.swaps {
            xr.swap(i, p);
            xi.swap(i, p);
        }
        // L y = P b (unit diagonal), by columns.
        for i in 0..n.saturating_sub(1) {
            let (cr, ci) = (-xr[i], -xi[i]);
            let (l_re, l_im) = (
                &self.re[i * n + i + 1..(i + 1) * n],
                &self.im[i * n + i + 1..(i + 1) * n],
            );
            axpy(&mut xr[i + 1..], &mut xi[i + 1..], l_re, l_im, cr, ci);
        }
        // U x = y, by columns from the last.
        for i in (0..n).rev() {
            let (dr, di) = (self.re[i * n + i], self.im[i * n + i]);
            if dr == 0.0 && di == 0.0 {
                return None;
            }
            let norm = dr * dr + di * di;
            let (br, bi) = (xr[i], xi[i]);
            let (cr, ci) = ((br * dr + bi * di) / norm, (bi * dr - br * di) / norm);
            xr[i] = cr;
            xi[i] = ci;
            let (cr, ci) = (-cr, -ci);
            let (u_re, u_im) = (&self.re[i * n..i * n + i], &self.im[i * n..i * n + i]);
            axpy(&mut xr[..i], &mut xi[..i], u_re, u_im, cr, ci);
        }
        Some(
            xr.into_iter()
                .zip(xi)
                .map(|(r, i)| C64::new(r, i))
                .collect(),
        )
    }
}

/// y += (a_re + i a_im)·x entrywise, as nalgebra's complex product a·x then the sum.
fn axpy(y_re: &mut [f64], y_im: &mut [f64], x_re: &[f64], x_im: &[f64], a_re: f64, a_im: f64) {
    for (((yr, yi), xr), xi) in y_re.iter_mut().zip(y_im.iter_mut()).zip(x_re).zip(x_im) {
        *yr += a_re * xr - a_im * xi;
        *yi += a_re * xi + a_im * xr;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// x + 0: −0 becomes +0, every other value is unchanged.
    fn unsigned_zero(x: f64) -> u64 {
        (x + 0.0).to_bits()
    }

    /// The factorization and the solve give nalgebra's values to the bit (zeros up to their
    /// sign) on random complex matrices: dense ones, ones with real columns (a real
    /// eigenvector's), with exact zeros forcing row swaps and ties, and singular ones
    /// (both refuse the solve).
    #[test]
    fn lu_solve_equals_nalgebras_to_the_bit() {
        let mut next = super::super::test_draws(0x2545_f491_4f6c_dd1d);
        for case in 0..60 {
            let n = 1 + case % 17;
            let mut a = DMatrix::<C64>::from_fn(n, n, |_, _| C64::new(next(), next()));
            match case % 4 {
                1 => {
                    // Real columns.
                    for c in (0..n).step_by(2) {
                        for r in 0..n {
                            a[(r, c)].im = 0.0;
                        }
                    }
                }
                2 => {
                    // Zeros on and below the diagonal, and repeated magnitudes.
                    for r in 0..n {
                        if r % 3 == 0 {
                            a[(r, r.min(n - 1))] = C64::new(0.0, 0.0);
                        }
                        if r % 2 == 1 {
                            a[(r, 0)] = C64::new(0.5, -0.5);
                        }
                    }
                }
                3 if n > 1 => {
                    // Singular: two equal rows.
                    for c in 0..n {
                        a[(1, c)] = a[(0, c)];
                    }
                }
                _ => {}
            }
            let b: Vec<C64> = (0..n).map(|_| C64::new(next(), next())).collect();
            let ours = ComplexLu::new(n, |r, c| a[(r, c)]).solve(&b);
            let theirs = a.clone().lu().solve(&DVector::from_vec(b.clone()));
            match (ours, theirs) {
                (Some(x), Some(y)) => {
                    for (p, q) in x.iter().zip(y.iter()) {
                        assert_eq!(unsigned_zero(p.re), unsigned_zero(q.re), "case {case}");
                        assert_eq!(unsigned_zero(p.im), unsigned_zero(q.im), "case {case}");
                    }
                }
                (None, None) => {}
                (x, y) => panic!("case {case}: ours {x:?}, nalgebra's {y:?}"),
            }
        }
    }
}
