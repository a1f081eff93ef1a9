//! The plots of a run (PNG and SVG, 1200 x 800), drawn with plotters from the run's files: target
//! spin with touch-down and FINISHED marked, contact force with the push reference, tip error in
//! the target frame, joint torques, base drift, conservation errors (log scale); and the spin
//! overlay of `compare`. Text uses the embedded DejaVu Sans (plotters' `ab_glyph`), so no
//! system font library is involved.
//!
//! This module picks the columns and lays out the figures; [`mod@chart`] draws them.

pub mod chart;

pub use chart::{Line, Panel, SIZE, register_font, save};

use crate::VizError;
use crate::trace::Trace;
use std::path::{Path, PathBuf};

fn col(tr: &Trace, name: &str) -> Vec<f64> {
    tr.series.col(name).map(<[f64]>::to_vec).unwrap_or_default()
}

fn dcol(tr: &Trace, name: &str) -> Vec<f64> {
    tr.diag.col(name).map(<[f64]>::to_vec).unwrap_or_default()
}

fn line(label: &str, x: &[f64], y: Vec<f64>) -> Line {
    Line {
        label: label.into(),
        x: x.to_vec(),
        y,
    }
}

/// Every plot of one run into `dir` (usually `RUN/plots/`). Returns the files written.
pub fn run_plots(tr: &Trace, dir: &Path) -> Result<Vec<PathBuf>, VizError> {
    std::fs::create_dir_all(dir).map_err(|e| VizError::Io(format!("{}: {e}", dir.display())))?;
    let t = tr.t().to_vec();
    let td = tr.diag.col("t_s").map(<[f64]>::to_vec).unwrap_or_default();
    let x = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(1.0).max(1e-9),
    );
    let mut events: Vec<(f64, &str)> = Vec::new();
    if let Some(a) = tr.event("t_touchdown_s") {
        events.push((a, "touch-down"));
    }
    if let Some(b) = tr.event("t_finished_s") {
        events.push((b, "FINISHED"));
    }
    let label = tr.label();
    let mut files = Vec::new();
    let p = |title: &str, ylab: &str, lines: Vec<Line>, log: bool| Panel {
        title: format!("{label}: {title}"),
        ylab: ylab.into(),
        lines,
        log,
        events: events.clone(),
    };
    // Spin.
    let (wx, wy, wz) = (
        col(tr, "omega_t_w_x_rad_s"),
        col(tr, "omega_t_w_y_rad_s"),
        col(tr, "omega_t_w_z_rad_s"),
    );
    let wn: Vec<f64> = (0..t.len())
        .map(|i| (wx[i] * wx[i] + wy[i] * wy[i] + wz[i] * wz[i]).sqrt())
        .collect();
    files.extend(save(
        dir,
        "spin",
        &[p(
            "target angular velocity",
            "angular velocity (rad/s)",
            vec![
                line("|ω_t|", &t, wn),
                line("ω_t x", &t, wx),
                line("ω_t y", &t, wy),
                line("ω_t z", &t, wz),
            ],
            false,
        )],
        x,
    )?);
    // Contact force: λ = -f_t · n (force on the target points into it).
    let f: Vec<[f64; 3]> = (0..t.len())
        .map(|i| ["x", "y", "z"].map(|a| col(tr, &format!("f_c_w_{a}_n"))[i]))
        .collect();
    let nrm: Vec<[f64; 3]> = (0..t.len())
        .map(|i| ["x", "y", "z"].map(|a| col(tr, &format!("n_c_w_{a}"))[i]))
        .collect();
    let lam: Vec<f64> = f
        .iter()
        .zip(&nrm)
        .map(|(f, n)| -(f[0] * n[0] + f[1] * n[1] + f[2] * n[2]))
        .collect();
    let mut force = vec![line("λ (contact push)", &t, lam)];
    let fref = dcol(tr, "f_ref_n");
    if fref.iter().any(|v| v.is_finite()) {
        force.push(line("F_ref (push reference)", &td, fref));
    }
    files.extend(save(
        dir,
        "contact_force",
        &[p("contact force", "force (N)", force, false)],
        x,
    )?);
    // Tip error in the target frame (target-frame controllers).
    let gap = dcol(tr, "gap_m");
    if gap.iter().any(|v| v.is_finite()) {
        // After FINISHED the tip backs away on purpose and the errors grow without meaning;
        // plotting them would squash the DETUMBLE phase to a flat line, so the window ends
        // shortly after FINISHED.
        let x_err = match tr.event("t_finished_s") {
            Some(tf) => (x.0, x.1.min(tf + 0.05 * (x.1 - x.0))),
            None => x,
        };
        let td: Vec<f64> = td.iter().copied().take_while(|v| *v <= x_err.1).collect();
        let keep = td.len();
        let mm = |v: Vec<f64>| {
            v.into_iter()
                .take(keep)
                .map(|x| x * 1e3)
                .collect::<Vec<_>>()
        };
        let deg = |v: Vec<f64>| {
            v.into_iter()
                .take(keep)
                .map(f64::to_degrees)
                .collect::<Vec<_>>()
        };
        files.extend(save(
            dir,
            "tip_error",
            &[
                p(
                    "normal gap to the contact point",
                    "gap (mm)",
                    vec![
                        line("gap z", &td, mm(gap)),
                        line("command z_c", &td, mm(dcol(tr, "z_cmd_m"))),
                    ],
                    false,
                ),
                p(
                    "tangential error",
                    "error (mm)",
                    vec![line("|y|", &td, mm(dcol(tr, "tangential_error_m")))],
                    false,
                ),
                p(
                    "tip attitude error",
                    "error (deg)",
                    vec![line("|e_o|", &td, deg(dcol(tr, "orientation_error_rad")))],
                    false,
                ),
            ],
            x_err,
        )?);
    }
    // Joint torques.
    let taus = (1..=tr.n_joints)
        .map(|k| line(&format!("τ_{k}"), &t, col(tr, &format!("tau_{k}_nm"))))
        .collect();
    files.extend(save(
        dir,
        "joint_torques",
        &[p("joint torques", "torque (N m)", taus, false)],
        x,
    )?);
    // Base drift: position from the start and attitude angle from the start.
    let r: Vec<Vec<f64>> = ["x", "y", "z"]
        .iter()
        .map(|a| col(tr, &format!("r_b_w_{a}_m")))
        .collect();
    let q: Vec<Vec<f64>> = ["w", "x", "y", "z"]
        .iter()
        .map(|a| col(tr, &format!("quat_b_w_{a}")))
        .collect();
    let drift = |k: usize| r[k].iter().map(|v| (v - r[k][0]) * 1e3).collect::<Vec<_>>();
    let angle: Vec<f64> = (0..t.len())
        .map(|i| {
            // Angle of q0⁻¹ q: 2 acos |<q0, q>|.
            let d: f64 = (0..4).map(|c| q[c][0] * q[c][i]).sum();
            (2.0 * d.abs().min(1.0).acos()).to_degrees()
        })
        .collect();
    files.extend(save(
        dir,
        "base_drift",
        &[
            p(
                "base CoM displacement",
                "displacement (mm)",
                vec![
                    line("x", &t, drift(0)),
                    line("y", &t, drift(1)),
                    line("z", &t, drift(2)),
                ],
                false,
            ),
            p(
                "base attitude change",
                "angle (deg)",
                vec![line("rotation from start", &t, angle)],
                false,
            ),
        ],
        x,
    )?);
    // Conservation: momentum drift and energy balance, relative.
    let s = &tr.summary;
    let p0: Vec<f64> = ["x", "y", "z"]
        .iter()
        .map(|a| col(tr, &format!("P_w_{a}_n_s"))[0])
        .collect();
    let l: Vec<Vec<f64>> = ["x", "y", "z"]
        .iter()
        .map(|a| col(tr, &format!("L_w_{a}_n_m_s")))
        .collect();
    let pc: Vec<Vec<f64>> = ["x", "y", "z"]
        .iter()
        .map(|a| col(tr, &format!("P_w_{a}_n_s")))
        .collect();
    let impulse = s["contact_impulse_n_s"].as_f64().unwrap_or(0.0);
    let p_scale = (p0.iter().map(|v| v * v).sum::<f64>().sqrt())
        .max(impulse)
        .max(1e-300);
    let l_scale = (0..3)
        .map(|k| l[k][0] * l[k][0])
        .sum::<f64>()
        .sqrt()
        .max(1e-300);
    let dp: Vec<f64> = (0..t.len())
        .map(|i| {
            (0..3)
                .map(|k| (pc[k][i] - p0[k]).powi(2))
                .sum::<f64>()
                .sqrt()
                / p_scale
        })
        .collect();
    let dl: Vec<f64> = (0..t.len())
        .map(|i| {
            (0..3)
                .map(|k| (l[k][i] - l[k][0]).powi(2))
                .sum::<f64>()
                .sqrt()
                / l_scale
        })
        .collect();
    let te = col(tr, "T_j");
    let (wa, wc) = (dcol(tr, "w_act_j"), dcol(tr, "w_contact_j"));
    let n = te.len().min(wa.len()).min(wc.len());
    let e_scale = te
        .first()
        .copied()
        .unwrap_or(0.0)
        .max(wa.iter().fold(0.0, |a: f64, b| a.max(b.abs())))
        .max(1e-300);
    let de: Vec<f64> = (0..n)
        .map(|i| (te[i] - te[0] - wa[i] - wc[i]).abs() / e_scale)
        .collect();
    files.extend(save(
        dir,
        "conservation",
        &[p(
            "momentum drift and energy balance (relative)",
            "relative error",
            vec![
                line("|P - P0| / J", &t, dp),
                line("|L - L0| / |L0|", &t, dl),
                line("|T - T0 - W_act - W_c| / scale", &t[..n], de),
            ],
            true,
        )],
        x,
    )?);
    Ok(files)
}

