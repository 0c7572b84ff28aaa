//! The simulator against closed forms: a free-flying humanoid conserves energy, moves
//! its CoM on the parabola of free fall and keeps its angular momentum about the CoM;
//! a box on a plane comes to rest carrying its weight; on a slope below the friction
//! limit it sticks, beyond it it slides with a = g (sin α − μ cos α); on a board that
//! flattens below the limit it turns with the board without sliding; its IMU reads g up
//! at rest (tilted on a slope) and nothing in free fall; the Gifu biped with PD-held
//! joints stands on its 8 load cells, which carry its weight.

use multibody_sim::{ContactParams, Ground, Momentum, SimConfig, Simulator, SlopeKey};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use robot_model::Model;
use std::path::Path;

fn model(name: &str) -> Model {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    Model::from_file(&root.join(format!("../../urdf/{name}.urdf"))).unwrap()
}

const CONTACT: ContactParams = ContactParams {
    k_normal: 2e4,
    c_normal: 200.0,
    k_tangent: 2e4,
    c_tangent: 200.0,
    mu: 0.5,
};

fn config(substeps: usize) -> SimConfig {
    SimConfig {
        gravity: 9.81,
        substeps,
        contact: CONTACT,
        joint_damping: 0.0,
        actuator: Default::default(),
        // The energy and momentum checks are of the free dynamics: no stops.
        joint_stops: None,
    }
}

/// The box standing on its 4 lower corners on `ground`, its bottom face on the plane at
/// the static deflection of 4 springs.
fn box_on(ground: Ground) -> Simulator {
    let m = model("box");
    let corners = [
        "c_mmm", "c_pmm", "c_mpm", "c_ppm", "c_mmp", "c_pmp", "c_mpp", "c_ppp",
    ]
    .iter()
    .map(|c| m.frame_index(c).unwrap())
    .collect();
    let r = ground.rotation(0.0);
    let sag = 2.0 * 9.81 * r.matrix()[(2, 2)] / (4.0 * CONTACT.k_normal);
    let center = ground.pivot + r * Vector3::new(0.0, 0.0, 0.025 - sag);
    let base = Isometry3::from_parts(
        Translation3::from(center),
        UnitQuaternion::from_rotation_matrix(&r),
    );
    Simulator::new(m, corners, ground, config(10), base, vec![]).unwrap()
}

/// The humanoid 1 m up, tilted, joints bent and every velocity nonzero, nothing below it.
fn thrown_humanoid(config: SimConfig) -> Simulator {
    let m = model("cb_humanoid");
    let n = m.nq();
    let mut ground = Ground::flat();
    ground.pivot.z = -1e3; // far below: no contact
    let base = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 1.0),
        UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3),
    );
    let q: Vec<f64> = (0..n).map(|i| 0.3 * (i as f64 * 1.7).sin()).collect();
    let mut sim = Simulator::new(m, vec![], ground, config, base, q).unwrap();
    for (i, v) in sim.v.iter_mut().enumerate() {
        *v = 0.5 * (i as f64 * 0.9 + 0.3).cos();
    }
    sim
}

/// The humanoid thrown spinning into the air, joints moving, no torque, for 0.5 s at
/// step `dt`: how far it ends from the closed forms, relative to each quantity's size —
/// energy (constant), CoM (c0 + v0 t + g t²/2), linear momentum (p0 + m g t), angular
/// momentum about the CoM (constant: gravity has no moment about it).
fn free_flight_errors(dt: f64) -> [f64; 4] {
    let mut sim = thrown_humanoid(config(1));
    let n = sim.model.nq();
    let e0 = sim.energy().unwrap();
    let Momentum {
        com: c0,
        linear: p0,
        angular: l0,
    } = sim.momentum().unwrap();
    let tau = vec![0.0; n];
    for _ in 0..(0.5 / dt).round() as usize {
        sim.step(&tau, dt).unwrap();
    }
    let Momentum {
        com: c,
        linear: p,
        angular: l,
    } = sim.momentum().unwrap();
    let (t, mass) = (sim.t, sim.model.total_mass);
    let g = Vector3::new(0.0, 0.0, -9.81);
    let want_c = c0 + p0 / mass * t + g * (0.5 * t * t);
    let want_p = p0 + g * mass * t;
    [
        (sim.energy().unwrap() - e0).abs() / e0.abs(),
        (c - want_c).norm() / want_c.norm(),
        (p - want_p).norm() / want_p.norm(),
        (l - l0).norm() / l0.norm(),
    ]
}

