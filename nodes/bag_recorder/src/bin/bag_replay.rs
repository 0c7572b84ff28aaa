//! `bag_replay`: re-runs a node on a bag's recorded inputs, in lockstep with its answers,
//! records what it answers, and compares that with what it answered when the bag was
//! recorded: the deterministic re-run of copper-rs and dora-rs, over real DDS, against the
//! real node binary.
//!
//! ```sh
//! bag_replay BAG -o OUT_BAG --inputs /kinematic_state /cop --outputs /joint_commands
//! ```
//!
//! Step k is the k-th stamp of the first input: every input's recorded message with that
//! stamp is published, and the next step waits until every output has answered it (a
//! message with the same header stamp). Step 0 is published again every 0.2 s until it is
//! answered (within `--handshake-timeout`, 30 s), as the simulator's handshake does (the
//! node's readers may match late).
//!
//! Prints, per output, the steps compared, how many are bit-identical, and the first that
//! differs with how (a `JointState` field by field). Exit status: 0 every answer
//! bit-identical; 3 some differ or are missing; 2 bad options or bag; 1 the node did not
//! answer a step within `--timeout`, or a DDS failure.
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

use anyhow::Context;
use clap::Parser;
use dds_link::{usage, Poller, RawPayload, RawReader, RawWriter, RosNode};
use node_runtime::{CommonArgs, Shutdown};
use rosbag::replay::{difference, header_stamp_ns, load_recorded, Recorded};
use rosbag::{BagWriter, TopicSpec, WriterOptions};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};

node_runtime::parameters! {
    /// The replayer has no ROS parameters of its own; its options are command-line flags.
    pub struct ReplayParams {}
}

/// Re-runs a node on a bag's inputs and compares its outputs with the recorded ones.
#[derive(Parser, Debug)]
#[command(name = "bag_replay", version, about)]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
    /// The recorded bag (a rosbag2 directory or one `.mcap` file).
    bag: PathBuf,
    /// Where to record the node's answers (a new rosbag2 directory).
    #[arg(short = 'o', long, value_name = "DIR")]
    output: PathBuf,
    /// The node's input topics; the first one's stamps are the steps.
    #[arg(long, num_args = 1.., required = true, value_name = "TOPIC")]
    inputs: Vec<String>,
    /// The node's output topics, each answering every step.
    #[arg(long, num_args = 1.., required = true, value_name = "TOPIC")]
    outputs: Vec<String>,
    /// How long the node may take to answer one step [s].
    #[arg(long, default_value_t = 10.0, value_name = "SECONDS")]
    timeout: f64,
    /// How long step 0 may take, discovery included [s] (as the simulator's
    /// handshake_timeout: a participant's first announcements can be lost on a busy
    /// machine, and the next come seconds later).
    #[arg(long, default_value_t = 30.0, value_name = "SECONDS")]
    handshake_timeout: f64,
    /// Replay only the first N steps (0: all).
    #[arg(long, default_value_t = 0, value_name = "N")]
    steps: usize,
}

/// One output topic during the replay.
struct Output {
    reader: RawReader,
    /// The stamp → the first answer this replay got.
    got: BTreeMap<u64, Vec<u8>>,
    repeated: u64,
    bag_topic: rosbag::TopicId,
}

/// Per output, what the comparison found.
#[derive(Debug, Default)]
struct Verdict {
    compared: u64,
    identical: u64,
    missing: u64,
    first: Option<(u64, String)>,
}

