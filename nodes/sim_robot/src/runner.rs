//! The simulation loop in its two modes, for any simulated robot (a [`Plant`]): the
//! step-0 handshake, lockstep (step k+1 only after the command stamped t_k), realtime (a
//! 1 kHz tick on the wall clock, holding the newest command), the end-to-end loop latency
//! and deadline misses (reported on `loop_timing`), and the parameter services.
// Outside data (samples, parameters) is never indexed unchecked here (#20).
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

use crate::commander::Arbitration;
use crate::params::SimParams;
use balance_msgs::{Header, JointState, LoopTiming, Time};
use dds_link::{wall_ns, Input, Poller, RosNode};
use node_runtime::alloc_count::{PerPass, WARM_UP_PASSES};
use node_runtime::histogram::Histogram;
use node_runtime::logging::Repeated;
use node_runtime::tick::{tight_timer_slack, Overrun, Schedule};
use node_runtime::Mode;
use node_runtime::{NodeStats, Shutdown};
use std::time::{Duration, Instant};

/// How many recent steps' publish times are kept (a command older than that is not
/// timed: it is over a second late at 1 kHz).
const RING: usize = 1024;

/// A simulated robot as the loop drives it: its state at the current step, the
/// messages it publishes for it, and one step forward under a command.
pub trait Plant {
    /// A usable joint command (the planar model: one effort; a URDF robot: one per joint).
    type Command;
    /// The command in a `joint_commands` sample, or why it cannot be used.
    fn command(&self, msg: &JointState) -> Result<Self::Command, String>;
    /// The current step's stamp [ns].
    fn stamp_ns(&self) -> u64;
    /// Publishes the current step: the loop's sensors first, then ground truth (with the
    /// realtime loop's newest latency [s] and misses so far) and /clock.
    fn publish(&mut self, loop_latency: f64, deadline_misses: u64) -> anyhow::Result<()>;
    /// Advances one step to `stamp_ns` with `cmd` held.
    fn step(&mut self, cmd: &Self::Command, stamp_ns: u64) -> anyhow::Result<()>;
    fn fallen(&self) -> bool;
    /// Logs the current step (CSV); `latency_us` is NaN in lockstep; `timed_out`: the
    /// step was taken under [`Plant::timeout_command`].
    fn log(&mut self, latency_us: f64, timed_out: bool) -> anyhow::Result<()>;
    /// What the robot side applies when the command has timed out: zero torque plus
    /// joint damping `damping` on the current joint velocities.
    fn timeout_command(&self, damping: f64) -> Self::Command;
    fn finish(&mut self) -> anyhow::Result<()>;
    /// Waits (boundedly) until the reliable subscribers of the sensor topics have
    /// acknowledged what was published (`what`: step 0, to know they have matched us and
    /// miss no step; the last step, so that a recorder behind us is repaired before the
    /// writers go).
    fn await_acknowledgments(&self, what: &str, until: Instant);
}

/// How long the handshake waits for the sensor topics' subscribers to acknowledge step 0.
const ACK_WAIT: Duration = Duration::from_secs(2);

/// How long the end of a run waits for them to acknowledge the last step: a recorder that
/// fell behind (stalled, or starved of CPU beside other work) is repaired only while the
/// writers exist. 2 s was too short once in CI (a recorder stopped 59 times for 50 ms, on
/// a loaded machine, lost its last 470 steps); the wait ends as soon as all have
/// acknowledged, and a reader that never will (its process killed) costs this long.
const END_ACK_WAIT: Duration = Duration::from_secs(10);

/// Waits (until `until`) until the reliable subscribers of `topic` have
/// acknowledged what `writer` published, and warns when they have not: the controller's
/// answer proves only the loop's path; a recorder the writers discovered may not have
/// matched them yet (discovery is asymmetric) and would miss the first steps. A reader
/// acknowledges only a writer it has matched; best-effort writers answer at once.
pub fn await_acknowledgment<M: serde::Serialize>(
    topic: &str,
    writer: &dds_link::Publisher<M>,
    what: &str,
    until: Instant,
) {
    let started = Instant::now();
    match writer.wait_for_acknowledgments(until.saturating_duration_since(started)) {
        // A slow acknowledgment is worth knowing (how far behind a recorder was).
        Ok(true) if started.elapsed() > Duration::from_millis(500) => log::info!(
            "the subscribers of {topic} acknowledged {what} after {:.2} s",
            started.elapsed().as_secs_f64()
        ),
        Ok(true) => {}
        Ok(false) => log::warn!(
            "a subscriber of {topic} has not acknowledged {what} within {:.1} s: it may miss steps",
            started.elapsed().as_secs_f64()
        ),
        Err(e) => log::warn!("{topic}: {e}"),
    }
}

