//! Dense output: accuracy against exact solutions, local accuracy on the Arenstorf orbit,
//! order of the continuous extension, exactness at the step ends, sampled output.

use super::{WithoutEvents, fixed_step, max_diff};
use crate::integrate::samples::{Arenstorf, Blowup, Harmonic};
use crate::integrate::{Method, Options, SampleClock, Stepper, solve};

/// Max error of the dense output at interior points and of the step-end values, on the
/// harmonic oscillator x = sin t over [0, 20].
fn harmonic_errors(method: Method, tol: f64) -> (f64, f64) {
    let mut sys = WithoutEvents(Harmonic::unit());
    let y0 = [0.0, 1.0];
    let opts = Options {
        method,
        rtol: tol,
        atol: tol,
        ..Options::default()
    };
    let mut s = Stepper::new(opts, &mut sys, 0.0, &y0, 20.0).unwrap();
    let (mut dense_err, mut grid_err) = (0.0_f64, 0.0_f64);
    let mut out = [0.0; 2];
    while !s.is_finished() {
        s.step(&mut sys).unwrap();
        let (a, b) = s.dense_interval().unwrap();
        for j in 1..20 {
            let t = a + (b - a) * j as f64 / 20.0;
            s.dense(t, &mut out);
            dense_err = dense_err.max(max_diff(&out, &sys.0.exact(0.0, &y0, t)));
        }
        grid_err = grid_err.max(max_diff(s.state(), &sys.0.exact(0.0, &y0, s.time())));
    }
    (dense_err, grid_err)
}

#[test]
fn dense_output_is_as_accurate_as_the_steps_on_the_harmonic_oscillator() {
    for (method, tol) in [
        (Method::Dopri5, 1e-6),
        (Method::Dopri5, 1e-10),
        (Method::Dop853, 1e-6),
        (Method::Dop853, 1e-10),
    ] {
        let (dense, grid) = harmonic_errors(method, tol);
        eprintln!("{method:?} tol {tol:e}: dense {dense:.3e}, grid {grid:.3e}");
        assert!(
            dense <= 2.0 * grid.max(tol),
            "{method:?} {tol:e}: dense {dense:e} vs grid {grid:e}"
        );
    }
    // The bug to avoid (a crate measured 8e-7 here): DOP853 at 1e-10 must stay near 1e-10.
    let (dense, _) = harmonic_errors(Method::Dop853, 1e-10);
    assert!(
        dense < 5e-10,
        "DOP853 dense output error {dense:e} at tol 1e-10"
    );
}

/// On a nonlinear problem with a close approach, the dense output's *local* error (from the
/// step's own start value, against an accurate integration from (t_old, y_old)) in
/// Hairer's weighted norm |Δ_i| / (atol + rtol·|y_i|). Measured maxima: DOPRI5 ≈ 4, DOP853
/// ≈ 15 (at points where the 8th-order step itself is far more accurate than tol; the
/// interpolant is of order 7).
#[test]
fn dense_output_local_error_on_the_arenstorf_orbit() {
    for (method, tol) in [(Method::Dopri5, 1e-7), (Method::Dop853, 1e-10)] {
        let mut sys = Arenstorf::new();
        let opts = Options {
            method,
            rtol: tol,
            atol: tol,
            ..Options::default()
        };
        let mut s = Stepper::new(opts, &mut sys, 0.0, &Arenstorf::Y0, Arenstorf::PERIOD).unwrap();
        let mut worst = 0.0_f64;
        let mut y_old = [0.0; 4];
        let mut out = [0.0; 4];
        let reference = Options::dop853(1e-15, 1e-15);
        while !s.is_finished() {
            s.step(&mut sys).unwrap();
            let (a, b) = s.dense_interval().unwrap();
            s.dense(a, &mut y_old);
            for theta in [0.25, 0.5, 0.75] {
                let t = a + theta * (b - a);
                s.dense(t, &mut out);
                let (exact, _) = solve(reference.clone(), &mut sys, a, &y_old, t).unwrap();
                for i in 0..4 {
                    let sk = tol + tol * exact[i].abs();
                    worst = worst.max((out[i] - exact[i]).abs() / sk);
                }
            }
        }
        eprintln!("{method:?} tol {tol:e}: local dense error / sk = {worst:.2}");
        assert!(
            worst <= 25.0,
            "{method:?}: weighted local dense error {worst}"
        );
    }
}

