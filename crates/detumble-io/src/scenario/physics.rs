//! Physical checks of a built scenario, before anything runs: a step the run can afford (steps
//! capped, `dt < duration`), a contact RK4 can integrate at that step (the contact modes of
//! [`detumble_core::sim::stability`]), bodies apart at t = 0 (the tip and every chaser body
//! outside the target), and a task whose contact point lies on a face of the target. A refusal
//! names the file, the key and the reason; an accuracy concern becomes a warning.
//!
//! Owns the checks only; the numbers' own ranges are [`super::ranges`].

use super::Scenario;
use crate::error::LoadError;
use detumble_core::algo::kinematics;
use detumble_core::contact::detect;
use detumble_core::data::ChaserData;
use detumble_core::sim::reduced_mass_along_normal;
use detumble_core::sim::stability::{ContactModes, contact_modes};
use detumble_core::target::Geometry;
use nalgebra::Vector3;

/// Most steps a run may take (1e8 steps at 1 ms is 28 hours of simulated time).
pub const MAX_STEPS: u64 = 100_000_000;
/// Longest scenario name, characters.
pub const MAX_NAME: usize = 256;
/// How far off the target's surface a task's contact point may be, m.
pub const SURFACE_TOL_M: f64 = 1e-3;
/// The push the contact modes are linearised at when no task says more, N.
pub const LAMBDA_REF_N: f64 = 10.0;

fn field(sc: &Scenario, key: &str, reason: String) -> LoadError {
    LoadError::Field {
        file: sc.file.clone(),
        field: key.into(),
        reason,
    }
}

/// The contact modes of the scenario's contact at its initial configuration.
pub fn modes(sc: &Scenario) -> ContactModes {
    let w = &sc.model;
    let m_star = reduced_mass_along_normal(
        &w.chaser,
        &sc.initial.chaser,
        &w.target,
        &sc.initial.target,
        w.tip_radius,
    );
    let lambda_ref = sc.controller.task.as_ref().map_or(LAMBDA_REF_N, |_| {
        sc.controller.push.f_max_n.max(LAMBDA_REF_N)
    });
    contact_modes(&w.law, &w.friction, m_star, lambda_ref)
}

/// Every check; returns the warnings.
pub fn check(sc: &Scenario) -> Result<Vec<String>, LoadError> {
    let mut warnings = Vec::new();
    if sc.name.chars().count() > MAX_NAME {
        return Err(field(
            sc,
            "name",
            format!("{} characters; at most {MAX_NAME}", sc.name.chars().count()),
        ));
    }
    let st = &sc.settings;
    if st.dt >= st.duration {
        return Err(field(
            sc,
            "sim.dt_s",
            format!(
                "{} s must be below sim.duration_s ({} s)",
                st.dt, st.duration
            ),
        ));
    }
    let steps = (st.duration / st.dt).round();
    if steps > MAX_STEPS as f64 {
        return Err(field(
            sc,
            "sim.duration_s",
            format!(
                "{steps:.3e} steps of {} s; at most {MAX_STEPS:.0e}: raise dt_s or shorten the run",
                st.dt
            ),
        ));
    }
    let m = modes(sc);
    let c = m.check(st.dt);
    if !c.stable {
        return Err(field(sc, "contact", m.describe(&sc.model.law, st.dt)));
    }
    if !c.accurate {
        warnings.push(m.describe(&sc.model.law, st.dt));
    }
    apart_at_start(sc)?;
    if let Some((p, n)) = sc
        .controller
        .task
        .as_ref()
        .and_then(|t| t.point_and_normal())
    {
        on_a_face(sc, p.into(), n.into())?;
    }
    Ok(warnings)
}

