//! Contact between the end tip (a sphere of radius r ≥ 0 around the tip point) and the target's
//! convex surface: detection ([`detect`], method.md 3.1) and push-only force laws ([`ContactLaw`],
//! 3.2). Owns no state; the world calls it per RK4 stage.
//!
//! The force acts at one point c on both bodies (+f on the tip, -f on the target), so the pair
//! has no moment about any point and total angular momentum is conserved exactly.

use crate::target::Geometry;
use nalgebra::{Matrix3, Vector3};

/// Result of a proximity query, inertial frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Proximity {
    /// Penetration δ, m (> 0 in contact); the signed gap is -δ.
    pub depth: f64,
    /// Outward target normal at the closest feature, inertial.
    pub normal_w: Vector3<f64>,
    /// Contact point on the tip sphere's surface (p_h - r n), inertial.
    pub point_w: Vector3<f64>,
}

/// Tip sphere (centre `p_h_w`, radius `r`) against the target at `r_t_w` with rotation `a_t`.
/// Outside a polytope this uses the largest face distance, exact in face regions and a lower
/// bound of the distance near edges (which matters only for the logged gap, never for contact).
pub fn detect(
    geometry: &Geometry,
    r_t_w: &Vector3<f64>,
    a_t: &Matrix3<f64>,
    p_h_w: &Vector3<f64>,
    r: f64,
) -> Proximity {
    let rho = a_t.transpose() * (p_h_w - r_t_w);
    let (depth, n_t) = match geometry {
        Geometry::Box { half } => {
            let s = Vector3::new(
                rho.x.clamp(-half.x, half.x),
                rho.y.clamp(-half.y, half.y),
                rho.z.clamp(-half.z, half.z),
            );
            let d = rho - s;
            let dist = d.norm();
            if dist > 0.0 {
                (r - dist, d / dist)
            } else {
                let mut k = 0;
                let mut best = f64::INFINITY;
                for i in 0..3 {
                    let m = half[i] - rho[i].abs();
                    if m < best {
                        best = m;
                        k = i;
                    }
                }
                let mut n = Vector3::zeros();
                n[k] = if rho[k] >= 0.0 { 1.0 } else { -1.0 };
                (r + best, n)
            }
        }
        Geometry::Polytope { faces } => {
            let (mut best, mut n) = (f64::NEG_INFINITY, Vector3::x());
            for (nf, df) in faces {
                let s = nf.dot(&rho) - df;
                if s > best {
                    best = s;
                    n = *nf;
                }
            }
            (r - best, n)
        }
    };
    let normal_w = a_t * n_t;
    Proximity {
        depth,
        normal_w,
        point_w: p_h_w - normal_w * r,
    }
}

/// Normal force law; λ ≥ 0 always (push only, never pull).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactLaw {
    /// `λ = max(0, k δ + c δ̇)` for δ > 0.
    KelvinVoigt {
        /// Stiffness k, N/m.
        stiffness: f64,
        /// Damping c, N s/m.
        damping: f64,
    },
    /// `λ = max(0, k δ^p (1 + 1.5 c_h δ̇))` for δ > 0.
    HuntCrossley {
        /// Stiffness k, N/m^p.
        stiffness: f64,
        /// Hunt–Crossley damping c_h, s/m.
        damping: f64,
        /// Exponent p (1 or 1.5).
        exponent: f64,
    },
}

impl ContactLaw {
    /// Normal force for penetration `depth` (m) and penetration rate `rate` (m/s).
    #[inline]
    pub fn normal_force(&self, depth: f64, rate: f64) -> f64 {
        if depth <= 0.0 {
            return 0.0;
        }
        let l = match *self {
            ContactLaw::KelvinVoigt { stiffness, damping } => stiffness * depth + damping * rate,
            ContactLaw::HuntCrossley {
                stiffness,
                damping,
                exponent,
            } => stiffness * depth.powf(exponent) * (1.0 + 1.5 * damping * rate),
        };
        l.max(0.0)
    }
}

/// Kelvin–Voigt damping that gives restitution `e` *without* the no-pull clamp for effective
/// mass `m_eff` and stiffness `k` (method.md 3.3): `ζ = -ln e / √(π² + ln² e)`, `c = 2ζ√(k m*)`.
/// With the clamp the realised restitution is higher (see the table in method.md 3.3).
pub fn damping_for_restitution(e: f64, k: f64, m_eff: f64) -> f64 {
    2.0 * zeta_for_restitution(e) * (k * m_eff).sqrt()
}

/// Damping ratio of an unclamped linear impact with restitution `e`: `-ln e / √(π² + ln² e)`
/// (method.md 3.3).
pub fn zeta_for_restitution(e: f64) -> f64 {
    let l = e.ln();
    -l / (std::f64::consts::PI.powi(2) + l * l).sqrt()
}

