//! Contact-point selection for 3D detumbling (method-3d.md §1-2): the target's faces as
//! polygons, the braking power and efficiency of a push at a point, the best point of a face,
//! the candidate faces seen from the chaser, and the torque-free prediction of the target's
//! attitude and body rate over the approach, so candidates are judged where the target will be.
//!
//! Owns selection geometry and the target's torque-free prediction only. It must not hold
//! controller state or phases (SELECT/APPROACH/PUSH belong to the controller) and must not touch
//! the world's integrator: the prediction is the controller's model of the target, stepped here
//! with its own RK4 on the body-frame Euler equations (renormalising the quaternion at each
//! stage, as the world does), so it agrees with the world to the integration error only.
//! Hand-written because no crate does this: it is a few lines of rigid-body mechanics on top of
//! nalgebra, and it must follow this project's conventions (`τ_u = p × (−n)`, target frame at
//! the CoM, `n·x ≤ d` inside).
//!
//! Per-sample functions ([`best_point_on_face`], [`select`], [`TorqueFree::predict`]) allocate
//! nothing (fixed-size sample buffer of [`MAX_GRID`]²); [`faces`] allocates and runs once per
//! geometry. Polytope faces are exact polygons (vertices from intersecting face planes).

use crate::state::ChaserState;
use crate::target::{Geometry, TargetModel};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector2, Vector3};

/// Largest grid side of the face sampling (the sample buffer is `MAX_GRID²` long).
pub const MAX_GRID: usize = 21;

/// One planar convex face of the target, target frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Face {
    /// Index in its geometry: box `+x, −x, +y, −y, +z, −z`; polytope: index in `faces`.
    pub index: usize,
    /// Outward unit normal.
    pub normal_t: Vector3<f64>,
    /// Centre of the face's bounding rectangle in `(u, v)`, on the face plane (box: face centre), m.
    pub centre_t: Vector3<f64>,
    /// First in-plane unit axis.
    pub u_t: Vector3<f64>,
    /// Second in-plane unit axis, `u × v = n`.
    pub v_t: Vector3<f64>,
    /// Half sizes of the bounding rectangle along `u`, `v` (box: the face's half sizes), m.
    pub half: Vector2<f64>,
    /// Polygon vertices `(u, v)` relative to `centre_t`, counter-clockwise about `normal_t`, m.
    pub vertices: Vec<Vector2<f64>>,
}

impl Face {
    /// The target-frame point at in-plane coordinates `uv`.
    pub fn point_t(&self, uv: &Vector2<f64>) -> Vector3<f64> {
        self.centre_t + self.u_t * uv.x + self.v_t * uv.y
    }

    /// Distance from an in-plane point to the nearest edge line, positive inside, m.
    pub fn edge_distance(&self, uv: &Vector2<f64>) -> f64 {
        let n = self.vertices.len();
        (0..n)
            .map(|i| {
                let (a, b) = (self.vertices[i], self.vertices[(i + 1) % n]);
                let e = (b - a).normalize();
                e.x * (uv.y - a.y) - e.y * (uv.x - a.x)
            })
            .fold(f64::INFINITY, f64::min)
    }
}

