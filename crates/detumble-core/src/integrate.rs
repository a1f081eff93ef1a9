//! Classical fixed-step RK4 for a free-floating chaser under held loads, with the base
//! quaternion renormalised after every stage and at the end of the step.
//!
//! Owns only the stage bookkeeping ([`ChaserRk4`] holds every stage buffer, so a step allocates
//! nothing). The loads are held constant across the four stages (zero-order hold); callers that
//! need state-dependent forces (contact) integrate the coupled world instead.

use crate::algo::forward;
use crate::data::ChaserData;
use crate::math::quat_rate_world;
use crate::model::ChaserModel;
use crate::state::{ChaserLoads, ChaserState};
use nalgebra::{DVector, Quaternion, UnitQuaternion, Vector3};

/// Time derivative of a chaser state.
#[derive(Debug, Clone)]
pub(crate) struct Deriv {
    pub(crate) r: Vector3<f64>,
    pub(crate) quat: Quaternion<f64>,
    pub(crate) q: DVector<f64>,
    pub(crate) udot: DVector<f64>,
}

impl Deriv {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            r: Vector3::zeros(),
            quat: Quaternion::identity(),
            q: DVector::zeros(n),
            udot: DVector::zeros(6 + n),
        }
    }

    /// Position part from the state, acceleration part from `udot`.
    pub(crate) fn set(&mut self, s: &ChaserState, udot: &DVector<f64>) {
        self.r = s.v_b_w;
        self.quat = quat_rate_world(s.quat_b_w.quaternion(), &s.omega_b_w);
        self.q.copy_from(&s.qd);
        self.udot.copy_from(udot);
    }

    /// `self = self + 2 (k2 + k3) + k4`: the RK4 weights (times 6).
    pub(crate) fn combine(&mut self, k2: &Deriv, k3: &Deriv, k4: &Deriv) {
        self.r += (k2.r + k3.r) * 2.0 + k4.r;
        self.quat = self.quat + (k2.quat + k3.quat) * 2.0 + k4.quat;
        for i in 0..self.q.len() {
            self.q[i] += 2.0 * (k2.q[i] + k3.q[i]) + k4.q[i];
        }
        for i in 0..self.udot.len() {
            self.udot[i] += 2.0 * (k2.udot[i] + k3.udot[i]) + k4.udot[i];
        }
    }
}

/// Stage buffers of one RK4 step, sized once from the model.
#[derive(Debug, Clone)]
pub struct ChaserRk4 {
    k: [Deriv; 4],
    stage: ChaserState,
}

impl ChaserRk4 {
    /// Allocates the stage buffers.
    pub fn new(model: &ChaserModel) -> Self {
        let d = Deriv::new(model.n());
        Self {
            k: [d.clone(), d.clone(), d.clone(), d],
            stage: ChaserState::zeros(model),
        }
    }
}

fn derivative(
    model: &ChaserModel,
    data: &mut ChaserData,
    s: &ChaserState,
    loads: &ChaserLoads,
    out: &mut Deriv,
) -> Result<(), usize> {
    forward::forward_dynamics(model, data, s, loads)?;
    out.set(s, &data.udot);
    Ok(())
}

/// `dst = base + h * k`, renormalising the quaternion.
pub(crate) fn advance(base: &ChaserState, k: &Deriv, h: f64, dst: &mut ChaserState) {
    dst.r_b_w = base.r_b_w + k.r * h;
    dst.quat_b_w = UnitQuaternion::new_normalize(base.quat_b_w.into_inner() + k.quat * h);
    for i in 0..base.q.len() {
        dst.q[i] = base.q[i] + k.q[i] * h;
        dst.qd[i] = base.qd[i] + k.udot[6 + i] * h;
    }
    for i in 0..3 {
        dst.v_b_w[i] = base.v_b_w[i] + k.udot[i] * h;
        dst.omega_b_w[i] = base.omega_b_w[i] + k.udot[3 + i] * h;
    }
}

/// One RK4 step of length `dt` with `loads` held. Errors with the pivot index if H* stops being
/// positive definite (a degenerate model); the state is then left unchanged.
pub fn rk4_step(
    model: &ChaserModel,
    data: &mut ChaserData,
    ws: &mut ChaserRk4,
    state: &mut ChaserState,
    loads: &ChaserLoads,
    dt: f64,
) -> Result<(), usize> {
    let [k1, k2, k3, k4] = &mut ws.k;
    let stage = &mut ws.stage;
    derivative(model, data, state, loads, k1)?;
    advance(state, k1, 0.5 * dt, stage);
    derivative(model, data, stage, loads, k2)?;
    advance(state, k2, 0.5 * dt, stage);
    derivative(model, data, stage, loads, k3)?;
    advance(state, k3, dt, stage);
    derivative(model, data, stage, loads, k4)?;
    let w = dt / 6.0;
    k1.combine(k2, k3, k4);
    advance(state, k1, w, stage);
    std::mem::swap(state, stage);
    Ok(())
}
