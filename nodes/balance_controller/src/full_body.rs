//! `law: full_body`: Hyon 2007's full-body law, the library's [`HyonFullBody`] wired to
//! topics, on every joint of a multi-DoF robot from `kinematic_state` (CoM, CoM Jacobian,
//! the preset contact points and their Jacobians) alone: its input converted in one place
//! ([`hyon_input`]), its references (the CoM target with the squat, the reach task) from
//! the parameters, one command per kinematic sample, stamped with it. An input the law
//! rejects (wrong lengths, non-finite values, contact points that span no plane) holds the
//! previous command and says why in the status. In realtime a silent `kinematic_state`
//! hands the robot to the joint hold (joint_hold.rs).

use crate::composed::{self, Composed};
use crate::joint_hold::{Encoders, HoldGains, JointHold};
use crate::joint_output::{retune, CycleReport, JointOutput};
use crate::params::{ControllerParams, CopRegionParam, Inputs};
use crate::reach::Reach;
use balance_core::controller::{Controller, HyonConfig, HyonFullBody, HyonInput};
use balance_core::hyon::balancer::{BalanceGains, CopRegion};
use balance_core::hyon::motion::{Ease, PostureSwing, RaisedCosine};
use balance_msgs::{ColorRGBA, Header, KinematicState, Marker, MarkerArray};
use dds_link::qos::{default_qos, loop_qos};
use dds_link::{usage, Input, NodeTask, Poller, RatedPublisher, RosNode};
use nalgebra::{UnitQuaternion, Vector3};
use node_runtime::Mode;
use node_runtime::{NodeConfig, ParamSet, Shutdown};
use std::time::{Duration, Instant};

/// One cycle's torques, desired GAF and desired CoP (relative to the CoM).
struct Outcome {
    tau: Vec<f64>,
    f_p: Vector3<f64>,
    /// The desired CoP in the world frame (z: the support's height).
    cop: Vector3<f64>,
    /// The reach task's target in the world frame, when there is one.
    reach_target: Option<Vector3<f64>>,
    /// The force each contact point is to apply to the ground (eq. 28), in the kinematic
    /// state's contact order.
    forces: Vec<balance_msgs::Vector3>,
}

struct FullBody {
    p: ControllerParams,
    target: Option<Vector3<f64>>,
    /// The law, set up at the first sample (the torso swing about its joints' angles
    /// there), for the joints `joints`.
    law: Option<HyonFullBody>,
    joints: Vec<String>,
    input: HyonInput,
    /// The contact points the law uses (resolved again whenever the kinematic state's
    /// contact names change), and the CoM target's move over their centre
    /// (`full_body.com_to_support`, fixed at the first sample).
    support: Support,
    to_support: Option<Vector3<f64>>,
    /// The reach task (`full_body.reach.*`), anchored at the first sample (outer None:
    /// not set up yet).
    reach: Option<Option<Reach>>,
    last_stamp: Option<u64>,
    out: JointOutput,
    /// `controller/markers` at `full_body.markers_rate` of the samples' time (#26).
    markers: Option<RatedPublisher<MarkerArray>>,
}

fn v3(p: &balance_msgs::Point) -> Vector3<f64> {
    Vector3::new(p.x, p.y, p.z)
}

/// The law's configuration from the node's parameters, for a robot whose joints are
/// `joints`: damping per joint by name (`full_body.damping_*`), modes parsed once.
fn hyon_config(p: &ControllerParams, joints: &[String], swing: Option<PostureSwing>) -> HyonConfig {
    let damping = joints
        .iter()
        .map(|j| {
            p.full_body
                .damping_joints
                .iter()
                .position(|d| d == j)
                .and_then(|i| p.full_body.damping_values.get(i).copied())
                .unwrap_or(p.full_body.damping_default)
        })
        .collect();
    let (yaw_kp, yaw_kd) = (p.full_body.yaw_kp, p.full_body.yaw_kd);
    HyonConfig {
        gains: BalanceGains {
            kp_horizontal: p.full_body.kp_horizontal,
            kd_horizontal: p.full_body.kd_horizontal,
            kp_vertical: p.full_body.kp_vertical,
            kd_vertical: p.full_body.kd_vertical,
            min_normal_force: p.full_body.min_normal_force,
            cop_region: match p.full_body.cop_region {
                CopRegionParam::Unilateral => CopRegion::Unilateral,
                CopRegionParam::Hull => CopRegion::Hull,
            },
        },
        mass: p.full_body.mass,
        gravity: p.gravity,
        contact_weights: p.full_body.contact_weights.clone(),
        gravity_compensation_only: p.full_body.gravity_compensation_only,
        yaw_gains: (yaw_kp > 0.0 || yaw_kd > 0.0).then_some((yaw_kp, yaw_kd)),
        task_yaw: true,
        damping,
        swing,
        torque_limit: p.torque_limit,
    }
}

