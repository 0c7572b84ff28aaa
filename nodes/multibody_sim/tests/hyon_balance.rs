//! Hyon 2007's full-body law (balance_core::hyon) closing the loop on the simulated
//! humanoid, in one process at 1 kHz: the simulator's state → CoM, contact points and
//! Jacobians (robot_model) → the controller node's law, `HyonFullBody::update`
//! (balancer, distribution, τ = J_Sᵀ f̄_S − D q̇) → simulator.

use balance_core::controller::{Controller, HyonConfig, HyonFullBody, HyonInput, TaskInput};
use balance_core::hyon::balancer::{BalanceGains, CopRegion};
use balance_core::hyon::hull::Hull;
use balance_core::hyon::motion::{Ease, PostureSwing, RaisedCosine};
use balance_core::hyon::{horizontal, Kinematics};
use multibody_sim::{Block, ContactParams, Ground, Push, SimConfig, Simulator};
use nalgebra::{DMatrix, Isometry3, Vector2, Vector3};
use robot_model::floating::BASE_DOF;
use robot_model::{Data, Model};
use std::path::Path;

const CORNERS: [&str; 8] = [
    "l_sole_heel_in",
    "l_sole_heel_out",
    "l_sole_toe_in",
    "l_sole_toe_out",
    "r_sole_heel_in",
    "r_sole_heel_out",
    "r_sole_toe_in",
    "r_sole_toe_out",
];

/// Sec. III-D's gains: (K_PC, K_DC) = (100, 50) horizontal, (5000, 500) vertical.
const GAINS: BalanceGains = BalanceGains::HYON_2007;

struct Robot {
    sim: Simulator,
    corners: Vec<usize>,
    data: Data,
    damping: Vec<f64>,
    target: Vector3<f64>,
    target_velocity: Vector3<f64>,
    /// The torso's orientation control of Figs. 5–6, on top of the law.
    swing: Option<PostureSwing>,
    /// Eq. 40's base heading gains (K_PY, K_DY); `None`: eqs. 25–26, no yaw moment.
    yaw: Option<(f64, f64)>,
    /// Note 6: leave out the corners of a foot that carries less than 5 N (the CoP
    /// estimator's contact flag); `false`: note 5, every preset point always.
    tactile: bool,
    /// The feet (left, right) whose corners are the law's contact points (single support:
    /// one of them).
    feet: [bool; 2],
    /// Eq. 41 on (with `yaw`).
    task_yaw: bool,
    /// The CoM law's gains (eq. 29).
    gains: BalanceGains,
    /// A reaching task (eqs. 33–35): the frame, its target relative to the CoM at a time,
    /// K_PF, K_DF, and whether the GAF is relieved of its force (eq. 35).
    task: Option<Task>,
    /// Joints whose torque is the damping alone: the law's share of the GAF at them
    /// (eq. 28's −J_Cᵀ f̄_P part) taken off, to see what it does (Fig. 9's arms).
    unheld: Vec<usize>,
}

/// A target and its rate at a time.
type Trajectory = Box<dyn Fn(f64) -> (Vector3<f64>, Vector3<f64>)>;

/// A reaching task for the harness.
struct Task {
    frame: usize,
    target: Trajectory,
    kp: f64,
    kd: f64,
    /// A feed-forward force command added to eq. 33's at a time [N].
    feed_forward: Box<dyn Fn(f64) -> Vector3<f64>>,
    compensate: bool,
    /// The task point's latest position and target (world) [m].
    last: (Vector3<f64>, Vector3<f64>),
}

/// The humanoid standing with bent knees, feet flat on the ground.
fn humanoid() -> Robot {
    humanoid_posed(&[])
}

/// [`humanoid`] with the joints of `pose` set to their values besides (the feet still
/// flat and on the ground when the pose keeps them level).
fn humanoid_posed(pose: &[(&str, f64)]) -> Robot {
    humanoid_on(Ground::flat(), pose)
}

/// [`humanoid_posed`] on `ground`, its corners placed on the surface (on average).
fn humanoid_on(ground: Ground, pose: &[(&str, f64)]) -> Robot {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let model = Model::from_file(&root.join("../../urdf/cb_humanoid.urdf")).unwrap();
    let mut q = vec![0.0; model.nq()];
    for &(name, value) in [
        ("l_hip_pitch", -0.25),
        ("r_hip_pitch", -0.25),
        ("l_knee", 0.5),
        ("r_knee", 0.5),
        ("l_ankle_pitch", -0.25),
        ("r_ankle_pitch", -0.25),
    ]
    .iter()
    .chain(pose)
    {
        q[model.joint_index(name).unwrap()] = value;
    }
    let corners: Vec<usize> = CORNERS
        .iter()
        .map(|c| model.frame_index(c).unwrap())
        .collect();
    let mut data = Data::new(&model);
    model
        .forward(&mut data, &Isometry3::identity(), &q)
        .unwrap();
    let low = corners
        .iter()
        .map(|&c| ground.height(&model.frame_placement(&data, c).translation.vector, 0.0))
        .sum::<f64>()
        / 8.0;
    let contact = ContactParams {
        k_normal: 1e5,
        c_normal: 1e3,
        k_tangent: 1e5,
        c_tangent: 1e3,
        mu: 1.0,
    };
    let sag = model.total_mass * 9.81 / (8.0 * contact.k_normal);
    let base = Isometry3::translation(0.0, 0.0, -low - sag);
    // Sec. III-D: d = 2 for the legs, 8 for the torso (and, here, 2 for the arms).
    let damping = model
        .joint_names
        .iter()
        .map(|n| if n.starts_with("waist") { 8.0 } else { 2.0 })
        .collect();
    let config = SimConfig {
        gravity: 9.81,
        substeps: 10,
        contact,
        joint_damping: 0.0,
        actuator: Default::default(),
        // No stops at the URDF limits (sim_robot has them by default): the one-process
        // checks keep the idealised plant their numbers were measured on; the stops change
        // only the lateral push (docs/realism.md).
        joint_stops: None,
    };
    let sim = Simulator::new(model, corners.clone(), ground, config, base, q).unwrap();
    let mut r = Robot {
        sim,
        corners,
        data,
        damping,
        target: Vector3::zeros(),
        target_velocity: Vector3::zeros(),
        swing: None,
        yaw: None,
        tactile: false,
        feet: [true, true],
        task_yaw: true,
        gains: GAINS,
        task: None,
        unheld: vec![],
    };
    let (com, _) = r.kinematics(|_, _| ());
    r.target = com;
    r
}

/// One control cycle's record.
struct Cycle {
    com: Vector3<f64>,
    com_velocity: Vector3<f64>,
    cop_inside: bool,
    unilateral: bool,
    /// The largest desired normal force that pulls [N] (0 when none does).
    max_pull: f64,
    /// The desired CoP (world) [m] and the desired contact forces, in the order of the
    /// law's contact points (all 8 corners, [`CORNERS`], unless some are left out) [N].
    cop: Vector3<f64>,
    forces: Vec<Vector3<f64>>,
    /// The joint torques applied [N m], model order.
    tau: Vec<f64>,
}

impl Robot {
    /// CoM and its velocity at the simulator's state; `with` sees the kinematics and the
    /// CoM velocity.
    fn kinematics(
        &mut self,
        with: impl FnOnce(&Kinematics, Vector3<f64>),
    ) -> (Vector3<f64>, Vector3<f64>) {
        let m = &self.sim.model;
        m.forward(&mut self.data, &self.sim.base, &self.sim.q)
            .unwrap();
        let nv = m.nq() + BASE_DOF;
        let mut jac = DMatrix::zeros(3, nv);
        m.com_jacobian(&self.data, &mut jac).unwrap();
        let rows = |j: &DMatrix<f64>| j.transpose().iter().copied().collect::<Vec<f64>>();
        let com_jacobian = rows(&jac);
        let v = nalgebra::DVector::from_column_slice(&self.sim.v);
        let com_velocity: Vector3<f64> = (&jac * &v).fixed_rows::<3>(0).into_owned();
        let mut contacts = Vec::new();
        let mut contact_jacobians = Vec::new();
        for &c in &self.corners {
            contacts.push(m.frame_jacobian(&self.data, c, &mut jac).unwrap());
            contact_jacobians.extend(rows(&jac));
        }
        let k = Kinematics {
            columns: nv,
            joints: m.nq(),
            com: self.data.com,
            com_jacobian: &com_jacobian,
            contacts: &contacts,
            contact_jacobians: &contact_jacobians,
            joint_velocities: &self.sim.v[BASE_DOF..],
        };
        with(&k, com_velocity);
        (self.data.com, com_velocity)
    }

