//! `detumble run`: steps a [`Scenario`] with its controller sampled once per control period
//! (zero-order hold), logs `timeseries.csv` and `diagnostics.csv` and
//! writes `summary.json` (the output contract shared by every run). Files are written under
//! temporary names and renamed when complete; a diverging run stops with a diagnostic and
//! keeps what it logged.

mod checks;
mod compare;
mod csv;
mod summary;

pub use checks::{ImpulseRelations, Monitor, impulse_relations};
pub use compare::{CompareRow, compare, comparison_csv};
pub use csv::{DIAG_HEADER, RowWriter, csv_header};

use crate::scenario::{ControllerKind, Scenario};
use detumble_core::control::task::TaskFrame;
use detumble_core::control::{Controller, HybridController, JointHold, Measurement, NoControl};
use detumble_core::sim::{self, WorldData};
use nalgebra::DVector;
use serde_json::Value;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The summary as written to `summary.json`.
    pub summary: Value,
    /// Output directory.
    pub out_dir: PathBuf,
    /// The statistics behind the summary.
    pub monitor: Monitor,
}

/// Errors of a run that are not the simulation's own (files, or a controller the scenario
/// cannot build).
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file could not be written.
    #[error("{path}: {source}")]
    Io {
        /// Path.
        path: String,
        /// OS error.
        #[source]
        source: std::io::Error,
    },
    /// The requested controller does not fit the scenario.
    #[error("{0}")]
    Controller(String),
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Writes `text` to `path` atomically ([`crate::atomic`]).
pub fn write_atomic(path: &Path, text: &str) -> Result<(), OutputError> {
    crate::atomic::write_via_temp(
        path,
        |tmp| std::fs::write(tmp, text).map_err(io_err(tmp)),
        io_err(path),
    )
}

/// A buffered file written under [`crate::atomic::temp_path`] and renamed by
/// [`Staged::commit`] (a streaming writer, so it cannot take `write_via_temp`'s closure).
struct Staged {
    tmp: PathBuf,
    dst: PathBuf,
    w: BufWriter<File>,
}

impl Staged {
    fn create(dir: &Path, name: &str) -> Result<Self, OutputError> {
        let dst = dir.join(name);
        let tmp = crate::atomic::temp_path(&dst);
        let f = File::create(&tmp).map_err(io_err(&tmp))?;
        Ok(Self {
            tmp,
            dst,
            w: BufWriter::with_capacity(1 << 16, f),
        })
    }
    fn commit(mut self) -> Result<(), OutputError> {
        self.w.flush().map_err(io_err(&self.tmp))?;
        drop(self.w);
        std::fs::rename(&self.tmp, &self.dst).map_err(io_err(&self.dst))
    }
}

/// Builds the controller `kind` for a scenario.
pub fn controller_for(
    sc: &Scenario,
    kind: ControllerKind,
) -> Result<Box<dyn Controller>, OutputError> {
    let n = sc.model.chaser.n();
    let hybrid = |kind: ControllerKind| -> Result<Box<dyn Controller>, OutputError> {
        let mut cfg = sc.controller.hybrid.clone().ok_or_else(|| {
            OutputError::Controller(format!(
                "scenario '{}' has no [controller.task] section; controller '{}' needs a contact point and normal",
                sc.name,
                kind.name()
            ))
        })?;
        cfg.strategy = match kind {
            ControllerKind::Pid => detumble_core::control::Strategy::StiffPid,
            ControllerKind::Impedance => detumble_core::control::Strategy::InertialImpedance,
            _ => detumble_core::control::Strategy::Hybrid,
        };
        HybridController::new(&sc.model.chaser, cfg)
            .map(|c| Box::new(c) as Box<dyn Controller>)
            .map_err(|e| OutputError::Controller(format!("scenario '{}': {e}", sc.name)))
    };
    Ok(match kind {
        ControllerKind::None => Box::new(NoControl),
        ControllerKind::JointHold => Box::new(JointHold {
            q0: sc.initial.chaser.q.clone(),
            kp: DVector::from_element(n, sc.controller.hold_gains.0),
            kd: DVector::from_element(n, sc.controller.hold_gains.1),
        }),
        k => hybrid(k)?,
    })
}

