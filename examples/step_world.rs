//! The minimal closed loop, writing no files: the shipped planar scenario under the built-in
//! hybrid controller, stepped by hand, printing the target's spin once a simulated second.
//!
//! ```sh
//! cargo run --release -p detumble --example step_world
//! ```

use detumble::{ControllerKind, Sample, Simulation, load_scenario};
use std::ops::ControlFlow;
use std::path::Path;

/// Steps the whole run, printing as it goes; returns the simulation at its end (the
/// integration test calls this).
pub fn run() -> Result<Simulation, Box<dyn std::error::Error>> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/planar_detumble.toml"
    );
    let sc = load_scenario(Path::new(path))?;
    let built = sc.build_controller(ControllerKind::Hybrid)?;
    let mut sim = Simulation::new(
        sc.model.clone(),
        sc.initial.clone(),
        built.controller,
        sc.settings.clone(),
    )?;
    let w0 = sc.initial.target.omega_b_w.norm();
    // An observer is any FnMut(&Sample) -> ControlFlow.
    let mut print = |x: &Sample<'_>| {
        if x.step % 1000 == 0 {
            let spin = x.state.target.omega_b_w.norm() / w0;
            let push = x.obs.contact.lambda;
            println!(
                "t {:5.1} s  {:<9} spin {spin:.4}  push {push:.3} N",
                x.state.t,
                x.phase.label()
            );
        }
        ControlFlow::Continue(())
    };
    while sim.steps_done() < sim.total_steps() {
        if sim.advance(&mut [&mut print])?.is_break() {
            break;
        }
    }
    Ok(sim)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let sim = run()?;
    match sim.end() {
        Some((end, t)) => println!("{end:?} at {t:.3} s"),
        None => println!("no end before {:.1} s", sim.state().t),
    }
    Ok(())
}
