//! A limit on how long an idle CPU may take to wake up, through the kernel's PM QoS
//! (Documentation/admin-guide/pm/cpuidle.rst): for the CPUs a node is pinned to, their
//! per-CPU resume latency (`/sys/devices/system/cpu/cpuN/power/pm_qos_resume_latency_us`,
//! restored at exit); for an unpinned node, every CPU's (`/dev/cpu_dma_latency`, what
//! `cyclictest` requests, released when the file closes).
//!
//! Why: on a VM an idle vCPU halts, and the host wakes it again only when it gets round to
//! it, for every timer and every packet. At 0 µs the cpuidle governor may only pick the
//! polling state, so the idle CPU spins in the kernel's idle loop instead (idle time, not
//! any process's CPU time). Measured on the 2-core Firecracker VM of `docs/bench` (the
//! host's load varies from minute to minute, so only runs side by side compare): the
//! planar loop's deadline misses and hop latencies drop several-fold (the bench runs the
//! graph both ways); and polling only the loop's CPU beats polling both: five interleaved
//! 10 s runs of the simulator's bare tick implied a median 0.05 % of misses for a 100 µs
//! loop with CPU 0 polling, 0.23 % with both, 0.43 % with neither — a vCPU that never
//! idles gets preempted by the host more (steal 0–10 ms against 10–40 ms per run).
//!
//! The per-CPU value is one setting per CPU, not a count of requests: each request puts
//! back the previous value at exit only if the value is still its own, so two nodes on one
//! CPU leave it as they found it in either order (though the first to put it back ends it
//! for both; in the bench and `experiment.sh` the nodes stop together). A node killed with
//! SIGKILL leaves its value; `echo 0 > …/pm_qos_resume_latency_us` (no constraint) undoes
//! it.

use std::io::Write;
use std::path::{Path, PathBuf};

/// The global PM QoS device.
pub const DEVICE: &str = "/dev/cpu_dma_latency";
/// Where the CPUs' sysfs directories are.
pub const CPU_ROOT: &str = "/sys/devices/system/cpu";

/// A held request: the limit stays in force while this lives.
#[derive(Debug)]
pub struct CpuLatencyRequest {
    held: Held,
    /// The limit [µs].
    pub limit_us: u32,
}

#[derive(Debug)]
enum Held {
    /// The open `/dev/cpu_dma_latency` (the kernel holds the limit while it is open).
    Global { _open: std::fs::File },
    /// Each CPU's file, the value found there and the value written.
    PerCpu(Vec<(PathBuf, String, String)>),
}

/// Why a request could not be made.
#[derive(Debug, thiserror::Error)]
pub enum CpuLatencyError {
    #[error("--cpu-latency-us {limit_us}: cannot write {path} ({source}); needs root or write access to it")]
    Write {
        limit_us: u32,
        path: String,
        source: std::io::Error,
    },
}

impl CpuLatencyRequest {
    /// Where the limit applies, for the log.
    pub fn scope(&self) -> String {
        match &self.held {
            Held::Global { .. } => format!("every CPU ({DEVICE})"),
            Held::PerCpu(files) => {
                let paths: Vec<String> = files.iter().map(|f| f.0.display().to_string()).collect();
                format!("the pinned CPUs ({})", paths.join(", "))
            }
        }
    }
}

impl Drop for CpuLatencyRequest {
    fn drop(&mut self) {
        if let Held::PerCpu(files) = &self.held {
            for (path, previous, written) in files {
                let now = std::fs::read_to_string(path).unwrap_or_default();
                if now.trim() == written && std::fs::write(path, previous).is_err() {
                    log::warn!(
                        "cannot put {} back to `{previous}`: write it by hand",
                        path.display()
                    );
                }
            }
        }
    }
}

/// Requests that no CPU take longer than `limit_us` to leave idle, through `path` (the
/// kernel reads a native-endian 32-bit integer and keeps it until the file is closed).
pub fn request_global_at(path: &str, limit_us: u32) -> Result<CpuLatencyRequest, CpuLatencyError> {
    let err = |source| CpuLatencyError::Write {
        limit_us,
        path: path.to_string(),
        source,
    };
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(err)?;
    let value = i32::try_from(limit_us).unwrap_or(i32::MAX);
    file.write_all(&value.to_ne_bytes())
        .and_then(|()| file.flush())
        .map_err(err)?;
    Ok(CpuLatencyRequest {
        held: Held::Global { _open: file },
        limit_us,
    })
}

