//! Events: location accuracy, direction filtering, restarts (no re-reporting), the
//! earliest event of a step, samples across events, backward integration.

use super::{WithoutEvents, max_diff, run_with_events};
use crate::integrate::samples::{Decay, FallingBody, Harmonic};
use crate::integrate::{
    Direction, Method, NoSamples, OdeSystem, Options, SampleClock, Stepper, Stop, solve,
};
use std::f64::consts::PI;

const METHODS: [Method; 2] = [Method::Dopri5, Method::Dop853];

fn opts(method: Method, tol: f64) -> Options {
    Options {
        method,
        rtol: tol,
        atol: tol,
        ..Options::default()
    }
}

/// x = sin t from (x, v) = (0, 1): zeros at kπ. The root at the start t = 0 is not
/// reported; restarting at each located root (state unchanged) does not report it again.
#[test]
fn zeros_of_sin_are_located_and_the_start_root_is_not_reported() {
    for method in METHODS {
        let mut sys = Harmonic::unit();
        let (events, _, _) = run_with_events(
            opts(method, 1e-13),
            &mut sys,
            0.0,
            &[0.0, 1.0],
            10.0,
            &mut NoSamples,
            |_, _, _, _| {},
        );
        let times: Vec<f64> = events.iter().map(|e| e.1).collect();
        eprintln!("{method:?}: sin zeros at {times:?}");
        assert_eq!(events.len(), 3, "{method:?}: zeros at π, 2π, 3π only");
        for (k, (index, t, dir)) in events.iter().enumerate() {
            let exact = (k + 1) as f64 * PI;
            assert_eq!(*index, 0);
            assert!(
                (t - exact).abs() < 2e-12,
                "{method:?}: zero {t} vs {exact}: {:e}",
                t - exact
            );
            let expected = if k % 2 == 0 {
                Direction::Falling
            } else {
                Direction::Rising
            };
            assert_eq!(*dir, expected);
        }
    }
}

/// The event function g = sin t of time alone: located to the root finder's tolerance.
#[test]
fn time_events_are_located_to_rounding() {
    struct SinClock;
    impl OdeSystem for SinClock {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, _t: f64, _y: &[f64], f: &mut [f64]) {
            f[0] = 1.0;
        }
        fn event_count(&self) -> usize {
            1
        }
        fn events(&mut self, t: f64, _y: &[f64], g: &mut [f64]) {
            g[0] = t.sin();
        }
    }
    for method in METHODS {
        let (events, _, _) = run_with_events(
            opts(method, 1e-6),
            &mut SinClock,
            0.0,
            &[0.0],
            20.0,
            &mut NoSamples,
            |_, _, _, _| {},
        );
        assert_eq!(events.len(), 6);
        for (k, (_, t, _)) in events.iter().enumerate() {
            let exact = (k + 1) as f64 * PI;
            let bound = 4.0 * f64::EPSILON * exact + 1e-14 + 2.0 * f64::EPSILON * exact;
            assert!((t - exact).abs() <= bound, "{method:?}: {t} vs {exact}");
        }
    }
}

#[test]
fn direction_filter() {
    for method in METHODS {
        for (direction, expected) in [
            (Direction::Rising, vec![2.0 * PI]),
            (Direction::Falling, vec![PI, 3.0 * PI]),
            (Direction::Either, vec![PI, 2.0 * PI, 3.0 * PI]),
        ] {
            let mut sys = Harmonic {
                omega: 1.0,
                direction,
            };
            let (events, _, _) = run_with_events(
                opts(method, 1e-12),
                &mut sys,
                0.0,
                &[0.0, 1.0],
                10.0,
                &mut NoSamples,
                |_, _, _, _| {},
            );
            let times: Vec<f64> = events.iter().map(|e| e.1).collect();
            assert_eq!(
                times.len(),
                expected.len(),
                "{method:?} {direction:?}: {times:?}"
            );
            for (t, e) in times.iter().zip(&expected) {
                assert!((t - e).abs() < 1e-10);
            }
            assert!(events.iter().all(|e| direction.accepts(e.2)));
        }
    }
}

/// A falling body hits the ground at sqrt(2 h0 / g); the solution is a quadratic, which
/// both methods and their dense outputs reproduce to rounding.
#[test]
fn falling_body_hits_the_ground() {
    for method in METHODS {
        let mut ball = FallingBody {
            gravity: 9.81,
            restitution: 0.5,
        };
        let y0 = [2.0, 0.5];
        let mut s = Stepper::new(opts(method, 1e-8), &mut ball, 0.0, &y0, 5.0).unwrap();
        let stop = s
            .advance(&mut ball, &mut NoSamples, &mut |_, _| {})
            .unwrap();
        let exact = ball.impact_time(0.0, y0[0], y0[1]);
        let Stop::Event {
            index,
            time,
            direction,
        } = stop
        else {
            panic!("{method:?}: no impact");
        };
        assert_eq!((index, direction), (0, Direction::Falling));
        assert!(
            (time - exact).abs() < 1e-13,
            "{method:?}: {time} vs {exact}: {:e}",
            time - exact
        );
        // The stepper stands at the event with the dense-output state.
        assert!((s.time() - time).abs() <= 0.0);
        let e = ball.exact(0.0, &y0, time);
        assert!(max_diff(s.state(), &e) < 1e-12);
        assert!(s.state()[0] <= 0.0, "the far side of the root");
        assert!(
            s.derivative().is_none(),
            "f at the event is not known before the restart"
        );
        let mut out = [0.0; 2];
        s.dense(time, &mut out);
        assert!(max_diff(&out, s.state()) <= 0.0);
    }
}

