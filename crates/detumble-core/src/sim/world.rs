//! World model/state/data, the coupled RK4 step and the observation of a state.

use crate::algo::{forward, kinematics, momentum};
use crate::contact::{ContactLaw, Friction, Proximity, detect};
use crate::control::Command;
use crate::data::ChaserData;
use crate::integrate::{Deriv, advance};
use crate::model::ChaserModel;
use crate::state::{ChaserLoads, ChaserState};
use crate::target::TargetModel;
use nalgebra::{Vector3, Vector6};

/// Constants of a world.
#[derive(Debug, Clone)]
pub struct WorldModel {
    /// The chaser (must have a tip).
    pub chaser: ChaserModel,
    /// The target.
    pub target: TargetModel,
    /// Radius of the tip sphere, m (0 = point tip).
    pub tip_radius: f64,
    /// Normal force law.
    pub law: ContactLaw,
    /// Friction (μ = 0: frictionless).
    pub friction: Friction,
}

/// Quantities integrated alongside the state so that balances can be checked exactly.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Accumulators {
    /// Actuator work ∫ τ·q̇ dt, J.
    pub w_act: f64,
    /// Contact work ∫ f·(v_tip - v_target) at the contact point dt (= -∫ λ δ̇ dt frictionless), J.
    pub w_contact: f64,
    /// Normal impulse ∫ λ dt, N s.
    pub impulse: f64,
    /// Linear impulse on the target ∫ f_t dt, inertial, N s.
    pub lin_impulse_t_w: Vector3<f64>,
    /// Angular impulse on the target about its CoM ∫ (c - r_t) × f_t dt, inertial, N m s.
    pub ang_impulse_t_w: Vector3<f64>,
    /// Work of the base actuators (thrusters and reaction wheels) on the chaser
    /// ∫ (F_0·v_b + N_0·ω_b) dt, J.
    pub w_base: f64,
    /// External linear impulse (thrusters) ∫ F_0 dt, inertial, N s.
    pub ext_impulse_w: Vector3<f64>,
    /// External angular impulse (thrusters) about the inertial origin ∫ (r_b × F_0 + N_thr) dt,
    /// N m s.
    pub ext_ang_impulse_w: Vector3<f64>,
    /// Angular momentum stored in the reaction wheels, inertial, N m s (they take the opposite
    /// of the torque they apply to the base).
    pub wheel_momentum_w: Vector3<f64>,
}

impl Accumulators {
    fn axpy(&mut self, h: f64, d: &Accumulators) {
        self.w_act += h * d.w_act;
        self.w_contact += h * d.w_contact;
        self.impulse += h * d.impulse;
        self.lin_impulse_t_w += d.lin_impulse_t_w * h;
        self.ang_impulse_t_w += d.ang_impulse_t_w * h;
        self.w_base += h * d.w_base;
        self.ext_impulse_w += d.ext_impulse_w * h;
        self.ext_ang_impulse_w += d.ext_ang_impulse_w * h;
        self.wheel_momentum_w += d.wheel_momentum_w * h;
    }
}

/// The integrated state of the world.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldState {
    /// Time, s.
    pub t: f64,
    /// Chaser pose and velocity.
    pub chaser: ChaserState,
    /// Target pose and velocity (`r_b_w` = target CoM, `omega_b_w` = target angular velocity).
    pub target: ChaserState,
    /// Work and impulse integrals.
    pub acc: Accumulators,
}

/// Contact at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactSample {
    /// Geometry (depth, normal, point).
    pub prox: Proximity,
    /// Penetration rate δ̇, m/s.
    pub rate: f64,
    /// Normal force λ ≥ 0, N.
    pub lambda: f64,
    /// Total contact force on the tip (normal + friction), inertial, N. The target gets minus this.
    pub force_on_tip_w: Vector3<f64>,
    /// Relative velocity tip - target at the contact point, inertial, m/s.
    pub v_rel_w: Vector3<f64>,
}

