//! `bench`: the real-time loop benchmark (issue #7). One run measures the realtime graph
//! (per-hop and loop latency, deadline misses, CPU and peak RSS per process), lockstep
//! throughput, the in-process floor, the simulator alone, a raw DDS ping-pong, `ddsperf`
//! when installed, and memory over a long realtime run; it writes `report.md` and
//! `report.json` naming the machine, each figure against its target.

mod estimate;
mod floor;
mod graph;
mod pingpong;
mod procstat;
mod report;
mod timer_floor;
mod udp;

use clap::{Parser, Subcommand};
use node_runtime::tick::Overrun;
use serde_json::{json, Value};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(name = "bench", version, about = "Real-time loop benchmark")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Runs every measurement and writes the report.
    Run {
        /// Output directory (report.md, report.json, per-run logs and statistics).
        #[arg(short = 'o', long, default_value = "out/bench")]
        output: PathBuf,
        /// The experiment configuration.
        #[arg(long, default_value = "config/ito2017_table1.yaml")]
        config: PathBuf,
        /// Seconds of each realtime run.
        #[arg(long, default_value_t = 60.0)]
        realtime_seconds: f64,
        /// Simulated seconds of each lockstep run.
        #[arg(long, default_value_t = 15.0)]
        lockstep_seconds: f64,
        /// Minutes of the memory run (0: skip).
        #[arg(long, default_value_t = 10.0)]
        memory_minutes: f64,
        /// Ping-pong samples per QoS.
        #[arg(long, default_value_t = 5000)]
        pings: u64,
        /// SCHED_FIFO priority for the nodes (0: normal scheduler; refused without rights).
        #[arg(long, default_value_t = 80)]
        rt_priority: u8,
        /// A short run of everything (seconds instead of minutes), for tests.
        #[arg(long)]
        quick: bool,
        /// ROS domain id for the runs.
        #[arg(long, default_value_t = 230)]
        domain: u16,
    },
    /// Only the DDS ping-pong (prints its JSON).
    Pingpong {
        #[arg(long, default_value_t = 230)]
        domain: u16,
        #[arg(long, default_value = "reliable")]
        qos: String,
        #[arg(long, default_value_t = 5000)]
        samples: u64,
    },
    /// Only the timer floor: the simulator's tick alone on CPU 0 (prints its JSON).
    Floor {
        #[arg(long, default_value_t = 20.0)]
        seconds: f64,
        /// SCHED_FIFO priority (0: normal scheduler).
        #[arg(long, default_value_t = 85)]
        rt_priority: u8,
        /// Hold this idle wake-up latency limit while it runs [µs].
        #[arg(long)]
        cpu_latency_us: Option<u32>,
        /// The late-tick policy: rephase (the simulator's default) or catch_up.
        #[arg(long, default_value = "rephase")]
        overrun: Overrun,
    },
    /// One graph run, as the report's (prints the loop's figures as JSON).
    Graph {
        #[arg(short = 'o', long, default_value = "out/bench/graph")]
        output: PathBuf,
        #[arg(long, default_value = "config/ito2017_table1.yaml")]
        config: PathBuf,
        #[arg(long, default_value_t = 60.0)]
        seconds: f64,
        /// The controller's inputs: sensors or estimators.
        #[arg(long, default_value = "sensors")]
        inputs: String,
        /// The simulator's late-tick policy: rephase or catch_up.
        #[arg(long, default_value = "rephase")]
        overrun: Overrun,
        /// SCHED_FIFO priority (0: normal scheduler).
        #[arg(long, default_value_t = 80)]
        rt_priority: u8,
        /// Idle wake-up latency limit for the processes on CPU 0 [µs] (none: no limit).
        #[arg(long)]
        cpu_latency_us: Option<u32>,
        /// Leave the processes where the scheduler puts them.
        #[arg(long)]
        unpinned: bool,
        /// Lockstep instead of realtime (`seconds` simulated; no SCHED_FIFO).
        #[arg(long)]
        lockstep: bool,
        /// The estimators' CPU when the controller reads the sensors (default: 0 in
        /// realtime, 1 in lockstep, as experiment.sh).
        #[arg(long)]
        monitor_cpu: Option<usize>,
        /// Run every process secured with this SROS2 keystore (launch_scripts/keystore.sh
        /// create), each in its enclave /<node>, Enforce.
        #[arg(long)]
        keystore: Option<PathBuf>,
        /// A noisy peer beside the graph, its own process (`noisy_peer`): churn (a
        /// participant joining every 100 ms), flood (100 kHz of joint_commands from a
        /// stranger), stalled (a best-effort reader of every loop topic that never reads)
        /// or stalled_reliable.
        #[arg(long)]
        noise: Option<String>,
        /// Every sample through rustdds's event loop (RUSTDDS_DIRECT_SEND=0 in every
        /// process): samples as before vendor patches 0011 (best effort) and 0017
        /// (reliable).
        #[arg(long)]
        event_loop_send: bool,
        #[arg(long, default_value_t = 230)]
        domain: u16,
    },
    /// Only the state estimate in one process, no DDS (prints its JSON).
    Estimate {
        #[arg(long, default_value = "config/hyon2007_push.yaml")]
        config: PathBuf,
        #[arg(long, default_value_t = 20000)]
        samples: u64,
    },
    /// Only the raw UDP round trip between two processes, the floor (prints its JSON).
    Udp {
        #[arg(long, default_value_t = 5000)]
        samples: u64,
    },
    /// The echo side of the UDP round trip (started by `udp` and `run`).
    UdpEcho {
        #[arg(long)]
        port: u16,
        #[arg(long)]
        seconds: f64,
    },
    /// The echo side of the ping-pong (started by `run`).
    Echo {
        #[arg(long)]
        domain: u16,
        #[arg(long)]
        qos: String,
        #[arg(long)]
        seconds: f64,
    },
}

