//! The hybrid impedance/position controller of method.md 4 and the two baselines that share
//! its approach (stiff PID, inertially anchored impedance; method.md 8).
//!
//! Owns the phase machine (APPROACH -> DETUMBLE -> FINISHED / ABORT), the normal admittance
//! filter, the PID integrators, the push schedule and the watchdogs. Geometry lives in
//! [`super::task`], the J* solve in [`super::resolve`]. Reads only the [`Measurement`].

use super::config::{HybridConfig, PushSchedule, Strategy};
use super::resolve::Resolver;
use super::task::{Bodies, Relative, TaskFrame};
use super::tuning::ImpedanceDerivation;
use super::{AbortReason, Controller, Measurement, Phase, Telemetry};
use crate::algo::kinematics;
use crate::data::ChaserData;
use crate::math::rotation_log;
use crate::model::ChaserModel;
use crate::state::ChaserState;
use nalgebra::{DVector, Matrix3, Vector2, Vector3, Vector6};

/// Error building a controller.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// The chaser has no tip.
    #[error("the chaser has no tip to push with")]
    NoTip,
    /// Normal or plane degenerate.
    #[error("contact normal must be a non-zero vector not along the plane normal z")]
    BadNormal,
    /// A planar task needs a planar chaser.
    #[error("planar task: the chaser has {0} joints; a planar task needs exactly 3")]
    PlanarJoints(usize),
    /// Target inertia not invertible.
    #[error("target inertia is not invertible")]
    TargetInertia,
}

/// The controller. Build with [`HybridController::new`]; sample with [`Controller::update`].
#[derive(Debug, Clone)]
pub struct HybridController {
    model: ChaserModel,
    cfg: HybridConfig,
    task: TaskFrame,
    res: Resolver,
    inertia_inv_t: Matrix3<f64>,
    tau_u_t: Vector3<f64>,
    k_omega: f64,
    reach_max: f64,
    phase: Phase,
    started: bool,
    /// Time of the first sample, s (soft start).
    t_start: f64,
    touched: bool,
    t_phase: f64,
    t_touch: f64,
    omega0: f64,
    z_app: f64,
    z_app_dot: f64,
    z_c: f64,
    z_c_dot: f64,
    z_c_ddot: f64,
    int_y: Vector2<f64>,
    int_e: Vector3<f64>,
    lost_since: Option<f64>,
    q_hold: DVector<f64>,
    x_c: Vector3<f64>,
    x_c_dot: Vector3<f64>,
    x_c_ddot: Vector3<f64>,
    measured_force: Vector3<f64>,
    x_anchor: Vector3<f64>,
    r_anchor: Matrix3<f64>,
    telemetry: Telemetry,
    abort: Option<AbortReason>,
}

/// Reach of a serial arm: the sum of the distances joint 1 -> joint 2 -> ... -> tip, which
/// bounds |p_h - p_1| in any configuration.
pub fn arm_reach(model: &ChaserModel) -> f64 {
    let Some(tip) = &model.tip else { return 0.0 };
    let mut d = ChaserData::new(model);
    kinematics::forward_kinematics(model, &mut d, &ChaserState::zeros(model));
    let mut sum = 0.0;
    for k in 1..tip.body {
        sum += (d.origin_w[k + 1] - d.origin_w[k]).norm();
    }
    sum + (d.tip_pos_w - d.origin_w[tip.body]).norm()
}