#[test]
fn free_flight_conserves_energy_and_momentum_and_falls_on_a_parabola() {
    let fine = free_flight_errors(1e-4);
    let coarse = free_flight_errors(2e-4);
    // Semi-implicit Euler is first order: every error halves with the step, as it must
    // when the forces are right (a wrong force leaves an error that does not vanish);
    // measured at 1e-4 s: energy 2.3e-4 (0.22 J of 987 J), CoM 7.2e-4 (it integrates
    // the velocity error), linear momentum 5.7e-5, angular momentum 3.4e-5.
    let bound = [3e-4, 1e-3, 1e-4, 1e-4];
    for (k, name) in ["energy", "CoM", "linear momentum", "angular momentum"]
        .iter()
        .enumerate()
    {
        assert!(fine[k] < bound[k], "{name}: relative error {:e}", fine[k]);
        let order = coarse[k] / fine[k];
        assert!(
            (1.7..2.3).contains(&order),
            "{name}: error {:e} at 2e-4 s, {:e} at 1e-4 s",
            coarse[k],
            fine[k]
        );
    }
}

#[test]
fn a_box_on_flat_ground_comes_to_rest_carrying_its_weight() {
    let mut sim = box_on(Ground::flat());
    sim.base.translation.vector.z += 0.01; // dropped from 1 cm
    for _ in 0..2000 {
        sim.step(&[], 1e-3).unwrap();
    }
    let speed = sim.v.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!(speed < 1e-6, "still moving at {speed}");
    let load: f64 = sim.forces.iter().map(|f| f.normal).sum();
    assert!(
        (load - 2.0 * 9.81).abs() < 1e-6,
        "the corners carry {load} N"
    );
    assert!(sim.forces.iter().all(|f| !f.sliding));
}

/// How far the box's centre moves along the board in `seconds` on a slope of `alpha`.
fn slide(alpha: f64, seconds: f64) -> f64 {
    let mut sim = box_on(Ground::constant(alpha, 0.0));
    let start = sim.base.translation.vector;
    let steps = (seconds / 1e-3).round() as usize;
    for _ in 0..steps {
        sim.step(&[], 1e-3).unwrap();
    }
    // Positive pitch: the ground falls toward +x, downhill along the board's x axis.
    let downhill = sim.ground.rotation(0.0) * Vector3::x();
    (sim.base.translation.vector - start).dot(&downhill)
}

#[test]
fn below_the_friction_limit_the_box_sticks_beyond_it_slides_at_the_coulomb_rate() {
    // tan 0.3 = 0.31 < mu = 0.5: only the elastic stretch of the stick springs.
    let stuck = slide(0.3, 1.0);
    assert!(stuck.abs() < 2e-4, "slid {stuck} m below the limit");
    // tan 0.6 = 0.68 > 0.5: s = a t²/2 with a = g (sin α − μ cos α) = 1.491 m/s².
    let alpha: f64 = 0.6;
    let a = 9.81 * (alpha.sin() - 0.5 * alpha.cos());
    let s = slide(alpha, 1.0);
    assert!(
        (s - 0.5 * a).abs() < 0.02 * 0.5 * a,
        "slid {s} m in 1 s, Coulomb says {}",
        0.5 * a
    );
}

#[test]
fn on_a_board_that_flattens_below_the_limit_the_box_turns_with_it() {
    let ground = Ground {
        blocks: Vec::new(),
        pivot: Vector3::new(0.3, 0.0, 0.0),
        keys: vec![
            SlopeKey {
                t: 0.5,
                pitch: 0.11,
                roll: 0.0,
            },
            SlopeKey {
                t: 1.5,
                pitch: 0.0,
                roll: 0.0,
            },
        ],
    };
    let mut sim = box_on(ground);
    let start = sim.ground.to_board(&sim.base.translation.vector, 0.0);
    for _ in 0..2500 {
        sim.step(&[], 1e-3).unwrap();
    }
    let end = sim.ground.to_board(&sim.base.translation.vector, sim.t);
    assert!(
        (end - start).norm() < 1e-4,
        "moved {} m on the board",
        (end - start).norm()
    );
    let tilt = sim.base.rotation.angle();
    assert!(
        tilt < 1e-4,
        "the box still leans {tilt} rad on the flat board"
    );
}

