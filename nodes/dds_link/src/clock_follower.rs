//! Follows `/clock` (rosgraph_msgs/msg/Clock) into a [`SimClock`].

use crate::qos;
use crate::ros_node::{LinkError, RosNode, Subscription};
use balance_msgs::Clock;
use node_runtime::SimClock;

/// A subscription to `/clock` that updates a shared [`SimClock`] when drained.
pub struct ClockFollower {
    sub: Subscription<Clock>,
    pub clock: SimClock,
}

impl ClockFollower {
    pub fn new(node: &mut RosNode) -> Result<Self, LinkError> {
        Ok(Self {
            sub: node.subscription::<Clock>("/clock", qos::clock())?,
            clock: SimClock::default(),
        })
    }

    /// Takes every waiting `/clock` message; returns how many.
    pub fn drain(&self) -> usize {
        let mut n = 0;
        while let Ok(Some((msg, _))) = self.sub.inner.take() {
            self.clock.set(msg.clock.nanos());
            n += 1;
        }
        n
    }

    /// The subscription, to register with a poll.
    pub fn subscription_mut(&mut self) -> &mut Subscription<Clock> {
        &mut self.sub
    }
}

/// A node's clock under `use_sim_time`, as rclcpp's TimeSource gives every node: with it
/// on, the node follows `/clock` (rosgraph_msgs/Clock, best-effort as ClockQoS); every
/// node creates one, drains it in its loop and says at exit which sim time it reached.
/// Our outputs carry their input's stamp and our safety timeouts stay on the wall clock
/// (README), so what follows the clock is the node's notion of now.
pub struct NodeClock {
    follower: Option<ClockFollower>,
    messages: usize,
}

impl NodeClock {
    /// Follows `/clock` when `use_sim_time`, else the wall clock (nothing to follow).
    pub fn new(node: &mut RosNode, use_sim_time: bool) -> Result<Self, LinkError> {
        Ok(Self {
            follower: if use_sim_time {
                Some(ClockFollower::new(node)?)
            } else {
                None
            },
            messages: 0,
        })
    }

    /// Registers the `/clock` subscription (if any) with `poller` under `token`.
    pub fn register(&mut self, poller: &mut crate::Poller, token: usize) -> std::io::Result<()> {
        match &mut self.follower {
            Some(f) => poller.register(f.subscription_mut(), token),
            None => Ok(()),
        }
    }

    /// Takes the waiting `/clock` messages.
    pub fn drain(&mut self) {
        if let Some(f) = &self.follower {
            self.messages += f.drain();
        }
    }

    /// The sim time [ns], or `None` on the wall clock.
    pub fn sim_ns(&self) -> Option<u64> {
        self.follower.as_ref().map(|f| f.clock.now_ns())
    }

    /// Logs the sim time reached (with `use_sim_time`).
    pub fn log_exit(&self) {
        if let Some(ns) = self.sim_ns() {
            log::info!(
                "sim time at exit: {:.3} s ({} /clock messages)",
                ns as f64 * 1e-9,
                self.messages
            );
        }
    }
}
