//! Symmetric banded matrices: storage, Cholesky factorization (LAPACK `dpbtrf`
//! style, lower band), solves with optional iterative refinement on a compensated
//! (error-free-transformation) residual, and matrix–vector products.
//!
//! Cost: factorization O(n·kd²), a solve O(n·kd); for the arm kd = 3, so both are
//! O(n) in the number of elements.

use thiserror::Error;

/// Errors of the banded kernels.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum BandedError {
    /// A pivot was not positive: the matrix is not positive definite.
    #[error("matrix is not positive definite (pivot {pivot:e} at row {row})")]
    NotPositiveDefinite {
        /// Row of the failing pivot.
        row: usize,
        /// Value of the failing pivot.
        pivot: f64,
    },
    /// A vector had the wrong length.
    #[error("dimension mismatch: expected {expected}, got {got}")]
    Dimension {
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
}

/// A symmetric n×n matrix with half-bandwidth `kd`, stored by its lower band:
/// `band[i*(kd+1) + k]` holds A(i, i−k) for k = 0..=kd (zero where i < k).
#[derive(Debug, Clone, PartialEq)]
pub struct SymBand {
    n: usize,
    kd: usize,
    band: Vec<f64>,
}

impl SymBand {
    /// The zero matrix of size n with half-bandwidth kd.
    pub fn zeros(n: usize, kd: usize) -> Self {
        Self {
            n,
            kd,
            band: vec![0.0; n * (kd + 1)],
        }
    }

    /// Size n.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Half-bandwidth kd.
    pub fn kd(&self) -> usize {
        self.kd
    }

    #[inline]
    fn index(&self, i: usize, j: usize) -> usize {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        debug_assert!(i - j <= self.kd, "entry ({i}, {j}) outside the band");
        i * (self.kd + 1) + (i - j)
    }

