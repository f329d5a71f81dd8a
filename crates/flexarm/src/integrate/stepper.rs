//! The stepper: Hairer's main loop, one accepted step at a time, with dense output,
//! event location and sampled output.

use super::options::Resolved;
use super::output::SampleTimes;
use super::tracking::{self, DenseStep, EventState};
use super::{Direction, IntegrateError, Method, OdeSystem, Options, Stats, dop853, dopri5};

/// Why [`Stepper::advance`] returned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stop {
    /// t_end was reached.
    Finished,
    /// Event function g_`index` crossed zero in direction `direction` (`Rising` or
    /// `Falling`) at `time` (units of t); the stepper stands there with the state from the
    /// dense output. Change the state or the system's mode if needed and call
    /// [`Stepper::restart`] (calling [`advance`](Stepper::advance) or
    /// [`step`](Stepper::step) directly restarts from the unchanged state).
    Event {
        /// Index i of the event function g_i.
        index: usize,
        /// Located time of the crossing (units of t).
        time: f64,
        /// Direction of the crossing.
        direction: Direction,
    },
}

/// Work arrays, allocated once (no allocation per step).
#[derive(Debug, Clone)]
pub(crate) struct Work {
    /// Current state y(t).
    pub y: Vec<f64>,
    /// State at the start of the last accepted step.
    pub y_old: Vec<f64>,
    /// Candidate y_new of a step attempt.
    pub y_new: Vec<f64>,
    /// Stage input y + h Σ a_sj k_j.
    pub y_stage: Vec<f64>,
    /// Stage derivatives; `k[0]` = f(t, y) at the current point.
    pub k: Vec<Vec<f64>>,
    /// Dense-output coefficients of the last accepted step, `DENSE` blocks of length n.
    pub cont: Vec<f64>,
    /// Per-component tolerances.
    pub rtol: Vec<f64>,
    pub atol: Vec<f64>,
}

/// An explicit Runge–Kutta integrator (DOPRI5 or DOP853) that owns the state, one step of
/// dense output and the statistics.
///
/// [`step`](Stepper::step) performs one accepted step of Hairer's main loop;
/// [`advance`](Stepper::advance) integrates to t_end or to the first event, emitting sample
/// times through the dense output. After an event the caller changes the state or the
/// system's mode and calls [`restart`](Stepper::restart) (new f evaluation, new `HINIT`).
#[derive(Debug, Clone)]
pub struct Stepper {
    opts: Resolved,
    n: usize,
    // Controller constants (Hairer: EXPO1, FACC1 = 1/fac1, FACC2 = 1/fac2).
    expo1: f64,
    facc1: f64,
    facc2: f64,
    /// Current time.
    t: f64,
    t_end: f64,
    /// Direction of integration, ±1 (Hairer's POSNEG).
    posneg: f64,
    /// Step size for the next attempt (signed).
    h: f64,
    hmax: f64,
    facold: f64,
    reject: bool,
    finished: bool,
    needs_restart: bool,
    /// Steps and accepted steps since the last (re)start (Hairer's NSTEP, NACCPT per call).
    seg_steps: u64,
    seg_accepted: u64,
    /// Last accepted step [t_old, t_old + h_last], ending at `t_step_end`.
    t_old: f64,
    h_last: f64,
    t_step_end: f64,
    has_step: bool,
    dense_ready: bool,
    w: Work,
    ev: EventState,
    stats: Stats,
}

