//! A noisy [`Sensor`]: white Gaussian noise of given standard deviations on what the controller
//! measures (its own base and the target: position, attitude, velocity, rate; the joint
//! encoders; each component of the wrist force), drawn from seeded ChaCha streams so that a run
//! is bit-reproducible from its seed.
//!
//! Owns the noise model only. Must not touch the plant: it writes the sensed copy of an exact
//! [`Measurement`], which [`super::Simulation`] hands to the controller.

use super::simulation::Sensor;
use crate::control::Measurement;
use nalgebra::{UnitQuaternion, Vector3};
use rand_chacha::ChaCha20Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

/// Standard deviations of the noise, per sample and per component (0 = exact).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NoiseLevels {
    /// Contact force on the tip, each inertial component, N.
    pub force_n: f64,
    /// Base and target CoM position, each component, m.
    pub position_m: f64,
    /// Base and target attitude: a small rotation with this std about each axis, rad.
    pub angle_rad: f64,
    /// Base and target CoM velocity, each component, m/s.
    pub velocity_m_s: f64,
    /// Base and target angular velocity, each component, rad/s.
    pub rate_rad_s: f64,
    /// Joint angles, rad (or m for prismatic joints).
    pub joint_angle_rad: f64,
    /// Joint rates, rad/s (or m/s).
    pub joint_rate_rad_s: f64,
}

impl NoiseLevels {
    /// Whether every level is zero (the sensor would be exact).
    pub fn is_zero(&self) -> bool {
        [
            self.force_n,
            self.position_m,
            self.angle_rad,
            self.velocity_m_s,
            self.rate_rad_s,
            self.joint_angle_rad,
            self.joint_rate_rad_s,
        ]
        .iter()
        .all(|s| s.abs() <= 0.0)
    }
}

/// Standard normal draws from one ChaCha stream (Box–Muller; the second value of each pair is
/// kept for the next draw, so the sequence depends only on the seed and the stream).
#[derive(Debug, Clone)]
struct Normal {
    rng: ChaCha20Rng,
    spare: Option<f64>,
}

impl Normal {
    fn new(seed: u64, stream: u64) -> Self {
        let mut rng = ChaCha20Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        Self { rng, spare: None }
    }

