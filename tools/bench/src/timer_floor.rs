//! The timer floor: the simulator's own tick (`node_runtime::tick`) at 1 kHz with nothing
//! behind it — no DDS, no loop — on the simulator's CPU and priority. Its lateness bounds
//! what any loop driven by such a tick can reach on this machine, measured in the same run
//! as the graphs, with and without the idle wake-up latency limit.

use crate::procstat;
use node_runtime::histogram::Histogram;
use node_runtime::tick::{implied_misses, tight_timer_slack, Overrun, Schedule};
use serde_json::{json, Value};
use std::time::{Duration, Instant};

/// The loop latencies [µs] for which the implied misses are reported.
const LATENCIES_US: [u64; 4] = [0, 100, 200, 500];

/// Runs `ticks` ticks of 1 ms in a thread pinned to `cpu` at SCHED_FIFO `priority` (0:
/// normal scheduler), spinning `spin` before each, with the CPU latency limit held when
/// `cpu_latency_us` is given, and the simulator's `overrun` policy.
pub fn run(
    ticks: usize,
    cpu: Option<usize>,
    priority: u8,
    spin: Duration,
    cpu_latency_us: Option<u32>,
    overrun: Overrun,
) -> Value {
    let handle = std::thread::spawn(move || {
        let cpus: Vec<usize> = cpu.into_iter().collect();
        let pinned = node_runtime::realtime::pin(&cpus).is_ok() && cpu.is_some();
        let rt = node_runtime::realtime::apply(priority, false);
        let fifo = rt.is_some_and(|r| r.fifo.is_ok());
        let limit = node_runtime::cpu_latency::request(cpu_latency_us, &cpus);
        tight_timer_slack();
        let period = Duration::from_millis(1);
        let mut late = Vec::with_capacity(ticks);
        let mut woke = Vec::with_capacity(ticks);
        let steal0 = procstat::steal_s();
        let start = Instant::now() + period;
        let mut schedule = Schedule::new(start, period, spin, overrun);
        for k in 0..ticks {
            late.push(schedule.wait(k as u64).lateness);
            woke.push(start.elapsed());
        }
        let steal_ms = procstat::steal_s().zip(steal0).map(|(b, a)| 1e3 * (b - a));
        let rephase = (schedule.rephased(), schedule.lag());
        (late, woke, rephase, pinned, fifo, limit.is_some(), steal_ms)
    });
    let Ok((late, woke, (rephased, lag), pinned, fifo, limited, steal_ms)) = handle.join() else {
        return json!({"error": "the timer thread panicked"});
    };
    let mut h = Histogram::new();
    for d in &late {
        h.record(d.as_nanos() as u64);
    }
    let n = late.len().max(1) as f64;
    let over_1ms = late
        .iter()
        .filter(|d| **d > Duration::from_millis(1))
        .count();
    let misses: Vec<Value> = LATENCIES_US
        .iter()
        .map(|&us| {
            let m = implied_misses(&woke, Duration::from_micros(us));
            json!({"loop_latency_us": us, "misses": m, "percent": 100.0 * m as f64 / n})
        })
        .collect();
    json!({
        "ticks": late.len(), "pinned": pinned, "sched_fifo": fifo,
        "cpu_latency_us": cpu_latency_us, "cpu_latency_held": limited,
        "spin_us": spin.as_micros() as u64,
        "overrun": overrun.name(),
        "rephased_ticks": rephased, "lag_ms": lag.as_secs_f64() * 1e3,
        "lateness": crate::histogram_json(&h),
        "late_over_1ms_percent": 100.0 * over_1ms as f64 / n,
        "implied_misses": misses,
        "steal_ms": steal_ms,
    })
}