/// The faces of a geometry (allocates; call once per geometry). Polytope planes that bound no
/// face of positive area (redundant planes) are skipped; on an unbounded polytope a face is the
/// hull of its finite vertices, so a subset of the true face.
pub fn faces(geometry: &Geometry) -> Vec<Face> {
    match geometry {
        Geometry::Box { half } => (0..6)
            .map(|k| {
                let (i, s) = (k / 2, if k % 2 == 0 { 1.0 } else { -1.0 });
                let (j, l) = ((i + 1) % 3, (i + 2) % 3);
                // (u, v) = (e_j, e_l) on + faces, swapped on − faces, so that u × v = n.
                let (a, b) = if s > 0.0 { (j, l) } else { (l, j) };
                let h = Vector2::new(half[a], half[b]);
                Face {
                    index: k,
                    normal_t: Vector3::ith(i, s),
                    centre_t: Vector3::ith(i, s * half[i]),
                    u_t: Vector3::ith(a, 1.0),
                    v_t: Vector3::ith(b, 1.0),
                    half: h,
                    vertices: [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                        .iter()
                        .map(|&(x, y)| Vector2::new(x * h.x, y * h.y))
                        .collect(),
                }
            })
            .collect(),
        Geometry::Polytope { faces } => (0..faces.len())
            .filter_map(|i| polytope_face(faces, i))
            .collect(),
    }
}

/// Face `i` of `{x : n_k·x ≤ d_k}`: vertices where it meets two other planes inside all others.
fn polytope_face(planes: &[(Vector3<f64>, f64)], i: usize) -> Option<Face> {
    let scale = planes.iter().fold(1.0_f64, |s, (_, d)| s.max(d.abs()));
    let tol = 1e-9 * scale;
    let (n, d) = planes[i];
    let mut pts: Vec<Vector3<f64>> = Vec::new();
    for j in 0..planes.len() {
        for k in j + 1..planes.len() {
            if j == i || k == i {
                continue;
            }
            let m = Matrix3::from_rows(&[n, planes[j].0, planes[k].0].map(|r| r.transpose()));
            // Unit normals: |det| measures how well the three planes cross (0: an edge or none).
            let Some(mi) = m.try_inverse().filter(|_| m.determinant().abs() > 1e-10) else {
                continue;
            };
            let x = mi * Vector3::new(d, planes[j].1, planes[k].1);
            let inside = planes.iter().all(|(nl, dl)| nl.dot(&x) <= dl + tol);
            if inside && pts.iter().all(|p| (p - x).norm() > tol) {
                pts.push(x);
            }
        }
    }
    // In-plane basis from the coordinate axis least aligned with n.
    let e = Vector3::ith(n.iamin(), 1.0);
    let u = (e - n * n.dot(&e)).normalize();
    let v = n.cross(&u);
    let mut uv: Vec<Vector2<f64>> = pts
        .iter()
        .map(|p| Vector2::new(u.dot(p), v.dot(p)))
        .collect();
    let c = uv.iter().sum::<Vector2<f64>>() / uv.len().max(1) as f64;
    uv.sort_by(|a, b| {
        (a.y - c.y)
            .atan2(a.x - c.x)
            .total_cmp(&(b.y - c.y).atan2(b.x - c.x))
    });
    let area: f64 = (0..uv.len())
        .map(|k| uv[k].perp(&uv[(k + 1) % uv.len()]) / 2.0)
        .sum();
    if uv.len() < 3 || area <= tol * scale {
        return None;
    }
    let lo = uv
        .iter()
        .fold(Vector2::repeat(f64::INFINITY), |a, p| a.inf(p));
    let hi = uv
        .iter()
        .fold(Vector2::repeat(f64::NEG_INFINITY), |a, p| a.sup(p));
    let mid = (lo + hi) / 2.0;
    Some(Face {
        index: i,
        normal_t: n,
        centre_t: n * d + u * mid.x + v * mid.y,
        u_t: u,
        v_t: v,
        half: (hi - lo) / 2.0,
        vertices: uv.iter().map(|p| p - mid).collect(),
    })
}

/// Torque on the target per newton of push at `p_t` on a face with outward normal `n_t`:
/// `τ_u = p × (−n)` (the same as [`super::task::TaskFrame::torque_per_newton_t`]).
pub fn torque_per_newton_t(p_t: &Vector3<f64>, n_t: &Vector3<f64>) -> Vector3<f64> {
    p_t.cross(&(-n_t))
}

/// Braking power per unit push `b = −ω·τ_u` (W/N, > 0 brakes) and efficiency
/// `η = b / (|ω| |τ_u|)` ∈ [−1, 1] (0 where `ω` or `τ_u` vanishes), with `τ_u`.
pub fn braking(
    omega_t: &Vector3<f64>,
    p_t: &Vector3<f64>,
    n_t: &Vector3<f64>,
) -> (f64, f64, Vector3<f64>) {
    let tau_u = torque_per_newton_t(p_t, n_t);
    let (b, eta) = braking_with(omega_t, omega_t.norm(), &tau_u, tau_u.norm());
    (b, eta, tau_u)
}

/// [`braking`] for a `τ_u` and norms already at hand: `(b, η)`.
#[inline]
pub(crate) fn braking_with(
    omega_t: &Vector3<f64>,
    omega_norm: f64,
    tau_u: &Vector3<f64>,
    tau_norm: f64,
) -> (f64, f64) {
    let b = -omega_t.dot(tau_u);
    let scale = omega_norm * tau_norm;
    (b, if scale > 1e-300 { b / scale } else { 0.0 })
}

/// What the selection asks of a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelectParams {
    /// Smallest acceptable braking efficiency η (method-3d.md §3: e.g. 0.3).
    pub eta_min: f64,
    /// Least distance from the point to every face edge, m (max of 5 cm and the tip radius).
    pub edge_margin: f64,
    /// Samples per side of the shrunk face, 1..=[`MAX_GRID`] (odd keeps the centre lines).
    pub grid: usize,
}

