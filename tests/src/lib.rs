//! Spawns node graphs headlessly for the integration tests: each graph is real processes of
//! the release binaries on its own ROS domain id, so tests can run in parallel.

pub mod hostile;
pub mod kill;
pub mod noisy;
pub mod param_client;
pub mod tables;
pub mod two_hosts;

pub use tables::{check_reference, read_csv, Row, Table};

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::atomic::{AtomicU16, Ordering};
use std::time::{Duration, Instant};

/// The environment variable of the stress mode: `BALANCE_STRESS=N` runs N busy threads
/// beside every graph of the test process ([`stress_if_asked`]).
pub const STRESS_VAR: &str = "BALANCE_STRESS";

/// Other work beside the tests, as a user's machine has it (a `pip install`, a build):
/// with `BALANCE_STRESS=N` (N >= 1), the first call starts N threads that each keep a CPU
/// busy until the test process ends, sweeping a 16 MiB buffer so that they also take
/// the caches and the memory bus. Without it, nothing. Returns N.
pub fn stress_if_asked() -> usize {
    static HOGS: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *HOGS.get_or_init(|| {
        let n = std::env::var(STRESS_VAR)
            .ok()
            .and_then(|v| v.trim().parse::<usize>().ok())
            .unwrap_or(0);
        for _ in 0..n {
            std::thread::spawn(|| {
                let mut buf = vec![1u64; 2 << 20];
                let mut x = 0x9e37_79b9_7f4a_7c15u64;
                loop {
                    for v in buf.iter_mut() {
                        x = x.rotate_left(7) ^ *v;
                        *v = x.wrapping_mul(3);
                    }
                    std::hint::black_box(&buf);
                }
            });
        }
        if n > 0 {
            eprintln!("{STRESS_VAR}={n}: {n} busy threads beside the graphs");
        }
        n
    })
}

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A release binary of the workspace; the test command builds them first (README).
pub fn bin(name: &str) -> PathBuf {
    let p = root().join("target/release").join(name);
    assert!(
        p.exists(),
        "{} is missing: run `cargo build --release --bins` before the tests",
        p.display()
    );
    p
}

/// The domain ids the graphs take turns on.
const DOMAINS: std::ops::RangeInclusive<u16> = 101..=220;

/// A domain id for one graph (101..=220), the next of a counter that every test process on
/// this machine shares (a file in the temporary directory, locked while it is read and
/// written): a graph gets a domain that the 119 graphs started before it did not have. A
/// node killed without a goodbye stays matched for its participant's lease (50 s), so a
/// later graph on its domain — in the next test binary, say — would see its readers.
/// Without the file (unwritable temp dir) the id falls back to this process's own turns.
pub fn domain_id() -> u16 {
    let count = DOMAINS.end() - DOMAINS.start() + 1;
    let turn = shared_turn(count).unwrap_or_else(|_| {
        static NEXT: AtomicU16 = AtomicU16::new(0);
        (std::process::id() % 12) as u16 * 10 + NEXT.fetch_add(1, Ordering::Relaxed)
    });
    DOMAINS.start() + turn % count
}

