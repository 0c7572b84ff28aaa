//! The kinematic tree of a URDF: links in topological order, each with its parent joint.

use crate::frames::{merge_fixed, Frame};
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use std::path::Path;

/// What is wrong with a URDF, naming the link or joint.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("{path}: cannot read URDF: {message}")]
    Read { path: String, message: String },
    #[error("joint `{joint}`: parent link `{link}` does not exist")]
    UnknownParent { joint: String, link: String },
    #[error("joint `{joint}`: child link `{link}` does not exist")]
    UnknownChild { joint: String, link: String },
    #[error("link `{0}` is the child of more than one joint")]
    TwoParents(String),
    #[error("the URDF has {0} root links ({1}); expected exactly one")]
    Roots(usize, String),
    #[error("link `{0}` is part of a cycle")]
    Cycle(String),
    #[error(
        "link `{link}`: mass {mass} kg must be positive (or zero with zero inertia for a frame)"
    )]
    Mass { link: String, mass: f64 },
    #[error("link `{link}`: inertia is not positive definite or violates the triangle inequality")]
    Inertia { link: String },
    #[error("joint `{joint}`: type {kind} is not supported by this model (revolute, continuous, prismatic, fixed; floating from the root link)")]
    JointType { joint: String, kind: String },
    #[error("joint `{joint}`: {why}")]
    FloatingJoint { joint: String, why: String },
    #[error("joint `{joint}`: limit lower {lower} upper {upper} effort {effort} velocity {velocity}: expected lower <= upper and effort, velocity >= 0, all finite")]
    Limits {
        joint: String,
        lower: f64,
        upper: f64,
        effort: f64,
        velocity: f64,
    },
    #[error("joint `{joint}`: axis {axis:?} has zero length")]
    Axis { joint: String, axis: [f64; 3] },
    #[error("joint `{joint}`: mimics `{master}`, which is {why}")]
    Mimic {
        joint: String,
        master: String,
        why: String,
    },
    #[error("unknown link or frame `{0}`")]
    UnknownFrame(String),
    #[error("unknown joint `{0}`")]
    UnknownJoint(String),
    #[error("floating-base pose {0}")]
    BasePose(String),
    #[error("pendulum pivot `{joint}`: {why}")]
    Pivot { joint: String, why: String },
}

/// How a link moves relative to its parent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointKind {
    Fixed,
    /// Angle `scale * q[q_index] + offset`: scale 1 and offset 0 for a joint of its own,
    /// the URDF `<mimic>` multiplier and offset for a joint that follows another.
    Revolute {
        axis: Vector3<f64>,
        q_index: usize,
        scale: f64,
        offset: f64,
    },
    /// Displacement `scale * q[q_index] + offset` along `axis`.
    Prismatic {
        axis: Vector3<f64>,
        q_index: usize,
        scale: f64,
        offset: f64,
    },
}

/// A rigid body with the joint that attaches it (a link, with the links fixed to it
/// merged in).
#[derive(Debug, Clone)]
pub struct Body {
    pub name: String,
    /// Index of the parent body (None for the root).
    pub parent: Option<usize>,
    pub joint_name: String,
    /// Placement of the joint frame in the parent link frame.
    pub origin: Isometry3<f64>,
    pub joint: JointKind,
    pub mass: f64,
    /// CoM in the link frame.
    pub com: Vector3<f64>,
    /// Rotational inertia about the CoM, in the link frame (the URDF tensor turned by
    /// the inertial origin's rotation).
    pub inertia: nalgebra::Matrix3<f64>,
}

/// A joint variable's limits from its URDF `<limit>`: position [rad or m] (unbounded for
/// a continuous joint), effort [N m or N] and velocity [rad/s or m/s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    pub lower: f64,
    pub upper: f64,
    pub effort: f64,
    pub velocity: f64,
}

/// A URDF `floating` joint from a massless root link (the world) to the robot: the
/// model's root is then its child, and the free flyer's pose is the joint's motion after
/// `origin` (as Pinocchio's URDF parser reads it).
#[derive(Debug, Clone)]
pub struct FloatingJoint {
    pub name: String,
    pub origin: Isometry3<f64>,
}

