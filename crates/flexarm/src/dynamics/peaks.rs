//! The continuous-time extremes of the run's outputs: max |x(t)| over the whole motion for
//! the tip deflection, the root bending moment and the tip shear, located on each
//! propagator's continuous representation (the integrators' dense output, the exact
//! propagator's closed form), not only at the output samples.
//!
//! The driver ([`simulate`](super::simulate::simulate)) hands [`PeakSearch::span`] one span
//! at a time — an accepted step of DOPRI5/DOP853/RADAU5, or a whole phase of the exact
//! propagator — with a grid of values on it and an evaluator valid anywhere in the span.
//! Every local maximum of |x| on the grid (an interior point not below its neighbours, or an
//! end point not below its one neighbour and with |x| growing from it into the span) whose
//! value is within [`MARGIN`] of the largest value found so far brackets a maximum of the
//! continuous |x(t)| between its neighbours; Brent's minimization without derivatives
//! ([`maximize`]) refines it — unless the grid shows it cannot reach the largest value so
//! far: an interior grid maximum a with neighbours l, r is skipped when a + (2a − l − r) is
//! below it, eight times the excess (r − l)²/(8(2a − l − r)) ≤ (2a − l − r)/8 of the
//! parabola through the three points — or when the grid does not resolve the oscillation
//! there (2a − l − r > a: fewer than about six grid points per period), where a bracket
//! holds many maxima and Brent's search would find any one of them. Such a quantity's
//! extreme is then the largest grid or refined value, a lower bound (measured: the
//! undamped 10-s run's tip shear, dominated by the highest FE modes, had every sample
//! refined, eight times the cost of the run without the search). The maximum over the
//! spans is the run's extreme: ≥ every sampled value, and equal to the continuous one
//! whenever the grid resolves the quantity's local maxima (the steppers' grid is each step
//! quartered, the exact propagator's the samples and the phase ends).
//!
//! The exact propagator's tip deflection is searched with its derivatives instead
//! ([`PeakSearch::span_with_tip`]): its rate x' at every grid point (a row of the phase's
//! sampler, in every sample), its acceleration x'' wherever it is evaluated, and the
//! phase's closed form as bounds ([`TipTerms`]: x = a polynomial of degree ≤ 2 + Σ terms
//! of size ≤ a_j with n-th derivatives ≤ a_j|λ_j|ⁿ). An interval between grid points
//! cannot hold a value above the largest so far, and is not searched, when the cubic
//! Hermite interpolant H of the values and rates at its ends (its maximum in closed form)
//! plus the bound Σ a_j min((|λ_j|h)⁴/384, 2 + |λ_j|h/4) on |x − H| stays below it, or
//! when the Taylor bound from an end with known x'' (x within Σ a_j|λ_j|³ s³/6 of the
//! parabola) does; the intervals with the highest bounds are searched first. An interval
//! left is split at Newton's step on x' from an end (x'/x'', towards a maximum of |x|),
//! else at H's maximum, else at its midpoint, and its parts are tested again, until every
//! part is settled (up to a rise of 1e-15 of the maximum: the evaluations' own rounding is
//! about 1e-14 of it). So the tip deflection's extreme is the continuous one, proven up to
//! rounding, resolved grid or not (a safeguard — 40 halvings of an interval, one
//! evaluation per grid point and 64 more per phase — would leave a lower bound); a maximum
//! takes about three evaluations after the Hermite guess, against about fifteen for
//! Brent's search. Measured on the undamped 10-s run: 91 evaluations in 49 intervals of
//! the 5000 (whose ripple from the highest modes keeps the bound at 7 % of the peak at
//! the 2-ms samples), instead of 214 Brent searches (about 3800 evaluations); the paper's
//! run, 20 instead of two Brent searches. The root moment and the tip shear keep the grid
//! search (their rates would need the jerk and the hub torque's rate).

/// A grid maximum is refined when it is at least (1 − `MARGIN`) times the largest value so
/// far: a continuous maximum cannot hide below a grid maximum further down than that
/// unless the quantity changes by more than a quarter of its extreme between two grid
/// points.
pub(crate) const MARGIN: f64 = 0.25;

