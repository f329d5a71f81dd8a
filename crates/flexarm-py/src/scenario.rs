//! `flexarm.Scenario`: a scenario's TOML table and its validated form, kept valid.
//!
//! Every change (item assignment, deletion) edits a copy of the table, validates it with
//! [`Scenario::from_table`] — the schema's one place — and only then replaces both, so a
//! rejected change leaves the scenario as it was. Numbers are set by the library's
//! [`set_number`], as `flexarm sweep --set` sets them; strings, booleans, lists and
//! tables by [`set_value`], the same path rules for any TOML value.

use crate::convert::{dict_to_table, py_to_toml, table_to_py, toml_to_py};
use crate::errors::{ScenarioError as PyScenarioError, key_error, scenario_error};
use flexarm::scenario::overrides::{index_of, set_number, type_name};
use flexarm::scenario::{PAPER_SCENARIO, Scenario, ScenarioError};
use pyo3::exceptions::{PyKeyError, PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString, PyTuple};
use toml::{Table, Value};

/// Largest scenario file read, bytes (as the CLI: 1 MiB).
const MAX_SCENARIO_BYTES: u64 = 1 << 20;

/// The source name of the built-in scenario (the library's).
const PAPER_SOURCE: &str = "built-in paper scenario";

/// A validated scenario (see the module docs of the Python package).
#[pyclass(name = "Scenario", module = "flexarm")]
pub struct PyScenario {
    /// The raw table, as read or edited.
    pub table: Table,
    /// Its validated form.
    pub valid: Scenario,
}

impl PyScenario {
    /// Validates `table` (named `source` in errors).
    pub fn new(table: Table, source: &str) -> PyResult<Self> {
        let valid = Scenario::from_table(&table, source).map_err(|e| scenario_error(&e))?;
        Ok(Self { table, valid })
    }

    /// Parses and validates TOML text.
    fn parse(text: &str, source: &str) -> PyResult<Self> {
        // The library's parse gives the CLI's message for a syntax error.
        let table: Table = match text.parse() {
            Ok(t) => t,
            Err(_) => {
                let e = Scenario::from_toml_str(text, source)
                    .err()
                    .unwrap_or_else(|| ScenarioError {
                        source_name: source.into(),
                        key: String::new(),
                        message: "invalid TOML".into(),
                    });
                return Err(scenario_error(&e));
            }
        };
        Self::new(table, source)
    }

    /// A copy of this scenario with `edit` applied to its table, validated.
    pub fn edited(
        &self,
        edit: impl FnOnce(&mut Table) -> Result<(), ScenarioError>,
    ) -> PyResult<Self> {
        let mut table = self.table.clone();
        edit(&mut table).map_err(|mut e| {
            // The overrides do not know the file: name this scenario's.
            e.source_name.clone_from(&self.valid.source_name);
            scenario_error(&e)
        })?;
        Self::new(table, &self.valid.source_name)
    }

    fn source(&self) -> &str {
        &self.valid.source_name
    }

    /// The validated scenario with `simulation.integrator` set to `name` (checked by the
    /// library: an unknown name, or "exact" where it cannot serve, is refused).
    pub fn with_integrator(&self, name: &str) -> PyResult<Scenario> {
        let new = Value::String(name.to_string());
        Ok(self
            .edited(|t| set_value(t, "simulation.integrator", new))?
            .valid)
    }
}

