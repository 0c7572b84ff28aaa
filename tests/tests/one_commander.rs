//! One commander per robot (docs/safety.md): the robot side obeys the writer of the node its
//! `commander` parameter names, refuses every other writer of `joint_commands` (counted,
//! logged by node name), hands over only when the parameter is set, and a controller that
//! finds another writer on its topic sends only while the robot side names it.
//!
//! Runs are compared bit for bit: the trajectory CSV prints every number with all its
//! digits (`{:e}`, shortest round trip), so equal text is equal bits, and one step where a
//! rogue's torque was applied would change every later row. One graph at a time (lockstep
//! graphs of five and six processes).

use integration_tests::param_client;
use integration_tests::{counter, counters, root, Graph};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

static SERIAL: Mutex<()> = Mutex::new(());

const TABLE1: &str = "config/ito2017_table1.yaml";
/// Four seconds of Table 1: the run the issue saw fall at 1.2 s with a rogue present.
const DURATION: &str = "sim_robot:duration:=4.0";
const STEPS: u64 = 4000;

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// Runs sim_robot of `g` (with `params`) to the end, `during` called once its handshake
/// is done; returns the trajectory's text.
fn run_sim(g: &Graph, params: &[&str], during: impl FnOnce(&Graph)) -> String {
    let (mut sim, csv) = g.spawn_sim_with(params);
    g.wait_for_handshake(Duration::from_secs(60), Duration::from_millis(2));
    during(g);
    let code = integration_tests::wait_for_exit(&mut sim, Duration::from_secs(180))
        .unwrap_or_else(|e| panic!("sim_robot {e}: {}", g.logs()))
        .code();
    assert_eq!(code, Some(0), "sim_robot: {}", g.logs());
    std::fs::read_to_string(csv).unwrap()
}

/// The undisturbed run: the Table 1 graph, one controller.
fn undisturbed() -> String {
    let g = Graph::start(TABLE1, &[DURATION]);
    let csv = run_sim(&g, &[], |_| {});
    let sim = g.stats_path("sim_robot");
    assert_eq!(counter(&sim, "commands_from_other_writers"), 0);
    assert_eq!(counter(&sim, "handovers"), 0);
    csv
}

/// The data rows of a trajectory.
fn rows(csv: &str) -> Vec<&str> {
    csv.lines().skip(1).collect()
}

#[test]
fn a_rogue_controller_moves_nothing_and_is_named_in_the_logs() {
    let _s = serial();
    let clean = undisturbed();
    let mut g = Graph::start_nodes(TABLE1, &[DURATION], &["cop_estimator", "state_estimator"]);
    // The issue's rogue, left running from another launch, with exclusive off (an older or
    // misconfigured controller that sends regardless): the robot side must refuse it...
    g.spawn_as(
        "balance_controller",
        "rogue_controller",
        &[
            "-r",
            "__node:=rogue_controller",
            "-p",
            "kf:=0.3",
            "-p",
            "kd:=0.5",
            "-p",
            "exclusive:=false",
        ],
    );
    // ...and a stray one with the default exclusive: true must not send at all.
    g.spawn_as(
        "balance_controller",
        "stray_controller",
        &["-r", "__node:=stray_controller"],
    );
    std::thread::sleep(Duration::from_secs(1));
    g.spawn_as("balance_controller", "balance_controller", &[]);
    let attacked = run_sim(&g, &[], |_| {});
    let logs = g.logs();
    for (name, code) in g.stop_all() {
        assert_eq!(code, Some(0), "{name} did not stop cleanly: {logs}");
    }
    assert_eq!(rows(&attacked).len(), STEPS as usize + 1);
    assert!(
        rows(&attacked) == rows(&clean),
        "the trajectory with rogue controllers differs from the undisturbed one; {logs}"
    );

    let sim = g.stats_path("sim_robot");
    let refused = counter(&sim, "commands_from_other_writers");
    assert!(
        refused >= STEPS / 2,
        "the rogue answered every step, yet only {refused} samples were refused: {}",
        counters(&sim)
    );
    assert!(counter(&sim, "other_writers") >= 1, "{}", counters(&sim));
    let sim_log = g.log("sim_robot");
    assert!(
        sim_log.contains("refused joint_commands from /rogue_controller (writer "),
        "the sim does not name the intruder: {sim_log}"
    );
    assert!(
        sim_log.contains("commander: /balance_controller (writer "),
        "{sim_log}"
    );

    // The stray controller computed every step and sent none of them.
    let stray = g.stats_path("stray_controller");
    assert!(
        counter(&stray, "commands_withheld") > STEPS / 2,
        "{}",
        counters(&stray)
    );
    let stray_log = g.log("stray_controller");
    assert!(
        stray_log.contains("not sending joint_commands"),
        "{stray_log}"
    );
    // The commander names the others, and goes on sending: the robot names it.
    let ctl_log = g.log("balance_controller");
    for other in ["/rogue_controller", "/stray_controller"] {
        assert!(
            ctl_log.contains(&format!(
                "another writer on joint_commands: {other} (writer "
            )),
            "the controller does not name {other}: {ctl_log}"
        );
    }
    let ctl = g.stats_path("balance_controller");
    assert!(
        counter(&ctl, "other_writers_seen") >= 2,
        "{}",
        counters(&ctl)
    );
}

