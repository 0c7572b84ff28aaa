//! Inverse dynamics by the recursive Newton–Euler algorithm (RNEA: τ = M(q) q̈ +
//! C(q, q̇) q̇ + g(q)) and forward dynamics q̈ = M(q)⁻¹ (τ − C q̇ − g) for a fixed base,
//! in world-aligned vectors: a forward pass of angular velocity and acceleration and of
//! the link origins' linear acceleration (gravity as an upward acceleration of the base),
//! a backward pass of forces and moments. Forward dynamics is the articulated-body
//! algorithm (`aba.rs`, O(n)) or, with mimic joints, a solve with the mass matrix (CRBA,
//! then a Cholesky factorisation in the workspace, O(n³)); the two agree (tested).
//! Nothing allocates once the [`Dynamics`] workspace exists.

use crate::aba::AbaWork;
use crate::kinematics::Data;
use crate::model::{JointKind, Model};
use nalgebra::{DMatrix, Matrix6, Point3, Vector3};

/// How the root link moves (world-aligned, at its origin): angular velocity and
/// acceleration, and the origin's linear acceleration with gravity's upward `g` added.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RootMotion {
    pub omega: Vector3<f64>,
    pub omega_dot: Vector3<f64>,
    pub acc: Vector3<f64>,
}

/// Solves `m x = b` for a symmetric positive definite `m` (n x n, n = `b.len()`) by an
/// in-place Cholesky factorisation `m = L Lᵀ` (lower triangle) and two triangular solves.
/// False (x untouched beyond the failure) when `m` is not positive definite.
pub(crate) fn cholesky_solve(m: &mut DMatrix<f64>, b: &[f64], x: &mut [f64]) -> bool {
    let n = b.len();
    for j in 0..n {
        let mut d = m[(j, j)];
        for k in 0..j {
            d -= m[(j, k)] * m[(j, k)];
        }
        if d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        m[(j, j)] = d;
        for i in j + 1..n {
            let mut s = m[(i, j)];
            for k in 0..j {
                s -= m[(i, k)] * m[(j, k)];
            }
            m[(i, j)] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= m[(i, k)] * x[k];
        }
        x[i] = s / m[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in i + 1..n {
            s -= m[(k, i)] * x[k];
        }
        x[i] = s / m[(i, i)];
    }
    true
}

/// The root joint a [`Dynamics`] workspace is for: the first body fixed to the world, or
/// on a free flyer (6 base velocities first, Pinocchio's order).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Root {
    Fixed,
    FreeFlyer,
}

/// How [`Model::forward_dynamics`] solves: the articulated-body algorithm (O(n), no mimic
/// joints), the mass matrix (CRBA, RNEA at zero acceleration and a Cholesky solve,
/// O(n³), any model), or `Auto`: the ABA where the model allows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    #[default]
    Auto,
    Aba,
    Crba,
}

/// Why forward dynamics gave no acceleration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    #[error("{what} has {got} entries, expected {expected} (the workspace's velocities)")]
    Length {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("the articulated-body algorithm needs a model without mimic joints (use Method::Crba or Auto)")]
    AbaWithMimic,
    #[error("the inertia is singular or not finite (the mass matrix is not positive definite)")]
    Singular,
}

/// The per-body vectors and matrices the dynamics reuse, for one root joint, and the
/// forward-dynamics method (`method`, default [`Method::Auto`]).
#[derive(Debug, Clone)]
pub struct Dynamics {
    pub method: Method,
    root: Root,
    omega: Vec<Vector3<f64>>,
    omega_dot: Vec<Vector3<f64>>,
    acc: Vec<Vector3<f64>>,
    pub(crate) force: Vec<Vector3<f64>>,
    pub(crate) moment: Vec<Vector3<f64>>,
    pub(crate) composite: Vec<Matrix6<f64>>,
    pub(crate) mass: DMatrix<f64>,
    pub(crate) rhs: Vec<f64>,
    pub(crate) aba: AbaWork,
}

impl Dynamics {
    /// The workspace of a fixed-base model.
    pub fn new(model: &Model) -> Self {
        Self::sized(model, Root::Fixed, model.nq())
    }