/// A diverged or degenerate step.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StepError {
    /// A state component became NaN or infinite.
    #[error("state became non-finite at t = {t} s ({what})")]
    NonFinite {
        /// Time of the step that produced it.
        t: f64,
        /// Which part.
        what: &'static str,
    },
    /// H* lost positive definiteness.
    #[error("chaser generalized inertia not positive definite at t = {t} s (pivot {pivot})")]
    Singular {
        /// Time.
        t: f64,
        /// Pivot.
        pivot: usize,
    },
}

/// Workspace of a world: both bodies' data and every RK4 stage buffer.
#[derive(Debug, Clone)]
pub struct WorldData {
    /// Chaser workspace (after [`observe`]: kinematics and velocities of the observed state).
    pub chaser: ChaserData,
    /// Target workspace.
    pub target: ChaserData,
    /// Contact of the last state passed to [`observe`].
    pub contact: ContactSample,
    chaser_loads: ChaserLoads,
    target_loads: ChaserLoads,
    kc: [Deriv; 4],
    kt: [Deriv; 4],
    ka: [Accumulators; 4],
    stage: WorldState,
}

impl WorldData {
    /// Allocates everything for `model`; `init` gives the state shapes.
    pub fn new(model: &WorldModel, init: &WorldState) -> Self {
        let n = model.chaser.n();
        let dc = Deriv::new(n);
        let dt = Deriv::new(0);
        Self {
            chaser: ChaserData::new(&model.chaser),
            target: ChaserData::new(&model.target.body),
            contact: ContactSample {
                prox: Proximity {
                    depth: f64::NEG_INFINITY,
                    normal_w: Vector3::x(),
                    point_w: Vector3::zeros(),
                },
                rate: 0.0,
                lambda: 0.0,
                force_on_tip_w: Vector3::zeros(),
                v_rel_w: Vector3::zeros(),
            },
            chaser_loads: ChaserLoads::zeros(&model.chaser),
            target_loads: ChaserLoads::zeros(&model.target.body),
            kc: [dc.clone(), dc.clone(), dc.clone(), dc],
            kt: [dt.clone(), dt.clone(), dt.clone(), dt],
            ka: [Accumulators::default(); 4],
            stage: init.clone(),
        }
    }
}

/// Poses and velocities of both bodies, then the contact at `s`. The derivative reuses these
/// kinematics for the forward dynamics of the same state.
fn contact_at(
    model: &WorldModel,
    dc: &mut ChaserData,
    dt: &mut ChaserData,
    s: &WorldState,
) -> ContactSample {
    kinematics::forward_kinematics(&model.chaser, dc, &s.chaser);
    kinematics::velocities(&model.chaser, dc, &s.chaser);
    kinematics::forward_kinematics(&model.target.body, dt, &s.target);
    kinematics::velocities(&model.target.body, dt, &s.target);
    let tip_body = model.chaser.tip.as_ref().map_or(0, |t| t.body);
    let prox = detect(
        &model.target.geometry,
        &s.target.r_b_w,
        &dt.rot_w[0],
        &dc.tip_pos_w,
        model.tip_radius,
    );
    let c = prox.point_w;
    // Material velocities at the contact point: of the tip's body and of the target.
    let w_h = dc.omega_w[tip_body];
    let v_h = dc.v_origin_w[tip_body] + w_h.cross(&(c - dc.origin_w[tip_body]));
    let v_t = s.target.v_b_w + s.target.omega_b_w.cross(&(c - s.target.r_b_w));
    let v_rel = v_h - v_t;
    let n = prox.normal_w;
    let rate = -v_rel.dot(&n);
    let lambda = model.law.normal_force(prox.depth, rate);
    let f = n * lambda + model.friction.force(lambda, &v_rel, &n);
    ContactSample {
        prox,
        rate,
        lambda,
        force_on_tip_w: f,
        v_rel_w: v_rel,
    }
}

