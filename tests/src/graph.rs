//! Node graphs as real processes: the lockstep graph, single nodes, and the signals
//! tests send them (interrupt, pause, stall).

use super::*;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

/// A running graph: the three reactive nodes; the simulator is run by [`Graph::run_sim`].
pub struct Graph {
    pub domain: u16,
    pub dir: tempfile::TempDir,
    pub config: PathBuf,
    pub args: Vec<String>,
    children: Vec<(String, Child)>,
    /// The namespaces of two hosts (robot, controller) when the graph runs on two
    /// ([`Graph::start_on_two_hosts`]): sim_robot and the recorder on the robot's.
    hosts: Option<(String, String)>,
    /// The SROS2 keystore of a secured graph ([`Graph::start_secured`]).
    keystore: Option<PathBuf>,
}

/// The topics of the planar model's loop, each one sample a step (reliable in lockstep):
/// the simulator's, the estimators' and the controller's.
pub const PLANAR_LOOP_TOPICS: [&str; 7] = [
    "/joint_states",
    "/load_cells",
    "/sim/ground_truth",
    "/cop",
    "/kinematic_state",
    "/joint_commands",
    "/controller/status",
];

/// Runs `c` (a node) with DDS Security from `keystore` under `strategy` (`Enforce` or
/// `Permissive`), as a user's environment would give it (docs/security.md).
pub fn secure<'a>(c: &'a mut Command, keystore: &Path, strategy: &str) -> &'a mut Command {
    c.env("ROS_SECURITY_ENABLE", "true")
        .env("ROS_SECURITY_STRATEGY", strategy)
        .env("ROS_SECURITY_KEYSTORE", keystore)
}

/// A node's "sim time at exit" log line in `log`, with its two numbers: the node's clock
/// [s] and how many Clock messages it took.
pub fn sim_time_at_exit(log: &str) -> Option<(&str, f64, f64)> {
    let line = log.lines().find(|l| l.contains("sim time at exit"))?;
    let nums: Vec<f64> = line
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .filter_map(|w| w.parse().ok())
        .collect();
    match nums.as_slice() {
        [.., sim_s, msgs] => Some((line, *sim_s, *msgs)),
        _ => None,
    }
}

/// The counters of a node's statistics file (`--stats FILE`).
pub fn counters(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["counters"].clone()
}

/// Counter `name` of a node's statistics file.
pub fn counter(path: &Path, name: &str) -> u64 {
    counters(path)[name]
        .as_u64()
        .unwrap_or_else(|| panic!("no counter {name} in {}", path.display()))
}

/// Waits for `child` (a node run to its end) to exit, looking every 10 ms; after
/// `timeout` kills it and says so.
pub fn wait_for_exit(child: &mut Child, timeout: Duration) -> Result<ExitStatus, String> {
    let start = Instant::now();
    loop {
        match child.try_wait() {
            Ok(Some(status)) => return Ok(status),
            Ok(None) if start.elapsed() > timeout => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(format!("did not finish within {timeout:?}"));
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(10)),
            Err(e) => return Err(format!("cannot be waited for: {e}")),
        }
    }
}

impl Graph {
    /// Starts cop_estimator, state_estimator and balance_controller with `config` and the
    /// `-p node:name:=value` overrides in `params`.
    pub fn start(config: &str, params: &[&str]) -> Self {
        Self::start_nodes(
            config,
            params,
            &["cop_estimator", "state_estimator", "balance_controller"],
        )
    }

    /// Like [`Graph::start`] with only the reactive nodes `nodes` (an independent peer
    /// stands in for the others).
    pub fn start_nodes(config: &str, params: &[&str], nodes: &[&str]) -> Self {
        Self::start_placed(config, params, nodes, None)
    }

    /// Like [`Graph::start`] on two hosts: the reactive nodes in `hosts.control`, and
    /// sim_robot and the recorder, when started, in `hosts.robot`.
    pub fn start_on_two_hosts(config: &str, params: &[&str], hosts: &two_hosts::TwoHosts) -> Self {
        Self::start_placed(
            config,
            params,
            &["cop_estimator", "state_estimator", "balance_controller"],
            Some((hosts.robot.clone(), hosts.control.clone())),
        )
    }

    /// Like [`Graph::start`] with DDS Security enforced: every node (and the recorder
    /// and simulator started later) runs with `ROS_SECURITY_ENABLE=true`,
    /// `ROS_SECURITY_STRATEGY=Enforce`, `ROS_SECURITY_KEYSTORE=keystore` and
    /// `--enclave /<binary>`, as `launch_scripts/experiment.sh` runs them.
    pub fn start_secured(config: &str, params: &[&str], keystore: &Path) -> Self {
        let mut g = Self::start_placed(config, params, &[], None);
        g.keystore = Some(keystore.to_path_buf());
        for n in ["cop_estimator", "state_estimator", "balance_controller"] {
            g.spawn(n);
        }
        g
    }

