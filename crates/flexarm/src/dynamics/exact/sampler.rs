//! The sampled quantities of one phase as fixed functions of w = (Re E_j, Im E_j),
//! E_j = e^{λ_j τ}: a real matrix–vector product per sample (derivation in the
//! [parent module](super), "Sampling").

use super::modal::{Basis, C64, ModeSolution};
use super::{Dissipation, SLOW_EXPONENT, Signal, phi_given};

/// Linear functionals kept as rows of the map after the 2k modal coordinates.
const ACC_Q1: usize = 0;
const ACC_TIP: usize = 1;
const HOLD: usize = 2;
const RATE: usize = 3;
const HUB_INTEGRAL: usize = 4;
const CROSS: usize = 5;
const Q1: usize = 6;
const Q1_RATE: usize = 7;
const TIP: usize = 8;
const TIP_RATE: usize = 9;
const MOMENTUM: usize = 10;
const FUNCTIONALS: usize = 11;

/// A term is left out of the sums once all it can still add to every row is below this
/// fraction of the row's size at the phase start (|E_j| = e^{Re λ_j τ} only decreases).
const NEGLIGIBLE: f64 = 1e-20;

/// Rows per register block of [`add_columns`] (four SSE2 vectors of partial sums).
const BLOCK: usize = 8;

/// Rows of the functionals' block in [`Map::Sparse`] (FUNCTIONALS padded to whole blocks).
const FUNCTIONAL_STRIDE: usize = FUNCTIONALS.div_ceil(BLOCK) * BLOCK;

/// The map from w to the rows.
#[derive(Debug, Clone)]
enum Map {
    /// Every row, column-major (one column per entry of w), each column padded with zeros
    /// to `stride` rows, a multiple of [`BLOCK`].
    Dense { stride: usize, cols: Vec<f64> },
    /// Classical modes: each term touches only its own modal coordinates (sparse entries,
    /// rows below 2k) and the functionals (a dense column-major block of
    /// [`FUNCTIONAL_STRIDE`] rows, written at row 2k).
    Sparse {
        starts: Vec<usize>,
        entries: Vec<(u32, f64)>,
        functionals: Vec<f64>,
    },
}

/// out[r] += Σ_a w_a cols[a·stride + r] for r < stride (a multiple of [`BLOCK`]), the
/// columns taken in order for every row (each row's sum is the one a column-by-column
/// update gives, to the bit), by blocks of rows whose partial sums stay in registers over
/// all the columns instead of a load and a store of every row per column.
fn add_columns(out: &mut [f64], cols: &[f64], stride: usize, w: &[f64]) {
    debug_assert!(stride % BLOCK == 0 && out.len() >= stride && cols.len() >= w.len() * stride);
    for (b, block) in out[..stride].chunks_exact_mut(BLOCK).enumerate() {
        let mut acc = [0.0; BLOCK];
        acc.copy_from_slice(block);
        for (col, &wa) in cols.chunks_exact(stride).zip(w) {
            let c = &col[b * BLOCK..(b + 1) * BLOCK];
            for l in 0..BLOCK {
                acc[l] += wa * c[l];
            }
        }
        block.copy_from_slice(&acc);
    }
}

/// The quadratic part of the dissipation: wᵀQw with Q packed as its upper triangle by
/// columns (off-diagonal entries doubled), or the coupled pairs of terms (positions).
#[derive(Debug, Clone)]
enum Quadratic {
    Dense(Vec<f64>),
    /// (positions i, j, R1, R2) and the folded self-pairs (position, coefficient of |E|²).
    Pairs(Vec<(usize, usize, C64, C64)>, Vec<(usize, f64)>),
}

/// Values at one sample time.
pub(super) struct Sampled<'a> {
    /// z = (η, η̇), the cyclic η₀ included.
    pub z: &'a [f64],
    pub joint_angle: f64,
    pub joint_rate: f64,
    pub joint_acceleration: f64,
    pub tip: f64,
    pub tip_rate: f64,
    pub tip_acceleration: f64,
    pub momentum: f64,
    /// hᵀη̈ (locked hub).
    pub hold: f64,
    /// ∫₀^τ of the phase's hub signal.
    pub hub_integral: f64,
    /// ∫₀^τ η̇ᵀC̃η̇.
    pub dissipated: f64,
}

