//! Integrator options (Hairer's WORK/IWORK parameters) and statistics.

use super::IntegrateError;

/// The explicit Runge–Kutta pair.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Dormand–Prince 5(4), 7 stages (FSAL), dense output of order 4 (Hairer's `dopri5.f`).
    #[default]
    Dopri5,
    /// Dormand–Prince 8(5,3), 12 stages + 1 (FSAL), dense output of order 7 with 3 more
    /// stages (Hairer's `dop853.f`).
    Dop853,
}

impl Method {
    /// Order of the propagated solution (5 or 8).
    pub fn order(self) -> u32 {
        match self {
            Method::Dopri5 => 5,
            Method::Dop853 => 8,
        }
    }

    /// Order of the dense output (4 or 7).
    pub fn dense_order(self) -> u32 {
        match self {
            Method::Dopri5 => 4,
            Method::Dop853 => 7,
        }
    }

    /// Hairer's default β of the stabilized (PI, Lund) step-size control: 0.04 resp. 0.
    pub fn default_beta(self) -> f64 {
        match self {
            Method::Dopri5 => 0.04,
            Method::Dop853 => 0.0,
        }
    }

    /// Hairer's default lower bound fac1 of h_new/h: 0.2 resp. 0.333.
    pub fn default_fac1(self) -> f64 {
        match self {
            Method::Dopri5 => 0.2,
            Method::Dop853 => 0.333,
        }
    }

    /// Hairer's default upper bound fac2 of h_new/h: 10 resp. 6.
    pub fn default_fac2(self) -> f64 {
        match self {
            Method::Dopri5 => 10.0,
            Method::Dop853 => 6.0,
        }
    }
}

/// Options of an integration. Public fields; [`Default`] gives Hairer's defaults.
///
/// Validated once by [`Stepper::new`](super::Stepper::new) (invalid values give
/// [`IntegrateError::InvalidOptions`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The Runge–Kutta pair. Default: [`Method::Dopri5`].
    pub method: Method,
    /// Relative tolerance (scalar, > 0). Default 1e-6 (Hairer's codes have no default).
    pub rtol: f64,
    /// Absolute tolerance (scalar, > 0, units of y). Default 1e-6.
    pub atol: f64,
    /// Per-component relative tolerances (Hairer's ITOL = 1); overrides `rtol` if `Some`.
    pub rtol_vec: Option<Vec<f64>>,
    /// Per-component absolute tolerances (Hairer's ITOL = 1); overrides `atol` if `Some`.
    pub atol_vec: Option<Vec<f64>>,
    /// First step size |h0| (units of t); `None`: Hairer's automatic `HINIT` (WORK(7) = 0).
    pub initial_step: Option<f64>,
    /// Maximal step size (units of t); `None`: the span |t_end − t| (WORK(6) = 0).
    pub max_step: Option<f64>,
    /// Maximal number of steps, accepted and rejected, per (re)start (IWORK(1)).
    /// Default 100 000.
    pub max_steps: u64,
    /// Rounding unit (WORK(1)), used in the step-size-too-small test. Default 2.3e-16.
    pub uround: f64,
    /// Safety factor `safe` of the step-size prediction (WORK(2)). Default 0.9.
    pub safety: f64,
    /// Lower bound fac1 of h_new/h (WORK(3)); `None`: [`Method::default_fac1`].
    pub fac1: Option<f64>,
    /// Upper bound fac2 of h_new/h (WORK(4)); `None`: [`Method::default_fac2`].
    pub fac2: Option<f64>,
    /// β of the stabilized step-size control (WORK(5)); `None`: [`Method::default_beta`].
    pub beta: Option<f64>,
    /// Absolute time tolerance of event location (units of t): the located time is within
    /// 4·eps·max(|t|, 1) + `event_tol` of the root of the dense output. Default 1e-14.
    pub event_tol: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            method: Method::Dopri5,
            rtol: 1e-6,
            atol: 1e-6,
            rtol_vec: None,
            atol_vec: None,
            initial_step: None,
            max_step: None,
            max_steps: 100_000,
            uround: 2.3e-16,
            safety: 0.9,
            fac1: None,
            fac2: None,
            beta: None,
            event_tol: 1e-14,
        }
    }
}

