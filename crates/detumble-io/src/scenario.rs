//! Scenario TOML -> world model, initial state and run settings. Unknown keys are errors; every
//! error is one line naming the file, the line (where the parser knows it), the key and the
//! reason. Degrees appear only in keys ending `_deg`/`_deg_s` and are converted here.
//! Paths in the scenario (the chaser URDF) are relative to the scenario file.

use crate::error::LoadError;
use crate::urdf::load_chaser;
use detumble_core::algo::forward;
use detumble_core::contact::{ContactLaw, Friction, damping_for_restitution, detect};
use detumble_core::math::quat_from_wxyz;
use detumble_core::sim::{Accumulators, WorldModel, WorldState};
use detumble_core::target::{Geometry, TargetModel};
use detumble_core::{ChaserData, ChaserLoads, ChaserState};
use nalgebra::{DVector, Matrix3, UnitQuaternion, Vector3, Vector6};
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
    controller: ControllerSec,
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
    mass_kg: f64,
    inertia_kg_m2: [[f64; 3]; 3],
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

#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(rename_all = "snake_case")]
enum LawKind {
    KelvinVoigt,
    HuntCrossley,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ContactSec {
    law: LawKind,
    stiffness_n_m: f64,
    damping_n_s_m: Option<f64>,
    restitution: Option<f64>,
    hunt_crossley_damping_s_m: Option<f64>,
    exponent: Option<f64>,
    #[serde(default)]
    friction_mu: f64,
    slip_velocity_m_s: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SimSec {
    dt_s: f64,
    duration_s: f64,
    control_period_s: Option<f64>,
    log_every: Option<usize>,
}

/// Controller named in a scenario (the CLI may override it).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// Zero joint torques.
    None,
    /// Joint PD to the initial angles.
    JointHold,
}

impl std::str::FromStr for ControllerKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "none" => Ok(Self::None),
            "joint_hold" => Ok(Self::JointHold),
            other => Err(format!(
                "unknown controller '{other}' (available: none, joint_hold)"
            )),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ControllerSec {
    kind: ControllerKind,
    kp_nm_rad: Option<f64>,
    kd_nm_s_rad: Option<f64>,
}

/// A loaded, validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Name (file stem unless given).
    pub name: String,
    /// The world constants.
    pub model: WorldModel,
    /// Initial state.
    pub initial: WorldState,
    /// Step, s.
    pub dt: f64,
    /// Duration, s.
    pub duration: f64,
    /// Controller sampling period as a whole number of steps.
    pub control_every: usize,
    /// Log every k-th step.
    pub log_every: usize,
    /// Controller.
    pub controller: ControllerKind,
    /// Joint-hold gains (N m/rad, N m s/rad).
    pub hold_gains: (f64, f64),
    /// How the contact damping was obtained (for the summary).
    pub contact_note: serde_json::Value,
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
    let inertia = Matrix3::from_fn(|r, c| t.inertia_kg_m2[r][c]);
    if (inertia - inertia.transpose()).amax() > 1e-9 * inertia.amax() {
        return Err(err("target.inertia_kg_m2", "must be symmetric".into()));
    }
    let geometry = match (&t.box_half_extents_m, &t.faces) {
        (Some(h), None) => Geometry::Box {
            half: Vector3::from(*h),
        },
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
                "give exactly one of box_half_extents_m or faces".into(),
            ));
        }
    };
    let target = TargetModel::new("target", t.mass_kg, inertia, geometry)
        .map_err(|e| err("target", e.to_string()))?;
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
    let m_eff = effective_mass(
        &chaser,
        &chaser_state,
        &target,
        &target_state,
        f.chaser.tip_radius_m,
    );
    let (law, contact_note) = match c.law {
        LawKind::KelvinVoigt => {
            let (damping, note) = match (c.damping_n_s_m, c.restitution) {
                (Some(d), None) if d >= 0.0 => (d, serde_json::json!({ "damping_n_s_m": d })),
                (None, Some(e)) if e > 0.0 && e <= 1.0 => {
                    let d = damping_for_restitution(e, c.stiffness_n_m, m_eff);
                    (
                        d,
                        serde_json::json!({ "damping_n_s_m": d, "from_restitution": e, "effective_mass_kg": m_eff,
                        "formula": "zeta = -ln e / sqrt(pi^2 + ln^2 e), c = 2 zeta sqrt(k m*) (no-clamp formula, method.md 3.3)" }),
                    )
                }
                (Some(_), Some(_)) => {
                    return Err(err(
                        "contact",
                        "give damping_n_s_m or restitution, not both".into(),
                    ));
                }
                (Some(_), None) => return Err(err("contact.damping_n_s_m", "must be >= 0".into())),
                (None, Some(_)) => {
                    return Err(err("contact.restitution", "must be in (0, 1]".into()));
                }
                (None, None) => {
                    return Err(err(
                        "contact",
                        "kelvin_voigt needs damping_n_s_m or restitution".into(),
                    ));
                }
            };
            (
                ContactLaw::KelvinVoigt {
                    stiffness: c.stiffness_n_m,
                    damping,
                },
                note,
            )
        }
        LawKind::HuntCrossley => {
            let damping = c.hunt_crossley_damping_s_m.unwrap_or(0.0);
            let exponent = c.exponent.unwrap_or(1.5);
            let exponent_ok = (exponent - 1.0).abs() < 1e-12 || (exponent - 1.5).abs() < 1e-12;
            if !(damping >= 0.0 && exponent_ok) {
                return Err(err(
                    "contact",
                    "hunt_crossley needs hunt_crossley_damping_s_m >= 0 and exponent 1 or 1.5"
                        .into(),
                ));
            }
            (
                ContactLaw::HuntCrossley {
                    stiffness: c.stiffness_n_m,
                    damping,
                    exponent,
                },
                serde_json::json!({ "hunt_crossley_damping_s_m": damping, "exponent": exponent }),
            )
        }
    };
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
    let gains = (
        f.controller.kp_nm_rad.unwrap_or(200.0),
        f.controller.kd_nm_s_rad.unwrap_or(60.0),
    );
    if !(gains.0 >= 0.0 && gains.1 >= 0.0) {
        return Err(err("controller", "gains must be >= 0".into()));
    }
    let name = f.name.clone().unwrap_or_else(|| {
        path.file_stem()
            .map_or("scenario".into(), |s| s.to_string_lossy().into_owned())
    });
    Ok(Scenario {
        name,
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
        dt: s.dt_s,
        duration: s.duration_s,
        control_every,
        log_every,
        controller: f.controller.kind,
        hold_gains: gains,
        contact_note,
    })
}

