//! The controller's cycle: match inputs, run the law or the safe hold, publish.

use crate::params::ControllerParams;
use balance_core::ito_law::{force_difference_from_cop, ItoInput, ItoLaw};
use balance_core::stability::analyse;
use balance_core::watchdog::{SafeHold, Watchdog, WatchdogState};
use balance_msgs::{CenterOfPressure, ControllerStatus, Header, JointState, KinematicState};
use dds_link::{qos, usage, Poller, Publisher, RosNode};
use node_runtime::logging::Repeated;
use node_runtime::{NodeConfig, Shutdown};
use std::time::{Duration, Instant};

const KIN: usize = 0;
const COP: usize = 1;

/// The newest kinematic sample: stamp, angle, rate and when it arrived.
#[derive(Debug, Clone, Copy)]
struct Kin {
    stamp: u64,
    theta: f64,
    theta_dot: f64,
    at: Instant,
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
    law: ItoLaw,
    watchdog: Watchdog,
    epoch: Instant,
    kin: Option<Kin>,
    cop: Option<Cop>,
    last_stamp: Option<u64>,
    safe: Option<SafeHold>,
    last_tau: f64,
    cycles: u64,
    misses: u64,
    cmd: Publisher<JointState>,
    status: Publisher<ControllerStatus>,
    lockstep: bool,
}

impl Controller {
    fn now_ns(&self) -> u64 {
        self.epoch.elapsed().as_nanos() as u64
    }

    fn on_kin(&mut self, msg: &KinematicState) -> Result<(), String> {
        let i = msg
            .joint_names
            .iter()
            .position(|n| n == &self.p.joint_name)
            .ok_or_else(|| {
                format!(
                    "kinematic_state has no joint `{}` (joints: {:?})",
                    self.p.joint_name, msg.joint_names
                )
            })?;
        let (theta, theta_dot) = match (msg.joint_positions.get(i), msg.joint_velocities.get(i)) {
            (Some(q), Some(v)) if q.is_finite() && v.is_finite() => (*q, *v),
            (q, v) => return Err(format!("kinematic_state joint `{}`: position {q:?}, velocity {v:?}: expected finite numbers", self.p.joint_name)),
        };
        self.kin = Some(Kin {
            stamp: msg.header.stamp.nanos(),
            theta,
            theta_dot,
            at: Instant::now(),
        });
        let now = self.now_ns();
        self.watchdog.feed(KIN, now);
        Ok(())
    }

    fn on_cop(&mut self, msg: &CenterOfPressure) {
        let finite = msg.cop.x.is_finite() && msg.normal_force.is_finite();
        self.cop = Some(Cop {
            stamp: msg.header.stamp.nanos(),
            valid: msg.valid && finite,
            reason: if msg.valid && !finite {
                "cop marked valid but not finite".into()
            } else {
                msg.reason.clone()
            },
            x: msg.cop.x,
            normal_force: msg.normal_force,
        });
        let now = self.now_ns();
        self.watchdog.feed(COP, now);
    }

