//! The joint-space mass matrix M(q) by the composite-rigid-body algorithm (CRBA, what
//! Pinocchio's `crba` computes): spatial inertias and joint motion axes expressed at the
//! world origin, so that the composite inertia of each subtree is a plain sum and
//! M[i][j] = S_jᵀ I_c(i) S_i for every joint j on the path from i to the root. A mimic
//! joint's axis carries its multiplier and its entries add to its master's.
//! O(bodies · depth); no allocation given the workspace. The free flyer's rows and
//! columns are in `floating.rs`.

use crate::dynamics::{check_shape, ComputeError, Workspace};
use crate::kinematics::Data;
use crate::model::{JointKind, Model, Root};
use nalgebra::{DMatrix, Matrix3, Matrix6, Point3, Vector3, Vector6};

/// The cross-product matrix [v]×.
pub(crate) fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl Model {
    /// Body `i`'s joint motion axis at the world origin, (angular; linear), with its
    /// multiplier, and its q index; None for a fixed joint.
    pub(crate) fn motion_axis(&self, data: &Data, i: usize) -> Option<(Vector6<f64>, usize)> {
        let s = data.joint_axes[i];
        match self.bodies[i].joint {
            JointKind::Revolute { q_index, scale, .. } => {
                let o = data.joint_origins[i];
                let lin = o.cross(&s);
                Some((
                    Vector6::new(s.x, s.y, s.z, lin.x, lin.y, lin.z) * scale,
                    q_index,
                ))
            }
            JointKind::Prismatic { q_index, scale, .. } => {
                Some((Vector6::new(0.0, 0.0, 0.0, s.x, s.y, s.z) * scale, q_index))
            }
            JointKind::Fixed => None,
        }
    }

    /// Body `i`'s spatial inertia at the world origin, (angular; linear) ordering: the
    /// momentum (about the origin; linear) of the body moving with a spatial velocity.
    pub(crate) fn spatial_inertia(&self, data: &Data, i: usize) -> Matrix6<f64> {
        let b = &self.bodies[i];
        let c = (data.placements[i] * Point3::from(b.com)).coords;
        let r = data.placements[i].rotation.to_rotation_matrix();
        let ic = r.matrix() * b.inertia * r.matrix().transpose();
        let cx = skew(&c);
        let mut m6 = Matrix6::zeros();
        m6.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(ic + cx * cx.transpose() * b.mass));
        m6.fixed_view_mut::<3, 3>(0, 3).copy_from(&(cx * b.mass));
        m6.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(cx.transpose() * b.mass));
        m6.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Matrix3::identity() * b.mass));
        m6
    }

    /// M(q) into `out` (nv x nv, [`Model::nv`]; on a free flyer the base's 6 rows and
    /// columns first). Needs [`Model::forward`] at q.
    pub fn mass_matrix(&self, data: &mut Data, out: &mut DMatrix<f64>) -> Result<(), ComputeError> {
        let nv = self.nv();
        check_shape("out", out, nv, nv)?;
        data.with_work(|data, w| self.mass_matrix_any(data, w, out));
        Ok(())
    }

    /// M(q) for the model's root, the shape checked.
    pub(crate) fn mass_matrix_any(&self, data: &Data, w: &mut Workspace, out: &mut DMatrix<f64>) {
        match self.root {
            Root::Fixed => {
                out.fill(0.0);
                self.crba_into(data, &mut w.composite, out, 0);
            }
            Root::FreeFlyer => self.mass_matrix_floating(data, w, out),
        }
    }

    /// Adds the joint block of M(q) to `out` at rows and columns `off..off + nq`, leaving
    /// in `composite[i]` the composite inertia of the subtree at body `i` (world origin).
    pub(crate) fn crba_into(
        &self,
        data: &Data,
        composite: &mut [Matrix6<f64>],
        out: &mut DMatrix<f64>,
        off: usize,
    ) {
        for (i, c) in composite.iter_mut().enumerate().take(self.bodies.len()) {
            *c = self.spatial_inertia(data, i);
        }
        // Children come after their parents: accumulate subtrees from the leaves up.
        for i in (0..self.bodies.len()).rev() {
            if let Some(p) = self.bodies[i].parent {
                let ci = composite[i];
                composite[p] += ci;
            }
        }
        for (i, ci) in composite.iter().enumerate().take(self.bodies.len()) {
            let Some((si, qi)) = self.motion_axis(data, i) else {
                continue;
            };
            let f = ci * si;
            let qi = qi + off;
            out[(qi, qi)] += si.dot(&f);
            let mut k = self.bodies[i].parent;
            while let Some(j) = k {
                if let Some((sj, qj)) = self.motion_axis(data, j) {
                    let v = sj.dot(&f);
                    out[(qi, qj + off)] += v;
                    out[(qj + off, qi)] += v;
                }
                k = self.bodies[j].parent;
            }
        }
    }
}
