//! The deterministic re-run: a recorded lockstep run's controller inputs replayed by
//! `bag_replay` into a fresh controller give the recorded commands bit for bit; with a
//! gain changed they differ, and the report says from which step and how.

use integration_tests::*;
use std::path::Path;
use std::process::Command;
use std::sync::OnceLock;
use std::time::Duration;

/// Table 1 in lockstep for 2 s (2 001 steps), recorded.
fn table1() -> &'static Path {
    static SOURCE: OnceLock<(tempfile::TempDir, std::path::PathBuf)> = OnceLock::new();
    &SOURCE
        .get_or_init(|| record_lockstep("config/ito2017_table1.yaml", &["sim_robot:duration:=2.0"]))
        .1
}

/// The planar controller's inputs.
const PLANAR_INPUTS: [&str; 2] = ["/kinematic_state", "/cop"];

/// Replays `bag`'s `inputs` into a balance_controller started alone with `config` and
/// `params`; returns (exit code, stdout, stderr, the graph, whose directory holds the
/// answers' bag).
fn replay(
    bag: &Path,
    inputs: &[&str],
    config: &str,
    params: &[&str],
) -> (Option<i32>, String, String, Graph) {
    let mut g = Graph::start_nodes(config, params, &["balance_controller"]);
    let out = g.dir.path().join("answers");
    let mut p = Spawned::new(
        Command::new(bin("bag_replay"))
            .arg(bag)
            .args(["-o", out.to_str().unwrap()])
            .arg("--inputs")
            .args(inputs)
            .args(["--outputs", "/joint_commands"])
            .env("ROS_DOMAIN_ID", g.domain.to_string())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let status = wait_for_exit(&mut p, Duration::from_secs(180)).unwrap();
    let mut stdout = String::new();
    let mut stderr = String::new();
    use std::io::Read;
    p.stdout
        .take()
        .unwrap()
        .read_to_string(&mut stdout)
        .unwrap();
    p.stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    g.stop_all();
    (status.code(), stdout, stderr, g)
}

/// `report diff a b -o out --labels ...`: (exit code, stdout, stderr).
fn report_diff(a: &Path, b: &Path, out: &Path, labels: &str) -> (Option<i32>, String, String) {
    let o = Command::new(bin("report"))
        .arg("diff")
        .args([a, b])
        .arg("-o")
        .arg(out)
        .args(["--labels", labels])
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// The distinct header stamps of `topic` in `bag`, in order: the steps a replay feeds
/// when it is the first input (a recorder that matched a publisher late lacks its first
/// samples; on a loaded machine one step of /kinematic_state was not in the bag).
fn stamps(bag: &Path, topic: &str) -> Vec<u64> {
    let mut s: Vec<u64> = bag_messages(bag)
        .iter()
        .filter(|m| m.0 == topic)
        .filter_map(|m| rosbag::replay::header_stamp_ns(&m.2))
        .collect();
    s.sort_unstable();
    s.dedup();
    s
}

/// bag_replay's "TOPIC: X of Y steps bit-identical" line: (X, Y).
fn identical(out: &str, topic: &str) -> (usize, usize) {
    let line = out
        .lines()
        .find(|l| l.starts_with(&format!("{topic}:")))
        .unwrap_or_else(|| panic!("no report on {topic}:\n{out}"));
    let n: Vec<usize> = line
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .take(2)
        .collect();
    (n[0], n[1])
}

#[test]
fn a_fresh_controller_on_the_recorded_inputs_gives_the_recorded_commands_bit_for_bit() {
    let (code, out, err, g) = replay(table1(), &PLANAR_INPUTS, "config/ito2017_table1.yaml", &[]);
    println!("{out}{err}");
    assert_eq!(code, Some(0), "{out}\n{err}\n{}", g.logs());
    // Every step the bag holds inputs of, and its 2001 steps but for what a recorder
    // under load can lack of the estimators' topics (98 %, as recording.rs allows).
    let steps = stamps(table1(), "/kinematic_state").len();
    assert!(steps >= 1961, "{steps} steps in the bag");
    assert_eq!(identical(&out, "/joint_commands"), (steps, steps), "{out}");
    // The answers were recorded: one per step at least, readable by our reader.
    let answers = bag_messages(&g.dir.path().join("answers"));
    assert!(answers.iter().filter(|m| m.0 == "/joint_commands").count() >= steps);
    // And `report diff` finds the two runs' commands the same.
    let out = g.dir.path().join("diff");
    let (code, text, err) = report_diff(
        table1(),
        &g.dir.path().join("answers"),
        &out,
        "recorded,replayed",
    );
    assert_eq!(code, Some(0), "{text}\n{err}");
    assert!(
        text.contains(&format!(
            "| /joint_commands | {steps} | {steps} | 0 | 0 | 0.000e0 | – |"
        )),
        "{text}"
    );
}

#[test]
fn with_kf_changed_the_commands_differ_from_the_first_step_the_integral_acts() {
    let (code, out, err, g) = replay(
        table1(),
        &PLANAR_INPUTS,
        "config/ito2017_table1.yaml",
        &["balance_controller:kf:=0.2"],
    );
    println!("{out}{err}");
    assert_eq!(code, Some(3), "{out}\n{err}\n{}", g.logs());
    let line = out
        .lines()
        .find(|l| l.starts_with("/joint_commands:"))
        .unwrap_or_else(|| panic!("no report:\n{out}"));
    assert!(line.contains("effort[0]"), "{line}");
    let at: f64 = line
        .split("first difference at stamp ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next()?.parse().ok())
        .unwrap_or_else(|| panic!("no first difference in: {line}"));
    // K_f multiplies the integral (eq. 7), so the torque differs from the first step
    // whose integral is not 0. The recorded status carries the integral after each
    // cycle, which the next cycle's torque uses (ito_law: forward Euler, the torque of a
    // cycle uses the integral accumulated before it).
    let mut statuses: Vec<(u64, f64)> = bag_messages(table1())
        .iter()
        .filter(|m| m.0 == "/controller/status")
        .map(|m| {
            let s: balance_msgs::ControllerStatus = balance_msgs::cdr::decode(&m.2).unwrap();
            (s.header.stamp.nanos(), s.integrator_state[0])
        })
        .collect();
    statuses.sort_by_key(|s| s.0);
    statuses.dedup_by_key(|s| s.0);
    let k = statuses
        .iter()
        .position(|s| s.1 != 0.0)
        .expect("the integral never acts in the recording");
    let expected = statuses[k + 1].0;
    assert_eq!(
        (at * 1e9).round() as u64,
        expected,
        "the first difference ({at} s) is not at the first step whose integral is not 0"
    );
    // `report diff` says the same, and draws both runs' torques and their difference.
    let out = g.dir.path().join("diff");
    let (code, text, err) = report_diff(
        table1(),
        &g.dir.path().join("answers"),
        &out,
        "recorded,kf=0.2",
    );
    assert_eq!(code, Some(3), "{text}\n{err}");
    let row = text
        .lines()
        .find(|l| l.starts_with("| /joint_commands |"))
        .unwrap_or_else(|| panic!("{text}"));
    let steps = stamps(table1(), "/kinematic_state");
    let before = steps.iter().filter(|&&s| s < expected).count();
    assert!(
        row.starts_with(&format!(
            "| /joint_commands | {} | {before} | 0 | 0 |",
            steps.len()
        )),
        "{row}"
    );
    assert!(row.contains(&format!("{at:.3} s: effort[0]")), "{row}");
    for (f, least) in [("diff.md", 100), ("diff.png", 10_000), ("diff.svg", 10_000)] {
        let len = std::fs::metadata(out.join(f)).map_or(0, |m| m.len());
        assert!(len > least, "{f}: {len} bytes");
    }
    // Where a figure for the docs is wanted (docs/figures/replay_diff_kf.png).
    if let Ok(to) = std::env::var("BALANCE_SAVE_FIGURE") {
        std::fs::copy(out.join("diff.png"), to).unwrap();
    }
}

#[test]
fn a_hyon_push_replayed_into_the_full_body_controller_is_bit_identical() {
    // The push acts from 1.0 s to 1.2 s: 1.5 s hold it and the first of the recovery.
    let (_keep, bag) = record_lockstep("config/hyon2007_push.yaml", &["sim_robot:duration:=1.5"]);
    let (code, out, err, g) = replay(
        &bag,
        &["/kinematic_state"],
        "config/hyon2007_push.yaml",
        &[],
    );
    println!("{out}{err}");
    assert_eq!(code, Some(0), "{out}\n{err}\n{}", g.logs());
    let steps = stamps(&bag, "/kinematic_state").len();
    assert!(steps >= 1471, "{steps} steps in the bag");
    assert_eq!(identical(&out, "/joint_commands"), (steps, steps), "{out}");
}
