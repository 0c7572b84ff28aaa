//! Parameters of `sim_robot` (the contract of config/ito2017_table1.yaml).
// Outside data (samples, parameters) is never indexed unchecked here (#20).
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

use balance_core::disturbance::{Disturbance, DisturbanceKind, Profile};
use node_runtime::tick::Overrun;
use node_runtime::{LoopQos, Mode, Range};
use planar_sim::planar_model::PlanarParams;

node_runtime::param_enum! {
    /// `model`: the planar model of Ito 2017 or a URDF robot on the multibody simulator.
    pub enum PlantModel {
        Planar = "planar",
        Urdf = "urdf",
    }
}

node_runtime::param_enum! {
    /// `disturbance.kind` of the planar model: none, a slope (eq. 21) or a constant force.
    pub enum DisturbanceParam {
        None = "none",
        Slope = "slope",
        Force = "force",
    }
}

node_runtime::parameters! {
    /// The simulator's parameters.
    pub struct SimParams {
        /// Robot model: planar (Ito 2017 Fig. 2) or urdf (a floating-base robot from urdf.file on compliant contacts).
        model: PlantModel = PlantModel::Planar, Range::OneOf(PlantModel::NAMES), fixed;
        /// QoS of the 1 kHz loop topics: reliable (lockstep needs it) or sensor_data (best-effort, for realtime).
        loop_qos: LoopQos = LoopQos::Reliable, Range::OneOf(LoopQos::NAMES), fixed;
        /// lockstep: step k+1 only after the command stamped t_k arrives; realtime: 1 kHz on the wall clock.
        mode: Mode = Mode::Lockstep, Range::OneOf(Mode::NAMES), fixed;
        /// Integration and sensor period [s] (RK4).
        dt: f64 = 0.001, Range::float(1e-5, 0.1), fixed;
        /// Simulated duration [s].
        duration: f64 = 15.0, Range::float(0.0, 1e6), fixed;
        /// Gravitational acceleration [m/s^2].
        gravity: f64 = 9.81, Range::float(0.0, 100.0), fixed;
        /// The planar model of Ito 2017 Fig. 2 (Table 1): the `planar.*` parameters.
        planar: group SimPlanarParams;
        /// Initial ankle angle theta_0 [rad] (Table 1).
        initial_theta: f64 = 0.0, Range::float(-1.0, 1.0), fixed;
        /// Realtime: a command older than this [s of simulated time, since the step it answered] is not applied any more: the robot side times out as a hardware interface does, applying zero torque plus joint damping (command_timeout_damping) until a command comes (0: never; lockstep waits for every command instead).
        command_timeout: f64 = 0.02, Range::float(0.0, 60.0), fixed;
        /// The joint damping applied while the command has timed out [N m s/rad], per joint: tau = -D q' (a motor driver's damped stop; no torque is held).
        command_timeout_damping: f64 = 1.0, Range::float(0.0, 1e4), fixed;
        /// The planar model's disturbance (eq. 21, Figs. 6-8): the `disturbance.*` parameters.
        disturbance: group SimDisturbanceParams;
        /// Name of the simulated joint in /joint_states and /joint_commands.
        joint_name: String = "ankle_pitch".to_string(), Range::Any, fixed;
        /// Names of the two load cells (heel, toe) in /load_cells.
        cell_names: Vec<String> = vec!["heel".to_string(), "toe".to_string()], Range::Any, fixed;
        /// frame_id of the load cell and joint state messages.
        frame_id: String = "foot".to_string(), Range::Any, fixed;
        /// The one controller the robot obeys (docs/safety.md): a node name (relative names are in this node's namespace); joint_commands from any other node's writer are dropped, counted and logged. Empty: the first node to send a valid command is the commander from then on. Set at run time, it is the handover: from the next sample on only the named node is obeyed.
        commander: String = String::new(), Range::Any, dynamic;
        /// Lockstep: wall seconds to wait for the first command (peers discovering each other).
        handshake_timeout: f64 = 30.0, Range::float(0.1, 3600.0), fixed;
        /// Before step 0, wait (up to handshake_timeout) until joint_states and load_cells have this many subscribers (2 with a recorder).
        handshake_min_subscribers: i64 = 0, Range::int(0, 100), fixed;
        /// Realtime: busy-wait this long before each tick instead of sleeping [µs] (absorbs late wake-ups; costs CPU).
        realtime_spin_us: i64 = 30, Range::int(0, 900), fixed;
        /// Realtime: a tick that wakes more than a tenth of a step late restarts the 1 kHz grid there (rephase: the world waits out the stall, sim time lags the wall clock) or keeps it (catch_up: the missed steps follow back to back, as a hardware clock).
        realtime_overrun: Overrun = Overrun::Rephase, Range::OneOf(Overrun::NAMES), fixed;
        /// Sim seconds between `loop_timing` reports (end-to-end latency and deadline misses, which the controller status carries); 0: none.
        loop_timing_period: f64 = 0.1, Range::float(0.0, 3600.0), fixed;
        /// Lockstep: wall seconds to wait for a command before giving up on a silent peer.
        step_timeout: f64 = 5.0, Range::float(0.01, 3600.0), fixed;
        /// End the run when the robot falls (exit status 3).
        stop_on_fall: bool = true, Range::Any, fixed;
        /// The URDF robot's true link poses on /tf, every link (fixed ones too) under tf_prefix with world as the root, at tf_rate in simulated time (0: none), beside the state estimator's estimate (#26).
        tf_rate: f64 = 100.0, Range::float(0.0, 1e4), fixed;
        /// The URDF robot's ground truth as visualization_msgs/MarkerArray on `markers` at this rate in simulated time (0: none): CoM and its ground projection, CoP, support polygon, contact forces, the push, the slope board.
        markers_rate: f64 = 20.0, Range::float(0.0, 1000.0), fixed;
        /// The prefix of the ground truth's frames on /tf (`ground_truth/pelvis`, ...).
        tf_prefix: String = "ground_truth/".to_string(), Range::Any, fixed;
        /// Write the ground-truth trajectory as CSV here ('' = none).
        output_csv: String = String::new(), Range::Any, fixed;
        /// The URDF robot on the multibody simulator: the `urdf.*` parameters.
        urdf: group SimUrdfParams;
        /// The compliant contact model: the `contact.*` parameters.
        contact: group SimContactParams;
        /// The ground and the slope board: the `ground.*` parameters.
        ground: group SimGroundParams;
        /// The pushes applied to the robot (Hyon 2007 Figs. 10, 12, 14-16): the `pushes.*` parameters.
        pushes: group SimPushesParams;
        /// The sensor noise: the `noise.*` parameters.
        noise: group SimNoiseParams;
        /// The joints' motors and gears (Coulomb friction, torque lag, delay): the `actuator.*` parameters.
        actuator: group SimActuatorParams;
    }
}

