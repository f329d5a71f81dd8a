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

/// Rows per register block of the coordinates' dense map (four SSE2 vectors of partial
/// sums, [`add_blocks`]).
const BLOCK: usize = 16;

/// Rows per register block of the functionals (two SSE2 vectors: a phase keeps 7 to 10 of
/// the 11, so that blocks of 8 would waste a third of the products).
const FUNCTIONAL_BLOCK: usize = 8;

/// The map from w to the rows: the 2k modal coordinates, then the functionals the phase
/// reports (`Sampler::slot`), each part stored by blocks of rows (`blocks[b·cols + a]`:
/// rows b·B … b·B + B − 1 of column a, zero padded), so that a block's partial sums stay
/// in registers over all the columns and every entry is read once, in order.
#[derive(Debug, Clone)]
struct Map {
    /// Columns (2 per term, in position order).
    cols: usize,
    coordinates: Coordinates,
    functionals: Vec<[f64; FUNCTIONAL_BLOCK]>,
}

#[derive(Debug, Clone)]
enum Coordinates {
    Dense(Vec<[f64; BLOCK]>),
    /// Classical modes: each term touches only its own modal coordinates, (column, row,
    /// entry) by column; `active[m]`: how many belong to the first m terms.
    Sparse {
        entries: Vec<(u32, u32, f64)>,
        active: Vec<usize>,
    },
    /// Classical modes whose every term touches at most two rows (its coordinate's η and
    /// η̇), by position: rows [a, b] and (a by x, b by x, a by y, b by y), a missing entry
    /// as 0. Applied in the order of the `Sparse` entries, so that every row gets the
    /// same sums (up to the sign of a zero, which only ever enters squares).
    Pairs(Vec<([u32; 2], [f64; 4])>),
}

/// The `Sparse` entries (by position, `counts[p]..counts[p + 1]` of position p, by column
/// then row) as [`Coordinates::Pairs`], if every position touches at most two rows.
fn row_pairs(entries: &[(u32, u32, f64)], counts: &[usize]) -> Option<Vec<([u32; 2], [f64; 4])>> {
    counts
        .windows(2)
        .enumerate()
        .map(|(p, span)| {
            let mut rows: [Option<u32>; 2] = [None; 2];
            let mut c = [0.0; 4];
            for &(col, r, v) in &entries[span[0]..span[1]] {
                let slot = match rows {
                    [Some(a), _] if a == r => 0,
                    [_, Some(b)] if b == r => 1,
                    [None, _] => 0,
                    [_, None] => 1,
                    _ => return None,
                };
                rows[slot] = Some(r);
                let part = (col as usize).checked_sub(2 * p)?;
                if part > 1 {
                    return None;
                }
                c[2 * part + slot] = v;
            }
            // (Each row still takes its x entry before its y entry; the two rows are
            // apart, so their relative order does not matter.)
            let [a, b] = rows;
            let a = a.unwrap_or(0);
            Some(([a, b.unwrap_or(a)], c))
        })
        .collect()
}

/// out[B·b + l] += Σ_a w_a blocks[b·cols + a][l] over the blocks of `out` (the columns
/// taken in order for every row: each row's sum is the one a column-by-column update
/// gives, to the bit).
fn add_blocks<const B: usize>(out: &mut [f64], blocks: &[[f64; B]], cols: usize, w: &[f64]) {
    for (o, block) in out.chunks_exact_mut(B).zip(blocks.chunks_exact(cols)) {
        let mut acc = [0.0; B];
        acc.copy_from_slice(o);
        for (c, &wa) in block.iter().zip(w) {
            for l in 0..B {
                acc[l] += wa * c[l];
            }
        }
        o.copy_from_slice(&acc);
    }
}

/// z += the row pairs' products with w = (x_p, y_p) of the first w.len()/2 positions
/// ([`Coordinates::Pairs`]).
fn add_pairs(z: &mut [f64], pairs: &[([u32; 2], [f64; 4])], w: &[f64]) {
    for (&([a, b], c), xy) in pairs.iter().zip(w.chunks_exact(2)) {
        let (a, b, x, y) = (a as usize, b as usize, xy[0], xy[1]);
        z[a] += x * c[0];
        z[b] += x * c[1];
        z[a] += y * c[2];
        z[b] += y * c[3];
    }
}