/// Bounces with restitution e: impact k + 1 follows impact k after 2 e^k v1 / g. Each
/// restart is at an impact (h = 0 after the reset): never reported twice.
#[test]
fn bouncing_ball_impacts() {
    for method in METHODS {
        let mut ball = FallingBody {
            gravity: 9.81,
            restitution: 0.5,
        };
        let (h0, t_end) = (1.0, 1.2);
        let (events, _, stepper) = run_with_events(
            opts(method, 1e-10),
            &mut ball,
            0.0,
            &[h0, 0.0],
            t_end,
            &mut NoSamples,
            |b, _, _, y| b.bounce(y),
        );
        let t1 = (2.0 * h0 / ball.gravity).sqrt();
        let v1 = ball.gravity * t1;
        let mut exact = vec![t1];
        for k in 1..3 {
            let flight = 2.0 * ball.restitution.powi(k) * v1 / ball.gravity;
            exact.push(exact[k as usize - 1] + flight);
        }
        let times: Vec<f64> = events.iter().map(|e| e.1).collect();
        eprintln!(
            "{method:?}: impacts {times:?}, exact {exact:?}, {:?}",
            stepper.stats()
        );
        assert_eq!(times.len(), 3, "{method:?}: {times:?}");
        for (t, e) in times.iter().zip(&exact) {
            assert!((t - e).abs() < 1e-13, "{method:?}: {t} vs {e}");
        }
        assert!(stepper.is_finished());
    }
}

/// A body sitting on its event surface after a reset, even on the wrong side by
/// rounding, must not report the surface again when it leaves it: with g = h watched in
/// both directions, only the impacts (falling) are reported.
#[test]
fn leaving_the_surface_after_a_reset_is_not_an_event() {
    struct EitherBall(FallingBody);
    impl OdeSystem for EitherBall {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
            self.0.rhs(t, y, f)
        }
        fn event_count(&self) -> usize {
            1
        }
        fn events(&mut self, t: f64, y: &[f64], g: &mut [f64]) {
            self.0.events(t, y, g)
        }
        fn event_direction(&self, _index: usize) -> Direction {
            Direction::Either
        }
    }
    for method in METHODS {
        for offset in [0.0, -1e-15, 1e-15] {
            let mut ball = EitherBall(FallingBody {
                gravity: 9.81,
                restitution: 0.5,
            });
            let (events, _, _) = run_with_events(
                opts(method, 1e-10),
                &mut ball,
                0.0,
                &[1.0, 0.0],
                1.2,
                &mut NoSamples,
                |b, _, _, y| {
                    b.0.bounce(y);
                    y[0] = offset;
                },
            );
            assert_eq!(events.len(), 3, "{method:?}, offset {offset:e}: {events:?}");
            assert!(events.iter().all(|e| e.2 == Direction::Falling));
        }
    }
}

/// Two events in one step: the earlier one is reported first, then the other after the
/// restart. (Also guards a bug found while writing it: the probe of g at the end of the
/// quiet window shared its buffer with the root finder, so the second event function read
/// a value from the first one's root search and was dropped.)
#[test]
fn the_earliest_event_in_a_step_wins() {
    struct TwoAlarms;
    impl OdeSystem for TwoAlarms {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, _t: f64, _y: &[f64], f: &mut [f64]) {
            f[0] = 0.0;
        }
        fn event_count(&self) -> usize {
            2
        }
        fn events(&mut self, t: f64, _y: &[f64], g: &mut [f64]) {
            g[0] = t - 0.7;
            g[1] = t - 0.3;
        }
    }
    for method in METHODS {
        let options = Options {
            initial_step: Some(1.0),
            ..opts(method, 1e-6)
        };
        let mut s = Stepper::new(options, &mut TwoAlarms, 0.0, &[1.0], 1.0).unwrap();
        let first = s
            .advance(&mut TwoAlarms, &mut NoSamples, &mut |_, _| {})
            .unwrap();
        assert_eq!(s.stats().accepted, 1, "one step covers both alarms");
        let Stop::Event { index, time, .. } = first else {
            panic!()
        };
        assert_eq!(index, 1, "{method:?}: {first:?}");
        assert!((time - 0.3).abs() < 1e-14);
        s.restart(&mut TwoAlarms, time, &[1.0]).unwrap();
        let second = s
            .advance(&mut TwoAlarms, &mut NoSamples, &mut |_, _| {})
            .unwrap();
        let Stop::Event { index, time, .. } = second else {
            panic!()
        };
        assert_eq!(index, 0);
        assert!((time - 0.7).abs() < 1e-14);
        assert_eq!(
            s.advance(&mut TwoAlarms, &mut NoSamples, &mut |_, _| {})
                .unwrap(),
            Stop::Finished
        );
    }
}

