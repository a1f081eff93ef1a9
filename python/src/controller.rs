//! A Python callable as a [`Controller`]: called at the control rate with the measurement as
//! a dict of numpy arrays under the `timeseries.csv` names, it returns the joint torques (an
//! array) or the command's fields (a dict). An exception (or a bad command) is kept in
//! [`Shared`], the controller stops calling Python, and the [`Stop`] observer ends the run;
//! `run` re-raises the exception once the files are written.

use detumble_core::control::{Command, Controller, End, Measurement, Phase, Status};
use detumble_core::sim::{Observer, Sample};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::collections::HashMap;
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock, PoisonError};
use std::time::{Duration, Instant};

/// What a run and its controller share: the first Python exception (from the callable, a bad
/// command, or a KeyboardInterrupt) and whether there is one.
#[derive(Default)]
pub struct Shared {
    failed: AtomicBool,
    error: Mutex<Option<PyErr>>,
}

impl Shared {
    /// Keeps `e` unless an earlier error is kept.
    pub fn fail(&self, e: PyErr) {
        let mut slot = self.error.lock().unwrap_or_else(PoisonError::into_inner);
        if slot.is_none() {
            *slot = Some(e);
        }
        self.failed.store(true, Ordering::SeqCst);
    }

    /// The kept error.
    pub fn take(&self) -> Option<PyErr> {
        self.error
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take()
    }

    fn failed(&self) -> bool {
        self.failed.load(Ordering::Relaxed)
    }
}

/// Ends the run (outcome `interrupted`) on the step after an error was kept, and, on the
/// main thread (the only one Python delivers signals to), checks for Ctrl-C every
/// [`SIGNAL_PERIOD`] (`PyErr_CheckSignals`, which runs the Python signal handlers: a
/// KeyboardInterrupt is kept like any error). It takes the GIL only for those checks, so
/// other Python threads slow a run down at most that often.
pub struct Stop {
    shared: Arc<Shared>,
    signals: bool,
    last: Instant,
}

/// How often a run on the main thread checks for Ctrl-C.
pub const SIGNAL_PERIOD: Duration = Duration::from_millis(50);

impl Stop {
    /// A stop for a run started on the main thread (`signals`) or another one.
    pub fn new(shared: Arc<Shared>, signals: bool) -> Self {
        Self {
            shared,
            signals,
            last: Instant::now(),
        }
    }
}

impl Observer for Stop {
    fn observe(&mut self, x: &Sample<'_>) -> ControlFlow<()> {
        if self.signals && x.step % 64 == 0 && self.last.elapsed() >= SIGNAL_PERIOD {
            self.last = Instant::now();
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                self.shared.fail(e);
            }
        }
        if self.shared.failed() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

/// Most distinct phase labels a process may use: each is leaked once to become the
/// `&'static str` of [`Phase::Custom`].
pub const MAX_PHASES: usize = 256;

/// The phase for a label: a built-in one for its own label (`DETUMBLE` counts as the
/// detumbling phase in the summary's checks), else a custom one, interned for the process.
fn phase(label: &str) -> Result<Phase, String> {
    for p in [
        Phase::Passive,
        Phase::Hold,
        Phase::Approach,
        Phase::Detumble,
        Phase::Finished,
        Phase::Abort,
    ] {
        if p.label() == label {
            return Ok(p);
        }
    }
    let ok = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
    if label.is_empty() || label.len() > 40 || !label.chars().all(ok) {
        return Err(format!(
            "'{label}' is not a phase label (1 to 40 letters, digits, '_' or '-')"
        ));
    }
    static LABELS: OnceLock<Mutex<HashMap<String, &'static str>>> = OnceLock::new();
    let mut map = LABELS
        .get_or_init(Default::default)
        .lock()
        .unwrap_or_else(PoisonError::into_inner);
    if let Some(s) = map.get(label) {
        return Ok(Phase::Custom(s));
    }
    if map.len() >= MAX_PHASES {
        return Err(format!(
            "'{label}': a process may use at most {MAX_PHASES} distinct phase labels"
        ));
    }
    let s: &'static str = Box::leak(label.to_string().into_boxed_str());
    map.insert(label.to_string(), s);
    Ok(Phase::Custom(s))
}

/// The phase of a Python controller that names none.
pub const DEFAULT_PHASE: &str = "PYTHON";

/// A Python callable `f(measurement: dict) -> ndarray | dict` as a controller.
pub struct PyController {
    f: Py<PyAny>,
    n: usize,
    shared: Arc<Shared>,
    phase: Phase,
    /// The command being read (committed to the plant's only when all of it is valid).
    next: Command,
}

impl PyController {
    /// Wraps `f` for a chaser with `n` joints.
    pub fn new(f: Py<PyAny>, n: usize, shared: Arc<Shared>) -> Self {
        Self {
            f,
            n,
            shared,
            phase: Phase::Custom(DEFAULT_PHASE),
            next: Command::zeros(n),
        }
    }
}

fn array<'py>(py: Python<'py>, x: &[f64]) -> Bound<'py, PyAny> {
    PyArray1::from_slice(py, x).into_any()
}