/// One phase's sampler.
#[derive(Debug, Clone)]
pub(super) struct Sampler {
    k: usize,
    /// Term at each position of w (the longest-lived first).
    order: Vec<usize>,
    /// Phase time after which the term at each position is negligible (∞: never).
    drop_at: Vec<f64>,
    active: usize,
    w: Vec<f64>,
    out: Vec<f64>,
    /// Polynomial part of each row (the derivative rows' already differentiated).
    /// (by coefficient: `poly[d][r]` multiplies τ^d in row r, so that a sample evaluates
    /// all rows with vector operations).
    poly: [Vec<f64>; 3],
    map: Map,
    /// Slow terms (|λ| below [`SLOW_EXPONENT`]): their φ(λ, τ) parts of RATE,
    /// HUB_INTEGRAL and CROSS, evaluated directly (term, coefficients).
    slow: Vec<(usize, [C64; 3])>,
    quadratic: Quadratic,
    /// Dissipation pairs through φ directly (term indices), as [`Dissipation::direct`].
    direct: Vec<(usize, usize, C64, C64, bool)>,
    /// D's τ coefficient and constant (the constants of the fast φ forms included).
    linear: f64,
    constant: f64,
    /// η₀'s hub entry, for the cyclic rate (q1 = aᵀη).
    hub0: f64,
    /// The hub signal's polynomial integrated: c0 + c1 τ + c2 τ² + c3 τ³.
    hub_cubic: [f64; 4],
    cyclic: bool,
    /// The tip deflection's terms: (|s_j|, λ_j) of its row, Re(s_j E_j) (the extremes
    /// search's bounds on its derivatives, [`Sampler::tip_terms`]).
    tip_terms: Vec<(f64, C64)>,
}

fn lambda_size(sol: &ModeSolution, j: usize) -> f64 {
    sol.terms[j].lambda.norm()
}

fn is_slow(lambda: C64) -> bool {
    lambda.norm() < SLOW_EXPONENT
}