    /// One 1 ms cycle of the law (`gcomp_only`: f_u = 0) and the simulator. The law is
    /// the controller node's (`law: full_body`), `HyonFullBody::update`, fed the true
    /// state; it keeps no state between cycles, so it is set up from the harness's fields
    /// each cycle. No torque limit: the simulated joints have none.
    fn cycle(&mut self, gcomp_only: bool) -> Cycle {
        let mut law = HyonFullBody::new(HyonConfig {
            gains: self.gains,
            mass: self.sim.model.total_mass,
            gravity: 9.81,
            contact_weights: vec![],
            gravity_compensation_only: gcomp_only,
            yaw_gains: self.yaw,
            task_yaw: self.task_yaw,
            damping: self.damping.clone(),
            swing: self.swing.clone(),
            torque_limit: f64::INFINITY,
        });
        // Eq. 40: the base heading e_3 and its rate about the world vertical (the root's
        // angular velocity is in its own frame).
        let r = self.sim.base.rotation;
        let base_yaw = r.euler_angles().2;
        let base_yaw_rate = (r * Vector3::new(self.sim.v[3], self.sim.v[4], self.sim.v[5])).z;
        // The feet down (left: corners 0-3, right: 4-7), as the CoP estimator flags them.
        let foot_down =
            |f: &[multibody_sim::ContactForce]| f.iter().map(|c| c.normal).sum::<f64>() > 5.0;
        let down = [
            foot_down(&self.sim.forces[..4]),
            foot_down(&self.sim.forces[4..]),
        ];
        let (tactile, feet) = (self.tactile, self.feet);
        // The task point's position, velocity and Jacobian (at the state the law sees).
        let t = self.sim.t;
        let task = self.task.as_ref().map(|task| {
            let m = &self.sim.model;
            m.forward(&mut self.data, &self.sim.base, &self.sim.q)
                .unwrap();
            let mut jac = DMatrix::zeros(3, m.nq() + BASE_DOF);
            let p = m.frame_jacobian(&self.data, task.frame, &mut jac).unwrap();
            let v = &jac * nalgebra::DVector::from_column_slice(&self.sim.v);
            let (target, rate) = (task.target)(t);
            TaskInput {
                position: p,
                velocity: Vector3::new(v[0], v[1], v[2]),
                jacobian: jac.transpose().iter().copied().collect(),
                target,
                target_velocity: rate,
                kp: task.kp,
                kd: task.kd,
                known_force: (task.feed_forward)(t),
                compensate: task.compensate,
            }
        });
        let (target, target_velocity) = (self.target, self.target_velocity);
        let q = self.sim.q.clone();
        let mut input = None;
        let (com, com_velocity) = self.kinematics(|k, com_velocity| {
            let keep: Vec<usize> = (0..k.contacts.len())
                .filter(|&i| feet[i / 4])
                .filter(|&i| !tactile || down[i / 4] || !(down[0] || down[1]))
                .collect();
            let per = 3 * k.columns;
            input = Some(HyonInput {
                columns: k.columns,
                joint_positions: q,
                joint_velocities: k.joint_velocities.to_vec(),
                com: k.com,
                com_velocity,
                com_jacobian: k.com_jacobian.to_vec(),
                contacts: keep.iter().map(|&i| k.contacts[i]).collect(),
                contact_jacobians: keep
                    .iter()
                    .flat_map(|&i| k.contact_jacobians[i * per..(i + 1) * per].iter().copied())
                    .collect(),
                base_yaw,
                base_yaw_rate,
                target,
                target_velocity,
                task,
            });
        });
        let input = input.unwrap();
        let mut tau = Vec::new();
        law.update(t, 1e-3, &input, &mut tau).unwrap();
        let o = law.outcome();
        let hull = Hull::of(
            &o.points
                .iter()
                .map(|p| Vector2::new(p.x, p.y))
                .collect::<Vec<_>>(),
        );
        if let (Some(task), Some(ti)) = (self.task.as_mut(), &input.task) {
            task.last = (ti.position, com + ti.target);
        }
        let cycle = Cycle {
            com,
            com_velocity,
            cop_inside: hull.contains(&horizontal(&o.cop)),
            // A CoP on the unilateral region's edge leaves one force at zero, to rounding.
            unilateral: o.forces.iter().all(|f| f.z <= 1e-6),
            max_pull: o.forces.iter().map(|f| f.z).fold(0.0, f64::max),
            cop: com + o.cop,
            forces: o.forces.clone(),
            tau: vec![],
        };
        for &j in &self.unheld {
            tau[j] = -self.damping[j] * self.sim.v[BASE_DOF + j];
        }
        self.sim.step(&tau, 1e-3).unwrap();
        Cycle { tau, ..cycle }
    }

    /// Pushes frame `frame` at its origin with `force` (world) for `duration` from
    /// `start`; returns the frame's index.
    fn push_at(&mut self, frame: &str, force: Vector3<f64>, start: f64, duration: f64) -> usize {
        let f = self.sim.model.frame_index(frame).unwrap();
        self.sim.pushes.push(Push {
            frame: f,
            offset: Vector3::zeros(),
            force,
            start,
            duration,
        });
        f
    }

    fn corners_in_contact(&self) -> usize {
        self.sim.forces.iter().filter(|f| f.in_contact).count()
    }
}

/// The largest CoM excursion (horizontal) after `force` for 0.2 s at `frame` from 1 s,
/// the largest in the last 2 of 10 s, and the fewest corners down; every step's desired
/// CoP inside the hull and every desired contact force pushing.
fn push_and_recover(frame: &str, force: Vector3<f64>) -> (f64, f64, usize) {
    let mut r = humanoid();
    r.push_at(frame, force, 1.0, 0.2);
    let mut worst = 0.0f64;
    let mut min_contacts = 8;
    let mut late = 0.0f64;
    for k in 0..10_000 {
        let c = r.cycle(false);
        assert!(
            c.cop_inside && c.unilateral,
            "step {k}: CoP outside the hull or a pulling contact"
        );
        worst = worst.max((c.com - r.target).xy().norm());
        min_contacts = min_contacts.min(r.corners_in_contact());
        if k >= 8000 {
            late = late.max((c.com - r.target).xy().norm());
        }
    }
    (worst, late, min_contacts)
}

/// Figs. 10, 14–16: pushes at the torso (chest), the hip (pelvis) and the knee (the left
/// shank's top) for 0.2 s. Sec. III-D's horizontal gains on 94.5 kg give ω = 1.03 rad/s
/// and a damping ratio of 0.26, so the CoM swings back through its target and settles over
/// ~10 s (e^(−0.27 t)): in the last 2 s it stays within a third of its largest excursion.
#[test]
fn the_humanoid_recovers_from_pushes_at_the_torso_hip_and_knee() {
    for (frame, force, least) in [
        ("chest", Vector3::new(60.0, 0.0, 0.0), 0.05),
        ("pelvis", Vector3::new(60.0, 0.0, 0.0), 0.05),
        ("l_shank", Vector3::new(-40.0, 0.0, 0.0), 0.02),
    ] {
        let (worst, late, min_contacts) = push_and_recover(frame, force);
        println!("push at {frame}: largest CoM excursion {worst:.4} m, largest in the last 2 s {late:.4} m, fewest corners in contact {min_contacts}");
        assert!(
            worst > least,
            "{frame}: the push moved the CoM only {worst} m"
        );
        assert!(
            late < worst / 3.0,
            "{frame}: still swinging {late} m after 9 s (pushed {worst} m)"
        );
        assert_eq!(min_contacts, 8, "{frame}: a foot lifted");
    }
}

/// Property 2 of Sec. II-B: with gravity compensation alone (f_u = 0) no force pulls the
/// CoM anywhere, so once a push has set it moving it goes on at (nearly) constant
/// velocity — unlike the balancing law, which brings it back.
#[test]
fn gravity_compensation_alone_leaves_the_com_coasting() {
    let mut velocities = Vec::new();
    for gcomp_only in [true, false] {
        let mut r = humanoid();
        r.push_at("chest", Vector3::new(20.0, 0.0, 0.0), 0.2, 0.1);
        let mut v = Vec::new();
        for k in 0..1200 {
            let c = r.cycle(gcomp_only);
            assert!(c.cop_inside && c.unilateral, "step {k}");
            if k == 500 || k == 1100 {
                v.push(c.com_velocity.x);
            }
        }
        velocities.push(v);
    }
    println!(
        "CoM velocity at 0.5 s and 1.1 s: G-comp only {:?}, balancing {:?}",
        velocities[0], velocities[1]
    );
    let (g, b) = (&velocities[0], &velocities[1]);
    // The push gave 2 N s to 94.5 kg: about 0.02 m/s.
    assert!(g[0] > 0.01, "the push did not set the CoM moving: {g:?}");
    // Eq. 10 holds for quasi-static motion; the dynamic terms it neglects (γ, C of
    // eq. 7) and the damping's f_ζ take 11 % of the velocity in 0.6 s (measured 0.887 of
    // it kept, 0.885 with D = 0), against 59 % under the balancing law (0.41 kept).
    assert!(g[1] > 0.85 * g[0], "G-comp only: the CoM slowed {g:?}");
    assert!(
        b[1] < 0.5 * b[0],
        "the balancing law does not slow the CoM: {b:?}"
    );
}

