//! Integration errors.

/// Why an integration failed. Samples emitted before the failure stay emitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntegrateError {
    /// The step size fell below the rounding limit: 0.1·|h| ≤ uround·|t| (Hairer's IDID = -3).
    #[error("step size {step:e} too small at t = {time}")]
    StepSizeTooSmall {
        /// Time reached (start of the failed step), in units of t.
        time: f64,
        /// The step size that was too small, in units of t.
        step: f64,
    },
    /// The state, or the derivative at an accepted state, became NaN or infinite.
    #[error("state or derivative is not finite at t = {time}")]
    NonFinite {
        /// Time at which the non-finite value appeared, in units of t.
        time: f64,
    },
    /// More than `max_steps` steps (accepted and rejected) since the last (re)start
    /// (Hairer's IDID = -2).
    #[error("more than {max_steps} steps needed; stopped at t = {time}")]
    TooManySteps {
        /// Time reached, in units of t.
        time: f64,
        /// The limit [`Options::max_steps`](super::Options::max_steps).
        max_steps: u64,
    },
    /// RADAU5: the factorization of the Newton matrices failed
    /// ([`SingularMatrix`](super::SingularMatrix)) for the fifth time since the last
    /// (re)start; each failure halves the step (Hairer's IDID = -4).
    #[error(
        "the Newton matrix is repeatedly singular (5 times); stopped at t = {time}, h = {step:e}"
    )]
    SingularMatrix {
        /// Time reached (start of the failed step), in units of t.
        time: f64,
        /// The step size of the last attempt, in units of t.
        step: f64,
    },
    /// An option or argument is out of its valid range (Hairer's IDID = -1).
    #[error("invalid options: {what}")]
    InvalidOptions {
        /// Which option, and why.
        what: String,
    },
    /// A slice has the wrong length.
    #[error("dimension mismatch for {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Required length.
        expected: usize,
        /// Given length.
        found: usize,
    },
}

impl IntegrateError {
    pub(crate) fn invalid(what: impl Into<String>) -> Self {
        IntegrateError::InvalidOptions { what: what.into() }
    }
}
