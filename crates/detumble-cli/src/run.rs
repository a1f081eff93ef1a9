//! `detumble run`: loads a scenario, runs it, prints a short aligned summary.

use crate::Failure;
use detumble_io::LoadError;
use detumble_io::scenario::{ControllerKind, load_scenario};
use std::path::Path;

pub(crate) fn run(
    scenario: &Path,
    out: &Path,
    controller: Option<&str>,
    quiet: bool,
) -> Result<(), Failure> {
    let sc = load_scenario(scenario)?;
    let kind = match controller {
        Some(c) => c.parse::<ControllerKind>().map_err(|reason| {
            Failure::Input(LoadError::Field {
                file: "command line".into(),
                field: "--controller".into(),
                reason,
            })
        })?,
        None => sc.controller,
    };
    let r = detumble_io::run::run(&sc, kind, out, |_| {}).map_err(|e| Failure::Other(e.into()))?;
    let s = &r.summary;
    if !quiet {
        let rows = [
            ("scenario", s["scenario"].as_str().unwrap_or("").to_string()),
            (
                "controller",
                s["controller"].as_str().unwrap_or("").to_string(),
            ),
            ("outcome", s["outcome"].as_str().unwrap_or("").to_string()),
            (
                "touch-down",
                s["t_touchdown_s"]
                    .as_f64()
                    .map_or("none".into(), |t| format!("{t:.3} s")),
            ),
            (
                "spin ratio",
                format!("{:.4}", s["spin_ratio"].as_f64().unwrap_or(f64::NAN)),
            ),
            (
                "peak force",
                format!("{:.3} N", s["peak_contact_force_n"].as_f64().unwrap_or(0.0)),
            ),
            (
                "impulse",
                format!(
                    "{:.4} N s",
                    s["contact_impulse_n_s"].as_f64().unwrap_or(0.0)
                ),
            ),
            ("contact losses", s["contact_losses"].to_string()),
            (
                "momentum drift",
                format!(
                    "P {:.1e}, L {:.1e} (relative)",
                    s["momentum_drift"]["P_rel"].as_f64().unwrap_or(0.0),
                    s["momentum_drift"]["L_rel"].as_f64().unwrap_or(0.0)
                ),
            ),
            (
                "energy balance",
                format!(
                    "{:.1e} (relative)",
                    s["energy_balance_rel"].as_f64().unwrap_or(0.0)
                ),
            ),
            (
                "real-time factor",
                format!("{:.0}x", s["real_time_factor"].as_f64().unwrap_or(0.0)),
            ),
            ("outputs", r.out_dir.display().to_string()),
        ];
        for (k, v) in rows {
            println!("{k:>17}  {v}");
        }
    }
    if let Some(reason) = s["abort_reason"].as_str() {
        return Err(Failure::Other(anyhow::anyhow!(
            "simulation stopped: {reason}; outputs kept in {}",
            out.display()
        )));
    }
    Ok(())
}
