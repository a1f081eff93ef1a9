//! The plots of a run (PNG and SVG, 1200 x 800), drawn with plotters from the run's files: target
//! spin with touch-down and FINISHED marked, contact force with the push reference, tip error in
//! the target frame, joint torques, base drift, conservation errors (log scale); and the spin
//! overlay of `compare`. Text uses the embedded DejaVu Sans (plotters' `ab_glyph`), so no
//! system font library is involved.

use crate::trace::Trace;
use crate::{VizError, staged};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Pixel size of every plot.
pub const SIZE: (u32, u32) = (1200, 800);
const FONT: &str = "sans-serif";
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

static FONT_ONCE: std::sync::Once = std::sync::Once::new();

/// Registers the embedded font with plotters (once per process).
pub fn register_font() {
    FONT_ONCE.call_once(|| {
        // The bytes are a valid TTF shipped in the repository; failure would be a build defect.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, crate::DEJAVU_SANS);
    });
}

/// One curve.
#[derive(Debug, Clone)]
pub struct Line {
    /// Legend text.
    pub label: String,
    /// x values.
    pub x: Vec<f64>,
    /// y values (NaN = gap).
    pub y: Vec<f64>,
}

/// At most ~`2 * buckets` points, keeping each bucket's min and max (spikes survive).
fn decimate(x: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    if n <= 2 * buckets {
        return x
            .iter()
            .zip(y)
            .filter(|(_, v)| v.is_finite())
            .map(|(a, b)| (*a, *b))
            .collect();
    }
    let k = n.div_ceil(buckets);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    for start in (0..n).step_by(k) {
        let end = (start + k).min(n);
        let (mut lo, mut hi) = (None::<usize>, None::<usize>);
        for i in start..end {
            if !y[i].is_finite() {
                continue;
            }
            if lo.is_none_or(|j| y[i] < y[j]) {
                lo = Some(i);
            }
            if hi.is_none_or(|j| y[i] > y[j]) {
                hi = Some(i);
            }
        }
        if let (Some(a), Some(b)) = (lo, hi) {
            let (a, b) = (a.min(b), a.max(b));
            out.push((x[a], y[a]));
            if b != a {
                out.push((x[b], y[b]));
            }
        }
    }
    out
}

fn y_range(lines: &[Line], log: bool) -> (f64, f64) {
    let vals = lines
        .iter()
        .flat_map(|l| l.y.iter().copied())
        .filter(|v| v.is_finite() && (!log || *v > 0.0));
    let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        return if log { (1e-16, 1.0) } else { (-1.0, 1.0) };
    }
    if log {
        let lo = lo.max(1e-18);
        (lo / 3.0, (hi * 3.0).max(lo * 10.0))
    } else {
        let pad = ((hi - lo) * 0.08).max(1e-12 * hi.abs().max(1.0)).max(1e-9);
        (lo - pad, hi + pad)
    }
}

fn err<E: std::fmt::Debug>(e: E) -> VizError {
    VizError::Draw(format!("{e:?}"))
}

/// A chart of `lines` on `area`, with vertical markers at `events`.
macro_rules! chart_body {
    ($area:expr, $title:expr, $xlab:expr, $ylab:expr, $x:expr, $yr:expr, $lines:expr, $events:expr, $ylo:expr, $yhi:expr, $yfmt:expr) => {{
        let mut c = ChartBuilder::on($area)
            .caption($title, (FONT, 26))
            .margin(18)
            .x_label_area_size(55)
            .y_label_area_size(95)
            .build_cartesian_2d($x.0..$x.1, $yr)
            .map_err(err)?;
        c.configure_mesh()
            .x_desc($xlab)
            .y_desc($ylab)
            .y_label_formatter($yfmt)
            .label_style((FONT, 18))
            .axis_desc_style((FONT, 20))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        for (i, l) in $lines.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            c.draw_series(LineSeries::new(
                decimate(&l.x, &l.y, 1500),
                color.stroke_width(2),
            ))
            .map_err(err)?
            .label(l.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(3))
            });
        }
        for (k, (t, name)) in $events.iter().enumerate() {
            let color = if k == 0 {
                RGBColor(90, 90, 90)
            } else {
                RGBColor(0, 140, 70)
            };
            let style = color.stroke_width(2);
            c.draw_series(std::iter::once(PathElement::new(
                vec![(*t, $ylo), (*t, $yhi)],
                style,
            )))
            .map_err(err)?
            .label(name.to_string())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
        }
        c.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .label_font((FONT, 18))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(err)?;
    }};
}

