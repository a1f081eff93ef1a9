//! `cargo bench -p detumble-io`: per-call times of the chaser dynamics (CRBA, bias terms,
//! forward dynamics, generalized J*/H*/c*) on the shipped planar 3R and 3D 7-DOF models.
//! For the Pinocchio comparison in the same run use `python3 scripts/bench_compare.py`.

use detumble_core::algo::{crba, forward, generalized, kinematics, rnea};
use detumble_core::{ChaserData, ChaserLoads, ChaserModel, ChaserState};
use divan::{Bencher, black_box};
use nalgebra::{DVector, UnitQuaternion, Vector3, Vector6};
use std::path::PathBuf;

fn main() {
    divan::main();
}

const MODELS: &[&str] = &["planar_chaser", "arm7_3d"];

fn setup(name: &str) -> (ChaserModel, ChaserData, ChaserState, ChaserLoads) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../models/{name}.urdf"));
    let model = detumble_io::urdf::load_chaser(&path, Some("tip")).expect("shipped model loads");
    let n = model.n();
    let state = ChaserState {
        r_b_w: Vector3::new(0.1, -0.2, 0.3),
        quat_b_w: UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3),
        q: DVector::from_fn(n, |i, _| 0.3 + 0.1 * i as f64),
        v_b_w: Vector3::new(0.01, 0.02, -0.01),
        omega_b_w: Vector3::new(0.02, -0.01, 0.03),
        qd: DVector::from_fn(n, |i, _| 0.2 - 0.05 * i as f64),
    };
    let mut loads = ChaserLoads::zeros(&model);
    loads.tau.fill(1.0);
    loads.f_h_w = Vector6::new(1.0, 0.5, 0.0, 0.0, 0.0, 0.1);
    let data = ChaserData::new(&model);
    (model, data, state, loads)
}

#[divan::bench(args = MODELS)]
fn forward_dynamics(b: Bencher, name: &str) {
    let (m, mut d, s, l) = setup(name);
    b.bench_local(|| forward::forward_dynamics(&m, &mut d, black_box(&s), &l));
}

#[divan::bench(args = MODELS)]
fn crba_with_kinematics(b: Bencher, name: &str) {
    let (m, mut d, s, _) = setup(name);
    b.bench_local(|| {
        kinematics::forward_kinematics(&m, &mut d, black_box(&s));
        crba::crba(&m, &mut d);
    });
}

#[divan::bench(args = MODELS)]
fn bias_with_kinematics(b: Bencher, name: &str) {
    let (m, mut d, s, _) = setup(name);
    b.bench_local(|| {
        kinematics::forward_kinematics(&m, &mut d, black_box(&s));
        kinematics::velocities(&m, &mut d, &s);
        rnea::bias(&m, &mut d, &s);
    });
}

#[divan::bench(args = MODELS)]
fn generalized_jstar_hstar_cstar(b: Bencher, name: &str) {
    let (m, mut d, s, _) = setup(name);
    forward::evaluate(&m, &mut d, &s);
    b.bench_local(|| generalized::generalized(&m, &mut d, black_box(&s)));
}
