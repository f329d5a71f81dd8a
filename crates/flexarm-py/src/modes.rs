//! `modes`: the natural frequencies after the event, exact and FE, with errors and
//! observed orders: the object of `flexarm modes --json`.
//!
//! The study is the library's [`flexarm::modes::compare`], as `flexarm modes` runs it;
//! only the argument checks and the messages are this crate's.

use crate::errors::{guarded, key_error, solver_error};
use crate::scenario::{PyScenario, check_elements};
use flexarm::dynamics::equations::Model;
use flexarm::modes::ModalBeam;
use flexarm::modes::compare::{MAX_SPIN_PARAMETER, excessive_spin, study, tip_mass_after_event};
use pyo3::prelude::*;
use serde_json::Value;

/// The modes study as the CLI's JSON object.
fn modes_json(
    scenario: &flexarm::scenario::Scenario,
    n: usize,
    count: usize,
    spin_rate: Option<f64>,
    without_object: bool,
) -> PyResult<Value> {
    let problem = &scenario.problem;
    let source = &scenario.source_name;
    let Some((tip_mass, carried)) = tip_mass_after_event(problem, without_object) else {
        return Err(key_error(
            "object.fixed",
            format!(
                "{source}: the arm captures a fixed environment, so its tip is held \
                 after the event (a boundary condition `modes` does not model); use \
                 without_object=True for the free arm"
            ),
        ));
    };
    let beam = ModalBeam::of_arm(&problem.arm, tip_mass);
    if let Some(omega) = spin_rate {
        if let Some(lambda) = excessive_spin(&beam, omega) {
            return Err(key_error(
                "spin_rate",
                format!(
                    "= {omega}: the dimensionless spin λ = Ω sqrt(ρA l⁴/EI) = {lambda:.4} of \
                     {source} exceeds {MAX_SPIN_PARAMETER}, the most the rotating-beam solver \
                     resolves (at most Ω = {:.4} rad/s for this arm)",
                    MAX_SPIN_PARAMETER * beam.frequency_scale()
                ),
            ));
        }
    }
    let cable =
        (scenario.motion.settings.model == Model::GeometricallyExact).then_some(&problem.arm);
    let modes = study(beam, carried, n, count, spin_rate, cable)
        .map_err(|e| solver_error(&format!("{source}: {}", e.step), e.cause.to_string()))?;
    Ok(modes.json(source))
}

/// Natural frequencies of the arm after the event (joint locked and joint free, exact
/// and FE, errors and observed orders; with `spin_rate` the steadily spinning arm).
#[pyfunction]
#[pyo3(signature = (s, count = 5, elements = None, spin_rate = None, without_object = false))]
pub fn modes<'py>(
    py: Python<'py>,
    s: PyRef<'py, PyScenario>,
    count: i64,
    elements: Option<i64>,
    spin_rate: Option<f64>,
    without_object: bool,
) -> PyResult<Bound<'py, PyAny>> {
    if count < 1 {
        return Err(key_error(
            "count",
            format!("= {count}: give at least one mode"),
        ));
    }
    if let Some(omega) = spin_rate {
        if !(omega.is_finite() && omega >= 0.0) {
            return Err(key_error(
                "spin_rate",
                format!("= {omega}: must be a finite, non-negative spin rate in rad/s"),
            ));
        }
    }
    let n = check_elements(elements, s.valid.elements)?;
    let scenario = s.valid.clone();
    drop(s);
    let count = count as usize;
    let v = py.detach(|| guarded(|| modes_json(&scenario, n, count, spin_rate, without_object)))?;
    crate::convert::json_to_py(py, &v)
}