/// Tolerance of the location in time, relative to the bracket's width (plus the rounding
/// of t itself). The value is then exact to rounding: near a maximum an error δt changes x
/// by x''δt²/2, and where the grid resolves x (ω·width ≤ 2) that is below 2e-16 |x|. A
/// search takes about 15 evaluations instead of the 40 a 1e-12 |t| tolerance needed.
const TIME_TOL: f64 = 1e-8;

/// The running extremes of the three quantities (index 0: tip deflection q6, m; 1: root
/// moment M(0), N m; 2: tip shear, N), as max |x| and the time where it is taken.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct PeakSearch {
    /// max |x_k|.
    pub value: [f64; 3],
    /// Time of the maximum, s.
    pub time: [f64; 3],
}

impl PeakSearch {
    /// Takes one value x(t) into the running maxima.
    pub fn record(&mut self, t: f64, x: [f64; 3]) {
        for k in 0..3 {
            let a = x[k].abs();
            if a > self.value[k] {
                self.value[k] = a;
                self.time[k] = t;
            }
        }
    }

    /// One span: `grid` holds (t, x(t)) at increasing times covering it, `eval(t)` gives
    /// x(t) anywhere between the first and the last grid time. Records the grid and refines
    /// each qualifying local grid maximum (module docs).
    pub fn span(&mut self, grid: &[(f64, [f64; 3])], eval: &mut dyn FnMut(f64) -> [f64; 3]) {
        for &(t, x) in grid {
            self.record(t, x);
        }
        for k in 0..3 {
            self.grid_maxima(k, grid, eval);
        }
    }

    /// One span whose tip deflection (quantity 0) is a closed form bounded by `terms`:
    /// `tip[i]` holds its rate at `grid[i]` and, where known, its acceleration; `eval(t)`
    /// gives (x(t), its rate, its acceleration). The tip deflection's extreme is found by
    /// [`Self::tip_maxima`], the two others as in [`Self::span`].
    pub fn span_with_tip(
        &mut self,
        grid: &[(f64, [f64; 3])],
        tip: &[(f64, Option<f64>)],
        terms: &TipTerms,
        eval: &mut dyn FnMut(f64) -> ([f64; 3], f64, f64),
    ) {
        debug_assert_eq!(grid.len(), tip.len());
        for &(t, x) in grid {
            self.record(t, x);
        }
        let nodes: Vec<Node> = grid
            .iter()
            .zip(tip)
            .map(|(&(t, x), &(d, dd))| Node { t, x: x[0], d, dd })
            .collect();
        self.tip_maxima(&nodes, terms, eval);
        let mut values = |t: f64| eval(t).0;
        for k in 1..3 {
            self.grid_maxima(k, grid, &mut values);
        }
    }

