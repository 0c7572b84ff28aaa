//! RIHS01 type hashes equal to those Python `rosbags` computes (fixtures/type_hashes.json,
//! written by fixtures/make_fixtures.py), for standard types with nested dependencies
//! (Header → Time) and for our own.

use balance_msgs::type_hash::rihs01;
use balance_msgs::*;
use std::collections::BTreeMap;

fn expected() -> BTreeMap<String, String> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/type_hashes.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn check<T: RosMessage>(want: &BTreeMap<String, String>) {
    assert_eq!(
        want.get(T::TYPE_NAME).map(String::as_str),
        Some(rihs01::<T>().as_str()),
        "{}",
        T::TYPE_NAME
    );
}

#[test]
fn hashes_match_rosbags() {
    let want = expected();
    assert_eq!(want.len(), 18);
    check::<JointState>(&want);
    check::<WrenchStamped>(&want);
    check::<Imu>(&want);
    check::<PointStamped>(&want);
    check::<Clock>(&want);
    check::<Float64MultiArray>(&want);
    check::<LoadCell>(&want);
    check::<LoadCellArray>(&want);
    check::<CenterOfPressure>(&want);
    check::<KinematicState>(&want);
    check::<ControllerStatus>(&want);
    check::<GroundTruth>(&want);
    check::<RobotGroundTruth>(&want);
    check::<LoopTiming>(&want);
    check::<Commander>(&want);
    check::<TFMessage>(&want);
    check::<StringMessage>(&want);
    check::<MarkerArray>(&want);
}
