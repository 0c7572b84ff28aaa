//! Recording experiments: bags written by the real `bag_recorder` next to the real graph,
//! opened by two independent readers (Python rosbags and mcap, tests/python/read_bag.py);
//! SIGKILL recovery with `bag_reindex`; bad input that must exit 2 before recording.

use integration_tests::{
    bin, check_end_to_end, domain_id, interrupt, read_bag, read_csv, recorder_counts,
    report_summary, spawn_recorder, wait_for_lines, Graph,
};
use serde_json::Value;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// The simulator's reliable topics. `/clock` is best-effort (rclcpp's ClockQoS), so under
/// load a sample may be dropped on the wire before any recorder sees it.
const SIM_TOPICS: [&str; 3] = ["/joint_states", "/load_cells", "/sim/ground_truth"];
const LOOP_TOPICS: [&str; 4] = [
    "/cop",
    "/kinematic_state",
    "/joint_commands",
    "/controller/status",
];

fn metadata_counts(bag: &Path) -> (u64, Vec<(String, u64)>) {
    let info = rosbag::BagInfo::read(bag).unwrap();
    let topics = info
        .topics_with_message_count
        .iter()
        .map(|t| (t.topic_metadata.name.clone(), t.message_count))
        .collect();
    (info.message_count, topics)
}

fn count(v: &Value, reader: &str, topic: &str, field: &str) -> u64 {
    v[reader]["topics"][topic][field]
        .as_u64()
        .unwrap_or_else(|| panic!("{reader}: no {field} for {topic}: {v}"))
}

/// How many messages of `topic` the reader found: a topic of the bag without messages
/// (the recorder subscribes to every suite topic; `imu` and `sim/robot_state` have a
/// publisher only with `model: urdf`) has none to find.
fn messages(v: &Value, reader: &str, topic: &str) -> u64 {
    if v[reader]["topics"][topic].is_null() {
        0
    } else {
        count(v, reader, topic, "count")
    }
}

/// Runs launch_scripts/experiment.sh on Table 1's config, recording a bag.
fn experiment(extra: &[&str]) -> (i32, tempfile::TempDir) {
    integration_tests::experiment("config/ito2017_table1.yaml", extra, true)
}

/// Every step of the run is in the bag once per sim topic, and in both readers; loop
/// topics have one message per step stamp; the recorder wrote all it received. With
/// `lossy` (realtime: the loop's topics are best-effort, SensorDataQoS) a sample may be
/// lost on the wire before the recorder sees it, or an estimator that falls behind drops
/// an input: then at least 99 % of the steps on the simulator's topics (sim → recorder)
/// and 98 % on the estimators' and controller's. What the recorder received it wrote.
fn check_complete_bag(out: &Path, steps: u64, lossy: bool) -> Value {
    check_bag(out, steps, lossy, 900)
}

/// [`check_complete_bag`] with at least `clock_permille` of the steps on `/clock`.
/// Returns what the independent readers found, for the caller's own checks.
fn check_bag(out: &Path, steps: u64, lossy: bool, clock_permille: u64) -> Value {
    let enough_for = |n: u64, permille: u64| {
        if lossy {
            n * 1000 >= steps * permille && n <= steps
        } else {
            n == steps
        }
    };
    let enough = |n: u64| enough_for(n, 990);
    let bag = out.join("bag");
    let v = read_bag(&bag);
    let (total, topics) = metadata_counts(&bag);
    for (name, n) in &topics {
        assert_eq!(messages(&v, "rosbags", name), *n, "{name}");
        assert_eq!(messages(&v, "mcap", name), *n, "{name}");
    }
    for t in SIM_TOPICS {
        // One message per step; step 0 may repeat (the handshake re-sends it until the
        // controller answers), no other step may.
        let n = count(&v, "rosbags", t, "distinct_stamps");
        let span = (
            &v["rosbags"]["topics"][t]["first_stamp"],
            &v["rosbags"]["topics"][t]["last_stamp"],
        );
        assert!(
            enough(n),
            "{t}: {n} of {steps} steps, stamps {span:?}; sim_robot.log:\n{}",
            std::fs::read_to_string(out.join("sim_robot.log")).unwrap_or_default()
        );
        let repeated = &v["rosbags"]["topics"][t]["repeated_stamps"];
        assert!(
            repeated
                .as_array()
                .is_some_and(|r| r.iter().all(|x| x == 0)),
            "{t}: repeated stamps {repeated}"
        );
        if !lossy {
            assert_eq!(count(&v, "rosbags", t, "first_stamp"), 0, "{t}");
        }
    }
    let clock = count(&v, "rosbags", "/clock", "distinct_stamps");
    assert!(
        clock <= steps && clock * 1000 >= steps * clock_permille,
        "/clock: {clock} of {steps}"
    );
    for t in LOOP_TOPICS {
        let n = count(&v, "rosbags", t, "distinct_stamps");
        assert!(enough_for(n, 980), "{t}: {n} of {steps} step stamps");
    }
    let (received, written) = recorder_counts(&out.join("bag_recorder.log"));
    assert_eq!(received, written, "the recorder lost messages");
    assert_eq!(written, total, "metadata.yaml disagrees with the recorder");
    // The recorded ground truth ends where the simulator's own trajectory ends.
    let rows = read_csv(&out.join("trajectory.csv"));
    assert_eq!(rows.len() as u64, steps);
    if !lossy {
        let last = v["mcap"]["last_theta"].as_f64().unwrap();
        assert!((last - rows[rows.len() - 1].theta).abs() < 1e-9, "{last}");
    }
    v
}

