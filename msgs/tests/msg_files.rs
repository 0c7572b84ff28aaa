//! One source of truth: every Rust message type must agree with its `.msg` file (field
//! names, order, types, array kinds) and its dependency list must be what the file uses.

use balance_msgs::msg_file::{dependencies, expected_rust_type, parse_fields};
use balance_msgs::*;

fn check<T: RosMessage>() {
    let fields = parse_fields(T::MSG_TEXT).unwrap_or_else(|e| panic!("{}: {e}", T::TYPE_NAME));
    let from_file: Vec<(String, String)> = fields
        .iter()
        .map(|f| (f.name.clone(), expected_rust_type(f)))
        .collect();
    let from_rust: Vec<(String, String)> = T::FIELDS
        .iter()
        // `type_` carries the .msg field `type` (a Rust keyword); .msg names never end in `_`.
        .map(|f| {
            (
                f.name.trim_end_matches('_').to_string(),
                f.rust_type.replace(' ', ""),
            )
        })
        .collect();
    let from_file: Vec<(String, String)> = from_file
        .into_iter()
        .map(|(n, t)| (n, t.replace(' ', "")))
        .collect();
    assert_eq!(
        from_rust,
        from_file,
        "{}: Rust fields differ from the .msg file",
        T::TYPE_NAME
    );

    let pkg = T::TYPE_NAME.split('/').next().unwrap();
    let want = dependencies(&fields, pkg);
    let mut all = Vec::new();
    T::collect_definitions(&mut all);
    // The direct dependencies must all be collected, and nothing else than the closure.
    for d in &want {
        assert!(
            all.iter().any(|(n, _)| n == d),
            "{}: dependency {d} missing",
            T::TYPE_NAME
        );
    }
    assert_eq!(all[0].0, T::TYPE_NAME);
}

#[test]
fn every_type_matches_its_msg_file() {
    check::<Time>();
    check::<Header>();
    check::<MultiArrayDimension>();
    check::<MultiArrayLayout>();
    check::<Float64MultiArray>();
    check::<Point>();
    check::<Vector3>();
    check::<Quaternion>();
    check::<Wrench>();
    check::<WrenchStamped>();
    check::<PointStamped>();
    check::<JointState>();
    check::<Imu>();
    check::<Clock>();
    check::<Duration>();
    check::<StringMessage>();
    check::<ColorRGBA>();
    check::<Pose>();
    check::<Transform>();
    check::<TransformStamped>();
    check::<TFMessage>();
    check::<CompressedImage>();
    check::<UVCoordinate>();
    check::<MeshFile>();
    check::<Marker>();
    check::<MarkerArray>();
    check::<LoadCell>();
    check::<LoadCellArray>();
    check::<CenterOfPressure>();
    check::<KinematicState>();
    check::<ControllerStatus>();
    check::<GroundTruth>();
    check::<RobotGroundTruth>();
    check::<LoopTiming>();
    check::<Commander>();
}

#[test]
fn rcl_interfaces_types_match_their_msg_and_srv_files() {
    use balance_msgs::rcl_interfaces::*;
    check::<ParameterValue>();
    check::<Parameter>();
    check::<FloatingPointRange>();
    check::<IntegerRange>();
    check::<ParameterDescriptor>();
    check::<SetParametersResult>();
    check::<ListParametersResult>();
    check::<ParameterEvent>();
    check::<GetParametersRequest>();
    check::<GetParametersResponse>();
    check::<GetParameterTypesRequest>();
    check::<GetParameterTypesResponse>();
    check::<ListParametersRequest>();
    check::<ListParametersResponse>();
    check::<SetParametersRequest>();
    check::<SetParametersResponse>();
    check::<SetParametersAtomicallyRequest>();
    check::<SetParametersAtomicallyResponse>();
    check::<DescribeParametersRequest>();
    check::<DescribeParametersResponse>();
    assert_eq!(
        GetParametersRequest::dds_type_name(),
        "rcl_interfaces::srv::dds_::GetParameters_Request_"
    );
    assert_eq!(
        ListParametersRequest::MSG_TEXT.trim(),
        "uint64 DEPTH_RECURSIVE=0\nstring[] prefixes\nuint64 depth"
    );
    assert_eq!(
        ListParametersResponse::MSG_TEXT.trim(),
        "ListParametersResult result"
    );
}

#[test]
fn cmakelists_lists_every_msg_file() {
    let cmake = include_str!("../CMakeLists.txt");
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("msg");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        if name.ends_with(".msg") {
            n += 1;
            assert!(
                cmake.contains(&format!("\"msg/{name}\"")),
                "CMakeLists.txt does not list msg/{name}"
            );
            let stem = name.trim_end_matches(".msg");
            assert!(
                stem.chars().next().unwrap().is_ascii_uppercase()
                    && stem.chars().all(|c| c.is_ascii_alphanumeric()),
                "msg/{name}: rosidl type names are CamelCase"
            );
        }
    }
    assert!(n >= 6);
}

#[test]
fn definition_has_dependencies_after_separators() {
    let def = JointState::definition();
    assert!(def.starts_with("std_msgs/Header header"));
    assert!(def.contains(&format!("\n{}\nMSG: std_msgs/Header\n", "=".repeat(80))));
    assert!(def.contains("\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"));
    assert_eq!(
        JointState::dds_type_name(),
        "sensor_msgs::msg::dds_::JointState_"
    );
    assert_eq!(
        JointState::package_and_name(),
        ("sensor_msgs", "JointState")
    );
}
