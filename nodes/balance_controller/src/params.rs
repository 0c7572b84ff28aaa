//! Parameters of `balance_controller` (the contract of config/ito2017_table1.yaml).

use balance_core::hyon::balancer::BalanceGains;
use balance_core::ito_law::{Feedback, ItoGains};

/// Hyon 2007 Sec. III-D's gains, the `full_body.*` defaults.
const HYON_2007: BalanceGains = BalanceGains::HYON_2007;
use balance_core::stability::StabilityInput;
use node_runtime::{LoopQos, Mode, Range};

node_runtime::param_enum! {
    /// `law`: which balance law the node runs.
    pub enum Law {
        AnkleGrf = "ankle_grf",
        AnkleBiped = "ankle_biped",
        FullBody = "full_body",
    }
}

node_runtime::param_enum! {
    /// `feedback`: what the ankle law integrates, F_H − F_T (law 2) or the CoP (law 20).
    pub enum FeedbackParam {
        ForceDifference = "force_difference",
        Cop = "cop",
    }
}

node_runtime::param_enum! {
    /// `inputs` of the planar and the full-body law: the estimators' topics or the sensors directly.
    pub enum Inputs {
        Estimators = "estimators",
        Sensors = "sensors",
    }
}

node_runtime::param_enum! {
    /// `gain_design.method`: the gains as given, or designed by LQR (Sec. 4.3).
    pub enum GainDesign {
        Given = "given",
        Lqr = "lqr",
    }
}

node_runtime::param_enum! {
    /// `full_body.cop_region`: where the desired CoP may lie (eqs. 30-32).
    pub enum CopRegionParam {
        Hull = "hull",
        Unilateral = "unilateral",
    }
}