fn vec3<'py>(py: Python<'py>, v: &nalgebra::Vector3<f64>) -> Bound<'py, PyAny> {
    array(py, v.as_slice())
}

fn quat<'py>(py: Python<'py>, q: &nalgebra::UnitQuaternion<f64>) -> Bound<'py, PyAny> {
    array(py, &[q.w, q.i, q.j, q.k])
}

/// The measurement as the dict a Python controller gets (documented in `__init__.py`).
fn measurement<'py>(py: Python<'py>, m: &Measurement) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let c = &m.chaser;
    let t = &m.target;
    d.set_item(intern!(py, "t_s"), m.t)?;
    d.set_item(intern!(py, "r_b_w_m"), vec3(py, &c.r_b_w))?;
    d.set_item(intern!(py, "quat_b_w"), quat(py, &c.quat_b_w))?;
    d.set_item(intern!(py, "v_b_w_m_s"), vec3(py, &c.v_b_w))?;
    d.set_item(intern!(py, "omega_b_w_rad_s"), vec3(py, &c.omega_b_w))?;
    d.set_item(intern!(py, "q_rad"), array(py, c.q.as_slice()))?;
    d.set_item(intern!(py, "qd_rad_s"), array(py, c.qd.as_slice()))?;
    d.set_item(intern!(py, "r_t_w_m"), vec3(py, &t.r_t_w))?;
    d.set_item(intern!(py, "quat_t_w"), quat(py, &t.quat_t_w))?;
    d.set_item(intern!(py, "v_t_w_m_s"), vec3(py, &t.v_t_w))?;
    d.set_item(intern!(py, "omega_t_w_rad_s"), vec3(py, &t.omega_t_w))?;
    d.set_item(intern!(py, "f_c_w_n"), vec3(py, &(-m.f_tip_w)))?;
    d.set_item(intern!(py, "f_tip_w_n"), vec3(py, &m.f_tip_w))?;
    d.set_item(intern!(py, "m_tip_w_nm"), vec3(py, &m.m_tip_w))?;
    Ok(d)
}

fn bad(key: &str, reason: String) -> PyErr {
    PyValueError::new_err(format!("controller returned field '{key}': {reason}"))
}

/// `len` finite numbers from `obj` (a numpy float64 array read directly, else any sequence).
fn numbers(obj: &Bound<'_, PyAny>, key: &str, len: usize, out: &mut [f64]) -> PyResult<()> {
    let v: Vec<f64> = match obj.cast::<PyArray1<f64>>() {
        Ok(a) => a.to_vec().map_err(|e| bad(key, e.to_string()))?,
        Err(_) => crate::convert::py_to_json_numbers(obj)
            .ok()
            .and_then(|v| {
                v.as_array()
                    .and_then(|a| a.iter().map(serde_json::Value::as_f64).collect())
            })
            .ok_or_else(|| bad(key, "must be a sequence of finite numbers".into()))?,
    };
    if v.len() != len {
        return Err(bad(
            key,
            format!("has {} entries, it must have {len}", v.len()),
        ));
    }
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(bad(
            key,
            format!("entry {i} must be a finite number (got {x})"),
        ));
    }
    out.copy_from_slice(&v);
    Ok(())
}

