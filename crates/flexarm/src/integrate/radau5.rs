//! RADAU5: the 3-stage Radau IIA method of order 5, for stiff y' = f(t, y).
//!
//! Written from Hairer's `radau5.f` (version of 9 July 1996, latest small correction 18
//! January 2002, <http://www.unige.ch/~hairer/software.html>), subroutines `RADCOR` and
//! `CONTR5`, with `ESTRAD`, `DECOMR`, `DECOMC`, `SLVRAD` of `dc_decsol.f` (the branch IJOB = 1:
//! identity mass matrix, full Jacobian), and Hairer & Wanner, *Solving Ordinary Differential
//! Equations II*, 2nd ed., Springer 1996 (HW), Sect. IV.8. The step sequence is the code's
//! own: `tests/hairer_stiff.rs` pins all seven counters (NFCN, NJAC, NSTEP, NACCPT, NREJCT,
//! NDEC, NSOL) to those of the Fortran code on Van der Pol and Robertson.
//!
//! # The method
//! Radau IIA with s = 3 (HW Table IV.5.6): c1 = (4 − √6)/10, c2 = (4 + √6)/10, c3 = 1,
//! the collocation method at the Radau right points. With Z_i = Y_i − y_n the stage
//! equations are (HW Eq. IV.8.2)
//!
//! Z = h (A ⊗ I) F(Z),  F(Z) = (f(t + c_1 h, y + Z_1), …, f(t + h, y + Z_3)),
//!
//! and y_{n+1} = y_n + Z_3 (stiffly accurate: b = last row of A).
//!
//! **Simplified Newton iteration on transformed stages** (HW Eq. IV.8.4–8.10). With the
//! Jacobian J = ∂f/∂y (kept over steps) and T⁻¹ A⁻¹ T = Λ = diag(γ̂, [[α̂, −β̂], [β̂, α̂]]),
//! W = (T⁻¹ ⊗ I) Z satisfies
//!
//! (h⁻¹ Λ ⊗ I − I ⊗ J) ΔW = −h⁻¹ (Λ ⊗ I) W + (T⁻¹ ⊗ I) F(Z),
//!
//! which splits into one real system with E1 = (γ̂/h) I − J for ΔW_1 and one complex system
//! with E2 = ((α̂ + iβ̂)/h) I − J for ΔW_2 + iΔW_3 ([`StiffSystem`]). After each iteration
//! W += ΔW and Z = (T ⊗ I) W. Constants (`RADCOR`): γ̂ = U1 = 1/u1 with
//! u1 = (6 + 81^(1/3) − 9^(1/3))/30 the real eigenvalue of A; α̂ = ALPH, β̂ = BETA with
//! alph = (12 − 81^(1/3) + 9^(1/3))/60, beta = (81^(1/3) + 9^(1/3))·√3/60 and
//! α̂ + iβ̂ = 1/(alph − i·beta); T, T⁻¹ (T11 … TI33) to 20 digits as printed in `RADCOR`
//! (T32 = 1, T33 = 0). The unit tests check A⁻¹ T = T Λ and T⁻¹ T = I to rounding.
//!
//! **Starting values** (HW Eq. IV.8.11): Z_i from the collocation polynomial of the last
//! accepted step, extrapolated to t + c_i h (zero for the first step of a (re)start, or
//! with [`Radau5Options::zero_starting_values`]).
//!
//! **Convergence control** (HW Eq. IV.8.12–8.15, `RADCOR` label 40): ΔW_k is measured in
//! ‖v‖ = sqrt((1/3n) Σ (v_i/sc_i)²), sc_i = atol_i + rtol_i |y_i|; the rate is
//! θ_k = ‖ΔW_k‖/‖ΔW_{k−1}‖ (k = 2), sqrt(θ_k θ_{k−1}) (k ≥ 3). If θ ≥ 0.99 the iteration
//! has diverged; otherwise with FACCON = θ/(1 − θ) the iteration stops when
//! FACCON·‖ΔW_k‖ ≤ FNEWT, and if FACCON·‖ΔW_k‖·θ^(NIT−1−k)/FNEWT ≥ 1 (it will not converge
//! within NIT iterations) the step is redone with h·0.8·q^(−1/(4+NIT−1−k)),
//! q = clamp(that ratio, 1e-4, 20). The first iteration of a step uses
//! FACCON = max(FACCON_old, uround)^0.8. Divergence, NIT iterations without convergence, and
//! a singular factorization halve h ("unexpected step rejection", label 78); the fifth
//! singular factorization since the (re)start ends the integration
//! ([`IntegrateError::SingularMatrix`]).
//!
//! **Error estimate** (HW Eq. IV.8.19–8.20, `ESTRAD`): with e_i = γ̂⁻¹·DD_i,
//! DD1 = −(13 + 7√6)/3, DD2 = (−13 + 7√6)/3, DD3 = −1/3,
//!
//! err = ‖E1⁻¹ (f(t, y) + (DD1 Z_1 + DD2 Z_2 + DD3 Z_3)/h)‖,  ‖v‖ = max(sqrt((1/n) Σ (v_i/sc_i)²), 1e-10);
//!
//! on the first step of a (re)start and after a rejection, if err ≥ 1, the estimate is
//! filtered once more: err = ‖E1⁻¹ (f(t, y + v) + (DD1 Z_1 + …)/h)‖ (one more evaluation of f).
//!
//! **Step size** (`RADCOR` after label 40): with NEWT the Newton iterations of the step,
//! fac = min(SAFE, SAFE·(1 + 2 NIT)/(NEWT + 2 NIT)), quot = clamp(err^(1/4)/fac, FACR, FACL),
//! h_new = h/quot. If err < 1 the step is accepted, and with Gustafsson's predictive
//! controller (PRED, from the second accepted step of a (re)start on)
//! quot = max(quot, clamp((h_acc/h)·(err²/err_acc)^(1/4)/SAFE, FACR, FACL)), h_acc, err_acc
//! = max(0.01, err) of the previous accepted step. Then |h_new| ≤ min(hmax, |t_end − t0|)
//! and, right after a rejection, |h_new| ≤ |h|. If the new step would reach t_end
//! (t + h_new/QUOT1 passes it) the last step is t_end − t. Otherwise, if the Jacobian is kept
//! (θ ≤ THET) and QUOT1 ≤ h_new/h ≤ QUOT2, h is kept and so are the LU factors; else
//! h = h_new and the matrices are factored again (with the old J if θ ≤ THET, else with a new
//! one). A rejected step is redone with h_new (h/10 on the first step of a (re)start), with
//! the same J if it was computed for this step. Defaults (Hairer's): NIT = 7, THET = 0.001,
//! SAFE = 0.9, QUOT1 = 1, QUOT2 = 1.2, FACL = 5 (h_new/h ≥ 0.2), FACR = 1/8
//! (h_new/h ≤ 8), FNEWT = max(10·uround/rtol', min(0.03, sqrt(rtol'))), uround = 1e-16,
//! first step 1e-6, at most 100 000 steps.
//!
//! **Tolerances** (`RADAU5`): the user's rtol, atol are transformed to
//! rtol' = 0.1·rtol^(2/3), atol' = rtol'·atol/rtol, so that the global error is roughly
//! proportional to the stated tolerance (HW Sect. IV.8, "the choice of tolerances").
//!
//! **Dense output** (`CONTR5`, HW Eq. IV.8.11): the collocation polynomial of the last
//! accepted step [t_old, t_new], in s = (t − t_new)/h ∈ [−1, 0],
//!
//! u(s) = y_new + s (c_1' + (s − c2 + 1)(c_2' + (s − c1 + 1) c_3')),
//!
//! the Newton form through (0, y_new), (c2 − 1, y + Z_2), (c1 − 1, y + Z_1), (−1, y_old);
//! its order is 3 (the stage order), checked in the unit tests.
//!
//! # Counting, as radau5.f counts
//! [`Stats`]: `evaluations` = NFCN (f(t0, y0) at each (re)start, 3 per Newton iteration,
//! 1 per filtered error estimate, 1 per accepted step except the last; the evaluations of a
//! finite-difference Jacobian are not counted); `jacobians` = NJAC; `steps` = NSTEP (every
//! start of label 30, rejected and Newton-failed attempts included); `accepted` = NACCPT;
//! `rejected` = NREJCT (error-test rejections after the first accepted step of a
//! (re)start); `factorizations` = NDEC (pairs E1, E2); `linear_solves` = NSOL (Newton
//! iterations). Per (re)start as in a fresh call of `RADAU5`: the controller's memory, NSING
//! and the step counter for `max_steps` start anew; the statistics accumulate.
//!
//! # Differences from radau5.f (none in the step sequence of a successful run)
//! * ODE case only (IMAS = 0, no index-2/3 variables, M1 = 0; no banded or Hessenberg
//!   branches: the system's [`StiffSystem`] does its own linear algebra).
//! * A non-finite Newton increment counts as divergence (the Fortran code's MIN/MAX would
//!   pass a NaN on); a non-finite state or f at an accepted point ends the integration with
//!   [`IntegrateError::NonFinite`].
//! * After the last step the time is t_end exactly (Fortran: X = X + H, which may differ from
//!   XEND in the last bit); the dense output keeps the computed node X + H.
//! * Events, samples and restarts ([`Radau5Stepper::advance`]) are the crate's, on `CONTR5`.
//!
//! # Example
//! ```
//! use flexarm::integrate::{DenseJacobian, NoSamples, OdeSystem, Radau5Options, Radau5Stepper, Stop};
//!
//! /// Van der Pol, ε = 1e-6 (Hairer's dr1_radau5.f).
//! struct Vdp;
//! impl OdeSystem for Vdp {
//!     fn dim(&self) -> usize { 2 }
//!     fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
//!         f[0] = y[1];
//!         f[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / 1e-6;
//!     }
//! }
//! let mut sys = DenseJacobian::finite_differences(Vdp);
//! let opts = Radau5Options { initial_step: Some(1e-6), ..Radau5Options::new(1e-4, 1e-4) };
//! let mut stepper = Radau5Stepper::new(opts, &mut sys, 0.0, &[2.0, -0.66], 2.0)?;
//! assert_eq!(stepper.advance(&mut sys, &mut NoSamples, &mut |_, _| {})?, Stop::Finished);
//! assert!((stepper.state()[0] - 1.7061611).abs() < 1e-4);
//! assert!(stepper.stats().accepted < 300); // DOP853 needs millions of steps here
//! # Ok::<(), flexarm::integrate::IntegrateError>(())
//! ```

