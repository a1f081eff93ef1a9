//! The immutable chaser model: a base body and a serial chain of single-DOF joints, with an
//! optional end-tip frame. Built and validated by [`ModelBuilder`]; never changed afterwards.
//!
//! Owns mass properties and placements only; no state, no scratch buffers (those live in
//! [`crate::ChaserData`]). Fixed joints do not appear here: loaders lump a fixed child's inertia
//! into its parent with [`BodyInertia::merged_with`] and fold its placement into the next joint,
//! so the chain holds only moving joints and every column of `H` is a real degree of freedom.
//! Indexing: body 0 is the base; joint `j` (0-based) moves body `j + 1` relative to body `j`.

use crate::error::ModelError;
use crate::math::skew;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// Mass properties of one rigid body, in its own frame.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyInertia {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the body frame, m.
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, body-frame axes, kg m².
    pub inertia: Matrix3<f64>,
}

impl BodyInertia {
    /// A body with no mass (a marker frame); valid only as a fixed child that gets merged.
    pub fn massless() -> Self {
        Self {
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }

    /// This body with `other` rigidly attached; `other`'s frame sits at `pos` with orientation
    /// `rot` in this body's frame. Parallel-axis theorem about the combined centre of mass.
    pub fn merged_with(&self, other: &BodyInertia, rot: &Matrix3<f64>, pos: &Vector3<f64>) -> Self {
        let m = self.mass + other.mass;
        if m <= 0.0 {
            return Self::massless();
        }
        let c_other = pos + rot * other.com;
        let com = (self.mass * self.com + other.mass * c_other) / m;
        let shift = |mass: f64, c: &Vector3<f64>| {
            let d = skew(&(c - com));
            -mass * d * d
        };
        let inertia = self.inertia
            + shift(self.mass, &self.com)
            + rot * other.inertia * rot.transpose()
            + shift(other.mass, &c_other);
        Self {
            mass: m,
            com,
            inertia,
        }
    }

    /// Checks mass > 0, finite numbers, symmetric positive definite inertia satisfying the
    /// triangle inequality. `name` is used in the error.
    pub fn validate(&self, name: &str) -> Result<(), ModelError> {
        let element = || format!("link '{name}'");
        if !self.com.iter().all(|x| x.is_finite()) {
            return Err(ModelError::NonFinite {
                element: element(),
                field: "com".into(),
            });
        }
        if !self.inertia.iter().all(|x| x.is_finite()) {
            return Err(ModelError::NonFinite {
                element: element(),
                field: "inertia".into(),
            });
        }
        if !(self.mass.is_finite() && self.mass > 0.0) {
            return Err(ModelError::NonPositiveMass {
                body: name.into(),
                mass: self.mass,
            });
        }
        let sym = (self.inertia + self.inertia.transpose()) * 0.5;
        let mut ev: Vec<f64> = SymmetricEigen::new(sym)
            .eigenvalues
            .iter()
            .copied()
            .collect();
        ev.sort_by(f64::total_cmp);
        let moments = [ev[0], ev[1], ev[2]];
        let scale = ev[2].abs().max(f64::MIN_POSITIVE);
        if ev[0] <= 1e-12 * scale || ev[0] <= 0.0 {
            return Err(ModelError::InertiaNotPositiveDefinite {
                body: name.into(),
                moments,
            });
        }
        // A rod's inertia sits exactly on the boundary I_max = I_a + I_b; allow round-off.
        if ev[2] > (ev[0] + ev[1]) * (1.0 + 1e-9) {
            return Err(ModelError::InertiaTriangleInequality {
                body: name.into(),
                moments,
            });
        }
        Ok(())
    }
}

/// Kind of a moving joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis; `q` in rad.
    Revolute,
    /// Translation along the axis; `q` in m.
    Prismatic,
}

/// Limits of a joint (URDF `<limit>`); unlimited by default. The plant clips the commanded
/// effort to `effort`; the position and velocity limits are for controllers' watchdogs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lowest position, rad or m.
    pub lower: f64,
    /// Highest position, rad or m.
    pub upper: f64,
    /// Largest |rate|, rad/s or m/s.
    pub velocity: f64,
    /// Largest |torque|, N m (or |force|, N).
    pub effort: f64,
}

