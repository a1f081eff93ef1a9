//! `detumble run`: a [`Scenario`] with a controller in the core's [`Simulation`], and the
//! observers that turn it into files: `timeseries.csv` and `diagnostics.csv` ([`CsvLog`], on a
//! writer thread), the method-§7 checks ([`Monitor`]) and `summary.json` ([`Summary`]). Files are
//! written under temporary names and renamed when complete; a diverging run stops with a
//! diagnostic and keeps what it logged.
//!
//! Owns the wiring only; physics and control live in the core.

mod checks;
mod compare;
mod csv;
mod log;
mod summary;

pub use checks::{ImpulseRelations, Monitor, impulse_relations};
pub use compare::{CompareRow, compare, comparison_csv};
pub use csv::{DIAG_FIXED, RowWriter, csv_header, diag_header, diag_values, state_values};
pub use log::CsvLog;
pub use summary::{
    Checks, ImpedanceSummary, MomentumDrift, Outcome, PushSummary, RunEnd, RunFacts, Summary,
    TelemetryRange,
};

use crate::scenario::{ControllerKind, Scenario};
use detumble_core::control::Controller;
use detumble_core::sim::{Observer, Sample, Simulation, Stop};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The summary as written to `summary.json`.
    pub summary: Summary,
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

/// Calls `f` with the fraction done every 1000 steps.
struct Progress<F: FnMut(f64)> {
    f: F,
    steps: u64,
}

impl<F: FnMut(f64)> Observer for Progress<F> {
    fn observe(&mut self, x: &Sample<'_>) -> ControlFlow<()> {
        if x.step % 1000 == 0 {
            (self.f)(x.step as f64 / self.steps.max(1) as f64);
        }
        ControlFlow::Continue(())
    }
}

/// Runs a scenario with the built-in controller `kind` into `out_dir`. `progress` is called
/// with the fraction done now and then.
pub fn run(
    sc: &Scenario,
    kind: ControllerKind,
    out_dir: &Path,
    progress: impl FnMut(f64),
) -> Result<RunResult, OutputError> {
    let built = sc
        .build_controller(kind)
        .map_err(|e| OutputError::Controller(e.to_string()))?;
    run_with(
        sc,
        built.controller,
        built.params.as_ref(),
        out_dir,
        progress,
    )
}

/// Runs a scenario with any controller (yours: implement
/// [`detumble_core::control::Controller`]) into `out_dir`, writing the same files as
/// `detumble run`. `params` are the resolved parameters of a built-in target-frame controller
/// (for the summary's impedance), `None` for others.
pub fn run_with(
    sc: &Scenario,
    controller: Box<dyn Controller>,
    params: Option<&detumble_core::control::HybridParams>,
    out_dir: &Path,
    progress: impl FnMut(f64),
) -> Result<RunResult, OutputError> {
    std::fs::create_dir_all(out_dir).map_err(io_err(out_dir))?;
    let name = controller.name().to_string();
    let mut sim = Simulation::new(
        sc.model.clone(),
        sc.initial.clone(),
        controller,
        sc.settings.clone(),
    )
    .map_err(|e| OutputError::Controller(format!("{}: {e}", sc.file)))?;
    let telemetry = sim.telemetry_names().to_vec();
    let mut log = CsvLog::start(out_dir, sc.model.chaser.n(), &telemetry)?;
    let mut mon = Monitor::new(
        sim.state(),
        sim.observation(),
        sc.task_frame(),
        params.is_some(),
        &telemetry,
    );
    let mut prog = Progress {
        f: progress,
        steps: sim.total_steps(),
    };
    let started = Instant::now();
    let stop = sim.run(&mut [&mut log, &mut mon, &mut prog]);
    let logged = log.finish(true);
    let wall = started.elapsed().as_secs_f64();
    logged?;
    let run_end = match &stop {
        Stop::Diverged(e) => RunEnd::Diverged(e.to_string()),
        Stop::Completed | Stop::Observer => RunEnd::Completed,
    };
    mon.finish(sim.state().t);
    (prog.f)(1.0);
    let summary = summary::build(
        &RunFacts {
            scenario: sc,
            controller: &name,
            params,
            end: sim.end(),
            run_end,
            last: sim.state(),
            wall,
            telemetry: &telemetry,
        },
        &mon,
    );
    write_atomic(&out_dir.join("summary.json"), &summary.to_json())?;
    Ok(RunResult {
        summary,
        out_dir: out_dir.to_path_buf(),
        monitor: mon,
    })
}
