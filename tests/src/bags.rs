//! The recorder and its bags: starting it, its counts, what the independent readers
//! find, and the end-to-end figures in a bag.

use super::*;
use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::time::Duration;

/// What the independent readers (tests/python/read_bag.py) find in the bag at `dir`.
pub fn read_bag(dir: &Path) -> serde_json::Value {
    let out = Command::new(venv_python())
        .arg(root().join("tests/python/read_bag.py"))
        .arg(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "read_bag.py {} failed:\n{}",
        dir.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The recorder's closing line: (received, written), from its log or, for a recorder a
/// [`Graph`] started, the standard output beside it.
pub fn recorder_counts(log: &Path) -> (u64, u64) {
    let text = [log.to_path_buf(), log.with_extension("out")]
        .iter()
        .filter_map(|p| std::fs::read_to_string(p).ok())
        .collect::<Vec<_>>()
        .join("\n");
    let line = text
        .lines()
        .find(|l| l.contains("bag_recorder: received"))
        .unwrap_or_else(|| panic!("no closing line in {}:\n{text}", log.display()));
    let nums: Vec<u64> = line
        .split(|c: char| !c.is_ascii_digit())
        .filter_map(|w| w.parse().ok())
        .collect();
    (nums[0], nums[1])
}
/// Starts `bag_recorder` with `args` on `domain`, its log (stderr) in `log` and its stdout
/// beside it (`.out`).
pub fn spawn_recorder(domain: u16, args: &[&str], log: &Path) -> Child {
    recorder_command(Command::new(bin("bag_recorder")), domain, args, log)
}

/// Starts `program` (bag_recorder, perhaps in a namespace) as [`spawn_recorder`].
pub(crate) fn recorder_command(
    mut program: Command,
    domain: u16,
    args: &[&str],
    log: &Path,
) -> Child {
    program
        .args(args)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .stdout(std::fs::File::create(log.with_extension("out")).unwrap())
        .stderr(std::fs::File::create(log).unwrap())
        .spawn()
        .unwrap()
}
/// In the bag `v` (read by [`read_bag`]) of a run of `steps` steps, the end-to-end figures: sim_robot's `loop_timing` reports (one per 100 steps, reliable:
/// all of them in the bag), the last of which agrees with the last ground truth; and the
/// controller's last status, which carries one of those reports (the newest it had, at
/// most a report period old). Returns that status's (latency [s], misses).
pub fn check_end_to_end(v: &serde_json::Value, steps: u64) -> (f64, u64) {
    let reports = v["mcap"]["loop_timing"].as_array().unwrap();
    let field = |r: &serde_json::Value, i: usize| r[i].as_u64().unwrap();
    assert_eq!(
        reports.len() as u64,
        (steps - 1) / 100,
        "loop_timing reports"
    );
    let last = reports.last().unwrap();
    assert_eq!(field(last, 0), steps - 1);
    assert_eq!(last[1], v["mcap"]["last_ground_truth_misses"]);
    let status = &v["mcap"]["last_status"];
    let seen = status["end_to_end_steps"].as_u64().unwrap();
    assert!(
        seen + 100 >= steps - 1,
        "the status's report is stale: {status}"
    );
    let report = reports
        .iter()
        .find(|r| field(r, 0) == seen)
        .unwrap_or_else(|| panic!("the status carries no report of the bag: {status}"));
    assert_eq!(status["end_to_end_deadline_misses"], report[1], "{status}");
    assert_eq!(status["end_to_end_latency"], report[2], "{status}");
    // Every figure a latency, in seconds: the whole loop's, this cycle's input -> command,
    // and the law's compute time.
    for name in ["end_to_end_latency", "loop_latency", "compute_time"] {
        let x = status[name]
            .as_f64()
            .unwrap_or_else(|| panic!("{name}: {status}"));
        assert!((0.0..0.1).contains(&x), "{name}: {status}");
    }
    let latency = status["end_to_end_latency"].as_f64().unwrap();
    assert!(latency > 0.0, "{status}");
    (latency, field(report, 1))
}

/// Starts `bag_play` with `args` on `domain`, its log (stderr) in `log`, its stdin a pipe
/// (the controls: `resume`, `step`, `quit`...).
pub fn spawn_player(domain: u16, args: &[&str], log: &Path) -> Child {
    Command::new(bin("bag_play"))
        .args(args)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .stdin(std::process::Stdio::piped())
        .stdout(std::fs::File::create(log.with_extension("out")).unwrap())
        .stderr(std::fs::File::create(log).unwrap())
        .spawn()
        .unwrap()
}

/// Every message of the bag at `dir`, by our reader: (topic, log time, CDR bytes).
pub fn bag_messages(dir: &Path) -> Vec<(String, u64, Vec<u8>)> {
    let mut out = Vec::new();
    rosbag::for_each_message(dir, |m| {
        out.push((m.topic.to_string(), m.log_time, m.data.to_vec()));
        Ok::<(), rosbag::BagError>(())
    })
    .unwrap();
    out
}

/// A recorded lockstep run of `config` (`params` as `-p node:name:=value` overrides, e.g.
/// its duration): the bag, copied out of the graph's directory, in a directory of its own
/// (kept while the returned handle lives).
pub fn record_lockstep(config: &str, params: &[&str]) -> (tempfile::TempDir, PathBuf) {
    let mut g = Graph::start(config, params);
    let (mut rec, bag, _log) = g.record(&[]);
    let (mut sim, _csv) = g.spawn_sim_with(&["sim_robot:handshake_min_subscribers:=2"]);
    let status = wait_for_exit(&mut sim, Duration::from_secs(240)).unwrap();
    assert!(status.success(), "{}", g.logs());
    assert_eq!(interrupt(&mut rec), Some(0));
    g.stop_all();
    let keep = tempfile::tempdir().unwrap();
    let to = keep.path().join("source");
    std::fs::create_dir(&to).unwrap();
    for f in std::fs::read_dir(&bag).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, to.join(f.file_name().unwrap())).unwrap();
    }
    (keep, to)
}