impl JointLimits {
    /// No limits.
    pub fn none() -> Self {
        Self {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: f64::INFINITY,
            effort: f64::INFINITY,
        }
    }

    /// Whether `q` is within the position limits.
    pub fn contains(&self, q: f64) -> bool {
        q >= self.lower && q <= self.upper
    }
}

impl Default for JointLimits {
    fn default() -> Self {
        Self::none()
    }
}

/// One moving joint and the body it carries.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpec {
    /// Joint name (from the URDF).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Orientation of the joint frame (at q = 0) in the parent body frame.
    pub parent_rot: Matrix3<f64>,
    /// Origin of the joint frame in the parent body frame, m.
    pub parent_pos: Vector3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Vector3<f64>,
    /// Name of the child body.
    pub body_name: String,
    /// Mass properties of the child body, in its frame (= the joint frame after the motion).
    pub body: BodyInertia,
    /// Limits (position, velocity, effort).
    pub limits: JointLimits,
}

/// The end-tip frame as the builder takes it: a frame rigidly attached to a named link.
#[derive(Debug, Clone, PartialEq)]
pub struct TipSpec {
    /// Name of the tip frame (the URDF link that marks it).
    pub name: String,
    /// The body it is attached to: the base's name or a joint's `body_name`.
    pub link: String,
    /// Orientation of the tip frame in that body's frame.
    pub rot: Matrix3<f64>,
    /// Position of the tip point in that body's frame, m.
    pub pos: Vector3<f64>,
}

/// The end-tip frame of a built model, with its body resolved to an index.
#[derive(Debug, Clone, PartialEq)]
pub struct Tip {
    /// Name of the tip frame.
    pub name: String,
    /// Index of the body carrying it (0 = base; joint `j` moves body `j + 1`).
    pub body: usize,
    /// Orientation of the tip frame in that body's frame.
    pub rot: Matrix3<f64>,
    /// Position of the tip point in that body's frame, m.
    pub pos: Vector3<f64>,
}

/// A collision shape, in the frame of the body that carries it.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A sphere.
    Sphere {
        /// Centre, m.
        center: Vector3<f64>,
        /// Radius, m.
        radius: f64,
    },
    /// A capsule: all points within `radius` of the segment `a`-`b` (URDF cylinders are read
    /// as the capsules that contain them).
    Capsule {
        /// One end of the axis, m.
        a: Vector3<f64>,
        /// The other end, m.
        b: Vector3<f64>,
        /// Radius, m.
        radius: f64,
    },
    /// A box.
    Box {
        /// Centre, m.
        center: Vector3<f64>,
        /// Orientation in the body frame.
        rot: Matrix3<f64>,
        /// Half extents, m.
        half: Vector3<f64>,
    },
}

/// A collision shape of a chaser link (URDF `<collision>`), carried by body `body`.
#[derive(Debug, Clone, PartialEq)]
pub struct CollisionShape {
    /// The URDF link it came from (fixed links are lumped into their body).
    pub link: String,
    /// Index of the body carrying it (0 = base).
    pub body: usize,
    /// The shape in that body's frame.
    pub shape: Shape,
}

/// A validated chaser: base + serial chain (+ optional tip). Immutable.
#[derive(Debug, Clone, PartialEq)]
pub struct ChaserModel {
    /// Model name.
    pub name: String,
    /// Base body name.
    pub base_name: String,
    /// Base mass properties (body 0), in the base link frame.
    pub base: BodyInertia,
    /// Moving joints, base outwards.
    pub joints: Vec<JointSpec>,
    /// End tip, if one was named.
    pub tip: Option<Tip>,
    /// Collision shapes of the base and links (checked against the target every step; the tip
    /// link's own shapes are the contact's, not a collision).
    pub collision: Vec<CollisionShape>,
    /// Sum of all body masses, kg.
    pub total_mass: f64,
    /// Per joint, precomputed by the builder: `P`, `P [a×]`, `P [a×]²` with `P` = `parent_rot`,
    /// so that the child rotation in the parent frame is `P + sin q · P[a×] + (1 - cos q) · P[a×]²`
    /// (Rodrigues folded into the placement: one 3x3 combination per joint instead of two).
    pub(crate) frames: Vec<[Matrix3<f64>; 3]>,
}

