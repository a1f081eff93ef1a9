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

/// Most faces a polytope target may have.
pub const MAX_FACES: usize = 256;

/// A polytope `{x : n_f·x ≤ d_f}` (unit normals) must have the target frame's origin (its
/// CoM) strictly inside, which also makes it non-empty, and be bounded: no direction `x` with
/// `n_f·x ≤ 0` for every face. If such directions exist, the spherical region they form has a
/// corner `±(n_i × n_j)` or, bounded by one great circle, contains some `-n_i`: those are the
/// only candidates to test (O(F³), hence [`MAX_FACES`]).
fn check_polytope(faces: &[(Vector3<f64>, f64)]) -> Result<(), String> {
    if faces.len() < 4 {
        return Err(format!(
            "{} faces; a closed convex polytope needs at least 4",
            faces.len()
        ));
    }
    if faces.len() > MAX_FACES {
        return Err(format!("{} faces; at most {MAX_FACES}", faces.len()));
    }
    if let Some((k, (_, d))) = faces.iter().enumerate().find(|(_, (_, d))| *d <= 0.0) {
        return Err(format!(
            "face {k} has d = {d} <= 0: the target frame's origin (its CoM) must be inside every face"
        ));
    }
    let escapes = |x: &Vector3<f64>| faces.iter().all(|(n, _)| n.dot(x) <= 1e-12);
    let mut candidates = faces.iter().map(|(n, _)| -n).collect::<Vec<_>>();
    for (i, (a, _)) in faces.iter().enumerate() {
        for (b, _) in &faces[i + 1..] {
            if let Some(c) = a.cross(b).try_normalize(1e-12) {
                candidates.push(c);
                candidates.push(-c);
            }
        }
    }
    if let Some(x) = candidates.iter().find(|x| escapes(x)) {
        return Err(format!(
            "unbounded: nothing stops it along [{:.3}, {:.3}, {:.3}]; add faces that close it",
            x.x, x.y, x.z
        ));
    }
    Ok(())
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
                check_polytope(&out).map_err(|reason| invalid("faces", reason))?;
                Geometry::Polytope { faces: out }
            }
        };
        Ok(Self { body, geometry })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(faces: &[[f64; 4]]) -> Result<TargetModel, ModelError> {
        TargetModel::new(
            "t",
            10.0,
            Matrix3::identity(),
            Geometry::Polytope {
                faces: faces
                    .iter()
                    .map(|f| (Vector3::new(f[0], f[1], f[2]), f[3]))
                    .collect(),
            },
        )
    }

    #[test]
    fn polytopes_must_be_closed_and_hold_their_com() {
        let cube = [
            [1.0, 0.0, 0.0, 0.5],
            [-1.0, 0.0, 0.0, 0.5],
            [0.0, 1.0, 0.0, 0.5],
            [0.0, -1.0, 0.0, 0.5],
            [0.0, 0.0, 1.0, 0.5],
            [0.0, 0.0, -1.0, 0.5],
        ];
        assert!(poly(&cube).is_ok());
        let tetra = [
            [1.0, 1.0, 1.0, 0.3],
            [-1.0, -1.0, 1.0, 0.3],
            [-1.0, 1.0, -1.0, 0.3],
            [1.0, -1.0, -1.0, 0.3],
        ];
        assert!(poly(&tetra).is_ok());
        // Open along -z: five faces of the cube.
        let e = poly(&cube[..5]).unwrap_err().to_string();
        assert!(e.contains("at least 4") || e.contains("unbounded"), "{e}");
        let mut open = cube.to_vec();
        open[5] = [0.0, 1.0, 0.0, 0.6];
        let e = poly(&open).unwrap_err().to_string();
        assert!(e.contains("unbounded") && e.contains("-1.000"), "{e}");
        // Empty / CoM outside: a face at d < 0.
        let mut off = cube.to_vec();
        off[0][3] = -0.1;
        assert!(poly(&off).unwrap_err().to_string().contains("origin"));
    }
}
