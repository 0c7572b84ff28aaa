//! Reaching-and-force interaction tasks (Hyon 2007 Sec. III-B): a task point r_F (a hand,
//! a swinging foot) is pulled toward a target given relative to the CoM by a PD force
//! (eq. 33), which joint torques τ_f = J_Fᵀ f̄_F produce (eq. 34, J_F the point's Jacobian
//! from the CoM as the support points' in eq. 28). For a force the point exerts on
//! something, the GAF is relieved of it in advance, f̄_P ← f̄_P − Σ f̄_F (eq. 35), by the
//! balancer (`CoMState::task_force`), so that the CoP is placed for what the contacts
//! still apply.

use super::Kinematics;
use nalgebra::Vector3;

/// One task point's state and target, world-aligned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskPoint<'a> {
    /// Its position and velocity [m, m/s].
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    /// Its Jacobian, 3 x columns row-major (the columns of [`Kinematics`]).
    pub jacobian: &'a [f64],
    /// The target relative to the CoM, r̄_F, and its rate [m, m/s].
    pub target: Vector3<f64>,
    pub target_velocity: Vector3<f64>,
}

/// Eq. 33: f̄_F = −K_PF (r_F − r̄_F^W) − K_DF (ṙ_F − ṙ̄_F^W) with r̄_F^W = r_C + r̄_F and
/// ṙ̄_F^W = ṙ_C + ṙ̄_F.
pub fn task_force(
    t: &TaskPoint,
    com: &Vector3<f64>,
    com_velocity: &Vector3<f64>,
    kp: f64,
    kd: f64,
) -> Vector3<f64> {
    let target = com + t.target;
    let rate = com_velocity + t.target_velocity;
    -kp * (t.position - target) - kd * (t.velocity - rate)
}

/// Eq. 34: adds τ_f = (J_F − J_C)ᵀ f̄_F over the joint columns to `tau`.
pub fn add_task_torques(k: &Kinematics, jacobian: &[f64], force: &Vector3<f64>, tau: &mut [f64]) {
    let off = k.columns - k.joints;
    for (j, t) in tau.iter_mut().enumerate().take(k.joints) {
        let col = off + j;
        for r in 0..3 {
            *t += (jacobian[r * k.columns + col] - k.com_jacobian[r * k.columns + col]) * force[r];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_task_force_is_a_pd_about_the_target_carried_by_the_com() {
        let t = TaskPoint {
            position: Vector3::new(0.3, 0.2, 1.0),
            velocity: Vector3::new(0.1, 0.0, 0.0),
            jacobian: &[],
            target: Vector3::new(0.35, 0.2, 0.2),
            target_velocity: Vector3::zeros(),
        };
        let com = Vector3::new(0.0, 0.0, 0.8);
        let cv = Vector3::new(0.1, 0.0, 0.0);
        // At the target, moving with the CoM: no force.
        let at = TaskPoint {
            position: com + t.target,
            velocity: cv,
            ..t
        };
        assert_eq!(task_force(&at, &com, &cv, 100.0, 10.0), Vector3::zeros());
        let f = task_force(&t, &com, &Vector3::zeros(), 100.0, 10.0);
        assert!(
            (f - Vector3::new(100.0 * 0.05 - 1.0, 0.0, 0.0)).norm() < 1e-12,
            "{f}"
        );
    }

    #[test]
    fn the_task_torques_are_the_transposed_jacobian_from_the_com() {
        // Two joints on a fixed base: J_F and J_C given; τ = (J_F − J_C)ᵀ f.
        let jf = [1.0, 2.0, 0.0, 1.0, 0.5, 0.0];
        let jc = [0.5, 0.5, 0.0, 0.0, 0.0, 0.0];
        let k = Kinematics {
            columns: 2,
            joints: 2,
            com: Vector3::zeros(),
            com_jacobian: &jc,
            contacts: &[],
            contact_jacobians: &[],
            joint_velocities: &[0.0, 0.0],
        };
        let mut tau = [1.0, 0.0];
        add_task_torques(&k, &jf, &Vector3::new(2.0, 3.0, 4.0), &mut tau);
        assert!((tau[0] - (1.0 + 0.5 * 2.0 + 0.0 * 3.0 + 0.5 * 4.0)).abs() < 1e-12);
        assert!((tau[1] - (1.5 * 2.0 + 1.0 * 3.0 + 0.0)).abs() < 1e-12);
    }
}
