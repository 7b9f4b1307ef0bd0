//! Values from Rust to Python: JSON reports and TOML config values.
//!
//! The JSON rule ([`json`]): an object becomes a `dict` (keys in order); an array whose elements
//! are all numbers becomes a 1-D numpy array (int64 when every element is an integer that fits,
//! else float64); a non-empty array of such arrays, all of one length, becomes a 2-D array
//! (`(rows, columns)`, C order); an empty array and any other array become a `list` (of values
//! converted by the same rule); strings, booleans and numbers become `str`, `bool`, `int` or
//! `float`, and `null` becomes `None`.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use pyo3::IntoPyObjectExt;
use serde_json::Value;

/// The numbers of `items` if every one is a number: as integers if all are, else as floats.
enum Numbers {
    Int(Vec<i64>),
    Float(Vec<f64>),
}

fn numbers(items: &[Value]) -> Option<Numbers> {
    if items.is_empty() || !items.iter().all(Value::is_number) {
        return None;
    }
    if items.iter().all(Value::is_i64) {
        return Some(Numbers::Int(
            items.iter().filter_map(Value::as_i64).collect(),
        ));
    }
    Some(Numbers::Float(
        items
            .iter()
            .map(|v| v.as_f64().unwrap_or(f64::NAN))
            .collect(),
    ))
}

/// A rectangular array of number arrays as rows.
fn rows(items: &[Value]) -> Option<Numbers> {
    let first = items.first()?.as_array()?;
    let width = first.len();
    let mut ints = Vec::new();
    let mut floats = Vec::new();
    let mut all_int = true;
    for item in items {
        let row = item.as_array().filter(|r| r.len() == width)?;
        match numbers(row)? {
            Numbers::Int(v) => {
                floats.extend(v.iter().map(|&x| x as f64));
                ints.extend(v);
            }
            Numbers::Float(v) => {
                all_int = false;
                floats.extend(v);
            }
        }
    }
    // The flat row-major values; the caller reshapes by `width`.
    Some(if all_int {
        Numbers::Int(ints)
    } else {
        Numbers::Float(floats)
    })
}

/// `value` as a Python object, by the rule of the module docs.
pub fn json(py: Python<'_>, value: &Value) -> PyResult<PyObject> {
    match value {
        Value::Null => Ok(py.None()),
        Value::Bool(b) => b.into_py_any(py),
        Value::Number(n) => {
            if let Some(i) = n.as_i64() {
                i.into_py_any(py)
            } else if let Some(u) = n.as_u64() {
                u.into_py_any(py)
            } else {
                n.as_f64().unwrap_or(f64::NAN).into_py_any(py)
            }
        }
        Value::String(s) => s.into_py_any(py),
        Value::Array(items) => {
            if let Some(n) = numbers(items) {
                return match n {
                    Numbers::Int(v) => PyArray1::from_vec(py, v).into_py_any(py),
                    Numbers::Float(v) => PyArray1::from_vec(py, v).into_py_any(py),
                };
            }
            if let Some(n) = rows(items) {
                let shape = [items.len(), items[0].as_array().map_or(0, Vec::len)];
                return match n {
                    Numbers::Int(v) => reshape(PyArray1::from_vec(py, v).into_any(), shape),
                    Numbers::Float(v) => reshape(PyArray1::from_vec(py, v).into_any(), shape),
                };
            }
            let list = PyList::empty(py);
            for item in items {
                list.append(json(py, item)?)?;
            }
            list.into_py_any(py)
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(k, json(py, v)?)?;
            }
            dict.into_py_any(py)
        }
    }
}

/// A 1-D array reshaped to `shape` (a view: no copy).
fn reshape(array: Bound<'_, PyAny>, shape: [usize; 2]) -> PyResult<PyObject> {
    Ok(array
        .call_method1("reshape", ((shape[0], shape[1]),))?
        .unbind())
}

/// A TOML value as a Python object: integers, floats, strings and booleans as themselves, arrays
/// as lists, tables as dicts, dates as their TOML text.
pub fn toml(py: Python<'_>, value: &toml::Value) -> PyResult<PyObject> {
    match value {
        toml::Value::String(s) => s.into_py_any(py),
        toml::Value::Integer(i) => i.into_py_any(py),
        toml::Value::Float(x) => x.into_py_any(py),
        toml::Value::Boolean(b) => b.into_py_any(py),
        toml::Value::Datetime(d) => d.to_string().into_py_any(py),
        toml::Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(toml(py, item)?)?;
            }
            list.into_py_any(py)
        }
        toml::Value::Table(t) => {
            let dict = PyDict::new(py);
            for (k, v) in t {
                dict.set_item(k, toml(py, v)?)?;
            }
            dict.into_py_any(py)
        }
    }
}