impl Options {
    /// DOPRI5 with the given scalar tolerances and Hairer's defaults otherwise.
    pub fn dopri5(rtol: f64, atol: f64) -> Self {
        Options {
            method: Method::Dopri5,
            rtol,
            atol,
            ..Options::default()
        }
    }

    /// DOP853 with the given scalar tolerances and Hairer's defaults otherwise.
    pub fn dop853(rtol: f64, atol: f64) -> Self {
        Options {
            method: Method::Dop853,
            rtol,
            atol,
            ..Options::default()
        }
    }

    /// Checks every option against Hairer's admissible ranges and resolves the defaults.
    pub(crate) fn resolve(&self, n: usize) -> Result<Resolved, IntegrateError> {
        fn positive(name: &str, v: f64) -> Result<f64, IntegrateError> {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(IntegrateError::invalid(format!(
                    "{name} must be finite and > 0, got {v}"
                )))
            }
        }
        fn per_component(
            name: &'static str,
            scalar: f64,
            vec: &Option<Vec<f64>>,
            n: usize,
        ) -> Result<Vec<f64>, IntegrateError> {
            match vec {
                None => Ok(vec![positive(name, scalar)?; n]),
                Some(v) => {
                    if v.len() != n {
                        return Err(IntegrateError::DimensionMismatch {
                            what: name,
                            expected: n,
                            found: v.len(),
                        });
                    }
                    v.iter().map(|&x| positive(name, x)).collect()
                }
            }
        }
        let method = self.method;
        let rtol = per_component("rtol", self.rtol, &self.rtol_vec, n)?;
        let atol = per_component("atol", self.atol, &self.atol_vec, n)?;
        if !(self.uround > 1e-35 && self.uround < 1.0) {
            return Err(IntegrateError::invalid(format!(
                "uround must lie in (1e-35, 1), got {}",
                self.uround
            )));
        }
        if !(self.safety > 1e-4 && self.safety < 1.0) {
            return Err(IntegrateError::invalid(format!(
                "safety must lie in (1e-4, 1), got {}",
                self.safety
            )));
        }
        let fac1 = positive("fac1", self.fac1.unwrap_or(method.default_fac1()))?;
        let fac2 = positive("fac2", self.fac2.unwrap_or(method.default_fac2()))?;
        if fac1 > 1.0 || fac2 < 1.0 {
            return Err(IntegrateError::invalid(format!(
                "need fac1 <= 1 <= fac2, got fac1 = {fac1}, fac2 = {fac2}"
            )));
        }
        // Hairer: a negative WORK(5) gives beta = 0; beta > 0.2 is "curious input".
        let beta = self.beta.unwrap_or(method.default_beta());
        if beta.is_nan() || beta > 0.2 {
            return Err(IntegrateError::invalid(format!(
                "beta must be <= 0.2, got {beta}"
            )));
        }
        let beta = beta.max(0.0);
        if self.max_steps == 0 {
            return Err(IntegrateError::invalid("max_steps must be >= 1"));
        }
        let initial_step = self
            .initial_step
            .map(|h| positive("initial_step", h.abs()))
            .transpose()?;
        let max_step = self.max_step.map(|h| positive("max_step", h)).transpose()?;
        if !(self.event_tol.is_finite() && self.event_tol >= 0.0) {
            return Err(IntegrateError::invalid(format!(
                "event_tol must be finite and >= 0, got {}",
                self.event_tol
            )));
        }
        Ok(Resolved {
            method,
            rtol,
            atol,
            initial_step,
            max_step,
            max_steps: self.max_steps,
            uround: self.uround,
            safe: self.safety,
            fac1,
            fac2,
            beta,
            event_tol: self.event_tol,
        })
    }
}

/// Validated options with the method's defaults filled in.
#[derive(Debug, Clone)]
pub(crate) struct Resolved {
    pub method: Method,
    pub rtol: Vec<f64>,
    pub atol: Vec<f64>,
    pub initial_step: Option<f64>,
    pub max_step: Option<f64>,
    pub max_steps: u64,
    pub uround: f64,
    pub safe: f64,
    pub fac1: f64,
    pub fac2: f64,
    pub beta: f64,
    pub event_tol: f64,
}

