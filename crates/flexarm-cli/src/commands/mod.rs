//! One module per subcommand.

pub mod convergence;
pub mod impulse;
pub mod modes;
pub mod report;
pub mod simulate;
pub mod sweep;

use anyhow::{Result, anyhow, bail};
use flexarm::scenario::{MAX_ELEMENTS, Scenario};
use std::io::Read;
use std::path::Path;

/// Largest scenario file read, bytes (1 MiB; the shipped ones have 1–3 kB). A larger
/// file, or a device that never ends (`/dev/zero`), is refused after reading this much.
pub const MAX_SCENARIO_BYTES: u64 = 1 << 20;

/// Reads a scenario file's text, at most [`MAX_SCENARIO_BYTES`] of it (regular file,
/// pipe or device alike); errors name the file and the limit.
pub fn read_scenario_text(path: &Path) -> Result<String> {
    let name = path.display();
    let file = std::fs::File::open(path).map_err(|e| anyhow!("{name}: cannot read: {e}"))?;
    let mut bytes = Vec::new();
    file.take(MAX_SCENARIO_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| anyhow!("{name}: cannot read: {e}"))?;
    if bytes.len() as u64 > MAX_SCENARIO_BYTES {
        bail!(
            "{name}: larger than {MAX_SCENARIO_BYTES} bytes (1 MiB), the limit for scenario \
             files: not a scenario"
        );
    }
    String::from_utf8(bytes).map_err(|e| anyhow!("{name}: not UTF-8 text: {}", e.utf8_error()))
}

/// Loads the scenario file, or the built-in paper scenario.
pub fn load_scenario(path: Option<&Path>) -> Result<Scenario> {
    Ok(match path {
        Some(p) => Scenario::from_toml_str(&read_scenario_text(p)?, &p.display().to_string())?,
        None => Scenario::paper(),
    })
}

/// The element count of a run: the scenario's, or `--elements` applied to it through the
/// scenario's own checks (the range, and the magnitudes that depend on the mesh:
/// [`Scenario::set_elements`]), so an override is refused exactly as the same value in
/// the file would be.
pub fn apply_elements(scenario: &mut Scenario, elements: Option<usize>) -> Result<usize> {
    if let Some(n) = elements {
        check_elements(n)?;
        scenario
            .set_elements(n)
            .map_err(|e| anyhow!("--elements {n}: {e}"))?;
    }
    Ok(scenario.elements)
}

/// Checks an element count given on the command line.
pub fn check_elements(n: usize) -> Result<usize> {
    if n == 0 || n as u64 > MAX_ELEMENTS {
        bail!("--elements {n}: must be an integer in [1, {MAX_ELEMENTS}]");
    }
    Ok(n)
}

/// The cores this process may use (1 when unknown).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Worker threads for `work` independent items: `requested` (all cores by default),
/// capped by the cores and by the work (at least 1).
pub fn worker_threads(requested: Option<usize>, work: usize) -> usize {
    requested
        .unwrap_or(usize::MAX)
        .min(cores())
        .min(work)
        .max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threads_are_capped_by_cores_and_work() {
        let c = cores();
        assert_eq!(worker_threads(Some(100_000), 3), c.min(3));
        assert_eq!(worker_threads(None, 1_000_000), c);
        assert_eq!(worker_threads(Some(1), 10), 1);
        assert_eq!(worker_threads(Some(4), 0), 1);
    }

    #[test]
    fn scenario_reads_are_bounded() {
        let e = read_scenario_text(Path::new("/dev/zero"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("/dev/zero: larger than 1048576 bytes"), "{e}");
        let e = read_scenario_text(Path::new("/nonexistent/x.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("/nonexistent/x.toml: cannot read: "), "{e}");
    }
}
