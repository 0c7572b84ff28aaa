//! `cop_estimator`: subscribes to `load_cells`, publishes `cop` (balance_msgs/CenterOfPressure)
//! with the same stamp. Invalid input (NaN/Inf, out-of-range, missing or unknown cells, no
//! contact) gives `valid: false` and a reason, never a number; when `load_cells` stops for
//! `stale_timeout`, one invalid CoP saying so is published, stamped with the last sample
//! (consumers keep that sample's valid CoP: `balance_msgs::cop_replaces`).
// Outside data (samples, files, command lines) is never indexed unchecked (#20): clippy's
// indexing_slicing is an error in this crate's code; its tests may index.
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

use balance_core::cop::CopEstimator;
use balance_msgs::{CenterOfPressure, Header, LoadCellArray, Time};
use clap::Parser;
use cop_estimator::{cop_message, estimator, invalid, CopParams};
use dds_link::{qos::loop_qos, usage, Input, NodeTask, Poller, Publisher, RosNode};
use node_runtime::logging::Repeated;
use node_runtime::{CommonArgs, NodeConfig, NodeParameters, NodeStats, ParamSet, Shutdown};
use std::time::{Duration, Instant};

/// Load-cell CoP estimator.
#[derive(Parser, Debug)]
#[command(name = "cop_estimator", version, about)]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
}

/// The estimator between the driver's wake-ups: one CoP per load_cells sample, and one
/// stale notice per silence.
struct CopTask {
    p: CopParams,
    est: CopEstimator,
    sub: Input<LoadCellArray>,
    publ: Publisher<CenterOfPressure>,
    stats: NodeStats,
    scratch: Vec<Option<f64>>,
    last_rx: Option<Instant>,
    /// The stamp of the last sample a stale notice was sent after.
    noticed: Option<Time>,
    last_stamp: Time,
    errors: Repeated,
    stale: Duration,
}

impl NodeTask for CopTask {
    fn register(&mut self, poller: &mut Poller) -> std::io::Result<()> {
        poller.register(&mut self.sub.sub, 0)
    }

    /// Thresholds and the stale timeout set at run time apply from the next message.
    fn parameters(&mut self, set: &ParamSet, changed: &[String]) {
        match CopParams::from_set(set)
            .map_err(|e| e.to_string())
            .and_then(|n| Ok((estimator(&n)?, n)))
        {
            Ok((e, n)) => {
                (self.est, self.p) = (e, n);
                self.stale = Duration::from_secs_f64(self.p.stale_timeout);
                log::info!("parameters changed at run time: {}", changed.join(", "));
            }
            Err(e) => log::error!("parameters set at run time cannot be used: {e:#}"),
        }
    }

    fn wake(&mut self) -> anyhow::Result<()> {
        while let Some(t) = self.sub.take() {
            let t0 = Instant::now();
            let msg = t.msg;
            self.last_rx = Some(Instant::now());
            self.last_stamp = msg.header.stamp.clone();
            let header = Header {
                stamp: msg.header.stamp.clone(),
                frame_id: self.p.frame_id.clone(),
            };
            let (out, error) = cop_message(&self.est, &msg, header, &mut self.scratch);
            if let Some(e) = error {
                if let Some(n) = self.errors.hit() {
                    log::warn!("invalid CoP ({n} so far): {e}");
                }
                self.stats.add("invalid", 1);
            }
            dds_link::publish(&self.publ, out, "cop")?;
            self.stats.record("compute", t0.elapsed().as_nanos() as u64);
        }
        if let Some(t) = self.last_rx {
            // One notice per silence: repeated ones would only crowd the reliable writer's
            // keep-last history, where a stalled reader may still miss the valid sample.
            if t.elapsed() > self.stale && self.noticed.as_ref() != Some(&self.last_stamp) {
                self.noticed = Some(self.last_stamp.clone());
                let reason = format!(
                    "no load_cells for {:.3} s (stale_timeout {} s)",
                    t.elapsed().as_secs_f64(),
                    self.p.stale_timeout
                );
                log::warn!("{reason}");
                let header = Header {
                    stamp: self.last_stamp.clone(),
                    frame_id: self.p.frame_id.clone(),
                };
                let notice = invalid(header, reason, &self.est.feet);
                dds_link::publish(&self.publ, notice, "cop")?;
            }
        }
        Ok(())
    }
}

fn run(cfg: NodeConfig<CopParams>, mut node: RosNode, shutdown: Shutdown) -> anyhow::Result<u8> {
    let p = cfg.params.clone();
    let est = estimator(&p).map_err(usage)?;
    let lq = loop_qos(p.loop_qos);
    let sub = Input::new(
        node.subscription::<LoadCellArray>("load_cells", lq.clone())?,
        "load_cells",
    );
    let publ = node.publisher::<CenterOfPressure>("cop", loop_qos(p.loop_qos))?;
    log::info!("{} cells on feet {:?}", est.cells.len(), est.feet);
    let mut task = CopTask {
        stale: Duration::from_secs_f64(p.stale_timeout),
        p,
        est,
        sub,
        publ,
        stats: NodeStats::new(&["compute"], &["invalid", "decode_errors", "refused"]),
        scratch: Vec::new(),
        last_rx: None,
        noticed: None,
        last_stamp: Time::default(),
        errors: Repeated::default(),
    };
    let spun = dds_link::spin(
        &mut node,
        &cfg,
        &shutdown,
        Duration::from_millis(2),
        &mut task,
    )?;
    let CopTask {
        mut stats,
        sub,
        publ,
        ..
    } = task;
    stats.add("decode_errors", sub.decode_errors());
    stats.include(&[], &spun.allocations.counters());
    stats.add("refused", sub.refused());
    stats.finish_with_input(
        "cop_estimator",
        &sub.latency,
        "load_cells_latency",
        cfg.common.stats.as_deref(),
    );
    // Readers and writers before the node: dropped after it, each found rustdds's event
    // loop gone and logged an error at every clean exit.
    drop((sub, publ));
    drop(node);
    Ok(0)
}

/// Allocations counted per thread, so that the loop reports what it allocates at exit
/// (`node_runtime::alloc_count`).
#[global_allocator]
static ALLOCATOR: node_runtime::alloc_count::CountingAllocator =
    node_runtime::alloc_count::CountingAllocator;

fn main() -> std::process::ExitCode {
    dds_link::run_node::<Cli, CopParams>(
        "cop_estimator",
        |c| &c.common,
        |_c, cfg, node, sd| run(cfg, node, sd),
    )
}