/// The scenario's task frame (for measuring tracking errors of any controller).
pub fn task_frame(sc: &Scenario) -> Option<TaskFrame> {
    let c = sc.controller.hybrid.as_ref()?;
    TaskFrame::new(
        c.contact_point_t,
        c.normal_t,
        nalgebra::Vector3::z(),
        c.approach_axis_e,
        c.tip_radius,
    )
    .or_else(|| {
        TaskFrame::new(
            c.contact_point_t,
            c.normal_t,
            nalgebra::Vector3::x(),
            c.approach_axis_e,
            c.tip_radius,
        )
    })
}

/// Runs a scenario with controller `kind` into `out_dir`. `progress` is called with the
/// fraction done now and then.
pub fn run(
    sc: &Scenario,
    kind: ControllerKind,
    out_dir: &Path,
    mut progress: impl FnMut(f64),
) -> Result<RunResult, OutputError> {
    let mut ctrl = controller_for(sc, kind)?;
    std::fs::create_dir_all(out_dir).map_err(io_err(out_dir))?;
    let mut csv = Staged::create(out_dir, "timeseries.csv")?;
    writeln!(csv.w, "{}", csv_header(sc.model.chaser.n()).join(",")).map_err(io_err(&csv.tmp))?;
    let mut diag = Staged::create(out_dir, "diagnostics.csv")?;
    writeln!(diag.w, "{DIAG_HEADER}").map_err(io_err(&diag.tmp))?;

    let model = &sc.model;
    let mut s = sc.initial.clone();
    let mut d = WorldData::new(model, &s);
    let mut tau = DVector::zeros(model.chaser.n());
    let mut o = sim::observe(model, &mut d, &s);
    let mut mon = Monitor::new(&s, &o, task_frame(sc));
    let steps = (sc.duration / sc.dt).round() as usize;
    let mut sim_error: Option<String> = None;
    let started = Instant::now();
    let mut rows = RowWriter::default();
    let mut diag_rows = RowWriter::default();
    for k in 0..steps {
        if k % sc.control_every == 0 {
            ctrl.update(
                &Measurement {
                    state: &s,
                    contact_force_w: o.contact.force_on_tip_w,
                },
                &mut tau,
            );
        }
        let phase = ctrl.phase();
        if k % sc.log_every == 0 {
            rows.state_row(&mut csv.w, phase, &s, &tau, &o)
                .map_err(io_err(&csv.tmp))?;
            diag_rows
                .diag_row(&mut diag.w, &s, phase, ctrl.telemetry().as_ref())
                .map_err(io_err(&diag.tmp))?;
        }
        if let Err(e) = sim::step_observed(model, &mut d, &mut s, &tau, sc.dt) {
            sim_error = Some(e.to_string());
            break;
        }
        o = sim::observe(model, &mut d, &s);
        mon.record(&s, &o, phase, ctrl.telemetry());
        if k % 1000 == 0 {
            progress(k as f64 / steps as f64);
        }
    }
    if sim_error.is_none() {
        rows.state_row(&mut csv.w, ctrl.phase(), &s, &tau, &o)
            .map_err(io_err(&csv.tmp))?;
        diag_rows
            .diag_row(&mut diag.w, &s, ctrl.phase(), ctrl.telemetry().as_ref())
            .map_err(io_err(&diag.tmp))?;
    }
    let wall = started.elapsed().as_secs_f64();
    mon.finish(s.t);
    progress(1.0);
    csv.commit()?;
    diag.commit()?;
    let summary = summary::build(sc, ctrl.as_ref(), &mon, &s, wall, sim_error);
    write_atomic(
        &out_dir.join("summary.json"),
        &(serde_json::to_string_pretty(&summary).unwrap_or_default() + "\n"),
    )?;
    Ok(RunResult {
        summary,
        out_dir: out_dir.to_path_buf(),
        monitor: mon,
    })
}
