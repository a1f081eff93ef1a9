//! A parsed scenario file -> world model, initial state, run settings, controller settings.
//! Degrees appear only in keys ending `_deg`/`_deg_s` and are converted here; files the
//! scenario names (URDFs) come from a [`Source`].

use super::file::File;
use super::{Scenario, Source, contact};
use crate::error::LoadError;
use crate::urdf::{chaser_from_str, target_from_str};
use detumble_core::ChaserState;
use detumble_core::contact::Friction;
use detumble_core::math::quat_from_wxyz;
use detumble_core::sim::{Accumulators, SimSettings, WorldModel, WorldState};
use detumble_core::target::{Geometry, TargetModel};
use nalgebra::{DVector, Matrix3, UnitQuaternion, Vector3};

fn attitude(
    quat: Option<[f64; 4]>,
    yaw: Option<f64>,
    field: &str,
    err: &dyn Fn(&str, String) -> LoadError,
) -> Result<UnitQuaternion<f64>, LoadError> {
    match (quat, yaw) {
        (Some(_), Some(_)) => Err(err(field, "give quat_wxyz or yaw_deg, not both".into())),
        (Some(q), None) => quat_from_wxyz(q, 1e-6).ok_or_else(|| {
            err(
                &format!("{field}.quat_wxyz"),
                "is not a unit quaternion (|q| must be 1 within 1e-6)".into(),
            )
        }),
        (None, Some(y)) => Ok(UnitQuaternion::from_euler_angles(0.0, 0.0, y.to_radians())),
        (None, None) => Ok(UnitQuaternion::identity()),
    }
}

fn omega(
    deg: Option<[f64; 3]>,
    rad: Option<[f64; 3]>,
    field: &str,
    err: &dyn Fn(&str, String) -> LoadError,
) -> Result<Vector3<f64>, LoadError> {
    match (deg, rad) {
        (Some(_), Some(_)) => Err(err(
            field,
            "give omega_deg_s or omega_rad_s, not both".into(),
        )),
        (Some(d), None) => Ok(Vector3::from(d).map(f64::to_radians)),
        (None, Some(r)) => Ok(Vector3::from(r)),
        (None, None) => Ok(Vector3::zeros()),
    }
}

