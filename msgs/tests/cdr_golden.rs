//! CDR golden tests: our encoder must produce the bytes that an independent implementation
//! (Python `rosbags`, see fixtures/make_fixtures.py) produced for the same values in
//! fixtures/samples.json, and decode them back to equal values.

use balance_msgs::*;
use std::path::PathBuf;

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures")
}

fn sample<T: RosMessage>() -> T {
    let text = std::fs::read_to_string(fixtures().join("samples.json")).unwrap();
    let all: serde_json::Value = serde_json::from_str(&text).unwrap();
    let v = all
        .get(T::TYPE_NAME)
        .unwrap_or_else(|| panic!("no sample for {}", T::TYPE_NAME))
        .clone();
    serde_json::from_value(v).unwrap_or_else(|e| panic!("sample of {}: {e}", T::TYPE_NAME))
}

fn golden<T: RosMessage>() {
    let value: T = sample();
    let file = fixtures().join(format!("{}.cdr.hex", T::TYPE_NAME.replace('/', "__")));
    let hex = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let expected: Vec<u8> = (0..hex.trim().len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&hex.trim()[i..i + 2], 16).unwrap())
        .collect();
    let ours = cdr::encode(&value).unwrap();
    assert_eq!(
        ours,
        expected,
        "{}: our CDR bytes differ from rosbags'",
        T::TYPE_NAME
    );
    let back: T = cdr::decode(&expected).unwrap();
    assert_eq!(
        back,
        value,
        "{}: decoding rosbags' bytes gave another value",
        T::TYPE_NAME
    );
}

#[test]
fn standard_types_match_rosbags() {
    golden::<JointState>();
    golden::<WrenchStamped>();
    golden::<Imu>();
    golden::<PointStamped>();
    golden::<Clock>();
    golden::<Float64MultiArray>();
    golden::<TFMessage>();
    golden::<StringMessage>();
    golden::<MarkerArray>();
}

#[test]
fn our_types_match_rosbags() {
    golden::<LoadCell>();
    golden::<LoadCellArray>();
    golden::<CenterOfPressure>();
    golden::<KinematicState>();
    golden::<ControllerStatus>();
    golden::<GroundTruth>();
    golden::<RobotGroundTruth>();
    golden::<LoopTiming>();
    golden::<Commander>();
}

#[test]
fn decode_rejects_short_and_big_endian_payloads() {
    assert!(matches!(
        cdr::decode::<Clock>(&[0, 1]),
        Err(cdr::CdrError::TooShort { len: 2 })
    ));
    assert!(matches!(
        cdr::decode::<Clock>(&[0, 0, 0, 0, 1, 2, 3, 4]),
        Err(cdr::CdrError::Encapsulation { .. })
    ));
    assert!(cdr::decode::<JointState>(&[0, 1, 0, 0, 200, 0, 0, 0]).is_err());
}
