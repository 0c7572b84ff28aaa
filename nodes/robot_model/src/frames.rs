//! Fixed links merged into the moving body they hang from, kept as frames (Pinocchio's
//! `buildModelFromUrdf` does the same): every recursion then visits only bodies that move
//! relative to their parent (the root and one per revolute/prismatic joint), and a sole
//! corner, a load cell or a sensor mount costs nothing but a placement.

use crate::dynamics::ComputeError;
use crate::kinematics::Data;
use crate::model::{Body, JointKind, Model, ModelError};
use nalgebra::{DMatrix, Isometry3, Matrix3, Vector3};

/// A named frame of the URDF (every link is one): the body it is rigidly attached to and
/// its placement in that body's frame (identity for a body's own link), and where the
/// URDF hangs it: its parent link's frame (`None` for the root link) and whether the
/// joint between them is fixed (what `robot_state_publisher` sends on `/tf_static`).
#[derive(Debug, Clone)]
pub struct Frame {
    pub name: String,
    pub body: usize,
    pub placement: Isometry3<f64>,
    pub parent: Option<usize>,
    pub fixed: bool,
}

/// Inertia of a point mass `m` at `d` about the origin: m (|d|² I − d dᵀ).
fn parallel_axis(m: f64, d: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m
}

/// Adds a rigidly attached link (mass, CoM and central inertia given in its own frame,
/// which sits at `at` in the host's frame) to the host body's inertial parameters.
fn add_rigid(host: &mut Body, child: &Body, at: &Isometry3<f64>) {
    let m = host.mass + child.mass;
    if m <= 0.0 {
        return;
    }
    let c_child = at * nalgebra::Point3::from(child.com);
    let com = (host.com * host.mass + c_child.coords * child.mass) / m;
    let r = at.rotation.to_rotation_matrix();
    host.inertia = host.inertia
        + parallel_axis(host.mass, &(host.com - com))
        + r.matrix() * child.inertia * r.matrix().transpose()
        + parallel_axis(child.mass, &(c_child.coords - com));
    host.com = com;
    host.mass = m;
}

/// Merges every link on a fixed joint (except the root) into its moving ancestor.
/// `links` are one body per link, parents first; returns the moving bodies (parents
/// first) and one frame per link, in the same order as `links`.
pub(crate) fn merge_fixed(links: Vec<Body>) -> (Vec<Body>, Vec<Frame>) {
    let mut host = vec![0usize; links.len()];
    let mut offset = vec![Isometry3::identity(); links.len()];
    let mut bodies: Vec<Body> = Vec::with_capacity(links.len());
    for (i, link) in links.iter().enumerate() {
        match (link.parent, link.joint) {
            (Some(p), JointKind::Fixed) => {
                host[i] = host[p];
                offset[i] = offset[p] * link.origin;
                add_rigid(&mut bodies[host[i]], link, &offset[i]);
            }
            (parent, _) => {
                let mut b = link.clone();
                if let Some(p) = parent {
                    b.parent = Some(host[p]);
                    b.origin = offset[p] * link.origin;
                }
                host[i] = bodies.len();
                bodies.push(b);
            }
        }
    }
    let frames = links
        .iter()
        .enumerate()
        .map(|(i, l)| Frame {
            name: l.name.clone(),
            body: host[i],
            placement: offset[i],
            parent: l.parent,
            fixed: l.parent.is_some() && l.joint == JointKind::Fixed,
        })
        .collect();
    (bodies, frames)
}

/// One edge of the URDF's tree as `robot_state_publisher` broadcasts it: `child`'s
/// placement in `parent`'s frame. The root link's edge has no parent: its placement is
/// in the world (`Data::base`), fixed on a fixed root.
#[derive(Debug, Clone, Copy)]
pub struct LinkTransform<'a> {
    pub parent: Option<&'a str>,
    pub child: &'a str,
    /// The same at every configuration (`/tf_static`).
    pub fixed: bool,
    pub transform: Isometry3<f64>,
}

