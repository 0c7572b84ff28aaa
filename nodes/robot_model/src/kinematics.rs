//! Forward kinematics, CoM and translational Jacobians (world-aligned at the point,
//! Pinocchio's LOCAL_WORLD_ALIGNED) over the reusable [`Data`] workspace, for either
//! root joint: on a free flyer a Jacobian's first 6 columns are the base's.

use crate::dynamics::{check_len, check_shape, ComputeError, Method, Workspace};
use crate::model::{JointKind, Model, Root};
use nalgebra::{DMatrix, Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

/// The per-configuration workspace (Pinocchio's `Data`): the kinematics
/// [`Model::forward`] computes, which the other algorithms read, and the dynamics'
/// scratch, all sized once for one model so that nothing allocates afterwards.
#[derive(Debug, Clone)]
pub struct Data {
    /// World placement of each body frame.
    pub placements: Vec<Isometry3<f64>>,
    /// World axis and origin of each body's joint (zero axis for fixed joints).
    pub joint_axes: Vec<Vector3<f64>>,
    pub joint_origins: Vec<Vector3<f64>>,
    pub com: Vector3<f64>,
    /// World placement of the root link: the `base` given to [`Model::forward`] (after
    /// the URDF floating joint's origin on a free flyer).
    pub base: Isometry3<f64>,
    /// How [`Model::forward_dynamics`] solves (default [`Method::Auto`]).
    pub method: Method,
    pub(crate) work: Workspace,
}

impl Data {
    /// The workspace of `model` (sized for its bodies and its root's velocities).
    pub fn new(model: &Model) -> Self {
        let n = model.bodies.len();
        Self {
            placements: vec![Isometry3::identity(); n],
            joint_axes: vec![Vector3::zeros(); n],
            joint_origins: vec![Vector3::zeros(); n],
            com: Vector3::zeros(),
            base: Isometry3::identity(),
            method: Method::Auto,
            work: Workspace::new(model),
        }
    }

    /// Runs `f` on the kinematics and the dynamics' scratch together: an algorithm reads
    /// the one while it writes the other, so the scratch is moved out for the call and
    /// back after it (the vectors' headers move; nothing is allocated).
    pub(crate) fn with_work<R>(&mut self, f: impl FnOnce(&Data, &mut Workspace) -> R) -> R {
        let mut w = std::mem::take(&mut self.work);
        let out = f(self, &mut w);
        self.work = w;
        out
    }
}

impl Model {
    /// Forward kinematics and CoM at joint configuration `q` (nq long) with the root link
    /// at `base`: the free flyer's pose ([`crate::floating::base_pose`]; for a URDF
    /// floating joint the joint's motion after its origin), or on a fixed root where the
    /// robot stands in the world (the identity for a robot fixed at the origin).
    pub fn forward(
        &self,
        data: &mut Data,
        base: &Isometry3<f64>,
        q: &[f64],
    ) -> Result<(), ComputeError> {
        check_len("q", "nq", self.nq(), q.len())?;
        data.base = match (self.root, &self.floating_joint) {
            (Root::FreeFlyer, Some(j)) => j.origin * base,
            _ => *base,
        };
        for (i, b) in self.bodies.iter().enumerate() {
            let parent = b.parent.map(|p| data.placements[p]).unwrap_or(data.base);
            let joint_frame = parent * b.origin;
            let motion = match b.joint {
                JointKind::Fixed => Isometry3::identity(),
                JointKind::Revolute {
                    axis,
                    q_index,
                    scale,
                    offset,
                } => Isometry3::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_scaled_axis(axis * (scale * q[q_index] + offset)),
                ),
                JointKind::Prismatic {
                    axis,
                    q_index,
                    scale,
                    offset,
                } => Isometry3::from_parts(
                    Translation3::from(axis * (scale * q[q_index] + offset)),
                    UnitQuaternion::identity(),
                ),
            };
            data.placements[i] = joint_frame * motion;
            data.joint_origins[i] = joint_frame.translation.vector;
            data.joint_axes[i] = match b.joint {
                JointKind::Fixed => Vector3::zeros(),
                JointKind::Revolute { axis, .. } | JointKind::Prismatic { axis, .. } => {
                    joint_frame.rotation * axis
                }
            };
        }
        let mut c = Vector3::zeros();
        for (i, b) in self.bodies.iter().enumerate() {
            c += b.mass * (data.placements[i] * Point3::from(b.com)).coords;
        }
        data.com = if self.total_mass > 0.0 {
            c / self.total_mass
        } else {
            c
        };
        Ok(())
    }

    /// The translational Jacobian (3 x nv) of the world point `p` moving with body `body`
    /// (for a force applied there: its generalised force is Jᵀ f) into `jac`. Needs
    /// [`Model::forward`].
    pub fn point_jacobian(
        &self,
        data: &Data,
        body: usize,
        p: &Vector3<f64>,
        jac: &mut DMatrix<f64>,
    ) -> Result<(), ComputeError> {
        check_shape("jac", jac, 3, self.nv())?;
        jac.fill(0.0);
        self.add_point_jacobian_at(data, body, p, 1.0, jac, self.base_dof());
        if self.root == Root::FreeFlyer {
            self.add_base_point_jacobian(data, p, 1.0, jac);
        }
        Ok(())
    }

    /// Adds `weight` times the joints' columns of the translational Jacobian of world
    /// point `p` on body `body`, joint `k`'s column at `off + k` (a free flyer puts its
    /// 6 columns first).
    pub(crate) fn add_point_jacobian_at(
        &self,
        data: &Data,
        body: usize,
        p: &Vector3<f64>,
        weight: f64,
        jac: &mut DMatrix<f64>,
        off: usize,
    ) {
        let mut k = Some(body);
        while let Some(i) = k {
            let b = &self.bodies[i];
            match b.joint {
                JointKind::Fixed => {}
                JointKind::Revolute { q_index, scale, .. } => {
                    let col =
                        data.joint_axes[i].cross(&(p - data.joint_origins[i])) * (weight * scale);
                    for r in 0..3 {
                        jac[(r, off + q_index)] += col[r];
                    }
                }
                JointKind::Prismatic { q_index, scale, .. } => {
                    for r in 0..3 {
                        jac[(r, off + q_index)] += data.joint_axes[i][r] * (weight * scale);
                    }
                }
            }
            k = b.parent;
        }
    }

    /// The CoM Jacobian (3 x nv) into `jac`. Needs [`Model::forward`].
    pub fn com_jacobian(&self, data: &Data, jac: &mut DMatrix<f64>) -> Result<(), ComputeError> {
        check_shape("jac", jac, 3, self.nv())?;
        jac.fill(0.0);
        self.add_com_jacobian_at(data, jac, self.base_dof());
        if self.root == Root::FreeFlyer {
            let c = data.com;
            self.add_base_point_jacobian(data, &c, 1.0, jac);
        }
        Ok(())
    }

    /// Adds the joints' CoM Jacobian columns at `off..off + nq`.
    pub(crate) fn add_com_jacobian_at(&self, data: &Data, jac: &mut DMatrix<f64>, off: usize) {
        if self.total_mass <= 0.0 {
            return;
        }
        for (i, b) in self.bodies.iter().enumerate() {
            if b.mass > 0.0 {
                let c = (data.placements[i] * Point3::from(b.com)).coords;
                self.add_point_jacobian_at(data, i, &c, b.mass / self.total_mass, jac, off);
            }
        }
    }
}

