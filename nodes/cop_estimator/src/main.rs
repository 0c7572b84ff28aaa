//! `cop_estimator`: subscribes to `load_cells`, publishes `cop` (balance_msgs/CenterOfPressure)
//! with the same stamp. Invalid input (NaN/Inf, out-of-range, missing or unknown cells, no
//! contact) gives `valid: false` and a reason, never a number; when `load_cells` stops for
//! `stale_timeout`, one invalid CoP saying so is published, stamped with the last sample
//! (consumers keep that sample's valid CoP: `balance_msgs::cop_replaces`).
// Outside data (samples, files, command lines) is never indexed unchecked (#20): clippy's
// indexing_slicing is an error in this crate's code; its tests may index.
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

use balance_core::cop::{CellConfig, CopEstimator};
use balance_msgs::{CenterOfPressure, Header, LoadCellArray, Point, Time};
use clap::Parser;
use dds_link::{qos::loop_qos, usage, Input, NodeTask, Poller, Publisher, RosNode};
use node_runtime::logging::Repeated;
use node_runtime::{
    CommonArgs, LoopQos, NodeConfig, NodeParameters, NodeStats, ParamSet, Range, Shutdown,
};
use std::time::{Duration, Instant};

node_runtime::parameters! {
    /// Parameters of the CoP estimator.
    pub struct CopParams {
        /// The load cells: the `cells.*` parameters.
        cells: group CopCellsParams;
        /// A foot is in contact above this normal force [N].
        contact_threshold: f64 = 1.0, Range::float(0.0, 1e5), dynamic;
        /// Plausible force range per cell [N]; readings outside are rejected.
        min_force: f64 = -50.0, Range::float(-1e6, 0.0), dynamic;
        /// Upper end of the plausible range [N].
        max_force: f64 = 2000.0, Range::float(0.0, 1e6), dynamic;
        /// Publish one invalid CoP when no load_cells arrived for this long [s] (wall time).
        stale_timeout: f64 = 0.05, Range::float(0.001, 60.0), dynamic;
        /// QoS of the 1 kHz loop topics: reliable (lockstep needs it) or sensor_data (best-effort, for realtime).
        loop_qos: LoopQos = LoopQos::Reliable, Range::OneOf(LoopQos::NAMES), fixed;
        /// frame_id of the CoP.
        frame_id: String = "foot".to_string(), Range::Any, fixed;
    }
}

node_runtime::parameters! {
    /// cop_estimator: the `cells.*` parameters.
    pub struct CopCellsParams {
        /// Load cell names, as in the load_cells message.
        names: Vec<String> = vec!["heel".to_string(), "toe".to_string()], Range::Any, fixed;
        /// The foot each cell belongs to (same length as cells.names).
        feet: Vec<String> = vec!["foot".to_string(), "foot".to_string()], Range::Any, fixed;
        /// Cell x positions in the CoP frame [m], positive toward the toe.
        x: Vec<f64> = vec![-0.06, 0.06], Range::float(-10.0, 10.0), fixed;
        /// Cell y positions [m], positive to the left.
        y: Vec<f64> = vec![0.0, 0.0], Range::float(-10.0, 10.0), fixed;
        /// Tare offsets [N] (empty: all 0); force = gain * (raw - offset).
        offsets: Vec<f64> = vec![], Range::float(-1e5, 1e5), fixed;
        /// Gains (empty: all 1).
        gains: Vec<f64> = vec![], Range::float(-1e5, 1e5), fixed;
    }
}

/// Load-cell CoP estimator.
#[derive(Parser, Debug)]
#[command(name = "cop_estimator", version, about)]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
}

