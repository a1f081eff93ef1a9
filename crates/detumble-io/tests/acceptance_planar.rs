//! The acceptance criteria of method.md section 7 (and the baselines of section 8) on the
//! shipped `scenarios/planar_detumble.toml`, one named test each. The four controllers run once
//! (shared by every test in this file) through the same `run` that `detumble compare` uses,
//! so the numbers checked here are the numbers the README's table shows.

use detumble_io::run::{CompareRow, RunResult, compare};
use detumble_io::scenario::{Scenario, load_scenario};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::LazyLock;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scenario() -> Scenario {
    load_scenario(&root().join("scenarios/planar_detumble.toml")).unwrap()
}

struct Runs {
    _dir: tempfile::TempDir,
    rows: Vec<CompareRow>,
    runs: Vec<RunResult>,
}

static RUNS: LazyLock<Runs> = LazyLock::new(|| {
    let dir = tempfile::tempdir().unwrap();
    let (rows, runs) = compare(&scenario(), dir.path(), |_, _| {}).unwrap();
    for r in &rows {
        println!("{r:?}");
    }
    Runs {
        _dir: dir,
        rows,
        runs,
    }
});

fn summary(controller: &str) -> &'static Value {
    &RUNS
        .runs
        .iter()
        .find(|r| r.summary["controller"] == controller)
        .unwrap_or_else(|| panic!("no run of {controller}"))
        .summary
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn check(controller: &str, key: &str) -> f64 {
    num(&summary(controller)["checks"][key])
}

const CONTROLLERS: [&str; 4] = ["hybrid", "pid", "impedance", "none"];

/// 7.1: FINISHED within 10 s of touch-down, |ω_t| ≤ 1 % of |ω_0| at FINISHED and after.
#[test]
fn detumble_finishes_within_10s_below_one_percent() {
    let s = summary("hybrid");
    assert_eq!(s["outcome"], "finished", "{s:#}");
    let t = check("hybrid", "time_to_finished_s");
    assert!(t > 0.0 && t <= 10.0, "time to FINISHED {t} s");
    assert!(check("hybrid", "spin_ratio_at_finished") <= 0.01);
    assert!(check("hybrid", "max_spin_ratio_after_finished") <= 0.01);
    assert!(num(&s["spin_ratio"]) <= 0.01);
}

/// 7.2: λ ≥ 0 at every step, the force on the target never points outward, and no force
/// without penetration, for every controller.
#[test]
fn push_only_for_every_controller() {
    for c in CONTROLLERS {
        assert!(check(c, "min_contact_force_n") >= 0.0, "{c}");
        assert!(check(c, "max_target_force_along_normal_n") <= 1e-12, "{c}");
        assert_eq!(
            summary(c)["checks"]["steps_with_force_but_no_penetration"],
            0,
            "{c}"
        );
    }
}

/// 7.3: peak λ in DETUMBLE ≤ 1.5 F_max (F_max = 2 N).
#[test]
fn soft_contact_peak_force() {
    let peak = check("hybrid", "peak_contact_force_detumble_n");
    assert!(peak > 2.0 && peak <= 3.0, "peak {peak} N");
}

/// 7.4: no λ = 0 interval longer than 50 ms between touch-down and FINISHED.
#[test]
fn contact_kept_between_touchdown_and_finished() {
    assert!(check("hybrid", "longest_contact_gap_s") <= 0.05);
    assert_eq!(summary("hybrid")["contact_losses"], 0);
}

/// 7.5: |y| ≤ 5 mm and |e_β| ≤ 0.5 deg throughout DETUMBLE.
#[test]
fn stays_on_the_contact_point() {
    let s = summary("hybrid");
    assert_eq!(s["checks"]["tracking_errors_over"], "DETUMBLE");
    let y = num(&s["max_tangential_error_m"]);
    let e = num(&s["max_orientation_error_rad"]);
    assert!(y <= 5e-3, "tangential {y} m");
    assert!(e <= 0.5f64.to_radians(), "orientation {e} rad");
}

/// 7.6: exact impulse relations (RK4 states) to 1e-6, nominal lever arm within 1 %.
#[test]
fn impulse_relations() {
    for c in CONTROLLERS {
        assert!(check(c, "impulse_angular_rel") <= 1e-6, "{c}");
        assert!(check(c, "impulse_linear_rel") <= 1e-6, "{c}");
    }
    let nominal = check("hybrid", "impulse_nominal_lever_rel");
    assert!(
        nominal <= 0.01,
        "nominal lever-arm relation off by {nominal}"
    );
}

/// 7.7: momentum conserved to 1e-9 relative, every controller.
#[test]
fn momentum_conserved_for_every_controller() {
    for c in CONTROLLERS {
        let d = &summary(c)["momentum_drift"];
        assert!(num(&d["P_rel"]) <= 1e-9, "{c}: {d}");
        assert!(num(&d["L_rel"]) <= 1e-9, "{c}: {d}");
    }
}

/// 7.8: `|T - T_0 - W_act - W_c| ≤ 1e-4 max(T_0, |W_act|)` across touch-down and lift-off.
#[test]
fn energy_balance_for_every_controller() {
    for c in CONTROLLERS {
        let e = num(&summary(c)["energy_balance_rel"]);
        assert!(e <= 1e-4, "{c}: {e}");
    }
}

/// 7.9: target rotational energy never rises while the push brakes (ω_t·τ_u < 0).
#[test]
fn target_rotational_energy_non_increasing_while_braking() {
    let rise = check("hybrid", "target_rot_energy_max_rise_j");
    assert!(rise <= 1e-12, "rose by {rise} J in one step");
}