/// Figs. 5–6 without the torso swing: a balanced squat, the CoM target going down 8 cm
/// and back up twice (0.5 Hz), the vertical gains of Sec. III-D (5000, 500). The robot
/// squats to the target's depth (within 15 %) and back, keeping its feet down and the
/// desired CoP in the hull. The CoM lags its target by up to 2 cm (printed): more than the
/// 8.5 mm the vertical PD alone would give for this target (no feed-forward), the rest
/// from the dynamics eq. 10 neglects.
#[test]
fn a_balanced_squat_follows_the_com_height() {
    let mut r = humanoid();
    let z0 = r.target.z;
    let (depth, w) = (0.08, std::f64::consts::PI);
    let mut worst = 0.0f64;
    let mut lowest = f64::MAX;
    let mut last = 0.0;
    for k in 0..4000 {
        let t = k as f64 * 1e-3;
        r.target.z = z0 - 0.5 * depth * (1.0 - (w * t).cos());
        r.target_velocity.z = -0.5 * depth * w * (w * t).sin();
        let c = r.cycle(false);
        assert!(c.cop_inside && c.unilateral, "step {k}");
        assert_eq!(r.corners_in_contact(), 8, "a foot lifted at {t} s");
        worst = worst.max((c.com.z - r.target.z).abs());
        lowest = lowest.min(c.com.z);
        last = c.com.z - r.target.z;
    }
    let reached = z0 - lowest;
    println!("squat: {reached:.4} m deep (target {depth}), CoM height lag at most {worst:.4} m, {last:.4} m at the end");
    assert!(
        (reached - depth).abs() < 0.15 * depth,
        "the robot squatted {reached} m"
    );
    assert!(
        last.abs() < 0.01,
        "the CoM ends {last} m off its start height"
    );
}

/// Figs. 5–6: the balanced squat (8 cm at 0.5 Hz for 4 s) with the torso swinging forward
/// by 0.3 rad and back over 1–3 s (balance_core::hyon::motion: a raised cosine on the
/// waist pitch, joint PD 800/80 on top of the law, no compensation (42), as in Fig. 5).
/// The feet stay flat, the desired CoP in the hull and the forces unilateral; the robot
/// squats to the target depth (within 15 %), the torso follows its trajectory, and the
/// horizontal CoM stays near its target ("small tracking errors in CoM are apparent").
#[test]
fn a_balanced_squat_with_the_torso_swinging() {
    let mut r = humanoid();
    let waist = r.sim.model.joint_index("waist_pitch").unwrap();
    let shape = RaisedCosine {
        frequency: 0.5,
        start: 1.0,
        cycles: 1.0,
    };
    r.swing = Some(PostureSwing {
        shape,
        joints: vec![waist],
        q0: vec![r.sim.q[waist]],
        amplitudes: vec![0.3],
        kp: 800.0,
        kd: 80.0,
    });
    let z0 = r.target.z;
    let squat = RaisedCosine {
        frequency: 0.5,
        start: 0.0,
        cycles: 2.0,
    };
    let start = r.target;
    let (mut lowest, mut worst_xy, mut worst_torso, mut peak_torso) =
        (f64::MAX, 0.0f64, 0.0f64, 0.0f64);
    for k in 0..4500 {
        let t = k as f64 * 1e-3;
        let (s, ds) = squat.at(t);
        r.target.z = z0 - 0.08 * s;
        r.target_velocity.z = -0.08 * ds;
        let c = r.cycle(false);
        assert!(c.cop_inside && c.unilateral, "step {k}");
        assert_eq!(r.corners_in_contact(), 8, "a foot lifted at {t} s");
        lowest = lowest.min(c.com.z);
        worst_xy = worst_xy.max((c.com.x - start.x).hypot(c.com.y - start.y));
        let want = r.swing.as_ref().unwrap().q0[0] + 0.3 * shape.at(t).0;
        worst_torso = worst_torso.max((r.sim.q[waist] - want).abs());
        peak_torso = peak_torso.max(r.sim.q[waist] - r.swing.as_ref().unwrap().q0[0]);
    }
    let reached = z0 - lowest;
    println!("squat with torso swing: {reached:.4} m deep (target 0.08), torso up to {peak_torso:.3} rad (target 0.3), tracking error at most {worst_torso:.4} rad, horizontal CoM within {worst_xy:.4} m of its target");
    assert!((reached - 0.08).abs() < 0.15 * 0.08, "squatted {reached} m");
    assert!(
        (peak_torso - 0.3).abs() < 0.05,
        "the torso swung {peak_torso} rad"
    );
    assert!(worst_torso < 0.05, "torso tracking error {worst_torso} rad");
    assert!(worst_xy < 0.03, "the CoM strayed {worst_xy} m");
}

/// The base heading (yaw) of the pelvis after a couple at the shoulders: ±15 N along x at
/// y = ±0.22 m for 0.3 s (6.6 N m about the vertical): its largest, and 6 s after it.
fn twist(yaw: Option<(f64, f64)>) -> (f64, f64) {
    let mut r = humanoid();
    r.yaw = yaw;
    let chest = r.sim.model.frame_index("chest").unwrap();
    for (y, fx) in [(0.22, -15.0), (-0.22, 15.0)] {
        r.sim.pushes.push(Push {
            frame: chest,
            offset: Vector3::new(0.0, y, 0.35),
            force: Vector3::new(fx, 0.0, 0.0),
            start: 0.5,
            duration: 0.3,
        });
    }
    let mut peak = 0.0f64;
    for k in 0..7000 {
        let c = r.cycle(false);
        assert!(
            c.cop_inside && c.unilateral,
            "step {k} ({yaw:?}): inside {} unilateral {}, yaw {}",
            c.cop_inside,
            c.unilateral,
            r.sim.base.rotation.euler_angles().2
        );
        peak = peak.max(r.sim.base.rotation.euler_angles().2.abs());
    }
    assert_eq!(r.corners_in_contact(), 8);
    (peak, r.sim.base.rotation.euler_angles().2)
}

/// Eqs. 36–40: the yaw moment control. A couple at the shoulders turns the pelvis about
/// the vertical (the feet stick). With eqs. 25–26 alone no contact force answers a yaw
/// error, so the pelvis stays turned (only joint damping acts); with the base heading
/// control of eq. 40 (K_PY 200 N m/rad, K_DY 50 N m s/rad) the desired yaw moment, spread
/// over the contact points by eq. 39, brings the heading back. The printed eq. 40 has the
/// sign of the opposite convention, as eq. 29 (balancer.rs): with T_z the moment the
/// contact forces the robot applies to the ground make (eq. 36), the moment on the robot
/// is −T_z, so the stable law is T̄_z1 = +K_PY e_3 + K_DY ė_3; the printed sign diverges
/// (the heading runs away to 1.3 rad in 0.3 s from rest).
#[test]
fn the_yaw_moment_control_brings_the_heading_back_after_a_twist() {
    let (free_peak, free_end) = twist(None);
    let (peak, end) = twist(Some((200.0, 50.0)));
    println!("twist: without yaw control peak {free_peak:.4} rad, {free_end:.4} rad 6 s later; with eq. 40 peak {peak:.4}, {end:.4} rad");
    assert!(
        free_peak > 0.01,
        "the couple did not turn the robot: {free_peak} rad"
    );
    assert!(
        free_end.abs() > 0.5 * free_peak,
        "without yaw control the heading came back: {free_end} of {free_peak}"
    );
    assert!(
        end.abs() < 0.1 * peak,
        "with eq. 40 the heading stays at {end} rad (peak {peak})"
    );
}

