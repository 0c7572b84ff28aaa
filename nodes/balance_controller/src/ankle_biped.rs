//! `law: ankle_biped`: Ito 2017's ankle law on a multi-DoF biped (Sec. 2.4 and 4),
//! independently in the sagittal and the frontal plane: each plane's lean and rate from
//! the joints named for it in `kinematic_state` (their mean, times a sign), its CoP from
//! `cop`, one `ItoLaw` (eq. 20, or 2 with `feedback: force_difference`) per plane, the
//! torque shared equally by the plane's joints. For the first `ankle_biped.hold_time`
//! seconds (stamp time) the posture is held by joint PD, then the law takes over with θ_d
//! set so that the torque is continuous (Sec. 4.2.1). Joints of no plane are PD-held.
//! One command per stamp that has both inputs (lockstep pairs them by stamp). In realtime
//! a silent `kinematic_state` or `cop` hands the robot to the joint hold (joint_hold.rs).

use crate::command_gate::CommandGate;
use crate::end_to_end::EndToEnd;
use crate::joint_hold::{hold_status, HoldGains, JointHold};
use crate::params::ControllerParams;
use balance_core::ito_law::{force_difference_from_cop, ItoInput, ItoLaw};
use balance_msgs::{CenterOfPressure, ControllerStatus, Header, JointState, KinematicState};
use dds_link::{qos::loop_qos, usage, Input, ParamServer, Poller, Publisher, RosNode};
use node_runtime::logging::Repeated;
use node_runtime::{NodeConfig, NodeStats, Shutdown};
use std::time::{Duration, Instant};

/// One plane: its joints (indices in kinematic_state), sign and law.
struct Plane {
    joints: Vec<String>,
    sign: f64,
    law: ItoLaw,
    started: bool,
}

impl Plane {
    /// (lean, rate) from `k`, or the joint that is missing.
    fn state(&self, k: &KinematicState) -> Result<(f64, f64), String> {
        let (mut q, mut v) = (0.0, 0.0);
        for j in &self.joints {
            let i = k.joint_names.iter().position(|n| n == j).ok_or_else(|| {
                format!(
                    "kinematic_state has no joint `{j}` (joints: {:?})",
                    k.joint_names
                )
            })?;
            match (k.joint_positions.get(i), k.joint_velocities.get(i)) {
                (Some(a), Some(b)) if a.is_finite() && b.is_finite() => {
                    q += a;
                    v += b;
                }
                _ => {
                    return Err(format!(
                        "kinematic_state joint `{j}`: expected a finite position and velocity"
                    ))
                }
            }
        }
        let n = self.joints.len() as f64;
        Ok((self.sign * q / n, self.sign * v / n))
    }
}

struct Biped {
    p: ControllerParams,
    planes: [Plane; 2],
    kin: Option<KinematicState>,
    /// When `kin` was sent (its DDS source timestamp), for the status's loop latency.
    kin_sent: Option<i64>,
    cop: Option<CenterOfPressure>,
    last_stamp: Option<u64>,
    cycles: u64,
    misses: u64,
    /// The joint hold's watchdog trips and recoveries, for the status.
    watchdog_counts: (u64, u64),
    last: Option<JointState>,
    cmd: CommandGate,
    status: Publisher<ControllerStatus>,
    /// The end-to-end figures of the status, from `loop_timing`.
    e2e: EndToEnd,
    bad: Repeated,
    /// The law's compute time per cycle, and the counters, for `--stats`.
    stats: NodeStats,
}

impl Biped {
    fn hold(&self, x: f64, xd: f64) -> f64 {
        -self.p.ankle_biped__hold_kp * x - self.p.ankle_biped__hold_kd * xd
    }

