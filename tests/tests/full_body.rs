//! Hyon 2007 over DDS: the real sim_robot (model: urdf, the 94.5 kg humanoid on 8
//! compliant sole corners), cop_estimator (contact flags), state_estimator (floating base:
//! IMU and leg odometry) and balance_controller (law: full_body) as four processes in
//! lockstep at 1 kHz, with the bag recorder, from config/hyon2007_push.yaml: pushed at the
//! chest with 60 N for 0.2 s at t = 1 s, the robot keeps its feet down and brings its CoM
//! back (Figs. 10, 14).

use integration_tests::{experiment, read_bag};
use std::path::Path;

/// The trajectory CSV's rows: (t, com x, com z, total normal force, fell).
fn trajectory(path: &Path) -> Vec<(f64, f64, f64, f64, bool)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| {
        head.iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no {name}: {head:?}"))
    };
    let (t, x, z, n, f) = (
        col("t"),
        col("com_x"),
        col("com_z"),
        col("normal_force"),
        col("fell"),
    );
    lines
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            let num = |i: usize| v[i].parse::<f64>().unwrap();
            (num(t), num(x), num(z), num(n), v[f] == "true")
        })
        .collect()
}

#[test]
fn the_humanoid_recovers_from_a_chest_push_through_the_dds_graph() {
    let (code, out) = experiment("config/hyon2007_push.yaml", &[], true);
    let log =
        |n: &str| std::fs::read_to_string(out.path().join(format!("{n}.log"))).unwrap_or_default();
    assert_eq!(
        code,
        0,
        "experiment failed:\n{}\n{}",
        log("sim_robot"),
        log("balance_controller")
    );
    let rows = trajectory(&out.path().join("trajectory.csv"));
    assert_eq!(rows.len(), 8001, "one row per step");
    let (x0, weight) = (rows[0].1, rows[0].3);
    assert!(
        (weight - 94.5 * 9.81).abs() < 1.0,
        "the corners carry {weight} N at rest"
    );
    let after: Vec<_> = rows.iter().filter(|r| r.0 >= 1.0).collect();
    let ahead = after.iter().map(|r| r.1 - x0).fold(f64::MIN, f64::max);
    let back = after
        .iter()
        .filter(|r| r.0 >= 3.0)
        .map(|r| r.1 - x0)
        .fold(f64::MAX, f64::min);
    // 12 N s into 94.5 kg: the CoM runs 8.5 cm ahead (the in-process loop of
    // multibody_sim/tests/hyon_balance.rs with the true state gives 0.0851 m), then the
    // CoM law (ω = 1.03 rad/s, damping ratio 0.26) brings it back through its start.
    assert!(
        (0.07..0.10).contains(&ahead),
        "CoM {ahead} m ahead of its start"
    );
    assert!(
        back < 0.0,
        "the CoM never came back: at least {back} m ahead after 3 s"
    );
    assert!(rows.iter().all(|r| !r.4), "the robot fell");
    // Unilateral support: at no step do the 8 corners carry less than a third of the weight.
    let least = rows.iter().map(|r| r.3).fold(f64::MAX, f64::min);
    assert!(least > weight / 3.0, "normal force down to {least} N");
    assert!(
        !log("balance_controller").contains("unusable kinematic_state"),
        "{}",
        log("balance_controller")
    );
    assert!(
        log("state_estimator").contains("counters: rejected 0,"),
        "{}",
        log("state_estimator")
    );
    // The bag holds the floating-base topics, readable by the independent readers.
    let v = read_bag(&out.path().join("bag"));
    for t in [
        "/imu",
        "/sim/robot_state",
        "/kinematic_state",
        "/joint_commands",
    ] {
        let n = v["rosbags"]["topics"][t]["count"].as_u64().unwrap_or(0);
        assert!(n >= 8001, "{t}: {n} messages in the bag");
    }
}