impl Stepper {
    /// Starts an integration of `sys` from (t0, y0) towards `t_end` (either direction):
    /// validates the options, evaluates f(t0, y0) and, unless `initial_step` is given,
    /// Hairer's `HINIT` (one more evaluation), and the event functions at t0.
    pub fn new(
        options: Options,
        sys: &mut impl OdeSystem,
        t0: f64,
        y0: &[f64],
        t_end: f64,
    ) -> Result<Self, IntegrateError> {
        let n = sys.dim();
        let opts = options.resolve(n)?;
        if y0.len() != n {
            return Err(IntegrateError::DimensionMismatch {
                what: "y0",
                expected: n,
                found: y0.len(),
            });
        }
        if n == 0 {
            return Err(IntegrateError::invalid("the system has dimension 0"));
        }
        if !(t0.is_finite() && t_end.is_finite()) {
            return Err(IntegrateError::invalid(format!(
                "t0 and t_end must be finite, got t0 = {t0}, t_end = {t_end}"
            )));
        }
        let (stages, dense) = match opts.method {
            Method::Dopri5 => (dopri5::STAGES, dopri5::DENSE),
            Method::Dop853 => (dop853::STAGES, dop853::DENSE),
        };
        let m = sys.event_count();
        let (rtol, atol) = (opts.rtol.clone(), opts.atol.clone());
        // Hairer: EXPO1 = 1/5 − 0.75 β (DOPRI5), 1/8 − 0.2 β (DOP853).
        let expo1 = match opts.method {
            Method::Dopri5 => 0.2 - opts.beta * 0.75,
            Method::Dop853 => 1.0 / 8.0 - opts.beta * 0.2,
        };
        let mut s = Stepper {
            expo1,
            facc1: 1.0 / opts.fac1,
            facc2: 1.0 / opts.fac2,
            opts,
            n,
            t: t0,
            t_end,
            posneg: if t_end >= t0 { 1.0 } else { -1.0 },
            h: 0.0,
            hmax: 0.0,
            facold: 1e-4,
            reject: false,
            finished: false,
            needs_restart: false,
            seg_steps: 0,
            seg_accepted: 0,
            t_old: t0,
            h_last: 0.0,
            t_step_end: t0,
            has_step: false,
            dense_ready: false,
            w: Work {
                y: y0.to_vec(),
                y_old: y0.to_vec(),
                y_new: vec![0.0; n],
                y_stage: vec![0.0; n],
                k: vec![vec![0.0; n]; stages],
                cont: vec![0.0; dense * n],
                rtol,
                atol,
            },
            ev: EventState::new(m, n),
            stats: Stats::default(),
        };
        s.start(sys)?;
        Ok(s)
    }

    /// Restarts at (t, y) after a discontinuity or an impulsive reset: re-evaluates f,
    /// computes a new initial step (`HINIT`, unless `initial_step` is set), resets the
    /// controller's memory (Hairer's FACOLD, REJECT) and the per-start step counter, and
    /// evaluates the event functions. t_end and the statistics are kept.
    pub fn restart(
        &mut self,
        sys: &mut impl OdeSystem,
        t: f64,
        y: &[f64],
    ) -> Result<(), IntegrateError> {
        tracking::check_restart(self.n, self.t_end, self.posneg, t, y)?;
        self.t = t;
        self.w.y.copy_from_slice(y);
        self.start(sys)
    }

    /// The common part of `new` and `restart` (the head of Hairer's core integrator).
    fn start(&mut self, sys: &mut impl OdeSystem) -> Result<(), IntegrateError> {
        let t = self.t;
        self.needs_restart = false;
        self.has_step = false;
        self.dense_ready = false;
        self.t_old = t;
        self.t_step_end = t;
        self.h_last = 0.0;
        self.facold = 1e-4;
        self.reject = false;
        self.seg_steps = 0;
        self.seg_accepted = 0;
        self.finished = (self.t_end - t) * self.posneg <= 0.0;
        if !all_finite(&self.w.y) {
            return Err(IntegrateError::NonFinite { time: t });
        }
        sys.rhs(t, &self.w.y, &mut self.w.k[0]);
        self.stats.evaluations += 1;
        if !all_finite(&self.w.k[0]) {
            return Err(IntegrateError::NonFinite { time: t });
        }
        let span = (self.t_end - t).abs();
        self.hmax = self.opts.max_step.unwrap_or(span);
        self.h = match self.opts.initial_step {
            Some(h) => h * self.posneg,
            None if self.finished => 0.0,
            None => {
                self.stats.evaluations += 1;
                hinit(
                    sys,
                    &mut self.w,
                    t,
                    self.posneg,
                    self.opts.method.order(),
                    self.hmax,
                )
            }
        };
        self.reset_events(sys, true);
        Ok(())
    }

