//! What every message a node reads must be before any node looks at its contents: one
//! place per type, checked by `dds_link::Input` on every sample taken, so that no node
//! indexes a peer's arrays on trust.
//!
//! A sample is refused when its arrays disagree in length (as each type's definition ties
//! them: a `JointState`'s position, velocity and effort are each empty or one per name), an
//! array is longer than [`MAX_ELEMENTS`], a name is empty, repeated or longer than
//! [`MAX_NAME`], a number is NaN or infinite where the type carries a measurement (the
//! exceptions — an invalid CoP's NaNs, `LoopTiming`'s NaN "no command" — are the ones our
//! own publishers send), a number's magnitude exceeds [`MAX_ABS`] (no sensor of a biped
//! reports 1e9 of anything: such a value is a broken peer, not a measurement), a stamp is
//! negative or its nanoseconds reach a second, a quaternion that must be a rotation is not
//! of unit length, or the frame id exceeds [`MAX_NAME`]. What a node knows beyond the type
//! (its joints, its cells, whether a stamp goes backwards) it checks itself.
//!
//! Subnormal numbers are finite numbers: they pass, and mean what they say (a value of
//! about zero).

use crate::{
    discovery, CenterOfPressure, Clock, Commander, Header, Imu, JointState, KinematicState,
    LoadCellArray, LoopTiming, Quaternion, Time,
};
use std::collections::HashSet;
use thiserror::Error;

/// The longest array a sample may carry (a humanoid's contact Jacobians are 3 × 28 × 8 =
/// 672 numbers; a task-space Jacobian of 8 tasks the same).
pub const MAX_ELEMENTS: usize = 65_536;
/// The longest name or frame id.
pub const MAX_NAME: usize = 256;
/// The largest magnitude of any number a sample may carry.
pub const MAX_ABS: f64 = 1e9;
/// How far from 1 a rotation quaternion's norm may be (our publishers normalise; an IMU
/// driver's single-precision quaternion is within 1e-6).
pub const QUATERNION_TOLERANCE: f64 = 1e-3;

