//! Every message type this crate defines, looked up by its ROS name at run time: what a
//! recorder needs to write a schema for a topic named on its command line.

use crate::message::RosMessage;
use crate::type_hash::rihs01;
use crate::*;

/// A type known by name: its ROS name, `ros2msg` definition and RIHS01 hash.
#[derive(Debug, Clone, Copy)]
pub struct TypeInfo {
    pub name: &'static str,
    pub definition: fn() -> String,
    pub hash: fn() -> String,
}

fn info<T: RosMessage>() -> TypeInfo {
    TypeInfo {
        name: T::TYPE_NAME,
        definition: T::definition,
        hash: rihs01::<T>,
    }
}

/// All types, standard and ours.
pub fn all() -> Vec<TypeInfo> {
    vec![
        info::<Time>(),
        info::<Header>(),
        info::<MultiArrayDimension>(),
        info::<MultiArrayLayout>(),
        info::<Float64MultiArray>(),
        info::<Point>(),
        info::<Vector3>(),
        info::<Quaternion>(),
        info::<Wrench>(),
        info::<WrenchStamped>(),
        info::<PointStamped>(),
        info::<JointState>(),
        info::<Imu>(),
        info::<Clock>(),
        info::<Duration>(),
        info::<StringMessage>(),
        info::<ColorRGBA>(),
        info::<Pose>(),
        info::<Transform>(),
        info::<TransformStamped>(),
        info::<TFMessage>(),
        info::<CompressedImage>(),
        info::<UVCoordinate>(),
        info::<MeshFile>(),
        info::<Marker>(),
        info::<MarkerArray>(),
        info::<LoadCell>(),
        info::<LoadCellArray>(),
        info::<CenterOfPressure>(),
        info::<KinematicState>(),
        info::<ControllerStatus>(),
        info::<GroundTruth>(),
        info::<RobotGroundTruth>(),
        info::<LoopTiming>(),
        info::<Commander>(),
    ]
}

/// The type named `name` (`pkg/msg/Type`; `pkg/Type` is accepted too).
pub fn find(name: &str) -> Option<TypeInfo> {
    let full = match name.split('/').collect::<Vec<_>>().as_slice() {
        [pkg, ty] => format!("{pkg}/msg/{ty}"),
        _ => name.to_string(),
    };
    all().into_iter().find(|t| t.name == full)
}

#[cfg(test)]
mod tests {
    #[test]
    fn finds_by_full_and_short_name() {
        assert_eq!(
            super::find("sensor_msgs/JointState").map(|t| t.name),
            Some("sensor_msgs/msg/JointState")
        );
        assert!(super::find("sensor_msgs/msg/JointState").is_some());
        assert!(super::find("nav_msgs/msg/Odometry").is_none());
    }
}
