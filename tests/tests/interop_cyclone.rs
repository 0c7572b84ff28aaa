//! Interoperability with an independent DDS: Python `cyclonedds` (the C library rclpy
//! uses through rmw_cyclonedds), with message classes built from our .msg files by
//! sim_py/ros_cyclone.py. It reads every topic and type the suite publishes, its
//! load cells drive our CoP estimator, its rosgraph_msgs/Clock drives use_sim_time, and
//! its joint commands drive sim_robot. (Its estimates drive the controller in
//! python_simulator.rs; its joint states and IMU the state estimator in floating_state.rs.)

use integration_tests::{
    cyclone_peer, domain_id, interrupt, peer_result, python_peer, read_csv, sim_time_at_exit,
    spawn_node, Graph, Spawned,
};
use serde_json::Value;
use std::process::Stdio;
use std::time::Duration;

#[test]
fn cyclone_reads_every_topic_and_type_of_a_run() {
    let g = Graph::start("config/ito2017_table1.yaml", &["sim_robot:duration:=2.0"]);
    let listener = cyclone_peer(&["listen", &g.domain.to_string(), "12"]);
    // The sim starts once the Cyclone reader is the second subscriber of its sensors.
    let (mut sim, csv) = g.spawn_sim_with(&["sim_robot:handshake_min_subscribers:=2"]);
    assert_eq!(sim.wait().unwrap().code(), Some(0), "{}", g.logs());
    let v = peer_result(listener);
    for (topic, n) in v.as_object().unwrap() {
        assert!(n["count"].as_u64().unwrap() >= 1, "nothing on {topic}: {v}");
    }
    let rows = read_csv(&csv);
    let truth = &v["/sim/ground_truth"];
    assert_eq!(truth["last_stamp"].as_f64(), Some(2.0), "{v}");
    assert_eq!(
        truth["last_theta"].as_f64(),
        Some(rows[rows.len() - 1].theta),
        "{v}"
    );
    assert_eq!(
        v["/load_cells"]["cells"],
        serde_json::json!(["heel", "toe"])
    );
    assert!(v["/cop"]["valid_count"].as_u64().unwrap() >= 1, "{v}");
    assert!(v["/cop"]["last_cop_x"].as_f64().unwrap().abs() < 0.06);
    assert!(v["/kinematic_state"]["joint_names"]
        .as_array()
        .unwrap()
        .contains(&Value::from("ankle_pitch")));
    assert_eq!(v["/controller/status"]["law"], "ankle_grf");
    assert_eq!(v["/controller/status"]["watchdog_state"], "ok");
    // The simulator's loop_timing reports (one per 100 steps) reach the controller's status.
    for n in [
        &v["/loop_timing"]["last_steps"],
        &v["/controller/status"]["end_to_end_steps"],
    ] {
        let steps = n.as_u64().unwrap_or_else(|| panic!("{v}"));
        assert!(steps > 0 && steps % 100 == 0 && steps <= 2000, "{v}");
    }
    assert!(v["/joint_commands"]["last_effort"][0]
        .as_f64()
        .unwrap()
        .is_finite());
}

#[test]
fn cyclone_load_cells_drive_the_cop_estimator() {
    let domain = domain_id();
    let mut est = spawn_node("cop_estimator", domain, &[], Stdio::null());
    let v = peer_result(cyclone_peer(&[
        "cells",
        &domain.to_string(),
        "4",
        "10",
        "30",
    ]));
    interrupt(&mut est);
    assert!(v["received"].as_u64().unwrap() >= 10, "{v}");
    assert_eq!(v["valid"], true, "{v}");
    // Eq. 16 with the cells at x = -0.06 (heel, 10 N) and +0.06 (toe, 30 N).
    assert!((v["cop_x"].as_f64().unwrap() - 0.03).abs() < 1e-12, "{v}");
    assert_eq!(v["normal_force"].as_f64(), Some(40.0));
}