    /// The efforts for `k` and `c` (every joint of `k`), or why not.
    fn efforts(&mut self, k: &KinematicState, c: &CenterOfPressure) -> Result<Vec<f64>, String> {
        if !c.valid {
            return Err(format!("cop invalid: {}", c.reason));
        }
        let t = k.header.stamp.nanos() as f64 * 1e-9;
        let holding = t < self.p.ankle_biped__hold_time;
        let l = self.p.model__foot_half_length;
        let cops = [c.cop.x, c.cop.y];
        let mut tau = vec![0.0; k.joint_names.len()];
        let mut owned = vec![false; tau.len()];
        for (plane, cop) in [0usize, 1].into_iter().zip(cops) {
            let (x, xd) = self.planes[plane].state(k)?;
            let input = ItoInput {
                theta: x,
                theta_dot: xd,
                force_difference: force_difference_from_cop(cop, c.normal_force, l),
                cop,
            };
            let hold = self.hold(x, xd);
            let pl = &mut self.planes[plane];
            let torque = if holding {
                hold
            } else {
                if !pl.started {
                    pl.started = true;
                    pl.law.gains.theta_d = 0.0;
                    let at_zero = pl.law.torque(&ItoInput {
                        cop: 0.0,
                        force_difference: 0.0,
                        ..input
                    });
                    if pl.law.gains.kp > 0.0 {
                        pl.law.gains.theta_d = (hold - at_zero) / pl.law.gains.kp;
                    }
                    log::info!(
                        "plane {plane}: the law takes over at {t:.3} s with theta_d {:.4}",
                        pl.law.gains.theta_d
                    );
                }
                pl.law.step(&input, self.p.control_period)
            };
            let share = pl.sign * torque / pl.joints.len() as f64;
            for j in &pl.joints {
                if let Some(i) = k.joint_names.iter().position(|n| n == j) {
                    tau[i] = share;
                    owned[i] = true;
                }
            }
        }
        for (i, t) in tau.iter_mut().enumerate() {
            if !owned[i] {
                *t = self.hold(
                    k.joint_positions[i],
                    k.joint_velocities.get(i).copied().unwrap_or(0.0),
                );
            }
        }
        Ok(tau)
    }