/// Reads a scenario file, at most [`MAX_SCENARIO_BYTES`] of it.
fn read_file(path: &str) -> PyResult<String> {
    use std::io::Read;
    let os_error = |e: std::io::Error| {
        PyOSError::new_err((
            e.raw_os_error().unwrap_or(0),
            e.to_string(),
            path.to_string(),
        ))
    };
    let file = std::fs::File::open(path).map_err(os_error)?;
    let mut bytes = Vec::new();
    file.take(MAX_SCENARIO_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(os_error)?;
    if bytes.len() as u64 > MAX_SCENARIO_BYTES {
        return Err(PyScenarioError::new_err((
            format!(
                "{path}: larger than {MAX_SCENARIO_BYTES} bytes (1 MiB), the limit for scenario \
                 files: not a scenario"
            ),
            String::new(),
            path.to_string(),
        )));
    }
    String::from_utf8(bytes).map_err(|e| {
        PyScenarioError::new_err((
            format!("{path}: not UTF-8 text: {}", e.utf8_error()),
            String::new(),
            path.to_string(),
        ))
    })
}

/// The segments of a dotted key, refusing empty ones.
fn segments(key: &str) -> Result<Vec<&str>, ScenarioError> {
    let error = |m: &str| ScenarioError {
        source_name: "override".into(),
        key: key.into(),
        message: m.into(),
    };
    if key.is_empty() {
        return Err(error("empty key"));
    }
    let s: Vec<&str> = key.split('.').collect();
    if s.iter().any(|p| p.is_empty()) {
        return Err(error("empty segment in the dotted key"));
    }
    Ok(s)
}

/// The value at a dotted key (`object.velocity.1`), if present.
fn get<'t>(table: &'t Table, key: &str) -> Option<&'t Value> {
    let segments = segments(key).ok()?;
    let mut value = table.get(segments[0])?;
    for s in &segments[1..] {
        value = match value {
            Value::Table(t) => t.get(*s)?,
            Value::Array(items) => items.get(index_of(s)?)?,
            _ => return None,
        };
    }
    Some(value)
}

/// Sets any TOML value at a dotted key with the path rules of [`set_number`]: missing
/// tables are created, an array element must exist. (Glue: the library's overrides set
/// numbers only.) The caller works on a copy, so an error may leave it half-edited.
fn set_value(table: &mut Table, key: &str, new: Value) -> Result<(), ScenarioError> {
    let segments = segments(key)?;
    in_table(table, &segments, 0, new).map_err(|message| ScenarioError {
        source_name: "override".into(),
        key: key.into(),
        message,
    })
}

/// Sets `segments[at..]` inside table `t`.
fn in_table(t: &mut Table, segments: &[&str], at: usize, new: Value) -> Result<(), String> {
    let segment = segments[at];
    if at + 1 == segments.len() {
        t.insert(segment.to_string(), new);
        return Ok(());
    }
    if !t.contains_key(segment) {
        if index_of(segments[at + 1]).is_some() {
            return Err(format!(
                "{} is missing: an array element can only be set in an existing array",
                segments[..=at].join(".")
            ));
        }
        t.insert(segment.to_string(), Value::Table(Table::new()));
    }
    let next = t.get_mut(segment).expect("present or just inserted");
    in_value(next, segments, at + 1, new)
}

/// Sets `segments[at..]` inside `v`, the value at `segments[..at]`.
fn in_value(v: &mut Value, segments: &[&str], at: usize, new: Value) -> Result<(), String> {
    let parent = segments[..at].join(".");
    match v {
        Value::Table(t) => in_table(t, segments, at, new),
        Value::Array(items) => {
            let segment = segments[at];
            let Some(index) = index_of(segment) else {
                return Err(format!(
                    "{parent} is an array: expected an element index, found \"{segment}\""
                ));
            };
            let len = items.len();
            let item = items.get_mut(index).ok_or_else(|| {
                format!("index {index} is past the end of {parent} ({len} elements)")
            })?;
            if at + 1 == segments.len() {
                *item = new;
                Ok(())
            } else {
                in_value(item, segments, at + 1, new)
            }
        }
        other => Err(format!(
            "{parent} holds {}, not a table or an array",
            type_name(other)
        )),
    }
}

/// Removes the value at a dotted key; false when there is none.
fn remove(table: &mut Table, key: &str) -> bool {
    let Ok(segments) = segments(key) else {
        return false;
    };
    let (last, parents) = segments.split_last().expect("at least one segment");
    let parent = if parents.is_empty() {
        None
    } else {
        let mut value = match table.get_mut(parents[0]) {
            Some(v) => v,
            None => return false,
        };
        for s in &parents[1..] {
            value = match value {
                Value::Table(t) => match t.get_mut(*s) {
                    Some(v) => v,
                    None => return false,
                },
                Value::Array(items) => match index_of(s).and_then(|i| items.get_mut(i)) {
                    Some(v) => v,
                    None => return false,
                },
                _ => return false,
            };
        }
        Some(value)
    };
    match parent {
        None => table.remove(*last).is_some(),
        Some(Value::Table(t)) => t.remove(*last).is_some(),
        Some(Value::Array(items)) => match index_of(last) {
            Some(i) if i < items.len() => {
                items.remove(i);
                true
            }
            _ => false,
        },
        Some(_) => false,
    }
}

