//! The scene of a run frame by frame, projected to 2D (metres): base and target as boxes, the
//! arm as a polyline through the joints, the target's body axes, the tip, the contact force.
//! Planar runs are seen along the inertial z axis; spatial ones through a fixed orthographic
//! camera. Shared by the GIF ([`crate::anim`]) and the HTML replay ([`crate::replay`]).

use crate::VizError;
use crate::trace::Trace;
use detumble_core::algo::kinematics;
use detumble_core::target::Geometry;
use detumble_core::{BodyInertia, ChaserData, ChaserState};
use detumble_io::scenario::Scenario;
use nalgebra::{DVector, Matrix3, Quaternion, UnitQuaternion, Vector3};

/// 2D point, m.
pub type P2 = [f64; 2];

/// An orthographic camera: screen axes in the inertial frame.
#[derive(Debug, Clone, Copy)]
pub struct Camera {
    /// Screen right.
    pub right: Vector3<f64>,
    /// Screen up.
    pub up: Vector3<f64>,
}

impl Camera {
    /// Looking down the inertial z axis (x right, y up).
    pub fn top() -> Self {
        Self {
            right: Vector3::x(),
            up: Vector3::y(),
        }
    }
    /// A fixed oblique view for spatial runs.
    pub fn oblique() -> Self {
        let toward_viewer = Vector3::new(0.5, -1.0, 0.8).normalize();
        let right = Vector3::z().cross(&toward_viewer).normalize();
        Self {
            right,
            up: toward_viewer.cross(&right),
        }
    }
    /// Projects a point.
    pub fn p(&self, v: &Vector3<f64>) -> P2 {
        [self.right.dot(v), self.up.dot(v)]
    }
}

/// One frame.
#[derive(Debug, Clone)]
pub struct Frame {
    /// Time, s.
    pub t: f64,
    /// Controller phase.
    pub phase: String,
    /// Base outline (convex polygon).
    pub base: Vec<P2>,
    /// Arm polyline: base CoM, joint points, tip.
    pub arm: Vec<P2>,
    /// Target outline (convex polygon).
    pub target: Vec<P2>,
    /// Target edges, drawn over the outline in the oblique view (empty in the top view, where
    /// the outline says it all).
    pub target_edges: Vec<[P2; 2]>,
    /// Base edges (as the target's).
    pub base_edges: Vec<[P2; 2]>,
    /// Target CoM and the ends of its body axes x, y, z.
    pub target_axes: [P2; 4],
    /// Tip point.
    pub tip: P2,
    /// Contact point and the end of the force-on-target arrow (when in contact).
    pub contact: Option<(P2, P2)>,
    /// Push λ, N.
    pub lambda: f64,
    /// Target |ω|, rad/s.
    pub spin: f64,
}

/// All frames plus what is fixed over the run.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Frames in time order.
    pub frames: Vec<Frame>,
    /// View bounds [xmin, xmax, ymin, ymax], m.
    pub bounds: [f64; 4],
    /// Top view (planar run).
    pub planar: bool,
}

fn hull(mut pts: Vec<P2>) -> Vec<P2> {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup_by(|a, b| (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12);
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: P2, a: P2, b: P2| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let mut lower: Vec<P2> = Vec::new();
    for p in &pts {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], *p) <= 0.0 {
            lower.pop();
        }
        lower.push(*p);
    }
    let mut upper: Vec<P2> = Vec::new();
    for p in pts.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], *p) <= 0.0 {
            upper.pop();
        }
        upper.push(*p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// Half extents of the uniform box with this mass and inertia (for drawing a body that has no
/// shape of its own).
pub fn equivalent_box(b: &BodyInertia) -> Vector3<f64> {
    let (ix, iy, iz) = (b.inertia[(0, 0)], b.inertia[(1, 1)], b.inertia[(2, 2)]);
    let side = |a: f64, c: f64, d: f64| (6.0 * (c + d - a) / b.mass).max(1e-4).sqrt() / 2.0;
    Vector3::new(side(ix, iy, iz), side(iy, ix, iz), side(iz, ix, iy))
}

fn box_corners(half: &Vector3<f64>) -> Vec<Vector3<f64>> {
    let mut v = Vec::with_capacity(8);
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                v.push(Vector3::new(sx * half.x, sy * half.y, sz * half.z));
            }
        }
    }
    v
}

