//! `render_run` refuses run directories it cannot trust, before drawing anything: each case
//! below edits a copy of a real short run the way a cut, hand-edited or mixed-up directory
//! would look, and expects one `VizError::Input` line naming the file and the line, with the
//! directory left without any picture.

mod runs;

use detumble_viz::VizError;
use runs::{edit, map_fields, planar, short_run};
use std::path::Path;

/// Renders `dir` with `sc` and returns the refusal's message, checking its shape.
fn refused_with(dir: &Path, sc: &detumble_io::scenario::Scenario, want: &[&str]) -> String {
    let e = match detumble_viz::render_run(dir, sc) {
        Err(VizError::Input(m)) => m,
        Err(other) => panic!("not an input error: {other}"),
        Ok(_) => panic!("accepted; expected {want:?}"),
    };
    for w in want {
        assert!(e.contains(w), "{e:?} lacks {w:?}");
    }
    assert!(
        !e.contains('\n') && e.len() < 400,
        "not one short line: {e:?}"
    );
    assert!(
        !dir.join("plots").exists() && !dir.join("animation.gif").exists(),
        "pictures written before the refusal"
    );
    e
}

fn refused(dir: &Path, want: &[&str]) -> String {
    refused_with(dir, &planar(), want)
}

fn lines(path: &Path) -> usize {
    std::fs::read_to_string(path).unwrap().lines().count()
}

#[test]
fn the_unedited_short_run_renders() {
    let (_d, run) = short_run();
    detumble_viz::render_run(&run, &planar()).unwrap();
}

#[test]
fn a_timeseries_cut_mid_line_is_refused() {
    let (_d, run) = short_run();
    let ts = run.join("timeseries.csv");
    let n = lines(&ts);
    // Cut inside the last number: every field is still there, only the newline is missing.
    edit(&ts, |t| t[..t.len() - 6].to_string());
    refused(
        &run,
        &["timeseries.csv: ", &format!("line {n}: "), "cut short"],
    );
}

#[test]
fn a_last_row_with_fewer_fields_is_refused() {
    let (_d, run) = short_run();
    let ts = run.join("timeseries.csv");
    let n = lines(&ts);
    edit(&ts, |t| t + "0.06,DETUMBLE,1.0\n");
    refused(
        &run,
        &["timeseries.csv: ", &format!("line {}: 3 fields", n + 1)],
    );
}

#[test]
fn a_ragged_row_is_refused() {
    let (_d, run) = short_run();
    map_fields(&run.join("timeseries.csv"), |h, i, v| {
        if i == 9 && h == "T_j" {
            format!("{v},7")
        } else {
            v.into()
        }
    });
    refused(
        &run,
        &["timeseries.csv: line 11: ", "fields, the header has"],
    );
}

#[test]
fn a_field_that_is_not_a_number_is_refused() {
    let (_d, run) = short_run();
    map_fields(&run.join("timeseries.csv"), |h, i, v| {
        if i == 3 && h == "tau_2_nm" {
            "1.5.2".into()
        } else {
            v.into()
        }
    });
    refused(
        &run,
        &[
            "timeseries.csv: line 5: ",
            "\"tau_2_nm\"",
            "\"1.5.2\" is not a number",
        ],
    );
}

#[test]
fn time_that_steps_back_repeats_or_is_nan_is_refused() {
    for (bad, want) in [
        ("0.003", "not after"),
        ("0.002", "not after"),
        ("", "finite"),
    ] {
        let (_d, run) = short_run();
        map_fields(&run.join("timeseries.csv"), |h, i, v| {
            if i == 4 && h == "t_s" {
                bad.into()
            } else {
                v.into()
            }
        });
        refused(&run, &["timeseries.csv: line 6: ", want]);
    }
}

#[test]
fn fewer_than_two_rows_are_refused() {
    for keep in [0, 1] {
        let (_d, run) = short_run();
        for f in ["timeseries.csv", "diagnostics.csv"] {
            edit(&run.join(f), |t| {
                t.lines().take(1 + keep).map(|l| format!("{l}\n")).collect()
            });
        }
        refused(
            &run,
            &[
                &format!("timeseries.csv: line {}: ", keep + 2),
                &format!("after {keep} data row(s)"),
            ],
        );
    }
}

#[test]
fn diagnostics_of_other_times_are_refused() {
    let (_d, run) = short_run();
    map_fields(&run.join("diagnostics.csv"), |h, i, v| {
        if h == "t_s" {
            format!(
                "{}",
                v.parse::<f64>().unwrap() + if i >= 7 { 1e-4 } else { 0.0 }
            )
        } else {
            v.into()
        }
    });
    refused(
        &run,
        &[
            "diagnostics.csv: line 9: ",
            "timeseries.csv",
            "not the same run",
        ],
    );
    // Fewer rows than the time series: the file ends early.
    let (_d, run) = short_run();
    let dg = run.join("diagnostics.csv");
    let n = lines(&dg);
    edit(&dg, |t| {
        t.lines().take(n - 3).map(|l| format!("{l}\n")).collect()
    });
    refused(
        &run,
        &[
            &format!("diagnostics.csv: line {}: ", n - 2),
            "data rows, but",
        ],
    );
}