/// How a run ended.
pub enum Outcome {
    Completed,
    Fell(f64),
    Interrupted,
}

/// How a wait for a command ended.
enum Wait<C> {
    Got(C),
    TimedOut,
    Interrupted,
}

/// The loop around one plant.
pub struct Runner<P: Plant> {
    pub plant: P,
    p: SimParams,
    cmd: Input<JointState>,
    poller: Poller,
    /// Wall time [ns] each recent step's sensors were published, by step % RING.
    sent_ns: Vec<i64>,
    /// End-to-end latency of the newest command [s] and deadline misses (realtime).
    last_latency: f64,
    misses: u64,
    /// Of `misses`, those in a window the simulator's own late tick cut below 90 % of a
    /// step (the previous tick later than this one by more than a tenth of a step).
    short_window_misses: u64,
    /// The `loop_timing` reports: every `timing_every` steps (0: none), with the largest
    /// latency since the previous one (NaN: no command in between).
    timing: dds_link::Publisher<LoopTiming>,
    timing_every: u64,
    timing_max: f64,
    timing_sent: Option<u64>,
    pub stats: NodeStats,
    /// Allocations on the simulator's thread per step (from one publish to the next: the
    /// command taken, the substeps, the trajectory row, the sensors published), after the
    /// driver's warm-up (`node_runtime::alloc_count`).
    allocations: PerPass,
    /// When step 0's command arrived (the run proper starts).
    pub run_started: Option<Instant>,
    dt_ns: u64,
    shutdown: Shutdown,
    rejected: Repeated,
    /// The parameter services (every sim parameter but `commander` is fixed once it runs:
    /// sets are refused as read-only), looked at whenever commands are.
    params: dds_link::ParamServer,
    /// Which writer of `joint_commands` is obeyed.
    arbitration: Arbitration,
}

impl<P: Plant> Runner<P> {
    pub fn new(
        plant: P,
        p: SimParams,
        mut cmd: Input<JointState>,
        timing: dds_link::Publisher<LoopTiming>,
        params: dds_link::ParamServer,
        arbitration: Arbitration,
        shutdown: Shutdown,
    ) -> anyhow::Result<Self> {
        let mut poller = Poller::new()?;
        poller.register(&mut cmd.sub, 0)?;
        Ok(Self {
            plant,
            dt_ns: (p.dt * 1e9).round() as u64,
            timing_every: (p.loop_timing_period / p.dt).round() as u64,
            p,
            cmd,
            poller,
            sent_ns: vec![0; RING],
            last_latency: f64::NAN,
            misses: 0,
            short_window_misses: 0,
            timing,
            timing_max: f64::NAN,
            timing_sent: None,
            stats: NodeStats::new(
                &[
                    "loop_latency",
                    "command_hop",
                    "tick_lateness",
                    "step",
                    "publish",
                ],
                &[
                    "steps",
                    "deadline_misses",
                    "deadline_misses_short_window",
                    "rephased_ticks",
                    "sim_lag_us",
                    "run_wall_us",
                    "commands_rejected",
                    "commands_refused",
                    "commands_undecodable",
                    "command_timeouts",
                    "commands_from_other_writers",
                    "commands_unidentified",
                    "other_writers",
                    "handovers",
                    "handover_step",
                ],
            ),
            run_started: None,
            allocations: PerPass::after_warm_up(WARM_UP_PASSES),
            shutdown,
            rejected: Repeated::default(),
            params,
            arbitration,
        })
    }

