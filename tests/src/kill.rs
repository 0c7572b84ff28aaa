//! Killing a node of a realtime graph mid-run, and reading what the controller did about it
//! (the safe-mode tests of the planar loop, the Gifu biped and the humanoid): its
//! `controller/status` recorded by the real `bag_recorder`, each sample with the wall time
//! the controller sent it (the DDS source timestamp, the bag's publish time).

use crate::{interrupt, Graph, Staller};
use balance_msgs::ControllerStatus;
use std::path::PathBuf;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// Wall-clock seconds since the epoch: the clock the nodes stamp their log lines with.
pub fn wall_s() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap()
        .as_secs_f64()
}

/// One recorded `controller/status`: when the controller sent it [wall s] and what it said.
pub struct Status {
    pub sent: f64,
    pub msg: ControllerStatus,
}

/// A run in which a node was killed.
pub struct KilledRun {
    pub graph: Graph,
    /// The simulator's exit code.
    pub code: Option<i32>,
    /// Its trajectory CSV.
    pub csv: PathBuf,
    /// When the node was killed [wall s].
    pub killed_at: f64,
    /// The controller's status over the run, in the order sent.
    pub statuses: Vec<Status>,
}

/// Starts the graph of `config` with `params`, a recorder of `controller/status`, then the
/// simulator; `after` past the end of its handshake SIGKILLs `node`, waits for the
/// simulator to end and reads the statuses back from the bag.
pub fn kill_mid_run(config: &str, params: &[&str], after: Duration, node: &str) -> KilledRun {
    kill_mid_run_stalled(config, params, after, node, None)
}

/// [`kill_mid_run`], with node `stalled.0` stopped for `stalled.1` in every `stalled.2`
/// from the handshake to the end of the run ([`Staller`]).
pub fn kill_mid_run_stalled(
    config: &str,
    params: &[&str],
    after: Duration,
    node: &str,
    stalled: Option<(&str, Duration, Duration)>,
) -> KilledRun {
    let mut graph = Graph::start(config, params);
    let (mut rec, bag, _) = graph.record_topics(&["/controller/status"]);
    let (mut sim, csv) = graph.spawn_sim();
    graph.wait_for_handshake(Duration::from_secs(60), Duration::from_millis(10));
    let staller = stalled.map(|(n, stall, period)| Staller::start(graph.pid(n), stall, period));
    std::thread::sleep(after);
    let killed_at = wall_s();
    graph.signal(node, "KILL");
    let code = sim.wait().unwrap().code();
    if let Some(s) = staller {
        println!(
            "{} stalled {} times",
            stalled.map_or("", |s| s.0),
            s.finish()
        );
    }
    assert_eq!(interrupt(&mut rec), Some(0), "the recorder failed");
    let mut statuses = Vec::new();
    rosbag::for_each_message(&bag, |m| -> Result<(), rosbag::BagError> {
        let msg = balance_msgs::cdr::decode::<ControllerStatus>(m.data)
            .unwrap_or_else(|e| panic!("controller/status in {}: {e}", bag.display()));
        statuses.push(Status {
            sent: m.publish_time as f64 * 1e-9,
            msg,
        });
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{}: {e}", bag.display()));
    statuses.sort_by(|a, b| a.sent.total_cmp(&b.sent));
    KilledRun {
        graph,
        code,
        csv,
        killed_at,
        statuses,
    }
}

/// What the recorded statuses say about the safe mode the kill caused.
#[derive(Debug)]
pub struct SafeModeEntry {
    /// The first status in safe mode at or after the kill (the hold may have been on
    /// already, from a late input just before it): wall seconds after the kill, and its
    /// sim stamp [s].
    pub delay: f64,
    pub stamp: f64,
    /// The watchdog's trips and recoveries at the end of the run, and the trips before
    /// the kill.
    pub trips: u64,
    pub recoveries: u64,
    pub trips_before_kill: u64,
    /// Recoveries the watchdog counted after the kill (see `safe_mode_after_kill`).
    pub recoveries_after_kill: u64,
    /// The last status's reason.
    pub reason: String,
}

impl KilledRun {
    /// The safe mode the kill caused, from the recorded statuses: panics, with the logs,
    /// unless the controller was in safe mode within `within` seconds of the kill and the
    /// law never commanded again to the end of the run (every later status in safe mode),
    /// its last reason containing `reason`.
    ///
    /// The watchdog itself may count one recovery after the kill: a trip of another input
    /// just before it can finish its recovery time while the killed node's last sample is
    /// still younger than the deadline (seen once in five runs beside a CPU hog); the
    /// dead input trips it again within the deadline, and with that input gone no law
    /// cycle runs in between, so no status leaves safe mode.
    pub fn safe_mode_after_kill(&self, within: f64, reason: &str) -> SafeModeEntry {
        let s = &self.statuses;
        let logs = || self.graph.logs();
        let after = s.partition_point(|x| x.sent < self.killed_at);
        let before = after.checked_sub(1).map(|i| &s[i].msg);
        let entry = s[after..]
            .iter()
            .position(|x| x.msg.safe_mode)
            .map(|i| after + i)
            .unwrap_or_else(|| {
                panic!(
                    "no status in safe mode after the kill ({} statuses, {} after it): {}",
                    s.len(),
                    s.len() - after,
                    logs()
                )
            });
        let first = &s[entry];
        let delay = (first.sent - self.killed_at).max(0.0);
        assert!(
            delay < within,
            "safe mode {delay:.4} s after the kill (bound {within} s): {}",
            logs()
        );
        let left: Vec<&Status> = s[entry..].iter().filter(|x| !x.msg.safe_mode).collect();
        assert!(
            left.is_empty(),
            "the hold was left after the kill: {} of {} statuses after its entry not in safe mode, the first at {:.3} s (sim), reason {:?}: {}",
            left.len(),
            s.len() - entry,
            left[0].msg.header.stamp.nanos() as f64 * 1e-9,
            left[0].msg.watchdog_reason,
            logs()
        );
        let last = &s[s.len() - 1].msg;
        assert!(
            last.watchdog_reason.contains(reason),
            "the last reason {:?} does not name {reason:?}",
            last.watchdog_reason
        );
        SafeModeEntry {
            delay,
            stamp: first.msg.header.stamp.nanos() as f64 * 1e-9,
            trips: last.watchdog_trips,
            recoveries: last.watchdog_recoveries,
            trips_before_kill: before.map_or(0, |b| b.watchdog_trips),
            recoveries_after_kill: last.watchdog_recoveries
                - before.map_or(0, |b| b.watchdog_recoveries),
            reason: last.watchdog_reason.clone(),
        }
    }
}
