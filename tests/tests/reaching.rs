//! Hyon 2007 Sec. III-B over DDS (eqs. 33–35): the humanoid's left hand as a task point of
//! the state estimator (`task_frames`), moved or pushing with `full_body.reach.*`, in the
//! same four-process lockstep graph as tests/full_body.rs, on config/hyon2007_push.yaml
//! with a layer. The in-process figures are in multibody_sim/tests/hyon_balance.rs.

use integration_tests::{experiment, node_log, report_summary, root, Table};

/// The largest horizontal distance of the true CoM from its start (the simulator's CSV).
fn com_wander(csv: &Table) -> f64 {
    let (x, y) = (csv.column("com_x"), csv.column("com_y"));
    (0..x.len())
        .map(|k| (x[k] - x[0]).hypot(y[k] - y[0]))
        .fold(0.0, f64::max)
}

/// config/hyon2007_reach.yaml: the hand's target moves 0.15 m forward and 0.1 m up and back
/// relative to the CoM once at 0.2 Hz (K_PF 2000 N/m, K_DF 100 N s/m). As in one process
/// (there: the hand within 2 cm of 0.15 m forward, tracking error below 5 cm, the CoM
/// within 1 cm), the hand follows (read from the bag by the report: the estimator's hand
/// relative to its CoM, the controller's target), the feet stay down and the CoM stays put.
#[test]
fn the_humanoid_reaches_with_its_hand_while_balancing_through_the_dds_graph() {
    let layer = root().join("config/hyon2007_reach.yaml");
    let (code, out) = experiment(
        "config/hyon2007_push.yaml",
        &["--params-file", layer.to_str().unwrap()],
        true,
    );
    assert_eq!(
        code,
        0,
        "{}\n{}",
        node_log(out.path(), "sim_robot"),
        node_log(out.path(), "balance_controller")
    );
    let csv = Table::read(&out.path().join("trajectory.csv"));
    assert_eq!(csv.len(), 6001, "one row per step");
    let wander = com_wander(&csv);
    let s = report_summary(out.path(), &["com", "cop", "contacts", "task"]);
    let task = &s["task"];
    assert_eq!(task["frame"], "l_hand", "{s}");
    let reach = |k: usize| task["max_displacement"][k].as_f64().unwrap();
    let error = task["max_error"].as_f64().unwrap();
    println!(
        "reaching over DDS: the hand {:.3} m forward, {:.3} m up (targets 0.15, 0.1), tracking error at most {error:.3} m, CoM within {wander:.4} m",
        reach(0),
        reach(2)
    );
    assert!(
        (reach(0) - 0.15).abs() < 0.02,
        "the hand reached {} m",
        reach(0)
    );
    assert!(
        (reach(2) - 0.1).abs() < 0.02,
        "the hand rose {} m",
        reach(2)
    );
    assert!(error < 0.05, "hand tracking error {error} m");
    assert!(wander < 0.01, "the CoM strayed {wander} m");
    assert_eq!(s["min_points_down"], 8, "{s}");
    assert_eq!(s["fell"], false);
}

/// config/hyon2007_hand_force.yaml: the hand is pushed back with 30 N for 3 s and exerts
/// the known 30 N against it. With eq. 35 (the GAF relieved of that force before the CoP
/// is placed) the robot stands with its CoM within 6 cm, as in one process (4.9 cm); without
/// it the CoM law has to carry the push and the robot topples (there too).
#[test]
fn eq_35_keeps_the_humanoid_up_under_a_known_hand_force_through_the_dds_graph() {
    let layer = root().join("config/hyon2007_hand_force.yaml");
    let layer = layer.to_str().unwrap();
    let (code, out) = experiment("config/hyon2007_push.yaml", &["--params-file", layer], true);
    assert_eq!(
        code,
        0,
        "{}\n{}",
        node_log(out.path(), "sim_robot"),
        node_log(out.path(), "balance_controller")
    );
    let with = com_wander(&Table::read(&out.path().join("trajectory.csv")));
    let s = report_summary(out.path(), &["com", "cop", "contacts", "task"]);
    assert_eq!(s["fell"], false);
    let (code, out) = experiment(
        "config/hyon2007_push.yaml",
        &[
            "--params-file",
            layer,
            "-p",
            "balance_controller:full_body.reach.compensate:=false",
        ],
        false,
    );
    println!("30 N at the hand over DDS: the CoM strays {with:.4} m with eq. 35; without, the run ends with exit code {code}");
    assert!(with < 0.06, "with eq. 35 the CoM strayed {with} m");
    assert_eq!(
        code,
        3,
        "without eq. 35 the robot did not fall: {}",
        node_log(out.path(), "sim_robot")
    );
}
