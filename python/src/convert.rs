//! Values between Python and JSON/TOML. Python to Rust: numbers, sequences (lists, tuples,
//! numpy arrays) and, for TOML, strings, booleans and dicts, each error naming the key (and the
//! entry) it is about. Rust to Python: JSON objects as dicts in their order, arrays of numbers
//! as 1-D and arrays of such rows as 2-D float64 numpy arrays (or plain lists, as `json.load`
//! gives them), TOML tables as dicts.

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString};
use serde_json::Value;

/// Why a Python value cannot be used, as `(entry, reason)`: `entry` is the index path inside
/// the value (`[1]`, `[0][2]`, empty for the value itself).
type Bad = (String, String);

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map_or_else(|_| "?".into(), |n| n.to_string())
}

/// A numpy scalar (or the like): has `method` and no length.
fn scalar(obj: &Bound<'_, PyAny>, method: &str) -> bool {
    obj.hasattr(method).unwrap_or(false) && !obj.hasattr("__len__").unwrap_or(true)
}

/// A Python number as f64 (bool refused: `True` is no torque).
fn number(obj: &Bound<'_, PyAny>) -> Result<Option<f64>, Bad> {
    if obj.is_instance_of::<PyBool>() {
        return Err((String::new(), "must be a number (got bool)".into()));
    }
    if obj.is_instance_of::<PyFloat>() || obj.is_instance_of::<PyInt>() || scalar(obj, "__float__")
    {
        return obj
            .extract::<f64>()
            .map(Some)
            .map_err(|e| (String::new(), format!("is not a number ({e})")));
    }
    Ok(None)
}

/// The items of a sequence (list, tuple, numpy array), or None for anything else (strings,
/// dicts and numbers are not sequences here).
fn items<'py>(obj: &Bound<'py, PyAny>) -> Result<Option<Vec<Bound<'py, PyAny>>>, Bad> {
    if obj.is_instance_of::<PyString>() || obj.is_instance_of::<PyDict>() {
        return Ok(None);
    }
    // numpy arrays (and anything array-like) through their list form.
    let obj = if obj.hasattr("tolist").unwrap_or(false) && obj.hasattr("shape").unwrap_or(false) {
        obj.call_method0("tolist")
            .map_err(|e| (String::new(), format!("cannot be read as a list ({e})")))?
    } else {
        obj.clone()
    };
    if !(obj.is_instance_of::<PyList>() || obj.cast::<pyo3::types::PyTuple>().is_ok()) {
        return Ok(None);
    }
    let it = obj
        .try_iter()
        .map_err(|e| (String::new(), format!("cannot be iterated ({e})")))?;
    let mut out = Vec::new();
    for x in it {
        out.push(x.map_err(|e| (String::new(), format!("cannot be iterated ({e})")))?);
    }
    Ok(Some(out))
}

fn finite(x: f64) -> Result<f64, Bad> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err((String::new(), format!("must be a finite number (got {x})")))
    }
}

fn at(i: usize, (entry, reason): Bad) -> Bad {
    (format!("[{i}]{entry}"), reason)
}

/// A number or a (nested) sequence of finite numbers as JSON; `None` as null.
pub fn py_to_json_numbers(obj: &Bound<'_, PyAny>) -> Result<Value, Bad> {
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Some(x) = number(obj)? {
        return Ok(serde_json::Number::from_f64(finite(x)?).map_or(Value::Null, Value::Number));
    }
    match items(obj)? {
        Some(v) => v
            .iter()
            .enumerate()
            .map(|(i, x)| py_to_json_numbers(x).map_err(|b| at(i, b)))
            .collect::<Result<Vec<_>, _>>()
            .map(Value::Array),
        None => Err((
            String::new(),
            format!(
                "must be a number or a sequence of numbers (got {})",
                type_name(obj)
            ),
        )),
    }
}