impl ChaserModel {
    /// Number of moving joints n.
    #[inline]
    pub fn n(&self) -> usize {
        self.joints.len()
    }

    /// Number of generalized velocities, 6 + n.
    #[inline]
    pub fn nv(&self) -> usize {
        6 + self.joints.len()
    }

    /// Mass properties of body `k` (0 = base).
    #[inline]
    pub fn body(&self, k: usize) -> &BodyInertia {
        if k == 0 {
            &self.base
        } else {
            &self.joints[k - 1].body
        }
    }

    /// Name of body `k` (0 = base).
    pub fn body_name(&self, k: usize) -> &str {
        if k == 0 {
            &self.base_name
        } else {
            &self.joints[k - 1].body_name
        }
    }
}

/// Builds and validates a [`ChaserModel`].
#[derive(Debug, Clone)]
pub struct ModelBuilder {
    name: String,
    base_name: String,
    base: BodyInertia,
    joints: Vec<JointSpec>,
    tip: Option<TipSpec>,
    collision: Vec<CollisionShape>,
}

impl ModelBuilder {
    /// Starts a model with its base body.
    pub fn new(name: impl Into<String>, base_name: impl Into<String>, base: BodyInertia) -> Self {
        Self {
            name: name.into(),
            base_name: base_name.into(),
            base,
            joints: Vec::new(),
            tip: None,
            collision: Vec::new(),
        }
    }

    /// Adds a collision shape (its `body` must be 0..=n once every joint is added).
    pub fn collision(mut self, shape: CollisionShape) -> Self {
        self.collision.push(shape);
        self
    }

    /// Appends a moving joint carrying a new body at the end of the chain.
    pub fn joint(mut self, joint: JointSpec) -> Self {
        self.joints.push(joint);
        self
    }

    /// Marks the end tip.
    pub fn tip(mut self, tip: TipSpec) -> Self {
        self.tip = Some(tip);
        self
    }

