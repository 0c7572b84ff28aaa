//! The fuzz targets' inputs replayed on the stable toolchain (the fuzzing itself needs
//! nightly: fuzz/, launch_scripts/fuzz.sh): every seed of `fuzz/corpus/<target>/` is a
//! valid sample of its type (so the fuzzer starts from real messages), and every input
//! of `fuzz/regressions/<target>/` — each one once crashed or hung a target — now
//! decodes or is refused without a panic.
//!
//! `cargo test -p balance_msgs --test fuzz_corpus -- --ignored write_seed_corpus` writes
//! the seeds anew from the messages below.

use balance_msgs::validate::{decode_checked, Validate};
use balance_msgs::*;
use serde::{de::DeserializeOwned, Serialize};
use std::path::{Path, PathBuf};

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz")
}

fn unit() -> Quaternion {
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    }
}

fn header(sec: i32) -> Header {
    Header {
        stamp: Time {
            sec,
            nanosec: 1_000_000,
        },
        frame_id: "world".into(),
    }
}

/// Seeds per target: samples as our nodes publish them.
fn seeds() -> Vec<(&'static str, Vec<Vec<u8>>)> {
    fn enc<T: Serialize>(m: &T) -> Vec<u8> {
        cdr::encode(m).unwrap()
    }
    let joints = JointState {
        header: header(1),
        name: vec!["l_ankle_pitch".into(), "r_ankle_pitch".into()],
        position: vec![0.1, -0.1],
        velocity: vec![0.0, 0.5],
        effort: vec![1.5, -2.0],
    };
    let command = JointState {
        position: vec![],
        velocity: vec![],
        ..joints.clone()
    };
    let imu = Imu {
        header: header(2),
        orientation: unit(),
        linear_acceleration: Vector3 {
            x: 0.0,
            y: 0.0,
            z: 9.81,
        },
        ..Default::default()
    };
    let cells = LoadCellArray {
        header: header(3),
        cells: ["heel", "toe"]
            .iter()
            .map(|n| LoadCell {
                name: n.to_string(),
                force: 19.6,
            })
            .collect(),
    };
    let cop = CenterOfPressure {
        header: header(4),
        valid: true,
        reason: String::new(),
        cop: Point {
            x: 0.01,
            y: 0.0,
            z: 0.0,
        },
        normal_force: 40.0,
        foot_names: vec!["left".into(), "right".into()],
        foot_cop: vec![
            Point::default(),
            Point {
                x: f64::NAN,
                y: f64::NAN,
                z: 0.0,
            },
        ],
        foot_normal_force: vec![40.0, 0.0],
        foot_contact: vec![true, false],
    };
    let kin = KinematicState {
        header: header(5),
        floating_base: true,
        base_orientation: unit(),
        joint_names: vec!["a".into(), "b".into()],
        joint_positions: vec![0.1, 0.2],
        joint_velocities: vec![0.0, 0.0],
        jacobian_columns: 8,
        com_jacobian: vec![0.5; 24],
        contact_names: vec!["c".into()],
        contact_active: vec![true],
        contact_positions: vec![Point::default()],
        contact_jacobians: vec![0.25; 24],
        task_names: vec!["hand".into()],
        task_positions: vec![Point::default()],
        task_velocities: vec![Vector3::default()],
        task_jacobians: vec![0.0; 24],
        ..Default::default()
    };
    let timing = LoopTiming {
        header: header(6),
        loop_latency: 0.0012,
        loop_latency_max: f64::NAN,
        steps: 6000,
        deadline_misses: 3,
    };
    let clock = Clock {
        clock: Time { sec: 7, nanosec: 5 },
    };
    let commander = Commander {
        header: header(8),
        node: "/balance_controller".into(),
        writer_guid: "010f9a3c5e000000010000a1|00001203".into(),
        handovers: 1,
        intruders: 2,
        refused_samples: 300,
    };
    let gid = |b: u8| discovery::Gid { data: [b; 16] };
    let participant = discovery::ParticipantEntitiesInfo {
        gid: gid(1),
        node_entities_info_seq: vec![discovery::NodeEntitiesInfo {
            node_namespace: "/".into(),
            node_name: "balance_controller".into(),
            reader_gid_seq: vec![gid(2), gid(3)],
            writer_gid_seq: vec![gid(4)],
        }],
    };
    vec![
        ("commander", vec![enc(&commander)]),
        ("participant_entities_info", vec![enc(&participant)]),
        ("joint_state", vec![enc(&joints), enc(&command)]),
        ("imu", vec![enc(&imu)]),
        ("load_cell_array", vec![enc(&cells)]),
        ("center_of_pressure", vec![enc(&cop)]),
        ("kinematic_state", vec![enc(&kin)]),
        ("loop_timing", vec![enc(&timing)]),
        ("clock", vec![enc(&clock)]),
    ]
}

/// Decodes and checks `bytes` as the target's type; `Ok(true)` when usable.
fn check(target: &str, bytes: &[u8]) -> bool {
    fn one<T: DeserializeOwned + Validate>(b: &[u8]) -> bool {
        decode_checked::<T>(b).is_ok()
    }
    match target {
        "joint_state" => one::<JointState>(bytes),
        "imu" => one::<Imu>(bytes),
        "load_cell_array" => one::<LoadCellArray>(bytes),
        "center_of_pressure" => one::<CenterOfPressure>(bytes),
        "kinematic_state" => one::<KinematicState>(bytes),
        "loop_timing" => one::<LoopTiming>(bytes),
        "clock" => one::<Clock>(bytes),
        "commander" => one::<Commander>(bytes),
        "participant_entities_info" => one::<discovery::ParticipantEntitiesInfo>(bytes),
        other => panic!("no fuzz target {other}"),
    }
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(|e| e.ok()).map(|e| e.path()).collect())
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn every_seed_is_a_usable_sample_of_its_type() {
    for (target, _) in seeds() {
        let found = files(&fuzz_dir().join("corpus").join(target));
        assert!(!found.is_empty(), "no seeds for {target}");
        for f in found {
            let bytes = std::fs::read(&f).unwrap();
            assert!(check(target, &bytes), "{} is not usable", f.display());
        }
    }
}

#[test]
fn every_regression_input_is_decoded_or_refused_without_a_panic() {
    for (target, _) in seeds() {
        for f in files(&fuzz_dir().join("regressions").join(target)) {
            let bytes = std::fs::read(&f).unwrap();
            let _ = check(target, &bytes);
        }
    }
}

#[test]
#[ignore = "writes fuzz/corpus anew"]
fn write_seed_corpus() {
    for (target, list) in seeds() {
        let dir = fuzz_dir().join("corpus").join(target);
        std::fs::create_dir_all(&dir).unwrap();
        for (i, bytes) in list.iter().enumerate() {
            std::fs::write(dir.join(format!("seed_{i}")), bytes).unwrap();
        }
    }
}
