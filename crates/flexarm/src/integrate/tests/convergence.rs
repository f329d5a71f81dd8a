//! Convergence order: fixed-step runs show orders 5 and 8 (linear and nonlinear
//! problems); adaptive runs are tolerance proportional.

use super::{WithoutEvents, fixed_step, max_diff};
use crate::integrate::samples::{Arenstorf, Blowup, Harmonic, Kepler};
use crate::integrate::{Method, Options, Stepper, solve};

/// log2 of successive error ratios when the step is halved.
fn slopes(errs: &[f64]) -> Vec<f64> {
    errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

fn check_slopes(what: &str, errs: &[f64], lo: f64, hi: f64) {
    let s = slopes(errs);
    let shown: Vec<String> = errs.iter().map(|e| format!("{e:.3e}")).collect();
    eprintln!("{what}: errors {shown:?}, observed orders {s:.2?}");
    for order in s {
        assert!(order > lo && order < hi, "{what}: observed order {order}");
    }
}

/// Harmonic oscillator over [0, 10] with n fixed steps: error at t = 10.
fn harmonic_fixed(method: Method, n: usize) -> f64 {
    let h = 10.0 / n as f64;
    let mut sys = WithoutEvents(Harmonic::unit());
    let (y, stats) = solve(fixed_step(method, h), &mut sys, 0.0, &[0.0, 1.0], 10.0).unwrap();
    assert_eq!((stats.accepted, stats.rejected), (n as u64, 0));
    max_diff(&y, &sys.0.exact(0.0, &[0.0, 1.0], 10.0))
}

#[test]
fn fixed_step_order_on_the_harmonic_oscillator() {
    let e5: Vec<f64> = [10, 20, 40, 80, 160]
        .map(|n| harmonic_fixed(Method::Dopri5, n))
        .into();
    check_slopes("DOPRI5 harmonic", &e5, 4.85, 5.25);
    let e8: Vec<f64> = [10, 20, 40, 80]
        .map(|n| harmonic_fixed(Method::Dop853, n))
        .into();
    check_slopes("DOP853 harmonic", &e8, 7.8, 8.4);
}

/// Nonlinear problems. DOPRI5's small principal error coefficients make the asymptotic
/// regime start late, hence the eccentric Kepler orbit over many steps; DOP853 reaches
/// round-off quickly, hence y' = y² close to its singularity.
#[test]
fn fixed_step_order_on_nonlinear_problems() {
    let kepler = Kepler { eccentricity: 0.5 };
    let e5: Vec<f64> = [100, 200, 400, 800]
        .map(|n| {
            // Max error over the grid of one period (exact solution from Kepler's equation).
            let h = Kepler::PERIOD / n as f64;
            let mut sys = kepler;
            let mut s = Stepper::new(
                fixed_step(Method::Dopri5, h),
                &mut sys,
                0.0,
                &kepler.initial(),
                Kepler::PERIOD,
            )
            .unwrap();
            let mut worst = 0.0_f64;
            while !s.is_finished() {
                s.step(&mut sys).unwrap();
                worst = worst.max(max_diff(s.state(), &kepler.exact(s.time())));
            }
            worst
        })
        .into();
    check_slopes("DOPRI5 Kepler e = 0.5", &e5, 4.6, 5.5);
    let e8: Vec<f64> = [20, 40, 80]
        .map(|n| {
            let h = 0.9 / n as f64;
            let (y, _) =
                solve(fixed_step(Method::Dop853, h), &mut Blowup, 0.0, &[1.0], 0.9).unwrap();
            (y[0] - Blowup::exact(0.0, 1.0, 0.9)).abs()
        })
        .into();
    check_slopes("DOP853 y' = y^2", &e8, 7.4, 8.6);
}

/// Adaptive runs on the Arenstorf orbit: the global error is roughly proportional to the
/// tolerance, and DOPRI5's error falls like N^(−5..6) in the number N of evaluations.
/// (DOP853's error-versus-work slope at these tolerances is 11, above 8: its error
/// estimator mixes orders 5 and 3 and the runs are not yet asymptotic; the fixed-step tests
/// show the order.)
#[test]
fn adaptive_error_follows_the_tolerance() {
    for (method, slope_lo, slope_hi) in [(Method::Dopri5, 0.85, 1.2), (Method::Dop853, 0.95, 1.35)]
    {
        let mut rows = Vec::new();
        for k in 6..=12 {
            let tol = 10f64.powi(-k);
            let opts = Options {
                method,
                rtol: tol,
                atol: tol,
                ..Options::default()
            };
            let (y, stats) = solve(
                opts,
                &mut Arenstorf::new(),
                0.0,
                &Arenstorf::Y0,
                Arenstorf::PERIOD,
            )
            .unwrap();
            rows.push((tol, max_diff(&y, &Arenstorf::Y0), stats.evaluations as f64));
        }
        let (first, last) = (rows[0], rows[rows.len() - 1]);
        let slope_tol = (first.1 / last.1).log10() / (first.0 / last.0).log10();
        let work_order = (first.1 / last.1).ln() / (last.2 / first.2).ln();
        for (tol, err, n) in &rows {
            eprintln!("{method:?}: tol {tol:.0e}: error {err:.3e}, {n} evaluations");
        }
        eprintln!("{method:?}: d log err / d log tol = {slope_tol:.2}, error ~ N^-{work_order:.2}");
        assert!(
            slope_tol > slope_lo && slope_tol < slope_hi,
            "{method:?}: {slope_tol}"
        );
        if method == Method::Dopri5 {
            assert!(
                work_order > 4.5 && work_order < 7.0,
                "DOPRI5: work order {work_order}"
            );
        } else {
            assert!(work_order > 7.5, "DOP853: work order {work_order}");
        }
        for w in rows.windows(2) {
            assert!(
                w[1].2 > w[0].2,
                "{method:?}: more work at a tighter tolerance"
            );
        }
    }
}

/// The global error on the harmonic oscillator stays of the order of the tolerance.
#[test]
fn global_error_is_of_the_order_of_the_tolerance() {
    for method in [Method::Dopri5, Method::Dop853] {
        for tol in [1e-5, 1e-8, 1e-11] {
            let opts = Options {
                method,
                rtol: tol,
                atol: tol,
                ..Options::default()
            };
            let mut sys = WithoutEvents(Harmonic::unit());
            let (y, _) = solve(opts, &mut sys, 0.0, &[0.0, 1.0], 10.0).unwrap();
            let err = max_diff(&y, &sys.0.exact(0.0, &[0.0, 1.0], 10.0));
            assert!(
                err < 10.0 * tol && err > 1e-2 * tol,
                "{method:?} tol {tol:e}: error {err:e}"
            );
        }
    }
}
