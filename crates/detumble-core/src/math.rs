//! Small 3D helpers: skew matrices, URDF roll-pitch-yaw, quaternions.
//!
//! Owns only pure functions on nalgebra fixed-size types; knows nothing of models or states.
//! Quaternions are Hamilton, scalar first in files (`w, x, y, z`), and map body vectors into the
//! inertial frame: `v_w = R(q) v_b`.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// The skew-symmetric matrix `[a×]` with `[a×] b = a × b`.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Rotation of URDF's `rpy` (fixed axes: roll about x, then pitch about y, then yaw about z,
/// all about the parent's axes): `R = Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rpy_to_matrix(rpy: [f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// Unit quaternion from `[w, x, y, z]`, or `None` unless the norm is within `tol` of one.
pub fn quat_from_wxyz(wxyz: [f64; 4], tol: f64) -> Option<UnitQuaternion<f64>> {
    let q = Quaternion::new(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
    let n = q.norm();
    if !n.is_finite() || (n - 1.0).abs() > tol {
        return None;
    }
    Some(UnitQuaternion::from_quaternion(q))
}

/// `[w, x, y, z]` of a unit quaternion.
pub fn quat_to_wxyz(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// Quaternion rate `q̇ = ½ [0, ω_w] ⊗ q` for an angular velocity in the inertial frame.
pub fn quat_rate_world(q: &Quaternion<f64>, omega_w: &Vector3<f64>) -> Quaternion<f64> {
    Quaternion::from_parts(0.0, *omega_w) * q * 0.5
}

/// `log(R)^∨`: the rotation vector (axis times angle, |angle| ≤ π) of a rotation matrix. Goes
/// through a quaternion (Shepperd's method), which stays finite where `acos` of the trace would
/// not (a trace a rounding error above 3).
pub fn rotation_log(r: &Matrix3<f64>) -> Vector3<f64> {
    let q = UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(*r));
    q.scaled_axis()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn rotation_log_inverts_exp_and_is_finite_at_identity() {
        let v = Vector3::new(0.3, -0.2, 1.1);
        let r = *UnitQuaternion::from_scaled_axis(v)
            .to_rotation_matrix()
            .matrix();
        assert_relative_eq!(rotation_log(&r), v, epsilon = 1e-14);
        let near = Matrix3::identity() * (1.0 + 1e-16);
        assert!(rotation_log(&near).iter().all(|x| x.is_finite()));
    }

    #[test]
    fn skew_is_cross_product() {
        let a = Vector3::new(0.3, -1.2, 2.0);
        let b = Vector3::new(-0.7, 0.4, 1.1);
        assert_relative_eq!(skew(&a) * b, a.cross(&b), epsilon = 1e-15);
    }

    #[test]
    fn rpy_matches_composition_of_fixed_axis_rotations() {
        let rpy = [0.3, -0.5, 1.1];
        let r = rpy_to_matrix(rpy);
        let expect = UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        assert_relative_eq!(r, *expect.to_rotation_matrix().matrix(), epsilon = 1e-14);
        assert_relative_eq!(r * r.transpose(), Matrix3::identity(), epsilon = 1e-14);
    }

    #[test]
    fn quaternion_roundtrip_and_rejects_non_unit() {
        let q = quat_from_wxyz([0.5, 0.5, 0.5, 0.5], 1e-9).unwrap();
        assert_relative_eq!(
            nalgebra::Vector4::from(quat_to_wxyz(&q)),
            nalgebra::Vector4::repeat(0.5),
            epsilon = 1e-15
        );
        assert!(quat_from_wxyz([1.0, 0.1, 0.0, 0.0], 1e-6).is_none());
        assert!(quat_from_wxyz([f64::NAN, 0.0, 0.0, 0.0], 1e-6).is_none());
    }

    #[test]
    fn quaternion_rate_matches_finite_difference() {
        let q = UnitQuaternion::from_euler_angles(0.2, 0.4, -0.3);
        let w = Vector3::new(0.3, -0.2, 0.9);
        let h = 1e-6;
        let q2 = UnitQuaternion::from_scaled_axis(w * h) * q;
        let fd = (q2.into_inner() - q.into_inner()) / h;
        let rate = quat_rate_world(q.quaternion(), &w);
        assert_relative_eq!(fd, rate, epsilon = 1e-6);
    }
}
