//! The recording loop: one raw reader per topic, every sample written as received.

use crate::log_clock::LogClock;
use crate::topics;
use crate::Cli;
use dds_link::{offered_on, usage, OfferedPolicies, Poller, RawReader, RosNode};
use node_runtime::Shutdown;
use rosbag::qos::{Durability, History, Liveliness, OfferedQos, QosDuration, Reliability};
use rosbag::{
    BagWriter, Compression, StoragePreset, TopicId, TopicSpec, WriterOptions, WriterThread,
};
use std::time::{Duration, Instant};

fn duration(ns: Option<i64>) -> QosDuration {
    QosDuration::from_std(ns.map(|n| Duration::from_nanos(n.max(0) as u64)))
}

/// What rosbag2 stores for a publisher found in discovery (history is not announced).
fn offered(p: &OfferedPolicies) -> OfferedQos {
    OfferedQos {
        history: History::Unknown,
        depth: 0,
        reliability: if p.reliable {
            Reliability::Reliable
        } else {
            Reliability::BestEffort
        },
        durability: if p.transient_local {
            Durability::TransientLocal
        } else {
            Durability::Volatile
        },
        deadline: duration(p.deadline_ns),
        lifespan: duration(p.lifespan_ns),
        liveliness: if p.liveliness_manual_by_topic {
            Liveliness::ManualByTopic
        } else {
            Liveliness::Automatic
        },
        liveliness_lease_duration: duration(p.lease_ns),
        avoid_ros_namespace_conventions: false,
    }
}

/// The profile of a suite publisher, before discovery has told us more.
fn from_profile(q: &dds_link::Qos) -> OfferedQos {
    let depth = q.depth().map_or(0, |d| d as u32);
    let reliability = if q.is_reliable() {
        Reliability::Reliable
    } else {
        Reliability::BestEffort
    };
    let durability = if q.is_transient_local() {
        Durability::TransientLocal
    } else {
        Durability::Volatile
    };
    OfferedQos::keep_last(depth, reliability, durability)
}

/// The reader's QoS, chosen when the first publishers are discovered, as rosbag2 does:
/// reliable if every publisher offers reliable, else best-effort (which matches both);
/// volatile; a deep history, so that a slow disk write does not make it drop samples.
fn reader_qos(offered: &[OfferedPolicies]) -> dds_link::Qos {
    let q = if !offered.is_empty() && offered.iter().all(|o| o.reliable) {
        dds_link::qos::default_qos()
    } else {
        dds_link::qos::sensor_data()
    };
    q.with_depth(10_000)
}

struct Recorded {
    name: String,
    type_name: &'static str,
    /// Created when the topic's first publisher is discovered.
    reader: Option<RawReader>,
    id: TopicId,
    received: u64,
    /// Samples its publishers sent that did not arrive, and whether it was recorded
    /// reliably (a loss there is one the recorder should not have had).
    gaps: crate::gaps::SequenceGaps,
    reliable: bool,
}

fn options(cli: &Cli) -> anyhow::Result<WriterOptions> {
    let compression = Compression::parse(&cli.compression).ok_or_else(|| {
        usage(format!(
            "--compression `{}`: expected none, zstd or lz4",
            cli.compression
        ))
    })?;
    if !(cli.max_bag_duration.is_finite() && cli.max_bag_duration >= 0.0) {
        return Err(usage(format!(
            "--max-bag-duration {}: expected a number of seconds >= 0",
            cli.max_bag_duration
        )));
    }
    if !(cli.flush_interval.is_finite() && cli.flush_interval > 0.0) {
        return Err(usage(format!(
            "--flush-interval {}: expected a number of seconds > 0",
            cli.flush_interval
        )));
    }
    let preset = StoragePreset::parse(&cli.storage_preset_profile).ok_or_else(|| {
        usage(format!(
            "--storage-preset-profile `{}`: expected none, fastwrite, zstd_fast or zstd_small",
            cli.storage_preset_profile
        ))
    })?;
    if preset != StoragePreset::None && compression != Compression::None {
        return Err(usage(format!(
            "--compression {} with --storage-preset-profile {}: the preset sets the compression; give one of them",
            cli.compression, cli.storage_preset_profile
        )));
    }
    Ok(preset.apply(WriterOptions {
        compression,
        max_file_bytes: (cli.max_bag_size > 0).then_some(cli.max_bag_size),
        max_file_duration_ns: (cli.max_bag_duration > 0.0)
            .then_some((cli.max_bag_duration * 1e9) as u64),
        ..Default::default()
    }))
}