#[test]
fn experiment_bag_holds_every_step_and_opens_in_independent_readers() {
    let (code, out) = experiment(&["-p", "sim_robot:duration:=3.0"]);
    assert_eq!(
        code,
        0,
        "experiment failed: {:?}",
        std::fs::read_dir(out.path())
    );
    let v = check_complete_bag(out.path(), 3001, false);
    // A clean exit says nothing alarming: each node drops its readers and writers before
    // its DDS node, which rustdds otherwise logged as an error per entity (its event loop
    // already gone: `Cannot remove Writer ... Disconnected`).
    for node in [
        "cop_estimator",
        "state_estimator",
        "balance_controller",
        "sim_robot",
    ] {
        let log = std::fs::read_to_string(out.path().join(format!("{node}.log"))).unwrap();
        let late: Vec<&str> = log
            .lines()
            .filter(|l| l.contains("Cannot remove") && l.contains("Disconnected"))
            .collect();
        assert!(late.is_empty(), "{node}.log: {late:#?}");
        // Each reports what its loop allocated per pass, counted on its own thread
        // (node_runtime::alloc_count), over the passes after the first 1000.
        let passes = log
            .lines()
            .find_map(|l| l.split("allocations on the ").nth(1))
            .and_then(|rest| rest.split("passes ").nth(1))
            .and_then(|n| n.split(',').next())
            .and_then(|n| n.parse::<u64>().ok());
        assert!(
            passes.is_some_and(|n| n >= 1000),
            "{node}.log reports no loop allocations over 1000 passes or more: {passes:?}"
        );
    }
    // The final posture of Table 1 is already close to -alpha = -0.1 after 3 s.
    let theta = v["mcap"]["last_theta"].as_f64().unwrap();
    assert!((theta + 0.1).abs() < 0.02, "theta(3 s) = {theta}");
    // Lockstep waits for every command: no deadline miss end to end.
    let (_, misses) = check_end_to_end(&v, 3001);
    assert_eq!(misses, 0);

    // The report made from the bag agrees with the simulator's own trajectory file.
    let s = &report_summary(out.path(), &["theta", "cop", "forces", "torque"]);
    let rows = read_csv(&out.path().join("trajectory.csv"));
    assert!((s["final_theta"].as_f64().unwrap() - rows[rows.len() - 1].theta).abs() < 1e-9);
    let min_f = rows
        .iter()
        .map(|r| r.heel.min(r.toe))
        .fold(f64::INFINITY, f64::min);
    assert!(
        (s["min_contact_force"].as_f64().unwrap() - min_f).abs() < 1e-6,
        "{s} vs {min_f}"
    );
    let max_tau = rows.iter().map(|r| r.tau.abs()).fold(0.0, f64::max);
    assert!(
        (s["max_abs_torque"].as_f64().unwrap() - max_tau).abs() < 1e-6,
        "{s} vs {max_tau}"
    );
    assert_eq!(s["fell"], false);
}