    /// The refinement of quantity k's local grid maxima (module docs).
    fn grid_maxima(
        &mut self,
        k: usize,
        grid: &[(f64, [f64; 3])],
        eval: &mut dyn FnMut(f64) -> [f64; 3],
    ) {
        let m = grid.len();
        if m < 2 {
            return;
        }
        for i in 0..m {
            let a = grid[i].1[k].abs();
            let left = (i > 0).then(|| grid[i - 1].1[k].abs());
            let right = (i + 1 < m).then(|| grid[i + 1].1[k].abs());
            // A plateau yields one candidate (strict on the left).
            let is_max = left.is_none_or(|l| a > l) && right.is_none_or(|r| a >= r);
            if !is_max || a == 0.0 || a < (1.0 - MARGIN) * self.value[k] {
                continue;
            }
            // Between its neighbours a resolved maximum exceeds the grid value by at
            // most the parabola's (r − l)²/(8(2a − l − r)) ≤ (2a − l − r)/8; with
            // eight times that margin, a maximum that cannot reach the largest value
            // so far is not refined (in a steady oscillation almost none is).
            // A grid that does not resolve the oscillation there (2a − l − r > a: fewer
            // than about six grid points per period, e.g. the high modes' content of
            // the tip shear between the exact propagator's samples) brackets no single
            // maximum; refining it would cost a search per sample and find some local
            // maximum, no better bound. The grid values stand for it.
            if let (Some(l), Some(r)) = (left, right)
                && (a + (2.0 * a - l - r) < self.value[k] || 2.0 * a - l - r > a)
            {
                continue;
            }
            let ta = grid[i.saturating_sub(1)].0;
            let tb = grid[(i + 1).min(m - 1)].0;
            if tb <= ta {
                continue;
            }
            // An end of the span holds a maximum inside only if |x| grows into the
            // span from it (probed a millionth of the bracket inside); otherwise the
            // end value itself is the largest near it (and the neighbouring span sees
            // the other side). So a monotone growth costs one probe, not a search.
            if i == 0 || i + 1 == m {
                let eps = 1e-6 * (tb - ta);
                let t = if i == 0 { ta + eps } else { tb - eps };
                let x = eval(t);
                self.record(t, x);
                if x[k].abs() <= a {
                    continue;
                }
            }
            // Every evaluation is a value of the motion: all of them count.
            let mut seen = *self;
            maximize(
                &mut |t| {
                    let x = eval(t);
                    seen.record(t, x);
                    x[k].abs()
                },
                ta,
                tb,
            );
            *self = seen;
        }
    }

    /// The tip deflection's maximum over a span where it is a closed form bounded by
    /// `terms` (module docs): every interval between grid nodes whose Hermite bound can
    /// exceed the largest value so far is refined, the highest bound first.
    fn tip_maxima(
        &mut self,
        nodes: &[Node],
        terms: &TipTerms,
        eval: &mut dyn FnMut(f64) -> ([f64; 3], f64, f64),
    ) {
        let widest = nodes
            .windows(2)
            .map(|p| p[1].t - p[0].t)
            .fold(0.0, f64::max);
        let error = terms.hermite_error(widest);
        let mut open: Vec<(f64, usize)> = nodes
            .windows(2)
            .enumerate()
            .filter_map(|(i, p)| {
                let (l, r) = (&p[0], &p[1]);
                // First the cruder |H| ≤ max(|x_l|, |x_r|) + h max(|x'_l|, |x'_r|)/4.
                let crude = (l.x.abs().max(r.x.abs())
                    + 0.25 * (r.t - l.t) * l.d.abs().max(r.d.abs()))
                    * (1.0 + 1e-14);
                if crude + error <= self.value[0] {
                    return None;
                }
                let b = hermite_max(l, r).0 + error;
                (b > self.value[0]).then_some((b, i))
            })
            .collect();
        open.sort_by(|p, q| q.0.total_cmp(&p.0));
        let mut budget = TIP_BUDGET + nodes.len();
        for (b, i) in open {
            if b <= self.value[0] {
                break;
            }
            self.tip_interval(nodes[i], nodes[i + 1], terms, eval, 0, &mut budget);
        }
    }

