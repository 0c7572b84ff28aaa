//! Hyon 2007's full-body balance law behind [`Controller`]: per cycle the procedure
//! P1–P6 of Sec. II-D on every joint, from the CoM, its Jacobian, the preset contact points
//! and their Jacobians (what `state_estimator` publishes, so the law needs no robot model):
//!
//! 1. a task point's force, eq. 33's PD plus a known force, when there is a task; the GAF
//!    relieved of the known force when asked (eq. 35);
//! 2. the balancer: f_u (eq. 29), the desired GAF and the CoP inside the supporting region
//!    (eqs. 30–32);
//! 3. the distribution over the contact points through that CoP (eqs. 21–27; with the base
//!    heading fed back, the yaw moment of eqs. 40–41 and eqs. 36–39);
//! 4. the joint torques τ = J_Sᵀ f̄_S − D q̇ (eq. 28), the task's (eq. 34), a torso swing
//!    (Figs. 5–6), each clamped to the torque limit.
//!
//! The references — the CoM target and its rate (a squat), the task's target — are the
//! caller's: the node makes them from its parameters, the in-process experiments
//! (`multibody_sim/tests/hyon_balance.rs`) from their own trajectories; both step this one
//! `update`. The law keeps no state between cycles but its last outcome.

use super::{finite, shape, Controller, Rejection, Status};
use crate::hyon::balancer::{balance_in, BalanceGains, BalanceWorkspace, CoMState};
use crate::hyon::distribution::distribute_into;
use crate::hyon::motion::PostureSwing;
use crate::hyon::reaching::{add_task_torques, task_force, TaskPoint};
use crate::hyon::{horizontal, torques, Kinematics};
use nalgebra::Vector3;

/// What a [`HyonFullBody`] is built from.
#[derive(Debug, Clone, PartialEq)]
pub struct HyonConfig {
    /// The CoM law's gains and the CoP region (eqs. 29–32).
    pub gains: BalanceGains,
    /// The robot's mass M [kg] and g [m/s²].
    pub mass: f64,
    pub gravity: f64,
    /// The distribution's weights per contact point (empty: all equal).
    pub contact_weights: Vec<f64>,
    /// f_u = 0: gravity compensation alone.
    pub gravity_compensation_only: bool,
    /// Eq. 40's (K_PY, K_DY); `None`: no yaw moment (eqs. 25–26).
    pub yaw_gains: Option<(f64, f64)>,
    /// Eq. 41: with the yaw gains, the contacts also take out the task force's yaw moment
    /// (the paper's law; off only to measure what it does).
    pub task_yaw: bool,
    /// Joint damping D of eq. 28, one per joint [N m s/rad].
    pub damping: Vec<f64>,
    /// A joint-space swing added to the law's torques (the torso of Figs. 5–6).
    pub swing: Option<PostureSwing>,
    /// Every joint's command is clamped to ±this [N m].
    pub torque_limit: f64,
}

/// A task point of the cycle (Sec. III-B: a hand, a swinging foot): where it is, its
/// Jacobian, its target relative to the CoM and the task's gains.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskInput {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    /// 3 × columns, row-major.
    pub jacobian: Vec<f64>,
    /// Relative to the CoM [m], and its rate.
    pub target: Vector3<f64>,
    pub target_velocity: Vector3<f64>,
    /// K_PF, K_DF of eq. 33.
    pub kp: f64,
    pub kd: f64,
    /// A known force the point exerts this cycle [N], added to eq. 33's.
    pub known_force: Vector3<f64>,
    /// Relieve the GAF of the known force (eq. 35).
    pub compensate: bool,
}

/// One cycle's measurements and references.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HyonInput {
    /// Columns of the Jacobians (6 + joints on a floating base).
    pub columns: usize,
    pub joint_positions: Vec<f64>,
    pub joint_velocities: Vec<f64>,
    pub com: Vector3<f64>,
    pub com_velocity: Vector3<f64>,
    /// 3 × columns, row-major.
    pub com_jacobian: Vec<f64>,
    /// The preset contact points (world-aligned) and one 3 × columns block each.
    pub contacts: Vec<Vector3<f64>>,
    pub contact_jacobians: Vec<f64>,
    /// The base's heading e_3 [rad] and its rate about the world vertical [rad/s] (eq. 40).
    pub base_yaw: f64,
    pub base_yaw_rate: f64,
    /// The CoM target and its rate.
    pub target: Vector3<f64>,
    pub target_velocity: Vector3<f64>,
    pub task: Option<TaskInput>,
}

