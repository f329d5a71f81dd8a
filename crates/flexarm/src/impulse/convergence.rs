//! Convergence of the FE impulsive solution to the continuous one: errors,
//! observed orders and Richardson extrapolation.
//!
//! For a quantity x_N with x_N − x_∞ ≈ C N^(−p):
//! * observed order between N_i and N_j from the errors against the continuous
//!   solution: p = ln(e_i/e_j)/ln(N_j/N_i);
//! * order from three FE values alone (no reference needed): the root p of
//!   (x₂ − x₁)/(x₃ − x₂) = (N₁^(−p) − N₂^(−p))/(N₂^(−p) − N₃^(−p)), found by bisection;
//! * Richardson's estimate x_∞ ≈ x₃ + (x₃ − x₂)/((N₃/N₂)^p − 1).
//!
//! The Richardson estimate uses only FE values, so comparing it with the continuous
//! solution is an independent check of both.

use super::{ImpulseError, ImpulseProblem, Outcome, solve_continuous, solve_fe};
use serde::Serialize;

/// The quantities followed in a convergence study.
pub const METRICS: [&str; 5] = [
    "joint_rate",
    "tip_rate",
    "object_velocity_x",
    "object_velocity_y",
    "energy_after",
];

/// Value of metric `k` of [`METRICS`] in an outcome.
pub fn metric(o: &Outcome, k: usize) -> f64 {
    match k {
        0 => o.joint_rate,
        1 => o.tip_rate,
        2 => o.object_velocity[0],
        3 => o.object_velocity[1],
        _ => o.energy_after,
    }
}

/// Per-metric numbers of one row, in the order of [`METRICS`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MetricSet {
    /// joint_rate, rad/s (or its error/order).
    pub joint_rate: Option<f64>,
    /// tip_rate, m/s.
    pub tip_rate: Option<f64>,
    /// object_velocity x0, m/s.
    pub object_velocity_x: Option<f64>,
    /// object_velocity y0, m/s.
    pub object_velocity_y: Option<f64>,
    /// energy_after, J.
    pub energy_after: Option<f64>,
}

impl MetricSet {
    fn from_fn(f: impl Fn(usize) -> Option<f64>) -> Self {
        Self {
            joint_rate: f(0),
            tip_rate: f(1),
            object_velocity_x: f(2),
            object_velocity_y: f(3),
            energy_after: f(4),
        }
    }

    /// The value of metric k.
    pub fn get(&self, k: usize) -> Option<f64> {
        match k {
            0 => self.joint_rate,
            1 => self.tip_rate,
            2 => self.object_velocity_x,
            3 => self.object_velocity_y,
            _ => self.energy_after,
        }
    }
}

/// One FE row of a study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConvergenceRow {
    /// Number of elements N.
    pub elements: usize,
    /// The FE outcome.
    #[serde(flatten)]
    pub outcome: Outcome,
    /// FE minus continuous, per metric.
    pub error: MetricSet,
    /// Observed order against the previous row (from the errors), per metric.
    pub order: MetricSet,
    /// Richardson estimate from this and the two previous rows, per metric.
    pub richardson: MetricSet,
}

/// A convergence study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConvergenceStudy {
    /// The continuous (analytical) solution.
    pub continuous: Outcome,
    /// FE rows in the order of the element counts given.
    pub finite_element: Vec<ConvergenceRow>,
}

/// Runs the continuous and FE solutions for each element count.
pub fn study(
    problem: &ImpulseProblem,
    elements: &[usize],
) -> Result<ConvergenceStudy, ImpulseError> {
    let continuous = solve_continuous(problem)?.outcome;
    let outcomes = elements
        .iter()
        .map(|&n| solve_fe(problem, n).map(|s| s.outcome))
        .collect::<Result<Vec<_>, _>>()?;
    let rows = (0..elements.len())
        .map(|i| {
            let err = |k: usize, j: usize| metric(&outcomes[j], k) - metric(&continuous, k);
            let order = MetricSet::from_fn(|k| {
                (i > 0)
                    .then(|| observed_order(elements[i - 1], err(k, i - 1), elements[i], err(k, i)))
                    .flatten()
            });
            let richardson = MetricSet::from_fn(|k| {
                (i > 1)
                    .then(|| {
                        richardson(
                            [elements[i - 2], elements[i - 1], elements[i]],
                            [
                                metric(&outcomes[i - 2], k),
                                metric(&outcomes[i - 1], k),
                                metric(&outcomes[i], k),
                            ],
                        )
                    })
                    .flatten()
            });
            ConvergenceRow {
                elements: elements[i],
                outcome: outcomes[i].clone(),
                error: MetricSet::from_fn(|k| Some(err(k, i))),
                order,
                richardson,
            }
        })
        .collect();
    Ok(ConvergenceStudy {
        continuous,
        finite_element: rows,
    })
}

/// p = ln(e₁/e₂)/ln(N₂/N₁), when both errors are non-zero and the counts differ.
pub fn observed_order(n1: usize, e1: f64, n2: usize, e2: f64) -> Option<f64> {
    let (e1, e2) = (e1.abs(), e2.abs());
    if n1 == n2 || e1 == 0.0 || e2 == 0.0 || !e1.is_finite() || !e2.is_finite() {
        return None;
    }
    Some((e1 / e2).ln() / (n2 as f64 / n1 as f64).ln())
}

/// Order from three FE values and the Richardson-extrapolated limit.
pub fn richardson(n: [usize; 3], x: [f64; 3]) -> Option<f64> {
    let p = order_from_three(n, x)?;
    let ratio = (n[2] as f64 / n[1] as f64).powf(p);
    let est = x[2] + (x[2] - x[1]) / (ratio - 1.0);
    est.is_finite().then_some(est)
}

/// The algebraic order p implied by three values at increasing N (None if the
/// differences do not decrease monotonically in one direction).
pub fn order_from_three(n: [usize; 3], x: [f64; 3]) -> Option<f64> {
    if !(n[0] < n[1] && n[1] < n[2]) {
        return None;
    }
    let (d1, d2) = (x[1] - x[0], x[2] - x[1]);
    if d1 == 0.0 || d2 == 0.0 || d1.signum() != d2.signum() {
        return None;
    }
    let target = d1 / d2;
    let [a, b, c] = n.map(|v| v as f64);
    let ratio = |p: f64| (a.powf(-p) - b.powf(-p)) / (b.powf(-p) - c.powf(-p));
    // ratio(p) increases monotonically from its p→0 limit ln(b/a)/ln(c/b).
    let (mut lo, mut hi) = (1e-6, 60.0);
    if target <= ratio(lo) || target >= ratio(hi) {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if ratio(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn richardson_recovers_the_limit_of_an_exact_power_law() {
        // x_N = 2 + 3 N^-1.5: order 1.5, limit 2, on non-uniform counts.
        let f = |n: usize| 2.0 + 3.0 * (n as f64).powf(-1.5);
        let n = [4, 7, 19];
        let p = order_from_three(n, n.map(f)).unwrap();
        assert!((p - 1.5).abs() < 1e-9, "{p}");
        assert!((richardson(n, n.map(f)).unwrap() - 2.0).abs() < 1e-10);
        let e = |n: usize| f(n) - 2.0;
        assert!((observed_order(4, e(4), 7, e(7)).unwrap() - 1.5).abs() < 1e-12);
        assert!(order_from_three([4, 7, 19], [1.0, 2.0, 1.5]).is_none());
    }
}