// T and T⁻¹ are kept with radau5.f's 20 digits.
#![allow(clippy::excessive_precision)]
// The kernels index several arrays with one i, as the Fortran loops do.
#![allow(clippy::needless_range_loop)]

use super::options::Radau5Resolved;
use super::output::SampleTimes;
use super::tracking::{self, DenseStep, EventState};
use super::{IntegrateError, Radau5Options, Stats, StiffSystem, Stop};

/// √6 (radau5.f: SQ6 = DSQRT(6.D0); correctly rounded, checked in the unit tests).
pub(crate) const SQ6: f64 = 2.449489742783178;
/// Node c1 = (4 − √6)/10.
pub(crate) const C1: f64 = (4.0 - SQ6) / 10.0;
/// Node c2 = (4 + √6)/10 (c3 = 1).
pub(crate) const C2: f64 = (4.0 + SQ6) / 10.0;
/// c1 − 1.
pub(crate) const C1M1: f64 = C1 - 1.0;
/// c2 − 1.
pub(crate) const C2M1: f64 = C2 - 1.0;
/// c1 − c2.
pub(crate) const C1MC2: f64 = C1 - C2;
/// Error-estimator weight DD1 = −(13 + 7√6)/3.
pub(crate) const DD1: f64 = -(13.0 + 7.0 * SQ6) / 3.0;
/// DD2 = (−13 + 7√6)/3.
pub(crate) const DD2: f64 = (-13.0 + 7.0 * SQ6) / 3.0;
/// DD3 = −1/3.
pub(crate) const DD3: f64 = -1.0 / 3.0;
/// γ̂ = 1/u1, u1 = (6 + 81^(1/3) − 9^(1/3))/30: the value gfortran folds `RADCOR`'s
/// expression to (MPFR, correctly rounded operands); the unit tests recompute it.
pub(crate) const U1: f64 = 3.6378342527444962;
/// α̂ = alph/(alph² + beta²), alph = (12 − 81^(1/3) + 9^(1/3))/60 (folded as U1).
pub(crate) const ALPH: f64 = 2.6810828736277523;
/// β̂ = beta/(alph² + beta²), beta = (81^(1/3) + 9^(1/3))·√3/60 (folded as U1).
pub(crate) const BETA: f64 = 3.0504301992474105;
// T and T⁻¹ (radau5.f, RADCOR), digit for digit; T32 = 1, T33 = 0.
pub(crate) const T11: f64 = 9.1232394870892942792e-02;
pub(crate) const T12: f64 = -0.14125529502095420843;
pub(crate) const T13: f64 = -3.0029194105147424492e-02;
pub(crate) const T21: f64 = 0.24171793270710701896;
pub(crate) const T22: f64 = 0.20412935229379993199;
pub(crate) const T23: f64 = 0.38294211275726193779;
pub(crate) const T31: f64 = 0.96604818261509293619;
pub(crate) const TI11: f64 = 4.3255798900631553510;
pub(crate) const TI12: f64 = 0.33919925181580986954;
pub(crate) const TI13: f64 = 0.54177053993587487119;
pub(crate) const TI21: f64 = -4.1787185915519047273;
pub(crate) const TI22: f64 = -0.32768282076106238708;
pub(crate) const TI23: f64 = 0.47662355450055045196;
pub(crate) const TI31: f64 = -0.50287263494578687595;
pub(crate) const TI32: f64 = 2.5719269498556054292;
pub(crate) const TI33: f64 = -0.59603920482822492497;

/// Where the next attempt enters `RADCOR`'s loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Entry {
    /// Label 10: new Jacobian, then factor, then step.
    Jacobian,
    /// Label 20: factor E1, E2 for the current h, then step.
    Factor,
    /// Label 30: step with the current factors.
    Step,
}

/// How a simplified Newton iteration ended.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Newton {
    /// Converged after this many iterations (NEWT).
    Converged(u32),
    /// Diverged (θ ≥ 0.99) or NIT iterations without convergence: label 78.
    Failed,
    /// Converging too slowly: redo the step with h·factor (HHFAC).
    Slow(f64),
}

/// Work arrays, allocated once (no allocation per step).
#[derive(Debug, Clone)]
struct Work {
    /// Current state y(t).
    y: Vec<f64>,
    /// f(t, y) at the current point (radau5.f's Y0).
    fy: Vec<f64>,
    /// Stage increments Z_1..Z_3 (and Newton scratch).
    z: [Vec<f64>; 3],
    /// Transformed stages W_1..W_3 (radau5.f's F1..F3; scratch in the error estimate).
    w: [Vec<f64>; 3],
    /// sc_i = atol_i + rtol_i |y_i| (SCAL).
    scal: Vec<f64>,
    /// Dense output of the last accepted step: y_new, then the three Newton coefficients
    /// (CONT of length 4n).
    cont: Vec<f64>,
    /// Stage input and error-estimate scratch (radau5.f uses CONT(1..N) for it).
    tmp: Vec<f64>,
    rtol: Vec<f64>,
    atol: Vec<f64>,
}