/// 7.10: |p_h - p_1| ≤ 0.95 (L1 + L2 + L3) and σ_min(J*) above its threshold up to FINISHED.
#[test]
fn workspace_and_singularity_margins() {
    let reach = check("hybrid", "max_reach_m");
    assert!(reach <= 0.95 * 2.5, "reach {reach} m");
    let sigma = check("hybrid", "min_sigma_jstar");
    assert!(sigma > 1e-3, "sigma_min {sigma}");
}

/// Method.md 8: stiff PID gives a hard contact (peak ≥ 10x the hybrid's) or a counter-rotating target.
#[test]
fn pid_baseline_shows_hard_contact() {
    let pid = summary("pid");
    let hybrid_peak = num(&summary("hybrid")["peak_contact_force_n"]);
    let peak = num(&pid["peak_contact_force_n"]);
    let w0 = num(&pid["omega0_t_w_rad_s"][2]);
    let w = num(&pid["omega_final_t_w_rad_s"][2]);
    assert!(
        peak >= 10.0 * hybrid_peak || w * w0 < 0.0,
        "peak {peak}, final {w}"
    );
}

/// Method.md 8: inertially anchored impedance leaves > 10 % of the spin or loses the contact.
#[test]
fn impedance_baseline_loses_the_point() {
    let s = summary("impedance");
    assert!(
        num(&s["spin_ratio"]) > 0.1 || num(&s["contact_losses"]) > 0.0,
        "{s:#}"
    );
}

/// Method.md 8: no control leaves more than half the spin.
#[test]
fn no_control_leaves_most_of_the_spin() {
    assert!(num(&summary("none")["spin_ratio"]) > 0.5);
}

/// `comparison.csv` has one row per controller, in order, and agrees with the summaries.
#[test]
fn comparison_rows_match_summaries() {
    let names: Vec<&str> = RUNS.rows.iter().map(|r| r.controller.as_str()).collect();
    assert_eq!(names, CONTROLLERS);
    for r in &RUNS.rows {
        let s = summary(&r.controller);
        assert_eq!(r.spin_ratio.to_bits(), num(&s["spin_ratio"]).to_bits());
    }
}

fn run_edited(edit: impl Fn(&str) -> String) -> Value {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("scenarios/planar_detumble.toml")).unwrap();
    let text = edit(&text).replace("../models/", &format!("{}/models/", root().display()));
    let path = dir.path().join("edited.toml");
    std::fs::write(&path, text).unwrap();
    let sc = load_scenario(&path).unwrap();
    let kind = sc.controller.kind;
    detumble_io::run::run(&sc, kind, &dir.path().join("out"), |_| {})
        .unwrap()
        .summary
}

/// A contact point on the retreating side of the face (the push would spin the target up):
/// the controller refuses before touching, says why, and the spin does not grow.
#[test]
fn wrong_side_contact_point_is_refused() {
    let s = run_edited(|t| {
        t.replace(
            "contact_point_t_m = [-0.5, 0.3, 0.0]",
            "contact_point_t_m = [-0.5, -0.3, 0.0]",
        )
    });
    assert_eq!(s["outcome"], "aborted");
    let reason = s["abort_reason"].as_str().unwrap();
    assert!(reason.contains("spin the target up"), "{reason}");
    let w0 = num(&s["omega0_t_w_rad_s"][2]);
    let w = num(&s["omega_final_t_w_rad_s"][2]);
    assert!(w <= w0 * (1.0 + 1e-9), "spin grew from {w0} to {w}");
}

/// Push schedule (A), constant force until the spin crosses zero, detumbles too.
#[test]
fn constant_push_schedule_also_detumbles() {
    let s = run_edited(|t| t.replace("schedule = \"saturated\"", "schedule = \"constant\""));
    assert_eq!(s["outcome"], "finished", "{s:#}");
    assert!(num(&s["spin_ratio"]) <= 0.01, "{}", s["spin_ratio"]);
    assert!(num(&s["checks"]["peak_contact_force_detumble_n"]) <= 3.0);
}

/// The approach starts without a torque kick: the feedback fades in over `soft_start_s` (the
/// arm starts at rest while the contact point moves with the turning target) and the normal
/// reference speeds up at `accel_m_s2`, so the descent start is no velocity step. Before these,
/// the first sample asked 70 N m and the descent start a 23 N m step within one millisecond.
#[test]
fn approach_starts_without_a_torque_kick() {
    let run = RUNS
        .runs
        .iter()
        .find(|r| r.summary["controller"] == "hybrid")
        .unwrap();
    let text = std::fs::read_to_string(run.out_dir.join("timeseries.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let taus: Vec<usize> = (0..header.len())
        .filter(|&i| header[i].starts_with("tau_"))
        .collect();
    let (mut peak, mut step, mut prev): (f64, f64, Option<Vec<f64>>) = (0.0, 0.0, None);
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        if f[1] != "APPROACH" {
            break;
        }
        let t: f64 = f[0].parse().unwrap();
        let tau: Vec<f64> = taus.iter().map(|&i| f[i].parse().unwrap()).collect();
        peak = tau.iter().fold(peak, |m, v| m.max(v.abs()));
        if let Some(p) = &prev
            && t > 0.2
        {
            step = p
                .iter()
                .zip(&tau)
                .fold(step, |m, (a, b)| m.max((a - b).abs()));
        }
        prev = Some(tau);
    }
    println!("approach: peak |tau| {peak:.2} N m, largest step {step:.3} N m");
    assert!(peak < 30.0, "peak torque {peak} N m in APPROACH");
    assert!(step < 2.0, "torque step {step} N m per ms in APPROACH");
}