    fn try_cycle(&mut self) -> anyhow::Result<()> {
        let (Some(k), Some(c)) = (&self.kin, &self.cop) else {
            return Ok(());
        };
        let stamp = k.header.stamp.nanos();
        if c.header.stamp.nanos() != stamp || self.last_stamp.is_some_and(|s| stamp <= s) {
            return Ok(());
        }
        let (k, c) = (k.clone(), c.clone());
        self.last_stamp = Some(stamp);
        let t0 = Instant::now();
        let header = Header {
            stamp: k.header.stamp.clone(),
            frame_id: String::new(),
        };
        let result = self.efforts(&k, &c);
        let compute = t0.elapsed();
        self.stats.record("compute", compute.as_nanos() as u64);
        let (effort, reason) = match result {
            Ok(e) => (e, String::new()),
            Err(why) => {
                if let Some(n) = self.bad.hit() {
                    log::error!("unusable input ({n} so far): {why}; holding the previous command");
                }
                self.misses += 1;
                (
                    self.last
                        .as_ref()
                        .map(|l| l.effort.clone())
                        .unwrap_or_else(|| vec![0.0; k.joint_names.len()]),
                    why,
                )
            }
        };
        let limit = self.p.torque_limit;
        let effort: Vec<f64> = effort.iter().map(|t| t.clamp(-limit, limit)).collect();
        let command = JointState {
            header: header.clone(),
            name: k.joint_names.clone(),
            position: vec![],
            velocity: vec![],
            effort: effort.clone(),
        };
        self.cmd.send(command.clone())?;
        let loop_latency = dds_link::seconds_since(self.kin_sent);
        self.last = Some(command);
        self.cycles += 1;
        let status = ControllerStatus {
            header,
            mode: self.p.mode.clone(),
            law: "ankle_biped".into(),
            feedback: self.p.feedback.clone(),
            watchdog_state: if reason.is_empty() {
                "ok".into()
            } else {
                "tripped".into()
            },
            watchdog_reason: reason,
            safe_mode: false,
            integrator_state: self.planes.iter().map(|p| p.law.tau_f).collect(),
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

impl Biped {
    /// Publishes the joint hold's command and a status that says so.
    fn publish_hold(&mut self, command: JointState, hold: &JointHold) -> anyhow::Result<()> {
        self.cycles += 1;
        let status = hold_status(
            &command,
            &self.p.mode,
            "ankle_biped",
            hold,
            self.planes.iter().map(|p| p.law.tau_f).collect(),
            self.cycles,
            self.misses,
        );
        self.cmd.send(command)?;
        self.e2e.publish(&self.status, self.cmd.stamped(status))?;
        Ok(())
    }
}

/// Runs the biped ankle law until shutdown.
pub fn run(
    cfg: NodeConfig<ControllerParams>,
    mut node: RosNode,
    shutdown: Shutdown,
) -> anyhow::Result<u8> {
    let p = cfg.params.clone();
    if p.ankle_biped__pitch_joints.is_empty() || p.ankle_biped__roll_joints.is_empty() {
        return Err(usage("ankle_biped.pitch_joints and ankle_biped.roll_joints: expected the joints of each plane"));
    }
    let plane = |joints: &[String], sign: f64| Plane {
        joints: joints.to_vec(),
        sign,
        law: ItoLaw::new(p.gains()),
        started: false,
    };
    let planes = [
        plane(&p.ankle_biped__pitch_joints, p.ankle_biped__pitch_sign),
        plane(&p.ankle_biped__roll_joints, p.ankle_biped__roll_sign),
    ];
    log::info!(
        "biped ankle law (Ito 2017 Sec. 2.4): sagittal {:?}, frontal {:?}, K_d {} K_p {} K_f {} ({}), gravity compensation {}, hold until {} s",
        p.ankle_biped__pitch_joints, p.ankle_biped__roll_joints, p.kd, p.kp, p.kf, p.feedback, p.gravity_compensation, p.ankle_biped__hold_time
    );
    let lq = loop_qos(&p.loop_qos);
    let mut kin = Input::new(
        node.subscription::<KinematicState>("kinematic_state", lq.clone())?,
        "kinematic_state",
    );
    let mut cop = Input::new(
        node.subscription::<CenterOfPressure>("cop", lq.clone())?,
        "cop",
    );
    let mut b = Biped {
        cmd: CommandGate::new(&mut node, loop_qos(&p.loop_qos), p.exclusive)?,
        status: node.publisher::<ControllerStatus>("controller/status", loop_qos(&p.loop_qos))?,
        e2e: EndToEnd::new(&mut node)?,
        planes,
        kin: None,
        kin_sent: None,
        stats: NodeStats::new(&["compute"], &JointHold::COUNTERS),
        cop: None,
        last_stamp: None,
        cycles: 0,
        misses: 0,
        watchdog_counts: (0, 0),
        last: None,
        bad: Repeated::default(),
        p,
    };
    let mut hold = JointHold::new(
        &mut node,
        &["kinematic_state", "cop"],
        b.p.watchdog__deadline,
        b.p.watchdog__recover_time,
        b.p.mode == "realtime",
        loop_qos(&b.p.loop_qos),
        HoldGains::from_params(&b.p).map_err(usage)?,
    )?;
    let mut poller = Poller::new()?;
    poller.register(&mut kin.sub, 0)?;
    poller.register(&mut cop.sub, 1)?;
    hold.register(&mut poller, 2)?;
    let mut clock = dds_link::NodeClock::new(&mut node, cfg.use_sim_time)?;
    clock.register(&mut poller, 3)?;
    let mut params = ParamServer::new(&mut node, cfg.param_set.clone())?;
    while !shutdown.requested() {
        poller.wait(Duration::from_millis(1))?;
        clock.drain();
        b.cmd.poll()?;
        params.poll_due();
        loop {
            let mut any = false;
            if let Some(t) = cop.take() {
                any = true;
                // A stale notice for a step already measured is not an input.
                if t.msg.replaces(b.cop.as_ref()) {
                    hold.feed(1);
                    b.cop = Some(t.msg);
                    if !hold.active() {
                        b.try_cycle()?;
                    }
                }
            }
            if let Some(t) = kin.take() {
                hold.feed(0);
                let stamp = t.msg.header.stamp.nanos();
                if b.last_stamp == Some(stamp) {
                    // A re-sent sample (the simulator's step-0 handshake): answer again.
                    if let Some(last) = &b.last {
                        b.cmd.send(last.clone())?;
                    }
                }
                b.kin = Some(t.msg);
                b.kin_sent = t.sent_ns;
                any = true;
                if !hold.active() {
                    b.try_cycle()?;
                }
            }
            if !any {
                break;
            }
        }
        if let Some(command) = hold.poll(b.last.as_ref()) {
            b.misses += 1;
            b.publish_hold(command, &hold)?;
        }
        b.watchdog_counts = hold.counts();
    }
    clock.log_exit();
    let mut stats = std::mem::replace(&mut b.stats, NodeStats::new(&[], &[]));
    hold.report(&mut stats, b.cycles, b.misses);
    b.cmd.report(&mut stats);
    stats.add("decode_errors", kin.decode_errors() + cop.decode_errors());
    stats.add("refused", kin.refused() + cop.refused());
    stats.finish_with_input(
        "balance_controller",
        &kin.latency,
        "kin_latency",
        cfg.common.stats.as_deref(),
    );
    drop((kin, cop, b, hold, clock, params));
    drop(node);
    Ok(0)
}
