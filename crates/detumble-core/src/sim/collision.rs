//! Uncommanded contact: does any collision shape of the chaser (base, links) overlap the
//! target? The tip's push ball is the contact itself and is left out (the shapes of the tip
//! link, and a sphere centred on the tip point).
//! No force model: an overlap ends the run, reported with the link's name.
//!
//! Shapes are tested through the target's own proximity query ([`crate::contact::detect`]):
//! a sphere exactly; a capsule as spheres along its axis no further apart than its radius
//! (so the union covers the capsule's core to within 13 % of the radius); a box by its corners,
//! edge midpoints and face centres, plus the target box's corners inside it. Conservative
//! enough to catch a link swept into the target; not a distance query.
//!
//! Owns the test only; reads poses from the chaser workspace.

use crate::contact::detect;
use crate::data::ChaserData;
use crate::model::{ChaserModel, Shape};
use crate::target::{Geometry, TargetModel};
use nalgebra::{Matrix3, Vector3};

/// An overlap found.
#[derive(Debug, Clone, PartialEq)]
pub struct Overlap {
    /// The link whose shape overlaps.
    pub link: String,
    /// Depth of the deepest test point, m.
    pub depth: f64,
}

/// The first shape of `chaser` (posed as in `data`, after forward kinematics) that overlaps
/// `target` at `r_t_w` with rotation `a_t`.
pub fn first_overlap(
    chaser: &ChaserModel,
    data: &ChaserData,
    target: &TargetModel,
    r_t_w: &Vector3<f64>,
    a_t: &Matrix3<f64>,
) -> Option<Overlap> {
    let tip = chaser.tip.as_ref();
    let tip_link = tip.map(|t| t.name.as_str());
    let push_ball = |body: usize, shape: &Shape| match (tip, shape) {
        (Some(t), Shape::Sphere { center, .. }) => t.body == body && (center - t.pos).norm() < 1e-6,
        _ => false,
    };
    let g = &target.geometry;
    // Broad phase: a shape whose bounding sphere misses the target's cannot overlap it, so
    // its test points are skipped (no result changes: every test point lies in that sphere).
    let reach_t = match g {
        Geometry::Box { half } => half.norm(),
        Geometry::Polytope { .. } => f64::INFINITY,
    };
    let misses = |c_w: &Vector3<f64>, r: f64| (c_w - r_t_w).norm() > reach_t + r + 1e-9;
    let depth_at = |p: &Vector3<f64>, r: f64| detect(g, r_t_w, a_t, p, r).depth;
    for c in &chaser.collision {
        if Some(c.link.as_str()) == tip_link || push_ball(c.body, &c.shape) {
            continue;
        }
        let (rot, org) = (&data.rot_w[c.body], &data.origin_w[c.body]);
        let to_w = |p: &Vector3<f64>| org + rot * p;
        let (c_w, r_s) = match &c.shape {
            Shape::Sphere { center, radius } => (to_w(center), *radius),
            Shape::Capsule { a, b, radius } => {
                ((to_w(a) + to_w(b)) * 0.5, (b - a).norm() * 0.5 + radius)
            }
            Shape::Box { center, half, .. } => (to_w(center), half.norm()),
        };
        if misses(&c_w, r_s) {
            continue;
        }
        let mut deepest = f64::NEG_INFINITY;
        match &c.shape {
            Shape::Sphere { center, radius } => deepest = depth_at(&to_w(center), *radius),
            Shape::Capsule { a, b, radius } => {
                let (a, b) = (to_w(a), to_w(b));
                let len = (b - a).norm();
                let n = ((len / radius.max(1e-3)).ceil() as usize).clamp(1, 64);
                for k in 0..=n {
                    let p = a + (b - a) * (k as f64 / n as f64);
                    deepest = deepest.max(depth_at(&p, *radius));
                }
            }
            Shape::Box {
                center,
                rot: r,
                half,
            } => {
                let r_w = rot * r;
                let c_w = to_w(center);
                for i in -1i32..=1 {
                    for j in -1i32..=1 {
                        for k in -1i32..=1 {
                            let local = Vector3::new(
                                i as f64 * half.x,
                                j as f64 * half.y,
                                k as f64 * half.z,
                            );
                            deepest = deepest.max(depth_at(&(c_w + r_w * local), 0.0));
                        }
                    }
                }
                if let Geometry::Box { half: th } = g {
                    for corner in 0..8 {
                        let s = |bit: i32| if corner & bit == 0 { -1.0 } else { 1.0 };
                        let p_w = r_t_w + a_t * Vector3::new(s(1) * th.x, s(2) * th.y, s(4) * th.z);
                        let local = r_w.transpose() * (p_w - c_w);
                        let inside = (0..3)
                            .map(|i| half[i] - local[i].abs())
                            .fold(f64::INFINITY, f64::min);
                        deepest = deepest.max(inside);
                    }
                }
            }
        }
        if deepest > 0.0 {
            return Some(Overlap {
                link: c.link.clone(),
                depth: deepest,
            });
        }
    }
    None
}
