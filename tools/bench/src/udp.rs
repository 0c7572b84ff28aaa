//! The floor under any DDS round trip on this machine: a 64-byte UDP datagram to another
//! process over loopback and back, both sides blocked in `recv` (one wake-up each way,
//! as Cyclone's receive thread; no middleware at all), at 1 kHz like the ping-pongs.

use node_runtime::histogram::Histogram;
use serde_json::{json, Value};
use std::net::UdpSocket;
use std::time::{Duration, Instant};

/// The echo side: returns every datagram to its sender until `seconds` pass.
pub fn echo(port: u16, seconds: f64) -> anyhow::Result<()> {
    let sock = UdpSocket::bind(("127.0.0.1", port))?;
    sock.set_read_timeout(Some(Duration::from_millis(100)))?;
    let start = Instant::now();
    let mut buf = [0u8; 256];
    while start.elapsed().as_secs_f64() < seconds {
        if let Ok((n, from)) = sock.recv_from(&mut buf) {
            sock.send_to(buf.get(..n).unwrap_or(&[]), from)?;
        }
    }
    Ok(())
}

/// The ping side: spawns the echo process, then `samples` datagrams 1 ms apart, each
/// round trip timed; the threads' wake-ups per round trip as for the DDS ping-pong.
pub fn ping(samples: u64) -> anyhow::Result<Value> {
    let sock = UdpSocket::bind(("127.0.0.1", 0))?;
    // The echo's port: a free one, found by binding and letting go.
    let port = UdpSocket::bind(("127.0.0.1", 0))?.local_addr()?.port();
    let budget = samples as f64 * 0.001 + 10.0;
    let mut child = std::process::Command::new(std::env::current_exe()?)
        .args(["udp-echo", "--port", &port.to_string(), "--seconds"])
        .arg(budget.to_string())
        .spawn()?;
    sock.connect(("127.0.0.1", port))?;
    sock.set_read_timeout(Some(Duration::from_millis(100)))?;
    let mut buf = [0u8; 256];
    let payload = [0x5au8; 64];
    // Until the echo answers.
    let t = Instant::now();
    let mut ready = false;
    while !ready && t.elapsed() < Duration::from_secs(10) {
        let _ = sock.send(&payload);
        ready = sock.recv(&mut buf).is_ok();
    }
    let mut rtt = Histogram::new();
    let mut lost = 0;
    let threads = crate::procstat::Pair::start([std::process::id(), child.id()]);
    let start = Instant::now();
    for k in 0..samples {
        let due = start + Duration::from_millis(k);
        std::thread::sleep(due.saturating_duration_since(Instant::now()));
        let sent = Instant::now();
        sock.send(&payload)?;
        match sock.recv(&mut buf) {
            Ok(_) => rtt.record(sent.elapsed().as_nanos() as u64),
            Err(_) => lost += 1,
        }
    }
    let threads = threads.per_round_trip(samples.saturating_sub(lost), ["ping", "echo"]);
    let _ = child.kill();
    let _ = child.wait();
    Ok(json!({
        "matched": ready, "samples": samples, "lost": lost,
        "round_trip_us": crate::histogram_json(&rtt),
        "threads_per_round_trip": threads,
    }))
}