/// Derivative of the whole world at `s` with the command `cmd` held.
#[allow(clippy::too_many_arguments)]
fn derivative(
    model: &WorldModel,
    dc: &mut ChaserData,
    dt: &mut ChaserData,
    lc: &mut ChaserLoads,
    lt: &mut ChaserLoads,
    s: &WorldState,
    cmd: &Command,
    kc: &mut Deriv,
    kt: &mut Deriv,
    ka: &mut Accumulators,
    pre: Option<ContactSample>,
) -> Result<ContactSample, StepError> {
    // `pre`: the contact of `s` with its kinematics already in `dc`/`dt` (see `observe`).
    let cs = match pre {
        Some(cs) => cs,
        None => contact_at(model, dc, dt, s),
    };
    let f = cs.force_on_tip_w;
    let c = cs.prox.point_w;
    // On the tip: force f at c, i.e. moment (c - p_h) × f about the tip point.
    let m_h = (c - dc.tip_pos_w).cross(&f);
    // The actuators saturate: the plant applies at most each joint's effort limit.
    for (j, t) in lc.tau.iter_mut().enumerate() {
        let e = model.chaser.joints[j].limits.effort;
        *t = cmd.tau[j].clamp(-e, e);
    }
    lc.f_h_w = Vector6::new(f.x, f.y, f.z, m_h.x, m_h.y, m_h.z);
    // On the base: thrusters (external) and the wheels' reaction (internal), at the base CoM.
    let f0 = cmd.base_force_w;
    let n_wheel = s.chaser.quat_b_w * cmd.wheel_torque_b;
    let n0 = cmd.base_torque_w + n_wheel;
    lc.f_b_w = Vector6::new(f0.x, f0.y, f0.z, n0.x, n0.y, n0.z);
    // On the target: -f at c.
    let m_t = (c - s.target.r_b_w).cross(&(-f));
    lt.f_b_w = Vector6::new(-f.x, -f.y, -f.z, m_t.x, m_t.y, m_t.z);
    forward::forward_dynamics_from_kinematics(&model.chaser, dc, &s.chaser, lc)
        .map_err(|pivot| StepError::Singular { t: s.t, pivot })?;
    forward::forward_dynamics_from_kinematics(&model.target.body, dt, &s.target, lt)
        .map_err(|pivot| StepError::Singular { t: s.t, pivot })?;
    kc.set(&s.chaser, &dc.udot);
    kt.set(&s.target, &dt.udot);
    let ch = &s.chaser;
    *ka = Accumulators {
        w_act: lc.tau.dot(&ch.qd),
        w_base: f0.dot(&ch.v_b_w) + n0.dot(&ch.omega_b_w),
        ext_impulse_w: f0,
        ext_ang_impulse_w: ch.r_b_w.cross(&f0) + cmd.base_torque_w,
        wheel_momentum_w: -n_wheel,
        w_contact: f.dot(&cs.v_rel_w),
        impulse: cs.lambda,
        lin_impulse_t_w: -f,
        ang_impulse_t_w: m_t,
    };
    Ok(cs)
}

fn advance_world(
    base: &WorldState,
    kc: &Deriv,
    kt: &Deriv,
    ka: &Accumulators,
    h: f64,
    dst: &mut WorldState,
) {
    advance(&base.chaser, kc, h, &mut dst.chaser);
    advance(&base.target, kt, h, &mut dst.target);
    dst.acc = base.acc;
    dst.acc.axpy(h, ka);
    dst.t = base.t + h;
}

/// One RK4 step of length `dt` with the command `cmd` held (zero-order hold); the contact
/// force is re-evaluated at every stage. On error the state is left as it was.
pub fn step(
    model: &WorldModel,
    data: &mut WorldData,
    state: &mut WorldState,
    cmd: &Command,
    dt: f64,
) -> Result<(), StepError> {
    step_inner(model, data, state, cmd, dt, None)
}

/// [`step`] for the state that [`observe`] has just seen, unchanged since: the first RK4
/// stage reuses the observation's kinematics (left in `data` by `observe`) and its contact
/// `seen` instead of recomputing them (bit-identical results, one kinematics pass fewer per
/// step). Only [`super::Simulation`], which keeps that pairing, calls it.
pub(crate) fn step_observed(
    model: &WorldModel,
    data: &mut WorldData,
    state: &mut WorldState,
    cmd: &Command,
    dt: f64,
    seen: &ContactSample,
) -> Result<(), StepError> {
    step_inner(model, data, state, cmd, dt, Some(*seen))
}