node_runtime::parameters! {
    /// The controller's parameters.
    pub struct ControllerParams {
        /// Control law: ankle_grf (Ito 2017 eqs. 1, 2, 20, 22), ankle_biped (the same per plane on a multi-DoF biped, Sec. 2.4) or full_body (Hyon 2007 eqs. 21-32 with 28: every joint, from kinematic_state's contact Jacobians).
        law: Law = Law::AnkleGrf, Range::OneOf(Law::NAMES), fixed;
        /// Integrated feedback: force_difference (eq. 2, F_H - F_T) or cop (eq. 20, P_d - P_cop).
        feedback: FeedbackParam = FeedbackParam::ForceDifference, Range::OneOf(FeedbackParam::NAMES), fixed;
        /// QoS of the 1 kHz loop topics: reliable (lockstep needs it) or sensor_data (best-effort, for realtime).
        loop_qos: LoopQos = LoopQos::Reliable, Range::OneOf(LoopQos::NAMES), fixed;
        /// Inputs: estimators (kinematic_state + cop; full_body: kinematic_state) or sensors (not with ankle_biped, which refuses it; one DDS hop fewer on the critical path, two for full_body: ankle_grf reads joint_states + load_cells; full_body composes the state and CoP estimators in its process, configured by their state_estimator and cop_estimator parameter sections, and reads joint_states, imu and load_cells).
        inputs: Inputs = Inputs::Estimators, Range::OneOf(Inputs::NAMES), fixed;
        /// inputs = sensors: the heel and toe load cells in load_cells.
        cell_names: Vec<String> = vec!["heel".to_string(), "toe".to_string()], Range::Any, fixed;
        /// inputs = sensors: contact when F_H + F_T exceeds this [N]; a cell outside [-50, 2000] N is a fault.
        contact_threshold: f64 = 1.0, Range::float(0.0, 1e5), dynamic;
        /// lockstep (compute on matching stamps) or realtime (react to the newest data).
        mode: Mode = Mode::Lockstep, Range::OneOf(Mode::NAMES), fixed;
        /// One commander per robot (docs/safety.md): with another writer on joint_commands, send only while the robot side's `commander` names this controller; false: send anyway (the robot side still obeys one).
        exclusive: bool = true, Range::Any, fixed;
        /// Derivative gain K_d [N m s/rad].
        kd: f64 = 1.25, Range::float(0.0, 1e4), dynamic;
        /// Proportional gain K_p [N m/rad].
        kp: f64 = 6.0, Range::float(0.0, 1e5), dynamic;
        /// Integral gain K_f on F_H - F_T [m/s] (eq. 2) or on the CoP error [N/s] (eq. 20).
        kf: f64 = 0.075, Range::float(0.0, 1e5), dynamic;
        /// The ankle law's gain design (Ito 2017 Sec. 4.3): the `gain_design.*` parameters.
        gain_design: group ControllerGainDesignParams;
        /// theta_d of the position term [rad].
        theta_d: f64 = 0.0, Range::float(-1.5, 1.5), dynamic;
        /// Desired CoP P_d [m] (eq. 20).
        desired_cop: f64 = 0.0, Range::float(-1.0, 1.0), dynamic;
        /// Desired F_H - F_T, F_d [N] (eq. 19).
        desired_force_difference: f64 = 0.0, Range::float(-1e5, 1e5), dynamic;
        /// Gravity compensation -M g L sin(theta - dalpha) on (eq. 2) or off (eq. 1).
        gravity_compensation: bool = true, Range::Any, dynamic;
        /// Offset dalpha of the gravity compensation [rad] (eq. 22).
        gravity_compensation_offset: f64 = 0.0, Range::float(-1.5, 1.5), dynamic;
        /// The robot model the law assumes (the pendulum M, L, I, or read from a URDF): the `model.*` parameters.
        model: group ControllerModelParams;
        /// Gravitational acceleration [m/s^2].
        gravity: f64 = 9.81, Range::float(0.0, 100.0), dynamic;
        /// |tau| limit [N m].
        torque_limit: f64 = 50.0, Range::float(0.0, 1e5), dynamic;
        /// Control period, the integration step of the integral term [s].
        control_period: f64 = 0.001, Range::float(1e-5, 1.0), fixed;
        /// Controlled joint (in kinematic_state and joint_commands).
        joint_name: String = "ankle_pitch".to_string(), Range::Any, fixed;
        /// The input watchdog (stale or missing samples put the law in its safe hold): the `watchdog.*` parameters.
        watchdog: group ControllerWatchdogParams;
        /// The safe hold entered on a fault: the `safe.*` parameters.
        safe: group ControllerSafeParams;
        /// Slope the start-up stability analysis assumes [rad] (eq. 21).
        analysis_slope: f64 = 0.1, Range::float(-1.0, 1.0), fixed;
        /// The biped ankle law (Ito 2017 Sec. 2.4 and 4): the `ankle_biped.*` parameters.
        ankle_biped: group ControllerAnkleBipedParams;
        /// Hyon 2007's full-body law: the `full_body.*` parameters.
        full_body: group ControllerFullBodyParams;
    }
}

node_runtime::parameters! {
    /// balance_controller: the `gain_design.*` parameters.
    pub struct ControllerGainDesignParams {
        /// How K_d, K_p and K_f are chosen: given (the kd, kp, kf parameters) or lqr (the optimal design of Ito 2017 Sec. 4.3 for the model.* pendulum with gain_design.friction and the weights; at start-up it replaces kd, kp and kf, which then read back as designed).
        method: GainDesign = GainDesign::Given, Range::OneOf(GainDesign::NAMES), fixed;
        /// gain_design: the viscous friction of the ankle joints together, as identified on the robot [N m s/rad].
        friction: f64 = 0.0, Range::float(0.0, 1e4), fixed;
        /// gain_design: P, the weights on theta, theta_dot and tau_f (Sec. 4.3: 1000, 1, 1).
        state_weights: Vec<f64> = vec![1000.0, 1.0, 1.0], Range::float(0.0, 1e12), fixed;
        /// gain_design: Q, the weight on the joint torque (Sec. 4.3: 30).
        input_weight: f64 = 30.0, Range::float(1e-12, 1e12), fixed;
    }
}

