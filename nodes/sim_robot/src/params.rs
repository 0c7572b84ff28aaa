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
        /// Body mass M [kg] (Table 1).
        planar__body_mass: f64 = 4.0, Range::float(1e-6, 1e4), fixed;
        /// Distance L of the body CoM from the ankle [m] (Table 1).
        planar__com_distance: f64 = 0.15, Range::float(1e-6, 10.0), fixed;
        /// Body inertia I about the ankle [kg m^2] (M L^2 by default).
        planar__body_inertia: f64 = 0.09, Range::float(1e-9, 1e4), fixed;
        /// Foot half-length l, ankle to toe or heel [m] (Table 1).
        planar__foot_half_length: f64 = 0.06, Range::float(1e-4, 1.0), fixed;
        /// Foot mass m [kg] (4.12 kg robot minus the 4 kg body).
        planar__foot_mass: f64 = 0.12, Range::float(1e-6, 1e4), fixed;
        /// Foot rotation beyond which the robot has fallen [rad].
        planar__fall_angle: f64 = 0.5, Range::float(0.01, 1.5), fixed;
        /// Initial ankle angle theta_0 [rad] (Table 1).
        initial_theta: f64 = 0.0, Range::float(-1.0, 1.0), fixed;
        /// Realtime: a command older than this [s of simulated time, since the step it answered] is not applied any more: the robot side times out as a hardware interface does, applying zero torque plus joint damping (command_timeout_damping) until a command comes (0: never; lockstep waits for every command instead).
        command_timeout: f64 = 0.02, Range::float(0.0, 60.0), fixed;
        /// The joint damping applied while the command has timed out [N m s/rad], per joint: tau = -D q' (a motor driver's damped stop; no torque is held).
        command_timeout_damping: f64 = 1.0, Range::float(0.0, 1e4), fixed;
        /// Disturbance: none, slope (eq. 21) or force (constant force on the body CoM).
        disturbance__kind: DisturbanceParam = DisturbanceParam::None, Range::OneOf(DisturbanceParam::NAMES), fixed;
        /// Slope angle alpha [rad] (eq. 21).
        disturbance__angle: f64 = 0.0, Range::float(-1.0, 1.0), fixed;
        /// Constant force F_x, F_y on the body [N] (kind: force).
        disturbance__force_x: f64 = 0.0, Range::float(-1e4, 1e4), fixed;
        /// Vertical component F_y [N] (kind: force).
        disturbance__force_y: f64 = 0.0, Range::float(-1e4, 1e4), fixed;
        /// Onset time of the disturbance [s].
        disturbance__start_time: f64 = 0.0, Range::float(0.0, 1e6), fixed;
        /// Linear ramp duration Delta T from 0 to full [s] (Fig. 8); 0 is a step.
        disturbance__ramp_time: f64 = 0.0, Range::float(0.0, 1e6), fixed;
        /// Piecewise profile times [s]; when set, replaces onset/ramp (values: angle for a slope, factor for a force).
        disturbance__profile_times: Vec<f64> = vec![], Range::float(0.0, 1e6), fixed;
        /// Piecewise profile values, one per time.
        disturbance__profile_values: Vec<f64> = vec![], Range::Any, fixed;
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
        /// Write the ground-truth trajectory as CSV here ('' = none).
        output_csv: String = String::new(), Range::Any, fixed;
        /// urdf: the robot's URDF file.
        urdf__file: String = String::new(), Range::Any, fixed;
        /// urdf: the contact points (frames), each with a load cell under it.
        urdf__contact_frames: Vec<String> = vec![], Range::Any, fixed;
        /// urdf: the load cells' names in /load_cells, one per contact frame (empty: the frame names).
        urdf__cell_names: Vec<String> = vec![], Range::Any, fixed;
        /// urdf: the IMU's frame, rigidly on the root link (empty: the root link).
        urdf__imu_frame: String = String::new(), Range::Any, fixed;
        /// urdf: joints set at start (names), with urdf.initial_positions; the others start at 0.
        urdf__initial_joints: Vec<String> = vec![], Range::Any, fixed;
        /// urdf: their positions [rad or m].
        urdf__initial_positions: Vec<f64> = vec![], Range::float(-100.0, 100.0), fixed;
        /// urdf: the root's start position x y [m]; its height puts the contact points on the ground.
        urdf__initial_xy: Vec<f64> = vec![0.0, 0.0], Range::float(-1e4, 1e4), fixed;
        /// urdf: integration substeps per dt (semi-implicit Euler; stiff contacts need several).
        urdf__substeps: i64 = 10, Range::int(1, 1000), fixed;
        /// urdf: viscous joint friction [N m s/rad].
        urdf__joint_damping: f64 = 0.0, Range::float(0.0, 1e4), fixed;
        /// urdf: the robot has fallen when its CoM is below this fraction of its start height above the ground.
        urdf__fall_fraction: f64 = 0.5, Range::float(0.0, 1.0), fixed;
        /// urdf: contact normal stiffness [N/m] per contact point.
        contact__k_normal: f64 = 1e5, Range::float(1.0, 1e9), fixed;
        /// urdf: contact normal damping [N s/m].
        contact__c_normal: f64 = 1e3, Range::float(0.0, 1e7), fixed;
        /// urdf: tangential (stick) stiffness [N/m].
        contact__k_tangent: f64 = 1e5, Range::float(1.0, 1e9), fixed;
        /// urdf: tangential damping [N s/m].
        contact__c_tangent: f64 = 1e3, Range::float(0.0, 1e7), fixed;
        /// urdf: Coulomb friction coefficient.
        contact__mu: f64 = 1.0, Range::float(0.0, 10.0), fixed;
        /// urdf: the board's slope key frame times [s] (piecewise linear in between; empty: flat).
        ground__times: Vec<f64> = vec![], Range::float(0.0, 1e6), fixed;
        /// urdf: the board's pitch at each key time [rad] (positive: the ground falls toward +x).
        ground__pitch: Vec<f64> = vec![], Range::float(-1.5, 1.5), fixed;
        /// urdf: the board's roll at each key time [rad] (empty: 0).
        ground__roll: Vec<f64> = vec![], Range::float(-1.5, 1.5), fixed;
        /// urdf: the point the board turns about [m].
        ground__pivot: Vec<f64> = vec![0.0, 0.0, 0.0], Range::float(-1e4, 1e4), fixed;
        /// urdf: pushes: the frame each acts at (its origin, or pushes.offsets in it).
        pushes__frames: Vec<String> = vec![], Range::Any, fixed;
        /// urdf: their forces, x y z per push, world frame [N].
        pushes__forces: Vec<f64> = vec![], Range::float(-1e5, 1e5), fixed;
        /// urdf: the pushes' start times [s].
        pushes__start: Vec<f64> = vec![], Range::float(0.0, 1e6), fixed;
        /// urdf: the pushes' durations [s].
        pushes__duration: Vec<f64> = vec![], Range::float(0.0, 1e6), fixed;
        /// urdf: where each push acts, x y z per push in its frame [m] (empty: at the frame origins).
        pushes__offsets: Vec<f64> = vec![], Range::float(-100.0, 100.0), fixed;
        /// urdf: joint position noise (standard deviation) [rad].
        noise__joint_position: f64 = 0.0, Range::float(0.0, 10.0), fixed;
        /// urdf: joint velocity noise [rad/s].
        noise__joint_velocity: f64 = 0.0, Range::float(0.0, 100.0), fixed;
        /// urdf: encoder resolution [rad] (0: none).
        noise__encoder_step: f64 = 0.0, Range::float(0.0, 1.0), fixed;
        /// urdf: gyro noise [rad/s].
        noise__gyro: f64 = 0.0, Range::float(0.0, 100.0), fixed;
        /// urdf: accelerometer noise [m/s^2].
        noise__accelerometer: f64 = 0.0, Range::float(0.0, 100.0), fixed;
        /// urdf: load-cell noise [N].
        noise__load_cell: f64 = 0.0, Range::float(0.0, 1e4), fixed;
        /// urdf: load-cell resolution [N] (0: none).
        noise__load_cell_step: f64 = 0.0, Range::float(0.0, 1e4), fixed;
        /// urdf: the noise generator's seed.
        noise__seed: i64 = 1, Range::int(1, i64::MAX), fixed;
    }
}

