//! A subscription that measures each sample's transport latency (the publisher's DDS
//! source timestamp to the moment this node takes it, both wall clock) into a fixed-size
//! histogram, and logs samples it cannot decode instead of dropping them silently.

use node_runtime::histogram::Histogram;
use node_runtime::logging::Repeated;
use ros2_client::Subscription;
use serde::de::DeserializeOwned;

/// A subscription with its latency histogram.
pub struct Input<T: 'static> {
    pub sub: Subscription<T>,
    pub topic: String,
    pub latency: Histogram,
    decode_errors: Repeated,
}

/// A taken sample with its times [ns since the epoch, wall clock]: sent by the publisher
/// (DDS source timestamp), received by this process's DDS reader, taken by the node.
pub struct Taken<T> {
    pub msg: T,
    pub sent_ns: Option<i64>,
    pub received_ns: Option<i64>,
    pub taken_ns: i64,
}

impl<T: DeserializeOwned + 'static> Input<T> {
    pub fn new(sub: Subscription<T>, topic: &str) -> Self {
        Self {
            sub,
            topic: topic.to_string(),
            latency: Histogram::new(),
            decode_errors: Repeated::default(),
        }
    }

    /// The next sample, if any. An undecodable sample is counted and logged (at powers
    /// of two) and skipped.
    pub fn take(&mut self) -> Option<Taken<T>> {
        // Bounded, in case a failing sample were not consumed by the failed take.
        for _ in 0..64 {
            match self.sub.take() {
                Ok(Some((msg, info))) => {
                    let taken_ns = wall_ns();
                    let sent_ns = info.source_timestamp().map(|t| t.to_nanos());
                    let received_ns = info.received_timestamp().map(|t| t.to_nanos());
                    if let Some(s) = sent_ns {
                        self.latency
                            .record(taken_ns.saturating_sub(s).max(0) as u64);
                    }
                    return Some(Taken {
                        msg,
                        sent_ns,
                        received_ns,
                        taken_ns,
                    });
                }
                Ok(None) => return None,
                Err(e) => {
                    if let Some(n) = self.decode_errors.hit() {
                        log::warn!("cannot decode a {} sample ({n} so far): {e:?}", self.topic);
                    }
                }
            }
        }
        None
    }

    /// Samples that could not be decoded.
    pub fn decode_errors(&self) -> u64 {
        self.decode_errors.count()
    }
}

/// Now, wall clock [ns since the Unix epoch] (what DDS source timestamps use).
pub fn wall_ns() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as i64)
}

/// Wall seconds from `sent_ns` (a DDS source timestamp, [`wall_ns`] time) to now; NaN
/// without one. What a node's status reports as the input sample -> output latency.
pub fn seconds_since(sent_ns: Option<i64>) -> f64 {
    sent_ns.map_or(f64::NAN, |s| (wall_ns() - s).max(0) as f64 * 1e-9)
}