/// What the last cycle decided besides the torques.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HyonOutcome {
    /// The desired GAF f̄_P [N].
    pub f_p: Vector3<f64>,
    /// The desired CoP relative to the CoM [m].
    pub cop: Vector3<f64>,
    /// True when the unconstrained GAF's ZMP lay outside the CoP region and was moved to
    /// its edge (eq. 32).
    pub constrained: bool,
    /// The contact points relative to the CoM, and the force each is to apply [N].
    pub points: Vec<Vector3<f64>>,
    pub forces: Vec<Vector3<f64>>,
    /// The task point's force (eq. 33 plus the known force), when there is a task.
    pub task_force: Option<Vector3<f64>>,
    /// The desired yaw moment T̄_z = T̄_z1 + T̄_z2 the contacts apply (eqs. 40–41), with
    /// the heading controlled.
    pub yaw_moment: Option<f64>,
}

/// Hyon 2007's law; see the module's text.
#[derive(Debug, Clone)]
pub struct HyonFullBody {
    pub config: HyonConfig,
    outcome: HyonOutcome,
    /// The balancer's storage and the distribution's forces before the cycle is accepted:
    /// a cycle allocates nothing once they have grown to the contact count.
    balance: BalanceWorkspace,
    forces: Vec<Vector3<f64>>,
}

impl HyonFullBody {
    pub fn new(config: HyonConfig) -> Self {
        Self {
            config,
            outcome: HyonOutcome::default(),
            balance: BalanceWorkspace::default(),
            forces: Vec::new(),
        }
    }

    /// What the last accepted cycle decided.
    pub fn outcome(&self) -> &HyonOutcome {
        &self.outcome
    }

    /// The input's lengths against each other and the configuration, and finite values.
    fn check(&self, i: &HyonInput) -> Result<(), Rejection> {
        let n = i.joint_positions.len();
        let cols = i.columns;
        shape("joint_velocities", n, i.joint_velocities.len())?;
        shape("damping (one per joint)", n, self.config.damping.len())?;
        if cols < n {
            return Err(Rejection::Shape {
                what: "Jacobian columns (at least one per joint)",
                expected: n,
                got: cols,
            });
        }
        shape("com_jacobian (3 x columns)", 3 * cols, i.com_jacobian.len())?;
        shape(
            "contact_jacobians (3 x columns per contact)",
            3 * cols * i.contacts.len(),
            i.contact_jacobians.len(),
        )?;
        finite("joint position", &i.joint_positions)?;
        finite("joint velocity", &i.joint_velocities)?;
        finite("com_jacobian", &i.com_jacobian)?;
        finite("contact_jacobians", &i.contact_jacobians)?;
        finite("com", i.com.as_slice())?;
        finite("com_velocity", i.com_velocity.as_slice())?;
        finite("target", i.target.as_slice())?;
        finite("target_velocity", i.target_velocity.as_slice())?;
        for c in &i.contacts {
            finite("contact point", c.as_slice())?;
        }
        if self.config.yaw_gains.is_some() {
            finite("base yaw", &[i.base_yaw, i.base_yaw_rate])?;
        }
        if let Some(t) = &i.task {
            shape("task jacobian (3 x columns)", 3 * cols, t.jacobian.len())?;
            finite("task jacobian", &t.jacobian)?;
            for (what, v) in [
                ("task position", t.position),
                ("task velocity", t.velocity),
                ("task target", t.target),
                ("task target velocity", t.target_velocity),
                ("task known force", t.known_force),
            ] {
                finite(what, v.as_slice())?;
            }
        }
        Ok(())
    }
}

impl Controller for HyonFullBody {
    type Input = HyonInput;
    type Command = Vec<f64>;