/// Counters, accumulated over the life of a [`Stepper`](super::Stepper) or a
/// [`Radau5Stepper`](super::Radau5Stepper) (restarts included).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Stats {
    /// Accepted steps (Hairer's NACCPT).
    pub accepted: u64,
    /// Rejected steps (Hairer's NREJCT): as in the codes, rejections before the first
    /// accepted step of a (re)start are not counted here (but are in `steps`).
    pub rejected: u64,
    /// Evaluations of f, counted as Hairer's NFCN: f(t0, y0) and `HINIT`'s Euler step at
    /// each (re)start, 6 (DOPRI5) or 11 + 1 (DOP853) per step, and for DOP853 the 3 extra
    /// stages of each step whose dense output was needed. Only real calls are counted (with
    /// a given `initial_step` Hairer's codes count 2 at the start, we count 1). RADAU5: as
    /// `radau5.f`'s NFCN (see [`radau5`](super::radau5); evaluations for a finite-difference
    /// Jacobian are not counted).
    pub evaluations: u64,
    /// All computed steps, accepted and rejected (Hairer's NSTEP; for RADAU5 also the
    /// attempts abandoned by the Newton iteration).
    pub steps: u64,
    /// Evaluations of the event functions (all g_i at once count as one).
    pub event_evaluations: u64,
    /// Jacobian evaluations ∂f/∂y (RADAU5's NJAC: calls of
    /// [`StiffSystem::jacobian`](super::StiffSystem::jacobian)). 0 for the explicit methods.
    pub jacobians: u64,
    /// LU decompositions (RADAU5's NDEC: one count for the pair of the real and the complex
    /// matrix, counted when both succeeded). 0 for the explicit methods.
    pub factorizations: u64,
    /// Forward-backward substitutions (RADAU5's NSOL: one count per simplified Newton
    /// iteration, for the real and the complex system together; as in `radau5.f` the one or
    /// two solves of the error estimator per step are not counted). 0 for the explicit
    /// methods.
    pub linear_solves: u64,
}

