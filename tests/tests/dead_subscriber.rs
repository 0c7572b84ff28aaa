//! A subscriber that dies without a goodbye (SIGKILL, a crash, a pulled cable) stays matched
//! to our writers until its participant's lease runs out (50 s for rustdds, 10 s for
//! Cyclone). It never acknowledges another sample, and a reliable writer must not wait for
//! it: our topics are keep-last, so the live readers go on as before. Before the fix
//! (vendor/rustdds/PATCHED.md) each writer stopped after 8 192 unacknowledged samples, the
//! loop stalled at step 8 192 and the simulator gave up.

use integration_tests::{read_csv, wait_for_publishers, Graph, SIMULATOR_TOPICS};
use std::time::Duration;

#[test]
fn a_killed_subscriber_does_not_stall_the_loop_after_8192_steps() {
    // 10 s of lockstep: past the 8 192 samples a dead reader used to hold up.
    let params = ["sim_robot:duration:=10.0"];
    let g = Graph::start("config/ito2017_table1.yaml", &params);
    // The recorder subscribes (reliable) to every topic of the loop, then dies.
    // It has matched the three reactive nodes' publishers (kinematic_state, cop, commands,
    // status) before the simulator starts, and the simulator's once it has.
    let (mut recorder, _bag, log) = g.record(&[]);
    let (mut sim, csv) = g.spawn_sim();
    g.wait_for_handshake(Duration::from_secs(60), Duration::from_millis(5));
    assert!(
        wait_for_publishers(&log, SIMULATOR_TOPICS, Duration::from_secs(30)),
        "the recorder did not find the simulator's publishers: {}",
        std::fs::read_to_string(&log).unwrap_or_default()
    );
    recorder.kill().unwrap();
    recorder.wait().unwrap();
    let code = sim.wait().unwrap().code();
    assert_eq!(code, Some(0), "{}", g.logs());
    let rows = read_csv(&csv);
    assert_eq!(rows.len(), 10_001, "{}", g.logs());
    assert!((rows[rows.len() - 1].t - 10.0).abs() < 1e-9);
}
