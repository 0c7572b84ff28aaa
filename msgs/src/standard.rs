//! The standard ROS 2 message types the suite uses, with upstream field layouts.

use crate::ros_message;

ros_message! {
    /// builtin_interfaces/Time: seconds and nanoseconds since the epoch (or sim start).
    pub struct Time = "builtin_interfaces/msg/Time", "../defs/builtin_interfaces/msg/Time.msg", deps [] {
        pub sec: i32,
        pub nanosec: u32,
    }
}

impl Time {
    /// The time `ns` nanoseconds after zero (saturating at `i32::MAX` seconds).
    pub fn from_nanos(ns: u64) -> Self {
        let sec = (ns / 1_000_000_000).min(i32::MAX as u64) as i32;
        Self {
            sec,
            nanosec: (ns % 1_000_000_000) as u32,
        }
    }

    /// Seconds as a float.
    pub fn seconds(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }

    /// Nanoseconds since zero (negative seconds clamp to zero).
    pub fn nanos(&self) -> u64 {
        (self.sec.max(0) as u64) * 1_000_000_000 + self.nanosec as u64
    }
}

ros_message! {
    /// std_msgs/Header: stamp and coordinate frame.
    pub struct Header = "std_msgs/msg/Header", "../defs/std_msgs/msg/Header.msg", deps [Time] {
        pub stamp: Time,
        pub frame_id: String,
    }
}

ros_message! {
    /// std_msgs/MultiArrayDimension.
    pub struct MultiArrayDimension = "std_msgs/msg/MultiArrayDimension", "../defs/std_msgs/msg/MultiArrayDimension.msg", deps [] {
        pub label: String,
        pub size: u32,
        pub stride: u32,
    }
}

ros_message! {
    /// std_msgs/MultiArrayLayout.
    pub struct MultiArrayLayout = "std_msgs/msg/MultiArrayLayout", "../defs/std_msgs/msg/MultiArrayLayout.msg", deps [MultiArrayDimension] {
        pub dim: Vec<MultiArrayDimension>,
        pub data_offset: u32,
    }
}

ros_message! {
    /// std_msgs/Float64MultiArray.
    pub struct Float64MultiArray = "std_msgs/msg/Float64MultiArray", "../defs/std_msgs/msg/Float64MultiArray.msg", deps [MultiArrayLayout] {
        pub layout: MultiArrayLayout,
        pub data: Vec<f64>,
    }
}

ros_message! {
    /// geometry_msgs/Point [m].
    pub struct Point = "geometry_msgs/msg/Point", "../defs/geometry_msgs/msg/Point.msg", deps [] {
        pub x: f64,
        pub y: f64,
        pub z: f64,
    }
}

ros_message! {
    /// geometry_msgs/Vector3.
    pub struct Vector3 = "geometry_msgs/msg/Vector3", "../defs/geometry_msgs/msg/Vector3.msg", deps [] {
        pub x: f64,
        pub y: f64,
        pub z: f64,
    }
}

ros_message! {
    /// geometry_msgs/Quaternion (x, y, z, w). Note: `Default` is all zeros; use
    /// [`Quaternion::identity`] for the ROS default (0, 0, 0, 1).
    pub struct Quaternion = "geometry_msgs/msg/Quaternion", "../defs/geometry_msgs/msg/Quaternion.msg", deps [] {
        pub x: f64,
        pub y: f64,
        pub z: f64,
        pub w: f64,
    }
}