    /// Checks the whole input, then steps 1–4 of the module's text. A contact set that
    /// spans no plane is rejected (the distribution's error); `command` is then as it was.
    fn update(
        &mut self,
        time: f64,
        _period: f64,
        input: &HyonInput,
        tau: &mut Vec<f64>,
    ) -> Result<Status, Rejection> {
        self.check(input)?;
        let c = &self.config;
        let (com, com_velocity) = (input.com, input.com_velocity);
        // Eqs. 33 and 35: the task point's force, and what the GAF is relieved of.
        let task = input.task.as_ref().map(|t| {
            let point = TaskPoint {
                position: t.position,
                velocity: t.velocity,
                jacobian: &[],
                target: t.target,
                target_velocity: t.target_velocity,
            };
            let force = task_force(&point, &com, &com_velocity, t.kp, t.kd) + t.known_force;
            let relieved = if t.compensate {
                t.known_force
            } else {
                Vector3::zeros()
            };
            (t, force, relieved)
        });
        let state = CoMState {
            com,
            com_velocity,
            target: input.target,
            target_velocity: input.target_velocity,
            mass: c.mass,
            gravity: c.gravity,
            task_force: task.map_or(Vector3::zeros(), |(_, _, relieved)| relieved),
        };
        let b = balance_in(
            &mut self.balance,
            &state,
            &c.gains,
            &input.contacts,
            &c.contact_weights,
            c.gravity_compensation_only,
        );
        let n = input.joint_positions.len();
        let kin = Kinematics {
            columns: input.columns,
            joints: n,
            com,
            com_jacobian: &input.com_jacobian,
            contacts: &input.contacts,
            contact_jacobians: &input.contact_jacobians,
            joint_velocities: &input.joint_velocities,
        };
        // Eq. 40. The printed eq. 40 has the opposite convention's sign, as eq. 29: T_z is
        // the moment of the forces the robot applies to the ground (eq. 36), so the moment
        // on the robot is −T_z (multibody_sim/tests/hyon_balance.rs: the printed sign
        // diverges).
        //
        // Eq. 41: with the heading controlled, the contacts also take out the yaw moment
        // the task point's force makes about the CoP, T̄_z2 = −(r_F − r_P) × f̄_F over the
        // horizontal components (r_P = r_C + the desired CoP): the reaction of a swinging
        // leg or of a hand pushing on something would otherwise turn the robot. In the
        // same convention as T̄_z1, as the printed eq. 41 is.
        let task_yaw = match task {
            Some((t, force, _)) if c.task_yaw => {
                task_yaw_moment(&t.position, &(com + b.cop), &force)
            }
            _ => 0.0,
        };
        let yaw = c
            .yaw_gains
            .map(|(kp, kd)| kp * input.base_yaw + kd * input.base_yaw_rate + task_yaw);
        let points = self.balance.relative();
        distribute_into(
            points,
            &c.contact_weights,
            &horizontal(&b.cop),
            &b.f_p,
            yaw,
            &mut self.forces,
        )
        .map_err(|e| Rejection::Unusable {
            what: "contact points",
            reason: e.to_string(),
        })?;
        tau.clear();
        tau.resize(n, 0.0);
        torques(&kin, &self.forces, &c.damping, tau);
        if let Some((t, force, _)) = &task {
            add_task_torques(&kin, &t.jacobian, force, tau);
        }
        if let Some(sw) = &c.swing {
            sw.add(time, &input.joint_positions, &input.joint_velocities, tau);
        }
        let limit = c.torque_limit;
        for t in tau.iter_mut() {
            *t = t.clamp(-limit, limit);
        }
        // Field by field, so that the vectors keep their storage.
        let o = &mut self.outcome;
        o.f_p = b.f_p;
        o.cop = b.cop;
        o.constrained = b.constrained;
        o.points.clear();
        o.points.extend_from_slice(points);
        o.forces.clear();
        o.forces.extend_from_slice(&self.forces);
        o.task_force = task.map(|(_, force, _)| force);
        o.yaw_moment = yaw;
        Ok(Status::Law { resumed: false })
    }
}