/// Options of [`Radau5Stepper`](super::Radau5Stepper): the WORK/IWORK parameters of Hairer's
/// `radau5.f` (ODE case: identity mass matrix, full linear algebra supplied by the system).
/// Public fields; [`Radau5Options::new`] and [`Default`] give Hairer's defaults.
///
/// Validated once by [`Radau5Stepper::new`](super::Radau5Stepper::new) (invalid values give
/// [`IntegrateError::InvalidOptions`], as `radau5.f`'s IDID = −1).
#[derive(Debug, Clone, PartialEq)]
pub struct Radau5Options {
    /// Relative tolerance as the user states it (scalar, > 10·`uround`). RADAU5 works with
    /// Hairer's transformed rtol' = 0.1·rtol^(2/3) (see the module docs). Default 1e-6.
    pub rtol: f64,
    /// Absolute tolerance as the user states it (scalar, > 0, units of y); transformed to
    /// atol' = rtol'·atol/rtol. Default 1e-6.
    pub atol: f64,
    /// Per-component relative tolerances (ITOL = 1); overrides `rtol` if `Some`.
    pub rtol_vec: Option<Vec<f64>>,
    /// Per-component absolute tolerances (ITOL = 1); overrides `atol` if `Some`.
    pub atol_vec: Option<Vec<f64>>,
    /// First step size |h0| (units of t), also after each restart; `None`: 1e-6 (Hairer's
    /// H = 0). Clipped to `max_step` and to the span.
    pub initial_step: Option<f64>,
    /// Maximal step size (units of t) (WORK(7)); `None`: the span |t_end − t|.
    pub max_step: Option<f64>,
    /// Maximal number of computed steps per (re)start (IWORK(2)): the integration fails on
    /// step `max_steps + 1`, as `radau5.f` does. Default 100 000.
    pub max_steps: u64,
    /// Maximal number NIT of simplified Newton iterations per step (IWORK(3)). Default 7.
    pub max_newton_iterations: u32,
    /// Start Newton from zero instead of the extrapolated collocation polynomial
    /// (IWORK(4) ≠ 0, STARTN). Default `false`.
    pub zero_starting_values: bool,
    /// Gustafsson's predictive step-size controller (IWORK(8) = 1, PRED); `false`: the
    /// classical controller (IWORK(8) = 2). Default `true`.
    pub predictive: bool,
    /// Rounding unit UROUND (WORK(1)), in (1e-19, 1). Default 1e-16 (radau5.f's).
    pub uround: f64,
    /// Safety factor SAFE of the step-size prediction (WORK(2)), in (0.001, 1). Default 0.9.
    pub safety: f64,
    /// THET (WORK(3)): the Jacobian is kept after an accepted step if the Newton
    /// contraction rate θ ≤ THET; negative: recompute it after every accepted step; < 1.
    /// Default 0.001.
    pub jacobian_reuse: f64,
    /// Stopping criterion FNEWT of the Newton iteration (WORK(4)), > uround/rtol'; `None`:
    /// max(10·uround/rtol', min(0.03, sqrt(rtol'))) with rtol' the first transformed rtol.
    pub newton_tol: Option<f64>,
    /// QUOT1 (WORK(5)): the step size is kept (no new LU) if QUOT1 ≤ h_new/h ≤ QUOT2 and
    /// the Jacobian is kept; ≤ 1. Default 1.
    pub keep_step_below: f64,
    /// QUOT2 (WORK(6)), ≥ 1. Default 1.2.
    pub keep_step_above: f64,
    /// Lower bound of h_new/h (WORK(8); FACL = 1/it), in (0, 1]. Default 0.2.
    pub fac_min: f64,
    /// Upper bound of h_new/h (WORK(9); FACR = 1/it), ≥ 1. Default 8.
    pub fac_max: f64,
    /// Absolute time tolerance of event location (units of t), as
    /// [`Options::event_tol`]. Default 1e-14.
    pub event_tol: f64,
}

impl Default for Radau5Options {
    fn default() -> Self {
        Radau5Options {
            rtol: 1e-6,
            atol: 1e-6,
            rtol_vec: None,
            atol_vec: None,
            initial_step: None,
            max_step: None,
            max_steps: 100_000,
            max_newton_iterations: 7,
            zero_starting_values: false,
            predictive: true,
            uround: 1e-16,
            safety: 0.9,
            jacobian_reuse: 0.001,
            newton_tol: None,
            keep_step_below: 1.0,
            keep_step_above: 1.2,
            fac_min: 0.2,
            fac_max: 8.0,
            event_tol: 1e-14,
        }
    }
}

impl Radau5Options {
    /// RADAU5 with the given scalar tolerances (as the user states them) and Hairer's
    /// defaults otherwise.
    pub fn new(rtol: f64, atol: f64) -> Self {
        Radau5Options {
            rtol,
            atol,
            ..Radau5Options::default()
        }
    }