/// Figs. 12–13: a large lateral push lifts one foot and the robot re-balances. With
/// Sec. III-D's simulation gains (K_PC 100 N/m) the desired CoP hardly moves (a ZMP at the
/// foot edge, 0.135 m, would need 1.7 m of CoM error), yet the paper's experiments show it
/// reaching ±0.135 m (Fig. 10) and "moved onto one edge of the foot" (Fig. 12): its robot
/// ran stiffer gains, which it does not give. Here (K_PC, K_DC) = (4000, 500) horizontally
/// (ω = 6.5 rad/s, damping ratio 0.4), every preset corner kept in the distribution (note
/// 5), no position control of the swinging leg, and the desired CoP kept in the hull, as
/// the paper does. 150 N at the pelvis for 0.2 s sideways: the desired CoP goes to the
/// support foot's edge, the distribution asks the far foot to pull (the paper: its
/// "desired normal contact forces ... become nearly zero"), that foot leaves the ground
/// (all four corners) and comes down again, and the CoM comes back over the feet. 100 N
/// keeps the feet down; 200 N topples it. With the CoP kept where no corner is asked to
/// pull (`CopRegion::Unilateral`) the CoP reaches only half as far and 150 N topples the
/// robot (printed).
#[test]
fn a_large_lateral_push_lifts_one_foot_and_the_robot_rebalances() {
    let run = |force: f64, region: CopRegion| {
        let mut r = humanoid();
        r.gains = BalanceGains {
            kp_horizontal: 4000.0,
            kd_horizontal: 500.0,
            cop_region: region,
            ..GAINS
        };
        r.push_at("pelvis", Vector3::new(0.0, force, 0.0), 1.0, 0.2);
        let (mut up, mut lifts, mut was_up, mut pull) = (0.0, 0, false, 0.0f64);
        for k in 0..8000 {
            let c = r.cycle(false);
            if c.com.z < 0.5 {
                return (up, lifts, pull, f64::INFINITY, Some(k as f64 * 1e-3));
            }
            assert!(
                c.cop_inside,
                "{force} N, step {k}: the desired CoP left the hull"
            );
            if region == CopRegion::Unilateral {
                assert!(c.unilateral, "{force} N, step {k}: a desired force pulls");
            }
            pull = pull.max(c.max_pull);
            let down = |f: &[multibody_sim::ContactForce]| f.iter().any(|c| c.in_contact);
            let one_up = !down(&r.sim.forces[..4]) || !down(&r.sim.forces[4..]);
            if one_up {
                up += 1e-3;
                lifts += usize::from(!was_up);
            }
            was_up = one_up;
        }
        let end = (r.kinematics(|_, _| ()).0 - r.target).xy().norm();
        (up, lifts, pull, end, None)
    };
    for (f, region) in [
        (100.0, CopRegion::Hull),
        (150.0, CopRegion::Hull),
        (200.0, CopRegion::Hull),
        (150.0, CopRegion::Unilateral),
    ] {
        let (up, lifts, pull, end, fell) = run(f, region);
        println!("lateral push {f} N for 0.2 s, CoP in the {region:?} region: a foot up {up:.3} s in {lifts} lifts, largest desired pull {pull:.1} N, CoM {end:.4} m from its target at 8 s, fell at {fell:?} s");
        match (f as u32, region) {
            (100, _) => assert!(
                up == 0.0 && fell.is_none(),
                "100 N lifted a foot or toppled"
            ),
            (150, CopRegion::Hull) => {
                assert!(fell.is_none(), "150 N toppled the robot at {fell:?} s");
                assert!(up > 0.1 && lifts >= 1, "150 N did not lift a foot ({up} s)");
                assert!(pull > 0.0, "no corner was asked to pull");
                assert!(end < 0.02, "the CoM ends {end} m from its target");
            }
            _ => {}
        }
    }
}

/// A task for the left hand: its target relative to the CoM over time.
fn hand_task(
    r: &mut Robot,
    target: impl Fn(Vector3<f64>, f64) -> (Vector3<f64>, Vector3<f64>) + 'static,
    feed_forward: impl Fn(f64) -> Vector3<f64> + 'static,
    compensate: bool,
) -> Vector3<f64> {
    let hand = r.sim.model.frame_index("l_hand").unwrap();
    r.sim
        .model
        .forward(&mut r.data, &r.sim.base, &r.sim.q)
        .unwrap();
    let start = r
        .sim
        .model
        .frame_placement(&r.data, hand)
        .translation
        .vector
        - r.target;
    r.task = Some(Task {
        frame: hand,
        target: Box::new(move |t| target(start, t)),
        kp: 2000.0,
        kd: 100.0,
        feed_forward: Box::new(feed_forward),
        compensate,
        last: (Vector3::zeros(), Vector3::zeros()),
    });
    start
}

/// Sec. III-B (eqs. 33–34): a reaching task by the left hand while balancing. The hand's
/// target, relative to the CoM, moves 0.15 m forward and 0.1 m up and back at 0.2 Hz
/// twice (a raised cosine); K_PF 2000 N/m, K_DF 100 N s/m. In free space the task force
/// is internal, so the GAF is not relieved of it (eq. 35 is for forces the hand exerts on
/// something; footnote 4: with CoM feedback and slow motion it is not needed): the hand
/// follows, the feet stay down with the desired CoP in the hull and the CoM stays put.
#[test]
fn a_reaching_task_by_the_hand_while_balancing() {
    let mut r = humanoid();
    let shape = RaisedCosine {
        frequency: 0.2,
        start: 0.5,
        cycles: 2.0,
    };
    let reach = Vector3::new(0.15, 0.0, 0.1);
    let start = hand_task(
        &mut r,
        move |start, t| {
            let (s, ds) = shape.at(t);
            (start + reach * s, reach * ds)
        },
        |_| Vector3::zeros(),
        false,
    );
    let (mut track, mut reached, mut wander) = (0.0f64, 0.0f64, 0.0f64);
    let com0 = r.target;
    for k in 0..11_000 {
        let c = r.cycle(false);
        assert!(c.cop_inside && c.unilateral, "step {k}");
        assert_eq!(r.corners_in_contact(), 8, "a foot lifted at step {k}");
        let (p, want) = r.task.as_ref().unwrap().last;
        track = track.max((p - want).norm());
        reached = reached.max((p - c.com - start).x);
        wander = wander.max((c.com - com0).xy().norm());
    }
    println!("reaching: the hand {reached:.3} m forward (target 0.15), tracking error at most {track:.3} m, CoM within {wander:.4} m");
    assert!(
        (reached - 0.15).abs() < 0.02,
        "the hand reached {reached} m"
    );
    assert!(track < 0.05, "hand tracking error {track} m");
    assert!(wander < 0.01, "the CoM strayed {wander} m");
}

/// Eq. 35 with a known interaction force: the hand is pushed back with 30 N for 3 s (the
/// simulator's push at `l_hand`), and the task holds it where it is relative to the CoM
/// with a feed-forward force equal and opposite ("if the controller knew the external
/// forces a priori, it would be able to compensate them ... by simply subtracting the
/// forces ... from the desired GAF in the same way as (35)", Sec. IV-C), while the push
/// acts. Relieving the GAF of that force before the CoP is placed keeps the robot up with
/// its CoM within a few centimetres; without it the CoM law has to carry the push
/// (K_PC 100 N/m: 30 N is 0.3 m of CoM error) and the robot topples. The heading control
/// of eq. 40 is on (the hand is off the centre line, so the push also twists the robot).
#[test]
fn eq_35_compensation_keeps_the_com_under_a_known_hand_force() {
    let run = |comp: bool| {
        let mut r = humanoid();
        r.yaw = Some((200.0, 50.0));
        hand_task(
            &mut r,
            |start, _| (start, Vector3::zeros()),
            // The force the hand must exert while the push acts.
            |t| Vector3::new(if (0.5..3.5).contains(&t) { 30.0 } else { 0.0 }, 0.0, 0.0),
            comp,
        );
        r.push_at("l_hand", Vector3::new(-30.0, 0.0, 0.0), 0.5, 3.0);
        let com0 = r.target;
        let mut wander = 0.0f64;
        for k in 0..3500 {
            let c = r.cycle(false);
            if c.com.z < 0.5 {
                return f64::INFINITY;
            }
            assert!(c.cop_inside, "step {k}");
            wander = wander.max((c.com - com0).xy().norm());
        }
        wander
    };
    let (with, without) = (run(true), run(false));
    println!(
        "30 N at the hand for 3 s: the CoM strays {with:.4} m with eq. 35, {without:.4} m without"
    );
    // "An approximated compensation" (the paper, after eq. 35): the CoM still moves a
    // few centimetres, but the robot stands; without it the push topples the robot.
    assert!(with < 0.06, "with eq. 35 the CoM strayed {with} m");
    assert!(
        without.is_infinite(),
        "without eq. 35 the robot stood ({without} m)"
    );
}

/// A raised half cosine from 0 at `t0` to 1 at `t0 + duration`, and its rate (the
/// controller node's `Ease`).
fn ease(t: f64, t0: f64, duration: f64) -> (f64, f64) {
    Ease {
        start: t0,
        duration,
    }
    .at(t)
}

/// What a single-support leg reach measured, over the swing.
#[derive(Debug)]
struct LegReach {
    fell: Option<f64>,
    /// The swinging foot's largest distance from its target [m].
    foot_error: f64,
    /// The CoM's largest horizontal distance from the support sole's centre [m].
    com_error: f64,
    /// The base heading's largest excursion [rad].
    heading: f64,
    /// The support foot's corners' largest horizontal slip [m].
    slip: f64,
    /// Steps of the swing with a corner of the swinging foot on the ground.
    swing_foot_down: usize,
    /// The foot's reach forward and out [m].
    reach: Vector2<f64>,
}

