//! Exact propagation of the `linear` model (stub while it is written).

use super::settings::FiniteMotion;
use super::simulate::{ArmSystem, PropagateError, Propagator};
use crate::integrate::{SampleClock, Stats, Stop};
use thiserror::Error;

/// Errors of the exact propagator.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ExactError {
    /// The modal decomposition failed.
    #[error("modal decomposition: {0}")]
    Decomposition(String),
}

/// The exact propagator.
pub(crate) struct ExactPropagator {
    t: f64,
    y: Vec<f64>,
}

impl ExactPropagator {
    pub(crate) fn new(
        _sys: &mut ArmSystem,
        _motion: &FiniteMotion,
        _sample_interval: f64,
        t0: f64,
        y0: &[f64],
        _t_end: f64,
    ) -> Result<Self, ExactError> {
        let _ = (t0, y0);
        Err(ExactError::Decomposition("not yet implemented".into()))
    }
}

impl Propagator for ExactPropagator {
    fn advance(
        &mut self,
        _sys: &mut ArmSystem,
        _clock: &mut SampleClock,
        _on_sample: &mut dyn FnMut(f64, &[f64]),
    ) -> Result<Stop, PropagateError> {
        Ok(Stop::Finished)
    }
    fn time(&self) -> f64 {
        self.t
    }
    fn state(&self) -> &[f64] {
        &self.y
    }
    fn restart(&mut self, _sys: &mut ArmSystem, _t: f64, _y: &[f64]) -> Result<(), PropagateError> {
        Ok(())
    }
    fn stats(&self) -> Stats {
        Stats::default()
    }
}
