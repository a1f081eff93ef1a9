//! The target-frame controllers of method.md 4 and 8, composed from parts: the hybrid
//! controller (admittance along the normal, PID elsewhere, push schedule), and the `pid`
//! (position ramp instead of the admittance) and `impedance` (inertial anchor instead of the
//! target frame) baselines. All three share the approach, the tracking PIDs, the supervisor and
//! the J* resolver; they differ only in their [`NormalLaw`] and [`FinishRule`].
//!
//! Also [`build_controller`]: any built-in controller from a [`ControllerConfig`] and a world.
//! Reads only the [`Measurement`]; evaluates its own copy of the arm model.

use super::approach::Approach;
use super::config::{ConfigError, ControllerConfig, ControllerKind, PushSchedule};
use super::normal::{Admittance, InertialAnchor, NormalInput, NormalLaw, NormalRef, PositionRamp};
use super::params::HybridParams;
use super::pid::Tracking;
use super::resolve::Resolver;
use super::simple::{JointHold, NoControl};
use super::supervisor::{FinishRule, Supervisor, Watch};
use super::task::{Bodies, Relative, TaskFrame};
use super::{Command, Controller, Measurement, Phase, Status};
use crate::algo::kinematics;
use crate::data::ChaserData;
use crate::model::ChaserModel;
use crate::sim::{WorldModel, WorldState};
use crate::state::ChaserState;
use nalgebra::{DVector, Vector3, Vector6};

/// Telemetry columns of the target-frame controllers (`diagnostics.csv`), in order.
pub const TELEMETRY: [&str; 9] = [
    "gap_m",
    "z_cmd_m",
    "tangential_error_m",
    "orientation_error_rad",
    "f_ref_n",
    "lambda_n",
    "spin_dot_rad_m_s",
    "sigma_min",
    "reach_m",
];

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

/// A target-frame controller: approach, normal law, tracking PIDs, supervisor, resolver.
#[derive(Debug)]
pub struct HybridController {
    name: &'static str,
    p: HybridParams,
    model: ChaserModel,
    res: Resolver,
    task: TaskFrame,
    approach: Approach,
    zc: NormalRef,
    law: Box<dyn NormalLaw>,
    tracking: Tracking,
    sup: Supervisor,
    t_start: f64,
    measured_force: Vector3<f64>,
    telemetry: [f64; 9],
}

impl HybridController {
    /// A controller of `kind` (hybrid, pid or impedance) for `model` (its own copy: the
    /// controller's model of the arm) with resolved parameters.
    pub fn new(
        kind: ControllerKind,
        model: &ChaserModel,
        p: HybridParams,
    ) -> Result<Self, ConfigError> {
        if model.tip.is_none() {
            return Err(ConfigError::new(
                "task",
                "the chaser has no tip to push with",
            ));
        }
        let imp = p.impedance;
        let offset_max = imp.offset_for(p.push.f_max_n);
        let (name, law, rule): (_, Box<dyn NormalLaw>, _) = match kind {
            ControllerKind::Hybrid => (
                "hybrid",
                Box::new(Admittance::new(imp)),
                match p.push.schedule {
                    PushSchedule::Constant => FinishRule::SignChange,
                    PushSchedule::Saturated => FinishRule::SpinBelow,
                },
            ),
            // Method.md 8: the stiff baseline pushes like schedule (A) (same offset, same stop
            // on the sign change); the inertial impedance knows nothing of the spin.
            ControllerKind::Pid => (
                "pid",
                Box::new(PositionRamp::new(p.approach.speed_m_s, offset_max)),
                FinishRule::SignChange,
            ),
            ControllerKind::Impedance => (
                "impedance",
                Box::new(InertialAnchor::new(
                    imp.impedance,
                    offset_max,
                    p.inner,
                    p.gains.orientation,
                )),
                FinishRule::Never,
            ),
            other => {
                return Err(ConfigError::new(
                    "kind",
                    format!("'{}' is not a target-frame controller", other.name()),
                ));
            }
        };
        let n = model.n();
        let mut res = Resolver::new(model, p.planar());
        res.mu2 = if res.task_rows() == n { 0.0 } else { 1e-6 };
        let sup = Supervisor::new(
            n,
            rule,
            p.push.finish_fraction,
            p.watchdog.clone(),
            p.approach.touch_force_n,
            p.approach.sync_s,
            arm_reach(model),
        );
        Ok(Self {
            name,
            model: model.clone(),
            res,
            task: p.frame.clone(),
            approach: Approach::new(p.approach.clone(), 0.0),
            zc: NormalRef::default(),
            law,
            tracking: Tracking::new(p.gains.tangential, p.gains.orientation),
            sup,
            t_start: 0.0,
            measured_force: Vector3::zeros(),
            telemetry: [f64::NAN; 9],
            p,
        })
    }