fn text(obj: &Bound<'_, PyAny>, key: &str) -> PyResult<String> {
    if !obj.is_instance_of::<PyString>() {
        return Err(bad(key, "must be a string".into()));
    }
    obj.extract::<String>()
}

impl PyController {
    /// Reads the callable's return value into `cmd`; the phase and end it reports.
    fn read(
        &self,
        r: &Bound<'_, PyAny>,
        cmd: &mut Command,
    ) -> PyResult<(Option<Phase>, Option<End>)> {
        let Ok(d) = r.cast::<PyDict>() else {
            numbers(r, "tau", self.n, cmd.tau.as_mut_slice())?;
            return Ok((None, None));
        };
        let mut phase_out = None;
        let (mut end, mut reason) = (None, None);
        let mut has_tau = false;
        for (k, v) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| PyValueError::new_err("controller returned a non-string key"))?;
            match key.as_str() {
                "tau" => {
                    numbers(&v, "tau", self.n, cmd.tau.as_mut_slice())?;
                    has_tau = true;
                }
                "base_force_w_n" => numbers(&v, &key, 3, cmd.base_force_w.as_mut_slice())?,
                "base_torque_w_nm" => numbers(&v, &key, 3, cmd.base_torque_w.as_mut_slice())?,
                "wheel_torque_b_nm" => numbers(&v, &key, 3, cmd.wheel_torque_b.as_mut_slice())?,
                "phase" => phase_out = Some(phase(&text(&v, &key)?).map_err(|e| bad(&key, e))?),
                "end" => end = Some(text(&v, &key)?),
                "reason" => reason = Some(text(&v, &key)?),
                _ => {
                    return Err(PyValueError::new_err(format!(
                        "controller returned unknown field '{key}' (known: tau, base_force_w_n, base_torque_w_nm, wheel_torque_b_nm, phase, end, reason)"
                    )));
                }
            }
        }
        if !has_tau {
            return Err(bad(
                "tau",
                "is missing (the joint torques, N m or N)".into(),
            ));
        }
        let why = || {
            reason
                .clone()
                .unwrap_or_else(|| "reported by the Python controller".into())
        };
        let end = match end.as_deref() {
            None => None,
            Some("finished") => Some(End::Finished),
            Some("stalled") => Some(End::Stalled(why())),
            Some("aborted") => Some(End::Aborted(why())),
            Some(other) => {
                return Err(bad(
                    "end",
                    format!("'{other}' is not one of finished, stalled, aborted"),
                ));
            }
        };
        Ok((phase_out, end))
    }

    /// Calls the callable; on success the command it returned is in `cmd` (fields it does
    /// not give are zero), on an error `cmd` is left as it was.
    fn call(&mut self, m: &Measurement, cmd: &mut Command) -> PyResult<Option<End>> {
        Python::attach(|py| {
            py.check_signals()?;
            let arg = measurement(py, m)?;
            let r = self.f.bind(py).call1((arg,))?;
            let mut next = std::mem::replace(&mut self.next, Command::zeros(0));
            next.tau.fill(0.0);
            next.base_force_w.fill(0.0);
            next.base_torque_w.fill(0.0);
            next.wheel_torque_b.fill(0.0);
            let read = self.read(&r, &mut next);
            if read.is_ok() {
                std::mem::swap(cmd, &mut next);
            }
            self.next = next;
            let (p, end) = read?;
            if let Some(p) = p {
                self.phase = p;
            }
            Ok(end)
        })
    }
}

impl Controller for PyController {
    fn name(&self) -> &str {
        "python"
    }

    fn update(&mut self, m: &Measurement, cmd: &mut Command) -> Status {
        if self.shared.failed() {
            return Status::running(self.phase);
        }
        match self.call(m, cmd) {
            Ok(end) => Status {
                phase: self.phase,
                end,
            },
            Err(e) => {
                self.shared.fail(e);
                Status::running(self.phase)
            }
        }
    }
}
