//! The suite's only layer that touches DDS (ros2-client + rustdds): node creation on the
//! configured domain, rclcpp-equal QoS presets, typed endpoints on remapped topics, and a
//! `/clock` follower of the standard `rosgraph_msgs/msg/Clock` type (ros2-client's own
//! uses `builtin_interfaces/Time`, which does not match a standard publisher).
// Outside data (samples, files, command lines) is never indexed unchecked (#20): clippy's
// indexing_slicing is an error in this crate's code; its tests may index.
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

pub mod clock_follower;
pub mod driver;
pub mod graph;
pub mod input;
pub mod node_main;
pub mod param_server;
pub mod poller;
pub mod qos;
pub mod raw_reader;
pub mod raw_writer;
pub mod ros_node;
pub mod security;

pub use clock_follower::{ClockFollower, NodeClock};
pub use driver::{spin, NodeTask, Spun, DRIVER_TOKENS};
pub use graph::{writer_id, NodeDirectory, TopicWriters};
pub use input::{seconds_since, wall_ns, Input, Taken};
pub use node_main::{run_node, usage};
pub use param_server::ParamServer;
pub use poller::Poller;
pub use qos::Qos;
pub use raw_reader::{
    discovered_topics, offered_on, ros_type_name, OfferedPolicies, RawReader, Received,
};
pub use raw_writer::{RawError, RawPayload, RawWriter};
pub use ros_node::{publish, LinkError, Publisher, RatedPublisher, RosNode, Subscription};
