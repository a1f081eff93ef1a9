//! Settings of the target-frame controllers (hybrid and the two baselines that share its
//! approach): every gain, limit and schedule of method.md 4.3-4.9, with the section 6 values
//! as defaults. Plain data; the controller in [`super::hybrid`] reads it.

use super::tuning::ImpedanceDerivation;
use nalgebra::{Matrix3, Vector3};

/// Which law runs after touch-down (the approach is the same for all three).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Strategy {
    /// Method.md 4: impedance along the target normal, PID elsewhere, push schedule.
    Hybrid,
    /// Baseline: stiff position control in all directions with push (A)'s position offset.
    StiffPid,
    /// Baseline: impedance in all directions anchored in the inertial frame at touch-down.
    InertialImpedance,
}

/// Push reference (method.md 4.7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PushSchedule {
    /// (A) `F_ref = F_0` until `ω_t·τ_u ≥ 0`.
    Constant {
        /// F_0, N.
        force: f64,
    },
    /// (B) `F_ref = min(F_max, k_ω max(0, -ω_t·τ_u))`, `k_ω = 1 / (T_d τ_uᵀ I_t⁻¹ τ_u)`.
    Saturated {
        /// F_max, N.
        f_max: f64,
        /// Decay time T_d, s.
        t_d: f64,
    },
}

impl PushSchedule {
    /// The largest push this schedule asks for, N.
    pub fn f_max(&self) -> f64 {
        match *self {
            PushSchedule::Constant { force } => force,
            PushSchedule::Saturated { f_max, .. } => f_max,
        }
    }
}

/// A PID on acceleration level: `cmd = -k_p e - k_i ∫e - k_d ė`, s⁻², s⁻³, s⁻¹.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid {
    /// Proportional gain, s⁻².
    pub kp: f64,
    /// Integral gain, s⁻³.
    pub ki: f64,
    /// Derivative gain, s⁻¹.
    pub kd: f64,
}

/// Everything a target-frame controller needs to know.
#[derive(Debug, Clone, PartialEq)]
pub struct HybridConfig {
    /// Law after touch-down.
    pub strategy: Strategy,
    /// Planar task (rows x, y, ω_z; the plane is the inertial x-y plane).
    pub planar: bool,
    /// Desired contact point relative to the target CoM, target frame, m.
    pub contact_point_t: Vector3<f64>,
    /// Outward face normal at the contact point, target frame.
    pub normal_t: Vector3<f64>,
    /// Tip axis (tip frame) to point along -normal.
    pub approach_axis_e: Vector3<f64>,
    /// Tip sphere radius, m.
    pub tip_radius: f64,
    /// Normal impedance and how it was obtained.
    pub impedance: ImpedanceDerivation,
    /// Inner normal loop gains (k_pn s⁻², k_dn s⁻¹).
    pub inner: (f64, f64),
    /// Tangential position PID.
    pub tangential: Pid,
    /// Orientation PID.
    pub orientation: Pid,
    /// Push schedule.
    pub push: PushSchedule,
    /// Linear ramp of F_ref after touch-down, s (0: step).
    pub ramp_s: f64,
    /// (B) ends when |ω_t| < this fraction of |ω_0|.
    pub finish_fraction: f64,
    /// Standoff during synchronisation, m.
    pub standoff: f64,
    /// Approach speed of the normal reference, m/s.
    pub approach_speed: f64,
    /// Acceleration limit of the normal reference while it starts or stops moving, m/s²; keeps
    /// a velocity step (and the torque spike it would cause in the stiff inner loop) out of the
    /// approach.
    pub approach_accel: f64,
    /// Soft start, s: the tangential/orientation/normal feedback rises smoothly from zero over
    /// this time after the controller's first sample, so the error the arm starts with (at
    /// rest while the contact point moves with the turning target) is not one torque kick.
    pub soft_start_s: f64,
    /// Synchronisation time before descending, s.
    pub sync_s: f64,
    /// Touch-down threshold on the measured push, N.
    pub touch_force: f64,
    /// ABORT if |y| exceeds this in DETUMBLE, m.
    pub max_tangential: f64,
    /// ABORT if |p_h - p_1| exceeds this fraction of the arm's reach.
    pub reach_fraction: f64,
    /// ABORT if σ_min of the task rows of J* falls below this.
    pub sigma_min: f64,
    /// ABORT if any |τ| exceeds this, N m (or N).
    pub tau_max: f64,
    /// Contact lost: λ = 0 and z above this gap, m ...
    pub lost_gap: f64,
    /// ... for longer than this, s (then back to APPROACH).
    pub lost_time: f64,
    /// Joint hold after FINISHED/ABORT (acceleration level: s⁻², s⁻¹).
    pub hold: (f64, f64),
    /// Known target mass (for the feed-forward of its recoil), kg.
    pub target_mass: f64,
    /// Known target inertia about its CoM, target frame, kg m².
    pub target_inertia_t: Matrix3<f64>,
    /// Feed the target's accelerations forward (method.md 4.5).
    pub feedforward: bool,
    /// Controller sampling period, s.
    pub dt: f64,
}

impl HybridConfig {
    /// The section 6 controller for a given contact, impedance and target, `planar`.
    pub fn section6(
        contact_point_t: Vector3<f64>,
        normal_t: Vector3<f64>,
        impedance: ImpedanceDerivation,
        target_mass: f64,
        target_inertia_t: Matrix3<f64>,
        dt: f64,
    ) -> Self {
        let pid = Pid {
            kp: 16.0,
            ki: 2.0,
            kd: 8.0,
        };
        Self {
            strategy: Strategy::Hybrid,
            planar: true,
            contact_point_t,
            normal_t,
            approach_axis_e: Vector3::x(),
            tip_radius: 0.0,
            impedance,
            inner: (22500.0, 300.0),
            tangential: pid,
            orientation: pid,
            push: PushSchedule::Saturated {
                f_max: 2.0,
                t_d: 0.5,
            },
            ramp_s: 0.0,
            finish_fraction: 0.005,
            standoff: 0.03,
            approach_speed: 0.01,
            approach_accel: 0.04,
            soft_start_s: 0.1,
            sync_s: 1.0,
            touch_force: 0.05,
            max_tangential: 0.02,
            reach_fraction: 0.95,
            sigma_min: 1e-3,
            tau_max: 500.0,
            lost_gap: 0.005,
            lost_time: 0.2,
            hold: (16.0, 8.0),
            target_mass,
            target_inertia_t,
            feedforward: true,
            dt,
        }
    }
}
