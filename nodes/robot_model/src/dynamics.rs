//! Inverse dynamics by the recursive Newton–Euler algorithm (RNEA: τ = M(q) q̈ +
//! C(q, q̇) q̇ + g(q)) and forward dynamics q̈ = M(q)⁻¹ (τ − C q̇ − g), for either root
//! joint (the free flyer's part in `floating.rs`), in world-aligned vectors: a forward pass of angular velocity and acceleration and of
//! the link origins' linear acceleration (gravity as an upward acceleration of the base),
//! a backward pass of forces and moments. Forward dynamics is the articulated-body
//! algorithm (`aba.rs`, O(n)) or, with mimic joints, a solve with the mass matrix (CRBA,
//! then a Cholesky factorisation in the workspace, O(n³)); the two agree (tested).
//! Nothing allocates once the [`Data`] workspace exists.

use crate::aba::AbaWork;
use crate::kinematics::Data;
use crate::model::{JointKind, Model, Root};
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

/// How [`Model::forward_dynamics`] solves ([`Data::method`]): the articulated-body
/// algorithm (O(n), no mimic joints), the mass matrix (CRBA, RNEA at zero acceleration
/// and a Cholesky solve, O(n³), any model), or `Auto`: the ABA where the model allows it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    #[default]
    Auto,
    Aba,
    Crba,
}

/// Why an algorithm gave no result: an argument of the wrong size for the model, or
/// (forward dynamics) no solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ComputeError {
    #[error("{what} has {got} entries, expected {expected} (the model's {of})")]
    Length {
        what: &'static str,
        of: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("{what} is {rows} x {cols}, expected {expected_rows} x {expected_cols} (the model's nv columns)")]
    Shape {
        what: &'static str,
        rows: usize,
        cols: usize,
        expected_rows: usize,
        expected_cols: usize,
    },
    #[error("the articulated-body algorithm needs a model without mimic joints (use Method::Crba or Auto)")]
    AbaWithMimic,
    #[error("the inertia is singular or not finite (the mass matrix is not positive definite)")]
    Singular,
}

/// `got == expected`, else [`ComputeError::Length`] naming `what`.
pub(crate) fn check_len(
    what: &'static str,
    of: &'static str,
    expected: usize,
    got: usize,
) -> Result<(), ComputeError> {
    if got == expected {
        Ok(())
    } else {
        Err(ComputeError::Length {
            what,
            of,
            expected,
            got,
        })
    }
}

/// `m` is `rows` x `cols`, else [`ComputeError::Shape`] naming `what`.
pub(crate) fn check_shape(
    what: &'static str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), ComputeError> {
    if m.nrows() == rows && m.ncols() == cols {
        Ok(())
    } else {
        Err(ComputeError::Shape {
            what,
            rows: m.nrows(),
            cols: m.ncols(),
            expected_rows: rows,
            expected_cols: cols,
        })
    }
}

/// The per-body vectors and matrices the dynamics reuse, part of [`Data`]. The
/// algorithms read `Data`'s kinematics while they write these, so an entry point takes
/// the workspace out of `Data` for the call ([`Data::with_work`]: a move of the vectors'
/// headers, nothing allocated) and puts it back.
#[derive(Debug, Clone, Default)]
pub(crate) struct Workspace {
    omega: Vec<Vector3<f64>>,
    omega_dot: Vec<Vector3<f64>>,
    acc: Vec<Vector3<f64>>,
    pub(crate) force: Vec<Vector3<f64>>,
    pub(crate) moment: Vec<Vector3<f64>>,
    pub(crate) composite: Vec<Matrix6<f64>>,
    pub(crate) mass: DMatrix<f64>,
    pub(crate) rhs: Vec<f64>,
    /// Scratch 3 x nv Jacobian (the fixed base's gravity).
    pub(crate) jac: DMatrix<f64>,
    pub(crate) aba: AbaWork,
}

impl Workspace {
    /// Sized for `model`'s bodies and velocities ([`Model::nv`]).
    pub(crate) fn new(model: &Model) -> Self {
        let b = model.bodies.len();
        let n = model.nv();
        Self {
            omega: vec![Vector3::zeros(); b],
            omega_dot: vec![Vector3::zeros(); b],
            acc: vec![Vector3::zeros(); b],
            force: vec![Vector3::zeros(); b],
            moment: vec![Vector3::zeros(); b],
            composite: vec![Matrix6::zeros(); b],
            mass: DMatrix::zeros(n, n),
            rhs: vec![0.0; n],
            jac: DMatrix::zeros(3, n),
            aba: AbaWork::new(b),
        }
    }
}

