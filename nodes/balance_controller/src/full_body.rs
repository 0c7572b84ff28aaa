//! `law: full_body`: Hyon 2007's full-body law (balance_core::hyon) on every joint of a
//! multi-DoF robot, from `kinematic_state` (CoM, CoM Jacobian, the preset contact points
//! and their Jacobians) alone: one command per kinematic sample, stamped with it. An
//! unusable sample (wrong lengths, non-finite values, contact points that span no plane)
//! holds the previous command and says why in the status. In realtime a silent
//! `kinematic_state` hands the robot to the joint hold (joint_hold.rs).

use crate::command_gate::CommandGate;
use crate::end_to_end::EndToEnd;
use crate::joint_hold::{hold_status, HoldGains, JointHold};
use crate::params::ControllerParams;
use crate::reach::Reach;
use balance_core::hyon::balancer::{balance, BalanceGains, CoMState, CopRegion};
use balance_core::hyon::distribution::distribute;
use balance_core::hyon::motion::{PostureSwing, RaisedCosine};
use balance_core::hyon::reaching::add_task_torques;
use balance_core::hyon::{horizontal, relative, torques, Kinematics};
use balance_msgs::{ControllerStatus, Header, JointState, KinematicState};
use dds_link::{qos::loop_qos, usage, Input, ParamServer, Poller, Publisher, RosNode};
use nalgebra::{UnitQuaternion, Vector3};
use node_runtime::logging::Repeated;
use node_runtime::{NodeConfig, NodeParameters, NodeStats, Shutdown};
use std::time::{Duration, Instant};

/// One cycle's torques, desired GAF and desired CoP (relative to the CoM).
struct Outcome {
    tau: Vec<f64>,
    f_p: Vector3<f64>,
    /// The desired CoP in the world frame (z: the support's height).
    cop: Vector3<f64>,
    /// The reach task's target in the world frame, when there is one.
    reach_target: Option<Vector3<f64>>,
}

struct FullBody {
    p: ControllerParams,
    target: Option<Vector3<f64>>,
    /// The torso swing, set up at the first sample (its joints' starting angles).
    swing: Option<PostureSwing>,
    /// The reach task (`full_body.reach.*`), anchored at the first sample (outer None:
    /// not set up yet).
    reach: Option<Option<Reach>>,
    last: Option<JointState>,
    last_stamp: Option<u64>,
    cycles: u64,
    misses: u64,
    /// The joint hold's watchdog trips and recoveries, for the status.
    watchdog_counts: (u64, u64),
    cmd: CommandGate,
    status: Publisher<ControllerStatus>,
    /// The end-to-end figures of the status, from `loop_timing`.
    e2e: EndToEnd,
    stats: NodeStats,
    bad: Repeated,
}

fn v3(p: &balance_msgs::Point) -> Vector3<f64> {
    Vector3::new(p.x, p.y, p.z)
}