/// J v for a 3 x nv translational Jacobian and a generalised velocity: the point's
/// velocity (the sum over the columns in order, so that every caller gets the same bits).
/// Entries beyond the shorter of `jac`'s columns and `v` are not read.
pub fn jacobian_times(jac: &DMatrix<f64>, v: &[f64]) -> Vector3<f64> {
    Vector3::from_fn(|k, _| jac.row(k).iter().zip(v).map(|(j, x)| j * x).sum::<f64>())
}

#[cfg(test)]
mod tests {
    use super::*;

    const PLANAR: &str = include_str!("../../../urdf/planar_biped.urdf");

    #[test]
    fn planar_com_and_jacobian_are_closed_form() {
        let m = Model::from_str(PLANAR).unwrap();
        assert_eq!(m.joint_names, vec!["ankle_pitch".to_string()]);
        assert!((m.total_mass - 4.12).abs() < 1e-12);
        let mut d = Data::new(&m);
        let th: f64 = -0.1;
        m.forward(&mut d, &Isometry3::identity(), &[th]).unwrap();
        // body CoM at (L sin th, 0, L cos th), foot CoM at the ankle
        let want = Vector3::new(4.0 * 0.15 * th.sin(), 0.0, 4.0 * 0.15 * th.cos()) / 4.12;
        assert!((d.com - want).norm() < 1e-12, "{} vs {want}", d.com);
        let mut j = DMatrix::zeros(3, 1);
        m.com_jacobian(&d, &mut j).unwrap();
        let want_j = Vector3::new(4.0 * 0.15 * th.cos(), 0.0, -4.0 * 0.15 * th.sin()) / 4.12;
        assert!((j.column(0) - want_j).norm() < 1e-12);
        let toe = m.frame_index("toe_contact").unwrap();
        let p = m.frame_jacobian(&d, toe, &mut j).unwrap();
        assert!((p - Vector3::new(0.06, 0.0, 0.0)).norm() < 1e-12);
        assert!(
            j.norm() < 1e-15,
            "contact points do not move with the ankle"
        );
    }

    #[test]
    fn bad_urdfs_name_the_culprit() {
        let bad_parent = PLANAR.replace(
            "<parent link=\"foot\"/>\n    <child link=\"body\"/>",
            "<parent link=\"nope\"/>\n    <child link=\"body\"/>",
        );
        assert_eq!(
            Model::from_str(&bad_parent).unwrap_err(),
            crate::ModelError::UnknownParent {
                joint: "ankle_pitch".into(),
                link: "nope".into()
            }
        );
        let neg = PLANAR.replace("<mass value=\"4.0\"/>", "<mass value=\"-4.0\"/>");
        assert!(
            matches!(Model::from_str(&neg), Err(crate::ModelError::Mass { link, .. }) if link == "body")
        );
        assert!(matches!(
            Model::from_str("<robot name=\"x\"><link name=\"a\"/>"),
            Err(crate::ModelError::Read { .. })
        ));
    }
}