impl Model {
    /// τ = RNEA(q, v, a) into `tau`, gravity `g` along −z; `v`, `a`, `tau` are nv long
    /// ([`Model::nv`]; on a free flyer the base first, Pinocchio's order and frames, and
    /// τ's base entries the wrench on the root in its frame). Needs [`Model::forward`].
    pub fn rnea(
        &self,
        data: &mut Data,
        v: &[f64],
        a: &[f64],
        g: f64,
        tau: &mut [f64],
    ) -> Result<(), ComputeError> {
        let nv = self.nv();
        check_len("v", "nv", nv, v.len())?;
        check_len("a", "nv", nv, a.len())?;
        check_len("tau", "nv", nv, tau.len())?;
        data.with_work(|data, w| self.rnea_any(data, w, v, a, g, tau));
        Ok(())
    }

    /// RNEA for the model's root, the lengths checked.
    pub(crate) fn rnea_any(
        &self,
        data: &Data,
        w: &mut Workspace,
        v: &[f64],
        a: &[f64],
        g: f64,
        tau: &mut [f64],
    ) {
        match self.root {
            Root::Fixed => {
                let root = RootMotion {
                    omega: Vector3::zeros(),
                    omega_dot: Vector3::zeros(),
                    acc: Vector3::new(0.0, 0.0, g),
                };
                self.rnea_from(data, w, &root, v, a, tau);
            }
            Root::FreeFlyer => self.rnea_floating(data, w, v, a, g, tau),
        }
    }

    /// RNEA with the root link moving as `root` (gravity included in `root.acc`): the
    /// joint torques into `tau`; the root's total force and moment (about its origin,
    /// world-aligned) are left in `dynamics.force[0]`, `dynamics.moment[0]`.
    pub(crate) fn rnea_from(
        &self,
        data: &Data,
        w: &mut Workspace,
        root: &RootMotion,
        v: &[f64],
        a: &[f64],
        tau: &mut [f64],
    ) {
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

    /// Forward dynamics: the acceleration for the torques `tau` at velocities `v` into
    /// `acc`, each nv long ([`Model::nv`]; on a free flyer the base entries first, tau's
    /// the external wrench on the root in its frame, usually zero), gravity `g` along −z,
    /// by `data.method`. Needs [`Model::forward`] at q.
    pub fn forward_dynamics(
        &self,
        data: &mut Data,
        v: &[f64],
        tau: &[f64],
        g: f64,
        acc: &mut [f64],
    ) -> Result<(), ComputeError> {
        let n = self.nv();
        check_len("v", "nv", n, v.len())?;
        check_len("tau", "nv", n, tau.len())?;
        check_len("acc", "nv", n, acc.len())?;
        let aba = match data.method {
            Method::Auto => self.supports_aba(),
            Method::Aba if !self.supports_aba() => return Err(ComputeError::AbaWithMimic),
            Method::Aba => true,
            Method::Crba => false,
        };
        let solved = data.with_work(|data, w| {
            if aba {
                self.aba(data, w, v, tau, g, acc)
            } else {
                self.forward_dynamics_crba(data, w, v, tau, g, acc)
            }
        });
        if solved {
            Ok(())
        } else {
            Err(ComputeError::Singular)
        }
    }

    /// acc by M(q) acc = τ − h (CRBA, RNEA at zero acceleration, Cholesky; O(n³)), for
    /// either root: any model, mimic joints included. False when M(q) is not positive
    /// definite.
    pub(crate) fn forward_dynamics_crba(
        &self,
        data: &Data,
        w: &mut Workspace,
        v: &[f64],
        tau: &[f64],
        g: f64,
        acc: &mut [f64],
    ) -> bool {
        solve_forward(
            w,
            tau,
            acc,
            |w, zero, h| self.rnea_any(data, w, v, zero, g, h),
            |w, m| self.mass_matrix_any(data, w, m),
        )
    }
}

/// Forward dynamics from its two parts: the bias h = C q̇ + g (`bias` is RNEA at zero
/// acceleration, given `acc` zeroed as that acceleration), then M(q) (`mass`), then
/// `M acc = tau − h` by Cholesky. Uses the workspace's `rhs` and `mass` (nv long).
pub(crate) fn solve_forward(
    w: &mut Workspace,
    tau: &[f64],
    acc: &mut [f64],
    bias: impl FnOnce(&mut Workspace, &[f64], &mut [f64]),
    mass: impl FnOnce(&mut Workspace, &mut DMatrix<f64>),
) -> bool {
    acc.fill(0.0);
    let mut h = std::mem::take(&mut w.rhs);
    bias(w, acc, &mut h);
    for (x, t) in h.iter_mut().zip(tau) {
        *x = t - *x;
    }
    let mut m = std::mem::take(&mut w.mass);
    mass(w, &mut m);
    let ok = cholesky_solve(&mut m, &h, acc);
    w.rhs = h;
    w.mass = m;
    ok
}
