//! `simulate`: the finite motion with the GIL released, its samples as columns (the
//! columns of the CLI's `trajectory.csv`, in its order), its summary as the CLI's
//! `summary.json`, and Ctrl-C or an exception from the progress callback stopping it.
//!
//! The library's `simulate` reports progress through `FnMut(f64)` and cannot be told to
//! stop; the callback here re-attaches to Python, calls the user's callback and
//! `check_signals`, and on an exception unwinds out of the library with
//! [`Interrupted`] (`resume_unwind`: no panic message), caught around the call. The
//! library's state is local to the call, so nothing is left half-done. The library
//! reports after every joint-mode switch and, within a phase, at most every
//! `PROGRESS_INTERVAL` (0.1 s) of wall time: a run stops within about that after Ctrl-C.

use crate::convert::{bool_column, to_py};
use crate::errors::{Interrupted, SimulationError, panic_error};
use crate::scenario::{PyScenario, check_elements};
use flexarm::dynamics::{Sample, simulate};
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyDict, PyList, PyTuple};
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::time::Instant;

/// The numeric columns in the CSV's order (all but `stuck`): the library's
/// [`Sample::COLUMNS`].
fn numeric_columns() -> impl Iterator<Item = &'static str> {
    Sample::COLUMNS
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != Sample::STUCK_COLUMN)
        .map(|(_, c)| *c)
}

/// The samples as `(names, block, stuck)`: `names` the numeric columns in the CSV's
/// order, `block` their values column after column (native-endian f64, one pass over
/// the samples: the Python layer views each column in it without a copy), `stuck` one
/// byte 0/1 per sample. Its cost is one copy of the trajectory.
fn columns<'py>(py: Python<'py>, samples: &[Sample]) -> PyResult<Bound<'py, PyTuple>> {
    const K: usize = Sample::COLUMNS.len() - 1;
    let n = samples.len();
    let block = PyByteArray::new_with(py, K * n * 8, |buf| {
        if n == 0 {
            return Ok(());
        }
        let mut columns: Vec<&mut [u8]> = buf.chunks_exact_mut(n * 8).collect();
        for (i, sample) in samples.iter().enumerate() {
            for (column, x) in columns.iter_mut().zip(sample.numbers()) {
                column[8 * i..8 * i + 8].copy_from_slice(&x.to_ne_bytes());
            }
        }
        Ok(())
    })?;
    let names = PyList::new(py, numeric_columns())?;
    let stuck = bool_column(py, n, |i| samples[i].stuck)?;
    PyTuple::new(py, [names.into_any(), block.into_any(), stuck.into_any()])
}

/// Calls the user's progress callback with the time reached, then checks for Ctrl-C.
fn report(progress: Option<&Py<PyAny>>, t: f64) -> PyResult<()> {
    Python::attach(|py| {
        if let Some(callback) = progress {
            callback.call1(py, (t,))?;
        }
        py.check_signals()
    })
}

/// The finite motion: `(columns, summary, failure)`, `columns` as [`columns`] gives them,, `failure` None or `(time, reason)`.
/// The Python layer builds the `Trajectory` and raises `SimulationError` on a failure.
#[pyfunction]
#[pyo3(signature = (s, elements = None, integrator = None, progress = None))]
pub fn simulate_raw<'py>(
    py: Python<'py>,
    s: PyRef<'py, PyScenario>,
    elements: Option<i64>,
    integrator: Option<&str>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyTuple>> {
    let started = Instant::now();
    let scenario = match integrator {
        Some(name) => s.with_integrator(name)?,
        None => s.valid.clone(),
    };
    drop(s);
    let n = check_elements(elements, scenario.elements)?;
    let mut stopped: Option<PyErr> = None;
    let result = py.detach(|| {
        catch_unwind(AssertUnwindSafe(|| {
            simulate(&scenario.problem, n, &scenario.motion, &mut |t| {
                if let Err(e) = report(progress.as_ref(), t) {
                    stopped = Some(e);
                    resume_unwind(Box::new(Interrupted));
                }
            })
        }))
    });
    let run = match result {
        Ok(Ok(run)) => run,
        Ok(Err(e)) => {
            // The library's error repeats its source in its message: print it once.
            return Err(SimulationError::new_err(format!(
                "{}: simulation: {e}",
                scenario.source_name
            )));
        }
        Err(payload) => {
            return Err(match (payload.is::<Interrupted>(), stopped) {
                (true, Some(e)) => e,
                _ => panic_error(&*payload),
            });
        }
    };
    // Before the final report: Ctrl-C during the last phase still counts.
    report(None, run.summary.final_time)?;
    let settings = scenario.motion.settings;
    let summary = to_py(py, &run.summary)?.cast_into::<PyDict>()?;
    summary.set_item("scenario", &scenario.source_name)?;
    summary.set_item("elements", n)?;
    summary.set_item("duration_s", settings.duration)?;
    summary.set_item("sample_rate", settings.sample_rate)?;
    let cols = columns(py, &run.samples)?;
    summary.set_item("command_wall_time_s", started.elapsed().as_secs_f64())?;
    let failure = run
        .summary
        .failure
        .as_ref()
        .map(|f| (f.time, f.reason.clone()));
    PyTuple::new(
        py,
        [
            cols.into_any(),
            summary.into_any(),
            failure.into_pyobject(py)?.into_any(),
        ],
    )
}

/// Benchmark hook: seconds per conversion of the scenario's simulated run into what
/// `simulate_raw` returns — the columns, the summary — over `iterations`, and the
/// seconds of the library's run itself.
#[pyfunction]
pub fn _bench_conversion(
    py: Python<'_>,
    s: PyRef<'_, PyScenario>,
    iterations: usize,
) -> PyResult<(f64, f64, f64)> {
    let v = &s.valid;
    let started = Instant::now();
    let run = simulate(&v.problem, v.elements, &v.motion, &mut |_| {})
        .map_err(|e| SimulationError::new_err(e.to_string()))?;
    let library = started.elapsed().as_secs_f64();
    let started = Instant::now();
    for _ in 0..iterations {
        std::hint::black_box(columns(py, &run.samples)?);
    }
    let per_columns = started.elapsed().as_secs_f64() / iterations.max(1) as f64;
    let started = Instant::now();
    for _ in 0..iterations {
        std::hint::black_box(to_py(py, &run.summary)?);
    }
    let per_summary = started.elapsed().as_secs_f64() / iterations.max(1) as f64;
    Ok((per_columns, per_summary, library))
}
