//! Can a fixed RK4 step integrate the contact? The contact modes of the tip against the target
//! (method.md 3.3: the normal spring-damper on the reduced mass, and the regularised friction's
//! tangential damping μλ/v_slip), their eigenvalues λ, and RK4's amplification
//! `R(z) = 1 + z + z²/2 + z³/6 + z⁴/24` at `z = λ dt`: the step is stable only where |R| ≤ 1
//! (on the imaginary axis up to |z| ≈ 2.83, on the real axis up to ≈ 2.79) and accurate only
//! for |z| well below that.
//!
//! Owns the linearised modes and the check; no state. The controller's loops are sampled, not
//! integrated, so they are not part of this check.

use crate::contact::{ContactLaw, Friction};
use nalgebra::Complex;

/// Above this |λ dt| the step is stable but coarse: fewer than about 12 steps per radian of
/// the fastest contact mode, so its phase and damping are off by more than ~0.1 %.
pub const ACCURACY_LIMIT: f64 = 0.5;

/// RK4's amplification factor |R(z)| for one step of `y' = λ y` with `z = λ dt`.
pub fn rk4_gain(z: Complex<f64>) -> f64 {
    let z2 = z * z;
    let r = Complex::new(1.0, 0.0) + z + z2 * 0.5 + z2 * z / 6.0 + z2 * z2 / 24.0;
    r.norm()
}

/// The contact's modes linearised at a reference push.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactModes {
    /// Eigenvalues of the normal spring-damper on the reduced mass, 1/s.
    pub normal: [Complex<f64>; 2],
    /// Undamped natural frequency of the normal mode, rad/s.
    pub omega_n: f64,
    /// Its damping ratio.
    pub zeta: f64,
    /// Eigenvalue of the regularised friction's tangential damping, 1/s (0 without friction).
    pub friction: f64,
}

/// The modes of `law` and `friction` on the reduced mass `m_star` (kg) at a push of `lambda_ref`
/// newtons (Hunt–Crossley is linearised at the depth of that push; friction's damping is
/// μ λ_ref / v_slip).
pub fn contact_modes(
    law: &ContactLaw,
    friction: &Friction,
    m_star: f64,
    lambda_ref: f64,
) -> ContactModes {
    let (k, c) = match *law {
        ContactLaw::KelvinVoigt { stiffness, damping } => (stiffness, damping),
        ContactLaw::HuntCrossley {
            stiffness,
            damping,
            exponent,
        } => {
            let depth = (lambda_ref / stiffness).powf(1.0 / exponent);
            (exponent * lambda_ref / depth, 1.5 * damping * lambda_ref)
        }
    };
    let omega_n = (k / m_star).sqrt();
    let zeta = c / (2.0 * (k * m_star).sqrt());
    // m s² + c s + k = 0.
    let disc = Complex::new(c * c - 4.0 * m_star * k, 0.0).sqrt();
    let normal = [
        (Complex::new(-c, 0.0) + disc) / (2.0 * m_star),
        (Complex::new(-c, 0.0) - disc) / (2.0 * m_star),
    ];
    let friction = if friction.mu > 0.0 {
        -friction.mu * lambda_ref / (friction.slip_velocity * m_star)
    } else {
        0.0
    };
    ContactModes {
        normal,
        omega_n,
        zeta,
        friction,
    }
}

/// The verdict on a step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepCheck {
    /// Largest |R(λ dt)| over the modes (> 1: unstable).
    pub gain: f64,
    /// Largest |λ dt|.
    pub lambda_dt: f64,
    /// The mode that sets them (`normal` or `friction`).
    pub mode: &'static str,
    /// Stable: every |R| ≤ 1.
    pub stable: bool,
    /// Accurate: every |λ dt| ≤ [`ACCURACY_LIMIT`].
    pub accurate: bool,
}