    /// Refines the tip deflection's maximum on [l, r]: done when no value there can exceed
    /// the largest so far (by more than [`SLACK`]) — by the interval's Hermite bound, or by
    /// the Taylor bound from an end where the acceleration is known
    /// ([`taylor_stays_below`]); otherwise x is evaluated at the Newton step of x' from an
    /// end (towards a maximum of |x|), else at the Hermite interpolant's maximum (the
    /// midpoint when that is an end), and both parts are refined.
    fn tip_interval(
        &mut self,
        l: Node,
        r: Node,
        terms: &TipTerms,
        eval: &mut dyn FnMut(f64) -> ([f64; 3], f64, f64),
        depth: usize,
        budget: &mut usize,
    ) {
        let h = r.t - l.t;
        if h <= 0.0 {
            return;
        }
        let (top, u) = hermite_max(&l, &r);
        let best = self.value[0];
        if top + terms.hermite_error(h) <= best {
            return;
        }
        let bound = best * (1.0 + SLACK);
        let below = |x: f64, d: f64, c: Option<f64>| {
            c.is_some_and(|c| taylor_stays_below(x, d, c, terms.third, h, bound))
        };
        if below(l.x, l.d, l.dd) || below(r.x, -r.d, r.dd) {
            return;
        }
        if depth >= TIP_DEPTH || *budget == 0 {
            return;
        }
        *budget -= 1;
        let tol = TIME_TOL * h;
        let inside = |t: f64| t > l.t + tol && t < r.t - tol;
        // Newton's step on x' from an end whose |x| is concave there (x x'' < 0), the one
        // nearer its root first.
        let newton = |n: &Node| {
            n.dd.filter(|&c| n.x * c < 0.0)
                .map(|c| n.t - n.d / c)
                .filter(|&t| inside(t))
        };
        let t = match (newton(&l), newton(&r)) {
            (Some(a), Some(b)) => {
                if (a - l.t).abs() <= (r.t - b).abs() {
                    a
                } else {
                    b
                }
            }
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => {
                let t = l.t + u * h;
                if inside(t) { t } else { l.t + 0.5 * h }
            }
        };
        if t <= l.t || t >= r.t {
            return;
        }
        let (x, d, dd) = eval(t);
        self.record(t, x);
        let p = Node {
            t,
            x: x[0],
            d,
            dd: Some(dd),
        };
        // The part that may rise higher first: its maximum may settle the other.
        let rise = |a: &Node, b: &Node| hermite_max(a, b).0 + terms.hermite_error(b.t - a.t);
        let parts = if rise(&l, &p) >= rise(&p, &r) {
            [(l, p), (p, r)]
        } else {
            [(p, r), (l, p)]
        };
        for (a, b) in parts {
            self.tip_interval(a, b, terms, eval, depth + 1, budget);
        }
    }
}

/// Relative excess over the largest value so far that the tip deflection's search leaves
/// unrefined: a maximum is located until the parabola of its Taylor bound rises less than
/// this above the value found (the evaluations' own rounding is about 1e-14 of it).
const SLACK: f64 = 1e-15;

/// Halvings of a grid interval in the tip deflection's search (a safeguard; a search
/// takes about three evaluations).
const TIP_DEPTH: usize = 40;

/// Evaluations of a span's tip deflection search beyond one per grid node (a safeguard:
/// a quantity that the grid does not resolve keeps its grid and refined values, a lower
/// bound).
const TIP_BUDGET: usize = 64;

/// The tip deflection at a grid node: time, value, rate and (where evaluated) acceleration.
#[derive(Debug, Clone, Copy)]
struct Node {
    t: f64,
    x: f64,
    d: f64,
    dd: Option<f64>,
}

/// The tip deflection's closed form on a span as bounds: (a_j, |λ_j|) for each term, its
/// n-th derivative at most a_j |λ_j|ⁿ on the span; the polynomial part is of degree ≤ 2.
#[derive(Debug, Clone)]
pub(crate) struct TipTerms {
    terms: Vec<(f64, f64)>,
    /// Σ a_j |λ_j|³ ≥ |x'''| on the span.
    third: f64,
}

impl TipTerms {
    pub fn new(terms: Vec<(f64, f64)>) -> Self {
        let third = terms.iter().map(|&(a, l)| a * l * l * l).sum::<f64>() * (1.0 + 1e-12);
        TipTerms { terms, third }
    }

    /// A bound on |x − H| over an interval of width h, H the cubic Hermite interpolant of
    /// x and x' at its ends: term by term the smaller of |f''''| h⁴/384 and
    /// |f| + |H[f]| ≤ a(2 + |λ|h/4); the polynomial part is interpolated exactly.
    fn hermite_error(&self, h: f64) -> f64 {
        let e: f64 = self
            .terms
            .iter()
            .map(|&(a, l)| {
                let z = l * h;
                a * (z * z * z * z / 384.0).min(2.0 + 0.25 * z)
            })
            .sum();
        // Rounding of the sums and of the interpolant.
        e * (1.0 + 1e-12)
    }
}