fn replay(cli: Cli, mut node: RosNode, shutdown: Shutdown) -> anyhow::Result<u8> {
    for (flag, v) in [
        ("--timeout", cli.timeout),
        ("--handshake-timeout", cli.handshake_timeout),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(usage(format!("{flag} {v}: expected seconds above 0")));
        }
    }
    let rec: Recorded =
        load_recorded(&cli.bag, &cli.inputs, &cli.outputs).map_err(|e| usage(e.to_string()))?;
    for w in &rec.warnings {
        log::warn!("{w}");
    }
    let steps = if cli.steps > 0 {
        rec.steps.len().min(cli.steps)
    } else {
        rec.steps.len()
    };
    log::info!(
        "{} steps of {} from {}; expecting answers on {}",
        steps,
        cli.inputs.join(", "),
        cli.bag.display(),
        cli.outputs.join(", ")
    );
    let writers: Vec<RawWriter> = rec
        .inputs
        .iter()
        .map(|t| {
            let qos = dds_link::qos::playback(t.qos.reliable, t.qos.transient_local);
            RawWriter::new(&mut node, &t.name, &t.type_name, qos)
        })
        .collect::<Result<_, _>>()?;
    let mut bag = BagWriter::create(&cli.output, WriterOptions::default())
        .map_err(|e| usage(e.to_string()))?;
    let mut poller = Poller::new()?;
    let mut outputs = Vec::new();
    for (i, t) in rec.outputs.iter().enumerate() {
        let qos = dds_link::qos::default_qos().with_depth(dds_link::qos::LOOP_DEPTH);
        let mut reader = RawReader::new(&mut node, &t.name, &t.type_name, qos)?;
        poller.register(reader.source(), i)?;
        let bag_topic = bag.add_topic(TopicSpec {
            name: t.name.clone(),
            type_name: t.type_name.clone(),
            definition: t.definition.clone(),
            type_hash: t.type_hash.clone(),
            offered_qos: Vec::new(),
        });
        outputs.push(Output {
            reader,
            got: BTreeMap::new(),
            repeated: 0,
            bag_topic,
        });
    }
    let publish = |step: &rosbag::replay::Step| -> anyhow::Result<()> {
        for (i, data) in &step.inputs {
            if let Some(w) = writers.get(*i) {
                w.write(RawPayload::from_recorded(data)?)?;
            }
        }
        Ok(())
    };
    let started = Instant::now();
    for (k, step) in rec.steps.iter().take(steps).enumerate() {
        publish(step)?;
        let asked = Instant::now();
        let (limit, flag) = if k == 0 {
            (cli.handshake_timeout, "--handshake-timeout")
        } else {
            (cli.timeout, "--timeout")
        };
        let timeout = Duration::from_secs_f64(limit);
        let mut resent = asked;
        loop {
            if shutdown.requested() {
                log::warn!("stopped by a signal at step {k}");
                bag.finish()?;
                return Ok(1);
            }
            for o in outputs.iter_mut() {
                while let Some(r) = o.reader.take()? {
                    let data = r.sample.data;
                    let Some(s) = header_stamp_ns(&data) else {
                        log::warn!(
                            "{}: an answer without a readable header stamp",
                            o.reader.dds_topic
                        );
                        continue;
                    };
                    bag.write(o.bag_topic, r.receive_ns, r.source_ns, &data)?;
                    match o.got.entry(s) {
                        std::collections::btree_map::Entry::Vacant(e) => {
                            e.insert(data);
                        }
                        std::collections::btree_map::Entry::Occupied(_) => o.repeated += 1,
                    }
                }
            }
            if outputs.iter().all(|o| o.got.contains_key(&step.stamp_ns)) {
                if k == 0 {
                    log::info!(
                        "step 0 answered: handshake took {:.3} s",
                        asked.elapsed().as_secs_f64()
                    );
                }
                break;
            }
            let now = Instant::now();
            if now.duration_since(asked) > timeout {
                bag.finish()?;
                let missing: Vec<&str> = outputs
                    .iter()
                    .filter(|o| !o.got.contains_key(&step.stamp_ns))
                    .map(|o| o.reader.dds_topic.as_str())
                    .collect();
                anyhow::bail!(
                    "step {k} (stamp {:.9} s): no answer on {} within {limit} s ({flag})",
                    step.stamp_ns as f64 * 1e-9,
                    missing.join(", "),
                );
            }
            // The handshake: step 0 again until the node's readers have matched ours.
            if k == 0 && now.duration_since(resent) > Duration::from_millis(200) {
                publish(step)?;
                resent = now;
            }
            poller.wait(Duration::from_millis(5))?;
        }
    }
    let wall = started.elapsed().as_secs_f64();
    bag.finish().context("the output bag")?;
    // The comparison, per output, over the replayed steps.
    let mut differ = false;
    for (i, (o, (t, recorded))) in outputs
        .iter()
        .zip(rec.outputs.iter().zip(&rec.answers))
        .enumerate()
    {
        let mut v = Verdict::default();
        for step in rec.steps.iter().take(steps) {
            let Some(want) = recorded.get(&step.stamp_ns) else {
                continue; // not answered in the recording either
            };
            v.compared += 1;
            match o.got.get(&step.stamp_ns) {
                None => {
                    v.missing += 1;
                    v.first
                        .get_or_insert((step.stamp_ns, "no answer in the replay".into()));
                }
                Some(got) => match difference(&t.type_name, want, got) {
                    None => v.identical += 1,
                    Some(d) => {
                        v.first.get_or_insert((step.stamp_ns, d));
                    }
                },
            }
        }
        differ |= v.identical != v.compared || v.compared == 0;
        let again = rec.repeated.get(i).copied().unwrap_or(0);
        if o.repeated > 0 || again > 0 {
            log::info!(
                "{}: answers to a step already answered (a re-sent step 0): {} in the recording, {} in the replay",
                t.name,
                again,
                o.repeated
            );
        }
        println!(
            "{}: {} of {} steps bit-identical{}",
            t.name,
            v.identical,
            v.compared,
            match &v.first {
                None => String::new(),
                Some((s, d)) =>
                    format!("; first difference at stamp {:.9} s: {d}", *s as f64 * 1e-9),
            }
        );
    }
    log::info!(
        "replayed {steps} steps in {wall:.3} s ({:.0} steps/s); answers recorded in {}",
        steps as f64 / wall.max(1e-9),
        cli.output.display()
    );
    Ok(if differ { 3 } else { 0 })
}

fn main() -> std::process::ExitCode {
    dds_link::run_node::<Cli, ReplayParams>(
        "bag_replay",
        |c| &c.common,
        |cli, _cfg, node, sd| replay(cli, node, sd),
    )
}