    /// Runs `steps` steps in the configured mode.
    pub fn run(&mut self, steps: u64) -> anyhow::Result<Outcome> {
        // Controllers learn whom the robot obeys before they answer step 0.
        self.arbitration.announce(self.plant.stamp_ns())?;
        let outcome = if self.p.mode == Mode::Realtime {
            self.realtime(steps)?
        } else {
            self.lockstep(steps)?
        };
        if let Some(t) = self.run_started {
            self.stats
                .add("run_wall_us", t.elapsed().as_micros() as u64);
            if self.p.mode == Mode::Lockstep {
                self.stats.add("steps", steps);
            }
        }
        if self.timing_every > 0 {
            self.publish_timing(self.plant.stamp_ns() / self.dt_ns)?; // the final tallies
        }
        self.stats.add("commands_rejected", self.rejected.count());
        self.stats.add("commands_refused", self.cmd.refused());
        self.stats
            .add("commands_undecodable", self.cmd.decode_errors());
        self.arbitration.report(&mut self.stats, self.dt_ns);
        self.allocations.log("the simulator's thread per step");
        self.stats.include(&[], &self.allocations.counters());
        self.plant.finish()?;
        // The last samples reach every reliable subscriber before the writers go: a
        // recorder that fell behind is repaired from the writers' history meanwhile.
        let until = Instant::now() + END_ACK_WAIT;
        self.plant.await_acknowledgments("the last step", until);
        await_acknowledgment("loop_timing", &self.timing, "the last report", until);
        Ok(outcome)
    }

    /// Reports the loop's timing on `loop_timing` for `step` (the current one), once per
    /// step.
    fn publish_timing(&mut self, step: u64) -> anyhow::Result<()> {
        if self.timing_sent == Some(step) {
            return Ok(());
        }
        self.timing_sent = Some(step);
        let msg = LoopTiming {
            header: Header {
                stamp: Time::from_nanos(self.plant.stamp_ns()),
                frame_id: String::new(),
            },
            loop_latency: self.last_latency,
            loop_latency_max: std::mem::replace(&mut self.timing_max, f64::NAN),
            steps: step,
            deadline_misses: self.misses,
        };
        dds_link::publish(&self.timing, msg, "loop_timing")
    }

    /// Publishes the plant's current step, noting when (for the loop latency).
    fn publish(&mut self) -> anyhow::Result<()> {
        let t0 = wall_ns();
        self.allocations.lap();
        let step = self.plant.stamp_ns() / self.dt_ns;
        if let Some(sent) = self.sent_ns.get_mut(step as usize % RING) {
            *sent = t0;
        }
        self.plant.publish(self.last_latency, self.misses)?;
        self.stats.record("publish", (wall_ns() - t0).max(0) as u64);
        if self.timing_every > 0 && step > 0 && step.is_multiple_of(self.timing_every) {
            self.publish_timing(step)?;
        }
        Ok(())
    }

    /// Takes every waiting command; returns the newest `(stamp, command)` that is usable.
    /// Each command's end-to-end latency (its step's sensors published -> the command
    /// received by this process's DDS reader) goes into the `loop_latency` histogram.
    fn drain_commands(&mut self) -> anyhow::Result<Option<(u64, P::Command)>> {
        let changed = self.params.poll_due();
        if changed.iter().any(|n| n == "commander") {
            let value = self.params.params().get("commander");
            self.arbitration.on_param(value, self.plant.stamp_ns())?;
        }
        self.arbitration.announce(self.plant.stamp_ns())?;
        let mut newest: Option<(u64, P::Command)> = None;
        let arbitration = &mut self.arbitration;
        while let Some(t) = self.cmd.take_admitted(|_, w| arbitration.admit(w)) {
            match self.plant.command(&t.msg) {
                Ok(e) => {
                    let stamp = t.msg.header.stamp.nanos();
                    let step = stamp / self.dt_ns;
                    let sent = self.sent_ns.get(step as usize % RING).copied().unwrap_or(0);
                    let arrived = t.received_ns.unwrap_or(t.taken_ns);
                    if let Some(sent) = t.sent_ns {
                        self.stats
                            .record("command_hop", (arrived - sent).max(0) as u64);
                    }
                    if sent > 0 && arrived >= sent && arrived - sent < 1_000_000_000 {
                        let l = (arrived - sent) as u64;
                        self.stats.record("loop_latency", l);
                        self.last_latency = l as f64 * 1e-9;
                        self.timing_max = self.last_latency.max(self.timing_max);
                    }
                    if newest.as_ref().is_none_or(|(s, _)| stamp >= *s) {
                        newest = Some((stamp, e));
                    }
                }
                Err(why) => {
                    if let Some(n) = self.rejected.hit() {
                        log::error!(
                            "rejected command ({n} so far): {why}; holding the previous torque"
                        );
                    }
                }
            }
        }
        Ok(newest)
    }

