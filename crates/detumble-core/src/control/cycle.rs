//! The push cycle of the target-frame controllers (method-3d.md §3): what each phase does with
//! the references (SELECT: hold at the standoff and choose the next point; APPROACH: transit
//! to it, synchronise, descend; DETUMBLE: the normal law with the push schedule; RELEASE: ramp
//! the push down, back out), the choice of a point ([`super::select`] at the target's
//! predicted attitude, within the arm's reach), the solve with the null-space objective of a
//! redundant arm ([`NullSpace`]: away from joint limits and from singularities of J*), and
//! what the arm does once stopped (planar: hold the joints; spatial: retreat, then hold).
//!
//! Owns the sequencing; the parts (approach, laws, supervisor, resolver) own their state.

use super::hybrid::HybridController;
use super::motion::{Retreat, Transit, attitude_for};
use super::normal::NormalInput;
pub use super::reach::{Comfort, FACE_CONE_DEG, REACH_SHARE, comfortable};
use super::sampled::select_sampled;
use super::select::TargetMotion;
use super::supervisor::{PushEnd, Watch};
use super::task::{Bodies, Relative, TaskFrame};
use super::{Command, Measurement, Phase};
use crate::algo::{crba, generalized, kinematics};
use crate::data::ChaserData;
use crate::eigen::MinEigen;
use crate::model::ChaserModel;
use crate::state::ChaserState;
use nalgebra::{DVector, Matrix6, Vector3, Vector6};

/// Null-space objective of a redundant arm: joint accelerations along the gradient of a
/// joint-limit potential (toward each joint's mid-range) and of σ_min(J*) (away from
/// singularities), the latter by central differences every [`NullSpace::EVERY`] samples (two
/// extra evaluations of J* per joint each time, so its cost per sample stays small).
#[derive(Debug, Clone)]
pub struct NullSpace {
    data: ChaserData,
    state: ChaserState,
    grad: DVector<f64>,
    count: usize,
    min_eigen: MinEigen,
}

impl NullSpace {
    /// Samples between two gradients of σ_min: 10 Hz at 1 kHz control. The arm turns by
    /// milliradians in that time, so the gradient hardly changes; every 20 samples it cost a
    /// tenth of a spatial sample (the shipped demo's outcome, pushes and finish time are the
    /// same at 20, 40 and 100).
    pub const EVERY: usize = 100;

    pub(super) fn new(model: &ChaserModel) -> Self {
        Self {
            data: ChaserData::new(model),
            state: ChaserState::zeros(model),
            grad: DVector::zeros(model.n()),
            count: 0,
            min_eigen: MinEigen::default(),
        }
    }

    fn sigma(&mut self, model: &ChaserModel) -> f64 {
        let (d, s) = (&mut self.data, &self.state);
        kinematics::forward_kinematics(model, d, s);
        crba::crba_for_solve(model, d);
        crate::algo::jacobian::tip_jacobian(model, d);
        generalized::hb_inv_hbm(model, d);
        generalized::j_star(model, d);
        let j = &d.j_star;
        let g: Matrix6<f64> =
            Matrix6::from_fn(|a, b| (0..model.n()).map(|k| j[(a, k)] * j[(b, k)]).sum::<f64>());
        let lambda: f64 = self.min_eigen.of(&g);
        lambda.max(0.0).sqrt()
    }