impl SimParams {
    pub fn planar(&self) -> PlanarParams {
        PlanarParams {
            body_mass: self.planar__body_mass,
            com_distance: self.planar__com_distance,
            body_inertia: self.planar__body_inertia,
            foot_half_length: self.planar__foot_half_length,
            foot_mass: self.planar__foot_mass,
            gravity: self.gravity,
            fall_angle: self.planar__fall_angle,
        }
    }

    /// The disturbance, or an error naming the inconsistent parameters.
    pub fn disturbance(&self) -> Result<Disturbance, String> {
        let kind = match self.disturbance__kind {
            DisturbanceParam::Slope => DisturbanceKind::Slope {
                angle: self.disturbance__angle,
            },
            DisturbanceParam::Force => DisturbanceKind::Force {
                fx: self.disturbance__force_x,
                fy: self.disturbance__force_y,
            },
            DisturbanceParam::None => DisturbanceKind::None,
        };
        let (t, v) = (
            &self.disturbance__profile_times,
            &self.disturbance__profile_values,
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
                start: self.disturbance__start_time,
                ramp: self.disturbance__ramp_time,
            }
        } else {
            Profile::Piecewise(t.iter().copied().zip(v.iter().copied()).collect())
        };
        Ok(Disturbance { kind, profile })
    }
}