#[test]
fn a_summary_of_another_scenario_is_refused() {
    let (_d, run) = short_run();
    edit(&run.join("summary.json"), |t| {
        t.replacen("\"planar_detumble\"", "\"passive_impact\"", 1)
    });
    refused(
        &run,
        &[
            "summary.json: line 2: ",
            "scenario \"passive_impact\", not \"planar_detumble\"",
        ],
    );
}

#[test]
fn a_run_with_another_joint_count_is_refused() {
    // The columns of a 2-joint chaser (the contract holds for 2) against the 3-joint scenario.
    let (_d, run) = short_run();
    edit(&run.join("timeseries.csv"), |t| {
        let header: Vec<&str> = t.lines().next().unwrap().split(',').collect();
        let drop: Vec<usize> = ["q_3_rad", "qd_3_rad_s", "tau_3_nm"]
            .iter()
            .map(|n| header.iter().position(|h| h == n).unwrap())
            .collect();
        t.lines()
            .map(|l| {
                let kept: Vec<&str> = l
                    .split(',')
                    .enumerate()
                    .filter(|(k, _)| !drop.contains(k))
                    .map(|(_, f)| f)
                    .collect();
                kept.join(",") + "\n"
            })
            .collect()
    });
    refused(
        &run,
        &[
            "timeseries.csv: line 1: ",
            "2 joint columns",
            "has 3 joints",
        ],
    );
}

#[test]
fn a_summary_that_is_not_a_json_object_naming_its_scenario_is_refused() {
    let cases: [(&str, &[&str]); 4] = [
        (
            "{\n  \"scenario\": \"planar_detumble\",\n  \"controller\": \n",
            &["summary.json: line 4: not JSON"],
        ),
        ("not json", &["summary.json: line 1: not JSON"]),
        ("[1, 2]", &["summary.json: line 1: not a JSON object"]),
        (
            "{\n  \"controller\": \"hybrid\"\n}\n",
            &["summary.json: line 1: ", "no \"scenario\""],
        ),
    ];
    for (text, want) in cases {
        let (_d, run) = short_run();
        std::fs::write(run.join("summary.json"), text).unwrap();
        refused(&run, want);
    }
}

#[test]
fn telemetry_columns_are_optional_but_the_fixed_ones_are_not() {
    // A controller without telemetry: only the fixed diagnostics columns. Renders, without the
    // tip-error plot and without F_ref.
    let (_d, run) = short_run();
    edit(&run.join("diagnostics.csv"), |t| {
        t.lines()
            .map(|l| l.split(',').take(5).collect::<Vec<_>>().join(",") + "\n")
            .collect()
    });
    detumble_viz::render_run(&run, &planar()).unwrap();
    assert!(run.join("plots/contact_force.png").exists());
    assert!(!run.join("plots/tip_error.png").exists());
    // Some telemetry: the gap without its command, tangential or attitude errors.
    let (_d, run) = short_run();
    edit(&run.join("diagnostics.csv"), |t| {
        t.lines()
            .map(|l| l.split(',').take(6).collect::<Vec<_>>().join(",") + "\n")
            .collect()
    });
    detumble_viz::render_run(&run, &planar()).unwrap();
    let svg = std::fs::read_to_string(run.join("plots/tip_error.svg")).unwrap();
    assert!(svg.contains("gap z") && !svg.contains("command z_c"));
    assert!(
        !svg.contains("tangential error"),
        "an empty panel was drawn"
    );
    // Without a fixed column it is not a run's diagnostics.
    let (_d, run) = short_run();
    edit(&run.join("diagnostics.csv"), |t| {
        t.replacen("w_act_j", "w_act", 1)
    });
    refused(&run, &["diagnostics.csv: line 1: ", "\"w_act_j\""]);
}

#[test]
fn missing_or_empty_files_are_refused() {
    let (_d, run) = short_run();
    std::fs::write(run.join("timeseries.csv"), "").unwrap();
    refused(&run, &["timeseries.csv: line 1: empty file"]);
    let (_d, run) = short_run();
    std::fs::remove_file(run.join("diagnostics.csv")).unwrap();
    refused(&run, &["diagnostics.csv"]);
    let (_d, run) = short_run();
    edit(&run.join("timeseries.csv"), |t| {
        t.replacen("omega_t_w_z", "omega_z", 1)
    });
    refused(
        &run,
        &["timeseries.csv: line 1: no column \"omega_t_w_z_rad_s\""],
    );
}
