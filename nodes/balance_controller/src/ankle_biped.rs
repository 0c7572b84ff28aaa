//! `law: ankle_biped`: Ito 2017's ankle law on a multi-DoF biped (Sec. 2.4 and 4), the
//! library's [`BipedIto`] wired to topics: its input from `kinematic_state` (every joint)
//! and `cop` (both feet's CoP and normal force), converted in one place
//! ([`biped_input`]); its command on `joint_commands` (through the command gate) with the
//! controller status. One command per stamp that has both inputs (lockstep pairs them by
//! stamp); an input the law rejects holds the previous command and says why. In realtime a
//! silent `kinematic_state` or `cop` hands the robot to the joint hold (joint_hold.rs).

use crate::joint_hold::{Encoders, HoldGains, JointHold};
use crate::joint_output::{retune, CycleReport, JointOutput};
use crate::params::ControllerParams;
use balance_core::controller::{
    BipedInput, BipedIto, BipedItoConfig, Controller, JointPd, PlaneCop, PlaneJoints,
};
use balance_msgs::{CenterOfPressure, Header, KinematicState};
use dds_link::{qos::loop_qos, usage, Input, NodeTask, Poller, RosNode};
use node_runtime::Mode;
use node_runtime::{NodeConfig, ParamSet, Shutdown};
use std::time::{Duration, Instant};

/// The law's configuration from the node's parameters.
fn law_config(p: &ControllerParams) -> BipedItoConfig {
    let plane = |joints: &[String], sign: f64| PlaneJoints {
        joints: joints.to_vec(),
        sign,
    };
    BipedItoConfig {
        planes: [
            plane(&p.ankle_biped.pitch_joints, p.ankle_biped.pitch_sign),
            plane(&p.ankle_biped.roll_joints, p.ankle_biped.roll_sign),
        ],
        law: balance_core::ito_law::ItoLaw::new(p.gains()),
        hold: hold_pd(p),
        hold_time: p.ankle_biped.hold_time,
        foot_half_length: p.model.foot_half_length,
        torque_limit: p.torque_limit,
    }
}

fn hold_pd(p: &ControllerParams) -> JointPd {
    JointPd {
        kp: p.ankle_biped.hold_kp,
        kd: p.ankle_biped.hold_kd,
    }
}

/// The one conversion of the two messages into the law's input (validated messages:
/// kinematic_state's arrays are as long as its joint names). Reuses `input`'s buffers.
fn biped_input(k: &KinematicState, c: &CenterOfPressure, input: &mut BipedInput) {
    input.positions.clear();
    input.positions.extend_from_slice(&k.joint_positions);
    input.velocities.clear();
    input.velocities.extend_from_slice(&k.joint_velocities);
    input.cop = Some(if c.valid {
        Ok(PlaneCop {
            x: c.cop.x,
            y: c.cop.y,
            normal_force: c.normal_force,
        })
    } else {
        Err(c.reason.clone())
    });
}

/// Each plane's integral, for the status (zeros before the first cycle).
fn integrators(law: &Option<BipedIto>) -> Vec<f64> {
    law.as_ref()
        .map_or([0.0; 2], BipedIto::integrators)
        .to_vec()
}

struct Biped {
    p: ControllerParams,
    /// The law, bound to the joints of the first kinematic_state (rebound when they change).
    law: Option<BipedIto>,
    input: BipedInput,
    kin: Option<KinematicState>,
    /// When `kin` was sent (its DDS source timestamp), for the status's loop latency.
    kin_sent: Option<i64>,
    cop: Option<CenterOfPressure>,
    last_stamp: Option<u64>,
    out: JointOutput,
}

impl Biped {
    /// The law's efforts for `k` and `c` (every joint of `k`), or why not.
    fn efforts(&mut self, k: &KinematicState, c: &CenterOfPressure) -> Result<Vec<f64>, String> {
        let law = match &mut self.law {
            Some(law) if law.joint_names() == k.joint_names.as_slice() => law,
            Some(law) => {
                law.bind(&k.joint_names).map_err(|e| e.to_string())?;
                law
            }
            None => self.law.insert(
                BipedIto::new(law_config(&self.p), &k.joint_names).map_err(|e| e.to_string())?,
            ),
        };
        biped_input(k, c, &mut self.input);
        let t = k.header.stamp.nanos() as f64 * 1e-9;
        let mut effort = Vec::new();
        law.update(t, self.p.control_period, &self.input, &mut effort)
            .map_err(|e| e.to_string())?;
        for takeover in law.take_takeovers() {
            log::info!(
                "plane {}: the law takes over at {:.3} s with theta_d {:.4}",
                takeover.plane,
                takeover.time,
                takeover.theta_d
            );
        }
        Ok(effort)
    }

