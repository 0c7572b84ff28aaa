//! One controller interface (issue #23), without DDS: a balance law takes one typed input
//! per cycle and writes one typed command, as ros2_control's `update(time, period)` does.
//! The controller node and the in-process loop (`planar_sim::planar_loop`) call the same
//! [`Controller::update`], so a distributed run and a library run share every operation
//! of the law and of its safe hold: their trajectories are equal bit for bit
//! (`tests/tests/planar_lockstep.rs`), by construction rather than by keeping two copies
//! in step.

mod biped;
mod full_body;

pub use biped::{
    BipedConfigError, BipedInput, BipedIto, BipedItoConfig, JointPd, PlaneCop, PlaneJoints,
    Takeover,
};
pub use full_body::{HyonConfig, HyonFullBody, HyonInput, HyonOutcome, TaskInput};

use crate::ito_law::{force_difference_from_cop, ItoInput, ItoLaw};
use crate::watchdog::SafeHold;

/// What a cycle did with a usable input.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// The balance law ran; `resumed`: it ran again after the safe hold.
    Law { resumed: bool },
    /// The safe hold ran instead of the law, because of `reason`; `entered`: this cycle
    /// entered it.
    SafeHold { reason: String, entered: bool },
}

/// An input a controller cannot act on at all: it wrote no command.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Rejection {
    #[error("{what} is {value}: expected a finite number")]
    NonFinite { what: String, value: f64 },
    #[error("{what}: {got} values, expected {expected}")]
    Shape {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("{what} unusable: {reason}")]
    Unusable { what: &'static str, reason: String },
}

/// `values` all finite, or a rejection naming `what` and the first that is not.
pub(crate) fn finite(what: &str, values: &[f64]) -> Result<(), Rejection> {
    match values.iter().find(|x| !x.is_finite()) {
        Some(&value) => Err(Rejection::NonFinite {
            what: what.to_string(),
            value,
        }),
        None => Ok(()),
    }
}

/// `got` entries where `expected` are needed, or a rejection naming `what`.
pub(crate) fn shape(what: &'static str, expected: usize, got: usize) -> Result<(), Rejection> {
    if got == expected {
        Ok(())
    } else {
        Err(Rejection::Shape {
            what,
            expected,
            got,
        })
    }
}

/// A balance law with its safe behaviour, stepped once per control period.
pub trait Controller {
    /// One cycle's measurements, converted and checked by the caller (a node converts each
    /// message in one place).
    type Input;
    /// What the law commands (a torque, or one per joint).
    type Command;

    /// One cycle at `time` [s], `period` [s] after the previous one: writes `command` and
    /// says whether the law or the safe hold produced it. On a rejection `command` is left
    /// as it was.
    fn update(
        &mut self,
        time: f64,
        period: f64,
        input: &Self::Input,
        command: &mut Self::Command,
    ) -> Result<Status, Rejection>;
}

/// The CoP under the planar foot (eq. 16) and the normal force it was computed from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CopReading {
    pub x: f64,
    pub normal_force: f64,
}

/// The planar Ito law's input (Sec. 2, Fig. 2): the ankle angle and rate, and the CoP, or
/// why there is no usable one (then the safe hold runs).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanarInput {
    pub theta: f64,
    pub theta_dot: f64,
    pub cop: Result<CopReading, String>,
}

/// The safe hold's gains: `tau = tau_hold + kp (theta_hold - theta) - kd theta'`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafeHoldGains {
    pub kp: f64,
    pub kd: f64,
}

impl Default for SafeHoldGains {
    /// The controller node's defaults (`safe.kp`, `safe.kd`): Table 1's K_p and K_d.
    fn default() -> Self {
        Self { kp: 6.0, kd: 1.25 }
    }
}

/// Ito 2017's ankle law on the planar model (eqs. 1, 2, 20, 22 through [`ItoLaw`]), the
/// force difference from the CoP (eq. 16), and the safe hold while the CoP is unusable:
/// the posture and torque of the cycle before it, with damping, within the torque limit.
#[derive(Debug, Clone)]
pub struct PlanarIto {
    pub law: ItoLaw,
    /// The foot's half-length l [m] of eq. 16.
    pub foot_half_length: f64,
    /// Taken when the safe hold is entered.
    pub safe_gains: SafeHoldGains,
    safe: Option<SafeHold>,
    last_command: f64,
}

impl PlanarIto {
    pub fn new(law: ItoLaw, foot_half_length: f64, safe_gains: SafeHoldGains) -> Self {
        Self {
            law,
            foot_half_length,
            safe_gains,
            safe: None,
            last_command: 0.0,
        }
    }

    /// Whether the last cycle ran the safe hold.
    pub fn in_safe_hold(&self) -> bool {
        self.safe.is_some()
    }

    /// The torque of the last cycle (0 before the first).
    pub fn last_command(&self) -> f64 {
        self.last_command
    }
}

impl Controller for PlanarIto {
    type Input = PlanarInput;
    type Command = f64;

