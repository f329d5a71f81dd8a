//! Event location and sampled output on the dense output of a one-step method: the part of
//! `advance` that the explicit [`Stepper`](super::Stepper) and the stiff
//! [`Radau5Stepper`](super::Radau5Stepper) share.
//!
//! A stepper exposes its last accepted step through [`DenseStep`] (the step itself, its
//! continuous extension, the current point); [`advance`] then runs the loop "one accepted
//! step, look for a zero crossing of the event functions, emit the samples of the step" with
//! the rules documented on [`Stepper::advance`](super::Stepper::advance), identically for
//! every method.

use super::events::{brent, crosses};
use super::output::SampleTimes;
use super::{Direction, IntegrateError, OdeSystem, Stats, Stop};

/// Event-function bookkeeping (all vectors allocated once, of length m = `event_count` or
/// n = `dim`).
#[derive(Debug, Clone, Default)]
pub(crate) struct EventState {
    /// g at the start of the current step.
    g_left: Vec<f64>,
    /// g at the end of the current step.
    g_right: Vec<f64>,
    /// Scratch for g at interior points (root finding).
    g_tmp: Vec<f64>,
    /// g at the end of the quiet window after a (re)start, when it lies inside the step.
    g_probe: Vec<f64>,
    /// Scratch for y at interior points.
    y_tmp: Vec<f64>,
    /// Crossings before this time (in the direction of integration) belong to the
    /// (re)start point and are not reported.
    quiet_until: Option<f64>,
    /// g_left is not known for the current point (after raw `step` calls).
    pub stale: bool,
}

impl EventState {
    /// Storage for `m` event functions of a system of dimension `n`.
    pub fn new(m: usize, n: usize) -> Self {
        EventState {
            g_left: vec![0.0; m],
            g_right: vec![0.0; m],
            g_tmp: vec![0.0; m],
            g_probe: vec![0.0; m],
            y_tmp: vec![0.0; n],
            quiet_until: None,
            stale: false,
        }
    }

    /// Evaluates g at the current point (t, y) as the left values of the next step; after a
    /// (re)start (`quiet`) also opens the quiet window of 10·(4·eps·max(|t|, 1) + `event_tol`).
    /// Returns whether g was evaluated (false without event functions).
    pub fn reset(
        &mut self,
        sys: &mut impl OdeSystem,
        t: f64,
        y: &[f64],
        posneg: f64,
        event_tol: f64,
        quiet: bool,
    ) -> bool {
        if self.g_left.is_empty() {
            return false;
        }
        sys.events(t, y, &mut self.g_left);
        self.stale = false;
        let w = 4.0 * f64::EPSILON * t.abs().max(1.0) + event_tol;
        self.quiet_until = quiet.then_some(t + 10.0 * w * posneg);
        true
    }
}

/// What [`advance`] needs from a one-step method with a continuous extension.
/// The checks of a restart at (t, y) shared by the steppers: the state's dimension n and a
/// finite time not beyond t_end in the direction `posneg`.
pub(crate) fn check_restart(
    n: usize,
    t_end: f64,
    posneg: f64,
    t: f64,
    y: &[f64],
) -> Result<(), IntegrateError> {
    if y.len() != n {
        return Err(IntegrateError::DimensionMismatch {
            what: "y",
            expected: n,
            found: y.len(),
        });
    }
    if !t.is_finite() || (t_end - t) * posneg < 0.0 {
        return Err(IntegrateError::invalid(format!(
            "restart time {t} is not finite or lies beyond t_end = {t_end}"
        )));
    }
    Ok(())
}

