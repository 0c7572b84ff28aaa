//! Writes a rosbag2 directory: MCAP files `<bag>_0.mcap`, `<bag>_1.mcap`, … (profile
//! `ros2`, `ros2msg` schemas with the full definitions, `cdr` messages, channel metadata
//! `offered_qos_profiles`) and, on [`BagWriter::finish`], `metadata.yaml`.
//!
//! Durability: [`BagWriter::flush`] closes the open chunk and flushes it to the file, so a
//! process killed afterwards leaves every flushed message readable (see
//! [`crate::reindex`]); a clean finish writes each file's summary and the metadata.

use crate::metadata::{
    BagInfo, Duration, FileInformation, StartingTime, TopicMetadata, TopicWithMessageCount,
};
use crate::qos::{self, OfferedQos};
use crate::BagError;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// Chunk compression (MCAP-level, rosbag2's `--compression-mode message` is not used).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Compression {
    #[default]
    None,
    Zstd,
    Lz4,
}

impl Compression {
    /// Parses `none`, `zstd` or `lz4`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "none" | "" => Some(Self::None),
            "zstd" => Some(Self::Zstd),
            "lz4" => Some(Self::Lz4),
            _ => None,
        }
    }

    fn mcap(self) -> Option<mcap::Compression> {
        match self {
            Self::None => None,
            Self::Zstd => Some(mcap::Compression::Zstd),
            Self::Lz4 => Some(mcap::Compression::Lz4),
        }
    }
}

/// How a bag is written.
#[derive(Debug, Clone)]
pub struct WriterOptions {
    pub compression: Compression,
    /// Start a new file when the current one reaches this many bytes on disk.
    pub max_file_bytes: Option<u64>,
    /// Start a new file when the current one spans this many nanoseconds of log time.
    pub max_file_duration_ns: Option<u64>,
    /// Uncompressed chunk size [bytes].
    pub chunk_size: u64,
    /// Messages in chunks (with message indexes); off: each message a record of its own.
    pub use_chunks: bool,
    /// The chunks', data section's and summary's CRCs.
    pub crcs: bool,
    /// The compressor's level (`None`: its default; zstd 1 fastest to 19 smallest).
    pub compression_level: Option<u32>,
    /// Hold messages this long [ns of log time] and write them in log-time order. A file
    /// without chunks has no message index to put its messages in order, and readers of
    /// unindexed MCAP (Python `rosbags`) refuse messages out of log-time order, which a
    /// recorder taking its topics in turn writes (`fastwrite` sets 100 ms).
    pub reorder_ns: Option<u64>,
    /// Written into each MCAP header's `library` field.
    pub library: String,
}

impl Default for WriterOptions {
    fn default() -> Self {
        Self {
            compression: Compression::None,
            max_file_bytes: None,
            max_file_duration_ns: None,
            chunk_size: 1 << 20,
            use_chunks: true,
            crcs: true,
            compression_level: None,
            reorder_ns: None,
            library: format!("balance rosbag {}", env!("CARGO_PKG_VERSION")),
        }
    }
}

/// rosbag2_storage_mcap's storage preset profiles (`--storage-preset-profile`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StoragePreset {
    /// The plugin's defaults: chunked, CRCs, no compression.
    None,
    /// The least work per message: no chunks (so no message index), no CRCs.
    Fastwrite,
    /// zstd chunks at the fastest level, no CRCs.
    ZstdFast,
    /// zstd chunks of 4 MiB at the slowest, smallest level, with CRCs.
    ZstdSmall,
}

impl StoragePreset {
    /// Parses `none`, `fastwrite`, `zstd_fast` or `zstd_small`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "none" | "" => Some(Self::None),
            "fastwrite" => Some(Self::Fastwrite),
            "zstd_fast" => Some(Self::ZstdFast),
            "zstd_small" => Some(Self::ZstdSmall),
            _ => None,
        }
    }

    /// `opts` as this preset configures the writer.
    pub fn apply(self, mut opts: WriterOptions) -> WriterOptions {
        match self {
            Self::None => {}
            Self::Fastwrite => {
                opts.use_chunks = false;
                opts.crcs = false;
                opts.compression = Compression::None;
                opts.reorder_ns = Some(100_000_000);
            }
            Self::ZstdFast => {
                opts.compression = Compression::Zstd;
                opts.compression_level = Some(1);
                opts.crcs = false;
            }
            Self::ZstdSmall => {
                opts.compression = Compression::Zstd;
                opts.compression_level = Some(19);
                opts.chunk_size = 4 << 20;
            }
        }
        opts
    }
}

