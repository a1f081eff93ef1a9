//! The reduced mass of a tip impact along the contact normal (method.md 3.4), the mass the
//! restitution-to-damping conversion of a contact law needs (method.md 3.3): the free target at
//! the contact point, `1/m + (r × n)ᵀ I⁻¹ (r × n)`, in series with the limp chaser's tip,
//! `n · (J H⁻¹ Jᵀ) n`, at the given states (velocities ignored).
//!
//! Owns one evaluation on its own workspace; no state.

use crate::algo::forward;
use crate::contact::detect;
use crate::data::ChaserData;
use crate::model::ChaserModel;
use crate::state::{ChaserLoads, ChaserState};
use crate::target::TargetModel;
use nalgebra::{Matrix3, Vector3, Vector6};

/// Reduced mass, kg, of the chaser `chaser` at `cs` and the target at `ts` along the normal of
/// the target's surface feature closest to the tip (a sphere of radius `tip_radius`).
pub fn reduced_mass_along_normal(
    chaser: &ChaserModel,
    cs: &ChaserState,
    target: &TargetModel,
    ts: &ChaserState,
    tip_radius: f64,
) -> f64 {
    let mut d = ChaserData::new(chaser);
    let mut rest = cs.clone();
    rest.v_b_w = Vector3::zeros();
    rest.omega_b_w = Vector3::zeros();
    rest.qd.fill(0.0);
    forward::evaluate(chaser, &mut d, &rest);
    let a_t = *ts.quat_b_w.to_rotation_matrix().matrix();
    let prox = detect(&target.geometry, &ts.r_b_w, &a_t, &d.tip_pos_w, tip_radius);
    let n = prox.normal_w;
    let mut loads = ChaserLoads::zeros(chaser);
    loads.f_h_w = Vector6::new(n.x, n.y, n.z, 0.0, 0.0, 0.0);
    // The tip's acceleration under a unit force along n, at rest: n · (J H⁻¹ Jᵀ) n.
    let tip_inv = match forward::solve_accelerations(chaser, &mut d, &loads) {
        Ok(()) => {
            let acc = &d.j_tip * &d.udot;
            Vector3::new(acc[0], acc[1], acc[2]).dot(&n)
        }
        Err(_) => 0.0,
    };
    let i_w = a_t * target.body.base.inertia * a_t.transpose();
    let rn = (prox.point_w - ts.r_b_w).cross(&n);
    let target_inv = 1.0 / target.body.base.mass
        + rn.dot(&(i_w.try_inverse().unwrap_or_else(Matrix3::zeros) * rn));
    1.0 / (tip_inv + target_inv)
}