    /// The workspace of the model on a free flyer (6 + nq velocities).
    pub fn floating(model: &Model) -> Self {
        Self::sized(model, Root::FreeFlyer, model.nq() + 6)
    }

    /// The root joint this workspace is for.
    pub fn root(&self) -> Root {
        self.root
    }

    fn sized(model: &Model, root: Root, n: usize) -> Self {
        let b = model.bodies.len();
        Self {
            method: Method::Auto,
            root,
            omega: vec![Vector3::zeros(); b],
            omega_dot: vec![Vector3::zeros(); b],
            acc: vec![Vector3::zeros(); b],
            force: vec![Vector3::zeros(); b],
            moment: vec![Vector3::zeros(); b],
            composite: vec![Matrix6::zeros(); b],
            mass: DMatrix::zeros(n, n),
            rhs: vec![0.0; n],
            aba: AbaWork::new(b),
        }
    }
}

impl Model {
    /// τ = RNEA(q, q̇, q̈) into `tau`, gravity `g` along −z. Needs [`Model::forward`] at q.
    pub fn rnea(
        &self,
        data: &Data,
        dynamics: &mut Dynamics,
        v: &[f64],
        a: &[f64],
        g: f64,
        tau: &mut [f64],
    ) {
        let root = RootMotion {
            omega: Vector3::zeros(),
            omega_dot: Vector3::zeros(),
            acc: Vector3::new(0.0, 0.0, g),
        };
        self.rnea_from(data, dynamics, &root, v, a, tau);
    }

    /// RNEA with the root link moving as `root` (gravity included in `root.acc`): the
    /// joint torques into `tau`; the root's total force and moment (about its origin,
    /// world-aligned) are left in `dynamics.force[0]`, `dynamics.moment[0]`.
    pub(crate) fn rnea_from(
        &self,
        data: &Data,
        dynamics: &mut Dynamics,
        root: &RootMotion,
        v: &[f64],
        a: &[f64],
        tau: &mut [f64],
    ) {
        let w = dynamics;
        for (i, b) in self.bodies.iter().enumerate() {
            let p_i = data.placements[i].translation.vector;
            let (om_p, omd_p, acc_p, p_p) = match b.parent {
                Some(p) => (
                    w.omega[p],
                    w.omega_dot[p],
                    w.acc[p],
                    data.placements[p].translation.vector,
                ),
                None => (root.omega, root.omega_dot, root.acc, p_i),
            };
            let r = p_i - p_p;
            let mut acc = acc_p + omd_p.cross(&r) + om_p.cross(&om_p.cross(&r));
            let s = data.joint_axes[i];
            let (om, omd) = match b.joint {
                JointKind::Revolute { q_index, scale, .. } => {
                    let (qd, qdd) = (scale * v[q_index], scale * a[q_index]);
                    (om_p + s * qd, omd_p + s * qdd + om_p.cross(&(s * qd)))
                }
                JointKind::Prismatic { q_index, scale, .. } => {
                    let (qd, qdd) = (scale * v[q_index], scale * a[q_index]);
                    acc += s * qdd + 2.0 * om_p.cross(&(s * qd));
                    (om_p, omd_p)
                }
                JointKind::Fixed => (om_p, omd_p),
            };
            w.omega[i] = om;
            w.omega_dot[i] = omd;
            w.acc[i] = acc;
            // Newton and Euler for the body, about its CoM.
            let c = (data.placements[i] * Point3::from(b.com)).coords - p_i;
            let a_c = acc + omd.cross(&c) + om.cross(&om.cross(&c));
            let rot = data.placements[i].rotation.to_rotation_matrix();
            let iw = rot.matrix() * b.inertia * rot.matrix().transpose();
            let f = b.mass * a_c;
            w.force[i] = f;
            w.moment[i] = iw * omd + om.cross(&(iw * om)) + c.cross(&f);
        }
        // Backward: children (later in the list) pass their loads to their parents; a
        // mimic joint adds its load, times its multiplier, to its master's torque.
        tau.fill(0.0);
        for i in (0..self.bodies.len()).rev() {
            let b = &self.bodies[i];
            match b.joint {
                JointKind::Revolute { q_index, scale, .. } => {
                    tau[q_index] += scale * data.joint_axes[i].dot(&w.moment[i])
                }
                JointKind::Prismatic { q_index, scale, .. } => {
                    tau[q_index] += scale * data.joint_axes[i].dot(&w.force[i])
                }
                JointKind::Fixed => {}
            }
            if let Some(p) = b.parent {
                let r =
                    data.placements[i].translation.vector - data.placements[p].translation.vector;
                let (f, m) = (w.force[i], w.moment[i]);
                w.force[p] += f;
                w.moment[p] += m + r.cross(&f);
            }
        }
    }

