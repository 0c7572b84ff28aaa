//! A subscription that measures each sample's transport latency (the publisher's DDS
//! source timestamp to the moment this node takes it, both wall clock) into a fixed-size
//! histogram, and logs samples it cannot decode instead of dropping them silently.

use crate::Subscription;
use balance_msgs::validate::{Invalid, Validate};
use node_runtime::commander::WriterId;
use node_runtime::histogram::Histogram;
use node_runtime::logging::Repeated;
use serde::de::DeserializeOwned;
use std::collections::BTreeMap;

/// A sample stamped more than this after the newest one taken, beyond the wall time that
/// has passed since it was taken, is refused: a publisher's clock does not run a second
/// ahead of the wall clock between two of its samples. The wall time counts because a
/// link can be down for longer than this (a partition of 2 s is one of the two-host
/// tests), and the first sample after it is legitimately that much newer...
pub const MAX_STAMP_JUMP_NS: i64 = 1_000_000_000;
/// ...unless this many samples refused for their stamps alone (going backwards or jumping
/// ahead) make a timeline of their own, each after the one before by at most
/// [`MAX_STAMP_JUMP_NS`] (other refused samples may come between): then the publisher's
/// timeline has really changed (a new run, a bag replayed from its start, or the first
/// sample taken was a broken peer's) and is followed, saying so. Refused stamps that do
/// not line up (a broken peer's zeros, or far-future and past stamps in turn) never make
/// the reader follow them.
pub const RESYNC_AFTER: u32 = 100;

/// More undecodable samples than a reader's history holds (the loop's topics keep
/// `qos::LOOP_DEPTH`) cannot be queued ahead of a usable one.
const MAX_DECODE_FAILURES_PER_TAKE: usize = 100_000;

/// A subscription with its latency histogram and its checks of what peers send.
pub struct Input<T: 'static> {
    pub sub: Subscription<T>,
    pub topic: String,
    pub latency: Histogram,
    decode_errors: Repeated,
    /// Refused samples by kind (`Invalid::kind`, `backwards`, `ahead`).
    refused: BTreeMap<&'static str, Repeated>,
    stamps: StampGuard,
    /// Samples handed to the node.
    taken: u64,
}

/// The check of a topic's stamps against the newest taken ([`MAX_STAMP_JUMP_NS`],
/// [`RESYNC_AFTER`]).
#[derive(Debug, Default)]
pub struct StampGuard {
    /// The stamp of the newest sample taken, and the wall time it was taken at [ns].
    newest_ns: Option<(i64, i64)>,
    /// The candidate new timeline among the samples refused for their stamps: how many
    /// lined up (each after the one before by at most the jump), the newest of them, and
    /// how many refused samples since did not line up with it.
    run_len: u32,
    run_ns: i64,
    run_misses: u32,
}

/// A taken sample with its times [ns since the epoch, wall clock]: sent by the publisher
/// (DDS source timestamp), received by this process's DDS reader, taken by the node.
pub struct Taken<T> {
    pub msg: T,
    /// The DDS writer that sent it (its GUID: what `ros_discovery_info` lists).
    pub writer: WriterId,
    pub sent_ns: Option<i64>,
    pub received_ns: Option<i64>,
    pub taken_ns: i64,
}

/// Why a sample was not handed to the node.
enum Refusal {
    Invalid(Invalid),
    /// Its stamp is older than the newest taken (a stale or replayed sample).
    Backwards {
        stamp_ns: i64,
        newest_ns: i64,
    },
    /// Its stamp is more than [`MAX_STAMP_JUMP_NS`] plus the wall time since the newest
    /// was taken (`allowed_ns` in all) after the newest taken.
    Ahead {
        stamp_ns: i64,
        newest_ns: i64,
        allowed_ns: i64,
    },
}

impl Refusal {
    fn kind(&self) -> &'static str {
        match self {
            Refusal::Invalid(e) => e.kind(),
            Refusal::Backwards { .. } => "backwards",
            Refusal::Ahead { .. } => "ahead",
        }
    }
}

impl std::fmt::Display for Refusal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = |ns: i64| ns as f64 * 1e-9;
        match self {
            Refusal::Invalid(e) => write!(f, "{e}"),
            Refusal::Backwards {
                stamp_ns,
                newest_ns,
            } => write!(
                f,
                "stamp {:.9} s is older than the newest taken, {:.9} s",
                s(*stamp_ns),
                s(*newest_ns)
            ),
            Refusal::Ahead {
                stamp_ns,
                newest_ns,
                allowed_ns,
            } => write!(
                f,
                "stamp {:.9} s is more than {:.3} s (the wall time since plus {} s) after the newest taken, {:.9} s",
                s(*stamp_ns),
                s(*allowed_ns),
                s(MAX_STAMP_JUMP_NS),
                s(*newest_ns)
            ),
        }
    }
}

