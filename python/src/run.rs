//! `run`: the loop of `detumble run` (a claimed output directory, `run_with`, the pictures,
//! the finished claim) with the GIL released, into `out` or a temporary directory. The CSV
//! files are then read back into numpy columns, so the arrays are exactly the files' numbers.

use crate::controller::{PyController, Shared, Stop};
use crate::convert::json_to_py;
use crate::errors;
use crate::scenario::RawScenario;
use detumble_core::control::{BuiltController, Controller, ControllerKind, HybridParams};
use detumble_io::outdir::OutDir;
use detumble_io::run::{Outcome, RunResult};
use numpy::PyArray1;
use pyo3::exceptions::{PyBaseException, PyOSError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A CSV column: numbers, or text (the `phase` column).
enum Column {
    Numbers(Vec<f64>),
    Text(Vec<String>),
}

/// Reads a run's CSV file into named columns. Fields as `RowWriter` writes them: empty is
/// NaN ("not applicable"), `inf`/`-inf`, else a shortest round-trip float; `phase` is text.
fn read_csv(path: &Path) -> Result<Vec<(String, Column)>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .ok_or_else(|| format!("{}: empty file", path.display()))?
        .split(',')
        .map(str::to_string)
        .collect();
    let mut cols: Vec<Column> = header
        .iter()
        .map(|h| {
            if h == "phase" {
                Column::Text(Vec::new())
            } else {
                Column::Numbers(Vec::new())
            }
        })
        .collect();
    for (i, line) in lines.enumerate() {
        let mut fields = line.split(',');
        for col in cols.iter_mut() {
            let field = fields.next().ok_or_else(|| {
                format!("{}:{}: fewer fields than the header", path.display(), i + 2)
            })?;
            match col {
                Column::Text(v) => v.push(field.to_string()),
                Column::Numbers(v) => v.push(match field {
                    "" => f64::NAN,
                    "inf" => f64::INFINITY,
                    "-inf" => f64::NEG_INFINITY,
                    f => f.parse().map_err(|_| {
                        format!("{}:{}: '{f}' is not a number", path.display(), i + 2)
                    })?,
                }),
            }
        }
        if fields.next().is_some() {
            return Err(format!(
                "{}:{}: more fields than the header",
                path.display(),
                i + 2
            ));
        }
    }
    Ok(header.into_iter().zip(cols).collect())
}

fn columns_to_py<'py>(
    py: Python<'py>,
    cols: Vec<(String, Column)>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let np = py.import("numpy")?;
    for (name, col) in cols {
        match col {
            Column::Numbers(v) => d.set_item(name, PyArray1::from_vec(py, v))?,
            Column::Text(v) => {
                d.set_item(name, np.call_method1("array", (PyList::new(py, v)?,))?)?
            }
        }
    }
    Ok(d)
}

/// What the controller argument asks for.
enum Chosen {
    Builtin(ControllerKind),
    Python(Py<PyAny>),
}

fn choose(sc: &RawScenario, controller: Option<&Bound<'_, PyAny>>) -> PyResult<Chosen> {
    let Some(c) = controller.filter(|c| !c.is_none()) else {
        return Ok(Chosen::Builtin(sc.sc.controller.kind));
    };
    if let Ok(name) = c.extract::<String>() {
        return name
            .parse::<ControllerKind>()
            .map(Chosen::Builtin)
            .map_err(|e| errors::value("controller", e));
    }
    if c.is_callable() {
        return Ok(Chosen::Python(c.clone().unbind()));
    }
    Err(PyTypeError::new_err(
        "controller must be None, a built-in controller's name or a callable f(measurement) -> tau",
    ))
}

/// Everything of a run that needs no Python: the result (or the output error), the CSV
/// columns, and an error of the pictures.
struct Done {
    result: RunResult,
    timeseries: Vec<(String, Column)>,
    diagnostics: Vec<(String, Column)>,
}

