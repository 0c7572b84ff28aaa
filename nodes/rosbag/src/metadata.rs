//! `metadata.yaml` of a rosbag2 directory, version 9 (what Jazzy's `ros2 bag record`
//! writes and `ros2 bag info` / `ros2 bag play` read), with the field names of
//! rosbag2_storage's `BagMetadata`.

use crate::qos::OfferedQos;
use crate::BagError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// The metadata format version we write (Jazzy).
pub const VERSION: u32 = 9;
/// The name of the metadata file in a bag directory.
pub const FILE_NAME: &str = "metadata.yaml";

/// Nanoseconds since the Unix epoch.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StartingTime {
    pub nanoseconds_since_epoch: u64,
}

/// A duration in nanoseconds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Duration {
    pub nanoseconds: u64,
}

/// One topic's description.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TopicMetadata {
    pub name: String,
    #[serde(rename = "type")]
    pub type_name: String,
    pub serialization_format: String,
    pub offered_qos_profiles: Vec<OfferedQos>,
    /// `RIHS01_<sha256>` (REP 2011), empty where unknown.
    #[serde(default)]
    pub type_description_hash: String,
}

/// A topic and how many of its messages the bag holds.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TopicWithMessageCount {
    pub topic_metadata: TopicMetadata,
    pub message_count: u64,
}

/// One storage file of the bag.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileInformation {
    pub path: String,
    pub starting_time: StartingTime,
    pub duration: Duration,
    pub message_count: u64,
}

/// The content under `rosbag2_bagfile_information`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct BagInfo {
    pub version: u32,
    pub storage_identifier: String,
    pub duration: Duration,
    pub starting_time: StartingTime,
    pub message_count: u64,
    pub topics_with_message_count: Vec<TopicWithMessageCount>,
    pub compression_format: String,
    pub compression_mode: String,
    pub relative_file_paths: Vec<String>,
    pub files: Vec<FileInformation>,
    /// `null` when a writer has none (Python `rosbags` writes it so), read as empty.
    #[serde(default, deserialize_with = "null_as_empty")]
    pub custom_data: BTreeMap<String, String>,
    #[serde(default)]
    pub ros_distro: String,
}

#[derive(Serialize, Deserialize)]
struct Document {
    rosbag2_bagfile_information: BagInfo,
}

impl BagInfo {
    /// The YAML text of the metadata file.
    pub fn to_yaml(&self) -> String {
        serde_yaml_ng::to_string(&Document {
            rosbag2_bagfile_information: self.clone(),
        })
        .unwrap_or_default()
    }

    /// Writes `metadata.yaml` into `dir` atomically (a temporary file renamed over it), so
    /// a crash never leaves a half-written metadata file.
    pub fn write(&self, dir: &Path) -> Result<(), BagError> {
        let path = dir.join(FILE_NAME);
        let tmp = dir.join(format!(".{FILE_NAME}.tmp"));
        std::fs::write(&tmp, self.to_yaml()).map_err(|e| BagError::io(&tmp, e))?;
        std::fs::rename(&tmp, &path).map_err(|e| BagError::io(&path, e))
    }

    /// Reads `metadata.yaml` from `dir`.
    pub fn read(dir: &Path) -> Result<Self, BagError> {
        let path = dir.join(FILE_NAME);
        let text = std::fs::read_to_string(&path).map_err(|e| BagError::io(&path, e))?;
        let doc: Document = serde_yaml_ng::from_str(&text).map_err(|e| BagError::Metadata {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Ok(doc.rosbag2_bagfile_information)
    }
}

/// A map that may be written as `null` (or `~`): empty.
fn null_as_empty<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<BTreeMap<String, String>, D::Error> {
    use serde::Deserialize;
    Ok(Option::<BTreeMap<String, String>>::deserialize(d)?.unwrap_or_default())
}
