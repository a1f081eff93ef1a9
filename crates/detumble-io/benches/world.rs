//! `cargo bench -p detumble-io --bench world`: the whole planar scenario (chaser + target +
//! contact + hybrid controller, RK4 at 1 ms) in the core's closed loop. Prints the real-time
//! factor of the whole 12 s scenario without file output, and the per-step time of one control
//! sample + world step + observation in DETUMBLE. For MuJoCo's chaser-alone figure in the same
//! run, use `python3 scripts/bench_compare.py`.

use detumble_core::control::Phase;
use detumble_core::sim::{SimSettings, Simulation};
use detumble_io::scenario::{ControllerKind, Scenario, load_scenario};
use divan::Bencher;
use std::path::PathBuf;
use std::time::Instant;

fn scenario() -> Scenario {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/planar_detumble.toml");
    load_scenario(&p).expect("shipped scenario loads")
}

fn simulation(sc: &Scenario, duration: f64) -> Simulation {
    let built = sc
        .build_controller(ControllerKind::Hybrid)
        .expect("hybrid builds");
    let settings = SimSettings {
        duration,
        ..sc.settings.clone()
    };
    Simulation::new(
        sc.model.clone(),
        sc.initial.clone(),
        built.controller,
        settings,
    )
    .expect("valid settings")
}

fn main() {
    let sc = scenario();
    let steps = sc.settings.steps();
    let mut best = f64::INFINITY;
    for _ in 0..7 {
        let mut sim = simulation(&sc, sc.settings.duration);
        let t = Instant::now();
        sim.run(&mut []);
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!(
        "planar_detumble, hybrid, {steps} steps: best of 7 {:.1} ms, {:.0} ns/step, real-time factor {:.0}x",
        best * 1e3,
        best / steps as f64 * 1e9,
        sc.settings.duration / best
    );
    divan::main();
}

/// One control sample + RK4 world step + observation, mid-DETUMBLE.
#[divan::bench]
fn hybrid_step_in_detumble(b: Bencher) {
    let sc = scenario();
    let mut sim = simulation(&sc, 1e6);
    assert!(
        sim.run_until(5.0, &mut [])
            .expect("no divergence")
            .is_continue()
    );
    assert_eq!(sim.phase(), Phase::Detumble);
    b.bench_local(|| {
        let _ = sim.advance(&mut []).expect("no divergence");
    });
}
