//! The safe mode of the multi-DoF laws (`ankle_biped`, `full_body`) in realtime: when an
//! estimator's output is older than `watchdog.deadline`, the controller stops its law and
//! holds the posture where it tripped from the raw encoders (`joint_states`, which need no
//! estimator): per joint `tau = tau_hold + K_p (q_hold - q) - K_d q'`, `tau_hold` the
//! last command the law gave, so entering the hold causes no jump. The gains are per joint
//! ([`HoldGains`]): a joint of small inertia needs small ones, because the hold's command
//! is held between samples and reaches the robot late (see `HoldGains`). It says so in the log
//! and in `controller/status` (watchdog tripped, the reason, safe_mode), and gives the
//! robot back to the law when every input is fresh again. In lockstep the simulator waits
//! for each command, so there is no silent input to guard against.

use crate::trip_log::TripLog;
use balance_core::watchdog::{Transition, Watchdog, WatchdogState};
use balance_msgs::{ControllerStatus, JointState};
use dds_link::{Input, Poller, RosNode};
use node_runtime::logging::Repeated;
use node_runtime::NodeStats;
use std::time::Instant;

/// The hold's gains: `safe.kp` and `safe.kd` for every joint, except the joints named in
/// `safe.joints`, which take theirs from `safe.kp_values` and `safe.kd_values`.
///
/// Why per joint: a PD command is held until the next one, and arrives late when the
/// controller is descheduled. For a joint of inertia `I` whose command is refreshed every
/// `T` seconds, the damping term removes `K_d T / I` of the velocity per refresh: at 2 the
/// loop is unstable (the velocity overshoots and grows), and `K_p T^2 / I` similarly bounds
/// the stiffness. The CB humanoid's shoulder yaw (the arm about its own axis) has
/// `I = 0.0054 kg m^2`; with the legs' `K_d = 10` that is 1.9 at `T = 1 ms`, already at
/// the edge: a controller stalled 4 ms in every 12 ms shook that arm through 2.7 rad while
/// the legs held (the CI machine showed the same, 0.54 rad).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HoldGains {
    pub kp: f64,
    pub kd: f64,
    joints: Vec<String>,
    kp_values: Vec<f64>,
    kd_values: Vec<f64>,
}

impl HoldGains {
    /// The default gains `kp`, `kd`, and one pair per joint named in `joints`; an error
    /// naming the parameters when the lists' lengths differ.
    pub fn new(
        kp: f64,
        kd: f64,
        joints: Vec<String>,
        kp_values: Vec<f64>,
        kd_values: Vec<f64>,
    ) -> Result<Self, String> {
        if joints.len() != kp_values.len() || joints.len() != kd_values.len() {
            return Err(format!(
                "safe.joints has {} names, safe.kp_values {} and safe.kd_values {} values: expected one value of each per name",
                joints.len(),
                kp_values.len(),
                kd_values.len()
            ));
        }
        Ok(Self {
            kp,
            kd,
            joints,
            kp_values,
            kd_values,
        })
    }

    /// The gains of the controller's `safe.*` parameters.
    pub fn from_params(p: &crate::params::ControllerParams) -> Result<Self, String> {
        Self::new(
            p.safe.kp,
            p.safe.kd,
            p.safe.joints.clone(),
            p.safe.kp_values.clone(),
            p.safe.kd_values.clone(),
        )
    }

    /// (K_p, K_d) of `joint`.
    pub fn of(&self, joint: &str) -> (f64, f64) {
        match self.joints.iter().position(|j| j == joint) {
            Some(i) => (
                self.kp_values.get(i).copied().unwrap_or(self.kp),
                self.kd_values.get(i).copied().unwrap_or(self.kd),
            ),
            None => (self.kp, self.kd),
        }
    }

    /// How many joints have gains of their own.
    pub fn own(&self) -> usize {
        self.joints.len()
    }
}

