//! `detumble run`: steps a [`Scenario`] with its controller sampled once per control period
//! (zero-order hold), logs `timeseries.csv` and writes `summary.json` (the output contract of
//! the controller issue, shared by every run). Files are written under temporary names and
//! renamed when complete; a diverging run stops with a diagnostic and keeps what it logged.

use crate::scenario::{ControllerKind, Scenario};
use detumble_core::control::{Controller, JointHold, Measurement, NoControl};
use detumble_core::sim::{self, Observation, WorldData, WorldState};
use nalgebra::DVector;
use serde_json::{Value, json};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// CSV header for a chaser with `n` joints (the documented column contract, in order).
pub fn csv_header(n: usize) -> Vec<String> {
    let mut h: Vec<String> = vec!["t_s".into(), "phase".into()];
    let xyz = |p: &str, u: &str| ["x", "y", "z"].map(|a| format!("{p}_{a}{u}"));
    h.extend(xyz("r_b_w", "_m"));
    h.extend(["w", "x", "y", "z"].map(|a| format!("quat_b_w_{a}")));
    h.extend(xyz("v_b_w", "_m_s"));
    h.extend(xyz("omega_b_w", "_rad_s"));
    h.extend((1..=n).map(|k| format!("q_{k}_rad")));
    h.extend((1..=n).map(|k| format!("qd_{k}_rad_s")));
    h.extend((1..=n).map(|k| format!("tau_{k}_nm")));
    h.extend(xyz("p_e_w", "_m"));
    h.extend(xyz("r_t_w", "_m"));
    h.extend(["w", "x", "y", "z"].map(|a| format!("quat_t_w_{a}")));
    h.extend(xyz("v_t_w", "_m_s"));
    h.extend(xyz("omega_t_w", "_rad_s"));
    h.push("gap_m".into());
    h.extend(xyz("f_c_w", "_n"));
    h.extend(xyz("p_c_w", "_m"));
    h.extend(["x", "y", "z"].map(|a| format!("n_c_w_{a}")));
    h.extend(xyz("P_w", "_n_s"));
    h.extend(xyz("L_w", "_n_m_s"));
    h.push("T_j".into());
    h
}

/// Appends one CSV row to `line` (cleared first) and writes it. Floats go through `ryu`
/// (shortest round-trip form) into a reused buffer: `write!` per value was half the run time.
fn csv_row(
    out: &mut impl Write,
    line: &mut String,
    vals: &mut Vec<f64>,
    phase: &str,
    s: &WorldState,
    tau: &DVector<f64>,
    o: &Observation,
) -> std::io::Result<()> {
    let v = vals;
    v.clear();
    let c = &s.chaser;
    v.extend(c.r_b_w.iter());
    v.extend([c.quat_b_w.w, c.quat_b_w.i, c.quat_b_w.j, c.quat_b_w.k]);
    v.extend(
        c.v_b_w
            .iter()
            .chain(c.omega_b_w.iter())
            .chain(c.q.iter())
            .chain(c.qd.iter())
            .chain(tau.iter()),
    );
    v.extend(o.tip_pos_w.iter());
    let t = &s.target;
    v.extend(t.r_b_w.iter());
    v.extend([t.quat_b_w.w, t.quat_b_w.i, t.quat_b_w.j, t.quat_b_w.k]);
    v.extend(t.v_b_w.iter().chain(t.omega_b_w.iter()));
    v.push(-o.contact.prox.depth);
    v.extend((-o.contact.force_on_tip_w).iter());
    v.extend(
        o.contact
            .prox
            .point_w
            .iter()
            .chain(o.contact.prox.normal_w.iter()),
    );
    v.extend(o.p_w.iter().chain(o.l_w.iter()));
    v.push(o.kinetic_energy);
    let mut fmt = ryu::Buffer::new();
    line.clear();
    line.push_str(fmt.format(s.t));
    line.push(',');
    line.push_str(phase);
    for x in v.iter() {
        line.push(',');
        // Negative zero and non-finite values print as the CSV readers expect.
        let x = *x + 0.0;
        if x.is_finite() {
            line.push_str(fmt.format_finite(x))
        } else {
            line.push_str("NaN")
        }
    }
    line.push('\n');
    out.write_all(line.as_bytes())
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The summary as written to `summary.json`.
    pub summary: Value,
    /// Output directory.
    pub out_dir: PathBuf,
}

/// Errors of a run that are not the simulation's own (files).
#[derive(Debug, thiserror::Error)]
#[error("{path}: {source}")]
pub struct OutputError {
    path: String,
    #[source]
    source: std::io::Error,
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> OutputError + '_ {
    move |source| OutputError {
        path: path.display().to_string(),
        source,
    }
}