/// Figs. 7–8 (Sec. III-D): "a reaching task by a leg" in single support, the CoM
/// regulated to the centre of the supporting foot, the other parameters those of the
/// squat (K_PC, K_DC) = (100, 50) horizontally. The robot starts in double support: the CoM
/// target moves over the right sole in 2 s; at 2.5 s the law's contact points become the
/// right sole's four corners and the left foot (`l_foot`, the ankle's centre) a task point
/// (eq. 33 with K_PF 2000 N/m, K_DF 100 N s/m, its target in Σ_W as in the paper), lifted
/// 5 cm in 0.5 s; from 3.5 s its target moves by 0.2 Hz sinusoids (the paper gives no
/// amplitudes: here 0.1 m forward and back, 0.05 m out, 0.03 m up, two periods), with the
/// heading control of eq. 40 on and the swing's yaw moment taken out by eq. 41 or not.
fn leg_reach(yaw: (f64, f64), eq41: bool, frequency: f64, amplitude: f64) -> LegReach {
    use std::cell::Cell;
    use std::rc::Rc;
    let lean = 0.155;
    let mut r = humanoid_posed(&[
        ("l_hip_roll", lean),
        ("r_hip_roll", lean),
        ("l_ankle_roll", -lean),
        ("r_ankle_roll", -lean),
    ]);
    r.yaw = Some(yaw);
    r.task_yaw = eq41;
    // Single support from the start: the law's contact points are the right sole's
    // corners; the left foot rests, unloaded, until the task lifts it.
    r.feet = [false, true];
    let m = &r.sim.model;
    m.forward(&mut r.data, &r.sim.base, &r.sim.q).unwrap();
    let corner = |r: &Robot, i: usize| {
        r.sim
            .model
            .frame_placement(&r.data, r.corners[i])
            .translation
            .vector
    };
    let support0: Vec<Vector3<f64>> = (4..8).map(|i| corner(&r, i)).collect();
    let sole = support0.iter().sum::<Vector3<f64>>() / 4.0;
    let com0 = r.target;
    let foot = r.sim.model.frame_index("l_foot").unwrap();
    let (t_shift, t_lift, t_swing) = (1.0, 7.0, 8.0);
    let t_end = t_swing + 2.0 / frequency;
    let w = std::f64::consts::TAU * frequency;
    let (ax, ay, az, lift) = (amplitude, 0.05, 0.03, 0.08);
    // The task's target is relative to the CoM (eq. 33's r̄_F); the paper's is in Σ_W, so
    // each cycle's CoM state is handed to the target.
    let com_now = Rc::new(Cell::new((com0, Vector3::zeros())));
    let mut foot0 = None;
    let (mut out, mut heading0) = (
        LegReach {
            fell: None,
            foot_error: 0.0,
            com_error: 0.0,
            heading: 0.0,
            slip: 0.0,
            swing_foot_down: 0,
            reach: Vector2::zeros(),
        },
        0.0,
    );
    let steps = (t_end * 1e3) as usize;
    for k in 0..=steps {
        let t = k as f64 * 1e-3;
        let (s, ds) = ease(t, 0.0, t_shift);
        let shift = Vector3::new(sole.x - com0.x, sole.y - com0.y, 0.0);
        r.target = com0 + shift * s;
        r.target_velocity = shift * ds;
        if t >= t_lift && foot0.is_none() {
            let m = &r.sim.model;
            m.forward(&mut r.data, &r.sim.base, &r.sim.q).unwrap();
            let p0 = m.frame_placement(&r.data, foot).translation.vector;
            foot0 = Some(p0);
            heading0 = r.sim.base.rotation.euler_angles().2;
            let com = com_now.clone();
            r.task = Some(Task {
                frame: foot,
                target: Box::new(move |t| {
                    let (l, dl) = ease(t, t_lift, t_swing - t_lift);
                    let sw = (t - t_swing).clamp(0.0, t_end - t_swing);
                    let on = if t > t_swing && t < t_end { 1.0 } else { 0.0 };
                    let (c, sn) = ((w * sw).cos(), (w * sw).sin());
                    let world =
                        p0 + Vector3::new(ax * sn, ay * 0.5 * (1.0 - c), lift * l + az * sn);
                    let rate = Vector3::new(
                        on * ax * w * c,
                        on * ay * 0.5 * w * sn,
                        lift * dl + on * az * w * c,
                    );
                    let (rc, vc) = com.get();
                    (world - rc, rate - vc)
                }),
                kp: 2000.0,
                kd: 100.0,
                feed_forward: Box::new(|_| Vector3::zeros()),
                compensate: false,
                last: (Vector3::zeros(), Vector3::zeros()),
            });
        }
        com_now.set(r.kinematics(|_, _| ()));
        let c = r.cycle(false);
        if c.com.z < 0.5 {
            out.fell = Some(t);
            return out;
        }
        if t >= t_swing {
            let (p, want) = r.task.as_ref().map(|t| t.last).unwrap_or_default();
            out.foot_error = out.foot_error.max((p - want).norm());
            out.com_error = out.com_error.max((c.com - sole).xy().norm());
            let e3 = r.sim.base.rotation.euler_angles().2 - heading0;
            out.heading = out.heading.max(e3.abs());
            for (i, p0) in support0.iter().enumerate() {
                out.slip = out.slip.max((corner(&r, 4 + i) - p0).xy().norm());
            }
            if r.sim.forces[..4].iter().any(|f| f.in_contact) {
                out.swing_foot_down += 1;
            }
            if let Some(p0) = foot0 {
                out.reach.x = out.reach.x.max(p.x - p0.x);
                out.reach.y = out.reach.y.max(p.y - p0.y);
            }
        }
    }
    out
}

#[test]
fn a_leg_reaches_in_single_support_with_the_com_over_the_sole() {
    // The paper's law: heading control (eq. 40) and the swing's yaw moment taken out (eq. 41).
    let paper = leg_reach((200.0, 50.0), true, 0.2, 0.1);
    println!("leg reach at 0.2 Hz, eqs. 40-41: {paper:?}");
    assert_eq!(paper.fell, None);
    assert_eq!(paper.swing_foot_down, 0, "the swinging foot touched down");
    assert!(
        (paper.reach.x - 0.1).abs() < 0.005 && (paper.reach.y - 0.05).abs() < 0.005,
        "the foot reached {:?}",
        paper.reach
    );
    assert!(
        paper.foot_error < 0.01,
        "foot tracking error {} m",
        paper.foot_error
    );
    // "Small tracking errors in CoM ... persist as long as the robot is in motion": within
    // a sixth of the sole's width (0.12 m) of its centre.
    assert!(
        paper.com_error < 0.02,
        "the CoM {} m from the sole's centre",
        paper.com_error
    );
    assert!(paper.slip < 1e-3, "the support foot slid {} m", paper.slip);
    assert!(
        paper.heading < 0.03,
        "the heading moved {} rad",
        paper.heading
    );
    // What eq. 41 does: without heading feedback the swinging leg turns the robot on its
    // support foot; taking its yaw moment out of the contacts turns it less.
    for (f, a) in [(0.2, 0.1), (0.5, 0.15)] {
        let with = leg_reach((0.0, 0.0), true, f, a);
        let without = leg_reach((0.0, 0.0), false, f, a);
        println!(
            "leg reach at {f} Hz, no heading feedback: heading drift {:.3} rad with eq. 41, {:.3} rad without",
            with.heading, without.heading
        );
        assert!(with.fell.is_none() && without.fell.is_none());
        assert!(
            with.heading < 0.85 * without.heading,
            "eq. 41 did not lower the drift: {} vs {} rad",
            with.heading,
            without.heading
        );
    }
    // With the heading fed back too, the excursions are small either way (printed).
    let fast = [true, false].map(|eq41| leg_reach((200.0, 50.0), eq41, 0.5, 0.15).heading);
    println!(
        "leg reach at 0.5 Hz with eq. 40: heading excursion {:.4} rad with eq. 41, {:.4} rad without",
        fast[0], fast[1]
    );
}

/// The energy flows of a pushed run, for eq. 18.
#[derive(Debug)]
struct Audit {
    /// The work the push did on the robot, ∫ f_E · ṙ_point dt [J].
    supplied: f64,
    /// The storage's largest rise above its start, less the work supplied by then [J]
    /// (eq. 18 says at most 0).
    worst_excess: f64,
    /// The storage at the end less at the start [J].
    stored: f64,
    /// What the joint damping took out, ∫ q̇ᵀ D q̇ dt [J].
    damped: f64,
}

