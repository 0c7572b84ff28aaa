//! The recorder and its bags: starting it, its counts, what the independent readers
//! find, and the end-to-end figures in a bag.

use super::*;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

/// Runs `tests/python/<script>` with the test venv's Python on `args` and returns the
/// one JSON object it prints; panics with its stderr when it fails.
pub fn python_json<A: AsRef<std::ffi::OsStr> + std::fmt::Debug>(
    script: &str,
    args: &[A],
) -> serde_json::Value {
    let out = Command::new(venv_python())
        .arg(root().join("tests/python").join(script))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{script} {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// What the independent readers (tests/python/read_bag.py) find in the bag at `dir`.
pub fn read_bag(dir: &Path) -> serde_json::Value {
    python_json("read_bag.py", &[dir.as_os_str()])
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
pub fn spawn_recorder(domain: u16, args: &[&str], log: &Path) -> Spawned {
    recorder_command(Command::new(bin("bag_recorder")), domain, args, log)
}

/// Starts `program` (bag_recorder, perhaps in a namespace) as [`spawn_recorder`].
pub(crate) fn recorder_command(
    mut program: Command,
    domain: u16,
    args: &[&str],
    log: &Path,
) -> Spawned {
    Spawned::new(
        program
            .args(args)
            .env("ROS_DOMAIN_ID", domain.to_string())
            .stdout(std::fs::File::create(log.with_extension("out")).unwrap())
            .stderr(std::fs::File::create(log).unwrap())
            .spawn()
            .unwrap(),
    )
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
pub fn spawn_player(domain: u16, args: &[&str], log: &Path) -> Spawned {
    Spawned::new(
        Command::new(bin("bag_play"))
            .args(args)
            .env("ROS_DOMAIN_ID", domain.to_string())
            .stdin(std::process::Stdio::piped())
            .stdout(std::fs::File::create(log.with_extension("out")).unwrap())
            .stderr(std::fs::File::create(log).unwrap())
            .spawn()
            .unwrap(),
    )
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
/// (kept while the returned handle lives). Checked whole before it is used as a source:
/// `/joint_states` has every step's stamp, step 0 to the simulator's `N steps` (in
/// tests/python/read_bag.py's independent reader), the recorder
/// counted no reliable sample missing and the simulator had every step acknowledged;
/// else it panics with the graph's logs, not later in each test that plays the bag.
pub fn record_lockstep(config: &str, params: &[&str]) -> (tempfile::TempDir, PathBuf) {
    let mut g = Graph::start(config, params);
    let (mut rec, bag, rec_log) = g.record(&[]);
    let (mut sim, _csv) = g.spawn_sim_with(&["sim_robot:handshake_min_subscribers:=2"]);
    let status = wait_for_exit(&mut sim, Duration::from_secs(240)).unwrap();
    assert!(status.success(), "{}", g.logs());
    assert_eq!(interrupt(&mut rec), Some(0));
    g.stop_all();
    let sim_log = g.log("sim_robot");
    let rec_log = std::fs::read_to_string(&rec_log).unwrap_or_default();
    let why = |what: String| format!("{what}\n{}--- bag_recorder\n{rec_log}", g.logs());
    let steps: u64 = sim_log
        .lines()
        .find(|l| l.contains(" mode, dt "))
        .and_then(|l| l.strip_suffix(" steps")?.rsplit(", ").next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{}", why("no step count in sim_robot.log".into())));
    // Every step's stamp, from step 0, in an independent reader.
    let v = read_bag(&bag);
    let js = &v["rosbags"]["topics"]["/joint_states"];
    assert!(
        js["distinct_stamps"].as_u64() == Some(steps + 1) && js["first_stamp"].as_u64() == Some(0),
        "{}",
        why(format!(
            "the source bag's /joint_states do not hold the {} steps from 0: {js}",
            steps + 1
        ))
    );
    assert!(
        !rec_log.contains("never arrived (reliable") && !sim_log.contains("has not acknowledged"),
        "{}",
        why("a reliable sample of the source's run was lost".into())
    );
    let keep = tempfile::tempdir().unwrap();
    let to = keep.path().join("source");
    std::fs::create_dir(&to).unwrap();
    for f in std::fs::read_dir(&bag).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, to.join(f.file_name().unwrap())).unwrap();
    }
    (keep, to)
}

/// Checks a recorded run's robot-state topics with tests/python/check_tf.py (independent
/// readers; robot_probe's forward kinematics as the reference) and asserts what a viewer
/// needs: `/robot_description` equal to `urdf`, one `/tf_static`, and at every `/tf` of
/// the estimate (and with `csv`, of the simulator's ground truth under `ground_truth/`)
/// the URDF's tree with every link reachable from `world`, placed within 1e-9 m (and
/// 1e-9 in each rotation entry) of the forward kinematics at that stamp's joint values.
/// With `csv`, also the simulator's `markers` (20 Hz) against its ground truth.
/// `tf_messages`: how many of each tree the run must have (100 Hz of its duration).
/// Returns what check_tf.py found, for the caller's own checks.
pub fn check_robot_state(
    bag: &Path,
    urdf: &str,
    csv: Option<&Path>,
    tf_messages: u64,
) -> serde_json::Value {
    let (urdf, probe) = (root().join(urdf), bin("robot_probe"));
    let mut args = vec![bag.as_os_str(), urdf.as_os_str(), probe.as_os_str()];
    if let Some(csv) = csv {
        args.extend([std::ffi::OsStr::new("--csv"), csv.as_os_str()]);
    }
    let v = python_json("check_tf.py", &args);
    println!("robot state of {}: {v}", bag.display());
    assert_eq!(v["description_count"], 1, "{v}");
    assert_eq!(v["description_equal"], true, "{v}");
    if csv.is_some() {
        // The simulator's markers at 20 Hz: all there, each as its ground truth says.
        let m = &v["markers"];
        assert_eq!(
            m["messages"].as_u64(),
            Some((tf_messages - 1) / 5 + 1),
            "{v}"
        );
        assert_eq!(m["deleteall_first"], m["messages"], "{v}");
        assert_eq!(m["stamps_without_truth"], 0, "{v}");
        for ns in [
            "com",
            "com_projection",
            "contact_forces",
            "cop",
            "slope_board",
            "support_polygon",
        ] {
            assert!(
                m["namespaces"].as_array().unwrap().iter().any(|n| n == ns),
                "no {ns} markers: {v}"
            );
        }
        assert!(m["max_com_error"].as_f64().unwrap() < 1e-12, "{v}");
        assert_eq!(m["open_polygons"], 0, "{v}");
        assert_eq!(m["push_drawn_without_push"], 0, "{v}");
        assert_eq!(m["push_missing"], 0, "{v}");
    }
    let trees: &[&str] = if csv.is_some() {
        &["estimate", "truth"]
    } else {
        &["estimate"]
    };
    for tree in trees {
        let t = &v[*tree];
        assert_eq!(t["messages"].as_u64(), Some(tf_messages), "{tree}: {v}");
        assert_eq!(t["bad_trees"], serde_json::json!([]), "{tree}: {v}");
        assert_eq!(t["unreachable"], serde_json::json!([]), "{tree}: {v}");
        assert_eq!(t["compared"], 3, "{tree}: {v}");
        for e in ["max_position_error", "max_rotation_error"] {
            let e = t[e].as_f64().unwrap();
            assert!(
                e < 1e-9,
                "{tree}: {e} from robot_probe's forward kinematics: {v}"
            );
        }
    }
    v
}

/// `report animate` on the bag at `bag` with `args` into `<bag's parent>/robot.gif`, and
/// what Pillow finds in the GIF (tests/python/gif_frames.py): size, frames, delays and per
/// frame the pixels of each drawing colour.
pub fn animate(bag: &Path, args: &[&str]) -> serde_json::Value {
    let gif = bag.parent().unwrap().join("robot.gif");
    let res = Command::new(bin("report"))
        .arg("animate")
        .arg(bag)
        .arg("-o")
        .arg(&gif)
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&res.stderr);
    assert!(res.status.success(), "report animate failed: {stderr}");
    assert!(
        stderr.contains("report animate: frame"),
        "no progress: {stderr}"
    );
    python_json("gif_frames.py", &[gif.as_os_str()])
}
