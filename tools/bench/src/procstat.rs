//! CPU time and memory of a running process from /proc (Linux).

/// One reading of a process.
#[derive(Debug, Clone, Copy, Default)]
pub struct ProcSample {
    /// User + system CPU time [s].
    pub cpu_s: f64,
    /// Resident set size now and its peak [kB].
    pub rss_kb: u64,
    pub hwm_kb: u64,
}

/// Reads /proc/<pid>/stat and /proc/<pid>/status; None once the process is gone.
pub fn sample(pid: u32) -> Option<ProcSample> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // Fields after the command name (which is in parentheses and may contain spaces).
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    let hz = clock_ticks();
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let kb = |key: &str| status_field(&status, key);
    Some(ProcSample {
        cpu_s: ticks / hz,
        rss_kb: kb("VmRSS:"),
        hwm_kb: kb("VmHWM:"),
    })
}

/// The number after `key` in a `/proc/.../status` text (0 when it is not there).
fn status_field(status: &str, key: &str) -> u64 {
    status
        .lines()
        .find(|l| l.starts_with(key))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}

fn clock_ticks() -> f64 {
    // SAFETY: sysconf with a constant name has no preconditions.
    match unsafe { libc::sysconf(libc::_SC_CLK_TCK) } {
        v if v > 0 => v as f64,
        _ => 100.0,
    }
}

/// Steal time of all CPUs so far [s] (`/proc/stat`: time the hypervisor ran something else
/// while a vCPU of this guest wanted to run); None where the kernel does not report it.
pub fn steal_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    let cpu = stat.lines().find(|l| l.starts_with("cpu "))?;
    let steal: f64 = cpu.split_whitespace().nth(8)?.parse().ok()?;
    Some(steal / clock_ticks())
}

/// One thread's scheduling so far, from the kernel's own accounting.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ThreadSample {
    pub tid: u32,
    /// The thread's name (`comm`, at most 15 bytes).
    pub name: String,
    /// Time on a CPU [ns] (`schedstat`, first field).
    pub run_ns: u64,
    /// Time runnable but waiting for a CPU [ns] (`schedstat`, second field).
    pub wait_ns: u64,
    /// Times it was put on a CPU (`schedstat`, third field).
    pub slices: u64,
    /// Times it gave up the CPU to wait (`voluntary_ctxt_switches`: each is a sleep, and
    /// the wake-up that ends it).
    pub voluntary: u64,
    /// Times it was preempted (`nonvoluntary_ctxt_switches`).
    pub involuntary: u64,
}

/// Every thread of `pid` now (`/proc/<pid>/task/*/{comm,schedstat,status}`); empty once
/// the process is gone.
pub fn threads(pid: u32) -> Vec<ThreadSample> {
    let Ok(dir) = std::fs::read_dir(format!("/proc/{pid}/task")) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for task in dir.flatten() {
        let Some(tid) = task.file_name().to_str().and_then(|s| s.parse().ok()) else {
            continue;
        };
        let read = |f: &str| std::fs::read_to_string(task.path().join(f)).unwrap_or_default();
        let name = read("comm").trim().to_string();
        // A thread that ended while it was listed.
        if name.is_empty() {
            continue;
        }
        let sched: Vec<u64> = read("schedstat")
            .split_whitespace()
            .filter_map(|v| v.parse().ok())
            .collect();
        let status = read("status");
        let field = |key: &str| status_field(&status, key);
        out.push(ThreadSample {
            tid,
            name,
            run_ns: sched.first().copied().unwrap_or(0),
            wait_ns: sched.get(1).copied().unwrap_or(0),
            slices: sched.get(2).copied().unwrap_or(0),
            voluntary: field("voluntary_ctxt_switches:"),
            involuntary: field("nonvoluntary_ctxt_switches:"),
        });
    }
    out.sort_by_key(|t| t.tid);
    out
}

/// What each thread of a process did between two [`threads`] readings, per `per` events
/// (round trips): µs on a CPU, µs waiting for one, wake-ups (voluntary switches), and
/// preemptions; threads that did nothing in between are left out.
pub fn threads_per(before: &[ThreadSample], after: &[ThreadSample], per: u64) -> serde_json::Value {
    let per = per.max(1) as f64;
    let rows: Vec<serde_json::Value> = after
        .iter()
        .filter_map(|a| {
            let b = before.iter().find(|b| b.tid == a.tid);
            let d = |f: fn(&ThreadSample) -> u64| f(a).saturating_sub(b.map_or(0, f)) as f64;
            let run = d(|t| t.run_ns);
            (run > 0.0).then(|| {
                serde_json::json!({
                    "thread": a.name,
                    "cpu_us": run / per / 1e3,
                    "runqueue_wait_us": d(|t| t.wait_ns) / per / 1e3,
                    "wakeups": d(|t| t.voluntary) / per,
                    "preemptions": d(|t| t.involuntary) / per,
                })
            })
        })
        .collect();
    serde_json::Value::Array(rows)
}

/// Both ends of a round-trip measurement: each process's threads read at the start of
/// the window, then [`Pair::per_round_trip`] at its end.
pub struct Pair {
    pids: [u32; 2],
    before: [Vec<ThreadSample>; 2],
}

impl Pair {
    pub fn start(pids: [u32; 2]) -> Self {
        Self {
            pids,
            before: pids.map(threads),
        }
    }

    /// What each process's threads did since [`Pair::start`], per round trip
    /// ([`threads_per`]), under `names`.
    pub fn per_round_trip(&self, round_trips: u64, names: [&str; 2]) -> serde_json::Value {
        let mut v = serde_json::Map::new();
        for ((name, pid), before) in names.iter().zip(self.pids).zip(&self.before) {
            v.insert(
                (*name).to_string(),
                threads_per(before, &threads(pid), round_trips),
            );
        }
        serde_json::Value::Object(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn this_process_s_threads_are_read_and_their_differences_taken() {
        let before = threads(std::process::id());
        assert!(!before.is_empty());
        assert!(before.iter().any(|t| t.run_ns > 0), "{before:?}");
        // Burn a little CPU and sleep a few times on this thread.
        let mut x = 0u64;
        for i in 0..2_000_000u64 {
            x = x.wrapping_mul(31).wrapping_add(i);
        }
        for _ in 0..5 {
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        std::hint::black_box(x);
        let after = threads(std::process::id());
        // SAFETY: gettid has no preconditions.
        let me = unsafe { libc::gettid() } as u32;
        let name = &after.iter().find(|t| t.tid == me).unwrap().name;
        let rows = threads_per(&before, &after, 5);
        let me = rows
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["thread"] == name.as_str())
            .unwrap();
        assert!(me["cpu_us"].as_f64().unwrap() > 0.0, "{rows}");
        assert!(me["wakeups"].as_f64().unwrap() >= 1.0, "{rows}");
    }
}
