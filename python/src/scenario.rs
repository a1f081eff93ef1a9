//! `load_scenario` and the scenario behind `detumble.Scenario`: the validated Rust
//! [`Scenario`], its file and edits, and the document they make (the TOML as a dict).

use crate::convert::{py_to_toml, table_to_py, toml_to_py};
use crate::errors;
use detumble_io::LoadError;
use detumble_io::scenario::{Scenario, load_scenario_with};
use pyo3::exceptions::{PyKeyError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A loaded, validated scenario (wrapped by ``detumble.Scenario``, a read-only mapping).
#[pyclass(module = "detumble._detumble", frozen)]
pub struct RawScenario {
    pub(crate) sc: Arc<Scenario>,
    path: PathBuf,
    edits: Vec<(String, toml::Value)>,
    doc: toml::Table,
}

/// The scenario document with the edits applied (as `load_scenario_with` applies them).
fn document(path: &Path, file: &str, edits: &[(String, toml::Value)]) -> PyResult<toml::Table> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        errors::load(LoadError::Read {
            file: file.into(),
            reason: e.to_string(),
        })
    })?;
    let mut doc: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| errors::value(file, e.message()))?;
    for (k, v) in edits {
        detumble_io::edit::set(&mut doc, k, v.clone()).map_err(|r| errors::value(k, r))?;
    }
    Ok(doc)
}

/// The last key of a dotted path, without indices (`omega_deg_s` of
/// `target.initial.omega_deg_s[2]`).
fn leaf(path: &str) -> &str {
    let last = path.rsplit('.').next().unwrap_or(path);
    last.split('[').next().unwrap_or(last)
}

/// An error of a load with edits, naming the edit it comes from: a schema error (an unknown
/// key, a wrong type) names at most the key's last part, so the edit is found as the first
/// whose addition breaks the load (the file alone loads), else as the one whose last part
/// the error quotes as the unknown field.
fn edit_error(e: LoadError, path: &Path, edits: &[(String, toml::Value)]) -> PyErr {
    if let LoadError::Syntax { location, reason } = &e {
        let file_loads = !edits.is_empty() && detumble_io::scenario::load_scenario(path).is_ok();
        if let Some(i) = (1..=edits.len())
            .filter(|_| file_loads)
            .find(|&i| load_scenario_with(path, &edits[..i]).is_err())
        {
            return errors::value(location, format!("field '{}': {reason}", edits[i - 1].0));
        }
        // "unknown field `x`, expected one of `a`, `b`": only the part before the list.
        let named = reason.split(", expected").next().unwrap_or(reason);
        if let Some((k, _)) = edits
            .iter()
            .rev()
            .find(|(k, _)| named.contains(&format!("`{}`", leaf(k))))
        {
            return errors::value(location, format!("field '{k}': {reason}"));
        }
    }
    errors::load(e)
}

fn load(py: Python<'_>, path: PathBuf, edits: Vec<(String, toml::Value)>) -> PyResult<RawScenario> {
    let (sc, path, edits) = py.detach(move || {
        let r = load_scenario_with(&path, &edits);
        (r, path, edits)
    });
    let sc = sc.map_err(|e| edit_error(e, &path, &edits))?;
    let doc = document(&path, &sc.file, &edits)?;
    Ok(RawScenario {
        sc: Arc::new(sc),
        path,
        edits,
        doc,
    })
}

/// Loads and validates a scenario TOML file (files it names are relative to it). Raises
/// ``FileNotFoundError`` or ``ValueError`` with the message of ``detumble run``.
#[pyfunction]
pub fn load_scenario(py: Python<'_>, path: PathBuf) -> PyResult<RawScenario> {
    load(py, path, Vec::new())
}

/// One step of a dotted path.
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

fn steps(path: &str) -> Option<Vec<Step<'_>>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (name, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if name.is_empty() {
            return None;
        }
        out.push(Step::Key(name));
        while let Some(r) = rest.strip_prefix('[') {
            let close = r.find(']')?;
            out.push(Step::Index(r[..close].parse().ok()?));
            rest = &r[close + 1..];
        }
        if !rest.is_empty() {
            return None;
        }
    }
    Some(out)
}

