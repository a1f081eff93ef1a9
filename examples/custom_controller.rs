//! Your own controller in Detumble's closed loop, with every output of `detumble run`
//! (timeseries.csv, diagnostics.csv with your telemetry, summary.json, plots, animation.gif,
//! replay.html), on the shipped planar scenario:
//!
//! ```sh
//! cargo run --release -p detumble --example custom_controller -- OUT_DIR
//! ```
//!
//! The controller is a plain PD on the tip through the generalized Jacobian (`τ = J*ᵀ F`):
//! no impedance, no phases of the built-in hybrid controller; compare its summary with
//! `detumble run scenarios/planar_detumble.toml`.

use detumble::core::algo::{forward, generalized};
use detumble::{ChaserData, ChaserModel, Command, Controller, End, Measurement, Phase, Status};
use nalgebra::Vector3;
use std::error::Error;
use std::path::Path;

/// Holds the tip on the contact point, which turns with the target, and presses it `depth`
/// into the face (lowering the reference at 1 cm/s from where the tip starts); lets go and backs
/// off when a push there would no longer brake the spin.
struct TipPd {
    model: ChaserModel,
    data: ChaserData,
    p_c_t: Vector3<f64>,
    n_t: Vector3<f64>,
    depth: f64,
    z: Option<f64>,
    pushing: bool,
    error: f64,
}

impl Controller for TipPd {
    fn name(&self) -> &str {
        "tip_pd"
    }

    fn update(&mut self, m: &Measurement, cmd: &mut Command) -> Status {
        let (s, tg) = (&m.chaser, &m.target);
        forward::evaluate(&self.model, &mut self.data, s);
        generalized::generalized(&self.model, &mut self.data, s);
        let a_t = tg.quat_t_w.to_rotation_matrix();
        let braking = (a_t.inverse() * tg.omega_t_w).dot(&self.p_c_t.cross(&-self.n_t)) < 0.0;
        let end = (self.pushing && !braking).then_some(End::Finished);
        self.pushing &= braking;
        // Normal coordinate of the reference: from the start gap down to -depth, or back out.
        let d = &self.data;
        let gap = (a_t.inverse() * (d.tip_pos_w - tg.r_t_w) - self.p_c_t).dot(&self.n_t);
        let target_z = if self.pushing { -self.depth } else { 0.05 };
        let z = self.z.get_or_insert(gap);
        *z += (target_z - *z).clamp(-1e-5, 1e-5);
        let r = a_t * (self.p_c_t + self.n_t * *z);
        let (x_d, v_d) = (tg.r_t_w + r, tg.v_t_w + tg.omega_t_w.cross(&r));
        // Tip velocity J u, then F = K_p (x_d - x) + K_d (v_d - v) and τ = J*ᵀ F - c q̇.
        let mut v = Vector3::zeros();
        for row in 0..3 {
            v[row] = (0..3)
                .map(|k| d.j_tip[(row, k)] * s.v_b_w[k] + d.j_tip[(row, 3 + k)] * s.omega_b_w[k])
                .sum::<f64>()
                + (0..self.model.n())
                    .map(|j| d.j_tip[(row, 6 + j)] * s.qd[j])
                    .sum::<f64>();
        }
        let f = (x_d - d.tip_pos_w) * 400.0 + (v_d - v) * 120.0;
        self.error = (x_d - d.tip_pos_w).norm();
        for j in 0..self.model.n() {
            cmd.tau[j] = (0..3).map(|row| d.j_star[(row, j)] * f[row]).sum::<f64>() - 5.0 * s.qd[j];
        }
        let phase = if self.pushing { "PUSH" } else { "BACK_OFF" };
        Status {
            phase: Phase::Custom(phase),
            end,
        }
    }

    fn telemetry_names(&self) -> Vec<String> {
        vec!["tip_error_m".into()]
    }

    fn telemetry(&self, out: &mut [f64]) {
        out[0] = self.error;
    }
}

/// Runs the example into `out`; returns the summary (the integration test calls this).
pub fn run(out: &Path) -> Result<detumble::Summary, Box<dyn Error>> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/planar_detumble.toml"
    );
    let sc = detumble::load_scenario(Path::new(path))?;
    let (point, normal) = sc
        .controller
        .task
        .as_ref()
        .and_then(|t| t.point_and_normal())
        .ok_or("the scenario has no fixed contact point")?;
    let ctrl = TipPd {
        model: sc.model.chaser.clone(),
        data: ChaserData::new(&sc.model.chaser),
        p_c_t: point.into(),
        n_t: Vector3::from(normal).normalize(),
        depth: 0.005,
        z: None,
        pushing: true,
        error: f64::NAN,
    };
    // Claim the directory (a lock and a manifest of every file the run writes), run, draw.
    let dir = detumble::io::outdir::OutDir::claim(out)?;
    let result = detumble::run_with(&sc, Box::new(ctrl), None, &dir.view(), &mut [])?;
    detumble::viz::render_into(&dir.view(), &sc, &Default::default())?;
    dir.finish()?;
    Ok(result.summary)
}

fn main() -> Result<(), Box<dyn Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "custom-controller".into());
    let s = run(Path::new(&out))?;
    println!(
        "{}: outcome {}, spin ratio {:.4}, peak force {:.2} N; outputs in {out}",
        s.controller,
        s.outcome.name(),
        s.spin_ratio.unwrap_or(f64::NAN),
        s.peak_contact_force_n
    );
    Ok(())
}