    /// The resolved parameters.
    pub fn params(&self) -> &HybridParams {
        &self.p
    }

    /// Time of the first touch-down, if any.
    pub fn touchdown_time(&self) -> Option<f64> {
        self.sup.touchdown_time()
    }

    fn push_reference(&self, t: f64, spin_dot: f64) -> f64 {
        let push = &self.p.push;
        let f = match push.schedule {
            PushSchedule::Constant => push.f_max_n,
            PushSchedule::Saturated => push.f_max_n.min(self.p.k_omega * (-spin_dot).max(0.0)),
        };
        match self.sup.touchdown_time() {
            Some(t_touch) if push.ramp_s > 0.0 => f * ((t - t_touch) / push.ramp_s).clamp(0.0, 1.0),
            _ => f,
        }
    }

    /// Advances the phase machine and the references; false when the controller has stopped.
    fn advance_phase(
        &mut self,
        b: &Bodies,
        rel: &Relative,
        lambda: f64,
        q: &DVector<f64>,
        t: f64,
    ) -> bool {
        let dt = self.p.dt;
        let spin_dot = self.telemetry[6];
        let spin = b.omega_t_w.norm();
        match self.sup.phase() {
            Phase::Approach => {
                if !self.sup.approach_gate(spin, spin_dot, q) {
                    return false;
                }
                self.zc = self.approach.step(self.sup.descend(t), dt);
                if self.sup.touchdown(lambda, t) {
                    self.law.begin(b, &(b.a_t_w * self.task.n_t));
                }
            }
            Phase::Detumble => {
                if !self.sup.contact_gate(spin, spin_dot, q) {
                    return false;
                }
                let f_ref = self.push_reference(t, spin_dot);
                self.telemetry[4] = f_ref;
                let inp = NormalInput {
                    lambda,
                    f_ref,
                    force_w: self.measured_force,
                    dt,
                };
                self.law.step(&mut self.zc, &inp);
                if self.law.tracks_point() {
                    match self.sup.contact_watch(lambda, rel.z, rel.y.norm(), t, q) {
                        Watch::Restart(gap) => self.approach.restart_at(gap),
                        Watch::Keep => {}
                        Watch::Stopped => return false,
                    }
                }
            }
            _ => return false,
        }
        self.sup.reach_gate(self.telemetry[8], q)
    }

    /// The inertial tip acceleration the current phase asks for.
    fn command(&mut self, b: &Bodies, rel: &Relative, now: f64) -> Vector6<f64> {
        let p = &self.p;
        // Soft start: smoothstep 0 -> 1 over soft_start_s (C1, so no step in the torque rate).
        let soft_s = p.approach.soft_start_s;
        let soft = if soft_s > 0.0 {
            let u = ((now - self.t_start) / soft_s).clamp(0.0, 1.0);
            u * u * (3.0 - 2.0 * u)
        } else {
            1.0
        };
        if self.sup.phase() == Phase::Detumble {
            if let Some(cmd) = self.law.command(b) {
                return cmd;
            }
        }
        let (kpn, kdn) = p.inner;
        let zc = &self.zc;
        let z_dd = zc.z_ddot + kpn * (zc.z - rel.z) + kdn * (zc.z_dot - rel.z_dot);
        let (y_dd, w_dd) = self.tracking.command(rel, p.dt * soft);
        let t = &self.task;
        let rho_dd = (t.n_t * z_dd + t.t1_t * y_dd.x + t.t2_t * y_dd.y) * soft;
        let w_dd = w_dd * soft;
        let (a_t, alpha_t) = if p.gains.feedforward {
            // The target's recoil from the measured push (known mass properties).
            let f_t = -self.measured_force;
            let w = b.omega_t_w;
            let i_w = b.a_t_w * p.target_inertia_t * b.a_t_w.transpose();
            let i_inv_w = b.a_t_w * p.target_inertia_inv_t * b.a_t_w.transpose();
            (
                f_t / p.target_mass,
                i_inv_w * (rel.r_w.cross(&f_t) - w.cross(&(i_w * w))),
            )
        } else {
            (Vector3::zeros(), Vector3::zeros())
        };
        TaskFrame::inertial_command(b, rel, &a_t, &alpha_t, &rho_dd, &w_dd)
    }
}