impl ContactModes {
    /// Checks a step of `dt` seconds against every mode.
    pub fn check(&self, dt: f64) -> StepCheck {
        let modes = [
            ("normal", self.normal[0]),
            ("normal", self.normal[1]),
            ("friction", Complex::new(self.friction, 0.0)),
        ];
        let mut out = StepCheck {
            gain: 0.0,
            lambda_dt: 0.0,
            mode: "normal",
            stable: true,
            accurate: true,
        };
        for (name, l) in modes {
            let z = l * dt;
            let g = rk4_gain(z);
            if z.norm() > out.lambda_dt {
                out.lambda_dt = z.norm();
                out.mode = name;
            }
            out.gain = out.gain.max(g);
            // A tiny margin: a mode exactly on the boundary rounds either way.
            out.stable &= g <= 1.0 + 1e-12;
            out.accurate &= z.norm() <= ACCURACY_LIMIT;
        }
        out
    }

    /// One sentence on what the check found for `dt` and what to do about it.
    pub fn describe(&self, law: &ContactLaw, dt: f64) -> String {
        let c = self.check(dt);
        let (k, what) = match *law {
            ContactLaw::KelvinVoigt { stiffness, .. } => (stiffness, "contact stiffness"),
            ContactLaw::HuntCrossley { stiffness, .. } => (stiffness, "Hunt-Crossley stiffness"),
        };
        let verdict = if !c.stable {
            "far beyond RK4's stability limit (|R(λ dt)| > 1 past |λ dt| ≈ 2.8)"
        } else if !c.accurate {
            "within RK4's stability region but coarse (accuracy needs |λ dt| ≤ 0.5)"
        } else {
            "well inside RK4's stability region"
        };
        let mode = if c.mode == "friction" {
            "the friction regularisation's μλ/v_slip damping".to_string()
        } else {
            format!(
                "the contact mode (ω_n = {:.3e} rad/s, ζ = {:.3})",
                self.omega_n, self.zeta
            )
        };
        format!(
            "{what} {k:.3e} with dt {dt:.3e} s: {mode} has |λ dt| = {:.3e}, {verdict}; lower dt or the stiffness, damping or friction",
            c.lambda_dt
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_stability_boundary() {
        // On the imaginary axis |R| = 1 at |z| = 2√2; on the real axis at z ≈ -2.785.
        assert!(rk4_gain(Complex::new(0.0, 2.8)) <= 1.0);
        assert!(rk4_gain(Complex::new(0.0, 2.9)) > 1.0);
        assert!(rk4_gain(Complex::new(-2.78, 0.0)) <= 1.0);
        assert!(rk4_gain(Complex::new(-2.8, 0.0)) > 1.0);
    }

    #[test]
    fn shipped_contact_is_stable_and_accurate_and_stiff_ones_are_not() {
        let f0 = Friction {
            mu: 0.0,
            slip_velocity: 1e-3,
        };
        let kv = |k: f64, c: f64| ContactLaw::KelvinVoigt {
            stiffness: k,
            damping: c,
        };
        let m = contact_modes(&kv(1e4, 20.0), &f0, 5.0, 2.0);
        assert!((m.omega_n - (1e4f64 / 5.0).sqrt()).abs() < 1e-9);
        let c = m.check(1e-3);
        assert!(c.stable && c.accurate, "{c:?}");
        let c = contact_modes(&kv(1e12, 20.0), &f0, 5.0, 2.0).check(1e-3);
        assert!(!c.stable && c.lambda_dt > 100.0, "{c:?}");
        // Over-damped: a real eigenvalue -c/m beyond -2.8/dt.
        let c = contact_modes(&kv(1e4, 1e9), &f0, 5.0, 2.0).check(1e-3);
        assert!(!c.stable, "{c:?}");
        // Coarse but stable.
        let c = contact_modes(&kv(2e6, 20.0), &f0, 5.0, 2.0).check(1e-3);
        assert!(c.stable && !c.accurate, "{c:?}");
        // Friction: μλ/v_slip on the reduced mass.
        let f = Friction {
            mu: 1e6,
            slip_velocity: 1e-3,
        };
        let c = contact_modes(&kv(1e4, 20.0), &f, 5.0, 2.0).check(1e-3);
        assert!(!c.stable && c.mode == "friction", "{c:?}");
        let text = contact_modes(&kv(1e12, 20.0), &f0, 5.0, 2.0).describe(&kv(1e12, 20.0), 1e-3);
        assert!(
            text.contains("1.000e12") && text.contains("stability limit"),
            "{text}"
        );
    }
}
