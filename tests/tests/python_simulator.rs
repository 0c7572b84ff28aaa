//! An independent simulator in the loop: sim_py/cyclone_sim.py, the planar model written
//! in Python from the paper's equations, speaking ROS 2 over Cyclone DDS with sim_robot's
//! topics, types, QoS and lockstep protocol. Our Rust estimators and controller balance it
//! to θ → −α, step for step the same trajectory as with sim_robot.

use integration_tests::{root, venv_python, Graph, Row};
use serde_json::Value;
use std::process::Command;
use std::time::Duration;

/// The last step of the Table 1 graph with sim_robot for `duration` seconds (the
/// reference), and the summary cyclone_sim.py prints for the same run against `nodes` of
/// our graph, with its extra arguments `extra`.
fn reference_and_cyclone(duration: &str, nodes: &[&str], extra: &[&str]) -> (Row, Value) {
    let mut reference = Graph::start(
        "config/ito2017_table1.yaml",
        &[&format!("sim_robot:duration:={duration}")],
    );
    let (code, rows) = reference.run_sim(Duration::from_secs(120));
    assert_eq!(code, 0, "{}", reference.logs());
    let last = rows[rows.len() - 1].clone();

    let g = Graph::start_nodes("config/ito2017_table1.yaml", &[], nodes);
    let out = Command::new(venv_python())
        .arg(root().join("sim_py/cyclone_sim.py"))
        .args([&g.domain.to_string(), duration, "0.1", "0.001"])
        .args(extra)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "cyclone_sim.py {extra:?}: {}\n{}",
        String::from_utf8_lossy(&out.stderr),
        g.logs()
    );
    (last, serde_json::from_slice(&out.stdout).unwrap())
}

#[test]
fn our_nodes_balance_the_cyclone_simulator_like_sim_robot() {
    let (last, v) = reference_and_cyclone(
        "6.0",
        &["cop_estimator", "state_estimator", "balance_controller"],
        &[],
    );
    let theta = v["final_theta"].as_f64().unwrap();
    assert_eq!(v["tipped_at"], Value::Null);
    assert!(
        (theta + 0.1).abs() < 2e-4,
        "θ(6 s) = {theta}, expected −α = −0.1"
    );
    // Same equations, same RK4, same torques: the two simulators agree to round-off.
    assert!((v["final_t"].as_f64().unwrap() - last.t).abs() < 1e-12);
    assert!(
        (theta - last.theta).abs() < 1e-9,
        "{theta} vs sim_robot {}",
        last.theta
    );
    assert!((v["final_tau"].as_f64().unwrap() - last.tau).abs() < 1e-9);
}

/// The rclpy scripts run with real rclpy in tests/rclpy; these need only the test venv.
#[test]
fn the_python_peers_compile() {
    for f in [
        "sim_py/cyclone_sim.py",
        "sim_py/cyclone_controller.py",
        "sim_py/planar_model.py",
        "sim_py/ros_cyclone.py",
    ] {
        let out = Command::new(venv_python())
            .args(["-m", "py_compile"])
            .arg(root().join(f))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{f}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn cyclone_estimates_drive_the_controller_like_our_estimators() {
    // The Python simulator publishes what our estimators would (/cop, /kinematic_state), so
    // balance_controller alone runs on Cyclone input: the same trajectory as the full graph.
    let (last, v) = reference_and_cyclone("3.0", &["balance_controller"], &["--estimates"]);
    let theta = v["final_theta"].as_f64().unwrap();
    assert_eq!(v["tipped_at"], Value::Null);
    assert!((v["final_t"].as_f64().unwrap() - last.t).abs() < 1e-12);
    // The CoP is computed in Python instead of by cop_estimator: equal up to round-off.
    assert!(
        (theta - last.theta).abs() < 1e-9,
        "{theta} vs the full graph {}",
        last.theta
    );
    assert!((v["final_tau"].as_f64().unwrap() - last.tau).abs() < 1e-9);
}