    /// Writes the objective's joint accelerations for state `s` into `out`.
    pub(super) fn bias(
        &mut self,
        model: &ChaserModel,
        s: &ChaserState,
        limits: &[(f64, f64, f64)],
        gains: (f64, f64),
        out: &mut DVector<f64>,
    ) {
        let (k_limits, k_sigma) = gains;
        let n = model.n();
        if self.count % Self::EVERY == 0 {
            self.state.clone_from(s);
            let h = 1e-4;
            for j in 0..n {
                self.state.q[j] = s.q[j] + h;
                let up = self.sigma(model);
                self.state.q[j] = s.q[j] - h;
                let down = self.sigma(model);
                self.state.q[j] = s.q[j];
                self.grad[j] = (up - down) / (2.0 * h);
            }
        }
        self.count += 1;
        for j in 0..n {
            let mut a = k_sigma * self.grad[j];
            if let Some(&(lo, hi, _)) = limits.get(j) {
                if lo.is_finite() && hi.is_finite() && hi > lo {
                    // Pull toward mid-range, growing without bound at the limits (the
                    // gradient of -ln(1 - u^2)), so a joint near its limit is pushed back
                    // hard while the middle of the range stays almost free.
                    let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
                    let u = ((s.q[j] - mid) / half).clamp(-0.999, 0.999);
                    a -= k_limits * u / (1.0 - u * u);
                }
            }
            out[j] = a;
        }
    }
}

impl HybridController {
    /// The first sample: the supervisor's clock and, for chosen points, the hold frame at the
    /// tip (a fixed point's frame keeps the tip's roll about its axis).
    pub(super) fn start(&mut self, b: &Bodies, t: f64) {
        self.sup.start(t, b.omega_t_w.norm(), self.auto);
        self.t_start = t;
        if self.auto {
            let axis = Vector3::from(self.p.task.approach_axis_e);
            let (standoff, r) = (self.p.approach.standoff_m, self.p.tip_radius);
            if let Some(f) = TaskFrame::at_tip(b, &axis, standoff, r, self.p.planar()) {
                self.task = f;
            }
        } else {
            self.task.align(&b.a_t_w.tr_mul(&b.a_h_w));
        }
        self.approach =
            super::approach::Approach::new(self.p.approach.clone(), self.task.relative(b).z);
    }

    /// Advances the phase machine and the references; false when the controller has stopped.
    pub(super) fn advance_phase(
        &mut self,
        m: &Measurement,
        b: &Bodies,
        rel: &Relative,
        lambda: f64,
    ) -> bool {
        let (t, dt, q) = (m.t, self.p.dt, &m.chaser.q);
        let spin_dot = self.telemetry[6];
        let eta = self.telemetry[9];
        let spin = b.omega_t_w.norm();
        match self.sup.phase() {
            Phase::Select => {
                if !self.sup.select_gate(spin, t, q) {
                    return false;
                }
                self.zc = self.approach.step(false, dt);
                self.choose(m, b);
            }
            Phase::Approach => {
                if !self.sup.approach_gate(spin, spin_dot, !self.auto, t, q) {
                    if self.sup.stopped() {
                        return false;
                    }
                    // The point stopped braking after a contact: hold and choose again.
                    self.zc = self.approach.step(false, dt);
                    return self.gates(m);
                }
                if let Some(tr) = &self.transit {
                    let (frame, done) = tr.frame_at(t);
                    self.task = frame;
                    // The approach's own reference carries on toward the standoff (from
                    // where the release or SELECT left it: no step in ż_c), the lift on top.
                    let base = self.approach.step(false, dt);
                    self.zc = tr.lift(t, &base);
                    if done {
                        self.transit = None;
                        self.sup.approach(t);
                    }
                } else {
                    self.zc = self.approach.step(self.sup.descend(t), dt);
                    if self.sup.touchdown(lambda, t) {
                        self.law.begin(b, &(b.a_t_w * self.task.n_t));
                    }
                }
            }
            Phase::Detumble => {
                // A face turning away from the arm ends the push like a low efficiency does.
                let to_arm = (self.res.data.origin_w[1] - b.p_h_w).normalize();
                let turned =
                    (b.a_t_w * self.task.n_t).dot(&to_arm) < PUSH_CONE_DEG.to_radians().cos();
                let eta = if turned && !self.p.planar() {
                    -1.0
                } else {
                    eta
                };
                match self.sup.contact_gate(spin, spin_dot, eta, t, q) {
                    PushEnd::Finished => return false,
                    PushEnd::Release if self.p.planar() => {
                        // The planar method stops here: hold the joints, wait for a point.
                        self.held = true;
                        self.sup.hold_at(q);
                        self.sup.select(t);
                        return true;
                    }
                    PushEnd::Release => {
                        self.release_f = self.telemetry[4];
                        self.approach.reset(self.zc.z, self.zc.z_dot);
                        return self.release(m, rel, lambda);
                    }
                    PushEnd::Going => {}
                }
                let f_ref = self.push_reference(t, spin_dot);
                self.push_step(f_ref, lambda);
                if self.law.tracks_point() {
                    match self.sup.contact_watch(lambda, rel.z, rel.y.norm(), t, q) {
                        Watch::Restart(gap) => self.approach.restart_at(gap),
                        Watch::Keep => {}
                        Watch::Stopped => return false,
                    }
                }
            }
            Phase::Release => {
                if self.sup.spin_gone(spin, t, false) {
                    return self.sup.finish(q);
                }
                return self.release(m, rel, lambda);
            }
            _ => return false,
        }
        self.gates(m)
    }