/// The contact points the law distributes over: `full_body.contacts` resolved against
/// `kinematic_state`'s names (all of them when it is empty).
#[derive(Debug, Default, PartialEq)]
struct Support {
    /// The kinematic state's contact names this was resolved for.
    resolved_for: Vec<String>,
    /// Their indices there, and their names, in the law's order.
    indices: Vec<usize>,
    names: Vec<String>,
}

impl Support {
    /// `wanted` (empty: every contact point) in `k`'s contact order; an unknown name is an
    /// error naming the contact points `k` has.
    fn resolve(wanted: &[String], k: &KinematicState) -> Result<Self, String> {
        let indices = if wanted.is_empty() {
            (0..k.contact_names.len()).collect()
        } else {
            wanted
                .iter()
                .map(|w| {
                    k.contact_names.iter().position(|n| n == w).ok_or_else(|| {
                        format!(
                            "full_body.contacts names `{w}`, which is not a contact point of kinematic_state (contact_names: {:?}; the state estimator's contact_frames)",
                            k.contact_names
                        )
                    })
                })
                .collect::<Result<Vec<_>, _>>()?
        };
        Ok(Self {
            resolved_for: k.contact_names.clone(),
            names: indices
                .iter()
                .filter_map(|&i| k.contact_names.get(i).cloned())
                .collect(),
            indices,
        })
    }

    /// The mean of the points' positions in `k`.
    fn centre(&self, k: &KinematicState) -> Vector3<f64> {
        let sum: Vector3<f64> = self
            .indices
            .iter()
            .filter_map(|&i| k.contact_positions.get(i).map(v3))
            .sum();
        sum / self.indices.len().max(1) as f64
    }
}

/// The one conversion of `kinematic_state` (validated: its arrays as long as its names
/// say) into the law's measured input, with the contact points of `support`, reusing
/// `input`'s buffers; the references are the caller's.
fn hyon_input(k: &KinematicState, support: &Support, input: &mut HyonInput) -> Result<(), String> {
    input.columns = k.jacobian_columns as usize;
    input.joint_positions.clear();
    input.joint_positions.extend_from_slice(&k.joint_positions);
    input.joint_velocities.clear();
    input
        .joint_velocities
        .extend_from_slice(&k.joint_velocities);
    input.com = v3(&k.com);
    input.com_velocity = Vector3::new(k.com_velocity.x, k.com_velocity.y, k.com_velocity.z);
    input.com_jacobian.clear();
    input.com_jacobian.extend_from_slice(&k.com_jacobian);
    input.contacts.clear();
    input.contact_jacobians.clear();
    let per = 3 * input.columns;
    for &i in &support.indices {
        match (
            k.contact_positions.get(i),
            k.contact_jacobians.get(i * per..(i + 1) * per),
        ) {
            (Some(p), Some(rows)) => {
                input.contacts.push(v3(p));
                input.contact_jacobians.extend_from_slice(rows);
            }
            _ => {
                return Err(format!(
                    "kinematic_state: no position or Jacobian for contact point {i} of {}",
                    k.contact_names.len()
                ))
            }
        }
    }
    // Eq. 40: yaw of the base from its orientation, rate about the world vertical.
    let o = &k.base_orientation;
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(o.w, o.x, o.y, o.z));
    input.base_yaw = q.euler_angles().2;
    input.base_yaw_rate = k.base_angular_velocity.z;
    Ok(())
}