/// Why a sample was refused: `kind` names the class (for counting), the message the value.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Invalid {
    #[error("{field} has {len} elements, {other} {other_len}: expected {expected}")]
    Lengths {
        field: &'static str,
        len: usize,
        other: &'static str,
        other_len: usize,
        expected: &'static str,
    },
    #[error("{field} has {len} elements: more than {MAX_ELEMENTS}")]
    TooLong { field: &'static str, len: usize },
    #[error(
        "{field}[{index}] is {value:?}: expected a finite number of magnitude at most {MAX_ABS:e}"
    )]
    Number {
        field: &'static str,
        index: usize,
        value: f64,
    },
    #[error("{field}[{index}] is an empty name")]
    EmptyName { field: &'static str, index: usize },
    #[error("{field}[{index}] is {len} bytes long: more than {MAX_NAME}")]
    LongName {
        field: &'static str,
        index: usize,
        len: usize,
    },
    #[error("{field} names `{name}` twice")]
    Duplicate { field: &'static str, name: String },
    #[error("stamp {sec} s {nanosec} ns: expected sec >= 0 and nanosec < 1e9")]
    Stamp { sec: i32, nanosec: u32 },
    #[error("frame_id is {0} bytes long: more than {MAX_NAME}")]
    FrameId(usize),
    #[error("{field} has norm {norm}: expected a unit quaternion")]
    Quaternion { field: &'static str, norm: f64 },
    #[error(
        "{field} is `{value}`: expected a DDS GUID (24 hex digits, |, 8 hex digits) or nothing"
    )]
    Guid { field: &'static str, value: String },
    #[error("{field} is `{value}`: expected a ROS name (at most {MAX_NAME} bytes, not empty)")]
    RosName { field: &'static str, value: String },
}

impl Invalid {
    /// The class of the problem, for counting refusals by kind.
    pub fn kind(&self) -> &'static str {
        match self {
            Invalid::Lengths { .. } => "lengths",
            Invalid::TooLong { .. } => "too_long",
            Invalid::Number { .. } => "number",
            Invalid::EmptyName { .. } | Invalid::LongName { .. } => "name",
            Invalid::Duplicate { .. } => "duplicate",
            Invalid::Stamp { .. } => "stamp",
            Invalid::FrameId(_) => "frame_id",
            Invalid::Quaternion { .. } => "quaternion",
            Invalid::Guid { .. } => "guid",
            Invalid::RosName { .. } => "ros_name",
        }
    }
}

/// A message type whose samples can be checked before use.
pub trait Validate {
    /// Whether the sample is usable, or why not.
    fn validate(&self) -> Result<(), Invalid>;
    /// The sample's stamp, when it has one (for the reader's check of stamps going
    /// backwards or jumping ahead).
    fn stamp(&self) -> Option<&Time>;
}

/// Why bytes from a peer cannot be used: they are not CDR of the type, or the message
/// fails its type's checks.
#[derive(Debug, Error)]
pub enum Unusable {
    #[error(transparent)]
    Decode(#[from] crate::cdr::CdrError),
    #[error(transparent)]
    Invalid(#[from] Invalid),
}

/// Decodes a sample's bytes (encapsulation header, then little-endian CDR, as on the wire)
/// and checks it: the path of every sample a node takes (rustdds decodes with the same
/// `cdr-encoding`, then `dds_link::Input` validates). The fuzz targets (`fuzz/`) drive this.
pub fn decode_checked<T: serde::de::DeserializeOwned + Validate>(
    bytes: &[u8],
) -> Result<T, Unusable> {
    let msg: T = crate::cdr::decode(bytes)?;
    msg.validate()?;
    Ok(msg)
}

fn stamp(t: &Time) -> Result<(), Invalid> {
    if t.sec < 0 || t.nanosec >= 1_000_000_000 {
        return Err(Invalid::Stamp {
            sec: t.sec,
            nanosec: t.nanosec,
        });
    }
    Ok(())
}

fn header(h: &Header) -> Result<(), Invalid> {
    stamp(&h.stamp)?;
    if h.frame_id.len() > MAX_NAME {
        return Err(Invalid::FrameId(h.frame_id.len()));
    }
    Ok(())
}

fn len(field: &'static str, n: usize) -> Result<(), Invalid> {
    if n > MAX_ELEMENTS {
        return Err(Invalid::TooLong { field, len: n });
    }
    Ok(())
}

fn number(field: &'static str, index: usize, value: f64) -> Result<(), Invalid> {
    if !(value.is_finite() && value.abs() <= MAX_ABS) {
        return Err(Invalid::Number {
            field,
            index,
            value,
        });
    }
    Ok(())
}

fn numbers<'a>(field: &'static str, v: impl IntoIterator<Item = &'a f64>) -> Result<(), Invalid> {
    v.into_iter()
        .enumerate()
        .try_for_each(|(i, x)| number(field, i, *x))
}

/// Names: bounded in number and length, none empty, none twice. Repeats are looked for
/// by scanning the names before each one while they are few (no allocation on the 1 kHz
/// path: a robot has tens of joints), and with a hash set beyond [`SCAN_NAMES`]: scanning
/// [`MAX_ELEMENTS`] names would be two billion comparisons, seconds of a node's time
/// spent on one broken sample.
fn names<'a, I>(field: &'static str, v: I) -> Result<(), Invalid>
where
    I: ExactSizeIterator<Item = &'a str> + Clone,
{
    len(field, v.len())?;
    let mut seen = (v.len() > SCAN_NAMES).then(|| HashSet::with_capacity(v.len()));
    for (i, n) in v.clone().enumerate() {
        if n.is_empty() {
            return Err(Invalid::EmptyName { field, index: i });
        }
        if n.len() > MAX_NAME {
            return Err(Invalid::LongName {
                field,
                index: i,
                len: n.len(),
            });
        }
        let repeated = match &mut seen {
            Some(set) => !set.insert(n),
            None => v.clone().take(i).any(|m| m == n),
        };
        if repeated {
            return Err(Invalid::Duplicate {
                field,
                name: n.to_string(),
            });
        }
    }
    Ok(())
}

/// Up to this many names are checked for repeats by scanning.
const SCAN_NAMES: usize = 64;

/// `other` has exactly `n` elements (`n` being `field`'s count).
fn same(
    field: &'static str,
    n: usize,
    other: &'static str,
    other_len: usize,
) -> Result<(), Invalid> {
    if other_len != n {
        return Err(Invalid::Lengths {
            field,
            len: n,
            other,
            other_len,
            expected: "one per name",
        });
    }
    Ok(())
}

/// `other` is empty or has one element per name.
fn empty_or_same(
    field: &'static str,
    n: usize,
    other: &'static str,
    other_len: usize,
) -> Result<(), Invalid> {
    if other_len != 0 && other_len != n {
        return Err(Invalid::Lengths {
            field,
            len: n,
            other,
            other_len,
            expected: "none or one per name",
        });
    }
    Ok(())
}

fn unit(field: &'static str, q: &Quaternion) -> Result<(), Invalid> {
    numbers(field, [&q.x, &q.y, &q.z, &q.w])?;
    let norm = (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt();
    if (norm - 1.0).abs() > QUATERNION_TOLERANCE {
        return Err(Invalid::Quaternion { field, norm });
    }
    Ok(())
}

impl Validate for JointState {
    fn validate(&self) -> Result<(), Invalid> {
        header(&self.header)?;
        names("name", self.name.iter().map(String::as_str))?;
        let n = self.name.len();
        empty_or_same("name", n, "position", self.position.len())?;
        empty_or_same("name", n, "velocity", self.velocity.len())?;
        empty_or_same("name", n, "effort", self.effort.len())?;
        numbers("position", &self.position)?;
        numbers("velocity", &self.velocity)?;
        numbers("effort", &self.effort)
    }
    fn stamp(&self) -> Option<&Time> {
        Some(&self.header.stamp)
    }
}

impl Validate for Imu {
    /// The orientation is a rotation unless `orientation_covariance[0]` is -1 (REP 145: no
    /// orientation estimate; then it is not read).
    fn validate(&self) -> Result<(), Invalid> {
        header(&self.header)?;
        numbers("orientation_covariance", &self.orientation_covariance)?;
        numbers(
            "angular_velocity_covariance",
            &self.angular_velocity_covariance,
        )?;
        numbers(
            "linear_acceleration_covariance",
            &self.linear_acceleration_covariance,
        )?;
        if self.orientation_covariance.first() != Some(&-1.0) {
            unit("orientation", &self.orientation)?;
        }
        let w = &self.angular_velocity;
        numbers("angular_velocity", [&w.x, &w.y, &w.z])?;
        let a = &self.linear_acceleration;
        numbers("linear_acceleration", [&a.x, &a.y, &a.z])
    }
    fn stamp(&self) -> Option<&Time> {
        Some(&self.header.stamp)
    }
}

impl Validate for LoadCellArray {
    fn validate(&self) -> Result<(), Invalid> {
        header(&self.header)?;
        len("cells", self.cells.len())?;
        names("cells.name", self.cells.iter().map(|c| c.name.as_str()))?;
        numbers("cells.force", self.cells.iter().map(|c| &c.force))
    }
    fn stamp(&self) -> Option<&Time> {
        Some(&self.header.stamp)
    }
}

impl Validate for CenterOfPressure {
    /// The per-foot arrays have one element per foot; the numbers of a valid estimate are
    /// finite (an invalid one carries NaNs and its reason; so does the CoP of a foot out of
    /// contact).
    fn validate(&self) -> Result<(), Invalid> {
        header(&self.header)?;
        names("foot_names", self.foot_names.iter().map(String::as_str))?;
        let n = self.foot_names.len();
        same("foot_names", n, "foot_cop", self.foot_cop.len())?;
        same(
            "foot_names",
            n,
            "foot_normal_force",
            self.foot_normal_force.len(),
        )?;
        same("foot_names", n, "foot_contact", self.foot_contact.len())?;
        if self.reason.len() > 64 * MAX_NAME {
            return Err(Invalid::LongName {
                field: "reason",
                index: 0,
                len: self.reason.len(),
            });
        }
        if self.valid {
            numbers("cop", [&self.cop.x, &self.cop.y, &self.cop.z])?;
            number("normal_force", 0, self.normal_force)?;
            numbers("foot_normal_force", &self.foot_normal_force)?;
            // A foot out of contact has no CoP of its own (NaN).
            numbers(
                "foot_cop",
                self.foot_cop
                    .iter()
                    .zip(&self.foot_contact)
                    .filter(|(_, c)| **c)
                    .flat_map(|(p, _)| [&p.x, &p.y, &p.z]),
            )?;
        }
        Ok(())
    }
    fn stamp(&self) -> Option<&Time> {
        Some(&self.header.stamp)
    }
}

impl Validate for KinematicState {
    /// Per joint a position and a velocity; the CoM Jacobian 3 × `jacobian_columns`; per
    /// contact a flag, a position and (when any are sent) a 3 × columns Jacobian; per task
    /// a position, a velocity and (when any) a Jacobian; the base orientation a rotation.
    fn validate(&self) -> Result<(), Invalid> {
        header(&self.header)?;
        names("joint_names", self.joint_names.iter().map(String::as_str))?;
        let n = self.joint_names.len();
        same(
            "joint_names",
            n,
            "joint_positions",
            self.joint_positions.len(),
        )?;
        same(
            "joint_names",
            n,
            "joint_velocities",
            self.joint_velocities.len(),
        )?;
        let cols = self.jacobian_columns as usize;
        len("jacobian_columns", cols)?;
        let jac = |field: &'static str, rows_of: usize, got: usize| {
            len(field, got)?;
            if got != 0 && got != 3 * cols * rows_of {
                return Err(Invalid::Lengths {
                    field: "jacobian_columns",
                    len: cols,
                    other: field,
                    other_len: got,
                    expected: "none or 3 x columns per point",
                });
            }
            Ok(())
        };
        jac("com_jacobian", 1, self.com_jacobian.len())?;
        names(
            "contact_names",
            self.contact_names.iter().map(String::as_str),
        )?;
        let c = self.contact_names.len();
        same(
            "contact_names",
            c,
            "contact_active",
            self.contact_active.len(),
        )?;
        same(
            "contact_names",
            c,
            "contact_positions",
            self.contact_positions.len(),
        )?;
        jac("contact_jacobians", c, self.contact_jacobians.len())?;
        names("task_names", self.task_names.iter().map(String::as_str))?;
        let t = self.task_names.len();
        same("task_names", t, "task_positions", self.task_positions.len())?;
        same(
            "task_names",
            t,
            "task_velocities",
            self.task_velocities.len(),
        )?;
        jac("task_jacobians", t, self.task_jacobians.len())?;
        unit("base_orientation", &self.base_orientation)?;
        let (p, v, w) = (
            &self.base_position,
            &self.base_linear_velocity,
            &self.base_angular_velocity,
        );
        numbers(
            "base",
            [&p.x, &p.y, &p.z, &v.x, &v.y, &v.z, &w.x, &w.y, &w.z],
        )?;
        let (c, cv) = (&self.com, &self.com_velocity);
        numbers("com", [&c.x, &c.y, &c.z, &cv.x, &cv.y, &cv.z])?;
        numbers("joint_positions", &self.joint_positions)?;
        numbers("joint_velocities", &self.joint_velocities)?;
        numbers("com_jacobian", &self.com_jacobian)?;
        numbers(
            "contact_positions",
            self.contact_positions
                .iter()
                .flat_map(|p| [&p.x, &p.y, &p.z]),
        )?;
        numbers("contact_jacobians", &self.contact_jacobians)?;
        numbers(
            "task_positions",
            self.task_positions.iter().flat_map(|p| [&p.x, &p.y, &p.z]),
        )?;
        numbers(
            "task_velocities",
            self.task_velocities.iter().flat_map(|p| [&p.x, &p.y, &p.z]),
        )?;
        numbers("task_jacobians", &self.task_jacobians)
    }
    fn stamp(&self) -> Option<&Time> {
        Some(&self.header.stamp)
    }
}

impl Validate for LoopTiming {
    /// Latencies are NaN (none measured in the period) or finite, non-negative seconds.
    fn validate(&self) -> Result<(), Invalid> {
        header(&self.header)?;
        for (field, x) in [
            ("loop_latency", self.loop_latency),
            ("loop_latency_max", self.loop_latency_max),
        ] {
            if !x.is_nan() && !(0.0..=MAX_ABS).contains(&x) {
                return Err(Invalid::Number {
                    field,
                    index: 0,
                    value: x,
                });
            }
        }
        Ok(())
    }
    fn stamp(&self) -> Option<&Time> {
        Some(&self.header.stamp)
    }
}

/// A node name as the sample carries it: bounded, and (`allow_empty` aside) not empty.
fn ros_name(field: &'static str, value: &str, allow_empty: bool) -> Result<(), Invalid> {
    if value.len() > MAX_NAME || (value.is_empty() && !allow_empty) {
        return Err(Invalid::RosName {
            field,
            value: value.chars().take(80).collect(),
        });
    }
    Ok(())
}

impl Validate for Commander {
    /// A bounded node name (empty: none named) and a writer GUID that parses, or none.
    fn validate(&self) -> Result<(), Invalid> {
        header(&self.header)?;
        ros_name("node", &self.node, true)?;
        if !self.writer_guid.is_empty() && self.writer().is_none() {
            return Err(Invalid::Guid {
                field: "writer_guid",
                value: self.writer_guid.chars().take(80).collect(),
            });
        }
        Ok(())
    }
    /// Not a timeline: announcements come when the commander changes (seconds apart, or
    /// from a restarted robot side at 0 again); the newest sample is what holds.
    fn stamp(&self) -> Option<&Time> {
        None
    }
}

impl Validate for discovery::ParticipantEntitiesInfo {
    /// Every node named within bounds, every list bounded.
    fn validate(&self) -> Result<(), Invalid> {
        len("node_entities_info_seq", self.node_entities_info_seq.len())?;
        for n in &self.node_entities_info_seq {
            ros_name("node_name", &n.node_name, false)?;
            ros_name("node_namespace", &n.node_namespace, false)?;
            len("reader_gid_seq", n.reader_gid_seq.len())?;
            len("writer_gid_seq", n.writer_gid_seq.len())?;
        }
        Ok(())
    }
    fn stamp(&self) -> Option<&Time> {
        None
    }
}

impl Validate for Clock {
    fn validate(&self) -> Result<(), Invalid> {
        stamp(&self.clock)
    }
    fn stamp(&self) -> Option<&Time> {
        Some(&self.clock)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{LoadCell, Point};

    fn joints() -> JointState {
        JointState {
            name: vec!["a".into(), "b".into()],
            position: vec![0.1, 0.2],
            velocity: vec![],
            effort: vec![1.0, 2.0],
            ..Default::default()
        }
    }

    #[test]
    fn a_joint_state_with_disagreeing_arrays_is_refused_naming_them() {
        assert_eq!(joints().validate(), Ok(()));
        let mut m = joints();
        m.position.pop();
        let e = m.validate().unwrap_err();
        assert_eq!(e.kind(), "lengths");
        assert_eq!(
            e.to_string(),
            "name has 2 elements, position 1: expected none or one per name"
        );
    }

    #[test]
    fn names_empty_repeated_or_long_are_refused() {
        let mut m = joints();
        m.name[1] = "a".into();
        assert_eq!(m.validate().unwrap_err().kind(), "duplicate");
        m.name[1] = String::new();
        assert_eq!(m.validate().unwrap_err().kind(), "name");
        m.name[1] = "x".repeat(MAX_NAME + 1);
        assert_eq!(m.validate().unwrap_err().kind(), "name");
    }

    #[test]
    fn non_finite_and_huge_numbers_are_refused_and_subnormal_ones_pass() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -2e9] {
            let mut m = joints();
            m.effort[1] = bad;
            let e = m.validate().unwrap_err();
            assert_eq!(e.kind(), "number", "{bad}");
            assert!(e.to_string().starts_with("effort[1] is"), "{e}");
        }
        let mut m = joints();
        m.position[0] = 5e-324;
        assert_eq!(m.validate(), Ok(()));
    }

    #[test]
    fn stamps_and_frame_ids_out_of_range_are_refused() {
        let mut m = joints();
        m.header.stamp.nanosec = 1_000_000_000;
        assert_eq!(m.validate().unwrap_err().kind(), "stamp");
        m.header.stamp = Time {
            sec: -1,
            nanosec: 0,
        };
        assert_eq!(m.validate().unwrap_err().kind(), "stamp");
        let mut m = joints();
        m.header.frame_id = "f".repeat(MAX_NAME + 1);
        assert_eq!(m.validate().unwrap_err().kind(), "frame_id");
        let c = Clock {
            clock: Time {
                sec: 3,
                nanosec: 2_000_000_000,
            },
        };
        assert_eq!(c.validate().unwrap_err().kind(), "stamp");
    }

    #[test]
    fn repeats_among_many_names_are_found_as_among_few() {
        for n in [SCAN_NAMES, SCAN_NAMES + 1, MAX_ELEMENTS] {
            let mut m = JointState {
                name: (0..n).map(|i| format!("j{i}")).collect(),
                ..Default::default()
            };
            assert_eq!(m.validate(), Ok(()), "{n} names");
            m.name[n - 1] = "j0".into();
            assert_eq!(m.validate().unwrap_err().kind(), "duplicate", "{n} names");
        }
    }

    #[test]
    fn a_huge_array_is_refused_before_its_contents_are_read() {
        let mut m = joints();
        m.name = (0..MAX_ELEMENTS + 1).map(|i| format!("j{i}")).collect();
        assert_eq!(m.validate().unwrap_err().kind(), "too_long");
    }

    #[test]
    fn an_imu_orientation_must_be_a_rotation_unless_absent() {
        let mut m = Imu {
            orientation: Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0,
            },
            ..Default::default()
        };
        assert_eq!(m.validate(), Ok(()));
        m.orientation.w = 2.0;
        assert_eq!(m.validate().unwrap_err().kind(), "quaternion");
        m.orientation_covariance[0] = -1.0;
        assert_eq!(m.validate(), Ok(()));
    }

    #[test]
    fn an_invalid_cop_may_carry_nans_a_valid_one_may_not() {
        let mut c = CenterOfPressure {
            valid: false,
            cop: Point {
                x: f64::NAN,
                y: f64::NAN,
                z: 0.0,
            },
            normal_force: f64::NAN,
            foot_names: vec!["left".into()],
            foot_cop: vec![Point::default()],
            foot_normal_force: vec![f64::NAN],
            foot_contact: vec![false],
            ..Default::default()
        };
        assert_eq!(c.validate(), Ok(()));
        c.valid = true;
        assert_eq!(c.validate().unwrap_err().kind(), "number");
        c.valid = false;
        c.foot_contact.push(true);
        assert_eq!(c.validate().unwrap_err().kind(), "lengths");
    }

    #[test]
    fn kinematic_jacobians_must_match_the_columns() {
        let k = KinematicState {
            base_orientation: Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0,
            },
            joint_names: vec!["a".into()],
            joint_positions: vec![0.0],
            joint_velocities: vec![0.0],
            jacobian_columns: 2,
            com_jacobian: vec![0.0; 6],
            contact_names: vec!["c".into()],
            contact_active: vec![true],
            contact_positions: vec![Point::default()],
            contact_jacobians: vec![0.0; 6],
            ..Default::default()
        };
        assert_eq!(k.validate(), Ok(()));
        let mut bad = k.clone();
        bad.jacobian_columns = u32::MAX;
        assert!(bad.validate().is_err());
        let mut bad = k.clone();
        bad.contact_jacobians.pop();
        assert_eq!(bad.validate().unwrap_err().kind(), "lengths");
        let mut bad = k;
        bad.contact_active.push(false);
        assert_eq!(bad.validate().unwrap_err().kind(), "lengths");
    }

    #[test]
    fn load_cells_with_empty_or_repeated_names_are_refused() {
        let cell = |n: &str| LoadCell {
            name: n.into(),
            force: 1.0,
        };
        let mut m = LoadCellArray {
            cells: vec![cell("a"), cell("b")],
            ..Default::default()
        };
        assert_eq!(m.validate(), Ok(()));
        m.cells[1] = cell("a");
        assert_eq!(m.validate().unwrap_err().kind(), "duplicate");
        m.cells[1] = cell("");
        assert_eq!(m.validate().unwrap_err().kind(), "name");
    }

    #[test]
    fn a_commander_announcement_needs_a_bounded_name_and_a_guid_that_parses() {
        let mut m = Commander {
            node: "/balance_controller".into(),
            writer_guid: "010f9a3c5e000000010000a1|00001203".into(),
            ..Default::default()
        };
        assert_eq!(m.validate(), Ok(()));
        let w = m.writer().unwrap();
        assert_eq!((w[0], w[11], w[15]), (0x01, 0xa1, 0x03));
        m.writer_guid.clear();
        assert_eq!(m.validate(), Ok(()), "no writer bound yet");
        for bad in [
            "0123",
            "010f9a3c5e000000010000a1|0000120g",
            "010f9a3c5e000000010000a1:00001203",
        ] {
            m.writer_guid = bad.into();
            assert_eq!(m.validate().unwrap_err().kind(), "guid", "{bad}");
        }
        m.writer_guid.clear();
        m.node = "x".repeat(MAX_NAME + 1);
        assert_eq!(m.validate().unwrap_err().kind(), "ros_name");
    }

    #[test]
    fn a_participant_list_with_an_empty_or_huge_node_name_is_refused() {
        use crate::discovery::{NodeEntitiesInfo, ParticipantEntitiesInfo};
        let node = NodeEntitiesInfo {
            node_namespace: "/".into(),
            node_name: "ctl".into(),
            ..Default::default()
        };
        let mut p = ParticipantEntitiesInfo {
            node_entities_info_seq: vec![node],
            ..Default::default()
        };
        assert_eq!(p.validate(), Ok(()));
        p.node_entities_info_seq[0].node_name.clear();
        assert_eq!(p.validate().unwrap_err().kind(), "ros_name");
        p.node_entities_info_seq[0].node_name = "n".repeat(300);
        assert_eq!(p.validate().unwrap_err().kind(), "ros_name");
    }
}
