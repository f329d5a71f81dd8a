//! Unit tests of the integrators: coefficient tables, dense output, convergence order,
//! events and samples, errors. Hairer's own step statistics are pinned in
//! `tests/hairer_arenstorf.rs`.

mod convergence;
mod dense;
mod errors;
mod events;
mod tableau;

use super::{Direction, OdeSystem, Options, SampleTimes, Stepper, Stop};

/// Runs `advance` to t_end, restarting at every event with `reset` applied to the state.
/// Returns the events (index, time, direction) and the samples (t, y).
#[allow(clippy::type_complexity)]
pub(super) fn run_with_events<S: OdeSystem>(
    options: Options,
    sys: &mut S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    samples: &mut dyn SampleTimes,
    mut reset: impl FnMut(&mut S, usize, f64, &mut Vec<f64>),
) -> (Vec<(usize, f64, Direction)>, Vec<(f64, Vec<f64>)>, Stepper) {
    let mut stepper = Stepper::new(options, sys, t0, y0, t_end).unwrap();
    let mut events = Vec::new();
    let mut out = Vec::new();
    loop {
        let stop = stepper
            .advance(sys, samples, &mut |t, y| out.push((t, y.to_vec())))
            .unwrap();
        match stop {
            Stop::Finished => break,
            Stop::Event {
                index,
                time,
                direction,
            } => {
                events.push((index, time, direction));
                assert!(events.len() < 1000, "runaway event loop");
                let mut y = stepper.state().to_vec();
                reset(sys, index, time, &mut y);
                stepper.restart(sys, time, &y).unwrap();
            }
        }
    }
    (events, out, stepper)
}

/// Hides a system's event functions.
pub(super) struct WithoutEvents<S>(pub S);

impl<S: OdeSystem> OdeSystem for WithoutEvents<S> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        self.0.rhs(t, y, dydt)
    }
}

/// Options for fixed steps of size h: huge tolerances (every step accepted), h0 = hmax = h.
pub(super) fn fixed_step(method: super::Method, h: f64) -> Options {
    Options {
        method,
        rtol: 1e6,
        atol: 1e6,
        initial_step: Some(h),
        max_step: Some(h),
        ..Options::default()
    }
}

/// Max-norm of a − b.
pub(super) fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}
