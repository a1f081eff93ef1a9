//! `sweep`: the campaign of `detumble sweep` (load, validate every run, the runs on a thread
//! pool, optionally the tables, plots and kept run directories of `--out`) with the GIL
//! released, the results table returned as numpy columns. The rows are the
//! [`detumble_io::campaign`] cells `results.csv` is written from, so the two agree exactly.
//! `read_results`: the table of a campaign directory (a sweep's, a merge's) the same way.

use crate::errors;
use detumble_io::campaign::results::Part;
use detumble_io::campaign::runs::{RunOptions, run_all};
use detumble_io::campaign::{Campaign, Cell, ColKind, Table, results, write_tables};
use detumble_io::outdir::{OutDir, OutView};
use detumble_io::run::OutputError;
use detumble_io::scenario::{ControllerKind, MAX_OUTPUT_BYTES};
use numpy::PyArray1;
use pyo3::exceptions::{PyBaseException, PyOSError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;

/// How often a sweep on the main thread checks for Ctrl-C.
const SIGNAL_PERIOD: std::time::Duration = crate::controller::SIGNAL_PERIOD;

/// What the sweep gave, before any Python object is made.
struct Done {
    table: Table,
    interrupted: bool,
}

/// The options of one sweep (the CLI's but `--shard`, `--only`, `--quiet`).
struct Options {
    jobs: usize,
    out: Option<PathBuf>,
    keep: bool,
}

fn output(e: OutputError) -> PyErr {
    errors::output(e)
}

/// The tables and plots of `detumble sweep --out` into the claimed `view`.
fn outputs(view: &OutView<'_>, c: &Campaign, table: &Table) -> PyResult<()> {
    let info = c.info(Part::All, table.rows.len() as u64);
    let stats = write_tables(view, &info, table).map_err(output)?;
    for f in detumble_viz::campaign::plot_files(&stats) {
        view.file(&f).map_err(errors::dir)?;
    }
    detumble_viz::campaign::campaign_plots(&stats, &view.path().join("plots"))
        .map_err(|e| PyOSError::new_err(format!("{}: plots: {e}", view.path().display())))?;
    Ok(())
}

/// The runs (and, with `out`, the files), waiting on the calling thread: `wait` is called
/// with the flag that stops the runs, and returns once the runs are done.
fn simulate(
    c: &Campaign,
    o: &Options,
    stop: &AtomicBool,
    wait: impl FnOnce(&mpsc::Receiver<()>),
) -> PyResult<Done> {
    let indices: Vec<u64> = (0..c.plan.total()).collect();
    let dir = o
        .out
        .as_deref()
        .map(OutDir::claim)
        .transpose()
        .map_err(errors::dir)?;
    let view = dir.as_ref().map(OutDir::view);
    let opts = RunOptions {
        jobs: o.jobs,
        keep: view.as_ref().filter(|_| o.keep),
        interrupt: Some(stop),
    };
    let (tx, rx) = mpsc::channel();
    let done = std::thread::scope(|s| {
        let worker = s.spawn(|| {
            let r = run_all(c, &indices, &opts, &|_| {});
            let _ = tx.send(());
            r
        });
        wait(&rx);
        worker.join()
    })
    .map_err(|_| PyOSError::new_err("the campaign's runs panicked"))?
    .map_err(output)?;
    let table = Table {
        columns: results::columns(&c.def),
        rows: done.rows,
    };
    if let Some(view) = &view {
        outputs(view, c, &table)?;
    }
    drop(view);
    if let Some(dir) = dir {
        dir.finish().map_err(errors::dir)?;
    }
    Ok(Done {
        table,
        interrupted: done.interrupted,
    })
}

/// A column of cells as a numpy array of its type: `int64`, `float64` (NaN for an empty
/// cell), `bool`, or `str` (empty for an empty cell, as in `results.csv`). An `int64` or
/// `bool` column with empty cells (the measures of a run that failed) is a masked array.
fn column<'py, 'a>(
    py: Python<'py>,
    kind: ColKind,
    cells: impl Iterator<Item = &'a Cell>,
) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    let masked = |data: Bound<'py, PyAny>, mask: Vec<bool>| -> PyResult<Bound<'py, PyAny>> {
        if mask.iter().any(|m| *m) {
            let kw = PyDict::new(py);
            kw.set_item("mask", PyArray1::from_vec(py, mask))?;
            np.getattr("ma")?
                .getattr("masked_array")?
                .call((data,), Some(&kw))
        } else {
            Ok(data)
        }
    };
    Ok(match kind {
        ColKind::Float => {
            let v: Vec<f64> = cells.map(|c| c.as_f64().unwrap_or(f64::NAN)).collect();
            PyArray1::from_vec(py, v).into_any()
        }
        ColKind::Int => {
            let (v, mask): (Vec<i64>, Vec<bool>) = cells
                .map(|c| match c {
                    Cell::Int(i) => (*i, false),
                    _ => (0, true),
                })
                .unzip();
            masked(PyArray1::from_vec(py, v).into_any(), mask)?
        }
        ColKind::Bool => {
            let (v, mask): (Vec<bool>, Vec<bool>) = cells
                .map(|c| match c {
                    Cell::Bool(b) => (*b, false),
                    _ => (false, true),
                })
                .unzip();
            masked(PyArray1::from_vec(py, v).into_any(), mask)?
        }
        ColKind::Text => {
            let v: Vec<String> = cells.map(Cell::text).collect();
            let kw = PyDict::new(py);
            kw.set_item("dtype", "str")?;
            np.call_method("array", (PyList::new(py, v)?,), Some(&kw))?
        }
    })
}

