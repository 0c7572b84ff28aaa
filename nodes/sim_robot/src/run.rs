//! The simulation loop in its two modes.

use crate::params::SimParams;
use crate::sensors::{self, command_effort, CsvLog, StepData};
use anyhow::Context;
use balance_core::planar_model::{Contact, PlanarModel, PlanarState};
use balance_msgs::{Clock, GroundTruth, JointState, LoadCellArray};
use dds_link::{qos, qos::loop_qos, usage, wall_ns, Input, Poller, Publisher, RosNode};
use node_runtime::histogram::Histogram;
use node_runtime::logging::Repeated;
use node_runtime::{NodeConfig, NodeStats, Shutdown};
use std::time::{Duration, Instant};

/// How many recent steps' publish times are kept (a command older than that is not
/// timed: it is over a second late at 1 kHz).
const RING: usize = 1024;

struct Outputs {
    clock: Publisher<Clock>,
    joints: Publisher<JointState>,
    cells: Publisher<LoadCellArray>,
    truth: Publisher<GroundTruth>,
}

struct Sim {
    p: SimParams,
    model: PlanarModel,
    dist: balance_core::disturbance::Disturbance,
    out: Outputs,
    cmd: Input<JointState>,
    poller: Poller,
    /// Wall time [ns] each recent step's sensors were published, by step % RING.
    sent_ns: Vec<i64>,
    /// End-to-end latency of the newest command [s] and deadline misses (realtime).
    last_latency: f64,
    misses: u64,
    stats: NodeStats,
    /// When step 0's command arrived (the run proper starts).
    run_started: Option<Instant>,
    csv: CsvLog,
    dt_ns: u64,
    shutdown: Shutdown,
    rejected: Repeated,
    /// The parameter services (every sim parameter is fixed once it runs: sets are refused
    /// as read-only), looked at whenever commands are.
    params: dds_link::ParamServer,
}

impl Sim {
    fn data(&self, k: u64, state: PlanarState, tau: f64) -> StepData {
        let stamp_ns = k * self.dt_ns;
        let d = self.dist.at(
            stamp_ns as f64 * 1e-9,
            self.model.p.body_mass,
            self.model.p.gravity,
        );
        StepData {
            stamp_ns,
            state,
            tau,
            forces: self.model.forces(&state, tau, &d),
            disturbance: d,
        }
    }

    /// Publishes step `s`: the loop's sensors first (the critical path; the load cells
    /// before the joints, so that a controller cycling on the joint sample has the same
    /// step's CoP), then ground truth and /clock.
    fn publish(&mut self, s: &StepData) -> anyhow::Result<()> {
        let f = &self.p.frame_id;
        let t0 = wall_ns();
        self.sent_ns[(s.stamp_ns / self.dt_ns) as usize % RING] = t0;
        dds_link::publish(
            &self.out.cells,
            sensors::load_cells(s, &self.p.cell_names, f),
            "load cells",
        )?;
        dds_link::publish(
            &self.out.joints,
            sensors::joint_state(s, &self.p.joint_name, f),
            "joint states",
        )?;
        dds_link::publish(
            &self.out.truth,
            sensors::ground_truth(
                s,
                self.model.p.foot_half_length,
                self.last_latency,
                self.misses,
            ),
            "ground truth",
        )?;
        dds_link::publish(&self.out.clock, sensors::clock(s), "/clock")?;
        self.stats.record("publish", (wall_ns() - t0).max(0) as u64);
        Ok(())
    }

