//! `cargo bench -p detumble-io --bench logging`: what writing `timeseries.csv` and
//! `diagnostics.csv` every step costs the planar demo. Prints the loop's real-time factor with
//! every row logged (through the writer thread, drain included) and with logging off, their
//! ratio (goal ≥ 0.85), and what formatting alone costs per row on one core. Never asserted.

use detumble_core::sim::{Sample, SimSettings, Simulation};
use detumble_io::run::{CsvLog, RowWriter, csv_header, diag_header};
use detumble_io::scenario::{ControllerKind, Scenario, load_scenario};
use std::ops::ControlFlow;
use std::path::PathBuf;
use std::time::Instant;

fn scenario() -> Scenario {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/planar_detumble.toml");
    load_scenario(&p).expect("shipped scenario loads")
}

fn sim(sc: &Scenario, log_every: usize) -> Simulation {
    let built = sc
        .build_controller(ControllerKind::Hybrid)
        .expect("hybrid builds");
    let settings = SimSettings {
        log_every,
        ..sc.settings.clone()
    };
    Simulation::new(
        sc.model.clone(),
        sc.initial.clone(),
        built.controller,
        settings,
    )
    .unwrap()
}

/// Seconds of one run, logging every row to `dir` (or nothing with `log = false`).
fn timed(sc: &Scenario, log: bool, dir: &std::path::Path) -> f64 {
    let mut s = sim(sc, if log { 1 } else { usize::MAX });
    let names = s.telemetry_names().to_vec();
    let out = detumble_io::outdir::OutDir::claim(dir).unwrap();
    let mut csv = CsvLog::start(&out.view(), sc.model.chaser.n(), &names).unwrap();
    let t = Instant::now();
    s.run(&mut [&mut csv]);
    csv.finish(true).unwrap();
    let wall = t.elapsed().as_secs_f64();
    out.finish().unwrap();
    wall
}

fn main() {
    let sc = scenario();
    let dir = tempfile::tempdir().unwrap();
    let (mut on, mut off) = (Vec::new(), Vec::new());
    for _ in 0..7 {
        on.push(timed(&sc, true, dir.path()));
        off.push(timed(&sc, false, dir.path()));
    }
    let best = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let (b_on, b_off) = (best(&on), best(&off));
    let d = sc.settings.duration;
    println!(
        "planar demo, best of 7: logging every step {:.0}x real time, logging off {:.0}x, ratio {:.3}",
        d / b_on,
        d / b_off,
        b_off / b_on
    );
    // Formatting alone: the rows of one run, formatted into memory on this thread.
    let mut rows: Vec<(f64, &'static str, Vec<f64>, Vec<f64>)> = Vec::new();
    let mut s = sim(&sc, 1);
    let mut grab = |x: &Sample<'_>| {
        let (mut a, mut b) = (Vec::new(), Vec::new());
        detumble_io::run::state_values(x, &mut a);
        detumble_io::run::diag_values(x, &mut b);
        rows.push((x.state.t, x.phase.label(), a, b));
        ControlFlow::Continue(())
    };
    s.run(&mut [&mut grab]);
    let mut fmt = RowWriter::default();
    let mut sink = Vec::with_capacity(64 << 20);
    let t = Instant::now();
    for (t_s, phase, a, b) in &rows {
        fmt.row(&mut sink, *t_s, phase, a).unwrap();
        fmt.row(&mut sink, *t_s, phase, b).unwrap();
    }
    let f = t.elapsed().as_secs_f64();
    let per = f / rows.len() as f64;
    println!(
        "formatting alone: {:.0} ns per logged step (both files, {} + {} columns), {:.0}% of a step with logging off",
        per * 1e9,
        csv_header(3).len(),
        diag_header(s.telemetry_names()).len(),
        100.0 * per / (b_off / rows.len() as f64)
    );
}