    /// The reach and joint watchdogs.
    fn gates(&mut self, m: &Measurement) -> bool {
        let q = &m.chaser.q;
        if !self.sup.reach_gate(self.telemetry[8], q) {
            return false;
        }
        if !self.p.planar() && !self.sup.progress_gate(m.target.omega_t_w.norm(), m.t, q) {
            return false;
        }
        self.limits.is_empty() || self.sup.joint_gate(q, &m.chaser.qd, &self.limits)
    }

    /// One period of the normal law toward the push reference `f_ref` (recorded as telemetry).
    fn push_step(&mut self, f_ref: f64, lambda: f64) {
        self.telemetry[4] = f_ref;
        let inp = NormalInput {
            lambda,
            f_ref,
            force_w: self.measured_force,
            dt: self.p.dt,
        };
        self.law.step(&mut self.zc, &inp);
    }

    /// RELEASE: the push reference ramps to zero over `release_s` (admittance), then the tip
    /// backs out to the standoff, then SELECT.
    fn release(&mut self, m: &Measurement, rel: &Relative, lambda: f64) -> bool {
        let (t, dt) = (m.t, self.p.dt);
        let s = self.sup.in_phase(t);
        let ramp = self.p.push.release_s;
        if s < ramp && self.law.uses_push_reference() {
            self.push_step(self.release_f * (1.0 - s / ramp), lambda);
            self.approach.reset(self.zc.z, self.zc.z_dot);
        } else {
            self.zc = self.approach.step(false, dt);
            let standoff = self.p.approach.standoff_m;
            if lambda <= 0.0 && (rel.z - standoff).abs() < 1e-3 {
                self.sup.select(t);
            }
        }
        self.gates(m)
    }

