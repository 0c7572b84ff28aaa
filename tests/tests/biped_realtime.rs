//! The multi-DoF laws' safe mode in realtime (joint_hold.rs), on the Gifu biped of
//! config/ito2017_gifu_slope.yaml at 1 kHz on the wall clock: killing the state estimator
//! mid-run hands the robot to the joint hold from the raw encoders, within the watchdog
//! deadline, and the robot keeps its posture to the end. A timing test: its own binary.

use integration_tests::{Graph, Table};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

fn log_time(line: &str) -> Option<f64> {
    line.split("] [").nth(1)?.parse().ok()
}

fn wall_s() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .as_secs_f64()
}

#[test]
fn killing_the_state_estimator_hands_the_biped_to_the_joint_hold() {
    let mut g = Graph::start(
        "config/ito2017_gifu_slope.yaml",
        &[
            "sim_robot:mode:=realtime",
            "balance_controller:mode:=realtime",
            "sim_robot:duration:=7.0",
        ],
    );
    let (mut sim, csv) = g.spawn_sim();
    let start = Instant::now();
    while !g.log("sim_robot").contains("handshake took") {
        assert!(start.elapsed() < Duration::from_secs(30), "{}", g.logs());
        std::thread::sleep(Duration::from_millis(10));
    }
    let started = wall_s();
    // The posture hold ends at 2 s; let the law balance for two more.
    std::thread::sleep(Duration::from_secs(4));
    let killed_at = wall_s();
    g.signal("state_estimator", "KILL");
    let status = sim.wait().unwrap();
    assert_eq!(status.code(), Some(0), "the robot fell: {}", g.logs());
    let ctl = g.log("balance_controller");
    let line = ctl
        .lines()
        .find(|l| l.contains("safe mode:") && log_time(l).is_some_and(|t| t > killed_at - 0.002))
        .unwrap_or_else(|| panic!("no safe mode after the kill:\n{ctl}"));
    assert!(
        line.contains("kinematic_state older than 0.005 s"),
        "{line}"
    );
    assert!(line.contains("holding the posture of 4 joints"), "{line}");
    let delay = log_time(line).unwrap() - killed_at;
    // As for the planar watchdog: 5 ms deadline, 1 ms poll, scheduling on two cores.
    assert!(
        delay > 0.0 && delay < 0.025,
        "safe mode {delay:.4} s after the kill"
    );
    // From then on the joints stay where they were held (sim time ~ wall time since the
    // handshake), and the feet stay down.
    let t_trip = log_time(line).unwrap() - started;
    let rows = Table::read(&csv);
    let t = rows.column("t");
    let k0 = t.iter().position(|&x| x >= t_trip + 0.05).unwrap();
    for j in ["l_hip_pitch", "r_hip_pitch", "l_hip_roll", "r_hip_roll"] {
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
