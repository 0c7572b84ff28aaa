//! The joint-space mass matrix M(q) (what Pinocchio's CRBA computes), as the sum over
//! bodies of m_i J_v,iᵀ J_v,i + J_ω,iᵀ (R_i I_i R_iᵀ) J_ω,i, with J_v,i the Jacobian of
//! body i's CoM and J_ω,i its angular Jacobian, both world-aligned. O(bodies · nq²); no
//! allocation given the scratch matrices.

use crate::kinematics::Data;
use crate::model::{JointKind, Model};
use nalgebra::{DMatrix, Point3};

impl Model {
    /// Adds the angular Jacobian (3 x nq) of body `body` to `jac`: the world axis of each
    /// revolute ancestor joint. Needs [`Model::forward`] first.
    pub fn add_angular_jacobian(&self, data: &Data, body: usize, jac: &mut DMatrix<f64>) {
        let mut k = Some(body);
        while let Some(i) = k {
            if let JointKind::Revolute { q_index, scale, .. } = self.bodies[i].joint {
                for r in 0..3 {
                    jac[(r, q_index)] += data.joint_axes[i][r] * scale;
                }
            }
            k = self.bodies[i].parent;
        }
    }

    /// M(q) into `out` (nq x nq); `jv`, `jw` (3 x nq) are scratch. Needs
    /// [`Model::forward`] at q first.
    pub fn mass_matrix(
        &self,
        data: &Data,
        jv: &mut DMatrix<f64>,
        jw: &mut DMatrix<f64>,
        out: &mut DMatrix<f64>,
    ) {
        let n = self.nq();
        out.fill(0.0);
        for (i, b) in self.bodies.iter().enumerate() {
            if b.mass <= 0.0 {
                continue;
            }
            jv.fill(0.0);
            jw.fill(0.0);
            let c = (data.placements[i] * Point3::from(b.com)).coords;
            self.add_point_jacobian(data, i, &c, 1.0, jv);
            self.add_angular_jacobian(data, i, jw);
            let r = data.placements[i].rotation.to_rotation_matrix();
            let iw = r.matrix() * b.inertia * r.matrix().transpose();
            for a in 0..n {
                for bb in a..n {
                    let mut v = 0.0;
                    for x in 0..3 {
                        v += b.mass * jv[(x, a)] * jv[(x, bb)];
                        for y in 0..3 {
                            v += jw[(x, a)] * iw[(x, y)] * jw[(y, bb)];
                        }
                    }
                    out[(a, bb)] += v;
                }
            }
        }
        for a in 0..n {
            for bb in 0..a {
                out[(a, bb)] = out[(bb, a)];
            }
        }
    }
}
