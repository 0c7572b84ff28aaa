//! `law: ankle_grf`: Ito 2017's ankle law on the planar model (Sec. 2), the library's
//! `PlanarIto` wired to topics: match the inputs (`kinematic_state` and `cop`, or the
//! sensors directly), run the law or its safe hold, publish the command and the status.
// Outside data (samples, parameters) is never indexed unchecked here (#20).
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

use crate::command_gate::CommandGate;
use crate::end_to_end::EndToEnd;
use crate::params::ControllerParams;
use crate::sensors;
use crate::trip_log::TripLog;
use balance_core::controller::{
    Controller as _, CopReading, PlanarInput, PlanarIto, SafeHoldGains, Status,
};
use balance_core::ito_law::ItoLaw;
use balance_core::stability::analyse;
use balance_core::watchdog::{Transition, Watchdog, WatchdogState};
use balance_msgs::{
    CenterOfPressure, ControllerStatus, Header, JointState, KinematicState, LoadCellArray,
};
use dds_link::{qos::loop_qos, usage, wall_ns, Input, NodeTask, Poller, Publisher, RosNode};
use node_runtime::logging::Repeated;
use node_runtime::Mode;
use node_runtime::{NodeConfig, NodeParameters, NodeStats, ParamSet, Shutdown};
use std::time::{Duration, Instant};

const KIN: usize = 0;
const COP: usize = 1;

/// The newest kinematic sample: stamp, angle, rate, when it arrived and when its
/// publisher sent it (wall ns).
#[derive(Debug, Clone, Copy)]
struct Kin {
    stamp: u64,
    theta: f64,
    theta_dot: f64,
    at: Instant,
    sent_ns: Option<i64>,
}

#[derive(Debug, Clone)]
struct Cop {
    stamp: u64,
    valid: bool,
    reason: String,
    x: f64,
    normal_force: f64,
}

struct Controller {
    p: ControllerParams,
    /// The law with its safe hold: the same `update` as the library loop's.
    ctl: PlanarIto,
    watchdog: Watchdog,
    epoch: Instant,
    kin: Option<Kin>,
    cop: Option<Cop>,
    /// Lockstep: the kinematic samples not yet answered, oldest first, and the CoPs by
    /// stamp. A controller the simulator does not wait for (a standby beside the
    /// commander) falls behind under load, and its two inputs then arrive in batches
    /// that need not interleave; keeping only the newest of each made it skip steps
    /// (its integrator then differed from the commander's, and a handover was not
    /// bumpless). Each bounded by [`dds_link::qos::LOOP_DEPTH`].
    pending: std::collections::VecDeque<Kin>,
    cops: std::collections::BTreeMap<u64, Cop>,
    last_stamp: Option<u64>,
    cycles: u64,
    misses: u64,
    cmd: CommandGate,
    status: Publisher<ControllerStatus>,
    /// The end-to-end figures of the status, from `loop_timing`.
    e2e: EndToEnd,
    lockstep: bool,
    stats: NodeStats,
    bad: Repeated,
    /// Lockstep kinematic samples dropped from a full `pending`.
    behind: Repeated,
    /// The newest kinematic sample repeats the last answered stamp: answer it again.
    answer_again: bool,
    /// The realtime watchdog's trips and recoveries in the log.
    trip_log: TripLog,
    /// Said that the loop waits for its first CoP (once).
    first_cop_waited: bool,
}

impl Controller {
    /// Takes parameters set at run time (`names` changed in `set`) into use from the next
    /// cycle. A new K_f keeps K_f tau_f, so the torque does not jump (`ItoLaw::set_kf`).
    fn apply_params(&mut self, set: &ParamSet, names: &[String]) {
        match ControllerParams::from_set(set) {
            Ok(p) => {
                // set_kf rescales tau_f; the other gains replace the old ones as they are.
                self.ctl.law.set_kf(p.kf);
                self.ctl.law.gains = p.gains();
                self.ctl.foot_half_length = p.model.foot_half_length;
                self.ctl.safe_gains = safe_gains(&p);
                self.watchdog.deadline_ns = (p.watchdog.deadline * 1e9) as u64;
                self.watchdog.recover_ns = (p.watchdog.recover_time * 1e9) as u64;
                self.p = p;
                log::info!("parameters changed at run time: {}", names.join(", "));
                log_stability(&self.p);
            }
            Err(e) => log::error!("parameters set at run time cannot be used: {e}"),
        }
    }