    fn start_placed(
        config: &str,
        params: &[&str],
        nodes: &[&str],
        hosts: Option<(String, String)>,
    ) -> Self {
        stress_if_asked();
        let dir = tempfile::tempdir().unwrap();
        let mut args = vec![
            "--ros-args".to_string(),
            "--params-file".to_string(),
            root().join(config).display().to_string(),
        ];
        for p in params {
            args.push("-p".into());
            args.push(p.to_string());
        }
        let mut g = Self {
            domain: domain_id(),
            dir,
            config: root().join(config),
            args,
            children: Vec::new(),
            hosts,
            keystore: None,
        };
        for n in nodes {
            g.spawn(n);
        }
        g
    }

    /// Node `name` with the graph's arguments, domain and log file `<dir>/<name>.log`.
    fn command(&self, name: &str) -> Command {
        self.command_as(name, name, &[])
    }

    /// Binary `bin_name` with `before` (node options such as `--stats FILE`), the graph's
    /// arguments, domain and log file `<dir>/<label>.log`.
    fn command_as(&self, bin_name: &str, label: &str, before: &[&str]) -> Command {
        let log = std::fs::File::create(self.dir.path().join(format!("{label}.log"))).unwrap();
        let mut c = self.program(bin_name);
        c.args(before).args(&self.args);
        if self.keystore.is_some() {
            c.args(["--ros-args", "--enclave", &format!("/{bin_name}")]);
        }
        let extra = crate::extra_ros_args();
        if !extra.is_empty() {
            c.arg("--ros-args").args(extra);
        }
        c.current_dir(root())
            .env("ROS_DOMAIN_ID", self.domain.to_string())
            .stdout(Stdio::null())
            .stderr(log);
        c
    }

    /// Binary `bin_name`, in its host's namespace when the graph runs on two hosts.
    fn program(&self, bin_name: &str) -> Command {
        let mut c = match &self.hosts {
            Some((robot, control)) => {
                let ns = match bin_name {
                    "sim_robot" | "bag_recorder" => robot,
                    _ => control,
                };
                two_hosts::TwoHosts::command_in(ns, &bin(bin_name))
            }
            None => Command::new(bin(bin_name)),
        };
        if let Some(ks) = &self.keystore {
            secure(&mut c, ks, "Enforce");
        }
        c
    }

    /// Starts (or restarts) node `name`.
    pub fn spawn(&mut self, name: &str) {
        let child = self.command(name).spawn().unwrap();
        self.children.push((name.to_string(), child));
    }

    /// Starts another instance of binary `bin_name` as `label` (its log `<label>.log`),
    /// writing its statistics to `<dir>/<label>.stats.json`, with the graph's arguments
    /// followed by `extra` (more `--ros-args` items: `-r __node:=...`, `-p ...`).
    pub fn spawn_as(&mut self, bin_name: &str, label: &str, extra: &[&str]) {
        let stats = self.stats_path(label);
        let stats = stats.display().to_string();
        let mut c = self.command_as(bin_name, label, &["--stats", &stats]);
        c.args(extra);
        self.children.push((label.to_string(), c.spawn().unwrap()));
    }

    /// Where [`Graph::spawn_as`] has `label` write its statistics.
    pub fn stats_path(&self, label: &str) -> PathBuf {
        self.dir.path().join(format!("{label}.stats.json"))
    }

    /// Sends `signal` to node `name`.
    pub fn signal(&mut self, name: &str, signal: &str) {
        for (n, c) in &mut self.children {
            if n == name {
                send_signal(c.id(), signal);
                let _ = c.wait();
            }
        }
        self.children.retain(|(n, _)| n != name);
    }

    /// Stops every node with SIGINT and returns each one's exit code (`None`: killed by a
    /// signal); a node that had already exited (a crash) reports how it ended then.
    pub fn stop_all(&mut self) -> Vec<(String, Option<i32>)> {
        let mut out = Vec::new();
        for (n, c) in &mut self.children {
            out.push((n.clone(), interrupt(c)));
        }
        self.children.clear();
        out
    }

