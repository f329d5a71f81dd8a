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

/// Counters, accumulated over the life of a [`Stepper`](super::Stepper) (restarts included).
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
    /// a given `initial_step` Hairer's codes count 2 at the start, we count 1).
    pub evaluations: u64,
    /// All computed steps, accepted and rejected (Hairer's NSTEP).
    pub steps: u64,
    /// Evaluations of the event functions (all g_i at once count as one).
    pub event_evaluations: u64,
}
