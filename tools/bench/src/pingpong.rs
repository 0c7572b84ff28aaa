//! The transport baseline: a raw DDS ping-pong between two processes through the same
//! layer the nodes use (dds_link over ros2-client/rustdds), a JointState each way at
//! 1 kHz, round trip measured in the pinging process.
//!
//! Where a round trip's time goes (issue #22, item 1): every sample carries its source
//! timestamp (taken in `write`, on the writer's thread) and its receive timestamp (taken
//! by the receiving participant's event-loop thread when the datagram is parsed), and the
//! node notes when it took it. So each hop splits into *write → received* (the writer's
//! hand-off to its event-loop thread, that thread's wake-up and send, the kernel, and the
//! receiving event loop's wake-up and parse) and *received → taken* (the cache, the
//! notification, and the reading thread's wake-up and decode). The echo sends its hop's
//! figures back in the pong (as nanoseconds in `position`, `velocity`, `effort`), and the
//! kernel's scheduler statistics of every thread of both processes give the CPU time and
//! the wake-ups per round trip.

use balance_msgs::{Header, JointState, Time};
use dds_link::{qos, Input, Poller, RosNode};
use node_runtime::histogram::Histogram;
use node_runtime::param_set::ParamSet;
use node_runtime::{CommonArgs, NodeConfig, NodeIdentity};
use serde_json::{json, Value};
use std::time::{Duration, Instant};

fn node(name: &str, domain: u16) -> anyhow::Result<RosNode> {
    let cfg: NodeConfig<()> = NodeConfig {
        identity: NodeIdentity::resolve(name, &[])?,
        params: (),
        param_set: ParamSet::new(vec![]),
        remaps: vec![],
        ros: Default::default(),
        domain_id: domain,
        use_sim_time: false,
        log_level: "warn".into(),
        dds_log_level: None,
        common: CommonArgs::default(),
    };
    Ok(RosNode::new(&cfg)?)
}

/// The loop QoS named `name` (`reliable` or `sensor_data`; anything else: reliable).
fn profile(name: &str) -> dds_link::Qos {
    qos::loop_qos(node_runtime::LoopQos::parse(name).unwrap_or(node_runtime::LoopQos::Reliable))
}

fn msg(k: u64) -> JointState {
    JointState {
        header: Header {
            stamp: Time::from_nanos(k),
            frame_id: String::new(),
        },
        name: vec!["ankle_pitch".into()],
        position: vec![0.0],
        velocity: vec![0.0],
        effort: vec![0.0],
    }
}

/// The echo side: answers every `bench/ping` on `bench/pong` until `seconds` pass.
pub fn echo(domain: u16, qos_name: &str, seconds: f64) -> anyhow::Result<()> {
    let mut n = node("bench_echo", domain)?;
    let mut ping = Input::new(
        n.subscription::<JointState>("bench/ping", profile(qos_name))?,
        "bench/ping",
    );
    let pong = n.publisher::<JointState>("bench/pong", profile(qos_name))?;
    let mut poller = Poller::new()?;
    poller.register(&mut ping.sub, 0)?;
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < seconds {
        poller.wait(Duration::from_millis(5))?;
        while let Some(t) = ping.take() {
            // This hop's figures back to the pinging side [ns].
            let mut msg = t.msg;
            let span = |a: Option<i64>, b: Option<i64>| match (a, b) {
                (Some(a), Some(b)) => (b - a) as f64,
                _ => f64::NAN,
            };
            msg.position = vec![span(t.sent_ns, t.received_ns)];
            msg.velocity = vec![span(t.received_ns, Some(t.taken_ns))];
            msg.effort = vec![span(Some(t.taken_ns), Some(dds_link::wall_ns()))];
            dds_link::publish(&pong, msg, "bench/pong")?;
        }
    }
    Ok(())
}

