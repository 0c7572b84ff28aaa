//! `state_estimator`: from the URDF and `joint_states`, publishes `kinematic_state`
//! (CoM, CoM velocity, joint state in model order, contact points and their Jacobians)
//! with the joint state's stamp. On a floating base (`base: floating`) it also takes the
//! base orientation and rate from `imu` and the feet's contact flags from `cop`, and
//! estimates the base position and velocity by leg odometry (`leg_odometry.rs`).
//! Unknown, missing or non-finite joints, a non-unit IMU quaternion or a CoP without a
//! configured foot are rejected with a message naming them; nothing is published for
//! such a sample.

// Outside data (samples, parameters, URDF files) is never indexed unchecked (#20).
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

use balance_msgs::{CenterOfPressure, Imu, JointState, StringMessage, TFMessage, Time};
use clap::Parser;
use dds_link::{qos::loop_qos, usage, Input, NodeTask, Poller, Publisher, RatedPublisher, RosNode};
use node_runtime::logging::Repeated;
use node_runtime::{CommonArgs, NodeConfig, NodeStats, Shutdown};
use robot_model::Model;
use state_estimator::estimator::Estimator;
use state_estimator::params::{estimator, InputSync, StateParams};
use state_estimator::sync::FloatingSync;
use std::time::{Duration, Instant};

/// Kinematic state estimator.
#[derive(Parser, Debug)]
#[command(name = "state_estimator", version, about)]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
}

/// The floating base's subscriptions and their samples matched.
struct FloatingInputs {
    imu: Input<Imu>,
    cop: Input<CenterOfPressure>,
    sync: FloatingSync,
}

/// `/tf` as robot_state_publisher sends it, from the estimates: every moving joint's
/// transform, and the floating base as `world → root link`, at most once per period of
/// the samples' stamps (on a grid of the period, so 100 Hz is every tenth 1 kHz step).
struct TfOut {
    publ: RatedPublisher<TFMessage>,
    world: String,
}

impl TfOut {
    /// Publishes the moving transforms of `est`'s last estimate when `stamp` is due.
    fn estimated(&mut self, est: &Estimator, stamp: &Time) -> anyhow::Result<()> {
        if !self.publ.due(stamp.nanos()) {
            return Ok(());
        }
        self.publ.publish(tf_message(
            &est.model,
            est.data(),
            false,
            stamp,
            &self.world,
        ))
    }
}

/// The fixed (`statics`) or the moving link transforms of `model` at `data`.
fn tf_message(
    model: &Model,
    data: &robot_model::Data,
    statics: bool,
    stamp: &Time,
    world: &str,
) -> TFMessage {
    let edges = model
        .link_transforms(data)
        .filter(|l| l.fixed == statics)
        .map(|l| (l.parent, l.child, l.transform));
    TFMessage::from_edges(edges, stamp, world, "")
}

/// The estimator between the driver's wake-ups: one kinematic_state per joint_states
/// sample (with a floating base, per matched joint_states, imu and cop).
struct EstimatorTask {
    est: Estimator,
    sub: Input<JointState>,
    fin: Option<FloatingInputs>,
    publ: Publisher<balance_msgs::KinematicState>,
    frame_id: String,
    tf: Option<TfOut>,
    /// Match the floating base's inputs by stamp (lockstep), else take the newest.
    exact: bool,
    errors: Repeated,
    stalls: Repeated,
    stats: NodeStats,
}

impl NodeTask for EstimatorTask {
    fn register(&mut self, poller: &mut Poller) -> std::io::Result<()> {
        poller.register(&mut self.sub.sub, 0)?;
        if let Some(f) = &mut self.fin {
            poller.register(&mut f.imu.sub, 1)?;
            poller.register(&mut f.cop.sub, 2)?;
        }
        Ok(())
    }

    fn wake(&mut self) -> anyhow::Result<()> {
        loop {
            let t0 = Instant::now();
            let result = match &mut self.fin {
                None => {
                    let Some(t) = self.sub.take() else { break };
                    self.est.estimate(&t.msg, &self.frame_id)
                }
                Some(f) => {
                    while let Some(t) = self.sub.take() {
                        f.sync.joints(t.msg);
                    }
                    while let Some(t) = f.imu.take() {
                        f.sync.imu(t.msg);
                    }
                    while let Some(t) = f.cop.take() {
                        f.sync.cop(t.msg);
                    }
                    let Some((j, i, c)) = f.sync.ready(self.exact) else {
                        if let Some(why) = f.sync.stalled() {
                            if let Some(n) = self.stalls.hit() {
                                log::warn!("{why} ({n} so far)");
                            }
                        }
                        break;
                    };
                    self.est.estimate_floating(j, i, c, &self.frame_id)
                }
            };
            match result {
                Ok(k) => {
                    let stamp = k.header.stamp.clone();
                    dds_link::publish(&self.publ, k, "kinematic_state")?;
                    if let Some(tf) = &mut self.tf {
                        tf.estimated(&self.est, &stamp)?;
                    }
                }
                Err(why) => {
                    self.stats.add("rejected", 1);
                    if let Some(n) = self.errors.hit() {
                        log::error!("rejected joint_states ({n} so far): {why}");
                    }
                }
            }
            self.stats.record("compute", t0.elapsed().as_nanos() as u64);
        }
        Ok(())
    }
}