/// The `compare` overlay: target spin along the initial spin axis, every controller.
pub fn compare_spin(runs: &[Trace], dir: &Path) -> Result<Vec<PathBuf>, VizError> {
    std::fs::create_dir_all(dir).map_err(|e| VizError::Io(format!("{}: {e}", dir.display())))?;
    let mut lines = Vec::new();
    let mut x = (0.0f64, 1e-9f64);
    let mut scenario = String::new();
    for tr in runs {
        let t = tr.t().to_vec();
        let w: Vec<Vec<f64>> = ["x", "y", "z"]
            .iter()
            .map(|a| col(tr, &format!("omega_t_w_{a}_rad_s")))
            .collect();
        let w0 = [w[0][0], w[1][0], w[2][0]];
        let n0 = (w0[0] * w0[0] + w0[1] * w0[1] + w0[2] * w0[2])
            .sqrt()
            .max(1e-300);
        let along: Vec<f64> = (0..t.len())
            .map(|i| (0..3).map(|k| w[k][i] * w0[k]).sum::<f64>() / n0)
            .collect();
        x.1 = x.1.max(t.last().copied().unwrap_or(0.0));
        scenario = tr.summary["scenario"].as_str().unwrap_or("").to_string();
        lines.push(line(
            tr.summary["controller"].as_str().unwrap_or("?"),
            &t,
            along,
        ));
    }
    save(
        dir,
        "compare_spin",
        &[Panel {
            title: format!("{scenario}: target spin along its initial axis, every controller"),
            ylab: "angular velocity (rad/s)".into(),
            lines,
            log: false,
            events: Vec::new(),
        }],
        x,
    )
}