node_runtime::parameters! {
    /// balance_controller: the `model.*` parameters.
    pub struct ControllerModelParams {
        /// The controller's belief of the body mass M [kg].
        body_mass: f64 = 4.0, Range::float(0.0, 1e4), dynamic;
        /// The controller's belief of the CoM distance L [m].
        com_distance: f64 = 0.15, Range::float(0.0, 10.0), dynamic;
        /// Body inertia about the ankle I [kg m^2], for the stability analysis only.
        body_inertia: f64 = 0.09, Range::float(1e-9, 1e4), dynamic;
        /// Foot half-length l [m]: F_H - F_T = -P_cop N / l (eq. 16).
        foot_half_length: f64 = 0.06, Range::float(1e-4, 1.0), dynamic;
        /// A URDF to take model.body_mass, model.com_distance and model.body_inertia from at start-up (the body above model.pivots, as robot_probe --pendulum prints it); empty: the numbers as given.
        urdf: String = String::new(), Range::Any, fixed;
        /// model.urdf: the pivot joints (a biped's ankle pitches), all on one axis at q = 0.
        pivots: Vec<String> = vec![], Range::Any, fixed;
    }
}

node_runtime::parameters! {
    /// balance_controller: the `watchdog.*` parameters.
    pub struct ControllerWatchdogParams {
        /// Realtime: an input older than this (wall time) trips the watchdog [s].
        deadline: f64 = 0.005, Range::float(1e-4, 60.0), dynamic;
        /// Realtime: after a trip, how long every input must have been fresh (no gap longer than watchdog.deadline) before the law resumes [s]: one trip per burst of late inputs instead of one per late sample, at the price of resuming that much later (0: at the first check with every input fresh).
        recover_time: f64 = 0.01, Range::float(0.0, 60.0), dynamic;
        /// Lockstep: wall time to wait for the matching input before tripping [s] (longer than the realtime deadline: scheduling noise must not change a lockstep result); not before the first CoP has come.
        lockstep_deadline: f64 = 1.0, Range::float(1e-4, 60.0), dynamic;
    }
}

node_runtime::parameters! {
    /// balance_controller: the `safe.*` parameters.
    pub struct ControllerSafeParams {
        /// Safe mode: proportional gain about the posture held at entry [N m/rad] (the ankle; with ankle_biped and full_body, every joint, from joint_states).
        kp: f64 = 6.0, Range::float(0.0, 1e5), dynamic;
        /// Safe mode: damping [N m s/rad] (per joint, as safe.kp).
        kd: f64 = 1.25, Range::float(0.0, 1e5), dynamic;
        /// Safe mode of ankle_biped and full_body: joints with gains of their own (a light joint needs small ones: the hold's command is held between samples and comes late when the controller is descheduled).
        joints: Vec<String> = vec![], Range::Any, dynamic;
        /// Safe mode: K_p of each joint in safe.joints [N m/rad].
        kp_values: Vec<f64> = vec![], Range::float(0.0, 1e5), dynamic;
        /// Safe mode: K_d of each joint in safe.joints [N m s/rad].
        kd_values: Vec<f64> = vec![], Range::float(0.0, 1e5), dynamic;
    }
}

node_runtime::parameters! {
    /// balance_controller: the `ankle_biped.*` parameters.
    pub struct ControllerAnkleBipedParams {
        /// ankle_biped: the joints of the sagittal plane (their mean times pitch_sign is the lean toward +x).
        pitch_joints: Vec<String> = vec![], Range::Any, fixed;
        /// ankle_biped: +1 or -1: the sign from the joints' angle to the lean toward +x.
        pitch_sign: f64 = 1.0, Range::float(-1.0, 1.0), fixed;
        /// ankle_biped: the joints of the frontal plane.
        roll_joints: Vec<String> = vec![], Range::Any, fixed;
        /// ankle_biped: +1 or -1: the sign from the joints' angle to the lean toward +y.
        roll_sign: f64 = -1.0, Range::float(-1.0, 1.0), fixed;
        /// ankle_biped: until this stamp time [s] the posture is held by joint PD (Sec. 4.2.1: 2 s).
        hold_time: f64 = 2.0, Range::float(0.0, 1e6), fixed;
        /// ankle_biped: the holding PD's stiffness [N m/rad].
        hold_kp: f64 = 20.0, Range::float(0.0, 1e5), dynamic;
        /// ankle_biped: the holding PD's damping [N m s/rad].
        hold_kd: f64 = 0.5, Range::float(0.0, 1e5), dynamic;
    }
}