    /// SELECT: the next point, at the target's attitude predicted for the expected touch-down;
    /// a chosen point starts a transit to it. A fixed point is taken again once it brakes with
    /// efficiency ≥ `eta_min`.
    fn choose(&mut self, m: &Measurement, b: &Bodies) {
        let tg = &m.target;
        let motion = TargetMotion {
            r_w: tg.r_t_w,
            v_w: tg.v_t_w,
            quat_w: tg.quat_t_w,
            omega_t: tg.quat_t_w.inverse_transform_vector(&tg.omega_t_w),
        };
        let a = &self.p.approach;
        let horizon = 2.0 + a.sync_s + a.standoff_m / a.speed_m_s;
        let future = match &self.torque_free {
            Some(tf) => self.forecast.ahead(tf, &motion, m.t, horizon, self.p.dt),
            None => motion,
        };
        let planar = self.p.planar();
        let (p_t, n_t, tau_u_t) = if self.auto {
            let reachable = Comfort::at(
                &future,
                &self.res.data.origin_w[1],
                a.standoff_m + self.p.tip_radius,
                REACH_SHARE * self.reach_max,
            );
            // Scored against the angular momentum, not the rate (see `momentum_efficiency`):
            // `select` ranks by `-v·τ_u` for the `omega_t` it is given.
            let by_momentum = TargetMotion {
                omega_t: self.p.target_inertia_t * future.omega_t,
                ..future
            };
            let Some(c) = select_sampled(
                &self.faces,
                &by_momentum,
                &b.p_h_w,
                self.select.eta_min,
                Some(&reachable),
                &mut self.scratch,
            ) else {
                return;
            };
            (c.p_t, c.n_t, c.tau_u_t)
        } else {
            let tau = self.task.torque_per_newton_t();
            let w = self.p.target_inertia_t * future.omega_t;
            let denom = w.norm() * tau.norm();
            let eta = if denom > 0.0 {
                -w.dot(&tau) / denom
            } else {
                -1.0
            };
            if eta < self.p.select.eta_min {
                return;
            }
            (self.task.p_c_t, self.task.n_t, tau)
        };
        let axis = Vector3::from(self.p.task.approach_axis_e);
        let Some(mut goal) = TaskFrame::for_task(p_t, n_t, axis, self.p.tip_radius, planar) else {
            return;
        };
        goal.r_hd_t = attitude_for(&b.a_t_w.tr_mul(&b.a_h_w), &axis, &n_t);
        goal.free_roll = !planar;
        self.forecast.clear();
        self.tau_u_t = tau_u_t;
        self.k_omega = self.p.k_omega_for(&tau_u_t);
        if !planar {
            let v = self.touch_speed(b, &tau_u_t);
            self.approach.limit_touch_speed(v);
        }
        self.held = false;
        let ap = &self.p.approach;
        // Spatial transits start from the tip as it is (the push's frame no longer matches
        // it: the roll is free and the release backed it out), at the gap it has now in the
        // frame it leaves: the normal reference (the approach's, still on its way out to the
        // standoff) carries on with the same error and rate, so the references start
        // without a step. Planar transits start from the push's frame, their normal
        // reference at rest at the standoff.
        let from = if planar {
            self.approach.reset(ap.standoff_m, 0.0);
            None
        } else {
            let gap = self.task.relative(b).z;
            TaskFrame::at_tip(b, &axis, gap, self.p.tip_radius, planar)
        };
        self.transit = Some(Transit::new(
            from.unwrap_or_else(|| self.task.clone()),
            goal,
            m.t,
            (
                ap.transit_speed_m_s,
                ap.transit_rate_rad_s,
                ap.accel_m_s2,
                ap.transit_clearance_m,
            ),
            planar,
        ));
        self.sup.approach(m.t);
    }

    /// The touch-down speed for a point with torque per newton `tau_u_t`: at most
    /// [`TOUCH_SHARE`] of the angular momentum a push there can brake goes into the impact,
    /// `(1 + e) m_red v |τ_u| ≤ share · L_∥`, with `m_red` the impedance mass against the
    /// target's effective mass at the point; never below [`MIN_TOUCH_SPEED_M_S`].
    fn touch_speed(&self, b: &Bodies, tau_u_t: &Vector3<f64>) -> f64 {
        let p = &self.p;
        let tau = tau_u_t.norm();
        let l_t = p.target_inertia_t * b.a_t_w.tr_mul(&b.omega_t_w);
        let l_par = if tau > 0.0 {
            (-l_t.dot(tau_u_t) / tau).max(0.0)
        } else {
            0.0
        };
        let target_inv = 1.0 / p.target_mass + tau_u_t.dot(&(p.target_inertia_inv_t * tau_u_t));
        let m_red = 1.0 / (1.0 / p.impedance.impedance.mass + target_inv);
        let e = p.impedance.restitution.unwrap_or(1.0);
        let v = TOUCH_SHARE * l_par / ((1.0 + e) * m_red * tau.max(1e-9));
        v.clamp(
            MIN_TOUCH_SPEED_M_S,
            p.approach.speed_m_s.max(MIN_TOUCH_SPEED_M_S),
        )
    }

