//! What stands between a torque command and the joint on a real robot, each switchable and
//! off by default (the ideal actuator). Ito 2017's robot (Sec. 4.1) drives each joint by a
//! DC motor behind a 28:1 to 111:1 gear through a current driver at a 1 ms cycle; that
//! brings:
//!
//! - **Coulomb friction** of the gear, `−F_c tanh(q̇ / v_c)`: a friction torque of
//!   magnitude `F_c` opposing the motion, smoothed over `v_c` so that the integrator sees a
//!   steep but finite slope instead of a jump at rest (a regularised Coulomb law);
//! - a **torque-tracking lag**: the driver and the motor's electrical time constant make
//!   the produced torque follow the command as a first-order system of time constant `T`,
//!   integrated exactly over each substep (`τ += (1 − e^{−h/T}) (τ_cmd − τ)`);
//! - a **sensor-to-actuator delay**: the command computed from the sensors of step `k`
//!   acts from step `k + d` (A/D, computation, D/A, bus). Before the first command arrives
//!   the motors produce no torque.
//!
//! The viscous friction (`SimConfig::joint_damping`) stays where it was. Backlash is not
//! modelled: with a torque-controlled joint it needs the motor side as a state of its own.

use std::collections::VecDeque;

/// The actuator's non-idealities. All zero: the command is the joint torque.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorConfig {
    /// Coulomb friction torque `F_c` per joint [N m or N].
    pub coulomb_friction: f64,
    /// The velocity `v_c` over which the Coulomb torque rises to 76 % (tanh 1) [rad/s].
    pub coulomb_velocity: f64,
    /// The torque-tracking time constant `T` [s] (0: none).
    pub torque_lag: f64,
    /// The delay from sensing to actuation, in control steps (0: none).
    pub delay_steps: usize,
}

impl ActuatorConfig {
    /// An error naming the first value out of range.
    pub fn check(&self) -> Result<(), String> {
        let finite_non_negative = [
            ("coulomb_friction", self.coulomb_friction),
            ("torque_lag", self.torque_lag),
        ];
        for (name, v) in finite_non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!(
                    "actuator {name} = {v}: expected a finite value >= 0"
                ));
            }
        }
        if self.coulomb_friction > 0.0
            && !(self.coulomb_velocity.is_finite() && self.coulomb_velocity > 0.0)
        {
            return Err(format!(
                "actuator coulomb_velocity = {}: expected a finite value > 0 with Coulomb friction",
                self.coulomb_velocity
            ));
        }
        Ok(())
    }

    /// The Coulomb friction torque at joint rate `v`.
    pub fn friction(&self, v: f64) -> f64 {
        if self.coulomb_friction > 0.0 {
            -self.coulomb_friction * (v / self.coulomb_velocity).tanh()
        } else {
            0.0
        }
    }
}

/// The actuators' state: the commands in flight and the torque the motors produce.
#[derive(Debug, Clone, PartialEq)]
pub struct Actuators {
    pub config: ActuatorConfig,
    in_flight: VecDeque<Vec<f64>>,
    /// The command acting now (after the delay), and the torque produced (after the lag).
    commanded: Vec<f64>,
    produced: Vec<f64>,
}

impl Actuators {
    pub fn new(config: ActuatorConfig, joints: usize) -> Self {
        Self {
            config,
            in_flight: VecDeque::with_capacity(config.delay_steps + 1),
            commanded: vec![0.0; joints],
            produced: vec![0.0; joints],
        }
    }

    /// Takes step `k`'s command; the one acting from now is the command of step
    /// `k - delay_steps` (none yet: zero torque).
    pub fn command(&mut self, tau: &[f64]) {
        if self.config.delay_steps == 0 {
            self.commanded.copy_from_slice(tau);
            return;
        }
        if self.in_flight.len() >= self.config.delay_steps {
            // The command that leaves acts now; its buffer carries the new one, so the
            // steady state allocates nothing.
            if let Some(mut due) = self.in_flight.pop_front() {
                self.commanded.copy_from_slice(&due);
                due.copy_from_slice(tau);
                self.in_flight.push_back(due);
            }
        } else {
            self.in_flight.push_back(tau.to_vec());
        }
    }

    /// Advances the lag by `h` seconds; the torque produced over it.
    pub fn advance(&mut self, h: f64) -> &[f64] {
        if self.config.torque_lag > 0.0 {
            let a = 1.0 - (-h / self.config.torque_lag).exp();
            for (p, c) in self.produced.iter_mut().zip(&self.commanded) {
                *p += a * (c - *p);
            }
        } else {
            self.produced.copy_from_slice(&self.commanded);
        }
        &self.produced
    }

    /// The torque the motors produce now.
    pub fn produced(&self) -> &[f64] {
        &self.produced
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ideal_actuator_passes_the_command_through() {
        let mut a = Actuators::new(ActuatorConfig::default(), 2);
        a.command(&[1.0, -2.0]);
        assert_eq!(a.advance(1e-4), &[1.0, -2.0]);
        assert_eq!(ActuatorConfig::default().friction(3.0), 0.0);
    }

    #[test]
    fn a_delay_of_d_steps_acts_with_the_command_of_d_steps_ago() {
        let cfg = ActuatorConfig {
            delay_steps: 3,
            ..Default::default()
        };
        let mut a = Actuators::new(cfg, 1);
        let mut seen = Vec::new();
        for k in 0..8 {
            a.command(&[k as f64 + 1.0]);
            seen.push(a.advance(1e-3)[0]);
        }
        assert_eq!(seen, vec![0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
    }

    #[test]
    fn the_lag_is_the_exact_first_order_step_response() {
        let cfg = ActuatorConfig {
            torque_lag: 0.005,
            ..Default::default()
        };
        let mut a = Actuators::new(cfg, 1);
        a.command(&[2.0]);
        let mut t = 0.0;
        for _ in 0..100 {
            a.advance(1e-4);
            t += 1e-4;
        }
        let want = 2.0 * (1.0 - (-t / 0.005f64).exp());
        assert!(
            (a.produced()[0] - want).abs() < 1e-12,
            "{} {want}",
            a.produced()[0]
        );
    }

    #[test]
    fn coulomb_friction_opposes_motion_and_saturates() {
        let cfg = ActuatorConfig {
            coulomb_friction: 0.05,
            coulomb_velocity: 0.01,
            ..Default::default()
        };
        assert!(cfg.check().is_ok());
        assert_eq!(cfg.friction(0.0), 0.0);
        assert!((cfg.friction(1.0) + 0.05).abs() < 1e-12);
        assert!((cfg.friction(-1.0) - 0.05).abs() < 1e-12);
        let bad = ActuatorConfig {
            coulomb_velocity: 0.0,
            ..cfg
        };
        assert!(bad.check().unwrap_err().contains("coulomb_velocity"));
    }
}