/// Face planes `(n, d)` of the box with these half extents.
fn box_faces(half: &Vector3<f64>) -> Vec<(Vector3<f64>, f64)> {
    (0..3)
        .flat_map(|k| {
            let e = Vector3::ith(k, 1.0);
            [(e, half[k]), (-e, half[k])]
        })
        .collect()
}

/// Edges of a convex polytope as vertex index pairs: two vertices bound an edge when they lie
/// on two common faces (the segment between them is then on both planes).
pub fn polytope_edges(
    vertices: &[Vector3<f64>],
    faces: &[(Vector3<f64>, f64)],
) -> Vec<(usize, usize)> {
    let scale = vertices.iter().map(|v| v.norm()).fold(1e-9, f64::max);
    let on: Vec<Vec<usize>> = vertices
        .iter()
        .map(|v| {
            (0..faces.len())
                .filter(|&f| (faces[f].0.dot(v) - faces[f].1).abs() <= 1e-9 * scale)
                .collect()
        })
        .collect();
    let mut out = Vec::new();
    for i in 0..vertices.len() {
        for j in i + 1..vertices.len() {
            if (vertices[i] - vertices[j]).norm() <= 1e-9 * scale {
                continue;
            }
            if on[i].iter().filter(|f| on[j].contains(f)).count() >= 2 {
                out.push((i, j));
            }
        }
    }
    out
}

/// Vertices of a convex polytope `{x : n_f · x ≤ d_f}` (every triple of planes, kept if inside).
pub fn polytope_vertices(faces: &[(Vector3<f64>, f64)]) -> Vec<Vector3<f64>> {
    let mut out = Vec::new();
    for i in 0..faces.len() {
        for j in i + 1..faces.len() {
            for k in j + 1..faces.len() {
                let m = Matrix3::from_rows(&[
                    faces[i].0.transpose(),
                    faces[j].0.transpose(),
                    faces[k].0.transpose(),
                ]);
                let Some(inv) = m.try_inverse() else { continue };
                let x = inv * Vector3::new(faces[i].1, faces[j].1, faces[k].1);
                if faces.iter().all(|(n, d)| n.dot(&x) <= d + 1e-9) {
                    out.push(x);
                }
            }
        }
    }
    out
}

/// Whether a run stays in the x-y plane (top view).
fn is_planar(sc: &Scenario, tr: &Trace) -> bool {
    if let Some(t) = &sc.controller.task {
        return t.mode == detumble_core::control::config::TaskMode::Planar;
    }
    let flat = |name: &str| {
        tr.series
            .col(name)
            .is_ok_and(|v| v.iter().all(|x| x.abs() < 1e-6))
    };
    flat("omega_t_w_x_rad_s")
        && flat("omega_t_w_y_rad_s")
        && flat("omega_b_w_x_rad_s")
        && flat("omega_b_w_y_rad_s")
}

fn quat(tr: &Trace, prefix: &str, i: usize) -> UnitQuaternion<f64> {
    let c = |a: &str| tr.col(&format!("{prefix}_{a}"))[i];
    UnitQuaternion::from_quaternion(Quaternion::new(c("w"), c("x"), c("y"), c("z")))
}

fn v3(tr: &Trace, prefix: &str, suffix: &str, i: usize) -> Vector3<f64> {
    let [x, y, z] = tr.xyz(prefix, suffix);
    Vector3::new(x[i], y[i], z[i])
}

