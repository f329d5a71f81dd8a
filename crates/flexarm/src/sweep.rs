//! The grid and the columns of a parameter sweep: the names and values of the rows of
//! `flexarm sweep`'s `sweep.csv` and of the Python `flexarm.sweep`, which both build
//! their grids and rows from here.
//!
//! A sweep sets its keys to every point of the Cartesian product of their values (with
//! [`scenario::overrides::set_number`](crate::scenario::overrides::set_number)), the
//! first key varying slowest: point `index` has the values [`point`] gives. A row is the
//! point, the continuous solution's [`OUTCOME_COLUMNS`] (prefixed `continuous_`), the
//! FE model's element count and solution (prefixed `fe_`) and, with a simulation, the
//! [`SIMULATION_COLUMNS`].
//!
//! ```
//! use flexarm::sweep::{grid_len, point};
//! let axes: [&[f64]; 2] = [&[1.0, 2.0], &[10.0, 20.0, 30.0]];
//! assert_eq!(grid_len(axes.iter().map(|a| a.len())), Some(6));
//! assert_eq!(point(&axes, 4), vec![2.0, 20.0]);
//! ```

use crate::dynamics::Summary;
use crate::impulse::Outcome;

/// Most points one sweep may have (the grid is expanded in memory).
pub const MAX_POINTS: usize = 10_000_000;

/// The twelve columns of one impulsive solution, after the `continuous_` or `fe_`
/// prefix, in the order of [`outcome_values`]: joint rate (rad/s), tip rate (m/s),
/// object velocity x, y (m/s), contact impulse x, y (N s), joint reaction impulse x, y
/// (N s), kinetic energy before and after (J), angular momentum about the joint before
/// and after (kg m²/s).
pub const OUTCOME_COLUMNS: [&str; 12] = [
    "joint_rate",
    "tip_rate",
    "object_velocity_x",
    "object_velocity_y",
    "contact_impulse_x",
    "contact_impulse_y",
    "joint_reaction_x",
    "joint_reaction_y",
    "energy_before",
    "energy_after",
    "angular_momentum_before",
    "angular_momentum_after",
];

/// The columns of a simulated point: the first five in the order of
/// [`simulation_values`] (peak tip deflection m, peak root moment N m, settle time s,
/// final joint angle rad, the number of impacts on stops, walls and the object), then the
/// failure's reason (text, empty without a failure).
pub const SIMULATION_COLUMNS: [&str; 6] = [
    "peak_tip_deflection",
    "peak_root_moment",
    "settle_time",
    "final_joint_angle",
    "impacts",
    "simulation_failure",
];

/// The values of [`OUTCOME_COLUMNS`] of an impulsive outcome (units there).
pub fn outcome_values(o: &Outcome) -> [f64; 12] {
    o.quantities().map(|(_, value)| value)
}

/// The numeric values of the first five [`SIMULATION_COLUMNS`] of a simulation (units
/// there); the settle time is `None` when the arm did not settle.
pub fn simulation_values(s: &Summary) -> [Option<f64>; 5] {
    [
        Some(s.peak_tip_deflection),
        Some(s.peak_root_moment),
        s.settle_time,
        Some(s.final_joint_angle),
        Some(s.impacts.len() as f64),
    ]
}

/// The number of points of the grid whose axes have `lens` values each; `None` when
/// it exceeds [`MAX_POINTS`].
pub fn grid_len(lens: impl IntoIterator<Item = usize>) -> Option<usize> {
    lens.into_iter().try_fold(1usize, |len, n| {
        len.checked_mul(n).filter(|&n| n <= MAX_POINTS)
    })
}

/// The values of point `index` (< the product of the axes' lengths), one per axis, the
/// first axis varying slowest (row-major order).
pub fn point<A: AsRef<[f64]>>(axes: &[A], index: usize) -> Vec<f64> {
    let mut rest = index;
    let mut values = vec![0.0; axes.len()];
    for (k, a) in axes.iter().enumerate().rev() {
        let a = a.as_ref();
        values[k] = a[rest % a.len()];
        rest /= a.len();
    }
    values
}

/// A number in Rust's shortest round-trip form: plain near unity, with an exponent for
/// very small or large magnitudes (Rust's plain form of 1e-300 has 300 digits); the
/// cells of `sweep.csv` and `trajectory.csv`, and the values in sweep messages.
pub fn number(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || !a.is_finite() || (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::impulse::{ImpulseProblem, solve_continuous};

    #[test]
    fn points_count_with_the_first_axis_slowest() {
        let axes = vec![vec![1.0, 2.0], vec![10.0, 20.0, 30.0]];
        let all: Vec<Vec<f64>> = (0..6).map(|i| point(&axes, i)).collect();
        assert_eq!(all[0], [1.0, 10.0]);
        assert_eq!(all[2], [1.0, 30.0]);
        assert_eq!(all[3], [2.0, 10.0]);
        assert_eq!(grid_len([2, 3]), Some(6));
        assert_eq!(grid_len([MAX_POINTS, 1]), Some(MAX_POINTS));
        assert_eq!(grid_len([MAX_POINTS, 2]), None);
        assert_eq!(grid_len([usize::MAX, 2]), None);
    }

    #[test]
    fn outcome_values_follow_the_columns() {
        let o = solve_continuous(&ImpulseProblem::paper()).unwrap().outcome;
        let v = outcome_values(&o);
        assert_eq!(v[0].to_bits(), o.joint_rate.to_bits());
        assert_eq!(v[3].to_bits(), o.object_velocity[1].to_bits());
        assert_eq!(v[7].to_bits(), o.joint_reaction_impulse[1].to_bits());
        assert_eq!(v[11].to_bits(), o.angular_momentum_after.to_bits());
        assert_eq!(OUTCOME_COLUMNS.len(), v.len());
    }

    #[test]
    fn numbers_round_trip() {
        for x in [
            0.0,
            -0.0,
            1.0,
            -0.36190476190476,
            1e-300,
            -1.1e-12,
            2.5e20,
            0.5,
        ] {
            let t = number(x);
            assert_eq!(t.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{t}");
        }
        assert_eq!(number(1e-300), "1e-300");
        assert_eq!(number(0.725), "0.725");
    }
}