/// The columns (Re s_j, −Im s_j) of rows `rows` of s (row-major, `nt` terms) in position
/// order (`order`), by blocks of B rows.
fn blocks<const B: usize>(s: &[C64], nt: usize, rows: &[usize], order: &[usize]) -> Vec<[f64; B]> {
    let cols = 2 * order.len();
    let nb = rows.len().div_ceil(B);
    let mut out = vec![[0.0; B]; nb * cols];
    for (r, &row) in rows.iter().enumerate() {
        let (b, l) = (r / B, r % B);
        let line = &s[row * nt..(row + 1) * nt];
        for (p, &j) in order.iter().enumerate() {
            out[b * cols + 2 * p][l] = line[j].re;
            out[b * cols + 2 * p + 1][l] = -line[j].im;
        }
    }
    out
}

/// The quadratic part of the dissipation: wᵀQw with Q packed as its upper triangle by
/// columns (off-diagonal entries doubled), or the coupled pairs of terms (positions).
#[derive(Debug, Clone)]
enum Quadratic {
    Dense(Vec<f64>),
    /// The coupled pairs of terms and the folded self-pairs, as the coefficients of
    /// (x_ix_j, y_iy_j, x_iy_j, y_ix_j) by positions (i, j), ordered by the later one:
    /// Re(R1 E_iE_j + R2 E_iĒ_j) = (R1 + R2)_re x_ix_j + (R2 − R1)_re y_iy_j + (R2 − R1)_im
    /// x_iy_j − (R1 + R2)_im y_ix_j; c|E_i|² = c x_i² + c y_i².
    Pairs(Vec<(usize, usize, [f64; 4])>),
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
    /// The rows: the 2k coordinates (padded to `fbase`), then the reported functionals.
    out: Vec<f64>,
    /// Start of the functionals in `out`.
    fbase: usize,
    /// Each functional's place among them, or its constant value when not computed (0
    /// for a row that vanishes; NaN for one the phase does not report: a locked hub's
    /// angle, rate and acceleration, a free hub's holding torque, the hub signal's
    /// integral when the quadratures do not use it).
    slot: [Result<usize, f64>; FUNCTIONALS],
    /// Polynomial part of each row (the derivative rows' already differentiated).
    /// (by coefficient: `poly[d][r]` multiplies τ^d in row r, so that a sample evaluates
    /// all rows with vector operations).
    poly: [Vec<f64>; 3],
    /// How many of the polynomial's coefficients are not all zero (0 in a stuck phase's
    /// free vibration: the rows start from zero).
    poly_terms: usize,
    map: Map,
    /// Slow terms (|λ| below [`SLOW_EXPONENT`]): their φ(λ, τ) parts of RATE,
    /// HUB_INTEGRAL and CROSS, evaluated directly (term, coefficients).
    slow: Vec<(usize, [C64; 3])>,
    quadratic: Quadratic,
    /// Dissipation pairs through φ directly, as [`Dissipation::direct`], ordered by the
    /// later position of their two terms ([`Direct`]).
    direct: Vec<Direct>,
    /// `direct_rest[m]`: Σ Re(−a/s) over the direct pairs from the m-th on, what they
    /// add once one of their terms has decayed (φ(s, τ) → −1/s).
    direct_rest: Vec<f64>,
    /// Per active count: how many direct pairs have both terms active.
    direct_active: Vec<usize>,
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

/// A dissipation pair evaluated through φ(s, τ) directly: Re(a φ(s, τ)) with e^{sτ} =
/// E_i E_j, or E_i Ē_j when `conjugate` (term indices); with a real exponent and E_iĒ_j
/// real (a self-pair's |E_i|², or two real terms) it takes the real form (`real`).
#[derive(Debug, Clone, Copy)]
struct Direct {
    i: usize,
    j: usize,
    a: C64,
    s: C64,
    conjugate: bool,
    real: bool,
}

fn lambda_size(sol: &ModeSolution, j: usize) -> f64 {
    sol.terms[j].lambda.norm()
}

fn is_slow(lambda: C64) -> bool {
    lambda.norm() < SLOW_EXPONENT
}

/// The row functionals applied to each term's W (no coefficient): `rows[r·T + j]`
/// = ℓ_r·W_j for the 2k coordinates and the functionals without a φ part (RATE,
/// HUB_INTEGRAL and CROSS rows zero), so that a phase's row coefficients are
/// s_rj = c_j ℓ_r·W_j, one product each. Fixed by the joint mode.
pub(super) fn row_functionals(sol: &ModeSolution, basis: &Basis, tip: usize) -> Vec<C64> {
    let k = sol.k;
    let nt = sol.terms.len();
    let f = 2 * k;
    let b_row = |r: usize| &basis.to_q[r * k..(r + 1) * k];
    let (a, btip) = (b_row(0), b_row(tip));
    let mut g = vec![C64::new(0.0, 0.0); (f + FUNCTIONALS) * nt];
    for (j, t) in sol.terms.iter().enumerate() {
        let lambda = t.lambda;
        for &(i, wi) in &t.w {
            g[i * nt + j] += wi;
            let m = i % k;
            let row = if i < k {
                [Q1, TIP]
            } else {
                [Q1_RATE, TIP_RATE]
            };
            g[(f + row[0]) * nt + j] += wi * a[m];
            g[(f + row[1]) * nt + j] += wi * btip[m];
            if i >= k {
                let acc = wi * lambda;
                g[(f + ACC_Q1) * nt + j] += acc * a[m];
                g[(f + ACC_TIP) * nt + j] += acc * btip[m];
                g[(f + HOLD) * nt + j] += acc * basis.hold[m];
                g[(f + MOMENTUM) * nt + j] += wi * basis.momentum[m];
            }
        }
    }
    g
}

impl Sampler {
    /// The sampler of the phase with polynomial `poly` and coefficients `coef` of `sol`
    /// (`functionals` its joint mode's [`row_functionals`]);
    /// `tip` the tip's index in the paper's coordinates; `locked` for a stuck or held
    /// joint; `hub_integral` whether the quadratures use ∫ of the hub signal.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        sol: &ModeSolution,
        basis: &Basis,
        functionals: &[C64],
        poly: &[[f64; 3]],
        coef: &[C64],
        tip: usize,
        hub_signal: &Signal,
        dissipation: &Dissipation,
        locked: bool,
        hub_integral: bool,
    ) -> Self {
        let k = sol.k;
        let nt = sol.terms.len();
        let rows = 2 * k + FUNCTIONALS;
        let f = 2 * k;
        let b_row = |r: usize| &basis.to_q[r * k..(r + 1) * k];
        let (a, btip) = (b_row(0), b_row(tip));
        let cyclic = sol.integrates_rate();
        // Complex row coefficients s[r][j]: the row's part Re(s E_j).
        debug_assert_eq!(functionals.len(), rows * nt);
        let mut s: Vec<C64> = Vec::with_capacity(functionals.len());
        for row in functionals.chunks_exact(nt) {
            s.extend(row.iter().zip(coef).map(|(g, c)| c * g));
        }
        let mut slow = Vec::new();
        let mut offset = [0.0; FUNCTIONALS];
        for (j, (t, c)) in sol.terms.iter().zip(coef).enumerate() {
            let lambda = t.lambda;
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
        let reported = |r: usize| match r {
            ACC_Q1 | Q1 | Q1_RATE => !locked,
            HOLD => locked,
            HUB_INTEGRAL => hub_integral,
            _ => true,
        };
        let used: Vec<usize> = (0..rows).filter(|&r| r < f || reported(r - f)).collect();
        let mut scale = vec![0.0; rows];
        for &r in &used {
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
        // A direct pair is left out with its terms (what it then adds, |a/s||E_iE_j|, is
        // bounded by its weight |a/s| at the terms' |E|): its weight keeps them longer.
        for &(i, j, a, sx, _) in &direct {
            let m = l1(a) / sx.norm();
            if m.is_finite() {
                quad_weight[i] += m;
                quad_weight[j] += m;
            } else {
                quad_weight[i] = f64::INFINITY;
                quad_weight[j] = f64::INFINITY;
            }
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
                for &r in &used {
                    let m = l1(s[r * nt + j]);
                    if m > 0.0 {
                        cut = cut.min(NEGLIGIBLE * scale[r] / m);
                    }
                }
                if quad_weight[j] > 0.0 {
                    cut = cut.min(NEGLIGIBLE * quad_scale / quad_weight[j]);
                }
                if cut <= 0.0 {
                    return f64::INFINITY;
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

        // Direct pairs by the later position of their terms: those with both terms active
        // are a prefix.
        let mut direct: Vec<Direct> = direct
            .iter()
            .map(|&(i, j, a, sx, conjugate)| Direct {
                i,
                j,
                a,
                s: sx,
                conjugate,
                real: sx.im == 0.0
                    && sx.re != 0.0
                    && ((conjugate && i == j)
                        || (sol.terms[i].lambda.im == 0.0 && sol.terms[j].lambda.im == 0.0)),
            })
            .collect();
        direct.sort_by_key(|d| position[d.i].max(position[d.j]));
        let mut direct_rest = vec![0.0; direct.len() + 1];
        for (m, d) in direct.iter().enumerate().rev() {
            // (An exponent s = 0 has a term that never decays: its pair is always active.)
            let rest = if d.s.norm_sqr() > 0.0 {
                (-d.a / d.s).re
            } else {
                0.0
            };
            direct_rest[m] = direct_rest[m + 1] + rest;
        }
        let direct_active: Vec<usize> = (0..=nt)
            .map(|active| direct.partition_point(|d| position[d.i].max(position[d.j]) < active))
            .collect();

        // Columns of w: x_p = Re E, y_p = Im E; Re(s E) = s.re x − s.im y.
        let cols = 2 * nt;
        let zero_row = |r: usize| {
            s[r * nt..(r + 1) * nt]
                .iter()
                .all(|x| x.re == 0.0 && x.im == 0.0)
                && rpoly[r].iter().all(|&x| x == 0.0)
                && (r != f + HUB_INTEGRAL || hub_cubic.iter().all(|&x| x == 0.0))
        };
        let mut slot = [Ok(0); FUNCTIONALS];
        let mut kept = Vec::new();
        for (r, slot) in slot.iter_mut().enumerate() {
            *slot = if !reported(r) {
                Err(f64::NAN)
            } else if zero_row(f + r) {
                Err(0.0)
            } else {
                kept.push(f + r);
                Ok(kept.len() - 1)
            };
        }
        let nnz: usize = (0..f)
            .flat_map(|r| &s[r * nt..(r + 1) * nt])
            .map(|x| usize::from(x.re != 0.0) + usize::from(x.im != 0.0))
            .sum();
        let coordinates = if 4 * nnz > f * cols {
            Coordinates::Dense(blocks::<BLOCK>(&s, nt, &(0..f).collect::<Vec<_>>(), &order))
        } else {
            let mut entries = Vec::with_capacity(nnz);
            let mut counts = Vec::with_capacity(nt + 1);
            counts.push(0);
            for (p, &j) in order.iter().enumerate() {
                for (part, col) in [(0, 2 * p), (1, 2 * p + 1)] {
                    for r in 0..f {
                        let x = s[r * nt + j];
                        let v = if part == 0 { x.re } else { -x.im };
                        if v != 0.0 {
                            entries.push((col as u32, r as u32, v));
                        }
                    }
                }
                counts.push(entries.len());
            }
            // Row pairs pay when most terms touch both rows from both columns (damped
            // modes: four entries); with two entries a term (undamped modes: x on one
            // row, y on the other) they would double the products.
            let paired = (entries.len() > 3 * nt)
                .then(|| row_pairs(&entries, &counts))
                .flatten();
            match paired {
                Some(pairs) => Coordinates::Pairs(pairs),
                None => Coordinates::Sparse {
                    entries,
                    active: counts,
                },
            }
        };
        let fbase = match coordinates {
            Coordinates::Dense(_) => f.div_ceil(BLOCK) * BLOCK,
            Coordinates::Sparse { .. } | Coordinates::Pairs(_) => f,
        };
        let map = Map {
            cols,
            coordinates,
            functionals: blocks::<FUNCTIONAL_BLOCK>(&s, nt, &kept, &order),
        };
        let out_rows = fbase + kept.len().div_ceil(FUNCTIONAL_BLOCK) * FUNCTIONAL_BLOCK;
        // The polynomial of every computed row, in the layout of `out`.
        let mut layout = vec![[0.0; 3]; out_rows];
        layout[..f].copy_from_slice(&rpoly[..f]);
        for (place, &r) in layout[fbase..].iter_mut().zip(&kept) {
            *place = rpoly[r];
        }

        let quadratic = match &dissipation.dense {
            Some((r1, r2)) => {
                // Re(R1 E_i E_j + R2 E_i Ē_j) in x, y: Q[a][b] over the entries of w, summed
                // straight into the packed upper triangle (Q'_ab = Q_ab + Q_ba off it).
                let m = 2 * nt;
                let at = |a: usize, b: usize| {
                    let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
                    hi * (hi + 1) / 2 + lo
                };
                let mut packed = vec![0.0; m * (m + 1) / 2];
                for i in 0..nt {
                    let (xi, yi) = (2 * position[i], 2 * position[i] + 1);
                    for j in 0..nt {
                        let (a, b) = (r1[i * nt + j], r2[i * nt + j]);
                        let (xj, yj) = (2 * position[j], 2 * position[j] + 1);
                        packed[at(xi, xj)] += a.re + b.re;
                        packed[at(yi, yj)] += b.re - a.re;
                        packed[at(xi, yj)] += b.im - a.im;
                        packed[at(yi, xj)] += -a.im - b.im;
                    }
                }
                for &(i, c) in &folded {
                    let (xi, yi) = (2 * position[i], 2 * position[i] + 1);
                    packed[at(xi, xi)] += c;
                    packed[at(yi, yi)] += c;
                }
                Quadratic::Dense(packed)
            }
            None => {
                // By the later position of the two terms: the active ones are a prefix.
                let mut pairs: Vec<(usize, usize, [f64; 4])> = dissipation
                    .products
                    .iter()
                    .map(|&(i, j, r1, r2)| {
                        let (sum, diff) = (r1 + r2, r2 - r1);
                        let q = [sum.re, diff.re, diff.im, -sum.im];
                        (position[i], position[j], q)
                    })
                    .chain(
                        folded
                            .iter()
                            .map(|&(i, c)| (position[i], position[i], [c, c, 0.0, 0.0])),
                    )
                    .collect();
                pairs.sort_by_key(|p| p.0.max(p.1));
                Quadratic::Pairs(pairs)
            }
        };
        Sampler {
            k,
            drop_at,
            active: nt,
            w: vec![0.0; 2 * nt],
            out: vec![0.0; out_rows],
            fbase,
            slot,
            order,
            poly_terms: (0..3)
                .rev()
                .find(|&d| layout.iter().any(|p| p[d] != 0.0))
                .map_or(0, |d| d + 1),
            poly: [0, 1, 2].map(|d| layout.iter().map(|p| p[d]).collect()),
            map,
            slow,
            quadratic,
            direct,
            direct_rest,
            direct_active,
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

    /// The terms the last [`Sampler::eval`] used (all before the first): those a later
    /// time's evaluation can use.
    pub fn live(&self) -> &[usize] {
        &self.order[..self.active]
    }

    /// The terms the last evaluation left out (negligible from then on).
    pub fn dropped(&self) -> &[usize] {
        &self.order[self.active..]
    }

    /// The values at phase time τ, `e` holding E_j = e^{λ_j τ} (the terms of
    /// [`Sampler::live`] at least). Unless `full`, only the functionals: the modal
    /// coordinates z (left holding their polynomial parts) and the dissipated energy (NaN)
    /// are not evaluated — what the extremes search asks for needs neither.
    pub fn eval(&mut self, tau: f64, e: &[C64], lambda: &[C64], full: bool) -> Sampled<'_> {
        // The terms that still matter at τ: those with drop_at > τ, a prefix (`drop_at`
        // decreases along the positions). Any τ of the phase may be asked, not only
        // increasing ones; from the last count, the samples' τ move it by a step or none.
        let drop_at = &self.drop_at;
        let mut active = self.active.min(drop_at.len());
        while active > 0 && drop_at[active - 1] <= tau {
            active -= 1;
        }
        while active < drop_at.len() && drop_at[active] > tau {
            active += 1;
        }
        self.active = active;
        let width = 2 * self.active;
        for (w, &j) in self.w.chunks_exact_mut(2).zip(&self.order[..self.active]) {
            w[0] = e[j].re;
            w[1] = e[j].im;
        }
        let k = self.k;
        let f = 2 * k;
        let [p0, p1, p2] = &self.poly;
        // (The same values as a + τ(b + τc) for the zero coefficients left out.)
        match self.poly_terms {
            0 => self.out.fill(0.0),
            1 => self.out[..p0.len()].copy_from_slice(p0),
            2 => {
                for ((o, a), b) in self.out.iter_mut().zip(p0).zip(p1) {
                    *o = a + tau * b;
                }
            }
            _ => {
                for (((o, a), b), c) in self.out.iter_mut().zip(p0).zip(p1).zip(p2) {
                    *o = a + tau * (b + tau * c);
                }
            }
        }
        if let Ok(i) = self.slot[HUB_INTEGRAL] {
            let [c0, c1, c2, c3] = self.hub_cubic;
            self.out[self.fbase + i] = c0 + tau * (c1 + tau * (c2 + tau * c3));
        }
        let w = &self.w[..width];
        let map = &self.map;
        let (z, functionals) = self.out.split_at_mut(self.fbase);
        match &map.coordinates {
            _ if !full => {}
            Coordinates::Dense(blocks) => add_blocks(z, blocks, map.cols, w),
            Coordinates::Sparse { entries, active } => {
                for &(c, r, v) in &entries[..active[self.active]] {
                    z[r as usize] += w[c as usize] * v;
                }
            }
            Coordinates::Pairs(pairs) => add_pairs(z, pairs, w),
        }
        add_blocks(functionals, &map.functionals, map.cols, w);
        let mut slow = [0.0; 3];
        for &(j, coefs) in &self.slow {
            let p = phi_given(lambda[j], tau, e[j]);
            for (acc, c) in slow.iter_mut().zip(coefs) {
                *acc += (c * p).re;
            }
        }
        let row = |r: usize| match self.slot[r] {
            Ok(i) => self.out[self.fbase + i],
            Err(v) => v,
        };
        let rate = row(RATE) + slow[0];
        let mut d = self.linear * tau - self.constant + row(CROSS) + slow[2];
        match &self.quadratic {
            _ if !full => d = f64::NAN,
            Quadratic::Dense(packed) => {
                // Σ_b w_b Σ_{a ≤ b} Q'_ab w_a, the columns of the active block (each column's
                // sum in two lanes, by pairs of entries, its odd last entry apart).
                let mut start = 0;
                let mut acc = [0.0; 2];
                for (b, &wb) in w.iter().enumerate() {
                    let col = &packed[start..=start + b];
                    start += b + 1;
                    let (cq, cw) = (col.chunks_exact(2), w[..=b].chunks_exact(2));
                    let last = cq.remainder().first().map_or(0.0, |q| q * wb);
                    let mut lanes = [0.0; 2];
                    for (q, x) in cq.zip(cw) {
                        lanes[0] += q[0] * x[0];
                        lanes[1] += q[1] * x[1];
                    }
                    acc[b % 2] += wb * ((lanes[0] + lanes[1]) + last);
                }
                d += acc[0] + acc[1];
            }
            Quadratic::Pairs(pairs) => {
                let active = self.active;
                let n = pairs.partition_point(|p| p.0.max(p.1) < active);
                for &(pi, pj, [a, b, c, dd]) in &pairs[..n] {
                    let (xi, yi, xj, yj) = (w[2 * pi], w[2 * pi + 1], w[2 * pj], w[2 * pj + 1]);
                    d += (a * xi * xj + b * yi * yj) + (c * xi * yj + dd * yi * xj);
                }
            }
        }
        let n_direct = if full {
            self.direct_active[self.active]
        } else {
            0
        };
        for p in &self.direct[..n_direct] {
            let (i, j, a, s) = (p.i, p.j, p.a, p.s);
            if p.real {
                // φ(s, τ) real: (E_iĒ_j − 1)/s with E_iĒ_j = |E_i|² or the product of two
                // real E, or expm1 where that would cancel.
                let (s, x) = (s.re, s.re * tau);
                let phi = if x.abs() >= 0.5 {
                    let est = if i == j && p.conjugate {
                        e[i].norm_sqr()
                    } else {
                        e[i].re * e[j].re
                    };
                    (est - 1.0) / s
                } else {
                    x.exp_m1() / s
                };
                d += a.re * phi;
                continue;
            }
            let est = if p.conjugate {
                e[i] * e[j].conj()
            } else {
                e[i] * e[j]
            };
            d += (a * phi_given(s, tau, est)).re;
        }
        d += self.direct_rest[n_direct];
        let (q1, q1_rate, acc_q1) = (row(Q1), row(Q1_RATE), row(ACC_Q1));
        let (tip, tip_rate, acc_tip) = (row(TIP), row(TIP_RATE), row(ACC_TIP));
        let (momentum, hold, hub_integral) = (row(MOMENTUM), row(HOLD), row(HUB_INTEGRAL));
        if self.cyclic {
            self.out[0] += rate;
        }
        Sampled {
            z: &self.out[..f],
            joint_angle: q1 + if self.cyclic { self.hub0 * rate } else { 0.0 },
            joint_rate: q1_rate,
            joint_acceleration: acc_q1,
            tip,
            tip_rate,
            tip_acceleration: acc_tip,
            momentum,
            hold,
            hub_integral: hub_integral + slow[1],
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The row-pair form of classical coordinates sums every row as the entry list does
    /// (values equal, zeros up to their sign), for terms on two rows in either order, on
    /// one row, in one column only, and empty; a term on three rows keeps the list.
    #[test]
    fn row_pairs_sum_as_the_entries_do() {
        let mut next = super::super::test_draws(0x9e37_79b9_7f4a_7c15);
        let k = 7;
        let mut entries = Vec::new();
        let mut counts = vec![0];
        for p in 0..k {
            let (a, b) = (p as u32, (k + p) as u32);
            let cols: &[(u32, &[u32])] = match p % 5 {
                0 => &[(0, &[0, 1]), (1, &[0, 1])],
                1 => &[(0, &[1]), (1, &[0])],
                2 => &[(0, &[0])],
                3 => &[(1, &[0, 1])],
                _ => &[],
            };
            for &(part, which) in cols {
                for &w in which {
                    let row = if w == 0 { a } else { b };
                    entries.push((2 * p as u32 + part, row, next()));
                }
            }
            counts.push(entries.len());
        }
        let pairs = row_pairs(&entries, &counts).expect("two rows per term");
        let w: Vec<f64> = (0..2 * k).map(|_| next()).collect();
        let start: Vec<f64> = (0..2 * k).map(|_| next()).collect();
        for active in 0..=k {
            let mut listed = start.clone();
            for &(c, r, v) in &entries[..counts[active]] {
                listed[r as usize] += w[c as usize] * v;
            }
            let mut paired = start.clone();
            add_pairs(&mut paired, &pairs, &w[..2 * active]);
            for (p, q) in listed.iter().zip(&paired) {
                assert_eq!((p + 0.0).to_bits(), (q + 0.0).to_bits(), "active {active}");
            }
        }
        let three = [(0, 0, 1.0), (0, 3, 1.0), (1, 5, 1.0)];
        assert!(row_pairs(&three, &[0, 3]).is_none());
    }
}