node_runtime::parameters! {
    /// sim_robot: the `planar.*` parameters.
    pub struct SimPlanarParams {
        /// Body mass M [kg] (Table 1).
        body_mass: f64 = 4.0, Range::float(1e-6, 1e4), fixed;
        /// Distance L of the body CoM from the ankle [m] (Table 1).
        com_distance: f64 = 0.15, Range::float(1e-6, 10.0), fixed;
        /// Body inertia I about the ankle [kg m^2] (M L^2 by default).
        body_inertia: f64 = 0.09, Range::float(1e-9, 1e4), fixed;
        /// Foot half-length l, ankle to toe or heel [m] (Table 1).
        foot_half_length: f64 = 0.06, Range::float(1e-4, 1.0), fixed;
        /// Foot mass m [kg] (4.12 kg robot minus the 4 kg body).
        foot_mass: f64 = 0.12, Range::float(1e-6, 1e4), fixed;
        /// Foot rotation beyond which the robot has fallen [rad].
        fall_angle: f64 = 0.5, Range::float(0.01, 1.5), fixed;
        /// Hold the foot to the ground: it never tips and the load cells read tension (Ito 2017 Sec. 2.3.1's assumption, as its simulations ran).
        pinned_foot: bool = false, Range::Any, fixed;
    }
}

node_runtime::parameters! {
    /// sim_robot: the `disturbance.*` parameters.
    pub struct SimDisturbanceParams {
        /// Disturbance: none, slope (eq. 21) or force (constant force on the body CoM).
        kind: DisturbanceParam = DisturbanceParam::None, Range::OneOf(DisturbanceParam::NAMES), fixed;
        /// Slope angle alpha [rad] (eq. 21).
        angle: f64 = 0.0, Range::float(-1.0, 1.0), fixed;
        /// Constant force F_x, F_y on the body [N] (kind: force).
        force_x: f64 = 0.0, Range::float(-1e4, 1e4), fixed;
        /// Vertical component F_y [N] (kind: force).
        force_y: f64 = 0.0, Range::float(-1e4, 1e4), fixed;
        /// Onset time of the disturbance [s].
        start_time: f64 = 0.0, Range::float(0.0, 1e6), fixed;
        /// Linear ramp duration Delta T from 0 to full [s] (Fig. 8); 0 is a step.
        ramp_time: f64 = 0.0, Range::float(0.0, 1e6), fixed;
        /// Piecewise profile times [s]; when set, replaces onset/ramp (values: angle for a slope, factor for a force).
        profile_times: Vec<f64> = vec![], Range::float(0.0, 1e6), fixed;
        /// Piecewise profile values, one per time.
        profile_values: Vec<f64> = vec![], Range::Any, fixed;
    }
}

