//! `cargo bench -p detumble-io --bench guards`: what the invariant guards (`[sim.guards]`,
//! `detumble_core::sim::guards`) cost the planar demo, measured in this one process with the
//! guards on (the defaults every run uses) and off (`SimSettings::guards = None`), in the
//! core's closed loop without files (so the guards' share is the largest it can be):
//!
//! - whole 12 s runs, on and off alternating, best and median of each, in wall time and, on
//!   Linux, in the thread's own CPU time (`/proc/thread-self/schedstat`);
//! - the two runs in lockstep, 200 steps of one then 200 of the other, each chunk timed, the
//!   per-chunk minimum over the repetitions summed over the run. Both runs then see the same
//!   load on a shared machine, so this is the figure to quote there (goal ≤ 3 %).
//!
//! Both runs must end in the same state, bit for bit (asserted): the guards only read.
//! `GUARDS_BENCH_N` sets the number of whole runs of each (default 40; lockstep repetitions
//! are half of it). Timings are never asserted.

use detumble_core::sim::{SimSettings, Simulation, Stop};
use detumble_io::scenario::{ControllerKind, Scenario, load_scenario};
use std::time::Instant;

fn scenario() -> Scenario {
    let p = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/planar_detumble.toml");
    load_scenario(&p).expect("shipped scenario loads")
}

fn simulation(sc: &Scenario, guarded: bool) -> Simulation {
    let built = sc
        .build_controller(ControllerKind::Hybrid)
        .expect("hybrid builds");
    let settings = SimSettings {
        guards: if guarded {
            sc.settings.guards.clone()
        } else {
            None
        },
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

/// This thread's time on a core so far, s (Linux), or `None`.
fn cpu_time() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 * 1e-9)
}

/// Wall and CPU seconds of one whole run, and its final state's bits (time, chaser q, target
/// attitude and rate).
fn timed(sc: &Scenario, guarded: bool) -> (f64, Option<f64>, Vec<u64>) {
    let mut sim = simulation(sc, guarded);
    let c = cpu_time();
    let t = Instant::now();
    let stop = sim.run(&mut []);
    let wall = t.elapsed().as_secs_f64();
    let cpu = c.zip(cpu_time()).map(|(a, b)| b - a);
    assert!(matches!(stop, Stop::Completed), "the demo runs to the end");
    let s = sim.state();
    let bits = std::iter::once(s.t)
        .chain(s.chaser.q.iter().copied())
        .chain(s.target.quat_b_w.coords.iter().copied())
        .chain(s.target.omega_b_w.iter().copied())
        .map(f64::to_bits)
        .collect();
    (wall, cpu, bits)
}

fn best(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::INFINITY, f64::min)
}

fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// One line: best and median of the guarded and unguarded times and the guards' share.
fn report(what: &str, on: &[f64], off: &[f64], steps: f64) {
    let (b_on, b_off) = (best(on), best(off));
    let (m_on, m_off) = (median(on), median(off));
    println!(
        "{what}: best on {:.1} ms ({:.0} ns/step), off {:.1} ms ({:.0} ns/step), guards {:+.2} %; median on {:.1} ms, off {:.1} ms, guards {:+.2} %",
        b_on * 1e3,
        b_on / steps * 1e9,
        b_off * 1e3,
        b_off / steps * 1e9,
        100.0 * (b_on / b_off - 1.0),
        m_on * 1e3,
        m_off * 1e3,
        100.0 * (m_on / m_off - 1.0)
    );
}

/// The two runs in lockstep: chunks of `chunk` steps, guarded and unguarded in turn (which
/// goes first alternating), each chunk timed. Both then see the same load on a shared machine;
/// the per-chunk minimum over `reps` repetitions, summed over the run, is the estimate.
fn lockstep(sc: &Scenario, reps: usize, chunk: u64) -> (f64, f64) {
    let steps = sc.settings.steps();
    let chunks = steps.div_ceil(chunk) as usize;
    let (mut min_on, mut min_off) = (vec![f64::INFINITY; chunks], vec![f64::INFINITY; chunks]);
    for rep in 0..reps {
        let mut sims = [simulation(sc, true), simulation(sc, false)];
        for j in 0..chunks {
            let order = if (rep + j) % 2 == 0 { [0, 1] } else { [1, 0] };
            for k in order {
                let end = ((j as u64 + 1) * chunk).min(steps);
                let t = Instant::now();
                while sims[k].steps_done() < end {
                    let _ = sims[k].advance(&mut []).expect("the demo does not diverge");
                }
                let dt = t.elapsed().as_secs_f64();
                let m = if k == 0 {
                    &mut min_on[j]
                } else {
                    &mut min_off[j]
                };
                *m = m.min(dt);
            }
        }
        let [a, b] = &sims;
        assert_eq!(a.state().t.to_bits(), b.state().t.to_bits());
        assert_eq!(
            a.state().chaser.q,
            b.state().chaser.q,
            "guards changed the run"
        );
    }
    (min_on.iter().sum(), min_off.iter().sum())
}

fn main() {
    let sc = scenario();
    assert!(sc.settings.guards.is_some(), "the demo is guarded");
    let n: usize = std::env::var("GUARDS_BENCH_N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(40);
    let (mut on, mut off, mut cpu_on, mut cpu_off) = (vec![], vec![], vec![], vec![]);
    let mut reference = None;
    for i in 0..n {
        // Alternate which goes first, so neither always runs on a warmer cache.
        let order = if i % 2 == 0 {
            [true, false]
        } else {
            [false, true]
        };
        for guarded in order {
            let (t, cpu, bits) = timed(&sc, guarded);
            match &reference {
                None => reference = Some(bits),
                Some(r) => assert_eq!(r, &bits, "guards changed the run"),
            }
            let (w, c) = if guarded {
                (&mut on, &mut cpu_on)
            } else {
                (&mut off, &mut cpu_off)
            };
            w.push(t);
            c.extend(cpu);
        }
    }
    let steps = sc.settings.steps() as f64;
    println!(
        "planar demo, {steps} steps, {n} runs each, alternating; final state identical with and without guards"
    );
    report("wall", &on, &off, steps);
    if !cpu_on.is_empty() {
        report("cpu ", &cpu_on, &cpu_off, steps);
    }
    let reps = (n / 2).max(3);
    let (on, off) = lockstep(&sc, reps, 200);
    println!(
        "lockstep, chunks of 200 steps, per-chunk minimum of {reps} repetitions summed: on {:.1} ms ({:.0} ns/step), off {:.1} ms ({:.0} ns/step), guards {:+.2} %",
        on * 1e3,
        on / steps * 1e9,
        off * 1e3,
        off / steps * 1e9,
        100.0 * (on / off - 1.0)
    );
}
