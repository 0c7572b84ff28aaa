//! Runs the planar graph as real processes (the release binaries) and measures it: each
//! node's own statistics (`--stats`), and CPU and memory of each process from /proc over
//! the run proper (from the end of the handshake to just before the end).

use crate::procstat::{self, ProcSample};
use anyhow::Context;
use node_runtime::tick::Overrun;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// How to run the graph.
#[derive(Debug, Clone)]
pub struct GraphRun {
    pub name: String,
    pub realtime: bool,
    /// `sensors` or `estimators` (the controller's inputs).
    pub inputs: String,
    pub duration_s: f64,
    pub rt_priority: u8,
    /// Every node requests this idle wake-up latency limit (`--cpu-latency-us`); None: not.
    pub cpu_latency_us: Option<u32>,
    /// Place the processes as experiment.sh does: all on CPU 0, except the estimators on
    /// `monitor_cpu` when they are off the loop's path (inputs: sensors; experiment.sh:
    /// 0 in realtime, 1 in lockstep).
    pub pin: bool,
    /// Where the estimators run when they are not on the loop's path (inputs: sensors).
    pub monitor_cpu: usize,
    /// Also sample memory this long after the start (the warm-up reading) [s].
    pub warmup_s: f64,
    /// The simulator's `realtime_overrun` (shipped: rephase).
    pub overrun: Overrun,
    /// An SROS2 keystore (`launch_scripts/keystore.sh create`): every process secured,
    /// in its enclave `/<name>`, Enforce (docs/security.md). None: unsecured.
    pub keystore: Option<std::path::PathBuf>,
    /// A noisy peer (`noisy_peer`: churn, flood, stalled, stalled_reliable) on the domain
    /// from the end of the handshake to the end of the run, as its own process, where the
    /// scheduler puts it (issue #20, item 5). None: the graph alone.
    pub noise: Option<String>,
    /// Every sample through rustdds's event loop (`RUSTDDS_DIRECT_SEND=0`), as before
    /// vendor patch 0011: the A/B of the direct best-effort send (issue #22, item 2).
    pub event_loop_send: bool,
}

const NODES: [&str; 3] = ["cop_estimator", "state_estimator", "balance_controller"];

/// Every process of a planar graph run, in report order: the simulator, then [`NODES`].
pub const PROCESSES: [&str; 4] = [
    "sim_robot",
    "cop_estimator",
    "state_estimator",
    "balance_controller",
];

