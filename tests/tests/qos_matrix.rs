//! The QoS compatibility matrix against rclpy's stock profiles, measured with an
//! independent DDS (Cyclone, sim_py/ros_cyclone.py): for every topic we publish, which
//! rclpy reader profiles receive it; for our subscriptions, which rclpy writer profiles
//! reach them. The DDS rules (a reliable reader needs a reliable writer, a
//! transient-local reader needs a transient-local writer) are what the README documents.

use integration_tests::{
    cyclone_peer, domain_id, interrupt, peer_result, spawn_node, Graph, PLANAR_LOOP_TOPICS,
};
use serde_json::Value;
use std::process::Stdio;
use std::time::Duration;

const PROFILES: [&str; 3] = ["default", "sensor_data", "transient_local"];

/// Which rclpy reader profiles receive each of our topics, with the loop on `loop_qos`.
fn readers_matrix(loop_qos: &str, realtime: bool) -> Value {
    let mode = if realtime { "realtime" } else { "lockstep" };
    let g = Graph::start(
        "config/ito2017_table1.yaml",
        &[
            &format!("loop_qos:={loop_qos}"),
            &format!("sim_robot:mode:={mode}"),
            &format!("balance_controller:mode:={mode}"),
            "sim_robot:duration:=3.0",
        ],
    );
    let readers = cyclone_peer(&["qos-readers", &g.domain.to_string(), "9"]);
    let (mut sim, _) = g.spawn_sim_with(&["sim_robot:handshake_min_subscribers:=2"]);
    if let Err(e) = integration_tests::wait_for_exit(&mut sim, Duration::from_secs(60)) {
        panic!("sim_robot {e}: {}", g.logs());
    }
    peer_result(readers)
}

fn check(v: &Value, topic: &str, expect: [bool; 3]) {
    for (p, want) in PROFILES.iter().zip(expect) {
        let n = v[format!("{topic} {p}")].as_u64().unwrap();
        assert_eq!(
            n > 0,
            want,
            "{topic} to an rclpy `{p}` reader: {n} samples ({v})"
        );
    }
}

#[test]
fn our_publishers_against_rclpy_readers() {
    // loop_qos reliable (the default, lockstep): rclpy's default and sensor-data readers
    // receive; a transient-local reader does not match a volatile writer.
    let v = readers_matrix("reliable", false);
    for t in PLANAR_LOOP_TOPICS {
        check(&v, t, [true, true, false]);
    }
    // /clock is rclcpp's ClockQoS (best-effort): only best-effort readers match.
    check(&v, "/clock", [false, true, false]);
    // loop_qos sensor_data (realtime): only best-effort readers match.
    let v = readers_matrix("sensor_data", true);
    for t in PLANAR_LOOP_TOPICS {
        check(&v, t, [false, true, false]);
    }
}

#[test]
fn rclpy_writers_against_our_subscriptions() {
    for (loop_qos, expect) in [
        ("reliable", [true, false, true]),
        ("sensor_data", [true, true, true]),
    ] {
        let domain = domain_id();
        let q = format!("loop_qos:={loop_qos}");
        let mut est = spawn_node("cop_estimator", domain, &["-p", &q], Stdio::null());
        let v = peer_result(cyclone_peer(&["qos-writers", &domain.to_string(), "4"]));
        interrupt(&mut est);
        for (p, want) in PROFILES.iter().zip(expect) {
            let n = v[*p].as_u64().unwrap();
            assert_eq!(
                n > 0,
                want,
                "rclpy `{p}` writer to our {loop_qos} subscription: {n} ({v})"
            );
        }
    }
}
