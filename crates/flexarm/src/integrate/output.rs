//! Sample times for output through the dense output.

use super::IntegrateError;

/// A source of output times, consumed in order by
/// [`Stepper::advance`](super::Stepper::advance).
///
/// `peek` shows the next time not yet emitted; `pop` removes it once emitted. A sample
/// beyond the point where an integration stops (an event, or t_end) is not popped, so it is
/// still there for the next `advance` after a [`restart`](super::Stepper::restart).
/// Times must be monotone in the direction of integration.
pub trait SampleTimes {
    /// The next sample time (units of t), or `None` if there are no more.
    fn peek(&mut self) -> Option<f64>;
    /// Drops the time last returned by `peek` (it was emitted, or lies in the past).
    fn pop(&mut self);
}

/// No output samples.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoSamples;

impl SampleTimes for NoSamples {
    fn peek(&mut self) -> Option<f64> {
        None
    }
    fn pop(&mut self) {}
}

/// Any peekable iterator of times, e.g. `times.iter().copied().peekable()`.
impl<I: Iterator<Item = f64>> SampleTimes for std::iter::Peekable<I> {
    fn peek(&mut self) -> Option<f64> {
        std::iter::Peekable::peek(self).copied()
    }
    fn pop(&mut self) {
        self.next();
    }
}

/// Equidistant sample times t_k = start + k·dt, k = 0..=count, with the last one
/// snapped to `end` when it is within 1e-9·|dt| of it (so rounding never drops the final
/// sample). Computed as start + k·dt, not by summation, so there is no drift.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleClock {
    start: f64,
    dt: f64,
    end: f64,
    count: u64,
    index: u64,
}

impl SampleClock {
    /// Samples from `start` to `end` (inclusive, up to rounding) every `dt` (units of t;
    /// negative for backward integration).
    pub fn new(start: f64, dt: f64, end: f64) -> Result<Self, IntegrateError> {
        if !(start.is_finite() && end.is_finite() && dt.is_finite()) || dt == 0.0 {
            return Err(IntegrateError::invalid(format!(
                "sample clock needs finite start, end and dt != 0, got start = {start}, dt = {dt}, end = {end}"
            )));
        }
        let steps = (end - start) / dt;
        if steps < -1e-9 {
            return Err(IntegrateError::invalid(format!(
                "sample clock: dt = {dt} points away from end = {end} (start = {start})"
            )));
        }
        let count = (steps + 1e-9).floor().max(0.0) as u64;
        Ok(SampleClock {
            start,
            dt,
            end,
            count,
            index: 0,
        })
    }

    /// Sample interval (units of t).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Number of samples not yet popped.
    pub fn remaining(&self) -> u64 {
        (self.count + 1).saturating_sub(self.index)
    }

    fn time(&self, k: u64) -> f64 {
        let t = self.start + k as f64 * self.dt;
        if k == self.count && (t - self.end).abs() <= 1e-9 * self.dt.abs() {
            self.end
        } else {
            t
        }
    }
}

impl SampleTimes for SampleClock {
    fn peek(&mut self) -> Option<f64> {
        (self.index <= self.count).then(|| self.time(self.index))
    }
    fn pop(&mut self) {
        if self.index <= self.count {
            self.index += 1;
        }
    }
}

impl Iterator for SampleClock {
    type Item = f64;
    fn next(&mut self) -> Option<f64> {
        let t = SampleTimes::peek(self);
        SampleTimes::pop(self);
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clock_hits_the_end_exactly() {
        let times: Vec<f64> = SampleClock::new(0.0, 0.1, 1.0).unwrap().collect();
        assert_eq!(times.len(), 11);
        assert!((times[3] - 0.3).abs() <= 4.0 * f64::EPSILON);
        assert_eq!(
            times[10].to_bits(),
            1f64.to_bits(),
            "the last sample is `end` exactly"
        );
        let back: Vec<f64> = SampleClock::new(1.0, -0.25, 0.0).unwrap().collect();
        assert_eq!(back.len(), 5);
        assert!(SampleClock::new(0.0, -0.1, 1.0).is_err());
        assert!(SampleClock::new(0.0, 0.0, 1.0).is_err());
    }
}