    /// Waits up to `timeout` wall seconds for the command stamped `want`, re-publishing
    /// the current step every 200 ms while waiting when `resend` (the step-0 handshake:
    /// samples sent before the peers are matched are lost).
    fn await_command(
        &mut self,
        want: u64,
        timeout: f64,
        resend: bool,
    ) -> anyhow::Result<Wait<P::Command>> {
        let started = Instant::now();
        let mut last_sent: Option<Instant> = None;
        loop {
            if self.shutdown.requested() {
                return Ok(Wait::Interrupted);
            }
            if resend && last_sent.is_none_or(|t| t.elapsed() > Duration::from_millis(200)) {
                self.publish()?;
                last_sent = Some(Instant::now());
            }
            if let Some((stamp, e)) = self.drain_commands()? {
                if stamp == want {
                    return Ok(Wait::Got(e));
                }
            }
            if started.elapsed().as_secs_f64() > timeout {
                return Ok(Wait::TimedOut);
            }
            self.poller
                .wait(Duration::from_millis(if resend { 5 } else { 1 }))?;
        }
    }

    /// Publishes step 0 until its command arrives: peers are matched end to end.
    fn handshake(&mut self) -> anyhow::Result<Option<P::Command>> {
        let started = Instant::now();
        match self.await_command(0, self.p.handshake_timeout, true)? {
            Wait::Got(e) => {
                self.plant
                    .await_acknowledgments("step 0", Instant::now() + ACK_WAIT);
                self.run_started = Some(Instant::now());
                log::info!("all peers answer: handshake took {:.3} s", started.elapsed().as_secs_f64());
                Ok(Some(e))
            }
            Wait::Interrupted => Ok(None),
            Wait::TimedOut => anyhow::bail!(
                "no /joint_commands answered step 0 within handshake_timeout = {} s: is balance_controller running on this domain? ({}; {} command(s) taken, none stamped 0)",
                self.p.handshake_timeout,
                self.arbitration.describe_writers(),
                self.cmd.taken()
            ),
        }
    }

    fn lockstep(&mut self, steps: u64) -> anyhow::Result<Outcome> {
        let Some(mut cmd) = self.handshake()? else {
            return Ok(Outcome::Interrupted);
        };
        self.plant.log(f64::NAN, false)?;
        for k in 0..steps {
            self.plant.step(&cmd, (k + 1) * self.dt_ns)?;
            self.publish()?;
            self.plant.log(f64::NAN, false)?;
            if self.plant.fallen() {
                return Ok(Outcome::Fell((k + 1) as f64 * self.p.dt));
            }
            if k + 1 == steps {
                break;
            }
            let stamp = self.plant.stamp_ns();
            cmd = match self.await_command(stamp, self.p.step_timeout, false)? {
                Wait::Got(e) => e,
                Wait::Interrupted => return Ok(Outcome::Interrupted),
                Wait::TimedOut => anyhow::bail!(
                    "no /joint_commands for step {} (t = {:.3} s) within step_timeout = {} s: a peer stopped answering",
                    k + 1,
                    stamp as f64 * 1e-9,
                    self.p.step_timeout
                ),
            };
        }
        Ok(Outcome::Completed)
    }

