//! Spawns node graphs headlessly for the integration tests: each graph is real processes of
//! the release binaries on its own ROS domain id, so tests can run in parallel.

mod bags;
mod child;
mod env;
mod experiments;
mod graph;
pub mod hostile;
pub mod kill;
pub mod noisy;
pub mod param_client;
mod peers;
pub mod tables;
pub mod two_hosts;

pub use bags::*;
pub use child::Spawned;
pub use env::*;
pub use experiments::*;
pub use graph::*;
pub use peers::*;
pub use tables::{check_reference, read_csv, Row, Table};
