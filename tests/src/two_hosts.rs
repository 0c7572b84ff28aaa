//! Two hosts on one machine: network namespaces joined by `fault_link`, a link that can
//! lose, delay, duplicate and reorder packets and be cut.
//!
//! The robot's host holds the simulator (and the recorder), the controller's host the
//! estimators and the controller, so the loop crosses a real network interface with
//! DDS discovery over it (SPDP multicast on the link, as on a two-computer robot's
//! Ethernet), not loopback.

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::Duration;

/// The robot's address on the link.
pub const ROBOT_IP: &str = "10.201.0.1";
/// The controller's address on the link.
pub const CONTROL_IP: &str = "10.201.0.2";

/// The two namespaces and the link between them; dropping it removes both.
pub struct TwoHosts {
    pub robot: String,
    pub control: String,
    link: Child,
    commands: ChildStdin,
    answers: Receiver<String>,
}

fn ip(args: &[&str]) -> Result<(), String> {
    let out = Command::new("ip")
        .args(args)
        .output()
        .map_err(|e| format!("ip {}: {e}", args.join(" ")))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "ip {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}

impl TwoHosts {
    /// Creates the namespaces and starts the link with `faults` (`fault_link` options:
    /// `--loss 1`, `--delay-ms 2 --jitter-ms 0.5`, ...). `Err` says why this machine
    /// cannot (no `ip netns` rights, no `/dev/net/tun`): the caller skips, saying so.
    pub fn create(faults: &[&str]) -> Result<Self, String> {
        static NEXT: AtomicU32 = AtomicU32::new(0);
        let tag = format!(
            "bal{}x{}",
            std::process::id(),
            NEXT.fetch_add(1, Ordering::Relaxed)
        );
        let (robot, control) = (format!("{tag}r"), format!("{tag}c"));
        ip(&["netns", "add", &robot])?;
        if let Err(e) = ip(&["netns", "add", &control]) {
            let _ = ip(&["netns", "del", &robot]);
            return Err(e);
        }
        let cleanup = |e: String| {
            let _ = ip(&["netns", "del", &robot]);
            let _ = ip(&["netns", "del", &control]);
            e
        };
        let mut link = Command::new(crate::bin("fault_link"))
            .args(["--a", &robot, "--b", &control])
            .args(faults)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| cleanup(format!("fault_link: {e}")))?;
        let commands = link
            .stdin
            .take()
            .ok_or_else(|| cleanup("no stdin".into()))?;
        let stdout = link
            .stdout
            .take()
            .ok_or_else(|| cleanup("no stdout".into()))?;
        let (tx, answers) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        let mut hosts = Self {
            robot: robot.clone(),
            control: control.clone(),
            link,
            commands,
            answers,
        };
        match hosts.answers.recv_timeout(Duration::from_secs(10)) {
            Ok(l) if l == "ready" => {}
            other => {
                let mut err = String::new();
                if let Some(mut e) = hosts.link.stderr.take() {
                    let _ = std::io::Read::read_to_string(&mut e, &mut err);
                }
                return Err(format!("fault_link did not start ({other:?}): {err}"));
            }
        }
        for (ns, me, peer) in [
            (&robot, ROBOT_IP, CONTROL_IP),
            (&control, CONTROL_IP, ROBOT_IP),
        ] {
            ip(&["-n", ns, "link", "set", "lo", "up"])?;
            ip(&["-n", ns, "addr", "add", me, "peer", peer, "dev", "ft0"])?;
            ip(&["-n", ns, "link", "set", "ft0", "up", "multicast", "on"])?;
            // SPDP multicast (239.255.0.1) goes out on the link.
            ip(&["-n", ns, "route", "add", "224.0.0.0/4", "dev", "ft0"])?;
        }
        Ok(hosts)
    }

    /// Sends `command` to the link and returns its answer.
    fn ask(&mut self, command: &str) -> String {
        writeln!(self.commands, "{command}").expect("fault_link's stdin");
        self.commands.flush().expect("fault_link's stdin");
        match self.answers.recv_timeout(Duration::from_secs(10)) {
            Ok(a) => a,
            Err(RecvTimeoutError::Timeout) => panic!("fault_link did not answer {command}"),
            Err(RecvTimeoutError::Disconnected) => panic!("fault_link exited"),
        }
    }

    /// The wall clock (Unix ns) in an answer `<word> wall_ns=N`.
    fn wall(answer: &str) -> i64 {
        answer
            .split("wall_ns=")
            .nth(1)
            .and_then(|n| n.trim().parse().ok())
            .unwrap_or_else(|| panic!("fault_link answered {answer:?}"))
    }

    /// Cuts the link (both directions); the wall clock [Unix ns] at which it went down.
    pub fn partition(&mut self) -> i64 {
        Self::wall(&self.ask("partition"))
    }

    /// Joins the link again; the wall clock at which it came back.
    pub fn heal(&mut self) -> i64 {
        Self::wall(&self.ask("heal"))
    }

    /// What the link did to the packets so far (`a_to_b`: robot to controller).
    pub fn stats(&mut self) -> serde_json::Value {
        let a = self.ask("stats");
        serde_json::from_str(&a).unwrap_or_else(|e| panic!("fault_link stats {a:?}: {e}"))
    }

    /// `Command` for `program` run inside namespace `ns`.
    pub fn command_in(ns: &str, program: &std::path::Path) -> Command {
        let mut c = Command::new("ip");
        c.args(["netns", "exec", ns]).arg(program);
        c
    }
}

