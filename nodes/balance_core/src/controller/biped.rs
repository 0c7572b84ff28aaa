//! Ito 2017's ankle law on a multi-DoF biped (Sec. 2.4 and 4), behind [`Controller`]:
//! independently in the sagittal and the frontal plane, each plane's lean and rate from
//! the joints named for it (their mean, times a sign), its CoP from the feet's load cells,
//! one [`ItoLaw`] (eq. 20, or 2 in its force-difference form) per plane, the torque shared
//! equally by the plane's joints. Until `hold_time` the posture is held by joint PD; then
//! the law takes over with θ_d set so that the torque is continuous (Sec. 4.2.1). Joints of
//! no plane are PD-held throughout.
//!
//! The controller node (`law: ankle_biped`) and the in-process Sec. 4 experiments
//! (`multibody_sim/tests/ito_biped.rs`) both step this one `update`.

use super::{shape, Controller, Rejection, Status};
use crate::ito_law::{force_difference_from_cop, ItoGains, ItoInput, ItoLaw};

/// A joint PD about zero: `tau = -kp q - kd q'`, the start-up hold and the hold of the
/// joints of no plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointPd {
    pub kp: f64,
    pub kd: f64,
}

impl JointPd {
    pub fn torque(&self, q: f64, v: f64) -> f64 {
        -self.kp * q - self.kd * v
    }
}

/// One plane of the law as configured: the joints whose mean angle is the lean, and the
/// sign from that mean to the lean toward +x (sagittal) or +y (frontal).
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneJoints {
    pub joints: Vec<String>,
    pub sign: f64,
}

/// What a [`BipedIto`] is built from.
#[derive(Debug, Clone, PartialEq)]
pub struct BipedItoConfig {
    /// Sagittal, then frontal.
    pub planes: [PlaneJoints; 2],
    /// One law per plane starts from this (θ_d is set at the takeover).
    pub law: ItoLaw,
    pub hold: JointPd,
    /// Until this time [s] (the input's stamp time) the posture is held.
    pub hold_time: f64,
    /// The foot's half-length l [m] of eq. 16.
    pub foot_half_length: f64,
    /// Every joint's command is clamped to ±this [N m].
    pub torque_limit: f64,
}

/// A configuration the joints cannot satisfy.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BipedConfigError {
    #[error("plane {plane}: expected at least one joint")]
    NoJoints { plane: usize },
    #[error("plane {plane}: joint `{joint}` is not among the input's joints {joints:?}")]
    UnknownJoint {
        plane: usize,
        joint: String,
        joints: Vec<String>,
    },
}

/// The CoP of both feet together and the normal force it was computed from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneCop {
    pub x: f64,
    pub y: f64,
    pub normal_force: f64,
}

/// One cycle's measurements: every joint's position and velocity, in the order the
/// controller was bound to ([`BipedIto::bind`]), and the CoP or why there is none.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BipedInput {
    pub positions: Vec<f64>,
    pub velocities: Vec<f64>,
    pub cop: Option<Result<PlaneCop, String>>,
}

#[derive(Debug, Clone)]
struct Plane {
    /// Indices into the input's joints.
    joints: Vec<usize>,
    sign: f64,
    law: ItoLaw,
    started: bool,
}

/// When a plane's law took over from the start-up hold, and the θ_d that made its torque
/// continuous.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Takeover {
    pub plane: usize,
    pub time: f64,
    pub theta_d: f64,
}

/// Ito 2017 Sec. 2.4 on a biped; see the module's text.
#[derive(Debug, Clone)]
pub struct BipedIto {
    config: BipedItoConfig,
    planes: [Plane; 2],
    /// Whether each joint belongs to a plane (else it is PD-held).
    owned: Vec<bool>,
    joint_names: Vec<String>,
    takeovers: Vec<Takeover>,
}

impl BipedIto {
    /// The law for inputs whose joints are `joint_names`, in that order.
    pub fn new(config: BipedItoConfig, joint_names: &[String]) -> Result<Self, BipedConfigError> {
        let plane = |p: &PlaneJoints| Plane {
            joints: Vec::new(),
            sign: p.sign,
            law: config.law.clone(),
            started: false,
        };
        let planes = [plane(&config.planes[0]), plane(&config.planes[1])];
        let mut c = Self {
            config,
            planes,
            owned: Vec::new(),
            joint_names: Vec::new(),
            takeovers: Vec::new(),
        };
        c.bind(joint_names)?;
        Ok(c)
    }

