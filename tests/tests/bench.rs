//! The benchmark runs end to end (a `--quick` run: seconds instead of minutes) and writes
//! a well-formed report. Not timed: the figures are the benchmark's business, this checks
//! that every measurement ran and was reported.

use integration_tests::{domain_id, root};
use serde_json::Value;
use std::process::Command;

#[test]
fn quick_bench_writes_a_complete_report() {
    let out = tempfile::tempdir().unwrap();
    let res = Command::new(root().join("target/release/bench"))
        .args([
            "run",
            "--quick",
            "--rt-priority",
            "0",
            "--domain",
            &domain_id().to_string(),
        ])
        .arg("-o")
        .arg(out.path())
        .current_dir(root())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&res.stderr);
    assert!(res.status.success(), "{err}");
    let r: Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("report.json")).unwrap())
            .unwrap();
    assert!(r["machine"]["cores"].as_u64().unwrap() >= 1);
    assert!(!r["machine"]["cpu"].as_str().unwrap().is_empty());
    for run in r["realtime"].as_array().unwrap() {
        let sim = &run["processes"]["sim_robot"];
        let lat = &sim["stats"]["histograms"]["loop_latency"];
        assert!(lat["count"].as_u64().unwrap() > 1000, "{run}");
        assert!(lat["p50_us"].as_f64().unwrap() > 0.0);
        assert!(sim["stats"]["counters"]["steps"].as_u64().unwrap() >= 3000);
        for node in [
            "sim_robot",
            "cop_estimator",
            "state_estimator",
            "balance_controller",
        ] {
            let p = &run["processes"][node];
            assert!(
                p["cpu_percent_of_one_core"].as_f64().unwrap() > 0.0,
                "{node}: {p}"
            );
            assert!(p["peak_rss_kb"].as_u64().unwrap() > 1000, "{node}: {p}");
        }
    }
    // The cost of DDS Security: the same graph unsecured, then secured.
    let security = r["security"].as_array().unwrap();
    assert_eq!(security.len(), 2, "{security:?}");
    for (run, secured) in security.iter().zip([false, true]) {
        assert_eq!(run["secured"], secured, "{run}");
        let lat = &run["processes"]["sim_robot"]["stats"]["histograms"]["loop_latency"];
        assert!(lat["count"].as_u64().unwrap() > 1000, "{run}");
    }
    let md = std::fs::read_to_string(out.path().join("report.md")).unwrap();
    assert!(
        md.contains("## DDS Security") && md.contains("Secured / unsecured"),
        "{md}"
    );
    // A slow or stalled peer: the graph alone, then beside each noisy peer, each of which
    // ran (its own count) while the loop did; then the secured graph alone and beside
    // the flood.
    let noisy = r["noisy"].as_array().unwrap();
    let peers: Vec<(&Value, &Value)> = noisy
        .iter()
        .map(|run| (&run["noise"], &run["secured"]))
        .collect();
    let (unsecured, secured) = (&Value::Bool(false), &Value::Bool(true));
    assert_eq!(
        peers,
        [
            (&Value::Null, unsecured),
            (&"churn".into(), unsecured),
            (&"flood".into(), unsecured),
            (&"stalled".into(), unsecured),
            (&Value::Null, secured),
            (&"flood".into(), secured),
        ]
    );
    for run in noisy {
        if !run["noise"].is_null() {
            assert!(run["noise_count"].as_u64().unwrap() > 0, "{run}");
        }
        let lat = &run["processes"]["sim_robot"]["stats"]["histograms"]["loop_latency"];
        // The loop ran beside the peer. The flood (100 kHz on the wire since the direct
        // best-effort send, vendor patch 0011) can make the unsecured robot fall within
        // the quick run's second (docs/robustness.md): that is the report's target, not
        // this check. The secured graph (the shipped configuration, `inputs: sensors`,
        // so the controller's enclave must grant it the sensors) never matches the
        // stranger's writer.
        let least = if run["noise"] == "flood" && run["secured"] == false {
            1
        } else {
            500
        };
        assert!(lat["count"].as_u64().unwrap() >= least, "{run}");
    }
    assert_eq!(
        noisy[3]["noise_count"].as_u64(),
        Some(6),
        "one reader per loop topic"
    );
    assert!(md.contains("## Beside a noisy peer"), "{md}");
    for run in r["lockstep"].as_array().unwrap() {
        let c = &run["processes"]["sim_robot"]["stats"]["counters"];
        assert_eq!(c["steps"].as_u64(), Some(2000), "{run}");
        assert!(c["run_wall_us"].as_u64().unwrap() > 0);
    }
    assert!(r["simulator"]["steps_per_s"].as_f64().unwrap() > 0.0);
    assert_eq!(r["simulator"]["flat_steps"], r["simulator"]["steps"]);
    assert!((r["in_process"]["final_theta"].as_f64().unwrap() + 0.088).abs() < 0.01);
    for p in r["pingpong"].as_array().unwrap() {
        assert_eq!(p["matched"], true, "{p}");
        let n = p["round_trip_us"]["count"].as_u64().unwrap();
        assert!(n >= 290, "{p}");
        // Every round trip split into its five stages, and the threads that carried them.
        let stages = p["stages"].as_array().unwrap();
        assert_eq!(stages.len(), 5, "{p}");
        for st in stages {
            assert_eq!(st["us"]["count"].as_u64(), Some(n), "{st}");
        }
        for side in ["ping", "echo"] {
            let threads = p["threads_per_round_trip"][side].as_array().unwrap();
            assert!(
                threads.iter().any(|t| t["wakeups"].as_f64().unwrap() > 0.5),
                "{side}: {threads:?}"
            );
        }
    }
    // The floor: raw UDP between two processes.
    assert_eq!(r["udp"]["matched"], true, "{}", r["udp"]);
    assert!(r["udp"]["round_trip_us"]["count"].as_u64().unwrap() >= 290);
    let floor = r["timer_floor"].as_array().unwrap();
    assert_eq!(floor.len(), 3, "{floor:?}");
    for t in floor {
        assert_eq!(t["ticks"].as_u64(), Some(1500), "{t}");
        assert_eq!(t["lateness"]["count"].as_u64(), Some(1500), "{t}");
        let m = t["implied_misses"].as_array().unwrap();
        assert_eq!(m.len(), 4, "{t}");
        // A longer loop can only miss more.
        assert!(m[0]["misses"].as_u64() <= m[3]["misses"].as_u64(), "{t}");
    }
    assert_eq!(floor[2]["cpu_latency_us"], Value::Null);
    assert_eq!(floor[0]["cpu_latency_us"].as_u64(), Some(0));
    assert_eq!(floor[0]["overrun"], "rephase");
    assert_eq!(floor[1]["overrun"], "catch_up");
    // Catching up never restarts the grid, so it never lags.
    assert_eq!(floor[1]["rephased_ticks"].as_u64(), Some(0), "{}", floor[1]);
    assert_eq!(floor[1]["lag_ms"].as_f64(), Some(0.0), "{}", floor[1]);
    // The simulator reports its policy's doing in every realtime run.
    let names: Vec<&str> = r["realtime"]
        .as_array()
        .unwrap()
        .iter()
        .map(|run| {
            let c = &run["processes"]["sim_robot"]["stats"]["counters"];
            assert!(c["rephased_ticks"].as_u64().is_some(), "{run}");
            if run["overrun"] == "catch_up" {
                assert_eq!(c["rephased_ticks"].as_u64(), Some(0), "{run}");
            }
            run["name"].as_str().unwrap()
        })
        .collect();
    assert!(
        names.contains(&"realtime_sensors_pinned_catch_up"),
        "{names:?}"
    );
    assert!(r["memory"]["processes"]["sim_robot"]["rss_kb_after_warmup"]
        .as_u64()
        .is_some());
    // The humanoid: the estimators as nodes and composed into the controller, in lockstep
    // and realtime; the composed runs' estimate is timed in the controller.
    let humanoid = r["humanoid"].as_array().unwrap();
    let kinds: Vec<(&str, &str)> = humanoid
        .iter()
        .map(|run| {
            (
                run["mode"].as_str().unwrap(),
                run["inputs"].as_str().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        kinds,
        [
            ("lockstep", "estimators"),
            ("lockstep", "sensors"),
            ("realtime", "estimators"),
            ("realtime", "sensors")
        ],
        "{humanoid:?}"
    );
    for run in humanoid {
        let ctl = &run["processes"]["balance_controller"]["stats"];
        let steps = run["processes"]["sim_robot"]["stats"]["counters"]["steps"]
            .as_u64()
            .unwrap();
        assert!(steps > 1000, "{run}");
        let estimates = ctl["histograms"]["estimate"]["count"].as_u64();
        if run["inputs"] == "sensors" {
            // Timed in the controller. Not one per step: in realtime a best-effort imu
            // or load_cells sample lost under load leaves its step without a match.
            assert!(estimates.is_some_and(|n| n > 0), "{run}");
        } else {
            assert_eq!(estimates, None, "{run}");
        }
    }
    let alone = &r["humanoid_estimate"]["estimate"];
    assert_eq!(alone["count"].as_u64(), Some(20_000), "{alone}");
    assert!(alone["p50_us"].as_f64().unwrap() > 0.0, "{alone}");
    let targets = r["targets"].as_array().unwrap();
    // 7 realtime runs x 3 targets, 4 noisy peers, 3 lockstep runs, 4 humanoid runs x 2,
    // the simulator, memory; with ddsperf (the test command installs it), the four ratios
    // to Cyclone's round trip.
    let cyclone = r["ddsperf"]["installed"] == true;
    assert_eq!(targets.len(), if cyclone { 42 } else { 38 }, "{targets:?}");
    if cyclone {
        let d = &r["ddsperf"];
        assert!(d["count"].as_f64().unwrap() > 1000.0, "{d}");
        let (p50, p99) = (d["p50_us"].as_f64().unwrap(), d["p99_us"].as_f64().unwrap());
        assert!(p50 > 0.0 && p99 >= p50, "{d}");
        assert!(md.contains("## Against Cyclone DDS"), "{md}");
        assert!(md.contains("## Where a round trip's time goes"), "{md}");
    }
    let md = std::fs::read_to_string(out.path().join("report.md")).unwrap();
    for want in [
        "# Real-time loop benchmark",
        "Machine:",
        "## Targets",
        "ping-pong",
        "Lockstep throughput",
        "Timer floor",
        "realtime_sensors_pinned_halting",
        "realtime_sensors_pinned_estimators_on_cpu1",
        "realtime_sensors_pinned_event_loop_send",
        "through rustdds's event loop",
        "grid restarts",
        "## The humanoid",
        "humanoid_realtime_sensors_pinned",
        "The estimate alone, in one process",
    ] {
        assert!(md.contains(want), "report.md lacks {want}");
    }
}