/// Writes `text` to `path` atomically (temporary name, then rename).
pub fn write_atomic(path: &Path, text: &str) -> Result<(), OutputError> {
    let tmp = path.with_extension("partial");
    std::fs::write(&tmp, text).map_err(io_err(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io_err(path))
}

fn controller_for(sc: &Scenario, kind: ControllerKind) -> Box<dyn Controller> {
    let n = sc.model.chaser.n();
    match kind {
        ControllerKind::None => Box::new(NoControl),
        ControllerKind::JointHold => Box::new(JointHold {
            q0: sc.initial.chaser.q.clone(),
            kp: DVector::from_element(n, sc.hold_gains.0),
            kd: DVector::from_element(n, sc.hold_gains.1),
        }),
    }
}

/// Runs a scenario into `out_dir`. `progress` is called with the fraction done now and then.
pub fn run(
    sc: &Scenario,
    kind: ControllerKind,
    out_dir: &Path,
    mut progress: impl FnMut(f64),
) -> Result<RunResult, OutputError> {
    std::fs::create_dir_all(out_dir).map_err(io_err(out_dir))?;
    let csv_path = out_dir.join("timeseries.csv");
    let csv_tmp = out_dir.join("timeseries.csv.partial");
    let mut csv = BufWriter::new(File::create(&csv_tmp).map_err(io_err(&csv_tmp))?);
    writeln!(csv, "{}", csv_header(sc.model.chaser.n()).join(",")).map_err(io_err(&csv_tmp))?;

    let model = &sc.model;
    let mut s = sc.initial.clone();
    let mut d = WorldData::new(model, &s);
    let mut ctrl = controller_for(sc, kind);
    let mut tau = DVector::zeros(model.chaser.n());
    let o0 = sim::observe(model, &mut d, &s);
    let omega0 = s.target.omega_b_w;
    let steps = (sc.duration / sc.dt).round() as usize;
    let (mut dp, mut dl, mut de, mut max_wact) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let (mut peak, mut touchdown, mut losses, mut in_contact) =
        (0.0f64, None::<f64>, 0usize, false);
    let mut abort: Option<String> = None;
    let started = Instant::now();
    let mut o = o0;
    let mut line = String::with_capacity(2048);
    let mut vals = Vec::with_capacity(128);
    csv_row(&mut csv, &mut line, &mut vals, ctrl.phase(), &s, &tau, &o)
        .map_err(io_err(&csv_tmp))?;
    for k in 0..steps {
        if k % sc.control_every == 0 {
            ctrl.update(
                &Measurement {
                    state: &s,
                    contact_force_w: o.contact.force_on_tip_w,
                },
                &mut tau,
            );
        }
        if let Err(e) = sim::step(model, &mut d, &mut s, &tau, sc.dt) {
            abort = Some(e.to_string());
            break;
        }
        o = sim::observe(model, &mut d, &s);
        let lam = o.contact.lambda;
        peak = peak.max(lam);
        if lam > 0.0 {
            touchdown.get_or_insert(s.t);
            in_contact = true;
        } else if in_contact {
            in_contact = false;
            losses += 1;
        }
        dp = dp.max((o.p_w - o0.p_w).norm());
        dl = dl.max((o.l_w - o0.l_w).norm());
        max_wact = max_wact.max(s.acc.w_act.abs());
        de = de.max((o.kinetic_energy - o0.kinetic_energy - s.acc.w_act - s.acc.w_contact).abs());
        if (k + 1) % sc.log_every == 0 {
            csv_row(&mut csv, &mut line, &mut vals, ctrl.phase(), &s, &tau, &o)
                .map_err(io_err(&csv_tmp))?;
        }
        if k % 1000 == 0 {
            progress(k as f64 / steps as f64);
        }
    }
    progress(1.0);
    csv.flush().map_err(io_err(&csv_tmp))?;
    drop(csv);
    std::fs::rename(&csv_tmp, &csv_path).map_err(io_err(&csv_path))?;
    let wall = started.elapsed().as_secs_f64();
    let p_scale = o0.p_w.norm().max(s.acc.impulse).max(1e-300);
    let l_scale = o0.l_w.norm().max(1e-300);
    let e_scale = o0.kinetic_energy.max(max_wact).max(1e-300);
    let omega_final = s.target.omega_b_w;
    let outcome = if abort.is_some() {
        "aborted"
    } else {
        "timeout"
    };
    let v3 = |v: &nalgebra::Vector3<f64>| json!([v.x, v.y, v.z]);
    let summary = json!({
        "scenario": sc.name,
        "controller": ctrl.name(),
        "outcome": outcome,
        "abort_reason": abort,
        "t_touchdown_s": touchdown,
        "t_finished_s": Value::Null,
        "t_end_s": s.t,
        "omega0_t_w_rad_s": v3(&omega0),
        "omega_final_t_w_rad_s": v3(&omega_final),
        "spin_ratio": if omega0.norm() > 0.0 { json!(omega_final.norm() / omega0.norm()) } else { Value::Null },
        "peak_contact_force_n": peak,
        "contact_impulse_n_s": s.acc.impulse,
        "contact_losses": losses,
        "max_tangential_error_m": Value::Null,
        "max_orientation_error_rad": Value::Null,
        "momentum_drift": { "P_rel": dp / p_scale, "L_rel": dl / l_scale },
        "energy_balance_rel": de / e_scale,
        "impedance": Value::Null,
        "contact": sc.contact_note,
        "dt_s": sc.dt,
        "wall_time_s": wall,
        "real_time_factor": if wall > 0.0 { json!(s.t / wall) } else { Value::Null },
        "detumble_version": env!("CARGO_PKG_VERSION"),
    });
    let sum_path = out_dir.join("summary.json");
    write_atomic(
        &sum_path,
        &(serde_json::to_string_pretty(&summary).unwrap_or_default() + "\n"),
    )?;
    Ok(RunResult {
        summary,
        out_dir: out_dir.to_path_buf(),
    })
}
