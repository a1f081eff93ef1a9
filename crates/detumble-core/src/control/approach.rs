//! The approach (method.md 4.9 APPROACH): the commanded normal coordinate before contact. It
//! first holds the tip at the standoff from the contact point (synchronised with the turning
//! target), then descends at a constant speed until touch-down, with the speed changes
//! acceleration-limited so the stiff inner loop sees no velocity step.
//!
//! Owns the reference's own state (position and speed); the phase machine decides when to
//! descend.

use super::config::ApproachConfig;
use super::normal::NormalRef;

/// The normal reference before contact.
#[derive(Debug, Clone, PartialEq)]
pub struct Approach {
    cfg: ApproachConfig,
    /// Reference normal coordinate, m (> 0 outside the surface).
    z: f64,
    /// Its rate, m/s.
    z_dot: f64,
}

impl Approach {
    /// An approach starting at the normal coordinate `z`, at rest.
    pub fn new(cfg: ApproachConfig, z: f64) -> Self {
        Self { cfg, z, z_dot: 0.0 }
    }

    /// Restarts from the measured gap `z` (after a lost contact), keeping the current speed.
    pub fn restart_at(&mut self, z: f64) {
        self.z = z;
    }

    /// Restarts from `z` moving at `z_dot` (a release backing out from where the push was).
    pub fn reset(&mut self, z: f64, z_dot: f64) {
        self.z = z;
        self.z_dot = z_dot;
    }

    /// The reference now, m.
    pub fn z(&self) -> f64 {
        self.z
    }

    /// Advances one period `dt`: toward the standoff, or down at the descent speed once
    /// `descend`; returns the reference with the acceleration of this period.
    pub fn step(&mut self, descend: bool, dt: f64) -> NormalRef {
        let (v_max, a_max) = (self.cfg.speed_m_s, self.cfg.accel_m_s2);
        // The speed wanted now: the full descent speed, or towards the standoff no faster than
        // the remaining distance lets it stop at the acceleration limit. Near the standoff the
        // law turns linear (time constant 0.1 s), so the discrete acceleration limit cannot
        // chatter around the square root's infinite slope.
        let v_want = if descend {
            -v_max
        } else {
            let e = self.cfg.standoff_m - self.z;
            let v = (2.0 * a_max * e.abs()).sqrt().min(10.0 * e.abs());
            (e.signum() * v).clamp(-v_max, v_max)
        };
        let v_prev = self.z_dot;
        self.z_dot = v_prev + (v_want - v_prev).clamp(-a_max * dt, a_max * dt);
        self.z += self.z_dot * dt;
        NormalRef {
            z: self.z,
            z_dot: self.z_dot,
            z_ddot: (self.z_dot - v_prev) / dt,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settles_at_the_standoff_then_descends_at_speed_without_steps() {
        let cfg = ApproachConfig::default();
        let mut a = Approach::new(cfg.clone(), 0.05);
        let dt = 1e-3;
        let mut last = a.step(false, dt);
        for _ in 0..5000 {
            let r = a.step(false, dt);
            assert!(r.z_ddot.abs() <= cfg.accel_m_s2 * (1.0 + 1e-9));
            last = r;
        }
        assert!((last.z - cfg.standoff_m).abs() < 1e-6, "{}", last.z);
        for _ in 0..2000 {
            last = a.step(true, dt);
            assert!(last.z_ddot.abs() <= cfg.accel_m_s2 * (1.0 + 1e-9));
        }
        assert!((last.z_dot + cfg.speed_m_s).abs() < 1e-12, "{}", last.z_dot);
    }
}