#[test]
fn realtime_minute_at_1khz_loses_nothing() {
    // 60 s of the realtime graph at 1 kHz: 9 of the 11 suite topics carry messages
    // (imu and sim/robot_state only with model: urdf), about 480 000 messages.
    let (code, out) = experiment(&["--realtime", "-p", "sim_robot:duration:=60.0"]);
    assert_eq!(code, 0, "experiment failed");
    let v = check_complete_bag(out.path(), 60_001, true);
    let (latency, misses) = check_end_to_end(&v, 60_001);
    println!("controller status end to end: latency {latency} s, {misses} deadline misses");
}

/// A recorder the host deschedules again and again (here: stopped 50 ms in every 250 ms,
/// a fifth of the time, all through a 10 s lockstep run) still records every step of the
/// reliable topics (all but the best-effort /clock): what
/// overflowed its socket while it was stopped is resent from the writers' history (a
/// second of the loop, `LOOP_DEPTH`), and the simulator waits for the last step's
/// acknowledgments before it goes. With rclcpp's writer depth of 10 and a 100 ms pause at
/// the end instead, this run lost its last steps (9999 of 10001), and one stalled 80 ms in
/// every 180 ms recorded half of them.
#[test]
fn a_recorder_stalled_again_and_again_loses_no_step_in_lockstep() {
    let g = Graph::start("config/ito2017_table1.yaml", &["sim_robot:duration:=10.0"]);
    let (mut rec, _bag, _log) = g.record(&[]);
    let (mut sim, _csv) = g.spawn_sim_with(&["sim_robot:handshake_min_subscribers:=2"]);
    g.wait_for_handshake(Duration::from_secs(60), Duration::from_millis(10));
    let mut stalls = 0;
    let code = loop {
        if let Some(s) = sim.try_wait().unwrap() {
            break s.code();
        }
        integration_tests::pause_process(&rec, Duration::from_millis(50));
        stalls += 1;
        std::thread::sleep(Duration::from_millis(200));
    };
    assert_eq!(code, Some(0), "{}", g.logs());
    assert_eq!(integration_tests::interrupt(&mut rec), Some(0));
    println!("recorder stalled {stalls} times for 50 ms");
    assert!(stalls >= 20, "only {stalls} stalls");
    // /clock is best-effort (rclcpp's ClockQoS): what overflowed the stopped recorder's
    // socket is gone, and nobody resends it. (Measured: 84 % of the steps recorded while
    // every reliable sample was answered with an ACKNACK; since rustdds patch 0016 the
    // recorder drains its socket faster than it fills in 50 ms, and all 10 001 were.)
    let v = check_bag(g.dir.path(), 10_001, false, 0);
    // And the recorder says so: /clock's holes counted from the sequence numbers (none
    // when it says nothing of them), which with what arrived make up every step from the
    // first /clock sample it got to the last (the bag's own stamps, 1 ms apart); none on
    // the reliable topics. Samples before the first or after the last one seen leave no
    // hole to count (in CI the recorder got 8157 and counted 1408 missing: 436 steps
    // short of the run's 10 001).
    let log = g.log("bag_recorder");
    let clock = log
        .lines()
        .find(|l| l.contains("/clock: received"))
        .unwrap_or_else(|| panic!("no /clock count: {log}"));
    let after = clock.split_once("/clock: ").map_or("", |(_, rest)| rest);
    let n: Vec<u64> = after
        .split(|c: char| !c.is_ascii_digit())
        .filter_map(|w| w.parse().ok())
        .collect();
    let (received, missing) = match n[..] {
        [received, _written] => (received, 0),
        [received, _written, missing] => (received, missing),
        _ => panic!("unreadable /clock count: {clock}"),
    };
    println!("{clock}");
    let c = &v["rosbags"]["topics"]["/clock"];
    let stamp = |k: &str| {
        c[k].as_u64()
            .unwrap_or_else(|| panic!("/clock: no {k} in the bag: {c}"))
    };
    let (first, last, count) = (stamp("first_stamp"), stamp("last_stamp"), stamp("count"));
    assert_eq!(
        count, received,
        "the recorder wrote every /clock it counted"
    );
    // Step 0's handshake re-sends are stamps seen twice, not steps.
    let resent = count - stamp("distinct_stamps");
    let span = (last - first) / 1_000_000 + 1;
    println!(
        "/clock in the bag: {} to {} ms of sim time ({span} steps), {count} samples, {resent} of them re-sent",
        first / 1_000_000,
        last / 1_000_000
    );
    assert_eq!(
        received + missing,
        span + resent,
        "received {received} + missing {missing} is not the {span} steps between the first /clock the recorder got and the last ({resent} re-sent): {clock}"
    );
    let reliable_losses: Vec<&str> = log
        .lines()
        .filter(|l| l.contains("never arrived (reliable"))
        .collect();
    assert!(reliable_losses.is_empty(), "{reliable_losses:?}");
}