impl HybridController {
    /// A controller for `model` (its own copy: the controller's model of the arm).
    pub fn new(model: &ChaserModel, cfg: HybridConfig) -> Result<Self, ConfigError> {
        if model.tip.is_none() {
            return Err(ConfigError::NoTip);
        }
        let n = model.n();
        if cfg.planar && n != 3 {
            return Err(ConfigError::PlanarJoints(n));
        }
        let task = TaskFrame::new(
            cfg.contact_point_t,
            cfg.normal_t,
            Vector3::z(),
            cfg.approach_axis_e,
            cfg.tip_radius,
        )
        .or_else(|| {
            // Spatial tasks may have a normal along z: pick another helper axis.
            (!cfg.planar).then(|| {
                TaskFrame::new(
                    cfg.contact_point_t,
                    cfg.normal_t,
                    Vector3::x(),
                    cfg.approach_axis_e,
                    cfg.tip_radius,
                )
            })?
        })
        .ok_or(ConfigError::BadNormal)?;
        let inertia_inv_t = cfg
            .target_inertia_t
            .try_inverse()
            .ok_or(ConfigError::TargetInertia)?;
        let tau_u_t = task.torque_per_newton_t();
        let k_omega = match cfg.push {
            PushSchedule::Saturated { t_d, .. } => {
                1.0 / (t_d * tau_u_t.dot(&(inertia_inv_t * tau_u_t)))
            }
            PushSchedule::Constant { .. } => 0.0,
        };
        let mut res = Resolver::new(model, cfg.planar);
        res.mu2 = if res.task_rows() == n { 0.0 } else { 1e-6 };
        Ok(Self {
            reach_max: arm_reach(model),
            model: model.clone(),
            task,
            res,
            inertia_inv_t,
            tau_u_t,
            k_omega,
            phase: Phase::Approach,
            started: false,
            t_start: 0.0,
            touched: false,
            t_phase: 0.0,
            t_touch: 0.0,
            omega0: 0.0,
            z_app: 0.0,
            z_app_dot: 0.0,
            z_c: 0.0,
            z_c_dot: 0.0,
            z_c_ddot: 0.0,
            int_y: Vector2::zeros(),
            int_e: Vector3::zeros(),
            lost_since: None,
            q_hold: DVector::zeros(n),
            x_c: Vector3::zeros(),
            x_c_dot: Vector3::zeros(),
            x_c_ddot: Vector3::zeros(),
            measured_force: Vector3::zeros(),
            x_anchor: Vector3::zeros(),
            r_anchor: Matrix3::identity(),
            telemetry: Telemetry::default(),
            abort: None,
            cfg,
        })
    }

    /// `k_ω` of push schedule (B), N s/m (0 for schedule A).
    pub fn k_omega(&self) -> f64 {
        self.k_omega
    }

    /// Reach used by the watchdog, m.
    pub fn reach_max(&self) -> f64 {
        self.reach_max
    }

    /// Time of the first touch-down, if any.
    pub fn touchdown_time(&self) -> Option<f64> {
        self.touched.then_some(self.t_touch)
    }

    fn stop(&mut self, phase: Phase, s: &ChaserState, reason: Option<AbortReason>) {
        self.phase = phase;
        self.abort = reason;
        self.q_hold.copy_from(&s.q);
    }

    fn push_reference(&self, t: f64, spin_dot: f64) -> f64 {
        let f = match self.cfg.push {
            PushSchedule::Constant { force } => force,
            PushSchedule::Saturated { f_max, .. } => f_max.min(self.k_omega * (-spin_dot).max(0.0)),
        };
        if self.cfg.ramp_s > 0.0 {
            f * ((t - self.t_touch) / self.cfg.ramp_s).clamp(0.0, 1.0)
        } else {
            f
        }
    }

    fn offset(&self, f: f64) -> f64 {
        let imp = self.cfg.impedance;
        -f * (1.0 / imp.impedance.stiffness + 1.0 / imp.contact_stiffness)
    }