    /// The joints the controller reads and commands, in input order.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Binds the planes' joints to the input's joint order `joint_names` (a node calls it
    /// when a message lists other joints than the last; the laws' states are kept). On an
    /// error the previous binding stays.
    pub fn bind(&mut self, joint_names: &[String]) -> Result<(), BipedConfigError> {
        let mut indices: [Vec<usize>; 2] = [Vec::new(), Vec::new()];
        for (plane, (p, out)) in self.config.planes.iter().zip(&mut indices).enumerate() {
            if p.joints.is_empty() {
                return Err(BipedConfigError::NoJoints { plane });
            }
            for j in &p.joints {
                let i = joint_names.iter().position(|n| n == j).ok_or_else(|| {
                    BipedConfigError::UnknownJoint {
                        plane,
                        joint: j.clone(),
                        joints: joint_names.to_vec(),
                    }
                })?;
                out.push(i);
            }
        }
        let mut owned = vec![false; joint_names.len()];
        for (plane, joints) in self.planes.iter_mut().zip(indices) {
            for &i in &joints {
                if let Some(o) = owned.get_mut(i) {
                    *o = true;
                }
            }
            plane.joints = joints;
        }
        self.owned = owned;
        self.joint_names = joint_names.to_vec();
        Ok(())
    }

    /// Takes new gains into use from the next cycle (parameters set at run time): a new
    /// K_f keeps K_f τ_f ([`ItoLaw::set_kf`]), so the torque does not jump, and a plane
    /// whose law has taken over keeps the θ_d of its takeover.
    pub fn retune(&mut self, gains: ItoGains, hold: JointPd) {
        for plane in &mut self.planes {
            let theta_d = plane.law.gains.theta_d;
            plane.law.set_kf(gains.kf);
            plane.law.gains = ItoGains {
                theta_d: if plane.started {
                    theta_d
                } else {
                    gains.theta_d
                },
                ..gains
            };
        }
        self.config.law.gains = gains;
        self.config.hold = hold;
    }

    /// Each plane's integral τ_f (eq. 7 / 19), sagittal then frontal.
    pub fn integrators(&self) -> [f64; 2] {
        [self.planes[0].law.tau_f, self.planes[1].law.tau_f]
    }

    /// The takeovers since the last call (at most one per plane in a run), for the log.
    pub fn take_takeovers(&mut self) -> Vec<Takeover> {
        std::mem::take(&mut self.takeovers)
    }

    /// The input checked against the binding: lengths, finite joints, a usable CoP.
    fn check(&self, input: &BipedInput) -> Result<PlaneCop, Rejection> {
        let n = self.joint_names.len();
        shape("positions", n, input.positions.len())?;
        shape("velocities", n, input.velocities.len())?;
        for (i, (q, v)) in input.positions.iter().zip(&input.velocities).enumerate() {
            for (what, value) in [("position", *q), ("velocity", *v)] {
                if !value.is_finite() {
                    return Err(Rejection::NonFinite {
                        what: format!(
                            "joint `{}` {what}",
                            self.joint_names.get(i).map_or("?", String::as_str)
                        ),
                        value,
                    });
                }
            }
        }
        match &input.cop {
            Some(Ok(c)) => Ok(*c),
            Some(Err(reason)) => Err(Rejection::Unusable {
                what: "cop",
                reason: reason.clone(),
            }),
            None => Err(Rejection::Unusable {
                what: "cop",
                reason: "no CoP yet".into(),
            }),
        }
    }
}

impl Controller for BipedIto {
    type Input = BipedInput;
    type Command = Vec<f64>;

    /// Checks the whole input first, so a rejected cycle steps no integrator; then each
    /// plane's lean and rate, the hold or the law, the plane's torque shared by its joints,
    /// the PD hold on every other joint, each clamped to the torque limit.
    fn update(
        &mut self,
        time: f64,
        period: f64,
        input: &BipedInput,
        tau: &mut Vec<f64>,
    ) -> Result<Status, Rejection> {
        let cop = self.check(input)?;
        let n = self.joint_names.len();
        tau.clear();
        tau.resize(n, 0.0);
        let (q, v) = (&input.positions, &input.velocities);
        let hold = self.config.hold;
        let holding = time < self.config.hold_time;
        let l = self.config.foot_half_length;
        for (index, (plane, cop_along)) in self.planes.iter_mut().zip([cop.x, cop.y]).enumerate() {
            // Indices were bound to `n` joints, and `check` made q and v that long.
            let (mut x, mut xd) = (0.0, 0.0);
            for &i in &plane.joints {
                x += q.get(i).copied().unwrap_or(0.0);
                xd += v.get(i).copied().unwrap_or(0.0);
            }
            let count = plane.joints.len() as f64;
            let (x, xd) = (plane.sign * x / count, plane.sign * xd / count);
            let law_input = ItoInput {
                theta: x,
                theta_dot: xd,
                force_difference: force_difference_from_cop(cop_along, cop.normal_force, l),
                cop: cop_along,
            };
            let held = hold.torque(x, xd);
            let torque = if holding {
                held
            } else {
                if !plane.started {
                    plane.started = true;
                    plane.law.gains.theta_d = 0.0;
                    let at_zero = plane.law.torque(&ItoInput {
                        cop: 0.0,
                        force_difference: 0.0,
                        ..law_input
                    });
                    if plane.law.gains.kp > 0.0 {
                        plane.law.gains.theta_d = (held - at_zero) / plane.law.gains.kp;
                    }
                    self.takeovers.push(Takeover {
                        plane: index,
                        time,
                        theta_d: plane.law.gains.theta_d,
                    });
                }
                plane.law.step(&law_input, period)
            };
            let share = plane.sign * torque / count;
            for &i in &plane.joints {
                if let Some(t) = tau.get_mut(i) {
                    *t = share;
                }
            }
        }
        for (i, t) in tau.iter_mut().enumerate() {
            if !self.owned.get(i).copied().unwrap_or(false) {
                *t = hold.torque(
                    q.get(i).copied().unwrap_or(0.0),
                    v.get(i).copied().unwrap_or(0.0),
                );
            }
        }
        let limit = self.config.torque_limit;
        for t in tau.iter_mut() {
            *t = t.clamp(-limit, limit);
        }
        Ok(Status::Law { resumed: false })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: &[&str]) -> Vec<String> {
        n.iter().map(|s| s.to_string()).collect()
    }

