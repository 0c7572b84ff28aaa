//! ROS 2 message types of the balance suite.
//!
//! The standard types the suite uses (`builtin_interfaces`, `std_msgs`, `geometry_msgs`,
//! `sensor_msgs`, `rosgraph_msgs`, `tf2_msgs`, `visualization_msgs`) and our own `balance_msgs` (whose `.msg` files in
//! `msgs/msg/` a ROS user builds with colcon). Every type implements [`RosMessage`]: it
//! knows its ROS type name, its field list and its complete definition text in rosbag2's
//! `ros2msg` form, so bags can carry self-describing schemas. The `.msg` files are the
//! source of truth: `tests/msg_files.rs` fails when a Rust type disagrees with its file.
// Outside data (samples, files, command lines) is never indexed unchecked (#20): clippy's
// indexing_slicing is an error in this crate's code; its tests may index.
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

pub mod balance;
pub mod catalogue;
pub mod cdr;
pub mod discovery;
pub mod geometry;
pub mod message;
pub mod msg_file;
pub mod rcl_interfaces;
pub mod standard;
pub mod type_hash;
pub mod validate;
pub mod visualization;

pub use balance::*;
pub use message::{FieldSpec, RosMessage};
pub use standard::*;
pub use visualization::*;