impl<T: DeserializeOwned + Validate + 'static> Input<T> {
    pub fn new(sub: Subscription<T>, topic: &str) -> Self {
        Self {
            sub,
            topic: topic.to_string(),
            latency: Histogram::new(),
            decode_errors: Repeated::default(),
            refused: BTreeMap::new(),
            stamps: StampGuard::default(),
            taken: 0,
        }
    }

    /// The next usable sample, if any. A sample that cannot be decoded, fails its type's
    /// checks ([`Validate`]) or whose stamp goes backwards or jumps ahead is counted, logged
    /// (at powers of two per kind, naming what is wrong) and skipped: the node never sees
    /// it.
    pub fn take(&mut self) -> Option<Taken<T>> {
        self.take_admitted(|_, _| true)
    }

    /// [`Input::take`], where a valid sample is also asked `admit(sample, writer)` before
    /// its stamp is looked at: a refused one (not from the robot's commander) is skipped
    /// without touching the stamp check, so another writer's stamps cannot make the
    /// admitted writer's samples look stale.
    pub fn take_admitted(
        &mut self,
        mut admit: impl FnMut(&T, &WriterId) -> bool,
    ) -> Option<Taken<T>> {
        // A sample that fails to decode is consumed all the same (rustdds advances its read
        // pointer, error or not), so this ends when the reader is empty. It was bounded at
        // 64 failures per call: with a broken peer's garbage queued ahead of a real sample
        // the node went back to waiting with the real sample still queued, until newer
        // garbage pushed it out of the history. The bound left guards against a reader
        // that would hand out the same failing sample for ever.
        let mut failures = 0;
        while failures < MAX_DECODE_FAILURES_PER_TAKE {
            match self.sub.inner.take() {
                Ok(Some((msg, info))) => {
                    let writer = info.publisher_gid().to_bytes16();
                    let valid = msg.validate().map_err(Refusal::Invalid);
                    if valid.is_ok() && !admit(&msg, &writer) {
                        continue;
                    }
                    if let Err(why) = valid.and_then(|()| self.check_stamp(&msg)) {
                        let kind = why.kind();
                        if let Some(n) = self.refused.entry(kind).or_default().hit() {
                            log::warn!(
                                "refused a {} sample ({kind}, {n} so far): {why}",
                                self.topic
                            );
                        }
                        continue;
                    }
                    let taken_ns = wall_ns();
                    let sent_ns = info.source_timestamp().map(|t| t.to_nanos());
                    let received_ns = info.received_timestamp().map(|t| t.to_nanos());
                    if let Some(s) = sent_ns {
                        self.latency
                            .record(taken_ns.saturating_sub(s).max(0) as u64);
                    }
                    self.taken += 1;
                    return Some(Taken {
                        msg,
                        writer,
                        sent_ns,
                        received_ns,
                        taken_ns,
                    });
                }
                Ok(None) => return None,
                Err(e) => {
                    failures += 1;
                    if let Some(n) = self.decode_errors.hit() {
                        log::warn!("cannot decode a {} sample ({n} so far): {e:?}", self.topic);
                    }
                }
            }
        }
        None
    }

    /// The stamp's check against the newest taken; a usable sample's stamp becomes the
    /// newest.
    fn check_stamp(&mut self, msg: &T) -> Result<(), Refusal> {
        let Some(stamp) = msg.stamp() else {
            return Ok(());
        };
        let stamp_ns = stamp.sec as i64 * 1_000_000_000 + stamp.nanosec as i64;
        self.stamps.admit(stamp_ns, wall_ns(), &self.topic)
    }

    /// Samples handed to the node (decoded, valid, admitted, their stamps in order).
    pub fn taken(&self) -> u64 {
        self.taken
    }

    /// Samples that could not be decoded.
    pub fn decode_errors(&self) -> u64 {
        self.decode_errors.count()
    }

    /// Samples decoded but refused (their contents or their stamps).
    pub fn refused(&self) -> u64 {
        self.refused.values().map(Repeated::count).sum()
    }
}

