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
        while let Ok(Some((msg, _))) = self.sub.take() {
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