    /// Sec. 4.2's configuration on a six-joint biped: ankle pitches (sagittal, sign -1),
    /// hip rolls (frontal, sign -1), hip pitches PD-held.
    fn sec42() -> (BipedIto, Vec<String>) {
        let joints = names(&[
            "l_hip_roll",
            "r_hip_roll",
            "l_hip_pitch",
            "r_hip_pitch",
            "l_ankle_pitch",
            "r_ankle_pitch",
        ]);
        let config = BipedItoConfig {
            planes: [
                PlaneJoints {
                    joints: names(&["l_ankle_pitch", "r_ankle_pitch"]),
                    sign: -1.0,
                },
                PlaneJoints {
                    joints: names(&["l_hip_roll", "r_hip_roll"]),
                    sign: -1.0,
                },
            ],
            law: ItoLaw::new(ItoGains {
                kd: 0.001,
                kp: 20.0,
                kf: 90.0,
                ..ItoGains::default()
            }),
            hold: JointPd { kp: 20.0, kd: 0.5 },
            hold_time: 2.0,
            foot_half_length: 0.08,
            torque_limit: 10.0,
        };
        (BipedIto::new(config, &joints).unwrap(), joints)
    }

    fn input(q: [f64; 6], cop: Result<PlaneCop, String>) -> BipedInput {
        BipedInput {
            positions: q.to_vec(),
            velocities: vec![0.1; 6],
            cop: Some(cop),
        }
    }

    const COP: PlaneCop = PlaneCop {
        x: -0.02,
        y: 0.005,
        normal_force: 40.0,
    };

    /// The 1 kHz path in steady state: once the law has started (its start at the hold
    /// time allocates once) a cycle allocates nothing. (A safe-hold cycle allocates its
    /// reason, which the caller's input brought as a String anyway.)
    #[test]
    fn a_cycle_of_the_law_allocates_nothing() {
        let (mut c, _) = sec42();
        let mut tau = Vec::new();
        let ok = input([0.1, 0.1, -0.2, -0.2, 0.05, 0.07], Ok(COP));
        let mut cycle = |k: u32| {
            std::hint::black_box(c.update(f64::from(k) * 1e-3, 1e-3, &ok, &mut tau)).ok();
        };
        // Through the hold time (2 s) into the law.
        (0..2100).for_each(&mut cycle);
        let info = allocation_counter::measure(|| (2100..4000).for_each(&mut cycle));
        assert_eq!(info.count_total, 0, "{info:?}");
    }

    #[test]
    fn before_the_hold_time_every_joint_is_pd_held() {
        let (mut c, _) = sec42();
        let q = [0.1, 0.1, -0.2, -0.2, 0.05, 0.07];
        let mut tau = Vec::new();
        assert_eq!(
            c.update(1.0, 1e-3, &input(q, Ok(COP)), &mut tau),
            Ok(Status::Law { resumed: false })
        );
        let pd = JointPd { kp: 20.0, kd: 0.5 };
        // The ankle pitches share the plane's hold of the mean lean, -(0.05+0.07)/2.
        let lean = -0.06;
        let share = -pd.torque(lean, -0.1) / 2.0;
        let want = [
            -pd.torque(-0.1, -0.1) / 2.0,
            -pd.torque(-0.1, -0.1) / 2.0,
            pd.torque(-0.2, 0.1),
            pd.torque(-0.2, 0.1),
            share,
            share,
        ];
        for (t, w) in tau.iter().zip(want) {
            assert!((t - w).abs() < 1e-12, "{tau:?} vs {want:?}");
        }
        assert_eq!(c.integrators(), [0.0, 0.0]);
    }