/// A number for [`set_number`]: a Python int or float (not a bool), NumPy's included.
fn as_number(value: &Bound<'_, PyAny>) -> Option<f64> {
    if value.is_instance_of::<PyBool>() {
        return None;
    }
    if value.is_instance_of::<PyFloat>() || value.is_instance_of::<PyInt>() {
        return value.extract::<f64>().ok();
    }
    // NumPy scalars (np.int64, np.float32): numbers with a `tolist()` giving one.
    let plain = value.call_method0("tolist").ok()?;
    if plain.is_instance_of::<PyBool>() || plain.is(value) {
        return None;
    }
    if plain.is_instance_of::<PyFloat>() || plain.is_instance_of::<PyInt>() {
        plain.extract::<f64>().ok()
    } else {
        None
    }
}

#[pymethods]
impl PyScenario {
    /// The paper's experiment (`scenarios/paper-capture.toml`, built in).
    #[staticmethod]
    pub fn paper() -> PyResult<Self> {
        let table: Table = PAPER_SCENARIO
            .parse()
            .map_err(|e| PyValueError::new_err(format!("built-in scenario: {e}")))?;
        Self::new(table, PAPER_SOURCE)
    }

    /// A scenario from TOML: a path (`str` or `os.PathLike`) to a file, or the text
    /// itself (a `str` holding a newline or an `=`).
    #[staticmethod]
    fn from_toml(source: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(s) = source.cast::<PyString>() {
            let s = &*s.to_cow()?;
            if s.contains('\n') || s.contains('=') {
                return Self::parse(s, "<string>");
            }
            return Self::parse(&read_file(s)?, s);
        }
        let os = source.py().import("os")?;
        match os.call_method1("fspath", (source,)) {
            Ok(path) => {
                let path: String = path.extract().map_err(|_| {
                    PyTypeError::new_err("from_toml: a bytes path is not supported; give a str")
                })?;
                Self::parse(&read_file(&path)?, &path)
            }
            Err(_) => {
                let type_name = source.get_type().name()?.to_string();
                Err(PyTypeError::new_err(format!(
                    "from_toml: expected a path or TOML text, found a {type_name}"
                )))
            }
        }
    }

    /// A scenario from a dict of the TOML file's shape (`{"arm": {"length": 0.725, ...}}`).
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyAny>) -> PyResult<Self> {
        let Ok(d) = d.cast::<PyDict>() else {
            let type_name = d.get_type().name()?.to_string();
            return Err(PyTypeError::new_err(format!(
                "from_dict: expected a dict, found a {type_name}"
            )));
        };
        Self::new(dict_to_table(d, "")?, "<dict>")
    }

    /// The scenario as a dict of the TOML file's shape (a copy).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        table_to_py(py, &self.table)
    }

    /// The scenario as TOML text (reads back to the same scenario).
    fn to_toml(&self) -> PyResult<String> {
        toml::to_string(&self.table).map_err(|e| PyValueError::new_err(format!("to_toml: {e}")))
    }

    /// An independent copy.
    fn copy(&self) -> Self {
        Self {
            table: self.table.clone(),
            valid: self.valid.clone(),
        }
    }

    fn __copy__(&self) -> Self {
        self.copy()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.copy()
    }

    /// The value at a dotted key, as in `flexarm sweep --set` (`s["object.velocity.1"]`).
    fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        match get(&self.table, key) {
            Some(v) => toml_to_py(py, v),
            None => Err(PyKeyError::new_err(key.to_string())),
        }
    }

    /// Sets the value at a dotted key and validates; a rejected value leaves the
    /// scenario unchanged (`ScenarioError`, a `ValueError`, naming the key).
    fn __setitem__(&mut self, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let edited = match as_number(value) {
            Some(x) => self.edited(|t| set_number(t, key, x))?,
            None => {
                let new = py_to_toml(value, key)?;
                self.edited(|t| set_value(t, key, new))?
            }
        };
        *self = edited;
        Ok(())
    }

    /// Removes a key (a whole section too: `del s["friction"]`) and validates.
    fn __delitem__(&mut self, key: &str) -> PyResult<()> {
        let mut table = self.table.clone();
        if !remove(&mut table, key) {
            return Err(PyKeyError::new_err(key.to_string()));
        }
        *self = Self::new(table, self.source())?;
        Ok(())
    }

    fn __contains__(&self, key: &str) -> bool {
        get(&self.table, key).is_some()
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Self>()
            .is_ok_and(|o| o.borrow().table == self.table)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(source={:?}, elements={})",
            self.valid.source_name, self.valid.elements
        )
    }

    /// Pickling: the TOML text.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let text = slf.borrow().to_toml()?;
        let from_toml = slf.get_type().getattr("from_toml")?;
        PyTuple::new(
            slf.py(),
            [from_toml, PyTuple::new(slf.py(), [text])?.into_any()],
        )
    }

    /// Where the scenario came from (a path, "<string>", "<dict>" or the built-in one).
    #[getter]
    fn source_name(&self) -> &str {
        self.source()
    }

    /// Finite elements N (`discretization.elements`, default 10).
    #[getter]
    fn elements(&self) -> usize {
        self.valid.elements
    }

    /// Simulated time after the event, s (`simulation.duration`, default 10).
    #[getter]
    fn duration(&self) -> f64 {
        self.valid.motion.settings.duration
    }

    /// Samples per second of the trajectory (`simulation.sample_rate`, default 500).
    #[getter]
    fn sample_rate(&self) -> f64 {
        self.valid.motion.settings.sample_rate
    }
}