/// The posture and torques held.
struct Hold {
    names: Vec<String>,
    q: Vec<f64>,
    tau: Vec<f64>,
}

/// Where the hold's encoder samples come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoders {
    /// No hold (lockstep: the guard is off).
    Off,
    /// Its own `joint_states` subscription.
    Subscribe,
    /// The law's, passed on with [`JointHold::encoder`] (a law that reads `joint_states`
    /// itself: one reader of the topic, not two).
    Fed,
}

/// The watchdog over the law's inputs and the joint hold it falls back to.
pub struct JointHold {
    watchdog: Watchdog,
    epoch: Instant,
    /// The hold's own subscription (`Encoders::Subscribe`).
    joints: Option<Input<JointState>>,
    /// `Encoders::Fed`: the law passes its samples on.
    fed: bool,
    /// With `fed`: a sample came since the last check.
    fed_fresh: bool,
    newest: Option<JointState>,
    hold: Option<Hold>,
    reason: String,
    /// The input the hold is about now (`Watchdog::late_input`).
    late: Option<String>,
    /// How often the late input changed while the hold was on (logged sparingly).
    switches: Repeated,
    /// Trips and recoveries in the log.
    trip_log: TripLog,
    pub gains: HoldGains,
}

impl JointHold {
    /// Guards `inputs` (watchdog input names, fed by index with [`JointHold::feed`]) with
    /// `deadline_s` and, after a trip, `recover_s` of fresh inputs before the law resumes;
    /// `encoders`: where the hold's `joint_states` come from (`Off`: the guard is off).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        node: &mut RosNode,
        inputs: &[&str],
        deadline_s: f64,
        recover_s: f64,
        encoders: Encoders,
        qos: dds_link::Qos,
        gains: HoldGains,
    ) -> Result<Self, dds_link::LinkError> {
        let joints = if encoders == Encoders::Subscribe {
            Some(Input::new(
                node.subscription::<JointState>("joint_states", qos)?,
                "joint_states",
            ))
        } else {
            None
        };
        Ok(Self {
            watchdog: Watchdog::new((deadline_s * 1e9) as u64, (recover_s * 1e9) as u64, inputs),
            epoch: Instant::now(),
            joints,
            fed: encoders == Encoders::Fed,
            fed_fresh: false,
            newest: None,
            hold: None,
            reason: String::new(),
            late: None,
            switches: Repeated::default(),
            trip_log: TripLog::default(),
            gains,
        })
    }

    /// Registers the encoder subscription (if any) with `poller` under `token`.
    pub fn register(&mut self, poller: &mut Poller, token: usize) -> std::io::Result<()> {
        match &mut self.joints {
            Some(j) => poller.register(&mut j.sub, token),
            None => Ok(()),
        }
    }

    /// Input `i` arrived now.
    pub fn feed(&mut self, i: usize) {
        let now = self.epoch.elapsed().as_nanos() as u64;
        self.watchdog.feed(i, now);
    }

    /// An encoder sample the law took (`Encoders::Fed`; otherwise ignored).
    pub fn encoder(&mut self, js: &JointState) {
        if self.fed {
            self.newest = Some(js.clone());
            self.fed_fresh = true;
        }
    }

    /// Whether the hold is on (the law must not command).
    pub fn active(&self) -> bool {
        self.hold.is_some()
    }

    /// Why the hold is on.
    pub fn reason(&self) -> &str {
        &self.reason
    }

    /// The watchdog's trips and recoveries so far.
    pub fn counts(&self) -> (u64, u64) {
        (self.watchdog.trips, self.watchdog.recoveries)
    }

    /// The counters of a law guarded by the hold, for its `NodeStats`.
    pub const COUNTERS: [&'static str; 7] = [
        "cycles",
        "watchdog_trips",
        "watchdog_recoveries",
        "decode_errors",
        "refused",
        "commands_withheld",
        "other_writers_seen",
    ];

    /// At exit: the law's `cycles` (of them `held` by the hold) and the watchdog's trips
    /// and recoveries into `stats` and the closing log line.
    pub fn report(&self, stats: &mut NodeStats, cycles: u64, held: u64) {
        let (trips, recoveries) = self.counts();
        stats.add("cycles", cycles);
        stats.add("watchdog_trips", trips);
        stats.add("watchdog_recoveries", recoveries);
        log::info!(
            "stopping after {cycles} cycles, {held} in safe mode, {trips} watchdog trips, {recoveries} recoveries"
        );
    }

    /// Checks the deadlines and takes the encoder samples. Entering the hold keeps
    /// `last_command` (the law's newest) as the torque held; leaving it logs. Returns the
    /// hold's command for the newest encoder sample when the hold is on and one came.
    pub fn poll(&mut self, last_command: Option<&JointState>) -> Option<JointState> {
        let fresh = match self.joints.as_mut() {
            Some(joints) => {
                let mut fresh = false;
                while let Some(t) = joints.take() {
                    self.newest = Some(t.msg);
                    fresh = true;
                }
                fresh
            }
            None if self.fed => std::mem::take(&mut self.fed_fresh),
            None => return None,
        };
        let now = self.epoch.elapsed().as_nanos() as u64;
        self.decide(now, fresh, last_command)
    }

    /// The hold's state machine for a watchdog check at `now` [ns since `epoch`]: enter
    /// (with `last_command`'s torques), go on (saying so when another input is the late
    /// one), or leave. `fresh`: an encoder sample came since the last check. Returns the
    /// hold's command, as [`JointHold::poll`].
    fn decide(
        &mut self,
        now: u64,
        mut fresh: bool,
        last_command: Option<&JointState>,
    ) -> Option<JointState> {
        let change = self.watchdog.check(now);
        match self.watchdog.state().clone() {
            WatchdogState::Ok => {
                if self.hold.take().is_some() {
                    self.trip_log.note(change, &self.watchdog, String::new);
                    self.reason.clear();
                    self.late = None;
                }
                None
            }
            WatchdogState::Tripped(why) => {
                if self.hold.is_none() {
                    let js = self.newest.as_ref()?;
                    let (names, q) = (js.name.clone(), js.position.clone());
                    let tau = names
                        .iter()
                        .map(|n| {
                            last_command
                                .and_then(|c| {
                                    c.name
                                        .iter()
                                        .position(|m| m == n)
                                        .and_then(|i| c.effort.get(i).copied())
                                })
                                .unwrap_or(0.0)
                        })
                        .collect();
                    // Logged here, not at the trip: with no encoder sample yet there is
                    // no hold to enter, and the trip is noted once the hold starts.
                    let (kp, kd, own) = (self.gains.kp, self.gains.kd, self.gains.own());
                    let count = names.len();
                    self.trip_log.note(Transition::Tripped, &self.watchdog, || {
                        format!("holding the posture of {count} joints from joint_states (K_p {kp}, K_d {kd}; {own} joints with gains of their own) on the last command")
                    });
                    self.hold = Some(Hold { names, q, tau });
                    fresh = true;
                } else if self.watchdog.late_input().is_some()
                    && self.watchdog.late_input() != self.late.as_deref()
                {
                    // Another input is now the late one (e.g. a cop delayed for a moment
                    // tripped it, and the input that is really gone keeps it on).
                    if let Some(n) = self.switches.hit() {
                        log::warn!(
                            "watchdog: {why}; safe mode continues (the late input changed {n} times)"
                        );
                    }
                }
                self.reason = why;
                if let Some(late) = self.watchdog.late_input() {
                    self.late = Some(late.to_string());
                }
                let (hold, js) = (self.hold.as_ref()?, self.newest.as_ref()?);
                if !fresh {
                    return None;
                }
                Some(JointState {
                    header: js.header.clone(),
                    name: hold.names.clone(),
                    position: vec![],
                    velocity: vec![],
                    effort: torques(hold, js, &self.gains),
                })
            }
        }
    }
}