impl Sampler {
    /// The sampler of the phase with polynomial `poly` and coefficients `coef` of `sol`;
    /// `tip` the tip's index in the paper's coordinates.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        sol: &ModeSolution,
        basis: &Basis,
        poly: &[[f64; 3]],
        coef: &[C64],
        tip: usize,
        hub_signal: &Signal,
        dissipation: &Dissipation,
    ) -> Self {
        let k = sol.k;
        let nt = sol.terms.len();
        let rows = 2 * k + FUNCTIONALS;
        let f = 2 * k;
        let b_row = |r: usize| &basis.to_q[r * k..(r + 1) * k];
        let (a, btip) = (b_row(0), b_row(tip));
        let cyclic = sol.integrates_rate();
        // Complex row coefficients s[r][j]: the row's part Re(s E_j).
        let mut s = vec![C64::new(0.0, 0.0); rows * nt];
        let mut slow = Vec::new();
        let mut offset = [0.0; FUNCTIONALS];
        for (j, (t, c)) in sol.terms.iter().zip(coef).enumerate() {
            let lambda = t.lambda;
            for &(i, wi) in &t.w {
                let cw = c * wi;
                s[i * nt + j] += cw;
                let m = i % k;
                let row = if i < k {
                    [Q1, TIP]
                } else {
                    [Q1_RATE, TIP_RATE]
                };
                s[(f + row[0]) * nt + j] += cw * a[m];
                s[(f + row[1]) * nt + j] += cw * btip[m];
                if i >= k {
                    let acc = cw * lambda;
                    s[(f + ACC_Q1) * nt + j] += acc * a[m];
                    s[(f + ACC_TIP) * nt + j] += acc * btip[m];
                    s[(f + HOLD) * nt + j] += acc * basis.hold[m];
                    s[(f + MOMENTUM) * nt + j] += cw * basis.momentum[m];
                }
            }
            // The φ(λ, τ) = (E − 1)/λ rows: by the exponential for fast terms, directly
            // (expm1) for slow ones, whose (E − 1) would cancel.
            let phi_rows = [
                if cyclic {
                    c * sol.rate_entry(j)
                } else {
                    C64::new(0.0, 0.0)
                },
                hub_signal.s[j],
                dissipation.cross[j],
            ];
            if is_slow(lambda) {
                if phi_rows.iter().any(|x| x.re != 0.0 || x.im != 0.0) {
                    slow.push((j, phi_rows));
                }
            } else {
                for (r, x) in [RATE, HUB_INTEGRAL, CROSS].into_iter().zip(phi_rows) {
                    let y = x / lambda;
                    s[(f + r) * nt + j] += y;
                    offset[r] -= y.re;
                }
            }
        }
        let tip_terms = (0..nt)
            .map(|j| (s[(f + TIP) * nt + j].norm(), sol.terms[j].lambda))
            .filter(|&(a, _)| a > 0.0)
            .collect();
        // Polynomial parts.
        let mut rpoly = vec![[0.0; 3]; rows];
        rpoly[..f].copy_from_slice(poly);
        for i in 0..k {
            for d in 0..3 {
                rpoly[f + Q1][d] += a[i] * poly[i][d];
                rpoly[f + TIP][d] += btip[i] * poly[i][d];
                rpoly[f + Q1_RATE][d] += a[i] * poly[k + i][d];
                rpoly[f + TIP_RATE][d] += btip[i] * poly[k + i][d];
                rpoly[f + MOMENTUM][d] += basis.momentum[i] * poly[k + i][d];
            }
            // d/dτ of the rate polynomial: p1 + 2 p2 τ.
            let (p1, p2) = (poly[k + i][1], 2.0 * poly[k + i][2]);
            for (r, l) in [(ACC_Q1, a[i]), (ACC_TIP, btip[i]), (HOLD, basis.hold[i])] {
                rpoly[f + r][0] += l * p1;
                rpoly[f + r][1] += l * p2;
            }
        }
        // ∫₀^τ p(t) dt of the hub signal: a cubic (set in `eval`).
        let [h0, h1, h2] = hub_signal.poly;
        let hub_cubic = [offset[HUB_INTEGRAL], h0, 0.5 * h1, h2 / 3.0];
        offset[HUB_INTEGRAL] = 0.0;
        for (r, o) in offset.iter().enumerate() {
            rpoly[f + r][0] += o;
        }

        // Self-pairs E_iĒ_i = |E_i|² with a real exponent s = 2 Re λ_i fast enough for the
        // product form (as [`super::product_form`]) join the quadratic form:
        // Re(a (|E_i|² − 1)/s) = (a.re/s)(x_i² + y_i²) − a.re/s.
        let mut direct = Vec::new();
        let mut folded: Vec<(usize, f64)> = Vec::new();
        let mut constant = dissipation.constant;
        for &(i, j, a, sx, conjugate) in &dissipation.direct {
            if conjugate && i == j && sx.im == 0.0 && super::product_form(sx, lambda_size(sol, i)) {
                let c = a.re / sx.re;
                folded.push((i, c));
                constant += c;
            } else {
                direct.push((i, j, a, sx, conjugate));
            }
        }
        let l1 = |z: C64| z.re.abs() + z.im.abs();

        // Pruning: when each term stops mattering (decaying terms only, and only if no
        // term grows: the bounds take |E| ≤ 1).
        let stable = sol.terms.iter().all(|t| t.lambda.re <= 0.0);
        let mut scale = vec![0.0; rows];
        for r in 0..rows {
            scale[r] =
                rpoly[r][0].abs() + s[r * nt..(r + 1) * nt].iter().map(|&x| l1(x)).sum::<f64>();
        }
        let mut quad_weight = vec![0.0; nt];
        let mut quad_scale = constant.abs();
        let mut weigh = |i: usize, j: usize, m: f64| {
            quad_weight[i] += m;
            quad_weight[j] += m;
            quad_scale += m;
        };
        match &dissipation.dense {
            Some((r1, r2)) => {
                for i in 0..nt {
                    for j in 0..nt {
                        weigh(i, j, l1(r1[i * nt + j]) + l1(r2[i * nt + j]));
                    }
                }
            }
            None => {
                for &(i, j, p, q) in &dissipation.products {
                    weigh(i, j, l1(p) + l1(q));
                }
            }
        }
        for &(i, c) in &folded {
            weigh(i, i, c.abs());
        }
        let slow_term = |j: usize| slow.iter().any(|&(t, _)| t == j);
        let drop_time: Vec<f64> = (0..nt)
            .map(|j| {
                let re = sol.terms[j].lambda.re;
                if !stable || re >= 0.0 || slow_term(j) {
                    return f64::INFINITY;
                }
                // The largest |E| at which the term still matters.
                let mut cut = f64::INFINITY;
                for r in 0..rows {
                    let m = l1(s[r * nt + j]);
                    if m > 0.0 {
                        cut = cut.min(NEGLIGIBLE * scale[r] / m);
                    }
                }
                if quad_weight[j] > 0.0 {
                    cut = cut.min(NEGLIGIBLE * quad_scale / quad_weight[j]);
                }
                if cut >= 1.0 { 0.0 } else { cut.ln() / re }
            })
            .collect();
        let mut order: Vec<usize> = (0..nt).collect();
        order.sort_by(|&p, &q| drop_time[q].total_cmp(&drop_time[p]));
        let drop_at: Vec<f64> = order.iter().map(|&j| drop_time[j]).collect();
        let mut position = vec![0; nt];
        for (pos, &j) in order.iter().enumerate() {
            position[j] = pos;
        }

        // Columns of w: x_p = Re E, y_p = Im E; Re(s E) = s.re x − s.im y.
        let mut dense = vec![0.0; rows * 2 * nt];
        let mut nnz = 0;
        for (p, &j) in order.iter().enumerate() {
            for r in 0..rows {
                let x = s[r * nt + j];
                dense[2 * p * rows + r] = x.re;
                dense[(2 * p + 1) * rows + r] = -x.im;
                nnz += usize::from(x.re != 0.0) + usize::from(x.im != 0.0);
            }
        }
        let map = if 4 * nnz > rows * 2 * nt {
            let stride = rows.div_ceil(BLOCK) * BLOCK;
            let mut cols = vec![0.0; stride * 2 * nt];
            for (padded, col) in cols.chunks_exact_mut(stride).zip(dense.chunks_exact(rows)) {
                padded[..rows].copy_from_slice(col);
            }
            Map::Dense { stride, cols }
        } else {
            let mut starts = Vec::with_capacity(2 * nt + 1);
            starts.push(0);
            let mut entries = Vec::with_capacity(nnz);
            let mut functionals = vec![0.0; FUNCTIONAL_STRIDE * 2 * nt];
            for (col, fcol) in dense
                .chunks_exact(rows)
                .zip(functionals.chunks_exact_mut(FUNCTIONAL_STRIDE))
            {
                for (r, &v) in col[..f].iter().enumerate() {
                    if v != 0.0 {
                        entries.push((r as u32, v));
                    }
                }
                fcol[..FUNCTIONALS].copy_from_slice(&col[f..]);
                starts.push(entries.len());
            }
            Map::Sparse {
                starts,
                entries,
                functionals,
            }
        };

        let quadratic = match &dissipation.dense {
            Some((r1, r2)) => {
                // Re(R1 E_i E_j + R2 E_i Ē_j) in x, y; Q[a][b] over the entries of w.
                let m = 2 * nt;
                let mut q = vec![0.0; m * m];
                for i in 0..nt {
                    let (xi, yi) = (2 * position[i], 2 * position[i] + 1);
                    for j in 0..nt {
                        let (a, b) = (r1[i * nt + j], r2[i * nt + j]);
                        let (xj, yj) = (2 * position[j], 2 * position[j] + 1);
                        q[xi * m + xj] += a.re + b.re;
                        q[yi * m + yj] += b.re - a.re;
                        q[xi * m + yj] += b.im - a.im;
                        q[yi * m + xj] += -a.im - b.im;
                    }
                }
                for &(i, c) in &folded {
                    let (xi, yi) = (2 * position[i], 2 * position[i] + 1);
                    q[xi * m + xi] += c;
                    q[yi * m + yi] += c;
                }
                let mut packed = Vec::with_capacity(m * (m + 1) / 2);
                for b in 0..m {
                    for a in 0..=b {
                        packed.push(if a == b {
                            q[a * m + a]
                        } else {
                            q[a * m + b] + q[b * m + a]
                        });
                    }
                }
                Quadratic::Dense(packed)
            }
            None => Quadratic::Pairs(
                dissipation
                    .products
                    .iter()
                    .map(|&(i, j, r1, r2)| (position[i], position[j], r1, r2))
                    .collect(),
                folded.iter().map(|&(i, c)| (position[i], c)).collect(),
            ),
        };
        Sampler {
            k,
            drop_at,
            active: nt,
            w: vec![0.0; 2 * nt],
            out: vec![0.0; (rows.div_ceil(BLOCK) * BLOCK).max(f + FUNCTIONAL_STRIDE)],
            order,
            poly: [0, 1, 2].map(|d| rpoly.iter().map(|p| p[d]).collect()),
            map,
            slow,
            quadratic,
            direct,
            linear: dissipation.linear,
            constant,
            hub0: a[0],
            hub_cubic,
            cyclic,
            tip_terms,
        }
    }

    /// The tip deflection's modal terms over the phase times [τ0, τ1], as (bound on
    /// |Re(s_j E_j)| there, |λ_j|): its polynomial part has degree 2, so its n-th
    /// derivative (n ≥ 3) is bounded by Σ a_j |λ_j|ⁿ. (The terms the sums leave out once
    /// negligible, below 10⁻²⁰ of the row, are counted as if kept.)
    pub fn tip_terms(&self, tau0: f64, tau1: f64) -> Vec<(f64, f64)> {
        self.tip_terms
            .iter()
            .map(|&(a, lambda)| {
                let grow = (lambda.re * tau0).max(lambda.re * tau1).exp();
                (a * grow, lambda.norm())
            })
            .collect()
    }

    /// The values at phase time τ, `e` holding E_j = e^{λ_j τ} (all terms).
    pub fn eval(&mut self, tau: f64, e: &[C64], lambda: &[C64]) -> Sampled<'_> {
        // The terms that still matter at τ (`drop_at` decreases along the positions; any τ
        // of the phase may be asked, not only increasing ones).
        self.active = self.drop_at.partition_point(|&d| d > tau);
        let width = 2 * self.active;
        for (p, &j) in self.order[..self.active].iter().enumerate() {
            self.w[2 * p] = e[j].re;
            self.w[2 * p + 1] = e[j].im;
        }
        let k = self.k;
        let f = 2 * k;
        let [p0, p1, p2] = &self.poly;
        for (((o, a), b), c) in self.out.iter_mut().zip(p0).zip(p1).zip(p2) {
            *o = a + tau * (b + tau * c);
        }
        let [c0, c1, c2, c3] = self.hub_cubic;
        self.out[f + HUB_INTEGRAL] = c0 + tau * (c1 + tau * (c2 + tau * c3));
        let w = &self.w[..width];
        match &self.map {
            Map::Dense { stride, cols } => add_columns(&mut self.out, cols, *stride, w),
            Map::Sparse {
                starts,
                entries,
                functionals,
            } => {
                let out = &mut self.out[..];
                for (span, &wa) in starts.windows(2).zip(w) {
                    for &(r, c) in &entries[span[0]..span[1]] {
                        out[r as usize] += wa * c;
                    }
                }
                add_columns(&mut out[f..], functionals, FUNCTIONAL_STRIDE, w);
            }
        }
        let mut slow = [0.0; 3];
        for &(j, coefs) in &self.slow {
            let p = phi_given(lambda[j], tau, e[j]);
            for (acc, c) in slow.iter_mut().zip(coefs) {
                *acc += (c * p).re;
            }
        }
        let rate = self.out[f + RATE] + slow[0];
        let mut d = self.linear * tau - self.constant + self.out[f + CROSS] + slow[2];
        match &self.quadratic {
            Quadratic::Dense(packed) => {
                // Σ_b w_b Σ_{a ≤ b} Q'_ab w_a, the columns of the active block.
                let mut start = 0;
                let mut acc = [0.0; 4];
                for (b, &wb) in w.iter().enumerate() {
                    let col = &packed[start..start + b + 1];
                    start += b + 1;
                    acc[b % 4] += wb * dot(col, &w[..=b]);
                }
                d += (acc[0] + acc[1]) + (acc[2] + acc[3]);
            }
            Quadratic::Pairs(pairs, folded) => {
                let active = self.active;
                for &(pi, pj, r1, r2) in pairs {
                    if pi < active && pj < active {
                        let (ei, ej) = (e[self.order[pi]], e[self.order[pj]]);
                        d += (r1 * ei * ej + r2 * ei * ej.conj()).re;
                    }
                }
                for &(p, c) in folded {
                    if p < active {
                        d += c * (w[2 * p] * w[2 * p] + w[2 * p + 1] * w[2 * p + 1]);
                    }
                }
            }
        }
        for &(i, j, a, s, conjugate) in &self.direct {
            let est = if conjugate {
                e[i] * e[j].conj()
            } else {
                e[i] * e[j]
            };
            d += (a * phi_given(s, tau, est)).re;
        }
        if self.cyclic {
            self.out[0] += rate;
        }
        let o = &self.out;
        Sampled {
            z: &o[..f],
            joint_angle: o[f + Q1] + if self.cyclic { self.hub0 * rate } else { 0.0 },
            joint_rate: o[f + Q1_RATE],
            joint_acceleration: o[f + ACC_Q1],
            tip: o[f + TIP],
            tip_rate: o[f + TIP_RATE],
            tip_acceleration: o[f + ACC_TIP],
            momentum: o[f + MOMENTUM],
            hold: o[f + HOLD],
            hub_integral: o[f + HUB_INTEGRAL] + slow[1],
            dissipated: d,
        }
    }
}

/// Σ a_i b_i with four partial sums (independent chains the compiler can vectorize).
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    let mut tail = 0.0;
    for (x, y) in ra.iter().zip(rb) {
        tail += x * y;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}
