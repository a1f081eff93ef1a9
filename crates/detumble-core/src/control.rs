//! Controllers: the [`Controller`] trait and the simple ones the world needs (`none`,
//! `joint_hold`). A controller sees only measured quantities (the state and the contact force,
//! sampled once per control period) and writes joint torques that are then held.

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

/// A joint-torque controller sampled at the control rate.
pub trait Controller {
    /// Name used in outputs.
    fn name(&self) -> &'static str;
    /// Current phase label (for the CSV `phase` column).
    fn phase(&self) -> &'static str;
    /// Computes the torques to hold until the next sample.
    fn update(&mut self, m: &Measurement<'_>, tau: &mut DVector<f64>);
}

/// Zero joint torques (a limp arm).
#[derive(Debug, Clone, Default)]
pub struct NoControl;

impl Controller for NoControl {
    fn name(&self) -> &'static str {
        "none"
    }
    fn phase(&self) -> &'static str {
        "PASSIVE"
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
    fn phase(&self) -> &'static str {
        "HOLD"
    }
    fn update(&mut self, m: &Measurement<'_>, tau: &mut DVector<f64>) {
        let s = &m.state.chaser;
        for j in 0..tau.len() {
            tau[j] = self.kp[j] * (self.q0[j] - s.q[j]) - self.kd[j] * s.qd[j];
        }
    }
}