fn wait_for(path: &Path, needle: &str, timeout: Duration) -> bool {
    let t = Instant::now();
    while t.elapsed() < timeout {
        if std::fs::read_to_string(path).is_ok_and(|s| s.contains(needle)) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    false
}

fn cpu_json(a: &ProcSample, b: &ProcSample, wall: f64) -> Value {
    json!({
        "cpu_percent_of_one_core": 100.0 * (b.cpu_s - a.cpu_s) / wall,
        "rss_kb_start": a.rss_kb, "rss_kb_end": b.rss_kb, "peak_rss_kb": b.hwm_kb,
    })
}

/// Runs `run` with the binaries in `bin` and `config`, on `domain`, files under `dir`.
pub fn run(
    bin: &Path,
    config: &Path,
    domain: u16,
    dir: &Path,
    run: &GraphRun,
) -> anyhow::Result<Value> {
    std::fs::create_dir_all(dir)?;
    // SCHED_FIFO: the simulator above the controller (its tick must not wait for the
    // controller's publish on the shared CPU), the estimators below both.
    let prio = |name: &str| -> Vec<String> {
        if run.rt_priority == 0 {
            return vec![];
        }
        let p = match name {
            "sim_robot" => run.rt_priority.saturating_add(5).min(99),
            "balance_controller" => run.rt_priority,
            _ => run.rt_priority.saturating_sub(10).max(1),
        };
        vec!["--rt-priority".into(), p.to_string(), "--mlockall".into()]
    };
    let mode = if run.realtime { "realtime" } else { "lockstep" };
    let mut ros: Vec<String> = vec![
        "--ros-args".into(),
        "--params-file".into(),
        config.display().to_string(),
    ];
    let mut p = |s: String| {
        ros.push("-p".into());
        ros.push(s);
    };
    p(format!("sim_robot:duration:={}", run.duration_s));
    p(format!("sim_robot:mode:={mode}"));
    p(format!("balance_controller:mode:={mode}"));
    p(format!("balance_controller:inputs:={}", run.inputs));
    if run.realtime {
        p("loop_qos:=sensor_data".into());
        p(format!(
            "sim_robot:realtime_overrun:={}",
            run.overrun.name()
        ));
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let place = |name: &str| -> Vec<String> {
        if !run.pin || cores < 2 {
            return vec![];
        }
        let cpu = match name {
            "cop_estimator" | "state_estimator" if run.inputs == "sensors" => run.monitor_cpu,
            _ => 0,
        };
        vec!["--cpus".into(), cpu.to_string()]
    };
    // The idle wake-up limit for the loop's CPU only (the processes placed there; each
    // limits its own CPUs): polling both vCPUs gets them preempted by the host more.
    let latency = |name: &str| -> Vec<String> {
        let placed = place(name);
        match run.cpu_latency_us {
            Some(us) if placed.is_empty() || placed[1] == "0" => {
                vec!["--cpu-latency-us".into(), us.to_string()]
            }
            _ => vec![],
        }
    };
    let spawn = |name: &str| -> anyhow::Result<Child> {
        let stats = dir.join(format!("{name}.json"));
        let log = std::fs::File::create(dir.join(format!("{name}.log")))?;
        let mut c = Command::new(bin.join(name));
        c.args(place(name))
            .args(prio(name))
            .args(latency(name))
            .arg("--stats")
            .arg(&stats)
            .args(&ros)
            .env("ROS_DOMAIN_ID", domain.to_string())
            .env(
                "RUSTDDS_DIRECT_SEND",
                if run.event_loop_send { "0" } else { "1" },
            )
            .stdout(Stdio::null())
            .stderr(log);
        if let Some(ks) = &run.keystore {
            c.args(["--enclave", &format!("/{name}")])
                .env("ROS_SECURITY_ENABLE", "true")
                .env("ROS_SECURITY_STRATEGY", "Enforce")
                .env("ROS_SECURITY_KEYSTORE", ks);
        }
        c.spawn()
            .with_context(|| format!("starting {}", bin.join(name).display()))
    };
    let mut children: Vec<(String, Child)> = Vec::new();
    for n in NODES {
        children.push((n.to_string(), spawn(n)?));
    }
    let mut sim = spawn("sim_robot")?;
    let sim_log = dir.join("sim_robot.log");
    let handshake = wait_for(&sim_log, "handshake took", Duration::from_secs(60));
    let pids: Vec<(String, u32)> = children
        .iter()
        .map(|(n, c)| (n.clone(), c.id()))
        .chain(std::iter::once(("sim_robot".to_string(), sim.id())))
        .collect();
    let noisy = match (&run.noise, handshake) {
        (Some(noise), true) => Some(
            Command::new(bin.join("noisy_peer"))
                .args(["--domain", &domain.to_string(), "--seconds"])
                .arg(format!("{}", run.duration_s + 5.0))
                .arg(noise)
                .env("ROS_DOMAIN_ID", domain.to_string())
                .stdout(Stdio::piped())
                .stderr(std::fs::File::create(dir.join("noisy_peer.log"))?)
                .spawn()
                .with_context(|| format!("starting {}", bin.join("noisy_peer").display()))?,
        ),
        _ => None,
    };
    let started = Instant::now();
    let steal_first = procstat::steal_s();
    let first: Vec<Option<ProcSample>> = pids.iter().map(|(_, p)| procstat::sample(*p)).collect();
    // Memory after warm-up, then CPU and memory just before the end (lockstep runs end
    // on their own schedule; sample them at half the expected duration instead).
    let mut warm: Option<Vec<Option<ProcSample>>> = None;
    let end_at = if run.realtime {
        (run.duration_s - 0.5).max(0.1)
    } else {
        0.0
    };
    let mut last: Vec<Option<ProcSample>> = first.clone();
    let mut last_at = started;
    let mut steal_last = steal_first;
    loop {
        if let Some(status) = sim.try_wait()? {
            let _ = status;
            break;
        }
        let el = started.elapsed().as_secs_f64();
        if warm.is_none() && run.warmup_s > 0.0 && el >= run.warmup_s {
            warm = Some(pids.iter().map(|(_, p)| procstat::sample(*p)).collect());
        }
        if (!run.realtime || el <= end_at) && handshake {
            let s: Vec<Option<ProcSample>> =
                pids.iter().map(|(_, p)| procstat::sample(*p)).collect();
            if s.iter().all(Option::is_some) {
                last = s;
                last_at = Instant::now();
                steal_last = procstat::steal_s();
            }
        }
        std::thread::sleep(Duration::from_millis(if run.realtime { 100 } else { 20 }));
    }
    let wall = last_at.duration_since(started).as_secs_f64().max(1e-3);
    // The peer's count (participants joined, samples sent, readers made), on SIGINT.
    let noise_count = noisy.and_then(|c| {
        let _ = Command::new("kill")
            .args(["-INT", &c.id().to_string()])
            .status();
        let out = c.wait_with_output().ok()?;
        String::from_utf8_lossy(&out.stdout)
            .trim()
            .parse::<u64>()
            .ok()
    });
    for (_, c) in &mut children {
        // SIGINT: the nodes write their statistics on a clean stop.
        let _ = Command::new("kill")
            .args(["-INT", &c.id().to_string()])
            .status();
    }
    for (_, c) in &mut children {
        let t = Instant::now();
        while c.try_wait()?.is_none() && t.elapsed() < Duration::from_secs(10) {
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = c.kill();
        let _ = c.wait();
    }
    let mut procs = serde_json::Map::new();
    let mut total_cpu = 0.0;
    for (i, (name, _)) in pids.iter().enumerate() {
        let stats: Value = std::fs::read_to_string(dir.join(format!("{name}.json")))
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .unwrap_or(Value::Null);
        let mut entry = match (&first[i], &last[i]) {
            (Some(a), Some(b)) => {
                total_cpu += 100.0 * (b.cpu_s - a.cpu_s) / wall;
                cpu_json(a, b, wall)
            }
            _ => json!({}),
        };
        if let Some(Some(w)) = warm.as_ref().map(|w| w[i]) {
            entry["rss_kb_after_warmup"] = json!(w.rss_kb);
        }
        entry["stats"] = stats;
        procs.insert(name.clone(), entry);
    }
    Ok(json!({
        "name": run.name, "mode": mode, "inputs": run.inputs, "duration_s": run.duration_s,
        "rt_priority": run.rt_priority, "pinned": run.pin, "handshake": handshake,
        "cpu_latency_us": run.cpu_latency_us, "overrun": run.overrun.name(),
        "secured": run.keystore.is_some(), "event_loop_send": run.event_loop_send,
        "noise": run.noise, "noise_count": noise_count,
        "steal_ms": steal_first.zip(steal_last).map(|(a, b)| 1e3 * (b - a)),
        "measured_wall_s": wall, "graph_cpu_percent_of_one_core": total_cpu,
        "processes": Value::Object(procs),
        "dir": dir.display().to_string(),
    }))
}

/// The directory of the release binaries next to this one.
pub fn bin_dir() -> PathBuf {
    std::env::current_exe()
        .ok()
        .and_then(|p| p.parent().map(Path::to_path_buf))
        .unwrap_or_else(|| PathBuf::from("target/release"))
}