    /// The process id of node `name`.
    pub fn pid(&self, name: &str) -> u32 {
        self.children
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("no node `{name}` in this graph"))
            .1
            .id()
    }

    /// Stops node `name` for `pause` ([`pause_process`]).
    pub fn pause(&self, name: &str, pause: Duration) {
        let (_, child) = self
            .children
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("no node `{name}` in this graph"));
        pause_process(child, pause);
    }

    /// Waits until sim_robot logs the end of its step-0 handshake, polling every `poll`;
    /// panics with every log after `timeout`.
    pub fn wait_for_handshake(&self, timeout: Duration, poll: Duration) {
        let start = Instant::now();
        while !self.log("sim_robot").contains("handshake took") {
            assert!(start.elapsed() < timeout, "no handshake: {}", self.logs());
            std::thread::sleep(poll);
        }
    }

    /// How long sim_robot's step-0 handshake took [s], from its log; panics with every log
    /// when it has no such line.
    pub fn handshake_seconds(&self) -> f64 {
        self.log("sim_robot")
            .split("handshake took ")
            .nth(1)
            .and_then(|x| x.split(' ').next())
            .and_then(|x| x.parse().ok())
            .unwrap_or_else(|| panic!("no handshake line: {}", self.logs()))
    }

    /// The reactive nodes of `config` (with `params`) but the CoP estimator, then
    /// sim_robot, and the CoP estimator `late` after it, as a launch that starts its nodes
    /// in no order may; waits (120 s) until sim_robot exits. Returns the graph, sim_robot's
    /// exit code and its trajectory CSV.
    pub fn run_with_late_cop_estimator(
        config: &str,
        params: &[&str],
        late: Duration,
    ) -> (Graph, Option<i32>, PathBuf) {
        let mut g = Graph::start_nodes(config, params, &["state_estimator", "balance_controller"]);
        let (mut sim, csv) = g.spawn_sim();
        std::thread::sleep(late);
        g.spawn("cop_estimator");
        let status = wait_for_exit(&mut sim, Duration::from_secs(120))
            .unwrap_or_else(|e| panic!("sim_robot {e}: {}", g.logs()));
        (g, status.code(), csv)
    }

    /// Starts sim_robot (not waited for).
    pub fn spawn_sim(&self) -> (Spawned, PathBuf) {
        self.spawn_sim_with(&[])
    }

    /// Starts sim_robot with extra `-p` overrides (not waited for).
    pub fn spawn_sim_with(&self, params: &[&str]) -> (Spawned, PathBuf) {
        let csv = self.dir.path().join("trajectory.csv");
        let stats = self.stats_path("sim_robot").display().to_string();
        let mut c = self.command_as("sim_robot", "sim_robot", &["--stats", &stats]);
        c.args(["-p", &format!("sim_robot:output_csv:={}", csv.display())]);
        for p in params {
            c.args(["-p", p]);
        }
        (Spawned::new(c.spawn().unwrap()), csv)
    }

    /// Runs sim_robot to the end; returns its exit code and trajectory.
    pub fn run_sim(&mut self, timeout: Duration) -> (i32, Vec<Row>) {
        let (mut child, csv) = self.spawn_sim();
        let status = wait_for_exit(&mut child, timeout)
            .unwrap_or_else(|e| panic!("sim_robot {e}; logs:\n{}", self.logs()));
        let code = status.code().unwrap_or(-1);
        if code != 0 && code != 3 {
            // A failed run: the other nodes are stopped now, so that their logs end with
            // what they counted (samples taken, cycles, refusals) for the failure message.
            self.stop_all();
        }
        assert!(
            csv.exists(),
            "no trajectory (exit {code}); logs:\n{}",
            self.logs()
        );
        (code, read_csv(&csv))
    }

    /// Starts `bag_recorder` on the graph's domain into `<dir>/bag` (with `extra`
    /// arguments), its log in `<dir>/bag_recorder.log`, and waits (30 s) until it has
    /// found the publishers of the reactive nodes' loop topics ([`REACTIVE_TOPICS`]);
    /// panics with its log and the graph's otherwise. Returns the recorder, the bag and
    /// the log.
    pub fn record(&self, extra: &[&str]) -> (Spawned, PathBuf, PathBuf) {
        self.record_with(extra, REACTIVE_TOPICS)
    }

    /// Starts `bag_recorder` on the graph's domain recording only `topics` (absolute
    /// names) into `<dir>/bag`, and waits (30 s) until it has found a publisher of each;
    /// as [`Graph::record`].
    pub fn record_topics(&self, topics: &[&str]) -> (Spawned, PathBuf, PathBuf) {
        let mut args = vec!["--topics"];
        args.extend(topics);
        self.record_with(&args, topics)
    }

    /// The recorder with `extra` arguments, once it has found a publisher of each of
    /// `topics`.
    fn record_with(&self, extra: &[&str], topics: &[&str]) -> (Spawned, PathBuf, PathBuf) {
        let bag = self.dir.path().join("bag");
        let log = self.dir.path().join("bag_recorder.log");
        let mut args = vec!["-o", bag.to_str().unwrap()];
        args.extend(extra);
        if self.keystore.is_some() {
            args.extend(["--ros-args", "--enclave", "/bag_recorder"]);
        }
        let rec = recorder_command(self.program("bag_recorder"), self.domain, &args, &log);
        assert!(
            wait_for_publishers(&log, topics, Duration::from_secs(30)),
            "the recorder did not find a publisher of each of {topics:?}:\n{}\n{}",
            std::fs::read_to_string(&log).unwrap_or_default(),
            self.logs()
        );
        (rec, bag, log)
    }

    /// All logs, for failure messages.
    pub fn logs(&self) -> String {
        let mut s = String::new();
        for n in [
            "sim_robot",
            "cop_estimator",
            "state_estimator",
            "balance_controller",
        ] {
            let text = std::fs::read_to_string(self.dir.path().join(format!("{n}.log")))
                .unwrap_or_default();
            let tail: Vec<&str> = text.lines().rev().take(12).collect();
            s.push_str(&format!(
                "--- {n}\n{}\n",
                tail.into_iter().rev().collect::<Vec<_>>().join("\n")
            ));
        }
        s
    }

    pub fn log(&self, name: &str) -> String {
        std::fs::read_to_string(self.dir.path().join(format!("{name}.log"))).unwrap_or_default()
    }
}

