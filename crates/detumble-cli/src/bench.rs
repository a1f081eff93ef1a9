//! `detumble bench-dynamics`: in-process timings of the dynamics on random states of any model.
//! Each quantity is timed over `iters` calls, 7 samples, and the median ns/call is reported.
//! `generalized` = J*, H*, c* and the drift term from H and c already computed.

use detumble_core::algo::{crba, forward, generalized, jacobian, kinematics, rnea};
use detumble_core::{ChaserData, ChaserLoads, ChaserModel, ChaserState};
use nalgebra::{DVector, UnitQuaternion, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::json;
use std::hint::black_box;
use std::time::Instant;

fn random_states(model: &ChaserModel, k: usize) -> Vec<(ChaserState, ChaserLoads)> {
    let mut r = ChaCha8Rng::seed_from_u64(42);
    let n = model.n();
    (0..k)
        .map(|_| {
            let mut u = |a: f64, b: f64| r.random_range(a..b);
            let s = ChaserState {
                r_b_w: Vector3::new(u(-1.0, 1.0), u(-1.0, 1.0), u(-1.0, 1.0)),
                quat_b_w: UnitQuaternion::from_euler_angles(
                    u(-3.0, 3.0),
                    u(-1.5, 1.5),
                    u(-3.0, 3.0),
                ),
                q: DVector::from_fn(n, |_, _| u(-1.5, 1.5)),
                v_b_w: Vector3::new(u(-0.3, 0.3), u(-0.3, 0.3), u(-0.3, 0.3)),
                omega_b_w: Vector3::new(u(-0.3, 0.3), u(-0.3, 0.3), u(-0.3, 0.3)),
                qd: DVector::from_fn(n, |_, _| u(-1.0, 1.0)),
            };
            let loads = ChaserLoads {
                tau: DVector::from_fn(n, |_, _| u(-5.0, 5.0)),
                f_h_w: Vector6::from_fn(|_, _| u(-2.0, 2.0)),
                f_b_w: Vector6::zeros(),
            };
            (s, loads)
        })
        .collect()
}

fn median_ns(iters: usize, mut f: impl FnMut(usize)) -> f64 {
    for i in 0..iters / 10 + 1 {
        f(i);
    }
    let mut samples: Vec<f64> = (0..7)
        .map(|_| {
            let t = Instant::now();
            for i in 0..iters {
                f(i);
            }
            t.elapsed().as_nanos() as f64 / iters as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[3]
}

/// Runs the timings and returns the JSON report.
pub fn run(model: &ChaserModel, iters: usize) -> serde_json::Value {
    let iters = iters.max(1);
    let states = random_states(model, 64);
    let mut d = ChaserData::new(model);
    let pick = |i: usize| &states[i % states.len()];
    let fd = median_ns(iters, |i| {
        let (s, l) = pick(i);
        let _ = black_box(forward::forward_dynamics(model, &mut d, s, l));
    });
    let kin_ns = median_ns(iters, |i| {
        let (s, _) = pick(i);
        kinematics::forward_kinematics(model, &mut d, s);
        kinematics::velocities(model, &mut d, s);
        black_box(&d.v_com_w);
    });
    let solve_ns = median_ns(iters, |i| {
        let (_, l) = pick(i);
        let _ = black_box(forward::solve_accelerations(model, &mut d, l));
    });
    let crba_ns = median_ns(iters, |i| {
        let (s, _) = pick(i);
        kinematics::forward_kinematics(model, &mut d, s);
        crba::crba(model, &mut d);
        black_box(&d.h);
    });
    let bias_ns = median_ns(iters, |i| {
        let (s, _) = pick(i);
        kinematics::forward_kinematics(model, &mut d, s);
        kinematics::velocities(model, &mut d, s);
        rnea::bias(model, &mut d, s);
        black_box(&d.bias);
    });
    let (s0, _) = pick(0);
    forward::evaluate(model, &mut d, s0);
    jacobian::tip_jacobian(model, &mut d);
    let gen_ns = median_ns(iters, |_| {
        generalized::generalized(model, &mut d, s0);
        black_box(&d.j_star);
    });
    json!({
        "model": model.name,
        "n_joints": model.n(),
        "forward_dynamics_ns": fd,
        "crba_ns": crba_ns,
        "bias_ns": bias_ns,
        "generalized_ns": gen_ns,
        "kinematics_ns": kin_ns,
        "solve_ns": solve_ns,
        "iters": iters,
        "note": "crba and bias include the forward-kinematics pass they need; forward_dynamics is the whole chain from a state",
    })
}
