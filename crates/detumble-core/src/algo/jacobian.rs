//! The end-tip Jacobians J_b (6 x 6) and J_m (6 x n) of eq. 1, tip twist `[v_h; ω_h] = J u`
//! (SpaceDyn `calc_gj`/`calc_je`). Needs poses; writes `data.j_tip` = [J_b J_m].

use crate::data::ChaserData;
use crate::model::{ChaserModel, JointKind};

/// Fills `data.j_tip`; zero if the model has no tip.
pub fn tip_jacobian(model: &ChaserModel, data: &mut ChaserData) {
    data.j_tip.fill(0.0);
    let Some(tip) = &model.tip else { return };
    let ph = data.tip_pos_w;
    let d = ph - data.com_w[0];
    // J_b = [[E, -[d×]], [0, E]]: base CoM velocity plus ω0 × (r_h - r_b).
    for i in 0..3 {
        data.j_tip[(i, i)] = 1.0;
        data.j_tip[(i + 3, i + 3)] = 1.0;
    }
    data.j_tip[(0, 4)] = d.z;
    data.j_tip[(0, 5)] = -d.y;
    data.j_tip[(1, 3)] = -d.z;
    data.j_tip[(1, 5)] = d.x;
    data.j_tip[(2, 3)] = d.y;
    data.j_tip[(2, 4)] = -d.x;
    // Only joints between the base and the tip body move the tip.
    for j in 0..tip.body {
        let e = data.axis_w[j];
        let col = 6 + j;
        match model.joints[j].kind {
            JointKind::Revolute => {
                let v = e.cross(&(ph - data.origin_w[j + 1]));
                for i in 0..3 {
                    data.j_tip[(i, col)] = v[i];
                    data.j_tip[(i + 3, col)] = e[i];
                }
            }
            JointKind::Prismatic => {
                for i in 0..3 {
                    data.j_tip[(i, col)] = e[i];
                }
            }
        }
    }
}

/// The velocity-product part of the tip acceleration, `J̇ u` = `[a_h; α_h]` with `u̇ = 0`
/// (classical acceleration of the tip point and angular acceleration, inertial). Reads the
/// accelerations [`super::rnea::bias`] leaves in its scratch, so call it right after `bias`.
pub fn tip_bias_acceleration(model: &ChaserModel, data: &ChaserData) -> nalgebra::Vector6<f64> {
    let Some(tip) = &model.tip else {
        return nalgebra::Vector6::zeros();
    };
    let k = tip.body;
    let w = data.omega_w[k];
    let al = data.acc_ang[k];
    let d = data.tip_pos_w - data.origin_w[k];
    let a = data.acc_origin[k] + al.cross(&d) + w.cross(&w.cross(&d));
    nalgebra::Vector6::new(a.x, a.y, a.z, al.x, al.y, al.z)
}
