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
use nalgebra::Vector3;
use node_runtime::logging::Repeated;
use node_runtime::{CommonArgs, LoopQos, NodeConfig, NodeStats, Range, Shutdown};
use robot_model::Model;
use state_estimator::estimator::{Estimator, FloatingSetup};
use state_estimator::leg_odometry::LegOdometry;
use state_estimator::velocity_filter::VelocityFilter;
use std::time::{Duration, Instant};

node_runtime::param_enum! {
    /// `velocity_source`: the joint velocities as measured, or differentiated and filtered.
    pub enum VelocitySource {
        Measured = "measured",
        Differentiate = "differentiate",
    }
}

node_runtime::param_enum! {
    /// `unknown_joints`: a joint_states joint the model lacks is an error, or ignored.
    pub enum UnknownJoints {
        Error = "error",
        Ignore = "ignore",
    }
}

node_runtime::param_enum! {
    /// `base`: the model's root fixed to the world, or on a free flyer estimated from the
    /// IMU and leg odometry.
    pub enum Base {
        Fixed = "fixed",
        Floating = "floating",
    }
}

node_runtime::param_enum! {
    /// `sync` of the floating base's inputs: matched by stamp (lockstep) or the newest.
    pub enum InputSync {
        Stamp = "stamp",
        Newest = "newest",
    }
}

node_runtime::parameters! {
    /// Parameters of the state estimator.
    pub struct StateParams {
        /// QoS of the 1 kHz loop topics: reliable (lockstep needs it) or sensor_data (best-effort, for realtime).
        loop_qos: LoopQos = LoopQos::Reliable, Range::OneOf(LoopQos::NAMES), fixed;
        /// The robot's URDF file.
        urdf_file: String = "urdf/planar_biped.urdf".to_string(), Range::Any, fixed;
        /// Frames (links) whose positions and Jacobians are published as contact points.
        contact_frames: Vec<String> = vec!["heel_contact".to_string(), "toe_contact".to_string()], Range::Any, fixed;
        /// Frames (links) published as task points (position, velocity, Jacobian): a hand or a swinging foot for full_body's reach task (Hyon eqs. 33-34); empty: none.
        task_frames: Vec<String> = vec![], Range::Any, fixed;
        /// Joint velocities: measured (from joint_states) or differentiate (filtered finite difference of positions).
        velocity_source: VelocitySource = VelocitySource::Measured, Range::OneOf(VelocitySource::NAMES), fixed;
        /// Cut-off of the differentiating filter [Hz].
        velocity_filter_cutoff: f64 = 50.0, Range::float(0.1, 1e4), fixed;
        /// frame_id of the kinematic state.
        frame_id: String = "world".to_string(), Range::Any, fixed;
        /// Joints in joint_states that are not in the model: error (reject the sample) or ignore.
        unknown_joints: UnknownJoints = UnknownJoints::Error, Range::OneOf(UnknownJoints::NAMES), fixed;
        /// The root link: fixed (the world's origin) or floating (free flyer: IMU and leg odometry).
        base: Base = Base::Fixed, Range::OneOf(Base::NAMES), fixed;
        /// Floating base: the frame (link) of the IMU, rigidly on the root link; empty: the root link.
        imu_frame: String = String::new(), Range::Any, fixed;
        /// The feet of a floating-base robot (leg odometry and contacts): the `feet.*` parameters.
        feet: group StateFeetParams;
        /// Floating base: the foot (of feet.names) each contact frame belongs to (same length as contact_frames).
        contact_feet: Vec<String> = vec![], Range::Any, fixed;
        /// Floating base: the base position [m] before the first foot touches down.
        initial_base_position: Vec<f64> = vec![0.0, 0.0, 0.0], Range::float(-1e6, 1e6), fixed;
        /// Floating base: estimate when joint_states, imu and cop of the same stamp are in (stamp: lockstep) or from the newest of each (newest: realtime).
        sync: InputSync = InputSync::Stamp, Range::OneOf(InputSync::NAMES), fixed;
        /// Publish as robot_state_publisher does: robot_description (the URDF text) and /tf_static once, latched, and /tf from each estimate at tf_rate.
        robot_state: bool = true, Range::Any, fixed;
        /// Rate of /tf [Hz] in the samples' time (their stamps; 1 kHz estimates, 100 Hz transforms by default).
        tf_rate: f64 = 100.0, Range::float(0.1, 1e4), fixed;
    }
}

