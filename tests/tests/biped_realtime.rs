//! The multi-DoF laws' safe mode in realtime (joint_hold.rs), on the Gifu biped of
//! config/ito2017_gifu_slope.yaml at 1 kHz on the wall clock: killing the state estimator
//! mid-run hands the robot to the joint hold from the raw encoders, within the watchdog
//! deadline, and the robot keeps its posture to the end. A timing test: its own binary.

use integration_tests::kill::{first_line_after, kill_mid_run, log_time};
use integration_tests::Table;
use std::time::Duration;

#[test]
fn killing_the_state_estimator_hands_the_biped_to_the_joint_hold() {
    // The posture hold ends at 2 s; let the law balance for two more.
    let run = kill_mid_run(
        "config/ito2017_gifu_slope.yaml",
        &[
            "sim_robot:mode:=realtime",
            "balance_controller:mode:=realtime",
            "sim_robot:duration:=7.0",
        ],
        Duration::from_secs(4),
        "state_estimator",
    );
    let g = &run.graph;
    assert_eq!(run.code, Some(0), "the robot fell: {}", g.logs());
    // As for the planar watchdog: 5 ms deadline, 1 ms poll, scheduling on two cores.
    let (line, _) = run.first_after_kill("balance_controller", "safe mode:", 0.025);
    // The dead estimator trips it. A cop delayed past 5 ms by the kill itself (the kernel
    // tearing a process down on a loaded machine; seen once in CI) may trip it a moment
    // earlier; then, once the cop is back, the watchdog names kinematic_state and the hold
    // goes on. Either way the hold is never left after the kill.
    let ctl = g.log("balance_controller");
    if !line.contains("kinematic_state older than 0.005 s") {
        assert!(line.contains("cop older than 0.005 s"), "{line}");
        let next = first_line_after(&ctl, "safe mode continues", log_time(&line).unwrap());
        assert!(
            next.is_some_and(|l| l.contains("kinematic_state older than 0.005 s")),
            "the hold does not name the dead input:\n{ctl}"
        );
    }
    assert!(
        first_line_after(&ctl, "inputs back", run.killed_at).is_none(),
        "the hold was left after the kill:\n{ctl}"
    );
    assert!(line.contains("holding the posture of 6 joints"), "{line}");
    // From then on the joints stay where they were held (sim time ~ wall time since the
    // handshake), and the feet stay down.
    let t_trip = log_time(&line).unwrap() - run.started;
    let rows = Table::read(&run.csv);
    let t = rows.column("t");
    let k0 = t.iter().position(|&x| x >= t_trip + 0.05).unwrap();
    for j in [
        "l_hip_pitch",
        "r_hip_pitch",
        "l_ankle_pitch",
        "r_ankle_pitch",
        "l_hip_roll",
        "r_hip_roll",
    ] {
        let q = rows.column(&format!("q_{j}"));
        let drift = q[k0..]
            .iter()
            .map(|x| (x - q[k0]).abs())
            .fold(0.0, f64::max);
        assert!(drift < 0.02, "{j} drifted {drift} rad in the hold");
    }
    assert!(rows.text("fell").iter().all(|f| *f == "false"));
    assert!((t[t.len() - 1] - 7.0).abs() < 1e-9);
}