node_runtime::parameters! {
    /// sim_robot: the `urdf.*` parameters.
    pub struct SimUrdfParams {
        /// urdf: the robot's URDF file.
        file: String = String::new(), Range::Any, fixed;
        /// urdf: the contact points (frames), each with a load cell under it.
        contact_frames: Vec<String> = vec![], Range::Any, fixed;
        /// urdf: the load cells' names in /load_cells, one per contact frame (empty: the frame names).
        cell_names: Vec<String> = vec![], Range::Any, fixed;
        /// urdf: the IMU's frame, rigidly on the root link (empty: the root link).
        imu_frame: String = String::new(), Range::Any, fixed;
        /// urdf: joints set at start (names), with urdf.initial_positions; the others start at 0.
        initial_joints: Vec<String> = vec![], Range::Any, fixed;
        /// urdf: their positions [rad or m].
        initial_positions: Vec<f64> = vec![], Range::float(-100.0, 100.0), fixed;
        /// urdf: the root's start position x y [m]; its height puts the contact points on the ground.
        initial_xy: Vec<f64> = vec![0.0, 0.0], Range::float(-1e4, 1e4), fixed;
        /// urdf: integration substeps per dt (semi-implicit Euler; stiff contacts need several).
        substeps: i64 = 10, Range::int(1, 1000), fixed;
        /// urdf: stops at the URDF's joint position limits (a spring and damper beyond a bound that only push back), as Gazebo and MuJoCo enforce a URDF's limits; false: not enforced. Either way each joint that leaves its range is logged.
        joint_stops: bool = true, Range::Any, fixed;
        /// urdf: the stops' stiffness [N m/rad].
        stop_stiffness: f64 = 1e4, Range::float(0.0, 1e9), fixed;
        /// urdf: the stops' damping [N m s/rad].
        stop_damping: f64 = 10.0, Range::float(0.0, 1e6), fixed;
        /// urdf: viscous joint friction [N m s/rad].
        joint_damping: f64 = 0.0, Range::float(0.0, 1e4), fixed;
        /// urdf: the robot has fallen when its CoM is below this fraction of its start height above the ground.
        fall_fraction: f64 = 0.5, Range::float(0.0, 1.0), fixed;
    }
}

node_runtime::parameters! {
    /// sim_robot: the `contact.*` parameters.
    pub struct SimContactParams {
        /// urdf: contact normal stiffness [N/m] per contact point.
        k_normal: f64 = 1e5, Range::float(1.0, 1e9), fixed;
        /// urdf: contact normal damping [N s/m].
        c_normal: f64 = 1e3, Range::float(0.0, 1e7), fixed;
        /// urdf: tangential (stick) stiffness [N/m].
        k_tangent: f64 = 1e5, Range::float(1.0, 1e9), fixed;
        /// urdf: tangential damping [N s/m].
        c_tangent: f64 = 1e3, Range::float(0.0, 1e7), fixed;
        /// urdf: Coulomb friction coefficient.
        mu: f64 = 1.0, Range::float(0.0, 10.0), fixed;
    }
}

node_runtime::parameters! {
    /// sim_robot: the `ground.*` parameters.
    pub struct SimGroundParams {
        /// urdf: the board's slope key frame times [s] (piecewise linear in between; empty: flat).
        times: Vec<f64> = vec![], Range::float(0.0, 1e6), fixed;
        /// urdf: the board's pitch at each key time [rad] (positive: the ground falls toward +x).
        pitch: Vec<f64> = vec![], Range::float(-1.5, 1.5), fixed;
        /// urdf: the board's roll at each key time [rad] (empty: 0).
        roll: Vec<f64> = vec![], Range::float(-1.5, 1.5), fixed;
        /// urdf: the point the board turns about [m].
        pivot: Vec<f64> = vec![0.0, 0.0, 0.0], Range::float(-1e4, 1e4), fixed;
        /// urdf: flat-topped blocks on the board, x_min x_max y_min y_max height per block (board coordinates from the pivot) [m]: a step under one foot.
        blocks: Vec<f64> = vec![], Range::float(-1e4, 1e4), fixed;
    }
}

node_runtime::parameters! {
    /// sim_robot: the `pushes.*` parameters.
    pub struct SimPushesParams {
        /// urdf: pushes: the frame each acts at (its origin, or pushes.offsets in it).
        frames: Vec<String> = vec![], Range::Any, fixed;
        /// urdf: their forces, x y z per push, world frame [N].
        forces: Vec<f64> = vec![], Range::float(-1e5, 1e5), fixed;
        /// urdf: the pushes' start times [s].
        start: Vec<f64> = vec![], Range::float(0.0, 1e6), fixed;
        /// urdf: the pushes' durations [s].
        duration: Vec<f64> = vec![], Range::float(0.0, 1e6), fixed;
        /// urdf: where each push acts, x y z per push in its frame [m] (empty: at the frame origins).
        offsets: Vec<f64> = vec![], Range::float(-100.0, 100.0), fixed;
    }
}