    fn now_ns(&self) -> u64 {
        self.epoch.elapsed().as_nanos() as u64
    }

    /// A kinematic input: the estimator's `kinematic_state` or, with `inputs: sensors`,
    /// `joint_states`.
    fn set_kin(&mut self, stamp: u64, value: Result<(f64, f64), String>, sent_ns: Option<i64>) {
        match value {
            Ok((theta, theta_dot)) => {
                // The same stamp again is a re-sent sample: the simulator re-publishes
                // step 0 until it has an answer, and the first answer may have gone to a
                // reader that had not matched us yet. Answer it again, unchanged.
                if self.last_stamp == Some(stamp) {
                    self.answer_again = true;
                }
                let kin = Kin {
                    stamp,
                    theta,
                    theta_dot,
                    at: Instant::now(),
                    sent_ns,
                };
                if self.lockstep {
                    let newer = self
                        .pending
                        .back()
                        .map_or(self.last_stamp, |k| Some(k.stamp));
                    if newer.is_none_or(|s| stamp > s) || self.last_stamp == Some(stamp) {
                        if self.pending.len() == dds_link::qos::LOOP_DEPTH {
                            if let Some(n) = self.behind.hit() {
                                log::error!(
                                    "{n} kinematic samples dropped: more than {} steps behind",
                                    dds_link::qos::LOOP_DEPTH
                                );
                            }
                            self.pending.pop_front();
                        }
                        self.pending.push_back(kin);
                    }
                } else {
                    self.kin = Some(kin);
                }
                let now = self.now_ns();
                self.watchdog.feed(KIN, now);
            }
            Err(why) => {
                if let Some(n) = self.bad.hit() {
                    log::error!("rejected kinematic input ({n} so far): {why}");
                }
            }
        }
    }

    fn on_kin(&mut self, msg: &KinematicState, sent_ns: Option<i64>) {
        let name = &self.p.joint_name;
        let value = match msg.joint_names.iter().position(|n| n == name) {
            None => Err(format!(
                "kinematic_state has no joint `{name}` (joints: {:?})",
                msg.joint_names
            )),
            Some(i) => match (msg.joint_positions.get(i), msg.joint_velocities.get(i)) {
                (Some(q), Some(v)) if q.is_finite() && v.is_finite() => Ok((*q, *v)),
                (q, v) => Err(format!("kinematic_state joint `{name}`: position {q:?}, velocity {v:?}: expected finite numbers")),
            },
        };
        self.set_kin(msg.header.stamp.nanos(), value, sent_ns);
    }

    /// A CoP input: `(cop, normal force)` or why it is invalid.
    fn set_cop(&mut self, stamp: u64, value: Result<(f64, f64), String>) {
        let held = if self.lockstep {
            if self.last_stamp.is_some_and(|s| stamp <= s) {
                return; // a step already answered
            }
            self.cops.get(&stamp).map(|c| (c.stamp, c.valid))
        } else {
            self.cop.as_ref().map(|c| (c.stamp, c.valid))
        };
        if !balance_msgs::cop_replaces(stamp, value.is_ok(), held) {
            return; // a stale notice for a step already measured: not an input
        }
        let cop = match value {
            Ok((x, normal_force)) => Cop {
                stamp,
                valid: true,
                reason: String::new(),
                x,
                normal_force,
            },
            Err(reason) => Cop {
                stamp,
                valid: false,
                reason,
                x: f64::NAN,
                normal_force: f64::NAN,
            },
        };
        if self.lockstep {
            if self.cops.len() == dds_link::qos::LOOP_DEPTH {
                self.cops.pop_first();
            }
            self.cops.insert(stamp, cop);
        } else {
            self.cop = Some(cop);
        }
        let now = self.now_ns();
        self.watchdog.feed(COP, now);
    }

