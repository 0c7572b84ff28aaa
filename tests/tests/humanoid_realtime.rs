//! The full-body law's safe mode in realtime, on the humanoid of config/hyon2007_push.yaml:
//! killing the state estimator mid-run hands the robot to the joint hold from the raw
//! encoders (full_body.rs wires the same `JointHold` as ankle_biped), and the humanoid
//! keeps standing on both feet to the end. The humanoid's simulation is slower than real
//! time here at times (a step of its 10 substeps can take several ms), so the simulator's
//! realtime tick rephases then (`realtime_overrun: rephase`), and the watchdog's deadline
//! is 50 ms of wall time instead of 5 (at 5 it trips on those steps and comes back).
//! The controller is stopped for 3 ms in every 15 ms all through the run, as a busy host
//! deschedules it: the hold's commands are then held up to several steps, which shook the
//! lightest joint (a shoulder yaw) through 0.5-2.7 rad with the legs' gains, here and on
//! the CI machine, until its gains became its own (`safe.joints`).
//! A timing test: its own binary.

use integration_tests::kill::kill_mid_run_stalled;
use integration_tests::Table;
use std::time::Duration;

#[test]
fn killing_the_state_estimator_hands_the_humanoid_to_the_joint_hold() {
    // Past the push (at 1 s simulated, 0.2 s long) and its recovery.
    let run = kill_mid_run_stalled(
        "config/hyon2007_push.yaml",
        &[
            "sim_robot:mode:=realtime",
            "balance_controller:mode:=realtime",
            "sim_robot:duration:=4.0",
            "balance_controller:watchdog.deadline:=0.05",
        ],
        Duration::from_millis(2500),
        "state_estimator",
        Some((
            "balance_controller",
            Duration::from_millis(3),
            Duration::from_millis(15),
        )),
    );
    let g = &run.graph;
    assert_eq!(run.code, Some(0), "the robot fell: {}", g.logs());
    // From the recorded controller/status: the 50 ms deadline, the 1 ms poll and
    // scheduling on two busy cores; never left to the end. A trip before the kill (an
    // input late past 50 ms on a loaded machine) is a real one, counted and reported.
    let entry = run.safe_mode_after_kill(0.1, "kinematic_state older than");
    println!("humanoid safe mode after the kill: {entry:?}");
    let ctl = g.log("balance_controller");
    assert!(ctl.contains("holding the posture of"), "{ctl}");
    let sim_log = g.log("sim_robot");
    assert!(sim_log.contains("late ticks rephased"), "{sim_log}");
    // From then on the hold keeps the posture: over the last half second the joints no
    // longer move, the pelvis stays up and both feet stay down.
    let rows = Table::read(&run.csv);
    let t = rows.column("t");
    assert!((t[t.len() - 1] - 4.0).abs() < 1e-9);
    let k0 = t.iter().position(|&x| x >= 3.5).unwrap();
    let joints: Vec<String> = rows
        .names()
        .iter()
        .filter(|n| n.starts_with("q_"))
        .cloned()
        .collect();
    assert!(joints.len() >= 12, "{joints:?}");
    let drifts: Vec<(f64, &String)> = joints
        .iter()
        .map(|j| {
            let q = rows.column(j);
            let drift = q[k0..]
                .iter()
                .map(|x| (x - q[k0]).abs())
                .fold(0.0, f64::max);
            (drift, j)
        })
        .collect();
    let (worst, at) = drifts
        .iter()
        .copied()
        .fold((0.0, &joints[0]), |a, b| if b.0 > a.0 { b } else { a });
    println!("humanoid hold: largest joint motion over the last 0.5 s {worst:.5} rad ({at})");
    // Measured on this 2-core VM with the controller stalled 3 ms in every 15 ms:
    // 0.0074-0.0091 rad (3 runs), beside a CPU hog (BALANCE_STRESS=1) 0.0115-0.0162 (7
    // runs) and once 0.033 (a shoulder yaw, in a full suite), the ankles creeping as the
    // hold's PD (K_p 1500) acts on late encoder samples and the softly held arms following
    // the body. A joint that is not held moves far more: the shoulder yaws with the legs'
    // K_d 10 spun 0.54 (CI), 1.1 and 7.1 rad. The bound, 0.1 rad, is three times the worst
    // held figure and a fifth of the smallest unheld one.
    let bound = 0.1;
    assert!(
        worst < bound,
        "{at} moved {worst} rad in the last 0.5 s of the hold (bound {bound})"
    );
    let z = rows.column("base_z");
    assert!(
        z[z.len() - 1] > 0.9 * z[0],
        "pelvis {} m from {} m",
        z[z.len() - 1],
        z[0]
    );
    assert!(rows.text("fell").iter().all(|f| *f == "false"));
}
