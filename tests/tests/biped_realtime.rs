//! The multi-DoF laws' safe mode in realtime (joint_hold.rs), on the Gifu biped of
//! config/ito2017_gifu_slope.yaml at 1 kHz on the wall clock: killing the state estimator
//! mid-run hands the robot to the joint hold from the raw encoders, within the watchdog
//! deadline, and the robot keeps its posture to the end. A timing test: its own binary.

use integration_tests::kill::kill_mid_run;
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
    // From the recorded controller/status: safe mode within 50 ms of the kill (5 ms
    // deadline, 1 ms poll, scheduling on two cores; measured 6-13 ms beside a CPU hog in 10
    // runs, and the planar loop's once 29.8 ms on a noisy host), never left to the end, and at the
    // end it names the dead input. A cop delayed past 5 ms by the kill itself (the kernel
    // tearing a process down on a loaded machine) may trip it a moment earlier; then,
    // once the cop is back, the watchdog names kinematic_state and the hold goes on.
    let entry = run.safe_mode_after_kill(0.05, "kinematic_state older than 0.005 s");
    println!("biped safe mode after the kill: {entry:?}");
    let ctl = g.log("balance_controller");
    assert!(ctl.contains("holding the posture of 6 joints"), "{ctl}");
    // From then on the joints stay where they were held, and the feet stay down.
    let t_trip = entry.stamp;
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

/// The planar case of `planar_realtime.rs` on the biped: a CoP estimator that comes 2 s
/// after the simulator began its handshake. The handshake lasts until the CoP has come
/// (the biped law answers only a kinematic state and a CoP of one stamp, and its joint
/// hold did not answer the handshake's re-sends, unlike the planar law's hold before its
/// fix), and the robot side is not left waiting for commands afterwards.
#[test]
fn a_cop_estimator_started_late_delays_the_start_of_the_biped() {
    let params = [
        "sim_robot:mode:=realtime",
        "balance_controller:mode:=realtime",
        "sim_robot:duration:=3.0",
    ];
    let (g, code, csv) = integration_tests::Graph::run_with_late_cop_estimator(
        "config/ito2017_gifu_slope.yaml",
        &params,
        Duration::from_secs(2),
    );
    assert_eq!(code, Some(0), "the robot fell: {}", g.logs());
    let rows = Table::read(&csv);
    let timed_out = rows
        .text("command_timed_out")
        .iter()
        .filter(|v| **v == "true")
        .count();
    let took = g.handshake_seconds();
    assert!(took > 1.5, "handshake took {took} s: {}", g.logs());
    // A hold that answered the handshake and then stopped would leave the robot side
    // timed out for the rest of the run, as the planar law's did.
    assert!(
        timed_out * 20 < rows.column("t").len(),
        "{timed_out} of {} steps without a command: {}",
        rows.column("t").len(),
        g.logs()
    );
}