/// A histogram's figures as a JSON value (µs), for the report.
pub(crate) fn histogram_json(h: &node_runtime::histogram::Histogram) -> Value {
    serde_json::from_str(&h.to_json()).unwrap_or(Value::Null)
}

fn machine() -> Value {
    let read = |p: &str| std::fs::read_to_string(p).unwrap_or_default();
    let cpu = read("/proc/cpuinfo")
        .lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split(':').nth(1))
        .map(|s| s.trim().to_string())
        .unwrap_or_default();
    let cmd = |c: &str, a: &[&str]| {
        std::process::Command::new(c)
            .args(a)
            .output()
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
            .unwrap_or_default()
    };
    json!({
        "hostname": read("/proc/sys/kernel/hostname").trim(),
        "cpu": cpu,
        "cores": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(0),
        "kernel": read("/proc/sys/kernel/osrelease").trim(),
        "memory_kb": read("/proc/meminfo").lines().next().and_then(|l| l.split_whitespace().nth(1)).and_then(|v| v.parse::<u64>().ok()),
        "date": cmd("date", &["-u", "+%Y-%m-%dT%H:%M:%SZ"]),
        "rustc": cmd("rustc", &["--version"]),
    })
}

/// Cyclone DDS's own round trip, the transport the loop's is compared with (issue #22):
/// `ddsperf ping 1000Hz size SIZE` against `ddsperf pong` for `seconds`, parsed from its
/// once-a-second reports (the first one, the warm-up, left out).
fn ddsperf(seconds: u32, size: u32) -> Value {
    let which = std::process::Command::new("sh")
        .args(["-c", "command -v ddsperf"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !which {
        return json!({"installed": false});
    }
    let mut pong = match std::process::Command::new("ddsperf")
        .args(["-D", &(seconds + 5).to_string(), "pong"])
        .stdout(std::process::Stdio::null())
        .spawn()
    {
        Ok(c) => c,
        Err(e) => return json!({"installed": true, "error": e.to_string()}),
    };
    let ping = std::process::Command::new("ddsperf")
        .args([
            "-D",
            &seconds.to_string(),
            "ping",
            "1000Hz",
            "size",
            &size.to_string(),
        ])
        .stdout(std::process::Stdio::piped())
        .spawn();
    let ping = match ping {
        Ok(p) => p,
        Err(e) => {
            let _ = pong.kill();
            let _ = pong.wait();
            return json!({"installed": true, "error": e.to_string()});
        }
    };
    // Both processes' threads over the middle of the run (from 2 s to 1 s before the end),
    // per round trip at its 1 kHz, beside ours (pingpong.rs).
    let window = f64::from(seconds.saturating_sub(3).max(1));
    std::thread::sleep(std::time::Duration::from_secs(2));
    let pair = procstat::Pair::start([ping.id(), pong.id()]);
    std::thread::sleep(std::time::Duration::from_secs_f64(window));
    let threads = pair.per_round_trip((window * 1000.0) as u64, ["ping", "pong"]);
    let out = ping.wait_with_output();
    let _ = pong.kill();
    let _ = pong.wait();
    match out {
        Ok(o) => {
            let text = String::from_utf8_lossy(&o.stdout);
            let mut v = ddsperf_summary(&text);
            v["installed"] = json!(true);
            v["size"] = json!(size);
            v["threads_per_round_trip"] = threads;
            v
        }
        Err(e) => json!({"installed": true, "error": e.to_string()}),
    }
}

/// The round-trip figures of `ddsperf ping`'s output: each second's report line (`… size
/// 64 mean 48.9us min 27.9us 50% 46.2us 90% 59.3us 99% 105.9us max 541.3us cnt 1000`),
/// the first left out; the median over seconds of each second's p50 and p99, the worst
/// p99, the count, and the pinging process's voluntary context switches a second (its
/// `vcsw:` lines).
fn ddsperf_summary(text: &str) -> Value {
    let field = |words: &[&str], key: &str| -> Option<f64> {
        let i = words.iter().position(|w| *w == key)?;
        words
            .get(i + 1)?
            .trim_end_matches("us")
            .trim_end_matches(',')
            .parse()
            .ok()
    };
    let mut p50 = Vec::new();
    let mut p99 = Vec::new();
    let mut count = Vec::new();
    let mut vcsw = Vec::new();
    for line in text.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        if let (Some(a), Some(b), Some(n)) = (
            field(&words, "50%"),
            field(&words, "99%"),
            field(&words, "cnt"),
        ) {
            p50.push(a);
            p99.push(b);
            count.push(n);
        } else if let Some(c) = words
            .iter()
            .find_map(|w| w.strip_prefix("vcsw:"))
            .and_then(|c| c.parse::<f64>().ok())
        {
            vcsw.push(c);
        }
    }
    // The first second is the warm-up.
    for v in [&mut p50, &mut p99, &mut count, &mut vcsw] {
        if !v.is_empty() {
            v.remove(0);
        }
    }
    let median = |v: &[f64]| -> Option<f64> {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied()
    };
    json!({
        "seconds": p50.len(),
        "p50_us": median(&p50), "p99_us": median(&p99),
        "p99_us_worst": p99.iter().copied().reduce(f64::max),
        "count": count.iter().sum::<f64>(),
        "voluntary_context_switches_per_s": median(&vcsw),
        "output_tail": text.lines().rev().take(4).collect::<Vec<_>>(),
    })
}

#[allow(clippy::too_many_arguments)]
fn run_all(
    out: PathBuf,
    config: PathBuf,
    rt_s: f64,
    ls_s: f64,
    mem_min: f64,
    pings: u64,
    prio: u8,
    domain: u16,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(&out)?;
    let bin = graph::bin_dir();
    let config = std::fs::canonicalize(&config)?;
    let step = |what: &str| eprintln!("bench: {what} ...");
    // One graph run, in its own directory named after it.
    let run = |run: graph::GraphRun| -> anyhow::Result<serde_json::Value> {
        let what = if run.realtime {
            format!("{} s", run.duration_s)
        } else {
            format!("{} simulated s", run.duration_s)
        };
        step(&format!("{}, {what}", run.name));
        graph::run(&bin, &config, domain, &out.join(&run.name), &run)
    };
    let named = |mode: &str, inputs: &str, pin: bool| {
        format!(
            "{mode}_{inputs}{}",
            if pin { "_pinned" } else { "_unpinned" }
        )
    };
    // (inputs, pinned, SCHED_FIFO, idle wake-up limit, overrun, every sample through the
    // event loop): the design as shipped, then what it is measured against.
    let mut runs = Vec::new();
    for (inputs, pin, monitor_cpu, p, limit, overrun, event_loop_send) in [
        ("sensors", true, 0, prio, Some(0), Overrun::Rephase, false),
        ("sensors", true, 0, prio, Some(0), Overrun::CatchUp, false),
        ("sensors", true, 0, prio, None, Overrun::Rephase, false),
        ("sensors", true, 1, prio, Some(0), Overrun::Rephase, false),
        ("sensors", true, 0, prio, Some(0), Overrun::Rephase, true),
        (
            "estimators",
            true,
            0,
            prio,
            Some(0),
            Overrun::Rephase,
            false,
        ),
        ("sensors", false, 0, 0, None, Overrun::Rephase, false),
    ] {
        let mut name = named("realtime", inputs, pin);
        if limit.is_none() && pin {
            name.push_str("_halting");
        }
        if overrun == Overrun::CatchUp {
            name.push_str("_catch_up");
        }
        if monitor_cpu != 0 && pin {
            name.push_str("_estimators_on_cpu1");
        }
        if event_loop_send {
            name.push_str("_event_loop_send");
        }
        runs.push(run(graph::GraphRun {
            name,
            realtime: true,
            inputs: inputs.to_string(),
            duration_s: rt_s,
            rt_priority: p,
            cpu_latency_us: limit,
            pin,
            monitor_cpu,
            warmup_s: 0.0,
            overrun,
            keystore: None,
            noise: None,
            event_loop_send,
        })?);
    }
    // The cost of DDS Security: the estimators' graph (every hop of the loop a DDS hop)
    // unsecured and secured, back to back (docs/security.md).
    let keystore = out.join("keystore");
    if !keystore.join("enclaves").is_dir() {
        step("an SROS2 keystore (launch_scripts/keystore.sh create)");
        // The repository this binary was built from.
        let script = PathBuf::from(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../launch_scripts/keystore.sh"
        ));
        let status = std::process::Command::new(&script)
            .arg("create")
            .arg(&keystore)
            .stdout(std::process::Stdio::null())
            .status()?;
        anyhow::ensure!(status.success(), "{} create failed", script.display());
    }
    let mut security = Vec::new();
    for secured in [false, true] {
        security.push(run(graph::GraphRun {
            name: format!(
                "realtime_estimators_unpinned_{}",
                if secured { "secured" } else { "unsecured" }
            ),
            realtime: true,
            inputs: "estimators".into(),
            duration_s: rt_s / 2.0,
            rt_priority: 0,
            cpu_latency_us: None,
            pin: false,
            monitor_cpu: 0,
            warmup_s: 0.0,
            overrun: Overrun::Rephase,
            keystore: secured.then(|| keystore.clone()),
            noise: None,
            event_loop_send: false,
        })?);
    }
    // A slow or stalled peer (issue #20, item 5): the shipped configuration alone, then
    // beside each noisy peer, one after the other; then secured, alone and beside the
    // flood, whose stranger has no credentials (docs/robustness.md).
    let mut noisy = Vec::new();
    for (noise, secured) in [
        (None, false),
        (Some("churn"), false),
        (Some("flood"), false),
        (Some("stalled"), false),
        (None, true),
        (Some("flood"), true),
    ] {
        noisy.push(run(graph::GraphRun {
            name: format!(
                "realtime_sensors_pinned{}_beside_{}",
                if secured { "_secured" } else { "" },
                noise.unwrap_or("nothing")
            ),
            realtime: true,
            inputs: "sensors".into(),
            duration_s: rt_s / 3.0,
            rt_priority: prio,
            cpu_latency_us: Some(0),
            pin: true,
            monitor_cpu: 0,
            warmup_s: 0.0,
            overrun: Overrun::Rephase,
            keystore: secured.then(|| keystore.clone()),
            noise: noise.map(str::to_string),
            event_loop_send: false,
        })?);
    }
    step(&format!("timer floor, 3 x {:.0} s", rt_s / 2.0));
    let cpu0 = (std::thread::available_parallelism().map_or(1, |n| n.get()) >= 2).then_some(0);
    let ticks = (rt_s * 500.0) as usize;
    let spin = std::time::Duration::from_micros(30);
    let sim_prio = prio.saturating_add(5).min(99);
    let timer = vec![
        timer_floor::run(ticks, cpu0, sim_prio, spin, Some(0), Overrun::Rephase),
        timer_floor::run(ticks, cpu0, sim_prio, spin, Some(0), Overrun::CatchUp),
        timer_floor::run(ticks, cpu0, sim_prio, spin, None, Overrun::Rephase),
    ];
    let mut lock = Vec::new();
    for (inputs, pin) in [
        ("sensors", true),
        ("estimators", true),
        ("estimators", false),
    ] {
        lock.push(run(graph::GraphRun {
            name: named("lockstep", inputs, pin),
            realtime: false,
            inputs: inputs.to_string(),
            duration_s: ls_s,
            rt_priority: 0,
            cpu_latency_us: None,
            pin,
            monitor_cpu: 1,
            warmup_s: 0.0,
            overrun: Overrun::Rephase,
            keystore: None,
            noise: None,
            event_loop_send: false,
        })?);
    }
    // The humanoid (issue #22): Hyon's full-body law on config/hyon2007_push.yaml, the
    // estimators as their own nodes and composed into the controller (inputs: sensors),
    // in lockstep and in the shipped realtime set-up.
    let humanoid_config = std::fs::canonicalize(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../config/hyon2007_push.yaml"
    ))?;
    let mut humanoid = Vec::new();
    for (realtime, inputs) in [
        (false, "estimators"),
        (false, "sensors"),
        (true, "estimators"),
        (true, "sensors"),
    ] {
        let run = graph::GraphRun {
            name: format!(
                "humanoid_{}",
                named(if realtime { "realtime" } else { "lockstep" }, inputs, true)
            ),
            realtime,
            inputs: inputs.to_string(),
            duration_s: if realtime {
                (rt_s / 3.0).max(2.0)
            } else {
                ls_s
            },
            rt_priority: if realtime { prio } else { 0 },
            cpu_latency_us: realtime.then_some(0),
            pin: true,
            monitor_cpu: usize::from(!realtime),
            warmup_s: 0.0,
            overrun: Overrun::Rephase,
            keystore: None,
            noise: None,
            event_loop_send: false,
        };
        step(&format!("{}, {} s", run.name, run.duration_s));
        humanoid.push(graph::run(
            &bin,
            &humanoid_config,
            domain,
            &out.join(&run.name),
            &run,
        )?);
    }
    step("the humanoid's state estimate alone, 20 000 calls");
    let humanoid_estimate = estimate::run(&humanoid_config, 20_000)?;
    step("in-process loop and simulator alone");
    let floor = floor::in_process((ls_s * 1000.0) as usize, 5);
    let sim = floor::simulator(2_000_000);
    step(&format!("DDS ping-pong, {pings} samples per QoS"));
    let pp = vec![
        pingpong::ping(domain, "reliable", pings)?,
        pingpong::ping(domain, "sensor_data", pings)?,
    ];
    step(&format!("raw UDP round trip, {pings} samples"));
    let raw_udp = udp::ping(pings)?;
    step("ddsperf (when installed)");
    // 64 bytes: about a reliable JointState of one joint, the ping-pong's sample.
    let dp = ddsperf(if rt_s < 10.0 { 4 } else { 20 }, 64);
    let memory = if mem_min > 0.0 {
        Some(run(graph::GraphRun {
            name: "memory".into(),
            realtime: true,
            inputs: "sensors".into(),
            duration_s: mem_min * 60.0,
            rt_priority: prio,
            cpu_latency_us: Some(0),
            pin: true,
            monitor_cpu: 0,
            warmup_s: (mem_min * 60.0 * 0.1).clamp(1.0, 60.0),
            overrun: Overrun::Rephase,
            keystore: None,
            noise: None,
            event_loop_send: false,
        })?)
    } else {
        None
    };
    let all = json!({
        "machine": machine(),
        "realtime": runs, "security": security, "noisy": noisy, "timer_floor": timer, "lockstep": lock, "humanoid": humanoid, "humanoid_estimate": humanoid_estimate, "in_process": floor, "simulator": sim,
        "pingpong": pp, "udp": raw_udp, "ddsperf": dp, "memory": memory,
    });
    let (md, summary) = report::markdown(&all);
    let mut all = all;
    all["targets"] = summary;
    std::fs::write(out.join("report.json"), serde_json::to_string_pretty(&all)?)?;
    std::fs::write(out.join("report.md"), &md)?;
    print!("{md}");
    eprintln!("bench: report in {}", out.join("report.md").display());
    Ok(())
}