    /// Evaluates g at the current point as the left values of the next step; after a
    /// (re)start (`quiet`) also opens the quiet window.
    fn reset_events(&mut self, sys: &mut impl OdeSystem, quiet: bool) {
        let (t, p, tol) = (self.t, self.posneg, self.opts.event_tol);
        if self.ev.reset(sys, t, &self.w.y, p, tol, quiet) {
            self.stats.event_evaluations += 1;
        }
    }

    /// Current time t (units of t).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Current state y(t).
    pub fn state(&self) -> &[f64] {
        &self.w.y
    }

    /// f(t, y) at the current point, or `None` after an event (until the restart).
    pub fn derivative(&self) -> Option<&[f64]> {
        (!self.needs_restart).then_some(&self.w.k[0][..])
    }

    /// The end of the integration interval (units of t).
    pub fn t_end(&self) -> f64 {
        self.t_end
    }

    /// Whether t_end has been reached.
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// The step size the controller proposes for the next step (signed, units of t).
    pub fn step_size(&self) -> f64 {
        self.h
    }

    /// The method in use.
    pub fn method(&self) -> Method {
        self.opts.method
    }

    /// Statistics so far (all restarts included).
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// The interval [t_old, t_new] of the last accepted step, on which [`dense`](Self::dense)
    /// is valid; `None` before the first step after a (re)start, or after an error.
    pub fn dense_interval(&self) -> Option<(f64, f64)> {
        (self.has_step && self.dense_ready).then_some((self.t_old, self.t_step_end))
    }

    /// The continuous extension (order 4 for DOPRI5, `CONTD5`; order 7 for DOP853,
    /// `CONTD8`) of the last accepted step at time `t`, written into `out` (length n).
    /// Exact at the step's ends up to rounding; `t` should lie in
    /// [`dense_interval`](Self::dense_interval) (outside it is an extrapolation). Before
    /// the first step it returns the current state.
    ///
    /// # Panics
    /// If `out` has the wrong length, or after an error (when the last step's stages are
    /// lost: see [`dense_interval`](Self::dense_interval)).
    pub fn dense(&self, t: f64, out: &mut [f64]) {
        assert_eq!(
            out.len(),
            self.n,
            "dense: output slice has the wrong length"
        );
        if !self.has_step {
            out.copy_from_slice(&self.w.y);
            return;
        }
        assert!(
            self.dense_ready,
            "dense output of the last step is not available (the integration failed)"
        );
        dense_eval(
            self.opts.method,
            &self.w.cont,
            self.t_old,
            self.h_last,
            t,
            out,
        );
    }

    /// Performs one accepted step (with as many rejected attempts as needed) and prepares
    /// its dense output. Never steps past t_end; does nothing once finished. Does not
    /// check events or emit samples (use [`advance`](Self::advance) for those).
    pub fn step(&mut self, sys: &mut impl OdeSystem) -> Result<(), IntegrateError> {
        if self.needs_restart {
            self.restart_here(sys)?;
        }
        if self.finished {
            return Ok(());
        }
        self.accepted_step(sys)?;
        self.ev.stale = true;
        self.ensure_dense(sys);
        Ok(())
    }