impl FullBody {
    /// The joint torques for `k`, with the desired GAF and CoP (world frame): the node's
    /// references (the CoM target with the squat of Figs. 5-6, the reach task) and the
    /// library's law.
    fn law(&mut self, k: &KinematicState) -> Result<Outcome, String> {
        let com = v3(&k.com);
        if !com.iter().all(|x| x.is_finite()) {
            return Err(format!("kinematic_state: CoM {com:?} is not finite"));
        }
        if self.support.resolved_for != k.contact_names {
            self.support = Support::resolve(&self.p.full_body.contacts, k)?;
        }
        let target = *self
            .target
            .get_or_insert(match self.p.full_body.com_target[..] {
                [x, y, z] => Vector3::new(x, y, z),
                _ => com,
            });
        // Figs. 7-8: the CoM target moves over the centre of the law's contact points.
        let to_support = *self.to_support.get_or_insert_with(|| {
            let c = self.support.centre(k) - target;
            Vector3::new(c.x, c.y, 0.0)
        });
        // Figs. 5-6: the squat lowers the CoM target and raises it again.
        let t = k.header.stamp.nanos() as f64 * 1e-9;
        let (s, ds) = RaisedCosine {
            frequency: self.p.full_body.squat.frequency,
            start: self.p.full_body.squat.start,
            cycles: self.p.full_body.squat.cycles,
        }
        .at(t);
        let depth = self.p.full_body.squat.depth;
        if self.reach.is_none() && t >= self.p.full_body.reach.task_start {
            self.reach = Some(Reach::of(&self.p, k, &target)?);
        }
        if self.law.is_some() && self.joints != k.joint_names {
            self.joints.clone_from(&k.joint_names);
            self.reconfigure();
        }
        let law = match &mut self.law {
            Some(law) => law,
            None => {
                let swing = if self.p.full_body.swing.joints.is_empty() {
                    None
                } else {
                    Some(self.swing_of(k)?)
                };
                self.joints.clone_from(&k.joint_names);
                self.law.insert(HyonFullBody::new(hyon_config(
                    &self.p,
                    &k.joint_names,
                    swing,
                )))
            }
        };
        hyon_input(k, &self.support, &mut self.input)?;
        let (shift, dshift) = match self.p.full_body.com_to_support {
            d if d > 0.0 => Ease {
                start: 0.0,
                duration: d,
            }
            .at(t),
            _ => (0.0, 0.0),
        };
        self.input.target = target + to_support * shift - Vector3::new(0.0, 0.0, depth * s);
        self.input.target_velocity = to_support * dshift - Vector3::new(0.0, 0.0, depth * ds);
        self.input.task = match self.reach.as_ref().and_then(Option::as_ref) {
            Some(r) => Some(r.task(k, t)?),
            None => None,
        };
        let mut tau = Vec::new();
        law.update(t, self.p.control_period, &self.input, &mut tau)
            .map_err(|e| format!("kinematic_state: {e}"))?;
        let o = law.outcome();
        Ok(Outcome {
            tau,
            f_p: o.f_p,
            // The balancer's CoP is relative to the CoM; the status reports it in the
            // world frame, where the measured CoP is.
            cop: com + o.cop,
            reach_target: self.input.task.as_ref().map(|task| com + task.target),
            forces: o.forces.iter().map(balance_msgs::Vector3::from).collect(),
        })
    }

    /// Takes parameters set at run time into use from the next cycle.
    fn apply_params(&mut self, p: ControllerParams) {
        self.p = p;
        self.reconfigure();
    }

    /// The law's configuration again from the parameters and `joints`, once it is set up;
    /// the swing keeps the posture it was set up about.
    fn reconfigure(&mut self) {
        if let Some(law) = &mut self.law {
            let swing = law.config.swing.take();
            law.config = hyon_config(&self.p, &self.joints, swing);
        }
    }