/// `bench graph`: one run, its loop figures printed as JSON.
fn one_graph(
    out: PathBuf,
    config: PathBuf,
    domain: u16,
    run: graph::GraphRun,
) -> anyhow::Result<()> {
    let config = std::fs::canonicalize(&config)?;
    let v = graph::run(&graph::bin_dir(), &config, domain, &out, &run)?;
    println!("{}", serde_json::to_string(&report::loop_summary(&v))?);
    Ok(())
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let r = match cli.cmd {
        Cmd::Run {
            output,
            config,
            realtime_seconds,
            lockstep_seconds,
            memory_minutes,
            pings,
            rt_priority,
            quick,
            domain,
        } => {
            if quick {
                run_all(output, config, 3.0, 2.0, 0.1, 300, rt_priority, domain)
            } else {
                run_all(
                    output,
                    config,
                    realtime_seconds,
                    lockstep_seconds,
                    memory_minutes,
                    pings,
                    rt_priority,
                    domain,
                )
            }
        }
        Cmd::Floor {
            seconds,
            rt_priority,
            cpu_latency_us,
            overrun,
        } => {
            let cpu0 =
                (std::thread::available_parallelism().map_or(1, |n| n.get()) >= 2).then_some(0);
            let v = timer_floor::run(
                (seconds * 1000.0) as usize,
                cpu0,
                rt_priority,
                std::time::Duration::from_micros(30),
                cpu_latency_us,
                overrun,
            );
            println!("{v}");
            Ok(())
        }
        Cmd::Graph {
            output,
            config,
            seconds,
            inputs,
            overrun,
            rt_priority,
            cpu_latency_us,
            unpinned,
            lockstep,
            monitor_cpu,
            keystore,
            noise,
            event_loop_send,
            domain,
        } => one_graph(
            output,
            config,
            domain,
            graph::GraphRun {
                name: "graph".into(),
                realtime: !lockstep,
                inputs,
                duration_s: seconds,
                rt_priority: if lockstep { 0 } else { rt_priority },
                cpu_latency_us,
                pin: !unpinned,
                monitor_cpu: monitor_cpu.unwrap_or(usize::from(lockstep)),
                warmup_s: 0.0,
                overrun,
                keystore,
                noise,
                event_loop_send,
            },
        ),
        Cmd::Echo {
            domain,
            qos,
            seconds,
        } => pingpong::echo(domain, &qos, seconds),
        Cmd::Udp { samples } => udp::ping(samples).map(|v| println!("{v}")),
        Cmd::Estimate { config, samples } => {
            estimate::run(&config, samples).map(|v| println!("{v}"))
        }
        Cmd::UdpEcho { port, seconds } => udp::echo(port, seconds),
        Cmd::Pingpong {
            domain,
            qos,
            samples,
        } => pingpong::ping(domain, &qos, samples).map(|v| println!("{v}")),
    };
    match r {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("bench: {e:#}");
            std::process::ExitCode::from(1)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ddsperf_reports_are_parsed_leaving_the_first_second_out() {
        let text = "\
[11122] 1.000  vm:11121 size 64 mean 90.0us min 30.0us 50% 80.000us 90% 95.0us 99% 900.000us max 950.0us cnt 990
[11122] 1.000  rss:7.4MB vcsw:2500 ivcsw:453 ddsperf:2%+4% recvUC:1%+1%
[11122] 2.000  vm:11121 size 64 mean 48.8us min 27.9us 50% 46.216us 90% 59.3us 99% 105.883us max 541.3us cnt 1000
[11122] 2.000  rss:7.4MB vcsw:2013 ivcsw:453 ddsperf:2%+4% recvUC:1%+1%
[11122] 3.000  vm:11121 size 64 mean 49.9us min 29.1us 50% 48.345us 90% 60.1us 99% 86.687us max 402.5us cnt 998
[11122] 3.000  rss:7.4MB vcsw:2009 ivcsw:483 ddsperf:2%+3% recvUC:2%+2%
[11122] 4.000  vm:11121 size 64 mean 50.8us min 26.0us 50% 50.940us 90% 62.4us 99% 74.495us max 138.6us cnt 998
[11122] 4.000  rss:7.4MB vcsw:2011 ivcsw:483 ddsperf:2%+4% recvUC:3%+0%
";
        let v = ddsperf_summary(text);
        assert_eq!(v["seconds"], 3);
        assert_eq!(v["p50_us"].as_f64(), Some(48.345));
        assert_eq!(v["p99_us"].as_f64(), Some(86.687));
        assert_eq!(v["p99_us_worst"].as_f64(), Some(105.883));
        assert_eq!(v["count"].as_f64(), Some(2996.0));
        assert_eq!(v["voluntary_context_switches_per_s"].as_f64(), Some(2011.0));
        assert!(ddsperf_summary("no reports")["p50_us"].is_null());
    }
}