    fn on_cop(&mut self, msg: &CenterOfPressure) {
        let finite = msg.cop.x.is_finite() && msg.normal_force.is_finite();
        let value = match (msg.valid, finite) {
            (true, true) => Ok((msg.cop.x, msg.normal_force)),
            (true, false) => Err("cop marked valid but not finite".to_string()),
            (false, _) => Err(msg.reason.clone()),
        };
        self.set_cop(msg.header.stamp.nanos(), value);
    }

    /// Runs the cycles the inputs allow: in lockstep every pending step in order, each
    /// with the CoP of its own stamp; in realtime one, on the newest samples.
    fn try_cycle(&mut self) -> anyhow::Result<()> {
        if !self.lockstep {
            return self.cycle();
        }
        while let Some(kin) = self.pending.front().copied() {
            if self.last_stamp.is_some_and(|s| kin.stamp < s) {
                self.pending.pop_front(); // answered meanwhile
                continue;
            }
            self.kin = Some(kin);
            if let Some(c) = self.cops.get(&kin.stamp) {
                self.cop = Some(c.clone());
            }
            self.cycle()?;
            if self.last_stamp != Some(kin.stamp) {
                return Ok(()); // its CoP may still come
            }
            self.pending.pop_front();
            // CoPs of answered steps are no input any more.
            while self
                .cops
                .first_key_value()
                .is_some_and(|(s, _)| *s <= kin.stamp)
            {
                self.cops.pop_first();
            }
        }
        Ok(())
    }

    /// Says once that the loop waits for its first CoP (`kin` came `waited` ago), when it
    /// has waited 0.1 s: the first kinematic sample coming a little before the first CoP
    /// is the usual order, not worth a warning.
    fn say_waiting_for_cop(&mut self, kin: &Kin, waited: Duration) {
        if waited >= Duration::from_millis(100)
            && !std::mem::replace(&mut self.first_cop_waited, true)
        {
            log::warn!(
                "waiting for the first cop: kinematic_state stamped {:.3} s came {:.3} s ago, no cop yet; no command until one comes",
                kin.stamp as f64 * 1e-9,
                waited.as_secs_f64()
            );
        }
    }