pub(crate) trait DenseStep<S> {
    /// Direction of integration, ±1.
    fn posneg(&self) -> f64;
    /// Absolute time tolerance of the event location (units of t).
    fn event_tol(&self) -> f64;
    /// Current time.
    fn now(&self) -> f64;
    /// Current state.
    fn current(&self) -> &[f64];
    /// Start of the last accepted step.
    fn step_start(&self) -> f64;
    /// Whether t_end has been reached.
    fn done(&self) -> bool;
    /// Whether the stepper stands at an event and must restart before stepping on.
    fn must_restart(&self) -> bool;
    /// Restarts at the current point (as after an explicit restart with the same state).
    fn restart_here(&mut self, sys: &mut S) -> Result<(), IntegrateError>;
    /// One accepted step; afterwards `now()`/`current()` are its end, `step_start()` its start.
    fn accept_one(&mut self, sys: &mut S) -> Result<(), IntegrateError>;
    /// Completes the continuous extension of the last accepted step (may evaluate f).
    fn complete_dense(&mut self, sys: &mut S);
    /// The continuous extension at t (after `complete_dense`).
    fn dense_at(&self, t: f64, out: &mut [f64]);
    /// Moves the current point back to (t, y) inside the last step (a located event).
    fn move_to(&mut self, t: f64, y: &[f64]);
    /// Marks that the stepper stands at an event (the next step restarts first).
    fn set_must_restart(&mut self);
    /// The event bookkeeping.
    fn event_state(&mut self) -> &mut EventState;
    /// The statistics (event evaluations are counted here).
    fn stats_mut(&mut self) -> &mut Stats;
}

/// An observer of the accepted steps of [`advance`]: called once per step with the span
/// [t_old, t_stop] it covers (t_stop is a located event's time, or the step's end) and the
/// step's continuous extension y(t) on it. Used by the finite-motion driver to locate the
/// extremes of its outputs between the samples.
pub(crate) type StepObserver<'a> = &'a mut dyn FnMut(f64, f64, &dyn Fn(f64, &mut [f64]));

/// Integrates to t_end or to the first event, whichever comes first, with the rules of
/// [`Stepper::advance`](super::Stepper::advance).
pub(crate) fn advance<S: OdeSystem, P: DenseStep<S>>(
    p: &mut P,
    sys: &mut S,
    samples: &mut dyn SampleTimes,
    on_sample: &mut dyn FnMut(f64, &[f64]),
) -> Result<Stop, IntegrateError> {
    advance_observed(p, sys, samples, on_sample, None)
}

/// [`advance`], calling `on_step` after each accepted step (with its continuous extension
/// completed: DOP853 then spends its 3 dense-output stages on every step).
pub(crate) fn advance_observed<S: OdeSystem, P: DenseStep<S>>(
    p: &mut P,
    sys: &mut S,
    samples: &mut dyn SampleTimes,
    on_sample: &mut dyn FnMut(f64, &[f64]),
    on_step: Option<StepObserver<'_>>,
) -> Result<Stop, IntegrateError> {
    if p.must_restart() {
        p.restart_here(sys)?;
    }
    // The event state is moved out for the duration of the loop (no allocation: the vectors
    // move), so that it can be borrowed next to the stepper.
    let mut ev = std::mem::take(p.event_state());
    let result = advance_with(p, &mut ev, sys, samples, on_sample, on_step);
    *p.event_state() = ev;
    result
}

fn advance_with<S: OdeSystem, P: DenseStep<S>>(
    p: &mut P,
    ev: &mut EventState,
    sys: &mut S,
    samples: &mut dyn SampleTimes,
    on_sample: &mut dyn FnMut(f64, &[f64]),
    mut on_step: Option<StepObserver<'_>>,
) -> Result<Stop, IntegrateError> {
    if ev.stale && ev.reset(sys, p.now(), p.current(), p.posneg(), p.event_tol(), false) {
        p.stats_mut().event_evaluations += 1;
    }
    let dir = p.posneg();
    while let Some(ts) = samples.peek() {
        let t = p.now();
        let d = (ts - t) * dir;
        if d > 4.0 * f64::EPSILON * t.abs().max(1.0) {
            break;
        }
        if d.abs() <= 4.0 * f64::EPSILON * t.abs().max(1.0) {
            on_sample(ts, p.current());
        }
        samples.pop();
    }
    loop {
        if p.done() {
            p.complete_dense(sys);
            return Ok(Stop::Finished);
        }
        p.accept_one(sys)?;
        let event = find_event(p, ev, sys);
        let t_stop = event.map_or(p.now(), |(_, te, _)| te);
        emit_samples(p, ev, sys, samples, on_sample, t_stop);
        if let Some(observe) = on_step.as_deref_mut() {
            p.complete_dense(sys);
            let stepper = &*p;
            observe(stepper.step_start(), t_stop, &|t, out| {
                stepper.dense_at(t, out)
            });
        }
        if let Some((index, time, direction)) = event {
            p.complete_dense(sys);
            if (p.now() - time) * dir > 0.0 {
                p.dense_at(time, &mut ev.y_tmp);
                p.move_to(time, &ev.y_tmp);
            }
            p.set_must_restart();
            return Ok(Stop::Event {
                index,
                time,
                direction,
            });
        }
        std::mem::swap(&mut ev.g_left, &mut ev.g_right);
        if ev.quiet_until.is_some_and(|q| (q - p.now()) * dir <= 0.0) {
            ev.quiet_until = None;
        }
    }
}

