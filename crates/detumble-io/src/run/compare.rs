//! `detumble compare`: the same scenario under every controller (hybrid and the baselines of
//! method.md 8), one output directory each, and one comparison table.

use super::{OutputError, RunResult, Summary, run, write_atomic};
use crate::scenario::{ControllerKind, Scenario};
use std::path::Path;

/// One row of `comparison.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareRow {
    /// Controller name.
    pub controller: String,
    /// Outcome.
    pub outcome: String,
    /// |ω_final| / |ω_0|.
    pub spin_ratio: f64,
    /// ω_final · ω_0 < 0: the push over-delivered and reversed the spin.
    pub counter_rotating: bool,
    /// Peak λ, N.
    pub peak_force: f64,
    /// ∫λ dt, N s.
    pub impulse: f64,
    /// Contact losses.
    pub contact_losses: u64,
    /// Largest tangential error, m (DETUMBLE for phased controllers, in contact otherwise).
    pub max_tangential_error: Option<f64>,
    /// FINISHED minus touch-down, s.
    pub time_to_finished: Option<f64>,
}

impl CompareRow {
    /// The row of a run's summary.
    pub fn from_summary(s: &Summary) -> Self {
        Self {
            controller: s.controller.clone(),
            outcome: s.outcome.name().into(),
            spin_ratio: s.spin_ratio.unwrap_or(f64::NAN),
            counter_rotating: s.counter_rotating(),
            peak_force: s.peak_contact_force_n,
            impulse: s.contact_impulse_n_s,
            contact_losses: s.contact_losses,
            max_tangential_error: s.max_tangential_error_m,
            time_to_finished: s.checks.time_to_finished_s,
        }
    }
}

/// Header of `comparison.csv`.
pub const COMPARISON_HEADER: &str = "controller,outcome,spin_ratio,counter_rotating,peak_contact_force_n,contact_impulse_n_s,contact_losses,max_tangential_error_m,time_to_finished_s";

/// `comparison.csv` text for some rows.
pub fn comparison_csv(rows: &[CompareRow]) -> String {
    let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:.6e}"));
    let mut out = String::from(COMPARISON_HEADER);
    out.push('\n');
    for r in rows {
        out.push_str(&format!(
            "{},{},{:.6e},{},{:.6e},{:.6e},{},{},{}\n",
            r.controller,
            r.outcome,
            r.spin_ratio,
            r.counter_rotating,
            r.peak_force,
            r.impulse,
            r.contact_losses,
            opt(r.max_tangential_error),
            opt(r.time_to_finished)
        ));
    }
    out
}

/// Runs every controller of [`ControllerKind::COMPARED`] into `out_dir/<name>/` and writes
/// `out_dir/comparison.csv`. `progress(i, fraction)` reports run `i`'s progress.
pub fn compare(
    sc: &Scenario,
    out_dir: &Path,
    mut progress: impl FnMut(usize, f64),
) -> Result<(Vec<CompareRow>, Vec<RunResult>), OutputError> {
    let mut rows = Vec::new();
    let mut runs = Vec::new();
    for (i, kind) in ControllerKind::COMPARED.into_iter().enumerate() {
        let r = run(sc, kind, &out_dir.join(kind.name()), |f| progress(i, f))?;
        rows.push(CompareRow::from_summary(&r.summary));
        runs.push(r);
    }
    write_atomic(&out_dir.join("comparison.csv"), &comparison_csv(&rows))?;
    Ok((rows, runs))
}
