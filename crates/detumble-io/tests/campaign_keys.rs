//! Campaign keys on the 3D scenario (`scenarios/spatial_tumble.toml`: `rpy_deg`,
//! `omega_body_deg_s`, `start = "standoff"`, `[chaser.base_control]`): a whole vector set by a
//! grid of arrays replaces its alternative form (`omega_deg_s` for `omega_body_deg_s`), an entry
//! of a vector the scenario gives or leaves at zero may vary, an entry of a vector the scenario
//! gives in another form is refused naming both, and `--controller` with a varied
//! `controller.kind` is refused. Loads only: no run is simulated.

use detumble_io::campaign::Campaign;
use detumble_io::scenario::ControllerKind;
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

fn spatial() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/spatial_tumble.toml")
        .display()
        .to_string()
}

fn campaign(dir: &Path, vary: &str) -> PathBuf {
    let p = dir.join("c.toml");
    let text = format!(
        "scenario = {:?}\nruns = 2\nseed = 3\n[vary]\n{vary}",
        spatial()
    );
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn a_grid_of_vectors_replaces_the_other_form_and_entries_vary() {
    let dir = tempfile::tempdir().unwrap();
    let c = Campaign::load(
        &campaign(
            dir.path(),
            r#""target.initial.omega_deg_s" = { grid = [[0.0, 0.0, 3.0], [1.0, 0.5, 3.0]] }
"target.initial.rpy_deg[2]" = { uniform = [10.0, 30.0] }
"target.initial.v_w_m_s[0]" = { grid = [0.001] }
"chaser.base_control.zeta" = { grid = [0.7] }
"#,
        ),
        None,
    )
    .unwrap();
    assert_eq!(c.plan.total(), 4);
    c.validate(1, &[]).unwrap();
    // Run 3: the second vector, in the world frame (omega_body_deg_s is gone, not added to).
    let r = c.plan.realise(3);
    let sc = c.scenario_of(&r).unwrap();
    let want = Vector3::new(1.0, 0.5, 3.0).map(f64::to_radians);
    assert!((sc.initial.target.omega_b_w - want).norm() < 1e-12);
    assert_eq!(sc.initial.target.v_b_w, Vector3::new(0.001, 0.0, 0.0));
    // The drawn yaw is the attitude's (roll and pitch as the scenario gives them).
    let yaw = r.values[1].as_float().unwrap();
    let (roll, pitch, z) = sc.initial.target.quat_b_w.euler_angles();
    assert!((z.to_degrees() - yaw).abs() < 1e-9, "{z} vs {yaw}");
    assert!((roll.to_degrees() + 10.0).abs() < 1e-9 && (pitch.to_degrees() + 10.0).abs() < 1e-9);
    // The standoff start is solved for the run's own target attitude.
    let other = c.scenario_of(&c.plan.realise(2)).unwrap();
    assert_ne!(sc.initial.chaser.q, other.initial.chaser.q);
}

#[test]
fn an_entry_of_the_other_form_and_a_contradicting_controller_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let e = Campaign::load(
        &campaign(
            dir.path(),
            "\"target.initial.omega_deg_s[2]\" = { uniform = [2.0, 4.0] }\n",
        ),
        None,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("c.toml") && e.contains("omega_deg_s[2]") && e.contains("omega_body_deg_s"),
        "{e}"
    );
    let f = campaign(
        dir.path(),
        "\"controller.kind\" = { grid = [\"hybrid\", \"none\"] }\n",
    );
    let e = Campaign::load(&f, Some(ControllerKind::Pid))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("controller.kind") && e.contains("--controller pid"),
        "{e}"
    );
    Campaign::load(&f, None).unwrap();
}
