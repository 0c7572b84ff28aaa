//! The output side the two multi-joint laws (`ankle_biped`, `full_body`) share: the gated
//! `joint_commands`, `controller/status` with the end-to-end figures, the cycle and miss
//! counts, and the previous command an unusable input holds.

use crate::command_gate::CommandGate;
use crate::end_to_end::EndToEnd;
use crate::joint_hold::HoldGains;
use crate::joint_hold::{hold_status, JointHold};
use crate::params::ControllerParams;
use balance_msgs::{ControllerStatus, Header, JointState};
use dds_link::{qos::loop_qos, Publisher, RosNode};
use node_runtime::logging::Repeated;
use node_runtime::{NodeParameters, NodeStats, ParamSet};
use std::time::Duration;

/// A cycle as its law reports it, for the status.
pub struct CycleReport {
    /// `controller/status.feedback`: what the law fed back.
    pub feedback: String,
    /// The law's state for the status (its integrators, or the desired GAF and CoP).
    pub state: Vec<f64>,
    /// From the input's DDS source timestamp to the command [s].
    pub loop_latency: f64,
    pub compute: Duration,
    /// The full-body law's contact points by name and the force each is to apply to the
    /// ground [N] (empty for the other laws).
    pub contact_names: Vec<String>,
    pub contact_forces: Vec<balance_msgs::Vector3>,
}

pub struct JointOutput {
    pub cmd: CommandGate,
    status: Publisher<ControllerStatus>,
    /// The end-to-end figures of the status, from `loop_timing`.
    e2e: EndToEnd,
    pub cycles: u64,
    pub misses: u64,
    /// The joint hold's watchdog trips and recoveries, for the status.
    pub watchdog_counts: (u64, u64),
    /// The last command sent.
    pub last: Option<JointState>,
    bad: Repeated,
    /// The law's compute time per cycle, and the counters, for `--stats`.
    pub stats: NodeStats,
    law: &'static str,
    mode: String,
}

impl JointOutput {
    pub fn new(
        node: &mut RosNode,
        p: &ControllerParams,
        law: &'static str,
    ) -> anyhow::Result<Self> {
        Ok(Self {
            cmd: CommandGate::new(node, loop_qos(p.loop_qos), p.exclusive)?,
            status: node
                .publisher::<ControllerStatus>("controller/status", loop_qos(p.loop_qos))?,
            e2e: EndToEnd::new(node)?,
            cycles: 0,
            misses: 0,
            watchdog_counts: (0, 0),
            last: None,
            bad: Repeated::default(),
            stats: NodeStats::new(&["compute"], &JointHold::COUNTERS),
            law,
            mode: p.mode.to_string(),
        })
    }

    /// Sends the cycle's command for `joints`, stamped `header`: the law's `efforts`, or,
    /// when it had none (`Err`: why), the previous command's efforts (zeros before the
    /// first), counted as a miss and logged once per kind; then the status.
    pub fn send_cycle(
        &mut self,
        header: Header,
        joints: &[String],
        efforts: Result<Vec<f64>, String>,
        report: CycleReport,
    ) -> anyhow::Result<()> {
        self.stats
            .record("compute", report.compute.as_nanos() as u64);
        let (effort, reason) = match efforts {
            Ok(e) => (e, String::new()),
            Err(why) => {
                if let Some(n) = self.bad.hit() {
                    log::error!("unusable input ({n} so far): {why}; holding the previous command");
                }
                self.misses += 1;
                let held = self
                    .last
                    .as_ref()
                    .map(|l| l.effort.clone())
                    .unwrap_or_else(|| vec![0.0; joints.len()]);
                (held, why)
            }
        };
        let command = JointState {
            header: header.clone(),
            name: joints.to_vec(),
            position: vec![],
            velocity: vec![],
            effort: effort.clone(),
        };
        self.cmd.send(command.clone())?;
        self.last = Some(command);
        self.cycles += 1;
        let status = ControllerStatus {
            header,
            mode: self.mode.clone(),
            law: self.law.into(),
            feedback: report.feedback,
            watchdog_state: if reason.is_empty() {
                "ok".into()
            } else {
                "tripped".into()
            },
            watchdog_reason: reason,
            safe_mode: false,
            integrator_state: report.state,
            effort,
            loop_latency: report.loop_latency,
            compute_time: report.compute.as_secs_f64(),
            cycles: self.cycles,
            deadline_misses: self.misses,
            watchdog_trips: self.watchdog_counts.0,
            watchdog_recoveries: self.watchdog_counts.1,
            contact_names: report.contact_names,
            desired_contact_forces: report.contact_forces,
            ..Default::default()
        };
        self.e2e.publish(&self.status, self.cmd.stamped(status))?;
        Ok(())
    }

    /// Sends the joint hold's command (a miss) and a status that says so.
    fn send_hold(
        &mut self,
        command: JointState,
        hold: &JointHold,
        state: Vec<f64>,
    ) -> anyhow::Result<()> {
        self.misses += 1;
        self.cycles += 1;
        let status = hold_status(
            &command,
            &self.mode,
            self.law,
            hold,
            state,
            self.cycles,
            self.misses,
        );
        self.cmd.send(command)?;
        self.e2e.publish(&self.status, self.cmd.stamped(status))?;
        Ok(())
    }

    /// The realtime joint hold's turn after the inputs were taken: its command, when it
    /// acts, with `state` for the status; and its watchdog counts for the next status.
    pub fn serve_hold(
        &mut self,
        hold: &mut JointHold,
        state: impl FnOnce() -> Vec<f64>,
    ) -> anyhow::Result<()> {
        if let Some(command) = hold.poll(self.last.as_ref()) {
            self.send_hold(command, hold, state())?;
        }
        self.watchdog_counts = hold.counts();
        Ok(())
    }

    /// The counters into `--stats`, with the hold's and the command gate's.
    pub fn report(&mut self, hold: &JointHold) -> NodeStats {
        let mut stats = std::mem::replace(&mut self.stats, NodeStats::new(&[], &[]));
        hold.report(&mut stats, self.cycles, self.misses);
        self.cmd.report(&mut stats);
        stats
    }
}

/// Parameters set at run time, for a multi-joint law: the new parameters, with the joint
/// hold's gains taken into use (kept, and said, when they cannot be); `None` (said) when
/// the set cannot be used at all.
pub fn retune(set: &ParamSet, hold: &mut JointHold) -> Option<ControllerParams> {
    match ControllerParams::from_set(set) {
        Ok(p) => {
            match HoldGains::from_params(&p) {
                Ok(g) => hold.gains = g,
                Err(e) => log::error!("safe mode keeps its gains: {e}"),
            }
            Some(p)
        }
        Err(e) => {
            log::error!("parameters set at run time cannot be used: {e}");
            None
        }
    }
}