/// Eq. 41 for one task point at `point` with force `force`: −(r_F − r_P) × f̄_F about the
/// vertical through the CoP `cop` (all world-aligned).
pub fn task_yaw_moment(point: &Vector3<f64>, cop: &Vector3<f64>, force: &Vector3<f64>) -> f64 {
    let (dx, dy) = (point.x - cop.x, point.y - cop.y);
    -(dx * force.y - dy * force.x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A one-joint robot on four points, 3 columns (the joint last), the CoM 1 m up.
    fn input() -> HyonInput {
        let corners = [(0.1, 0.1), (0.1, -0.1), (-0.1, 0.1), (-0.1, -0.1)];
        let mut contact_jacobians = Vec::new();
        for _ in corners {
            contact_jacobians.extend([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5]);
        }
        HyonInput {
            columns: 3,
            joint_positions: vec![0.0],
            joint_velocities: vec![0.2],
            com: Vector3::new(0.0, 0.0, 1.0),
            com_jacobian: vec![0.0; 9],
            contacts: corners
                .iter()
                .map(|&(x, y)| Vector3::new(x, y, 0.0))
                .collect(),
            contact_jacobians,
            target: Vector3::new(0.0, 0.0, 1.0),
            ..Default::default()
        }
    }

    fn law() -> HyonFullBody {
        HyonFullBody::new(HyonConfig {
            gains: BalanceGains::HYON_2007,
            mass: 10.0,
            gravity: 9.81,
            contact_weights: vec![],
            gravity_compensation_only: false,
            yaw_gains: None,
            task_yaw: true,
            damping: vec![2.0],
            swing: None,
            torque_limit: 1e3,
        })
    }

    /// A cycle of the full-body law allocates nothing in steady state: the balancer's
    /// hull, the distribution's forces and the outcome reuse their storage. Counted over
    /// 1 000 cycles of each path: the hull or the unilateral region, with and without the
    /// yaw moment (eqs. 36–41), a task point (eqs. 33–35) and the torso swing; the CoM
    /// moving, so that the CoP is clamped to the region on some cycles and not on others.
    #[test]
    fn a_cycle_allocates_nothing_on_any_path() {
        use crate::hyon::balancer::CopRegion;
        use crate::hyon::motion::RaisedCosine;
        for (region, yaw, with_task) in [
            (CopRegion::Hull, false, false),
            (CopRegion::Hull, true, true),
            (CopRegion::Unilateral, false, true),
            (CopRegion::Unilateral, true, false),
        ] {
            let mut c = law();
            c.config.gains.cop_region = region;
            c.config.yaw_gains = yaw.then_some((50.0, 5.0));
            c.config.swing = Some(PostureSwing {
                shape: RaisedCosine {
                    frequency: 0.5,
                    start: 0.0,
                    cycles: 2.0,
                },
                joints: vec![0],
                q0: vec![0.0],
                amplitudes: vec![0.1],
                kp: 10.0,
                kd: 1.0,
            });
            let mut i = input();
            i.base_yaw = 0.01;
            if with_task {
                i.task = Some(TaskInput {
                    position: Vector3::new(0.3, 0.2, 1.0),
                    velocity: Vector3::zeros(),
                    jacobian: vec![0.5; 9],
                    target: Vector3::new(0.3, 0.2, 0.0),
                    target_velocity: Vector3::zeros(),
                    kp: 100.0,
                    kd: 10.0,
                    known_force: Vector3::new(0.0, 3.0, 0.0),
                    compensate: true,
                });
            }
            let mut tau = Vec::new();
            c.update(0.0, 1e-3, &i, &mut tau).unwrap();
            let mut constrained = 0;
            let info = allocation_counter::measure(|| {
                for k in 1..1001 {
                    // The CoM sways ±10 cm over the ±10 cm support: its PD's ZMP, about
                    // as far ahead of the CoM as the CoM is off its target, passes the
                    // support's edge on part of the sway.
                    i.com.x = 0.1 * (f64::from(k) * 0.01).sin();
                    let r = c.update(f64::from(k) * 1e-3, 1e-3, &i, &mut tau);
                    assert_eq!(r, Ok(Status::Law { resumed: false }));
                    constrained += usize::from(c.outcome().constrained);
                }
            });
            assert_eq!(
                info.count_total, 0,
                "{region:?}, yaw {yaw}, task {with_task}: {info:?}"
            );
            assert!(
                (100..900).contains(&constrained),
                "{region:?}, yaw {yaw}, task {with_task}: both the clamped and the free CoP \
                 ran: {constrained} of 1000 clamped, the last {:?}",
                c.outcome()
            );
        }
    }

    #[test]
    fn at_the_target_the_contacts_carry_the_weight_and_the_joint_its_share() {
        let mut c = law();
        let mut tau = Vec::new();
        assert_eq!(
            c.update(0.0, 1e-3, &input(), &mut tau),
            Ok(Status::Law { resumed: false })
        );
        let o = c.outcome();
        // The force the robot applies to the ground (eq. 11): its weight, pressing down.
        assert!(
            (o.f_p - Vector3::new(0.0, 0.0, -98.1)).norm() < 1e-9,
            "{o:?}"
        );
        let total: Vector3<f64> = o.forces.iter().sum();
        assert!((total - o.f_p).norm() < 1e-9);
        // τ = Σ (J_i − J_C)ᵀ f_i − d q̇: each point's z-row has 0.5 in the joint's column.
        let want = 0.5 * total.z - 2.0 * 0.2;
        assert!((tau[0] - want).abs() < 1e-9, "{tau:?} vs {want}");
    }

    #[test]
    fn a_bad_input_is_rejected_and_the_command_kept() {
        let mut c = law();
        let mut tau = vec![7.0];
        let mut i = input();
        i.com_velocity.x = f64::NAN;
        let r = c.update(0.0, 1e-3, &i, &mut tau);
        assert!(
            matches!(&r, Err(Rejection::NonFinite { what, .. }) if what == "com_velocity"),
            "{r:?}"
        );
        let mut i = input();
        i.contact_jacobians.pop();
        let r = c.update(0.0, 1e-3, &i, &mut tau);
        assert!(matches!(r, Err(Rejection::Shape { .. })), "{r:?}");
        let mut i = input();
        for p in &mut i.contacts {
            p.x = 0.0;
            p.y = 0.0;
        }
        let r = c.update(0.0, 1e-3, &i, &mut tau);
        assert!(
            matches!(
                r,
                Err(Rejection::Unusable {
                    what: "contact points",
                    ..
                })
            ),
            "{r:?}"
        );
        assert_eq!(tau, vec![7.0]);
    }

    /// Eq. 41: with the heading gains at zero, the only yaw moment the contacts apply
    /// about the CoP is the one that takes out the task force's, −(r_F − r_P) × f̄_F.
    #[test]
    fn the_contacts_take_out_the_task_forces_yaw_moment() {
        let mut c = law();
        c.config.yaw_gains = Some((0.0, 0.0));
        let mut i = input();
        i.task = Some(TaskInput {
            position: Vector3::new(0.3, 0.2, 1.0),
            velocity: Vector3::zeros(),
            jacobian: vec![0.0; 9],
            target: Vector3::new(0.3, 0.2, 0.0),
            target_velocity: Vector3::zeros(),
            kp: 100.0,
            kd: 0.0,
            known_force: Vector3::new(0.0, 20.0, 0.0),
            compensate: false,
        });
        let mut tau = Vec::new();
        c.update(0.0, 1e-3, &i, &mut tau).unwrap();
        let o = c.outcome().clone();
        let f = o.task_force.unwrap();
        assert_eq!(f, Vector3::new(0.0, 20.0, 0.0));
        // About the CoP (relative to the CoM), from the forces the contacts are to apply.
        let applied: f64 = o
            .points
            .iter()
            .zip(&o.forces)
            .map(|(p, q)| (p.x - o.cop.x) * q.y - (p.y - o.cop.y) * q.x)
            .sum();
        let r_p = i.com + o.cop;
        let want = -((0.3 - r_p.x) * 20.0);
        assert!((applied - want).abs() < 1e-9, "{applied} vs {want}");
        assert!(want.abs() > 1.0, "a moment to take out: {want}");
        assert_eq!(o.yaw_moment, Some(want));
        // Without the heading control there is no yaw row (eqs. 25–26).
        c.config.yaw_gains = None;
        c.update(0.0, 1e-3, &i, &mut tau).unwrap();
        assert_eq!(c.outcome().yaw_moment, None);
    }

    #[test]
    fn commands_are_clamped() {
        let mut c = law();
        c.config.torque_limit = 1.0;
        let mut tau = Vec::new();
        c.update(0.0, 1e-3, &input(), &mut tau).unwrap();
        assert_eq!(tau, vec![-1.0]);
    }
}
