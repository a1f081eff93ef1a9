//! Forward dynamics of eq. 1: base CoM acceleration, base angular acceleration and joint
//! accelerations for given joint torques, tip wrench and base wrench. Writes `data.udot`.
//!
//! Solved by blocks rather than one (6+n) Cholesky: eliminate the base with the closed-form
//! `H_b⁻¹` ([`super::generalized::hb_solve`]), factor the n x n Schur complement `H*`, then
//! back-substitute. H* is the generalized inertia of eq. 7, so the controller's quantity and
//! the simulator's solve are one computation.

use super::{crba, generalized, jacobian, kinematics, rnea};
use crate::data::ChaserData;
use crate::linalg::{cholesky_in_place, cholesky_solve_in_place};
use crate::model::ChaserModel;
use crate::state::{ChaserLoads, ChaserState};
use nalgebra::Vector6;

/// Runs every pass for a state: kinematics, velocities, H, c, tip Jacobian.
pub fn evaluate(model: &ChaserModel, data: &mut ChaserData, state: &ChaserState) {
    kinematics::forward_kinematics(model, data, state);
    kinematics::velocities(model, data, state);
    crba::crba(model, data);
    rnea::bias(model, data, state);
    jacobian::tip_jacobian(model, data);
}

/// Solves `H u̇ = [F_b; τ] - c + J_tipᵀ F_h` for `data.udot`, with H, c and J_tip already in the
/// data (see [`evaluate`]). Also leaves `hb_inv_hbm` and `h_star` filled. Returns the index of
/// a non-positive pivot if H* is not positive definite (a degenerate model).
pub fn solve_accelerations(
    model: &ChaserModel,
    data: &mut ChaserData,
    loads: &ChaserLoads,
) -> Result<(), usize> {
    let n = model.n();
    let nv = 6 + n;
    for i in 0..nv {
        let mut q = -data.bias[i];
        if i < 6 {
            q += loads.f_b_w[i];
        } else {
            q += loads.tau[i - 6];
        }
        for r in 0..6 {
            q += data.j_tip[(r, i)] * loads.f_h_w[r];
        }
        data.rhs[i] = q;
    }
    generalized::hb_inv_hbm(model, data);
    generalized::h_star(model, data);
    // (H_m - H_bmᵀ H_b⁻¹ H_bm) q̈ = r_m - H_bmᵀ H_b⁻¹ r_b.
    let r_b = data.rhs.fixed_rows::<6>(0).into_owned();
    let hb_inv_rb = generalized::hb_solve(data, &r_b);
    for j in 0..n {
        let mut s = data.rhs[6 + j];
        for r in 0..6 {
            s -= data.h[(r, 6 + j)] * hb_inv_rb[r];
        }
        data.udot[6 + j] = s;
        for i in 0..=j {
            data.schur[(j, i)] = data.h_star[(j, i)];
        }
    }
    cholesky_in_place(&mut data.schur, n)?;
    cholesky_solve_in_place(&data.schur, n, &mut data.udot.as_mut_slice()[6..]);
    // x_b-dot = H_b⁻¹ r_b - (H_b⁻¹ H_bm) q̈.
    let mut xb: Vector6<f64> = hb_inv_rb;
    for j in 0..n {
        let qdd = data.udot[6 + j];
        for r in 0..6 {
            xb[r] -= data.hb_inv_hbm[(r, j)] * qdd;
        }
    }
    data.udot.as_mut_slice()[0..6].copy_from_slice(xb.as_slice());
    Ok(())
}

/// Full forward dynamics from a state: [`evaluate`] then [`solve_accelerations`].
pub fn forward_dynamics(
    model: &ChaserModel,
    data: &mut ChaserData,
    state: &ChaserState,
    loads: &ChaserLoads,
) -> Result<(), usize> {
    evaluate(model, data, state);
    solve_accelerations(model, data, loads)
}