    /// Integrates to t_end or to the first event, whichever comes first.
    ///
    /// After each accepted step [t_old, t_new] the event functions are evaluated at t_new;
    /// a sign change of g_i (zero counts as the new sign) whose direction passes
    /// [`OdeSystem::event_direction`] is located on the dense output by Brent's method (to
    /// 4·eps·max(|t|, 1) + `event_tol`); the earliest root in the step wins (ties: lowest
    /// index) and the stepper stops there with the state from the dense output. Two
    /// crossings of one g_i within a step are invisible (as in all such codes). A crossing
    /// within 10·(4·eps·max(|t0|, 1) + `event_tol`) after a (re)start at t0 is taken to be
    /// the root the start point lies on and is not reported; so is a zero of g_i at a step
    /// start. (So an impact sequence that accumulates — a ball coming to rest, Zeno — ends
    /// with the body passing through its surface once the flights are shorter than that
    /// window: switch the mode to "resting" before, e.g. when the rebound speed is small.)
    ///
    /// Every sample time t_s with t_old < t_s ≤ t_new (and ≤ the event time) is emitted
    /// through `on_sample(t_s, y(t_s))`, from the dense output (at t_s = t_new, the step's
    /// own y_new); steps are never shortened for samples. A sample at the current time is
    /// emitted at the start; samples before it are dropped. Samples beyond the stop stay
    /// in `samples` for the next call.
    pub fn advance(
        &mut self,
        sys: &mut impl OdeSystem,
        samples: &mut dyn SampleTimes,
        on_sample: &mut dyn FnMut(f64, &[f64]),
    ) -> Result<Stop, IntegrateError> {
        tracking::advance(self, sys, samples, on_sample)
    }

    /// Changes the limit on the steps since the last (re)start (`Options::max_steps`): a
    /// caller with a budget for the whole integration gives each phase what is left.
    pub(crate) fn set_max_steps(&mut self, max_steps: u64) {
        self.opts.max_steps = max_steps;
    }

    /// [`advance`](Self::advance), calling `on_step(t_old, t_stop, dense)` after each
    /// accepted step with the span it covers (up to a located event) and its continuous
    /// extension `dense(t, out)` there (DOP853 then completes the dense output of every
    /// step: 3 more f evaluations each).
    pub(crate) fn advance_observed(
        &mut self,
        sys: &mut impl OdeSystem,
        samples: &mut dyn SampleTimes,
        on_sample: &mut dyn FnMut(f64, &[f64]),
        on_step: tracking::StepObserver<'_>,
    ) -> Result<Stop, IntegrateError> {
        tracking::advance_observed(self, sys, samples, on_sample, Some(on_step))
    }

    /// Restart from the current point (after an event without an explicit restart).
    fn restart_here(&mut self, sys: &mut impl OdeSystem) -> Result<(), IntegrateError> {
        self.start(sys)
    }