/// Regularised Coulomb friction `f_T = -μ λ v_T / max(|v_T|, v_ε)` (method.md 3.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Friction {
    /// Coefficient μ ≥ 0; zero switches friction off exactly.
    pub mu: f64,
    /// Slip velocity scale v_ε, m/s.
    pub slip_velocity: f64,
}

impl Friction {
    /// Tangential force on the tip for normal force `lambda` and tip-minus-target relative
    /// velocity `v_rel` at the contact point with normal `n`. Exactly zero when μ = 0.
    #[inline]
    pub fn force(&self, lambda: f64, v_rel: &Vector3<f64>, n: &Vector3<f64>) -> Vector3<f64> {
        if self.mu <= 0.0 || lambda <= 0.0 {
            return Vector3::zeros();
        }
        let v_t = v_rel - n * n.dot(v_rel);
        -v_t * (self.mu * lambda / v_t.norm().max(self.slip_velocity))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_face_edge_and_inside() {
        let g = Geometry::Box {
            half: Vector3::new(0.5, 0.4, 0.3),
        };
        let (r, a) = (Vector3::zeros(), Matrix3::identity());
        let p = detect(&g, &r, &a, &Vector3::new(-0.52, 0.1, 0.0), 0.0);
        assert!(
            (p.depth + 0.02).abs() < 1e-15
                && (p.normal_w - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-15
        );
        let p = detect(&g, &r, &a, &Vector3::new(-0.49, 0.1, 0.0), 0.0);
        assert!((p.depth - 0.01).abs() < 1e-15 && p.normal_w.x < -0.99);
        let p = detect(&g, &r, &a, &Vector3::new(0.6, 0.5, 0.0), 0.2);
        assert!((p.depth - (0.2 - 0.02f64.sqrt())).abs() < 1e-15);
        assert!((p.normal_w - Vector3::new(1.0, 1.0, 0.0).normalize()).norm() < 1e-15);
        assert!((p.point_w - (Vector3::new(0.6, 0.5, 0.0) - p.normal_w * 0.2)).norm() < 1e-15);
    }

    #[test]
    fn polytope_matches_box() {
        let b = Geometry::Box {
            half: Vector3::new(0.5, 0.4, 0.3),
        };
        let faces = vec![
            (Vector3::x(), 0.5),
            (-Vector3::x(), 0.5),
            (Vector3::y(), 0.4),
            (-Vector3::y(), 0.4),
            (Vector3::z(), 0.3),
            (-Vector3::z(), 0.3),
        ];
        let p = Geometry::Polytope { faces };
        let a = nalgebra::Rotation3::from_euler_angles(0.1, 0.2, 0.3).into_inner();
        let r = Vector3::new(1.0, 2.0, 3.0);
        for q in [
            Vector3::new(-0.45, 0.1, 0.05),
            Vector3::new(-0.55, 0.1, 0.05),
        ] {
            let pw = r + a * q;
            let (x, y) = (detect(&b, &r, &a, &pw, 0.01), detect(&p, &r, &a, &pw, 0.01));
            assert!((x.depth - y.depth).abs() < 1e-14 && (x.normal_w - y.normal_w).norm() < 1e-14);
        }
    }

    #[test]
    fn laws_never_pull_and_vanish_outside() {
        let kv = ContactLaw::KelvinVoigt {
            stiffness: 1e4,
            damping: 20.0,
        };
        let hc = ContactLaw::HuntCrossley {
            stiffness: 1e4,
            damping: 0.5,
            exponent: 1.5,
        };
        for law in [kv, hc] {
            assert_eq!(law.normal_force(-0.01, 5.0).to_bits(), 0.0f64.to_bits());
            assert_eq!(law.normal_force(1e-3, -1e3).to_bits(), 0.0f64.to_bits());
            assert!(law.normal_force(1e-3, 0.0) > 0.0);
        }
    }

    #[test]
    fn restitution_formula_inverts() {
        let c = damping_for_restitution(0.163, 1e4, 2.0);
        let zeta = c / (2.0 * (1e4f64 * 2.0).sqrt());
        assert!((zeta - 0.5).abs() < 2e-3);
    }

    #[test]
    fn friction_opposes_slip_and_is_zero_for_mu_zero() {
        let n = Vector3::x();
        let v = Vector3::new(0.3, 0.2, 0.0);
        let f = Friction {
            mu: 0.3,
            slip_velocity: 1e-3,
        }
        .force(10.0, &v, &n);
        assert!(f.dot(&v) < 0.0 && f.x.abs() < 1e-15 && (f.norm() - 3.0).abs() < 1e-12);
        assert_eq!(
            Friction {
                mu: 0.0,
                slip_velocity: 1e-3
            }
            .force(10.0, &v, &n),
            Vector3::zeros()
        );
    }
}