/// Against the exact orbit the dense output adds nothing to the global error: at step
/// midpoints the error is that of the neighbouring step ends. (Hairer's DOP853 itself ends
/// this orbit 8.9e-7 away from y0 at tol 1e-10: that size is the global error, not the
/// interpolant's.)
#[test]
fn dense_output_error_is_the_global_error_on_the_arenstorf_orbit() {
    for (method, tol) in [(Method::Dopri5, 1e-8), (Method::Dop853, 1e-10)] {
        let mut sys = Arenstorf::new();
        let opts = Options {
            method,
            rtol: tol,
            atol: tol,
            ..Options::default()
        };
        let mut s = Stepper::new(opts, &mut sys, 0.0, &Arenstorf::Y0, Arenstorf::PERIOD).unwrap();
        let (mut ends, mut mids) = (Vec::new(), Vec::new());
        let mut out = [0.0; 4];
        while !s.is_finished() {
            s.step(&mut sys).unwrap();
            let (a, b) = s.dense_interval().unwrap();
            s.dense(0.5 * (a + b), &mut out);
            mids.push((0.5 * (a + b), out.to_vec()));
            ends.push((b, s.state().to_vec()));
        }
        // A reference trajectory (DOP853 at 1e-14) sampled at the same times.
        let reference = |points: &[(f64, Vec<f64>)]| -> Vec<f64> {
            let mut sys = Arenstorf::new();
            let mut r = Stepper::new(
                Options::dop853(1e-14, 1e-14),
                &mut sys,
                0.0,
                &Arenstorf::Y0,
                Arenstorf::PERIOD,
            )
            .unwrap();
            let mut times = points.iter().map(|p| p.0).peekable();
            let mut errs = Vec::new();
            let mut k = 0;
            r.advance(&mut sys, &mut times, &mut |_, y| {
                errs.push(max_diff(y, &points[k].1));
                k += 1;
            })
            .unwrap();
            assert_eq!(errs.len(), points.len());
            errs
        };
        let (e_end, e_mid) = (reference(&ends), reference(&mids));
        let worst_end = e_end.iter().fold(0.0_f64, |m, &e| m.max(e));
        let worst_mid = e_mid.iter().fold(0.0_f64, |m, &e| m.max(e));
        eprintln!(
            "{method:?} tol {tol:e}: global error at step ends {worst_end:.3e}, at midpoints {worst_mid:.3e}"
        );
        // Midpoint i lies between the ends i − 1 and i.
        for i in 1..e_mid.len() {
            let bound = e_end[i - 1].max(e_end[i]);
            assert!(
                e_mid[i] <= 1.5 * bound + 30.0 * tol,
                "{method:?}: midpoint {i}: {} vs {bound}",
                e_mid[i]
            );
        }
        assert!(worst_mid <= 1.2 * worst_end);
    }
}

/// One step of size h on y' = y² (nonlinear): the dense output's error at θ = 1/2 falls
/// like h^(p*+1), p* = 4 (DOPRI5) resp. 7 (DOP853).
#[test]
fn dense_output_order() {
    for (method, hs, lo, hi) in [
        (Method::Dopri5, [0.2, 0.1, 0.05], 4.6, 5.4),
        (Method::Dop853, [0.2, 0.1, 0.05], 7.5, 8.7),
    ] {
        let mut errs = Vec::new();
        for h in hs {
            let mut s = Stepper::new(fixed_step(method, h), &mut Blowup, 0.0, &[1.0], h).unwrap();
            s.step(&mut Blowup).unwrap();
            let mut out = [0.0];
            s.dense(0.5 * h, &mut out);
            errs.push((out[0] - Blowup::exact(0.0, 1.0, 0.5 * h)).abs());
        }
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            eprintln!(
                "{method:?}: dense local errors {:?}, slope {order:.2}",
                errs.iter().map(|e| format!("{e:.3e}")).collect::<Vec<_>>()
            );
            assert!(order > lo && order < hi, "{method:?}: slope {order}");
        }
    }
}

