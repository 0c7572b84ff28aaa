//! Forward dynamics by Featherstone's articulated-body algorithm (ABA, *Rigid Body
//! Dynamics Algorithms* ch. 7), O(n): what Pinocchio's `aba` computes. Spatial vectors
//! are (angular; linear) at the world origin, as in the CRBA (`crba.rs`), so no
//! coordinate transform is needed between a body and its parent; gravity enters as an
//! upward acceleration of the base. A mimic joint couples two bodies to one variable,
//! which the recursion cannot express (Pinocchio's ABA refuses them too):
//! [`Model::forward_dynamics`] then solves with the mass matrix instead.

use crate::dynamics::Workspace;
use crate::floating::BASE_DOF;
use crate::kinematics::Data;
use crate::model::{JointKind, Model, Root};
use nalgebra::{Matrix6, Vector3, Vector6};

/// The spatial motion cross product v ×ₘ m.
fn cross_motion(v: &Vector6<f64>, m: &Vector6<f64>) -> Vector6<f64> {
    let (w, vo) = (v.fixed_rows::<3>(0), v.fixed_rows::<3>(3));
    let (mw, mv) = (m.fixed_rows::<3>(0), m.fixed_rows::<3>(3));
    let a = w.cross(&mw);
    let l = w.cross(&mv) + vo.cross(&mw);
    Vector6::new(a.x, a.y, a.z, l.x, l.y, l.z)
}

/// The spatial force cross product v ×f f.
fn cross_force(v: &Vector6<f64>, f: &Vector6<f64>) -> Vector6<f64> {
    let (w, vo) = (v.fixed_rows::<3>(0), v.fixed_rows::<3>(3));
    let (n, fl) = (f.fixed_rows::<3>(0), f.fixed_rows::<3>(3));
    let a = w.cross(&n) + vo.cross(&fl);
    let l = w.cross(&fl);
    Vector6::new(a.x, a.y, a.z, l.x, l.y, l.z)
}

/// The per-body quantities of the recursion.
#[derive(Debug, Clone, Default)]
pub(crate) struct AbaWork {
    velocity: Vec<Vector6<f64>>,
    bias_acc: Vec<Vector6<f64>>,
    bias_force: Vec<Vector6<f64>>,
    u_axis: Vec<Vector6<f64>>,
    d: Vec<f64>,
    u: Vec<f64>,
    acc: Vec<Vector6<f64>>,
}

impl AbaWork {
    pub(crate) fn new(bodies: usize) -> Self {
        Self {
            velocity: vec![Vector6::zeros(); bodies],
            bias_acc: vec![Vector6::zeros(); bodies],
            bias_force: vec![Vector6::zeros(); bodies],
            u_axis: vec![Vector6::zeros(); bodies],
            d: vec![0.0; bodies],
            u: vec![0.0; bodies],
            acc: vec![Vector6::zeros(); bodies],
        }
    }
}

impl Model {
    /// True when every moving body has a variable of its own (no `<mimic>` joint), so
    /// the articulated-body recursion applies.
    pub fn supports_aba(&self) -> bool {
        self.bodies
            .iter()
            .filter(|b| b.joint != JointKind::Fixed)
            .count()
            == self.nq()
    }

    /// Passes 1 and 2: velocities and bias accelerations from the root (moving as
    /// `root_velocity`), then articulated inertias (in `dynamics.composite`) and bias
    /// forces from the leaves, each body's folded into its parent's. `v` are the joint
    /// rates, `tau` the joint torques.
    fn aba_inward(
        &self,
        data: &Data,
        w: &mut Workspace,
        root_velocity: &Vector6<f64>,
        v: &[f64],
        tau: &[f64],
    ) {
        for (i, b) in self.bodies.iter().enumerate() {
            let vp = b.parent.map_or(*root_velocity, |p| w.aba.velocity[p]);
            let (vi, ci) = match self.motion_axis(data, i) {
                Some((s, q)) => {
                    let vj = s * v[q];
                    (vp + vj, cross_motion(&vp, &vj))
                }
                None => (vp, Vector6::zeros()),
            };
            w.aba.velocity[i] = vi;
            w.aba.bias_acc[i] = ci;
            let inertia = self.spatial_inertia(data, i);
            w.aba.bias_force[i] = cross_force(&vi, &(inertia * vi));
            w.composite[i] = inertia;
        }
        for i in (0..self.bodies.len()).rev() {
            let ia = w.composite[i];
            let pa = w.aba.bias_force[i];
            let (ia_child, pa_child) = match self.motion_axis(data, i) {
                Some((s, q)) => {
                    let u_axis = ia * s;
                    let d = s.dot(&u_axis);
                    let u = tau[q] - s.dot(&pa);
                    w.aba.u_axis[i] = u_axis;
                    w.aba.d[i] = d;
                    w.aba.u[i] = u;
                    let reduced = ia - u_axis * u_axis.transpose() / d;
                    (reduced, pa + reduced * w.aba.bias_acc[i] + u_axis * (u / d))
                }
                None => (ia, pa + ia * w.aba.bias_acc[i]),
            };
            if let Some(p) = self.bodies[i].parent {
                w.composite[p] += ia_child;
                w.aba.bias_force[p] += pa_child;
            }
        }
    }

