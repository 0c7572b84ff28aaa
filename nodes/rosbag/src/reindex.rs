//! Rebuilds a bag's `metadata.yaml` from the MCAP files on disk, as `ros2 bag reindex`
//! does, after a recorder died without finishing (SIGKILL, power loss). A file without a
//! valid footer and summary is rewritten from every message that can still be read (the
//! chunks completed before the kill) into a complete MCAP file; the partial last chunk is
//! dropped and counted.

use crate::metadata::TopicMetadata;
use crate::qos;
use crate::writer::{recovered_info, Span};
use crate::BagError;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// What reindexing found in one file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FileReport {
    pub name: String,
    pub messages: u64,
    /// The file had no valid summary and was rewritten.
    pub rewritten: bool,
    /// File size before and after (a rewritten file loses its partial last chunk).
    pub bytes_before: u64,
    pub bytes_after: u64,
}

/// What reindexing did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReindexReport {
    pub files: Vec<FileReport>,
    pub message_count: u64,
}

/// The MCAP files of `dir` in index order (`<stem>_<index>.mcap`).
fn mcap_files(dir: &Path) -> Result<Vec<PathBuf>, BagError> {
    let mut found: Vec<(u64, PathBuf)> = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| BagError::io(dir, e))? {
        let path = entry.map_err(|e| BagError::io(dir, e))?.path();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
        let Some(name) = name.filter(|n| n.ends_with(".mcap") && !n.starts_with('.')) else {
            continue;
        };
        let index = name
            .trim_end_matches(".mcap")
            .rsplit('_')
            .next()
            .and_then(|i| i.parse().ok())
            .unwrap_or(u64::MAX);
        found.push((index, path));
    }
    found.sort();
    if found.is_empty() {
        return Err(BagError::NoFiles(dir.display().to_string()));
    }
    Ok(found.into_iter().map(|(_, p)| p).collect())
}

struct Recovered {
    messages: Vec<mcap::Message<'static>>,
    complete: bool,
}

/// Every message that can be read from `buf`, and whether the file was complete.
fn read_messages(buf: &[u8]) -> Recovered {
    if let Ok(stream) = mcap::MessageStream::new(buf) {
        let all: Result<Vec<_>, _> = stream.collect();
        if let (Ok(messages), Ok(Some(_))) = (all, mcap::Summary::read(buf)) {
            return Recovered {
                messages,
                complete: true,
            };
        }
    }
    let mut messages = Vec::new();
    if let Ok(stream) =
        mcap::MessageStream::new_with_options(buf, mcap::read::Options::IgnoreEndMagic.into())
    {
        for m in stream {
            match m {
                Ok(m) => messages.push(m),
                Err(_) => break,
            }
        }
    }
    Recovered {
        messages,
        complete: false,
    }
}

/// Writes `messages` into a complete MCAP file at `path` (via a temporary file).
fn rewrite(path: &Path, messages: &[mcap::Message<'static>]) -> Result<(), BagError> {
    let tmp = path.with_extension("mcap.reindex.tmp");
    let f = File::create(&tmp).map_err(|e| BagError::io(&tmp, e))?;
    let mut w = mcap::WriteOptions::new()
        .profile("ros2")
        .compression(None)
        .create(BufWriter::new(f))
        .map_err(|e| BagError::mcap(&tmp, e))?;
    for m in messages {
        w.write(m).map_err(|e| BagError::mcap(&tmp, e))?;
    }
    w.finish().map_err(|e| BagError::mcap(&tmp, e))?;
    let mut inner = w.into_inner();
    std::io::Write::flush(&mut inner).map_err(|e| BagError::io(&tmp, e))?;
    drop(inner);
    std::fs::rename(&tmp, path).map_err(|e| BagError::io(path, e))
}

/// Rebuilds `dir/metadata.yaml` from the MCAP files in `dir`, rewriting damaged files.
pub fn reindex(dir: &Path) -> Result<ReindexReport, BagError> {
    let mut topics: BTreeMap<String, (TopicMetadata, u64)> = BTreeMap::new();
    let mut order: Vec<String> = Vec::new();
    let mut files = Vec::new();
    let mut reports = Vec::new();
    for path in mcap_files(dir)? {
        let buf = std::fs::read(&path).map_err(|e| BagError::io(&path, e))?;
        let rec = read_messages(&buf);
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if !rec.complete {
            rewrite(&path, &rec.messages)?;
        }
        let new_len = std::fs::metadata(&path).map_or(0, |m| m.len());
        let mut span = Span::default();
        for m in &rec.messages {
            span.add(m.log_time);
            let ch = &m.channel;
            let entry = topics.entry(ch.topic.clone()).or_insert_with(|| {
                order.push(ch.topic.clone());
                let offered = ch
                    .metadata
                    .get("offered_qos_profiles")
                    .and_then(|t| qos::from_yaml(t).ok())
                    .unwrap_or_default();
                (
                    TopicMetadata {
                        name: ch.topic.clone(),
                        type_name: ch.schema.as_ref().map_or(String::new(), |s| s.name.clone()),
                        serialization_format: ch.message_encoding.clone(),
                        offered_qos_profiles: offered,
                        type_description_hash: ch
                            .metadata
                            .get("topic_type_hash")
                            .cloned()
                            .unwrap_or_default(),
                    },
                    0,
                )
            });
            entry.1 += 1;
        }
        reports.push(FileReport {
            name: name.clone(),
            messages: span.count(),
            rewritten: !rec.complete,
            bytes_before: buf.len() as u64,
            bytes_after: new_len,
        });
        files.push((name, span));
    }
    let topic_list = order
        .iter()
        .filter_map(|t| topics.remove(t))
        .collect::<Vec<_>>();
    let info = recovered_info(files, topic_list);
    info.write(dir)?;
    Ok(ReindexReport {
        message_count: info.message_count,
        files: reports,
    })
}
