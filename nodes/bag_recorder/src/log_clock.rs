//! The log time of a recorded sample: its receive time, or with `use_sim_time` the sim
//! time when it arrived, as `ros2 bag record --use-sim-time` stamps messages (rosbag2
//! reads its node clock, which follows `/clock`, in the subscription's callback). The
//! recorder takes its readers in rounds, the clock first, so "when it arrived" is found by
//! the DDS receive times: the newest `/clock` received before the sample was. Before the
//! first `/clock` the sim clock reads 0, as rclcpp's does.

use balance_msgs::Clock;
use std::collections::VecDeque;

/// How many recent `/clock` samples are kept to date the others: far more than arrive
/// between two rounds of the recorder at any clock rate a simulator publishes.
const HISTORY: usize = 4096;

/// Where log times come from.
pub struct LogClock {
    /// The resolved name of the clock topic, when following it.
    clock_topic: Option<String>,
    /// (receive time, clock value) of the recent `/clock` samples, oldest first.
    recent: VecDeque<(u64, u64)>,
    bad: u64,
}

impl LogClock {
    /// Receive times (`use_sim_time` false) or sim time from `clock_topic`.
    pub fn new(use_sim_time: bool, clock_topic: &str) -> Self {
        Self {
            clock_topic: use_sim_time.then(|| clock_topic.to_string()),
            recent: VecDeque::with_capacity(if use_sim_time { HISTORY } else { 0 }),
            bad: 0,
        }
    }

    /// The topic this clock follows, if any.
    pub fn follows(&self) -> Option<&str> {
        self.clock_topic.as_deref()
    }

    /// Sees a sample of `topic` (CDR bytes, received at `receive_ns`) before it is
    /// written: a `/clock` sample moves the sim clock from then on. A clock sample that
    /// does not decode is logged and ignored.
    pub fn observe(&mut self, topic: &str, receive_ns: u64, cdr: &[u8]) {
        if self.clock_topic.as_deref() != Some(topic) {
            return;
        }
        match balance_msgs::cdr::decode::<Clock>(cdr) {
            Ok(c) => {
                if self.recent.len() == HISTORY {
                    self.recent.pop_front();
                }
                // Receive times from one reader are in order; keep the deque sorted if not.
                let at = self.recent.partition_point(|&(r, _)| r <= receive_ns);
                self.recent.insert(at, (receive_ns, c.clock.nanos()));
            }
            Err(e) => {
                self.bad += 1;
                if self.bad.is_power_of_two() {
                    log::warn!(
                        "{topic}: a sample is not a rosgraph_msgs/msg/Clock ({e}): ignored ({} such samples)",
                        self.bad
                    );
                }
            }
        }
    }

    /// The log time of a sample received at `receive_ns`: that time itself, or the sim
    /// time then (the newest clock received at or before it; 0 before any).
    pub fn log_time(&self, receive_ns: u64) -> u64 {
        if self.clock_topic.is_none() {
            return receive_ns;
        }
        let i = self.recent.partition_point(|&(r, _)| r <= receive_ns);
        i.checked_sub(1)
            .and_then(|last| self.recent.get(last))
            .map_or(0, |&(_, stamp)| stamp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use balance_msgs::Time;

    fn clock(ns: u64) -> Vec<u8> {
        balance_msgs::cdr::encode(&Clock {
            clock: Time::from_nanos(ns),
        })
        .unwrap()
    }

    #[test]
    fn wall_mode_keeps_the_receive_time() {
        let mut c = LogClock::new(false, "/clock");
        c.observe("/clock", 100, &clock(5_000_000));
        assert_eq!(c.log_time(123), 123);
        assert_eq!(c.follows(), None);
    }

    #[test]
    fn sim_mode_dates_a_sample_by_the_clock_received_before_it() {
        let mut c = LogClock::new(true, "/clock");
        assert_eq!(c.log_time(123), 0);
        c.observe("/clock", 100, &clock(2_500_000_001));
        c.observe("/clock", 200, &clock(2_501_000_001));
        assert_eq!(c.log_time(99), 0, "before the first clock");
        assert_eq!(c.log_time(100), 2_500_000_001);
        assert_eq!(c.log_time(150), 2_500_000_001, "taken after a newer clock");
        assert_eq!(c.log_time(900), 2_501_000_001);
        // Another topic's bytes and an undecodable clock sample leave it alone.
        c.observe("/joint_states", 300, &clock(9));
        c.observe("/clock", 400, &[0, 1, 0, 0, 1]);
        assert_eq!(c.log_time(900), 2_501_000_001);
    }
}