impl Drop for TwoHosts {
    fn drop(&mut self) {
        let _ = writeln!(self.commands, "exit");
        let _ = self.commands.flush();
        let _ = self.link.kill();
        let _ = self.link.wait();
        let _ = ip(&["netns", "del", &self.robot]);
        let _ = ip(&["netns", "del", &self.control]);
    }
}

/// One two-host run: Table 1 in realtime (as `experiment.sh --realtime`: best-effort loop
/// topics) with the link's `faults`, and perhaps a partition.
#[derive(Debug, Clone)]
pub struct Case {
    pub name: String,
    /// `fault_link` options.
    pub faults: Vec<String>,
    /// Cuts of the link: each this long after the end of the one before (the first:
    /// after the handshake), healed as [`Heal`] says.
    pub partitions: Vec<(Duration, Heal)>,
    /// Simulated (= wall) seconds of the run.
    pub seconds: f64,
    /// All nodes on one host (loopback), no link: the reference for the others.
    pub one_host: bool,
    /// A peer beside the graph from the handshake to the end (this process's thread, so
    /// one host only).
    pub noise: Option<crate::noisy::Noise>,
}

impl Case {
    pub fn new(name: &str, faults: &[&str], seconds: f64) -> Self {
        Self {
            name: name.into(),
            faults: faults.iter().map(|s| s.to_string()).collect(),
            partitions: Vec::new(),
            seconds,
            one_host: false,
            noise: None,
        }
    }
}

/// When a cut of the link heals.
#[derive(Debug, Clone, Copy)]
pub enum Heal {
    /// After this long.
    After(Duration),
    /// When the simulator exits (the robot fell, or the run ended), or after this long
    /// at most: a cut the robot must not outlive, however slowly a loaded machine runs
    /// the simulated time through it (a rephasing simulator's 2 s of wall time were
    /// 1.24 s of simulated time in one CI run: the robot had not yet fallen when the link
    /// healed, and did fall under the controller 75 ms later).
    WhenTheSimulatorExits { at_most: Duration },
}

