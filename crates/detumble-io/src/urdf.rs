//! URDF -> [`ChaserModel`]. The root link (the one that is no joint's child) is the base.
//!
//! Owns the translation of URDF conventions: joint origins with fixed-axis `rpy`, `<inertial>`
//! frames off the link frame (possibly rotated, inertia possibly non-diagonal), fixed joints
//! (lumped into the parent body, their frames kept so any link can be the tip), `continuous`
//! as revolute. Must not compute dynamics. Structures the chain algorithms cannot represent
//! (two moving branches, floating/planar joints, cycles) are errors naming the element.

use crate::error::{LoadError, first_line};
use detumble_core::math::rpy_to_matrix;
use detumble_core::{BodyInertia, ChaserModel, JointKind, JointSpec, ModelBuilder, TipSpec};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;
use std::path::Path;

/// Largest URDF text, bytes.
pub const MAX_URDF_BYTES: usize = 16 << 20;

/// Loads a chaser from a URDF file; `tip` names the link whose frame is the end tip.
pub fn load_chaser(path: &Path, tip: Option<&str>) -> Result<ChaserModel, LoadError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| LoadError::Read {
        file: file.clone(),
        reason: e.to_string(),
    })?;
    chaser_from_str(&text, &file, tip)
}

/// Parses URDF text; `file` is only used in error messages.
pub fn chaser_from_str(
    text: &str,
    file: &str,
    tip: Option<&str>,
) -> Result<ChaserModel, LoadError> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| LoadError::Urdf {
        file: file.into(),
        reason: first_line(&e.to_string()),
    })?;
    Builder::new(&robot, file)?.build(tip)
}

fn link_inertia(link: &urdf_rs::Link, file: &str) -> Result<BodyInertia, LoadError> {
    let i = &link.inertial;
    let m = i.mass.value;
    let it = &i.inertia;
    let local = Matrix3::new(
        it.ixx, it.ixy, it.ixz, it.ixy, it.iyy, it.iyz, it.ixz, it.iyz, it.izz,
    );
    let r = rpy_to_matrix(i.origin.rpy.0);
    let body = BodyInertia {
        mass: m,
        com: Vector3::from(i.origin.xyz.0),
        inertia: r * local * r.transpose(),
    };
    // A link with no <inertial> (all zero) is a marker frame; anything else must be a real body.
    let marker = m == 0.0 && local.iter().all(|x| *x == 0.0);
    if !marker {
        body.validate(&link.name)
            .map_err(|source| LoadError::Model {
                file: file.into(),
                source,
            })?;
    }
    Ok(body)
}

struct Builder<'a> {
    robot: &'a urdf_rs::Robot,
    file: &'a str,
    /// Joint indices by parent link name.
    children: HashMap<&'a str, Vec<usize>>,
    root: &'a str,
}

/// A link's place: the body that carries it and its frame in that body's frame.
#[derive(Clone)]
struct Place {
    body: usize,
    rot: Matrix3<f64>,
    pos: Vector3<f64>,
}