/// max |H| over [l.t, r.t] of the cubic Hermite interpolant H of the values and rates at
/// l and r (rounding included), and the fraction u ∈ [0, 1] of the interval where taken.
fn hermite_max(l: &Node, r: &Node) -> (f64, f64) {
    let h = r.t - l.t;
    // H(u) = c0 + c1 u + c2 u² + c3 u³.
    let (c0, c1) = (l.x, h * l.d);
    let c2 = 3.0 * (r.x - l.x) - h * (2.0 * l.d + r.d);
    let c3 = 2.0 * (l.x - r.x) + h * (l.d + r.d);
    let at = |u: f64| (c0 + u * (c1 + u * (c2 + u * c3))).abs();
    let mut best = if l.x.abs() >= r.x.abs() {
        (l.x.abs(), 0.0)
    } else {
        (r.x.abs(), 1.0)
    };
    // H'(u) = c1 + 2 c2 u + 3 c3 u².
    let (qa, qb, qc) = (3.0 * c3, 2.0 * c2, c1);
    let mut consider = |u: f64| {
        if u > 0.0 && u < 1.0 {
            let v = at(u);
            if v > best.0 {
                best = (v, u);
            }
        }
    };
    quadratic_roots(qa, qb, qc, &mut consider);
    let round = 8.0 * f64::EPSILON * (c0.abs() + c1.abs() + c2.abs() + c3.abs());
    (best.0 + round, best.1)
}

/// Calls `f` with each real root of qa s² + qb s + qc (the critical points of a cubic),
/// in the cancellation-free form q = −(qb + sign(qb)√disc)/2, roots q/qa and qc/q.
fn quadratic_roots(qa: f64, qb: f64, qc: f64, f: &mut dyn FnMut(f64)) {
    if qa == 0.0 {
        if qb != 0.0 {
            f(-qc / qb);
        }
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let q = -0.5 * (qb + qb.signum() * disc.sqrt());
            f(q / qa);
            if q != 0.0 {
                f(qc / q);
            }
        }
    }
}

/// Whether |y(s)| ≤ `bound` for s ∈ [0, h], given y(0) = y0, y'(0) = d0, y''(0) = c and
/// |y'''| ≤ m3: by Taylor, y(s) lies within m3 s³/6 of the parabola y0 + d0 s + c s²/2,
/// so both cubics y0 + d0 s + c s²/2 ± m3 s³/6 must stay within ±`bound`.
fn taylor_stays_below(y0: f64, d0: f64, c: f64, m3: f64, h: f64, bound: f64) -> bool {
    let r = m3 / 6.0;
    cubic_max([y0, d0, 0.5 * c, r], h) <= bound && cubic_max([-y0, -d0, -0.5 * c, r], h) <= bound
}

/// max over s ∈ [0, h] of p0 + p1 s + p2 s² + p3 s³ (with the rounding of its terms).
fn cubic_max(p: [f64; 4], h: f64) -> f64 {
    let at = |s: f64| p[0] + s * (p[1] + s * (p[2] + s * p[3]));
    let mut m = at(0.0).max(at(h));
    // p' = p1 + 2 p2 s + 3 p3 s².
    let (qa, qb, qc) = (3.0 * p[3], 2.0 * p[2], p[1]);
    let mut consider = |s: f64| {
        if s > 0.0 && s < h {
            m = m.max(at(s));
        }
    };
    quadratic_roots(qa, qb, qc, &mut consider);
    let size = p[0].abs() + h * (p[1].abs() + h * (p[2].abs() + h * p[3].abs()));
    m + 4.0 * f64::EPSILON * size
}