/// Frames of a run, at most `max_frames`, evenly spaced in time.
pub fn frames(tr: &Trace, sc: &Scenario, max_frames: usize) -> Result<Scene, VizError> {
    let model = &sc.model.chaser;
    let n = model.n();
    if tr.n_joints != n {
        return Err(VizError::Input(format!(
            "the run has {} joints, the scenario's chaser {n}",
            tr.n_joints
        )));
    }
    let planar = is_planar(sc, tr);
    let cam = if planar {
        Camera::top()
    } else {
        Camera::oblique()
    };
    let rows = tr.series.rows;
    if rows == 0 {
        return Err(VizError::Input("timeseries.csv has no rows".into()));
    }
    let stride = rows.div_ceil(max_frames.max(1)).max(1);
    let base_half = equivalent_box(&model.base);
    let base_corners = box_corners(&base_half);
    let (target_local, target_faces) = match &sc.model.target.geometry {
        Geometry::Box { half } => (box_corners(half), box_faces(half)),
        Geometry::Polytope { faces } => (polytope_vertices(faces), faces.clone()),
    };
    let (base_pairs, target_pairs) = if planar {
        (Vec::new(), Vec::new())
    } else {
        (
            polytope_edges(&base_corners, &box_faces(&base_half)),
            polytope_edges(&target_local, &target_faces),
        )
    };
    let edges = |pairs: &[(usize, usize)], pts: &[P2]| -> Vec<[P2; 2]> {
        pairs.iter().map(|&(a, b)| [pts[a], pts[b]]).collect()
    };
    let axis_len = target_local.iter().map(|v| v.norm()).fold(0.3, f64::max) * 0.9;
    let lam_col = tr.push_n();
    let max_lam = lam_col.iter().copied().fold(0.0, f64::max);
    let force_scale = if max_lam > 0.0 { 0.5 / max_lam } else { 0.0 };
    let mut data = ChaserData::new(model);
    let mut state = ChaserState::zeros(model);
    let mut out = Vec::new();
    let mut idx: Vec<usize> = (0..rows).step_by(stride).collect();
    if idx.last() != Some(&(rows - 1)) {
        idx.push(rows - 1);
    }
    for i in idx {
        state.r_b_w = v3(tr, "r_b_w", "_m", i);
        state.quat_b_w = quat(tr, "quat_b_w", i);
        state.q = DVector::from_fn(n, |k, _| tr.col(&format!("q_{}_rad", k + 1))[i]);
        kinematics::forward_kinematics(model, &mut data, &state);
        let rb = *state.quat_b_w.to_rotation_matrix().matrix();
        let base_px: Vec<P2> = base_corners
            .iter()
            .map(|c| cam.p(&(state.r_b_w + rb * c)))
            .collect();
        let base_edges = edges(&base_pairs, &base_px);
        let base = hull(base_px);
        let mut arm = vec![cam.p(&state.r_b_w)];
        arm.extend((1..=n).map(|k| cam.p(&data.origin_w[k])));
        arm.push(cam.p(&data.tip_pos_w));
        let rt = v3(tr, "r_t_w", "_m", i);
        let at = *quat(tr, "quat_t_w", i).to_rotation_matrix().matrix();
        let target_px: Vec<P2> = target_local.iter().map(|c| cam.p(&(rt + at * c))).collect();
        let target_edges = edges(&target_pairs, &target_px);
        let target = hull(target_px);
        let axes = [
            cam.p(&rt),
            cam.p(&(rt + at * Vector3::x() * axis_len)),
            cam.p(&(rt + at * Vector3::y() * axis_len)),
            cam.p(&(rt + at * Vector3::z() * axis_len)),
        ];
        let lam = lam_col[i];
        let contact = (lam > 0.0).then(|| {
            let c = v3(tr, "p_c_w", "_m", i);
            let f = v3(tr, "f_c_w", "_n", i);
            (cam.p(&c), cam.p(&(c + f * force_scale)))
        });
        let w = v3(tr, "omega_t_w", "_rad_s", i);
        out.push(Frame {
            t: tr.t()[i],
            phase: tr.series.phase.get(i).cloned().unwrap_or_default(),
            base,
            arm,
            target,
            target_edges,
            base_edges,
            target_axes: axes,
            tip: cam.p(&data.tip_pos_w),
            contact,
            // λ ≥ 0 by the contact law; adding 0.0 turns a logged -0.0 into 0.00 on screen.
            lambda: lam.max(0.0) + 0.0,
            spin: w.norm(),
        });
    }
    let mut b = [
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for f in &out {
        for p in f
            .base
            .iter()
            .chain(&f.arm)
            .chain(&f.target)
            .chain(f.target_axes.iter())
        {
            b[0] = b[0].min(p[0]);
            b[1] = b[1].max(p[0]);
            b[2] = b[2].min(p[1]);
            b[3] = b[3].max(p[1]);
        }
    }
    let pad = 0.08 * (b[1] - b[0]).max(b[3] - b[2]).max(0.5);
    Ok(Scene {
        frames: out,
        bounds: [b[0] - pad, b[1] + pad, b[2] - pad, b[3] + pad],
        planar,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_box_corners_is_a_rectangle_from_the_top() {
        let c = box_corners(&Vector3::new(0.5, 0.4, 0.3));
        let h = hull(c.iter().map(|v| Camera::top().p(v)).collect());
        assert_eq!(h.len(), 4);
    }

    #[test]
    fn polytope_vertices_of_a_cube() {
        let faces: Vec<(Vector3<f64>, f64)> = [
            Vector3::x(),
            -Vector3::x(),
            Vector3::y(),
            -Vector3::y(),
            Vector3::z(),
            -Vector3::z(),
        ]
        .into_iter()
        .map(|n| (n, 1.0))
        .collect();
        assert_eq!(polytope_vertices(&faces).len(), 8);
    }

    #[test]
    fn a_box_has_twelve_edges_of_the_right_lengths() {
        let half = Vector3::new(0.5, 0.4, 0.3);
        let v = box_corners(&half);
        let e = polytope_edges(&v, &box_faces(&half));
        assert_eq!(e.len(), 12);
        let mut lengths: Vec<f64> = e.iter().map(|&(a, b)| (v[a] - v[b]).norm()).collect();
        lengths.sort_by(f64::total_cmp);
        for (k, want) in [0.6, 0.8, 1.0].iter().enumerate() {
            for l in &lengths[4 * k..4 * k + 4] {
                assert!((l - want).abs() < 1e-12, "{lengths:?}");
            }
        }
    }

    #[test]
    fn a_tetrahedron_has_six_edges() {
        let faces: Vec<(Vector3<f64>, f64)> = [
            Vector3::new(1.0, 1.0, 1.0),
            Vector3::new(-1.0, -1.0, 1.0),
            Vector3::new(-1.0, 1.0, -1.0),
            Vector3::new(1.0, -1.0, -1.0),
        ]
        .into_iter()
        .map(|n| (n.normalize(), 0.5))
        .collect();
        let v = polytope_vertices(&faces);
        assert_eq!(v.len(), 4);
        assert_eq!(polytope_edges(&v, &faces).len(), 6);
    }

    #[test]
    fn equivalent_box_recovers_a_box() {
        let (a, b, c) = (1.0f64, 0.8, 0.6);
        let m = 150.0;
        let i = Matrix3::from_diagonal(&Vector3::new(
            m * (b * b + c * c) / 12.0,
            m * (a * a + c * c) / 12.0,
            m * (a * a + b * b) / 12.0,
        ));
        let h = equivalent_box(&BodyInertia {
            mass: m,
            com: Vector3::zeros(),
            inertia: i,
        });
        assert!((h - Vector3::new(0.5, 0.4, 0.3)).norm() < 1e-12);
    }
}
