//! Errors across the boundary: the library's errors as the Python exceptions of
//! `flexarm._errors`, and panics caught before they reach Python.

use flexarm::scenario::ScenarioError as LibScenarioError;
use pyo3::prelude::*;
use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};

pyo3::import_exception!(flexarm._errors, ScenarioError);
pyo3::import_exception!(flexarm._errors, ScenarioTypeError);
pyo3::import_exception!(flexarm._errors, SolverError);
pyo3::import_exception!(flexarm._errors, SimulationError);

/// The payload of the unwind that stops a computation from a progress callback
/// (Ctrl-C, or an exception raised by the callback); the exception itself is kept aside.
pub struct Interrupted;

/// Whether a validation message says the value has the wrong type (the library's
/// reader writes "expected a number, found a string"; its overrides "holds a string,
/// not a number" and "... holds a float, not a table or an array").
fn is_type_error(message: &str) -> bool {
    (message.starts_with("expected ") && message.contains(", found a"))
        || message.contains(", not a number")
        || message.contains(", not a table or an array")
}

/// A scenario error as `ScenarioError` (a `ValueError`) or, for a value of the wrong
/// type, `ScenarioTypeError` (also a `TypeError`); the message is the CLI's.
pub fn scenario_error(e: &LibScenarioError) -> PyErr {
    scenario_error_with(e.to_string(), e)
}

/// [`scenario_error`] with another message (a sweep's names the point).
pub fn scenario_error_with(message: String, e: &LibScenarioError) -> PyErr {
    let args = (message, e.key.clone(), e.source_name.clone());
    if is_type_error(&e.message) {
        ScenarioTypeError::new_err(args)
    } else {
        ScenarioError::new_err(args)
    }
}

/// A scenario error about an argument or a key, made here (not by the library).
pub fn key_error(key: &str, message: impl Into<String>) -> PyErr {
    let message = message.into();
    ScenarioError::new_err((format!("{key}: {message}"), key.to_string(), String::new()))
}

/// A solver failure, with what was being computed.
pub fn solver_error(context: &str, e: impl std::fmt::Display) -> PyErr {
    SolverError::new_err(format!("{context}: {e}"))
}

/// The text of a panic payload.
fn panic_message(payload: &(dyn Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// The exception for a caught panic: a bug of flexarm, reported, not a crash.
pub fn panic_error(payload: &(dyn Any + Send)) -> PyErr {
    SolverError::new_err(format!(
        "internal error in flexarm (please report it): {}",
        panic_message(payload)
    ))
}

/// Runs `f`, turning a panic into [`SolverError`] (a stray [`Interrupted`] included:
/// the callers that interrupt handle it before this).
pub fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|payload| Err(panic_error(&*payload)))
}

#[cfg(test)]
mod tests {
    use super::is_type_error;

    #[test]
    fn type_errors_are_told_from_range_errors() {
        assert!(is_type_error("expected a number, found a string"));
        assert!(is_type_error(
            "expected one of \"a\", \"b\", found an integer"
        ));
        assert!(is_type_error("holds a string, not a number"));
        assert!(is_type_error(
            "arm.length holds a float, not a table or an array"
        ));
        assert!(!is_type_error(
            "expected an array of 2 numbers (m/s), found 3"
        ));
        assert!(!is_type_error("= NaN: must be a finite number (m)"));
        assert!(!is_type_error("unknown key (allowed here: a, b)"));
    }
}
