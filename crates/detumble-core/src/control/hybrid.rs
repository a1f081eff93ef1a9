//! The target-frame controllers of method.md 4 and 8, composed from parts: the hybrid
//! controller (admittance along the normal, PID elsewhere, push schedule), and the `pid`
//! (position ramp instead of the admittance) and `impedance` (inertial anchor instead of the
//! target frame) baselines. All three share the approach, the tracking PIDs, the supervisor,
//! the push cycle of [`super::cycle`] (contact re-selection, release, transit), the base
//! control and the J* resolver; they differ only in their [`NormalLaw`] and [`FinishRule`].
//!
//! Also [`build_controller`]: any built-in controller from a [`ControllerConfig`] and a world.
//! Reads only the [`Measurement`]; evaluates its own copy of the arm model.

use super::approach::Approach;
use super::base::BaseControl;
use super::config::{ConfigError, ContactChoice, ControllerConfig, ControllerKind, PushSchedule};
use super::cycle::NullSpace;
use super::forecast::Forecast;
use super::motion::{Retreat, Transit, bounding_radius};
use super::normal::{Admittance, InertialAnchor, NormalLaw, NormalRef, PositionRamp};
use super::params::HybridParams;
use super::pid::Tracking;
use super::resolve::Resolver;
use super::sampled::{SampledFace, Scratch, sample_faces};
use super::select::{SelectParams, TorqueFree, faces};
use super::simple::{JointHold, NoControl};
use super::supervisor::{FinishRule, Supervisor};
use super::task::{Bodies, Relative, TaskFrame};
use super::{Command, Controller, Measurement, Phase, Status};
use crate::algo::kinematics;
use crate::data::ChaserData;
use crate::model::ChaserModel;
use crate::sim::{WorldModel, WorldState};
use crate::state::ChaserState;
use nalgebra::{DVector, Vector3, Vector6};

