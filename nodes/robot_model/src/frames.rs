//! Fixed links merged into the moving body they hang from, kept as frames (Pinocchio's
//! `buildModelFromUrdf` does the same): every recursion then visits only bodies that move
//! relative to their parent (the root and one per revolute/prismatic joint), and a sole
//! corner, a load cell or a sensor mount costs nothing but a placement.

use crate::dynamics::ComputeError;
use crate::kinematics::Data;
use crate::model::{Body, JointKind, Model, ModelError};
use nalgebra::{DMatrix, Isometry3, Matrix3, Vector3};

/// A named frame of the URDF (every link is one): the body it is rigidly attached to and
/// its placement in that body's frame (identity for a body's own link).
#[derive(Debug, Clone)]
pub struct Frame {
    pub name: String,
    pub body: usize,
    pub placement: Isometry3<f64>,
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
        })
        .collect();
    (bodies, frames)
}

impl Model {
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
}
