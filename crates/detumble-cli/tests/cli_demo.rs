//! `detumble demo` and `detumble compare` end to end, as a new user runs them: the demo from an
//! empty directory (the built-in scenario), the four-row comparison table, and the errors for
//! a controller the scenario cannot run.

mod common;

use common::{assert_input_error, detumble};
use serde_json::Value;
use std::process::Command;

#[test]
fn demo_from_an_empty_directory_finishes_and_writes_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_detumble"))
        .args(["demo", "--out", "out"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.path().join("out");
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["outcome"], "finished");
    assert!(s["spin_ratio"].as_f64().unwrap() <= 0.01);
    assert!(out.join("timeseries.csv").is_file() && out.join("diagnostics.csv").is_file());
    assert!(out.join("inputs/scenarios/planar_detumble.toml").is_file());
    // The pictures beside the CSV: every plot as PNG and SVG, the GIF and the replay.
    for p in [
        "spin",
        "angular_momentum",
        "contact_force",
        "tip_error",
        "joint_torques",
        "base_drift",
        "conservation",
    ] {
        for ext in ["png", "svg"] {
            assert!(out.join(format!("plots/{p}.{ext}")).is_file(), "{p}.{ext}");
        }
    }
    assert!(out.join("animation.gif").is_file() && out.join("replay.html").is_file());
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("outcome  finished"), "{stdout}");
}

#[test]
fn compare_prints_the_four_controller_table() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = detumble(&["compare", "scenarios/planar_detumble.toml", "--out", out]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let rows: Vec<&str> = stdout
        .lines()
        .filter(|l| {
            ["hybrid ", "pid ", "impedance ", "none "]
                .iter()
                .any(|p| l.starts_with(p))
        })
        .collect();
    assert_eq!(rows.len(), 4, "{stdout}");
    assert!(rows[0].contains("finished"));
    let csv = std::fs::read_to_string(dir.path().join("comparison.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5);
    for c in ["hybrid", "pid", "impedance", "none"] {
        assert!(dir.path().join(c).join("summary.json").is_file(), "{c}");
        assert!(dir.path().join(c).join("plots/spin.png").is_file(), "{c}");
    }
    assert!(dir.path().join("plots/compare_spin.png").is_file());
    assert!(dir.path().join("plots/compare_spin.svg").is_file());
}

#[test]
fn unknown_controller_is_an_input_error() {
    let dir = tempfile::tempdir().unwrap();
    let o = detumble(&[
        "run",
        "scenarios/planar_detumble.toml",
        "--out",
        dir.path().to_str().unwrap(),
        "--controller",
        "magic",
    ]);
    assert_input_error(
        &o,
        "--controller",
        &["unknown controller 'magic'", "hybrid"],
    );
}

#[test]
fn hybrid_on_a_scenario_without_task_is_an_input_error() {
    let dir = tempfile::tempdir().unwrap();
    let o = detumble(&[
        "run",
        "scenarios/passive_impact.toml",
        "--out",
        dir.path().join("o").to_str().unwrap(),
        "--controller",
        "hybrid",
    ]);
    assert_input_error(&o, "passive_impact", &["[controller.task]"]);
    assert!(!dir.path().join("o").exists(), "no output before the error");
}

#[test]
fn render_remakes_the_pictures_of_a_run_at_a_chosen_size() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let o = detumble(&[
        "run",
        "scenarios/passive_impact.toml",
        "--out",
        run.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let gif = run.join("animation.gif");
    let before = std::fs::metadata(&gif).unwrap().len();
    let o = detumble(&[
        "render",
        "scenarios/passive_impact.toml",
        run.to_str().unwrap(),
        "--gif-width",
        "320",
        "--gif-frames",
        "40",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("animation.gif"));
    let after = std::fs::metadata(&gif).unwrap().len();
    assert!(after < before, "smaller GIF expected: {after} vs {before}");
    // Not a run directory: exit 2 naming the missing file.
    let o = detumble(&[
        "render",
        "scenarios/passive_impact.toml",
        dir.path().to_str().unwrap(),
    ]);
    assert_input_error(&o, "run directory", &["timeseries.csv"]);
    // Out-of-range size: exit 2 naming the option.
    let o = detumble(&[
        "render",
        "scenarios/passive_impact.toml",
        run.to_str().unwrap(),
        "--gif-width",
        "10",
    ]);
    assert_input_error(&o, "--gif-width", &["160"]);
}
