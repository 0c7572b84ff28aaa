//! `bag_recorder`: records topics of the running graph into a rosbag2 directory (MCAP
//! storage), like `ros2 bag record -s mcap`. Samples are stored as received (CDR bytes),
//! log time = receive time (with `use_sim_time: true`, the newest `/clock`), publish time = the publisher's source timestamp.
//!
//! SIGINT/SIGTERM: the last chunk is flushed, the files are finished and metadata.yaml is
//! written; the recorder prints messages received and written per topic and exits 0.
//! Killed: every chunk flushed before the kill (at most `--flush-interval` old) stays
//! readable and `bag_reindex` rebuilds the metadata. Bad options, an existing or
//! unwritable output directory, or a topic of unknown type: exit 2 before recording.
// Outside data (samples, files, command lines) is never indexed unchecked (#20): clippy's
// indexing_slicing is an error in this crate's code; its tests may index.
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

mod gaps;
mod log_clock;
mod recording;
mod topics;

use clap::Parser;
use node_runtime::CommonArgs;
use std::path::PathBuf;

node_runtime::parameters! {
    /// The recorder has no ROS parameters of its own; its options are command-line flags.
    pub struct RecorderParams {}
}

/// rosbag2 (MCAP) recorder.
#[derive(Parser, Debug)]
#[command(name = "bag_recorder", version, about)]
pub struct Cli {
    #[command(flatten)]
    common: CommonArgs,
    /// Output bag directory; must not exist yet.
    #[arg(short = 'o', long, value_name = "DIR")]
    output: PathBuf,
    /// Topics to record: a suite topic name, or NAME:pkg/msg/Type for any other topic of
    /// a known type. Default (without --all or --regex): every topic the suite publishes.
    #[arg(long, num_args = 1.., value_name = "TOPIC")]
    topics: Vec<String>,
    /// Also every topic discovery finds on the domain, now or later (of a type this
    /// recorder knows; others are named and left out), as `ros2 bag record --all`.
    #[arg(short = 'a', long, conflicts_with = "regex")]
    all: bool,
    /// Also every topic whose name matches this regular expression, now or later.
    #[arg(short = 'e', long, value_name = "REGEX")]
    regex: Option<String>,
    /// Leave out the topics whose names match this regular expression.
    #[arg(long, value_name = "REGEX")]
    exclude_regex: Option<String>,
    /// Leave out these topics.
    #[arg(long, num_args = 1.., value_name = "TOPIC")]
    exclude_topics: Vec<String>,
    /// The subscriptions' QoS per topic, as `ros2 bag record --qos-profile-overrides-path`
    /// (YAML: topic → reliability, durability, history, depth).
    #[arg(long, value_name = "FILE")]
    qos_profile_overrides_path: Option<PathBuf>,
    /// Chunk compression: none, zstd or lz4.
    #[arg(long, default_value = "none")]
    compression: String,
    /// rosbag2_storage_mcap's presets: none, fastwrite (no chunks, no CRCs), zstd_fast
    /// (zstd at its fastest, no CRCs), zstd_small (4 MiB zstd chunks at its smallest).
    #[arg(long, default_value = "none", value_name = "PRESET")]
    storage_preset_profile: String,
    /// Split into a new file when the current one reaches this many bytes (0: never).
    #[arg(long, default_value_t = 0, value_name = "BYTES")]
    max_bag_size: u64,
    /// Split into a new file after this many seconds of recording (0: never).
    #[arg(long, default_value_t = 0.0, value_name = "SECONDS")]
    max_bag_duration: f64,
    /// Log times from `/clock` instead of the receive time, as `ros2 bag record
    /// --use-sim-time` (the same as `-p use_sim_time:=true`).
    #[arg(long)]
    use_sim_time: bool,
    /// Push the open chunk to disk at least this often [s]: the most a kill can lose.
    #[arg(long, default_value_t = 0.5, value_name = "SECONDS")]
    flush_interval: f64,
}

fn main() -> std::process::ExitCode {
    dds_link::run_node::<Cli, RecorderParams>(
        "bag_recorder",
        |c| &c.common,
        |cli, cfg, node, sd| {
            let sim = cli.use_sim_time || cfg.use_sim_time;
            recording::run(cli, sim, node, sd)
        },
    )
}