impl Quaternion {
    /// The identity rotation, the ROS default value.
    pub fn identity() -> Self {
        Self {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

ros_message! {
    /// geometry_msgs/Wrench: force [N] and torque [N m].
    pub struct Wrench = "geometry_msgs/msg/Wrench", "../defs/geometry_msgs/msg/Wrench.msg", deps [Vector3] {
        pub force: Vector3,
        pub torque: Vector3,
    }
}

ros_message! {
    /// geometry_msgs/WrenchStamped.
    pub struct WrenchStamped = "geometry_msgs/msg/WrenchStamped", "../defs/geometry_msgs/msg/WrenchStamped.msg", deps [Header, Wrench] {
        pub header: Header,
        pub wrench: Wrench,
    }
}

ros_message! {
    /// geometry_msgs/PointStamped.
    pub struct PointStamped = "geometry_msgs/msg/PointStamped", "../defs/geometry_msgs/msg/PointStamped.msg", deps [Header, Point] {
        pub header: Header,
        pub point: Point,
    }
}

ros_message! {
    /// sensor_msgs/JointState: names with positions, velocities and efforts (each may be empty).
    pub struct JointState = "sensor_msgs/msg/JointState", "../defs/sensor_msgs/msg/JointState.msg", deps [Header] {
        pub header: Header,
        pub name: Vec<String>,
        pub position: Vec<f64>,
        pub velocity: Vec<f64>,
        pub effort: Vec<f64>,
    }
}

ros_message! {
    /// sensor_msgs/Imu.
    pub struct Imu = "sensor_msgs/msg/Imu", "../defs/sensor_msgs/msg/Imu.msg", deps [Header, Quaternion, Vector3] {
        pub header: Header,
        pub orientation: Quaternion,
        pub orientation_covariance: [f64; 9],
        pub angular_velocity: Vector3,
        pub angular_velocity_covariance: [f64; 9],
        pub linear_acceleration: Vector3,
        pub linear_acceleration_covariance: [f64; 9],
    }
}

ros_message! {
    /// rosgraph_msgs/Clock: the simulation time published on `/clock`.
    pub struct Clock = "rosgraph_msgs/msg/Clock", "../defs/rosgraph_msgs/msg/Clock.msg", deps [Time] {
        pub clock: Time,
    }
}

ros_message! {
    /// builtin_interfaces/Duration: a signed span, seconds and nanoseconds.
    pub struct Duration = "builtin_interfaces/msg/Duration", "../defs/builtin_interfaces/msg/Duration.msg", deps [] {
        pub sec: i32,
        pub nanosec: u32,
    }
}

ros_message! {
    /// std_msgs/String (named so beside Rust's `String`): `/robot_description` carries
    /// the URDF text in one.
    pub struct StringMessage = "std_msgs/msg/String", "../defs/std_msgs/msg/String.msg", deps [] {
        pub data: String,
    }
}

ros_message! {
    /// std_msgs/ColorRGBA, each channel in [0, 1].
    pub struct ColorRGBA = "std_msgs/msg/ColorRGBA", "../defs/std_msgs/msg/ColorRGBA.msg", deps [] {
        pub r: f32,
        pub g: f32,
        pub b: f32,
        pub a: f32,
    }
}

ros_message! {
    /// geometry_msgs/Pose: position [m] and orientation.
    pub struct Pose = "geometry_msgs/msg/Pose", "../defs/geometry_msgs/msg/Pose.msg", deps [Point, Quaternion] {
        pub position: Point,
        pub orientation: Quaternion,
    }
}

ros_message! {
    /// geometry_msgs/Transform: the child frame's origin [m] and orientation in the parent's.
    pub struct Transform = "geometry_msgs/msg/Transform", "../defs/geometry_msgs/msg/Transform.msg", deps [Vector3, Quaternion] {
        pub translation: Vector3,
        pub rotation: Quaternion,
    }
}

ros_message! {
    /// geometry_msgs/TransformStamped: `header.frame_id` is the parent frame.
    pub struct TransformStamped = "geometry_msgs/msg/TransformStamped", "../defs/geometry_msgs/msg/TransformStamped.msg", deps [Header, Transform] {
        pub header: Header,
        pub child_frame_id: String,
        pub transform: Transform,
    }
}

ros_message! {
    /// tf2_msgs/TFMessage: what `/tf` and `/tf_static` carry.
    pub struct TFMessage = "tf2_msgs/msg/TFMessage", "../defs/tf2_msgs/msg/TFMessage.msg", deps [TransformStamped] {
        pub transforms: Vec<TransformStamped>,
    }
}

ros_message! {
    /// sensor_msgs/CompressedImage (a Marker's texture; empty in ours).
    pub struct CompressedImage = "sensor_msgs/msg/CompressedImage", "../defs/sensor_msgs/msg/CompressedImage.msg", deps [Header] {
        pub header: Header,
        pub format: String,
        pub data: Vec<u8>,
    }
}