/// The ping side: spawns the echo process, waits until it answers, then sends `samples`
/// pings 1 ms apart and times each round trip.
pub fn ping(domain: u16, qos_name: &str, samples: u64) -> anyhow::Result<Value> {
    let exe = std::env::current_exe()?;
    let budget = samples as f64 * 0.001 + 40.0;
    let mut child = std::process::Command::new(exe)
        .args([
            "echo",
            "--domain",
            &domain.to_string(),
            "--qos",
            qos_name,
            "--seconds",
            &budget.to_string(),
        ])
        .spawn()?;
    let mut n = node("bench_ping", domain)?;
    let mut pong = Input::new(
        n.subscription::<JointState>("bench/pong", profile(qos_name))?,
        "bench/pong",
    );
    let ping = n.publisher::<JointState>("bench/ping", profile(qos_name))?;
    let mut poller = Poller::new()?;
    poller.register(&mut pong.sub, 0)?;
    // Until the echo is matched both ways (discovery), ping every 50 ms, stamped 0: the
    // timed pings follow it in time (Input refuses stamps going backwards).
    let t = Instant::now();
    let mut ready = false;
    while t.elapsed() < Duration::from_secs(30) && !ready {
        dds_link::publish(&ping, msg(0), "bench/ping")?;
        poller.wait(Duration::from_millis(50))?;
        while pong.take().is_some() {
            ready = true;
        }
    }
    let mut rtt = Histogram::new();
    // The stages of a round trip (module doc).
    let mut stages: Vec<(&str, Histogram)> = [
        "ping: write → received by the echo's event loop",
        "ping: received → taken by the echo",
        "echo: taken → pong written",
        "pong: write → received by the pinger's event loop",
        "pong: received → taken by the pinger",
    ]
    .into_iter()
    .map(|name| (name, Histogram::new()))
    .collect();
    let mut lost = 0u64;
    let mut threads = Value::Null;
    if ready {
        let pair = crate::procstat::Pair::start([std::process::id(), child.id()]);
        let start = Instant::now();
        for k in 0..samples {
            let due = start + Duration::from_millis(k);
            // Sleep, not spin, until the ping is due, as ddsperf and the UDP floor do: a
            // spinning pinger kept a CPU busy that its own event-loop thread then waited
            // for (80 µs a round trip on 2 CPUs, reliable).
            std::thread::sleep(due.saturating_duration_since(Instant::now()));
            let sent = Instant::now();
            dds_link::publish(&ping, msg(k + 1), "bench/ping")?;
            let mut got = false;
            while !got && sent.elapsed() < Duration::from_millis(100) {
                poller.wait(Duration::from_millis(1))?;
                while let Some(t) = pong.take() {
                    if t.msg.header.stamp.nanos() == k + 1 {
                        rtt.record(sent.elapsed().as_nanos() as u64);
                        got = true;
                        let back = |v: &[f64]| v.first().copied().unwrap_or(f64::NAN);
                        let spans = [
                            back(&t.msg.position),
                            back(&t.msg.velocity),
                            back(&t.msg.effort),
                            t.sent_ns
                                .zip(t.received_ns)
                                .map_or(f64::NAN, |(a, b)| (b - a) as f64),
                            t.received_ns.map_or(f64::NAN, |r| (t.taken_ns - r) as f64),
                        ];
                        for ((_, h), ns) in stages.iter_mut().zip(spans) {
                            // One clock on one host: a negative span is a clock step.
                            if ns.is_finite() && ns >= 0.0 {
                                h.record(ns as u64);
                            }
                        }
                    }
                }
            }
            if !got {
                lost += 1;
            }
        }
        threads = pair.per_round_trip(samples.saturating_sub(lost), ["ping", "echo"]);
    }
    let _ = child.kill();
    let _ = child.wait();
    let hist = crate::histogram_json;
    Ok(json!({
        "qos": qos_name, "matched": ready, "samples": samples, "lost": lost,
        "round_trip_us": hist(&rtt),
        "stages": stages.iter().map(|(name, h)| json!({"stage": name, "us": hist(h)})).collect::<Vec<_>>(),
        "threads_per_round_trip": threads,
    }))
}