    /// Runs a cycle on `kin` and `cop` if they allow one.
    fn cycle(&mut self) -> anyhow::Result<()> {
        let Some(kin) = self.kin else { return Ok(()) };
        if std::mem::take(&mut self.answer_again) && self.last_stamp == Some(kin.stamp) {
            return self.publish_command(kin.stamp, self.ctl.last_command());
        }
        if self.last_stamp.is_some_and(|s| kin.stamp <= s) {
            return Ok(());
        }
        let mut change = Transition::None;
        if !self.lockstep {
            let now = self.now_ns();
            change = self.watchdog.check(now);
            self.trip_log.note(change, &self.watchdog, || {
                "holding posture with damping".into()
            });
        }
        let waited = kin.at.elapsed();
        // The CoP to run the law with, or why the safe hold runs instead.
        let verdict: Result<(f64, f64), String> = if self.lockstep {
            let deadline = self.p.watchdog.lockstep_deadline;
            match &self.cop {
                Some(c) if c.stamp == kin.stamp && c.valid => Ok((c.x, c.normal_force)),
                Some(c) if c.stamp == kin.stamp => Err(format!("cop invalid: {}", c.reason)),
                // No CoP has come at all: the graph is still starting (a CoP estimator
                // started later, or not matched yet). The deadline is for an input that
                // stopped; a hold now would only start the run on it, while the
                // simulator re-sends step 0 until it is answered.
                None if self.cops.is_empty() => {
                    self.say_waiting_for_cop(&kin, waited);
                    return Ok(());
                }
                _ if waited.as_secs_f64() < deadline => return Ok(()), // the matching cop may still come
                _ => Err(format!(
                    "no cop for stamp {:.3} s within {deadline} s",
                    kin.stamp as f64 * 1e-9
                )),
            }
        } else {
            match (self.watchdog.state(), &self.cop) {
                (WatchdogState::Tripped(r), _) => Err(r.clone()),
                // Not started: the watchdog does not trip before every input has come.
                (WatchdogState::Ok, None) => {
                    self.say_waiting_for_cop(&kin, kin.at.elapsed());
                    return Ok(());
                }
                (WatchdogState::Ok, Some(c)) if !c.valid => {
                    Err(format!("cop invalid: {}", c.reason))
                }
                (WatchdogState::Ok, Some(c)) => Ok((c.x, c.normal_force)),
            }
        };
        let input = PlanarInput {
            theta: kin.theta,
            theta_dot: kin.theta_dot,
            cop: verdict.map(|(x, normal_force)| CopReading { x, normal_force }),
        };
        let t0 = Instant::now();
        let mut tau = self.ctl.last_command();
        let status = self.ctl.update(
            kin.stamp as f64 * 1e-9,
            self.p.control_period,
            &input,
            &mut tau,
        );
        let compute = t0.elapsed();
        // Why the safe hold made this command, for the status; None: the law made it.
        let hold_reason = match status {
            Ok(Status::Law { resumed }) => {
                // A watchdog recovery is logged by the trip log.
                if resumed && !matches!(change, Transition::Recovered { .. }) {
                    log::info!("inputs back: leaving safe mode, resuming the law");
                }
                None
            }
            Ok(Status::SafeHold { reason, entered }) => {
                // A realtime trip is logged by the trip log; an invalid cop or a lockstep
                // input that did not come here.
                if entered && !matches!(self.watchdog.state(), WatchdogState::Tripped(_)) {
                    log::warn!("watchdog: {reason}; holding posture with damping");
                }
                self.misses += 1;
                Some(reason)
            }
            // set_kin takes only finite angles and rates, so this is not expected; the
            // step goes unanswered rather than answered by a made-up torque.
            Err(e) => {
                if let Some(n) = self.bad.hit() {
                    log::error!("rejected kinematic input ({n} so far): {e}");
                }
                return Ok(());
            }
        };
        self.stats.record("compute", compute.as_nanos() as u64);
        self.last_stamp = Some(kin.stamp);
        self.cycles += 1;
        let stamp = balance_msgs::Time::from_nanos(kin.stamp);
        let published = self.publish_command(kin.stamp, tau);
        // The input sample's send time (the sensor's, with inputs: sensors) to the command
        // leaving: everything but the last hop into the simulator.
        let sensor_to_command = match kin.sent_ns {
            Some(sent) => {
                let ns = (wall_ns() - sent).max(0) as u64;
                self.stats.record("input_to_command", ns);
                ns as f64 * 1e-9
            }
            None => f64::NAN,
        };
        published?;
        let status = ControllerStatus {
            header: Header {
                stamp,
                frame_id: String::new(),
            },
            mode: self.p.mode.to_string(),
            law: self.p.law.to_string(),
            feedback: self.p.feedback.to_string(),
            watchdog_state: if hold_reason.is_some() {
                "tripped".into()
            } else {
                "ok".into()
            },
            watchdog_reason: hold_reason.unwrap_or_default(),
            safe_mode: self.ctl.in_safe_hold(),
            integrator_state: vec![self.ctl.law.tau_f],
            effort: vec![tau],
            loop_latency: sensor_to_command,
            compute_time: compute.as_secs_f64(),
            cycles: self.cycles,
            deadline_misses: self.misses,
            watchdog_trips: self.watchdog.trips,
            watchdog_recoveries: self.watchdog.recoveries,
            ..Default::default()
        };
        self.e2e.publish(&self.status, self.cmd.stamped(status))?;
        Ok(())
    }
}

impl Controller {
    /// Publishes the torque `tau` for the step stamped `stamp` on `joint_commands`.
    fn publish_command(&mut self, stamp: u64, tau: f64) -> anyhow::Result<()> {
        self.cmd.send(JointState {
            header: Header {
                stamp: balance_msgs::Time::from_nanos(stamp),
                frame_id: String::new(),
            },
            name: vec![self.p.joint_name.clone()],
            position: vec![],
            velocity: vec![],
            effort: vec![tau],
        })
    }
}

/// The controller's two input subscriptions.
enum Inputs {
    Estimators {
        kin: Input<KinematicState>,
        cop: Input<CenterOfPressure>,
    },
    Sensors {
        joints: Input<JointState>,
        cells: Input<LoadCellArray>,
    },
}