/// Telemetry columns of the target-frame controllers (`diagnostics.csv`), in order.
pub const TELEMETRY: [&str; 16] = [
    "gap_m",
    "z_cmd_m",
    "tangential_error_m",
    "orientation_error_rad",
    "f_ref_n",
    "lambda_n",
    "spin_dot_rad_m_s",
    "sigma_min",
    "reach_m",
    "eta",
    "task_point_t_x_m",
    "task_point_t_y_m",
    "task_point_t_z_m",
    "task_normal_t_x",
    "task_normal_t_y",
    "task_normal_t_z",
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

/// The braking efficiency of a push at a point with torque per newton `tau_u_t` (target
/// frame) on the target's angular momentum: `η = -(L_t·τ_u) / (|L_t| |τ_u|)`, `L_t = I ω_t`.
/// A push with η = 1 shrinks L without turning it; as L is fixed in space between pushes,
/// this keeps its direction where the faces toward the chaser can still torque against it (a
/// push along the energy gradient `-ω·τ_u`, method-3d.md's criterion, turns a non-principal
/// tumble's L toward the line of sight, where they cannot). In a principal spin both agree.
pub fn momentum_efficiency(
    inertia_t: &nalgebra::Matrix3<f64>,
    b: &Bodies,
    tau_u_t: &Vector3<f64>,
) -> f64 {
    let l_t = inertia_t * b.a_t_w.tr_mul(&b.omega_t_w);
    let denom = l_t.norm() * tau_u_t.norm();
    if denom > 0.0 {
        -l_t.dot(tau_u_t) / denom
    } else {
        f64::NAN
    }
}

/// A target-frame controller: approach, normal law, tracking PIDs, supervisor, resolver.
#[derive(Debug)]
pub struct HybridController {
    pub(super) name: &'static str,
    pub(super) p: HybridParams,
    pub(super) model: ChaserModel,
    pub(super) res: Resolver,
    /// The task frame tracked now: the push point's, the hold frame while choosing, or a
    /// transit's.
    pub(super) task: TaskFrame,
    pub(super) auto: bool,
    pub(super) transit: Option<Transit>,
    pub(super) approach: Approach,
    pub(super) zc: NormalRef,
    pub(super) law: Box<dyn NormalLaw>,
    pub(super) tracking: Tracking,
    pub(super) sup: Supervisor,
    pub(super) t_start: f64,
    pub(super) measured_force: Vector3<f64>,
    pub(super) telemetry: [f64; 16],
    /// `k_ω` and `τ_u` of the current point.
    pub(super) k_omega: f64,
    pub(super) tau_u_t: Vector3<f64>,
    /// The target's faces with their selection lattices (empty for a given point).
    pub(super) faces: Vec<SampledFace>,
    /// The selection's ranking buffer.
    pub(super) scratch: Scratch,
    pub(super) torque_free: Option<TorqueFree>,
    /// The prediction SELECT keeps while it waits.
    pub(super) forecast: Forecast,
    pub(super) select: SelectParams,
    pub(super) reach_max: f64,
    pub(super) base: BaseControl,
    pub(super) retreat: Option<Retreat>,
    pub(super) bound_radius: f64,
    /// F_ref when the current release began, N.
    pub(super) release_f: f64,
    /// A planar push ended with spin left: the joints are held while SELECT waits.
    pub(super) held: bool,
    /// Per joint (lower, upper, velocity) when the model has limits.
    pub(super) limits: Vec<(f64, f64, f64)>,
    pub(super) null: Option<NullSpace>,
}

impl HybridController {
    /// A controller of `kind` (hybrid, pid or impedance) for `model` (its own copy: the
    /// controller's model of the arm) with resolved parameters; `world` gives the target's
    /// shape for choosing points.
    pub fn new(
        kind: ControllerKind,
        model: &ChaserModel,
        world: &WorldModel,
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
        let planar = p.planar();
        let mut res = Resolver::new(model, planar);
        res.mu2 = if res.task_rows() == n { 0.0 } else { 1e-6 };
        res.null_damping = p.gains.null_damping;
        let reach_max = arm_reach(model);
        let sup = Supervisor::new(
            n,
            rule,
            p.push.finish_fraction,
            p.watchdog.clone(),
            p.select.clone(),
            p.approach.touch_force_n,
            p.approach.sync_s,
            reach_max,
        )
        .with_finish_hold(p.push.finish_hold_s, p.dt);
        let auto = p.task.contact == ContactChoice::Auto;
        let axis = Vector3::from(p.task.approach_axis_e);
        // Chosen points start from the frame at the tip (set at the first sample).
        let mut task = match &p.frame {
            Some(f) => f.clone(),
            None => TaskFrame::for_task(Vector3::zeros(), Vector3::x(), axis, p.tip_radius, planar)
                .ok_or_else(|| ConfigError::new("task.approach_axis_e", "is degenerate"))?,
        };
        task.free_roll = !planar;
        if !planar {
            res.free_roll_axis_e = Some(axis);
        }
        let limits: Vec<_> = model
            .joints
            .iter()
            .map(|j| (j.limits.lower, j.limits.upper, j.limits.velocity))
            .collect();
        let has_limits = limits
            .iter()
            .any(|l| l.0.is_finite() || l.1.is_finite() || l.2.is_finite());
        let select = SelectParams {
            eta_min: p.select.eta_min,
            edge_margin: p.select.edge_margin_m.max(p.tip_radius),
            grid: p.select.grid,
        };
        let base = BaseControl::new(p.base.clone(), model.total_mass, model.base.inertia);
        let null = (n > res.task_rows()).then(|| NullSpace::new(model));
        Ok(Self {
            name,
            model: model.clone(),
            res,
            task,
            auto,
            transit: None,
            approach: Approach::new(p.approach.clone(), 0.0),
            zc: NormalRef::default(),
            law,
            tracking: Tracking::new(p.gains.tangential, p.gains.orientation),
            sup,
            t_start: 0.0,
            measured_force: Vector3::zeros(),
            telemetry: [f64::NAN; 16],
            k_omega: p.k_omega,
            tau_u_t: p.tau_u_t,
            scratch: Scratch::new(),
            faces: if auto {
                sample_faces(&faces(&world.target.geometry), &select)
            } else {
                Vec::new()
            },
            torque_free: TorqueFree::of(&world.target),
            forecast: Forecast::default(),
            select,
            reach_max,
            base,
            retreat: None,
            bound_radius: bounding_radius(&world.target.geometry),
            release_f: 0.0,
            held: false,
            limits: if has_limits { limits } else { Vec::new() },
            null,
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

    /// The push reference for the current point (schedule, ramp after touch-down), N.
    pub(super) fn push_reference(&self, t: f64, spin_dot: f64) -> f64 {
        let push = &self.p.push;
        let f = match push.schedule {
            PushSchedule::Constant => push.f_max_n,
            PushSchedule::Saturated => push.f_max_n.min(self.k_omega * (-spin_dot).max(0.0)),
        };
        match self.sup.touchdown_time() {
            Some(t_touch) if push.ramp_s > 0.0 => f * ((t - t_touch) / push.ramp_s).clamp(0.0, 1.0),
            _ => f,
        }
    }

    /// The inertial tip acceleration the current phase asks for.
    pub(super) fn command(&mut self, b: &Bodies, rel: &Relative, now: f64) -> Vector6<f64> {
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
            self.start(&b, m.t);
        }
        let rel = self.task.relative(&b);
        self.measured_force = m.f_tip_w;
        let n_w = b.a_t_w * self.task.n_t;
        let lambda = m.f_tip_w.dot(&n_w).max(0.0);
        let p1 = self.res.data.origin_w[1];
        let spin_dot = b.spin_dot(&self.tau_u_t);
        let eta = momentum_efficiency(&self.p.target_inertia_t, &b, &self.tau_u_t);
        self.telemetry = [
            rel.z,
            self.zc.z,
            rel.y.norm(),
            rel.e_o_t.norm(),
            0.0,
            lambda,
            spin_dot,
            self.res.sigma_min,
            (b.p_h_w - p1).norm(),
            eta,
            self.task.p_c_t.x,
            self.task.p_c_t.y,
            self.task.p_c_t.z,
            self.task.n_t.x,
            self.task.n_t.y,
            self.task.n_t.z,
        ];
        let thrusters = self.sup.phase() != Phase::Detumble;
        self.base.command(m, thrusters, self.p.dt, cmd);
        let going = self.advance_phase(m, &b, &rel, lambda);
        if going && self.held {
            let (kp, kd) = (self.p.gains.hold_kp, self.p.gains.hold_kd);
            self.res.hold(s, self.sup.q_hold(), kp, kd, &mut cmd.tau);
            return Status::running(self.sup.phase());
        }
        if going {
            // The phase machine may have moved the task frame (a transit's first or next
            // frame): the errors are those in the frame the command is made in.
            let rel = self.task.relative(&b);
            let xdd = self.command(&b, &rel, m.t);
            if self.solve(m, &xdd, cmd) {
                self.telemetry[1] = self.zc.z;
                return Status::running(self.sup.phase());
            }
        }
        self.stopped(m, &b, cmd);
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
            let c = HybridController::new(kind, &world.chaser, world, params.clone())?;
            BuiltController {
                controller: Box::new(c),
                params: Some(params),
            }
        }
    })
}