/// Samples across events: each requested time is emitted once, in order, at exactly the
/// requested time; a sample after an event comes after the restart.
#[test]
fn samples_across_events() {
    for method in METHODS {
        let mut sys = Harmonic::unit();
        let expected: Vec<f64> = SampleClock::new(0.0, 0.1, 10.0).unwrap().collect();
        let mut clock = SampleClock::new(0.0, 0.1, 10.0).unwrap();
        let (events, samples, _) = run_with_events(
            opts(method, 1e-10),
            &mut sys,
            0.0,
            &[0.0, 1.0],
            10.0,
            &mut clock,
            |_, _, _, _| {},
        );
        assert_eq!(events.len(), 3);
        assert_eq!(
            samples.len(),
            expected.len(),
            "{method:?}: every sample once"
        );
        for ((t, y), te) in samples.iter().zip(&expected) {
            assert_eq!(t.to_bits(), te.to_bits());
            assert!(
                (y[0] - t.sin()).abs() < 2e-9,
                "{method:?}: x({t}) = {}",
                y[0]
            );
        }
    }
}

/// A sample beyond the event stays in the sample source.
#[test]
fn pending_sample_survives_an_event() {
    let mut ball = FallingBody {
        gravity: 9.81,
        restitution: 0.5,
    };
    let mut s = Stepper::new(
        opts(Method::Dop853, 1e-10),
        &mut ball,
        0.0,
        &[1.0, 0.0],
        1.0,
    )
    .unwrap();
    let mut times = [0.1, 0.4, 0.5, 0.6].into_iter().peekable();
    let mut got = Vec::new();
    let stop = s
        .advance(&mut ball, &mut times, &mut |t, _| got.push(t))
        .unwrap();
    assert!(matches!(stop, Stop::Event { .. }));
    assert_eq!(got.len(), 2, "0.1 and 0.4 before the impact at 0.4515");
    assert!(times.peek().is_some_and(|&t| (t - 0.5).abs() < 1e-15));
    let mut y = s.state().to_vec();
    ball.bounce(&mut y);
    let before = s.stats();
    s.restart(&mut ball, s.time(), &y).unwrap();
    let after = s.stats();
    assert_eq!(
        after.evaluations,
        before.evaluations + 2,
        "f(t0) and HINIT's Euler step"
    );
    assert_eq!(after.accepted, before.accepted, "statistics accumulate");
    s.advance(&mut ball, &mut times, &mut |t, _| got.push(t))
        .unwrap();
    assert_eq!(got.len(), 4);
}

/// Integration backwards in time, with events and samples.
#[test]
fn backward_integration() {
    for method in METHODS {
        let decay = Decay { lambda: 1.0 };
        let y1 = [decay.exact(0.0, 1.0, 1.0)];
        let (y0, _) = solve(opts(method, 1e-10), &mut decay.clone(), 1.0, &y1, 0.0).unwrap();
        assert!((y0[0] - 1.0).abs() < 1e-9);

        let mut sys = Harmonic::unit();
        let start = sys.exact(0.0, &[0.0, 1.0], 10.0);
        let mut clock = SampleClock::new(10.0, -0.5, 0.5).unwrap();
        let (events, samples, _) = run_with_events(
            opts(method, 1e-12),
            &mut sys,
            10.0,
            &start,
            0.5,
            &mut clock,
            |_, _, _, _| {},
        );
        let times: Vec<f64> = events.iter().map(|e| e.1).collect();
        assert_eq!(times.len(), 3, "{method:?}: {times:?}");
        for (t, k) in times.iter().zip([3.0, 2.0, 1.0]) {
            assert!((t - k * PI).abs() < 1e-10);
        }
        // Backwards from 3π the sine rises through zero (it is negative just after 3π,
        // positive just before): g goes from − to +.
        assert_eq!(events[0].2, Direction::Rising);
        assert_eq!(samples.len(), 20);
        for (t, y) in &samples {
            assert!((y[0] - t.sin()).abs() < 1e-10);
        }
    }
}

/// Raw `step` calls do not look at events; `advance` afterwards starts watching from the
/// current point.
#[test]
fn step_then_advance() {
    let mut sys = Harmonic::unit();
    let mut s = Stepper::new(
        opts(Method::Dopri5, 1e-10),
        &mut sys,
        0.0,
        &[0.0, 1.0],
        10.0,
    )
    .unwrap();
    while s.time() < 4.0 {
        s.step(&mut sys).unwrap();
    }
    let stop = s.advance(&mut sys, &mut NoSamples, &mut |_, _| {}).unwrap();
    let Stop::Event { time, .. } = stop else {
        panic!()
    };
    assert!(
        (time - 2.0 * PI).abs() < 1e-9,
        "the zero at π was passed by raw steps"
    );
    let _ = WithoutEvents(sys);
}