/// What a [`Case`] measured.
#[derive(Debug)]
pub struct Outcome {
    pub case: Case,
    /// sim_robot's exit code (0: completed; 3: fell).
    pub code: Option<i32>,
    pub steps: u64,
    /// Steps taken before the command for the step before arrived (sim_robot's count).
    pub deadline_misses: u64,
    /// Times the robot side's command timeout began (its safe mode).
    pub command_timeouts: u64,
    /// The controller's watchdog trips (its safe mode).
    pub watchdog_trips: u64,
    /// Per partition: its start to the robot side's command timeout [s] (None: none
    /// followed), and its end to the robot side applying commands again (None: none
    /// came, the run ended first).
    pub cuts: Vec<Cut>,
    /// The simulated time the robot fell at, if it fell [s].
    pub fell_at: Option<f64>,
    /// Whether the last step was in the robot side's timeout (its damped stop).
    pub timed_out_at_end: bool,
    /// The body's angle at the end [rad] (Table 1 settles at −0.1).
    pub theta_end: f64,
    /// The recorder on the robot's host: messages received and written.
    pub recorder: (u64, u64),
    /// The steps (distinct stamps) of `joint_states` in the bag; the simulator
    /// published steps + 1 (and step 0 again until its handshake was answered).
    pub joint_states_steps_recorded: u64,
    /// What the link did (`fault_link` stats).
    pub link: serde_json::Value,
    /// sim_robot's log, for failure messages.
    pub sim_log: String,
    /// The noisy peer's participants joined or samples sent.
    pub noise_count: Option<u64>,
    /// Every node's log but the simulator's.
    pub logs: String,
}

/// One cut of the link, as the robot side saw it.
#[derive(Debug, Clone, Copy)]
pub struct Cut {
    /// From the cut to the robot side's command timeout [s] (None: none before the heal).
    pub to_timeout_s: Option<f64>,
    /// From the heal to the robot side applying commands again [s] (None: never).
    pub to_recover_s: Option<f64>,
}

/// The wall time (s) in a log line's `(wall N s` part.
fn wall_in(line: &str) -> Option<f64> {
    let rest = line.split("wall ").nth(1)?;
    rest.split_whitespace()
        .next()?
        .trim_end_matches(',')
        .parse()
        .ok()
}

/// The first line containing `needle` whose wall time is at or after `after` [s]: the
/// time from `after` to it.
fn first_after(log: &str, needle: &str, after: f64) -> Option<f64> {
    log.lines()
        .filter(|l| l.contains(needle))
        .filter_map(wall_in)
        .find(|&w| w >= after)
        .map(|w| w - after)
}

/// The number after `tag` in the first line containing it.
fn number_after(text: &str, tag: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.contains(tag))?;
    let rest = line.get(line.find(tag)? + tag.len()..)?;
    rest.split(|c: char| !c.is_ascii_digit())
        .find(|w| !w.is_empty())?
        .parse()
        .ok()
}

/// Why a [`Case`] gave no outcome.
#[derive(Debug)]
pub enum CaseError {
    /// This machine cannot make two hosts (see [`TwoHosts::create`]).
    NoHosts(String),
    /// The run itself failed.
    Failed(String),
}

