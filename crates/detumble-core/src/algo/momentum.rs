//! Total linear momentum, angular momentum about the system CoM (and about the inertial origin)
//! and kinetic energy, summed body by body from the velocities pass, independently of H.

use crate::data::ChaserData;
use crate::model::ChaserModel;
use nalgebra::Vector3;

/// Momentum and energy of a chaser.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentumEnergy {
    /// Total linear momentum, inertial, N s.
    pub p_w: Vector3<f64>,
    /// Total angular momentum about the system CoM, inertial, N m s.
    pub l_com_w: Vector3<f64>,
    /// Total angular momentum about the inertial origin, N m s.
    pub l_origin_w: Vector3<f64>,
    /// System centre of mass, inertial, m.
    pub com_w: Vector3<f64>,
    /// Kinetic energy, J.
    pub kinetic_energy: f64,
    /// Σ_k m_k |v_k|: the momentum in play, the scale of round-off in `p_w`, N s.
    pub p_content: f64,
    /// Σ_k (|I_k ω_k| + m_k |c_k × v_k|): the same for `l_origin_w`, N m s.
    pub l_content: f64,
}

/// Sums momentum and energy. Needs poses and velocities of the current state.
pub fn momentum_energy(model: &ChaserModel, data: &ChaserData) -> MomentumEnergy {
    let mut p = Vector3::zeros();
    let mut l_o = Vector3::zeros();
    let mut first = Vector3::zeros();
    let mut t = 0.0;
    let (mut p_content, mut l_content) = (0.0, 0.0);
    for k in 0..=model.n() {
        let m = model.body(k).mass;
        let c = data.com_w[k];
        let v = data.v_com_w[k];
        let w = data.omega_w[k];
        let iw = data.inertia_w[k] * w;
        p += m * v;
        l_o += iw + m * c.cross(&v);
        first += m * c;
        t += 0.5 * (m * v.norm_squared() + w.dot(&iw));
        p_content += m * v.norm();
        l_content += iw.norm() + m * c.cross(&v).norm();
    }
    let com = first / model.total_mass;
    MomentumEnergy {
        p_w: p,
        l_com_w: l_o - com.cross(&p),
        l_origin_w: l_o,
        com_w: com,
        kinetic_energy: t,
        p_content,
        l_content,
    }
}
