//! A heartbeat on stderr for long runs off a terminal (where the progress bars are
//! hidden): every few seconds one line saying the run is alive and how far it got, so
//! that a log shows a slow run from a hung one.
//!
//! The interval is [`DEFAULT_INTERVAL`], or `FLEXARM_HEARTBEAT` seconds (a positive
//! number; `0` switches it off). Runs shorter than the interval print nothing.

use std::io::IsTerminal;
use std::sync::mpsc::{self, RecvTimeoutError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The environment variable that sets the interval in seconds.
pub const INTERVAL_VAR: &str = "FLEXARM_HEARTBEAT";

/// Interval of the heartbeat when [`INTERVAL_VAR`] is not set.
pub const DEFAULT_INTERVAL: Duration = Duration::from_secs(5);

/// A running heartbeat; it stops when dropped.
pub struct Heartbeat {
    stop: Option<mpsc::Sender<()>>,
    thread: Option<JoinHandle<()>>,
}

impl Heartbeat {
    /// Prints `line(elapsed)` on stderr every interval until dropped; does nothing when
    /// `quiet`, when stderr is a terminal (the progress bar shows there), or when the
    /// interval is 0.
    pub fn start(quiet: bool, line: impl Fn(Duration) -> String + Send + 'static) -> Self {
        let interval = interval();
        if quiet || std::io::stderr().is_terminal() || interval.is_zero() {
            return Self {
                stop: None,
                thread: None,
            };
        }
        let (stop, stopped) = mpsc::channel::<()>();
        let started = Instant::now();
        let thread = std::thread::spawn(move || {
            while let Err(RecvTimeoutError::Timeout) = stopped.recv_timeout(interval) {
                eprintln!("{}", line(started.elapsed()));
            }
        });
        Self {
            stop: Some(stop),
            thread: Some(thread),
        }
    }
}

impl Drop for Heartbeat {
    fn drop(&mut self) {
        drop(self.stop.take());
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// The interval from [`INTERVAL_VAR`], or the default.
fn interval() -> Duration {
    std::env::var(INTERVAL_VAR)
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s >= 0.0 && *s <= 86_400.0)
        .map_or(DEFAULT_INTERVAL, Duration::from_secs_f64)
}

/// Elapsed time for a heartbeat line: "12 s", "3 min 4 s".
pub fn elapsed(d: Duration) -> String {
    let s = d.as_secs();
    if s < 10 {
        format!("{:.1} s", d.as_secs_f64())
    } else if s < 60 {
        format!("{s} s")
    } else if s < 3600 {
        format!("{} min {} s", s / 60, s % 60)
    } else {
        format!("{} h {} min", s / 3600, (s % 3600) / 60)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elapsed_times_read_naturally() {
        assert_eq!(elapsed(Duration::from_millis(5_940)), "5.9 s");
        assert_eq!(elapsed(Duration::from_millis(12_900)), "12 s");
        assert_eq!(elapsed(Duration::from_secs(184)), "3 min 4 s");
        assert_eq!(elapsed(Duration::from_secs(7_300)), "2 h 1 min");
    }
}
