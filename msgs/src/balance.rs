//! Our own messages, `balance_msgs/msg/*` (definitions in `msgs/msg/`).

use crate::ros_message;
use crate::standard::{Header, Point, Quaternion, Vector3};

ros_message! {
    /// One load cell: configured name and vertical force [N].
    pub struct LoadCell = "balance_msgs/msg/LoadCell", "../msg/LoadCell.msg", deps [] {
        pub name: String,
        pub force: f64,
    }
}

ros_message! {
    /// All load cells sampled at `header.stamp`.
    pub struct LoadCellArray = "balance_msgs/msg/LoadCellArray", "../msg/LoadCellArray.msg", deps [Header, LoadCell] {
        pub header: Header,
        pub cells: Vec<LoadCell>,
    }
}

ros_message! {
    /// Centre of pressure, total and per foot (Ito 2017 eq. 16); `valid` false with a reason
    /// when it cannot be computed.
    pub struct CenterOfPressure = "balance_msgs/msg/CenterOfPressure", "../msg/CenterOfPressure.msg", deps [Header, Point] {
        pub header: Header,
        pub valid: bool,
        pub reason: String,
        pub cop: Point,
        pub normal_force: f64,
        pub foot_names: Vec<String>,
        pub foot_cop: Vec<Point>,
        pub foot_normal_force: Vec<f64>,
        pub foot_contact: Vec<bool>,
    }
}

/// Whether a CoP sample (its stamp, its validity) should replace the one a consumer holds.
/// Not when it is invalid and carries the stamp of a valid sample already held: that is the
/// CoP estimator's stale notice (`stale_timeout`), stamped with the last load-cell sample to
/// say nothing came after it. It does not retract that sample; letting it would make a
/// lockstep step's input depend on how long a peer was descheduled.
pub fn cop_replaces(stamp: u64, valid: bool, held: Option<(u64, bool)>) -> bool {
    valid || held.is_none_or(|(s, v)| s != stamp || !v)
}

impl CenterOfPressure {
    /// [`cop_replaces`] for a held message.
    pub fn replaces(&self, held: Option<&CenterOfPressure>) -> bool {
        cop_replaces(
            self.header.stamp.nanos(),
            self.valid,
            held.map(|h| (h.header.stamp.nanos(), h.valid)),
        )
    }
}

ros_message! {
    /// Kinematic state: CoM, joint state, contact points and their Jacobians (Hyon 2007 eq. 28).
    pub struct KinematicState = "balance_msgs/msg/KinematicState", "../msg/KinematicState.msg", deps [Header, Point, Quaternion, Vector3] {
        pub header: Header,
        pub floating_base: bool,
        pub base_position: Point,
        pub base_orientation: Quaternion,
        pub base_linear_velocity: Vector3,
        pub base_angular_velocity: Vector3,
        pub com: Point,
        pub com_velocity: Vector3,
        pub joint_names: Vec<String>,
        pub joint_positions: Vec<f64>,
        pub joint_velocities: Vec<f64>,
        pub jacobian_columns: u32,
        pub com_jacobian: Vec<f64>,
        pub contact_names: Vec<String>,
        pub contact_active: Vec<bool>,
        pub contact_positions: Vec<Point>,
        pub contact_jacobians: Vec<f64>,
        pub task_names: Vec<String>,
        pub task_positions: Vec<Point>,
        pub task_velocities: Vec<Vector3>,
        pub task_jacobians: Vec<f64>,
    }
}

ros_message! {
    /// Controller status: mode, law, watchdog, integrator state and loop timing.
    pub struct ControllerStatus = "balance_msgs/msg/ControllerStatus", "../msg/ControllerStatus.msg", deps [Header, Vector3] {
        pub header: Header,
        pub mode: String,
        pub law: String,
        pub feedback: String,
        pub watchdog_state: String,
        pub watchdog_reason: String,
        pub safe_mode: bool,
        pub integrator_state: Vec<f64>,
        pub effort: Vec<f64>,
        pub loop_latency: f64,
        pub compute_time: f64,
        pub cycles: u64,
        pub deadline_misses: u64,
        pub watchdog_trips: u64,
        pub watchdog_recoveries: u64,
        pub end_to_end_latency: f64,
        pub end_to_end_deadline_misses: u64,
        pub end_to_end_steps: u64,
        pub command_state: String,
        pub other_commanders: Vec<String>,
        pub contact_names: Vec<String>,
        pub desired_contact_forces: Vec<Vector3>,
    }
}