fn run(cfg: NodeConfig<StateParams>, mut node: RosNode, shutdown: Shutdown) -> anyhow::Result<u8> {
    let p = cfg.params.clone();
    let (est, urdf) = estimator(&p).map_err(usage)?;
    log::info!(
        "model `{}`: {} joints {:?}, mass {:.3} kg, {} base",
        est.model.name,
        est.model.nq(),
        est.model.joint_names,
        est.model.total_mass,
        p.base
    );
    let lq = loop_qos(cfg.params.loop_qos);
    let sub = Input::new(
        node.subscription::<JointState>("joint_states", lq.clone())?,
        "joint_states",
    );
    let fin = if est.is_floating() {
        let imu = Input::new(node.subscription::<Imu>("imu", lq.clone())?, "imu");
        let cop = Input::new(
            node.subscription::<CenterOfPressure>("cop", lq.clone())?,
            "cop",
        );
        Some(FloatingInputs {
            imu,
            cop,
            sync: FloatingSync::default(),
        })
    } else {
        None
    };
    let publ = node.publisher::<balance_msgs::KinematicState>(
        "kinematic_state",
        dds_link::qos::loop_qos(cfg.params.loop_qos),
    )?;
    // robot_state_publisher's part: the URDF and the fixed joints latched (kept for late
    // joiners, as tf2's static broadcaster), the moving ones on /tf.
    let (tf, latched) = if p.robot_state {
        let description =
            node.publisher::<StringMessage>("robot_description", dds_link::qos::latched())?;
        dds_link::publish(
            &description,
            StringMessage { data: urdf },
            "robot_description",
        )?;
        let statics = node.publisher::<TFMessage>("/tf_static", dds_link::qos::latched())?;
        let model = &est.model;
        let at_rest = robot_model::Data::new(model);
        let msg = tf_message(model, &at_rest, true, &Time::default(), &p.frame_id);
        log::info!(
            "robot_state: robot_description, {} fixed transforms on /tf_static, {} on /tf at {} Hz",
            msg.transforms.len(),
            model.link_transforms(&at_rest).filter(|l| !l.fixed).count(),
            p.tf_rate
        );
        dds_link::publish(&statics, msg, "/tf_static")?;
        // tf_rate's range keeps it above 0, so there is a publisher.
        let publ = RatedPublisher::new(&mut node, "/tf", dds_link::qos::tf(), p.tf_rate)?
            .ok_or_else(|| {
                usage(format!(
                    "tf_rate {}: expected a positive rate [Hz]",
                    p.tf_rate
                ))
            })?;
        let tf = TfOut {
            publ,
            world: p.frame_id.clone(),
        };
        (Some(tf), Some((description, statics)))
    } else {
        (None, None)
    };
    // Every parameter of this node is fixed once it runs: the services answer get, list
    // and describe, and refuse sets as read-only (the task's default `parameters`).
    let mut task = EstimatorTask {
        exact: p.sync == InputSync::Stamp,
        frame_id: p.frame_id.clone(),
        tf,
        est,
        sub,
        fin,
        publ,
        errors: Repeated::default(),
        stalls: Repeated::default(),
        stats: NodeStats::new(&["compute"], &["rejected", "decode_errors", "refused"]),
    };
    let spun = dds_link::spin(
        &mut node,
        &cfg,
        &shutdown,
        Duration::from_millis(5),
        &mut task,
    )?;
    let EstimatorTask {
        sub,
        fin,
        publ,
        tf,
        mut stats,
        ..
    } = task;
    let (mut decode_errors, mut refused) = (sub.decode_errors(), sub.refused());
    if let Some(f) = &fin {
        decode_errors += f.imu.decode_errors() + f.cop.decode_errors();
        refused += f.imu.refused() + f.cop.refused();
    }
    stats.add("decode_errors", decode_errors);
    stats.include(&[], &spun.allocations.counters());
    stats.add("refused", refused);
    stats.finish_with_input(
        "state_estimator",
        &sub.latency,
        "joint_states_latency",
        cfg.common.stats.as_deref(),
    );
    // Readers and writers before the node: dropped after it, each found rustdds's event
    // loop gone and logged an error at every clean exit.
    drop((sub, fin, publ, tf, latched));
    drop(node);
    Ok(0)
}

/// Allocations counted per thread, so that the loop reports what it allocates at exit
/// (`node_runtime::alloc_count`).
#[global_allocator]
static ALLOCATOR: node_runtime::alloc_count::CountingAllocator =
    node_runtime::alloc_count::CountingAllocator;

fn main() -> std::process::ExitCode {
    dds_link::run_node::<Cli, StateParams>(
        "state_estimator",
        |c| &c.common,
        |_c, cfg, node, sd| run(cfg, node, sd),
    )
}
