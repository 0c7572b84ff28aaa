//! The simulation loop in its two modes.

use crate::params::SimParams;
use crate::sensors::{self, command_effort, CsvLog, StepData};
use anyhow::Context;
use balance_core::planar_model::{Contact, PlanarModel, PlanarState};
use balance_msgs::{Clock, GroundTruth, JointState, LoadCellArray};
use dds_link::{qos, usage, Poller, Publisher, RosNode, Subscription};
use node_runtime::logging::Repeated;
use node_runtime::{NodeConfig, Shutdown};
use std::time::{Duration, Instant};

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
    cmd: Subscription<JointState>,
    poller: Poller,
    csv: CsvLog,
    dt_ns: u64,
    shutdown: Shutdown,
    rejected: Repeated,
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

    fn publish(&self, s: &StepData) -> anyhow::Result<()> {
        let f = &self.p.frame_id;
        dds_link::publish(&self.out.clock, sensors::clock(s), "/clock")?;
        dds_link::publish(
            &self.out.truth,
            sensors::ground_truth(s, self.model.p.foot_half_length),
            "ground truth",
        )?;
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
        Ok(())
    }

    /// Takes every waiting command; returns the newest `(stamp, effort)` that is usable.
    fn drain_commands(&mut self) -> anyhow::Result<Option<(u64, f64)>> {
        let mut newest: Option<(u64, f64)> = None;
        let (joint, rejected) = (&self.p.joint_name, &mut self.rejected);
        dds_link::take_each(&self.cmd, "/joint_commands", |msg| {
            match command_effort(&msg, joint) {
                Ok(e) => {
                    let stamp = msg.header.stamp.nanos();
                    if newest.is_none_or(|(s, _)| stamp >= s) {
                        newest = Some((stamp, e));
                    }
                }
                Err(why) => {
                    if let Some(n) = rejected.hit() {
                        log::error!(
                            "rejected command ({n} so far): {why}; holding the previous torque"
                        );
                    }
                }
            }
            Ok(())
        })?;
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

    /// Publishes step 0 until its command arrives: peers are matched end to end.
    fn handshake(&mut self, s0: &StepData) -> anyhow::Result<Option<f64>> {
        let started = Instant::now();
        match self.await_command(0, self.p.handshake_timeout, Some(s0))? {
            Wait::Got(e) => {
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
        let start = Instant::now();
        let mut published = vec![start; steps as usize + 1];
        let mut latencies: Vec<f64> = Vec::with_capacity(steps as usize);
        let mut misses = 0u64;
        let mut newest_stamp = 0u64;
        for k in 0..=steps {
            let deadline = start + dt * k as u32;
            sleep_until(deadline);
            if self.shutdown.requested() {
                return Ok(Outcome::Interrupted);
            }
            let mut latency_us = f64::NAN;
            if let Some((stamp, e)) = self.drain_commands()? {
                let j = (stamp / self.dt_ns) as usize;
                if stamp >= newest_stamp && j < published.len() && k > 0 {
                    latency_us = published[j].elapsed().as_secs_f64() * 1e6;
                    latencies.push(latency_us);
                }
                newest_stamp = newest_stamp.max(stamp);
                cmd = e;
            }
            if k > 0 {
                if newest_stamp + self.dt_ns < k * self.dt_ns {
                    misses += 1;
                }
                let mut state = s.state;
                self.model.step(&mut state, cmd, &s.disturbance, self.p.dt);
                s = self.data(k, state, cmd);
            }
            published[k as usize] = Instant::now();
            self.publish(&s)?;
            self.csv
                .row(&s, self.model.p.foot_half_length, latency_us)?;
            if s.state.contact == Contact::Fallen {
                report_latency(&latencies, misses, k);
                return Ok(Outcome::Fell(k as f64 * self.p.dt));
            }
        }
        report_latency(&latencies, misses, steps);
        Ok(Outcome::Completed)
    }
}

fn report_latency(lat: &[f64], misses: u64, steps: u64) {
    let mut v = lat.to_vec();
    v.sort_by(f64::total_cmp);
    let q = |p: f64| {
        if v.is_empty() {
            f64::NAN
        } else {
            v[((v.len() - 1) as f64 * p).round() as usize]
        }
    };
    log::info!(
        "realtime loop latency (sensor publish -> command received): p50 {:.0} us, p99 {:.0} us, p99.9 {:.0} us, max {:.0} us; deadline misses {misses} of {steps} ({:.3} %)",
        q(0.5),
        q(0.99),
        q(0.999),
        q(1.0),
        100.0 * misses as f64 / steps.max(1) as f64
    );
}

/// Sleeps until `deadline`: coarse sleep, then a short spin for the last ~100 us.
fn sleep_until(deadline: Instant) {
    let now = Instant::now();
    if deadline > now + Duration::from_micros(150) {
        std::thread::sleep(deadline - now - Duration::from_micros(100));
    }
    while Instant::now() < deadline {
        std::hint::spin_loop();
    }
}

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
        joints: node.publisher("joint_states", qos::default_qos())?,
        cells: node.publisher("load_cells", qos::default_qos())?,
        truth: node.publisher("sim/ground_truth", qos::default_qos())?,
    };
    let mut cmd = node.subscription::<JointState>("joint_commands", qos::default_qos())?;
    let mut poller = Poller::new()?;
    poller.register(&mut cmd, 0)?;
    let csv =
        CsvLog::open(&p.output_csv).with_context(|| format!("output_csv `{}`", p.output_csv))?;
    let dt_ns = (p.dt * 1e9).round() as u64;
    let steps = (p.duration / p.dt).round() as u64;
    let mut sim = Sim {
        model: PlanarModel::new(p.planar()),
        dist,
        out,
        cmd,
        poller,
        csv,
        dt_ns,
        shutdown,
        rejected: Repeated::default(),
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
    sim.csv.finish()?;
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