/// Pushes the chest with `force` for 0.1 s from 0.2 s, runs `steps` cycles and audits
/// eq. 18: the storage H — the kinetic energy (the paper's ½ṙ_CᵀMṙ_C + ½q̇ᵀIq̇), plus
/// with the balancer the energy of its CoM spring, ½ (r_C − r̄_C)ᵀ K_PC (r_C − r̄_C) —
/// against the work the push supplies.
fn energy_audit(gcomp_only: bool, force: f64, steps: usize, damping: f64) -> Audit {
    let mut r = humanoid();
    for d in &mut r.damping {
        *d *= damping;
    }
    r.push_at("chest", Vector3::new(force, 0.0, 0.0), 0.2, 0.1);
    let push = r.sim.pushes[0];
    let g = r.sim.config.gravity;
    let mass = r.sim.model.total_mass;
    let storage = |r: &mut Robot| {
        let e = r.sim.energy().unwrap();
        let com = r.sim.com_state().unwrap().0;
        let kinetic = e - mass * g * com.z;
        let d = com - r.target;
        let spring = if gcomp_only {
            0.0
        } else {
            0.5 * (r.gains.kp_horizontal * d.xy().norm_squared() + r.gains.kp_vertical * d.z * d.z)
        };
        kinetic + spring
    };
    // The audit starts once the robot has settled on its contacts' springs (0.15 s; at
    // the start it sags into them, which the storage does not count).
    for _ in 0..150 {
        r.cycle(gcomp_only);
    }
    let s0 = storage(&mut r);
    let mut a = Audit {
        supplied: 0.0,
        worst_excess: f64::MIN,
        stored: 0.0,
        damped: 0.0,
    };
    let nv = r.sim.model.nq() + BASE_DOF;
    let mut jac = DMatrix::zeros(3, nv);
    // The power of the push and of the damping at the current state.
    let power = |r: &mut Robot, jac: &mut DMatrix<f64>| {
        let t = r.sim.t;
        let m = &r.sim.model;
        m.forward(&mut r.data, &r.sim.base, &r.sim.q).unwrap();
        m.frame_jacobian(&r.data, push.frame, jac).unwrap();
        let v = &*jac * nalgebra::DVector::from_column_slice(&r.sim.v);
        let on = (push.start..push.start + push.duration).contains(&t);
        let p = if on {
            push.force.dot(&Vector3::new(v[0], v[1], v[2]))
        } else {
            0.0
        };
        let d: f64 = r.sim.v[BASE_DOF..]
            .iter()
            .zip(&r.damping)
            .map(|(q, d)| d * q * q)
            .sum();
        (p, d)
    };
    let mut before = power(&mut r, &mut jac);
    for _ in 150..steps {
        // Over the step, by the trapezoid rule on the state before and after it.
        r.cycle(gcomp_only);
        let after = power(&mut r, &mut jac);
        a.supplied += 0.5e-3 * (before.0 + after.0);
        a.damped += 0.5e-3 * (before.1 + after.1);
        let s = storage(&mut r) - s0;
        a.worst_excess = a.worst_excess.max(s - a.supplied);
        a.stored = s;
        before = after;
    }
    a
}

/// Eq. 18 (passivity): from the settled stance, the storage never rises above the work
/// the push has supplied — with gravity compensation alone (f_u = 0, storage the kinetic
/// energy) and with the balancer (plus its CoM spring's energy) — and the difference is
/// what the joint damping D (eq. 15), the balancer's K_DC and the contacts dissipated.
/// Measured: with 20 N at the chest for 0.1 s the push supplies 0.051 J; G-comp only
/// keeps 0.0186 J (the CoM coasting, property 2) and D takes 0.0324 J; the balancer keeps
/// 0.0030 J. The audit can fail: with the damping reversed (D < 0, eq. 15 violated) the
/// storage gains energy nothing supplied.
#[test]
fn eq_18_the_storage_never_gains_more_than_the_push_supplied() {
    for (gcomp_only, force, steps) in [(true, 20.0, 1500), (false, 20.0, 4000), (false, 60.0, 4000)]
    {
        let a = energy_audit(gcomp_only, force, steps, 1.0);
        let law = if gcomp_only {
            "G-comp only"
        } else {
            "balancing"
        };
        println!("eq. 18, {law}, {force} N at the chest: {a:?}");
        assert!(
            a.supplied > 0.04,
            "{law}: the push supplied only {} J",
            a.supplied
        );
        // Within a thousandth of the supply (the trapezoid rule on the power).
        assert!(
            a.worst_excess <= 1e-3 * a.supplied,
            "{law}: the storage rose {} J above the work supplied ({} J)",
            a.worst_excess,
            a.supplied
        );
        assert!(a.stored >= 0.0 && a.damped > 0.0, "{a:?}");
    }
    let anti = energy_audit(true, 20.0, 400, -0.25);
    println!("eq. 18 with D reversed: {anti:?}");
    assert!(
        anti.worst_excess > 0.1 * anti.supplied,
        "reversed damping passed the audit: {anti:?}"
    );
}

/// Property 3 of Sec. II-B: without f_u the CoM and every joint can be driven by an
/// external force. The left hand is pulled forward with 15 N for 0.5 s: with gravity
/// compensation alone the shoulder turns and stays turned and the CoM moves forward and
/// does not come back; under the balancing law the shoulder still yields (the arm is only
/// damped) but the CoM law brings the CoM back.
#[test]
fn property_3_the_hand_pulled_drives_the_joints_and_the_com() {
    let run = |gcomp_only: bool| {
        let mut r = humanoid();
        let shoulder = r.sim.model.joint_index("l_shoulder_pitch").unwrap();
        r.push_at("l_hand", Vector3::new(15.0, 0.0, 0.0), 0.2, 0.5);
        let (q0, x0) = (r.sim.q[shoulder], r.target.x);
        let mut at = Vec::new();
        for k in 0..3000 {
            let c = r.cycle(gcomp_only);
            if k == 700 || k == 2999 {
                at.push((r.sim.q[shoulder] - q0, c.com.x - x0));
            }
        }
        at
    };
    let (g, b) = (run(true), run(false));
    println!("hand pulled: (shoulder turn [rad], CoM ahead [m]) at the push's end and 2.3 s later: G-comp only {g:?}, balancing {b:?}");
    // The shoulder yields and stays where it was pulled (no joint spring).
    for (law, at) in [("G-comp only", &g), ("balancing", &b)] {
        assert!(
            at[0].0.abs() > 0.05,
            "{law}: the shoulder turned only {} rad",
            at[0].0
        );
        assert!(
            at[1].0.abs() > 0.5 * at[0].0.abs(),
            "{law}: the shoulder went back: {at:?}"
        );
    }
    // The CoM: driven away and left there without f_u; brought back with it.
    assert!(g[0].1 > 0.002 && g[1].1 > g[0].1, "G-comp only: {g:?}");
    assert!(b[1].1.abs() < 0.5 * g[1].1, "balancing: {b:?} vs {g:?}");
}

/// The joints of `r`'s model whose names `keep` accepts, model order.
fn joints_named(r: &Robot, keep: impl Fn(&str) -> bool) -> Vec<usize> {
    (0..r.sim.model.nq())
        .filter(|&j| keep(&r.sim.model.joint_names[j]))
        .collect()
}

/// The arm joints: shoulders and elbows.
fn is_arm(name: &str) -> bool {
    name.contains("shoulder") || name.contains("elbow")
}

/// The humanoid with its arms held forward (shoulders pitched 0.5 rad forward, elbows
/// bent 1 rad), so that gravity loads them; the indices of its arm joints ([`is_arm`]).
fn humanoid_arms_forward() -> (Robot, Vec<usize>) {
    let r = humanoid_posed(&[
        ("l_shoulder_pitch", -0.5),
        ("r_shoulder_pitch", -0.5),
        ("l_elbow", -1.0),
        ("r_elbow", -1.0),
    ]);
    let arms = joints_named(&r, is_arm);
    assert_eq!(arms.len(), 8);
    (r, arms)
}

/// Runs the 8 cm, 0.5 Hz squat of Figs. 5–6 for 4 s on `r`; returns the first cycle's
/// torques and the largest excursion of any arm joint of `arms` from its start [rad].
fn squat_arms(r: &mut Robot, arms: &[usize]) -> (Vec<f64>, f64) {
    let z0 = r.target.z;
    let q0: Vec<f64> = arms.iter().map(|&j| r.sim.q[j]).collect();
    let squat = RaisedCosine {
        frequency: 0.5,
        start: 0.0,
        cycles: 2.0,
    };
    let (mut first, mut moved) = (vec![], 0.0f64);
    for k in 0..4000 {
        let (s, ds) = squat.at(k as f64 * 1e-3);
        r.target.z = z0 - 0.08 * s;
        r.target_velocity.z = -0.08 * ds;
        let c = r.cycle(false);
        assert!(c.cop_inside && c.unilateral, "step {k}");
        if k == 0 {
            first = c.tau;
        }
        for (&j, q) in arms.iter().zip(&q0) {
            moved = moved.max((r.sim.q[j] - q).abs());
        }
    }
    (first, moved)
}