/// A Python value as TOML: bool, int, finite float, str, sequences and dicts of them.
pub fn py_to_toml(obj: &Bound<'_, PyAny>) -> Result<toml::Value, Bad> {
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract::<bool>().unwrap_or(false)));
    }
    if obj.is_instance_of::<PyString>() {
        return obj
            .extract::<String>()
            .map(toml::Value::String)
            .map_err(|e| (String::new(), e.to_string()));
    }
    if obj.is_instance_of::<PyInt>() || scalar(obj, "__index__") {
        return obj
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| (String::new(), "is an integer too large for TOML".into()));
    }
    if let Some(x) = number(obj)? {
        return Ok(toml::Value::Float(finite(x)?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, v) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| (String::new(), "a table's keys must be strings".into()))?;
            let val = py_to_toml(&v).map_err(|(e, r)| (format!(".{k}{e}"), r))?;
            t.insert(k, val);
        }
        return Ok(toml::Value::Table(t));
    }
    match items(obj)? {
        Some(v) => v
            .iter()
            .enumerate()
            .map(|(i, x)| py_to_toml(x).map_err(|b| at(i, b)))
            .collect::<Result<Vec<_>, _>>()
            .map(toml::Value::Array),
        None => Err((
            String::new(),
            format!(
                "must be a number, string, boolean, sequence or dict (got {})",
                type_name(obj)
            ),
        )),
    }
}

/// `ValueError` naming `key` (and the entry): `"{prefix}field 'q': entry [1] must be ..."`.
pub fn bad_key(prefix: &str, key: &str, (entry, reason): Bad) -> PyErr {
    if entry.is_empty() {
        PyValueError::new_err(format!("{prefix}field '{key}': {reason}"))
    } else {
        PyValueError::new_err(format!("{prefix}field '{key}': entry {entry} {reason}"))
    }
}

fn numbers(v: &[Value]) -> Option<Vec<f64>> {
    v.iter().map(Value::as_f64).collect()
}

/// A JSON value as Python. With `arrays`, arrays of numbers become 1-D float64 numpy arrays
/// and arrays of equally long number rows 2-D ones (an empty array: 1-D, empty); otherwise
/// arrays are lists, as `json.load` gives them. Integers stay `int`, null is `None`.
pub fn json_to_py<'py>(py: Python<'py>, v: &Value, arrays: bool) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(a) => {
            if arrays {
                if let Some(x) = numbers(a) {
                    return Ok(PyArray1::from_vec(py, x).into_any());
                }
                let rows: Option<Vec<Vec<f64>>> = a
                    .iter()
                    .map(|r| r.as_array().and_then(|r| numbers(r)))
                    .collect();
                if let Some(rows) = rows {
                    let cols = rows.first().map_or(0, Vec::len);
                    if rows.iter().all(|r| r.len() == cols) {
                        let flat: Vec<f64> = rows.concat();
                        let m = PyArray1::from_vec(py, flat).reshape([rows.len(), cols])?;
                        let m: Bound<'py, PyArray2<f64>> = m;
                        return Ok(m.into_any());
                    }
                }
            }
            let l = PyList::empty(py);
            for x in a {
                l.append(json_to_py(py, x, arrays)?)?;
            }
            l.into_any()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, json_to_py(py, x, arrays)?)?;
            }
            d.into_any()
        }
    })
}

/// A TOML value as Python (tables as dicts, arrays as lists, datetimes as their text).
pub fn toml_to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => PyString::new(py, s).into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(x) => x.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        toml::Value::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(toml_to_py(py, x)?)?;
            }
            l.into_any()
        }
        toml::Value::Table(t) => table_to_py(py, t)?.into_any(),
    })
}

/// A TOML table as a dict, in its order.
pub fn table_to_py<'py>(py: Python<'py>, t: &toml::Table) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, x) in t {
        d.set_item(k, toml_to_py(py, x)?)?;
    }
    Ok(d)
}