/// What the bag needs to know about a topic before its first message.
#[derive(Debug, Clone)]
pub struct TopicSpec {
    /// Fully qualified topic name (`/load_cells`).
    pub name: String,
    /// `pkg/msg/Type`.
    pub type_name: String,
    /// The `ros2msg` definition with every nested type (balance_msgs `definition()`).
    pub definition: String,
    /// `RIHS01_…` or empty.
    pub type_hash: String,
    /// The publishers' QoS.
    pub offered_qos: Vec<OfferedQos>,
}

/// A topic added to a [`BagWriter`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TopicId(pub(crate) usize);

impl TopicId {
    /// Its place among the topics, in the order they were added.
    pub fn index(self) -> usize {
        self.0
    }
}

struct TopicState {
    spec: TopicSpec,
    count: u64,
    /// The channel id in the open file, once a message of this topic was written there.
    channel: Option<u16>,
    sequence: u32,
}

/// The log-time span and message count of a file or bag.
#[derive(Default, Clone)]
pub(crate) struct Span {
    start: Option<u64>,
    end: u64,
    count: u64,
}

impl Span {
    pub(crate) fn add(&mut self, t: u64) {
        self.start = Some(self.start.map_or(t, |s| s.min(t)));
        self.end = self.end.max(t);
        self.count += 1;
    }
    pub(crate) fn count(&self) -> u64 {
        self.count
    }
    fn merge(&mut self, o: &Span) {
        if let Some(s) = o.start {
            self.start = Some(self.start.map_or(s, |x| x.min(s)));
            self.end = self.end.max(o.end);
        }
        self.count += o.count;
    }
    fn starting_time(&self) -> StartingTime {
        StartingTime {
            nanoseconds_since_epoch: self.start.unwrap_or(0),
        }
    }
    fn duration(&self) -> Duration {
        Duration {
            nanoseconds: self.start.map_or(0, |s| self.end - s),
        }
    }
}

struct OpenFile {
    writer: mcap::Writer<BufWriter<File>>,
    path: PathBuf,
    name: String,
    span: Span,
    since_size_check: u32,
}

/// A rosbag2 directory being written.
pub struct BagWriter {
    dir: PathBuf,
    stem: String,
    opts: WriterOptions,
    topics: Vec<TopicState>,
    file: Option<OpenFile>,
    closed: Vec<(String, Span)>,
    /// With `reorder_ns`: the held messages by (log time, arrival), and the newest log
    /// time given.
    held: BTreeMap<(u64, u64), Held>,
    arrivals: u64,
    newest_log: u64,
    /// The log time of the last message written, and how many were written older than
    /// it (held longer than `reorder_ns` would have needed).
    last_written: u64,
    out_of_order: u64,
}

/// A message held for ordering.
struct Held {
    topic: TopicId,
    publish_time: u64,
    data: Vec<u8>,
}