    /// A(i, j) (zero outside the band).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        if i.abs_diff(j) > self.kd {
            0.0
        } else {
            self.band[self.index(i, j)]
        }
    }

    /// Adds `value` to A(i, j) (and, by symmetry, A(j, i)). Panics outside the band
    /// (a programming error, never user input).
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, value: f64) {
        assert!(
            i.abs_diff(j) <= self.kd,
            "entry ({i}, {j}) outside the band"
        );
        let k = self.index(i, j);
        self.band[k] += value;
    }

    /// y = A x.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        let (n, kd) = (self.n, self.kd);
        let (x, y) = (&x[..n], &mut y[..n]);
        y.fill(0.0);
        for (i, row) in self.band.chunks_exact(kd + 1).enumerate() {
            let lo = i.saturating_sub(kd);
            let xi = x[i];
            let (head, tail) = y.split_at_mut(i);
            let mut acc = row[0] * xi;
            // row[k] = A(i, i−k); walk k = 1.. against x[i−1], x[i−2], … and y likewise.
            for ((a, xj), yj) in row[1..]
                .iter()
                .zip(x[lo..i].iter().rev())
                .zip(head[lo..].iter_mut().rev())
            {
                acc += a * xj;
                *yj += a * xi;
            }
            tail[0] += acc;
        }
    }

    /// y1 = A x1 and y2 = A x2 in one pass over the band (the matrix is read once).
    pub fn mul_vec2(&self, x1: &[f64], x2: &[f64], y1: &mut [f64], y2: &mut [f64]) {
        let (n, kd) = (self.n, self.kd);
        let (x1, x2, y1, y2) = (&x1[..n], &x2[..n], &mut y1[..n], &mut y2[..n]);
        y1.fill(0.0);
        y2.fill(0.0);
        for (i, row) in self.band.chunks_exact(kd + 1).enumerate() {
            let lo = i.saturating_sub(kd);
            let (xi1, xi2) = (x1[i], x2[i]);
            let (h1, t1) = y1.split_at_mut(i);
            let (h2, t2) = y2.split_at_mut(i);
            let (mut acc1, mut acc2) = (row[0] * xi1, row[0] * xi2);
            for ((((a, xj1), xj2), yj1), yj2) in row[1..]
                .iter()
                .zip(x1[lo..i].iter().rev())
                .zip(x2[lo..i].iter().rev())
                .zip(h1[lo..].iter_mut().rev())
                .zip(h2[lo..].iter_mut().rev())
            {
                acc1 += a * xj1;
                acc2 += a * xj2;
                *yj1 += a * xi1;
                *yj2 += a * xi2;
            }
            t1[0] += acc1;
            t2[0] += acc2;
        }
    }

    /// xᵀ A y.
    pub fn bilinear(&self, x: &[f64], y: &[f64]) -> f64 {
        self.bilinear_from(x, y, 0)
    }

    /// xᵀ A y over the rows and columns `first..n` only (as if x and y were zero before).
    pub fn bilinear_from(&self, x: &[f64], y: &[f64], first: usize) -> f64 {
        match self.kd {
            1 => self.bilinear_band::<2>(x, y, first),
            2 => self.bilinear_band::<3>(x, y, first),
            3 => self.bilinear_band::<4>(x, y, first),
            _ => self.bilinear_rows(x, y, first, self.n),
        }
    }

    /// [`SymBand::bilinear_from`] over rows `first..end`, any bandwidth.
    fn bilinear_rows(&self, x: &[f64], y: &[f64], first: usize, end: usize) -> f64 {
        let kd = self.kd;
        let (x, y) = (&x[..self.n], &y[..self.n]);
        let mut s = 0.0;
        for (i, row) in self
            .band
            .chunks_exact(kd + 1)
            .enumerate()
            .take(end)
            .skip(first)
        {
            let (xi, yi) = (x[i], y[i]);
            s += row[0] * xi * yi;
            // row[k] = A(i, i−k) against x[i−k], y[i−k] for k = 1..=m.
            let m = kd.min(i - first);
            for ((a, xj), yj) in row[1..=m]
                .iter()
                .zip(x[i - m..i].iter().rev())
                .zip(y[i - m..i].iter().rev())
            {
                s += a * (xi * yj + xj * yi);
            }
        }
        s
    }

    /// [`SymBand::bilinear_from`] for the bandwidth W − 1: the rows with a full band as
    /// fixed-size windows (the same sums in the same order as [`SymBand::bilinear_rows`],
    /// to the bit).
    fn bilinear_band<const W: usize>(&self, x: &[f64], y: &[f64], first: usize) -> f64 {
        let n = self.n;
        let full = (first + W - 1).min(n);
        let mut s = self.bilinear_rows(x, y, first, full);
        if full == n {
            return s;
        }
        let (x, y) = (&x[..n], &y[..n]);
        for ((row, xs), ys) in self.band[full * W..]
            .chunks_exact(W)
            .zip(x[full + 1 - W..].windows(W))
            .zip(y[full + 1 - W..].windows(W))
        {
            let (row, xs, ys): (&[f64; W], &[f64; W], &[f64; W]) = (
                row.try_into().expect("band row"),
                xs.try_into().expect("window"),
                ys.try_into().expect("window"),
            );
            let (xi, yi) = (xs[W - 1], ys[W - 1]);
            s += row[0] * xi * yi;
            for k in 1..W {
                s += row[k] * (xi * ys[W - 1 - k] + xs[W - 1 - k] * yi);
            }
        }
        s
    }

    /// r = b − A x computed with error-free transformations (TwoProduct by FMA,
    /// TwoSum), so r is accurate to about one rounding of its own size even when
    /// it is the small difference of large terms.
    pub fn residual_compensated(&self, x: &[f64], b: &[f64], r: &mut [f64]) {
        let (n, kd) = (self.n, self.kd);
        let (x, b, r) = (&x[..n], &b[..n], &mut r[..n]);
        for (i, row) in self.band.chunks_exact(kd + 1).enumerate() {
            let mut acc = Compensated::new(b[i]);
            let lo = i.saturating_sub(kd);
            let hi = (i + kd).min(n - 1);
            // Columns j = lo..=hi in order: A(i, j) = row[i − j] up to the diagonal, then
            // A(j, i) = band[j(kd + 1) + j − i], every (kd + 2)-th entry from row i + 1's.
            for (a, xj) in row[..=i - lo].iter().rev().zip(&x[lo..=i]) {
                acc.sub_product(*a, *xj);
            }
            let above = self.band[((i + 1) * (kd + 1) + 1).min(self.band.len())..]
                .iter()
                .step_by(kd + 2);
            for (a, xj) in above.zip(&x[i + 1..=hi]) {
                acc.sub_product(*a, *xj);
            }
            r[i] = acc.value();
        }
    }

    /// Cholesky factorization A = L Lᵀ.
    pub fn cholesky(&self) -> Result<BandCholesky, BandedError> {
        let (n, kd) = (self.n, self.kd);
        let w = kd + 1;
        let mut l = self.band.clone();
        let mut inv_diag = vec![0.0; n];
        for i in 0..n {
            let j0 = i.saturating_sub(kd);
            for j in j0..=i {
                // s = A(i,j) − Σ_{p} L(i,p) L(j,p), p from max(i−kd, j−kd) to j−1 = j0..j.
                let mut s = l[i * w + (i - j)];
                for p in j0..j {
                    s -= l[i * w + (i - p)] * l[j * w + (j - p)];
                }
                if i == j {
                    if s <= 0.0 || !s.is_finite() {
                        return Err(BandedError::NotPositiveDefinite { row: i, pivot: s });
                    }
                    let d = s.sqrt();
                    l[i * w] = d;
                    inv_diag[i] = 1.0 / d;
                } else {
                    l[i * w + (i - j)] = s * inv_diag[j];
                }
            }
        }
        Ok(BandCholesky { n, kd, l, inv_diag })
    }
}