impl Model {
    /// Every link's [`LinkTransform`], the root's first, parents before children. Needs
    /// [`Model::forward`].
    pub fn link_transforms<'a>(
        &'a self,
        data: &'a Data,
    ) -> impl Iterator<Item = LinkTransform<'a>> + 'a {
        self.frames
            .iter()
            .enumerate()
            .filter_map(move |(i, f)| match f.parent {
                None => Some(LinkTransform {
                    parent: None,
                    child: &f.name,
                    fixed: self.root == crate::Root::Fixed,
                    transform: data.base,
                }),
                Some(_) => {
                    let (p, transform) = self.link_transform(data, i)?;
                    Some(LinkTransform {
                        parent: Some(&self.frames.get(p)?.name),
                        child: &f.name,
                        fixed: f.fixed,
                        transform,
                    })
                }
            })
    }

    /// The index of the frame (link) called `name`.
    pub fn frame_index(&self, name: &str) -> Result<usize, ModelError> {
        self.frames
            .iter()
            .position(|f| f.name == name)
            .ok_or_else(|| ModelError::UnknownFrame(name.to_string()))
    }

    /// The indices of the frames `names`, in order; the first unknown name is the error.
    pub fn frame_indices(&self, names: &[String]) -> Result<Vec<usize>, ModelError> {
        names.iter().map(|n| self.frame_index(n)).collect()
    }

    /// The world placement of frame `frame`. Needs [`Model::forward`] first.
    pub fn frame_placement(&self, data: &Data, frame: usize) -> Isometry3<f64> {
        let f = &self.frames[frame];
        data.placements[f.body] * f.placement
    }

    /// Frame `frame`'s placement in its URDF parent link's frame, and that parent, as
    /// `robot_state_publisher` broadcasts a joint (`parent → child`); `None` for the root
    /// link or an index out of range. Needs [`Model::forward`]; a fixed joint's is the
    /// same at every configuration.
    pub fn link_transform(&self, data: &Data, frame: usize) -> Option<(usize, Isometry3<f64>)> {
        let parent = self.frames.get(frame)?.parent?;
        let (f, p) = (self.frames.get(frame)?, self.frames.get(parent)?);
        let child = data.placements.get(f.body)? * f.placement;
        let of_parent = data.placements.get(p.body)? * p.placement;
        Some((parent, of_parent.inv_mul(&child)))
    }

    /// The world position of frame `frame` and its translational Jacobian (3 x nv,
    /// LOCAL_WORLD_ALIGNED; on a free flyer the base's 6 columns first) into `jac`.
    /// Needs [`Model::forward`].
    pub fn frame_jacobian(
        &self,
        data: &Data,
        frame: usize,
        jac: &mut DMatrix<f64>,
    ) -> Result<Vector3<f64>, ComputeError> {
        let p = self.frame_placement(data, frame).translation.vector;
        self.point_jacobian(data, self.frames[frame].body, &p, jac)?;
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CB: &str = include_str!("../../../urdf/cb_humanoid.urdf");

    #[test]
    fn fixed_links_become_frames_and_keep_mass_and_inertia() {
        let merged = Model::from_str(CB).unwrap();
        // One body per joint of its own or mimic plus the root; every link a frame.
        let moving = merged
            .bodies
            .iter()
            .filter(|b| b.joint != JointKind::Fixed)
            .count();
        assert_eq!(merged.bodies.len(), moving + 1);
        let robot = urdf_rs::read_from_string(CB).unwrap();
        assert_eq!(merged.frames.len(), robot.links.len());
        assert!(merged.bodies.len() < robot.links.len());
        let urdf_mass: f64 = robot.links.iter().map(|l| l.inertial.mass.value).sum();
        assert!((merged.total_mass - urdf_mass).abs() < 1e-12);
    }

    #[test]
    fn merging_is_the_parallel_axis_theorem() {
        // Two unit point-like masses 1 m apart on x, rigidly joined: CoM halfway, inertia
        // about z of 2 * 0.5² = 0.5 plus the two central inertias.
        let central = Matrix3::identity() * 0.01;
        let body = |com: Vector3<f64>| Body {
            name: "b".into(),
            parent: None,
            joint_name: String::new(),
            origin: Isometry3::identity(),
            joint: JointKind::Fixed,
            mass: 1.0,
            com,
            inertia: central,
        };
        let mut host = body(Vector3::zeros());
        add_rigid(
            &mut host,
            &body(Vector3::zeros()),
            &Isometry3::translation(1.0, 0.0, 0.0),
        );
        assert!((host.com - Vector3::new(0.5, 0.0, 0.0)).norm() < 1e-15);
        assert!((host.inertia[(2, 2)] - (0.5 + 0.02)).abs() < 1e-15);
        assert!((host.inertia[(0, 0)] - 0.02).abs() < 1e-15);
        assert!((host.mass - 2.0).abs() < 1e-15);
    }

    #[test]
    fn link_transforms_compose_to_the_frame_placements_and_fixed_ones_stay() {
        // The URDF's tree: every link but the root hangs from its parent link, and
        // composing world -> root -> ... -> link gives the link's world placement.
        let model = Model::from_str(CB)
            .unwrap()
            .with_root(crate::Root::FreeFlyer);
        let robot = urdf_rs::read_from_string(CB).unwrap();
        let base = Isometry3::new(Vector3::new(0.1, -0.2, 0.9), Vector3::new(0.05, 0.1, -0.3));
        let mut data = Data::new(&model);
        let mut fixed_at = Vec::new();
        for (k, scale) in [0.3, -0.7].into_iter().enumerate() {
            let q: Vec<f64> = (0..model.nq())
                .map(|i| scale * (i as f64 * 0.37).sin())
                .collect();
            model.forward(&mut data, &base, &q).unwrap();
            let mut world = vec![Isometry3::identity(); model.frames.len()];
            for (i, f) in model.frames.iter().enumerate() {
                world[i] = match model.link_transform(&data, i) {
                    Some((p, t)) => {
                        assert!(p < i, "{}: parent after child", f.name);
                        let j = robot
                            .joints
                            .iter()
                            .find(|j| j.child.link == f.name)
                            .unwrap();
                        assert_eq!(model.frames[p].name, j.parent.link);
                        assert_eq!(f.fixed, j.joint_type == urdf_rs::JointType::Fixed);
                        if f.fixed {
                            if k == 0 {
                                fixed_at.push(t);
                            } else {
                                let t0 = fixed_at.remove(0);
                                assert!((t0.to_homogeneous() - t.to_homogeneous()).norm() < 1e-12);
                            }
                        }
                        world[p] * t
                    }
                    None => {
                        assert_eq!(i, 0, "only the root link has no parent");
                        data.base
                    }
                };
                let d =
                    world[i].to_homogeneous() - model.frame_placement(&data, i).to_homogeneous();
                assert!(d.norm() < 1e-12, "{}: {}", f.name, d.norm());
            }
        }
        assert!(fixed_at.is_empty());
        assert!(model.link_transform(&data, model.frames.len()).is_none());
    }
}
