//! The node runtime every binary of the suite stands on, with no DDS and no control
//! algorithm in it: the ROS command line ([`ros_args`]), names and remapping ([`names`]),
//! typed parameters from ROS 2 YAML files with rcl's inference ([`param_file`],
//! [`param_set`], [`parameters!`]), start-up ([`node_config`]), logging, clocks and
//! shutdown.
// Outside data (samples, files, command lines) is never indexed unchecked (#20): clippy's
// indexing_slicing is an error in this crate's code; its tests may index.
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

pub mod alloc_count;
pub mod clock;
pub mod commander;
pub mod cpu_latency;
pub mod histogram;
pub mod logging;
pub mod names;
pub mod node_config;
pub mod param_enum;
pub mod param_error;
pub mod param_file;
pub mod param_service;
pub mod param_set;
pub mod param_spec;
pub mod param_value;
pub mod realtime;
pub mod ros_args;
pub mod security;
pub mod shutdown;
pub mod stats;
pub mod terminal;
pub mod tick;

pub use clock::{NodeClock, SimClock};
pub use names::NodeIdentity;
pub use node_config::{CommonArgs, NodeConfig, StartupError};
pub use param_enum::{LoopQos, Mode};
pub use param_error::ParamError;
pub use param_set::{typed_value, NodeParameters, ParamSet};
pub use param_spec::{ParamSpec, Range};
pub use param_value::{ParamKind, ParamType, ParamValue};
pub use shutdown::Shutdown;
pub use stats::NodeStats;

/// Exit code for bad input (command line, parameters, files): as the issue fixes it.
pub const EXIT_USAGE: u8 = 2;