/// The status of a cycle the hold commanded (`command`): watchdog tripped with the hold's
/// reason and counts, safe mode, feedback `safe_hold`.
pub fn hold_status(
    command: &JointState,
    mode: &str,
    law: &str,
    hold: &JointHold,
    integrator_state: Vec<f64>,
    cycles: u64,
    misses: u64,
) -> ControllerStatus {
    ControllerStatus {
        header: command.header.clone(),
        mode: mode.to_string(),
        law: law.to_string(),
        feedback: "safe_hold".into(),
        watchdog_state: "tripped".into(),
        watchdog_reason: hold.reason().to_string(),
        safe_mode: true,
        integrator_state,
        effort: command.effort.clone(),
        loop_latency: f64::NAN,
        compute_time: 0.0,
        cycles,
        deadline_misses: misses,
        watchdog_trips: hold.watchdog.trips,
        watchdog_recoveries: hold.watchdog.recoveries,
        ..Default::default()
    }
}

/// The hold's torques for the encoder sample `js`; a joint missing from it, or with a
/// non-finite reading, gets the held torque alone.
fn torques(hold: &Hold, js: &JointState, gains: &HoldGains) -> Vec<f64> {
    // `tau` has one entry per name (made from them); `q` is the sample's positions, which
    // may be fewer (sensor_msgs/JointState allows an empty position array): a joint
    // without a held position gets the held torque alone.
    hold.names
        .iter()
        .zip(&hold.tau)
        .enumerate()
        .map(|(i, (n, &tau))| {
            let j = js.name.iter().position(|m| m == n);
            let q = j.and_then(|j| js.position.get(j)).copied();
            let v = j.and_then(|j| js.velocity.get(j)).copied().unwrap_or(0.0);
            match (q, hold.q.get(i)) {
                (Some(q), Some(&q_hold)) if q.is_finite() && v.is_finite() => {
                    let (kp, kd) = gains.of(n);
                    tau + kp * (q_hold - q) - kd * v
                }
                _ => tau,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hold_pulls_back_to_its_posture_on_top_of_the_held_torque() {
        let hold = Hold {
            names: vec!["a".into(), "b".into()],
            q: vec![0.1, -0.2],
            tau: vec![1.0, 2.0],
        };
        let js = JointState {
            name: vec!["b".into(), "a".into()],
            position: vec![-0.1, 0.1],
            velocity: vec![0.5, 0.0],
            ..Default::default()
        };
        let gains = HoldGains::new(10.0, 2.0, vec![], vec![], vec![]).unwrap();
        let t = torques(&hold, &js, &gains);
        assert!(
            (t[0] - 1.0).abs() < 1e-12,
            "at its posture, at rest: the held torque"
        );
        assert!((t[1] - (2.0 + 10.0 * -0.1 - 2.0 * 0.5)).abs() < 1e-12);
        let missing = JointState {
            name: vec!["a".into()],
            position: vec![f64::NAN],
            velocity: vec![0.0],
            ..Default::default()
        };
        assert_eq!(torques(&hold, &missing, &gains), vec![1.0, 2.0]);
        // Joint b with gains of its own, a with the defaults.
        let own = HoldGains::new(10.0, 2.0, vec!["b".into()], vec![3.0], vec![0.25]).unwrap();
        let t = torques(&hold, &js, &own);
        assert!((t[0] - 1.0).abs() < 1e-12);
        assert!((t[1] - (2.0 + 3.0 * -0.1 - 0.25 * 0.5)).abs() < 1e-12);
    }

    #[test]
    fn a_hold_entered_on_a_sample_without_positions_holds_the_torque_alone() {
        // sensor_msgs/JointState may carry names without positions; the hold then has no
        // posture to pull back to (this indexed past the end before).
        let hold = Hold {
            names: vec!["a".into(), "b".into()],
            q: vec![],
            tau: vec![1.0, 2.0],
        };
        let js = JointState {
            name: vec!["a".into(), "b".into()],
            position: vec![0.3, 0.4],
            velocity: vec![0.0, 0.0],
            ..Default::default()
        };
        let gains = HoldGains::new(10.0, 2.0, vec![], vec![], vec![]).unwrap();
        assert_eq!(torques(&hold, &js, &gains), vec![1.0, 2.0]);
    }

    #[test]
    fn gain_lists_of_other_lengths_are_refused_naming_the_parameters() {
        let e = HoldGains::new(1.0, 1.0, vec!["a".into()], vec![1.0, 2.0], vec![1.0]).unwrap_err();
        assert!(
            e.contains("safe.joints has 1 names, safe.kp_values 2"),
            "{e}"
        );
    }

    /// A hold over inputs `kinematic_state` and `cop` (5 ms deadline) with an encoder
    /// sample of joints `a`, `b` at rest at (0.1, −0.2).
    fn hold_over_two_inputs() -> JointHold {
        JointHold {
            watchdog: Watchdog::new(5_000_000, 0, &["kinematic_state", "cop"]),
            epoch: Instant::now(),
            joints: None,
            fed: true,
            fed_fresh: false,
            newest: Some(JointState {
                name: vec!["a".into(), "b".into()],
                position: vec![0.1, -0.2],
                velocity: vec![0.0, 0.0],
                ..Default::default()
            }),
            hold: None,
            reason: String::new(),
            late: None,
            switches: Repeated::default(),
            trip_log: TripLog::default(),
            gains: HoldGains::new(10.0, 1.0, vec![], vec![], vec![]).unwrap(),
        }
    }

    #[test]
    fn the_hold_enters_names_the_late_input_as_it_changes_and_leaves() {
        let ms = 1_000_000;
        let mut h = hold_over_two_inputs();
        let law = JointState {
            name: vec!["b".into(), "a".into()],
            effort: vec![2.0, 1.0],
            ..Default::default()
        };
        h.watchdog.feed(0, 0);
        h.watchdog.feed(1, 0);
        assert_eq!(
            h.decide(ms, true, Some(&law)),
            None,
            "fresh inputs: the law"
        );
        assert!(!h.active());
        // A cop 6 ms late trips it: the hold starts on the law's last torques.
        h.watchdog.feed(0, 5 * ms);
        let c = h
            .decide(6 * ms, true, Some(&law))
            .expect("the hold's command");
        assert!(
            h.active() && h.reason().starts_with("cop older"),
            "{}",
            h.reason()
        );
        assert_eq!(c.name, vec!["a".to_string(), "b".to_string()]);
        assert_eq!(c.effort, vec![1.0, 2.0]);
        // The cop is back, kinematic_state is now the late one: the hold goes on, and the
        // change is counted (and logged).
        h.watchdog.feed(1, 7 * ms);
        assert!(h.decide(12 * ms, true, Some(&law)).is_some());
        assert!(h.active());
        assert!(
            h.reason().starts_with("kinematic_state older"),
            "{}",
            h.reason()
        );
        assert_eq!(h.switches.count(), 1);
        // Still kinematic_state, later: no new change.
        h.watchdog.feed(1, 12 * ms);
        h.decide(14 * ms, false, Some(&law));
        assert_eq!(h.switches.count(), 1);
        assert_eq!(
            h.decide(14 * ms, false, Some(&law)),
            None,
            "no new encoder sample"
        );
        // Both fresh again: the law resumes.
        h.watchdog.feed(0, 15 * ms);
        h.watchdog.feed(1, 15 * ms);
        assert_eq!(h.decide(16 * ms, true, Some(&law)), None);
        assert!(!h.active() && h.reason().is_empty());
    }
}