    fn update(
        &mut self,
        _time: f64,
        period: f64,
        input: &PlanarInput,
        tau: &mut f64,
    ) -> Result<Status, Rejection> {
        finite("theta", &[input.theta])?;
        finite("theta_dot", &[input.theta_dot])?;
        let status = match &input.cop {
            Ok(cop) => {
                let resumed = self.safe.take().is_some();
                let law_input = ItoInput {
                    theta: input.theta,
                    theta_dot: input.theta_dot,
                    force_difference: force_difference_from_cop(
                        cop.x,
                        cop.normal_force,
                        self.foot_half_length,
                    ),
                    cop: cop.x,
                };
                *tau = self.law.step(&law_input, period);
                Status::Law { resumed }
            }
            Err(reason) => {
                let entered = self.safe.is_none();
                let (tau_hold, gains) = (self.last_command, self.safe_gains);
                let hold = *self.safe.get_or_insert(SafeHold {
                    theta_hold: input.theta,
                    tau_hold,
                    kp: gains.kp,
                    kd: gains.kd,
                });
                let limit = self.law.gains.torque_limit;
                *tau = hold
                    .torque(input.theta, input.theta_dot)
                    .clamp(-limit, limit);
                Status::SafeHold {
                    reason: reason.clone(),
                    entered,
                }
            }
        };
        self.last_command = *tau;
        Ok(status)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ito_law::ItoGains;

    /// Table 1's law on a 0.06 m half-foot, with the node's default safe hold.
    fn table1() -> PlanarIto {
        PlanarIto::new(
            ItoLaw::new(ItoGains::default()),
            0.06,
            SafeHoldGains::default(),
        )
    }

    fn input(theta: f64, cop: Result<CopReading, String>) -> PlanarInput {
        PlanarInput {
            theta,
            theta_dot: 0.5,
            cop,
        }
    }

    /// The 1 kHz path: a cycle of the planar law allocates nothing.
    #[test]
    fn a_cycle_of_the_law_allocates_nothing() {
        let mut c = table1();
        let cop = CopReading {
            x: 0.01,
            normal_force: 39.24,
        };
        let i = input(-0.1, Ok(cop));
        let mut tau = 0.0;
        let info = allocation_counter::measure(|| {
            for k in 0..2000 {
                std::hint::black_box(c.update(f64::from(k) * 1e-3, 1e-3, &i, &mut tau)).ok();
            }
        });
        assert_eq!(info.count_total, 0, "{info:?}");
    }

    #[test]
    fn the_law_runs_on_a_usable_cop_as_itolaw_does() {
        let mut c = table1();
        let mut law = ItoLaw::new(ItoGains::default());
        let cop = CopReading {
            x: 0.01,
            normal_force: 39.24,
        };
        let mut tau = 0.0;
        for _ in 0..3 {
            let s = c.update(0.0, 1e-3, &input(-0.1, Ok(cop)), &mut tau);
            assert_eq!(s, Ok(Status::Law { resumed: false }));
            let want = law.step(
                &ItoInput {
                    theta: -0.1,
                    theta_dot: 0.5,
                    force_difference: force_difference_from_cop(0.01, 39.24, 0.06),
                    cop: 0.01,
                },
                1e-3,
            );
            assert_eq!(tau.to_bits(), want.to_bits());
        }
        assert_eq!(c.law.tau_f.to_bits(), law.tau_f.to_bits());
    }

    #[test]
    fn an_unusable_cop_holds_the_last_torque_and_posture_with_damping_then_resumes() {
        let gains = SafeHoldGains { kp: 6.0, kd: 1.25 };
        let mut c = PlanarIto::new(ItoLaw::new(ItoGains::default()), 0.06, gains);
        let cop = CopReading {
            x: 0.0,
            normal_force: 39.24,
        };
        let mut tau = 0.0;
        c.update(0.0, 1e-3, &input(-0.1, Ok(cop)), &mut tau)
            .unwrap();
        let before = tau;
        let s = c.update(1e-3, 1e-3, &input(-0.1, Err("no contact".into())), &mut tau);
        assert_eq!(
            s,
            Ok(Status::SafeHold {
                reason: "no contact".into(),
                entered: true
            })
        );
        // At the held posture only the damping acts on the held torque.
        assert!(
            (tau - (before - 1.25 * 0.5)).abs() < 1e-12,
            "{tau} {before}"
        );
        let s = c.update(2e-3, 1e-3, &input(-0.2, Err("no contact".into())), &mut tau);
        assert!(matches!(s, Ok(Status::SafeHold { entered: false, .. })));
        assert!((tau - (before + 6.0 * 0.1 - 1.25 * 0.5)).abs() < 1e-12);
        assert!(c.in_safe_hold());
        let s = c.update(3e-3, 1e-3, &input(-0.2, Ok(cop)), &mut tau);
        assert_eq!(s, Ok(Status::Law { resumed: true }));
        assert!(!c.in_safe_hold());
    }

    #[test]
    fn the_safe_hold_stays_within_the_torque_limit() {
        let mut law = ItoLaw::new(ItoGains::default());
        law.gains.torque_limit = 1.0;
        let mut c = PlanarIto::new(law, 0.06, SafeHoldGains { kp: 1e3, kd: 0.0 });
        let mut tau = 0.0;
        c.update(0.0, 1e-3, &input(0.0, Err("x".into())), &mut tau)
            .unwrap();
        c.update(1e-3, 1e-3, &input(-1.0, Err("x".into())), &mut tau)
            .unwrap();
        assert_eq!(tau, 1.0);
    }

    #[test]
    fn a_non_finite_state_is_rejected_and_writes_nothing() {
        let mut c = table1();
        let mut tau = 7.0;
        let s = c.update(0.0, 1e-3, &input(f64::NAN, Err("x".into())), &mut tau);
        assert!(matches!(s, Err(Rejection::NonFinite { what, .. }) if what == "theta"));
        assert_eq!(tau, 7.0);
        assert_eq!(c.law.tau_f, 0.0);
    }
}