/// After SIGINT/SIGTERM the recorder keeps taking samples until none has come for this
/// long: the publishers stopped just before it (experiment.sh stops the recorder last), and
/// their last samples may still be in flight or being repaired.
const DRAIN_QUIET: Duration = Duration::from_millis(200);
/// The longest the drain lasts, also when a publisher goes on publishing.
const DRAIN_MAX: Duration = Duration::from_secs(2);

/// Records until SIGINT/SIGTERM (then drains, see [`DRAIN_QUIET`]); returns the exit code.
pub fn run(
    cli: Cli,
    use_sim_time: bool,
    mut node: RosNode,
    shutdown: Shutdown,
) -> anyhow::Result<u8> {
    let opts = options(&cli)?;
    let overrides = match &cli.qos_profile_overrides_path {
        Some(p) => rosbag::qos::read_overrides(p).map_err(|e| usage(e.to_string()))?,
        None => Default::default(),
    };
    for (topic, o) in &overrides {
        let ignored = o.ignored();
        if !ignored.is_empty() {
            log::warn!(
                "QoS override of {topic}: {} not applied (only reliability, durability and history are)",
                ignored.join(", ")
            );
        }
    }
    let mut overrides_used = std::collections::BTreeSet::new();
    let filter = topics::Filter::new(
        cli.all,
        cli.regex.as_deref(),
        cli.exclude_regex.as_deref(),
        &cli.exclude_topics,
    )
    .map_err(usage)?;
    // With --all or --regex the fixed list is only what --topics names.
    let choices = if filter.discovers() && cli.topics.is_empty() {
        Vec::new()
    } else {
        topics::choose(&cli.topics).map_err(usage)?
    };
    let mut choices_kept = Vec::new();
    for c in choices {
        if filter.excludes(&node.resolve(&c.name)?) {
            log::info!("{}: excluded", c.name);
        } else {
            choices_kept.push(c);
        }
    }
    let choices = choices_kept;
    let mut clock = LogClock::new(use_sim_time, &node.resolve("/clock")?);
    if let Some(topic) = clock.follows() {
        let names = choices
            .iter()
            .map(|c| node.resolve(&c.name))
            .collect::<Result<Vec<_>, _>>()?;
        if !names.iter().any(|n| n == topic) && !filter.wants(topic) {
            return Err(usage(format!(
                "use_sim_time: true takes log times from {topic}, which is not among the recorded topics {names:?}"
            )));
        }
    }
    // The files are written on a thread of their own (rosbag::thread: a slow disk or
    // compressor must not stop the recorder from taking samples).
    let mut writer = WriterThread::spawn(
        BagWriter::create(&cli.output, opts)
            .map_err(|e| usage(format!("cannot create the bag: {e}")))?,
    )?;
    let mut poller = Poller::new()?;
    let mut recorded = Vec::new();
    for c in &choices {
        let full = node.resolve(&c.name)?;
        let id = writer.add_topic(TopicSpec {
            name: full.clone(),
            type_name: c.ty.name.to_string(),
            definition: (c.ty.definition)(),
            type_hash: (c.ty.hash)(),
            offered_qos: c.publisher_qos.iter().map(from_profile).collect(),
        })?;
        recorded.push(Recorded {
            name: full,
            type_name: c.ty.name,
            reader: None,
            id,
            received: 0,
            gaps: Default::default(),
            reliable: false,
        });
    }
    if let Some(topic) = clock.follows() {
        // The clock is taken first in every round, so that it is known when the samples
        // it dates are written.
        if let Some(i) = recorded.iter().position(|r| r.name == topic) {
            if let Some(first) = recorded.get_mut(..=i) {
                first.rotate_right(1);
            }
        }
        log::info!("use_sim_time: log times follow {topic}");
    }
    log::info!(
        "recording {} topics{} to {}",
        recorded.len(),
        if filter.discovers() {
            " and those discovery finds"
        } else {
            ""
        },
        writer.dir().display()
    );
    // Discovered topics left out for a type this recorder does not know (said once).
    let mut unknown_type: Vec<(String, String)> = Vec::new();
    let mut last_scan: Option<Instant> = None;
    let flush_every = Duration::from_secs_f64(cli.flush_interval);
    let mut last_flush = Instant::now();
    let mut failure: Option<String> = None;
    let mut last_discovery: Option<Instant> = None;
    let mut stop_asked: Option<Instant> = None;
    let mut last_sample = Instant::now();
    loop {
        // With --all or --regex: topics that appeared since the last look.
        if filter.discovers()
            && stop_asked.is_none()
            && last_scan.is_none_or(|t| t.elapsed() >= Duration::from_millis(100))
        {
            last_scan = Some(Instant::now());
            for (name, ty) in dds_link::discovered_topics(&node) {
                if recorded.iter().any(|r| r.name == name)
                    || unknown_type.iter().any(|(n, t)| *n == name && *t == ty)
                    || !filter.wants(&name)
                {
                    continue;
                }
                let Some(info) = balance_msgs::catalogue::find(&ty) else {
                    log::warn!(
                        "{name}: not recorded: its type {ty} is not one this recorder knows"
                    );
                    unknown_type.push((name, ty));
                    continue;
                };
                let id = writer.add_topic(TopicSpec {
                    name: name.clone(),
                    type_name: info.name.to_string(),
                    definition: (info.definition)(),
                    type_hash: (info.hash)(),
                    offered_qos: topics::suite_qos(&name, info.name)
                        .iter()
                        .map(from_profile)
                        .collect(),
                })?;
                log::info!("discovered {name} ({ty}): recording it");
                let is_clock = clock.follows() == Some(name.as_str());
                recorded.push(Recorded {
                    name,
                    type_name: info.name,
                    reader: None,
                    id,
                    received: 0,
                    gaps: Default::default(),
                    reliable: false,
                });
                if is_clock {
                    // The clock is taken first in every round (see above).
                    recorded.rotate_right(1);
                }
                // Subscribed below, in this round.
                last_discovery = None;
            }
        }
        // Subscribe to each topic once its publishers show up, with their QoS.
        if last_discovery.is_none_or(|t| t.elapsed() >= Duration::from_millis(20))
            && recorded.iter().any(|r| r.reader.is_none())
        {
            last_discovery = Some(Instant::now());
            for (i, r) in recorded
                .iter_mut()
                .enumerate()
                .filter(|(_, r)| r.reader.is_none())
            {
                let found = offered_on(&node, &r.name);
                if found.is_empty() {
                    continue;
                }
                let mut qos = reader_qos(&found);
                let overridden = overrides.get(&r.name).map(|o| {
                    qos = qos
                        .clone()
                        .overridden(o.reliable(), o.transient_local(), o.history());
                    overrides_used.insert(r.name.clone());
                    format!("; QoS from the overrides file: {}", qos.describe())
                });
                r.reliable = qos.is_reliable();
                let mut reader = RawReader::new(&mut node, &r.name, r.type_name, qos)?;
                poller.register(reader.source(), i)?;
                writer.set_offered_qos(r.id, found.iter().map(offered).collect())?;
                log::info!(
                    "publisher found on {} ({} in discovery, {}): subscribed{}",
                    r.name,
                    found.len(),
                    if found.iter().all(|o| o.reliable) {
                        "reliable"
                    } else {
                        "best-effort"
                    },
                    overridden.unwrap_or_default()
                );
                r.reader = Some(reader);
            }
        }
        if shutdown.requested() && stop_asked.is_none() {
            stop_asked = Some(Instant::now());
        }
        poller.wait(Duration::from_millis(5))?;
        let mut got_any = false;
        'topics: for r in &mut recorded {
            let Some(reader) = &r.reader else { continue };
            loop {
                let got = match reader.take() {
                    Ok(Some(s)) => s,
                    Ok(None) => break,
                    Err(e) => {
                        log::warn!("{}: cannot take a sample: {e}", r.name);
                        break;
                    }
                };
                r.received += 1;
                r.gaps.observe(got.writer, got.sequence);
                got_any = true;
                clock.observe(&r.name, got.receive_ns, &got.sample.data);
                let log_time = clock.log_time(got.receive_ns);
                if let Err(e) = writer.write(r.id, log_time, got.source_ns, got.sample.data) {
                    failure = Some(format!("{}: {e}", r.name));
                    break 'topics;
                }
            }
        }
        if got_any {
            last_sample = Instant::now();
        }
        if failure.is_some() {
            break;
        }
        // Asked to stop: what is still on its way (in the socket, or being resent to us
        // after a loss) is taken until the topics are quiet, within a bound.
        if let Some(asked) = stop_asked {
            if last_sample.elapsed() >= DRAIN_QUIET || asked.elapsed() >= DRAIN_MAX {
                break;
            }
        }
        if last_flush.elapsed() >= flush_every {
            last_flush = Instant::now();
            if let Err(e) = writer.flush() {
                failure = Some(e.to_string());
                break;
            }
        }
    }
    for topic in overrides.keys().filter(|t| !overrides_used.contains(*t)) {
        log::warn!("QoS override of {topic}: no such topic was subscribed to");
    }
    let dir = writer.dir().to_path_buf();
    let finished = writer.finish();
    if let Ok(f) = &finished {
        if f.out_of_order > 0 {
            log::warn!(
                "{} messages written out of log-time order (held 100 ms, they came later)",
                f.out_of_order
            );
        }
    }
    let counts: Vec<(&Recorded, u64)> = recorded
        .iter()
        .map(|r| {
            let written = finished
                .as_ref()
                .ok()
                .and_then(|f| f.counts.get(r.id.index()).copied())
                .unwrap_or(0);
            (r, written)
        })
        .collect();
    let (received, written) = counts
        .iter()
        .fold((0, 0), |(a, b), (r, w)| (a + r.received, b + w));
    let (mut missing, mut missing_reliable) = (0, 0);
    for (r, w) in &counts {
        let m = r.gaps.missing();
        missing += m;
        if m == 0 {
            log::info!("{}: received {}, written {w}", r.name, r.received);
        } else if r.reliable {
            missing_reliable += m;
            log::warn!(
                "{}: received {}, written {w}; {m} its publishers sent never arrived (reliable: their writers no longer held them when asked again)",
                r.name, r.received
            );
        } else {
            log::info!(
                "{}: received {}, written {w}; {m} its publishers sent never arrived (best-effort: lost on the way)",
                r.name, r.received
            );
        }
    }
    println!(
        "bag_recorder: received {received}, written {written} messages in {}; {missing} sent never arrived ({missing_reliable} on reliable topics)",
        dir.display()
    );
    match (failure, finished) {
        (None, Ok(_)) => Ok(0),
        (Some(f), _) => {
            log::error!("recording stopped: {f}");
            Ok(1)
        }
        (None, Err(e)) => {
            log::error!("cannot finish the bag: {e}");
            Ok(1)
        }
    }
}
