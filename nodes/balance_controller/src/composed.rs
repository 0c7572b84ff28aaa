//! `inputs: sensors` for the full-body law: the state estimator and the CoP estimator
//! composed into the controller's process, as ROS 2 components sharing a container. The
//! controller reads `joint_states`, `imu` and `load_cells` itself and builds the kinematic
//! state with the same library code, configured by the same sections of the parameter
//! files (`state_estimator:` and `cop_estimator:`, in the controller's namespace), as the
//! two nodes. On the loop's path that is two DDS hops (the sensors, the command) instead
//! of four (the sensors, the CoP to the state estimator, the kinematic state, the
//! command); the estimator nodes may still run beside it for monitoring and the bag.
//! The kinematic state handed to the law is the one the node would publish, so a lockstep
//! run gives the same trajectory either way (tests/tests/full_body.rs, `the_push_with_the_estimators_composed_into_the_controller_is_the_same_run`).

use crate::joint_hold::JointHold;
use balance_core::cop::CopEstimator;
use balance_msgs::{Header, Imu, JointState, KinematicState, LoadCellArray};
use dds_link::{Input, Poller, Qos, RosNode};
use node_runtime::histogram::Histogram;
use node_runtime::logging::Repeated;
use node_runtime::NodeConfig;
use state_estimator::estimator::Estimator;
use state_estimator::params::{InputSync, StateParams};
use state_estimator::sync::FloatingSync;
use std::time::Instant;

/// The watchdog's inputs, in [`JointHold::feed`]'s order.
pub const INPUTS: [&str; 3] = ["joint_states", "imu", "load_cells"];

/// The composed estimators and the three sensor subscriptions they read.
pub struct Composed {
    est: Estimator,
    cop: CopEstimator,
    cop_frame: String,
    frame_id: String,
    exact: bool,
    sync: FloatingSync,
    scratch: Vec<Option<f64>>,
    /// The newest joint state's DDS source timestamp (the loop latency's start).
    joints_sent: Option<i64>,
    pub joints: Input<JointState>,
    pub imu: Input<Imu>,
    pub cells: Input<LoadCellArray>,
    rejected: Repeated,
    invalid_cop: Repeated,
    stalls: Repeated,
    /// Samples the estimator rejected, CoPs without a valid estimate.
    pub counts: (u64, u64),
    /// Each estimate's time (the CoP's included), as the state estimator's `compute`.
    pub estimate: Histogram,
}

impl Composed {
    /// The estimators of the `state_estimator` and `cop_estimator` sections of `cfg`'s
    /// parameter files, and the subscriptions; an error names the parameter. The state
    /// estimator must have a floating base (the full-body law's robots do).
    pub fn new<P>(cfg: &NodeConfig<P>, node: &mut RosNode, qos: Qos) -> anyhow::Result<Self> {
        // A bad parameter names the composed node it belongs to.
        let named = |what: &'static str| {
            move |e: String| dds_link::usage(format!("inputs: sensors: the composed {what}: {e}"))
        };
        let sp: StateParams = cfg
            .composed("state_estimator")
            .map_err(|e| named("state_estimator")(e.to_string()))?;
        let cp: cop_estimator::CopParams = cfg
            .composed("cop_estimator")
            .map_err(|e| named("cop_estimator")(e.to_string()))?;
        let (est, _) = state_estimator::params::estimator(&sp).map_err(named("state_estimator"))?;
        if !est.is_floating() {
            return Err(dds_link::usage(
                "inputs: sensors: the composed state_estimator has base: fixed; the full-body law reads a floating base (imu, load_cells)",
            ));
        }
        let cop = cop_estimator::estimator(&cp).map_err(named("cop_estimator"))?;
        log::info!(
            "inputs: sensors: state estimator (model `{}`, {} joints, {} contact points) and CoP estimator ({} cells) composed from the state_estimator and cop_estimator parameters",
            est.model.name,
            est.model.nq(),
            sp.contact_frames.len(),
            cop.cells.len()
        );
        Ok(Self {
            est,
            cop,
            cop_frame: cp.frame_id,
            frame_id: sp.frame_id,
            exact: sp.sync == InputSync::Stamp,
            sync: FloatingSync::default(),
            scratch: Vec::new(),
            joints_sent: None,
            joints: Input::new(
                node.subscription::<JointState>("joint_states", qos.clone())?,
                "joint_states",
            ),
            imu: Input::new(node.subscription::<Imu>("imu", qos.clone())?, "imu"),
            cells: Input::new(
                node.subscription::<LoadCellArray>("load_cells", qos)?,
                "load_cells",
            ),
            rejected: Repeated::default(),
            invalid_cop: Repeated::default(),
            stalls: Repeated::default(),
            counts: (0, 0),
            estimate: Histogram::new(),
        })
    }

    /// Registers the three subscriptions under `first`, `first + 1`, `first + 2`.
    pub fn register(&mut self, poller: &mut Poller, first: usize) -> std::io::Result<()> {
        poller.register(&mut self.joints.sub, first)?;
        poller.register(&mut self.imu.sub, first + 1)?;
        poller.register(&mut self.cells.sub, first + 2)
    }

    /// Takes what arrived (feeding `hold`'s watchdog and encoders) and returns the
    /// kinematic state of the next joint state ready, with that sample's source
    /// timestamp; `None` when none is ready.
    pub fn next(&mut self, hold: &mut JointHold) -> Option<(KinematicState, Option<i64>)> {
        while let Some(t) = self.joints.take() {
            hold.feed(0);
            hold.encoder(&t.msg);
            self.joints_sent = t.sent_ns;
            self.sync.joints(t.msg);
        }
        while let Some(t) = self.imu.take() {
            hold.feed(1);
            self.sync.imu(t.msg);
        }
        let t0 = Instant::now();
        while let Some(t) = self.cells.take() {
            hold.feed(2);
            let header = Header {
                stamp: t.msg.header.stamp.clone(),
                frame_id: self.cop_frame.clone(),
            };
            let (cop, error) =
                cop_estimator::cop_message(&self.cop, &t.msg, header, &mut self.scratch);
            if let Some(e) = error {
                self.counts.1 += 1;
                if let Some(n) = self.invalid_cop.hit() {
                    log::warn!("invalid CoP from load_cells ({n} so far): {e}");
                }
            }
            self.sync.cop(cop);
        }
        loop {
            let Some((j, i, c)) = self.sync.ready(self.exact) else {
                if let Some(why) = self.sync.stalled() {
                    if let Some(n) = self.stalls.hit() {
                        log::warn!("{why} ({n} so far)");
                    }
                }
                return None;
            };
            let result = self.est.estimate_floating(j, i, c, &self.frame_id);
            self.estimate.record(t0.elapsed().as_nanos() as u64);
            match result {
                Ok(k) => return Some((k, self.joints_sent)),
                Err(why) => {
                    self.counts.0 += 1;
                    if let Some(n) = self.rejected.hit() {
                        log::error!("rejected joint_states ({n} so far): {why}");
                    }
                }
            }
        }
    }

    /// The three inputs' decode errors and refused samples.
    pub fn input_counts(&self) -> (u64, u64) {
        (
            self.joints.decode_errors() + self.imu.decode_errors() + self.cells.decode_errors(),
            self.joints.refused() + self.imu.refused() + self.cells.refused(),
        )
    }
}