    /// Advances the phase machine; returns false when the controller has stopped.
    fn advance_phase(
        &mut self,
        b: &Bodies,
        rel: &Relative,
        lambda: f64,
        s: &ChaserState,
        t: f64,
    ) -> bool {
        let dt = self.cfg.dt;
        let spin_dot = self.telemetry.spin_dot;
        let spin = b.omega_t_w.norm();
        match self.phase {
            Phase::Approach => {
                if !self.touched && spin > 0.0 && spin_dot >= 0.0 {
                    self.stop(Phase::Abort, s, Some(AbortReason::WrongSide { spin_dot }));
                    return false;
                }
                if spin <= self.cfg.finish_fraction * self.omega0
                    || (self.touched && spin_dot >= 0.0)
                {
                    self.stop(Phase::Finished, s, None);
                    return false;
                }
                let descend = self.touched || t - self.t_phase >= self.cfg.sync_s;
                let (v_max, a_max) = (self.cfg.approach_speed, self.cfg.approach_accel);
                // The speed wanted now: the full descent speed, or towards the standoff no
                // faster than the remaining distance lets it stop at the acceleration limit. Near
                // the standoff the law turns linear (time constant 0.1 s), so the discrete
                // acceleration limit cannot chatter around the square root's infinite slope.
                let v_want = if descend {
                    -v_max
                } else {
                    let e = self.cfg.standoff - self.z_app;
                    let v = (2.0 * a_max * e.abs()).sqrt().min(10.0 * e.abs());
                    (e.signum() * v).clamp(-v_max, v_max)
                };
                let v_prev = self.z_app_dot;
                self.z_app_dot = v_prev + (v_want - v_prev).clamp(-a_max * dt, a_max * dt);
                self.z_app += self.z_app_dot * dt;
                self.z_c = self.z_app;
                self.z_c_dot = self.z_app_dot;
                self.z_c_ddot = (self.z_app_dot - v_prev) / dt;
                if lambda > self.cfg.touch_force {
                    self.phase = Phase::Detumble;
                    if !self.touched {
                        self.touched = true;
                        self.t_touch = t;
                    }
                    self.lost_since = None;
                    let n_w = b.a_t_w * self.task.n_t;
                    self.x_c = b.p_h_w;
                    self.x_c_dot = b.v_h_w;
                    self.x_anchor = b.p_h_w + n_w * self.offset(self.cfg.push.f_max());
                    self.r_anchor = b.a_h_w;
                }
            }
            Phase::Detumble => {
                let done = match self.cfg.strategy {
                    Strategy::Hybrid => match self.cfg.push {
                        PushSchedule::Constant { .. } => spin_dot >= 0.0,
                        PushSchedule::Saturated { .. } => {
                            spin < self.cfg.finish_fraction * self.omega0 || spin_dot >= 0.0
                        }
                    },
                    // Method.md 8: the stiff baseline pushes like schedule (A) (same offset, same
                    // stop on the sign change); the inertial impedance knows nothing of the spin.
                    Strategy::StiffPid => spin_dot >= 0.0,
                    Strategy::InertialImpedance => false,
                };
                if done {
                    self.stop(Phase::Finished, s, None);
                    return false;
                }
                let f_ref = self.push_reference(t, spin_dot);
                self.telemetry.f_ref = f_ref;
                let imp = self.cfg.impedance.impedance;
                match self.cfg.strategy {
                    Strategy::Hybrid => {
                        let z_ref = self.offset(f_ref);
                        // Semi-implicit Euler of M z̈ + D ż + K (z - z_ref) = λ.
                        self.z_c_ddot = (lambda
                            - imp.damping * self.z_c_dot
                            - imp.stiffness * (self.z_c - z_ref))
                            / imp.mass;
                        self.z_c_dot += dt * self.z_c_ddot;
                        self.z_c += dt * self.z_c_dot;
                    }
                    Strategy::StiffPid => {
                        // The approach continues, at its speed, down to push (A)'s offset.
                        let v = self.cfg.approach_speed * dt;
                        let step = (self.offset(self.cfg.push.f_max()) - self.z_c).clamp(-v, v);
                        self.z_c += step;
                        self.z_c_dot = step / dt;
                        self.z_c_ddot = 0.0;
                    }
                    Strategy::InertialImpedance => {
                        let f = self.measured_force;
                        let acc = (f
                            - self.x_c_dot * imp.damping
                            - (self.x_c - self.x_anchor) * imp.stiffness)
                            / imp.mass;
                        self.x_c_dot += acc * dt;
                        self.x_c += self.x_c_dot * dt;
                        self.x_c_ddot = acc;
                    }
                }
                if self.cfg.strategy != Strategy::InertialImpedance {
                    if lambda <= 0.0 && rel.z > self.cfg.lost_gap {
                        let since = *self.lost_since.get_or_insert(t);
                        if t - since > self.cfg.lost_time {
                            self.phase = Phase::Approach;
                            self.z_app = rel.z;
                        }
                    } else {
                        self.lost_since = None;
                    }
                    let y = rel.y.norm();
                    if y > self.cfg.max_tangential {
                        self.stop(
                            Phase::Abort,
                            s,
                            Some(AbortReason::TangentialError { error: y }),
                        );
                        return false;
                    }
                }
            }
            Phase::Finished | Phase::Abort | Phase::Passive | Phase::Hold => return false,
        }
        let limit = self.cfg.reach_fraction * self.reach_max;
        if self.telemetry.reach > limit {
            let distance = self.telemetry.reach;
            self.stop(
                Phase::Abort,
                s,
                Some(AbortReason::Reach { distance, limit }),
            );
            return false;
        }
        true
    }