#[test]
fn dense_output_reproduces_the_step_ends() {
    for method in [Method::Dopri5, Method::Dop853] {
        let mut sys = Arenstorf::new();
        let opts = Options {
            method,
            rtol: 1e-8,
            atol: 1e-8,
            ..Options::default()
        };
        let mut s = Stepper::new(opts, &mut sys, 0.0, &Arenstorf::Y0, Arenstorf::PERIOD).unwrap();
        let mut prev = Arenstorf::Y0.to_vec();
        let mut out = [0.0; 4];
        while !s.is_finished() {
            s.step(&mut sys).unwrap();
            let (a, b) = s.dense_interval().unwrap();
            s.dense(a, &mut out);
            assert!(
                max_diff(&out, &prev) <= 0.0,
                "dense(t_old) is y_old exactly"
            );
            s.dense(b, &mut out);
            // θ = (t_new − t_old)/h is 1 up to rounding of t_new = t_old + h: allow
            // eps·|t|·|f| on top of a few ulps of y.
            let scale = s.state().iter().fold(1.0_f64, |m, v| m.max(v.abs()));
            let fmax = s
                .derivative()
                .unwrap()
                .iter()
                .fold(0.0_f64, |m, v| m.max(v.abs()));
            let tol = 8.0 * f64::EPSILON * (scale + b.abs() * fmax);
            assert!(max_diff(&out, s.state()) <= tol, "dense(t_new) vs y_new");
            prev = s.state().to_vec();
        }
    }
}

/// Samples are emitted at exactly the requested times through the dense output, without
/// changing the step sequence.
#[test]
fn samples_do_not_change_the_steps() {
    for method in [Method::Dopri5, Method::Dop853] {
        let opts = Options {
            method,
            rtol: 1e-9,
            atol: 1e-9,
            ..Options::default()
        };
        let (y_plain, plain) = solve(
            opts.clone(),
            &mut Arenstorf::new(),
            0.0,
            &Arenstorf::Y0,
            Arenstorf::PERIOD,
        )
        .unwrap();
        let mut sys = Arenstorf::new();
        let mut s = Stepper::new(opts, &mut sys, 0.0, &Arenstorf::Y0, Arenstorf::PERIOD).unwrap();
        // 1700 intervals: the last sample is t_end itself.
        let dt = Arenstorf::PERIOD / 1700.0;
        let expected: Vec<f64> = SampleClock::new(0.0, dt, Arenstorf::PERIOD)
            .unwrap()
            .collect();
        assert_eq!(expected.len(), 1701);
        let mut clock = SampleClock::new(0.0, dt, Arenstorf::PERIOD).unwrap();
        let mut got = Vec::new();
        s.advance(&mut sys, &mut clock, &mut |t, y| got.push((t, y.to_vec())))
            .unwrap();
        let sampled = s.stats();
        assert_eq!(sampled.accepted, plain.accepted, "{method:?}");
        assert_eq!(sampled.rejected, plain.rejected, "{method:?}");
        assert_eq!(sampled.steps, plain.steps, "{method:?}");
        if method == Method::Dopri5 {
            assert_eq!(
                sampled.evaluations, plain.evaluations,
                "DOPRI5 dense output is free"
            );
        }
        assert_eq!(got.len(), expected.len());
        for ((t, _), te) in got.iter().zip(&expected) {
            assert_eq!(t.to_bits(), te.to_bits(), "sample time as requested");
        }
        assert!(
            max_diff(&got[0].1, &Arenstorf::Y0) <= 0.0,
            "sample at t0 is y0"
        );
        let last = &got.last().unwrap().1;
        assert!(
            max_diff(last, &y_plain) <= 0.0,
            "sample at t_end is the final state"
        );
        assert!(max_diff(last, s.state()) <= 0.0);
    }
}