#[test]
fn a_cyclone_clock_drives_use_sim_time_in_every_node() {
    // Every node with use_sim_time: true follows a standard rosgraph_msgs/Clock publisher,
    // as rclcpp's TimeSource does: each of our nodes (and each law of the controller) on
    // one domain with one Cyclone /clock publisher.
    let domain = domain_id();
    let cases: [(&str, &[&str]); 5] = [
        ("cop_estimator", &[]),
        ("state_estimator", &[]),
        ("balance_controller", &[]),
        (
            "balance_controller",
            &[
                "-r",
                "__node:=ctl_ankle_biped",
                "-p",
                "law:=ankle_biped",
                "-p",
                "ankle_biped.pitch_joints:=[ankle_pitch]",
                "-p",
                "ankle_biped.roll_joints:=[ankle_pitch]",
            ],
        ),
        (
            "balance_controller",
            &[
                "-r",
                "__node:=ctl_full_body",
                "-p",
                "law:=full_body",
                "-p",
                "full_body.mass:=94.5",
            ],
        ),
    ];
    let mut nodes = Vec::new();
    for (name, extra) in cases {
        let log = tempfile::NamedTempFile::new().unwrap();
        let mut args = vec!["-p", "use_sim_time:=true"];
        args.extend_from_slice(extra);
        let child = spawn_node(name, domain, &args, log.reopen().unwrap().into());
        nodes.push((format!("{name} {extra:?}"), child, log));
    }
    let v = peer_result(cyclone_peer(&["clock", &domain.to_string(), "3", "100.0"]));
    std::thread::sleep(Duration::from_millis(200));
    let last = v["last_s"].as_f64().unwrap();
    // Stop them all before looking, so that a failure leaves no node behind.
    let stopped: Vec<(String, Option<i32>, String)> = nodes
        .into_iter()
        .map(|(what, mut child, log)| {
            let code = interrupt(&mut child);
            (what, code, std::fs::read_to_string(log.path()).unwrap())
        })
        .collect();
    for (what, code, text) in stopped {
        assert_eq!(code, Some(0), "{what}:\n{text}");
        let (line, sim_s, msgs) =
            sim_time_at_exit(&text).unwrap_or_else(|| panic!("{what}: no sim time line:\n{text}"));
        // The node's clock is the newest Clock it took: the publisher's last value (it
        // stopped 0.2 s before the node did), give or take the last few samples.
        assert!(
            sim_s > 100.5 && sim_s <= last + 1e-9,
            "{what}: {line} (publisher ended at {last})"
        );
        assert!(msgs >= 50.0, "{what}: {line}");
    }
}

#[test]
fn our_logs_reach_rosout_as_rcl_interfaces_log() {
    let domain = domain_id();
    let listener = cyclone_peer(&["rosout", &domain.to_string(), "8"]);
    // Python needs about a second to import cyclonedds and create its reader (more under
    // the load of the parallel tests); our records before that would be missed.
    std::thread::sleep(Duration::from_secs(2));
    let mut est = spawn_node("cop_estimator", domain, &[], Stdio::null());
    std::thread::sleep(Duration::from_secs(2));
    interrupt(&mut est);
    let v = peer_result(listener);
    let records = v.as_array().unwrap();
    let ours: Vec<&Value> = records
        .iter()
        .filter(|r| r["name"] == "cop_estimator")
        .collect();
    let started = ours
        .iter()
        .find(|r| {
            r["msg"]
                .as_str()
                .unwrap()
                .starts_with("started as /cop_estimator")
        })
        .unwrap_or_else(|| panic!("no start-up record on /rosout: {v}"));
    assert_eq!(started["level"], 20, "INFO is 20 in rcl_interfaces/msg/Log");
    assert!(started["file"].as_str().unwrap().ends_with(".rs"));
    assert!(ours
        .iter()
        .any(|r| r["msg"].as_str().unwrap().contains("2 cells on feet")));
}