    /// Takes every waiting command; returns the newest `(stamp, effort)` that is usable.
    /// Each command's end-to-end latency (its step's sensors published -> the command
    /// received by this process's DDS reader) goes into the `loop_latency` histogram.
    fn drain_commands(&mut self) -> anyhow::Result<Option<(u64, f64)>> {
        self.params.poll_due();
        let mut newest: Option<(u64, f64)> = None;
        while let Some(t) = self.cmd.take() {
            match command_effort(&t.msg, &self.p.joint_name) {
                Ok(e) => {
                    let stamp = t.msg.header.stamp.nanos();
                    let step = stamp / self.dt_ns;
                    let sent = self.sent_ns[step as usize % RING];
                    let arrived = t.received_ns.unwrap_or(t.taken_ns);
                    if let Some(sent) = t.sent_ns {
                        self.stats
                            .record("command_hop", (arrived - sent).max(0) as u64);
                    }
                    if sent > 0 && arrived >= sent && arrived - sent < 1_000_000_000 {
                        let l = (arrived - sent) as u64;
                        self.stats.record("loop_latency", l);
                        self.last_latency = l as f64 * 1e-9;
                    }
                    if newest.is_none_or(|(s, _)| stamp >= s) {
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
    /// `resend` every 200 ms while waiting (the step-0 handshake: samples sent before the
    /// peers are matched are lost).
    fn await_command(
        &mut self,
        want: u64,
        timeout: f64,
        resend: Option<&StepData>,
    ) -> anyhow::Result<Wait> {
        let started = Instant::now();
        let mut last_sent: Option<Instant> = None;
        loop {
            if self.shutdown.requested() {
                return Ok(Wait::Interrupted);
            }
            if let Some(s) = resend {
                if last_sent.is_none_or(|t| t.elapsed() > Duration::from_millis(200)) {
                    self.publish(s)?;
                    last_sent = Some(Instant::now());
                }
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
                .wait(Duration::from_millis(if resend.is_some() { 5 } else { 1 }))?;
        }
    }

    /// Waits (at most [`ACK_WAIT`]) until every reliable subscriber of the sensor topics
    /// has acknowledged step 0. The controller's answer proves only the loop's path; a
    /// recorder the writers have discovered may not have matched them yet (discovery is
    /// asymmetric) and would miss the first steps. A reader acknowledges only a writer it
    /// has matched. Best-effort writers return at once. A subscriber that does not answer
    /// is named in a warning, and the run goes on.
    fn await_acknowledgments(&self) {
        let waits = [
            (
                "joint_states",
                self.out.joints.wait_for_acknowledgments(ACK_WAIT),
            ),
            (
                "load_cells",
                self.out.cells.wait_for_acknowledgments(ACK_WAIT),
            ),
            (
                "sim/ground_truth",
                self.out.truth.wait_for_acknowledgments(ACK_WAIT),
            ),
        ];
        for (topic, acked) in waits {
            match acked {
                Ok(true) => {}
                Ok(false) => log::warn!(
                    "a subscriber of {topic} has not acknowledged step 0 within {} s: it may miss the first steps",
                    ACK_WAIT.as_secs_f64()
                ),
                Err(e) => log::warn!("{topic}: waiting for acknowledgments failed: {e:?}"),
            }
        }
    }

    /// Publishes step 0 until its command arrives: peers are matched end to end.
    fn handshake(&mut self, s0: &StepData) -> anyhow::Result<Option<f64>> {
        let started = Instant::now();
        match self.await_command(0, self.p.handshake_timeout, Some(s0))? {
            Wait::Got(e) => {
                self.await_acknowledgments();
                self.run_started = Some(Instant::now());
                log::info!("all peers answer: handshake took {:.3} s", started.elapsed().as_secs_f64());
                Ok(Some(e))
            }
            Wait::Interrupted => Ok(None),
            Wait::TimedOut => anyhow::bail!(
                "no /joint_commands answered step 0 within handshake_timeout = {} s: is balance_controller running on this domain?",
                self.p.handshake_timeout
            ),
        }
    }

    fn lockstep(&mut self, steps: u64) -> anyhow::Result<Outcome> {
        let mut s = self.data(0, PlanarState::upright(self.p.initial_theta), 0.0);
        let Some(mut cmd) = self.handshake(&s)? else {
            return Ok(Outcome::Interrupted);
        };
        self.csv.row(&s, self.model.p.foot_half_length, f64::NAN)?;
        for k in 0..steps {
            let mut state = s.state;
            self.model.step(&mut state, cmd, &s.disturbance, self.p.dt);
            s = self.data(k + 1, state, cmd);
            self.publish(&s)?;
            self.csv.row(&s, self.model.p.foot_half_length, f64::NAN)?;
            if state.contact == Contact::Fallen {
                return Ok(Outcome::Fell((k + 1) as f64 * self.p.dt));
            }
            if k + 1 == steps {
                break;
            }
            cmd = match self.await_command(s.stamp_ns, self.p.step_timeout, None)? {
                Wait::Got(e) => e,
                Wait::Interrupted => return Ok(Outcome::Interrupted),
                Wait::TimedOut => anyhow::bail!(
                    "no /joint_commands for step {} (t = {:.3} s) within step_timeout = {} s: a peer stopped answering",
                    k + 1,
                    s.stamp_ns as f64 * 1e-9,
                    self.p.step_timeout
                ),
            };
        }
        Ok(Outcome::Completed)
    }

    fn realtime(&mut self, steps: u64) -> anyhow::Result<Outcome> {
        let mut s = self.data(0, PlanarState::upright(self.p.initial_theta), 0.0);
        let Some(mut cmd) = self.handshake(&s)? else {
            return Ok(Outcome::Interrupted);
        };
        let dt = Duration::from_nanos(self.dt_ns);
        // SAFETY: prctl(PR_SET_TIMERSLACK) takes a plain integer; it only affects this thread.
        unsafe {
            libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong);
        }
        let spin = Duration::from_micros(self.p.realtime_spin_us as u64);
        let start = Instant::now();
        let mut newest_stamp = 0u64;
        let mut late = Histogram::new();
        for k in 0..=steps {
            let deadline = start + dt * k as u32;
            sleep_until(deadline, spin);
            // How late the tick itself is (timer and scheduling), for the report.
            late.record(deadline.elapsed().as_nanos() as u64);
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
                }
                let t0 = Instant::now();
                let mut state = s.state;
                self.model.step(&mut state, cmd, &s.disturbance, self.p.dt);
                s = self.data(k, state, cmd);
                self.stats.record("step", t0.elapsed().as_nanos() as u64);
            }
            self.publish(&s)?;
            let latency_us = self.last_latency * 1e6;
            self.csv
                .row(&s, self.model.p.foot_half_length, latency_us)?;
            if s.state.contact == Contact::Fallen {
                self.report_realtime(k, &late);
                return Ok(Outcome::Fell(k as f64 * self.p.dt));
            }
        }
        self.report_realtime(steps, &late);
        Ok(Outcome::Completed)
    }

    fn report_realtime(&mut self, steps: u64, late: &Histogram) {
        self.stats.add("steps", steps);
        self.stats.add("deadline_misses", self.misses);
        if let Some(h) = self.stats.hist("tick_lateness") {
            h.merge(late);
        }
        let lat = self
            .stats
            .hist("loop_latency")
            .map(|h| h.summary_us())
            .unwrap_or_default();
        log::info!(
            "realtime loop latency (sensor publish -> command received): {lat}; deadline misses {} of {steps} ({:.3} %)",
            self.misses,
            100.0 * self.misses as f64 / steps.max(1) as f64
        );
    }
}

/// Sleeps until `deadline`: the OS sleep to `spin` before it (with the timer slack set to
/// 1 ns at start), then a busy wait, so a 1 kHz tick does not drift by the wake-up's
/// lateness (each µs of spin costs 0.1 % of a core).
fn sleep_until(deadline: Instant, spin: Duration) {
    let now = Instant::now();
    if deadline > now + spin + Duration::from_micros(20) {
        std::thread::sleep(deadline - now - spin);
    }
    while Instant::now() < deadline {
        std::hint::spin_loop();
    }
}

/// How long the handshake waits for the sensor topics' subscribers to acknowledge step 0.
const ACK_WAIT: Duration = Duration::from_secs(2);

/// How a wait for a command ended.
enum Wait {
    Got(f64),
    TimedOut,
    Interrupted,
}

enum Outcome {
    Completed,
    Fell(f64),
    Interrupted,
}

/// Waits until `joint_states` and `load_cells` each have `handshake_min_subscribers`
/// readers (2: the estimator and a recorder, which then misses no step; the recorder's
/// other subscriptions are announced in the same discovery exchange). False when
/// interrupted.
fn wait_for_subscribers(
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
            let n = node.discovered_readers(t)?;
            if n < want {
                missing.push(format!("{t} ({n})"));
            }
        }
        if missing.is_empty() {
            log::info!(
                "{want} subscribers on joint_states and load_cells after {:.3} s",
                started.elapsed().as_secs_f64()
            );
            // Discovery has the readers; give the writers' matching a moment to follow.
            std::thread::sleep(Duration::from_millis(100));
            return Ok(true);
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
        std::thread::sleep(Duration::from_millis(20));
    }
}

pub fn run(
    cfg: NodeConfig<SimParams>,
    mut node: RosNode,
    shutdown: Shutdown,
) -> anyhow::Result<u8> {
    let p = cfg.params.clone();
    let dist = p.disturbance().map_err(usage)?;
    if p.cell_names.len() != 2 {
        return Err(usage(format!(
            "cell_names has {} entries: the planar foot has exactly two cells (heel, toe)",
            p.cell_names.len()
        )));
    }
    let out = Outputs {
        clock: node.publisher("/clock", qos::clock())?,
        joints: node.publisher("joint_states", loop_qos(&p.loop_qos))?,
        cells: node.publisher("load_cells", loop_qos(&p.loop_qos))?,
        truth: node.publisher("sim/ground_truth", loop_qos(&p.loop_qos))?,
    };
    let mut cmd = Input::new(
        node.subscription::<JointState>("joint_commands", loop_qos(&p.loop_qos))?,
        "joint_commands",
    );
    let mut poller = Poller::new()?;
    poller.register(&mut cmd.sub, 0)?;
    let csv =
        CsvLog::open(&p.output_csv).with_context(|| format!("output_csv `{}`", p.output_csv))?;
    let dt_ns = (p.dt * 1e9).round() as u64;
    let steps = (p.duration / p.dt).round() as u64;
    let params = dds_link::ParamServer::new(&mut node, cfg.param_set.clone())?;
    let mut sim = Sim {
        params,
        model: PlanarModel::new(p.planar()),
        dist,
        out,
        cmd,
        poller,
        csv,
        dt_ns,
        shutdown,
        rejected: Repeated::default(),
        sent_ns: vec![0; RING],
        last_latency: f64::NAN,
        misses: 0,
        run_started: None,
        stats: NodeStats::new(
            &[
                "loop_latency",
                "command_hop",
                "tick_lateness",
                "step",
                "publish",
            ],
            &["steps", "deadline_misses", "run_wall_us"],
        ),
        p,
    };
    log::info!(
        "{} mode, dt {} s, {} steps, disturbance {:?}",
        sim.p.mode,
        sim.p.dt,
        steps,
        sim.dist
    );
    if !wait_for_subscribers(&node, &sim.p, &sim.shutdown)? {
        return Ok(0);
    }
    let outcome = if sim.p.mode == "realtime" {
        sim.realtime(steps)?
    } else {
        sim.lockstep(steps)?
    };
    if let Some(t) = sim.run_started {
        sim.stats.add("run_wall_us", t.elapsed().as_micros() as u64);
        if sim.p.mode == "lockstep" {
            sim.stats.add("steps", steps);
        }
    }
    sim.csv.finish()?;
    sim.stats.finish("sim_robot", cfg.common.stats.as_deref());
    // Give reliable writers a moment to deliver the last samples before the participant goes.
    std::thread::sleep(Duration::from_millis(100));
    let stop_on_fall = sim.p.stop_on_fall;
    drop(sim);
    drop(node);
    Ok(match outcome {
        Outcome::Completed => {
            log::info!("run completed");
            0
        }
        Outcome::Fell(t) => {
            log::warn!("the robot fell at t = {t:.3} s");
            if stop_on_fall {
                3
            } else {
                0
            }
        }
        Outcome::Interrupted => {
            log::info!("interrupted");
            0
        }
    })
}