    /// Forward dynamics, the one entry point for both roots: the acceleration for the
    /// torques `tau` at velocities `v` into `acc`, each as long as the workspace's
    /// velocities (nq for [`Root::Fixed`]; 6 + nq for [`Root::FreeFlyer`], the base
    /// entries first: tau's is the external wrench on the root in its frame, usually
    /// zero), gravity `g` along −z, by `dynamics.method`. Needs [`Model::forward`] (fixed)
    /// or [`Model::forward_floating`] (free flyer) at q.
    pub fn forward_dynamics(
        &self,
        data: &Data,
        dynamics: &mut Dynamics,
        v: &[f64],
        tau: &[f64],
        g: f64,
        acc: &mut [f64],
    ) -> Result<(), DynamicsError> {
        let n = dynamics.rhs.len();
        for (what, got) in [("v", v.len()), ("tau", tau.len()), ("acc", acc.len())] {
            if got != n {
                return Err(DynamicsError::Length {
                    what,
                    expected: n,
                    got,
                });
            }
        }
        let aba = match dynamics.method {
            Method::Auto => self.supports_aba(),
            Method::Aba if !self.supports_aba() => return Err(DynamicsError::AbaWithMimic),
            Method::Aba => true,
            Method::Crba => false,
        };
        let solved = match (dynamics.root, aba) {
            (Root::Fixed, true) => self.forward_dynamics_aba(data, dynamics, v, tau, g, acc),
            (Root::Fixed, false) => self.forward_dynamics_crba(data, dynamics, v, tau, g, acc),
            (Root::FreeFlyer, true) => {
                self.forward_dynamics_floating_aba(data, dynamics, v, tau, g, acc)
            }
            (Root::FreeFlyer, false) => {
                self.forward_dynamics_floating_crba(data, dynamics, v, tau, g, acc)
            }
        };
        if solved {
            Ok(())
        } else {
            Err(DynamicsError::Singular)
        }
    }

    /// q̈ by M(q) q̈ = τ − h (CRBA, RNEA at zero acceleration, Cholesky; O(n³)): any
    /// model, mimic joints included. False when M(q) is not positive definite.
    pub(crate) fn forward_dynamics_crba(
        &self,
        data: &Data,
        dynamics: &mut Dynamics,
        v: &[f64],
        tau: &[f64],
        g: f64,
        qdd: &mut [f64],
    ) -> bool {
        solve_forward(
            dynamics,
            tau,
            qdd,
            |d, zero, h| self.rnea(data, d, v, zero, g, h),
            |d, m| self.mass_matrix_crba(data, &mut d.composite, m),
        )
    }
}

/// Forward dynamics from its two parts, shared by the fixed and the floating base: the
/// bias h = C q̇ + g (`bias` is RNEA at zero acceleration, given `acc` zeroed as that
/// acceleration), then M(q) (`mass`), then `M acc = tau − h` by Cholesky. Uses the
/// workspace's `rhs` and `mass`, sized for the model's velocities.
pub(crate) fn solve_forward(
    dynamics: &mut Dynamics,
    tau: &[f64],
    acc: &mut [f64],
    bias: impl FnOnce(&mut Dynamics, &[f64], &mut [f64]),
    mass: impl FnOnce(&mut Dynamics, &mut DMatrix<f64>),
) -> bool {
    acc.fill(0.0);
    let mut h = std::mem::take(&mut dynamics.rhs);
    bias(dynamics, acc, &mut h);
    for (x, t) in h.iter_mut().zip(tau) {
        *x = t - *x;
    }
    let mut m = std::mem::take(&mut dynamics.mass);
    mass(dynamics, &mut m);
    let ok = cholesky_solve(&mut m, &h, acc);
    dynamics.rhs = h;
    dynamics.mass = m;
    ok
}
