//! One module per subcommand.

pub mod convergence;
pub mod impulse;
pub mod modes;
pub mod report;
pub mod simulate;
pub mod sweep;

use anyhow::{Result, bail};
use flexarm::scenario::{MAX_ELEMENTS, Scenario};
use std::path::Path;

/// Loads the scenario file, or the built-in paper scenario.
pub fn load_scenario(path: Option<&Path>) -> Result<Scenario> {
    Ok(match path {
        Some(p) => Scenario::from_path(p)?,
        None => Scenario::paper(),
    })
}

/// Checks an element count given on the command line.
pub fn check_elements(n: usize) -> Result<usize> {
    if n == 0 || n as u64 > MAX_ELEMENTS {
        bail!("--elements {n}: must be an integer in [1, {MAX_ELEMENTS}]");
    }
    Ok(n)
}
