//! Hostile input: a peer on the domain publishes, beside the real publishers, broken copies
//! of every topic the nodes read (tests/src/hostile.rs: arrays of disagreeing lengths, empty
//! arrays, names duplicated, unknown or missing, NaN/±Inf/subnormal/huge values, stamps
//! backwards, far ahead, zero or malformed, foreign frames, 10 MB arrays, and bytes that are
//! not CDR) all through a realtime run. No node may crash or act on them: every node is
//! still running at the end and exits cleanly, the robot reaches the posture it reaches
//! without the peer, and each node says in its log what it refused.
//! A timing test: its own binary, one graph at a time.

use integration_tests::hostile::Hostile;
use integration_tests::{Graph, Table};
use std::sync::Mutex;
use std::time::Duration;

static SERIAL: Mutex<()> = Mutex::new(());

/// Runs `config` in realtime for `duration` s with the hostile peer sending a broken and a
/// garbage sample on each topic every 5 ms; returns the graph's trajectory and logs.
fn attacked_run(config: &str, duration: f64, extra: &[&str]) -> (Table, Graph) {
    let mut params = vec![
        "sim_robot:mode:=realtime".to_string(),
        "balance_controller:mode:=realtime".to_string(),
        format!("sim_robot:duration:={duration}"),
    ];
    params.extend(extra.iter().map(|s| s.to_string()));
    let p: Vec<&str> = params.iter().map(String::as_str).collect();
    let mut g = Graph::start(config, &p);
    let peer = Hostile::start(g.domain, Duration::from_millis(5));
    let (mut sim, csv) = g.spawn_sim();
    let code = sim.wait().unwrap().code();
    let sent = peer.finish();
    println!("hostile peer sent (broken, garbage, 10 MB): {sent:?}");
    let logs = g.logs();
    assert_eq!(code, Some(0), "sim_robot: {logs}");
    for (name, code) in g.stop_all() {
        assert_eq!(code, Some(0), "{name} did not stop cleanly: {logs}");
    }
    for (topic, (broken, garbage, _)) in &sent {
        if topic != "/imu" || config.contains("gifu") {
            assert!(
                *broken > 100 && *garbage > 100,
                "the peer hardly attacked {topic}: {sent:?}"
            );
        }
    }
    (Table::read(&csv), g)
}

#[test]
fn the_planar_graph_survives_a_hostile_peer_and_reaches_table1_posture() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (rows, g) = attacked_run("config/ito2017_table1.yaml", 8.0, &[]);
    let theta = rows.column("theta");
    let last = theta[theta.len() - 1];
    println!("theta at 8 s under attack: {last}");
    // Without the peer the posture is within 2e-3 rad of -alpha = -0.1 at 15 s
    // (planar_realtime.rs); at 8 s it is within 0.02 (recording.rs, lockstep, 3 s).
    assert!((last + 0.1).abs() < 0.02, "theta {last}: {}", g.logs());
    assert!(rows.column("tau").iter().all(|t| t.is_finite()));
    for node in [
        "cop_estimator",
        "state_estimator",
        "balance_controller",
        "sim_robot",
    ] {
        let log = g.log(node);
        assert!(
            log.contains("refused") || log.contains("cannot decode"),
            "{node} says nothing of what it refused:\n{log}"
        );
    }
}

#[test]
fn the_gifu_biped_graph_survives_a_hostile_peer_and_stands() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // The IMU, the floating-base state estimator and the ankle_biped law; 5 s (the
    // posture hold ends at 2 s, then the law balances).
    let (rows, g) = attacked_run("config/ito2017_gifu_slope.yaml", 5.0, &[]);
    assert!(
        rows.text("fell").iter().all(|f| *f == "false"),
        "{}",
        g.logs()
    );
    let z = rows.column("base_z");
    assert!(
        z[z.len() - 1] > 0.9 * z[0],
        "base {} m from {} m: {}",
        z[z.len() - 1],
        z[0],
        g.logs()
    );
    for node in [
        "cop_estimator",
        "state_estimator",
        "balance_controller",
        "sim_robot",
    ] {
        let log = g.log(node);
        assert!(
            log.contains("refused") || log.contains("cannot decode"),
            "{node} says nothing of what it refused:\n{log}"
        );
    }
    assert!(
        g.log("state_estimator").contains("refused a imu sample"),
        "{}",
        g.log("state_estimator")
    );
}