fn simulate(
    sc: &detumble_io::scenario::Scenario,
    controller: Box<dyn Controller>,
    params: Option<&HybridParams>,
    dir: &Path,
    pictures: bool,
    stop: &mut Stop,
) -> PyResult<Done> {
    let out = OutDir::claim(dir).map_err(errors::dir)?;
    let view = out.view();
    let result = detumble_io::run::run_with(sc, controller, params, &view, &mut [stop])
        .map_err(errors::output)?;
    if pictures {
        let drawn = detumble_viz::render_into(&view, sc, &detumble_viz::RenderOptions::default());
        match (drawn, result.summary.outcome) {
            (Ok(_), _) => {}
            // A run cut short may have too little to draw (as `detumble run`).
            (Err(_), Outcome::Invalid | Outcome::Interrupted) => {}
            (Err(e), _) => {
                return Err(PyOSError::new_err(format!(
                    "{}: pictures: {e}",
                    dir.display()
                )));
            }
        }
    }
    out.finish().map_err(errors::dir)?;
    let read = |name: &str| read_csv(&dir.join(name)).map_err(PyOSError::new_err);
    Ok(Done {
        timeseries: read("timeseries.csv")?,
        diagnostics: read("diagnostics.csv")?,
        result,
    })
}

/// Runs a scenario (see `detumble.run`). Returns `(summary, timeseries, diagnostics,
/// out_dir, error)`: `error` is the exception that stopped the run (the controller's, or
/// KeyboardInterrupt), for the caller to raise once it holds the partial result.
#[pyfunction]
#[pyo3(signature = (scenario, controller=None, out=None))]
#[allow(clippy::type_complexity)]
pub fn run<'py>(
    py: Python<'py>,
    scenario: PyRef<'py, RawScenario>,
    controller: Option<Bound<'py, PyAny>>,
    out: Option<PathBuf>,
) -> PyResult<(
    Bound<'py, PyAny>,
    Bound<'py, PyDict>,
    Bound<'py, PyDict>,
    Option<PathBuf>,
    Option<Bound<'py, PyBaseException>>,
)> {
    let sc = Arc::clone(&scenario.sc);
    let shared = Arc::new(Shared::default());
    let (built, n_telemetry) = match choose(&scenario, controller.as_ref())? {
        Chosen::Builtin(kind) => {
            let b = sc.build_controller(kind).map_err(errors::load)?;
            let n = b.controller.telemetry_names().len();
            (b, n)
        }
        Chosen::Python(f) => (
            BuiltController {
                controller: Box::new(PyController::new(
                    f,
                    sc.model.chaser.n(),
                    Arc::clone(&shared),
                )),
                params: None,
            },
            0,
        ),
    };
    sc.check_output_size(n_telemetry, false)
        .map_err(errors::load)?;
    let threading = py.import("threading")?;
    let on_main = threading
        .call_method0("current_thread")?
        .is(&threading.call_method0("main_thread")?);
    let mut stop = Stop::new(Arc::clone(&shared), on_main);
    let done = match &out {
        Some(dir) => {
            let dir = dir.clone();
            py.detach(|| {
                simulate(
                    &sc,
                    built.controller,
                    built.params.as_ref(),
                    &dir,
                    true,
                    &mut stop,
                )
            })?
        }
        None => {
            let tmp = tempfile::Builder::new()
                .prefix("detumble-run-")
                .tempdir()
                .map_err(|e| PyOSError::new_err(format!("temporary directory: {e}")))?;
            let path = tmp.path().to_path_buf();
            let done = py.detach(|| {
                simulate(
                    &sc,
                    built.controller,
                    built.params.as_ref(),
                    &path,
                    false,
                    &mut stop,
                )
            });
            drop(tmp);
            done?
        }
    };
    let summary = serde_json::to_value(&done.result.summary)
        .map_err(|e| PyOSError::new_err(format!("summary: {e}")))?;
    Ok((
        json_to_py(py, &summary, false)?,
        columns_to_py(py, done.timeseries)?,
        columns_to_py(py, done.diagnostics)?,
        out.map(|_| done.result.out_dir),
        shared.take().map(|e| e.into_value(py).into_bound(py)),
    ))
}