/// The tip and every chaser body (CoMs and joint points) outside the target at t = 0.
fn apart_at_start(sc: &Scenario) -> Result<(), LoadError> {
    let w = &sc.model;
    let (c, t) = (&sc.initial.chaser, &sc.initial.target);
    let mut d = ChaserData::new(&w.chaser);
    kinematics::forward_kinematics(&w.chaser, &mut d, c);
    let a_t = *t.quat_b_w.to_rotation_matrix().matrix();
    let tip = detect(
        &w.target.geometry,
        &t.r_b_w,
        &a_t,
        &d.tip_pos_w,
        w.tip_radius,
    );
    if tip.depth > 0.0 {
        return Err(field(
            sc,
            "chaser.initial",
            format!(
                "the tip is {:.4} m inside the target at t = 0; start it outside (move the target or change q)",
                tip.depth
            ),
        ));
    }
    if let Some(o) =
        detumble_core::sim::collision::first_overlap(&w.chaser, &d, &w.target, &t.r_b_w, &a_t)
    {
        return Err(field(
            sc,
            "target.initial.r_w_m",
            format!(
                "the target overlaps the chaser at t = 0: the collision shape of link '{}' is {:.3} m inside it",
                o.link, o.depth
            ),
        ));
    }
    for k in 0..=w.chaser.n() {
        for (what, p) in [
            ("centre of mass", d.com_w[k]),
            ("frame origin", d.origin_w[k]),
        ] {
            let inside = detect(&w.target.geometry, &t.r_b_w, &a_t, &p, 0.0);
            if inside.depth > 0.0 {
                return Err(field(
                    sc,
                    "target.initial.r_w_m",
                    format!(
                        "the target overlaps the chaser at t = 0: the {what} of '{}' is {:.3} m inside it",
                        w.chaser.body_name(k),
                        inside.depth
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The task's point on the face whose outward normal is the task's, within
/// [`SURFACE_TOL_M`], and inside that face.
fn on_a_face(sc: &Scenario, p: Vector3<f64>, n: Vector3<f64>) -> Result<(), LoadError> {
    let n = n.normalize();
    let key = "controller.task.contact_point_t_m";
    let faces: Vec<(Vector3<f64>, f64)> = match &sc.model.target.geometry {
        Geometry::Box { half } => (0..3)
            .flat_map(|k| {
                [1.0, -1.0].map(|s| {
                    let mut e = Vector3::zeros();
                    e[k] = s;
                    (e, half[k])
                })
            })
            .collect(),
        Geometry::Polytope { faces } => faces.clone(),
    };
    let Some(&(_, d)) = faces.iter().find(|(nf, _)| nf.dot(&n) > 1.0 - 1e-9) else {
        return Err(field(
            sc,
            "controller.task.normal_t",
            format!(
                "[{:.4}, {:.4}, {:.4}] is not the outward normal of a face of the target",
                n.x, n.y, n.z
            ),
        ));
    };
    let off = n.dot(&p) - d;
    if off.abs() > SURFACE_TOL_M {
        let side = if off < 0.0 { "inside" } else { "outside" };
        return Err(field(
            sc,
            key,
            format!(
                "is {:.4} m {side} the face it pushes (n . p = {:.4} m, the face is at {d:.4} m); put it on the surface",
                off.abs(),
                n.dot(&p)
            ),
        ));
    }
    for (nf, df) in &faces {
        if nf.dot(&n) <= 1.0 - 1e-9 && nf.dot(&p) > df + SURFACE_TOL_M {
            return Err(field(
                sc,
                key,
                format!(
                    "lies beyond an edge of its face (by {:.4} m across the face with normal [{:.3}, {:.3}, {:.3}]); move it onto the face",
                    nf.dot(&p) - df,
                    nf.x,
                    nf.y,
                    nf.z
                ),
            ));
        }
    }
    Ok(())
}

/// The estimated size of a run's `timeseries.csv` + `diagnostics.csv`, bytes, and the
/// `log_every` that would keep it under `limit` bytes.
pub fn output_size(sc: &Scenario, telemetry_columns: usize, limit: f64) -> (f64, usize) {
    let n = sc.model.chaser.n();
    // About 18 characters per number (ryu's shortest round trip plus the comma; the demo
    // averages 14).
    let columns = (48 + 3 * n) + (5 + telemetry_columns);
    let per_row = columns as f64 * 18.0;
    let rows = (sc.settings.steps() / sc.settings.log_every as u64 + 1) as f64;
    let fit = (sc.settings.steps() as f64 * per_row / limit).ceil() as usize;
    (rows * per_row, fit.max(1))
}