/// A band matrix stored by diagonals (the DIA format) for fast products: y = A x is
/// 2kd + 1 independent, vectorizable `y += diag ⊙ shifted x` sweeps, with no scatter
/// (the symmetric lower-band layout of [`SymBand`] has to scatter into y[i − k]).
#[derive(Debug, Clone, PartialEq)]
pub struct DiaMatrix {
    n: usize,
    kd: usize,
    /// diagonals[k][i] = A(i, i + k − kd), zero where i + k − kd is outside [0, n).
    diagonals: Vec<Vec<f64>>,
}

impl DiaMatrix {
    /// The same matrix as `a`, stored by its 2kd + 1 diagonals.
    pub fn from_sym(a: &SymBand) -> Self {
        let (n, kd) = (a.n, a.kd);
        let diagonals = (0..=2 * kd)
            .map(|k| {
                (0..n)
                    .map(|i| {
                        let j = i as isize + k as isize - kd as isize;
                        if j < 0 || j >= n as isize {
                            0.0
                        } else {
                            a.get(i, j as usize)
                        }
                    })
                    .collect()
            })
            .collect();
        Self { n, kd, diagonals }
    }

    /// The rows i for which column i + k − kd exists, and that column offset.
    #[inline]
    fn span(&self, k: usize) -> (usize, usize, usize) {
        let lo = self.kd.saturating_sub(k).min(self.n);
        let hi = (self.n + self.kd).saturating_sub(k).min(self.n).max(lo);
        (lo, hi, (lo + k).saturating_sub(self.kd))
    }

    /// y = A x.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        let y = &mut y[..self.n];
        y.fill(0.0);
        for (k, diag) in self.diagonals.iter().enumerate() {
            let (lo, hi, c) = self.span(k);
            if hi == lo {
                continue;
            }
            for ((yi, a), xj) in y[lo..hi]
                .iter_mut()
                .zip(&diag[lo..hi])
                .zip(&x[c..c + hi - lo])
            {
                *yi += a * xj;
            }
        }
    }

    /// y1 = A x1 and y2 = A x2 in one pass over the diagonals.
    pub fn mul_vec2(&self, x1: &[f64], x2: &[f64], y1: &mut [f64], y2: &mut [f64]) {
        let (y1, y2) = (&mut y1[..self.n], &mut y2[..self.n]);
        y1.fill(0.0);
        y2.fill(0.0);
        for (k, diag) in self.diagonals.iter().enumerate() {
            let (lo, hi, c) = self.span(k);
            let m = hi - lo;
            if m == 0 {
                continue;
            }
            for ((((p, q), a), u), v) in y1[lo..hi]
                .iter_mut()
                .zip(y2[lo..hi].iter_mut())
                .zip(&diag[lo..hi])
                .zip(&x1[c..c + m])
                .zip(&x2[c..c + m])
            {
                *p += a * u;
                *q += a * v;
            }
        }
    }
}

