//! `state_estimator`: from the URDF and `joint_states`, publishes `kinematic_state`
//! (CoM, CoM velocity, joint state in model order, contact points and their Jacobians)
//! with the joint state's stamp. Unknown, missing or non-finite joints are rejected with
//! a message naming them; nothing is published for such a sample.

mod velocity_filter;

use balance_msgs::{Header, JointState, KinematicState, Point, Vector3};
use clap::Parser;
use dds_link::{qos::loop_qos, usage, Input, Poller, RosNode};
use nalgebra::DMatrix;
use node_runtime::logging::Repeated;
use node_runtime::{CommonArgs, NodeConfig, NodeStats, Range, Shutdown};
use robot_model::{Data, Model};
use std::time::{Duration, Instant};
use velocity_filter::VelocityFilter;

node_runtime::parameters! {
    /// Parameters of the state estimator.
    pub struct StateParams {
        /// QoS of the 1 kHz loop topics: reliable (lockstep needs it) or sensor_data (best-effort, for realtime).
        loop_qos: String = "reliable".to_string(), Range::OneOf(&["reliable", "sensor_data"]), fixed;
        /// The robot's URDF file.
        urdf_file: String = "urdf/planar_biped.urdf".to_string(), Range::Any, fixed;
        /// Frames (links) whose positions and Jacobians are published as contact points.
        contact_frames: Vec<String> = vec!["heel_contact".to_string(), "toe_contact".to_string()], Range::Any, fixed;
        /// Joint velocities: measured (from joint_states) or differentiate (filtered finite difference of positions).
        velocity_source: String = "measured".to_string(), Range::OneOf(&["measured", "differentiate"]), fixed;
        /// Cut-off of the differentiating filter [Hz].
        velocity_filter_cutoff: f64 = 50.0, Range::float(0.1, 1e4), fixed;
        /// frame_id of the kinematic state.
        frame_id: String = "world".to_string(), Range::Any, fixed;
        /// Joints in joint_states that are not in the model: error (reject the sample) or ignore.
        unknown_joints: String = "error".to_string(), Range::OneOf(&["error", "ignore"]), fixed;
    }
}

/// Kinematic state estimator.
#[derive(Parser, Debug)]
#[command(name = "state_estimator", version, about)]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
}

struct Estimator {
    model: Model,
    data: Data,
    contacts: Vec<usize>,
    q: Vec<f64>,
    v: Vec<f64>,
    jac: DMatrix<f64>,
    filter: Option<VelocityFilter>,
    ignore_unknown: bool,
}

impl Estimator {
    fn estimate(&mut self, msg: &JointState, p: &StateParams) -> Result<KinematicState, String> {
        let n = self.model.nq();
        if msg.position.len() != msg.name.len()
            || (!msg.velocity.is_empty() && msg.velocity.len() != msg.name.len())
        {
            return Err(format!(
                "joint_states has {} names, {} positions, {} velocities: expected equal lengths",
                msg.name.len(),
                msg.position.len(),
                msg.velocity.len()
            ));
        }
        let mut seen = vec![false; n];
        for (i, name) in msg.name.iter().enumerate() {
            let Ok(j) = self.model.joint_index(name) else {
                if self.ignore_unknown {
                    continue;
                }
                return Err(format!(
                    "joint `{name}` is not in the model `{}` (joints: {:?})",
                    self.model.name, self.model.joint_names
                ));
            };
            let q = msg.position[i];
            let v = msg.velocity.get(i).copied().unwrap_or(0.0);
            if !q.is_finite() || !v.is_finite() {
                return Err(format!(
                    "joint `{name}`: position {q}, velocity {v}: expected finite numbers"
                ));
            }
            self.q[j] = q;
            self.v[j] = v;
            seen[j] = true;
        }
        if let Some(j) = seen.iter().position(|s| !s) {
            return Err(format!(
                "joint `{}` of the model is missing from joint_states",
                self.model.joint_names[j]
            ));
        }
        if let Some(f) = &mut self.filter {
            let v = f.update(msg.header.stamp.nanos(), &self.q);
            self.v.copy_from_slice(v);
        }
        self.model.forward(&self.q, &mut self.data);
        self.model.com_jacobian(&self.data, &mut self.jac);
        let vc = &self.jac * nalgebra::DVector::from_column_slice(&self.v);
        let com_jacobian: Vec<f64> = (0..3)
            .flat_map(|r| (0..n).map(move |c| (r, c)))
            .map(|(r, c)| self.jac[(r, c)])
            .collect();
        let mut contact_positions = Vec::with_capacity(self.contacts.len());
        let mut contact_jacobians = Vec::with_capacity(3 * n * self.contacts.len());
        for &b in &self.contacts {
            let pos = self.model.frame_jacobian(&self.data, b, &mut self.jac);
            contact_positions.push(Point {
                x: pos.x,
                y: pos.y,
                z: pos.z,
            });
            for r in 0..3 {
                for c in 0..n {
                    contact_jacobians.push(self.jac[(r, c)]);
                }
            }
        }
        let c = self.data.com;
        Ok(KinematicState {
            header: Header {
                stamp: msg.header.stamp.clone(),
                frame_id: p.frame_id.clone(),
            },
            com: Point {
                x: c.x,
                y: c.y,
                z: c.z,
            },
            com_velocity: Vector3 {
                x: vc[0],
                y: vc[1],
                z: vc[2],
            },
            joint_names: self.model.joint_names.clone(),
            joint_positions: self.q.clone(),
            joint_velocities: self.v.clone(),
            jacobian_columns: n as u32,
            com_jacobian,
            contact_names: p.contact_frames.clone(),
            contact_positions,
            contact_jacobians,
        })
    }
}