/// Builds the scenario of `f` (read from `file`, named `default_name` unless it names itself).
pub(super) fn build(
    f: File,
    file: &str,
    default_name: &str,
    src: &dyn Source,
) -> Result<Scenario, LoadError> {
    let err = |field: &str, reason: String| LoadError::Field {
        file: file.to_string(),
        field: field.into(),
        reason,
    };
    let chaser = match (&f.chaser.urdf, &f.chaser.base) {
        (Some(u), None) if f.chaser.links.is_empty() => {
            let (text, name) = src.read(u)?;
            chaser_from_str(&text, &name, Some(&f.chaser.tip))?
        }
        (None, Some(base)) => crate::inline_chaser::build(
            file,
            base,
            &f.chaser.links,
            &f.chaser.tip,
            f.chaser.tip_offset_m,
        )?,
        _ => {
            return Err(err(
                "chaser",
                "give either urdf, or base and links inline".into(),
            ));
        }
    };
    let mut chaser = chaser;
    if let Some(limit) = f.chaser.torque_limit_nm {
        if limit <= 0.0 {
            return Err(err(
                "chaser.torque_limit_nm",
                format!("must be > 0 (got {limit})"),
            ));
        }
        for j in &mut chaser.joints {
            j.limits.effort = j.limits.effort.min(limit);
        }
    }
    let n = chaser.n();
    // Chaser initial state.
    let ci = &f.chaser.initial;
    let q = match (&ci.q_deg, &ci.q_rad) {
        (Some(_), Some(_)) => {
            return Err(err(
                "chaser.initial",
                "give q_deg or q_rad, not both".into(),
            ));
        }
        (Some(d), None) => d.iter().map(|x| x.to_radians()).collect(),
        (None, Some(r)) => r.clone(),
        (None, None) => vec![0.0; n],
    };
    let qd = ci.qd_rad_s.clone().unwrap_or_else(|| vec![0.0; n]);
    for (key, v) in [("chaser.initial.q", &q), ("chaser.initial.qd_rad_s", &qd)] {
        if v.len() != n {
            return Err(err(
                key,
                format!("has {} entries, the chaser has {n} joints", v.len()),
            ));
        }
    }
    let chaser_state = ChaserState {
        r_b_w: Vector3::from(ci.r_b_w_m),
        quat_b_w: attitude(ci.quat_wxyz, ci.yaw_deg, "chaser.initial", &err)?,
        q: DVector::from_vec(q),
        v_b_w: Vector3::from(ci.v_b_w_m_s),
        omega_b_w: omega(ci.omega_deg_s, ci.omega_rad_s, "chaser.initial", &err)?,
        qd: DVector::from_vec(qd),
    };
    // Target.
    let t = &f.target;
    let mut urdf_file = None;
    let (mass, inertia, urdf_box) = match (&t.urdf, t.mass_kg, t.inertia_kg_m2) {
        (Some(u), None, None) => {
            let (text, name) = src.read(u)?;
            let r = target_from_str(&text, &name)?;
            urdf_file = Some(name);
            r
        }
        (None, Some(m), Some(i)) => (m, Matrix3::from_fn(|r, c| i[r][c]), None),
        _ => {
            return Err(err(
                "target",
                "give either urdf, or mass_kg and inertia_kg_m2".into(),
            ));
        }
    };
    if (inertia - inertia.transpose()).amax() > 1e-9 * inertia.amax() {
        return Err(err("target.inertia_kg_m2", "must be symmetric".into()));
    }
    let box_half = t
        .box_half_extents_m
        .map(Vector3::from)
        .or(if t.faces.is_none() { urdf_box } else { None });
    let geometry = match (&box_half, &t.faces) {
        (Some(h), None) => Geometry::Box { half: *h },
        (None, Some(fs)) if fs.len() >= 4 => Geometry::Polytope {
            faces: fs
                .iter()
                .map(|p| (Vector3::new(p[0], p[1], p[2]), p[3]))
                .collect(),
        },
        (None, Some(_)) => {
            return Err(err(
                "target.faces",
                "a closed convex polytope needs at least 4 faces".into(),
            ));
        }
        _ => {
            return Err(err(
                "target",
                "give exactly one of box_half_extents_m or faces (or a URDF with a collision box)"
                    .into(),
            ));
        }
    };
    let from_urdf_box = t.box_half_extents_m.is_none() && t.faces.is_none();
    let target = TargetModel::new("target", mass, inertia, geometry).map_err(|e| {
        match (&urdf_file, from_urdf_box) {
            // The shape came from the URDF's collision box: the URDF is to blame.
            (Some(u), true) => LoadError::Model {
                file: u.clone(),
                source: e,
            },
            _ => err("target", e.to_string()),
        }
    })?;
    let ti = &t.initial;
    let mut target_state = ChaserState::zeros(&target.body);
    target_state.r_b_w = Vector3::from(ti.r_w_m);
    target_state.quat_b_w = attitude(ti.quat_wxyz, ti.yaw_deg, "target.initial", &err)?;
    target_state.v_b_w = Vector3::from(ti.v_w_m_s);
    target_state.omega_b_w = omega(ti.omega_deg_s, ti.omega_rad_s, "target.initial", &err)?;
    // Contact.
    let c = &f.contact;
    let (law, contact_note) = contact::build_law(
        c,
        &chaser,
        &chaser_state,
        &target,
        &target_state,
        f.chaser.tip_radius_m,
        &err,
    )?;
    let slip = c.slip_velocity_m_s.unwrap_or(1e-3);
    // Run settings.
    let s = &f.sim;
    let period = s.control_period_s.unwrap_or(s.dt_s);
    let control_every = (period / s.dt_s).round() as usize;
    if control_every == 0 || ((control_every as f64) * s.dt_s - period).abs() > 1e-9 * period {
        return Err(err(
            "sim.control_period_s",
            "must be a whole multiple of dt_s".into(),
        ));
    }
    let log_every = s.log_every.unwrap_or(1);
    if log_every == 0 {
        return Err(err("sim.log_every", "must be >= 1".into()));
    }
    let settings = SimSettings {
        dt: s.dt_s,
        duration: s.duration_s,
        control_every,
        log_every,
        guards: Some(s.guards.clone()),
    };
    f.uncertainty
        .validate(settings.control_period())
        .map_err(|(key, reason)| err(&key, reason))?;
    let name = f.name.clone().unwrap_or_else(|| default_name.to_string());
    Ok(Scenario {
        name,
        file: file.to_string(),
        model: WorldModel {
            chaser,
            target,
            tip_radius: f.chaser.tip_radius_m,
            law,
            friction: Friction {
                mu: c.friction_mu,
                slip_velocity: slip,
            },
        },
        initial: WorldState {
            t: 0.0,
            chaser: chaser_state,
            target: target_state,
            acc: Accumulators::default(),
        },
        settings,
        controller: f.controller,
        uncertainty: f.uncertainty,
        contact_note,
        warnings: Vec::new(),
    })
}