node_runtime::parameters! {
    /// balance_controller: the `full_body.squat.*` parameters.
    pub struct ControllerFullBodySquatParams {
        /// full_body: depth of a balanced squat [m]: the CoM target goes down by this and back each period (a raised cosine; Figs. 5-6); 0: none.
        depth: f64 = 0.0, Range::float(0.0, 1.0), fixed;
        /// full_body: the squat's frequency [Hz].
        frequency: f64 = 0.5, Range::float(0.0, 100.0), fixed;
        /// full_body: when the squat starts [s, stamp time].
        start: f64 = 0.0, Range::float(0.0, 1e6), fixed;
        /// full_body: how many squat periods.
        cycles: f64 = 1.0, Range::float(0.0, 1e6), fixed;
    }
}

node_runtime::parameters! {
    /// balance_controller: the `full_body.swing.*` parameters.
    pub struct ControllerFullBodySwingParams {
        /// full_body: joints swung by a joint PD on top of the law (the torso of Figs. 5-6: waist_pitch); empty: none.
        joints: Vec<String> = vec![], Range::Any, fixed;
        /// full_body: each swing joint's excursion from its starting angle [rad] (a raised cosine).
        amplitudes: Vec<f64> = vec![], Range::float(-10.0, 10.0), fixed;
        /// full_body: the swing's frequency [Hz].
        frequency: f64 = 0.5, Range::float(0.0, 100.0), fixed;
        /// full_body: when the swing starts [s, stamp time].
        start: f64 = 0.0, Range::float(0.0, 1e6), fixed;
        /// full_body: how many swing periods.
        cycles: f64 = 1.0, Range::float(0.0, 1e6), fixed;
        /// full_body: the swing PD's stiffness [N m/rad] (the joints are held at their starting angle outside the swing).
        kp: f64 = 0.0, Range::float(0.0, 1e6), fixed;
        /// full_body: the swing PD's damping [N m s/rad].
        kd: f64 = 0.0, Range::float(0.0, 1e6), fixed;
    }
}

node_runtime::parameters! {
    /// balance_controller: the `full_body.reach.*` parameters.
    pub struct ControllerFullBodyReachParams {
        /// full_body: the task point (of kinematic_state's task_names: the state estimator's task_frames) of a reaching or force task (Hyon eqs. 33-35); empty: none.
        frame: String = String::new(), Range::Any, fixed;
        /// full_body: when the task takes the point [s, stamp time]: anchored where it is then, and free before (a foot resting until it is lifted).
        task_start: f64 = 0.0, Range::float(0.0, 1e6), fixed;
        /// full_body: the reach's excursion x y z [m] of the point's target from where it starts relative to the CoM target (a raised cosine); empty: hold it there.
        offset: Vec<f64> = vec![], Range::float(-10.0, 10.0), fixed;
        /// full_body: the reach's frequency [Hz].
        frequency: f64 = 0.2, Range::float(0.0, 100.0), fixed;
        /// full_body: when the reach starts [s, stamp time].
        start: f64 = 0.0, Range::float(0.0, 1e6), fixed;
        /// full_body: how many reach periods.
        cycles: f64 = 1.0, Range::float(0.0, 1e6), fixed;
        /// full_body: the task point's stiffness K_PF [N/m] (eq. 33).
        kp: f64 = 2000.0, Range::float(0.0, 1e7), fixed;
        /// full_body: the task point's damping K_DF [N s/m] (eq. 33).
        kd: f64 = 100.0, Range::float(0.0, 1e7), fixed;
        /// full_body: a known force x y z [N] the point exerts on something while force_start <= t < force_start + force_duration (a feed-forward on eq. 33); empty: none.
        force: Vec<f64> = vec![], Range::float(-1e5, 1e5), fixed;
        /// full_body: when the known force starts [s, stamp time].
        force_start: f64 = 0.0, Range::float(0.0, 1e6), fixed;
        /// full_body: how long the known force lasts [s].
        force_duration: f64 = 0.0, Range::float(0.0, 1e6), fixed;
        /// full_body: relieve the desired GAF of the known force before the CoP is placed (eq. 35); the PD part of eq. 33 is internal and never relieved.
        compensate: bool = true, Range::Any, fixed;
        /// full_body: the target in the world frame (the paper's r_F^W of the leg reach, Figs. 7-8: where the point is at the first sample plus the motion), handed to eq. 33 relative to the measured CoM each cycle; false: relative to the CoM target.
        world: bool = false, Range::Any, fixed;
        /// full_body: amplitudes x y z [m] of a sine at the reach's frequency from its start for its cycles, added to the target (Fig. 8's sinusoids); empty: none.
        sine: Vec<f64> = vec![], Range::float(-10.0, 10.0), fixed;
        /// full_body: a rise x y z [m] of the target from lift_start over lift_duration, eased (half a cosine) and then held (a foot lifted before it swings); empty: none.
        lift: Vec<f64> = vec![], Range::float(-10.0, 10.0), fixed;
        /// full_body: when the lift starts [s, stamp time].
        lift_start: f64 = 0.0, Range::float(0.0, 1e6), fixed;
        /// full_body: how long the lift takes [s].
        lift_duration: f64 = 1.0, Range::float(1e-3, 1e6), fixed;
    }
}