/// Event check after an accepted step: evaluates g at the new point into `g_right` and
/// returns the earliest accepted crossing (index, time, direction).
fn find_event<S: OdeSystem, P: DenseStep<S>>(
    p: &mut P,
    ev: &mut EventState,
    sys: &mut S,
) -> Option<(usize, f64, Direction)> {
    let m = ev.g_left.len();
    if m == 0 {
        return None;
    }
    let dir = p.posneg();
    let (t_old, t_new) = (p.step_start(), p.now());
    sys.events(t_new, p.current(), &mut ev.g_right);
    p.stats_mut().event_evaluations += 1;
    // The quiet window after a (re)start, clipped to this step.
    let quiet = ev
        .quiet_until
        .filter(|&q| (q - t_old) * dir > 0.0)
        .map(|q| if (q - t_new) * dir >= 0.0 { t_new } else { q });
    let mut probe_done = false;
    let mut best: Option<(usize, f64, Direction)> = None;
    for i in 0..m {
        let (mut ta, mut ga) = (t_old, ev.g_left[i]);
        let gb = ev.g_right[i];
        if ga == 0.0 || !crosses(ga, gb) {
            continue;
        }
        if let Some(tq) = quiet {
            // Is the sign change within the quiet window? Look at g(tq).
            let covers_step = (tq - t_new) * dir >= 0.0;
            if !probe_done && !covers_step {
                p.complete_dense(sys);
                p.dense_at(tq, &mut ev.y_tmp);
                sys.events(tq, &ev.y_tmp, &mut ev.g_probe);
                p.stats_mut().event_evaluations += 1;
                probe_done = true;
            }
            let gq = if covers_step { gb } else { ev.g_probe[i] };
            if crosses(ga, gq) {
                // The start point's own root: look only for a further crossing.
                if gq == 0.0 || !crosses(gq, gb) {
                    continue;
                }
            }
            ta = tq;
            ga = gq;
        }
        let direction = if ga < 0.0 {
            Direction::Rising
        } else {
            Direction::Falling
        };
        if !sys.event_direction(i).accepts(direction) {
            continue;
        }
        p.complete_dense(sys);
        let mut count = 0;
        let time = {
            let stepper = &*p;
            let EventState {
                y_tmp: y, g_tmp: g, ..
            } = &mut *ev;
            brent(
                |t| {
                    stepper.dense_at(t, y);
                    sys.events(t, y, g);
                    count += 1;
                    g[i]
                },
                ta,
                t_new,
                ga,
                gb,
                stepper.event_tol(),
            )
        };
        p.stats_mut().event_evaluations += count;
        if best.is_none_or(|(_, tb, _)| (time - tb) * dir < 0.0) {
            best = Some((i, time, direction));
        }
    }
    best
}

/// Emits the samples in (t_old, t_stop] of the last accepted step.
fn emit_samples<S: OdeSystem, P: DenseStep<S>>(
    p: &mut P,
    ev: &mut EventState,
    sys: &mut S,
    samples: &mut dyn SampleTimes,
    on_sample: &mut dyn FnMut(f64, &[f64]),
    t_stop: f64,
) {
    let dir = p.posneg();
    while let Some(ts) = samples.peek() {
        if (ts - t_stop) * dir > 0.0 {
            break;
        }
        if (ts - p.step_start()) * dir > 0.0 {
            if (ts - p.now()) * dir >= 0.0 {
                on_sample(ts, p.current());
            } else {
                p.complete_dense(sys);
                p.dense_at(ts, &mut ev.y_tmp);
                on_sample(ts, &ev.y_tmp);
            }
        }
        samples.pop();
    }
}