/// Waits (30 s) until discovery, seen from a participant of its own on `domain`, knows
/// `readers` readers of each DDS topic in `topics`.
fn wait_until_read_by(domain: u16, topics: &[&str], readers: usize) {
    let ctx =
        ros2_client::Context::with_options(ros2_client::ContextOptions::new().domain_id(domain))
            .unwrap();
    let start = Instant::now();
    loop {
        let found = ctx.domain_participant().discovered_readers();
        let count = |t: &str| {
            found
                .iter()
                .filter(|r| *r.subscription_topic_data.topic_name() == t)
                .count()
        };
        if topics.iter().all(|t| count(t) >= readers) {
            return;
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "fewer than {readers} readers of {topics:?}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Table 1 with a second instance of the controller, `standby_controller`, given the same
/// parameters as `balance_controller` except `kf` (a new parameters file in `dir`).
fn config_with_standby(dir: &Path, kf: f64) -> PathBuf {
    let text = std::fs::read_to_string(root().join(TABLE1)).unwrap();
    let at = text
        .find("\nbalance_controller:\n")
        .expect("Table 1 has a balance_controller section");
    let block = &text[at + 1..];
    assert!(
        block
            .lines()
            .skip(1)
            .all(|l| l.is_empty() || l.starts_with(' ') || l.starts_with('#')),
        "balance_controller is not the last section of {TABLE1}"
    );
    let standby = block
        .replacen("balance_controller:", "standby_controller:", 1)
        .replace("kf: 0.075", &format!("kf: {kf}"));
    assert!(standby.contains(&format!("kf: {kf}")), "{standby}");
    let path = dir.join("table1_with_standby.yaml");
    std::fs::write(&path, format!("{text}\n{standby}")).unwrap();
    path
}

/// Table 1 with a standby controller (`kf`), handed over to it mid-run through the sim's
/// `commander` parameter. Returns the trajectory, the step of the handover and the graph.
fn handover_run(kf: f64) -> (String, u64, Graph) {
    let dir = tempfile::tempdir().unwrap();
    let config = config_with_standby(dir.path(), kf);
    let mut g = Graph::start(config.to_str().unwrap(), &[DURATION]);
    g.spawn_as(
        "balance_controller",
        "standby_controller",
        &["-r", "__node:=standby_controller"],
    );
    // The standby must see every sample from step 0 on (the estimators' writers are
    // volatile: a reader that matches late misses the first steps, and its integrator
    // would differ from the commander's for reasons of its own).
    wait_until_read_by(g.domain, &["rt/kinematic_state", "rt/cop"], 2);
    let standby_log = || g.log("standby_controller");
    let start = Instant::now();
    while !standby_log().contains("another writer on joint_commands: /balance_controller") {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "the standby never saw the commander: {}",
            standby_log()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    // A third participant's discovery is not the estimators' writers' matching: on a
    // loaded machine a lost SEDP sample is repaired at the next fast heartbeat (100 ms,
    // rustdds) or later, and a writer that matches the standby late sends it no step 0
    // (twice in a CI run with a build beside it, 300 ms after: the standby missed 1 and
    // 5 steps and the check below failed). Ten heartbeat periods.
    std::thread::sleep(Duration::from_millis(1000));
    // The operator: sets the sim's commander, and reads joint_commands to see the last
    // step answered (the simulator does not wait for that answer).
    let ctx =
        ros2_client::Context::with_options(ros2_client::ContextOptions::new().domain_id(g.domain))
            .unwrap();
    let mut node = ctx
        .new_node(
            ros2_client::NodeName::new("/", "operator").unwrap(),
            ros2_client::NodeOptions::new(),
        )
        .unwrap();
    let commands = node
        .create_topic(
            &ros2_client::Name::new("/", "joint_commands").unwrap(),
            ros2_client::MessageTypeName::new("sensor_msgs", "JointState"),
            &dds_link::qos::default_qos().into_profile(),
        )
        .unwrap();
    let commands = node
        .create_subscription::<balance_msgs::JointState>(&commands, None)
        .unwrap();
    let csv = run_sim(&g, &[], |_| {
        std::thread::sleep(Duration::from_millis(300));
        let (ok, why) =
            param_client::set_string(&mut node, "/sim_robot", "commander", "standby_controller");
        assert!(ok, "the handover was refused: {why}");
    });
    // Stop the controllers only once the new commander has answered the last step (4 s
    // of sim time): a fixed 500 ms wait was once too short under load and the standby's
    // count of cycles came out one short.
    let last = balance_msgs::Time {
        sec: (STEPS / 1000) as i32,
        nanosec: 0,
    };
    let start = Instant::now();
    let mut answered = false;
    while !answered && start.elapsed() < Duration::from_secs(30) {
        while let Ok(Some((c, _))) = commands.take() {
            answered |= c.header.stamp == last;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let sim = g.stats_path("sim_robot");
    assert_eq!(counter(&sim, "handovers"), 1, "{}", counters(&sim));
    let step = counter(&sim, "handover_step");
    assert!(
        (1..STEPS - 10).contains(&step),
        "the handover came at step {step}: not mid-run (the run is too fast for the test?)"
    );
    let log = g.log("sim_robot");
    assert!(
        log.contains("handover: the robot obeyed /balance_controller"),
        "{log}"
    );
    assert!(
        answered,
        "no command answered the last step within 30 s: {}",
        g.logs()
    );
    for (name, code) in g.stop_all() {
        assert_eq!(code, Some(0), "{name} did not stop cleanly: {}", g.logs());
    }
    let standby = g.stats_path("standby_controller");
    assert!(
        counter(&standby, "cycles") > STEPS,
        "the standby did not run its law on every step, so the comparison says nothing: {} (sim: {})",
        counters(&standby),
        counters(&sim)
    );
    assert!(
        log.contains("commander: /standby_controller (writer "),
        "{log}"
    );
    drop(dir);
    (csv, step, g)
}

#[test]
fn a_handover_to_an_identical_controller_is_bumpless() {
    let _s = serial();
    let clean = undisturbed();
    let (csv, step, g) = handover_run(0.075);
    println!("handover at step {step}");
    // The standby ran the same law on the same samples all along: if its first command was
    // the one for the step after the switch, no step was lost, doubled or held.
    assert!(
        rows(&csv) == rows(&clean),
        "a handover between identical controllers changed the trajectory; {}",
        g.logs()
    );
    // The old commander stopped sending after the switch; the new one was confirmed.
    let old = g.log("balance_controller");
    assert!(old.contains("not sending joint_commands"), "{old}");
    let new = g.log("standby_controller");
    assert!(new.contains("joint_commands: confirmed"), "{new}");
    // The old commander's command for the step of the switch (if it came after) was
    // refused, and the standby sent nothing before it: no more than a step's worth.
    let sim = g.stats_path("sim_robot");
    assert!(
        counter(&sim, "commands_from_other_writers") <= 2,
        "{}",
        counters(&sim)
    );
    let standby = g.stats_path("standby_controller");
    assert!(
        counter(&standby, "commands_withheld") >= step,
        "the standby held its commands until the switch: {}",
        counters(&standby)
    );
}

#[test]
fn after_a_handover_the_robot_follows_the_new_controller_from_the_next_step() {
    let _s = serial();
    let clean = undisturbed();
    // K_f doubled: the standby's integrator has its own value, so its commands differ
    // from the first one it sends.
    let (csv, step, g) = handover_run(0.15);
    let (a, b) = (rows(&csv), rows(&clean));
    assert_eq!(a.len(), b.len());
    let first_difference = a
        .iter()
        .zip(&b)
        .position(|(x, y)| x != y)
        .unwrap_or_else(|| {
            panic!(
                "the new controller's commands were never applied; {}",
                g.logs()
            )
        });
    println!("handover at step {step}, first difference at row {first_difference}");
    // Row k is the state at step k; the command for step k moves step k+1. The first
    // command taken from the new controller answers a step at or after the handover.
    assert!(
        first_difference as u64 > step && first_difference as u64 <= step + 2,
        "handover at step {step}, but the trajectory departs at row {first_difference}"
    );
}

/// Realtime: the commander killed, a standby that sends regardless (`exclusive: false`)
/// present. The robot side times out to joint damping as it would alone, and the standby
/// does not take over: no command is applied after the timeout.
#[test]
fn a_dead_commander_times_out_and_a_standby_does_not_take_over() {
    let _s = serial();
    let dir = tempfile::tempdir().unwrap();
    let config = config_with_standby(dir.path(), 0.075);
    let mut g = Graph::start(
        config.to_str().unwrap(),
        &[
            "sim_robot:mode:=realtime",
            "balance_controller:mode:=realtime",
            "standby_controller:mode:=realtime",
            "standby_controller:exclusive:=false",
            "sim_robot:duration:=4.0",
        ],
    );
    g.spawn_as(
        "balance_controller",
        "standby_controller",
        &["-r", "__node:=standby_controller"],
    );
    let (mut sim, csv) = g.spawn_sim();
    g.wait_for_handshake(Duration::from_secs(60), Duration::from_millis(10));
    std::thread::sleep(Duration::from_millis(1500));
    g.signal("balance_controller", "KILL");
    let code = sim.wait().unwrap().code();
    // With no ankle torque on the slope the body may fall (exit 3).
    assert!(matches!(code, Some(0) | Some(3)), "{code:?}: {}", g.logs());
    let log = g.log("sim_robot");
    assert!(
        log.contains("command timeout at t = "),
        "no command timeout: {log}"
    );
    assert!(
        !log.contains("commands again"),
        "a command was applied after the commander died: {log}"
    );
    let rows = integration_tests::Table::read(&csv);
    let flags = rows.text("command_timed_out");
    assert_eq!(flags.last(), Some(&"true"), "the run did not end timed out");
    let sim = g.stats_path("sim_robot");
    assert!(
        counter(&sim, "commands_from_other_writers") > 1000,
        "the standby sent through the run and was refused: {}",
        counters(&sim)
    );
    assert!(
        log.contains("refused joint_commands from /standby_controller (writer "),
        "{log}"
    );
    drop(dir);
}

/// A second launch of the same graph on the same domain (the mistake behind a stalled
/// run seen in a sweep): every node name exists twice, which ROS 2 does not allow, so a
/// robot that picks its commander by name cannot tell the two controllers apart. The
/// first robot, bound to its controller while the name was unique, keeps it and runs as
/// if alone (bit for bit); each simulator says in its log that two processes run the
/// commander's name; the second robot obeys no command until it has one it can trust,
/// and if it picked the other graph's controller its lockstep handshake fails, naming
/// the cause (it is not asserted which way it goes: that is a race of discovery).
#[test]
fn a_second_launch_on_the_domain_leaves_the_first_robot_alone_and_is_named() {
    let _s = serial();
    let clean = undisturbed();
    let a = Graph::start(TABLE1, &[DURATION]);
    let (mut sim_a, csv_a) = a.spawn_sim();
    a.wait_for_handshake(Duration::from_secs(60), Duration::from_millis(2));
    let mut b = Graph::start_nodes(TABLE1, &[DURATION, "sim_robot:handshake_timeout:=5.0"], &[]);
    b.domain = a.domain;
    for n in ["cop_estimator", "state_estimator", "balance_controller"] {
        b.spawn(n);
    }
    let (mut sim_b, _) = b.spawn_sim();
    let code = integration_tests::wait_for_exit(&mut sim_a, Duration::from_secs(180))
        .unwrap_or_else(|e| panic!("sim_robot {e}: {}", a.logs()))
        .code();
    assert_eq!(code, Some(0), "{}", a.logs());
    let _ = integration_tests::wait_for_exit(&mut sim_b, Duration::from_secs(60));
    assert!(
        rows(&std::fs::read_to_string(csv_a).unwrap()) == rows(&clean),
        "the first robot's run changed with a second launch on its domain: {}",
        a.logs()
    );
    let unique = "ROS 2 node names must be unique on a domain";
    let (log_a, log_b) = (a.log("sim_robot"), b.log("sim_robot"));
    assert!(
        log_a.contains(unique) && log_a.contains("keeps obeying writer"),
        "{log_a}"
    );
    assert!(log_b.contains(unique), "{log_b}");
}
