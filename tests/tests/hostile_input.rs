//! Hostile input: a peer on the domain publishes, beside the real publishers, broken copies
//! of every topic the nodes read (tests/src/hostile.rs: arrays of disagreeing lengths, empty
//! arrays, names duplicated, unknown or missing, NaN/±Inf/subnormal/huge values, stamps
//! backwards, far ahead, zero or malformed, foreign frames, 10 MB arrays, and bytes that are
//! not CDR) all through a run. No node may crash or act on them:
//! - in lockstep the attacked run is bit-identical to the same run without the peer (any
//!   broken sample a node acted on would change some step);
//! - in realtime every node is still running at the end, and the robot reaches the
//!   posture it reaches without the peer;
//! - each node's log names what it refused, and every node exits 0 on SIGINT.
//!
//! In realtime the peer's rate is kept below what loads the machine, and it sends no 10 MB
//! samples (the lockstep runs have them): this is not the flooding test
//! (docs/robustness.md: the resends of eight 10 MB samples, or 8 000 broken samples a
//! second, make the realtime loop miss most deadlines). A timing test: its own binary, one
//! graph at a time.

use integration_tests::hostile::Hostile;
use integration_tests::{Graph, Table};
use std::sync::Mutex;
use std::time::Duration;

static SERIAL: Mutex<()> = Mutex::new(());

/// Runs `config` with `params` and, if `attack`, the hostile peer sending a broken and a
/// garbage sample on each of the eight topics every `period` (and with `huge` one 10 MB
/// sample on each); returns the trajectory CSV's
/// text and the graph, every node stopped.
fn run(config: &str, params: &[&str], attack: Option<(Duration, bool)>) -> (String, Graph) {
    let mut g = Graph::start(config, params);
    let peer = attack.map(|(period, huge)| Hostile::start(g.domain, period, huge));
    let (mut sim, csv) = g.spawn_sim();
    if let Some(peer) = &peer {
        // The peer discovers the graph and learns every topic's samples (loop_timing comes
        // every 100 steps) while the machine is quiet: under the attack's load rustdds's
        // discovery was seen to miss the controller's and the estimator's publishers.
        g.wait_for_handshake(Duration::from_secs(60), Duration::from_millis(5));
        std::thread::sleep(Duration::from_millis(300));
        peer.attack();
    }
    let code = sim.wait().unwrap().code();
    if let Some(peer) = peer {
        let sent = peer.finish();
        println!("hostile peer sent (broken, garbage, 10 MB): {sent:?}");
        for (topic, (broken, garbage, _)) in &sent {
            if topic != "/imu" || config.contains("gifu") {
                assert!(
                    *broken > 50 && *garbage > 50,
                    "the peer hardly attacked {topic}: {sent:?}"
                );
            }
        }
    }
    let logs = g.logs();
    assert_eq!(code, Some(0), "sim_robot: {logs}");
    for (name, code) in g.stop_all() {
        assert_eq!(code, Some(0), "{name} did not stop cleanly: {logs}");
    }
    (std::fs::read_to_string(csv).unwrap(), g)
}

/// Every node of `g` says in its log what it refused.
fn says_what_it_refused(g: &Graph, nodes: &[&str]) {
    for node in nodes {
        let log = g.log(node);
        assert!(
            log.contains("refused a ") || log.contains("cannot decode"),
            "{node} says nothing of what it refused:\n{log}"
        );
    }
}

const NODES: [&str; 4] = [
    "cop_estimator",
    "state_estimator",
    "balance_controller",
    "sim_robot",
];

#[test]
fn a_lockstep_run_under_attack_is_bit_identical_to_one_without() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    for (config, params) in [
        (
            "config/ito2017_table1.yaml",
            vec!["sim_robot:duration:=3.0"],
        ),
        (
            "config/ito2017_gifu_slope.yaml",
            vec!["sim_robot:duration:=3.0"],
        ),
    ] {
        let (clean, _) = run(config, &params, None);
        let (attacked, g) = run(config, &params, Some((Duration::from_millis(5), true)));
        assert!(
            clean.lines().count() == 3002,
            "{config}: {} rows",
            clean.lines().count()
        );
        let first = clean.lines().zip(attacked.lines()).find(|(a, b)| a != b);
        assert!(
            clean == attacked,
            "{config}: the attacked run differs from the clean one, first\n  {first:?}\n{}",
            g.logs()
        );
        says_what_it_refused(&g, &NODES);
        if config.contains("gifu") {
            assert!(
                g.log("state_estimator").contains("refused a imu sample"),
                "{}",
                g.log("state_estimator")
            );
        }
    }
}

#[test]
fn the_realtime_planar_graph_under_attack_reaches_table1_posture() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let params = [
        "sim_robot:mode:=realtime",
        "balance_controller:mode:=realtime",
        "sim_robot:duration:=8.0",
    ];
    let (csv, g) = run(
        "config/ito2017_table1.yaml",
        &params,
        Some((Duration::from_millis(20), false)),
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.csv");
    std::fs::write(&path, csv).unwrap();
    let rows = Table::read(&path);
    let theta = rows.column("theta");
    let last = theta[theta.len() - 1];
    println!("theta at 8 s under attack: {last}");
    // Without the peer the posture is within 2e-3 rad of -alpha = -0.1 at 15 s
    // (planar_realtime.rs); at 8 s it is within 0.02 (recording.rs, lockstep, 3 s).
    assert!((last + 0.1).abs() < 0.02, "theta {last}: {}", g.logs());
    assert!(rows.column("tau").iter().all(|t| t.is_finite()));
    says_what_it_refused(&g, &NODES);
}
