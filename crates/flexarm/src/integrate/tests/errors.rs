//! Failures are errors with data, never panics; invalid options are refused up front.

use crate::integrate::samples::{Arenstorf, Blowup, Decay, NanAfter};
use crate::integrate::{IntegrateError, Method, Options, SampleClock, Stepper, solve};

/// y' = y², y(0) = 1 blows up at t = 1: integrating to t = 2 fails near t = 1.
#[test]
fn blowup_fails_near_the_singularity() {
    for method in [Method::Dopri5, Method::Dop853] {
        let options = Options {
            method,
            ..Options::default()
        };
        let err = solve(options.clone(), &mut Blowup, 0.0, &[1.0], 2.0).unwrap_err();
        eprintln!("{method:?}: {err}");
        let time = match err {
            IntegrateError::StepSizeTooSmall { time, step } => {
                assert!(step.abs() <= 10.0 * 2.3e-16 * time.abs());
                time
            }
            IntegrateError::NonFinite { time } => time,
            other => panic!("{method:?}: unexpected {other:?}"),
        };
        assert!((time - 1.0).abs() < 1e-3, "{method:?}: failed at {time}");

        // Through `advance`: the samples before the failure were emitted and stay emitted.
        let mut s = Stepper::new(options, &mut Blowup, 0.0, &[1.0], 2.0).unwrap();
        let mut clock = SampleClock::new(0.0, 0.1, 2.0).unwrap();
        let mut got = Vec::new();
        let res = s.advance(&mut Blowup, &mut clock, &mut |t, y| got.push((t, y[0])));
        assert!(res.is_err());
        // Samples at 0, 0.1, …, 0.9 (and 1.0 if the numerical solution got past the pole).
        assert!(got.len() >= 10, "{method:?}: {} samples", got.len());
        for &(t, y) in got.iter().take(10) {
            assert!((y - Blowup::exact(0.0, 1.0, t)).abs() < 1e-4 * y);
        }
        assert!(
            s.dense_interval().is_none(),
            "the last step's dense output is gone"
        );
    }
}

/// A right-hand side that returns NaN from t = 0.5 on: the steps shrink towards 0.5 and
/// the integration stops there with an error.
#[test]
fn nan_in_the_right_hand_side() {
    for method in [Method::Dopri5, Method::Dop853] {
        let options = Options {
            method,
            ..Options::default()
        };
        let err = solve(options.clone(), &mut NanAfter { at: 0.5 }, 0.0, &[0.0], 1.0).unwrap_err();
        match err {
            IntegrateError::StepSizeTooSmall { time, .. } | IntegrateError::NonFinite { time } => {
                assert!((time - 0.5).abs() < 1e-6, "{method:?}: {err}")
            }
            other => panic!("{method:?}: unexpected {other:?}"),
        }
        // NaN at the start point.
        let err = solve(options.clone(), &mut NanAfter { at: 0.5 }, 0.6, &[0.0], 1.0).unwrap_err();
        assert_eq!(err, IntegrateError::NonFinite { time: 0.6 });
        let err = solve(options, &mut Decay { lambda: 1.0 }, 0.0, &[f64::NAN], 1.0).unwrap_err();
        assert_eq!(err, IntegrateError::NonFinite { time: 0.0 });
    }
}