fn estimator(p: &CopParams) -> anyhow::Result<CopEstimator> {
    let n = p.cells.names.len();
    for (name, len) in [
        ("cells.feet", p.cells.feet.len()),
        ("cells.x", p.cells.x.len()),
        ("cells.y", p.cells.y.len()),
    ] {
        if len != n {
            return Err(usage(format!(
                "{name} has {len} entries but cells.names has {n}: expected one per cell"
            )));
        }
    }
    for (name, v) in [
        ("cells.offsets", &p.cells.offsets),
        ("cells.gains", &p.cells.gains),
    ] {
        if !v.is_empty() && v.len() != n {
            return Err(usage(format!(
                "{name} has {} entries but cells.names has {n}: expected none or one per cell",
                v.len()
            )));
        }
    }
    if n == 0 {
        return Err(usage(
            "cells.names is empty: expected at least one load cell",
        ));
    }
    let cells = p
        .cells
        .names
        .iter()
        .zip(&p.cells.feet)
        .zip(p.cells.x.iter().zip(&p.cells.y))
        .enumerate()
        .map(|(i, ((name, foot), (&x, &y)))| CellConfig {
            name: name.clone(),
            foot: foot.clone(),
            x,
            y,
            offset: p.cells.offsets.get(i).copied().unwrap_or(0.0),
            gain: p.cells.gains.get(i).copied().unwrap_or(1.0),
        })
        .collect();
    Ok(CopEstimator::new(
        cells,
        p.contact_threshold,
        p.min_force,
        p.max_force,
    ))
}

fn invalid(header: Header, reason: String, feet: &[String]) -> CenterOfPressure {
    CenterOfPressure {
        header,
        valid: false,
        reason,
        cop: Point {
            x: f64::NAN,
            y: f64::NAN,
            z: 0.0,
        },
        normal_force: f64::NAN,
        foot_names: feet.to_vec(),
        foot_cop: vec![
            Point {
                x: f64::NAN,
                y: f64::NAN,
                z: 0.0
            };
            feet.len()
        ],
        foot_normal_force: vec![f64::NAN; feet.len()],
        foot_contact: vec![false; feet.len()],
    }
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
            .map_err(anyhow::Error::from)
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
            let readings: Vec<(&str, f64)> = msg
                .cells
                .iter()
                .map(|c| (c.name.as_str(), c.force))
                .collect();
            let out = match self.est.estimate(&readings, &mut self.scratch) {
                Ok(c) => CenterOfPressure {
                    header,
                    valid: true,
                    reason: String::new(),
                    cop: Point {
                        x: c.x,
                        y: c.y,
                        z: 0.0,
                    },
                    normal_force: c.normal_force,
                    foot_names: c.feet.iter().map(|f| f.name.clone()).collect(),
                    foot_cop: c
                        .feet
                        .iter()
                        .map(|f| Point {
                            x: f.x,
                            y: f.y,
                            z: 0.0,
                        })
                        .collect(),
                    foot_normal_force: c.feet.iter().map(|f| f.normal_force).collect(),
                    foot_contact: c.feet.iter().map(|f| f.contact).collect(),
                },
                Err(e) => {
                    if let Some(n) = self.errors.hit() {
                        log::warn!("invalid CoP ({n} so far): {e}");
                    }
                    self.stats.add("invalid", 1);
                    invalid(header, e.to_string(), &self.est.feet)
                }
            };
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
    let est = estimator(&p)?;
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
    dds_link::spin(
        &mut node,
        &cfg,
        &shutdown,
        Duration::from_millis(2),
        &mut task,
    )?;
    let CopTask { mut stats, sub, .. } = task;
    stats.add("decode_errors", sub.decode_errors());
    stats.add("refused", sub.refused());
    stats.finish_with_input(
        "cop_estimator",
        &sub.latency,
        "load_cells_latency",
        cfg.common.stats.as_deref(),
    );
    drop(sub);
    drop(node);
    Ok(0)
}

fn main() -> std::process::ExitCode {
    dds_link::run_node::<Cli, CopParams>(
        "cop_estimator",
        |c| &c.common,
        |_c, cfg, node, sd| run(cfg, node, sd),
    )
}