/// The Cholesky factor L of a [`SymBand`] matrix (same band layout).
#[derive(Debug, Clone, PartialEq)]
pub struct BandCholesky {
    n: usize,
    kd: usize,
    l: Vec<f64>,
    inv_diag: Vec<f64>,
}

impl BandCholesky {
    /// Size n.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Solves A x = b in place (b becomes x).
    pub fn solve_in_place(&self, b: &mut [f64]) {
        let (n, kd) = (self.n, self.kd);
        let b = &mut b[..n];
        // L y = b
        for (i, (row, inv)) in self.l.chunks_exact(kd + 1).zip(&self.inv_diag).enumerate() {
            let lo = i.saturating_sub(kd);
            let (head, tail) = b.split_at_mut(i);
            let s = row[1..]
                .iter()
                .zip(head[lo..].iter().rev())
                .fold(tail[0], |s, (a, bj)| s - a * bj);
            tail[0] = s * inv;
        }
        // Lᵀ x = y
        for (i, (row, inv)) in self
            .l
            .chunks_exact(kd + 1)
            .zip(&self.inv_diag)
            .enumerate()
            .rev()
        {
            let lo = i.saturating_sub(kd);
            let (head, tail) = b.split_at_mut(i);
            let s = tail[0] * inv;
            tail[0] = s;
            for (a, bj) in row[1..].iter().zip(head[lo..].iter_mut().rev()) {
                *bj -= a * s;
            }
        }
    }

    /// Solves A x = b and returns x.
    pub fn solve(&self, b: &[f64]) -> Vec<f64> {
        let mut x = b.to_vec();
        self.solve_in_place(&mut x);
        x
    }

    /// Solves A x = b with `steps` rounds of iterative refinement on the compensated
    /// residual of the original matrix `a`. Each round shrinks the error by about the
    /// factor cond(A)·eps, so the small components of x come out with a normwise
    /// error of a few eps·‖x‖ instead of cond(A)·eps·‖x‖.
    pub fn solve_refined(&self, a: &SymBand, b: &[f64], steps: usize) -> Vec<f64> {
        let mut x = self.solve(b);
        let mut r = vec![0.0; self.n];
        for _ in 0..steps {
            a.residual_compensated(&x, b, &mut r);
            self.solve_in_place(&mut r);
            for (xi, ri) in x.iter_mut().zip(&r) {
                *xi += ri;
            }
        }
        x
    }

    /// log det A = 2 Σ log L_ii.
    pub fn log_det(&self) -> f64 {
        2.0 * self.inv_diag.iter().map(|d| -d.ln()).sum::<f64>()
    }
}

/// Compensated accumulation (Ogita–Rump–Oishi Sum2/Dot2): value plus running error.
#[derive(Debug, Clone, Copy)]
struct Compensated {
    sum: f64,
    err: f64,
}

impl Compensated {
    fn new(start: f64) -> Self {
        Self {
            sum: start,
            err: 0.0,
        }
    }

    /// sum −= a·b with the product's and the addition's rounding errors kept.
    #[inline]
    fn sub_product(&mut self, a: f64, b: f64) {
        let p = -a * b;
        let pe = (-a).mul_add(b, -p); // exact: −a·b = p + pe
        let s = self.sum + p;
        let z = s - self.sum;
        let se = (self.sum - (s - z)) + (p - z); // TwoSum error
        self.sum = s;
        self.err += pe + se;
    }