/// The RADAU5 integrator (Radau IIA, order 5) for stiff systems, with dense output, event
/// location, sampled output and restarts: the same interface as the explicit
/// [`Stepper`](super::Stepper).
///
/// The system supplies the Newton linear algebra ([`StiffSystem`]; small systems wrap
/// themselves in [`DenseJacobian`](super::DenseJacobian)).
/// [`step`](Radau5Stepper::step) performs one accepted step of `RADCOR`'s loop;
/// [`advance`](Radau5Stepper::advance) integrates to t_end or to the first event, emitting
/// sample times through the dense output; after an event the caller changes the state or the
/// system's mode and calls [`restart`](Radau5Stepper::restart).
#[derive(Debug, Clone)]
pub struct Radau5Stepper {
    opts: Radau5Resolved,
    n: usize,
    /// Current time.
    t: f64,
    t_end: f64,
    /// Direction of integration, ±1 (POSNEG).
    posneg: f64,
    /// Step size of the next attempt (signed, H).
    h: f64,
    /// The last accepted step size (HOLD).
    hold: f64,
    /// Hairer's HOPT: H on return after the last step.
    hopt: f64,
    /// min(hmax, span) (HMAXN).
    hmaxn: f64,
    /// h and max(0.01, err) of the last accepted step (Gustafsson: HACC, ERRACC).
    hacc: f64,
    erracc: f64,
    /// Newton's FACCON and the last contraction rate THETA.
    faccon: f64,
    theta: f64,
    /// u1/h, α̂/h, β̂/h of the current factorization (FAC1, ALPHN, BETAN).
    fac1: f64,
    alphn: f64,
    betan: f64,
    reject: bool,
    first: bool,
    last: bool,
    /// The Jacobian was computed at the current point (CALJAC).
    caljac: bool,
    /// Singular factorizations since the (re)start (NSING).
    nsing: u32,
    entry: Entry,
    finished: bool,
    needs_restart: bool,
    /// Steps and accepted steps since the last (re)start (NSTEP, NACCPT of one call).
    seg_steps: u64,
    seg_accepted: u64,
    /// Last accepted step [t_old, t_step_end]; `x_step` is its computed end X + H, the
    /// anchor of `CONTR5` (XSOL).
    t_old: f64,
    t_step_end: f64,
    x_step: f64,
    has_step: bool,
    w: Work,
    ev: EventState,
    stats: Stats,
}

impl Radau5Stepper {
    /// Starts an integration of `sys` from (t0, y0) towards `t_end` (either direction):
    /// validates the options, evaluates f(t0, y0) and the event functions at t0. The first
    /// step (Jacobian, factorization, Newton) is made by the first
    /// [`step`](Self::step)/[`advance`](Self::advance).
    pub fn new(
        options: Radau5Options,
        sys: &mut impl StiffSystem,
        t0: f64,
        y0: &[f64],
        t_end: f64,
    ) -> Result<Self, IntegrateError> {
        let n = sys.dim();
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
        let opts = options.resolve(n)?;
        if !(t0.is_finite() && t_end.is_finite()) {
            return Err(IntegrateError::invalid(format!(
                "t0 and t_end must be finite, got t0 = {t0}, t_end = {t_end}"
            )));
        }
        let (rtol, atol) = (opts.rtol.clone(), opts.atol.clone());
        let zeros = || vec![0.0; n];
        let mut s = Radau5Stepper {
            opts,
            n,
            t: t0,
            t_end,
            posneg: if t_end >= t0 { 1.0 } else { -1.0 },
            h: 0.0,
            hold: 0.0,
            hopt: 0.0,
            hmaxn: 0.0,
            hacc: 0.0,
            erracc: 0.0,
            faccon: 1.0,
            theta: 0.0,
            fac1: 0.0,
            alphn: 0.0,
            betan: 0.0,
            reject: false,
            first: true,
            last: false,
            caljac: false,
            nsing: 0,
            entry: Entry::Jacobian,
            finished: false,
            needs_restart: false,
            seg_steps: 0,
            seg_accepted: 0,
            t_old: t0,
            t_step_end: t0,
            x_step: t0,
            has_step: false,
            w: Work {
                y: y0.to_vec(),
                fy: zeros(),
                z: [zeros(), zeros(), zeros()],
                w: [zeros(), zeros(), zeros()],
                scal: zeros(),
                cont: vec![0.0; 4 * n],
                tmp: zeros(),
                rtol,
                atol,
            },
            ev: EventState::new(sys.event_count(), n),
            stats: Stats::default(),
        };
        s.start(sys)?;
        Ok(s)
    }

    /// Restarts at (t, y) after a discontinuity or an impulsive reset, as a new call of
    /// `RADAU5` would: re-evaluates f, takes the initial step again, resets the controller
    /// (FIRST, REJECT, FACCON, NSING, the Gustafsson memory) and the per-start step counter,
    /// asks for a new Jacobian, and evaluates the event functions. t_end and the statistics
    /// are kept.
    pub fn restart(
        &mut self,
        sys: &mut impl StiffSystem,
        t: f64,
        y: &[f64],
    ) -> Result<(), IntegrateError> {
        tracking::check_restart(self.n, self.t_end, self.posneg, t, y)?;
        self.t = t;
        self.w.y.copy_from_slice(y);
        self.start(sys)
    }

    /// The initialisation of `RADCOR` (before label 10).
    fn start(&mut self, sys: &mut impl StiffSystem) -> Result<(), IntegrateError> {
        let t = self.t;
        let p = self.posneg;
        self.needs_restart = false;
        self.has_step = false;
        self.t_old = t;
        self.t_step_end = t;
        self.x_step = t;
        self.seg_steps = 0;
        self.seg_accepted = 0;
        self.finished = (self.t_end - t) * p <= 0.0;
        if !all_finite(&self.w.y) {
            return Err(IntegrateError::NonFinite { time: t });
        }
        let span = (self.t_end - t).abs();
        self.hmaxn = self.opts.max_step.map_or(span, |m| m.min(span));
        // H = 0 (or |H| <= 10 uround) means 1e-6; then |H| <= HMAXN.
        let h0 = self
            .opts
            .initial_step
            .filter(|&h| h > 10.0 * self.opts.uround)
            .unwrap_or(1e-6);
        self.h = h0.min(self.hmaxn) * p;
        self.hold = self.h;
        self.reject = false;
        self.first = true;
        self.last = false;
        if (t + self.h * 1.0001 - self.t_end) * p >= 0.0 {
            self.h = self.t_end - t;
            self.last = true;
        }
        self.hopt = self.h;
        self.faccon = 1.0;
        self.nsing = 0;
        self.entry = Entry::Jacobian;
        self.caljac = false;
        self.update_scal();
        sys.rhs(t, &self.w.y, &mut self.w.fy);
        self.stats.evaluations += 1;
        if !all_finite(&self.w.fy) {
            return Err(IntegrateError::NonFinite { time: t });
        }
        self.reset_events(sys, true);
        Ok(())
    }

    fn reset_events(&mut self, sys: &mut impl StiffSystem, quiet: bool) {
        let (t, p, tol) = (self.t, self.posneg, self.opts.event_tol);
        if self.ev.reset(sys, t, &self.w.y, p, tol, quiet) {
            self.stats.event_evaluations += 1;
        }
    }

    fn update_scal(&mut self) {
        let w = &mut self.w;
        for i in 0..self.n {
            w.scal[i] = w.atol[i] + w.rtol[i] * w.y[i].abs();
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
        (!self.needs_restart).then_some(&self.w.fy[..])
    }

    /// The end of the integration interval (units of t).
    pub fn t_end(&self) -> f64 {
        self.t_end
    }

    /// Whether t_end has been reached.
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// The step size of the next attempt (signed, units of t); after the last step,
    /// Hairer's returned H (HOPT = min(h, h_new) of the last but one step).
    pub fn step_size(&self) -> f64 {
        self.h
    }

    /// Statistics so far (all restarts included).
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// The interval [t_old, t_new] of the last accepted step, on which
    /// [`dense`](Self::dense) is valid; `None` before the first step after a (re)start.
    pub fn dense_interval(&self) -> Option<(f64, f64)> {
        self.has_step.then_some((self.t_old, self.t_step_end))
    }

    /// The collocation polynomial of the last accepted step (`CONTR5`, order 3) at time `t`,
    /// written into `out` (length n). Exact at the step's ends up to rounding; `t` should lie
    /// in [`dense_interval`](Self::dense_interval) (outside it is an extrapolation). Before
    /// the first step it returns the current state. Stays valid after a failed step.
    ///
    /// # Panics
    /// If `out` has the wrong length.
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
        self.contr5(t, out);
    }

