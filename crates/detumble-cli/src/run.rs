//! `detumble run`, `demo` and `compare`: load a scenario, run it with a progress bar on a
//! terminal (nothing on a pipe, nothing with `--quiet`), print a short aligned summary.
//! Exit codes: 0 when the run completed (whatever its outcome, which the summary names),
//! 1 when the simulation diverged or an output could not be written, 2 for bad input; `demo`
//! also exits 1 unless the outcome is `finished` (the demo is the method's showcase).

use crate::Failure;
use detumble_io::LoadError;
use detumble_io::run::{CompareRow, Outcome, RunResult};
use detumble_io::scenario::{ControllerKind, Scenario, load_scenario};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};

/// The demo's inputs, built in so `detumble demo` works from any directory.
const DEMO_FILES: [(&str, &str); 3] = [
    (
        "scenarios/planar_detumble.toml",
        include_str!("../../../scenarios/planar_detumble.toml"),
    ),
    (
        "models/planar_chaser.urdf",
        include_str!("../../../models/planar_chaser.urdf"),
    ),
    (
        "models/target_box.urdf",
        include_str!("../../../models/target_box.urdf"),
    ),
];

fn bar(quiet: bool, label: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    // Draws to stderr, and only when it is a terminal.
    let pb = ProgressBar::new(1000);
    pb.set_style(
        ProgressStyle::with_template(
            "{prefix:>10} [{bar:40}] {percent:>3}% {elapsed_precise} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    pb.set_prefix(label.to_string());
    pb
}

fn other(e: impl Into<anyhow::Error>) -> Failure {
    Failure::Other(e.into())
}

fn parse_kind(c: &str) -> Result<ControllerKind, Failure> {
    c.parse::<ControllerKind>().map_err(|reason| {
        Failure::Input(LoadError::Field {
            file: "command line".into(),
            field: "--controller".into(),
            reason,
        })
    })
}

fn run_one(
    sc: &Scenario,
    kind: ControllerKind,
    out: &Path,
    quiet: bool,
) -> Result<RunResult, Failure> {
    // A controller the scenario cannot support is bad input (exit 2), found before any output.
    let built = sc.build_controller(kind)?;
    let pb = bar(quiet, kind.name());
    let r = detumble_io::run::run_with(sc, built.controller, built.params.as_ref(), out, |f| {
        pb.set_position((f * 900.0) as u64)
    })
    .map_err(other)?;
    // Pictures: plots, animation, replay (from the files just written).
    pb.set_message("pictures");
    let pictures = detumble_viz::render_run(out, sc);
    pb.finish_and_clear();
    pictures.map_err(|e| other(anyhow::anyhow!("{}: pictures: {e}", out.display())))?;
    Ok(r)
}

fn print_summary(r: &RunResult) {
    let s = &r.summary;
    let secs = |x: Option<f64>| x.map_or("-".into(), |t| format!("{t:.3} s"));
    let rows = [
        ("scenario", s.scenario.clone()),
        ("controller", s.controller.clone()),
        ("outcome", s.outcome.name().to_string()),
        (
            "abort reason",
            s.abort_reason.clone().unwrap_or_else(|| "-".into()),
        ),
        ("touch-down", secs(s.t_touchdown_s)),
        ("finished", secs(s.t_finished_s)),
        (
            "spin ratio",
            s.spin_ratio.map_or("-".into(), |x| format!("{x:.4}")),
        ),
        ("peak force", format!("{:.3} N", s.peak_contact_force_n)),
        ("impulse", format!("{:.4} N s", s.contact_impulse_n_s)),
        ("contact losses", s.contact_losses.to_string()),
        (
            "max tangential err",
            s.max_tangential_error_m
                .map_or("-".into(), |y| format!("{:.3} mm", y * 1e3)),
        ),
        (
            "momentum drift",
            format!(
                "P {:.1e}, L {:.1e} (relative)",
                s.momentum_drift.p_rel, s.momentum_drift.l_rel
            ),
        ),
        (
            "energy balance",
            format!("{:.1e} (relative)", s.energy_balance_rel),
        ),
        (
            "real-time factor",
            s.real_time_factor
                .map_or("-".into(), |x| format!("{x:.0}x")),
        ),
        ("outputs", r.out_dir.display().to_string()),
    ];
    for (k, v) in rows {
        if v != "-" || k == "outcome" {
            println!("{k:>18}  {v}");
        }
    }
}

fn stop_on_divergence(r: &RunResult) -> Result<(), Failure> {
    match r.summary.abort_reason.as_deref() {
        Some(reason) if reason.starts_with("simulation stopped") => Err(other(anyhow::anyhow!(
            "{reason}; outputs kept in {}",
            r.out_dir.display()
        ))),
        _ => Ok(()),
    }
}

pub(crate) fn run(
    scenario: &Path,
    out: &Path,
    controller: Option<&str>,
    quiet: bool,
) -> Result<(), Failure> {
    let sc = load_scenario(scenario)?;
    let kind = match controller {
        Some(c) => parse_kind(c)?,
        None => sc.controller.kind,
    };
    let r = run_one(&sc, kind, out, quiet)?;
    if !quiet {
        print_summary(&r);
    }
    stop_on_divergence(&r)
}

/// The demo scenario: the given file, else `scenarios/planar_detumble.toml` here, else the
/// built-in copy written to `out/inputs/`.
fn demo_scenario(scenario: Option<&Path>, out: &Path) -> Result<PathBuf, Failure> {
    if let Some(p) = scenario {
        return Ok(p.to_path_buf());
    }
    let local = Path::new(DEMO_FILES[0].0);
    if local.is_file() {
        return Ok(local.to_path_buf());
    }
    let inputs = out.join("inputs");
    for (name, body) in DEMO_FILES {
        let p = inputs.join(name);
        if let Some(dir) = p.parent() {
            std::fs::create_dir_all(dir).map_err(other)?;
        }
        std::fs::write(&p, body).map_err(other)?;
    }
    Ok(inputs.join(DEMO_FILES[0].0))
}

pub(crate) fn demo(scenario: Option<&Path>, out: &Path, quiet: bool) -> Result<(), Failure> {
    let path = demo_scenario(scenario, out)?;
    let sc = load_scenario(&path)?;
    let r = run_one(&sc, ControllerKind::Hybrid, out, quiet)?;
    if !quiet {
        print_summary(&r);
    }
    stop_on_divergence(&r)?;
    match r.summary.outcome {
        Outcome::Finished => Ok(()),
        o => Err(other(anyhow::anyhow!(
            "demo did not finish (outcome {}); see {}",
            o.name(),
            out.join("summary.json").display()
        ))),
    }
}

/// The comparison as an aligned text table.
pub(crate) fn table(rows: &[CompareRow]) -> String {
    let opt = |x: Option<f64>, scale: f64, unit: &str| {
        x.map_or("-".to_string(), |v| format!("{:.2}{unit}", v * scale))
    };
    let mut out = format!(
        "{:<10} {:<9} {:>13} {:>11} {:>11} {:>7} {:>12} {:>11}\n",
        "controller",
        "outcome",
        "spin ratio",
        "peak force",
        "impulse",
        "losses",
        "max tang err",
        "to FINISHED"
    );
    for r in rows {
        out.push_str(&format!(
            "{:<10} {:<9} {:>13} {:>9.2} N {:>7.3} N s {:>7} {:>12} {:>11}\n",
            r.controller,
            r.outcome,
            format!(
                "{:.4}{}",
                r.spin_ratio,
                if r.counter_rotating { " rev" } else { "" }
            ),
            r.peak_force,
            r.impulse,
            r.contact_losses,
            opt(r.max_tangential_error, 1e3, " mm"),
            opt(r.time_to_finished, 1.0, " s"),
        ));
    }
    out
}

pub(crate) fn compare(scenario: &Path, out: &Path, quiet: bool) -> Result<(), Failure> {
    let sc = load_scenario(scenario)?;
    let pb = bar(quiet, "compare");
    let n = ControllerKind::COMPARED.len() as f64;
    let (rows, runs) = detumble_io::run::compare(&sc, out, |i, f| {
        pb.set_position(((i as f64 + f) / n * 1000.0) as u64)
    })
    .map_err(other)?;
    pb.set_message("pictures");
    let mut traces = Vec::new();
    for r in &runs {
        detumble_viz::render_run(&r.out_dir, &sc)
            .map_err(|e| other(anyhow::anyhow!("{}: pictures: {e}", r.out_dir.display())))?;
        traces.push(detumble_viz::Trace::read(&r.out_dir).map_err(other)?);
    }
    detumble_viz::plots::compare_spin(&traces, &out.join("plots")).map_err(other)?;
    pb.finish_and_clear();
    if !quiet {
        print!("{}", table(&rows));
        println!(
            "outputs: {} (comparison.csv, one directory per controller)",
            out.display()
        );
    }
    for r in &runs {
        stop_on_divergence(r)?;
    }
    Ok(())
}

/// `detumble render SCENARIO RUN_DIR`: the pictures of a run again, at a chosen GIF size.
pub fn render(
    scenario: &Path,
    run_dir: &Path,
    opts: detumble_viz::RenderOptions,
) -> Result<(), Failure> {
    let sc = load_scenario(scenario)?;
    let input = |reason: String| {
        Failure::Input(LoadError::Field {
            file: "command line".into(),
            field: "--gif-width/--gif-frames".into(),
            reason,
        })
    };
    opts.validate().map_err(|e| input(e.to_string()))?;
    match detumble_viz::render_run_with(run_dir, &sc, &opts) {
        Ok(r) => {
            for f in &r.files {
                crate::print_out(&f.display().to_string());
            }
            Ok(())
        }
        Err(e @ detumble_viz::VizError::Input(_)) => Err(Failure::Input(LoadError::Structure {
            file: run_dir.display().to_string(),
            element: "run directory".into(),
            reason: e.to_string(),
        })),
        Err(e) => Err(other(anyhow::anyhow!("{}: {e}", run_dir.display()))),
    }
}
