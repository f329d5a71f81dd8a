//! Pins the statistics of Hairer's own Fortran codes on the Arenstorf orbit.
//!
//! Reference: `dop853.f` and `dopri5.f` (gfortran -O2), driven as in Hairer's `dr_dop853.f`
//! / `dr_dopri5.f`: μ = 0.012277471, y0 = (0.994, 0, 0, −2.00158510637908252240537862224),
//! one period T = 17.0652165601579625588917206249, rtol = atol = tol, automatic first step
//! (`HINIT`), IOUT = 0 (no dense output, so DOP853 spends no extra stages).
//!
//! | code | tol | accepted | rejected | f-evals | error at T |
//! |---|---|---|---|---|---|
//! | dop853.f | 1e-6 | 65 | 22 | 1035 | 7.532e-3 |
//! | dop853.f | 1e-10 | 176 | 59 | 2785 | 8.877e-7 |
//! | dopri5.f | 1e-6 | 139 | 23 | 986 | 4.167e-2 |
//! | dopri5.f | 1e-10 | 841 | 0 | 5060 | 2.578e-6 |
//!
//! The error is the Euclidean norm of y(T) − y0 (the orbit is periodic).

use flexarm::integrate::{Method, Options, samples::Arenstorf, solve};

struct Reference {
    method: Method,
    tol: f64,
    accepted: u64,
    rejected: u64,
    evaluations: u64,
    error: f64,
}

const REFERENCES: [Reference; 4] = [
    Reference {
        method: Method::Dop853,
        tol: 1e-6,
        accepted: 65,
        rejected: 22,
        evaluations: 1035,
        error: 7.532e-3,
    },
    Reference {
        method: Method::Dop853,
        tol: 1e-10,
        accepted: 176,
        rejected: 59,
        evaluations: 2785,
        error: 8.877e-7,
    },
    Reference {
        method: Method::Dopri5,
        tol: 1e-6,
        accepted: 139,
        rejected: 23,
        evaluations: 986,
        error: 4.167e-2,
    },
    Reference {
        method: Method::Dopri5,
        tol: 1e-10,
        accepted: 841,
        rejected: 0,
        evaluations: 5060,
        error: 2.578e-6,
    },
];

fn run(r: &Reference) -> (flexarm::integrate::Stats, f64) {
    let options = Options {
        method: r.method,
        rtol: r.tol,
        atol: r.tol,
        ..Options::default()
    };
    let (y, stats) = solve(
        options,
        &mut Arenstorf::new(),
        0.0,
        &Arenstorf::Y0,
        Arenstorf::PERIOD,
    )
    .expect("the Arenstorf orbit integrates");
    let error = y
        .iter()
        .zip(Arenstorf::Y0)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f64>()
        .sqrt();
    (stats, error)
}

#[test]
fn arenstorf_statistics_match_hairers_fortran() {
    for r in &REFERENCES {
        let (stats, error) = run(r);
        eprintln!(
            "{:?} tol {:e}: {stats:?}, error {error:.4e}",
            r.method, r.tol
        );
    }
    for r in &REFERENCES {
        let (stats, error) = run(r);
        let what = format!("{:?} at tol {:e}", r.method, r.tol);
        assert_eq!(stats.accepted, r.accepted, "accepted steps, {what}");
        assert_eq!(stats.rejected, r.rejected, "rejected steps, {what}");
        assert_eq!(stats.evaluations, r.evaluations, "f evaluations, {what}");
        assert!(
            (error / r.error - 1.0).abs() < 5e-3,
            "final error {error:e} vs Fortran {:e}, {what}",
            r.error
        );
    }
}