node_runtime::parameters! {
    /// state_estimator: the `feet.*` parameters.
    pub struct StateFeetParams {
        /// Floating base: the feet, by the CoP estimator's foot names.
        names: Vec<String> = vec![], Range::Any, fixed;
        /// Floating base: each foot's frame, anchored while the foot is in contact (same length as feet.names).
        frames: Vec<String> = vec![], Range::Any, fixed;
    }
}

/// Kinematic state estimator.
#[derive(Parser, Debug)]
#[command(name = "state_estimator", version, about)]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
}

/// The floating-base set-up from the parameters, each name checked against the model.
#[cfg_attr(not(test), deny(clippy::indexing_slicing))]
fn floating_setup(model: &Model, p: &StateParams) -> Result<FloatingSetup, String> {
    let root = &model.frames.first().ok_or("the model has no frames")?.name;
    let imu_frame = if p.imu_frame.is_empty() {
        root
    } else {
        &p.imu_frame
    };
    let imu = model
        .frame_index(imu_frame)
        .map_err(|e| format!("imu_frame: {e}"))?;
    let imu_frame_data = model
        .frames
        .get(imu)
        .ok_or_else(|| format!("imu_frame: no frame {imu}"))?;
    if imu_frame_data.body != 0 {
        return Err(format!(
            "imu_frame `{imu_frame}` is not rigidly attached to the root link `{root}`: the base orientation is the IMU's"
        ));
    }
    if p.feet.names.is_empty() || p.feet.names.len() != p.feet.frames.len() {
        return Err(format!(
            "feet.names has {} entries and feet.frames {}: a floating base needs one frame per foot, at least one foot",
            p.feet.names.len(),
            p.feet.frames.len()
        ));
    }
    let feet = p
        .feet
        .frames
        .iter()
        .map(|f| {
            model
                .frame_index(f)
                .map_err(|e| format!("feet.frames: {e}"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    if p.contact_feet.len() != p.contact_frames.len() {
        return Err(format!(
            "contact_feet has {} entries, contact_frames {}: expected the foot of each contact frame",
            p.contact_feet.len(),
            p.contact_frames.len()
        ));
    }
    let contact_foot = p
        .contact_feet
        .iter()
        .map(|f| {
            p.feet.names.iter().position(|n| n == f).ok_or_else(|| {
                format!(
                    "contact_feet: `{f}` is not one of feet.names {:?}",
                    p.feet.names
                )
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let [x, y, z] = p.initial_base_position[..] else {
        return Err(format!(
            "initial_base_position has {} entries: expected x y z",
            p.initial_base_position.len()
        ));
    };
    Ok(FloatingSetup {
        imu_in_root: imu_frame_data.placement,
        foot_names: p.feet.names.clone(),
        odometry: LegOdometry::new(feet, Vector3::new(x, y, z)),
        contact_foot,
    })
}

/// The floating base's inputs and the newest sample of each.
struct FloatingInputs {
    imu: Input<Imu>,
    cop: Input<CenterOfPressure>,
    joints: Option<JointState>,
    /// A joint state arrived that has not been estimated from (a re-sent one included).
    new_joints: bool,
    newest_imu: Option<Imu>,
    newest_cop: Option<CenterOfPressure>,
    done: Option<u64>,
    waiting_since: Option<Instant>,
}

impl FloatingInputs {
    /// Takes what arrived; returns the samples to estimate from when they are ready
    /// (`exact`: all three stamped alike; else the newest of each, for a joint state not
    /// yet estimated).
    fn ready(&mut self, exact: bool) -> Option<(JointState, Imu, CenterOfPressure)> {
        while let Some(t) = self.imu.take() {
            self.newest_imu = Some(t.msg);
        }
        while let Some(t) = self.cop.take() {
            // A stale notice for a step already measured does not replace its CoP.
            if t.msg.replaces(self.newest_cop.as_ref()) {
                self.newest_cop = Some(t.msg);
            }
        }
        let (j, i, c) = (
            self.joints.as_ref()?,
            self.newest_imu.as_ref()?,
            self.newest_cop.as_ref()?,
        );
        let stamp = j.header.stamp.nanos();
        // A re-sent sample (a simulator's step-0 handshake) is answered again.
        let fresh = self.new_joints && self.done.is_none_or(|d| stamp >= d);
        let matched = i.header.stamp.nanos() == stamp && c.header.stamp.nanos() == stamp;
        if !fresh || (exact && !matched) {
            return None;
        }
        self.done = Some(stamp);
        self.new_joints = false;
        self.waiting_since = None;
        Some((j.clone(), i.clone(), c.clone()))
    }

    /// What the newest joint state still waits for, once it has waited over a second.
    fn stalled(&mut self) -> Option<String> {
        let j = self.joints.as_ref()?;
        let stamp = j.header.stamp.nanos();
        if !self.new_joints || self.done.is_some_and(|d| stamp < d) {
            return None;
        }
        let since = *self.waiting_since.get_or_insert_with(Instant::now);
        if since.elapsed() < Duration::from_secs(1) {
            return None;
        }
        self.waiting_since = Some(Instant::now());
        let of = |s: Option<u64>| {
            s.map_or("none yet".to_string(), |s| {
                format!("{:.3} s", s as f64 * 1e-9)
            })
        };
        Some(format!(
            "joint_states stamped {:.3} s waits for imu (newest {}) and cop (newest {}) of its stamp (sync: stamp)",
            stamp as f64 * 1e-9,
            of(self.newest_imu.as_ref().map(|m| m.header.stamp.nanos())),
            of(self.newest_cop.as_ref().map(|m| m.header.stamp.nanos())),
        ))
    }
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
                        f.joints = Some(t.msg);
                        f.new_joints = true;
                    }
                    let Some((j, i, c)) = f.ready(self.exact) else {
                        if let Some(why) = f.stalled() {
                            if let Some(n) = self.stalls.hit() {
                                log::warn!("{why} ({n} so far)");
                            }
                        }
                        break;
                    };
                    self.est.estimate_floating(&j, &i, &c, &self.frame_id)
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
    let (model, urdf) = Model::from_file_with_text(std::path::Path::new(&p.urdf_file))
        .map_err(|e| usage(format!("urdf_file: {e}")))?;
    let contacts = model
        .frame_indices(&p.contact_frames)
        .map_err(|e| usage(format!("contact_frames: {e}")))?;
    let tasks = model
        .frame_indices(&p.task_frames)
        .map_err(|e| usage(format!("task_frames: {e}")))?;
    let floating = (p.base == Base::Floating)
        .then(|| floating_setup(&model, &p))
        .transpose()
        .map_err(usage)?;
    let n = model.nq();
    log::info!(
        "model `{}`: {} joints {:?}, mass {:.3} kg, {} base",
        model.name,
        n,
        model.joint_names,
        model.total_mass,
        p.base
    );
    let filter = (p.velocity_source == VelocitySource::Differentiate)
        .then(|| VelocityFilter::new(p.velocity_filter_cutoff, n));
    let est = Estimator::new(
        model,
        contacts,
        p.contact_frames.clone(),
        filter,
        p.unknown_joints == UnknownJoints::Ignore,
        floating,
    )
    .with_tasks(tasks, p.task_frames.clone());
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
            joints: None,
            new_joints: false,
            newest_imu: None,
            newest_cop: None,
            done: None,
            waiting_since: None,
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
    dds_link::spin(
        &mut node,
        &cfg,
        &shutdown,
        Duration::from_millis(5),
        &mut task,
    )?;
    let EstimatorTask {
        sub,
        fin,
        mut stats,
        ..
    } = task;
    let (mut decode_errors, mut refused) = (sub.decode_errors(), sub.refused());
    if let Some(f) = &fin {
        decode_errors += f.imu.decode_errors() + f.cop.decode_errors();
        refused += f.imu.refused() + f.cop.refused();
    }
    stats.add("decode_errors", decode_errors);
    stats.add("refused", refused);
    stats.finish_with_input(
        "state_estimator",
        &sub.latency,
        "joint_states_latency",
        cfg.common.stats.as_deref(),
    );
    drop((sub, fin, latched));
    drop(node);
    Ok(0)
}

fn main() -> std::process::ExitCode {
    dds_link::run_node::<Cli, StateParams>(
        "state_estimator",
        |c| &c.common,
        |_c, cfg, node, sd| run(cfg, node, sd),
    )
}