#[test]
fn too_many_steps() {
    let options = Options {
        max_steps: 10,
        ..Options::dop853(1e-10, 1e-10)
    };
    let err = solve(
        options,
        &mut Arenstorf::new(),
        0.0,
        &Arenstorf::Y0,
        Arenstorf::PERIOD,
    )
    .unwrap_err();
    match err {
        IntegrateError::TooManySteps { time, max_steps } => {
            assert_eq!(max_steps, 10);
            assert!(time > 0.0 && time < Arenstorf::PERIOD);
        }
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn invalid_options_are_refused() {
    let base = Options::default();
    let cases: Vec<(&str, Options)> = vec![
        (
            "rtol = 0",
            Options {
                rtol: 0.0,
                ..base.clone()
            },
        ),
        (
            "rtol < 0",
            Options {
                rtol: -1e-6,
                ..base.clone()
            },
        ),
        (
            "rtol NaN",
            Options {
                rtol: f64::NAN,
                ..base.clone()
            },
        ),
        (
            "atol NaN",
            Options {
                atol: f64::NAN,
                ..base.clone()
            },
        ),
        (
            "atol inf",
            Options {
                atol: f64::INFINITY,
                ..base.clone()
            },
        ),
        (
            "atol = 0",
            Options {
                atol: 0.0,
                ..base.clone()
            },
        ),
        (
            "rtol_vec entry",
            Options {
                rtol_vec: Some(vec![-1.0]),
                ..base.clone()
            },
        ),
        (
            "uround",
            Options {
                uround: 1.5,
                ..base.clone()
            },
        ),
        (
            "safety",
            Options {
                safety: 1.0,
                ..base.clone()
            },
        ),
        (
            "fac1",
            Options {
                fac1: Some(2.0),
                ..base.clone()
            },
        ),
        (
            "fac2",
            Options {
                fac2: Some(0.5),
                ..base.clone()
            },
        ),
        (
            "beta",
            Options {
                beta: Some(0.3),
                ..base.clone()
            },
        ),
        (
            "beta NaN",
            Options {
                beta: Some(f64::NAN),
                ..base.clone()
            },
        ),
        (
            "max_steps",
            Options {
                max_steps: 0,
                ..base.clone()
            },
        ),
        (
            "initial_step 0",
            Options {
                initial_step: Some(0.0),
                ..base.clone()
            },
        ),
        (
            "initial_step NaN",
            Options {
                initial_step: Some(f64::NAN),
                ..base.clone()
            },
        ),
        (
            "max_step",
            Options {
                max_step: Some(-1.0),
                ..base.clone()
            },
        ),
        (
            "event_tol",
            Options {
                event_tol: f64::NAN,
                ..base.clone()
            },
        ),
    ];
    for (what, options) in cases {
        match Stepper::new(options, &mut Decay { lambda: 1.0 }, 0.0, &[1.0], 1.0) {
            Err(IntegrateError::InvalidOptions { what: msg }) => eprintln!("{what}: {msg}"),
            other => panic!("{what}: expected InvalidOptions, got {other:?}"),
        }
    }
    // A negative beta means 0, as in Hairer's codes.
    assert!(
        Stepper::new(
            Options {
                beta: Some(-1.0),
                ..base.clone()
            },
            &mut Decay { lambda: 1.0 },
            0.0,
            &[1.0],
            1.0
        )
        .is_ok()
    );
    let mismatch = Options {
        atol_vec: Some(vec![1e-6, 1e-6]),
        ..base.clone()
    };
    assert!(matches!(
        Stepper::new(mismatch, &mut Decay { lambda: 1.0 }, 0.0, &[1.0], 1.0),
        Err(IntegrateError::DimensionMismatch {
            what: "atol",
            expected: 1,
            found: 2
        })
    ));
    assert!(matches!(
        Stepper::new(
            base.clone(),
            &mut Decay { lambda: 1.0 },
            0.0,
            &[1.0, 2.0],
            1.0
        ),
        Err(IntegrateError::DimensionMismatch { what: "y0", .. })
    ));
    assert!(matches!(
        Stepper::new(
            base.clone(),
            &mut Decay { lambda: 1.0 },
            0.0,
            &[1.0],
            f64::NAN
        ),
        Err(IntegrateError::InvalidOptions { .. })
    ));
    let mut s = Stepper::new(base, &mut Decay { lambda: 1.0 }, 0.0, &[1.0], 1.0).unwrap();
    assert!(matches!(
        s.restart(&mut Decay { lambda: 1.0 }, 2.0, &[1.0]),
        Err(IntegrateError::InvalidOptions { .. })
    ));
}

/// Per-component tolerances equal to the scalars give the same steps.
#[test]
fn per_component_tolerances() {
    let scalar = Options::dop853(1e-8, 1e-9);
    let vector = Options {
        rtol_vec: Some(vec![1e-8; 4]),
        atol_vec: Some(vec![1e-9; 4]),
        ..Options::dop853(1.0, 1.0)
    };
    let a = solve(
        scalar,
        &mut Arenstorf::new(),
        0.0,
        &Arenstorf::Y0,
        Arenstorf::PERIOD,
    )
    .unwrap();
    let b = solve(
        vector,
        &mut Arenstorf::new(),
        0.0,
        &Arenstorf::Y0,
        Arenstorf::PERIOD,
    )
    .unwrap();
    assert_eq!(a.1, b.1);
    assert!(super::max_diff(&a.0, &b.0) <= 0.0);
    // A given first step: one evaluation fewer than HINIT (Hairer's codes count 2 anyway).
    let given = Options {
        initial_step: Some(1e-4),
        ..Options::dopri5(1e-6, 1e-6)
    };
    let mut d = Decay { lambda: 1.0 };
    let s = Stepper::new(given, &mut d, 0.0, &[1.0], 1.0).unwrap();
    assert_eq!(s.stats().evaluations, 1);
    assert!((s.step_size() - 1e-4).abs() <= 0.0);
}