#[pymethods]
impl RawScenario {
    /// A copy with ``edits`` (dotted key path -> value) applied to the file's document, then
    /// loaded and validated again: the paths of campaigns, e.g.
    /// ``{"target.initial.omega_deg_s[2]": 3.0, "contact.stiffness_n_m": 2e4}``. Edits add to
    /// the ones this scenario already has; a list of (key, value) pairs is applied in its
    /// order. Raises ``ValueError`` naming the key.
    fn with_(&self, py: Python<'_>, edits: &Bound<'_, PyAny>) -> PyResult<RawScenario> {
        let pairs: Vec<(Bound<'_, PyAny>, Bound<'_, PyAny>)> = match edits.cast::<PyDict>() {
            Ok(d) => d.iter().collect(),
            Err(_) => edits.extract().map_err(|_| {
                PyTypeError::new_err(
                    "edits must be a dict of dotted key -> value (or a list of such pairs)",
                )
            })?,
        };
        let mut all = self.edits.clone();
        for (k, v) in pairs {
            let key: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err("edit keys must be strings"))?;
            let val = py_to_toml(&v).map_err(|b| crate::convert::bad_key("", &key, b))?;
            all.push((key, val));
        }
        load(py, self.path.clone(), all)
    }

    /// The document (the TOML file with the edits applied) as nested dicts and lists.
    fn document<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        table_to_py(py, &self.doc)
    }

    /// The value at a dotted path of the document (``"target.initial.omega_deg_s[2]"``).
    /// Raises ``KeyError`` when the document does not set it.
    fn lookup<'py>(&self, py: Python<'py>, path: &str) -> PyResult<Bound<'py, PyAny>> {
        let missing = || PyKeyError::new_err(path.to_string());
        let mut cur: Option<&toml::Value> = None;
        for s in steps(path).ok_or_else(missing)? {
            cur = match (s, cur) {
                (Step::Key(k), None) => self.doc.get(k),
                (Step::Key(k), Some(v)) => v.as_table().and_then(|t| t.get(k)),
                (Step::Index(i), Some(v)) => v.as_array().and_then(|a| a.get(i)),
                (Step::Index(_), None) => None,
            };
            if cur.is_none() {
                return Err(missing());
            }
        }
        toml_to_py(py, cur.ok_or_else(missing)?)
    }

    /// The edits applied so far, in order, as (dotted path, value) pairs.
    #[getter]
    fn edits<'py>(&self, py: Python<'py>) -> PyResult<Vec<(String, Bound<'py, PyAny>)>> {
        self.edits
            .iter()
            .map(|(k, v)| Ok((k.clone(), toml_to_py(py, v)?)))
            .collect()
    }

    /// The scenario file.
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// The scenario's name (``name =``, else the file stem).
    #[getter]
    fn name(&self) -> &str {
        &self.sc.name
    }

    /// The built-in controller the scenario names (``[controller] kind``).
    #[getter]
    fn controller(&self) -> &'static str {
        self.sc.controller.kind.name()
    }

    /// Integration step, s.
    #[getter]
    fn dt_s(&self) -> f64 {
        self.sc.settings.dt
    }

    /// Simulated duration, s.
    #[getter]
    fn duration_s(&self) -> f64 {
        self.sc.settings.duration
    }

    /// Control period (the rate a controller is called at), s.
    #[getter]
    fn control_period_s(&self) -> f64 {
        self.sc.settings.control_period()
    }

    /// A row of the CSV files every ``log_every`` steps.
    #[getter]
    fn log_every(&self) -> usize {
        self.sc.settings.log_every
    }

    /// Number of integration steps.
    #[getter]
    fn steps(&self) -> u64 {
        self.sc.settings.steps()
    }

    /// The chaser's joint count n.
    #[getter]
    fn n_joints(&self) -> usize {
        self.sc.model.chaser.n()
    }

    /// The chaser's joint names, base to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.sc
            .model
            .chaser
            .joints
            .iter()
            .map(|j| j.name.clone())
            .collect()
    }

    /// Accuracy warnings found at load.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.sc.warnings.clone()
    }
}