    /// The torques for the tip acceleration `xdd` (with the base wrench already in `cmd`), and
    /// the solve's watchdogs. False when the controller stopped.
    pub(super) fn solve(&mut self, m: &Measurement, xdd: &Vector6<f64>, cmd: &mut Command) -> bool {
        let s = &m.chaser;
        let (f, mo) = (m.f_tip_w, m.m_tip_w);
        let f_h = Vector6::new(f.x, f.y, f.z, mo.x, mo.y, mo.z);
        let f_b = base_wrench(cmd, s);
        if let Some(ns) = &mut self.null {
            let g = &self.p.gains;
            ns.bias(
                &self.model,
                s,
                &self.limits,
                (g.null_limits, g.null_sigma),
                &mut self.res.null_bias,
            );
        }
        let ok = self
            .res
            .torques(&self.model, s, xdd, &f_h, &f_b, &mut cmd.tau);
        self.telemetry[7] = self.res.sigma_min;
        self.telemetry[1] = self.zc.z;
        self.sup.solve_gate(ok, self.res.sigma_min, &cmd.tau, &s.q)
    }

    /// Once stopped: planar tasks hold the joints where they were; spatial ones back the tip
    /// out of the target's swept volume first (falling back to the hold if that cannot be
    /// solved).
    pub(super) fn stopped(&mut self, m: &Measurement, b: &Bodies, cmd: &mut Command) {
        let (kp, kd) = (self.p.gains.hold_kp, self.p.gains.hold_kd);
        if !self.p.planar() && self.sup.stopped() {
            let ap = &self.p.approach;
            let radius = self.bound_radius + ap.retreat_margin_m + self.p.tip_radius;
            let speed = ap.transit_speed_m_s;
            // Off the face first: as far as the tip is in, plus the standoff.
            let n_w = b.a_t_w * self.task.n_t;
            let depth = (-self.task.relative(b).z).max(0.0);
            let back = (n_w, depth + ap.standoff_m);
            let r = self
                .retreat
                .get_or_insert_with(|| Retreat::new(b, radius, speed, m.t, back));
            let g = &self.p.gains;
            let xdd = r.command(
                b,
                m.t,
                (g.tangential.kp, g.tangential.kd),
                (g.orientation.kp, g.orientation.kd),
            );
            let s = &m.chaser;
            let f_h = Vector6::new(m.f_tip_w.x, m.f_tip_w.y, m.f_tip_w.z, 0.0, 0.0, 0.0);
            let f_b = base_wrench(cmd, s);
            if self
                .res
                .torques(&self.model, s, &xdd, &f_h, &f_b, &mut cmd.tau)
                && cmd
                    .tau
                    .iter()
                    .all(|t| t.is_finite() && t.abs() <= self.p.watchdog.tau_max)
            {
                return;
            }
        }
        self.res
            .hold(&m.chaser, self.sup.q_hold(), kp, kd, &mut cmd.tau);
    }
}

/// Largest share of a point's brakable angular momentum the touch-down impact may take.
pub const TOUCH_SHARE: f64 = 0.25;
/// Slowest touch-down, m/s.
pub const MIN_TOUCH_SPEED_M_S: f64 = 5e-4;

/// Largest angle between a pushed face's outward normal and the direction from the point to
/// the arm's shoulder for a push to go on, deg (a push that turns beyond it is released; to
/// start one, [`FACE_CONE_DEG`]).
pub const PUSH_CONE_DEG: f64 = 80.0;

/// The base wrench `[F_0; N_0]` a command applies (thrusters plus the wheels' torque on the
/// base), inertial, at the base CoM.
fn base_wrench(cmd: &Command, s: &ChaserState) -> Vector6<f64> {
    let n = cmd.base_torque_w + s.quat_b_w * cmd.wheel_torque_b;
    let f = cmd.base_force_w;
    Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z)
}