    /// Hairer's main loop until one step is accepted (dopri5.f / dop853.f, label 1 to
    /// `GOTO 1`). On return the step is committed: `w.y_old`, `w.y` = y_new, `k[0]` = f at
    /// the new point, t_old, h_last; `self.h` is the proposal for the next step.
    fn accepted_step(&mut self, sys: &mut impl OdeSystem) -> Result<(), IntegrateError> {
        let p = self.posneg;
        let method = self.opts.method;
        self.dense_ready = false;
        loop {
            if self.seg_steps > self.opts.max_steps {
                return Err(IntegrateError::TooManySteps {
                    time: self.t,
                    max_steps: self.opts.max_steps,
                });
            }
            if 0.1 * self.h.abs() <= self.t.abs() * self.opts.uround {
                return Err(IntegrateError::StepSizeTooSmall {
                    time: self.t,
                    step: self.h,
                });
            }
            let mut last = false;
            if (self.t + 1.01 * self.h - self.t_end) * p > 0.0 {
                self.h = self.t_end - self.t;
                last = true;
            }
            self.seg_steps += 1;
            self.stats.steps += 1;
            let (t, h) = (self.t, self.h);
            let err = match method {
                Method::Dopri5 => {
                    self.stats.evaluations += dopri5::EVALS_PER_STEP;
                    dopri5::attempt(sys, &mut self.w, t, h)
                }
                Method::Dop853 => {
                    self.stats.evaluations += dop853::EVALS_PER_STEP;
                    dop853::attempt(sys, &mut self.w, t, h)
                }
            };
            // Step-size proposal (both codes): fac11 = err^expo1,
            // fac = max(1/fac2, min(1/fac1, fac11 / facold^β / safe)), h_new = h / fac.
            let fac11 = err.powf(self.expo1);
            let fac = fac11 / self.facold.powf(self.opts.beta);
            let fac = self.facc2.max(self.facc1.min(fac / self.opts.safe));
            let mut hnew = h / fac;
            if err <= 1.0 {
                // Accepted.
                let tph = t + h;
                if !all_finite(&self.w.y_new) {
                    return Err(IntegrateError::NonFinite { time: tph });
                }
                self.facold = err.max(1e-4);
                let fsal = match method {
                    Method::Dopri5 => dopri5::FSAL,
                    Method::Dop853 => {
                        sys.rhs(tph, &self.w.y_new, &mut self.w.k[dop853::FSAL]);
                        self.stats.evaluations += 1;
                        dop853::FSAL
                    }
                };
                if !all_finite(&self.w.k[fsal]) {
                    return Err(IntegrateError::NonFinite { time: tph });
                }
                self.stats.accepted += 1;
                self.seg_accepted += 1;
                // Commit: y_old <- y, y <- y_new, k[0] <- f(t + h, y_new), old k1 -> k[fsal].
                let w = &mut self.w;
                std::mem::swap(&mut w.y_old, &mut w.y);
                std::mem::swap(&mut w.y, &mut w.y_new);
                w.k.swap(0, fsal);
                self.t_old = t;
                self.h_last = h;
                self.t = if last { self.t_end } else { tph };
                self.t_step_end = self.t;
                self.has_step = true;
                if last {
                    self.h = hnew;
                    self.finished = true;
                    return Ok(());
                }
                if hnew.abs() > self.hmax {
                    hnew = p * self.hmax;
                }
                if self.reject {
                    hnew = p * hnew.abs().min(h.abs());
                }
                self.reject = false;
                self.h = hnew;
                return Ok(());
            }
            // Rejected: h_new = h / min(1/fac1, fac11 / safe); no growth after it.
            hnew = h / self.facc1.min(fac11 / self.opts.safe);
            self.reject = true;
            if self.seg_accepted >= 1 {
                self.stats.rejected += 1;
            }
            self.h = hnew;
        }
    }

    /// Completes the dense output of the last accepted step (DOP853: 3 more stages).
    fn ensure_dense(&mut self, sys: &mut impl OdeSystem) {
        if !self.has_step || self.dense_ready {
            return;
        }
        match self.opts.method {
            Method::Dopri5 => dopri5::dense_coefficients(&mut self.w, self.h_last),
            Method::Dop853 => {
                dop853::dense_coefficients(sys, &mut self.w, self.t_old, self.h_last);
                self.stats.evaluations += dop853::EVALS_DENSE;
            }
        }
        self.dense_ready = true;
    }
}

