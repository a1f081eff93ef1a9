//! `cargo bench -p detumble-io --bench world`: the whole planar scenario (chaser + target +
//! contact + hybrid controller, RK4 at 1 ms). Prints the per-step time of one control sample +
//! world step + observation in DETUMBLE, and the real-time factor of the whole 12 s scenario
//! without file output. For MuJoCo's chaser-alone figure in the same run, use
//! `python3 scripts/bench_compare.py`.

use detumble_core::control::{Controller, Measurement, Phase};
use detumble_core::sim::{self, WorldData, WorldState};
use detumble_io::run::controller_for;
use detumble_io::scenario::{ControllerKind, Scenario, load_scenario};
use divan::{Bencher, black_box};
use nalgebra::DVector;
use std::path::PathBuf;
use std::time::Instant;

fn scenario() -> Scenario {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/planar_detumble.toml");
    load_scenario(&p).expect("shipped scenario loads")
}

/// Runs `steps` steps (control every step); returns the final state.
fn simulate(
    sc: &Scenario,
    ctrl: &mut dyn Controller,
    s: &mut WorldState,
    d: &mut WorldData,
    tau: &mut DVector<f64>,
    steps: usize,
) {
    let mut o = sim::observe(&sc.model, d, s);
    for _ in 0..steps {
        let m = Measurement {
            state: s,
            contact_force_w: o.contact.force_on_tip_w,
        };
        ctrl.update(&m, tau);
        sim::step_observed(&sc.model, d, s, tau, sc.dt).expect("no divergence");
        o = sim::observe(&sc.model, d, s);
    }
}

fn main() {
    let sc = scenario();
    let steps = (sc.duration / sc.dt).round() as usize;
    let mut best = f64::INFINITY;
    for _ in 0..7 {
        let mut ctrl = controller_for(&sc, ControllerKind::Hybrid).expect("hybrid builds");
        let mut s = sc.initial.clone();
        let mut d = WorldData::new(&sc.model, &s);
        let mut tau = DVector::zeros(sc.model.chaser.n());
        let t = Instant::now();
        simulate(&sc, ctrl.as_mut(), &mut s, &mut d, &mut tau, steps);
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!(
        "planar_detumble, hybrid, {steps} steps: best of 7 {:.1} ms, {:.0} ns/step, real-time factor {:.0}x",
        best * 1e3,
        best / steps as f64 * 1e9,
        sc.duration / best
    );
    divan::main();
}

/// One control sample + RK4 world step + observation, mid-DETUMBLE.
#[divan::bench]
fn hybrid_step_in_detumble(b: Bencher) {
    let sc = scenario();
    let mut ctrl = controller_for(&sc, ControllerKind::Hybrid).expect("hybrid builds");
    let mut s = sc.initial.clone();
    let mut d = WorldData::new(&sc.model, &s);
    let mut tau = DVector::zeros(sc.model.chaser.n());
    simulate(&sc, ctrl.as_mut(), &mut s, &mut d, &mut tau, 5000);
    assert_eq!(ctrl.phase(), Phase::Detumble);
    let mut o = sim::observe(&sc.model, &mut d, &s);
    b.bench_local(|| {
        let m = Measurement {
            state: &s,
            contact_force_w: o.contact.force_on_tip_w,
        };
        ctrl.update(&m, &mut tau);
        let mut s2 = s.clone();
        sim::step_observed(&sc.model, &mut d, &mut s2, &tau, sc.dt).expect("no divergence");
        o = sim::observe(&sc.model, &mut d, black_box(&s));
    });
}
