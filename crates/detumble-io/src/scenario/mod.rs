//! Scenario TOML -> world model, initial state and run settings. Unknown keys are errors; every
//! error is one line naming the file, the line (where the parser knows it), the key and the
//! reason. Degrees appear only in keys ending `_deg`/`_deg_s` and are converted here.
//! Paths in the scenario (the chaser URDF) are relative to the scenario file.

mod contact;

pub use contact::ContactNote;
pub use detumble_core::control::ControllerKind;

use crate::error::LoadError;
use crate::urdf::load_chaser;
use contact::ContactSec;
use detumble_core::ChaserState;
use detumble_core::contact::Friction;
use detumble_core::control::config::TaskMode;
use detumble_core::control::task::TaskFrame;
use detumble_core::control::{BuiltController, ConfigError, ControllerConfig, build_controller};
use detumble_core::math::quat_from_wxyz;
use detumble_core::sim::{Accumulators, SimSettings, WorldModel, WorldState};
use detumble_core::target::{Geometry, TargetModel};
use nalgebra::{DVector, Matrix3, UnitQuaternion, Vector3};
use serde::Deserialize;
use std::path::Path;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    name: Option<String>,
    chaser: ChaserSec,
    target: TargetSec,
    contact: ContactSec,
    sim: SimSec,
    controller: ControllerConfig,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ChaserSec {
    /// URDF path (relative to the scenario), or give `base` + `links` inline.
    urdf: Option<String>,
    base: Option<crate::inline_chaser::InlineBody>,
    #[serde(default)]
    links: Vec<crate::inline_chaser::InlineLink>,
    /// Tip link; for inline chasers the tip point is `tip_offset_m` in that link's frame.
    tip: String,
    #[serde(default)]
    tip_offset_m: [f64; 3],
    #[serde(default)]
    tip_radius_m: f64,
    initial: ChaserInit,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ChaserInit {
    #[serde(default)]
    r_b_w_m: [f64; 3],
    quat_wxyz: Option<[f64; 4]>,
    yaw_deg: Option<f64>,
    q_deg: Option<Vec<f64>>,
    q_rad: Option<Vec<f64>>,
    #[serde(default)]
    v_b_w_m_s: [f64; 3],
    omega_deg_s: Option<[f64; 3]>,
    omega_rad_s: Option<[f64; 3]>,
    qd_rad_s: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TargetSec {
    /// One-link URDF (relative to the scenario) giving mass, inertia and a collision box.
    urdf: Option<String>,
    mass_kg: Option<f64>,
    inertia_kg_m2: Option<[[f64; 3]; 3]>,
    box_half_extents_m: Option<[f64; 3]>,
    /// Face planes `[n_x, n_y, n_z, d]` with `n · x <= d` inside.
    faces: Option<Vec<[f64; 4]>>,
    initial: BodyInit,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BodyInit {
    #[serde(default)]
    r_w_m: [f64; 3],
    quat_wxyz: Option<[f64; 4]>,
    yaw_deg: Option<f64>,
    #[serde(default)]
    v_w_m_s: [f64; 3],
    omega_deg_s: Option<[f64; 3]>,
    omega_rad_s: Option<[f64; 3]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SimSec {
    dt_s: f64,
    duration_s: f64,
    control_period_s: Option<f64>,
    log_every: Option<usize>,
}

/// A loaded, validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Name (file stem unless given).
    pub name: String,
    /// The file it was read from (for messages).
    pub file: String,
    /// The world constants.
    pub model: WorldModel,
    /// Initial state.
    pub initial: WorldState,
    /// Step, duration, control and log rates.
    pub settings: SimSettings,
    /// The `[controller]` section.
    pub controller: ControllerConfig,
    /// How the contact damping was obtained (for the summary).
    pub contact_note: ContactNote,
}

impl Scenario {
    /// The built-in controller `kind` with this scenario's settings, for its world. Errors
    /// name the scenario file and the key (`controller.task`, ...).
    pub fn build_controller(&self, kind: ControllerKind) -> Result<BuiltController, LoadError> {
        let cfg = ControllerConfig {
            kind,
            ..self.controller.clone()
        };
        build_controller(
            &cfg,
            &self.model,
            &self.initial,
            self.settings.control_period(),
        )
        .map_err(|e| controller_error(&self.file, e))
    }
}

impl Scenario {
    /// The task frame of the scenario's `[controller.task]` (to measure tracking errors of any
    /// controller against the same point).
    pub fn task_frame(&self) -> Option<TaskFrame> {
        let t = self.controller.task.as_ref()?;
        TaskFrame::for_task(
            Vector3::from(t.contact_point_t_m),
            Vector3::from(t.normal_t).normalize(),
            Vector3::from(t.approach_axis_e),
            self.model.tip_radius,
            t.mode == TaskMode::Planar,
        )
    }
}

fn controller_error(file: &str, e: ConfigError) -> LoadError {
    LoadError::Field {
        file: file.into(),
        field: format!("controller.{}", e.key),
        reason: e.reason,
    }
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, col)
}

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

/// Loads and validates a scenario file.
pub fn load_scenario(path: &Path) -> Result<Scenario, LoadError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| LoadError::Read {
        file: file.clone(),
        reason: e.to_string(),
    })?;
    let f: File = toml::from_str(&text).map_err(|e| {
        let at = e.span().map(|s| line_col(&text, s.start));
        let msg = crate::error::first_line(e.message());
        let location = at.map_or(file.clone(), |(l, c)| format!("{file}:{l}:{c}"));
        LoadError::Syntax {
            location,
            reason: msg,
        }
    })?;
    let err = |field: &str, reason: String| LoadError::Field {
        file: file.clone(),
        field: field.into(),
        reason,
    };
    let dir = path.parent().unwrap_or(Path::new("."));
    let chaser = match (&f.chaser.urdf, &f.chaser.base) {
        (Some(u), None) if f.chaser.links.is_empty() => {
            load_chaser(&dir.join(u), Some(&f.chaser.tip))?
        }
        (None, Some(base)) => crate::inline_chaser::build(
            &file,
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
    let n = chaser.n();
    if !(f.chaser.tip_radius_m >= 0.0 && f.chaser.tip_radius_m.is_finite()) {
        return Err(err("chaser.tip_radius_m", "must be >= 0".into()));
    }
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
    let (mass, inertia, urdf_box) = match (&t.urdf, t.mass_kg, t.inertia_kg_m2) {
        (Some(u), None, None) => crate::urdf::load_target(&dir.join(u))?,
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
        match (&t.urdf, from_urdf_box) {
            // The shape came from the URDF's collision box: the URDF is to blame.
            (Some(u), true) => LoadError::Model {
                file: dir.join(u).display().to_string(),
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
    if !(c.stiffness_n_m > 0.0 && c.stiffness_n_m.is_finite()) {
        return Err(err("contact.stiffness_n_m", "must be > 0".into()));
    }
    if !(c.friction_mu >= 0.0 && c.friction_mu.is_finite()) {
        return Err(err("contact.friction_mu", "must be >= 0".into()));
    }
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
    if !(slip.is_finite() && slip > 0.0) {
        return Err(err("contact.slip_velocity_m_s", "must be > 0".into()));
    }
    // Run settings.
    let s = &f.sim;
    if !(s.dt_s > 0.0 && s.dt_s.is_finite()) {
        return Err(err("sim.dt_s", "must be > 0".into()));
    }
    if !(s.duration_s > 0.0 && s.duration_s.is_finite()) {
        return Err(err("sim.duration_s", "must be > 0".into()));
    }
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
    };
    let name = f.name.clone().unwrap_or_else(|| {
        path.file_stem()
            .map_or("scenario".into(), |s| s.to_string_lossy().into_owned())
    });
    let sc = Scenario {
        name,
        file: file.clone(),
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
        contact_note,
    };
    // Every controller setting is checked now (against this world when there is a task), so a
    // bad one is refused before anything runs.
    sc.controller
        .validate()
        .map_err(|e| controller_error(&file, e))?;
    if sc.controller.task.is_some() {
        let kind = sc.controller.kind;
        sc.build_controller(if kind.needs_task() {
            kind
        } else {
            ControllerKind::Hybrid
        })?;
    }
    Ok(sc)
}
