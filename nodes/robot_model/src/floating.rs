//! The free flyer's part of the algorithms ([`Root::FreeFlyer`]): the root link's pose
//! is given to [`Model::forward`] beside the joints (Pinocchio's `x y z qx qy qz qw`
//! through [`base_pose`]), and its velocity leads the generalised velocity,
//! `v = [v ω | joint rates]` (nq + 6) with v and ω the root origin's linear and the
//! angular velocity in the root frame, as Pinocchio orders them. Jacobians, gravity,
//! RNEA, the mass matrix and forward dynamics then have 6 leading base columns/entries;
//! a base entry of τ is the wrench on the root in its own frame.

use crate::crba::skew;
use crate::dynamics::{RootMotion, Workspace};
use crate::kinematics::Data;
#[cfg(doc)]
use crate::model::Root;
use crate::model::{Model, ModelError};
use nalgebra::{
    DMatrix, Isometry3, Matrix3, Quaternion, Translation3, UnitQuaternion, Vector3, Vector6,
};

/// Generalised velocities a floating base adds (Pinocchio's free flyer nv).
pub const BASE_DOF: usize = 6;

/// The root pose from Pinocchio's free-flyer coordinates `x y z qx qy qz qw`. The
/// quaternion must be finite and of unit norm within 1e-6 (it is normalised then).
pub fn base_pose(q7: &[f64; 7]) -> Result<Isometry3<f64>, ModelError> {
    let [x, y, z, qx, qy, qz, qw] = *q7;
    let norm = (qx * qx + qy * qy + qz * qz + qw * qw).sqrt();
    if !q7.iter().all(|c| c.is_finite()) || (norm - 1.0).abs() > 1e-6 {
        return Err(ModelError::BasePose(format!(
            "{q7:?}: expected finite x y z and a unit quaternion qx qy qz qw (norm {norm})"
        )));
    }
    Ok(Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_quaternion(Quaternion::new(qw, qx, qy, qz)),
    ))
}

impl Model {
    /// Adds `weight` times the base columns of the translational Jacobian of world point
    /// `p` (moving with the base) into `jac[.., 0..6]`.
    pub(crate) fn add_base_point_jacobian(
        &self,
        data: &Data,
        p: &Vector3<f64>,
        weight: f64,
        jac: &mut DMatrix<f64>,
    ) {
        let r = data.base.rotation.to_rotation_matrix();
        let lin: Matrix3<f64> = *r.matrix() * weight;
        let ang: Matrix3<f64> = -skew(&(p - data.base.translation.vector)) * r.matrix() * weight;
        for i in 0..3 {
            for j in 0..3 {
                jac[(i, j)] += lin[(i, j)];
                jac[(i, 3 + j)] += ang[(i, j)];
            }
        }
    }

    /// τ = RNEA(q, v, a) on the free flyer into `tau` (6 + nq): `v`, `a` are the
    /// generalised velocity and acceleration (base first, Pinocchio's order and frames).
    pub(crate) fn rnea_floating(
        &self,
        data: &Data,
        dynamics: &mut Workspace,
        v: &[f64],
        a: &[f64],
        g: f64,
        tau: &mut [f64],
    ) {
        let r = data.base.rotation;
        let (vl, wl) = (
            Vector3::new(v[0], v[1], v[2]),
            Vector3::new(v[3], v[4], v[5]),
        );
        let (al, dwl) = (
            Vector3::new(a[0], a[1], a[2]),
            Vector3::new(a[3], a[4], a[5]),
        );
        // The spatial acceleration's linear part plus ω × v is the origin's classical one.
        let root = RootMotion {
            omega: r * wl,
            omega_dot: r * dwl,
            acc: r * (al + wl.cross(&vl)) + Vector3::new(0.0, 0.0, g),
        };
        let (base, joints) = tau.split_at_mut(BASE_DOF);
        self.rnea_from(
            data,
            dynamics,
            &root,
            &v[BASE_DOF..],
            &a[BASE_DOF..],
            joints,
        );
        let f = r.inverse() * dynamics.force[0];
        let m = r.inverse() * dynamics.moment[0];
        base.copy_from_slice(&[f.x, f.y, f.z, m.x, m.y, m.z]);
    }

    /// The base's six motion axes at the world origin, (angular; linear) as in the CRBA.
    pub(crate) fn base_axes(&self, data: &Data) -> [Vector6<f64>; 6] {
        let r = data.base.rotation.to_rotation_matrix();
        let p0 = data.base.translation.vector;
        std::array::from_fn(|k| {
            let d = r.matrix().column(k % 3).into_owned();
            if k < 3 {
                Vector6::new(0.0, 0.0, 0.0, d.x, d.y, d.z)
            } else {
                let lin = p0.cross(&d);
                Vector6::new(d.x, d.y, d.z, lin.x, lin.y, lin.z)
            }
        })
    }

    /// M(q) on the free flyer ((6 + nq) square) into `out`.
    pub(crate) fn mass_matrix_floating(
        &self,
        data: &Data,
        dynamics: &mut Workspace,
        out: &mut DMatrix<f64>,
    ) {
        out.fill(0.0);
        self.crba_into(data, &mut dynamics.composite, out, BASE_DOF);
        let s = self.base_axes(data);
        let root = dynamics.composite[0];
        for k in 0..BASE_DOF {
            let f = root * s[k];
            for (l, sl) in s.iter().enumerate() {
                out[(l, k)] = sl.dot(&f);
            }
        }
        for i in 0..self.bodies.len() {
            if let Some((si, qi)) = self.motion_axis(data, i) {
                let f = dynamics.composite[i] * si;
                for (k, sk) in s.iter().enumerate() {
                    let m = sk.dot(&f);
                    out[(k, BASE_DOF + qi)] += m;
                    out[(BASE_DOF + qi, k)] += m;
                }
            }
        }
    }
}