node_runtime::parameters! {
    /// balance_controller: the `full_body.*` parameters.
    pub struct ControllerFullBodyParams {
        /// full_body: the desired CoP and the CoM target as visualization_msgs/MarkerArray on controller/markers at this rate of the samples' time, in the kinematic state's frame (0: none).
        markers_rate: f64 = 20.0, Range::float(0.0, 1000.0), fixed;
        /// full_body: the robot's total mass M [kg] (gravity compensation M g, eq. 11).
        mass: f64 = 0.0, Range::float(0.0, 1e5), dynamic;
        /// full_body: horizontal CoM stiffness K_PC [N/m] (eq. 29; Hyon Sec. III-D: 100).
        kp_horizontal: f64 = HYON_2007.kp_horizontal, Range::float(0.0, 1e7), dynamic;
        /// full_body: horizontal CoM damping K_DC [N s/m] (Sec. III-D: 50).
        kd_horizontal: f64 = HYON_2007.kd_horizontal, Range::float(0.0, 1e7), dynamic;
        /// full_body: vertical CoM stiffness [N/m] (Sec. III-D: 5000).
        kp_vertical: f64 = HYON_2007.kp_vertical, Range::float(0.0, 1e7), dynamic;
        /// full_body: vertical CoM damping [N s/m] (Sec. III-D: 500).
        kd_vertical: f64 = HYON_2007.kd_vertical, Range::float(0.0, 1e7), dynamic;
        /// full_body: the least normal force the feet keep pressing [N] (the bound on f_uz, Sec. III-A).
        min_normal_force: f64 = HYON_2007.min_normal_force, Range::float(0.0, 1e6), dynamic;
        /// full_body: where the desired CoP is kept (eq. 32): hull (the supporting hull, as the paper; near its edge the far contact points are asked to pull, which lifts a foot) or unilateral (where every contact point is asked to push).
        cop_region: CopRegionParam = CopRegionParam::Hull, Range::OneOf(CopRegionParam::NAMES), dynamic;
        /// full_body: gravity compensation alone, f_u = 0 (the robot is passive: property 2 of Sec. II-B).
        gravity_compensation_only: bool = false, Range::Any, dynamic;
        /// full_body: the CoM target x y z [m] (empty: the CoM at the first cycle).
        com_target: Vec<f64> = vec![], Range::float(-1e4, 1e4), dynamic;
        /// full_body: move the CoM target's horizontal part to the centre of the law's contact points at the first sample over this long [s] from t = 0, eased (Figs. 7-8: the CoM regulated to the centre of the supporting foot); 0: stay at the first CoM (or com_target).
        com_to_support: f64 = 0.0, Range::float(0.0, 1e6), fixed;
        /// full_body: the contact points of kinematic_state the law distributes the GAF over, by name (one sole's corners for single support, Figs. 7-8); empty: all of them.
        contacts: Vec<String> = vec![], Range::Any, fixed;
        /// full_body: joint damping D [N m s/rad] of joints not named in damping_joints (eq. 15; Sec. III-D: 2 for the legs).
        damping_default: f64 = 2.0, Range::float(0.0, 1e4), dynamic;
        /// full_body: joints with their own damping (Sec. III-D: 8 for the torso).
        damping_joints: Vec<String> = vec![], Range::Any, dynamic;
        /// full_body: their damping values, one per name [N m s/rad].
        damping_values: Vec<f64> = vec![], Range::float(0.0, 1e4), dynamic;
        /// full_body: weights of the contact points in the distribution (footnote 2; empty: all 1).
        contact_weights: Vec<f64> = vec![], Range::float(1e-9, 1e9), dynamic;
        /// full_body: yaw moment control gains K_PY [N m/rad], K_DY [N m s/rad] (eq. 40; 0 and 0: eqs. 25-26 instead of 39).
        yaw_kp: f64 = 0.0, Range::float(0.0, 1e6), dynamic;
        /// full_body: yaw damping K_DY [N m s/rad] (eq. 40).
        yaw_kd: f64 = 0.0, Range::float(0.0, 1e6), dynamic;
        /// The squatting CoM reference (Hyon 2007 Figs. 5-6): the `full_body.squat.*` parameters.
        squat: group ControllerFullBodySquatParams;
        /// The torso swing reference: the `full_body.swing.*` parameters.
        swing: group ControllerFullBodySwingParams;
        /// The reaching task (Hyon 2007 eqs. 33-34): the `full_body.reach.*` parameters.
        reach: group ControllerFullBodyReachParams;
    }
}