impl FullBody {
    /// The joint torques for `k`, with the desired GAF and CoP (relative to the CoM).
    fn law(&mut self, k: &KinematicState) -> Result<Outcome, String> {
        let n = k.joint_names.len();
        let cols = k.jacobian_columns as usize;
        let c = k.contact_positions.len();
        if k.joint_velocities.len() != n
            || cols < n
            || k.com_jacobian.len() != 3 * cols
            || k.contact_jacobians.len() != 3 * cols * c
        {
            return Err(format!(
                "kinematic_state: {n} joints, {} velocities, {cols} Jacobian columns, CoM Jacobian of {}, {c} contacts with {} Jacobian entries: expected 3 x columns per Jacobian",
                k.joint_velocities.len(),
                k.com_jacobian.len(),
                k.contact_jacobians.len()
            ));
        }
        let finite = k
            .joint_velocities
            .iter()
            .chain(&k.com_jacobian)
            .chain(&k.contact_jacobians)
            .all(|x| x.is_finite());
        let com = v3(&k.com);
        let com_velocity = Vector3::new(k.com_velocity.x, k.com_velocity.y, k.com_velocity.z);
        if !finite || !com.iter().chain(com_velocity.iter()).all(|x| x.is_finite()) {
            return Err("kinematic_state has non-finite values".into());
        }
        let contacts: Vec<Vector3<f64>> = k.contact_positions.iter().map(v3).collect();
        let target = *self
            .target
            .get_or_insert(match self.p.full_body__com_target[..] {
                [x, y, z] => Vector3::new(x, y, z),
                _ => com,
            });
        // Figs. 5-6: the squat lowers the CoM target and raises it again.
        let t = k.header.stamp.nanos() as f64 * 1e-9;
        let (s, ds) = RaisedCosine {
            frequency: self.p.full_body__squat__frequency,
            start: self.p.full_body__squat__start,
            cycles: self.p.full_body__squat__cycles,
        }
        .at(t);
        let depth = self.p.full_body__squat__depth;
        if self.reach.is_none() {
            self.reach = Some(Reach::of(&self.p, k, &target)?);
        }
        let target = target - Vector3::new(0.0, 0.0, depth * s);
        let target_velocity = Vector3::new(0.0, 0.0, -depth * ds);
        if self.swing.is_none() && !self.p.full_body__swing__joints.is_empty() {
            self.swing = Some(self.swing_of(k)?);
        }
        let mass = self.p.full_body__mass;
        let gains = BalanceGains {
            kp_horizontal: self.p.full_body__kp_horizontal,
            kd_horizontal: self.p.full_body__kd_horizontal,
            kp_vertical: self.p.full_body__kp_vertical,
            kd_vertical: self.p.full_body__kd_vertical,
            min_normal_force: self.p.full_body__min_normal_force,
            cop_region: if self.p.full_body__cop_region == "unilateral" {
                CopRegion::Unilateral
            } else {
                CopRegion::Hull
            },
        };
        // Eqs. 33 and 35: the task point's force, and what the GAF is relieved of.
        let reach = match self.reach.as_ref().and_then(Option::as_ref) {
            Some(r) => Some((r.jacobian(k)?, r.cycle(k, t, &com, &com_velocity)?)),
            None => None,
        };
        let state = CoMState {
            com,
            com_velocity,
            target,
            target_velocity,
            mass,
            gravity: self.p.gravity,
            task_force: reach.map_or(Vector3::zeros(), |(_, c)| c.relieved),
        };
        let b = balance(
            &state,
            &gains,
            &contacts,
            &self.p.full_body__contact_weights,
            self.p.full_body__gravity_compensation_only,
        );
        let kin = Kinematics {
            columns: cols,
            joints: n,
            com,
            com_jacobian: &k.com_jacobian,
            contacts: &contacts,
            contact_jacobians: &k.contact_jacobians,
            joint_velocities: &k.joint_velocities,
        };
        // Eq. 40: yaw of the base from its orientation, rate about the world vertical.
        let yaw = (self.p.full_body__yaw_kp > 0.0 || self.p.full_body__yaw_kd > 0.0).then(|| {
            let o = &k.base_orientation;
            let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(o.w, o.x, o.y, o.z));
            let (_, _, e3) = q.euler_angles();
            // The printed eq. 40 has the opposite convention's sign, as eq. 29: T_z is the
            // moment of the forces the robot applies to the ground (eq. 36), so the moment
            // on the robot is −T_z (multibody_sim/tests/hyon_balance.rs: the printed sign
            // diverges).
            self.p.full_body__yaw_kp * e3 + self.p.full_body__yaw_kd * k.base_angular_velocity.z
        });
        let forces = distribute(
            &relative(&kin),
            &self.p.full_body__contact_weights,
            &horizontal(&b.cop),
            &b.f_p,
            yaw,
        )
        .map_err(|e| e.to_string())?;
        let damping: Vec<f64> = k
            .joint_names
            .iter()
            .map(|j| {
                self.p
                    .full_body__damping_joints
                    .iter()
                    .position(|d| d == j)
                    .and_then(|i| self.p.full_body__damping_values.get(i).copied())
                    .unwrap_or(self.p.full_body__damping_default)
            })
            .collect();
        let mut tau = vec![0.0; n];
        torques(&kin, &forces, &damping, &mut tau);
        if let Some((rows, c)) = &reach {
            add_task_torques(&kin, rows, &c.force, &mut tau);
        }
        if let Some(sw) = &self.swing {
            sw.add(t, &k.joint_positions, &k.joint_velocities, &mut tau);
        }
        let limit = self.p.torque_limit;
        for t in &mut tau {
            *t = t.clamp(-limit, limit);
        }
        Ok(Outcome {
            tau,
            f_p: b.f_p,
            // The balancer's CoP is relative to the CoM; the status reports it in the
            // world frame, where the measured CoP is.
            cop: com + b.cop,
            reach_target: reach.map(|(_, c)| c.target),
        })
    }

    /// The swing of `full_body.swing.*` about the angles of its joints in `k`.
    fn swing_of(&self, k: &KinematicState) -> Result<PostureSwing, String> {
        let names = &self.p.full_body__swing__joints;
        let amplitudes = &self.p.full_body__swing__amplitudes;
        if amplitudes.len() != names.len() {
            return Err(format!(
                "full_body.swing.joints has {} names, swing.amplitudes {} values: expected one amplitude per joint",
                names.len(),
                amplitudes.len()
            ));
        }
        let joints = names
            .iter()
            .map(|n| {
                k.joint_names.iter().position(|m| m == n).ok_or_else(|| {
                    format!("full_body.swing.joints names `{n}`, which kinematic_state does not have (joints: {:?})", k.joint_names)
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let q0 = joints
            .iter()
            .map(|&j| k.joint_positions.get(j).copied().unwrap_or(0.0))
            .collect();
        Ok(PostureSwing {
            shape: RaisedCosine {
                frequency: self.p.full_body__swing__frequency,
                start: self.p.full_body__swing__start,
                cycles: self.p.full_body__swing__cycles,
            },
            joints,
            q0,
            amplitudes: amplitudes.clone(),
            kp: self.p.full_body__swing__kp,
            kd: self.p.full_body__swing__kd,
        })
    }

    /// One cycle for `k`, sent (its DDS source timestamp) at `sent_ns`.
    fn cycle(&mut self, k: &KinematicState, sent_ns: Option<i64>) -> anyhow::Result<()> {
        let t0 = Instant::now();
        let result = self.law(k);
        let compute = t0.elapsed();
        self.stats.record("compute", compute.as_nanos() as u64);
        let header = Header {
            stamp: k.header.stamp.clone(),
            frame_id: String::new(),
        };
        let (command, reason, state) = match result {
            Ok(Outcome {
                tau,
                f_p,
                cop,
                reach_target,
            }) => (
                JointState {
                    header: header.clone(),
                    name: k.joint_names.clone(),
                    position: vec![],
                    velocity: vec![],
                    effort: tau,
                },
                String::new(),
                [f_p.x, f_p.y, f_p.z, cop.x, cop.y]
                    .into_iter()
                    .chain(reach_target.iter().flat_map(|r| [r.x, r.y, r.z]))
                    .collect(),
            ),
            Err(why) => {
                if let Some(n) = self.bad.hit() {
                    log::error!("unusable kinematic_state ({n} so far): {why}; holding the previous command");
                }
                self.misses += 1;
                let mut held = self.last.clone().unwrap_or_default();
                held.header = header.clone();
                (held, why, vec![])
            }
        };
        self.cycles += 1;
        let effort = command.effort.clone();
        self.cmd.send(command.clone())?;
        let loop_latency = dds_link::seconds_since(sent_ns);
        if reason.is_empty() {
            self.last = Some(command);
        }
        let status = ControllerStatus {
            header,
            mode: self.p.mode.clone(),
            law: "full_body".into(),
            feedback: if self.p.full_body__gravity_compensation_only {
                "gravity_compensation_only".into()
            } else {
                "com_pd".into()
            },
            watchdog_state: if reason.is_empty() {
                "ok".into()
            } else {
                "tripped".into()
            },
            watchdog_reason: reason,
            safe_mode: false,
            integrator_state: state,
            effort,
            loop_latency,
            compute_time: compute.as_secs_f64(),
            cycles: self.cycles,
            deadline_misses: self.misses,
            watchdog_trips: self.watchdog_counts.0,
            watchdog_recoveries: self.watchdog_counts.1,
            ..Default::default()
        };
        self.e2e.publish(&self.status, self.cmd.stamped(status))?;
        Ok(())
    }
}

impl FullBody {
    /// Publishes the joint hold's command and a status that says so.
    fn publish_hold(&mut self, command: JointState, hold: &JointHold) -> anyhow::Result<()> {
        self.cycles += 1;
        let status = hold_status(
            &command,
            &self.p.mode,
            "full_body",
            hold,
            vec![],
            self.cycles,
            self.misses,
        );
        self.cmd.send(command)?;
        self.e2e.publish(&self.status, self.cmd.stamped(status))?;
        Ok(())
    }
}

/// Runs the full-body law until shutdown.
pub fn run(
    cfg: NodeConfig<ControllerParams>,
    mut node: RosNode,
    shutdown: Shutdown,
) -> anyhow::Result<u8> {
    let p = cfg.params.clone();
    if p.full_body__mass <= 0.0 {
        return Err(usage("full_body.mass is 0: expected the robot's total mass [kg] (gravity compensation needs it)"));
    }
    if p.full_body__damping_joints.len() != p.full_body__damping_values.len() {
        return Err(usage(format!(
            "full_body.damping_joints has {} names, full_body.damping_values {} values: expected one value per name",
            p.full_body__damping_joints.len(),
            p.full_body__damping_values.len()
        )));
    }
    if p.full_body__swing__joints.len() != p.full_body__swing__amplitudes.len() {
        return Err(usage(format!(
            "full_body.swing.joints has {} names, full_body.swing.amplitudes {} values: expected one amplitude per joint",
            p.full_body__swing__joints.len(),
            p.full_body__swing__amplitudes.len()
        )));
    }
    if !(p.full_body__com_target.is_empty() || p.full_body__com_target.len() == 3) {
        return Err(usage("full_body.com_target: expected x y z or nothing"));
    }
    log::info!(
        "full-body law (Hyon 2007): mass {} kg, CoM gains horizontal ({}, {}), vertical ({}, {}){}",
        p.full_body__mass,
        p.full_body__kp_horizontal,
        p.full_body__kd_horizontal,
        p.full_body__kp_vertical,
        p.full_body__kd_vertical,
        if p.full_body__gravity_compensation_only {
            ", gravity compensation only"
        } else {
            ""
        }
    );
    let lq = loop_qos(&p.loop_qos);
    let mut kin = Input::new(
        node.subscription::<KinematicState>("kinematic_state", lq.clone())?,
        "kinematic_state",
    );
    let mut c = FullBody {
        cmd: CommandGate::new(&mut node, loop_qos(&p.loop_qos), p.exclusive)?,
        status: node.publisher::<ControllerStatus>("controller/status", loop_qos(&p.loop_qos))?,
        e2e: EndToEnd::new(&mut node)?,
        target: None,
        swing: None,
        reach: None,
        last: None,
        last_stamp: None,
        cycles: 0,
        misses: 0,
        watchdog_counts: (0, 0),
        stats: NodeStats::new(&["compute"], &JointHold::COUNTERS),
        bad: Repeated::default(),
        p,
    };
    let mut hold = JointHold::new(
        &mut node,
        &["kinematic_state"],
        c.p.watchdog__deadline,
        c.p.watchdog__recover_time,
        c.p.mode == "realtime",
        loop_qos(&c.p.loop_qos),
        HoldGains::from_params(&c.p).map_err(usage)?,
    )?;
    let mut poller = Poller::new()?;
    poller.register(&mut kin.sub, 0)?;
    hold.register(&mut poller, 1)?;
    let mut clock = dds_link::NodeClock::new(&mut node, cfg.use_sim_time)?;
    clock.register(&mut poller, 2)?;
    let mut params = ParamServer::new(&mut node, cfg.param_set.clone())?;
    while !shutdown.requested() {
        poller.wait(Duration::from_millis(1))?;
        clock.drain();
        c.cmd.poll()?;
        if !params.poll_due().is_empty() {
            match ControllerParams::from_set(params.params()) {
                Ok(p) => {
                    match HoldGains::from_params(&p) {
                        Ok(g) => hold.gains = g,
                        Err(e) => log::error!("safe mode keeps its gains: {e}"),
                    }
                    c.p = p;
                }
                Err(e) => log::error!("parameters set at run time cannot be used: {e}"),
            }
        }
        while let Some(t) = kin.take() {
            hold.feed(0);
            // One answer per stamp; the same stamp again is a re-sent sample (a
            // simulator's step-0 handshake) and is answered again.
            let stamp = t.msg.header.stamp.nanos();
            if c.last_stamp.is_some_and(|s| stamp < s) {
                continue;
            }
            c.last_stamp = Some(stamp);
            if !hold.active() {
                c.cycle(&t.msg, t.sent_ns)?;
            }
        }
        if let Some(command) = hold.poll(c.last.as_ref()) {
            c.misses += 1;
            c.publish_hold(command, &hold)?;
        }
        c.watchdog_counts = hold.counts();
    }
    clock.log_exit();
    let mut stats = std::mem::replace(&mut c.stats, NodeStats::new(&[], &[]));
    hold.report(&mut stats, c.cycles, c.misses);
    c.cmd.report(&mut stats);
    stats.add("decode_errors", kin.decode_errors());
    stats.add("refused", kin.refused());
    stats.finish_with_input(
        "balance_controller",
        &kin.latency,
        "kin_latency",
        cfg.common.stats.as_deref(),
    );
    drop((kin, c, hold, clock, params));
    drop(node);
    Ok(0)
}