/// Reduced mass along the initial contact normal: target `1/m + (r×n)ᵀ I⁻¹ (r×n)` and the limp
/// chaser tip `n · (J H⁻¹ Jᵀ n)` (from one forward-dynamics solve with a unit tip force at rest).
fn effective_mass(
    chaser: &detumble_core::ChaserModel,
    cs: &ChaserState,
    target: &TargetModel,
    ts: &ChaserState,
    r: f64,
) -> f64 {
    let mut d = ChaserData::new(chaser);
    let mut rest = cs.clone();
    rest.v_b_w = Vector3::zeros();
    rest.omega_b_w = Vector3::zeros();
    rest.qd.fill(0.0);
    forward::evaluate(chaser, &mut d, &rest);
    let a_t = *ts.quat_b_w.to_rotation_matrix().matrix();
    let prox = detect(&target.geometry, &ts.r_b_w, &a_t, &d.tip_pos_w, r);
    let n = prox.normal_w;
    let mut loads = ChaserLoads::zeros(chaser);
    loads.f_h_w = Vector6::new(n.x, n.y, n.z, 0.0, 0.0, 0.0);
    let tip_inv = match forward::solve_accelerations(chaser, &mut d, &loads) {
        Ok(()) => {
            let acc = &d.j_tip * &d.udot;
            Vector3::new(acc[0], acc[1], acc[2]).dot(&n)
        }
        Err(_) => 0.0,
    };
    let i_w = a_t * target.body.base.inertia * a_t.transpose();
    let rn = (prox.point_w - ts.r_b_w).cross(&n);
    let target_inv = 1.0 / target.body.base.mass
        + rn.dot(&(i_w.try_inverse().unwrap_or_else(Matrix3::zeros) * rn));
    1.0 / (tip_inv + target_inv)
}