/// Runs `case`.
pub fn run_case(case: &Case) -> Result<Outcome, CaseError> {
    let faults: Vec<&str> = case.faults.iter().map(String::as_str).collect();
    let mut hosts = if case.one_host {
        None
    } else {
        Some(TwoHosts::create(&faults).map_err(CaseError::NoHosts)?)
    };
    if case.one_host && !(faults.is_empty() && case.partitions.is_empty()) {
        return Err(CaseError::Failed(
            "one host: no link to put faults on".into(),
        ));
    }
    let duration = format!("sim_robot:duration:={}", case.seconds);
    let params = [
        "sim_robot:mode:=realtime",
        "balance_controller:mode:=realtime",
        "loop_qos:=sensor_data",
        duration.as_str(),
    ];
    let config = "config/ito2017_table1.yaml";
    let mut g = match &hosts {
        Some(h) => crate::Graph::start_on_two_hosts(config, &params, h),
        None => crate::Graph::start(config, &params),
    };
    let (mut rec, bag, rec_log) = g.record(&[]);
    let (mut sim, csv) = g.spawn_sim();
    g.wait_for_handshake(Duration::from_secs(60), Duration::from_millis(10));
    let noisy = case.noise.map(|n| crate::noisy::Noisy::start(g.domain, n));
    let mut windows = Vec::new();
    // (One host has no partitions: checked above.)
    if let Some(h) = hosts.as_mut() {
        for &(after, heal) in &case.partitions {
            std::thread::sleep(after);
            let down = h.partition() as f64 * 1e-9;
            match heal {
                Heal::After(length) => std::thread::sleep(length),
                Heal::WhenTheSimulatorExits { at_most } => {
                    let start = std::time::Instant::now();
                    while matches!(sim.try_wait(), Ok(None)) && start.elapsed() < at_most {
                        std::thread::sleep(Duration::from_millis(10));
                    }
                }
            }
            let up = h.heal() as f64 * 1e-9;
            windows.push((down, up));
        }
    }
    let code = crate::wait_for_exit(&mut sim, Duration::from_secs_f64(case.seconds + 60.0))
        .map_err(|e| CaseError::Failed(format!("sim_robot {e}: {}", g.logs())))?
        .code();
    let noise_count = noisy.map(crate::noisy::Noisy::finish);
    let link = hosts
        .as_mut()
        .map_or(serde_json::Value::Null, TwoHosts::stats);
    crate::interrupt(&mut rec);
    let stopped = g.stop_all();
    let sim_log = g.log("sim_robot");
    let controller_log = g.log("balance_controller");
    let stats: serde_json::Value = std::fs::read_to_string(g.stats_path("sim_robot"))
        .ok()
        .and_then(|s| serde_json::from_str(&s).ok())
        .unwrap_or_default();
    let counter = |k: &str| stats["counters"][k].as_u64().unwrap_or(0);
    let rows = crate::Table::read(&csv);
    let theta_end = rows.column("theta").last().copied().unwrap_or(f64::NAN);
    let timed_out_at_end = rows
        .text("command_timed_out")
        .last()
        .is_some_and(|f| *f == "true");
    let recorder = crate::recorder_counts(&rec_log);
    let v = crate::read_bag(&bag);
    let joint_states_steps_recorded = v["rosbags"]["topics"]["/joint_states"]["distinct_stamps"]
        .as_u64()
        .unwrap_or(0);
    let cuts = windows
        .iter()
        .map(|&(down, up)| Cut {
            to_timeout_s: first_after(&sim_log, "command timeout at", down)
                .filter(|&s| down + s < up),
            to_recover_s: first_after(&sim_log, "commands again at", up),
        })
        .collect();
    let fell_at = sim_log
        .lines()
        .find_map(|l| l.split("the robot fell at t = ").nth(1))
        .and_then(|r| r.split_whitespace().next()?.parse().ok());

    if stopped.iter().any(|(_, c)| *c != Some(0)) {
        return Err(CaseError::Failed(format!(
            "a node did not exit 0: {stopped:?}\n{}",
            g.logs()
        )));
    }
    Ok(Outcome {
        case: case.clone(),
        code,
        steps: counter("steps"),
        deadline_misses: counter("deadline_misses"),
        command_timeouts: counter("command_timeouts"),
        watchdog_trips: number_after(&controller_log, "in safe mode, ").unwrap_or(0),
        cuts,
        fell_at,
        timed_out_at_end,
        theta_end,
        recorder,
        joint_states_steps_recorded,
        link,
        sim_log,
        noise_count,
        logs: [
            "cop_estimator",
            "state_estimator",
            "balance_controller",
            "bag_recorder",
        ]
        .iter()
        .map(|n| format!("--- {n}\n{}", g.log(n)))
        .collect(),
    })
}