/// The maximum of f on [a, b] for a unimodal f: Brent's method (golden section with
/// parabolic interpolation; R. P. Brent, *Algorithms for Minimization without Derivatives*,
/// Prentice-Hall 1973, ch. 5, procedure `localmin`, applied to −f), the location to
/// `TIME_TOL`·(b − a) + 2ε|t| (at most 200 evaluations). Returns (t, f(t)); on a monotone f
/// the end where f is largest.
// `w == x`, `v == x`, `v == w` ask, as in Brent's code, whether two of the remembered
// points are the same point (they are assigned from each other), not whether two computed
// values agree.
#[allow(clippy::float_cmp)]
pub(crate) fn maximize(f: &mut dyn FnMut(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    // c = (3 − √5)/2, the golden-section fraction.
    const C: f64 = 0.381_966_011_250_105_1;
    let (mut a, mut b) = (a, b);
    let width = b - a;
    let mut g = |t: f64| -f(t);
    let mut x = a + C * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = g(x);
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        let tol = TIME_TOL * width + 2.0 * f64::EPSILON * x.abs() + f64::MIN_POSITIVE;
        let t2 = 2.0 * tol;
        if (x - m).abs() <= t2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol {
            // Parabola through (v, fv), (w, fw), (x, fx).
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            let r = e;
            e = d;
            if p.abs() < (0.5 * q * r).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                if u - a < t2 || b - u < t2 {
                    d = if x < m { tol } else { -tol };
                }
                golden = false;
            }
        }
        if golden {
            e = if x < m { b - x } else { a - x };
            d = C * e;
        }
        let u = if d.abs() >= tol {
            x + d
        } else if d > 0.0 {
            x + tol
        } else {
            x - tol
        };
        let fu = g(u);
        if fu <= fx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            (v, fv) = (w, fw);
            (w, fw) = (x, fx);
            (x, fx) = (u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv) = (w, fw);
                (w, fw) = (u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    // The ends themselves (Brent's search never evaluates them).
    let (fa, fb) = (g(a), g(b));
    let mut best = (x, fx);
    for (t, ft) in [(a, fa), (b, fb)] {
        if ft < best.1 {
            best = (t, ft);
        }
    }
    (best.0, -best.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brent_finds_the_maximum_of_a_cosine_to_rounding() {
        // f(t) = cos(ω(t − t*)) e^{−0.1 t}: maximum near t*, located independently by the
        // root of f'(t) = 0: tan(ω(t − t*)) = −0.1/ω.
        let (omega, ts) = (10.7f64, 0.123_456_789f64);
        let exact_t = ts + (-0.1 / omega).atan() / omega;
        let f = |t: f64| (omega * (t - ts)).cos() * (-0.1 * t).exp();
        let mut count = 0;
        let (t, v) = maximize(
            &mut |t| {
                count += 1;
                f(t)
            },
            0.05,
            0.25,
        );
        assert!((t - exact_t).abs() < 1e-7, "{t} vs {exact_t}");
        assert!((v - f(exact_t)).abs() <= 4.0 * f64::EPSILON, "{v}");
        assert!(count < 80, "{count} evaluations");
    }

    #[test]
    fn brent_returns_the_larger_end_of_a_monotone_function() {
        let (t, v) = maximize(&mut |t| t * t, 1.0, 2.0);
        assert!((t - 2.0).abs() <= 4.0 * f64::EPSILON && (v - 4.0).abs() <= 16.0 * f64::EPSILON);
        let (t, v) = maximize(&mut |t| -t, 1.0, 2.0);
        assert!((t - 1.0).abs() <= 4.0 * f64::EPSILON && (v + 1.0).abs() <= 4.0 * f64::EPSILON);
    }

    #[test]
    fn a_peak_between_grid_points_is_found() {
        // x_k(t) = sin(ω t + φ_k): |x| peaks at 1 between the coarse grid's points.
        let omega = 2.0 * std::f64::consts::PI * 1.7;
        let x = |t: f64| [(omega * t).sin(), 2.0 * (omega * t + 1.0).sin(), 0.0];
        let grid: Vec<(f64, [f64; 3])> = (0..=20)
            .map(|i| (i as f64 * 0.047, x(i as f64 * 0.047)))
            .collect();
        let sampled = grid.iter().map(|g| g.1[0].abs()).fold(0.0, f64::max);
        let mut p = PeakSearch::default();
        p.span(&grid, &mut |t| x(t));
        assert!(1.0 - sampled > 1e-4, "the grid misses the peak: {sampled}");
        assert!(
            (p.value[0] - 1.0).abs() <= 4.0 * f64::EPSILON,
            "{}",
            p.value[0]
        );
        assert!(
            (p.value[1] - 2.0).abs() <= 8.0 * f64::EPSILON,
            "{}",
            p.value[1]
        );
        assert!(p.value[2] <= 0.0, "a zero quantity has a zero peak");
        // The maxima of |sin| are at ωt = π/2 + kπ.
        let phase = (omega * p.time[0]) % std::f64::consts::PI;
        assert!(
            (phase - 0.5 * std::f64::consts::PI).abs() < 1e-6,
            "{}",
            p.time[0]
        );
    }

    /// x(t) = Σ a_j cos(ω_j t + φ_j) with its rate and acceleration.
    fn cosines(modes: &[(f64, f64, f64)], t: f64) -> (f64, f64, f64) {
        modes.iter().fold((0.0, 0.0, 0.0), |(x, d, c), &(a, w, p)| {
            let (s, co) = (w * t + p).sin_cos();
            (x + a * co, d - a * w * s, c - a * w * w * co)
        })
    }

    #[test]
    fn the_tip_search_proves_the_maximum_between_the_samples() {
        // Two beating modes resolved by the 2-ms grid and a small one that is not
        // (ω h = 10): the maximum is the continuous one, found in a few evaluations.
        let modes = [
            (1.0, 2.0 * std::f64::consts::PI * 3.1, 0.3),
            (0.7, 2.0 * std::f64::consts::PI * 3.3, 1.1),
            (0.004, 5000.0, 0.2),
        ];
        let terms = TipTerms::new(modes.iter().map(|&(a, w, _)| (a, w)).collect());
        let h = 0.002;
        let grid: Vec<(f64, [f64; 3])> = (0..=1000)
            .map(|i| {
                let t = i as f64 * h;
                (t, [cosines(&modes, t).0, 0.0, 0.0])
            })
            .collect();
        let tip: Vec<(f64, Option<f64>)> = grid
            .iter()
            .map(|&(t, _)| (cosines(&modes, t).1, None))
            .collect();
        let mut count = 0;
        let mut p = PeakSearch::default();
        p.span_with_tip(&grid, &tip, &terms, &mut |t| {
            count += 1;
            let (x, d, c) = cosines(&modes, t);
            ([x, 0.0, 0.0], d, c)
        });
        // A sampling 1e-6 s apart: within Σ a ω²δ²/8 < 2e-8 of the true maximum.
        let dense = (0..=2_000_000)
            .map(|i| cosines(&modes, i as f64 * 1e-6).0.abs())
            .fold(0.0, f64::max);
        let sampled = grid.iter().map(|g| g.1[0].abs()).fold(0.0, f64::max);
        assert!(
            dense - sampled > 1e-3,
            "the grid misses the peak: {sampled} {dense}"
        );
        assert!(
            p.value[0] >= dense - 1e-15 && p.value[0] - dense < 2e-8,
            "{} vs {dense}",
            p.value[0]
        );
        assert!(count < 40, "{count} evaluations");
    }

    #[test]
    fn the_taylor_bound_holds_a_cubic_in_its_band() {
        // y = 1 − s²/2 + s³ (y''' = 6): within the band, not below it for a lower bound.
        assert!(taylor_stays_below(1.0, 0.0, -1.0, 6.0, 0.4, 1.0 + 1e-14));
        assert!(!taylor_stays_below(1.0, 0.0, -1.0, 6.0, 0.6, 1.0 + 1e-14));
        // A rate pointing up cannot be held below the start value.
        assert!(!taylor_stays_below(1.0, 1e-3, -1.0, 6.0, 0.1, 1.0));
        let (m, u) = hermite_max(
            &Node {
                t: 0.0,
                x: 0.0,
                d: 1.0,
                dd: None,
            },
            &Node {
                t: 2.0,
                x: 0.0,
                d: -1.0,
                dd: None,
            },
        );
        // H = u(1 − u)·2h·1 on the unit interval: 0.5 at u = 1/2.
        assert!(
            (m - 0.5).abs() < 1e-14 && (u - 0.5).abs() < 1e-14,
            "{m} {u}"
        );
    }
}