/// Fig. 9: "the contact forces are distributed over the whole body, including the arms
/// (the arm joints are moving)". Eq. 28 maps the contact forces through the Jacobians
/// from the CoM, so a joint off the chain to the feet (an arm's) gets −J_Cᵀ f̄_P: with
/// the arms held forward and the CoM at rest (f_u = 0, f̄_P = −Mg) that is the torque
/// that holds the arm against gravity, which the check takes from robot_model's
/// generalized gravity (recursive Newton–Euler, checked against Pinocchio), a different
/// algorithm: equal to 1e-9 of the largest. During the squat the arms move (they feel
/// f_u's vertical part too: the shoulders sag 0.22 rad, the elbows 0.09) and stay up;
/// with that share taken off (damping only at the arms) the elbows fall the whole 1 rad
/// to hanging.
#[test]
fn fig_9_the_gaf_is_distributed_to_the_arms_and_holds_them_up_in_a_squat() {
    let (mut r, arms) = humanoid_arms_forward();
    // The generalized gravity at the start: the torque that holds each joint still.
    let m = &r.sim.model;
    let mut data = Data::new(m);
    m.forward(&mut data, &r.sim.base, &r.sim.q).unwrap();
    let mut g = vec![0.0; m.nv()];
    m.gravity(&mut data, 9.81, &mut g).unwrap();
    let (first, moved) = squat_arms(&mut r, &arms);
    let largest = arms
        .iter()
        .map(|&j| g[BASE_DOF + j].abs())
        .fold(0.0, f64::max);
    assert!(
        largest > 5.0,
        "the pose hardly loads the arms: {largest} N m"
    );
    for &j in &arms {
        let name = &r.sim.model.joint_names[j];
        let (law, gravity) = (first[j], g[BASE_DOF + j]);
        assert!(
            (law - gravity).abs() <= 1e-9 * largest,
            "{name}: the law's torque {law} N m, gravity's {gravity} N m"
        );
    }
    let (mut unheld, _) = humanoid_arms_forward();
    unheld.unheld = arms.clone();
    let (_, fell) = squat_arms(&mut unheld, &arms);
    println!(
        "Fig. 9: arm torques from the GAF at rest up to {largest:.2} N m (= gravity's); in the squat the arm joints move up to {moved:.4} rad; without the GAF's share at the arms they fall {fell:.3} rad"
    );
    assert!(moved > 1e-3, "the arm joints did not move: {moved} rad");
    // Unheld, the elbows fall the whole 1 rad to hanging; held, the arms sag by what
    // f_u's vertical part (the squat's acceleration) takes from their share, with no
    // joint spring to bring them back.
    assert!(fell > 0.9, "the unheld arms fell only {fell} rad");
    assert!(
        moved < 0.5 * fell,
        "held, the arms moved {moved} rad, unheld {fell} rad"
    );
}

/// Fig. 11: "the human shakes the arm ... the GAF including the antigravitational force
/// is distributed not only to the legs and the torso, but also to the arms. The robot is
/// responding to the external force by the full-body compensatory motion." The paper
/// gives no force; here the left hand (arms held forward) is shaken along x by a 10 N,
/// 1 Hz sine for 3 s from 0.5 s, which the law does not know, and the run goes on to 12 s.
/// The feet stay down, the desired CoP in the hull and every force pushing; the CoM
/// moves with the shake (2 cm) and swings back to its target at the CoM law's own slow
/// rate (K_PC = 100 N/m on 94 kg: a period of about 6 s), decaying; the legs and the
/// torso move with it (every pitch joint of them by 30–60 mrad, printed); the shaken arm
/// stays where the shake left it, held against gravity by its share of the GAF (no joint
/// spring brings it back, none lets it fall).
#[test]
fn fig_11_the_arm_shaken_the_whole_body_responds_and_balance_is_kept() {
    let (mut r, arms) = humanoid_arms_forward();
    // The sine in 50 ms pieces (the simulator's pushes are constant over each).
    for k in 0..60 {
        let mid = (k as f64 + 0.5) * 0.05;
        let f = 10.0 * (2.0 * std::f64::consts::PI * mid).sin();
        r.push_at(
            "l_hand",
            Vector3::new(f, 0.0, 0.0),
            0.5 + k as f64 * 0.05,
            0.05,
        );
    }
    // The torso's and the legs' pitch joints (the knees are pitch joints too).
    let joints = joints_named(&r, |n| {
        n.contains("pitch") && !is_arm(n) || n.contains("knee")
    });
    assert_eq!(joints.len(), 7);
    let body: Vec<String> = joints
        .iter()
        .map(|&j| r.sim.model.joint_names[j].clone())
        .collect();
    let q0: Vec<f64> = joints.iter().map(|&j| r.sim.q[j]).collect();
    let (x0, y0) = (r.target.x, r.target.y);
    let shoulder = arms[0];
    let mut moved = vec![0.0f64; joints.len()];
    let (mut com_peak, mut com_last, mut shoulder_at_6) = (0.0f64, 0.0f64, 0.0);
    for k in 0..12000 {
        let c = r.cycle(false);
        assert!(c.cop_inside && c.unilateral, "step {k}");
        assert_eq!(r.corners_in_contact(), 8, "a foot lifted at step {k}");
        for ((m, &j), q) in moved.iter_mut().zip(&joints).zip(&q0) {
            *m = m.max((r.sim.q[j] - q).abs());
        }
        let away = (c.com.x - x0).hypot(c.com.y - y0);
        com_peak = com_peak.max(away);
        if k >= 10000 {
            com_last = com_last.max(away);
        }
        if k == 6000 {
            shoulder_at_6 = r.sim.q[shoulder];
        }
    }
    let shoulder_drift = (r.sim.q[shoulder] - shoulder_at_6).abs();
    let report: Vec<String> = body
        .iter()
        .zip(&moved)
        .map(|(n, m)| format!("{n} {m:.4}"))
        .collect();
    println!(
        "Fig. 11: the hand shaken (10 N, 1 Hz, 3 s): CoM up to {com_peak:.4} m away, at most {com_last:.4} m in the last 2 s; the shaken shoulder moved {shoulder_drift:.4} rad over the last 6 s; body joints' largest excursions [rad]: {}",
        report.join(", ")
    );
    assert!(
        com_peak > 0.002,
        "the shake did not move the CoM: {com_peak} m"
    );
    assert!(com_peak < 0.05, "the CoM went {com_peak} m");
    assert!(
        com_last < 0.5 * com_peak,
        "the CoM did not come back: {com_last} m in the last 2 s, {com_peak} m at most"
    );
    assert!(
        shoulder_drift < 0.02,
        "the shaken arm was not held: it moved {shoulder_drift} rad after the shake"
    );
    for (n, m) in body.iter().zip(&moved) {
        assert!(*m > 0.01, "{n} took no part in the response: {m} rad");
    }
}

/// Fig. 10: "the disturbances are applied backwards twice". The paper's experiment gives
/// neither its gains nor the pushes; its desired CoP reaches the ±0.135 m limits, so the
/// gains are the stiffer ones of the lateral push ((K_PC, K_DC) = (4000, 500)
/// horizontally, as `config/hyon2007_lateral.yaml`), and the pushes 80 N backwards at the
/// chest for 0.2 s at 1 s and at 4 s. Measured: the CoM goes 1.7 cm back, the desired
/// CoP 9.5 cm (the heel edge is 10.3 cm behind) and peaks 0.11 s before it; the CoP leads
/// the CoM: the CoM follows it 0.083 s later (cross-correlation), and the CoP is further
/// out than the CoM in 800 of the 894 steps with the CoM out by more than 5 mm (not in
/// all: on the way back it crosses over to brake the CoM). The desired normal forces move
/// from the fore corners (toes) to the rear (heels: up to 97 % of the load) and back,
/// their sum the antigravitational −Mg within f_u's vertical part (33 N).
#[test]
fn fig_10_two_backward_pushes_the_desired_cop_leads_the_com() {
    let mut r = humanoid();
    r.gains = BalanceGains {
        kp_horizontal: 4000.0,
        kd_horizontal: 500.0,
        ..GAINS
    };
    for start in [1.0, 4.0] {
        r.push_at("chest", Vector3::new(-80.0, 0.0, 0.0), start, 0.2);
    }
    let weight = r.sim.model.total_mass * 9.81;
    let x0 = r.target.x;
    let (mut out, mut leads) = (0usize, 0usize);
    let (mut com_x, mut cop_x) = (Vec::new(), Vec::new());
    let heel = r.sim.model.frame_index("l_sole_heel_in").unwrap();
    r.sim
        .model
        .forward(&mut r.data, &r.sim.base, &r.sim.q)
        .unwrap();
    let heel_x = r.sim.model.frame_placement(&r.data, heel).translation.x - x0;
    // Per push: the CoM's and the CoP's largest excursion and when, the rear corners'
    // largest share of the load, and the largest departure of the total from −Mg.
    let mut peaks = [[(0.0f64, 0.0f64); 2]; 2];
    let (mut rear_share, mut total_dev) = ([0.0f64; 2], 0.0f64);
    for k in 0..7000 {
        let t = k as f64 * 1e-3;
        let c = r.cycle(false);
        assert!(c.com.z > 0.5, "fell at {t} s");
        assert!(c.cop_inside, "the desired CoP left the hull at {t} s");
        let (dc, dp) = (c.com.x - x0, c.cop.x - x0);
        com_x.push(dc);
        cop_x.push(dp);
        if dc.abs() > 0.005 {
            out += 1;
            leads += usize::from(dp * dc > 0.0 && dp.abs() > dc.abs());
        }
        let i = usize::from(t >= 4.0);
        for (j, d) in [dc, dp].into_iter().enumerate() {
            if -d > peaks[i][j].0 {
                peaks[i][j] = (-d, t);
            }
        }
        // Fore: the toe corners of each foot (2, 3 and 6, 7); rear: the heels.
        let fz = |ids: [usize; 4]| ids.iter().map(|&j| c.forces[j].z).sum::<f64>();
        let (fore, rear) = (fz([2, 3, 6, 7]), fz([0, 1, 4, 5]));
        rear_share[i] = rear_share[i].max(rear / (fore + rear));
        total_dev = total_dev.max((fore + rear + weight).abs());
    }
    // The lag at which the CoM best follows the CoP (cross-correlation, ±0.5 s).
    let lag = (-500i64..=500)
        .map(|l| {
            let sum: f64 = (0..com_x.len() as i64)
                .filter_map(|k| {
                    let j = usize::try_from(k + l).ok()?;
                    Some(cop_x[k as usize] * com_x.get(j)?)
                })
                .sum();
            (l, sum)
        })
        .fold((0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a })
        .0 as f64
        * 1e-3;
    println!(
        "Fig. 10: CoM / desired CoP behind the start at most {peaks:?} (m, s) for the two pushes (the heel edge {:.3} m behind); the CoM follows the CoP {lag:.3} s later; the CoP beyond the CoM in {leads} of {out} steps with the CoM out by > 5 mm; the heels' largest share {rear_share:?}; the total normal force within {total_dev:.1} N of -Mg",
        -heel_x
    );
    assert!(
        out > 300,
        "the pushes hardly moved the CoM ({out} steps out)"
    );
    assert!(lag > 0.05, "the CoM follows the CoP by {lag} s");
    assert!(
        leads * 10 > out * 8,
        "the desired CoP beyond the CoM in only {leads} of {out} steps"
    );
    for (i, [com, cop]) in peaks.iter().enumerate() {
        assert!(com.0 > 0.01, "push {i}: the CoM went back {} m", com.0);
        assert!(cop.0 > 2.0 * com.0, "push {i}: {cop:?} vs {com:?}");
        assert!(cop.1 < com.1, "push {i}: the CoP peaked after the CoM");
        assert!(
            rear_share[i] > 0.8,
            "push {i}: the heels carried at most {}",
            rear_share[i]
        );
    }
}