impl<S: OdeSystem> DenseStep<S> for Stepper {
    fn posneg(&self) -> f64 {
        self.posneg
    }
    fn event_tol(&self) -> f64 {
        self.opts.event_tol
    }
    fn now(&self) -> f64 {
        self.t
    }
    fn current(&self) -> &[f64] {
        &self.w.y
    }
    fn step_start(&self) -> f64 {
        self.t_old
    }
    fn done(&self) -> bool {
        self.finished
    }
    fn must_restart(&self) -> bool {
        self.needs_restart
    }
    fn restart_here(&mut self, sys: &mut S) -> Result<(), IntegrateError> {
        Stepper::restart_here(self, sys)
    }
    fn accept_one(&mut self, sys: &mut S) -> Result<(), IntegrateError> {
        Stepper::accepted_step(self, sys)
    }
    fn complete_dense(&mut self, sys: &mut S) {
        Stepper::ensure_dense(self, sys)
    }
    fn dense_at(&self, t: f64, out: &mut [f64]) {
        dense_eval(
            self.opts.method,
            &self.w.cont,
            self.t_old,
            self.h_last,
            t,
            out,
        );
    }
    fn move_to(&mut self, t: f64, y: &[f64]) {
        self.w.y.copy_from_slice(y);
        self.t = t;
        self.finished = false;
    }
    fn set_must_restart(&mut self) {
        self.needs_restart = true;
    }
    fn event_state(&mut self) -> &mut EventState {
        &mut self.ev
    }
    fn stats_mut(&mut self) -> &mut Stats {
        &mut self.stats
    }
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn dense_eval(method: Method, cont: &[f64], t_old: f64, h: f64, t: f64, out: &mut [f64]) {
    let theta = (t - t_old) / h;
    match method {
        Method::Dopri5 => dopri5::dense_eval(cont, theta, out),
        Method::Dop853 => dop853::dense_eval(cont, theta, out),
    }
}

/// Hairer's `HINIT` (identical in dopri5.f and dop853.f): a first step h such that
/// h^iord · max(‖f0‖, ‖f'‖) = 0.01, from one explicit Euler step, with the weighted norm
/// ‖v‖² = Σ (v_i / sk_i)², sk_i = atol_i + rtol_i |y_i| (no division by n, as in the codes):
///
/// h0 = 0.01 ‖y0‖/‖f0‖ (or 1e-6 if either norm² ≤ 1e-10), h0 ≤ hmax;
/// der2 = ‖f(t0 + h0, y0 + h0 f0) − f0‖ / h0;
/// h1 = (0.01 / max(|der2|, ‖f0‖))^(1/iord) (or max(1e-6, 1e-3 |h0|) if that max ≤ 1e-15);
/// h = min(100 |h0|, h1, hmax), with the sign of the direction.
///
/// Uses `k[0]` = f0 and `k[1]`, `y_stage` as scratch; one f evaluation.
fn hinit(sys: &mut impl OdeSystem, w: &mut Work, t: f64, posneg: f64, iord: u32, hmax: f64) -> f64 {
    let Work {
        y,
        y_stage,
        k,
        rtol,
        atol,
        ..
    } = w;
    let n = y.len();
    let (f0, rest) = k.split_at_mut(1);
    let (f0, f1) = (&f0[0][..n], &mut rest[0][..n]);
    let mut dnf = 0.0;
    let mut dny = 0.0;
    for i in 0..n {
        let sk = atol[i] + rtol[i] * y[i].abs();
        let qf = f0[i] / sk;
        let qy = y[i] / sk;
        dnf += qf * qf;
        dny += qy * qy;
    }
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
        1.0e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    h = h.min(hmax);
    h = h.abs() * posneg;
    for i in 0..n {
        y_stage[i] = y[i] + h * f0[i];
    }
    sys.rhs(t + h, y_stage, f1);
    let mut der2 = 0.0;
    for i in 0..n {
        let sk = atol[i] + rtol[i] * y[i].abs();
        let q = (f1[i] - f0[i]) / sk;
        der2 += q * q;
    }
    der2 = der2.sqrt() / h;
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 {
        1.0e-6_f64.max(h.abs() * 1.0e-3)
    } else {
        (0.01 / der12).powf(1.0 / f64::from(iord))
    };
    let h = (100.0 * h.abs()).min(h1).min(hmax);
    h * posneg
}

/// Hairer's driver with IOUT = 0: integrates from (t0, y0) to t_end and returns y(t_end)
/// and the statistics. No dense output, events or samples (use [`Stepper::advance`]), so
/// the step sequence and the counts are those of `dopri5.f` / `dop853.f`.
pub fn solve(
    options: Options,
    sys: &mut impl OdeSystem,
    t0: f64,
    y0: &[f64],
    t_end: f64,
) -> Result<(Vec<f64>, Stats), IntegrateError> {
    let mut s = Stepper::new(options, sys, t0, y0, t_end)?;
    while !s.finished {
        s.accepted_step(sys)?;
    }
    Ok((s.w.y.clone(), s.stats))
}