#[test]
fn ros_discovery_info_lists_our_nodes_with_their_endpoints() {
    let domain = domain_id();
    let spawn = |name: &str, extra: &[&str]| spawn_node(name, domain, extra, Stdio::null());
    let mut est = spawn("cop_estimator", &["-r", "__ns:=/robot1"]);
    // No controller answers, so the sim waits out its handshake: long enough to outlive
    // the peer's window (with 6 s it quit, and its entry with it, before a peer slowed by
    // the load of a CI run had matched: one run of 2026-12-24).
    let mut sim = spawn("sim_robot", &["-p", "handshake_timeout:=60.0"]);
    let bag = tempfile::tempdir().unwrap();
    let mut rec = Spawned::new(
        std::process::Command::new(integration_tests::bin("bag_recorder"))
            .arg("-o")
            .arg(bag.path().join("bag"))
            .env("ROS_DOMAIN_ID", domain.to_string())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    );
    // The peer listens 8 s. A longer window only collects more: the checks below are
    // "at least".
    let v = peer_result(cyclone_peer(&["graph", &domain.to_string(), "8"]));
    for c in [&mut est, &mut sim, &mut rec] {
        interrupt(c);
    }
    let nodes = v.as_array().unwrap();
    let find = |ns: &str, name: &str| {
        nodes
            .iter()
            .find(|n| n["namespace"] == ns && n["name"] == name)
            .unwrap_or_else(|| panic!("{ns} {name} not in ros_discovery_info: {v}"))
    };
    // (node, readers at least, writers at least): cop_estimator reads load_cells and
    // writes cop and /rosout; sim_robot reads joint_commands and writes its 4 topics and
    // /rosout; each also has 6 parameter service readers and 6 reply writers. The
    // recorder's raw readers of the sim's 4 topics are listed too (it subscribes to a
    // topic once its publisher is discovered).
    for (node, ns, readers, writers) in [
        (find("/robot1", "cop_estimator"), "/robot1", 1 + 6, 2 + 6),
        (find("/", "sim_robot"), "/", 1 + 6, 5 + 6),
        (find("/", "bag_recorder"), "/", 4, 1),
    ] {
        let pgid = node["participant_gid"].as_str().unwrap();
        assert_eq!(pgid.len(), 32, "Jazzy GIDs are 16 bytes: {node}");
        for kind in ["readers", "writers"] {
            for g in node[kind].as_array().unwrap() {
                let g = g.as_str().unwrap();
                assert_eq!(g.len(), 32, "{ns}: {g}");
                assert_eq!(
                    &g[..24],
                    &pgid[..24],
                    "{ns}: an endpoint of another participant"
                );
            }
        }
        assert!(
            node["readers"].as_array().unwrap().len() >= readers,
            "{node}"
        );
        assert!(
            node["writers"].as_array().unwrap().len() >= writers,
            "{node}"
        );
    }
}

#[test]
fn a_cyclone_controller_drives_sim_robot() {
    // sim_robot alone, with a Python controller (its own law, not ours) answering each step.
    // A plain DDS participant publishes no ros_discovery_info, so it has no node name to
    // be named by: the robot obeys the first writer to send (docs/safety.md).
    let mut g = Graph::start_nodes(
        "config/ito2017_table1.yaml",
        &["sim_robot:duration:=2.0", "sim_robot:commander:=''"],
        &[],
    );
    let peer = python_peer(
        "cyclone_controller.py",
        &[&g.domain.to_string(), "2000", "0.1"],
    );
    let (code, rows) = g.run_sim(Duration::from_secs(120));
    assert_eq!(code, 0, "{}", g.logs());
    let v = peer_result(peer);
    let last = &rows[rows.len() - 1];
    // Every step was published to the peer, and the simulator ran on its torques: its
    // state equals the Python model's under the same law to round-off.
    assert_eq!(v["last_step"], 2000, "{v}");
    assert_eq!(v["steps_seen"], 2001, "{v}");
    assert!((last.t - 2.0).abs() < 1e-12);
    let predicted = v["predicted_theta"].as_f64().unwrap();
    assert!(
        (last.theta - predicted).abs() < 1e-9,
        "sim_robot θ(2 s) = {} vs the Python model {predicted}",
        last.theta
    );
    assert!((v["last_theta"].as_f64().unwrap() - last.theta).abs() < 1e-12);
    // Not the ankle law's answer: this law settles where K_P θ balances the slope force.
    assert!(predicted > 0.05, "{predicted}");
}