impl Default for SelectParams {
    fn default() -> Self {
        Self {
            eta_min: 0.3,
            edge_margin: 0.05,
            grid: 11,
        }
    }
}

/// A contact point chosen on a face, target frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// [`Face::index`] of its face.
    pub face: usize,
    /// Contact point relative to the target CoM, m.
    pub p_t: Vector3<f64>,
    /// Outward unit normal.
    pub n_t: Vector3<f64>,
    /// Braking power per unit push `−ω·τ_u`, W/N.
    pub b: f64,
    /// Braking efficiency η.
    pub eta: f64,
    /// Torque per newton `p × (−n)`, m.
    pub tau_u_t: Vector3<f64>,
}

/// Best point of a face for the body rate `omega_t`: samples the face shrunk by the edge margin on
/// a `grid × grid` lattice, keeps points with `b > 0`, `η ≥ eta_min` and `accept(p_t)`, and returns
/// the one with the largest `b` (ties: largest η). `accept` is called in that order, best first,
/// until it says yes, so an expensive reachability test runs on few points.
pub fn best_point_on_face(
    face: &Face,
    omega_t: &Vector3<f64>,
    params: &SelectParams,
    accept: &dyn Fn(&Vector3<f64>) -> bool,
) -> Option<Candidate> {
    best_point_within(face, omega_t, params, None, accept)
}

/// A disc in a face's `(u, v)` outside which no point is reachable (a bound from the caller's
/// [`Reach`]; points outside it are not ranked or asked).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    /// Centre, m.
    pub centre: Vector2<f64>,
    /// Squared radius with the caller's rounding margin in it (negative: nothing inside), m².
    pub radius2: f64,
}

impl Disc {
    /// Whether `uv` lies outside.
    #[inline]
    pub fn excludes(&self, uv: &Vector2<f64>) -> bool {
        (uv - self.centre).norm_squared() > self.radius2
    }
}

/// [`best_point_on_face`] skipping the points outside `disc`.
pub(crate) fn best_point_within(
    face: &Face,
    omega_t: &Vector3<f64>,
    params: &SelectParams,
    disc: Option<Disc>,
    accept: &dyn Fn(&Vector3<f64>) -> bool,
) -> Option<Candidate> {
    let mut buf = [(0.0, 0.0, Vector2::zeros()); MAX_GRID * MAX_GRID];
    let mut len = 0;
    for_each_lattice_point(face, params, |uv| {
        if disc.is_some_and(|d| d.excludes(&uv)) {
            return;
        }
        let (b, eta, _) = braking(omega_t, &face.point_t(&uv), &face.normal_t);
        if b > 0.0 && eta >= params.eta_min {
            buf[len] = (b, eta, uv);
            len += 1;
        }
    });
    pick(&mut buf[..len], face, accept)
}

/// Calls `f` with the `(u, v)` of every point of the `grid × grid` lattice on the face shrunk
/// by the edge margin that keeps the margin to every edge, row by row (at most [`MAX_GRID`]²).
pub(crate) fn for_each_lattice_point(
    face: &Face,
    params: &SelectParams,
    mut f: impl FnMut(Vector2<f64>),
) {
    let n = params.grid.clamp(1, MAX_GRID);
    let span = face.half - Vector2::repeat(params.edge_margin);
    if span.x < 0.0 || span.y < 0.0 {
        return;
    }
    let at = |i: usize, s: f64| {
        if n == 1 {
            0.0
        } else {
            s * (2.0 * i as f64 / (n - 1) as f64 - 1.0)
        }
    };
    for i in 0..n {
        for j in 0..n {
            let uv = Vector2::new(at(i, span.x), at(j, span.y));
            // The tolerance lets the exact margin (box corners of the shrunk face) through.
            if face.edge_distance(&uv) >= params.edge_margin - 1e-12 {
                f(uv);
            }
        }
    }
}

/// `(b, η, (u, v))` of a face's braking points, best first (largest `b`, ties: largest η):
/// the first that `accept` takes, as a candidate.
pub(crate) fn pick(
    samples: &mut [(f64, f64, Vector2<f64>)],
    face: &Face,
    accept: &dyn Fn(&Vector3<f64>) -> bool,
) -> Option<Candidate> {
    samples.sort_unstable_by(|x, y| y.0.total_cmp(&x.0).then(y.1.total_cmp(&x.1)));
    samples.iter().find_map(|&(b, eta, uv)| {
        let p_t = face.point_t(&uv);
        accept(&p_t).then(|| Candidate {
            face: face.index,
            p_t,
            n_t: face.normal_t,
            b,
            eta,
            tau_u_t: torque_per_newton_t(&p_t, &face.normal_t),
        })
    })
}

