//! The `[controller]` section of a scenario: which controller runs, and the settings of the
//! target-frame controllers (task, impedance, gains, push, approach, watchdogs) with the
//! method.md section 6 values as defaults. Builds the core's [`HybridConfig`].

use crate::error::LoadError;
use detumble_core::control::tuning::{Impedance, ImpedanceDerivation};
use detumble_core::control::{HybridConfig, Pid, PushSchedule, Strategy};
use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;

/// Controller named in a scenario (the CLI may override it).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// Method.md 4: hybrid impedance/position control in the target frame.
    Hybrid,
    /// Baseline: stiff PID in all directions.
    Pid,
    /// Baseline: impedance in all directions anchored in the inertial frame.
    Impedance,
    /// Zero joint torques.
    None,
    /// Joint PD to the initial angles.
    JointHold,
}

impl ControllerKind {
    /// Every controller, in the order of `detumble compare`.
    pub const COMPARED: [ControllerKind; 4] =
        [Self::Hybrid, Self::Pid, Self::Impedance, Self::None];

    /// Name as in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Hybrid => "hybrid",
            Self::Pid => "pid",
            Self::Impedance => "impedance",
            Self::None => "none",
            Self::JointHold => "joint_hold",
        }
    }
}

impl std::str::FromStr for ControllerKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        [
            Self::Hybrid,
            Self::Pid,
            Self::Impedance,
            Self::None,
            Self::JointHold,
        ]
        .into_iter()
        .find(|k| k.name() == s)
        .ok_or_else(|| {
            format!(
                "unknown controller '{s}' (available: hybrid, pid, impedance, none, joint_hold)"
            )
        })
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ControllerSec {
    kind: ControllerKind,
    kp_nm_rad: Option<f64>,
    kd_nm_s_rad: Option<f64>,
    task: Option<TaskSec>,
    #[serde(default)]
    impedance: ImpedanceSec,
    #[serde(default)]
    gains: GainsSec,
    #[serde(default)]
    push: PushSec,
    #[serde(default)]
    approach: ApproachSec,
    #[serde(default)]
    watchdog: WatchdogSec,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TaskSec {
    #[serde(default = "planar")]
    mode: String,
    contact_point_t_m: [f64; 3],
    normal_t: [f64; 3],
    #[serde(default = "x_axis")]
    approach_axis_e: [f64; 3],
}

fn planar() -> String {
    "planar".into()
}
fn x_axis() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct ImpedanceSec {
    mass_kg: Option<f64>,
    restitution: Option<f64>,
    free_damping_ratio: Option<f64>,
    restitution_model: Option<String>,
    stiffness_n_m: Option<f64>,
    damping_n_s_m: Option<f64>,
    contact_stiffness_n_m: Option<f64>,
    contact_damping_n_s_m: Option<f64>,
}

#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(deny_unknown_fields)]
struct PidSec {
    kp: f64,
    ki: f64,
    kd: f64,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct GainsSec {
    inner_omega_rad_s: Option<f64>,
    inner_zeta: Option<f64>,
    tangential: Option<PidSec>,
    orientation: Option<PidSec>,
    hold_kp: Option<f64>,
    hold_kd: Option<f64>,
    feedforward: Option<bool>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct PushSec {
    schedule: Option<String>,
    f_max_n: Option<f64>,
    t_d_s: Option<f64>,
    ramp_s: Option<f64>,
    finish_fraction: Option<f64>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct ApproachSec {
    standoff_m: Option<f64>,
    speed_m_s: Option<f64>,
    accel_m_s2: Option<f64>,
    soft_start_s: Option<f64>,
    sync_s: Option<f64>,
    touch_force_n: Option<f64>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct WatchdogSec {
    max_tangential_m: Option<f64>,
    reach_fraction: Option<f64>,
    sigma_min: Option<f64>,
    tau_max: Option<f64>,
    lost_gap_m: Option<f64>,
    lost_time_s: Option<f64>,
}

/// What the controller section resolved to.
#[derive(Debug, Clone)]
pub struct ControllerSpec {
    /// Scenario's choice.
    pub kind: ControllerKind,
    /// Joint-hold gains (N m/rad, N m s/rad).
    pub hold_gains: (f64, f64),
    /// Target-frame controller settings, when the scenario has a `[controller.task]`.
    pub hybrid: Option<HybridConfig>,
}

/// Facts from the rest of the scenario the controller section needs.
pub(super) struct Context<'a> {
    pub file: &'a str,
    pub contact_stiffness: f64,
    pub contact_damping: f64,
    pub target_mass: f64,
    pub target_inertia_t: Matrix3<f64>,
    pub tip_radius: f64,
    pub dt_control: f64,
}

impl ControllerSec {
    pub(super) fn resolve(&self, cx: &Context<'_>) -> Result<ControllerSpec, LoadError> {
        let err = |field: &str, reason: String| LoadError::Field {
            file: cx.file.to_string(),
            field: format!("controller.{field}"),
            reason,
        };
        let pos = |field: &str, v: Option<f64>, default: f64| -> Result<f64, LoadError> {
            let v = v.unwrap_or(default);
            if v > 0.0 && v.is_finite() {
                Ok(v)
            } else {
                Err(err(field, "must be > 0".into()))
            }
        };
        let nonneg = |field: &str, v: Option<f64>, default: f64| -> Result<f64, LoadError> {
            let v = v.unwrap_or(default);
            if v >= 0.0 && v.is_finite() {
                Ok(v)
            } else {
                Err(err(field, "must be >= 0".into()))
            }
        };
        let hold_gains = (
            nonneg("kp_nm_rad", self.kp_nm_rad, 200.0)?,
            nonneg("kd_nm_s_rad", self.kd_nm_s_rad, 60.0)?,
        );
        let needs_task = matches!(
            self.kind,
            ControllerKind::Hybrid | ControllerKind::Pid | ControllerKind::Impedance
        );
        let Some(task) = &self.task else {
            if needs_task {
                return Err(err(
                    "task",
                    format!(
                        "controller '{}' needs a [controller.task] section (contact point and normal)",
                        self.kind.name()
                    ),
                ));
            }
            return Ok(ControllerSpec {
                kind: self.kind,
                hold_gains,
                hybrid: None,
            });
        };
        let planar = match task.mode.as_str() {
            "planar" => true,
            "spatial" => false,
            other => {
                return Err(err(
                    "task.mode",
                    format!("unknown mode '{other}' (planar or spatial)"),
                ));
            }
        };
        let n_t = Vector3::from(task.normal_t);
        if n_t.iter().any(|x| !x.is_finite()) || n_t.norm() <= 1e-9 {
            return Err(err("task.normal_t", "must be a non-zero vector".into()));
        }
        if planar && n_t.z.abs() > 1e-9 * n_t.norm() {
            return Err(err(
                "task.normal_t",
                "must lie in the x-y plane for a planar task".into(),
            ));
        }
        // Impedance: direct, or from restitution and free damping ratio.
        let im = &self.impedance;
        let k_c = pos(
            "impedance.contact_stiffness_n_m",
            im.contact_stiffness_n_m,
            cx.contact_stiffness,
        )?;
        let c_c = nonneg(
            "impedance.contact_damping_n_s_m",
            im.contact_damping_n_s_m,
            cx.contact_damping,
        )?;
        let m_d = pos("impedance.mass_kg", im.mass_kg, 5.0)?;
        let clamped = match im.restitution_model.as_deref() {
            None | Some("formula") => false,
            Some("clamped") => true,
            Some(other) => {
                return Err(err(
                    "impedance.restitution_model",
                    format!("unknown model '{other}' (formula or clamped)"),
                ));
            }
        };
        let derivation = match (im.stiffness_n_m, im.damping_n_s_m, im.restitution) {
            (Some(k), Some(d), None) => ImpedanceDerivation::direct(
                Impedance {
                    mass: m_d,
                    damping: d,
                    stiffness: k,
                },
                k_c,
                c_c,
            ),
            (None, None, e) => ImpedanceDerivation::from_restitution(
                m_d,
                e.unwrap_or(0.1),
                im.free_damping_ratio.unwrap_or(3.0),
                k_c,
                c_c,
                clamped,
            ),
            _ => {
                return Err(err(
                    "impedance",
                    "give stiffness_n_m and damping_n_s_m, or restitution (and free_damping_ratio), not a mix".into(),
                ));
            }
        }
        .map_err(|e| err("impedance", e.to_string()))?;
        let g = &self.gains;
        let w = pos("gains.inner_omega_rad_s", g.inner_omega_rad_s, 150.0)?;
        let z = pos("gains.inner_zeta", g.inner_zeta, 1.0)?;
        let pid = |field: &str, p: Option<PidSec>| -> Result<Pid, LoadError> {
            let p = p.unwrap_or(PidSec {
                kp: 16.0,
                ki: 2.0,
                kd: 8.0,
            });
            if [p.kp, p.ki, p.kd]
                .iter()
                .all(|x| *x >= 0.0 && x.is_finite())
            {
                Ok(Pid {
                    kp: p.kp,
                    ki: p.ki,
                    kd: p.kd,
                })
            } else {
                Err(err(field, "gains must be >= 0".into()))
            }
        };
        let p = &self.push;
        let f_max = pos("push.f_max_n", p.f_max_n, 2.0)?;
        let push = match p.schedule.as_deref() {
            None | Some("saturated") => PushSchedule::Saturated {
                f_max,
                t_d: pos("push.t_d_s", p.t_d_s, 0.5)?,
            },
            Some("constant") => PushSchedule::Constant { force: f_max },
            Some(other) => {
                return Err(err(
                    "push.schedule",
                    format!("unknown schedule '{other}' (saturated or constant)"),
                ));
            }
        };
        let a = &self.approach;
        let wd = &self.watchdog;
        let reach_fraction = pos("watchdog.reach_fraction", wd.reach_fraction, 0.95)?;
        let finish_fraction = pos("push.finish_fraction", p.finish_fraction, 0.005)?;
        if reach_fraction > 1.0 || finish_fraction >= 1.0 {
            return Err(err(
                "watchdog.reach_fraction",
                "fractions must be below 1".into(),
            ));
        }
        let cfg = HybridConfig {
            strategy: match self.kind {
                ControllerKind::Pid => Strategy::StiffPid,
                ControllerKind::Impedance => Strategy::InertialImpedance,
                _ => Strategy::Hybrid,
            },
            planar,
            contact_point_t: Vector3::from(task.contact_point_t_m),
            normal_t: n_t.normalize(),
            approach_axis_e: Vector3::from(task.approach_axis_e),
            tip_radius: cx.tip_radius,
            impedance: derivation,
            inner: (w * w, 2.0 * z * w),
            tangential: pid("gains.tangential", g.tangential)?,
            orientation: pid("gains.orientation", g.orientation)?,
            push,
            ramp_s: nonneg("push.ramp_s", p.ramp_s, 0.0)?,
            finish_fraction,
            standoff: nonneg("approach.standoff_m", a.standoff_m, 0.03)?,
            approach_speed: pos("approach.speed_m_s", a.speed_m_s, 0.01)?,
            approach_accel: pos("approach.accel_m_s2", a.accel_m_s2, 0.04)?,
            soft_start_s: nonneg("approach.soft_start_s", a.soft_start_s, 0.1)?,
            sync_s: nonneg("approach.sync_s", a.sync_s, 1.0)?,
            touch_force: pos("approach.touch_force_n", a.touch_force_n, 0.05)?,
            max_tangential: pos("watchdog.max_tangential_m", wd.max_tangential_m, 0.02)?,
            reach_fraction,
            sigma_min: nonneg("watchdog.sigma_min", wd.sigma_min, 1e-3)?,
            tau_max: pos("watchdog.tau_max", wd.tau_max, 500.0)?,
            lost_gap: nonneg("watchdog.lost_gap_m", wd.lost_gap_m, 0.005)?,
            lost_time: nonneg("watchdog.lost_time_s", wd.lost_time_s, 0.2)?,
            hold: (
                nonneg("gains.hold_kp", g.hold_kp, 16.0)?,
                nonneg("gains.hold_kd", g.hold_kd, 8.0)?,
            ),
            target_mass: cx.target_mass,
            target_inertia_t: cx.target_inertia_t,
            feedforward: g.feedforward.unwrap_or(true),
            dt: cx.dt_control,
        };
        Ok(ControllerSpec {
            kind: self.kind,
            hold_gains,
            hybrid: Some(cfg),
        })
    }
}