/// Nodes stopped while the recorder is behind wait until it has their last samples: the
/// recorder is stopped (SIGSTOP) from the handshake to the end of a 3 s lockstep run, so
/// that nearly all of the run overflows its socket and must be resent from the writers'
/// histories; then the reactive nodes get SIGINT, as experiment.sh sends them when the
/// simulator is done, and the recorder goes on only a second later. A node that exits at
/// once takes with it every sample the recorder has not acknowledged (the failure seen on
/// a loaded machine: 6690 of 8001 kinematic_state messages in a humanoid run's bag); with
/// the driver's exit flush (`dds_link::EXIT_ACK_WAIT`) the bag has every step.
#[test]
fn nodes_stopped_while_the_recorder_is_behind_wait_until_it_has_their_samples() {
    let steps = 3001;
    let mut g = Graph::start("config/ito2017_table1.yaml", &["sim_robot:duration:=3.0"]);
    let (mut rec, _bag, _log) = g.record(&[]);
    let (mut sim, csv) = g.spawn_sim_with(&["sim_robot:handshake_min_subscribers:=2"]);
    g.wait_for_handshake(Duration::from_secs(60), Duration::from_millis(1));
    assert!(integration_tests::send_signal(rec.id(), "STOP"));
    // The trajectory is complete when the last step is done: the simulator then waits
    // for the recorder's acknowledgments.
    let start = Instant::now();
    while std::fs::read_to_string(&csv)
        .unwrap_or_default()
        .lines()
        .count()
        < steps + 1
    {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the run did not end: {}",
            g.logs()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    for n in ["cop_estimator", "state_estimator", "balance_controller"] {
        assert!(integration_tests::send_signal(g.pid(n), "INT"));
    }
    std::thread::sleep(Duration::from_secs(1));
    assert!(integration_tests::send_signal(rec.id(), "CONT"));
    let code = integration_tests::wait_for_exit(&mut sim, Duration::from_secs(30))
        .unwrap_or_else(|e| panic!("sim_robot {e}: {}", g.logs()));
    assert_eq!(code.code(), Some(0), "{}", g.logs());
    for (n, code) in g.stop_all() {
        assert_eq!(code, Some(0), "{n}: {}", g.logs());
    }
    assert_eq!(interrupt(&mut rec), Some(0));
    for n in ["cop_estimator", "state_estimator", "balance_controller"] {
        assert!(
            !g.log(n).contains("has not received everything"),
            "{n}: {}",
            g.log(n)
        );
    }
    check_bag(g.dir.path(), steps as u64, false, 0);
    let log = g.log("bag_recorder");
    assert!(!log.contains("never arrived (reliable"), "{log}");
}

#[test]
fn killed_recorder_leaves_a_bag_that_reindex_makes_whole() {
    let g = Graph::start("config/ito2017_table1.yaml", &["sim_robot:duration:=30.0"]);
    let (mut rec, bag, _log) = g.record(&[]);
    let (mut sim, _csv) = g.spawn_sim_with(&["sim_robot:handshake_min_subscribers:=2"]);
    // Let it record a few seconds (several flushes), then kill it without warning.
    let start = Instant::now();
    assert!(wait_for_lines(
        &g.dir.path().join("sim_robot.log"),
        "handshake took",
        1,
        Duration::from_secs(30)
    ));
    std::thread::sleep(Duration::from_secs(3));
    rec.kill().unwrap();
    rec.wait().unwrap();
    let _ = sim.kill();
    let _ = sim.wait();
    assert!(
        !bag.join("metadata.yaml").exists(),
        "a killed recorder wrote metadata"
    );

    let out = Command::new(bin("bag_reindex")).arg(&bag).output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("rewritten with a summary"), "{stdout}");
    let (total, topics) = metadata_counts(&bag);
    let v = read_bag(&bag);
    let mut sum = 0;
    for (name, n) in &topics {
        assert_eq!(messages(&v, "rosbags", name), *n, "{name}");
        assert_eq!(messages(&v, "mcap", name), *n, "{name}");
        sum += n;
    }
    assert_eq!(sum, total);
    // What survives is a gap-free prefix of the run: steps 0..n of the ground truth, and
    // at least the seconds flushed before the kill (flush interval 0.5 s; ~1800 steps/s).
    let n = count(&v, "rosbags", "/sim/ground_truth", "count");
    assert_eq!(
        count(&v, "rosbags", "/sim/ground_truth", "distinct_stamps"),
        n
    );
    assert_eq!(count(&v, "rosbags", "/sim/ground_truth", "first_stamp"), 0);
    assert_eq!(
        count(&v, "rosbags", "/sim/ground_truth", "last_stamp"),
        (n - 1) * 1_000_000
    );
    assert!(
        n >= 1000,
        "only {n} steps recovered after {:?}",
        start.elapsed()
    );
}

