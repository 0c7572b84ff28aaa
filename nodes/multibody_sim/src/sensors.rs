//! What the simulated robot's sensors read: joint encoders, an IMU on the root link
//! (orientation, angular velocity, specific force, all in the IMU's frame, as
//! sensor_msgs/Imu), and a load cell under each contact point (its normal force); with
//! optional Gaussian noise and quantisation, from a seeded generator so that a run is
//! reproducible.

use crate::sim::Simulator;
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use robot_model::floating::BASE_DOF;

/// One IMU sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuReading {
    /// The IMU frame's orientation in the world.
    pub orientation: UnitQuaternion<f64>,
    /// Angular velocity [rad/s] and specific force (acceleration minus gravity) [m/s²],
    /// in the IMU frame.
    pub angular_velocity: Vector3<f64>,
    pub linear_acceleration: Vector3<f64>,
}

impl Simulator {
    /// The IMU at `imu_in_root` (its placement in the root link's frame), at the state
    /// the last substep's acceleration was computed at (so that the two agree).
    pub fn imu(&self, imu_in_root: &Isometry3<f64>) -> ImuReading {
        let r = self.acc_base.rotation;
        let v = |k: usize| Vector3::new(self.acc_v[k], self.acc_v[k + 1], self.acc_v[k + 2]);
        let a = |k: usize| Vector3::new(self.acc[k], self.acc[k + 1], self.acc[k + 2]);
        let (v_lin, omega) = (v(0), v(3));
        // Pinocchio's base acceleration is spatial; the origin's classical one adds ω × v.
        let a_origin = r * (a(0) + omega.cross(&v_lin));
        let (w, alpha) = (r * omega, r * a(3));
        let arm = r * imu_in_root.translation.vector;
        let a_imu = a_origin + alpha.cross(&arm) + w.cross(&w.cross(&arm));
        let specific = a_imu + Vector3::new(0.0, 0.0, self.config.gravity);
        let orientation = r * imu_in_root.rotation;
        ImuReading {
            orientation,
            angular_velocity: imu_in_root.rotation.inverse() * omega,
            linear_acceleration: orientation.inverse() * specific,
        }
    }

    /// The normal force under each contact point [N], in the order of the contact frames.
    pub fn load_cells(&self) -> Vec<f64> {
        self.forces.iter().map(|f| f.normal).collect()
    }

    /// Joint positions and velocities, model order.
    pub fn encoders(&self) -> (&[f64], &[f64]) {
        (&self.q, &self.v[BASE_DOF..])
    }
}

/// Gaussian noise (standard deviations) and quantisation steps of the sensors; zero for
/// none.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SensorNoise {
    pub joint_position: f64,
    pub joint_velocity: f64,
    /// Encoder resolution [rad or m].
    pub encoder_step: f64,
    pub gyro: f64,
    pub accelerometer: f64,
    pub load_cell: f64,
    /// Load-cell resolution [N].
    pub load_cell_step: f64,
}

/// A seeded generator of standard normal numbers (xorshift64* and Box–Muller).
#[derive(Debug, Clone)]
pub struct Gaussian(u64);

impl Gaussian {
    pub fn new(seed: u64) -> Self {
        Self(seed.max(1))
    }

    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        ((x >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    /// One draw of N(0, 1).
    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// `x` with noise of deviation `std`, then rounded to a multiple of `step`.
    pub fn measure(&mut self, x: f64, std: f64, step: f64) -> f64 {
        let y = if std > 0.0 {
            x + std * self.normal()
        } else {
            x
        };
        if step > 0.0 {
            (y / step).round() * step
        } else {
            y
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_generator_is_standard_normal_and_quantisation_rounds() {
        let mut g = Gaussian::new(42);
        let xs: Vec<f64> = (0..200_000).map(|_| g.normal()).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        // 200 000 draws: the sample mean's deviation is 0.0022, the variance's 0.0032.
        assert!(
            mean.abs() < 0.01 && (var - 1.0).abs() < 0.015,
            "{mean} {var}"
        );
        assert_eq!(g.measure(0.123_456, 0.0, 0.001), 0.123);
        assert_eq!(g.measure(2.0, 0.0, 0.0), 2.0);
    }
}
