//! Generalised gravity g(q) = ∂V/∂q, the torques that hold the robot still against
//! gravity (Pinocchio's `computeGeneralizedGravity`). On a fixed root, whose own link
//! does not move, with V = Σ m_i g z_i: g(q) = M g J_com,zᵀ; on a free flyer, RNEA at
//! v = a = 0 (the base entries are then the wrench that would hold the root).

use crate::dynamics::{check_len, ComputeError};
use crate::kinematics::Data;
use crate::model::{Model, Root};

impl Model {
    /// g(q) into `out` (nv long, [`Model::nv`]) for gravity `g` [m/s²] along −z. Needs
    /// [`Model::forward`] at q. Allocates nothing.
    pub fn gravity(&self, data: &mut Data, g: f64, out: &mut [f64]) -> Result<(), ComputeError> {
        check_len("out", "nv", self.nv(), out.len())?;
        data.with_work(|data, w| match self.root {
            Root::Fixed => {
                self.com_jacobian(data, &mut w.jac)?;
                for (o, jz) in out.iter_mut().zip(w.jac.row(2).iter()) {
                    *o = self.total_mass * g * jz;
                }
                Ok(())
            }
            Root::FreeFlyer => {
                let mut zero = std::mem::take(&mut w.rhs);
                zero.fill(0.0);
                self.rnea_floating(data, w, &zero, &zero, g, out);
                w.rhs = zero;
                Ok(())
            }
        })
    }
}
