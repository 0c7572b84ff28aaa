//! What a ROS 2 user needs to build and run this repository in a colcon workspace,
//! checked as far as it can be without ROS 2 (tests/python/check_packaging.py: catkin_pkg
//! parses and validates every package.xml, the launch files parse): and the launch files
//! start the same nodes with the same parameter file and overrides as
//! launch_scripts/experiment.sh.

use integration_tests::{bin, python_json, root};
use serde_json::Value;
use std::collections::BTreeSet;
use std::process::Command;

const NODES: [&str; 5] = [
    "bag_recorder",
    "cop_estimator",
    "state_estimator",
    "balance_controller",
    "sim_robot",
];

fn report() -> Value {
    python_json::<&str>("check_packaging.py", &[])
}

/// The nodes experiment.sh starts.
fn script_nodes() -> BTreeSet<String> {
    let text = std::fs::read_to_string(root().join("launch_scripts/experiment.sh")).unwrap();
    let mut nodes = BTreeSet::new();
    for line in text.lines() {
        if let Some(rest) = line.trim().strip_prefix("for node in ") {
            for n in rest.split(';').next().unwrap().split_whitespace() {
                nodes.insert(n.to_string());
            }
        }
        for n in ["sim_robot", "bag_recorder"] {
            if line.contains(&format!("\"$BIN/{n}\"")) {
                nodes.insert(n.to_string());
            }
        }
    }
    nodes
}

#[test]
fn packages_are_format_3_with_the_right_build_types() {
    let r = report();
    let pk = &r["packages"];
    for n in NODES {
        assert_eq!(pk[n]["format"], 3, "{n}");
        assert_eq!(
            pk[n]["build_type"], "ament_cargo",
            "{n}: colcon-ros-cargo builds it"
        );
        assert_eq!(pk[n]["has_cargo_toml"], true, "{n}");
        assert!(
            pk["balance_bringup"]["exec_depends"]
                .as_array()
                .unwrap()
                .contains(&Value::from(n)),
            "balance_bringup does not depend on {n}"
        );
    }
    assert_eq!(pk["balance_msgs"]["build_type"], "ament_cmake");
    assert_eq!(pk["balance_bringup"]["build_type"], "ament_cmake");
    assert_eq!(
        r["installs"],
        serde_json::json!(["config", "urdf", "launch"])
    );
}

#[test]
fn launch_files_match_the_launch_script() {
    let r = report();
    let script = script_nodes();
    assert_eq!(script, NODES.iter().map(|s| s.to_string()).collect());
    for kind in ["launch_xml", "launch_py"] {
        let nodes = r[kind].as_array().unwrap();
        let names: BTreeSet<String> = nodes
            .iter()
            .map(|n| {
                assert_eq!(n["pkg"], n["exec"], "{kind}: {n}");
                assert_eq!(n["exec"], n["name"], "{kind}: {n}");
                n["name"].as_str().unwrap().to_string()
            })
            .collect();
        assert_eq!(
            names, script,
            "{kind} starts other nodes than experiment.sh"
        );
        for n in nodes {
            let name = n["name"].as_str().unwrap();
            let params: Vec<&str> = n["params"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| p.as_str().unwrap())
                .collect();
            if name == "bag_recorder" {
                continue;
            }
            // As experiment.sh: the one parameter file, loop_qos by mode; mode for the
            // simulator and the controller; the recorder handshake for the simulator.
            assert_eq!(n["param_files"], 1, "{kind} {name}: the parameter file");
            assert!(params.contains(&"loop_qos"), "{kind} {name}: {params:?}");
            if name == "sim_robot" || name == "balance_controller" {
                assert!(params.contains(&"mode"), "{kind} {name}: {params:?}");
            }
            if name == "sim_robot" {
                assert!(params.contains(&"handshake_min_subscribers"));
            }
            // Every parameter a launch file sets is one the node declares.
            let help = Command::new(bin(name)).arg("--help").output().unwrap();
            let help = String::from_utf8_lossy(&help.stdout);
            for p in &params {
                assert!(help.contains(p), "{name} has no parameter `{p}` ({kind})");
            }
        }
    }
    let xml = r["launch_xml"].as_array().unwrap();
    let rec = xml.iter().find(|n| n["name"] == "bag_recorder").unwrap();
    assert!(rec["args"].as_str().unwrap().starts_with("-o "));
}