    fn realtime(&mut self, steps: u64) -> anyhow::Result<Outcome> {
        let Some(mut cmd) = self.handshake()? else {
            return Ok(Outcome::Interrupted);
        };
        let dt = Duration::from_nanos(self.dt_ns);
        tight_timer_slack();
        let spin = Duration::from_micros(self.p.realtime_spin_us as u64);
        let overrun: Overrun = self.p.realtime_overrun;
        let mut schedule = Schedule::new(Instant::now(), dt, spin, overrun);
        let mut newest_stamp = 0u64;
        let timeout_ns = (self.p.command_timeout * 1e9).round() as u64;
        let mut timed_out = false;
        let mut timeouts = 0u64;
        let mut late = Histogram::new();
        let mut previous_lateness = Duration::ZERO;
        for k in 0..=steps {
            let tick = schedule.wait(k);
            // How late the tick itself is (timer and scheduling), for the report.
            let lateness = tick.lateness;
            late.record(lateness.as_nanos() as u64);
            // The loop's window for the previous step's command: a step, less what the
            // previous tick was later than this one (a rephased tick is on its own grid).
            let window = (dt + lateness).saturating_sub(previous_lateness);
            previous_lateness = if tick.rephased {
                Duration::ZERO
            } else {
                lateness
            };
            if self.shutdown.requested() {
                return Ok(Outcome::Interrupted);
            }
            if let Some((stamp, e)) = self.drain_commands()? {
                newest_stamp = newest_stamp.max(stamp);
                cmd = e;
            }
            if k > 0 {
                // A miss: stepping to k before the command for step k-1 arrived.
                if newest_stamp + self.dt_ns < k * self.dt_ns {
                    self.misses += 1;
                    if window < dt * 9 / 10 {
                        self.short_window_misses += 1;
                    }
                }
                // The command answered the sensors of step newest_stamp; past the timeout
                // the robot side stops applying it.
                let age = (k - 1) * self.dt_ns - newest_stamp.min((k - 1) * self.dt_ns);
                let expired = timeout_ns > 0 && age >= timeout_ns;
                if expired != timed_out {
                    timed_out = expired;
                    let (t, answered) = (k as f64 * self.p.dt, newest_stamp as f64 * 1e-9);
                    // The wall clock too, to set the timeout beside events outside the
                    // simulation (a network partition's start, say).
                    let wall = wall_ns() as f64 * 1e-9;
                    if expired {
                        timeouts += 1;
                        log::warn!(
                            "command timeout at t = {t:.3} s (wall {wall:.6} s): the newest joint_commands answered t = {answered:.3} s (command_timeout {} s); zero torque with joint damping {} N m s/rad until a command comes",
                            self.p.command_timeout,
                            self.p.command_timeout_damping
                        );
                    } else {
                        log::info!("commands again at t = {t:.3} s (wall {wall:.6} s, answering t = {answered:.3} s): applying them");
                    }
                }
                let damped;
                let applied = if timed_out {
                    damped = self.plant.timeout_command(self.p.command_timeout_damping);
                    &damped
                } else {
                    &cmd
                };
                let t0 = Instant::now();
                self.plant.step(applied, k * self.dt_ns)?;
                self.stats.record("step", t0.elapsed().as_nanos() as u64);
            }
            self.publish()?;
            self.plant.log(self.last_latency * 1e6, timed_out)?;
            if self.plant.fallen() {
                self.report_realtime(k, timeouts, &late, &schedule);
                return Ok(Outcome::Fell(k as f64 * self.p.dt));
            }
        }
        self.report_realtime(steps, timeouts, &late, &schedule);
        Ok(Outcome::Completed)
    }

    fn report_realtime(
        &mut self,
        steps: u64,
        timeouts: u64,
        late: &Histogram,
        schedule: &Schedule,
    ) {
        self.stats.add("steps", steps);
        self.stats.add("command_timeouts", timeouts);
        self.stats.add("deadline_misses", self.misses);
        self.stats
            .add("deadline_misses_short_window", self.short_window_misses);
        self.stats.add("rephased_ticks", schedule.rephased());
        self.stats
            .add("sim_lag_us", schedule.lag().as_micros() as u64);
        if let Some(h) = self.stats.hist("tick_lateness") {
            h.merge(late);
        }
        let lat = self
            .stats
            .hist("loop_latency")
            .map(|h| h.summary_us())
            .unwrap_or_default();
        log::info!(
            "realtime loop latency (sensor publish -> command received): {lat}; deadline misses {} of {steps} ({:.3} %), {} of them in a window the simulator's late tick cut below 90 % of a step; {} late ticks rephased ({}), sim time {:.1} ms behind the wall clock",
            self.misses,
            100.0 * self.misses as f64 / steps.max(1) as f64,
            self.short_window_misses,
            schedule.rephased(),
            self.p.realtime_overrun,
            schedule.lag().as_secs_f64() * 1e3
        );
    }
}