fn table_to_py<'py>(py: Python<'py>, t: &Table) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (j, c) in t.columns.iter().enumerate() {
        d.set_item(&c.name, column(py, c.kind, t.rows.iter().map(|r| &r[j]))?)?;
    }
    Ok(d)
}

fn on_main_thread(py: Python<'_>) -> PyResult<bool> {
    let threading = py.import("threading")?;
    Ok(threading
        .call_method0("current_thread")?
        .is(&threading.call_method0("main_thread")?))
}

/// Runs a campaign (see `detumble.sweep`). Returns `(table, interrupted, error)`: `error` is
/// the KeyboardInterrupt that stopped it, for the caller to raise with the partial table.
#[pyfunction]
#[pyo3(signature = (campaign, jobs=None, controller=None, out=None, keep_timeseries=false, allow_large=false))]
#[allow(clippy::type_complexity)]
pub fn sweep<'py>(
    py: Python<'py>,
    campaign: PathBuf,
    jobs: Option<Bound<'py, PyAny>>,
    controller: Option<Bound<'py, PyAny>>,
    out: Option<PathBuf>,
    keep_timeseries: bool,
    allow_large: bool,
) -> PyResult<(
    Bound<'py, PyDict>,
    bool,
    Option<Bound<'py, PyBaseException>>,
)> {
    let kind = match controller.filter(|c| !c.is_none()) {
        None => None,
        Some(c) => {
            let name: String = c.extract().map_err(|_| {
                PyTypeError::new_err(
                    "controller must be None or a built-in controller's name (a campaign's runs go in parallel threads, without Python)",
                )
            })?;
            Some(
                name.parse::<ControllerKind>()
                    .map_err(|e| errors::value("controller", e))?,
            )
        }
    };
    let jobs = match jobs.filter(|j| !j.is_none()) {
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
        Some(j) => {
            let j: i64 = j
                .extract()
                .map_err(|_| PyTypeError::new_err("jobs must be None or an int"))?;
            if j < 1 {
                return Err(errors::value("jobs", format!("must be >= 1 (got {j})")));
            }
            j as usize
        }
    };
    if keep_timeseries && out.is_none() {
        return Err(errors::value(
            "keep_timeseries",
            "needs out= (the runs' files go to out/runs/K/)",
        ));
    }
    let on_main = on_main_thread(py)?;
    let path = campaign;
    let c = py
        .detach(move || -> PyResult<Campaign> {
            let c = Campaign::load(&path, kind).map_err(errors::load)?;
            let indices: Vec<u64> = (0..c.plan.total()).collect();
            let bytes = c.validate(jobs, &indices).map_err(errors::load)?;
            if keep_timeseries && bytes > MAX_OUTPUT_BYTES && !allow_large {
                return Err(errors::value(
                    "keep_timeseries",
                    format!(
                        "the runs would write about {:.1} GB of CSV (limit {:.0} GB); raise sim.log_every, run fewer, or pass allow_large=True",
                        bytes / 1e9,
                        MAX_OUTPUT_BYTES / 1e9
                    ),
                ));
            }
            Ok(c)
        })?;
    let opts = Options {
        jobs,
        out,
        keep: keep_timeseries,
    };
    let stop = AtomicBool::new(false);
    let mut error: Option<PyErr> = None;
    let done = py.detach(|| {
        simulate(&c, &opts, &stop, |rx| {
            if !on_main {
                let _ = rx.recv();
                return;
            }
            // Python delivers signals to the main thread only: check them while waiting.
            while let Err(mpsc::RecvTimeoutError::Timeout) = rx.recv_timeout(SIGNAL_PERIOD) {
                if error.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        error = Some(e);
                        stop.store(true, Ordering::SeqCst);
                    }
                }
            }
        })
    })?;
    let table = table_to_py(py, &done.table)?;
    Ok((
        table,
        done.interrupted,
        error.map(|e| e.into_value(py).into_bound(py)),
    ))
}

/// The results table of a campaign directory (`campaign.json` and `results.csv`, as
/// `detumble merge` reads them), as `sweep` returns it.
#[pyfunction]
pub fn read_results(py: Python<'_>, dir: PathBuf) -> PyResult<Bound<'_, PyDict>> {
    let r = py
        .detach(move || detumble_io::campaign::merge::read_dir(&dir))
        .map_err(errors::load)?;
    table_to_py(py, &r.table)
}