    /// `CONTR5`: s = (t − XSOL)/HSOL, u = y_new + s (c1' + (s − c2m1)(c2' + (s − c1m1) c3')).
    fn contr5(&self, t: f64, out: &mut [f64]) {
        let n = self.n;
        let cont = &self.w.cont;
        let s = (t - self.x_step) / self.hold;
        for i in 0..n {
            out[i] = cont[i]
                + s * (cont[i + n] + (s - C2M1) * (cont[i + 2 * n] + (s - C1M1) * cont[i + 3 * n]));
        }
    }

    /// Performs one accepted step (with as many rejected attempts as needed). Never steps
    /// past t_end; does nothing once finished. Does not check events or emit samples (use
    /// [`advance`](Self::advance) for those).
    pub fn step(&mut self, sys: &mut impl StiffSystem) -> Result<(), IntegrateError> {
        if self.needs_restart {
            self.start(sys)?;
        }
        if self.finished {
            return Ok(());
        }
        self.accepted_step(sys)?;
        self.ev.stale = true;
        Ok(())
    }

    /// Integrates to t_end or to the first event, whichever comes first: the rules of
    /// [`Stepper::advance`](super::Stepper::advance) (crossing rules, direction filters,
    /// quiet window after a (re)start, Brent location to 4·eps·max(|t|, 1) + `event_tol`,
    /// samples from the dense output), here on the collocation polynomial.
    pub fn advance(
        &mut self,
        sys: &mut impl StiffSystem,
        samples: &mut dyn SampleTimes,
        on_sample: &mut dyn FnMut(f64, &[f64]),
    ) -> Result<Stop, IntegrateError> {
        tracking::advance(self, sys, samples, on_sample)
    }

    /// Changes the limit on the steps since the last (re)start (`max_steps`): a caller with
    /// a budget for the whole integration gives each phase what is left.
    pub(crate) fn set_max_steps(&mut self, max_steps: u64) {
        self.opts.max_steps = max_steps;
    }

    /// [`advance`](Self::advance), calling `on_step(t_old, t_stop, dense)` after each
    /// accepted step with the span it covers (up to a located event) and its collocation
    /// polynomial `dense(t, out)` there.
    pub(crate) fn advance_observed(
        &mut self,
        sys: &mut impl StiffSystem,
        samples: &mut dyn SampleTimes,
        on_sample: &mut dyn FnMut(f64, &[f64]),
        on_step: tracking::StepObserver<'_>,
    ) -> Result<Stop, IntegrateError> {
        tracking::advance_observed(self, sys, samples, on_sample, Some(on_step))
    }

    /// `RADCOR`'s loop until one step is accepted (labels 10, 20, 30 to the acceptance). On
    /// return the step is committed (y, f(t, y), the dense output) and `self.h`, `self.entry`
    /// say how the next step begins.
    fn accepted_step(&mut self, sys: &mut impl StiffSystem) -> Result<(), IntegrateError> {
        let p = self.posneg;
        let nit = self.opts.nit;
        loop {
            // Label 10: the Jacobian.
            if self.entry == Entry::Jacobian {
                self.stats.jacobians += 1;
                sys.jacobian(self.t, &self.w.y, &self.w.fy);
                self.caljac = true;
                self.entry = Entry::Factor;
            }
            // Label 20: E1 = (u1/h) I − J and E2 = ((α̂ + iβ̂)/h) I − J.
            if self.entry == Entry::Factor {
                self.fac1 = U1 / self.h;
                self.alphn = ALPH / self.h;
                self.betan = BETA / self.h;
                let singular = sys.factor_real(self.fac1).is_err()
                    || sys.factor_complex(self.alphn, self.betan).is_err();
                if singular {
                    self.unexpected_rejection(true)?;
                    continue;
                }
                self.stats.factorizations += 1;
                self.entry = Entry::Step;
            }
            // Label 30: one attempt with the current factors.
            self.seg_steps += 1;
            self.stats.steps += 1;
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
            let xph = self.t + self.h;
            self.starting_values();
            let newt = match self.newton(sys, xph) {
                Newton::Converged(newt) => newt,
                Newton::Failed => {
                    self.unexpected_rejection(false)?;
                    continue;
                }
                Newton::Slow(hhfac) => {
                    self.h *= hhfac;
                    self.reject = true;
                    self.last = false;
                    self.entry = self.redo_entry();
                    continue;
                }
            };
            let err = self.error_estimate(sys);
            // Step-size proposal: fac = min(SAFE, CFAC/(NEWT + 2 NIT)),
            // quot = clamp(err^(1/4)/fac, FACR, FACL), h_new = h/quot.
            let (safe, facl, facr) = (self.opts.safe, self.opts.facl, self.opts.facr);
            let cfac = safe * f64::from(1 + 2 * nit);
            let fac = safe.min(cfac / f64::from(newt + 2 * nit));
            let mut quot = facr.max(facl.min(err.powf(0.25) / fac));
            let mut hnew = self.h / quot;
            let h = self.h;
            if err < 1.0 {
                // Accepted.
                self.first = false;
                self.seg_accepted += 1;
                self.stats.accepted += 1;
                if self.opts.pred {
                    // Gustafsson's predictive controller.
                    if self.seg_accepted > 1 {
                        let facgus = (self.hacc / h) * (err * err / self.erracc).powf(0.25) / safe;
                        let facgus = facr.max(facl.min(facgus));
                        quot = quot.max(facgus);
                        hnew = h / quot;
                    }
                    self.hacc = h;
                    self.erracc = 1.0e-2_f64.max(err);
                }
                self.commit(xph);
                self.caljac = false;
                if !all_finite(&self.w.y) {
                    return Err(IntegrateError::NonFinite { time: xph });
                }
                if self.last {
                    self.t = self.t_end;
                    self.t_step_end = self.t_end;
                    self.h = self.hopt;
                    self.finished = true;
                    return Ok(());
                }
                sys.rhs(self.t, &self.w.y, &mut self.w.fy);
                self.stats.evaluations += 1;
                if !all_finite(&self.w.fy) {
                    return Err(IntegrateError::NonFinite { time: self.t });
                }
                hnew = p * hnew.abs().min(self.hmaxn);
                self.hopt = h.min(hnew);
                if self.reject {
                    hnew = p * hnew.abs().min(h.abs());
                }
                self.reject = false;
                if (self.t + hnew / self.opts.quot1 - self.t_end) * p >= 0.0 {
                    self.h = self.t_end - self.t;
                    self.last = true;
                } else {
                    let qt = hnew / h;
                    if self.theta <= self.opts.thet
                        && qt >= self.opts.quot1
                        && qt <= self.opts.quot2
                    {
                        // Keep h, J and the factors (GOTO 30).
                        self.entry = Entry::Step;
                        return Ok(());
                    }
                    self.h = hnew;
                }
                self.entry = if self.theta <= self.opts.thet {
                    Entry::Factor
                } else {
                    Entry::Jacobian
                };
                return Ok(());
            }
            // Rejected.
            self.reject = true;
            self.last = false;
            if self.first {
                self.h *= 0.1;
            } else {
                self.h = hnew;
            }
            if self.seg_accepted >= 1 {
                self.stats.rejected += 1;
            }
            self.entry = self.redo_entry();
        }
    }

    /// GOTO 20 if the Jacobian is fresh (CALJAC), else GOTO 10.
    fn redo_entry(&self) -> Entry {
        if self.caljac {
            Entry::Factor
        } else {
            Entry::Jacobian
        }
    }

    /// Label 78: Newton failed or a matrix was singular; h is halved. The fifth singular
    /// factorization since the (re)start ends the integration.
    fn unexpected_rejection(&mut self, singular: bool) -> Result<(), IntegrateError> {
        if singular {
            self.nsing += 1;
            if self.nsing >= 5 {
                return Err(IntegrateError::SingularMatrix {
                    time: self.t,
                    step: self.h,
                });
            }
        }
        self.h *= 0.5;
        self.reject = true;
        self.last = false;
        self.entry = self.redo_entry();
        Ok(())
    }