/// How long the handshake waits, once `joint_states` and `load_cells` have their
/// subscribers, for the node's other writers to match the subscriptions discovery lists.
const MATCH_WAIT: Duration = Duration::from_secs(2);

/// Waits until the `joint_states` and `load_cells` writers have each matched
/// `handshake_min_subscribers` subscriptions (2: the estimator and a recorder, which then
/// misses no step), then (at most [`MATCH_WAIT`]) until every writer of the node has
/// matched each subscription discovery lists for its topic with a QoS it can serve (the
/// recorder's `sim/ground_truth`, `/clock`, ...) and that list has settled
/// ([`MATCH_SETTLE`]). The writers' own matches, not
/// discovery's list: discovery knows a subscription before the writer has matched it,
/// and what a volatile writer publishes before the match never reaches that
/// subscription (under load the gap was longer than the 100 ms this wait once slept
/// after discovery). False when interrupted.
pub fn wait_for_subscribers(
    node: &RosNode,
    p: &SimParams,
    shutdown: &Shutdown,
) -> anyhow::Result<bool> {
    let want = p.handshake_min_subscribers as usize;
    if want == 0 {
        return Ok(true);
    }
    let topics = ["joint_states", "load_cells"];
    let started = Instant::now();
    loop {
        let mut missing = Vec::new();
        for t in topics {
            let n = node.matched_subscriptions(t)?;
            if n < want {
                missing.push(format!("{t} ({n})"));
            }
        }
        if missing.is_empty() {
            log::info!(
                "{want} subscribers on joint_states and load_cells after {:.3} s",
                started.elapsed().as_secs_f64()
            );
            return Ok(wait_for_matches(node, shutdown));
        }
        if shutdown.requested() {
            return Ok(false);
        }
        if started.elapsed().as_secs_f64() > p.handshake_timeout {
            anyhow::bail!(
                "fewer than handshake_min_subscribers = {want} subscribers within handshake_timeout = {} s on: {}",
                p.handshake_timeout,
                missing.join(", ")
            );
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// How long the subscriptions discovery lists for the node's writers must stay the same,
/// all matched, before step 0: a recorder subscribes to each topic when it has found its
/// publisher, so its readers of the simulator's other topics may reach discovery a little
/// after the first two (the markers' reader once did, and missed the step-0 markers).
const MATCH_SETTLE: Duration = Duration::from_millis(200);

/// Waits (at most [`MATCH_WAIT`]) until `node`'s writers have matched every subscription
/// discovery lists for them and the list has not changed for [`MATCH_SETTLE`], and warns
/// naming the writers that are still unmatched; false when interrupted.
fn wait_for_matches(node: &RosNode, shutdown: &Shutdown) -> bool {
    let started = Instant::now();
    let mut settled: Option<(usize, Instant)> = None;
    loop {
        let matches = node.publisher_matches();
        let listed: usize = matches.iter().map(|(_, _, l)| l).sum();
        let unmatched: Vec<String> = matches
            .iter()
            .filter(|(_, m, l)| m < l)
            .map(|(t, m, l)| format!("{t} ({m} of {l})"))
            .collect();
        if !unmatched.is_empty() {
            settled = None;
        } else if settled.is_none_or(|(n, _)| n != listed) {
            settled = Some((listed, Instant::now()));
        }
        if let Some((n, since)) = settled {
            if since.elapsed() >= MATCH_SETTLE {
                log::info!(
                    "the writers have matched the {n} subscriptions discovery lists, unchanged for {:.1} s, {:.3} s after the first two",
                    MATCH_SETTLE.as_secs_f64(),
                    started.elapsed().as_secs_f64()
                );
                return true;
            }
        }
        if shutdown.requested() {
            return false;
        }
        if started.elapsed() >= MATCH_WAIT {
            if unmatched.is_empty() {
                log::info!(
                    "the subscriptions discovery lists kept changing for {:.1} s; all {listed} are matched",
                    MATCH_WAIT.as_secs_f64()
                );
            } else {
                log::warn!(
                    "after {:.1} s the writers have not matched every subscription discovery lists on {}: those may miss the first steps",
                    MATCH_WAIT.as_secs_f64(),
                    unmatched.join(", ")
                );
            }
            return true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}