/// The safe hold's gains from the parameters (`safe.kp`, `safe.kd`).
fn safe_gains(p: &ControllerParams) -> SafeHoldGains {
    SafeHoldGains {
        kp: p.safe.kp,
        kd: p.safe.kd,
    }
}

fn log_stability(p: &ControllerParams) {
    let r = analyse(&p.stability_input());
    log::info!(
        "stability (slope {} rad, rho {}): stationary theta_f {:.4} rad; coefficients p3..p0 {:?}; Routh-Hurwitz {}; critical K_f {:?}; gain margin {:?}; max Re(eig) {:.4}",
        p.analysis_slope,
        if p.gravity_compensation { 1 } else { 0 },
        r.theta_f,
        r.coefficients,
        if r.routh_hurwitz_stable { "stable" } else { "UNSTABLE" },
        r.critical_kf,
        r.gain_margin,
        r.max_real_part()
    );
    if !r.routh_hurwitz_stable {
        log::warn!(
            "the configured gains do not stabilise the linearised stationary posture (eq. 25)"
        );
    }
}

/// The law between the driver's wake-ups: the inputs, paired, and the cycle.
struct PlanarTask {
    c: Controller,
    inputs: Inputs,
    /// The heel and toe cells, with `inputs: sensors`.
    heel: String,
    toe: String,
}

impl NodeTask for PlanarTask {
    fn register(&mut self, poller: &mut Poller) -> std::io::Result<()> {
        match &mut self.inputs {
            Inputs::Sensors { joints, cells } => {
                poller.register(&mut joints.sub, 0)?;
                poller.register(&mut cells.sub, 1)
            }
            Inputs::Estimators { kin, cop } => {
                poller.register(&mut kin.sub, 0)?;
                poller.register(&mut cop.sub, 1)
            }
        }
    }

    fn parameters(&mut self, set: &ParamSet, changed: &[String]) {
        self.c.apply_params(set, changed);
    }

    fn wake(&mut self) -> anyhow::Result<()> {
        // One CoP and one kinematic sample at a time, so a backlog keeps them paired.
        loop {
            let mut any = false;
            match &mut self.inputs {
                Inputs::Sensors { joints, cells } => {
                    if let Some(t) = cells.take() {
                        let l = self.c.p.model.foot_half_length;
                        let v = sensors::cop(
                            &t.msg,
                            &self.heel,
                            &self.toe,
                            l,
                            self.c.p.contact_threshold,
                        );
                        self.c.set_cop(t.msg.header.stamp.nanos(), v);
                        any = true;
                        self.c.try_cycle()?;
                    }
                    if let Some(t) = joints.take() {
                        let v = sensors::joint(&t.msg, &self.c.p.joint_name);
                        self.c.set_kin(t.msg.header.stamp.nanos(), v, t.sent_ns);
                        any = true;
                        self.c.try_cycle()?;
                    }
                }
                Inputs::Estimators { kin, cop } => {
                    if let Some(t) = cop.take() {
                        self.c.on_cop(&t.msg);
                        any = true;
                        self.c.try_cycle()?;
                    }
                    if let Some(t) = kin.take() {
                        self.c.on_kin(&t.msg, t.sent_ns);
                        any = true;
                        self.c.try_cycle()?;
                    }
                }
            }
            if !any {
                break;
            }
        }
        self.c.try_cycle()?;
        self.c.cmd.poll()?;
        Ok(())
    }
}