/// An element count given as an argument (`elements=`), checked as the CLI checks
/// `--elements`: an integer in [1, MAX_ELEMENTS].
pub fn check_elements(n: Option<i64>, default: usize) -> PyResult<usize> {
    let max = flexarm::scenario::MAX_ELEMENTS;
    match n {
        None => Ok(default),
        Some(n) if n >= 1 && n as u64 <= max => Ok(n as usize),
        Some(n) => Err(key_error(
            "elements",
            format!("= {n}: must be an integer in [1, {max}]"),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> Table {
        PAPER_SCENARIO.parse().unwrap()
    }

    #[test]
    fn values_are_set_and_read_by_dotted_keys() {
        let mut t = paper();
        set_value(&mut t, "event.type", Value::String("collision".into())).unwrap();
        set_value(&mut t, "object.velocity.0", Value::Float(0.25)).unwrap();
        set_value(&mut t, "hub.motion", Value::String("free".into())).unwrap();
        assert_eq!(
            get(&t, "event.type"),
            Some(&Value::String("collision".into()))
        );
        assert_eq!(get(&t, "object.velocity.0"), Some(&Value::Float(0.25)));
        assert_eq!(get(&t, "hub.motion"), Some(&Value::String("free".into())));
        assert_eq!(get(&t, "object.velocity.2"), None);
        assert_eq!(get(&t, "arm.length.x"), None);
        for (key, says) in [
            (
                "object.velocity.2",
                "index 2 is past the end of object.velocity",
            ),
            ("object.velocity.y", "object.velocity is an array"),
            (
                "arm.length.x",
                "arm.length holds a float, not a table or an array",
            ),
            ("new.list.0", "new.list is missing"),
            ("arm..length", "empty segment"),
        ] {
            let e = set_value(&mut t, key, Value::Float(1.0)).unwrap_err();
            assert_eq!(e.key, key);
            assert!(e.message.contains(says), "{key}: {}", e.message);
        }
    }

    #[test]
    fn keys_are_removed() {
        let mut t = paper();
        assert!(remove(&mut t, "friction"));
        assert!(!t.contains_key("friction"));
        assert!(remove(&mut t, "damping.mass_coefficient"));
        assert!(remove(&mut t, "object.velocity.1"));
        assert_eq!(
            get(&t, "object.velocity"),
            Some(&Value::Array(vec![Value::Float(0.0)]))
        );
        assert!(!remove(&mut t, "friction"));
        assert!(!remove(&mut t, "object.velocity.5"));
        assert!(!remove(&mut t, ""));
    }
}