impl Controller for HybridController {
    fn name(&self) -> &str {
        self.name
    }

    fn update(&mut self, m: &Measurement, cmd: &mut Command) -> Status {
        let s = &m.chaser;
        self.res.evaluate(&self.model, s);
        let tw = self.res.tip_twist_w;
        let b = Bodies::new(
            self.res.tip_pos_w(),
            Vector3::new(tw[0], tw[1], tw[2]),
            self.res.tip_rot_w(),
            Vector3::new(tw[3], tw[4], tw[5]),
            &m.target,
        );
        if !self.sup.started() {
            self.task.align(&b.a_t_w.tr_mul(&b.a_h_w));
            self.sup.start(m.t, b.omega_t_w.norm());
            self.t_start = m.t;
            self.approach = Approach::new(self.p.approach.clone(), self.task.relative(&b).z);
        }
        let rel = self.task.relative(&b);
        self.measured_force = m.f_tip_w;
        let n_w = b.a_t_w * self.task.n_t;
        let lambda = m.f_tip_w.dot(&n_w).max(0.0);
        let p1 = self.res.data.origin_w[1];
        self.telemetry = [
            rel.z,
            self.zc.z,
            rel.y.norm(),
            rel.e_o_t.norm(),
            0.0,
            lambda,
            b.spin_dot(&self.p.tau_u_t),
            self.res.sigma_min,
            (b.p_h_w - p1).norm(),
        ];
        if self.advance_phase(&b, &rel, lambda, &s.q, m.t) {
            let xdd = self.command(&b, &rel, m.t);
            let (f, mo) = (m.f_tip_w, m.m_tip_w);
            let f_h = Vector6::new(f.x, f.y, f.z, mo.x, mo.y, mo.z);
            let ok = self.res.torques(&self.model, s, &xdd, &f_h, &mut cmd.tau);
            self.telemetry[7] = self.res.sigma_min;
            self.telemetry[1] = self.zc.z;
            if self.sup.solve_gate(ok, self.res.sigma_min, &cmd.tau, &s.q) {
                return Status::running(self.sup.phase());
            }
        }
        let (kp, kd) = (self.p.gains.hold_kp, self.p.gains.hold_kd);
        self.res.hold(s, self.sup.q_hold(), kp, kd, &mut cmd.tau);
        Status {
            phase: self.sup.phase(),
            end: self.sup.take_end(),
        }
    }

    fn telemetry_names(&self) -> Vec<String> {
        TELEMETRY.iter().map(|s| s.to_string()).collect()
    }

    fn telemetry(&self, out: &mut [f64]) {
        out.copy_from_slice(&self.telemetry);
    }
}

/// A built-in controller and, for the target-frame ones, the parameters it resolved (for the
/// summary: impedance derivation, push gain).
pub struct BuiltController {
    /// The controller.
    pub controller: Box<dyn Controller>,
    /// Resolved parameters of a target-frame controller.
    pub params: Option<HybridParams>,
}

impl std::fmt::Debug for BuiltController {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BuiltController")
            .field("controller", &self.controller.name())
            .field("params", &self.params)
            .finish()
    }
}

/// Builds the controller `cfg.kind` for `world` (as the controller believes it: pass a
/// perturbed copy to study model errors), starting from `initial`, sampled every `period` s.
pub fn build_controller(
    cfg: &ControllerConfig,
    world: &WorldModel,
    initial: &WorldState,
    period: f64,
) -> Result<BuiltController, ConfigError> {
    cfg.validate()?;
    let n = world.chaser.n();
    let simple = |controller: Box<dyn Controller>| BuiltController {
        controller,
        params: None,
    };
    Ok(match cfg.kind {
        ControllerKind::None => simple(Box::new(NoControl)),
        ControllerKind::JointHold => simple(Box::new(JointHold {
            q0: initial.chaser.q.clone(),
            kp: DVector::from_element(n, cfg.kp_nm_rad),
            kd: DVector::from_element(n, cfg.kd_nm_s_rad),
        })),
        kind => {
            let params = HybridParams::for_world(cfg, world, period)?;
            let c = HybridController::new(kind, &world.chaser, params.clone())?;
            BuiltController {
                controller: Box::new(c),
                params: Some(params),
            }
        }
    })
}
