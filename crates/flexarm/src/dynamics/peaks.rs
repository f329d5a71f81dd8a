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
        let m = grid.len();
        if m < 2 {
            return;
        }
        for k in 0..3 {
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
    }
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
}