    /// The swing of `full_body.swing.*` about the angles of its joints in `k`.
    fn swing_of(&self, k: &KinematicState) -> Result<PostureSwing, String> {
        let names = &self.p.full_body.swing.joints;
        let amplitudes = &self.p.full_body.swing.amplitudes;
        if amplitudes.len() != names.len() {
            return Err(format!(
                "full_body.swing.joints has {} names, swing.amplitudes {} values: expected one amplitude per joint",
                names.len(),
                amplitudes.len()
            ));
        }
        let joints = names
            .iter()
            .map(|n| {
                k.joint_names.iter().position(|m| m == n).ok_or_else(|| {
                    format!("full_body.swing.joints names `{n}`, which kinematic_state does not have (joints: {:?})", k.joint_names)
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let q0 = joints
            .iter()
            .map(|&j| k.joint_positions.get(j).copied().unwrap_or(0.0))
            .collect();
        Ok(PostureSwing {
            shape: RaisedCosine {
                frequency: self.p.full_body.swing.frequency,
                start: self.p.full_body.swing.start,
                cycles: self.p.full_body.swing.cycles,
            },
            joints,
            q0,
            amplitudes: amplitudes.clone(),
            kp: self.p.full_body.swing.kp,
            kd: self.p.full_body.swing.kd,
        })
    }

    /// One cycle for `k`, sent (its DDS source timestamp) at `sent_ns`.
    fn cycle(&mut self, k: &KinematicState, sent_ns: Option<i64>) -> anyhow::Result<()> {
        let t0 = Instant::now();
        let result = self.law(k);
        let compute = t0.elapsed();
        let header = Header {
            stamp: k.header.stamp.clone(),
            frame_id: String::new(),
        };
        // The aims to draw, taken now (the outcome is consumed below), sent after the command.
        let stamp_ns = k.header.stamp.nanos();
        let aims = match &result {
            Ok(o) if self.markers.as_mut().is_some_and(|m| m.due(stamp_ns)) => {
                Some((o.cop, self.input.target))
            }
            _ => None,
        };
        let (efforts, state, (contact_names, contact_forces)) = match result {
            Ok(Outcome {
                tau,
                f_p,
                cop,
                reach_target,
                forces,
            }) => (
                Ok(tau),
                [f_p.x, f_p.y, f_p.z, cop.x, cop.y]
                    .into_iter()
                    .chain(reach_target.iter().flat_map(|r| [r.x, r.y, r.z]))
                    .collect(),
                (self.support.names.clone(), forces),
            ),
            Err(why) => (Err(why), vec![], Default::default()),
        };
        let report = CycleReport {
            feedback: if self.p.full_body.gravity_compensation_only {
                "gravity_compensation_only".into()
            } else {
                "com_pd".into()
            },
            state,
            loop_latency: dds_link::seconds_since(sent_ns),
            compute,
            contact_names,
            contact_forces,
        };
        self.out
            .send_cycle(header, &k.joint_names, efforts, report)?;
        if let (Some((cop, target)), Some(publ)) = (aims, &self.markers) {
            publ.publish(law_markers(k, &cop, &target))?;
        }
        Ok(())
    }
}

/// What the law aims at, as markers in the estimate's frame (the kinematic state's): the
/// desired CoP of the balancer (eqs. 30-32, on the support) and the CoM target (with the
/// squat), each array replacing the last. The estimate's frame is the state estimator's
/// world: drawn with its TF tree, not the simulator's ground truth.
fn law_markers(k: &KinematicState, cop: &Vector3<f64>, target: &Vector3<f64>) -> MarkerArray {
    let frame = &k.header.frame_id;
    let stamp = &k.header.stamp;
    let p = |v: &Vector3<f64>| balance_msgs::Point::from(v);
    MarkerArray {
        markers: vec![
            Marker::delete_all(stamp, frame),
            Marker::sphere(
                stamp,
                frame,
                "desired_cop",
                p(cop),
                0.03,
                ColorRGBA::rgb(0.0, 0.4, 1.0),
            ),
            Marker::sphere(
                stamp,
                frame,
                "com_target",
                p(target),
                0.04,
                ColorRGBA::rgb(1.0, 0.6, 0.0),
            ),
        ],
    }
}

/// Where the law's kinematic state comes from. One per node, made once and never moved on
/// the loop's path, so the variants' sizes do not matter.
#[allow(clippy::large_enum_variant)]
enum KinInput {
    /// The state estimator's `kinematic_state`.
    Topic(Input<KinematicState>),
    /// The estimators composed in this process, from the sensors (`inputs: sensors`).
    Composed(Composed),
}

/// The law between the driver's wake-ups: the input, the cycle, the realtime hold.
struct FullBodyTask {
    c: FullBody,
    kin: KinInput,
    hold: JointHold,
}

impl FullBodyTask {
    /// One answer per stamp; the same stamp again is a re-sent sample (a simulator's
    /// step-0 handshake) and is answered again.
    fn answer(&mut self, k: &KinematicState, sent_ns: Option<i64>) -> anyhow::Result<()> {
        let stamp = k.header.stamp.nanos();
        if self.c.last_stamp.is_some_and(|s| stamp < s) {
            return Ok(());
        }
        self.c.last_stamp = Some(stamp);
        if !self.hold.active() {
            self.c.cycle(k, sent_ns)?;
        }
        Ok(())
    }
}

impl NodeTask for FullBodyTask {
    fn register(&mut self, poller: &mut Poller) -> std::io::Result<()> {
        match &mut self.kin {
            KinInput::Topic(kin) => poller.register(&mut kin.sub, 0)?,
            KinInput::Composed(c) => c.register(poller, 2)?,
        }
        self.hold.register(poller, 1)
    }

    fn parameters(&mut self, set: &ParamSet, _changed: &[String]) {
        if let Some(p) = retune(set, &mut self.hold) {
            self.c.apply_params(p);
        }
    }

    fn wake(&mut self) -> anyhow::Result<()> {
        self.c.out.cmd.poll()?;
        loop {
            let next = match &mut self.kin {
                KinInput::Topic(kin) => kin.take().map(|t| {
                    self.hold.feed(0);
                    (t.msg, t.sent_ns)
                }),
                KinInput::Composed(c) => c.next(&mut self.hold),
            };
            let Some((k, sent_ns)) = next else { break };
            self.answer(&k, sent_ns)?;
        }
        self.c.out.serve_hold(&mut self.hold, Vec::new)?;
        Ok(())
    }
}

/// Runs the full-body law until shutdown.
pub fn run(
    cfg: NodeConfig<ControllerParams>,
    mut node: RosNode,
    shutdown: Shutdown,
) -> anyhow::Result<u8> {
    let p = cfg.params.clone();
    if p.full_body.mass <= 0.0 {
        return Err(usage("full_body.mass is 0: expected the robot's total mass [kg] (gravity compensation needs it)"));
    }
    if p.full_body.damping_joints.len() != p.full_body.damping_values.len() {
        return Err(usage(format!(
            "full_body.damping_joints has {} names, full_body.damping_values {} values: expected one value per name",
            p.full_body.damping_joints.len(),
            p.full_body.damping_values.len()
        )));
    }
    if p.full_body.swing.joints.len() != p.full_body.swing.amplitudes.len() {
        return Err(usage(format!(
            "full_body.swing.joints has {} names, full_body.swing.amplitudes {} values: expected one amplitude per joint",
            p.full_body.swing.joints.len(),
            p.full_body.swing.amplitudes.len()
        )));
    }
    if !(p.full_body.com_target.is_empty() || p.full_body.com_target.len() == 3) {
        return Err(usage("full_body.com_target: expected x y z or nothing"));
    }
    log::info!(
        "full-body law (Hyon 2007): mass {} kg, CoM gains horizontal ({}, {}), vertical ({}, {}){}",
        p.full_body.mass,
        p.full_body.kp_horizontal,
        p.full_body.kd_horizontal,
        p.full_body.kp_vertical,
        p.full_body.kd_vertical,
        if p.full_body.gravity_compensation_only {
            ", gravity compensation only"
        } else {
            ""
        }
    );
    let lq = loop_qos(p.loop_qos);
    let kin = if p.inputs == Inputs::Sensors {
        KinInput::Composed(Composed::new(&cfg, &mut node, lq)?)
    } else {
        KinInput::Topic(Input::new(
            node.subscription::<KinematicState>("kinematic_state", lq)?,
            "kinematic_state",
        ))
    };
    let c = FullBody {
        out: JointOutput::new(&mut node, &p, "full_body")?,
        target: None,
        law: None,
        joints: Vec::new(),
        input: HyonInput::default(),
        support: Support::default(),
        to_support: None,
        reach: None,
        last_stamp: None,
        markers: RatedPublisher::new(
            &mut node,
            "controller/markers",
            default_qos(),
            p.full_body.markers_rate,
        )?,
        p,
    };
    let (inputs, encoders) = match &kin {
        KinInput::Topic(_) => (&["kinematic_state"][..], Encoders::Subscribe),
        KinInput::Composed(_) => (&composed::INPUTS[..], Encoders::Fed),
    };
    let encoders = if c.p.mode == Mode::Realtime {
        encoders
    } else {
        Encoders::Off
    };
    let hold = JointHold::new(
        &mut node,
        inputs,
        c.p.watchdog.deadline,
        c.p.watchdog.recover_time,
        encoders,
        loop_qos(c.p.loop_qos),
        HoldGains::from_params(&c.p).map_err(usage)?,
    )?;
    let mut task = FullBodyTask { c, kin, hold };
    let spun = dds_link::spin(
        &mut node,
        &cfg,
        &shutdown,
        Duration::from_millis(1),
        &mut task,
    )?;
    let FullBodyTask { mut c, kin, hold } = task;
    let mut stats = c.out.report(&hold);
    stats.include(&[], &spun.allocations.counters());
    match &kin {
        KinInput::Topic(kin) => {
            stats.add("decode_errors", kin.decode_errors());
            stats.add("refused", kin.refused());
            stats.include(&[("kin_latency", &kin.latency)], &[]);
        }
        KinInput::Composed(e) => {
            let (decode_errors, refused) = e.input_counts();
            stats.add("decode_errors", decode_errors);
            stats.add("refused", refused);
            stats.include(
                &[
                    ("joint_states_latency", &e.joints.latency),
                    ("estimate", &e.estimate),
                ],
                &[("rejected", e.counts.0), ("invalid_cop", e.counts.1)],
            );
        }
    }
    stats.finish("balance_controller", cfg.common.stats.as_deref());
    drop((kin, c, hold));
    drop(node);
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use balance_msgs::Point;

    fn state() -> KinematicState {
        let p = |x: f64, y: f64| Point { x, y, z: 0.0 };
        KinematicState {
            contact_names: vec![
                "l_heel".into(),
                "l_toe".into(),
                "r_heel".into(),
                "r_toe".into(),
            ],
            contact_positions: vec![p(-0.1, 0.1), p(0.2, 0.1), p(-0.1, -0.1), p(0.2, -0.1)],
            ..Default::default()
        }
    }

    #[test]
    fn the_support_is_every_contact_point_or_the_named_ones_in_that_order() {
        let k = state();
        let all = Support::resolve(&[], &k).unwrap();
        assert_eq!(all.indices, vec![0, 1, 2, 3]);
        assert_eq!(all.names, k.contact_names);
        assert!((all.centre(&k) - Vector3::new(0.05, 0.0, 0.0)).norm() < 1e-12);
        let right = Support::resolve(&["r_toe".into(), "r_heel".into()], &k).unwrap();
        assert_eq!(right.indices, vec![3, 2]);
        assert_eq!(right.names, vec!["r_toe".to_string(), "r_heel".to_string()]);
        assert!((right.centre(&k) - Vector3::new(0.05, -0.1, 0.0)).norm() < 1e-12);
        let e = Support::resolve(&["r_ankle".into()], &k).unwrap_err();
        assert!(e.contains("`r_ankle`") && e.contains("l_heel"), "{e}");
    }

    #[test]
    fn the_law_s_input_has_the_support_s_points_and_their_jacobian_rows() {
        let mut k = state();
        k.jacobian_columns = 1;
        k.contact_jacobians = (0..12).map(f64::from).collect();
        let right = Support::resolve(&["r_toe".into()], &k).unwrap();
        let mut input = HyonInput::default();
        hyon_input(&k, &right, &mut input).unwrap();
        assert_eq!(input.contacts, vec![Vector3::new(0.2, -0.1, 0.0)]);
        assert_eq!(input.contact_jacobians, vec![9.0, 10.0, 11.0]);
        k.contact_jacobians.truncate(10);
        assert!(hyon_input(&k, &right, &mut input).is_err());
    }
}
