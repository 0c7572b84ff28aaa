//! The time series of one recorded run, decoded from its bag: the simulator's ground
//! truth (θ, F_H, F_T, CoP, disturbance), the commanded ankle torque and the controller's
//! watchdog state. Times are the messages' stamps (simulated time) in seconds; step 0,
//! which the lockstep handshake may send more than once, appears once.

use crate::ReportError;
use balance_msgs::{cdr, ControllerStatus, GroundTruth, JointState, RosMessage, Time};
use std::collections::BTreeMap;
use std::path::Path;

/// One sample of the simulator's ground truth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthSample {
    pub t: f64,
    pub theta: f64,
    pub heel: f64,
    pub toe: f64,
    pub cop: f64,
    pub slope: f64,
    pub force_x: f64,
    pub force_y: f64,
    pub fell: bool,
}

/// A change of the controller's watchdog state.
#[derive(Debug, Clone, PartialEq)]
pub struct WatchdogEvent {
    pub t: f64,
    pub state: String,
    pub reason: String,
}

/// A recorded run.
#[derive(Debug, Clone)]
pub struct Run {
    pub label: String,
    pub truth: Vec<TruthSample>,
    /// (t, commanded ankle torque [N m]) from /joint_commands.
    pub torque: Vec<(f64, f64)>,
    pub watchdog: Vec<WatchdogEvent>,
}

/// A stamp in seconds.
pub(crate) fn seconds(t: &Time) -> f64 {
    f64::from(t.sec) + f64::from(t.nanosec) * 1e-9
}

/// A stamp as an ordering key in nanoseconds (step 0 re-sent by the handshake maps to one).
pub(crate) fn stamp_key(t: &Time) -> u64 {
    u64::from(t.sec as u32) * 1_000_000_000 + u64::from(t.nanosec)
}

/// A time [s] as the key that joins series of one stamp (whole microseconds).
pub(crate) fn time_key(t: f64) -> i64 {
    (t * 1e6).round() as i64
}

/// A storage error of the bag in `dir`, with its path.
pub(crate) fn bag_error(dir: &Path, e: ReportError) -> ReportError {
    match e {
        ReportError::Storage(b) => ReportError::Bag {
            path: dir.display().to_string(),
            message: b.to_string(),
        },
        other => other,
    }
}

/// The intervals [t0, t1] over which `(t, on)` samples are on.
pub(crate) fn intervals(samples: impl Iterator<Item = (f64, bool)>) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut open: Option<f64> = None;
    let mut last = None;
    for (t, on) in samples {
        match (on, open) {
            (true, None) => open = Some(t),
            (false, Some(t0)) => {
                out.push((t0, t));
                open = None;
            }
            _ => {}
        }
        last = Some(t);
    }
    if let (Some(t0), Some(t1)) = (open, last) {
        out.push((t0, t1));
    }
    out
}

pub(crate) fn decode<T: RosMessage>(topic: &str, data: &[u8]) -> Result<T, ReportError> {
    cdr::decode(data).map_err(|e| ReportError::Decode {
        topic: topic.to_string(),
        message: e.to_string(),
    })
}

impl Run {
    /// Reads the run recorded in the bag directory `dir`.
    pub fn load(dir: &Path, label: &str) -> Result<Self, ReportError> {
        let mut truth = BTreeMap::new();
        let mut torque = BTreeMap::new();
        let mut status: BTreeMap<u64, (String, String)> = BTreeMap::new();
        let key = stamp_key;
        rosbag::for_each_message(dir, |m| {
            match (m.topic, m.type_name) {
                ("/sim/ground_truth", GroundTruth::TYPE_NAME) => {
                    let g: GroundTruth = decode(m.topic, m.data)?;
                    truth.insert(
                        key(&g.header.stamp),
                        TruthSample {
                            t: seconds(&g.header.stamp),
                            theta: g.theta,
                            heel: g.heel_force,
                            toe: g.toe_force,
                            cop: g.cop,
                            slope: g.slope,
                            force_x: g.disturbance_force_x,
                            force_y: g.disturbance_force_y,
                            fell: g.fell,
                        },
                    );
                }
                ("/joint_commands", JointState::TYPE_NAME) => {
                    let j: JointState = decode(m.topic, m.data)?;
                    if let Some(&e) = j.effort.first() {
                        torque.insert(key(&j.header.stamp), (seconds(&j.header.stamp), e));
                    }
                }
                ("/controller/status", ControllerStatus::TYPE_NAME) => {
                    let s: ControllerStatus = decode(m.topic, m.data)?;
                    status.insert(key(&s.header.stamp), (s.watchdog_state, s.watchdog_reason));
                }
                _ => {}
            }
            Ok::<(), ReportError>(())
        })
        .map_err(|e| bag_error(dir, e))?;
        if truth.is_empty() {
            return Err(ReportError::NoTruth(dir.display().to_string()));
        }
        let mut watchdog: Vec<WatchdogEvent> = Vec::new();
        let mut last: Option<&String> = None;
        for (k, (state, reason)) in &status {
            if last != Some(state) {
                if last.is_some() {
                    watchdog.push(WatchdogEvent {
                        t: *k as f64 * 1e-9,
                        state: state.clone(),
                        reason: reason.clone(),
                    });
                }
                last = Some(state);
            }
        }
        Ok(Self {
            label: label.to_string(),
            truth: truth.into_values().collect(),
            torque: torque.into_values().collect(),
            watchdog,
        })
    }

    /// The intervals [t0, t1] during which a disturbance acts (slope or force non-zero).
    pub fn disturbance_intervals(&self) -> Vec<(f64, f64)> {
        intervals(
            self.truth
                .iter()
                .map(|s| (s.t, s.slope != 0.0 || s.force_x != 0.0 || s.force_y != 0.0)),
        )
    }
}