/// Pose and rate of the target, as the prediction carries it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetMotion {
    /// CoM position, inertial, m.
    pub r_w: Vector3<f64>,
    /// CoM velocity, inertial, m/s.
    pub v_w: Vector3<f64>,
    /// Attitude, target frame → inertial (`A_t`).
    pub quat_w: UnitQuaternion<f64>,
    /// Angular velocity in the target frame, rad/s.
    pub omega_t: Vector3<f64>,
}

impl TargetMotion {
    /// From the world's target state (whose angular velocity is inertial).
    pub fn from_state(s: &ChaserState) -> Self {
        Self {
            r_w: s.r_b_w,
            v_w: s.v_b_w,
            quat_w: s.quat_b_w,
            omega_t: s.quat_b_w.inverse_transform_vector(&s.omega_b_w),
        }
    }
}

/// Whether a face's outward normal points toward the chaser point, `n_w · (r_tip − c) > 0`
/// (faces within 1e-9 rad of edge-on count as turned away: rounding must not decide).
pub fn faces_toward(face: &Face, motion: &TargetMotion, r_tip_w: &Vector3<f64>) -> bool {
    let r = r_tip_w - motion.r_w;
    (motion.quat_w * face.normal_t).dot(&r) > 1e-9 * r.norm()
}

/// The caller's reachability test of a contact: `(point_t, outward normal_t)` in the target
/// frame of the motion the selection is given (e.g. the arm's reach with the tip axis along
/// `−n`). In the target frame because it is asked of a hundred points per sample while SELECT
/// waits: the caller moves its one reference point into that frame instead of every point
/// out of it.
pub type Reachable<'a> = &'a dyn Reach;

/// A reachability test ([`Reachable`]): any `Fn(&point_t, &normal_t) -> bool` is one; a test
/// that can bound a whole face also says so, and the selection skips the faces it rules out.
pub trait Reach {
    /// Whether the point `p_t` with outward normal `n_t` (target frame) is reachable.
    fn reaches(&self, p_t: &Vector3<f64>, n_t: &Vector3<f64>) -> bool;

    /// A disc in `face`'s `(u, v)` outside which no point is reachable, or `None` (the
    /// default: no bound). It must be conservative: the selection skips what lies outside.
    fn face_disc(&self, _face: &Face) -> Option<Disc> {
        None
    }
}

impl<F: Fn(&Vector3<f64>, &Vector3<f64>) -> bool> Reach for F {
    fn reaches(&self, p_t: &Vector3<f64>, n_t: &Vector3<f64>) -> bool {
        self(p_t, n_t)
    }
}

/// The best candidate over all faces turned toward `r_tip_w` (largest `b`, ties: largest η) at
/// the given (predicted) motion, or `None` if no face has a point with `η ≥ eta_min` that
/// `reachable(point_t, normal_t)` accepts.
pub fn select(
    faces: &[Face],
    motion: &TargetMotion,
    r_tip_w: &Vector3<f64>,
    params: &SelectParams,
    reachable: Option<Reachable<'_>>,
) -> Option<Candidate> {
    best_over(
        faces,
        |f| f,
        motion,
        r_tip_w,
        reachable,
        |face, disc, accept| best_point_within(face, &motion.omega_t, params, disc, accept),
    )
}

/// The selection's rule over faces: the candidate of every face turned toward `r_tip_w` (its
/// points accepted by `reachable(point_t, normal_t)`), the best (largest `b`, ties: largest η).
pub(crate) fn best_over<T>(
    items: &[T],
    face_of: impl Fn(&T) -> &Face,
    motion: &TargetMotion,
    r_tip_w: &Vector3<f64>,
    reachable: Option<Reachable<'_>>,
    mut best_on: impl FnMut(&T, Option<Disc>, &dyn Fn(&Vector3<f64>) -> bool) -> Option<Candidate>,
) -> Option<Candidate> {
    items
        .iter()
        .filter(|it| faces_toward(face_of(it), motion, r_tip_w))
        .filter_map(|it| {
            let face = face_of(it);
            let disc = reachable.and_then(|r| r.face_disc(face));
            if disc.is_some_and(|d| d.radius2 < 0.0) {
                return None;
            }
            let n_t = face.normal_t;
            let accept = |p_t: &Vector3<f64>| reachable.is_none_or(|r| r.reaches(p_t, &n_t));
            best_on(it, disc, &accept)
        })
        .max_by(|x, y| x.b.total_cmp(&y.b).then(x.eta.total_cmp(&y.eta)))
}

