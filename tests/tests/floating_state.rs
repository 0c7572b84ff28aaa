//! The state estimator on a floating base, against Pinocchio: tests/python/
//! floating_state_peer.py moves the Gifu biped (free flyer) so that its support foot
//! stays still, changes support from the left foot to the right half-way, and publishes
//! joint_states, imu and the CoP's contact flags over Cyclone DDS; the real
//! `state_estimator` (config/gifu_biped_state.yaml) answers each step with a
//! kinematic_state, which the peer compares with Pinocchio's base pose and twist, CoM,
//! CoM velocity, CoM Jacobian and the 8 load-cell frames' positions and Jacobians (on the
//! humanoid also the task points': positions, velocities and Jacobians).

use integration_tests::{bin, domain_id, interrupt, python_json, root, venv_python};
use serde_json::Value;
use std::process::{Command, Stdio};

fn peer(args: &[&str]) -> Value {
    python_json("floating_state_peer.py", args)
}

/// Runs the estimator with `config/<robot>_state.yaml` against the peer for `steps`
/// steps; `cells` are the config's contact_frames, `tasks` the task_frames it is given.
fn against_pinocchio(robot: &str, cells: &str, tasks: &str, steps: u64) -> Value {
    let urdf = root().join(format!("urdf/{robot}.urdf"));
    let urdf = urdf.to_str().unwrap();
    // The estimator is told where the base starts, as a user would tell it.
    let start = peer(&["initial", urdf]);
    let start: Vec<String> = start
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap().to_string())
        .collect();
    let domain = domain_id();
    let log = tempfile::NamedTempFile::new().unwrap();
    let mut node = Command::new(bin("state_estimator"))
        .args(["--ros-args", "--params-file"])
        .arg(root().join(format!("config/{robot}_state.yaml")))
        .args(["-p", &format!("urdf_file:={urdf}")])
        .args([
            "-p",
            &format!("initial_base_position:=[{}]", start.join(",")),
        ])
        .args(if tasks.is_empty() {
            vec![]
        } else {
            vec!["-p".to_string(), format!("task_frames:=[{tasks}]")]
        })
        .env("ROS_DOMAIN_ID", domain.to_string())
        .stderr(Stdio::from(log.reopen().unwrap()))
        .spawn()
        .unwrap();
    let v = Command::new(venv_python())
        .arg(root().join("tests/python/floating_state_peer.py"))
        .args([
            &domain.to_string(),
            urdf,
            &steps.to_string(),
            "0.01",
            cells,
            tasks,
        ])
        .output()
        .unwrap();
    let code = interrupt(&mut node);
    let node_log = std::fs::read_to_string(log.path()).unwrap_or_default();
    assert!(
        v.status.success(),
        "peer: {}\nstate_estimator:\n{node_log}",
        String::from_utf8_lossy(&v.stderr)
    );
    assert_eq!(code, Some(0), "{node_log}");
    let v: Value = serde_json::from_slice(&v.stdout).unwrap();
    assert_eq!(v["answered"], steps + 1, "{v}");
    v
}

/// The largest error of every quantity is round-off. Same equations, float64 on the
/// wire; the odometry integrates nothing (each step places the base from a still foot),
/// so nothing accumulates over the steps and the change of support.
fn assert_exact(v: &Value) {
    assert_eq!(v["floating_base"], true);
    assert_eq!(v["flags_wrong"], 0, "contact_active disagrees: {v}");
    assert_eq!(v["task_names_wrong"], 0, "task_names disagree: {v}");
    for (k, e) in v["errors"].as_object().unwrap() {
        let e = e.as_f64().unwrap();
        assert!(e < 1e-9, "{k}: largest error {e:e} (all: {v})");
    }
}

#[test]
fn gifu_biped_base_com_and_load_cell_jacobians_equal_pinocchio() {
    let v = against_pinocchio(
        "gifu_biped",
        "l_cell_heel_right,l_cell_heel_left,l_cell_toe_right,l_cell_toe_left,r_cell_heel_right,r_cell_heel_left,r_cell_toe_right,r_cell_toe_left",
        "",
        200,
    );
    assert_exact(&v);
}

/// The humanoid's pelvis turns relative to its feet, so the IMU's orientation and gyro enter the odometry here.
#[test]
fn humanoid_with_a_turning_pelvis_equals_pinocchio() {
    let v = against_pinocchio(
        "cb_humanoid",
        "l_sole_heel_in,l_sole_heel_out,l_sole_toe_in,l_sole_toe_out,r_sole_heel_in,r_sole_heel_out,r_sole_toe_in,r_sole_toe_out",
        // The hand of a reach task (Hyon eq. 34) and the swinging foot's toe.
        "l_hand,r_sole_toe_out",
        200,
    );
    assert_exact(&v);
    assert!(
        v["largest_task_speed"].as_f64().unwrap() > 0.1,
        "the task points do not move: {v}"
    );
    assert!(
        v["largest_angular_rate"].as_f64().unwrap() > 0.1,
        "the pelvis does not turn: {v}"
    );
}