/// A model built from a URDF.
#[derive(Debug, Clone)]
pub struct Model {
    pub name: String,
    /// The bodies that move relative to their parent (the root link and one per joint of
    /// its own or mimic joint), parents before children; links on fixed joints are merged
    /// into them ([`crate::frames`]).
    pub bodies: Vec<Body>,
    /// Every link of the URDF as a frame on its body, in topological order.
    pub frames: Vec<Frame>,
    /// Names of the movable joints, in configuration order.
    pub joint_names: Vec<String>,
    /// Their limits, in the same order.
    pub limits: Vec<JointLimits>,
    /// The URDF's floating joint, if it has one (its origin then places the free flyer).
    pub floating_joint: Option<FloatingJoint>,
    pub total_mass: f64,
    /// The root joint: the root link fixed to the world, or on a free flyer
    /// ([`Model::with_root`]); every algorithm reads it, as Pinocchio's root joint.
    pub root: Root,
}

/// The root joint of a [`Model`]: the root link fixed in the world, or on a free flyer
/// (Pinocchio's `JointModelFreeFlyer`: 6 base velocities before the joints' own).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Root {
    #[default]
    Fixed,
    FreeFlyer,
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let rot = UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]);
    Isometry3::from_parts(Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]), rot)
}

fn check_inertia(link: &urdf_rs::Link) -> Result<(), ModelError> {
    let i = &link.inertial.inertia;
    let m = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    let mass = link.inertial.mass.value;
    if mass == 0.0 && m.iter().all(|x| *x == 0.0) {
        return Ok(());
    }
    if mass.is_nan() || mass <= 0.0 || !mass.is_finite() {
        return Err(ModelError::Mass {
            link: link.name.clone(),
            mass,
        });
    }
    let ev = m.symmetric_eigen().eigenvalues;
    let (a, b, c) = (ev[0], ev[1], ev[2]);
    let tol = 1e-12 * (a.abs() + b.abs() + c.abs());
    if a <= 0.0 || b <= 0.0 || c <= 0.0 || a + b < c - tol || a + c < b - tol || b + c < a - tol {
        return Err(ModelError::Inertia {
            link: link.name.clone(),
        });
    }
    Ok(())
}

/// The limits of a revolute, continuous or prismatic joint.
fn joint_limits(j: &urdf_rs::Joint) -> Result<JointLimits, ModelError> {
    let l = &j.limit;
    let (lower, upper) = match j.joint_type {
        urdf_rs::JointType::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
        _ => (l.lower, l.upper),
    };
    let ok = lower <= upper
        && (lower.is_finite() || lower == f64::NEG_INFINITY)
        && (upper.is_finite() || upper == f64::INFINITY)
        && l.effort.is_finite()
        && l.effort >= 0.0
        && l.velocity.is_finite()
        && l.velocity >= 0.0;
    if !ok {
        return Err(ModelError::Limits {
            joint: j.name.clone(),
            lower,
            upper,
            effort: l.effort,
            velocity: l.velocity,
        });
    }
    Ok(JointLimits {
        lower,
        upper,
        effort: l.effort,
        velocity: l.velocity,
    })
}

/// The robot without its floating joint and the world link above it, and that joint.
/// A floating joint must be the only joint of a massless root link; anywhere else it is
/// an error naming it.
fn split_floating_joint(
    robot: &urdf_rs::Robot,
) -> Result<(urdf_rs::Robot, Option<FloatingJoint>), ModelError> {
    let floating: Vec<&urdf_rs::Joint> = robot
        .joints
        .iter()
        .filter(|j| j.joint_type == urdf_rs::JointType::Floating)
        .collect();
    let Some(j) = floating.first() else {
        return Ok((robot.clone(), None));
    };
    let err = |why: String| ModelError::FloatingJoint {
        joint: j.name.clone(),
        why,
    };
    if floating.len() > 1 {
        return Err(err(format!(
            "one of {} floating joints: a model has at most one (its free-flyer base)",
            floating.len()
        )));
    }
    let parent = &j.parent.link;
    if robot.joints.iter().any(|o| &o.child.link == parent) {
        return Err(err(format!(
            "its parent `{parent}` is not the root link: a floating joint must join the world (the root) to the robot"
        )));
    }
    if robot
        .joints
        .iter()
        .any(|o| &o.parent.link == parent && o.name != j.name)
    {
        return Err(err(format!(
            "the world link `{parent}` has other joints: only the floating joint may leave it"
        )));
    }
    let world = robot.links.iter().find(|l| &l.name == parent);
    if world.is_some_and(|l| l.inertial.mass.value != 0.0) {
        return Err(err(format!(
            "its parent `{parent}` has mass: the link above a floating joint is the world"
        )));
    }
    let mut rest = robot.clone();
    rest.joints.retain(|o| o.name != j.name);
    rest.links.retain(|l| &l.name != parent);
    Ok((
        rest,
        Some(FloatingJoint {
            name: j.name.clone(),
            origin: pose(&j.origin),
        }),
    ))
}

