//! `detumble run` end to end: the shipped passive-impact scenario writes the CSV (documented
//! columns, in order) and a summary reporting the momentum drift; malformed scenarios exit with
//! code 2 and one line naming the problem.

mod common;

use common::{assert_input_error, detumble, root};
use serde_json::Value;

#[test]
fn run_passive_impact_writes_csv_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    for controller in ["none", "joint_hold"] {
        let o = detumble(&[
            "run",
            "scenarios/passive_impact.toml",
            "--out",
            out,
            "--controller",
            controller,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let csv = std::fs::read_to_string(dir.path().join("timeseries.csv")).unwrap();
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        assert_eq!(header, detumble_io::run::csv_header(3));
        assert_eq!(&header[..4], ["t_s", "phase", "r_b_w_x_m", "r_b_w_y_m"]);
        assert_eq!(*header.last().unwrap(), "T_j");
        assert_eq!(
            csv.lines().count(),
            6002,
            "header + initial row + one per step"
        );
        common::assert_no_temporaries(dir.path());
        let s: Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join("summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(s["controller"], controller);
        assert!(s["momentum_drift"]["P_rel"].as_f64().unwrap() < 1e-9);
        assert!(s["momentum_drift"]["L_rel"].as_f64().unwrap() < 1e-9);
        assert!(s["energy_balance_rel"].as_f64().unwrap() < 1e-4);
        assert!(s["contact_impulse_n_s"].as_f64().unwrap() > 0.0);
        for k in [
            "outcome",
            "abort_reason",
            "t_touchdown_s",
            "t_finished_s",
            "omega0_t_w_rad_s",
            "omega_final_t_w_rad_s",
            "spin_ratio",
            "peak_contact_force_n",
            "contact_losses",
            "max_tangential_error_m",
            "max_orientation_error_rad",
            "impedance",
            "wall_time_s",
            "real_time_factor",
            "detumble_version",
        ] {
            assert!(s.get(k).is_some(), "summary lacks {k}");
        }
    }
}

fn bad(edit: impl Fn(&str) -> String, needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("scenarios/passive_impact.toml")).unwrap();
    let text = edit(&text).replace("../models/", &format!("{}/models/", root().display()));
    let path = dir.path().join("bad.toml");
    std::fs::write(&path, text).unwrap();
    let o = detumble(&[
        "run",
        path.to_str().unwrap(),
        "--out",
        dir.path().join("o").to_str().unwrap(),
    ]);
    assert_input_error(&o, "bad.toml", needles);
}

#[test]
fn malformed_scenarios_exit_2_with_one_line() {
    bad(|t| t.replace("mass_kg = 150.0\n", ""), &["mass_kg"]);
    bad(
        |t| t.replace("log_every = 1", "log_every = 1\nlog_evry = 2"),
        &["log_evry", "bad.toml:"],
    );
    bad(
        |t| t.replace("mass_kg = 150.0", "mass_kg = -150.0"),
        &["target", "mass"],
    );
    bad(|t| t.replace("dt_s = 1.0e-3", "dt_s = 0.0"), &["sim.dt_s"]);
    bad(
        |t| {
            t.replace(
                "yaw_deg = 0.0\nomega_deg_s",
                "quat_wxyz = [1.0, 0.1, 0.0, 0.0]\nomega_deg_s",
            )
        },
        &["quat_wxyz", "unit"],
    );
    bad(
        |t| t.replace("kind = \"none\"", "kind = \"wild\""),
        &["wild"],
    );
}

#[test]
fn inline_chaser_gives_the_same_run_as_the_urdf() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a");
    let b = dir.path().join("b");
    assert!(
        detumble(&[
            "run",
            "scenarios/passive_impact.toml",
            "--out",
            a.to_str().unwrap(),
            "--quiet"
        ])
        .status
        .success()
    );
    let o = detumble(&[
        "run",
        "scenarios/passive_impact_inline.toml",
        "--out",
        b.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let last = |p: &std::path::Path| {
        std::fs::read_to_string(p.join("timeseries.csv"))
            .unwrap()
            .lines()
            .last()
            .unwrap()
            .to_string()
    };
    assert_eq!(last(&a), last(&b));
}