impl Drop for Graph {
    fn drop(&mut self) {
        for (_, c) in &mut self.children {
            send_signal(c.id(), "INT");
        }
        for (_, c) in &mut self.children {
            let start = Instant::now();
            while start.elapsed() < Duration::from_secs(10) {
                if let Ok(Some(_)) = c.try_wait() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            let _ = c.kill();
            let _ = c.wait();
        }
        if std::thread::panicking() {
            crate::keep_if_asked(self.dir.path());
        }
    }
}

/// Stops `child` (SIGSTOP) for `pause`, then lets it go on (SIGCONT): a process that the
/// host deschedules for a while.
pub fn pause_process(child: &Child, pause: Duration) {
    let pid = child.id();
    assert!(send_signal(pid, "STOP"), "SIGSTOP of {pid} failed");
    std::thread::sleep(pause);
    assert!(send_signal(pid, "CONT"), "SIGCONT of {pid} failed");
}

/// Sends SIG`signal` (a name: INT, KILL, STOP, CONT) to process `pid`; whether it was
/// delivered (false: the process is gone).
pub fn send_signal(pid: u32, signal: &str) -> bool {
    Command::new("kill")
        .args([format!("-{signal}"), pid.to_string()])
        .status()
        .is_ok_and(|s| s.success())
}

/// A process the host deschedules over and over: a thread stops it (SIGSTOP) for `stall`
/// in every `period`, as a busy or oversubscribed machine does, until [`Staller::finish`].
pub struct Staller {
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    thread: std::thread::JoinHandle<u64>,
}

impl Staller {
    pub fn start(pid: u32, stall: Duration, period: Duration) -> Self {
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::spawn(move || {
            let mut stalls = 0;
            while !flag.load(Ordering::Relaxed) {
                if !send_signal(pid, "STOP") {
                    break; // the process is gone
                }
                std::thread::sleep(stall);
                send_signal(pid, "CONT");
                stalls += 1;
                std::thread::sleep(period.saturating_sub(stall));
            }
            stalls
        });
        Self { stop, thread }
    }

    /// Stops stalling (the process runs on) and returns how many stalls there were.
    pub fn finish(self) -> u64 {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.join().unwrap()
    }
}

/// Runs a whole lockstep graph with Table 1 and `params`; returns exit code and trajectory.
pub fn lockstep(params: &[&str]) -> (i32, Vec<Row>, Graph) {
    let mut g = Graph::start("config/ito2017_table1.yaml", params);
    let (code, rows) = g.run_sim(Duration::from_secs(240));
    (code, rows, g)
}
/// Starts node `name` alone on `domain` with the Table 1 parameter file and the extra ROS
/// arguments `extra`; its log goes to `stderr`.
pub fn spawn_node(name: &str, domain: u16, extra: &[&str], stderr: Stdio) -> Spawned {
    Spawned::new(
        Command::new(bin(name))
            .args(["--ros-args", "--params-file"])
            .arg(root().join("config/ito2017_table1.yaml"))
            .args(extra)
            // The parameter file's paths (urdf/...) are relative to the repository.
            .current_dir(root())
            .env("ROS_DOMAIN_ID", domain.to_string())
            .stderr(stderr)
            .spawn()
            .unwrap(),
    )
}
/// Stops `child` with SIGINT (a clean node shutdown) and returns its exit code.
pub fn interrupt(child: &mut Child) -> Option<i32> {
    send_signal(child.id(), "INT");
    child.wait().ok().and_then(|s| s.code())
}
