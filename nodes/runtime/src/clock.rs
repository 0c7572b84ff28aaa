//! Node time: the system clock, or sim time from `/clock` when `use_sim_time` is true.
//! The DDS subscription that feeds [`SimClock::set`] lives in `dds_link`.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{SystemTime, UNIX_EPOCH};

/// The latest sim time received, in nanoseconds; shared with the `/clock` subscriber.
#[derive(Debug, Clone, Default)]
pub struct SimClock {
    ns: Arc<AtomicU64>,
    received: Arc<AtomicU64>,
}

impl SimClock {
    pub fn set(&self, ns: u64) {
        self.ns.store(ns, Ordering::Release);
        self.received.fetch_add(1, Ordering::Relaxed);
    }
    pub fn now_ns(&self) -> u64 {
        self.ns.load(Ordering::Acquire)
    }
    /// Whether any `/clock` message arrived yet (until then sim time is zero, as in rclcpp).
    pub fn started(&self) -> bool {
        self.received.load(Ordering::Relaxed) > 0
    }
}

/// The time source of a node.
#[derive(Debug, Clone)]
pub enum NodeClock {
    System,
    Sim(SimClock),
}

impl NodeClock {
    /// Now, in nanoseconds since the epoch (system) or since sim start (sim).
    pub fn now_ns(&self) -> u64 {
        match self {
            NodeClock::System => system_now_ns(),
            NodeClock::Sim(c) => c.now_ns(),
        }
    }
}

/// The system clock in nanoseconds since the Unix epoch.
pub fn system_now_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0)
}