impl BagWriter {
    /// Creates the bag directory `dir` (which must not exist yet, as with `ros2 bag
    /// record -o`) and its first MCAP file.
    pub fn create(dir: &Path, opts: WriterOptions) -> Result<Self, BagError> {
        if dir.exists() {
            return Err(BagError::Exists(dir.display().to_string()));
        }
        std::fs::create_dir_all(dir).map_err(|e| BagError::io(dir, e))?;
        let stem = dir
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "bag".to_string());
        let mut w = Self {
            dir: dir.to_path_buf(),
            stem,
            opts,
            topics: Vec::new(),
            file: None,
            closed: Vec::new(),
            held: BTreeMap::new(),
            arrivals: 0,
            newest_log: 0,
            last_written: 0,
            out_of_order: 0,
        };
        w.open_next()?;
        Ok(w)
    }

    /// The bag directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn open_next(&mut self) -> Result<(), BagError> {
        let name = format!("{}_{}.mcap", self.stem, self.closed.len());
        let path = self.dir.join(&name);
        let f = File::create(&path).map_err(|e| BagError::io(&path, e))?;
        let mut options = mcap::WriteOptions::new()
            .profile("ros2")
            .library(self.opts.library.clone())
            .compression(self.opts.compression.mcap())
            .compression_threads(0)
            .chunk_size(Some(self.opts.chunk_size))
            .use_chunks(self.opts.use_chunks)
            .emit_message_indexes(self.opts.use_chunks)
            .calculate_chunk_crcs(self.opts.crcs)
            .calculate_data_section_crc(self.opts.crcs)
            .calculate_summary_section_crc(self.opts.crcs)
            .calculate_attachment_crcs(self.opts.crcs);
        if let Some(level) = self.opts.compression_level {
            options = options.compression_level(level);
        }
        let writer = options
            .create(BufWriter::new(f))
            .map_err(|e| BagError::mcap(&path, e))?;
        for t in &mut self.topics {
            t.channel = None;
        }
        self.file = Some(OpenFile {
            writer,
            path,
            name,
            span: Span::default(),
            since_size_check: 0,
        });
        Ok(())
    }

    /// Adds a topic; its schema and channel are written with its first message.
    pub fn add_topic(&mut self, spec: TopicSpec) -> TopicId {
        self.topics.push(TopicState {
            spec,
            count: 0,
            channel: None,
            sequence: 0,
        });
        TopicId(self.topics.len() - 1)
    }

    /// Replaces the offered QoS of `topic` (e.g. with what discovery says of its
    /// publishers when its first message arrives). Files whose channel for the topic is
    /// already written keep the profiles they were written with.
    pub fn set_offered_qos(&mut self, topic: TopicId, offered: Vec<OfferedQos>) {
        if let Some(t) = self.topics.get_mut(topic.0) {
            t.spec.offered_qos = offered;
        }
    }

    /// Messages accepted so far on `topic` (written, or held for ordering and written by
    /// [`BagWriter::finish`] at the latest).
    pub fn count(&self, topic: TopicId) -> u64 {
        let held = self.held.values().filter(|h| h.topic == topic).count() as u64;
        self.topics.get(topic.0).map_or(0, |t| t.count) + held
    }

    /// Messages accepted so far on all topics.
    pub fn total(&self) -> u64 {
        self.topics.iter().map(|t| t.count).sum::<u64>() + self.held.len() as u64
    }

    /// How many topics were added.
    pub fn topic_count(&self) -> usize {
        self.topics.len()
    }

    /// With `reorder_ns`: messages written older than one written before them.
    pub fn out_of_order(&self) -> u64 {
        self.out_of_order
    }

    /// Writes one serialised message (CDR with its 4-byte encapsulation header).
    /// `log_time` is the receive time, `publish_time` the source stamp [ns since epoch].
    /// With `reorder_ns` it is held until a message `reorder_ns` newer is given.
    pub fn write(
        &mut self,
        topic: TopicId,
        log_time: u64,
        publish_time: u64,
        data: &[u8],
    ) -> Result<(), BagError> {
        let Some(hold) = self.opts.reorder_ns else {
            return self.write_now(topic, log_time, publish_time, data);
        };
        if self.topics.get(topic.0).is_none() {
            return Err(BagError::UnknownTopic(topic.0));
        }
        self.arrivals += 1;
        self.held.insert(
            (log_time, self.arrivals),
            Held {
                topic,
                publish_time,
                data: data.to_vec(),
            },
        );
        self.newest_log = self.newest_log.max(log_time);
        self.release(self.newest_log.saturating_sub(hold))
    }

    /// Writes the held messages logged at or before `upto`, in log-time order.
    fn release(&mut self, upto: u64) -> Result<(), BagError> {
        while let Some(entry) = self.held.first_entry() {
            if entry.key().0 > upto {
                break;
            }
            let ((log_time, _), h) = entry.remove_entry();
            self.write_now(h.topic, log_time, h.publish_time, &h.data)?;
        }
        Ok(())
    }

    fn write_now(
        &mut self,
        topic: TopicId,
        log_time: u64,
        publish_time: u64,
        data: &[u8],
    ) -> Result<(), BagError> {
        if log_time < self.last_written {
            self.out_of_order += 1;
        }
        self.last_written = self.last_written.max(log_time);
        self.split_if_due(log_time)?;
        let t = self
            .topics
            .get_mut(topic.0)
            .ok_or(BagError::UnknownTopic(topic.0))?;
        let Some(f) = self.file.as_mut() else {
            return Err(BagError::Finished);
        };
        let channel = match t.channel {
            Some(c) => c,
            None => {
                let schema = f
                    .writer
                    .add_schema(&t.spec.type_name, "ros2msg", t.spec.definition.as_bytes())
                    .map_err(|e| BagError::mcap(&f.path, e))?;
                let mut meta = BTreeMap::new();
                meta.insert(
                    "offered_qos_profiles".to_string(),
                    qos::to_yaml(&t.spec.offered_qos),
                );
                if !t.spec.type_hash.is_empty() {
                    meta.insert("topic_type_hash".to_string(), t.spec.type_hash.clone());
                }
                let c = f
                    .writer
                    .add_channel(schema, &t.spec.name, "cdr", &meta)
                    .map_err(|e| BagError::mcap(&f.path, e))?;
                t.channel = Some(c);
                c
            }
        };
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: t.sequence,
            log_time,
            publish_time,
        };
        f.writer
            .write_to_known_channel(&header, data)
            .map_err(|e| BagError::mcap(&f.path, e))?;
        t.sequence = t.sequence.wrapping_add(1);
        t.count += 1;
        f.span.add(log_time);
        f.since_size_check += 1;
        Ok(())
    }

    fn split_if_due(&mut self, log_time: u64) -> Result<(), BagError> {
        let Some(f) = self.file.as_mut() else {
            return Ok(());
        };
        if f.span.count == 0 {
            return Ok(());
        }
        let by_time = self.opts.max_file_duration_ns.is_some_and(|d| {
            f.span
                .start
                .is_some_and(|s| log_time.saturating_sub(s) >= d)
        });
        let by_size = match self.opts.max_file_bytes {
            Some(limit) if f.since_size_check >= 64 => {
                f.since_size_check = 0;
                f.writer.flush().map_err(|e| BagError::mcap(&f.path, e))?;
                let len = std::fs::metadata(&f.path)
                    .map_err(|e| BagError::io(&f.path, e))?
                    .len();
                len >= limit
            }
            _ => false,
        };
        if by_time || by_size {
            self.close_file()?;
            self.open_next()?;
        }
        Ok(())
    }

    fn close_file(&mut self) -> Result<(), BagError> {
        if let Some(mut f) = self.file.take() {
            let info = self.info_with(Some((&f.name, &f.span)));
            let mut m = BTreeMap::new();
            m.insert("serialized_metadata".to_string(), info.to_yaml());
            f.writer
                .write_metadata(&mcap::records::Metadata {
                    name: "rosbag2".to_string(),
                    metadata: m,
                })
                .map_err(|e| BagError::mcap(&f.path, e))?;
            f.writer.finish().map_err(|e| BagError::mcap(&f.path, e))?;
            let mut inner = f.writer.into_inner();
            std::io::Write::flush(&mut inner).map_err(|e| BagError::io(&f.path, e))?;
            self.closed.push((f.name, f.span));
        }
        Ok(())
    }

    /// Closes the open chunk and pushes it to the file: what was written survives a kill.
    pub fn flush(&mut self) -> Result<(), BagError> {
        if let Some(f) = self.file.as_mut() {
            f.writer.flush().map_err(|e| BagError::mcap(&f.path, e))?;
        }
        Ok(())
    }

    fn info_with(&self, open: Option<(&String, &Span)>) -> BagInfo {
        let files: Vec<(String, Span)> = self
            .closed
            .iter()
            .cloned()
            .chain(open.map(|(n, s)| (n.clone(), s.clone())))
            .collect();
        let topics = self
            .topics
            .iter()
            .map(|t| (topic_metadata(&t.spec), t.count))
            .collect();
        bag_info(files, topics, self.opts.compression)
    }

    /// Finishes the open file (summary, footer) and writes `metadata.yaml`.
    pub fn finish(mut self) -> Result<BagInfo, BagError> {
        self.release(u64::MAX)?;
        self.close_file()?;
        let info = self.info_with(None);
        info.write(&self.dir)?;
        Ok(info)
    }
}