#[test]
fn sigterm_finishes_the_bag_and_bad_input_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("idle");
    let log = dir.path().join("idle.log");
    let mut rec = spawn_recorder(
        domain_id(),
        &["-o", bag.to_str().unwrap(), "--compression", "zstd"],
        &log,
    );
    // The suite's 17: the loop's 12 and robot_description, /tf_static, /tf, markers,
    // controller/markers.
    assert!(wait_for_lines(
        &log,
        "recording 17 topics",
        1,
        Duration::from_secs(20)
    ));
    let _ = Command::new("kill")
        .args(["-TERM", &rec.id().to_string()])
        .status();
    assert_eq!(rec.wait().unwrap().code(), Some(0));
    let (total, topics) = metadata_counts(&bag);
    assert_eq!((total, topics.len()), (0, 17));

    let run = |args: &[&str]| {
        let out = Command::new(bin("bag_recorder"))
            .args(args)
            .env("ROS_DOMAIN_ID", domain_id().to_string())
            .output()
            .unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    let file = dir.path().join("a_file");
    std::fs::write(&file, "x").unwrap();
    let under_file = file.join("bag");
    let new = dir.path().join("new").display().to_string();
    for (args, want) in [
        (vec!["-o", bag.to_str().unwrap()], "already exists"),
        (
            vec!["-o", under_file.to_str().unwrap()],
            "cannot create the bag",
        ),
        (
            vec!["-o", &new, "--topics", "/odom:nav_msgs/msg/Odometry"],
            "nav_msgs/msg/Odometry",
        ),
        (vec!["-o", &new, "--topics", "/nope"], "`/nope`"),
        (
            vec!["-o", &new, "--topics", "/cop", "--use-sim-time"],
            "takes log times from /clock",
        ),
        (
            vec!["-o", &new, "--compression", "rar"],
            "--compression `rar`",
        ),
    ] {
        let (code, err) = run(&args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: `{want}` not in {err}");
    }
    assert!(
        !Path::new(&new).exists(),
        "a refused recorder created its output"
    );
}

#[test]
fn use_sim_time_log_times_follow_the_clock() {
    // `--use-sim-time`, as `ros2 bag record --use-sim-time`: a message's log time is the
    // newest /clock the recorder had taken, not the wall time it arrived.
    let g = Graph::start("config/ito2017_table1.yaml", &["sim_robot:duration:=2.0"]);
    let (mut rec, bag, _log) = g.record(&["--use-sim-time"]);
    let (mut sim, _csv) = g.spawn_sim_with(&["sim_robot:handshake_min_subscribers:=2"]);
    let status = sim.wait().unwrap();
    assert!(status.success(), "{}", g.logs());
    std::thread::sleep(Duration::from_millis(500));
    let _ = Command::new("kill")
        .args(["-INT", &rec.id().to_string()])
        .status();
    assert!(rec.wait().unwrap().success());
    let v = read_bag(&bag);
    let topics = &v["rosbags"]["topics"];
    let lag = |t: &str| {
        let l = &topics[t]["log_minus_stamp"];
        (l[0].as_i64().unwrap(), l[1].as_i64().unwrap())
    };
    // A /clock message is logged at its own time.
    assert_eq!(lag("/clock"), (0, 0), "{}", topics["/clock"]);
    let clocks = count(&v, "rosbags", "/clock", "count");
    assert!(clocks > 1900, "{clocks} /clock messages");
    // A step's sensors are published with its /clock, so they are logged at their own
    // step's time (the median) or an earlier one's. An answer to step k (cop, command) may
    // reach the recorder after the simulator, which waited for it, has already published
    // step k + 1's clock: a step later. Before the recorder's first /clock its clock reads
    // 0, like rclcpp's; a /clock sample lost on the way (it is best-effort) dates the next
    // samples a step earlier. And DDS keeps no order across writers: a reliable sample
    // lost and resent, or one waiting in another socket while the recorder's receive
    // thread was off the CPU, arrives after newer clocks and is logged then (CI saw a
    // sensors sample a step late). A log time taken from anything but the sim clock (a
    // wall time, 1.7e18 ns) is far outside both bounds.
    for (t, usual) in [
        ("/sim/ground_truth", 0),
        ("/joint_states", 0),
        ("/cop", 1_000_000),
        ("/joint_commands", 1_000_000),
    ] {
        let (lo, hi) = lag(t);
        assert!(hi <= 1_000_000_000, "{t}: logged {hi} ns after its stamp");
        assert!(lo >= -2_000_000_000, "{t}: logged {lo} ns before its stamp");
        println!("{t}: {}", topics[t]);
        let median = topics[t]["log_minus_stamp_median"].as_i64().unwrap();
        assert!(
            (-1_000_000..=usual).contains(&median),
            "{t}: logged {median} ns after its stamp at the median: {}",
            topics[t]
        );
    }
}

#[test]
fn regex_and_exclusions_record_topics_that_appear_after_start() {
    // `--regex` with `--exclude-regex` and `--exclude-topics`, as ros2 bag record's; the
    // recorder starts before the simulator, whose topics appear later and are recorded
    // from their first step (the handshake waits for the recorder on two of them).
    let g = Graph::start("config/ito2017_table1.yaml", &["sim_robot:duration:=2.0"]);
    let bag = g.dir.path().join("bag");
    let log = g.dir.path().join("bag_recorder.log");
    let mut rec = spawn_recorder(
        g.domain,
        &[
            "-o",
            bag.to_str().unwrap(),
            "--regex",
            "^/(cop|joint_states|load_cells|kinematic_state|joint_commands)$",
            "--exclude-regex",
            "^/kinematic",
            "--exclude-topics",
            "/joint_commands",
        ],
        &log,
    );
    // The estimators' and controller's topics are there already, the simulator's not.
    assert!(
        wait_for_lines(&log, "discovered /cop", 1, Duration::from_secs(30)),
        "{}",
        std::fs::read_to_string(&log).unwrap_or_default()
    );
    let (mut sim, _csv) = g.spawn_sim_with(&["sim_robot:handshake_min_subscribers:=2"]);
    assert!(sim.wait().unwrap().success(), "{}", g.logs());
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(interrupt(&mut rec), Some(0));
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(text.contains("discovered /joint_states"), "{text}");
    let v = read_bag(&bag);
    for reader in ["rosbags", "mcap"] {
        let mut names: Vec<&String> = v[reader]["topics"].as_object().unwrap().keys().collect();
        names.sort();
        assert_eq!(names, ["/cop", "/joint_states", "/load_cells"], "{reader}");
    }
    let (_, topics) = metadata_counts(&bag);
    for (name, n) in &topics {
        assert_eq!(messages(&v, "rosbags", name), *n, "{name}");
        assert_eq!(messages(&v, "mcap", name), *n, "{name}");
        // Every step, from step 0 (its re-sends may add one).
        let steps = count(&v, "rosbags", name, "distinct_stamps");
        assert_eq!(steps, 2001, "{name}: {steps} steps of 2001");
        assert_eq!(count(&v, "rosbags", name, "first_stamp"), 0, "{name}");
    }
}

#[test]
fn a_qos_overrides_file_sets_the_recorders_subscriptions() {
    // rosbag2's override format. /clock's publisher is best effort: a reliable
    // subscription does not match it, so nothing of /clock is recorded; /cop's is
    // reliable: a best-effort one matches and records it.
    let g = Graph::start("config/ito2017_table1.yaml", &["sim_robot:duration:=2.0"]);
    let file = g.dir.path().join("qos.yaml");
    std::fs::write(
        &file,
        "/clock:\n  reliability: reliable\n/cop:\n  reliability: best_effort\n  history: keep_last\n  depth: 50\n  deadline: {sec: 1, nsec: 0}\n",
    )
    .unwrap();
    let bag = g.dir.path().join("bag");
    let log = g.dir.path().join("bag_recorder.log");
    let mut rec = spawn_recorder(
        g.domain,
        &[
            "-o",
            bag.to_str().unwrap(),
            "--topics",
            "/clock",
            "/cop",
            "--qos-profile-overrides-path",
            file.to_str().unwrap(),
        ],
        &log,
    );
    assert!(
        wait_for_lines(&log, "publisher found on /cop", 1, Duration::from_secs(30)),
        "{}",
        std::fs::read_to_string(&log).unwrap_or_default()
    );
    let (mut sim, _csv) = g.spawn_sim();
    assert!(sim.wait().unwrap().success(), "{}", g.logs());
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(interrupt(&mut rec), Some(0));
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(
        text.contains("QoS from the overrides file: best effort, volatile, keep last 50"),
        "{text}"
    );
    assert!(
        text.contains("QoS from the overrides file: reliable"),
        "{text}"
    );
    assert!(text.contains("deadline not applied"), "{text}");
    let (_, topics) = metadata_counts(&bag);
    let n = |t: &str| topics.iter().find(|(n, _)| n == t).map_or(0, |x| x.1);
    assert_eq!(
        n("/clock"),
        0,
        "a reliable reader matched a best-effort writer"
    );
    // The bag opens in both independent readers, with metadata's counts.
    let v = read_bag(&bag);
    assert_eq!(messages(&v, "rosbags", "/cop"), n("/cop"));
    assert_eq!(messages(&v, "mcap", "/cop"), n("/cop"));
    // Best effort on loopback beside a lockstep loop: what arrives is recorded; the
    // loop waits for each step, so a loss is rare (measured: none), 5 % allowed.
    assert!(n("/cop") >= 1900, "/cop: {} of 2001", n("/cop"));
}

#[test]
fn storage_presets_write_bags_the_independent_readers_open() {
    // rosbag2_storage_mcap's presets: the same run recorded with each opens in both
    // readers with the counts metadata.yaml gives; the zstd ones are smaller.
    let mut sizes = Vec::new();
    for preset in ["none", "fastwrite", "zstd_fast", "zstd_small"] {
        let mut g = Graph::start("config/ito2017_table1.yaml", &["sim_robot:duration:=1.0"]);
        let (mut rec, bag, _log) = g.record(&["--storage-preset-profile", preset]);
        let (mut sim, _csv) = g.spawn_sim_with(&["sim_robot:handshake_min_subscribers:=2"]);
        assert!(sim.wait().unwrap().success(), "{}", g.logs());
        std::thread::sleep(Duration::from_millis(300));
        assert_eq!(interrupt(&mut rec), Some(0), "{preset}");
        g.stop_all();
        let v = read_bag(&bag);
        let (total, topics) = metadata_counts(&bag);
        assert!(
            total > 7_000,
            "{preset}: {total} messages (1001 steps of eight topics)"
        );
        for (name, n) in &topics {
            assert_eq!(messages(&v, "rosbags", name), *n, "{preset} {name}");
            assert_eq!(messages(&v, "mcap", name), *n, "{preset} {name}");
        }
        let bytes: u64 = std::fs::read_dir(&bag)
            .unwrap()
            .map(|f| f.unwrap().metadata().unwrap().len())
            .sum();
        // Nothing lost: every step of every reliable topic of the loop (a writer thread
        // compresses; before it, zstd_small's 4 MiB chunks at zstd's slowest level kept
        // the recorder from taking samples long enough to lose 117 of 1001 steps).
        for t in SIM_TOPICS.iter().chain(&LOOP_TOPICS) {
            let n = count(&v, "rosbags", t, "distinct_stamps");
            assert_eq!(n, 1001, "{preset} {t}: {n} of 1001 steps");
        }
        sizes.push((preset, bytes, total));
    }
    println!("{sizes:?}");
    // Per message, as the runs differ by a few (the re-sent step 0).
    let per = |i: usize| sizes[i].1 as f64 / sizes[i].2 as f64;
    assert!(per(2) < 0.8 * per(0), "zstd_fast is not smaller: {sizes:?}");
    assert!(
        per(3) <= per(2) * 1.02,
        "zstd_small is not the smallest: {sizes:?}"
    );
}