    /// The inertial tip acceleration the current phase asks for.
    fn command(&mut self, b: &Bodies, rel: &Relative, now: f64) -> Vector6<f64> {
        let cfg = &self.cfg;
        // Soft start: smoothstep 0 -> 1 over soft_start_s (C1, so no step in the torque rate).
        let soft = if cfg.soft_start_s > 0.0 {
            let u = ((now - self.t_start) / cfg.soft_start_s).clamp(0.0, 1.0);
            u * u * (3.0 - 2.0 * u)
        } else {
            1.0
        };
        let dt = cfg.dt;
        if self.phase == Phase::Detumble && cfg.strategy == Strategy::InertialImpedance {
            let (kp, kd) = cfg.inner;
            let a = self.x_c_ddot + (self.x_c - b.p_h_w) * kp + (self.x_c_dot - b.v_h_w) * kd;
            let e = rotation_log(&(self.r_anchor * b.a_h_w.transpose()));
            let o = &cfg.orientation;
            let al = e * o.kp - b.omega_h_w * o.kd;
            return Vector6::new(a.x, a.y, a.z, al.x, al.y, al.z);
        }
        let (kpn, kdn) = cfg.inner;
        let z_dd = self.z_c_ddot + kpn * (self.z_c - rel.z) + kdn * (self.z_c_dot - rel.z_dot);
        let tp = &cfg.tangential;
        // Integrators with a clamp worth 5 mm (tangential) / 5 mrad (orientation) of P action.
        // The integrators fill only as fast as the soft start lets the feedback act, so they
        // do not wind up on the start error.
        self.int_y += rel.y * (dt * soft);
        if tp.ki > 0.0 {
            let cap = 0.005 * tp.kp / tp.ki;
            self.int_y = self.int_y.map(|v| v.clamp(-cap, cap));
        }
        let y_dd = -rel.y * tp.kp - self.int_y * tp.ki - rel.y_dot * tp.kd;
        let op = &cfg.orientation;
        self.int_e += rel.e_o_t * (dt * soft);
        if op.ki > 0.0 {
            let cap = 0.005 * op.kp / op.ki;
            self.int_e = self.int_e.map(|v| v.clamp(-cap, cap));
        }
        let w_dd = rel.e_o_t * op.kp + self.int_e * op.ki - rel.omega_r_t * op.kd;
        let t = &self.task;
        let rho_dd = (t.n_t * z_dd + t.t1_t * y_dd.x + t.t2_t * y_dd.y) * soft;
        let w_dd = w_dd * soft;
        let (a_t, alpha_t) = if cfg.feedforward {
            // The target's recoil from the measured push (known mass properties).
            let f_t = -self.measured_force;
            let w = b.omega_t_w;
            let i_w = b.a_t_w * cfg.target_inertia_t * b.a_t_w.transpose();
            let i_inv_w = b.a_t_w * self.inertia_inv_t * b.a_t_w.transpose();
            (
                f_t / cfg.target_mass,
                i_inv_w * (rel.r_w.cross(&f_t) - w.cross(&(i_w * w))),
            )
        } else {
            (Vector3::zeros(), Vector3::zeros())
        };
        TaskFrame::inertial_command(b, rel, &a_t, &alpha_t, &rho_dd, &w_dd)
    }
}

