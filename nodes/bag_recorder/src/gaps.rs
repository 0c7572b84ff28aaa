//! Samples a publisher sent that never reached the recorder, from the sequence numbers
//! every DDS sample carries (per writer, consecutive from 1). rustdds does not implement
//! the SAMPLE_LOST status, so the recorder counts the holes itself: a best-effort topic
//! loses what the network drops; a reliable one only what its writer no longer holds (it
//! went away, or its history moved on) when the recorder asked for it again. Counted
//! from each writer's first sample the recorder saw: what a publisher sent before the
//! recorder matched it is not a loss (volatile durability, as rosbag2).

use std::collections::HashMap;

/// Per-topic sequence tracking.
#[derive(Debug, Default, Clone)]
pub struct SequenceGaps {
    /// Each writer's (GUID bytes) highest sequence number seen.
    newest: HashMap<[u8; 16], i64>,
    /// Samples missing between the ones seen; a late sample that fills a hole is taken
    /// back off.
    missing: u64,
}

impl SequenceGaps {
    /// Sees sample `sequence` of `writer`.
    pub fn observe(&mut self, writer: [u8; 16], sequence: i64) {
        match self.newest.get_mut(&writer) {
            None => {
                self.newest.insert(writer, sequence);
            }
            Some(newest) if sequence > *newest => {
                self.missing += u64::try_from(sequence - *newest - 1).unwrap_or(0);
                *newest = sequence;
            }
            // Out of order (best-effort): it was counted missing when a later one came.
            Some(_) => self.missing = self.missing.saturating_sub(1),
        }
    }

    /// Samples missing so far.
    pub fn missing(&self) -> u64 {
        self.missing
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn holes_are_counted_per_writer_and_filled_by_late_samples() {
        let (a, b) = ([1; 16], [2; 16]);
        let mut g = SequenceGaps::default();
        for s in [5, 6, 7] {
            g.observe(a, s);
        }
        assert_eq!(g.missing(), 0, "the first sample seen starts the count");
        g.observe(b, 1);
        g.observe(a, 10);
        assert_eq!(g.missing(), 2);
        g.observe(b, 4);
        assert_eq!(g.missing(), 4);
        g.observe(a, 9);
        assert_eq!(g.missing(), 3);
    }
}