fn run(cfg: NodeConfig<StateParams>, mut node: RosNode, shutdown: Shutdown) -> anyhow::Result<u8> {
    let p = cfg.params.clone();
    let model = Model::from_file(std::path::Path::new(&p.urdf_file))
        .map_err(|e| usage(format!("urdf_file: {e}")))?;
    let contacts = p
        .contact_frames
        .iter()
        .map(|f| model.frame_index(f))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| usage(format!("contact_frames: {e}")))?;
    let n = model.nq();
    log::info!(
        "model `{}`: {} joints {:?}, mass {:.3} kg",
        model.name,
        n,
        model.joint_names,
        model.total_mass
    );
    let mut est = Estimator {
        data: Data::new(&model),
        contacts,
        q: vec![0.0; n],
        v: vec![0.0; n],
        jac: DMatrix::zeros(3, n),
        filter: (p.velocity_source == "differentiate")
            .then(|| VelocityFilter::new(p.velocity_filter_cutoff, n)),
        ignore_unknown: p.unknown_joints == "ignore",
        model,
    };
    let lq = loop_qos(&cfg.params.loop_qos);
    let mut sub = Input::new(
        node.subscription::<JointState>("joint_states", lq.clone())?,
        "joint_states",
    );
    let publ = node.publisher::<KinematicState>("kinematic_state", lq)?;
    let mut poller = Poller::new()?;
    poller.register(&mut sub.sub, 0)?;
    let mut errors = Repeated::default();
    let mut stats = NodeStats::new(&["compute"], &["rejected", "decode_errors"]);
    // Every parameter of this node is fixed once it runs: the services answer get, list
    // and describe, and refuse sets as read-only.
    let mut params = dds_link::ParamServer::new(&mut node, cfg.param_set.clone())?;
    while !shutdown.requested() {
        poller.wait(Duration::from_millis(5))?;
        params.poll_due();
        while let Some(t) = sub.take() {
            let t0 = Instant::now();
            match est.estimate(&t.msg, &p) {
                Ok(k) => dds_link::publish(&publ, k, "kinematic_state")?,
                Err(why) => {
                    stats.add("rejected", 1);
                    if let Some(n) = errors.hit() {
                        log::error!("rejected joint_states ({n} so far): {why}");
                    }
                }
            }
            stats.record("compute", t0.elapsed().as_nanos() as u64);
        }
    }
    stats.add("decode_errors", sub.decode_errors());
    stats.finish_with_input(
        "state_estimator",
        &sub.latency,
        "joint_states_latency",
        cfg.common.stats.as_deref(),
    );
    drop((sub, publ));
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