#[test]
fn the_imu_reads_gravity_at_rest_and_nothing_in_free_fall() {
    let imu = Isometry3::translation(0.05, 0.0, 0.02);
    for alpha in [0.0, 0.3] {
        let mut sim = box_on(Ground::constant(alpha, 0.0));
        for _ in 0..1000 {
            sim.step(&[], 1e-3).unwrap();
        }
        let r = sim.imu(&imu);
        // At rest on the board the specific force is g straight up, seen from the tilted box.
        let want = r.orientation.inverse() * Vector3::new(0.0, 0.0, 9.81);
        assert!(
            (r.linear_acceleration - want).norm() < 1e-3,
            "{alpha}: {} vs {want}",
            r.linear_acceleration
        );
        // Up is toward the box's −x (uphill) side by the slope angle (within the tilt of
        // the unevenly loaded corner springs: 0.2 mrad).
        let lean = (-want.x).atan2(want.z);
        assert!(
            (lean - alpha).abs() < 1e-3,
            "the box leans {lean} rad on a {alpha} rad slope"
        );
        assert!(r.angular_velocity.norm() < 1e-6);
    }
    let mut sim = box_on(Ground::flat());
    sim.base.translation.vector.z += 1.0;
    sim.v[3] = 2.0; // spinning about its x axis while it falls
    sim.step(&[], 1e-3).unwrap();
    let r = sim.imu(&Isometry3::identity());
    assert!(
        r.linear_acceleration.norm() < 1e-9,
        "free fall: {}",
        r.linear_acceleration
    );
    assert!((r.angular_velocity.x - 2.0).abs() < 1e-12);
}

#[test]
fn the_gifu_biped_stands_on_its_load_cells() {
    let m = model("gifu_biped");
    let cells: Vec<usize> = m
        .frames
        .iter()
        .enumerate()
        .filter(|(_, f)| f.name.contains("_cell_"))
        .map(|(i, _)| i)
        .collect();
    assert_eq!(cells.len(), 8);
    // Soles on the ground: the base as high as the cells are below it, less the sag.
    let n = m.nq();
    let mut data = robot_model::Data::new(&m);
    m.forward(&mut data, &Isometry3::identity(), &vec![0.0; n])
        .unwrap();
    let low = cells
        .iter()
        .map(|&c| m.frame_placement(&data, c).translation.z)
        .fold(f64::INFINITY, f64::min);
    let sag = m.total_mass * 9.81 / (8.0 * CONTACT.k_normal);
    let base = Isometry3::translation(0.0, 0.0, -low - sag);
    let mut sim = Simulator::new(m, cells, Ground::flat(), config(10), base, vec![0.0; n]).unwrap();
    let (kp, kd) = (20.0, 0.5);
    for _ in 0..2000 {
        let (q, v) = sim.encoders();
        let tau: Vec<f64> = q.iter().zip(v).map(|(q, v)| -kp * q - kd * v).collect();
        sim.step(&tau, 1e-3).unwrap();
    }
    let load: f64 = sim.load_cells().iter().sum();
    assert!(
        (load - sim.model.total_mass * 9.81).abs() < 1e-3,
        "the cells carry {load} N"
    );
    assert!(
        sim.load_cells().iter().all(|f| *f > 1.0),
        "{:?}",
        sim.load_cells()
    );
    assert!((sim.base.translation.z - base.translation.z).abs() < 1e-3);
    assert!(sim.base.rotation.angle() < 1e-3);
}

