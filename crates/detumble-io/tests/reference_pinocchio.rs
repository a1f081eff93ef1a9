//! Regression against Pinocchio (fixtures made by scripts/make_pinocchio_fixtures.py, committed
//! in tests/fixtures/): H, c, the tip Jacobian and pose, forward dynamics with joint torques and
//! tip and base wrenches, J*, H*, c*, the drift term, momentum and kinetic energy, all to 1e-10
//! relative, on three models of our own (planar 3R; 3D 7-DOF with an off-centre base CoM and
//! non-diagonal inertias; revolute + prismatic + fixed).

use detumble_core::algo::{forward, generalized, momentum};
use detumble_core::{ChaserData, ChaserModel};
use detumble_io::inspect::parse_state;
use detumble_io::urdf::load_chaser;
use serde_json::Value;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    match v {
        Value::Array(rows) if rows.first().is_some_and(Value::is_array) => rows
            .iter()
            .map(|r| {
                r.as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            })
            .collect(),
        Value::Array(xs) => vec![xs.iter().map(|x| x.as_f64().unwrap()).collect()],
        other => vec![vec![other.as_f64().unwrap()]],
    }
}

/// max |a - b| <= tol * max |b| (absolute 1e-12 for an all-zero reference).
fn assert_close(what: &str, got: &[Vec<f64>], want: &[Vec<f64>], tol: f64) {
    assert_eq!(got.len(), want.len(), "{what}: rows");
    let scale = want.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut worst = 0.0f64;
    for (g, w) in got.iter().zip(want) {
        assert_eq!(g.len(), w.len(), "{what}: columns");
        for (a, b) in g.iter().zip(w) {
            worst = worst.max((a - b).abs());
        }
    }
    let bound = if scale > 0.0 { tol * scale } else { 1e-12 };
    assert!(
        worst <= bound,
        "{what}: max error {worst:e} > {bound:e} (scale {scale:e})"
    );
}

fn rows_of<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::Storage<f64, R, C>>(
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn check_model(name: &str) {
    let fixture: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join(format!("tests/fixtures/pinocchio_{name}.json")))
            .unwrap(),
    )
    .unwrap();
    let model: ChaserModel = load_chaser(
        &root().join(format!("models/{name}.urdf")),
        Some(fixture["tip"].as_str().unwrap()),
    )
    .unwrap();
    let mut d = ChaserData::new(&model);
    let cases = fixture["cases"].as_array().unwrap();
    assert!(cases.len() >= 5);
    for (k, case) in cases.iter().enumerate() {
        let (state, loads) = parse_state(&case["input"].to_string(), "fixture", &model).unwrap();
        forward::evaluate(&model, &mut d, &state);
        forward::solve_accelerations(&model, &mut d, &loads).unwrap();
        generalized::generalized(&model, &mut d, &state);
        let me = momentum::momentum_energy(&model, &d);
        let e = &case["expected"];
        let t = |q: &str| format!("{name} case {k}: {q}");
        const TOL: f64 = 1e-10;
        assert_close(&t("H"), &rows_of(&d.h), &matrix(&e["H"]), TOL);
        assert_close(
            &t("c"),
            &[d.bias.iter().copied().collect()],
            &matrix(&e["c"]),
            TOL,
        );
        assert_close(&t("J_tip"), &rows_of(&d.j_tip), &matrix(&e["J_tip"]), TOL);
        assert_close(
            &t("udot"),
            &[d.udot.iter().copied().collect()],
            &matrix(&e["udot"]),
            TOL,
        );
        assert_close(
            &t("J_star"),
            &rows_of(&d.j_star),
            &matrix(&e["J_star"]),
            TOL,
        );
        assert_close(
            &t("H_star"),
            &rows_of(&d.h_star),
            &matrix(&e["H_star"]),
            TOL,
        );
        assert_close(
            &t("c_star"),
            &[d.c_star.iter().copied().collect()],
            &matrix(&e["c_star"]),
            TOL,
        );
        assert_close(
            &t("x_gh_dot"),
            &[d.x_gh_dot.iter().copied().collect()],
            &matrix(&e["x_gh_dot"]),
            TOL,
        );
        assert_close(
            &t("P"),
            &[me.p_w.iter().copied().collect()],
            &matrix(&e["P"]),
            TOL,
        );
        let l = &[me.l_com_w.iter().copied().collect()];
        assert_close(
            &t("L_about_system_com"),
            l,
            &matrix(&e["L_about_system_com"]),
            TOL,
        );
        assert_close(
            &t("kinetic_energy"),
            &[vec![me.kinetic_energy]],
            &matrix(&e["kinetic_energy"]),
            TOL,
        );
        assert_close(
            &t("tip_position"),
            &[d.tip_pos_w.iter().copied().collect()],
            &matrix(&e["tip_position"]),
            TOL,
        );
        assert_close(
            &t("tip_rotation"),
            &rows_of(&d.tip_rot_w),
            &matrix(&e["tip_rotation"]),
            TOL,
        );
        assert_close(
            &t("system_com"),
            &[me.com_w.iter().copied().collect()],
            &matrix(&e["system_com"]),
            TOL,
        );
    }
}

#[test]
fn reference_pinocchio_planar_3link() {
    check_model("planar_chaser");
}

#[test]
fn reference_pinocchio_3d_7dof_offset_com_nondiagonal() {
    check_model("arm7_3d");
}

#[test]
fn reference_pinocchio_prismatic_and_fixed_joints() {
    check_model("mixed4");
}
