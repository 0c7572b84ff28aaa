//! A limit on how long an idle CPU may take to wake up, through the kernel's PM QoS
//! interface `/dev/cpu_dma_latency` (what `cyclictest` requests by default).
//!
//! Why: on a VM an idle vCPU halts, and the host wakes it again only when it gets round to
//! it. Measured on the 2-core Firecracker VM of `docs/bench`: a bare SCHED_FIFO thread
//! sleeping to absolute 1 ms deadlines wakes more than 1 ms late in 1.2 % of its ticks, so
//! a simulator ticking on it misses ~1.3 % of the controller's deadlines whatever the
//! loop does. With the limit at 0 µs the idle loop polls instead of halting (the cpuidle
//! governor may only pick states with exit latency ≤ the limit) and 0.15 % of ticks are
//! that late. The cost: an idle CPU spins in the kernel's idle loop (idle time, not any
//! process's CPU time; the host sees a busy vCPU), and the request is system-wide for as
//! long as the file stays open. It is released when the [`CpuLatencyRequest`] drops.

use std::io::Write;

/// The PM QoS device.
pub const DEVICE: &str = "/dev/cpu_dma_latency";

/// A held request: the limit stays in force while this lives.
#[derive(Debug)]
pub struct CpuLatencyRequest {
    _file: std::fs::File,
    /// The limit [µs].
    pub limit_us: u32,
}

/// Why a request could not be made.
#[derive(Debug, thiserror::Error)]
pub enum CpuLatencyError {
    #[error("--cpu-latency-us {limit_us}: cannot open {path} for writing ({source}); needs root or write access to it")]
    Open {
        limit_us: u32,
        path: String,
        source: std::io::Error,
    },
    #[error("--cpu-latency-us {limit_us}: writing to {path} failed ({source})")]
    Write {
        limit_us: u32,
        path: String,
        source: std::io::Error,
    },
}

/// Requests that no CPU take longer than `limit_us` to leave idle, through `path` (the
/// kernel reads a native-endian 32-bit integer and keeps it until the file is closed).
pub fn request_at(path: &str, limit_us: u32) -> Result<CpuLatencyRequest, CpuLatencyError> {
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(|source| CpuLatencyError::Open {
            limit_us,
            path: path.to_string(),
            source,
        })?;
    let value = i32::try_from(limit_us).unwrap_or(i32::MAX);
    file.write_all(&value.to_ne_bytes())
        .and_then(|()| file.flush())
        .map_err(|source| CpuLatencyError::Write {
            limit_us,
            path: path.to_string(),
            source,
        })?;
    Ok(CpuLatencyRequest {
        _file: file,
        limit_us,
    })
}

/// [`request_at`] on [`DEVICE`] when `limit_us` is given, with one log line either way;
/// the node runs on without the limit when it is refused.
pub fn request(limit_us: Option<u32>) -> Option<CpuLatencyRequest> {
    let limit_us = limit_us?;
    match request_at(DEVICE, limit_us) {
        Ok(r) => {
            log::info!(
                "CPU wake-up latency limited to {limit_us} µs ({DEVICE}) while this node runs"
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
    fn the_limit_is_written_as_a_native_32_bit_integer_and_held() {
        let path = std::env::temp_dir().join(format!("cpu_latency_{}", std::process::id()));
        std::fs::write(&path, b"").unwrap();
        let r = request_at(path.to_str().unwrap(), 7).unwrap();
        assert_eq!(r.limit_us, 7);
        assert_eq!(std::fs::read(&path).unwrap(), 7i32.to_ne_bytes());
        drop(r);
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn a_missing_device_is_an_error_naming_it() {
        let e = request_at("/nonexistent/cpu_dma_latency", 0).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("/nonexistent/cpu_dma_latency"), "{msg}");
        assert!(msg.contains("--cpu-latency-us 0"), "{msg}");
    }
}