/// Requests `limit_us` as the resume latency of each CPU of `cpus` under `root` (sysfs:
/// `n/a` is 0 µs, `0` no constraint). A CPU that cannot be written undoes the others.
pub fn request_per_cpu_at(
    root: &Path,
    cpus: &[usize],
    limit_us: u32,
) -> Result<CpuLatencyRequest, CpuLatencyError> {
    let written = if limit_us == 0 {
        "n/a".to_string()
    } else {
        limit_us.to_string()
    };
    let mut files = Vec::new();
    for &cpu in cpus {
        let path = root.join(format!("cpu{cpu}/power/pm_qos_resume_latency_us"));
        let result = std::fs::read_to_string(&path)
            .and_then(|previous| std::fs::write(&path, &written).map(|()| previous));
        match result {
            Ok(previous) => files.push((path, previous.trim().to_string(), written.clone())),
            Err(source) => {
                // Dropping the partial request puts back what it changed.
                drop(CpuLatencyRequest {
                    held: Held::PerCpu(files),
                    limit_us,
                });
                return Err(CpuLatencyError::Write {
                    limit_us,
                    path: path.display().to_string(),
                    source,
                });
            }
        }
    }
    Ok(CpuLatencyRequest {
        held: Held::PerCpu(files),
        limit_us,
    })
}

/// The request of `--cpu-latency-us` for a node pinned to `cpus` (empty: not pinned, so
/// every CPU), with one log line either way; the node runs on without the limit when it
/// is refused.
pub fn request(limit_us: Option<u32>, cpus: &[usize]) -> Option<CpuLatencyRequest> {
    let limit_us = limit_us?;
    let result = if cpus.is_empty() {
        request_global_at(DEVICE, limit_us)
    } else {
        request_per_cpu_at(Path::new(CPU_ROOT), cpus, limit_us)
    };
    match result {
        Ok(r) => {
            log::info!(
                "CPU wake-up latency limited to {limit_us} µs on {} while this node runs",
                r.scope()
            );
            Some(r)
        }
        Err(e) => {
            log::warn!("{e}; running without the limit: idle CPUs may wake up late");
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_global_limit_is_written_as_a_native_32_bit_integer_and_held() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("cpu_dma_latency");
        std::fs::write(&path, b"").unwrap();
        let r = request_global_at(path.to_str().unwrap(), 7).unwrap();
        assert_eq!(r.limit_us, 7);
        assert_eq!(std::fs::read(&path).unwrap(), 7i32.to_ne_bytes());
    }

    #[test]
    fn a_missing_device_is_an_error_naming_it() {
        let e = request_global_at("/nonexistent/cpu_dma_latency", 0).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("/nonexistent/cpu_dma_latency"), "{msg}");
        assert!(msg.contains("--cpu-latency-us 0"), "{msg}");
    }

    fn cpu_files(n: usize) -> tempfile::TempDir {
        let dir = tempfile::tempdir().unwrap();
        for c in 0..n {
            let p = dir.path().join(format!("cpu{c}/power"));
            std::fs::create_dir_all(&p).unwrap();
            std::fs::write(p.join("pm_qos_resume_latency_us"), "0\n").unwrap();
        }
        dir
    }

    fn value(dir: &Path, cpu: usize) -> String {
        let p = dir.join(format!("cpu{cpu}/power/pm_qos_resume_latency_us"));
        std::fs::read_to_string(p).unwrap().trim().to_string()
    }

    #[test]
    fn a_per_cpu_limit_sets_only_the_pinned_cpus_and_is_put_back() {
        let dir = cpu_files(2);
        let r = request_per_cpu_at(dir.path(), &[0], 0).unwrap();
        assert_eq!(
            (value(dir.path(), 0), value(dir.path(), 1)),
            ("n/a".into(), "0".into())
        );
        drop(r);
        assert_eq!(value(dir.path(), 0), "0");
        let r = request_per_cpu_at(dir.path(), &[1], 20).unwrap();
        assert_eq!(value(dir.path(), 1), "20");
        drop(r);
        assert_eq!(value(dir.path(), 1), "0");
    }

    #[test]
    fn two_requests_on_one_cpu_leave_it_as_found_in_either_order() {
        for first_out in [true, false] {
            let dir = cpu_files(1);
            let a = request_per_cpu_at(dir.path(), &[0], 0).unwrap();
            let b = request_per_cpu_at(dir.path(), &[0], 0).unwrap();
            if first_out {
                drop(a);
                drop(b);
            } else {
                drop(b);
                assert_eq!(value(dir.path(), 0), "n/a", "a still holds it");
                drop(a);
            }
            assert_eq!(value(dir.path(), 0), "0");
        }
    }

    #[test]
    fn a_cpu_that_cannot_be_written_undoes_the_others_and_is_named() {
        let dir = cpu_files(1);
        let e = request_per_cpu_at(dir.path(), &[0, 5], 0).unwrap_err();
        assert!(e.to_string().contains("cpu5"), "{e}");
        assert_eq!(value(dir.path(), 0), "0");
    }
}