node_runtime::parameters! {
    /// sim_robot: the `actuator.*` parameters (multibody_sim::actuator; all 0: ideal).
    pub struct SimActuatorParams {
        /// urdf: Coulomb friction torque of every joint [N m], -F_c tanh(q'/coulomb_velocity).
        coulomb_friction: f64 = 0.0, Range::float(0.0, 1e3), fixed;
        /// urdf: the joint rate over which the Coulomb torque builds up [rad/s].
        coulomb_velocity: f64 = 0.01, Range::float(1e-6, 10.0), fixed;
        /// urdf: first-order torque-tracking time constant of the motors [s] (0: none).
        torque_lag: f64 = 0.0, Range::float(0.0, 1.0), fixed;
        /// urdf: sensor-to-actuator delay [s], rounded to whole steps of dt (0: none).
        delay: f64 = 0.0, Range::float(0.0, 1.0), fixed;
        /// urdf: half the gears' backlash [rad] (0: none): the motor turns this far either way before the joint feels it.
        backlash: f64 = 0.0, Range::float(0.0, 1.0), fixed;
        /// urdf: the engaged gear's stiffness [N m/rad], with backlash (a small planetary gearhead).
        gear_stiffness: f64 = 50.0, Range::float(1e-3, 1e7), fixed;
        /// urdf: the motor's rotor inertia reflected to the joint [kg m^2], with backlash (Maxon RE25, 1.07e-6, behind 28:1).
        motor_inertia: f64 = 8.4e-4, Range::float(1e-9, 1e3), fixed;
    }
}

node_runtime::parameters! {
    /// sim_robot: the `noise.*` parameters.
    pub struct SimNoiseParams {
        /// urdf: joint position noise (standard deviation) [rad].
        joint_position: f64 = 0.0, Range::float(0.0, 10.0), fixed;
        /// urdf: joint velocity noise [rad/s].
        joint_velocity: f64 = 0.0, Range::float(0.0, 100.0), fixed;
        /// urdf: encoder resolution [rad] (0: none).
        encoder_step: f64 = 0.0, Range::float(0.0, 1.0), fixed;
        /// urdf: gyro noise [rad/s].
        gyro: f64 = 0.0, Range::float(0.0, 100.0), fixed;
        /// urdf: accelerometer noise [m/s^2].
        accelerometer: f64 = 0.0, Range::float(0.0, 100.0), fixed;
        /// urdf: load-cell noise [N].
        load_cell: f64 = 0.0, Range::float(0.0, 1e4), fixed;
        /// urdf: load-cell resolution [N] (0: none).
        load_cell_step: f64 = 0.0, Range::float(0.0, 1e4), fixed;
        /// urdf: the noise generator's seed.
        seed: i64 = 1, Range::int(1, i64::MAX), fixed;
    }
}

impl SimParams {
    pub fn planar(&self) -> PlanarParams {
        PlanarParams {
            body_mass: self.planar.body_mass,
            com_distance: self.planar.com_distance,
            body_inertia: self.planar.body_inertia,
            foot_half_length: self.planar.foot_half_length,
            foot_mass: self.planar.foot_mass,
            gravity: self.gravity,
            fall_angle: self.planar.fall_angle,
            pinned_foot: self.planar.pinned_foot,
        }
    }

    /// The disturbance, or an error naming the inconsistent parameters.
    pub fn disturbance(&self) -> Result<Disturbance, String> {
        let kind = match self.disturbance.kind {
            DisturbanceParam::Slope => DisturbanceKind::Slope {
                angle: self.disturbance.angle,
            },
            DisturbanceParam::Force => DisturbanceKind::Force {
                fx: self.disturbance.force_x,
                fy: self.disturbance.force_y,
            },
            DisturbanceParam::None => DisturbanceKind::None,
        };
        let (t, v) = (
            &self.disturbance.profile_times,
            &self.disturbance.profile_values,
        );
        if t.len() != v.len() {
            return Err(format!(
                "disturbance.profile_times has {} entries but disturbance.profile_values has {}: expected equal lengths",
                t.len(),
                v.len()
            ));
        }
        if t.windows(2).any(|w| matches!(w, [a, b] if b < a)) {
            return Err("disturbance.profile_times must not decrease".into());
        }
        let profile = if t.is_empty() {
            Profile::Onset {
                start: self.disturbance.start_time,
                ramp: self.disturbance.ramp_time,
            }
        } else {
            Profile::Piecewise(t.iter().copied().zip(v.iter().copied()).collect())
        };
        Ok(Disturbance { kind, profile })
    }
}