/// The allocation-free CoM state (CoM Jacobian times v) is the total momentum over the
/// mass (the base rows of M v).
#[test]
fn com_state_is_the_momentum_over_the_mass() {
    let m = model("cb_humanoid");
    let n = m.nq();
    let q: Vec<f64> = (0..n).map(|i| 0.2 * (i as f64 * 1.3).cos()).collect();
    let base = Isometry3::from_parts(
        Translation3::new(0.1, -0.2, 0.9),
        UnitQuaternion::from_euler_angles(-0.2, 0.1, 0.5),
    );
    let mut sim = Simulator::new(m, vec![], Ground::flat(), config(1), base, q).unwrap();
    for (i, v) in sim.v.iter_mut().enumerate() {
        *v = 0.4 * (i as f64 * 0.7 + 0.1).sin();
    }
    let (c, v) = sim.com_state().unwrap();
    let Momentum {
        com: c2, linear: p, ..
    } = sim.momentum().unwrap();
    assert!((c - c2).norm() < 1e-15);
    assert!(
        (v - p / sim.model.total_mass).norm() < 1e-12,
        "{v} vs {}",
        p / sim.model.total_mass
    );
}

/// Coulomb friction in the joints is internal: in free flight the humanoid keeps its
/// angular momentum about the CoM, while its energy falls by the work of the friction
/// torques, ∫ Σ −F_c tanh(q̇ / v_c) q̇ dt, summed over the steps. The integrator's own
/// energy drift is taken out by the same flight without friction (−0.22 J over 0.5 s;
/// measured: friction work −0.600 J, energy change beyond the drift −0.585 J).
#[test]
fn joint_coulomb_friction_dissipates_energy_and_keeps_the_momentum() {
    use multibody_sim::ActuatorConfig;
    use robot_model::floating::BASE_DOF;
    let flight = |actuator: ActuatorConfig| {
        let mut sim = thrown_humanoid(SimConfig {
            actuator,
            ..config(1)
        });
        let n = sim.model.nq();
        let e0 = sim.energy().unwrap();
        let l0 = sim.momentum().unwrap().angular;
        let tau = vec![0.0; n];
        let dt = 1e-4;
        let mut work = 0.0;
        for _ in 0..5000 {
            work += sim.v[BASE_DOF..]
                .iter()
                .map(|&v| actuator.friction(v) * v)
                .sum::<f64>()
                * dt;
            sim.step(&tau, dt).unwrap();
        }
        let l = sim.momentum().unwrap().angular;
        (
            sim.energy().unwrap() - e0,
            work,
            (l - l0).norm() / l0.norm(),
        )
    };
    let (drift, none, _) = flight(ActuatorConfig::default());
    assert_eq!(none, 0.0);
    let (de, work, dl) = flight(ActuatorConfig {
        coulomb_friction: 1.0,
        coulomb_velocity: 0.01,
        ..Default::default()
    });
    assert!(work < -0.3, "friction did only {work} J");
    assert!(
        (de - drift - work).abs() < 0.1 * work.abs(),
        "energy change {de} J ({drift} J without friction), friction work {work} J"
    );
    assert!(dl < 1e-4, "angular momentum changed by {dl:e} of itself");
}

/// A delayed actuator acts with the command of `delay_steps` steps ago (zero torque before
/// the first), and a lagged one reports what it produces, not what was asked.
#[test]
fn delayed_and_lagged_actuators_apply_what_they_produce() {
    use multibody_sim::ActuatorConfig;
    let mk = |actuator: ActuatorConfig| {
        let m = model("cb_humanoid");
        let n = m.nq();
        let mut ground = Ground::flat();
        ground.pivot.z = -1e3;
        let cfg = SimConfig {
            actuator,
            ..config(10)
        };
        Simulator::new(m, vec![], ground, cfg, Isometry3::identity(), vec![0.0; n]).unwrap()
    };
    let mut sim = mk(ActuatorConfig {
        delay_steps: 2,
        ..Default::default()
    });
    let n = sim.model.nq();
    sim.step(&vec![0.0; n], 0.0).unwrap(); // a 0 s step is not a step of the delay
    let mut seen = Vec::new();
    for k in 0..5 {
        sim.step(&vec![k as f64 + 1.0; n], 1e-3).unwrap();
        seen.push(sim.applied[0]);
    }
    assert_eq!(seen, vec![0.0, 0.0, 1.0, 2.0, 3.0]);
    let mut sim = mk(ActuatorConfig {
        torque_lag: 0.01,
        ..Default::default()
    });
    sim.step(&vec![1.0; n], 1e-3).unwrap();
    let want = 1.0 - (-0.1f64).exp();
    assert!(
        (sim.applied[0] - want).abs() < 1e-12,
        "{} vs {want}",
        sim.applied[0]
    );
}