    /// Pass 3: accelerations from the root (accelerating as `root_acc`, gravity's
    /// upward g included) out, the joint accelerations into `qdd`.
    fn aba_outward(
        &self,
        data: &Data,
        w: &mut Workspace,
        root_acc: &Vector6<f64>,
        qdd: &mut [f64],
    ) {
        for (i, b) in self.bodies.iter().enumerate() {
            let Some(parent) = b.parent else {
                w.aba.acc[i] = *root_acc;
                continue;
            };
            let a = w.aba.acc[parent] + w.aba.bias_acc[i];
            w.aba.acc[i] = match self.motion_axis(data, i) {
                Some((s, q)) => {
                    let x = (w.aba.u[i] - w.aba.u_axis[i].dot(&a)) / w.aba.d[i];
                    qdd[q] = x;
                    a + s * x
                }
                None => a,
            };
        }
    }

    /// The acceleration from τ by the articulated-body algorithm into `acc` (nv long,
    /// for the model's root). Needs [`Model::forward`] at q. False for a model with mimic
    /// joints ([`Model::supports_aba`]) or a singular articulated inertia.
    pub(crate) fn aba(
        &self,
        data: &Data,
        dynamics: &mut Workspace,
        v: &[f64],
        tau: &[f64],
        g: f64,
        acc: &mut [f64],
    ) -> bool {
        if !self.supports_aba() {
            return false;
        }
        match self.root {
            Root::Fixed => {
                self.aba_inward(data, dynamics, &Vector6::zeros(), v, tau);
                let up = Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, g);
                self.aba_outward(data, dynamics, &up, acc);
                acc.iter().all(|x| x.is_finite())
            }
            Root::FreeFlyer => self.aba_free_flyer(data, dynamics, v, tau, g, acc),
        }
    }

    /// [`Model::aba`] on the free flyer: the generalised acceleration (6 + nq,
    /// Pinocchio's free-flyer order) for `tau` (base entries: the wrench on the root in
    /// its frame). False for a singular inertia.
    fn aba_free_flyer(
        &self,
        data: &Data,
        dynamics: &mut Workspace,
        v: &[f64],
        tau: &[f64],
        g: f64,
        acc: &mut [f64],
    ) -> bool {
        let s = self.base_axes(data);
        let root_velocity: Vector6<f64> = (0..BASE_DOF).map(|k| s[k] * v[k]).sum();
        let (base_acc, joint_acc) = acc.split_at_mut(BASE_DOF);
        self.aba_inward(
            data,
            dynamics,
            &root_velocity,
            &v[BASE_DOF..],
            &tau[BASE_DOF..],
        );
        // The root's articulated inertia and bias force in base coordinates:
        // (Sᵀ Iᴬ S) x = τ_base − Sᵀ pᴬ, x the base acceleration with gravity's g added.
        let ia = dynamics.composite[0];
        let pa = dynamics.aba.bias_force[0];
        let mut m = Matrix6::zeros();
        let mut rhs = Vector6::zeros();
        for k in 0..BASE_DOF {
            let f = ia * s[k];
            for l in 0..BASE_DOF {
                m[(l, k)] = s[l].dot(&f);
            }
            rhs[k] = tau[k] - s[k].dot(&pa);
        }
        let Some(chol) = m.cholesky() else {
            return false;
        };
        let x = chol.solve(&rhs);
        let root_acc: Vector6<f64> = (0..BASE_DOF).map(|k| s[k] * x[k]).sum();
        self.aba_outward(data, dynamics, &root_acc, joint_acc);
        // Gravity's upward g, in the base's linear coordinates, taken back out.
        let up = data.base.rotation.inverse() * Vector3::new(0.0, 0.0, g);
        for k in 0..BASE_DOF {
            base_acc[k] = x[k] - if k < 3 { up[k] } else { 0.0 };
        }
        acc.iter().all(|x| x.is_finite())
    }
}
