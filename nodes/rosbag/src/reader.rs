//! Reads the messages of a rosbag2 directory of MCAP files, in file order, with each
//! channel's topic and type (what the report tool and the tests need).

use crate::metadata::BagInfo;
use crate::BagError;
use std::path::{Path, PathBuf};

/// One recorded message.
#[derive(Debug, Clone)]
pub struct BagMessage<'a> {
    pub topic: &'a str,
    pub type_name: &'a str,
    /// Receive time [ns since epoch].
    pub log_time: u64,
    /// Source stamp [ns since epoch].
    pub publish_time: u64,
    /// CDR with its encapsulation header.
    pub data: &'a [u8],
}

/// The MCAP files of a bag directory, as its metadata lists them.
pub fn files(dir: &Path) -> Result<(BagInfo, Vec<PathBuf>), BagError> {
    let info = BagInfo::read(dir)?;
    let paths = info
        .relative_file_paths
        .iter()
        .map(|p| dir.join(p))
        .collect();
    Ok((info, paths))
}

/// Calls `f` for every message of the bag in `dir` (file by file, in log-time order
/// within a chunk as written). Needs `metadata.yaml`; run `reindex` on a bag whose
/// recorder was killed.
pub fn for_each_message<E: From<BagError>>(
    dir: &Path,
    mut f: impl FnMut(&BagMessage<'_>) -> Result<(), E>,
) -> Result<BagInfo, E> {
    let (info, paths) = files(dir)?;
    for path in paths {
        let buf = std::fs::read(&path).map_err(|e| BagError::io(&path, e))?;
        let stream = mcap::MessageStream::new(&buf).map_err(|e| BagError::mcap(&path, e))?;
        for m in stream {
            let m = m.map_err(|e| BagError::mcap(&path, e))?;
            let type_name = m.channel.schema.as_ref().map_or("", |s| s.name.as_str());
            f(&BagMessage {
                topic: &m.channel.topic,
                type_name,
                log_time: m.log_time,
                publish_time: m.publish_time,
                data: &m.data,
            })?;
        }
    }
    Ok(info)
}