ros_message! {
    /// The robot side's commander: the node and writer of `joint_commands` it obeys.
    pub struct Commander = "balance_msgs/msg/Commander", "../msg/Commander.msg", deps [Header] {
        pub header: Header,
        pub node: String,
        pub writer_guid: String,
        pub handovers: u64,
        pub intruders: u64,
        pub refused_samples: u64,
    }
}

impl Commander {
    /// The writer obeyed, parsed from `writer_guid` (`None` when empty or malformed).
    pub fn writer(&self) -> Option<[u8; 16]> {
        parse_guid(&self.writer_guid)
    }
}

/// A DDS GUID as rustdds prints it (`{prefix:24 hex}|{entity id:8 hex}`) back to its bytes.
pub fn parse_guid(s: &str) -> Option<[u8; 16]> {
    let (prefix, entity) = s.split_once('|')?;
    if prefix.len() != 24 || entity.len() != 8 {
        return None;
    }
    let mut out = [0u8; 16];
    let digits = prefix
        .as_bytes()
        .chunks(2)
        .chain(entity.as_bytes().chunks(2));
    for (o, pair) in out.iter_mut().zip(digits) {
        *o = u8::from_str_radix(std::str::from_utf8(pair).ok()?, 16).ok()?;
    }
    Some(out)
}

ros_message! {
    /// The loop's timing where the commands arrive (sim_robot's `loop_timing`): what the
    /// controller status reports end to end.
    pub struct LoopTiming = "balance_msgs/msg/LoopTiming", "../msg/LoopTiming.msg", deps [Header] {
        pub header: Header,
        pub loop_latency: f64,
        pub loop_latency_max: f64,
        pub steps: u64,
        pub deadline_misses: u64,
    }
}

ros_message! {
    /// Simulator ground truth: disturbance, true state and contact, fell flag.
    pub struct GroundTruth = "balance_msgs/msg/GroundTruth", "../msg/GroundTruth.msg", deps [Header] {
        pub header: Header,
        pub disturbance_force_x: f64,
        pub disturbance_force_y: f64,
        pub slope: f64,
        pub theta: f64,
        pub theta_dot: f64,
        pub heel_force: f64,
        pub toe_force: f64,
        pub cop: f64,
        pub foot_angle: f64,
        pub contact_state: String,
        pub fell: bool,
        pub loop_latency: f64,
        pub deadline_misses: u64,
    }
}

ros_message! {
    /// Simulator ground truth of a floating-base robot: base pose and twist, CoM, slope,
    /// contact forces, pushes, fell flag.
    pub struct RobotGroundTruth = "balance_msgs/msg/RobotGroundTruth", "../msg/RobotGroundTruth.msg", deps [Header, Point, Quaternion, Vector3] {
        pub header: Header,
        pub base_position: Point,
        pub base_orientation: Quaternion,
        pub base_linear_velocity: Vector3,
        pub base_angular_velocity: Vector3,
        pub com: Point,
        pub com_velocity: Vector3,
        pub slope_pitch: f64,
        pub slope_roll: f64,
        pub contact_names: Vec<String>,
        pub contact_forces: Vec<Vector3>,
        pub contact_active: Vec<bool>,
        pub contact_sliding: Vec<bool>,
        pub push_force: Vector3,
        pub fell: bool,
        pub loop_latency: f64,
        pub deadline_misses: u64,
    }
}

#[cfg(test)]
mod tests {
    use super::cop_replaces;

    #[test]
    fn a_stale_notice_does_not_retract_the_sample_it_follows() {
        // Nothing held yet: anything is taken.
        assert!(cop_replaces(5, false, None));
        // An invalid CoP of the valid one's stamp (the stale notice): kept out.
        assert!(!cop_replaces(5, false, Some((5, true))));
        // A valid CoP always replaces; an invalid one of a new step does (a real fault).
        assert!(cop_replaces(5, true, Some((5, false))));
        assert!(cop_replaces(6, false, Some((5, true))));
        // A second notice after a first: replaces it (the reason's elapsed time grows).
        assert!(cop_replaces(5, false, Some((5, false))));
    }
}
