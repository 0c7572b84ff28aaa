//! Generalised gravity g(q) = ∂V/∂q, the joint torques that hold the robot still
//! against gravity (Pinocchio's `computeGeneralizedGravity`, RNEA at q̇ = q̈ = 0): with
//! V = Σ m_i g z_i, g(q) = M g J_com,zᵀ for a fixed base, whose own link does not move.

use crate::kinematics::Data;
use crate::model::Model;
use nalgebra::DMatrix;

impl Model {
    /// g(q) into `out` (length nq) for gravity `g` [m/s²] along −z; `jac` (3 x nq) is
    /// scratch. Needs [`Model::forward`] at q first. Allocates nothing.
    pub fn gravity_torques(&self, data: &Data, g: f64, jac: &mut DMatrix<f64>, out: &mut [f64]) {
        self.com_jacobian(data, jac);
        for (j, o) in out.iter_mut().enumerate() {
            *o = self.total_mass * g * jac[(2, j)];
        }
    }
}
