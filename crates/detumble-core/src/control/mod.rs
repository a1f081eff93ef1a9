//! Controllers: the [`Controller`] trait, the simple ones (`none`, `joint_hold`) and the
//! target-frame controllers of method.md 4 ([`hybrid`], with the `pid` and `impedance`
//! baselines of method.md 8). A controller sees only measured quantities (the state and the
//! contact force, sampled once per control period) and writes joint torques that are then held;
//! it never touches the simulator's workspace.

pub mod config;
pub mod hybrid;
pub mod resolve;
pub mod select;
pub mod task;
pub mod tuning;

pub use config::{HybridConfig, Pid, PushSchedule, Strategy};
pub use hybrid::HybridController;

use crate::sim::WorldState;
use nalgebra::{DVector, Vector3};

/// What a controller may read at a sample.
#[derive(Debug, Clone, Copy)]
pub struct Measurement<'a> {
    /// The measured state of both bodies.
    pub state: &'a WorldState,
    /// Measured contact force on the tip (force sensor), inertial, N.
    pub contact_force_w: Vector3<f64>,
}

/// Controller phase (method.md 4.9), as written to the CSV `phase` column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Limp arm, no phases.
    Passive,
    /// Joint hold, no phases.
    Hold,
    /// Synchronising with the target and lowering onto the contact point.
    Approach,
    /// In contact, pushing.
    Detumble,
    /// Done: push released, joints held.
    Finished,
    /// Stopped on a watchdog or a refusal; joints held.
    Abort,
}

impl Phase {
    /// Upper-case label.
    pub fn label(self) -> &'static str {
        match self {
            Phase::Passive => "PASSIVE",
            Phase::Hold => "HOLD",
            Phase::Approach => "APPROACH",
            Phase::Detumble => "DETUMBLE",
            Phase::Finished => "FINISHED",
            Phase::Abort => "ABORT",
        }
    }
}

/// Why a target-frame controller stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum AbortReason {
    /// The push at the chosen point would spin the target up (`ω_t·τ_u ≥ 0`).
    WrongSide {
        /// `ω_t·τ_u`, rad/s m.
        spin_dot: f64,
    },
    /// Tangential error beyond the limit.
    TangentialError {
        /// |y|, m.
        error: f64,
    },
    /// Tip beyond the allowed fraction of the arm's reach.
    Reach {
        /// |p_h - p_1|, m.
        distance: f64,
        /// Limit, m.
        limit: f64,
    },
    /// J* near singular.
    Singular {
        /// σ_min of the task rows.
        sigma_min: f64,
    },
    /// A joint torque beyond its limit.
    TorqueSaturation {
        /// Joint index (1-based).
        joint: usize,
        /// Torque asked for.
        torque: f64,
    },
}

impl std::fmt::Display for AbortReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            AbortReason::WrongSide { spin_dot } => write!(
                f,
                "refused: pushing at the contact point would spin the target up \
                 (omega_t . tau_u = {spin_dot:.3e} >= 0); put the point on the face's advancing side"
            ),
            AbortReason::TangentialError { error } => {
                write!(f, "tangential error {:.1} mm over the limit", error * 1e3)
            }
            AbortReason::Reach { distance, limit } => {
                write!(
                    f,
                    "out of reach: |p_h - p_1| = {distance:.3} m > {limit:.3} m"
                )
            }
            AbortReason::Singular { sigma_min } => {
                write!(
                    f,
                    "generalized Jacobian near singular (sigma_min = {sigma_min:.2e})"
                )
            }
            AbortReason::TorqueSaturation { joint, torque } => {
                write!(f, "joint {joint} torque {torque:.1} over its limit")
            }
        }
    }
}

/// Per-sample diagnostics of a target-frame controller (for the task log and the summary).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Telemetry {
    /// Normal gap to the desired contact point, m.
    pub gap: f64,
    /// Commanded normal coordinate z_c (filter output or approach reference), m.
    pub z_cmd: f64,
    /// Tangential error |y|, m.
    pub tangential_error: f64,
    /// Orientation error |e_o|, rad.
    pub orientation_error: f64,
    /// Push reference F_ref, N.
    pub f_ref: f64,
    /// Measured push λ along the task normal, N.
    pub lambda: f64,
    /// `ω_t·τ_u` (< 0: the push brakes), rad/s m.
    pub spin_dot: f64,
    /// σ_min of the task rows of J*.
    pub sigma_min: f64,
    /// |p_h - p_1|, m.
    pub reach: f64,
}

/// A joint-torque controller sampled at the control rate.
pub trait Controller {
    /// Name used in outputs.
    fn name(&self) -> &'static str;
    /// Current phase.
    fn phase(&self) -> Phase;
    /// Computes the torques to hold until the next sample.
    fn update(&mut self, m: &Measurement<'_>, tau: &mut DVector<f64>);
    /// Diagnostics of the last sample, for controllers with a task frame.
    fn telemetry(&self) -> Option<Telemetry> {
        None
    }
    /// Why the controller aborted, if it did.
    fn abort_reason(&self) -> Option<AbortReason> {
        None
    }
    /// The normal impedance in use, if any.
    fn impedance(&self) -> Option<tuning::ImpedanceDerivation> {
        None
    }
}

/// Zero joint torques (a limp arm).
#[derive(Debug, Clone, Default)]
pub struct NoControl;

impl Controller for NoControl {
    fn name(&self) -> &'static str {
        "none"
    }
    fn phase(&self) -> Phase {
        Phase::Passive
    }
    fn update(&mut self, _m: &Measurement<'_>, tau: &mut DVector<f64>) {
        tau.fill(0.0);
    }
}

/// Joint PD to fixed angles: `τ = K_p (q_0 - q) - K_d q̇`.
#[derive(Debug, Clone)]
pub struct JointHold {
    /// Held joint positions.
    pub q0: DVector<f64>,
    /// Stiffness per joint, N m/rad.
    pub kp: DVector<f64>,
    /// Damping per joint, N m s/rad.
    pub kd: DVector<f64>,
}

impl Controller for JointHold {
    fn name(&self) -> &'static str {
        "joint_hold"
    }
    fn phase(&self) -> Phase {
        Phase::Hold
    }
    fn update(&mut self, m: &Measurement<'_>, tau: &mut DVector<f64>) {
        let s = &m.state.chaser;
        for j in 0..tau.len() {
            tau[j] = self.kp[j] * (self.q0[j] - s.q[j]) - self.kd[j] * s.qd[j];
        }
    }
}