    /// Starting values of the Newton iteration: zero, or the collocation polynomial of the
    /// last step extrapolated to t + c_i h (Z), and W = (T⁻¹ ⊗ I) Z.
    fn starting_values(&mut self) {
        let n = self.n;
        let Work { z, w, cont, .. } = &mut self.w;
        if self.first || self.opts.startn {
            for v in z.iter_mut().chain(w.iter_mut()) {
                v.fill(0.0);
            }
            return;
        }
        let c3q = self.h / self.hold;
        let c1q = C1 * c3q;
        let c2q = C2 * c3q;
        for i in 0..n {
            let ak1 = cont[i + n];
            let ak2 = cont[i + 2 * n];
            let ak3 = cont[i + 3 * n];
            let z1i = c1q * (ak1 + (c1q - C2M1) * (ak2 + (c1q - C1M1) * ak3));
            let z2i = c2q * (ak1 + (c2q - C2M1) * (ak2 + (c2q - C1M1) * ak3));
            let z3i = c3q * (ak1 + (c3q - C2M1) * (ak2 + (c3q - C1M1) * ak3));
            z[0][i] = z1i;
            z[1][i] = z2i;
            z[2][i] = z3i;
            w[0][i] = TI11 * z1i + TI12 * z2i + TI13 * z3i;
            w[1][i] = TI21 * z1i + TI22 * z2i + TI23 * z3i;
            w[2][i] = TI31 * z1i + TI32 * z2i + TI33 * z3i;
        }
    }

    /// The simplified Newton iteration (label 40) with Hairer's convergence control.
    fn newton(&mut self, sys: &mut impl StiffSystem, xph: f64) -> Newton {
        let nit = self.opts.nit;
        let fnewt = self.opts.fnewt;
        let uround = self.opts.uround;
        let mut newt = 0_u32;
        let mut dynold = 0.0;
        let mut thqold = 0.0;
        self.faccon = self.faccon.max(uround).powf(0.8);
        self.theta = self.opts.thet.abs();
        loop {
            if newt >= nit {
                return Newton::Failed;
            }
            let dyno = self.newton_increment(sys, xph);
            newt += 1;
            if !dyno.is_finite() {
                return Newton::Failed;
            }
            if newt > 1 && newt < nit {
                let thq = dyno / dynold;
                self.theta = if newt == 2 {
                    thq
                } else {
                    (thq * thqold).sqrt()
                };
                thqold = thq;
                if self.theta < 0.99 {
                    self.faccon = self.theta / (1.0 - self.theta);
                    let k = (nit - 1 - newt) as i32;
                    let dyth = self.faccon * dyno * self.theta.powi(k) / fnewt;
                    if dyth >= 1.0 {
                        let qnewt = 1.0e-4_f64.max(20.0_f64.min(dyth));
                        let hhfac =
                            0.8 * qnewt.powf(-1.0 / (4.0 + f64::from(nit) - 1.0 - f64::from(newt)));
                        return Newton::Slow(hhfac);
                    }
                } else {
                    return Newton::Failed;
                }
            }
            dynold = dyno.max(uround);
            self.newton_update();
            if self.faccon * dyno <= fnewt {
                return Newton::Converged(newt);
            }
        }
    }

    /// One Newton increment: F(Z) at the stages, transformed by T⁻¹, the right-hand sides
    /// of `SLVRAD` and the two solves; leaves ΔW in `z` and returns ‖ΔW‖ (DYNO).
    fn newton_increment(&mut self, sys: &mut impl StiffSystem, xph: f64) -> f64 {
        let n = self.n;
        let (t, h) = (self.t, self.h);
        let Work {
            y, z, w, scal, tmp, ..
        } = &mut self.w;
        let times = [t + C1 * h, t + C2 * h, xph];
        for (k, &tk) in times.iter().enumerate() {
            for i in 0..n {
                tmp[i] = y[i] + z[k][i];
            }
            sys.rhs(tk, tmp, &mut z[k]);
        }
        self.stats.evaluations += 3;
        let [z1, z2, z3] = z;
        let [f1, f2, f3] = w;
        let (fac1, alphn, betan) = (self.fac1, self.alphn, self.betan);
        for i in 0..n {
            let (a1, a2, a3) = (z1[i], z2[i], z3[i]);
            z1[i] = TI11 * a1 + TI12 * a2 + TI13 * a3;
            z2[i] = TI21 * a1 + TI22 * a2 + TI23 * a3;
            z3[i] = TI31 * a1 + TI32 * a2 + TI33 * a3;
            // SLVRAD, IJOB = 1.
            let s2 = -f2[i];
            let s3 = -f3[i];
            z1[i] -= f1[i] * fac1;
            z2[i] = z2[i] + s2 * alphn - s3 * betan;
            z3[i] = z3[i] + s3 * alphn + s2 * betan;
        }
        sys.solve_real(z1);
        sys.solve_complex(z2, z3);
        self.stats.linear_solves += 1;
        let mut dyno = 0.0;
        for i in 0..n {
            let denom = scal[i];
            let (q1, q2, q3) = (z1[i] / denom, z2[i] / denom, z3[i] / denom);
            dyno = dyno + q1 * q1 + q2 * q2 + q3 * q3;
        }
        (dyno / (3 * n) as f64).sqrt()
    }

    /// W += ΔW, Z = (T ⊗ I) W.
    fn newton_update(&mut self) {
        let Work { z, w, .. } = &mut self.w;
        let [z1, z2, z3] = z;
        let [f1, f2, f3] = w;
        for i in 0..self.n {
            let f1i = f1[i] + z1[i];
            let f2i = f2[i] + z2[i];
            let f3i = f3[i] + z3[i];
            f1[i] = f1i;
            f2[i] = f2i;
            f3[i] = f3i;
            z1[i] = T11 * f1i + T12 * f2i + T13 * f3i;
            z2[i] = T21 * f1i + T22 * f2i + T23 * f3i;
            z3[i] = T31 * f1i + f2i;
        }
    }

    /// `ESTRAD` (IJOB = 1): err = ‖E1⁻¹ (f(t, y) + (DD1 Z1 + DD2 Z2 + DD3 Z3)/h)‖, filtered
    /// once more through f on the first step and after a rejection if err ≥ 1.
    fn error_estimate(&mut self, sys: &mut impl StiffSystem) -> f64 {
        let n = self.n;
        let h = self.h;
        let (hee1, hee2, hee3) = (DD1 / h, DD2 / h, DD3 / h);
        let Work {
            y,
            fy,
            z,
            w,
            scal,
            tmp,
            ..
        } = &mut self.w;
        let [f1, f2, _] = w;
        for i in 0..n {
            f2[i] = hee1 * z[0][i] + hee2 * z[1][i] + hee3 * z[2][i];
            tmp[i] = f2[i] + fy[i];
        }
        sys.solve_real(tmp);
        let norm = |v: &[f64]| {
            let mut err = 0.0;
            for i in 0..n {
                let q = v[i] / scal[i];
                err += q * q;
            }
            (err / n as f64).sqrt().max(1.0e-10)
        };
        let mut err = norm(tmp);
        if err < 1.0 {
            return err;
        }
        if self.first || self.reject {
            for i in 0..n {
                tmp[i] += y[i];
            }
            sys.rhs(self.t, tmp, f1);
            self.stats.evaluations += 1;
            for i in 0..n {
                tmp[i] = f1[i] + f2[i];
            }
            sys.solve_real(tmp);
            err = norm(tmp);
        }
        err
    }

    /// Accepts the step to `xph`: y += Z3, the dense-output coefficients, the scale.
    fn commit(&mut self, xph: f64) {
        let n = self.n;
        self.t_old = self.t;
        self.hold = self.h;
        self.t = xph;
        self.t_step_end = xph;
        self.x_step = xph;
        self.has_step = true;
        let Work { y, z, cont, .. } = &mut self.w;
        for i in 0..n {
            y[i] += z[2][i];
            let z2i = z[1][i];
            let z1i = z[0][i];
            cont[i + n] = (z2i - z[2][i]) / C2M1;
            let ak = (z1i - z2i) / C1MC2;
            let acont3 = z1i / C1;
            let acont3 = (ak - acont3) / C2;
            cont[i + 2 * n] = (ak - cont[i + n]) / C1M1;
            cont[i + 3 * n] = cont[i + 2 * n] - acont3;
            cont[i] = y[i];
        }
        self.update_scal();
    }
}