/// The stops at the URDF limits (`SimConfig::joint_stops`): the floating humanoid without
/// gravity, its left elbow (limits [−2.5, 0] rad) driven outward by a constant 10 N m.
/// Without stops it runs past the bound (counted all the same); with them it comes to rest where the stop's
/// spring carries the torque, 10 N m / k beyond the bound (the damper takes the motion
/// out; the rest of the body is free, so only the joint's own balance is a closed form),
/// and the simulator says which joint went beyond and when.
#[test]
fn a_joint_driven_into_its_limit_rests_where_the_stop_carries_the_torque() {
    use multibody_sim::JointStops;
    let stops = JointStops {
        stiffness: 1e4,
        damping: 10.0,
    };
    let run = |joint_stops: Option<JointStops>| {
        let m = model("cb_humanoid");
        let n = m.nq();
        let elbow = m.joint_index("l_elbow").unwrap();
        assert_eq!((m.limits[elbow].lower, m.limits[elbow].upper), (-2.5, 0.0));
        let mut ground = Ground::flat();
        ground.pivot.z = -1e3;
        let cfg = SimConfig {
            gravity: 0.0,
            joint_stops,
            ..config(10)
        };
        let mut q = vec![0.0; n];
        q[elbow] = -0.5;
        let mut sim = Simulator::new(m, vec![], ground, cfg, Isometry3::identity(), q).unwrap();
        let mut tau = vec![0.0; n];
        tau[elbow] = 10.0;
        for _ in 0..3000 {
            sim.step(&tau, 1e-3).unwrap();
        }
        let v = sim.v[robot_model::floating::BASE_DOF + elbow];
        (sim.q[elbow], v, sim.beyond_limits[elbow])
    };
    let (free, _, (substeps, first)) = run(None);
    assert!(
        free > 0.1,
        "without stops the elbow went only to {free} rad"
    );
    assert!(
        substeps > 0 && first.is_some(),
        "unstopped, it is still counted"
    );
    let (q, v, (substeps, first)) = run(Some(stops));
    let rest = 10.0 / stops.stiffness;
    println!("elbow against its stop: {q:.6} rad (rest {rest}), rate {v:.2e}, {substeps} substeps beyond from {first:?} s");
    assert!((q - rest).abs() < 1e-5, "the elbow rests at {q} rad");
    assert!(v.abs() < 1e-4, "still moving at {v} rad/s");
    assert!(substeps > 0 && first.is_some_and(|t| t > 0.0 && t < 1.0));
    // The stop only pushes back: inside the limits, and beyond moving inward fast, none.
    assert_eq!(stops.force(-1.0, 5.0, -2.5, 0.0), 0.0);
    assert_eq!(stops.force(1e-3, -2.0, -2.5, 0.0), 0.0);
    assert!((stops.force(1e-3, 0.0, -2.5, 0.0) + 10.0).abs() < 1e-9);
    assert!((stops.force(-2.501, 0.0, -2.5, 0.0) - 10.0).abs() < 1e-9);
}

