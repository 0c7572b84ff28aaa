//! Killing a node of a realtime graph mid-run, and reading what the others logged about it
//! (the safe-mode tests of the planar loop, the Gifu biped and the humanoid).

use crate::Graph;
use std::path::PathBuf;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// Wall-clock seconds since the epoch: the clock the nodes stamp their log lines with.
pub fn wall_s() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .as_secs_f64()
}

/// The stamp of a ROS-format log line (`[LEVEL] [stamp] [node]: …`).
pub fn log_time(line: &str) -> Option<f64> {
    line.split("] [").nth(1)?.parse().ok()
}

/// The first line of `log` containing `needle` stamped after `t` (2 ms of slack for the
/// clocks of two processes).
pub fn first_line_after<'a>(log: &'a str, needle: &str, t: f64) -> Option<&'a str> {
    log.lines()
        .find(|l| l.contains(needle) && log_time(l).is_some_and(|s| s > t - 0.002))
}

/// A run in which a node was killed.
pub struct KilledRun {
    pub graph: Graph,
    /// The simulator's exit code.
    pub code: Option<i32>,
    /// Its trajectory CSV.
    pub csv: PathBuf,
    /// When the simulator's handshake ended and when the node was killed [wall s].
    pub started: f64,
    pub killed_at: f64,
}

/// Starts the graph of `config` with `params`, then the simulator; `after` past the end of
/// its handshake SIGKILLs `node`, and waits for the simulator to end.
pub fn kill_mid_run(config: &str, params: &[&str], after: Duration, node: &str) -> KilledRun {
    let mut graph = Graph::start(config, params);
    let (mut sim, csv) = graph.spawn_sim();
    graph.wait_for_handshake(Duration::from_secs(60), Duration::from_millis(10));
    let started = wall_s();
    std::thread::sleep(after);
    let killed_at = wall_s();
    graph.signal(node, "KILL");
    let code = sim.wait().unwrap().code();
    KilledRun {
        graph,
        code,
        csv,
        started,
        killed_at,
    }
}

impl KilledRun {
    /// The first line of `node`'s log containing `needle` stamped after the kill, and how
    /// long after the kill it was logged [s]. Panics, with the logs, when there is none or
    /// when it came at or before the kill or `within` seconds or more after it.
    pub fn first_after_kill(&self, node: &str, needle: &str, within: f64) -> (String, f64) {
        let log = self.graph.log(node);
        let line = first_line_after(&log, needle, self.killed_at).unwrap_or_else(|| {
            panic!(
                "no `{needle}` in {node}'s log after the kill (did the run end first?): {}",
                self.graph.logs()
            )
        });
        let delay = log_time(line).unwrap() - self.killed_at;
        assert!(
            delay > 0.0 && delay < within,
            "`{needle}` {delay:.4} s after the kill (bound {within} s): {line}"
        );
        (line.to_string(), delay)
    }
}