/// Rigid-body rotation of the target (Euler's equations in the target frame), for prediction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueFree {
    /// Inertia about the CoM, target frame, kg m².
    pub inertia_t: Matrix3<f64>,
    inertia_inv_t: Matrix3<f64>,
}

impl TorqueFree {
    /// From an inertia about the CoM (target frame); `None` if it is not invertible.
    pub fn new(inertia_t: &Matrix3<f64>) -> Option<Self> {
        Some(Self {
            inertia_t: *inertia_t,
            inertia_inv_t: inertia_t.try_inverse()?,
        })
    }

    /// From a target model (its body's inertia; the target frame is at the CoM).
    pub fn of(target: &TargetModel) -> Option<Self> {
        Self::new(&target.body.base.inertia)
    }

    /// `ω̇ = I⁻¹ (τ − ω × I ω)`, target frame (τ = 0 for the torque-free motion).
    pub fn omega_dot_t(&self, omega_t: &Vector3<f64>, torque_t: &Vector3<f64>) -> Vector3<f64> {
        self.inertia_inv_t * (torque_t - omega_t.cross(&(self.inertia_t * omega_t)))
    }

    /// One RK4 step of `h` seconds of attitude (`q̇ = ½ q ⊗ [0, ω_t]`) and body rate under a
    /// torque fixed in the target frame, renormalising the quaternion at every stage.
    pub fn step(&self, m: &mut TargetMotion, torque_t: &Vector3<f64>, h: f64) {
        let (q0, w0) = (*m.quat_w.quaternion(), m.omega_t);
        let zero = Quaternion::new(0.0, 0.0, 0.0, 0.0);
        let (mut kq, mut kw, mut dq, mut dw) = (zero, Vector3::zeros(), zero, Vector3::zeros());
        for (a, weight) in [(0.0, 1.0), (0.5, 2.0), (0.5, 2.0), (1.0, 1.0)] {
            let q = UnitQuaternion::from_quaternion(q0 + kq * (a * h)).into_inner();
            let w = w0 + kw * (a * h);
            kq = q * Quaternion::from_parts(0.0, w) * 0.5;
            kw = self.omega_dot_t(&w, torque_t);
            dq += kq * weight;
            dw += kw * weight;
        }
        m.quat_w = UnitQuaternion::from_quaternion(q0 + dq * (h / 6.0));
        m.omega_t = w0 + dw * (h / 6.0);
        m.r_w += m.v_w * h;
    }