    fn value(self) -> f64 {
        self.sum + self.err
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tridiagonal [−1, 2, −1] matrix plus a shift, a classic SPD band matrix.
    fn laplacian(n: usize, shift: f64) -> SymBand {
        let mut a = SymBand::zeros(n, 1);
        for i in 0..n {
            a.add(i, i, 2.0 + shift);
            if i > 0 {
                a.add(i, i - 1, -1.0);
            }
        }
        a
    }

    #[test]
    fn cholesky_solves_against_dense_elimination() {
        // kd = 3 random-ish SPD matrix (diagonally dominant), compared with a dense solve.
        let n = 9;
        let mut a = SymBand::zeros(n, 3);
        for i in 0..n {
            a.add(i, i, 10.0 + i as f64);
            for k in 1..=3.min(i) {
                a.add(i, i - k, ((i * 7 + k * 3) % 5) as f64 * 0.3 - 0.6);
            }
        }
        let b: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let x = a.cholesky().unwrap().solve(&b);
        // dense Gaussian elimination
        let mut m: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                let mut row: Vec<f64> = (0..n).map(|j| a.get(i, j)).collect();
                row.push(b[i]);
                row
            })
            .collect();
        for k in 0..n {
            for i in k + 1..n {
                let f = m[i][k] / m[k][k];
                for j in k..=n {
                    m[i][j] -= f * m[k][j];
                }
            }
        }
        let mut xd = vec![0.0; n];
        for i in (0..n).rev() {
            let s: f64 = (i + 1..n).map(|j| m[i][j] * xd[j]).sum();
            xd[i] = (m[i][n] - s) / m[i][i];
        }
        for i in 0..n {
            assert!((x[i] - xd[i]).abs() < 1e-14, "{i}: {} vs {}", x[i], xd[i]);
        }
        let mut ax = vec![0.0; n];
        a.mul_vec(&x, &mut ax);
        for i in 0..n {
            assert!((ax[i] - b[i]).abs() < 1e-13);
        }
        assert!(
            (a.bilinear(&x, &x) - x.iter().zip(&ax).map(|(p, q)| p * q).sum::<f64>()).abs() < 1e-12
        );
    }

    #[test]
    fn two_vector_product_equals_two_products() {
        let mut a = SymBand::zeros(11, 3);
        for i in 0..11 {
            a.add(i, i, 4.0 + i as f64);
            for k in 1..=3.min(i) {
                a.add(i, i - k, (i + k) as f64 * 0.1);
            }
        }
        let x1: Vec<f64> = (0..11).map(|i| (i as f64).sin()).collect();
        let x2: Vec<f64> = (0..11).map(|i| (i as f64).cos()).collect();
        let (mut y1, mut y2, mut z1, mut z2) =
            (vec![0.0; 11], vec![0.0; 11], vec![0.0; 11], vec![0.0; 11]);
        a.mul_vec2(&x1, &x2, &mut y1, &mut y2);
        a.mul_vec(&x1, &mut z1);
        a.mul_vec(&x2, &mut z2);
        for i in 0..11 {
            assert!((y1[i] - z1[i]).abs() < 1e-14 && (y2[i] - z2[i]).abs() < 1e-14);
            let dense: f64 = (0..11).map(|j| a.get(i, j) * x1[j]).sum();
            assert!((dense - z1[i]).abs() < 1e-13);
        }
    }

    #[test]
    fn diagonal_storage_gives_the_same_products() {
        for n in [1, 2, 3, 5, 11] {
            let mut a = SymBand::zeros(n, 3);
            for i in 0..n {
                a.add(i, i, 4.0 + i as f64);
                for k in 1..=3.min(i) {
                    a.add(i, i - k, (i * 3 + k) as f64 * 0.1 - 0.4);
                }
            }
            let d = DiaMatrix::from_sym(&a);
            let x1: Vec<f64> = (0..n).map(|i| (i as f64 + 0.3).sin()).collect();
            let x2: Vec<f64> = (0..n).map(|i| (i as f64).cos()).collect();
            let (mut y1, mut y2, mut z1, mut z2) =
                (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            d.mul_vec2(&x1, &x2, &mut y1, &mut y2);
            a.mul_vec(&x1, &mut z1);
            d.mul_vec(&x2, &mut z2);
            for i in 0..n {
                assert!(
                    (y1[i] - z1[i]).abs() < 1e-14 && (y2[i] - z2[i]).abs() < 1e-14,
                    "n = {n}, i = {i}"
                );
            }
        }
    }

    /// The windowed bilinear form and the band-walking compensated residual take the
    /// same sums in the same order as the entry-by-entry definitions (to the bit), for
    /// every bandwidth, size and first row, sizes below the bandwidth included.
    #[test]
    fn fast_band_kernels_equal_the_entrywise_definitions_bitwise() {
        for kd in 0..=5 {
            for n in [1, 2, 3, 4, 5, 9, 23] {
                let mut a = SymBand::zeros(n, kd);
                for i in 0..n {
                    for k in 0..=kd.min(i) {
                        a.add(
                            i,
                            i - k,
                            ((i * 7 + k * 3) as f64 * 0.37).sin()
                                + 2.0 * f64::from(u8::from(k == 0)),
                        );
                    }
                }
                let x: Vec<f64> = (0..n).map(|i| (i as f64 * 1.3 + 0.2).sin() * 1e3).collect();
                let y: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).cos() - 0.5).collect();
                for first in 0..n {
                    let mut s = 0.0;
                    for i in first..n {
                        s += a.get(i, i) * x[i] * y[i];
                        for k in 1..=kd.min(i - first) {
                            s += a.get(i, i - k) * (x[i] * y[i - k] + x[i - k] * y[i]);
                        }
                    }
                    let fast = a.bilinear_from(&x, &y, first);
                    assert_eq!(fast.to_bits(), s.to_bits(), "kd {kd}, n {n}, first {first}");
                }
                let mut r = vec![0.0; n];
                a.residual_compensated(&x, &y, &mut r);
                for i in 0..n {
                    let mut acc = Compensated::new(y[i]);
                    for j in i.saturating_sub(kd)..=(i + kd).min(n - 1) {
                        acc.sub_product(a.get(i, j), x[j]);
                    }
                    assert_eq!(
                        r[i].to_bits(),
                        acc.value().to_bits(),
                        "kd {kd}, n {n}, row {i}"
                    );
                }
            }
        }
    }

    #[test]
    fn non_positive_definite_is_an_error_not_a_panic() {
        let a = laplacian(5, -3.0);
        assert!(matches!(
            a.cholesky(),
            Err(BandedError::NotPositiveDefinite { .. })
        ));
    }

    #[test]
    fn log_det_of_laplacian_is_log_of_n_plus_one() {
        // det of the n×n [−1, 2, −1] matrix is n + 1.
        let a = laplacian(50, 0.0);
        let f = a.cholesky().unwrap();
        assert!((f.log_det() - 51f64.ln()).abs() < 1e-12);
    }

    #[test]
    fn compensated_residual_is_exact_for_representable_cancellation() {
        // b − A x where the terms cancel to a tiny exact value.
        let mut a = SymBand::zeros(2, 1);
        a.add(0, 0, 1.0 + f64::EPSILON);
        a.add(1, 1, 1.0);
        a.add(1, 0, 0.0);
        let x = [1.0 + f64::EPSILON, 1.0];
        let b = [1.0 + 2.0 * f64::EPSILON, 1.0];
        let mut r = [0.0; 2];
        a.residual_compensated(&x, &b, &mut r);
        // exact: b0 − (1+ε)² = −ε²
        assert!((r[0] + f64::EPSILON * f64::EPSILON).abs() < 1e-40);
        assert!(r[1].abs() < 1e-300);
    }

    #[test]
    fn refinement_does_not_degrade_a_good_solve() {
        let a = laplacian(200, 1e-3);
        let f = a.cholesky().unwrap();
        let b: Vec<f64> = (0..200).map(|i| ((i % 7) as f64) - 3.0).collect();
        let x = f.solve_refined(&a, &b, 2);
        let mut r = vec![0.0; 200];
        a.residual_compensated(&x, &b, &mut r);
        let rn = r.iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert!(rn < 1e-12, "residual {rn}");
    }
}