    /// Takes parameters set at run time into use from the next cycle.
    fn apply_params(&mut self, p: ControllerParams) {
        if let Some(law) = &mut self.law {
            law.retune(p.gains(), hold_pd(&p));
        }
        self.p = p;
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
        let report = CycleReport {
            feedback: self.p.feedback.to_string(),
            state: integrators(&self.law),
            loop_latency: dds_link::seconds_since(self.kin_sent),
            compute: t0.elapsed(),
            contact_names: Vec::new(),
            contact_forces: Vec::new(),
        };
        self.out.send_cycle(header, &k.joint_names, result, report)
    }
}

/// The law between the driver's wake-ups: the inputs, the cycle, the realtime hold.
struct BipedTask {
    b: Biped,
    kin: Input<KinematicState>,
    cop: Input<CenterOfPressure>,
    hold: JointHold,
}

impl NodeTask for BipedTask {
    fn register(&mut self, poller: &mut Poller) -> std::io::Result<()> {
        poller.register(&mut self.kin.sub, 0)?;
        poller.register(&mut self.cop.sub, 1)?;
        self.hold.register(poller, 2)
    }

    fn parameters(&mut self, set: &ParamSet, _changed: &[String]) {
        if let Some(p) = retune(set, &mut self.hold) {
            self.b.apply_params(p);
        }
    }

    fn wake(&mut self) -> anyhow::Result<()> {
        self.b.out.cmd.poll()?;
        loop {
            let mut any = false;
            if let Some(t) = self.cop.take() {
                any = true;
                // A stale notice for a step already measured is not an input.
                if t.msg.replaces(self.b.cop.as_ref()) {
                    self.hold.feed(1);
                    self.b.cop = Some(t.msg);
                    if !self.hold.active() {
                        self.b.try_cycle()?;
                    }
                }
            }
            if let Some(t) = self.kin.take() {
                self.hold.feed(0);
                let stamp = t.msg.header.stamp.nanos();
                if self.b.last_stamp == Some(stamp) {
                    // A re-sent sample (the simulator's step-0 handshake): answer again.
                    if let Some(last) = &self.b.out.last {
                        self.b.out.cmd.send(last.clone())?;
                    }
                }
                self.b.kin = Some(t.msg);
                self.b.kin_sent = t.sent_ns;
                any = true;
                if !self.hold.active() {
                    self.b.try_cycle()?;
                }
            }
            if !any {
                break;
            }
        }
        let law = &self.b.law;
        self.b.out.serve_hold(&mut self.hold, || integrators(law))?;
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
    if p.inputs == crate::params::Inputs::Sensors {
        return Err(usage(
            "inputs: sensors is not available with law: ankle_biped (it reads kinematic_state and cop); use inputs: estimators (ankle_grf and full_body can read the sensors)",
        ));
    }
    if p.ankle_biped.pitch_joints.is_empty() || p.ankle_biped.roll_joints.is_empty() {
        return Err(usage("ankle_biped.pitch_joints and ankle_biped.roll_joints: expected the joints of each plane"));
    }
    log::info!(
        "biped ankle law (Ito 2017 Sec. 2.4): sagittal {:?}, frontal {:?}, K_d {} K_p {} K_f {} ({}), gravity compensation {}, hold until {} s",
        p.ankle_biped.pitch_joints, p.ankle_biped.roll_joints, p.kd, p.kp, p.kf, p.feedback, p.gravity_compensation, p.ankle_biped.hold_time
    );
    let lq = loop_qos(p.loop_qos);
    let kin = Input::new(
        node.subscription::<KinematicState>("kinematic_state", lq.clone())?,
        "kinematic_state",
    );
    let cop = Input::new(
        node.subscription::<CenterOfPressure>("cop", lq.clone())?,
        "cop",
    );
    let b = Biped {
        out: JointOutput::new(&mut node, &p, "ankle_biped")?,
        law: None,
        input: BipedInput::default(),
        kin: None,
        kin_sent: None,
        cop: None,
        last_stamp: None,
        p,
    };
    let hold = JointHold::new(
        &mut node,
        &["kinematic_state", "cop"],
        b.p.watchdog.deadline,
        b.p.watchdog.recover_time,
        if b.p.mode == Mode::Realtime {
            Encoders::Subscribe
        } else {
            Encoders::Off
        },
        loop_qos(b.p.loop_qos),
        HoldGains::from_params(&b.p).map_err(usage)?,
    )?;
    let mut task = BipedTask { b, kin, cop, hold };
    let spun = dds_link::spin(
        &mut node,
        &cfg,
        &shutdown,
        Duration::from_millis(1),
        &mut task,
    )?;
    let BipedTask {
        mut b,
        kin,
        cop,
        hold,
    } = task;
    let mut stats = b.out.report(&hold);
    stats.include(&[], &spun.allocations.counters());
    stats.add("decode_errors", kin.decode_errors() + cop.decode_errors());
    stats.add("refused", kin.refused() + cop.refused());
    stats.finish_with_input(
        "balance_controller",
        &kin.latency,
        "kin_latency",
        cfg.common.stats.as_deref(),
    );
    drop((kin, cop, b, hold));
    drop(node);
    Ok(0)
}
