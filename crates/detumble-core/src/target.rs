//! The target: a free rigid body (a zero-joint [`ChaserModel`], so it shares every line of the
//! chaser's rigid-body code, the gyroscopic term `ω × Iω` included) plus its convex geometry in
//! the target frame (origin at the target CoM).

use crate::error::ModelError;
use crate::model::{BodyInertia, ChaserModel, ModelBuilder};
use nalgebra::{Matrix3, Vector3};

/// Convex shape of the target, in the target frame (origin at its CoM).
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// Box with these half extents, m.
    Box {
        /// Half extents along x, y, z.
        half: Vector3<f64>,
    },
    /// Convex polytope `{x : n_f · x <= d_f}` (unit outward normals).
    Polytope {
        /// (unit outward normal, offset d) per face.
        faces: Vec<(Vector3<f64>, f64)>,
    },
}

/// A validated target.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetModel {
    /// The rigid body (no joints).
    pub body: ChaserModel,
    /// Its shape.
    pub geometry: Geometry,
}

impl TargetModel {
    /// Builds a target from mass (kg), inertia about the CoM (target axes) and shape.
    pub fn new(
        name: &str,
        mass: f64,
        inertia: Matrix3<f64>,
        geometry: Geometry,
    ) -> Result<Self, ModelError> {
        let body = ModelBuilder::new(
            name,
            name,
            BodyInertia {
                mass,
                com: Vector3::zeros(),
                inertia,
            },
        )
        .build()?;
        let invalid = |field: &str, reason: String| ModelError::Invalid {
            element: format!("target '{name}'"),
            field: field.into(),
            reason,
        };
        let geometry = match geometry {
            Geometry::Box { half } => {
                if !half.iter().all(|h| h.is_finite() && *h > 0.0) {
                    return Err(invalid(
                        "half_extents",
                        format!(
                            "must be > 0 and finite (got [{}, {}, {}])",
                            half.x, half.y, half.z
                        ),
                    ));
                }
                Geometry::Box { half }
            }
            Geometry::Polytope { faces } => {
                let mut out = Vec::with_capacity(faces.len());
                for (k, (n, d)) in faces.into_iter().enumerate() {
                    let len = n.norm();
                    if !(n.iter().all(|x| x.is_finite()) && d.is_finite()) {
                        return Err(invalid(
                            "faces",
                            format!("face {k}: must be finite numbers"),
                        ));
                    }
                    if len <= 1e-12 {
                        return Err(invalid(
                            "faces",
                            format!("face {k}: the normal must be a non-zero vector"),
                        ));
                    }
                    out.push((n / len, d / len));
                }
                Geometry::Polytope { faces: out }
            }
        };
        Ok(Self { body, geometry })
    }
}