/// Figs. 14–16 and Sec. IV-C: "if we push the robot torso, the torso compliantly follows
/// first; then the lower body begins to compensate ... if we push the hip, the hip moves
/// first ... if we push the knee, the knee joint follows compliantly". The pushed segment's
/// joints are the first to yield: for each push (0.2 s from 1 s, the balancing law), the
/// order in which the joints first move 5 mrad from where they were. The model has no
/// waist roll, so a sideways push at the back cannot bend the torso sideways: the back
/// push is forward (waist pitch), the hip push sideways as in Fig. 15. Measured: chest
/// 60 N → waist pitch at 23 ms, the hips 33 ms, the knees 81 ms, the ankles 120 ms;
/// pelvis 60 N sideways → the hip rolls 46 ms, the ankle rolls 70 ms; knee 40 N → the
/// left knee 28 ms, its ankle 43 ms, the other knee 46 ms.
#[test]
fn figs_14_16_the_pushed_segment_yields_first() {
    for (frame, force, first) in [
        ("chest", Vector3::new(60.0, 0.0, 0.0), &["waist_pitch"][..]),
        (
            "pelvis",
            Vector3::new(0.0, 60.0, 0.0),
            &["l_hip_roll", "r_hip_roll"][..],
        ),
        ("l_shank", Vector3::new(-40.0, 0.0, 0.0), &["l_knee"][..]),
    ] {
        let mut r = humanoid();
        r.push_at(frame, force, 1.0, 0.2);
        let names = r.sim.model.joint_names.clone();
        let mut q0 = Vec::new();
        let mut moved: Vec<Option<f64>> = vec![None; names.len()];
        for k in 0..1500 {
            let t = k as f64 * 1e-3;
            r.cycle(false);
            if k == 1000 {
                q0 = r.sim.q.clone();
            }
            if k > 1000 {
                for (j, m) in moved.iter_mut().enumerate() {
                    if m.is_none() && (r.sim.q[j] - q0[j]).abs() > 5e-3 {
                        *m = Some(t - 1.0);
                    }
                }
            }
        }
        let mut order: Vec<(f64, &str)> = moved
            .iter()
            .zip(&names)
            .filter_map(|(m, n)| m.map(|t| (t, n.as_str())))
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        println!(
            "push at {frame}: joints past 5 mrad, in order: {}",
            order
                .iter()
                .take(8)
                .map(|(t, n)| format!("{n} {:.0} ms", t * 1e3))
                .collect::<Vec<_>>()
                .join(", ")
        );
        assert!(
            order.first().is_some_and(|(_, n)| first.contains(n)),
            "push at {frame}: {order:?}"
        );
    }
}

/// Non-coplanar contacts (Sec. II-C: "the contact points do not necessarily lie in the
/// same plane"): the left foot on a 4 cm block, its leg bent more (hip, knee and ankle
/// pitch −a, 2a, −a with a found so that the sole is 4 cm higher), the right foot on the
/// floor. The law is unchanged: its contact points are the 8 corners, 4 cm apart in
/// height. Standing, then the chest push of the flat-ground test (60 N for 0.2 s): the
/// robot keeps all 8 corners down, the desired CoP in the hull and every desired force
/// pushing, and the CoM comes back as on flat ground.
#[test]
fn on_a_step_under_one_foot_the_humanoid_stands_and_recovers_from_a_push() {
    let step = 0.04;
    // The left leg's bend for a sole 4 cm higher than the right one's, by bisection.
    let probe = humanoid();
    let (model, mut data) = (&probe.sim.model, Data::new(&probe.sim.model));
    let sole_rise = |a: f64, data: &mut Data| {
        let mut q = probe.sim.q.clone();
        for (n, v) in [
            ("l_hip_pitch", -a),
            ("l_knee", 2.0 * a),
            ("l_ankle_pitch", -a),
        ] {
            q[model.joint_index(n).unwrap()] = v;
        }
        model.forward(data, &Isometry3::identity(), &q).unwrap();
        let z = |c: &[usize]| {
            c.iter()
                .map(|&c| model.frame_placement(data, c).translation.z)
                .sum::<f64>()
                / 4.0
        };
        z(&probe.corners[..4]) - z(&probe.corners[4..])
    };
    let (mut lo, mut hi) = (0.25, 0.8);
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        if sole_rise(mid, &mut data) < step {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let a = 0.5 * (lo + hi);
    // The block under the left foot (its corners' footprint and 3 cm around).
    let xs: Vec<f64> = probe.corners[..4]
        .iter()
        .map(|&c| model.frame_placement(&data, c).translation.x)
        .collect();
    let ys: Vec<f64> = probe.corners[..4]
        .iter()
        .map(|&c| model.frame_placement(&data, c).translation.y)
        .collect();
    let span = |v: &[f64]| {
        (
            v.iter().copied().fold(f64::MAX, f64::min) - 0.03,
            v.iter().copied().fold(f64::MIN, f64::max) + 0.03,
        )
    };
    let mut ground = Ground::flat();
    ground.blocks.push(Block {
        x: span(&xs),
        y: span(&ys),
        height: step,
    });
    let run = |ground: Ground, pose: &[(&str, f64)]| {
        let mut r = humanoid_on(ground, pose);
        r.push_at("chest", Vector3::new(60.0, 0.0, 0.0), 1.0, 0.2);
        let (mut worst, mut late, mut least) = (0.0f64, 0.0f64, 8);
        let mut heights = (0.0, 0.0);
        for k in 0..10_000 {
            let c = r.cycle(false);
            assert!(c.com.z > 0.5, "fell at step {k}");
            assert!(c.cop_inside && c.unilateral, "step {k}");
            let e = (c.com - r.target).xy().norm();
            worst = worst.max(e);
            if k >= 8000 {
                late = late.max(e);
            }
            least = least.min(r.corners_in_contact());
            if k == 0 {
                r.sim
                    .model
                    .forward(&mut r.data, &r.sim.base, &r.sim.q)
                    .unwrap();
                let z = |i: usize| {
                    r.sim
                        .model
                        .frame_placement(&r.data, r.corners[i])
                        .translation
                        .z
                };
                heights = (
                    (0..4).map(z).sum::<f64>() / 4.0,
                    (4..8).map(z).sum::<f64>() / 4.0,
                );
            }
        }
        (worst, late, least, heights)
    };
    let flat = run(Ground::flat(), &[]);
    let stepped = run(
        ground,
        &[
            ("l_hip_pitch", -a),
            ("l_knee", 2.0 * a),
            ("l_ankle_pitch", -a),
        ],
    );
    println!(
        "left foot on a {step} m block (left leg bent a = {a:.4} rad): soles at {:?} m; CoM excursion {:.4} m, {:.4} m in the last 2 s, fewest corners down {}; on flat ground {:.4}, {:.4}, {}",
        stepped.3, stepped.0, stepped.1, stepped.2, flat.0, flat.1, flat.2
    );
    assert!(
        ((stepped.3 .0 - stepped.3 .1) - step).abs() < 1e-3,
        "{:?}",
        stepped.3
    );
    assert_eq!(stepped.2, 8, "a corner left the ground");
    assert!(
        stepped.0 > 0.05,
        "the push moved the CoM only {} m",
        stepped.0
    );
    assert!(stepped.1 < stepped.0 / 3.0, "still swinging: {stepped:?}");
}