    /// Validates every body and joint and returns the model.
    pub fn build(mut self) -> Result<ChaserModel, ModelError> {
        self.base.validate(&self.base_name)?;
        for j in &mut self.joints {
            let element = format!("joint '{}'", j.name);
            let finite = j
                .parent_rot
                .iter()
                .chain(j.parent_pos.iter())
                .all(|x| x.is_finite());
            if !finite {
                return Err(ModelError::NonFinite {
                    element,
                    field: "origin".into(),
                });
            }
            if !j.axis.iter().all(|x| x.is_finite()) {
                return Err(ModelError::NonFinite {
                    element,
                    field: "axis".into(),
                });
            }
            let len = j.axis.norm();
            if len < 1e-9 {
                return Err(ModelError::ZeroAxis {
                    joint: j.name.clone(),
                });
            }
            j.axis /= len;
            j.body.validate(&j.body_name)?;
            let l = &j.limits;
            if l.lower.is_nan() || l.upper.is_nan() || l.lower > l.upper {
                return Err(ModelError::Invalid {
                    element: format!("joint '{}'", j.name),
                    field: "limit".into(),
                    reason: format!("needs lower <= upper (got {} and {})", l.lower, l.upper),
                });
            }
            if !(l.velocity > 0.0 && l.effort > 0.0) {
                return Err(ModelError::Invalid {
                    element: format!("joint '{}'", j.name),
                    field: "limit".into(),
                    reason: format!(
                        "velocity and effort must be > 0 (got {} and {})",
                        l.velocity, l.effort
                    ),
                });
            }
        }
        let tip = match self.tip {
            None => None,
            Some(t) => {
                let body = if t.link == self.base_name {
                    Some(0)
                } else {
                    self.joints
                        .iter()
                        .position(|j| j.body_name == t.link)
                        .map(|k| k + 1)
                };
                let body = body.ok_or_else(|| ModelError::UnknownTipLink(t.link.clone()))?;
                if !t.rot.iter().chain(t.pos.iter()).all(|x| x.is_finite()) {
                    return Err(ModelError::NonFinite {
                        element: format!("tip '{}'", t.name),
                        field: "origin".into(),
                    });
                }
                Some(Tip {
                    name: t.name,
                    body,
                    rot: t.rot,
                    pos: t.pos,
                })
            }
        };
        for c in &self.collision {
            let ok = match &c.shape {
                Shape::Sphere { center, radius } => {
                    center.iter().all(|x| x.is_finite()) && *radius >= 0.0
                }
                Shape::Capsule { a, b, radius } => {
                    a.iter().chain(b.iter()).all(|x| x.is_finite()) && *radius >= 0.0
                }
                Shape::Box { center, rot, half } => {
                    center.iter().chain(rot.iter()).all(|x| x.is_finite())
                        && half.iter().all(|h| *h > 0.0 && h.is_finite())
                }
            };
            if c.body > self.joints.len() || !ok {
                return Err(ModelError::Invalid {
                    element: format!("link '{}'", c.link),
                    field: "collision".into(),
                    reason: "a shape must be finite, with sizes >= 0, on a body of the model"
                        .into(),
                });
            }
        }
        let total_mass = self.base.mass + self.joints.iter().map(|j| j.body.mass).sum::<f64>();
        let frames = self
            .joints
            .iter()
            .map(|j| {
                let k = skew(&j.axis);
                [j.parent_rot, j.parent_rot * k, j.parent_rot * k * k]
            })
            .collect();
        Ok(ChaserModel {
            frames,
            name: self.name,
            base_name: self.base_name,
            base: self.base,
            joints: self.joints,
            tip,
            collision: self.collision,
            total_mass,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn body(m: f64, d: [f64; 3]) -> BodyInertia {
        BodyInertia {
            mass: m,
            com: Vector3::zeros(),
            inertia: Matrix3::from_diagonal(&d.into()),
        }
    }

    #[test]
    fn merge_matches_parallel_axis() {
        // Two 1 kg points 2 m apart as tiny spheres: inertia about the middle = 2 * 1 * 1^2.
        let a = body(1.0, [1e-6; 3]);
        let merged = a.merged_with(&a, &Matrix3::identity(), &Vector3::new(2.0, 0.0, 0.0));
        assert_relative_eq!(merged.com, Vector3::new(1.0, 0.0, 0.0), epsilon = 1e-15);
        assert_relative_eq!(merged.inertia[(1, 1)], 2.0 + 2e-6, epsilon = 1e-12);
        assert_relative_eq!(merged.inertia[(0, 0)], 2e-6, epsilon = 1e-12);
    }

    #[test]
    fn validation_rejects_bad_bodies() {
        assert!(matches!(
            body(-1.0, [1.0; 3]).validate("x"),
            Err(ModelError::NonPositiveMass { .. })
        ));
        assert!(matches!(
            body(0.0, [1.0; 3]).validate("x"),
            Err(ModelError::NonPositiveMass { .. })
        ));
        assert!(matches!(
            body(1.0, [1.0, -1.0, 1.0]).validate("x"),
            Err(ModelError::InertiaNotPositiveDefinite { .. })
        ));
        assert!(matches!(
            body(1.0, [1.0, 1.0, 3.0]).validate("x"),
            Err(ModelError::InertiaTriangleInequality { .. })
        ));
        assert!(body(1.0, [1.0, 1.0, 2.0]).validate("rod").is_ok());
    }

    #[test]
    fn builder_normalises_axis_and_rejects_zero_axis() {
        let j = |axis: Vector3<f64>| JointSpec {
            name: "j1".into(),
            kind: JointKind::Revolute,
            parent_rot: Matrix3::identity(),
            parent_pos: Vector3::zeros(),
            axis,
            body_name: "l1".into(),
            body: body(1.0, [1.0; 3]),
            limits: JointLimits::none(),
        };
        let m = ModelBuilder::new("m", "base", body(10.0, [1.0; 3]))
            .joint(j(Vector3::new(0.0, 0.0, 2.0)))
            .build()
            .unwrap();
        assert_relative_eq!(m.joints[0].axis, Vector3::z(), epsilon = 0.0);
        assert_relative_eq!(m.total_mass, 11.0);
        let e = ModelBuilder::new("m", "base", body(10.0, [1.0; 3]))
            .joint(j(Vector3::zeros()))
            .build();
        assert!(matches!(e, Err(ModelError::ZeroAxis { .. })));
    }
}