impl Model {
    /// Reads and builds a model from a URDF file.
    pub fn from_file(path: &Path) -> Result<Self, ModelError> {
        Self::from_file_with_text(path).map(|(model, _text)| model)
    }

    /// [`Model::from_file`], and the URDF text it was built from (what a node publishes
    /// as `robot_description`), the file read once.
    pub fn from_file_with_text(path: &Path) -> Result<(Self, String), ModelError> {
        let text = std::fs::read_to_string(path).map_err(|e| ModelError::Read {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        let model = Self::from_str(&text).map_err(|e| match e {
            ModelError::Read { message, .. } => ModelError::Read {
                path: path.display().to_string(),
                message,
            },
            other => other,
        })?;
        Ok((model, text))
    }

    /// Builds a model from URDF text.
    #[allow(clippy::should_implement_trait)]
    pub fn from_str(text: &str) -> Result<Self, ModelError> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::Read {
            path: "<string>".into(),
            message: e.to_string(),
        })?;
        Self::from_urdf(&robot)
    }

    pub fn from_urdf(robot: &urdf_rs::Robot) -> Result<Self, ModelError> {
        let (robot, floating_joint) = split_floating_joint(robot)?;
        let robot = &robot;
        let link_index = |name: &str| robot.links.iter().position(|l| l.name == name);
        let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
        for (ji, j) in robot.joints.iter().enumerate() {
            link_index(&j.parent.link).ok_or_else(|| ModelError::UnknownParent {
                joint: j.name.clone(),
                link: j.parent.link.clone(),
            })?;
            let c = link_index(&j.child.link).ok_or_else(|| ModelError::UnknownChild {
                joint: j.name.clone(),
                link: j.child.link.clone(),
            })?;
            if parent_joint[c].is_some() {
                return Err(ModelError::TwoParents(j.child.link.clone()));
            }
            parent_joint[c] = Some(ji);
        }
        let roots: Vec<&str> = robot
            .links
            .iter()
            .zip(&parent_joint)
            .filter(|(_, p)| p.is_none())
            .map(|(l, _)| l.name.as_str())
            .collect();
        if roots.len() != 1 {
            // A cycle leaves no root at all.
            if roots.is_empty() {
                return Err(ModelError::Cycle(
                    robot
                        .links
                        .first()
                        .map(|l| l.name.clone())
                        .unwrap_or_default(),
                ));
            }
            return Err(ModelError::Roots(roots.len(), roots.join(", ")));
        }
        for l in &robot.links {
            check_inertia(l)?;
        }
        // Topological order by breadth-first expansion from the root.
        let root = link_index(roots[0]).unwrap_or(0);
        let mut order = vec![root];
        let mut i = 0;
        while i < order.len() {
            let here = &robot.links[order[i]].name;
            for j in robot.joints.iter().filter(|j| &j.parent.link == here) {
                let c = link_index(&j.child.link).unwrap_or(0);
                if order.contains(&c) {
                    return Err(ModelError::Cycle(j.child.link.clone()));
                }
                order.push(c);
            }
            i += 1;
        }
        if order.len() != robot.links.len() {
            let missing = (0..robot.links.len())
                .find(|k| !order.contains(k))
                .unwrap_or(0);
            return Err(ModelError::Cycle(robot.links[missing].name.clone()));
        }
        let mut bodies: Vec<Body> = Vec::with_capacity(order.len());
        let mut joint_names = Vec::new();
        let mut limits = Vec::new();
        let mut mimics: Vec<(usize, String, String)> = Vec::new();
        for &li in &order {
            let link = &robot.links[li];
            let (parent, joint_name, origin, joint) = match parent_joint[li] {
                None => (None, String::new(), Isometry3::identity(), JointKind::Fixed),
                Some(ji) => {
                    let j = &robot.joints[ji];
                    let parent = bodies.iter().position(|b| b.name == j.parent.link);
                    let axis = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
                    let unit = || {
                        let n = axis.norm();
                        if n > 0.0 {
                            Ok(axis / n)
                        } else {
                            Err(ModelError::Axis {
                                joint: j.name.clone(),
                                axis: j.axis.xyz.0,
                            })
                        }
                    };
                    // A mimic joint takes its master's q index once all are known.
                    let (q_index, scale, offset) = match (&j.mimic, &j.joint_type) {
                        (
                            Some(m),
                            urdf_rs::JointType::Revolute
                            | urdf_rs::JointType::Continuous
                            | urdf_rs::JointType::Prismatic,
                        ) => {
                            mimics.push((bodies.len(), j.name.clone(), m.joint.clone()));
                            (
                                usize::MAX,
                                m.multiplier.unwrap_or(1.0),
                                m.offset.unwrap_or(0.0),
                            )
                        }
                        (
                            _,
                            urdf_rs::JointType::Revolute
                            | urdf_rs::JointType::Continuous
                            | urdf_rs::JointType::Prismatic,
                        ) => {
                            joint_names.push(j.name.clone());
                            limits.push(joint_limits(j)?);
                            (joint_names.len() - 1, 1.0, 0.0)
                        }
                        _ => (usize::MAX, 1.0, 0.0),
                    };
                    let kind = match j.joint_type {
                        urdf_rs::JointType::Fixed => JointKind::Fixed,
                        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                            JointKind::Revolute {
                                axis: unit()?,
                                q_index,
                                scale,
                                offset,
                            }
                        }
                        urdf_rs::JointType::Prismatic => JointKind::Prismatic {
                            axis: unit()?,
                            q_index,
                            scale,
                            offset,
                        },
                        ref other => {
                            return Err(ModelError::JointType {
                                joint: j.name.clone(),
                                kind: format!("{other:?}").to_lowercase(),
                            })
                        }
                    };
                    (parent, j.name.clone(), pose(&j.origin), kind)
                }
            };
            let com = link.inertial.origin.xyz;
            let i = &link.inertial.inertia;
            let tensor = nalgebra::Matrix3::new(
                i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
            );
            let r = pose(&link.inertial.origin).rotation.to_rotation_matrix();
            let inertia = r.matrix() * tensor * r.matrix().transpose();
            bodies.push(Body {
                name: link.name.clone(),
                parent,
                joint_name,
                origin,
                joint,
                mass: link.inertial.mass.value,
                com: Vector3::new(com[0], com[1], com[2]),
                inertia,
            });
        }
        for (body, joint, master) in mimics {
            let err = |why: &str| ModelError::Mimic {
                joint: joint.clone(),
                master: master.clone(),
                why: why.to_string(),
            };
            let q = joint_names
                .iter()
                .position(|n| *n == master)
                .ok_or_else(|| {
                    if robot.joints.iter().any(|j| j.name == master) {
                        err("not a joint of its own (fixed, or itself a mimic)")
                    } else {
                        err("not a joint of this URDF")
                    }
                })?;
            match &mut bodies[body].joint {
                JointKind::Revolute { q_index, .. } | JointKind::Prismatic { q_index, .. } => {
                    *q_index = q
                }
                JointKind::Fixed => {}
            }
        }
        let (bodies, frames) = merge_fixed(bodies);
        let total_mass = bodies.iter().map(|b| b.mass).sum();
        // A URDF that declares its floating joint floats, as Pinocchio reads it.
        let root = if floating_joint.is_some() {
            Root::FreeFlyer
        } else {
            Root::Fixed
        };
        Ok(Self {
            name: robot.name.clone(),
            bodies,
            frames,
            joint_names,
            limits,
            floating_joint,
            total_mass,
            root,
        })
    }

    /// The model on root joint `root` (a URDF is read with [`Root::Fixed`], or with
    /// [`Root::FreeFlyer`] when it declares a floating joint from its root link; a free-flyer
    /// model's velocities, Jacobian columns, torques and mass matrix have the 6 base
    /// entries first).
    pub fn with_root(mut self, root: Root) -> Self {
        self.root = root;
        self
    }

    /// The joints' configuration variables, `q` of [`Model::forward`] (the free flyer's
    /// pose is passed beside them, as an isometry).
    pub fn nq(&self) -> usize {
        self.joint_names.len()
    }

    /// The base's generalised velocities: 0 on a fixed root, 6 on a free flyer.
    pub fn base_dof(&self) -> usize {
        match self.root {
            Root::Fixed => 0,
            Root::FreeFlyer => crate::floating::BASE_DOF,
        }
    }

    /// The generalised velocities: the base's ([`Model::base_dof`]) and then the joints'.
    /// Jacobians are 3 x nv; v, a, τ of the dynamics are nv long; M(q) is nv x nv.
    pub fn nv(&self) -> usize {
        self.base_dof() + self.nq()
    }

    pub fn joint_index(&self, name: &str) -> Result<usize, ModelError> {
        self.joint_names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| ModelError::UnknownJoint(name.to_string()))
    }
}