    /// Checks every option as `radau5.f` does and resolves the defaults; transforms the
    /// tolerances (rtol' = 0.1·rtol^(2/3), atol' = rtol'·atol/rtol).
    pub(crate) fn resolve(&self, n: usize) -> Result<Radau5Resolved, IntegrateError> {
        let invalid = |what: String| Err(IntegrateError::InvalidOptions { what });
        let uround = self.uround;
        if !(uround > 1e-19 && uround < 1.0) {
            return invalid(format!("uround must lie in (1e-19, 1), got {uround}"));
        }
        let per_component = |name: &'static str, scalar: f64, vec: &Option<Vec<f64>>| match vec {
            None => Ok(vec![scalar; n]),
            Some(v) if v.len() != n => Err(IntegrateError::DimensionMismatch {
                what: name,
                expected: n,
                found: v.len(),
            }),
            Some(v) => Ok(v.clone()),
        };
        let mut rtol = per_component("rtol", self.rtol, &self.rtol_vec)?;
        let mut atol = per_component("atol", self.atol, &self.atol_vec)?;
        // radau5.f: "TOLERANCES ARE TOO SMALL" unless atol > 0 and rtol > 10·uround; then
        // EXPM = 2/3, QUOT = atol/rtol, rtol' = 0.1·rtol^EXPM, atol' = rtol'·QUOT.
        let expm = 2.0 / 3.0;
        for (r, a) in rtol.iter_mut().zip(&mut atol) {
            if !(r.is_finite() && a.is_finite() && *a > 0.0 && *r > 10.0 * uround) {
                return invalid(format!(
                    "tolerances too small or not finite: need atol > 0 and rtol > 10·uround, got rtol = {r}, atol = {a}"
                ));
            }
            let quot = *a / *r;
            *r = 0.1 * r.powf(expm);
            *a = *r * quot;
        }
        if self.max_steps == 0 {
            return invalid("max_steps must be >= 1".into());
        }
        if self.max_newton_iterations == 0 {
            return invalid("max_newton_iterations must be >= 1".into());
        }
        let safe = self.safety;
        if !(safe > 0.001 && safe < 1.0) {
            return invalid(format!("safety must lie in (0.001, 1), got {safe}"));
        }
        let thet = self.jacobian_reuse;
        if thet.is_nan() || thet >= 1.0 {
            return invalid(format!("jacobian_reuse must be < 1, got {thet}"));
        }
        let tolst = rtol[0];
        let fnewt = match self.newton_tol {
            None => (10.0 * uround / tolst).max(0.03_f64.min(tolst.powf(0.5))),
            Some(f) if f.is_finite() && f > uround / tolst => f,
            Some(f) => {
                return invalid(format!(
                    "newton_tol must exceed uround/rtol' = {:e}, got {f}",
                    uround / tolst
                ));
            }
        };
        let (quot1, quot2) = (self.keep_step_below, self.keep_step_above);
        if !(quot1 <= 1.0 && quot2 >= 1.0 && quot2.is_finite()) {
            return invalid(format!(
                "need keep_step_below <= 1 <= keep_step_above, got {quot1}, {quot2}"
            ));
        }
        if !(self.fac_min > 0.0 && self.fac_min <= 1.0 && self.fac_max >= 1.0) {
            return invalid(format!(
                "need 0 < fac_min <= 1 <= fac_max, got fac_min = {}, fac_max = {}",
                self.fac_min, self.fac_max
            ));
        }
        let positive = |name: &str, h: f64| {
            if h.is_finite() && h > 0.0 {
                Ok(h)
            } else {
                Err(IntegrateError::InvalidOptions {
                    what: format!("{name} must be finite and > 0, got {h}"),
                })
            }
        };
        let initial_step = self
            .initial_step
            .map(|h| positive("initial_step", h.abs()))
            .transpose()?;
        let max_step = self.max_step.map(|h| positive("max_step", h)).transpose()?;
        if !(self.event_tol.is_finite() && self.event_tol >= 0.0) {
            return invalid(format!(
                "event_tol must be finite and >= 0, got {}",
                self.event_tol
            ));
        }
        Ok(Radau5Resolved {
            rtol,
            atol,
            initial_step,
            max_step,
            max_steps: self.max_steps,
            nit: self.max_newton_iterations,
            startn: self.zero_starting_values,
            pred: self.predictive,
            uround,
            safe,
            thet,
            fnewt,
            quot1,
            quot2,
            facl: 1.0 / self.fac_min,
            facr: 1.0 / self.fac_max,
            event_tol: self.event_tol,
        })
    }
}

/// Validated RADAU5 options, Hairer's names, tolerances transformed.
#[derive(Debug, Clone)]
pub(crate) struct Radau5Resolved {
    pub rtol: Vec<f64>,
    pub atol: Vec<f64>,
    pub initial_step: Option<f64>,
    pub max_step: Option<f64>,
    pub max_steps: u64,
    pub nit: u32,
    pub startn: bool,
    pub pred: bool,
    pub uround: f64,
    pub safe: f64,
    pub thet: f64,
    pub fnewt: f64,
    pub quot1: f64,
    pub quot2: f64,
    pub facl: f64,
    pub facr: f64,
    pub event_tol: f64,
}
