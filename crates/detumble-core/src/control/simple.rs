//! The controllers without a task: a limp arm ([`NoControl`]) and a joint PD to fixed angles
//! ([`JointHold`]). They run to the end of the scenario and never report an end.

use super::{Command, Controller, Measurement, Phase, Status};
use nalgebra::DVector;

/// Zero joint torques (a limp arm).
#[derive(Debug, Clone, Default)]
pub struct NoControl;

impl Controller for NoControl {
    fn name(&self) -> &str {
        "none"
    }
    fn update(&mut self, _m: &Measurement, cmd: &mut Command) -> Status {
        cmd.tau.fill(0.0);
        Status::running(Phase::Passive)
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
    fn name(&self) -> &str {
        "joint_hold"
    }
    fn update(&mut self, m: &Measurement, cmd: &mut Command) -> Status {
        let s = &m.chaser;
        for j in 0..cmd.tau.len() {
            cmd.tau[j] = self.kp[j] * (self.q0[j] - s.q[j]) - self.kd[j] * s.qd[j];
        }
        Status::running(Phase::Hold)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{BodyInertia, ModelBuilder};
    use nalgebra::{Matrix3, Vector3};

    fn measurement(q: f64, qd: f64) -> Measurement {
        let base = BodyInertia {
            mass: 10.0,
            com: Vector3::zeros(),
            inertia: Matrix3::identity(),
        };
        let joint = crate::model::JointSpec {
            name: "j1".into(),
            kind: crate::model::JointKind::Revolute,
            parent_rot: Matrix3::identity(),
            parent_pos: Vector3::x(),
            axis: Vector3::z(),
            body_name: "l1".into(),
            body: base.clone(),
            limits: crate::model::JointLimits::none(),
        };
        let model = ModelBuilder::new("m", "base", base)
            .joint(joint)
            .build()
            .unwrap();
        let mut m = Measurement::zeros(&model);
        m.chaser.q[0] = q;
        m.chaser.qd[0] = qd;
        m
    }

    #[test]
    fn joint_hold_is_a_pd_and_none_is_limp() {
        let m = measurement(0.1, 0.5);
        let mut cmd = Command::zeros(1);
        cmd.tau[0] = 3.0;
        let mut hold = JointHold {
            q0: DVector::from_element(1, 0.3),
            kp: DVector::from_element(1, 200.0),
            kd: DVector::from_element(1, 60.0),
        };
        let st = hold.update(&m, &mut cmd);
        assert_eq!(st, Status::running(Phase::Hold));
        assert!((cmd.tau[0] - (200.0 * 0.2 - 60.0 * 0.5)).abs() < 1e-12);
        let st = NoControl.update(&m, &mut cmd);
        assert_eq!(st.phase, Phase::Passive);
        assert!(st.end.is_none() && cmd.tau[0].abs() < 1e-300);
    }
}
