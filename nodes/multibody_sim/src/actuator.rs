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
//! - **backlash** in the gear: the motor side is a state of its own, its rotor inertia
//!   `J_m` (reflected through the gear) driven by the produced torque, and the gear
//!   transmits `k (δ − b sgn δ) + c (q̇_m − q̇)` only once the motor has crossed the gap,
//!   `|δ| = |q_m − q| > b` (b half the gap), a compliant dead zone; `c = √(k J_m)` damps the
//!   engaged gear (damping ratio 0.5), and a damping force never pulls the teeth together.
//!   The motor starts at the joint's angle, in the middle of the gap.
//!
//! The viscous friction (`SimConfig::joint_damping`) and the Coulomb friction act on the
//! joint side.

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
    /// Half the gear's backlash `b` [rad or m] (0: none), the engaged gear's stiffness `k`
    /// [N m/rad] and the motor's rotor inertia reflected to the joint `J_m` [kg m²].
    pub backlash: f64,
    pub gear_stiffness: f64,
    pub motor_inertia: f64,
}

impl ActuatorConfig {
    /// An error naming the first value out of range.
    pub fn check(&self) -> Result<(), String> {
        let finite_non_negative = [
            ("coulomb_friction", self.coulomb_friction),
            ("torque_lag", self.torque_lag),
            ("backlash", self.backlash),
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
        if self.backlash > 0.0 {
            for (name, v) in [
                ("gear_stiffness", self.gear_stiffness),
                ("motor_inertia", self.motor_inertia),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(format!(
                        "actuator {name} = {v}: expected a finite value > 0 with backlash"
                    ));
                }
            }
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
    /// With backlash: each motor's angle and rate (joint side of the gear), set at the
    /// first [`Actuators::transmit`], and the torque the gear passes on.
    motor: Option<(Vec<f64>, Vec<f64>)>,
    transmitted: Vec<f64>,
}

impl Actuators {
    pub fn new(config: ActuatorConfig, joints: usize) -> Self {
        Self {
            config,
            in_flight: VecDeque::with_capacity(config.delay_steps + 1),
            commanded: vec![0.0; joints],
            produced: vec![0.0; joints],
            motor: None,
            transmitted: vec![0.0; joints],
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

    /// The torque at the joints over the next `h` seconds with the joints at `q`, `qd`:
    /// the produced torque, or with backlash what the gear passes on, the motors then
    /// advanced by `h` (semi-implicit Euler, as the simulator's joints).
    pub fn transmit(&mut self, h: f64, q: &[f64], qd: &[f64]) -> &[f64] {
        let c = &self.config;
        if c.backlash <= 0.0 {
            return &self.produced;
        }
        let (qm, vm) = self.motor.get_or_insert_with(|| (q.to_vec(), qd.to_vec()));
        let (b, k, jm) = (c.backlash, c.gear_stiffness, c.motor_inertia);
        let damping = (k * jm).sqrt();
        for j in 0..self.transmitted.len() {
            let (Some(&qj), Some(&vj)) = (q.get(j), qd.get(j)) else {
                continue;
            };
            let d = qm[j] - qj;
            let t = if d.abs() > b {
                let spring = k * (d - b * d.signum());
                let total = spring + damping * (vm[j] - vj);
                // Teeth in contact push; they do not pull.
                if total * d.signum() > 0.0 {
                    total
                } else {
                    0.0
                }
            } else {
                0.0
            };
            self.transmitted[j] = t;
            vm[j] += h * (self.produced[j] - t) / jm;
            qm[j] += h * vm[j];
        }
        &self.transmitted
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

    /// Against the closed form: a constant torque τ on the motor of a joint held still
    /// passes nothing while the motor crosses its half gap b from rest, which takes
    /// t = √(2 b J_m / τ); then the gear engages and passes τ on. Reversed, the motor
    /// crosses the whole gap 2b back before the joint feels the new sign.
    #[test]
    fn backlash_passes_nothing_until_the_motor_has_crossed_the_gap() {
        let cfg = ActuatorConfig {
            backlash: 0.005,
            gear_stiffness: 200.0,
            motor_inertia: 8.4e-4,
            ..Default::default()
        };
        assert!(cfg.check().is_ok());
        let mut a = Actuators::new(cfg, 1);
        let (h, tau) = (1e-5, 0.5);
        a.command(&[tau]);
        let mut first = None;
        let mut t = 0.0;
        for _ in 0..100_000 {
            a.advance(h);
            let out = a.transmit(h, &[0.0], &[0.0])[0];
            if out != 0.0 && first.is_none() {
                first = Some(t);
            }
            t += h;
        }
        let want = (2.0 * 0.005 * 8.4e-4 / tau).sqrt();
        let got = first.unwrap();
        assert!(
            (got - want).abs() < 2.0 * h,
            "engaged at {got} s, closed form {want}"
        );
        assert!((a.transmit(h, &[0.0], &[0.0])[0] - tau).abs() < 1e-6);
        // Reversed: from rest at δ = b + τ/k the spring and −τ drive the motor back; the
        // spring lets go at δ = b after ωt = π/3 (undamped), at speed √3 τ ω / k, and the
        // motor then crosses the 2b gap under −τ. The gear's damping only slows the motor,
        // so the undamped time is a lower bound; no torque of the new sign passes before.
        a.command(&[-tau]);
        let (mut t, mut reversed) = (0.0, None);
        for _ in 0..100_000 {
            a.advance(h);
            let out = a.transmit(h, &[0.0], &[0.0])[0];
            if out < 0.0 && reversed.is_none() {
                reversed = Some(t);
            }
            t += h;
        }
        let (k, jm, b): (f64, f64, f64) = (200.0, 8.4e-4, 0.005);
        let w = (k / jm).sqrt();
        let t1 = std::f64::consts::PI / (3.0 * w);
        let v1 = 3f64.sqrt() * tau * w / k;
        let acc = tau / jm;
        let t2 = (-v1 + (v1 * v1 + 2.0 * acc * 2.0 * b).sqrt()) / acc;
        let lower = t1 + t2;
        let got = reversed.unwrap();
        assert!(
            got >= lower && got < 2.0 * lower,
            "reversed at {got} s; undamped closed form {lower} s"
        );
        assert!((a.transmit(h, &[0.0], &[0.0])[0] + tau).abs() < 1e-6);
        let bad = ActuatorConfig {
            motor_inertia: 0.0,
            ..cfg
        };
        assert!(bad.check().unwrap_err().contains("motor_inertia"));
    }
}
