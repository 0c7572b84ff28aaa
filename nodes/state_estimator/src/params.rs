//! The state estimator's parameters and its set-up from them, without DDS: the node
//! (`main.rs`) and the balance controller, which composes the same estimator in its
//! process when it reads the sensors itself (`inputs: sensors`, full-body law), build it
//! here from the same `state_estimator` section of a parameter file.

use crate::estimator::{Estimator, FloatingSetup};
use crate::leg_odometry::LegOdometry;
use crate::velocity_filter::VelocityFilter;
use nalgebra::Vector3;
use node_runtime::{LoopQos, Range};
use robot_model::Model;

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

/// The floating-base set-up from the parameters, each name checked against the model.
pub fn floating_setup(model: &Model, p: &StateParams) -> Result<FloatingSetup, String> {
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

/// The estimator `p` describes, with the URDF's text (for `robot_description`); an error
/// names the parameter.
pub fn estimator(p: &StateParams) -> Result<(Estimator, String), String> {
    let (model, urdf) = Model::from_file_with_text(std::path::Path::new(&p.urdf_file))
        .map_err(|e| format!("urdf_file: {e}"))?;
    let contacts = model
        .frame_indices(&p.contact_frames)
        .map_err(|e| format!("contact_frames: {e}"))?;
    let tasks = model
        .frame_indices(&p.task_frames)
        .map_err(|e| format!("task_frames: {e}"))?;
    let floating = (p.base == Base::Floating)
        .then(|| floating_setup(&model, p))
        .transpose()?;
    let filter = (p.velocity_source == VelocitySource::Differentiate)
        .then(|| VelocityFilter::new(p.velocity_filter_cutoff, model.nq()));
    let est = Estimator::new(
        model,
        contacts,
        p.contact_frames.clone(),
        filter,
        p.unknown_joints == UnknownJoints::Ignore,
        floating,
    )
    .with_tasks(tasks, p.task_frames.clone());
    Ok((est, urdf))
}