impl StampGuard {
    /// Whether a sample stamped `stamp_ns`, arriving at wall time `wall_ns`, may be taken;
    /// if so it is the newest.
    fn admit(&mut self, stamp_ns: i64, wall_ns: i64, topic: &str) -> Result<(), Refusal> {
        let refusal = match self.newest_ns {
            Some((newest_ns, _)) if stamp_ns < newest_ns => Some(Refusal::Backwards {
                stamp_ns,
                newest_ns,
            }),
            Some((newest_ns, taken_ns)) => {
                let allowed_ns =
                    MAX_STAMP_JUMP_NS.saturating_add(wall_ns.saturating_sub(taken_ns).max(0));
                (stamp_ns.saturating_sub(newest_ns) > allowed_ns).then_some(Refusal::Ahead {
                    stamp_ns,
                    newest_ns,
                    allowed_ns,
                })
            }
            None => None,
        };
        if let Some(r) = refusal {
            let follows = self.run_len > 0
                && stamp_ns > self.run_ns
                && stamp_ns <= self.run_ns.saturating_add(MAX_STAMP_JUMP_NS);
            if follows {
                self.run_len += 1;
                self.run_ns = stamp_ns;
                self.run_misses = 0;
            } else {
                // Other refused stamps between (a broken peer's) do not end the candidate;
                // a candidate nothing has followed for a while gives way to this stamp.
                self.run_misses += 1;
                if self.run_len == 0 || self.run_misses > RESYNC_AFTER {
                    (self.run_len, self.run_ns, self.run_misses) = (1, stamp_ns, 0);
                }
            }
            if self.run_len < RESYNC_AFTER {
                return Err(r);
            }
            log::warn!(
                "{}: {RESYNC_AFTER} samples in a row refused for their stamps (the last: {r}): following the publisher's new timeline",
                topic
            );
        }
        (self.run_len, self.run_misses) = (0, 0);
        self.newest_ns = Some((stamp_ns, wall_ns));
        Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;

    const MS: i64 = 1_000_000;
    /// One wall time for every sample: no time passes between them.
    const WALL: i64 = 1_000 * MS;

    #[test]
    fn stamps_going_backwards_or_jumping_ahead_are_refused() {
        let mut g = StampGuard::default();
        assert!(g.admit(5 * MS, WALL, "t").is_ok());
        assert!(
            g.admit(5 * MS, WALL, "t").is_ok(),
            "the same stamp again (a re-sent sample)"
        );
        assert!(matches!(
            g.admit(4 * MS, WALL, "t"),
            Err(Refusal::Backwards { .. })
        ));
        assert!(matches!(
            g.admit(5 * MS + MAX_STAMP_JUMP_NS + 1, WALL, "t"),
            Err(Refusal::Ahead { .. })
        ));
        assert!(g.admit(6 * MS, WALL, "t").is_ok());
    }

    #[test]
    fn a_new_timeline_is_followed_after_resync_after_samples_and_a_broken_one_never() {
        let mut g = StampGuard::default();
        assert!(g.admit(10_000 * MS, WALL, "t").is_ok());
        // A broken peer: zeros and far-future stamps in turn, for ever.
        for k in 0..10 * RESYNC_AFTER {
            let s = if k % 2 == 0 { 0 } else { i64::MAX / 2 };
            assert!(g.admit(s, WALL, "t").is_err(), "sample {k}");
        }
        // A publisher restarted from 0, the broken peer still sending between: refused
        // until enough of its samples line up (the candidate may first be the broken
        // peer's, and gives way after RESYNC_AFTER misses).
        let mut followed = None;
        for k in 0..10 * RESYNC_AFTER as i64 {
            assert!(g.admit(i64::MAX / 2, WALL, "t").is_err());
            assert!(g.admit(0, WALL, "t").is_err());
            if g.admit((k + 1) * MS, WALL, "t").is_ok() {
                followed = Some(k + 1);
                break;
            }
        }
        let k = followed.expect("the restarted publisher was never followed");
        assert!(
            (RESYNC_AFTER as i64..=3 * RESYNC_AFTER as i64).contains(&k),
            "followed after {k} samples"
        );
        assert!(g.admit((k + 1) * MS, WALL, "t").is_ok());
        // Repeated zeros do not line up either.
        for _ in 0..2 * RESYNC_AFTER {
            assert!(g.admit(0, WALL, "t").is_err());
        }
    }

    #[test]
    fn a_stamp_after_a_gap_is_taken_when_the_wall_clock_passed_as_much() {
        // A 1 kHz publisher behind a link cut for 2.5 s: its first sample after the cut is
        // 2.5 s newer than the newest taken, and 2.5 s of wall time have passed.
        let mut g = StampGuard::default();
        assert!(g.admit(3_000 * MS, WALL, "t").is_ok());
        assert!(g.admit(5_500 * MS, WALL + 2_500 * MS, "t").is_ok());
        assert!(g.admit(5_501 * MS, WALL + 2_501 * MS, "t").is_ok());
        // But not a stamp further ahead than the wall clock went, plus the second.
        assert!(matches!(
            g.admit(8_000 * MS + 1, WALL + 3_500 * MS, "t"),
            Err(Refusal::Ahead { allowed_ns, .. }) if allowed_ns == 1_999 * MS
        ));
        // A wall clock stepped back does not shrink the allowance below the second.
        assert!(g.admit(6_500 * MS, 0, "t").is_ok());
        assert!(matches!(
            g.admit(7_500 * MS + 1, 0, "t"),
            Err(Refusal::Ahead { .. })
        ));
    }
}
