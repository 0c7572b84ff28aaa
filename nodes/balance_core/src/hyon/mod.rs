//! The full-body balance law of Hyon et al. 2007: passivity-based gravity compensation
//! with an optimal distribution of the desired ground applied force over the contact
//! points. Per control cycle (the procedure P1–P6 of Sec. II-D):
//!
//! 1. the balancer ([`balancer`]) turns the CoM state into f_u (eq. 29), the desired GAF
//!    f̄_P = f_u + M g and the desired CoP, kept inside the supporting hull (eqs. 30–32);
//! 2. the distribution ([`distribution`]) spreads f̄_P over the preset contact points
//!    through that CoP (eqs. 21–27; with a yaw moment, eqs. 36–41);
//! 3. [`torques`] maps those forces to joint torques through the contact Jacobians from
//!    the CoM and adds joint damping: τ = J_Sᵀ f̄_S − D q̇ (eq. 28 with ζ of eq. 15).
//!
//! The inputs are what `state_estimator` publishes (CoM, CoM Jacobian, contact points and
//! their Jacobians, world-aligned), so the law needs no robot model of its own.
//! [`motion`] gives the squat and torso-swing trajectories of Figs. 5–6, [`reaching`]
//! the task forces of a hand or a swinging leg (eqs. 33–35).

pub mod balancer;
pub mod distribution;
pub mod hull;
pub mod motion;
pub mod reaching;

use nalgebra::{Vector2, Vector3};

/// The robot's kinematic state as the law needs it.
#[derive(Debug, Clone, Copy)]
pub struct Kinematics<'a> {
    /// Columns of the Jacobians (6 + joints on a floating base, whose base columns the
    /// torques leave out) and the joints, model order.
    pub columns: usize,
    pub joints: usize,
    pub com: Vector3<f64>,
    /// 3 x columns, row-major.
    pub com_jacobian: &'a [f64],
    pub contacts: &'a [Vector3<f64>],
    /// One 3 x columns block per contact, row-major.
    pub contact_jacobians: &'a [f64],
    pub joint_velocities: &'a [f64],
}

/// Eq. 28 with eq. 15: τ_j = Σ_i (J_i − J_C)ᵀ f̄_Si − d_j q̇_j over the joint columns, J_i
/// the Jacobian of contact point i and J_C the CoM's (their difference: the Jacobian of
/// the contact point from the CoM, J_S).
pub fn torques(k: &Kinematics, forces: &[Vector3<f64>], damping: &[f64], out: &mut [f64]) {
    let off = k.columns - k.joints;
    for (j, tau) in out.iter_mut().enumerate().take(k.joints) {
        let col = off + j;
        let mut t = 0.0;
        for (i, f) in forces.iter().enumerate() {
            let block = &k.contact_jacobians[3 * k.columns * i..3 * k.columns * (i + 1)];
            for r in 0..3 {
                t += (block[r * k.columns + col] - k.com_jacobian[r * k.columns + col]) * f[r];
            }
        }
        *tau = t - damping.get(j).copied().unwrap_or(0.0) * k.joint_velocities[j];
    }
}

/// The horizontal part of a CoP relative to the CoM.
pub fn horizontal(v: &Vector3<f64>) -> Vector2<f64> {
    Vector2::new(v.x, v.y)
}
