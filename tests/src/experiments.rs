//! Whole experiments through launch_scripts/experiment.sh: their logs, reports and
//! waiting on their output.

use super::*;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Waits up to `timeout` until the file at `path` has `count` lines containing `needle`.
pub fn wait_for_lines(path: &Path, needle: &str, count: usize, timeout: Duration) -> bool {
    let start = Instant::now();
    while start.elapsed() < timeout {
        let text = std::fs::read_to_string(path).unwrap_or_default();
        if text.lines().filter(|l| l.contains(needle)).count() >= count {
            return true;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    false
}

/// The topics the reactive nodes (estimators, controller) publish in the loop.
pub const REACTIVE_TOPICS: &[&str] = &[
    "/cop",
    "/kinematic_state",
    "/joint_commands",
    "/controller/status",
];

/// The topics the simulator publishes in the loop (with [`REACTIVE_TOPICS`], all a
/// recorder of the planar graph records from it).
pub const SIMULATOR_TOPICS: &[&str] = &[
    "/clock",
    "/joint_states",
    "/load_cells",
    "/sim/ground_truth",
    "/loop_timing",
];

/// Waits until the recorder's log at `path` says it found a publisher of each of
/// `topics` (absolute names), at most `timeout`; false when the time ran out.
pub fn wait_for_publishers(path: &Path, topics: &[&str], timeout: Duration) -> bool {
    let start = Instant::now();
    while start.elapsed() < timeout {
        let text = std::fs::read_to_string(path).unwrap_or_default();
        if topics
            .iter()
            .all(|t| text.contains(&format!("publisher found on {t} ")))
        {
            return true;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    false
}

/// Runs launch_scripts/experiment.sh on `config` (relative to the root) with `extra`
/// arguments and returns its exit status and output directory. The graph is not pinned
/// to CPUs (`PIN=0`): other tests run beside it, and pinning four processes to CPU 0
/// while they do would starve the loop. `record`: with the bag recorder.
pub fn experiment(config: &str, extra: &[&str], record: bool) -> (i32, tempfile::TempDir) {
    stress_if_asked();
    let out = tempfile::tempdir().unwrap();
    let mut c = Command::new(root().join("launch_scripts/experiment.sh"));
    c.arg(root().join(config))
        .arg(out.path())
        .args(extra)
        .env("BALANCE_BIN_DIR", root().join("target/release"))
        .env("ROS_DOMAIN_ID", domain_id().to_string())
        .env("PIN", "0")
        .env("RECORD", if record { "1" } else { "0" })
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    let code = c.status().unwrap().code().unwrap_or(-1);
    (code, out)
}
/// The log a node of an experiment wrote into `out` (empty when there is none).
pub fn node_log(out: &Path, node: &str) -> String {
    std::fs::read_to_string(out.join(format!("{node}.log"))).unwrap_or_default()
}

/// Runs `report figures` on the experiment directory `out` into `out/report`, checks that
/// each figure of `names` was written as a real PNG and SVG with a curve, and returns the
/// first run's summary from summary.json.
pub fn report_summary(out: &Path, names: &[&str]) -> serde_json::Value {
    let report = out.join("report");
    let o = Command::new(bin("report"))
        .args([
            "figures",
            out.to_str().unwrap(),
            "-o",
            report.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "report: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    for name in names.iter().chain(&["overview"]) {
        let png = std::fs::read(report.join(format!("{name}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}.png");
        assert!(png.len() > 10_000, "{name}.png is only {} bytes", png.len());
        let svg = std::fs::read_to_string(report.join(format!("{name}.svg"))).unwrap();
        assert!(
            svg.contains("<svg") && svg.trim_end().ends_with("</svg>"),
            "{name}.svg"
        );
        assert!(svg.contains("<polyline"), "{name}.svg has no curve");
    }
    let sums: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("summary.json")).unwrap())
            .unwrap();
    sums[0].clone()
}