/// The metadata entry of a topic.
pub fn topic_metadata(spec: &TopicSpec) -> TopicMetadata {
    TopicMetadata {
        name: spec.name.clone(),
        type_name: spec.type_name.clone(),
        serialization_format: "cdr".to_string(),
        offered_qos_profiles: spec.offered_qos.clone(),
        type_description_hash: spec.type_hash.clone(),
    }
}

/// Builds the bag metadata from its files (name and log-time span) and topics (with
/// message counts).
fn bag_info(
    files: Vec<(String, Span)>,
    topics: Vec<(TopicMetadata, u64)>,
    compression: Compression,
) -> BagInfo {
    let mut all = Span::default();
    for (_, s) in &files {
        all.merge(s);
    }
    BagInfo {
        version: crate::metadata::VERSION,
        storage_identifier: "mcap".to_string(),
        duration: all.duration(),
        starting_time: all.starting_time(),
        message_count: all.count,
        topics_with_message_count: topics
            .into_iter()
            .map(|(topic_metadata, message_count)| TopicWithMessageCount {
                topic_metadata,
                message_count,
            })
            .collect(),
        // Chunk compression is inside MCAP, invisible to rosbag2's compression layer.
        compression_format: String::new(),
        compression_mode: String::new(),
        relative_file_paths: files.iter().map(|(n, _)| n.clone()).collect(),
        files: files
            .iter()
            .map(|(n, s)| FileInformation {
                path: n.clone(),
                starting_time: s.starting_time(),
                duration: s.duration(),
                message_count: s.count,
            })
            .collect(),
        custom_data: match compression {
            Compression::None => BTreeMap::new(),
            c => BTreeMap::from([(
                "mcap_chunk_compression".to_string(),
                format!("{c:?}").to_lowercase(),
            )]),
        },
        ros_distro: "jazzy".to_string(),
    }
}

/// Metadata for files recovered from disk (used by [`crate::reindex`]).
pub(crate) fn recovered_info(
    files: Vec<(String, Span)>,
    topics: Vec<(TopicMetadata, u64)>,
) -> BagInfo {
    bag_info(files, topics, Compression::None)
}
