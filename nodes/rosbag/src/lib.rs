//! rosbag2 directories with MCAP storage, without DDS: the writer the `bag_recorder` node
//! uses, a reader for reports and tests, what `bag_play` plays (`play`), and `reindex`, which rebuilds `metadata.yaml`
//! (and the MCAP summary) of a bag whose recorder was killed.
//!
//! The container format is the `mcap` crate's; this crate adds what rosbag2 expects on
//! top: the `ros2` profile, `ros2msg` schemas, `offered_qos_profiles` channel metadata,
//! the `rosbag2` metadata record and `metadata.yaml` version 9.

pub mod metadata;
pub mod play;
pub mod qos;
pub mod reader;
pub mod reindex;
pub mod replay;
pub mod thread;
pub mod writer;

pub use metadata::BagInfo;
pub use qos::OfferedQos;
pub use reader::{for_each_message, BagMessage};
pub use reindex::{reindex, ReindexReport};
pub use thread::{Finished, WriterThread};
pub use writer::{BagWriter, Compression, StoragePreset, TopicId, TopicSpec, WriterOptions};

use std::path::Path;

/// What can go wrong with a bag; every case names the file or directory.
#[derive(Debug, thiserror::Error)]
pub enum BagError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: MCAP error: {message}")]
    Mcap { path: String, message: String },
    #[error("{path}: malformed metadata: {message}")]
    Metadata { path: String, message: String },
    #[error("the bag directory {0} already exists: choose a new output directory")]
    Exists(String),
    #[error("{0}: no MCAP files (`<name>_<index>.mcap`) in this directory")]
    NoFiles(String),
    #[error("{path}: not one message can be read: {why}")]
    NoMessages { path: String, why: String },
    #[error("topic id {0} was not added to this bag")]
    UnknownTopic(usize),
    #[error("the bag is already finished")]
    Finished,
}

impl BagError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.display().to_string(),
            source,
        }
    }
    pub(crate) fn mcap(path: &Path, e: mcap::McapError) -> Self {
        Self::Mcap {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}