/// Takes the next of `count` turns from the counter file shared by the test processes.
fn shared_turn(count: u16) -> std::io::Result<u16> {
    use std::io::{Read, Seek, Write};
    let mut f = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(std::env::temp_dir().join("balance_stack_test_domains"))?;
    f.lock()?;
    let mut text = String::new();
    f.read_to_string(&mut text)?;
    let turn = text.trim().parse::<u16>().unwrap_or(0) % count;
    f.set_len(0)?;
    f.rewind()?;
    write!(f, "{}", (turn + 1) % count)?;
    Ok(turn)
}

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
        c.args(before)
            .args(&self.args)
            .current_dir(root())
            .env("ROS_DOMAIN_ID", self.domain.to_string())
            .stdout(Stdio::null())
            .stderr(log);
        c
    }

    /// Binary `bin_name`, in its host's namespace when the graph runs on two hosts.
    fn program(&self, bin_name: &str) -> Command {
        match &self.hosts {
            Some((robot, control)) => {
                let ns = match bin_name {
                    "sim_robot" | "bag_recorder" => robot,
                    _ => control,
                };
                two_hosts::TwoHosts::command_in(ns, &bin(bin_name))
            }
            None => Command::new(bin(bin_name)),
        }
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

    /// Starts sim_robot (not waited for).
    pub fn spawn_sim(&self) -> (Child, PathBuf) {
        self.spawn_sim_with(&[])
    }

    /// Starts sim_robot with extra `-p` overrides (not waited for).
    pub fn spawn_sim_with(&self, params: &[&str]) -> (Child, PathBuf) {
        let csv = self.dir.path().join("trajectory.csv");
        let stats = self.stats_path("sim_robot").display().to_string();
        let mut c = self.command_as("sim_robot", "sim_robot", &["--stats", &stats]);
        c.args(["-p", &format!("sim_robot:output_csv:={}", csv.display())]);
        for p in params {
            c.args(["-p", p]);
        }
        (c.spawn().unwrap(), csv)
    }

    /// Runs sim_robot to the end; returns its exit code and trajectory.
    pub fn run_sim(&self, timeout: Duration) -> (i32, Vec<Row>) {
        let (mut child, csv) = self.spawn_sim();
        let status = wait_for_exit(&mut child, timeout)
            .unwrap_or_else(|e| panic!("sim_robot {e}; logs:\n{}", self.logs()));
        let code = status.code().unwrap_or(-1);
        assert!(
            csv.exists(),
            "no trajectory (exit {code}); logs:\n{}",
            self.logs()
        );
        (code, read_csv(&csv))
    }

    /// Starts `bag_recorder` on the graph's domain into `<dir>/bag` (with `extra`
    /// arguments), its log in `<dir>/bag_recorder.log`, and waits (30 s) until it has
    /// found the four publishers of the reactive nodes (kinematic_state, cop, commands,
    /// status); panics with its log and the graph's otherwise. Returns the recorder, the
    /// bag and the log.
    pub fn record(&self, extra: &[&str]) -> (Child, PathBuf, PathBuf) {
        self.record_with(extra, 4)
    }

    /// Starts `bag_recorder` on the graph's domain recording only `topics` into
    /// `<dir>/bag`, and waits (30 s) until it has found a publisher of each; as
    /// [`Graph::record`].
    pub fn record_topics(&self, topics: &[&str]) -> (Child, PathBuf, PathBuf) {
        let mut args = vec!["--topics"];
        args.extend(topics);
        self.record_with(&args, topics.len())
    }

    /// The recorder with `extra` arguments, once it has found `publishers` publishers.
    fn record_with(&self, extra: &[&str], publishers: usize) -> (Child, PathBuf, PathBuf) {
        let bag = self.dir.path().join("bag");
        let log = self.dir.path().join("bag_recorder.log");
        let mut args = vec!["-o", bag.to_str().unwrap()];
        args.extend(extra);
        let rec = recorder_command(self.program("bag_recorder"), self.domain, &args, &log);
        assert!(
            wait_for_lines(
                &log,
                "publisher found on",
                publishers,
                Duration::from_secs(30)
            ),
            "the recorder found no publishers:\n{}\n{}",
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
            while start.elapsed() < Duration::from_secs(5) {
                if let Ok(Some(_)) = c.try_wait() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            let _ = c.kill();
            let _ = c.wait();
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
    let g = Graph::start("config/ito2017_table1.yaml", params);
    let (code, rows) = g.run_sim(Duration::from_secs(240));
    (code, rows, g)
}

/// The Python of the test venv (`BALANCE_VENV`, default `.venv`), which
/// `launch_scripts/test.sh` fills with the independent readers (rosbags, mcap).
pub fn venv_python() -> PathBuf {
    let venv = std::env::var("BALANCE_VENV").unwrap_or_else(|_| ".venv".into());
    let p = root().join(venv).join("bin/python");
    assert!(
        p.exists(),
        "{} is missing: run launch_scripts/test.sh",
        p.display()
    );
    p
}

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

/// Starts node `name` alone on `domain` with the Table 1 parameter file and the extra ROS
/// arguments `extra`; its log goes to `stderr`.
pub fn spawn_node(name: &str, domain: u16, extra: &[&str], stderr: Stdio) -> Child {
    Command::new(bin(name))
        .args(["--ros-args", "--params-file"])
        .arg(root().join("config/ito2017_table1.yaml"))
        .args(extra)
        // The parameter file's paths (urdf/...) are relative to the repository.
        .current_dir(root())
        .env("ROS_DOMAIN_ID", domain.to_string())
        .stderr(stderr)
        .spawn()
        .unwrap()
}

/// Starts `bag_recorder` with `args` on `domain`, its log (stderr) in `log` and its stdout
/// beside it (`.out`).
pub fn spawn_recorder(domain: u16, args: &[&str], log: &Path) -> Child {
    recorder_command(Command::new(bin("bag_recorder")), domain, args, log)
}

/// Starts `program` (bag_recorder, perhaps in a namespace) as [`spawn_recorder`].
fn recorder_command(mut program: Command, domain: u16, args: &[&str], log: &Path) -> Child {
    program
        .args(args)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .stdout(std::fs::File::create(log.with_extension("out")).unwrap())
        .stderr(std::fs::File::create(log).unwrap())
        .spawn()
        .unwrap()
}

/// Stops `child` with SIGINT (a clean node shutdown) and returns its exit code.
pub fn interrupt(child: &mut Child) -> Option<i32> {
    send_signal(child.id(), "INT");
    child.wait().ok().and_then(|s| s.code())
}

/// Starts the Cyclone DDS peer (sim_py/ros_cyclone.py) with `args`.
pub fn cyclone_peer(args: &[&str]) -> Child {
    python_peer("ros_cyclone.py", args)
}

/// Starts the Python script `sim_py/<script>` of the test venv with `args`, its output piped.
pub fn python_peer(script: &str, args: &[&str]) -> Child {
    Command::new(venv_python())
        .arg(root().join("sim_py").join(script))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits for a peer started by [`cyclone_peer`] and parses the JSON it printed.
pub fn peer_result(child: Child) -> serde_json::Value {
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "ros_cyclone.py failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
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