/// A linear-axis chart.
#[allow(clippy::too_many_arguments)]
pub fn chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    xlab: &str,
    ylab: &str,
    x: (f64, f64),
    lines: &[Line],
    events: &[(f64, &str)],
) -> Result<(), VizError> {
    let (lo, hi) = y_range(lines, false);
    // As many decimals as a tenth of the range needs, so ticks neither repeat nor run long.
    let decimals = (-((hi - lo) / 10.0).log10().floor()).clamp(0.0, 9.0) as usize;
    let fmt = move |v: &f64| format!("{v:.decimals$}");
    chart_body!(
        area,
        title,
        xlab,
        ylab,
        x,
        lo..hi,
        lines,
        events,
        lo,
        hi,
        &fmt
    );
    Ok(())
}

/// A log-y chart (values ≤ 0 are left out).
pub fn log_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    xlab: &str,
    ylab: &str,
    x: (f64, f64),
    lines: &[Line],
    events: &[(f64, &str)],
) -> Result<(), VizError> {
    let (lo, hi) = y_range(lines, true);
    let lines: Vec<Line> = lines
        .iter()
        .map(|l| Line {
            label: l.label.clone(),
            x: l.x.clone(),
            y: l.y
                .iter()
                .map(|v| if *v > 0.0 { *v } else { f64::NAN })
                .collect(),
        })
        .collect();
    chart_body!(
        area,
        title,
        xlab,
        ylab,
        x,
        (lo..hi).log_scale(),
        lines,
        events,
        lo,
        hi,
        &|v: &f64| format!("{v:.0e}")
    );
    Ok(())
}

/// One panel of a figure.
pub struct Panel<'a> {
    /// Title.
    pub title: String,
    /// y-axis label with unit.
    pub ylab: String,
    /// Curves.
    pub lines: Vec<Line>,
    /// Log scale.
    pub log: bool,
    /// Event markers.
    pub events: Vec<(f64, &'a str)>,
}

fn render_panels<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    panels: &[Panel<'_>],
    x: (f64, f64),
) -> Result<(), VizError> {
    root.fill(&WHITE).map_err(err)?;
    let areas = root.split_evenly((panels.len(), 1));
    for (p, a) in panels.iter().zip(areas.iter()) {
        if p.log {
            log_chart(a, &p.title, "time (s)", &p.ylab, x, &p.lines, &p.events)?;
        } else {
            chart(a, &p.title, "time (s)", &p.ylab, x, &p.lines, &p.events)?;
        }
    }
    root.present().map_err(err)
}

/// Writes `dir/name.png` and `dir/name.svg` of stacked panels, atomically.
pub fn save(
    dir: &Path,
    name: &str,
    panels: &[Panel<'_>],
    x: (f64, f64),
) -> Result<Vec<PathBuf>, VizError> {
    register_font();
    let png = dir.join(format!("{name}.png"));
    let svg = dir.join(format!("{name}.svg"));
    staged(&png, |tmp| {
        render_panels(BitMapBackend::new(tmp, SIZE).into_drawing_area(), panels, x)
    })?;
    staged(&svg, |tmp| {
        render_panels(SVGBackend::new(tmp, SIZE).into_drawing_area(), panels, x)
    })?;
    Ok(vec![png, svg])
}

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