    /// The torque-free motion `horizon` seconds ahead (steps of at most `dt_max`; the CoM moves
    /// at constant velocity). Evaluate candidates at the expected touch-down time with this.
    pub fn predict(&self, m: &TargetMotion, horizon: f64, dt_max: f64) -> TargetMotion {
        let mut out = *m;
        if horizon > 0.0 && dt_max > 0.0 {
            let steps = (horizon / dt_max).ceil().max(1.0) as usize;
            for _ in 0..steps {
                self.step(&mut out, &Vector3::zeros(), horizon / steps as f64);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::task::TaskFrame;
    use approx::assert_relative_eq;
    use std::cell::Cell;

    const HALF: [f64; 3] = [0.6, 0.5, 0.4];
    const ANY: &dyn Fn(&Vector3<f64>) -> bool = &|_| true;

    fn box_faces() -> Vec<Face> {
        faces(&Geometry::Box {
            half: Vector3::from(HALF),
        })
    }

    /// The box as planes, with its (+x, +y, +z) corner cut by `x + y + z = 1.2` when `cut`.
    fn planes(cut: bool) -> Vec<(Vector3<f64>, f64)> {
        let side = |k: usize| (Vector3::ith(k / 2, 1.0 - 2.0 * (k % 2) as f64), HALF[k / 2]);
        let corner = (Vector3::repeat(1.0).normalize(), 1.2 / 3f64.sqrt());
        (0..6).map(side).chain(cut.then_some(corner)).collect()
    }

    fn area(f: &Face) -> f64 {
        let v = &f.vertices;
        (0..v.len())
            .map(|k| v[k].perp(&v[(k + 1) % v.len()]) / 2.0)
            .sum()
    }

    fn motion(quat_w: UnitQuaternion<f64>, omega_t: Vector3<f64>) -> TargetMotion {
        let z = Vector3::zeros();
        TargetMotion {
            r_w: z,
            v_w: z,
            quat_w,
            omega_t,
        }
    }

    fn tumbler() -> TorqueFree {
        TorqueFree::new(&Matrix3::from_diagonal(&Vector3::new(25.0, 34.0, 41.0))).unwrap()
    }

    fn energy(tf: &TorqueFree, w: &Vector3<f64>) -> f64 {
        0.5 * w.dot(&(tf.inertia_t * w))
    }

    #[test]
    fn box_faces_match_the_planes_and_a_cut_corner_gives_a_triangle() {
        let poly = faces(&Geometry::Polytope {
            faces: planes(false),
        });
        for (b, p) in box_faces().iter().zip(&poly) {
            assert_relative_eq!(b.u_t.cross(&b.v_t), b.normal_t);
            assert_relative_eq!(p.u_t.cross(&p.v_t), p.normal_t, epsilon = 1e-15);
            assert_relative_eq!(b.centre_t, p.centre_t, epsilon = 1e-12);
            assert_relative_eq!(area(b), area(p), epsilon = 1e-12);
            assert!(area(b) > 0.0 && area(p) > 0.0, "counter-clockwise about n");
            assert_relative_eq!(b.edge_distance(&Vector2::zeros()), b.half.min());
            for v in &b.vertices {
                let x = b.point_t(v);
                assert!(x.iter().zip(HALF).all(|(c, h)| (c.abs() - h).abs() < 1e-15));
                assert!(p.vertices.iter().any(|w| (p.point_t(w) - x).norm() < 1e-12));
            }
        }
        let ps = planes(true);
        let fs = faces(&Geometry::Polytope { faces: ps.clone() });
        let counts: Vec<usize> = fs.iter().map(|f| f.vertices.len()).collect();
        assert_eq!((poly.len(), counts), (6, vec![5, 4, 5, 4, 5, 4, 3]));
        for f in &fs {
            assert!(
                area(f) > 0.0,
                "face {} is not counter-clockwise about n",
                f.index
            );
            for x in f.vertices.iter().map(|v| f.point_t(v)) {
                assert!(ps.iter().all(|(n, d)| n.dot(&x) <= d + 1e-12));
                assert_relative_eq!(x.dot(&f.normal_t), ps[f.index].1, epsilon = 1e-12);
            }
        }
        // The cut: triangle (0.6, 0.5, 0.1), (0.6, 0.2, 0.4), (0.3, 0.5, 0.4), area 0.09·√3/2.
        assert_relative_eq!(area(&fs[6]), 0.045 * 3f64.sqrt(), epsilon = 1e-12);
    }

    /// method-3d.md §2: a spin about z (parallel to the x faces) is braked with η = 1 at the
    /// point of the +x face toward −(ω × n) = −y, at the edge margin; on −x the side flips.
    #[test]
    fn principal_spin_parallel_to_a_face_gives_eta_one_at_the_margin() {
        let (fs, prm) = (box_faces(), SelectParams::default());
        let w = Vector3::new(0.0, 0.0, 0.1);
        let c = best_point_on_face(&fs[0], &w, &prm, ANY).unwrap();
        assert_relative_eq!(c.eta, 1.0, epsilon = 1e-12);
        assert_relative_eq!(c.p_t, Vector3::new(0.6, -(0.5 - prm.edge_margin), 0.0));
        assert!((c.p_t - fs[0].centre_t).dot(&-w.cross(&c.n_t)) > 0.0);
        assert_relative_eq!(c.b, 0.1 * 0.45, epsilon = 1e-15);
        let c = best_point_on_face(&fs[1], &w, &prm, ANY).unwrap();
        assert_relative_eq!(c.p_t, Vector3::new(-0.6, 0.45, 0.0));
        assert_relative_eq!(c.tau_u_t, Vector3::new(0.0, 0.0, -0.45), epsilon = 1e-15);
    }

    #[test]
    fn face_whose_every_point_is_below_eta_min_gives_none() {
        let (fs, prm) = (box_faces(), SelectParams::default());
        // Mostly about the +z normal: on +z, η ≤ |ω × n| / |ω| = 0.05 < 0.3.
        let w = Vector3::new(0.01, 0.0, 0.2);
        assert!(best_point_on_face(&fs[4], &w, &prm, ANY).is_none());
        assert!(best_point_on_face(&fs[0], &w, &prm, ANY).is_some());
        let lax = SelectParams {
            eta_min: 0.01,
            ..prm
        };
        assert!(best_point_on_face(&fs[4], &w, &lax, ANY).is_some());
    }

    #[test]
    fn chosen_points_keep_the_edge_margin_on_boxes_and_polytopes() {
        let prm = SelectParams {
            eta_min: 0.1,
            edge_margin: 0.08,
            grid: 11,
        };
        let mut found = 0;
        for fs in [
            box_faces(),
            faces(&Geometry::Polytope {
                faces: planes(true),
            }),
        ] {
            for k in (0..20).map(f64::from) {
                let w = Vector3::new((1.3 * k).sin(), (2.1 * k).cos(), (0.7 * k + 1.0).sin()) * 0.1;
                for f in &fs {
                    let Some(c) = best_point_on_face(f, &w, &prm, ANY) else {
                        continue;
                    };
                    let d = c.p_t - f.centre_t;
                    assert_relative_eq!(d.dot(&f.normal_t), 0.0, epsilon = 1e-12);
                    let uv = Vector2::new(d.dot(&f.u_t), d.dot(&f.v_t));
                    assert!(f.edge_distance(&uv) >= prm.edge_margin - 1e-12);
                    assert!(c.eta >= prm.eta_min && c.b > 0.0);
                    found += 1;
                }
            }
        }
        assert!(found > 100, "only {found} candidates");
        let wide = SelectParams {
            edge_margin: 0.41,
            ..prm
        };
        assert!(best_point_on_face(&box_faces()[0], &Vector3::z(), &wide, ANY).is_none());
    }

    #[test]
    fn only_faces_turned_toward_the_chaser_are_candidates() {
        let (fs, prm) = (box_faces(), SelectParams::default());
        let (w, ahead) = (Vector3::new(0.0, 0.0, 0.1), Vector3::new(3.0, 0.0, 0.0));
        let pick = |m: &TargetMotion, tip| select(&fs, m, &tip, &prm, None).map(|c| c.face);
        assert_eq!(pick(&motion(UnitQuaternion::identity(), w), ahead), Some(0));
        // A quarter turn about z: body −y faces +x, body +y faces −x, ±x are edge-on.
        let quarter =
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
        let m = motion(quarter, w);
        assert_eq!((pick(&m, ahead), pick(&m, -ahead)), (Some(3), Some(2)));
        let toward: Vec<usize> = fs
            .iter()
            .filter(|f| faces_toward(f, &m, &ahead))
            .map(|f| f.index)
            .collect();
        assert_eq!(toward, [3]);
        // The world state's inertial rate becomes the body rate.
        let target = TargetModel::new(
            "t",
            300.0,
            tumbler().inertia_t,
            Geometry::Box {
                half: Vector3::from(HALF),
            },
        );
        let mut s = ChaserState::zeros(&target.unwrap().body);
        (s.quat_b_w, s.omega_b_w) = (m.quat_w, m.quat_w * w);
        assert_relative_eq!(TargetMotion::from_state(&s).omega_t, w, epsilon = 1e-15);
    }

    #[test]
    fn reachability_is_asked_best_first_and_can_refuse_all() {
        let (fs, prm) = (box_faces(), SelectParams::default());
        let m = motion(UnitQuaternion::identity(), Vector3::new(0.0, 0.0, 0.1));
        let (calls, tip) = (Cell::new(0), Vector3::new(3.0, 0.0, 0.0));
        let reach = |p: &Vector3<f64>, n: &Vector3<f64>| {
            calls.set(calls.get() + 1);
            assert_relative_eq!(*n, Vector3::x());
            p.y >= -0.3
        };
        let c = select(&fs, &m, &tip, &prm, Some(&reach)).unwrap();
        assert_relative_eq!(
            Vector2::new(c.p_t.y, c.eta),
            Vector2::new(-0.27, 1.0),
            epsilon = 1e-12
        );
        // Rows y = −0.45 and −0.36 (11 points each) refused, then the best of y = −0.27.
        assert_eq!(calls.get(), 23);
        let never = |_: &Vector3<f64>, _: &Vector3<f64>| false;
        assert!(select(&fs, &m, &tip, &prm, Some(&never)).is_none());
    }

    #[test]
    fn prediction_conserves_angular_momentum_and_energy_over_a_tumble() {
        let tf = tumbler();
        let q = UnitQuaternion::from_euler_angles(0.3, -0.5, 1.1);
        let m0 = motion(q, Vector3::new(0.05, 0.12, -0.04));
        let m1 = tf.predict(&m0, 10.0, 0.01);
        let l = |m: &TargetMotion| m.quat_w * (tf.inertia_t * m.omega_t);
        assert!(
            (m1.omega_t - m0.omega_t).norm() > 1e-2,
            "the tumble must nutate"
        );
        assert_relative_eq!(l(&m1).norm(), l(&m0).norm(), max_relative = 1e-10);
        assert_relative_eq!(l(&m1), l(&m0), epsilon = 1e-10);
        let (e0, e1) = (energy(&tf, &m0.omega_t), energy(&tf, &m1.omega_t));
        assert_relative_eq!(e1, e0, max_relative = 1e-10);
    }

    /// Axisymmetric body (I₁ = I₂): `A(t) = Rot(L̂, |L|/I₁ t) A₀ Rot(z, ω₃ (I₁ − I₃)/I₁ t)`.
    #[test]
    fn prediction_matches_axisymmetric_precession() {
        let (i1, i3, t) = (20.0, 35.0, 10.0);
        let tf = TorqueFree::new(&Matrix3::from_diagonal(&Vector3::new(i1, i1, i3))).unwrap();
        let q = UnitQuaternion::from_euler_angles(-0.4, 0.2, 0.9);
        let mut m0 = motion(q, Vector3::new(0.08, -0.03, 0.12));
        m0.v_w = Vector3::new(0.01, -0.02, 0.005);
        let l_w = m0.quat_w * (tf.inertia_t * m0.omega_t);
        let (phi_dot, psi_dot) = (l_w.norm() / i1, m0.omega_t.z * (i1 - i3) / i1);
        let precess =
            UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(l_w), phi_dot * t);
        let a = precess * q * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), psi_dot * t);
        let w = a.inverse_transform_vector(&(l_w.normalize() * phi_dot)) + Vector3::z() * psi_dot;
        let m1 = tf.predict(&m0, t, 0.01);
        assert!(
            m1.quat_w.angle_to(&a) < 1e-9,
            "attitude off by {}",
            m1.quat_w.angle_to(&a)
        );
        assert_relative_eq!(m1.omega_t, w, epsilon = 1e-11);
        assert_relative_eq!(m1.r_w, m0.v_w * t, epsilon = 1e-12);
    }

