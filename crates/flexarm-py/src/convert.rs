//! Values across the boundary: TOML ↔ Python (scenarios), JSON → Python (the CLI's
//! JSON outputs, built by the same serde code so that the dicts equal them), and f64
//! columns as `bytearray`s that NumPy views without a copy.

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyByteArray, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::Value as Json;
use toml::Value as Toml;

/// A TOML value as a Python object (a table as a dict, an array as a list).
pub fn toml_to_py<'py>(py: Python<'py>, v: &Toml) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Toml::String(s) => PyString::new(py, s).into_any(),
        Toml::Integer(i) => i.into_pyobject(py)?.into_any(),
        Toml::Float(f) => PyFloat::new(py, *f).into_any(),
        Toml::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        Toml::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        Toml::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(toml_to_py(py, item)?)?;
            }
            list.into_any()
        }
        Toml::Table(t) => table_to_py(py, t)?.into_any(),
    })
}

/// A TOML table as a dict.
pub fn table_to_py<'py>(py: Python<'py>, t: &toml::Table) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in t {
        d.set_item(k, toml_to_py(py, v)?)?;
    }
    Ok(d)
}

/// A Python object as a TOML value; `key` (the dotted path) names it in errors.
/// Accepted: bool, int, float, str, dict with str keys, list, tuple, and NumPy arrays
/// and scalars (through their `tolist()`).
pub fn py_to_toml(obj: &Bound<'_, PyAny>, key: &str) -> PyResult<Toml> {
    let at = |what: &str| {
        if key.is_empty() {
            what.to_string()
        } else {
            format!("{key}: {what}")
        }
    };
    if obj.is_instance_of::<PyBool>() {
        return Ok(Toml::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(Toml::Float(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return obj
            .extract::<i64>()
            .map(Toml::Integer)
            .map_err(|_| PyValueError::new_err(at("integer out of the range of a TOML integer")));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Toml::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        return Ok(Toml::Table(dict_to_table(d, key)?));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let items = obj
            .try_iter()?
            .enumerate()
            .map(|(i, item)| py_to_toml(&item?, &join(key, &i.to_string())))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(Toml::Array(items));
    }
    if obj.hasattr("tolist")? && !obj.is_none() {
        let plain = obj.call_method0("tolist")?;
        if !plain.is(obj) {
            return py_to_toml(&plain, key);
        }
    }
    let type_name = obj.get_type().name()?.to_string();
    Err(PyTypeError::new_err(at(&format!(
        "a {type_name} has no scenario form (expected a number, a string, a bool, a list or a dict)"
    ))))
}

/// A dict as a TOML table; `key` is its dotted path ("" at the root).
pub fn dict_to_table(d: &Bound<'_, PyDict>, key: &str) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let Ok(name) = k.cast::<PyString>() else {
            let type_name = k.get_type().name()?.to_string();
            let where_ = if key.is_empty() { "the scenario" } else { key };
            return Err(PyTypeError::new_err(format!(
                "{where_}: keys must be strings, found a {type_name}"
            )));
        };
        let name = name.to_cow()?.into_owned();
        let value = py_to_toml(&v, &join(key, &name))?;
        t.insert(name, value);
    }
    Ok(t)
}

fn join(parent: &str, key: &str) -> String {
    if parent.is_empty() {
        key.to_string()
    } else {
        format!("{parent}.{key}")
    }
}

/// A JSON value as a Python object (null as None, integers as int).
pub fn json_to_py<'py>(py: Python<'py>, v: &Json) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Json::Null => py.None().into_bound(py),
        Json::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Json::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN)).into_any(),
        },
        Json::String(s) => PyString::new(py, s).into_any(),
        Json::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(json_to_py(py, item)?)?;
            }
            list.into_any()
        }
        Json::Object(map) => {
            let d = PyDict::new(py);
            for (k, v) in map {
                d.set_item(k, json_to_py(py, v)?)?;
            }
            d.into_any()
        }
    })
}

/// A serializable library value as the dict of its JSON (as the CLI writes it).
pub fn to_py<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let json = serde_json::to_value(value)
        .map_err(|e| crate::errors::SolverError::new_err(format!("cannot convert: {e}")))?;
    json_to_py(py, &json)
}

/// `n` values as the native-endian bytes of an f64 array (NumPy's `frombuffer` views it).
pub fn f64_column<'py>(
    py: Python<'py>,
    n: usize,
    value: impl Fn(usize) -> f64,
) -> PyResult<Bound<'py, PyByteArray>> {
    PyByteArray::new_with(py, n * 8, |buf| {
        for (i, chunk) in buf.chunks_exact_mut(8).enumerate() {
            chunk.copy_from_slice(&value(i).to_ne_bytes());
        }
        Ok(())
    })
}

/// `n` values as the native-endian bytes of an i64 array.
pub fn i64_column<'py>(
    py: Python<'py>,
    n: usize,
    value: impl Fn(usize) -> i64,
) -> PyResult<Bound<'py, PyByteArray>> {
    PyByteArray::new_with(py, n * 8, |buf| {
        for (i, chunk) in buf.chunks_exact_mut(8).enumerate() {
            chunk.copy_from_slice(&value(i).to_ne_bytes());
        }
        Ok(())
    })
}

/// `n` booleans as bytes 0/1 (a NumPy bool array's memory).
pub fn bool_column<'py>(
    py: Python<'py>,
    n: usize,
    value: impl Fn(usize) -> bool,
) -> PyResult<Bound<'py, PyByteArray>> {
    PyByteArray::new_with(py, n, |buf| {
        for (i, b) in buf.iter_mut().enumerate() {
            *b = u8::from(value(i));
        }
        Ok(())
    })
}