    /// A uniform number in (0, 1]: never 0, so its logarithm is finite.
    fn unit(&mut self) -> f64 {
        ((self.rng.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    fn draw(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let (u1, u2) = (self.unit(), self.unit());
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }

    fn vec3(&mut self, sigma: f64) -> Vector3<f64> {
        Vector3::new(self.draw(), self.draw(), self.draw()) * sigma
    }
}

/// A [`Sensor`] adding independent white noise to every measured quantity. Each group (force,
/// base and target states, joints) has its own stream, so changing one level leaves the
/// others' noise sequences as they were; a zero level draws nothing.
#[derive(Debug, Clone)]
pub struct NoiseSensor {
    levels: NoiseLevels,
    force: Normal,
    state: Normal,
    joints: Normal,
}

impl NoiseSensor {
    /// A sensor with `levels` whose noise is the ChaCha stream of `seed`.
    pub fn new(levels: NoiseLevels, seed: u64) -> Self {
        Self {
            levels,
            force: Normal::new(seed, 0),
            state: Normal::new(seed, 1),
            joints: Normal::new(seed, 2),
        }
    }

    /// The levels.
    pub fn levels(&self) -> &NoiseLevels {
        &self.levels
    }
}

/// `q` turned by a small rotation with `sigma` rad std about each inertial axis.
fn perturb_attitude(n: &mut Normal, sigma: f64, q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(n.vec3(sigma)) * q
}

impl Sensor for NoiseSensor {
    fn sense(&mut self, exact: &Measurement, out: &mut Measurement) {
        let l = self.levels;
        out.t = exact.t;
        out.m_tip_w = exact.m_tip_w;
        out.f_tip_w = exact.f_tip_w;
        if l.force_n > 0.0 {
            out.f_tip_w += self.force.vec3(l.force_n);
        }
        let (e, o) = (&exact.chaser, &mut out.chaser);
        let (et, ot) = (&exact.target, &mut out.target);
        let s = &mut self.state;
        (o.r_b_w, ot.r_t_w) = (e.r_b_w, et.r_t_w);
        if l.position_m > 0.0 {
            o.r_b_w += s.vec3(l.position_m);
            ot.r_t_w += s.vec3(l.position_m);
        }
        (o.quat_b_w, ot.quat_t_w) = (e.quat_b_w, et.quat_t_w);
        if l.angle_rad > 0.0 {
            o.quat_b_w = perturb_attitude(s, l.angle_rad, &e.quat_b_w);
            ot.quat_t_w = perturb_attitude(s, l.angle_rad, &et.quat_t_w);
        }
        (o.v_b_w, ot.v_t_w) = (e.v_b_w, et.v_t_w);
        if l.velocity_m_s > 0.0 {
            o.v_b_w += s.vec3(l.velocity_m_s);
            ot.v_t_w += s.vec3(l.velocity_m_s);
        }
        (o.omega_b_w, ot.omega_t_w) = (e.omega_b_w, et.omega_t_w);
        if l.rate_rad_s > 0.0 {
            o.omega_b_w += s.vec3(l.rate_rad_s);
            ot.omega_t_w += s.vec3(l.rate_rad_s);
        }
        o.q.copy_from(&e.q);
        o.qd.copy_from(&e.qd);
        let j = &mut self.joints;
        if l.joint_angle_rad > 0.0 {
            o.q.iter_mut()
                .for_each(|x| *x += l.joint_angle_rad * j.draw());
        }
        if l.joint_rate_rad_s > 0.0 {
            o.qd.iter_mut()
                .for_each(|x| *x += l.joint_rate_rad_s * j.draw());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{BodyInertia, JointKind, JointLimits, JointSpec, ModelBuilder};
    use nalgebra::Matrix3;

    fn measurement() -> Measurement {
        let body = BodyInertia {
            mass: 1.0,
            com: Vector3::zeros(),
            inertia: Matrix3::identity(),
        };
        let joint = |k: usize| JointSpec {
            name: format!("j{k}"),
            kind: JointKind::Revolute,
            parent_rot: Matrix3::identity(),
            parent_pos: Vector3::x(),
            axis: Vector3::z(),
            body_name: format!("l{k}"),
            body: body.clone(),
            limits: JointLimits::none(),
        };
        let m = ModelBuilder::new("m", "base", body.clone())
            .joint(joint(1))
            .joint(joint(2))
            .joint(joint(3))
            .build()
            .unwrap();
        let mut x = Measurement::zeros(&m);
        x.t = 1.5;
        x.f_tip_w = Vector3::new(1.0, -2.0, 0.5);
        x.chaser.q.fill(0.3);
        x.target.omega_t_w = Vector3::new(0.0, 0.0, 0.1);
        x
    }

    fn sensed(levels: NoiseLevels, seed: u64, samples: usize) -> Vec<Measurement> {
        let exact = measurement();
        let mut s = NoiseSensor::new(levels, seed);
        let mut out = exact.clone();
        (0..samples)
            .map(|_| {
                s.sense(&exact, &mut out);
                out.clone()
            })
            .collect()
    }

    #[test]
    fn zero_levels_are_exact_and_a_seed_repeats_its_noise() {
        let exact = measurement();
        for m in sensed(NoiseLevels::default(), 3, 5) {
            assert_eq!(m, exact);
        }
        let l = NoiseLevels {
            force_n: 0.1,
            position_m: 1e-3,
            angle_rad: 1e-3,
            velocity_m_s: 1e-4,
            rate_rad_s: 1e-4,
            joint_angle_rad: 1e-4,
            joint_rate_rad_s: 1e-4,
        };
        let (a, b, c) = (sensed(l, 7, 50), sensed(l, 7, 50), sensed(l, 8, 50));
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(a[0], a[1], "white: every sample draws anew");
        assert_eq!(a[0].t.to_bits(), exact.t.to_bits());
        // The force stream is its own: more state noise leaves the force noise as it was.
        let more = NoiseLevels {
            position_m: 1e-2,
            ..l
        };
        let d = sensed(more, 7, 50);
        assert!(a.iter().zip(&d).all(|(x, y)| x.f_tip_w == y.f_tip_w));
        assert!(
            a.iter()
                .zip(&d)
                .any(|(x, y)| x.chaser.r_b_w != y.chaser.r_b_w)
        );
    }

    #[test]
    fn force_noise_has_the_requested_spread() {
        let l = NoiseLevels {
            force_n: 0.05,
            ..Default::default()
        };
        let exact = measurement();
        let n = 20_000;
        let err: Vec<f64> = sensed(l, 11, n)
            .iter()
            .flat_map(|m| {
                (m.f_tip_w - exact.f_tip_w)
                    .iter()
                    .copied()
                    .collect::<Vec<_>>()
            })
            .collect();
        let mean = err.iter().sum::<f64>() / err.len() as f64;
        let sd = (err.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / err.len() as f64).sqrt();
        assert!(
            mean.abs() < 0.05 * 4.0 / (err.len() as f64).sqrt() * 1.5,
            "{mean}"
        );
        assert!((sd / 0.05 - 1.0).abs() < 0.02, "{sd}");
        // Only the force is noisy.
        let m = &sensed(l, 11, 1)[0];
        assert_eq!(m.chaser, exact.chaser);
        assert_eq!(m.target, exact.target);
    }

    #[test]
    fn attitude_noise_is_a_small_rotation() {
        let l = NoiseLevels {
            angle_rad: 1e-3,
            ..Default::default()
        };
        let exact = measurement();
        for m in sensed(l, 5, 100) {
            let a = m.target.quat_t_w.angle_to(&exact.target.quat_t_w);
            assert!(a > 0.0 && a < 6e-3, "{a}");
            assert!((m.target.quat_t_w.norm() - 1.0).abs() < 1e-12);
        }
    }
}