    /// The sign: the tip's push on the target is `−λ n` at `p`, so its torque is `p × (−λ n)`;
    /// 0.1 s of it at the chosen point of a non-principal tumble takes energy out at about `λ b`.
    #[test]
    fn pushing_at_the_chosen_point_removes_rotational_energy() {
        let tf = tumbler();
        let m0 = motion(UnitQuaternion::identity(), Vector3::new(0.03, 0.07, -0.05));
        let tip = Vector3::new(3.0, 0.0, 0.0);
        let c = select(&box_faces(), &m0, &tip, &SelectParams::default(), None).unwrap();
        let task = TaskFrame::new(c.p_t, c.n_t, Vector3::z(), Vector3::x(), 0.0).unwrap();
        assert_relative_eq!(task.torque_per_newton_t(), c.tau_u_t, epsilon = 1e-15);
        let lambda = 2.0;
        let torque = c.p_t.cross(&(-c.n_t * lambda));
        let gain = |torque: Vector3<f64>| {
            let mut m = m0;
            (0..100).for_each(|_| tf.step(&mut m, &torque, 1e-3));
            energy(&tf, &m.omega_t) - energy(&tf, &m0.omega_t)
        };
        assert!(gain(torque) < 0.0, "the push added {} J", gain(torque));
        assert_relative_eq!(gain(torque), -lambda * c.b * 0.1, max_relative = 0.05);
        assert!(
            gain(-torque) > 0.0,
            "the opposite torque must spin the target up"
        );
    }

    #[test]
    fn selection_and_prediction_allocate_nothing() {
        let (fs, tf) = (box_faces(), tumbler());
        let m0 = motion(UnitQuaternion::identity(), Vector3::new(0.03, 0.07, -0.05));
        let reach = |p: &Vector3<f64>, _: &Vector3<f64>| p.norm() < 2.0;
        let mut picked = None;
        let info = allocation_counter::measure(|| {
            let m = tf.predict(&m0, 3.0, 0.01);
            let tip = Vector3::new(3.0, 0.0, 0.0);
            picked = select(&fs, &m, &tip, &SelectParams::default(), Some(&reach));
        });
        assert!(picked.is_some());
        assert_eq!(info.count_total, 0);
    }
}
