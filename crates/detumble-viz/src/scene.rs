//! The scene of a run frame by frame, projected to 2D (metres): base and target as boxes, the
//! arm as a polyline through the joints, the target's body axes, the tip, the contact force.
//! Planar runs are seen along the inertial z axis; spatial ones through a fixed orthographic
//! camera. Shared by the GIF ([`crate::anim`]) and the HTML replay ([`crate::replay`]).

use crate::VizError;
use crate::text::elide;
use crate::trace::Trace;
use detumble_core::algo::kinematics;
use detumble_core::target::Geometry;
use detumble_core::{ChaserData, ChaserState};
use detumble_io::scenario::Scenario;
use nalgebra::{DVector, Quaternion, UnitQuaternion, Vector3};

use crate::shape::{box_corners, box_faces, hull};
pub use crate::shape::{equivalent_box, polytope_edges, polytope_vertices};

/// Longest phase label shown, characters (a run's phases are short words).
pub const MAX_PHASE_CHARS: usize = 24;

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
        // The last row is always shown; when the strided rows already fill the budget, it
        // takes the place of the last of them, so there are never more than `max_frames`.
        if idx.len() >= max_frames.max(1) {
            idx.pop();
        }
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
            phase: elide(
                tr.series.phase.get(i).map_or("", String::as_str),
                MAX_PHASE_CHARS,
            ),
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
            // A NaN, infinite or absurdly far point (of a degenerate run) cannot be drawn
            // usefully, so it must not stretch the view (nor overflow its padding) either.
            if p.iter().all(|v| v.abs() < 1e100) {
                b[0] = b[0].min(p[0]);
                b[1] = b[1].max(p[0]);
                b[2] = b[2].min(p[1]);
                b[3] = b[3].max(p[1]);
            }
        }
    }
    if !(b[0] <= b[1] && b[2] <= b[3]) {
        b = [-1.0, 1.0, -1.0, 1.0];
    }
    let pad = 0.08 * (b[1] - b[0]).max(b[3] - b[2]).max(0.5);
    Ok(Scene {
        frames: out,
        bounds: [b[0] - pad, b[1] + pad, b[2] - pad, b[3] + pad],
        planar,
    })
}