/// `check_joint_stability` (a joint's stop and friction against the integrator's
/// substep): the closed form it rests on, then the humanoid. Semi-implicit Euler on
/// x'' = −(k x + c x') / m is bounded exactly when a + 2 b < 4 (a = h² k / m, b = h c / m);
/// the check asks for it at the initial posture. With the shipped stop (1e4 N m/rad,
/// 10 N m s/rad) the humanoid passes at its shipped 10 substeps, and the Gifu biped with
/// its config's 1 N m s/rad damper; the humanoid is refused at 1,
/// naming a joint; that joint driven into its stop at 1 substep really diverges, and at
/// the substeps the refusal names it rests against the stop.
#[test]
fn a_stop_too_stiff_for_the_substep_is_refused_and_would_have_diverged() {
    use multibody_sim::JointStops;
    // The closed form, iterated from x = 1: just inside the bound the motion stays
    // bounded (undamped, its ellipse reaches a few times x0 near the bound), just outside
    // it grows without bound.
    let amplitude = |a: f64, b: f64| {
        let (h, m) = (1e-3, 1.0);
        let (k, c) = (a * m / (h * h), b * m / h);
        let (mut x, mut v) = (1.0f64, 0.0f64);
        for _ in 0..2000 {
            v += h * (-k * x - c * v) / m;
            x += h * v;
        }
        x.abs()
    };
    for b in [0.0, 0.5, 1.0, 1.5] {
        let limit = 4.0 - 2.0 * b;
        assert!(
            amplitude(0.98 * limit, b) < 100.0,
            "a + 2b < 4 is stable (b = {b})"
        );
        assert!(
            amplitude(1.02 * limit, b) > 1e3,
            "a + 2b > 4 grows (b = {b})"
        );
    }
    let stops = JointStops {
        stiffness: 1e4,
        damping: 10.0,
    };
    let setup = |substeps: usize| {
        let m = model("cb_humanoid");
        let n = m.nq();
        let mut ground = Ground::flat();
        ground.pivot.z = -1e3;
        let cfg = SimConfig {
            gravity: 0.0,
            joint_stops: Some(stops),
            ..config(substeps)
        };
        Simulator::new(m, vec![], ground, cfg, Isometry3::identity(), vec![0.0; n]).unwrap()
    };
    assert_eq!(setup(10).check_joint_stability(1e-3), Ok(()));
    // The Gifu biped's shipped set-up (10 substeps, 0.3 N m s/rad of friction, its
    // config's stop damper) passes too.
    let gifu = model("gifu_biped");
    let n = gifu.nq();
    let cfg = SimConfig {
        joint_damping: 0.3,
        joint_stops: Some(JointStops {
            damping: 1.0,
            ..stops
        }),
        ..config(10)
    };
    let gifu = Simulator::new(
        gifu,
        vec![],
        Ground::flat(),
        cfg,
        Isometry3::identity(),
        vec![0.0; n],
    );
    assert_eq!(gifu.unwrap().check_joint_stability(1e-3), Ok(()));
    let refused = setup(1)
        .check_joint_stability(1e-3)
        .unwrap_err()
        .to_string();
    println!("{refused}");
    let joint = refused
        .strip_prefix("joint `")
        .and_then(|r| r.split('`').next())
        .unwrap_or_else(|| panic!("no joint named: {refused}"))
        .to_string();
    let fewest: usize = refused
        .split("use ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no substeps named: {refused}"));
    assert!(fewest > 1 && fewest <= 10, "{fewest}");
    assert_eq!(setup(fewest).check_joint_stability(1e-3), Ok(()));
    // Drive that joint past its upper bound with 1 N m from just inside it.
    let drive = |substeps: usize| {
        let mut sim = setup(substeps);
        let j = sim.model.joint_index(&joint).unwrap();
        let upper = sim.model.limits[j].upper;
        sim.q[j] = upper - 1e-3;
        let mut tau = vec![0.0; sim.model.nq()];
        tau[j] = 1.0;
        let mut worst = 0.0f64;
        for _ in 0..2000 {
            if sim.step(&tau, 1e-3).is_err() {
                return (f64::INFINITY, 0.0);
            }
            worst = worst.max((sim.q[j] - upper).abs());
        }
        (worst, sim.q[j] - upper)
    };
    let (unstable, _) = drive(1);
    assert!(
        unstable > 1.0,
        "`{joint}` at 1 substep stayed within {unstable} rad of its stop"
    );
    let (worst, rest) = drive(fewest);
    println!("`{joint}` at {fewest} substeps: {rest:.2e} rad past its bound at rest, at most {worst:.2e}");
    assert!(
        (rest - 1.0 / stops.stiffness).abs() < 2e-5 && worst < 1e-2,
        "`{joint}` at {fewest} substeps: {rest} rad past its bound, at most {worst}"
    );
}