impl<'a> Builder<'a> {
    fn new(robot: &'a urdf_rs::Robot, file: &'a str) -> Result<Self, LoadError> {
        let err = |element: String, reason: String| LoadError::Structure {
            file: file.into(),
            element,
            reason,
        };
        if robot.links.is_empty() {
            return Err(err("robot".into(), "has no <link>".into()));
        }
        let mut names = HashMap::new();
        for l in &robot.links {
            if names.insert(l.name.as_str(), ()).is_some() {
                return Err(err(format!("link '{}'", l.name), "defined twice".into()));
            }
        }
        let mut children: HashMap<&str, Vec<usize>> = HashMap::new();
        let mut is_child: HashMap<&str, &str> = HashMap::new();
        for (k, j) in robot.joints.iter().enumerate() {
            for (role, link) in [("parent", &j.parent.link), ("child", &j.child.link)] {
                if !names.contains_key(link.as_str()) {
                    return Err(err(
                        format!("joint '{}'", j.name),
                        format!("{role} link '{link}' does not exist"),
                    ));
                }
            }
            if let Some(other) = is_child.insert(j.child.link.as_str(), j.name.as_str()) {
                return Err(err(
                    format!("link '{}'", j.child.link),
                    format!("is the child of two joints ('{other}' and '{}')", j.name),
                ));
            }
            children.entry(j.parent.link.as_str()).or_default().push(k);
        }
        let roots: Vec<&str> = robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|n| !is_child.contains_key(n))
            .collect();
        match roots.as_slice() {
            [root] => Ok(Self {
                robot,
                file,
                children,
                root,
            }),
            [] => Err(err(
                "robot".into(),
                "has no root link (the joints form a cycle)".into(),
            )),
            many => Err(err(
                "robot".into(),
                format!("has several root links: {}", many.join(", ")),
            )),
        }
    }

    fn link(&self, name: &str) -> &'a urdf_rs::Link {
        self.robot
            .links
            .iter()
            .find(|l| l.name == name)
            .expect("checked in new()")
    }

    fn build(&self, tip: Option<&str>) -> Result<ChaserModel, LoadError> {
        let mut places: HashMap<String, Place> = HashMap::new();
        let mut bodies: Vec<BodyInertia> = Vec::new();
        let mut joints: Vec<JointSpec> = Vec::new();
        let mut body_names: Vec<String> = Vec::new();
        // Walk the chain: each body is a moving joint's child plus its fixed-joint subtree.
        let mut start = self.root.to_string();
        let mut incoming: Option<(usize, Matrix3<f64>, Vector3<f64>)> = None;
        loop {
            let body = bodies.len();
            let mut inertia = BodyInertia::massless();
            let mut moving: Vec<(usize, Matrix3<f64>, Vector3<f64>)> = Vec::new();
            let mut stack = vec![(start.clone(), Matrix3::identity(), Vector3::zeros())];
            while let Some((name, rot, pos)) = stack.pop() {
                let link = self.link(&name);
                let li = link_inertia(link, self.file)?;
                inertia = inertia.merged_with(&li, &rot, &pos);
                places.insert(name.clone(), Place { body, rot, pos });
                for &k in self
                    .children
                    .get(name.as_str())
                    .map(Vec::as_slice)
                    .unwrap_or(&[])
                {
                    let j = &self.robot.joints[k];
                    let jr = rpy_to_matrix(j.origin.rpy.0);
                    let jp = Vector3::from(j.origin.xyz.0);
                    let (r2, p2) = (rot * jr, pos + rot * jp);
                    match j.joint_type {
                        urdf_rs::JointType::Fixed => stack.push((j.child.link.clone(), r2, p2)),
                        urdf_rs::JointType::Revolute
                        | urdf_rs::JointType::Continuous
                        | urdf_rs::JointType::Prismatic => moving.push((k, r2, p2)),
                        ref other => {
                            return Err(LoadError::Structure {
                                file: self.file.into(),
                                element: format!("joint '{}'", j.name),
                                reason: format!(
                                    "joint type {other:?} is not supported (revolute, continuous, prismatic, fixed)"
                                ),
                            });
                        }
                    }
                }
            }
            bodies.push(inertia);
            body_names.push(start.clone());
            if let Some((k, rot, pos)) = incoming.take() {
                let j = &self.robot.joints[k];
                let kind = if j.joint_type == urdf_rs::JointType::Prismatic {
                    JointKind::Prismatic
                } else {
                    JointKind::Revolute
                };
                joints.push(JointSpec {
                    name: j.name.clone(),
                    kind,
                    parent_rot: rot,
                    parent_pos: pos,
                    axis: Vector3::from(j.axis.xyz.0),
                    body_name: start.clone(),
                    body: bodies[body].clone(),
                });
            }
            match moving.as_slice() {
                [] => break,
                [one] => {
                    incoming = Some(*one);
                    start = self.robot.joints[one.0].child.link.clone();
                }
                many => {
                    let names: Vec<&str> = many
                        .iter()
                        .map(|m| self.robot.joints[m.0].name.as_str())
                        .collect();
                    return Err(LoadError::Structure {
                        file: self.file.into(),
                        element: format!("link '{start}'"),
                        reason: format!(
                            "the chain branches into several moving joints ({}); only one serial chain is supported",
                            names.join(", ")
                        ),
                    });
                }
            }
        }
        let base = bodies[0].clone();
        let mut builder = ModelBuilder::new(self.robot.name.clone(), body_names[0].clone(), base);
        for j in joints {
            builder = builder.joint(j);
        }
        if let Some(tip) = tip {
            let place = places.get(tip).ok_or_else(|| LoadError::Structure {
                file: self.file.into(),
                element: format!("tip '{tip}'"),
                reason: "no link of that name".into(),
            })?;
            builder = builder.tip(TipSpec {
                name: tip.into(),
                link: body_names[place.body].clone(),
                rot: place.rot,
                pos: place.pos,
            });
        }
        builder.build().map_err(|source| LoadError::Model {
            file: self.file.into(),
            source,
        })
    }
}

/// Mass (kg), inertia about the CoM (target frame) and collision-box half extents of a target.
pub type TargetInertial = (f64, Matrix3<f64>, Option<Vector3<f64>>);

/// A target from a one-link URDF: mass, inertia about the link origin (which must be the CoM:
/// the target frame is its CoM frame) and, if the link has a `<collision>` box at the origin,
/// its half extents.
pub fn load_target(path: &Path) -> Result<TargetInertial, LoadError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| LoadError::Read {
        file: file.clone(),
        reason: e.to_string(),
    })?;
    target_from_str(&text, &file)
}

/// [`load_target`] from URDF text; `file` is only used in error messages.
pub fn target_from_str(text: &str, file: &str) -> Result<TargetInertial, LoadError> {
    let file = file.to_string();
    let robot = urdf_rs::read_from_string(text).map_err(|e| LoadError::Urdf {
        file: file.clone(),
        reason: first_line(&e.to_string()),
    })?;
    let structure = |element: String, reason: &str| LoadError::Structure {
        file: file.clone(),
        element,
        reason: reason.into(),
    };
    if robot.links.len() != 1 || !robot.joints.is_empty() {
        return Err(structure(
            "robot".into(),
            "a target must be a single link without joints",
        ));
    }
    let link = &robot.links[0];
    let body = link_inertia(link, &file)?;
    body.validate(&link.name)
        .map_err(|source| LoadError::Model {
            file: file.clone(),
            source,
        })?;
    if body.com.norm() > 1e-12 {
        return Err(structure(
            format!("link '{}'", link.name),
            "the inertial origin must be at the link origin (the target frame is its CoM frame)",
        ));
    }
    let mut half = None;
    for c in &link.collision {
        if let urdf_rs::Geometry::Box { size } = &c.geometry {
            let at_origin = c
                .origin
                .xyz
                .0
                .iter()
                .chain(c.origin.rpy.0.iter())
                .all(|x| x.abs() < 1e-12);
            if !at_origin {
                return Err(structure(
                    format!("link '{}' collision", link.name),
                    "the collision box must sit at the link origin without rotation",
                ));
            }
            half = Some(Vector3::from(size.0) * 0.5);
        }
    }
    Ok((body.mass, body.inertia, half))
}