fn step_inner(
    model: &WorldModel,
    data: &mut WorldData,
    state: &mut WorldState,
    cmd: &Command,
    dt: f64,
    pre: Option<ContactSample>,
) -> Result<(), StepError> {
    let WorldData {
        chaser: dc,
        target: dtg,
        chaser_loads: lc,
        target_loads: lt,
        kc,
        kt,
        ka,
        stage,
        ..
    } = data;
    let [c1, c2, c3, c4] = kc;
    let [t1, t2, t3, t4] = kt;
    let [a1, a2, a3, a4] = ka;
    derivative(model, dc, dtg, lc, lt, state, cmd, c1, t1, a1, pre)?;
    advance_world(state, c1, t1, a1, 0.5 * dt, stage);
    derivative(model, dc, dtg, lc, lt, stage, cmd, c2, t2, a2, None)?;
    advance_world(state, c2, t2, a2, 0.5 * dt, stage);
    derivative(model, dc, dtg, lc, lt, stage, cmd, c3, t3, a3, None)?;
    advance_world(state, c3, t3, a3, dt, stage);
    derivative(model, dc, dtg, lc, lt, stage, cmd, c4, t4, a4, None)?;
    c1.combine(c2, c3, c4);
    t1.combine(t2, t3, t4);
    a1.axpy(2.0, a2);
    a1.axpy(2.0, a3);
    a1.axpy(1.0, a4);
    advance_world(state, c1, t1, a1, dt / 6.0, stage);
    stage.t = state.t + dt;
    let finite = |s: &ChaserState| {
        s.r_b_w
            .iter()
            .chain(s.v_b_w.iter())
            .chain(s.omega_b_w.iter())
            .chain(s.q.iter())
            .chain(s.qd.iter())
            .all(|x| x.is_finite())
            && s.quat_b_w.coords.iter().all(|x| x.is_finite())
    };
    if !finite(&stage.chaser) {
        return Err(StepError::NonFinite {
            t: stage.t,
            what: "chaser",
        });
    }
    if !finite(&stage.target) {
        return Err(StepError::NonFinite {
            t: stage.t,
            what: "target",
        });
    }
    std::mem::swap(state, stage);
    Ok(())
}

/// Everything logged about a state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Contact at this state.
    pub contact: ContactSample,
    /// Tip point, inertial, m.
    pub tip_pos_w: Vector3<f64>,
    /// Tip frame -> inertial.
    pub tip_rot_w: nalgebra::Matrix3<f64>,
    /// Total linear momentum, N s.
    pub p_w: Vector3<f64>,
    /// Total angular momentum about the inertial origin, N m s.
    pub l_w: Vector3<f64>,
    /// Total kinetic energy, J.
    pub kinetic_energy: f64,
    /// Target rotational kinetic energy, J.
    pub target_rot_energy: f64,
    /// Momentum in play (Σ over every body of |m v|), N s: the scale of `p_w`'s round-off.
    pub p_content: f64,
    /// Angular momentum in play (Σ over every body of |I ω| + |c × m v|), N m s.
    pub l_content: f64,
}

/// Observes a state: contact, tip pose, totals of momentum and energy. Leaves the kinematics
/// and velocities of `s` in `data.chaser` / `data.target`.
pub fn observe(model: &WorldModel, data: &mut WorldData, s: &WorldState) -> Observation {
    let cs = contact_at(model, &mut data.chaser, &mut data.target, s);
    data.contact = cs;
    let a = momentum::momentum_energy(&model.chaser, &data.chaser);
    let b = momentum::momentum_energy(&model.target.body, &data.target);
    let w = s.target.omega_b_w;
    Observation {
        contact: cs,
        tip_pos_w: data.chaser.tip_pos_w,
        tip_rot_w: data.chaser.tip_rot_w,
        p_w: a.p_w + b.p_w,
        l_w: a.l_origin_w + b.l_origin_w,
        kinetic_energy: a.kinetic_energy + b.kinetic_energy,
        target_rot_energy: 0.5 * w.dot(&(data.target.inertia_w[0] * w)),
        p_content: a.p_content + b.p_content,
        l_content: a.l_content + b.l_content,
    }
}