    #[test]
    fn the_law_takes_over_with_a_continuous_torque_and_integrates() {
        let (mut c, _) = sec42();
        let q = [0.1, 0.1, -0.2, -0.2, 0.05, 0.07];
        let (mut before, mut after) = (Vec::new(), Vec::new());
        c.update(1.999, 1e-3, &input(q, Ok(COP)), &mut before)
            .unwrap();
        c.update(2.0, 1e-3, &input(q, Ok(COP)), &mut after).unwrap();
        let takeovers = c.take_takeovers();
        assert_eq!(takeovers.len(), 2);
        assert!(c.take_takeovers().is_empty());
        // θ_d absorbs the hold's torque; only the CoP term (K_f τ_f is still zero at the
        // first step) changes it.
        let mut law = ItoLaw::new(c.config.law.gains);
        law.gains.theta_d = takeovers[0].theta_d;
        let want = law.torque(&ItoInput {
            theta: -0.06,
            theta_dot: -0.1,
            force_difference: force_difference_from_cop(COP.x, COP.normal_force, 0.08),
            cop: COP.x,
        });
        assert!((after[4] - (-want / 2.0)).abs() < 1e-12);
        assert!((after[4] - before[4]).abs() < 1e-9, "{before:?} {after:?}");
        assert!(c.integrators()[0] != 0.0 && c.integrators()[1] != 0.0);
    }

    #[test]
    fn a_rejected_input_writes_nothing_and_steps_no_integrator() {
        let (mut c, _) = sec42();
        let q = [0.0; 6];
        let mut tau = vec![1.0; 6];
        let mut nan = q;
        nan[3] = f64::NAN;
        let r = c.update(3.0, 1e-3, &input(nan, Ok(COP)), &mut tau);
        assert!(
            matches!(&r, Err(Rejection::NonFinite { what, .. }) if what.contains("r_hip_pitch")),
            "{r:?}"
        );
        let r = c.update(3.0, 1e-3, &input(q, Err("no contact".into())), &mut tau);
        assert!(
            matches!(r, Err(Rejection::Unusable { what: "cop", .. })),
            "{r:?}"
        );
        let short = BipedInput {
            positions: vec![0.0; 5],
            velocities: vec![0.0; 6],
            cop: Some(Ok(COP)),
        };
        let r = c.update(3.0, 1e-3, &short, &mut tau);
        assert_eq!(
            r,
            Err(Rejection::Shape {
                what: "positions",
                expected: 6,
                got: 5
            })
        );
        assert_eq!(tau, vec![1.0; 6]);
        assert_eq!(c.integrators(), [0.0, 0.0]);
    }

    #[test]
    fn an_unknown_joint_is_named_and_the_binding_stays() {
        let (mut c, joints) = sec42();
        let e = c.bind(&names(&["l_hip_roll"])).unwrap_err();
        assert!(e.to_string().contains("l_ankle_pitch"), "{e}");
        assert_eq!(c.joint_names(), joints.as_slice());
    }

    #[test]
    fn commands_are_clamped_to_the_torque_limit() {
        let (mut c, _) = sec42();
        let mut tau = Vec::new();
        c.update(0.0, 1e-3, &input([1.0; 6], Ok(COP)), &mut tau)
            .unwrap();
        assert!(tau.iter().all(|t| t.abs() <= 10.0), "{tau:?}");
        assert!(tau.iter().any(|t| t.abs() == 10.0), "{tau:?}");
    }

    #[test]
    fn retuning_keeps_the_takeover_and_the_integral_torque() {
        let (mut c, _) = sec42();
        let q = [0.1, 0.1, -0.2, -0.2, 0.05, 0.07];
        let mut tau = Vec::new();
        for k in 0..5 {
            c.update(2.0 + k as f64 * 1e-3, 1e-3, &input(q, Ok(COP)), &mut tau)
                .unwrap();
        }
        let theta_d = c.planes[0].law.gains.theta_d;
        let kf_tau_f = c.planes[0].law.gains.kf * c.integrators()[0];
        let gains = ItoGains {
            kf: 45.0,
            ..c.config.law.gains
        };
        c.retune(gains, JointPd { kp: 10.0, kd: 0.2 });
        assert_eq!(c.planes[0].law.gains.theta_d, theta_d);
        assert!((45.0 * c.integrators()[0] - kf_tau_f).abs() < 1e-12);
        assert_eq!(c.config.hold, JointPd { kp: 10.0, kd: 0.2 });
    }
}