    /// Runs a cycle if the inputs allow one.
    fn try_cycle(&mut self) -> anyhow::Result<()> {
        let Some(kin) = self.kin else { return Ok(()) };
        if self.last_stamp.is_some_and(|s| kin.stamp <= s) {
            return Ok(());
        }
        if !self.lockstep {
            let now = self.now_ns();
            self.watchdog.check(now);
        }
        let waited = kin.at.elapsed();
        // The CoP to run the law with, or why the safe hold runs instead.
        let verdict: Result<(f64, f64), String> = if self.lockstep {
            let deadline = self.p.watchdog__lockstep_deadline;
            match &self.cop {
                Some(c) if c.stamp == kin.stamp && c.valid => Ok((c.x, c.normal_force)),
                Some(c) if c.stamp == kin.stamp => Err(format!("cop invalid: {}", c.reason)),
                _ if waited.as_secs_f64() < deadline => return Ok(()), // the matching cop may still come
                _ => Err(format!(
                    "no cop for stamp {:.3} s within {deadline} s",
                    kin.stamp as f64 * 1e-9
                )),
            }
        } else {
            match (self.watchdog.state(), &self.cop) {
                (WatchdogState::Tripped(r), _) => Err(r.clone()),
                (WatchdogState::Ok, None) => return Ok(()), // not started yet
                (WatchdogState::Ok, Some(c)) if !c.valid => {
                    Err(format!("cop invalid: {}", c.reason))
                }
                (WatchdogState::Ok, Some(c)) => Ok((c.x, c.normal_force)),
            }
        };
        let t0 = Instant::now();
        let tau = match &verdict {
            Ok((cop, normal_force)) => {
                if self.safe.take().is_some() {
                    log::info!("inputs back: leaving safe mode, resuming the law");
                }
                let dfh =
                    force_difference_from_cop(*cop, *normal_force, self.p.model__foot_half_length);
                let input = ItoInput {
                    theta: kin.theta,
                    theta_dot: kin.theta_dot,
                    force_difference: dfh,
                    cop: *cop,
                };
                self.law.step(&input, self.p.control_period)
            }
            Err(r) => {
                let hold = *self.safe.get_or_insert_with(|| {
                    log::warn!("watchdog: {r}; holding posture with damping");
                    SafeHold {
                        theta_hold: kin.theta,
                        tau_hold: self.last_tau,
                        kp: self.p.safe__kp,
                        kd: self.p.safe__kd,
                    }
                });
                self.misses += 1;
                hold.torque(kin.theta, kin.theta_dot)
                    .clamp(-self.p.torque_limit, self.p.torque_limit)
            }
        };
        let compute = t0.elapsed();
        self.last_tau = tau;
        self.last_stamp = Some(kin.stamp);
        self.cycles += 1;
        let stamp = balance_msgs::Time::from_nanos(kin.stamp);
        dds_link::publish(
            &self.cmd,
            JointState {
                header: Header {
                    stamp: stamp.clone(),
                    frame_id: String::new(),
                },
                name: vec![self.p.joint_name.clone()],
                position: vec![],
                velocity: vec![],
                effort: vec![tau],
            },
            "joint_commands",
        )?;
        let status = ControllerStatus {
            header: Header {
                stamp,
                frame_id: String::new(),
            },
            mode: self.p.mode.clone(),
            law: self.p.law.clone(),
            feedback: self.p.feedback.clone(),
            watchdog_state: if verdict.is_err() {
                "tripped".into()
            } else {
                "ok".into()
            },
            watchdog_reason: verdict.err().unwrap_or_default(),
            safe_mode: self.safe.is_some(),
            integrator_state: vec![self.law.tau_f],
            effort: vec![tau],
            loop_latency: kin.at.elapsed().as_secs_f64(),
            compute_time: compute.as_secs_f64(),
            cycles: self.cycles,
            deadline_misses: self.misses,
        };
        dds_link::publish(&self.status, status, "controller/status")?;
        Ok(())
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
    let mut kin_sub = node.subscription::<KinematicState>("kinematic_state", qos::default_qos())?;
    let mut cop_sub = node.subscription::<CenterOfPressure>("cop", qos::default_qos())?;
    let cmd = node.publisher::<JointState>("joint_commands", qos::default_qos())?;
    let status = node.publisher::<ControllerStatus>("controller/status", qos::default_qos())?;
    let mut poller = Poller::new()?;
    poller.register(&mut kin_sub, 0)?;
    poller.register(&mut cop_sub, 1)?;
    // With use_sim_time the node follows /clock (rosgraph_msgs/Clock), as rclcpp does.
    let mut clock = if cfg.use_sim_time {
        Some(dds_link::ClockFollower::new(&mut node)?)
    } else {
        None
    };
    if let Some(f) = &mut clock {
        poller.register(f.subscription_mut(), 2)?;
    }
    let mut clock_msgs = 0usize;
    let deadline_ns = (p.watchdog__deadline * 1e9) as u64;
    let mut c = Controller {
        law: ItoLaw::new(p.gains()),
        watchdog: Watchdog::new(deadline_ns, &["kinematic_state", "cop"]),
        epoch: Instant::now(),
        kin: None,
        cop: None,
        last_stamp: None,
        safe: None,
        last_tau: 0.0,
        cycles: 0,
        misses: 0,
        cmd,
        status,
        lockstep: p.mode == "lockstep",
        p,
    };
    let mut bad = Repeated::default();
    while !shutdown.requested() {
        poller.wait(Duration::from_millis(1))?;
        loop {
            let mut any = false;
            if let Ok(Some((m, _))) = cop_sub.take() {
                c.on_cop(&m);
                any = true;
                c.try_cycle()?;
            }
            if let Ok(Some((m, _))) = kin_sub.take() {
                any = true;
                if let Err(why) = c.on_kin(&m) {
                    if let Some(n) = bad.hit() {
                        log::error!("rejected kinematic_state ({n} so far): {why}");
                    }
                }
                c.try_cycle()?;
            }
            if !any {
                break;
            }
        }
        c.try_cycle()?;
        if let Some(f) = &clock {
            clock_msgs += f.drain();
        }
    }
    if let Some(f) = &clock {
        log::info!(
            "sim time at exit: {:.3} s ({clock_msgs} /clock messages)",
            f.clock.now_ns() as f64 * 1e-9
        );
    }
    log::info!(
        "stopping after {} cycles, {} in safe mode, {} watchdog trips",
        c.cycles,
        c.misses,
        c.watchdog.trips
    );
    drop((c, kin_sub, cop_sub, clock));
    drop(node);
    Ok(0)
}