impl ControllerParams {
    pub fn gains(&self) -> ItoGains {
        ItoGains {
            kd: self.kd,
            kp: self.kp,
            kf: self.kf,
            theta_d: self.theta_d,
            feedback: match self.feedback {
                FeedbackParam::ForceDifference => Feedback::ForceDifference,
                FeedbackParam::Cop => Feedback::Cop,
            },
            desired_cop: self.desired_cop,
            desired_force_difference: self.desired_force_difference,
            gravity_compensation: self.gravity_compensation,
            gravity_compensation_offset: self.gravity_compensation_offset,
            body_mass: self.model.body_mass,
            com_distance: self.model.com_distance,
            gravity: self.gravity,
            torque_limit: self.torque_limit,
        }
    }

    /// `N / l` with `N = M g`: the K_f of law (20), which integrates the CoP error, that
    /// equals a K_f of law (2), which integrates F_H - F_T (eq. 17: `K_w = l / N`).
    pub fn cop_kf_per_force_kf(&self) -> f64 {
        self.model.body_mass * self.gravity / self.model.foot_half_length
    }

    /// The analysis of eqs. 11-15, 23-30 for these gains on the configured slope. With the
    /// CoP feedback (eq. 20) `K_f` is mapped back through `K_w = l / (M g)` (eq. 17).
    pub fn stability_input(&self) -> StabilityInput {
        let d = balance_core::disturbance::slope_force(
            self.analysis_slope,
            self.model.body_mass,
            self.gravity,
        );
        let kf = if self.feedback == FeedbackParam::Cop {
            self.kf / self.cop_kf_per_force_kf()
        } else {
            self.kf
        };
        StabilityInput {
            body_mass: self.model.body_mass,
            com_distance: self.model.com_distance,
            body_inertia: self.model.body_inertia,
            foot_half_length: self.model.foot_half_length,
            gravity: self.gravity,
            kd: self.kd,
            kp: self.kp,
            kf,
            theta_d: self.theta_d,
            fx: d.fx,
            fy: d.fy,
            rho: if self.gravity_compensation { 1.0 } else { 0.0 },
        }
    }
}