/// Runs the planar ankle law until shutdown.
pub fn run(
    cfg: NodeConfig<ControllerParams>,
    mut node: RosNode,
    shutdown: Shutdown,
) -> anyhow::Result<u8> {
    let p = cfg.params.clone();
    if p.joint_name.is_empty() {
        return Err(usage(
            "joint_name is empty: expected the controlled joint's name",
        ));
    }
    log_stability(&p);
    let lq = loop_qos(p.loop_qos);
    let sensors_in = p.inputs == crate::params::Inputs::Sensors;
    if sensors_in && p.cell_names.len() != 2 {
        return Err(usage(format!(
            "cell_names has {} entries: inputs = sensors needs the heel and the toe cell",
            p.cell_names.len()
        )));
    }
    let inputs = if sensors_in {
        Inputs::Sensors {
            joints: Input::new(
                node.subscription::<JointState>("joint_states", lq.clone())?,
                "joint_states",
            ),
            cells: Input::new(
                node.subscription::<LoadCellArray>("load_cells", lq.clone())?,
                "load_cells",
            ),
        }
    } else {
        Inputs::Estimators {
            kin: Input::new(
                node.subscription::<KinematicState>("kinematic_state", lq.clone())?,
                "kinematic_state",
            ),
            cop: Input::new(
                node.subscription::<CenterOfPressure>("cop", lq.clone())?,
                "cop",
            ),
        }
    };
    let cmd = CommandGate::new(&mut node, loop_qos(p.loop_qos), p.exclusive)?;
    let status = node.publisher::<ControllerStatus>("controller/status", loop_qos(p.loop_qos))?;
    let deadline_ns = (p.watchdog.deadline * 1e9) as u64;
    let c = Controller {
        ctl: PlanarIto::new(
            ItoLaw::new(p.gains()),
            p.model.foot_half_length,
            safe_gains(&p),
        ),
        watchdog: Watchdog::new(
            deadline_ns,
            (p.watchdog.recover_time * 1e9) as u64,
            if sensors_in {
                &["joint_states", "load_cells"]
            } else {
                &["kinematic_state", "cop"]
            },
        ),
        epoch: Instant::now(),
        kin: None,
        cop: None,
        pending: Default::default(),
        cops: Default::default(),
        last_stamp: None,
        cycles: 0,
        misses: 0,
        cmd,
        status,
        e2e: EndToEnd::new(&mut node)?,
        lockstep: p.mode == Mode::Lockstep,
        stats: NodeStats::new(
            &["compute", "input_to_command", "kin_latency", "cop_latency"],
            &[
                "cycles",
                "safe_cycles",
                "watchdog_trips",
                "watchdog_recoveries",
                "decode_errors",
                "refused",
                "commands_withheld",
                "other_writers_seen",
            ],
        ),
        bad: Repeated::default(),
        behind: Repeated::default(),
        answer_again: false,
        trip_log: TripLog::default(),
        first_cop_waited: false,
        p,
    };
    let (heel, toe) = (
        c.p.cell_names.first().cloned().unwrap_or_default(),
        c.p.cell_names.get(1).cloned().unwrap_or_default(),
    );
    let mut task = PlanarTask {
        c,
        inputs,
        heel,
        toe,
    };
    let spun = dds_link::spin(
        &mut node,
        &cfg,
        &shutdown,
        Duration::from_millis(1),
        &mut task,
    )?;
    let PlanarTask { mut c, inputs, .. } = task;
    log::info!(
        "stopping after {} cycles, {} in safe mode, {} watchdog trips, {} recoveries",
        c.cycles,
        c.misses,
        c.watchdog.trips,
        c.watchdog.recoveries
    );
    c.stats.add("cycles", c.cycles);
    c.stats.add("safe_cycles", c.misses);
    c.stats.add("watchdog_trips", c.watchdog.trips);
    c.stats.add("watchdog_recoveries", c.watchdog.recoveries);
    let (kin_in, cop_in, decode_errors, refused) = match &inputs {
        Inputs::Sensors { joints, cells } => (
            &joints.latency,
            &cells.latency,
            joints.decode_errors() + cells.decode_errors(),
            joints.refused() + cells.refused(),
        ),
        Inputs::Estimators { kin, cop } => (
            &kin.latency,
            &cop.latency,
            kin.decode_errors() + cop.decode_errors(),
            kin.refused() + cop.refused(),
        ),
    };
    c.stats.add("refused", refused);
    if let Some(h) = c.stats.hist("kin_latency") {
        h.merge(kin_in);
    }
    if let Some(h) = c.stats.hist("cop_latency") {
        h.merge(cop_in);
    }
    c.stats.add("decode_errors", decode_errors);
    c.stats.include(&[], &spun.allocations.counters());
    c.cmd.report(&mut c.stats);
    c.stats
        .finish("balance_controller", cfg.common.stats.as_deref());
    log::info!("{} parameter requests answered", spun.parameter_requests);
    drop((c, inputs));
    drop(node);
    Ok(0)
}