impl<S: StiffSystem> DenseStep<S> for Radau5Stepper {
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
        self.start(sys)
    }
    fn accept_one(&mut self, sys: &mut S) -> Result<(), IntegrateError> {
        self.accepted_step(sys)
    }
    fn complete_dense(&mut self, _sys: &mut S) {}
    fn dense_at(&self, t: f64, out: &mut [f64]) {
        self.contr5(t, out);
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

/// `radau5.f` with IOUT = 0: integrates from (t0, y0) to t_end and returns y(t_end) and the
/// statistics. No events or samples (use [`Radau5Stepper::advance`]); the step sequence and
/// the counts are those of the Fortran code.
pub fn solve_radau5(
    options: Radau5Options,
    sys: &mut impl StiffSystem,
    t0: f64,
    y0: &[f64],
    t_end: f64,
) -> Result<(Vec<f64>, Stats), IntegrateError> {
    let mut s = Radau5Stepper::new(options, sys, t0, y0, t_end)?;
    while !s.finished {
        s.accepted_step(sys)?;
    }
    Ok((s.w.y.clone(), s.stats))
}

/// Test-only: `steps` steps of fixed size h with the Newton iteration run to convergence
/// (‖ΔW‖ ≤ 1e-10 in the scale of rtol = atol = 1e-6, i.e. about 1e-15 absolute) and a new
/// Jacobian and factorization each step; `on_step` sees the stepper after each step (its
/// dense output is that step's). For the order tests.
#[cfg(test)]
pub(crate) fn fixed_steps<S: StiffSystem>(
    sys: &mut S,
    t0: f64,
    y0: &[f64],
    h: f64,
    steps: usize,
    mut on_step: impl FnMut(&Radau5Stepper),
) -> Radau5Stepper {
    let opts = Radau5Options {
        initial_step: Some(h.abs()),
        ..Radau5Options::new(1e-6, 1e-6)
    };
    let t_end = t0 + h * (steps as f64 + 1.0);
    let mut s = Radau5Stepper::new(opts, sys, t0, y0, t_end).expect("valid fixed-step setup");
    s.h = h;
    for _ in 0..steps {
        sys.jacobian(s.t, &s.w.y, &s.w.fy);
        s.fac1 = U1 / h;
        s.alphn = ALPH / h;
        s.betan = BETA / h;
        sys.factor_real(s.fac1).expect("regular E1");
        sys.factor_complex(s.alphn, s.betan).expect("regular E2");
        s.starting_values();
        let xph = s.t + h;
        let mut converged = false;
        for _ in 0..50 {
            let dyno = s.newton_increment(sys, xph);
            s.newton_update();
            if dyno <= 1e-10 {
                converged = true;
                break;
            }
        }
        assert!(
            converged,
            "fixed step: Newton did not converge at t = {}",
            s.t
        );
        s.commit(xph);
        s.first = false;
        sys.rhs(s.t, &s.w.y, &mut s.w.fy);
        on_step(&s);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Radau IIA (s = 3) coefficient matrix A (HW Table IV.5.6).
    fn radau_a() -> [[f64; 3]; 3] {
        let s6 = 6f64.sqrt();
        [
            [
                (88.0 - 7.0 * s6) / 360.0,
                (296.0 - 169.0 * s6) / 1800.0,
                (-2.0 + 3.0 * s6) / 225.0,
            ],
            [
                (296.0 + 169.0 * s6) / 1800.0,
                (88.0 + 7.0 * s6) / 360.0,
                (-2.0 - 3.0 * s6) / 225.0,
            ],
            [(16.0 - s6) / 36.0, (16.0 + s6) / 36.0, 1.0 / 9.0],
        ]
    }

    fn mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
        let mut c = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    c[i][j] += a[i][k] * b[k][j];
                }
            }
        }
        c
    }

    const T: [[f64; 3]; 3] = [[T11, T12, T13], [T21, T22, T23], [T31, 1.0, 0.0]];
    const TI: [[f64; 3]; 3] = [[TI11, TI12, TI13], [TI21, TI22, TI23], [TI31, TI32, TI33]];

    #[test]
    fn constants_are_radau5s_expressions() {
        assert_eq!(SQ6.to_bits(), 6f64.sqrt().to_bits());
        let (c81, c9) = (81f64.powf(1.0 / 3.0), 9f64.powf(1.0 / 3.0));
        let u1 = (6.0 + c81 - c9) / 30.0;
        let alph = (12.0 - c81 + c9) / 60.0;
        let beta = (c81 + c9) * 3f64.sqrt() / 60.0;
        let cno = alph * alph + beta * beta;
        for (ours, formula) in [(U1, 1.0 / u1), (ALPH, alph / cno), (BETA, beta / cno)] {
            assert!(
                (ours - formula).abs() <= 2.0 * f64::EPSILON * ours,
                "{ours} vs {formula}"
            );
        }
        // c1, c2 are the roots of the Radau polynomial 10c² − 8c + 1 (c3 = 1).
        for c in [C1, C2] {
            assert!((10.0 * c * c - 8.0 * c + 1.0).abs() <= 8.0 * f64::EPSILON);
        }
    }

    #[test]
    fn transformation_diagonalizes_the_inverse_of_a() {
        let a = radau_a();
        // T⁻¹ T = I to the 20 printed digits.
        let id = mul(&TI, &T);
        for i in 0..3 {
            for j in 0..3 {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!(
                    (id[i][j] - e).abs() <= 1e-14,
                    "TI·T[{i}][{j}] = {}",
                    id[i][j]
                );
            }
        }
        // T⁻¹ A⁻¹ T = Λ ⇔ T Λ = A⁻¹ T ⇔ A T Λ = T.
        let lambda = [[U1, 0.0, 0.0], [0.0, ALPH, -BETA], [0.0, BETA, ALPH]];
        let atl = mul(&mul(&a, &T), &lambda);
        for i in 0..3 {
            for j in 0..3 {
                assert!(
                    (atl[i][j] - T[i][j]).abs() <= 1e-14,
                    "A·T·Λ[{i}][{j}] = {} vs T = {}",
                    atl[i][j],
                    T[i][j]
                );
            }
        }
    }

    #[test]
    fn error_estimate_vanishes_on_cubics() {
        // The embedded formula of ESTRAD has order 3 (HW Eq. IV.8.19): the estimate
        // f(t0) + (DD1 Z1 + DD2 Z2 + DD3 Z3)/h vanishes for y = t (Z_i = c_i h, f = 1) and
        // for y = t^k, k = 2, 3, from t0 = 0 (Z_i = (c_i h)^k, f(t0) = 0), not for k = 4.
        let moment = |k: i32| DD1 * C1.powi(k) + DD2 * C2.powi(k) + DD3;
        assert!((1.0 + moment(1)).abs() <= 8.0 * f64::EPSILON);
        for k in [2, 3] {
            assert!(
                moment(k).abs() <= 16.0 * f64::EPSILON,
                "k = {k}: {}",
                moment(k)
            );
        }
        assert!((moment(4) + 0.1).abs() <= 16.0 * f64::EPSILON);
    }

    use crate::integrate::samples::{FallingBody, Harmonic, Kepler, ProtheroRobinson, VanDerPol};
    use crate::integrate::{
        DenseJacobian, Direction, NoSamples, OdeSystem, Options, SampleClock, SingularMatrix,
        Stepper,
    };
    use nalgebra::DMatrix;

    /// `[1.23e-4, ...]`, for the eprintln of the order tests.
    fn sci(v: &[f64]) -> String {
        let items: Vec<String> = v.iter().map(|x| format!("{x:.2e}")).collect();
        format!("[{}]", items.join(", "))
    }

    /// Observed orders log2(e_k / e_{k+1}) of errors for halved steps.
    fn orders(errors: &[f64]) -> Vec<f64> {
        errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
    }

    /// Global error at T and the largest dense-output error at the step midpoints, for
    /// `steps` fixed steps of RADAU5 on Kepler (e = 0.5, FD Jacobian).
    fn kepler_errors(steps: usize) -> (f64, f64) {
        let kepler = Kepler { eccentricity: 0.5 };
        let mut sys = DenseJacobian::finite_differences(kepler);
        let t_end = 2.0;
        let h = t_end / steps as f64;
        let mut dense_err = 0.0_f64;
        let mut mid = [0.0; 4];
        let s = fixed_steps(&mut sys, 0.0, &kepler.initial(), h, steps, |s| {
            let (a, b) = s.dense_interval().unwrap();
            let tm = 0.5 * (a + b);
            s.dense(tm, &mut mid);
            let exact = kepler.exact(tm);
            for i in 0..4 {
                dense_err = dense_err.max((mid[i] - exact[i]).abs());
            }
        });
        let exact = kepler.exact(s.time());
        let err = (0..4)
            .map(|i| (s.state()[i] - exact[i]).abs())
            .fold(0.0, f64::max);
        (err, dense_err)
    }

    #[test]
    fn order_five_on_a_nonstiff_problem_and_dense_order_three() {
        let (global, dense): (Vec<f64>, Vec<f64>) =
            [16, 32, 64, 128].iter().map(|&n| kepler_errors(n)).unzip();
        let p = orders(&global);
        let pd = orders(&dense);
        eprintln!("Kepler: global errors {}, orders {p:.2?}", sci(&global));
        eprintln!("Kepler: dense errors {}, orders {pd:.2?}", sci(&dense));
        // Order 5: the observed order tends to 5 as h → 0.
        assert!(p.iter().skip(1).all(|&q| (4.7..5.5).contains(&q)), "{p:?}");
        // The collocation polynomial (degree 3, stage order 3): error O(h^4) at the
        // midpoints, dense-output order 3.
        assert!(pd.iter().skip(1).all(|&q| q >= 3.7), "{pd:?}");
    }

    /// Global error at T = 1 of `steps` fixed steps on Prothero–Robinson.
    fn prothero_robinson_error(lambda: f64, steps: usize) -> f64 {
        let pr = ProtheroRobinson { lambda };
        let mut sys =
            DenseJacobian::analytic(pr, |s: &mut ProtheroRobinson, _t, _y, jac| s.jacobian(jac));
        let h = 1.0 / steps as f64;
        let s = fixed_steps(&mut sys, 0.0, &[0.0], h, steps, |_| {});
        (s.state()[0] - ProtheroRobinson::exact(s.time())).abs()
    }

    #[test]
    fn order_reduction_to_stage_order_on_prothero_robinson() {
        let steps = [4, 8, 16, 32];
        let stiff: Vec<f64> = steps
            .iter()
            .map(|&n| prothero_robinson_error(-1e6, n))
            .collect();
        let mild: Vec<f64> = steps
            .iter()
            .map(|&n| prothero_robinson_error(-1.0, n))
            .collect();
        let (ps, pm) = (orders(&stiff), orders(&mild));
        eprintln!(
            "Prothero-Robinson lambda = -1e6: errors {}, orders {ps:.2?}",
            sci(&stiff)
        );
        eprintln!(
            "Prothero-Robinson lambda = -1: errors {}, orders {pm:.2?}",
            sci(&mild)
        );
        // Non-stiff (hλ small): the classical order 5.
        assert!(
            pm.iter().skip(1).all(|&q| (4.6..5.6).contains(&q)),
            "{pm:?}"
        );
        // Stiff (|hλ| ≥ 1e4): no order 5, but at least the stage order 3 (HW Sect. IV.15).
        assert!(ps.iter().all(|&q| (2.8..4.6).contains(&q)), "{ps:?}");
    }

    fn falling_body() -> FallingBody {
        FallingBody {
            gravity: 9.81,
            restitution: 0.9,
        }
    }

    #[test]
    fn bounces_match_dop853_and_the_exact_times() {
        let t_end = 3.0;
        // DOP853, as in the module example.
        let mut ball = falling_body();
        let mut dop = Stepper::new(
            Options::dop853(1e-10, 1e-10),
            &mut ball,
            0.0,
            &[1.0, 0.0],
            t_end,
        )
        .unwrap();
        let mut dop_bounces = Vec::new();
        let mut dop_samples = Vec::new();
        let mut clock = SampleClock::new(0.0, 0.01, t_end).unwrap();
        loop {
            match dop
                .advance(&mut ball, &mut clock, &mut |t, y| {
                    dop_samples.push((t, y[0]))
                })
                .unwrap()
            {
                crate::integrate::Stop::Finished => break,
                crate::integrate::Stop::Event { time, .. } => {
                    dop_bounces.push(time);
                    let mut y = dop.state().to_vec();
                    ball.bounce(&mut y);
                    dop.restart(&mut ball, time, &y).unwrap();
                }
            }
        }
        // RADAU5 on the same problem.
        let mut sys = DenseJacobian::finite_differences(falling_body());
        let mut radau = Radau5Stepper::new(
            Radau5Options::new(1e-10, 1e-10),
            &mut sys,
            0.0,
            &[1.0, 0.0],
            t_end,
        )
        .unwrap();
        let mut bounces = Vec::new();
        let mut samples = Vec::new();
        let mut clock = SampleClock::new(0.0, 0.01, t_end).unwrap();
        // Exact flight: state at the last bounce.
        let mut flight = (0.0, [1.0, 0.0]);
        let mut worst_sample = 0.0_f64;
        loop {
            let stop = radau
                .advance(&mut sys, &mut clock, &mut |t, y| {
                    samples.push((t, y[0]));
                })
                .unwrap();
            match stop {
                Stop::Finished => break,
                Stop::Event {
                    index,
                    time,
                    direction,
                } => {
                    assert_eq!((index, direction), (0, Direction::Falling));
                    let exact = sys.system.impact_time(flight.0, flight.1[0], flight.1[1]);
                    assert!(
                        (time - exact).abs() <= 1e-12,
                        "bounce at {time}, exact {exact}"
                    );
                    bounces.push(time);
                    let mut y = radau.state().to_vec();
                    sys.system.bounce(&mut y);
                    let v_exact = -sys.system.exact(flight.0, &flight.1, exact)[1] * 0.9;
                    assert!((y[1] - v_exact).abs() <= 1e-10);
                    flight = (time, [y[0], y[1]]);
                    radau.restart(&mut sys, time, &y).unwrap();
                }
            }
        }
        assert_eq!(bounces.len(), 4);
        assert_eq!(bounces.len(), dop_bounces.len());
        for (a, b) in bounces.iter().zip(&dop_bounces) {
            assert!((a - b).abs() <= 1e-12, "RADAU5 {a} vs DOP853 {b}");
        }
        assert_eq!(samples.len(), 301);
        assert_eq!(samples.len(), dop_samples.len());
        for ((t, h), (td, hd)) in samples.iter().zip(&dop_samples) {
            assert_eq!(t.to_bits(), td.to_bits());
            worst_sample = worst_sample.max((h - hd).abs());
        }
        assert!(worst_sample <= 1e-10, "samples differ by {worst_sample:e}");
        let st = radau.stats();
        assert!(st.jacobians >= 5 && st.factorizations >= 5, "{st:?}");
        assert!(st.event_evaluations > 0);
    }

    #[test]
    fn events_with_direction_filter_and_a_restart_of_a_stiff_run() {
        // x = sin t: rising zeros at 2π, 4π only.
        let mut sys = DenseJacobian::finite_differences(Harmonic {
            omega: 1.0,
            direction: Direction::Rising,
        });
        let t_end = 13.0;
        let mut s = Radau5Stepper::new(
            Radau5Options::new(1e-9, 1e-9),
            &mut sys,
            0.0,
            &[0.0, 1.0],
            t_end,
        )
        .unwrap();
        let mut times = Vec::new();
        while let Stop::Event {
            time, direction, ..
        } = s.advance(&mut sys, &mut NoSamples, &mut |_, _| {}).unwrap()
        {
            assert_eq!(direction, Direction::Rising);
            times.push(time);
            let y = s.state().to_vec();
            s.restart(&mut sys, time, &y).unwrap();
        }
        assert_eq!(times.len(), 2);
        for (k, t) in times.iter().enumerate() {
            let exact = 2.0 * std::f64::consts::PI * (k + 1) as f64;
            assert!((t - exact).abs() <= 1e-7, "{t} vs {exact}");
        }
        assert!((s.state()[0] - t_end.sin()).abs() <= 1e-7);
        assert_eq!(s.time().to_bits(), t_end.to_bits());
    }

    #[test]
    fn restart_mid_run_keeps_the_solution() {
        // Van der Pol: stop at t = 1 (a step of `advance` with a sample clock ending there),
        // restart from the same state, go on to 2; compare with a straight run.
        let vdp = VanDerPol { epsilon: 1e-6 };
        let jac = |s: &mut VanDerPol, _t: f64, y: &[f64], j: &mut DMatrix<f64>| s.jacobian(y, j);
        let opts = Radau5Options::new(1e-8, 1e-8);
        let mut sys = DenseJacobian::analytic(vdp, jac);
        let (straight, _) = solve_radau5(opts.clone(), &mut sys, 0.0, &VanDerPol::Y0, 2.0).unwrap();
        let mut first =
            Radau5Stepper::new(opts.clone(), &mut sys, 0.0, &VanDerPol::Y0, 1.0).unwrap();
        first
            .advance(&mut sys, &mut NoSamples, &mut |_, _| {})
            .unwrap();
        let mid = first.state().to_vec();
        let mut second = Radau5Stepper::new(opts, &mut sys, 0.0, &VanDerPol::Y0, 2.0).unwrap();
        second.restart(&mut sys, 1.0, &mid).unwrap();
        second
            .advance(&mut sys, &mut NoSamples, &mut |_, _| {})
            .unwrap();
        for i in 0..2 {
            assert!(
                (second.state()[i] - straight[i]).abs() <= 1e-5 * straight[i].abs(),
                "{:?} vs {straight:?}",
                second.state()
            );
        }
        // Statistics accumulate over the restart: f(t0, y0) twice.
        assert!(second.stats().evaluations > 2);
    }

    #[test]
    fn dense_output_is_exact_at_the_step_ends_and_backward_integration_works() {
        // Backward from t = 2 to 0, with λ = +50 (stiff and stable in that direction).
        let pr = ProtheroRobinson { lambda: 50.0 };
        let mut sys =
            DenseJacobian::analytic(pr, |s: &mut ProtheroRobinson, _t, _y, jac| s.jacobian(jac));
        let y0 = [ProtheroRobinson::exact(2.0)];
        let mut s =
            Radau5Stepper::new(Radau5Options::new(1e-9, 1e-9), &mut sys, 2.0, &y0, 0.0).unwrap();
        let mut out = [0.0];
        s.dense(2.0, &mut out);
        assert_eq!(
            out[0].to_bits(),
            y0[0].to_bits(),
            "before the first step: the state"
        );
        let mut y_prev = y0[0];
        while !s.is_finished() {
            s.step(&mut sys).unwrap();
            let (a, b) = s.dense_interval().unwrap();
            assert!(b < a, "backward steps");
            s.dense(a, &mut out);
            assert!(
                (out[0] - y_prev).abs() <= 1e-14,
                "dense at t_old: {} vs {y_prev}",
                out[0]
            );
            s.dense(b, &mut out);
            assert!((out[0] - s.state()[0]).abs() <= 1e-14);
            y_prev = s.state()[0];
        }
        assert_eq!(s.time().to_bits(), 0f64.to_bits());
        assert!(s.state()[0].abs() <= 1e-8, "y(0) = {}", s.state()[0]);
        assert!(s.step_size() < 0.0);
    }

    /// A system whose Newton matrices are always singular.
    struct AlwaysSingular;
    impl OdeSystem for AlwaysSingular {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) {
            f[0] = -y[0];
        }
    }
    impl StiffSystem for AlwaysSingular {
        fn jacobian(&mut self, _t: f64, _y: &[f64], _fy: &[f64]) {}
        fn factor_real(&mut self, _fac: f64) -> Result<(), SingularMatrix> {
            Err(SingularMatrix)
        }
        fn factor_complex(&mut self, _a: f64, _b: f64) -> Result<(), SingularMatrix> {
            Err(SingularMatrix)
        }
        fn solve_real(&mut self, _b: &mut [f64]) {
            unreachable!("no solve without a factorization")
        }
        fn solve_complex(&mut self, _re: &mut [f64], _im: &mut [f64]) {
            unreachable!("no solve without a factorization")
        }
    }

    #[test]
    fn errors_singular_too_many_steps_invalid_options() {
        // Singular five times: h halved four times, then IDID = -4.
        let mut sys = AlwaysSingular;
        let mut s =
            Radau5Stepper::new(Radau5Options::new(1e-6, 1e-6), &mut sys, 0.0, &[1.0], 1.0).unwrap();
        let e = s.step(&mut sys).unwrap_err();
        match e {
            IntegrateError::SingularMatrix { time, step } => {
                assert_eq!(time.to_bits(), 0f64.to_bits());
                assert!((step - 1e-6 / 16.0).abs() <= 1e-20, "{step}");
            }
            other => panic!("{other:?}"),
        }
        assert!(e.to_string().contains("singular"));
        let st = s.stats();
        assert_eq!((st.steps, st.factorizations, st.jacobians), (0, 0, 1));

        // max_steps: radau5.f fails on step NMAX + 1.
        let vdp = VanDerPol { epsilon: 1e-6 };
        let mut sys = DenseJacobian::finite_differences(vdp);
        let opts = Radau5Options {
            max_steps: 10,
            ..Radau5Options::new(1e-6, 1e-6)
        };
        let e = solve_radau5(opts, &mut sys, 0.0, &VanDerPol::Y0, 2.0).unwrap_err();
        assert!(
            matches!(e, IntegrateError::TooManySteps { max_steps: 10, .. }),
            "{e:?}"
        );

        // Invalid options and arguments.
        let bad = [
            Radau5Options::new(1e-16, 1e-6),
            Radau5Options::new(1e-6, 0.0),
            Radau5Options {
                keep_step_below: 1.1,
                ..Radau5Options::default()
            },
            Radau5Options {
                safety: 1.0,
                ..Radau5Options::default()
            },
            Radau5Options {
                jacobian_reuse: 1.0,
                ..Radau5Options::default()
            },
            Radau5Options {
                max_newton_iterations: 0,
                ..Radau5Options::default()
            },
            Radau5Options {
                fac_max: 0.5,
                ..Radau5Options::default()
            },
            Radau5Options {
                newton_tol: Some(1e-30),
                ..Radau5Options::default()
            },
        ];
        for o in bad {
            let e = Radau5Stepper::new(o.clone(), &mut sys, 0.0, &VanDerPol::Y0, 1.0).unwrap_err();
            assert!(
                matches!(e, IntegrateError::InvalidOptions { .. }),
                "{o:?}: {e:?}"
            );
        }
        let e =
            Radau5Stepper::new(Radau5Options::default(), &mut sys, 0.0, &[1.0], 1.0).unwrap_err();
        assert!(matches!(e, IntegrateError::DimensionMismatch { .. }));
    }

    #[test]
    fn tolerance_transformation_and_defaults_are_hairers() {
        let r = Radau5Options::new(1e-6, 1e-9).resolve(2).unwrap();
        let rtol = 0.1 * 1e-6_f64.powf(2.0 / 3.0);
        assert_eq!(r.rtol[0].to_bits(), rtol.to_bits());
        assert_eq!(r.atol[1].to_bits(), (rtol * (1e-9 / 1e-6)).to_bits());
        let fnewt = (10.0 * 1e-16 / rtol).max(0.03_f64.min(rtol.powf(0.5)));
        assert_eq!(r.fnewt.to_bits(), fnewt.to_bits());
        assert_eq!(
            (r.nit, r.facl, r.facr, r.quot1, r.quot2),
            (7, 5.0, 0.125, 1.0, 1.2)
        );
        assert_eq!((r.thet, r.safe, r.uround), (0.001, 0.9, 1e-16));
        assert!(r.pred && !r.startn);
    }
}