impl Controller for HybridController {
    fn name(&self) -> &'static str {
        match self.cfg.strategy {
            Strategy::Hybrid => "hybrid",
            Strategy::StiffPid => "pid",
            Strategy::InertialImpedance => "impedance",
        }
    }

    fn phase(&self) -> Phase {
        self.phase
    }

    fn update(&mut self, m: &Measurement<'_>, tau: &mut DVector<f64>) {
        let s = m.state;
        self.res.evaluate(&self.model, &s.chaser);
        let tw = self.res.tip_twist_w;
        let b = Bodies {
            p_h_w: self.res.tip_pos_w(),
            v_h_w: Vector3::new(tw[0], tw[1], tw[2]),
            a_h_w: self.res.tip_rot_w(),
            omega_h_w: Vector3::new(tw[3], tw[4], tw[5]),
            r_t_w: s.target.r_b_w,
            v_t_w: s.target.v_b_w,
            a_t_w: *s.target.quat_b_w.to_rotation_matrix().matrix(),
            omega_t_w: s.target.omega_b_w,
        };
        if !self.started {
            self.started = true;
            self.task.align(&b.a_t_w.tr_mul(&b.a_h_w));
            self.omega0 = b.omega_t_w.norm();
            self.t_phase = s.t;
            self.t_start = s.t;
            self.z_app = self.task.relative(&b).z;
        }
        let rel = self.task.relative(&b);
        self.measured_force = m.contact_force_w;
        let n_w = b.a_t_w * self.task.n_t;
        let lambda = m.contact_force_w.dot(&n_w).max(0.0);
        let p1 = self.res.data.origin_w[1];
        self.telemetry = Telemetry {
            gap: rel.z,
            z_cmd: self.z_c,
            tangential_error: rel.y.norm(),
            orientation_error: rel.e_o_t.norm(),
            f_ref: 0.0,
            lambda,
            spin_dot: b.a_t_w.tr_mul(&b.omega_t_w).dot(&self.tau_u_t),
            sigma_min: self.res.sigma_min,
            reach: (b.p_h_w - p1).norm(),
        };
        if self.advance_phase(&b, &rel, lambda, &s.chaser, s.t) {
            let xdd = self.command(&b, &rel, s.t);
            let f = m.contact_force_w;
            let f_h = Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0);
            let ok = self.res.torques(&self.model, &s.chaser, &xdd, &f_h, tau);
            self.telemetry.sigma_min = self.res.sigma_min;
            self.telemetry.z_cmd = self.z_c;
            if !ok || self.res.sigma_min < self.cfg.sigma_min {
                let sigma_min = self.res.sigma_min;
                self.stop(
                    Phase::Abort,
                    &s.chaser,
                    Some(AbortReason::Singular { sigma_min }),
                );
            } else if let Some((j, t)) = tau
                .iter()
                .enumerate()
                .find(|(_, t)| t.abs() > self.cfg.tau_max || !t.is_finite())
            {
                let reason = AbortReason::TorqueSaturation {
                    joint: j + 1,
                    torque: *t,
                };
                self.stop(Phase::Abort, &s.chaser, Some(reason));
            } else {
                return;
            }
        }
        let (kp, kd) = self.cfg.hold;
        self.res.hold(&s.chaser, &self.q_hold, kp, kd, tau);
    }

    fn telemetry(&self) -> Option<Telemetry> {
        Some(self.telemetry)
    }

    fn abort_reason(&self) -> Option<AbortReason> {
        self.abort
    }

    fn impedance(&self) -> Option<ImpedanceDerivation> {
        Some(self.cfg.impedance)
    }
}
