//! `cargo bench -p detumble-io --bench world`: whole scenarios (chaser + target + contact +
//! hybrid controller, RK4 at 1 ms) in the core's closed loop, without file output. Prints the
//! real-time factor of the planar 12 s scenario and of the first 60 s of the spatial one
//! (7 joints, push cycle, thrusters, null space), timed in turns so both see the same machine
//! load, and their ratio (issue 11's goal: spatial ≥ 0.4x planar); then the per-step time of
//! one control sample + world step + observation in DETUMBLE. For MuJoCo's figures in the
//! same run, use `python3 scripts/bench_compare.py`.

use detumble_core::control::Phase;
use detumble_core::sim::{SimSettings, Simulation};
use detumble_io::scenario::{ControllerKind, Scenario, load_scenario};
use divan::Bencher;
use std::path::PathBuf;
use std::time::Instant;

fn scenario() -> Scenario {
    shipped("planar_detumble")
}

fn shipped(name: &str) -> Scenario {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../scenarios/{name}.toml"));
    load_scenario(&p).expect("shipped scenario loads")
}

/// Wall time of one whole run of `sc` for `duration` s, s.
fn timed(sc: &Scenario, duration: f64) -> f64 {
    let mut sim = simulation(sc, duration);
    let t = Instant::now();
    sim.run(&mut []);
    t.elapsed().as_secs_f64()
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
    let planar = scenario();
    let spatial = shipped("spatial_tumble");
    let (dp, ds) = (planar.settings.duration, 60.0);
    let (mut bp, mut bs) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..5 {
        bp = bp.min(timed(&planar, dp));
        bs = bs.min(timed(&spatial, ds));
    }
    let steps = |sc: &Scenario, d: f64| (d / sc.settings.dt).round();
    let (rp, rs) = (dp / bp, ds / bs);
    println!(
        "planar_detumble, hybrid, 3 joints: best of 5 {:.1} ms, {:.0} ns/step, real-time factor {rp:.0}x",
        bp * 1e3,
        bp / steps(&planar, dp) * 1e9,
    );
    println!(
        "spatial_tumble (first 60 s), hybrid, 7 joints: best of 5 {:.1} ms, {:.0} ns/step, real-time factor {rs:.0}x",
        bs * 1e3,
        bs / steps(&spatial, ds) * 1e9,
    );
    println!("spatial / planar real-time factor: {:.2}x", rs / rp);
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
