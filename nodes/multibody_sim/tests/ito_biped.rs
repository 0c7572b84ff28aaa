//! Ito 2017 Sec. 4 on the simulated Gifu biped, in one process at 1 kHz: the robot set up
//! standing on an upward slope, its posture held by joint PD for 2 s, then law (20) (or
//! (2), its force-difference form) at the ankles in the sagittal and frontal planes, the
//! CoP from the 8 load cells, θ_d chosen so that the torque is continuous at 2 s (Sec.
//! 4.2.1); the board flattens at 10 s (9.5 s in Sec. 4.4).
//!
//! The ankle moves by the difference of the two postures whose CoM stands over the foot
//! centre: the slope's 0.11 rad and the lean that brings the CoM over the sole centre,
//! which the 65 mm ankle height puts 65 sin α mm ahead of the ankle. On this URDF (hips
//! held straight, so the body above the ankles tilts as one, as the paper's robot with its
//! coupled hip joints does) that is 0.156 rad, the paper's expected displacement (it
//! measured 0.161).
//!
//! K_d of 0.001 (Sec. 4.2) leaves the damping to the joints' own friction, which the paper
//! identified on its robot (Sec. 4.3): the simulated joints have 0.3 N m s/rad of viscous
//! friction; with none the loop of Sec. 4.2 oscillates and the robot falls 3 s after the
//! law starts.

use balance_core::controller::{
    BipedInput, BipedIto, BipedItoConfig, Controller, JointPd, PlaneCop, PlaneJoints,
};
use balance_core::ito_law::{Feedback, ItoGains, ItoLaw};
use multibody_sim::{ContactParams, Ground, SimConfig, Simulator, SlopeKey};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use robot_model::Model;
use std::path::Path;

/// Half the sole's length, ankle to toe [m] (the load cells sit at ±0.08 m).
const HALF_FOOT: f64 = 0.08;

/// One experiment.
struct Experiment {
    /// The upward slope [rad], when it starts to flatten [s] and how long it takes [s].
    slope: f64,
    flatten_at: f64,
    flatten_in: f64,
    gains: ItoGains,
    seconds: f64,
    /// Viscous joint friction [N m s/rad].
    friction: f64,
}

/// One step of a run: ankle lean θ [rad], CoP x and y [m], fell.
#[derive(Debug, Clone, Copy)]
struct Sample {
    theta: f64,
    cop_x: f64,
    cop_y: f64,
    fell: bool,
}

struct Biped {
    model: Model,
    cells: Vec<usize>,
}

impl Biped {
    fn new() -> Self {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let model = Model::from_file(&root.join("../../urdf/gifu_biped.urdf")).unwrap();
        let cells = model
            .frames
            .iter()
            .enumerate()
            .filter(|(_, f)| f.name.contains("_cell_"))
            .map(|(i, _)| i)
            .collect();
        Self { model, cells }
    }

    /// The lean θ (both ankle pitches, hips straight) at which the CoM stands vertically
    /// over the centre of the soles on a board at `pitch`, by bisection on the model's
    /// kinematics.
    fn standing_lean(&self, pitch: f64) -> f64 {
        let m = &self.model;
        let (la, ra) = (
            m.joint_index("l_ankle_pitch").unwrap(),
            m.joint_index("r_ankle_pitch").unwrap(),
        );
        let foot = m.frame_index("l_foot").unwrap();
        let mut data = robot_model::Data::new(m);
        let board = UnitQuaternion::from_euler_angles(0.0, pitch, 0.0);
        let mut offset = |th: f64| {
            let mut q = vec![0.0; m.nq()];
            q[la] = -th;
            q[ra] = -th;
            // The trunk turned so that the soles lie on the board.
            m.forward(&mut data, &Isometry3::identity(), &q).unwrap();
            let to_foot = m.frame_placement(&data, foot).rotation.inverse();
            m.forward(
                &mut data,
                &Isometry3::from_parts(Translation3::identity(), board * to_foot),
                &q,
            )
            .unwrap();
            let sole = self
                .cells
                .iter()
                .map(|&c| m.frame_placement(&data, c).translation.vector)
                .sum::<Vector3<f64>>()
                / self.cells.len() as f64;
            data.com.x - sole.x
        };
        let (mut lo, mut hi) = (-0.5, 0.5);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if offset(lo) * offset(mid) <= 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// The body above the ankles (trunk, hips, legs) as the paper's pendulum (Fig. 2),
    /// from the URDF with every joint at zero (`Model::pendulum`, checked against
    /// Pinocchio): its mass M, the height L of its CoM above the ankle axis and its inertia
    /// I about that axis.
    fn pendulum(&self) -> (f64, f64, f64) {
        let m = &self.model;
        let mut data = robot_model::Data::new(m);
        m.forward(&mut data, &Isometry3::identity(), &vec![0.0; m.nq()])
            .unwrap();
        let p = m
            .pendulum(&data, &["l_ankle_pitch", "r_ankle_pitch"])
            .unwrap();
        (p.mass, p.com_distance, p.inertia)
    }

    /// Eq. 25 for this robot as its pendulum ([`Biped::pendulum`]) with the gains `kd`
    /// (the law's plus the joints' friction: the foot carries the net joint torque, so
    /// both rows of eq. 24 have it), `kp`, `kf` (force-difference form), the horizontal
    /// force `fx` and `rho` (1: with gravity compensation): the damping ratio of its least
    /// damped oscillatory mode. The loop must be stable and have one.
    fn damping_ratio(&self, kd: f64, kp: f64, kf: f64, fx: f64, rho: f64) -> f64 {
        let (body_mass, com_distance, body_inertia) = self.pendulum();
        let r = balance_core::stability::analyse(&balance_core::stability::StabilityInput {
            body_mass,
            com_distance,
            body_inertia,
            foot_half_length: HALF_FOOT,
            gravity: 9.81,
            kd,
            kp,
            kf,
            theta_d: 0.0,
            fx,
            fy: 0.0,
            rho,
        });
        assert!(r.routh_hurwitz_stable, "{r:?}");
        r.eigenvalues
            .iter()
            .filter(|e| e.1 > 0.0)
            .map(|e| -e.0 / e.0.hypot(e.1))
            .reduce(f64::min)
            .expect("an oscillatory mode")
    }

    /// Law (20) with the CoP fed back, or (2) with F_H − F_T (K_f = 0.18 there is K_f = 90
    /// of the CoP form: F_H − F_T = −P N / l, N / l ≈ 500 N/m on this robot); the gravity
    /// compensation's M L from [`Biped::pendulum`].
    fn gains(
        &self,
        kd: f64,
        kp: f64,
        kf: f64,
        feedback: Feedback,
        gravity_compensation: bool,
    ) -> ItoGains {
        let (body_mass, com_distance, _) = self.pendulum();
        ItoGains {
            kd,
            kp,
            kf,
            theta_d: 0.0,
            feedback,
            desired_cop: 0.0,
            desired_force_difference: 0.0,
            gravity_compensation,
            gravity_compensation_offset: 0.0,
            body_mass,
            com_distance,
            gravity: 9.81,
            torque_limit: 10.0,
        }
    }

    /// Runs `e` and returns one sample per 1 ms step.
    fn run(&self, e: &Experiment) -> Vec<Sample> {
        let m = &self.model;
        let cell = |c: usize| {
            let f = &m.frames[c].name;
            let x = if f.contains("toe") {
                HALF_FOOT
            } else {
                -HALF_FOOT
            };
            let side = if f.starts_with("l_") { 0.05 } else { -0.05 };
            (x, side + if f.ends_with("left") { 0.04 } else { -0.04 })
        };
        let (cell_x, cell_y): (Vec<f64>, Vec<f64>) = self.cells.iter().map(|&c| cell(c)).unzip();
        let n_joints = m.nq();
        // Upward: the ground rises toward +x (negative pitch).
        let ground = Ground {
            blocks: Vec::new(),
            pivot: Vector3::new(0.3, 0.0, 0.0),
            keys: vec![
                SlopeKey {
                    t: e.flatten_at,
                    pitch: -e.slope,
                    roll: 0.0,
                },
                SlopeKey {
                    t: e.flatten_at + e.flatten_in,
                    pitch: 0.0,
                    roll: 0.0,
                },
            ],
        };
        let contact = ContactParams {
            k_normal: 2e4,
            c_normal: 200.0,
            k_tangent: 2e4,
            c_tangent: 200.0,
            mu: 1.0,
        };
        let mut data = robot_model::Data::new(m);
        m.forward(&mut data, &Isometry3::identity(), &vec![0.0; n_joints])
            .unwrap();
        let low = self
            .cells
            .iter()
            .map(|&c| m.frame_placement(&data, c).translation.z)
            .sum::<f64>()
            / 8.0;
        let r = ground.rotation(0.0);
        let sag = m.total_mass * 9.81 / (8.0 * contact.k_normal);
        let base_pos = ground.pivot - r * Vector3::new(0.0, 0.0, low) - r * Vector3::z() * sag;
        let base = Isometry3::from_parts(base_pos.into(), UnitQuaternion::from_rotation_matrix(&r));
        let config = SimConfig {
            gravity: 9.81,
            substeps: 10,
            contact,
            joint_damping: e.friction,
            actuator: Default::default(),
            // No stops at the URDF limits (sim_robot has them by default): these runs never
            // reach a limit, and are bit-identical with them.
            joint_stops: None,
        };
        let mut sim = Simulator::new(
            m.clone(),
            self.cells.clone(),
            ground,
            config,
            base,
            vec![0.0; n_joints],
        )
        .unwrap();
        sim.step(&vec![0.0; n_joints], 0.0).unwrap(); // the contact forces of the start
                                                      // The controller node's law (`law: ankle_biped`) as config/ito2017_gifu_slope.yaml
                                                      // sets it up: the ankle pitches lean the body toward the toes (+x) when negative,
                                                      // the hip rolls toward +y when negative (the ankle rolls mimic them, -1); the hips'
                                                      // pitch, of no plane, PD-held straight by the start-up hold's gains.
        let names = |n: [&str; 2]| n.map(String::from).to_vec();
        let mut law = BipedIto::new(
            BipedItoConfig {
                planes: [
                    PlaneJoints {
                        joints: names(["l_ankle_pitch", "r_ankle_pitch"]),
                        sign: -1.0,
                    },
                    PlaneJoints {
                        joints: names(["l_hip_roll", "r_hip_roll"]),
                        sign: -1.0,
                    },
                ],
                law: ItoLaw::new(e.gains),
                hold: JointPd { kp: 20.0, kd: 0.5 },
                hold_time: 2.0,
                foot_half_length: HALF_FOOT,
                torque_limit: e.gains.torque_limit,
            },
            &m.joint_names,
        )
        .unwrap();
        let (la, ra) = (
            m.joint_index("l_ankle_pitch").unwrap(),
            m.joint_index("r_ankle_pitch").unwrap(),
        );
        let mut tau = Vec::new();
        let start_height = sim.momentum().unwrap().com.z;
        let mut out = Vec::new();
        let steps = (e.seconds * 1000.0).round() as usize;
        for k in 0..steps {
            let f = sim.load_cells();
            let n: f64 = f.iter().sum();
            let (cop_x, cop_y) = if n > 1.0 {
                (
                    f.iter().zip(&cell_x).map(|(f, x)| f * x).sum::<f64>() / n,
                    f.iter().zip(&cell_y).map(|(f, y)| f * y).sum::<f64>() / n,
                )
            } else {
                (f64::NAN, f64::NAN)
            };
            let fell = sim.momentum().unwrap().com.z < 0.5 * start_height || n <= 1.0;
            let (q, v) = sim.encoders();
            out.push(Sample {
                // The lean toward the toes: minus the ankle pitches' mean.
                theta: -0.5 * (q[la] + q[ra]),
                cop_x,
                cop_y,
                fell,
            });
            if fell {
                break;
            }
            let input = BipedInput {
                positions: q.to_vec(),
                velocities: v.to_vec(),
                cop: Some(Ok(PlaneCop {
                    x: cop_x,
                    y: cop_y,
                    normal_force: n,
                })),
            };
            law.update(k as f64 * 1e-3, 1e-3, &input, &mut tau).unwrap();
            sim.step(&tau, 1e-3).unwrap();
        }
        out
    }
}

fn at(run: &[Sample], t: f64) -> Sample {
    run[((t * 1000.0) as usize).min(run.len() - 1)]
}

#[test]
fn sec_4_2_on_a_slope_that_flattens_the_cop_returns_to_the_foot_centre() {
    let b = Biped::new();
    let run = b.run(&Experiment {
        slope: 0.11,
        flatten_at: 10.0,
        flatten_in: 1.0,
        gains: b.gains(0.001, 20.0, 90.0, Feedback::Cop, true),
        seconds: 20.0,
        friction: 0.3,
    });
    let (slope_lean, flat_lean) = (b.standing_lean(-0.11), b.standing_lean(0.0));
    let expected = slope_lean - flat_lean;
    let (on_slope, flat) = (at(&run, 10.0), at(&run, 19.999));
    let change = on_slope.theta - flat.theta;
    let peak = run[10_000..]
        .iter()
        .map(|s| s.cop_x)
        .fold(f64::MIN, f64::max);
    println!(
        "Sec. 4.2: CoP before the law {:.4} m, at 10 s {:.5} m, peak after the slope flattens {peak:.4} m, at 20 s {:.5} m; ankle {:.4} -> {:.4} rad: change {change:.4} rad (the model's static postures: {expected:.4}; the paper: 0.156 expected, 0.161 measured)",
        at(&run, 1.999).cop_x, on_slope.cop_x, flat.cop_x, on_slope.theta, flat.theta
    );
    assert!(run.iter().all(|s| !s.fell), "the robot fell");
    // The law starts from a CoP behind the centre (the robot set up on the slope) ...
    assert!(at(&run, 1.999).cop_x < -0.02);
    // ... and brings it to the centre by 10 s (within 0.5 mm of the 80 mm half-foot).
    assert!(
        on_slope.cop_x.abs() < 5e-4,
        "CoP {} m at 10 s",
        on_slope.cop_x
    );
    // When the slope flattens the CoP runs forward, and the feedback brings it back.
    assert!(peak > 0.01, "the CoP did not move forward: {peak}");
    assert!(flat.cop_x.abs() < 5e-4, "CoP {} m at 20 s", flat.cop_x);
    // The frontal plane stays centred (the slope is sagittal).
    assert!(run.iter().all(|s| s.cop_y.abs() < 1e-6));
    // Each posture within 5 mrad of its static one (the integral still closes in at 10 s
    // and 20 s; the run is deterministic), so the change within 3 %.
    assert!(
        (on_slope.theta - slope_lean).abs() < 5e-3,
        "lean {} on the slope vs {slope_lean}",
        on_slope.theta
    );
    assert!(
        (flat.theta - flat_lean).abs() < 5e-3,
        "lean {} on the flat vs {flat_lean}",
        flat.theta
    );
    assert!(
        (change - expected).abs() < 0.03 * expected,
        "ankle change {change} vs {expected}"
    );
    // The paper's figure: about 0.156 rad expected, 0.161 measured; within their 5 mrad
    // spread of the expected one.
    assert!(
        (change - 0.156).abs() < 5e-3,
        "ankle change {change} vs the paper's 0.156"
    );
}

/// The CoP's swing after the slope flattens: the largest |CoP| from `from` s on, and the
/// largest |CoP| over the last second.
fn swing(run: &[Sample], from: f64) -> (f64, f64) {
    let k = (from * 1000.0) as usize;
    let last = run.len().saturating_sub(1000);
    let max = |s: &[Sample]| s.iter().map(|s| s.cop_x.abs()).fold(0.0, f64::max);
    (max(&run[k..]), max(&run[last..]))
}

/// Sec. 4.3 (Fig. 12): the 5° slope with the gains of the optimal design, in the
/// force-difference form, with gravity compensation: the CoP settles at the foot centre
/// after the slope flattens. Without it, the paper's robot oscillated with an amplitude
/// near the foot edge (Fig. 13); this model does not (printed, not asserted): with the
/// joint friction fixed for every experiment here (0.3 N m s/rad) the loop without
/// gravity compensation is still well damped, and with less friction both versions swing
/// (0.1 N m s/rad: 20 mm left in the last second with, 40 mm without; at 0.05 both fall). The paper's linear model
/// (eq. 25) of this robot does not predict the difference either (checked below), so the
/// paper's oscillation came from something outside it (its robot's friction, which it
/// identified and this model does not have, or backlash).
#[test]
fn sec_4_3_with_gravity_compensation_the_cop_settles_on_the_5_degree_slope() {
    let b = Biped::new();
    let run = |gc| {
        b.run(&Experiment {
            slope: 5f64.to_radians(),
            flatten_at: 10.0,
            flatten_in: 1.0,
            gains: b.gains(0.2, 28.2, 0.18, Feedback::ForceDifference, gc),
            seconds: 20.0,
            friction: 0.3,
        })
    };
    let (with, without) = (run(true), run(false));
    let (w_peak, w_end) = swing(&with, 2.0);
    let (n_peak, n_end) = swing(&without, 2.0);
    println!(
        "Sec. 4.3 (5°, K_d 0.2, K_p 28.2, K_f 0.18): with gravity compensation the CoP swings to {w_peak:.4} m and ends within {w_end:.5} m; without, to {n_peak:.4} m, {n_end:.5} m in the last second (the foot's edge: {HALF_FOOT} m){}",
        if without.iter().any(|s| s.fell) { "; it fell" } else { "" }
    );
    assert!(with.iter().all(|s| !s.fell));
    assert!(
        w_peak > 0.01,
        "the flattening did not move the CoP: {w_peak}"
    );
    assert!(
        w_end < 2e-3,
        "with gravity compensation the CoP still moves {w_end} m"
    );
    // The paper's own linearisation (eq. 25) of this robot as its pendulum (M, L and I of
    // the body above the ankles from the URDF; K_d plus the two ankles' friction) does not
    // predict Fig. 13 either: the oscillatory mode is damped alike with and without
    // gravity compensation.
    let (mass, l, inertia) = b.pendulum();
    let fx = -mass * 9.81 * 5f64.to_radians().sin();
    let zeta = |rho: f64| b.damping_ratio(0.2 + 2.0 * 0.3, 28.2, 0.18, fx, rho);
    let (z_with, z_without) = (zeta(1.0), zeta(0.0));
    println!("eq. 25 for this robot (M {mass:.3} kg, L {l:.4} m, I {inertia:.4} kg m²): damping ratio {z_with:.3} with gravity compensation, {z_without:.3} without");
    assert!((z_with - z_without).abs() < 0.05, "{z_with} vs {z_without}");
}

/// Sec. 4.4 (Fig. 14): the 9° slope flattened at 9.5 s at five speeds (1 s to 0.25 s),
/// the gains of Sec. 4.3 with gravity compensation. Every run keeps its balance and its
/// CoP converges to the foot centre; realigned as the paper does (at 9.5 s, and at the
/// instant the CoP first exceeds 0.05 m, or its peak where it does not), the mean and the
/// 95 % band (t distribution, 4 degrees of freedom) of θ and the CoP are printed.
#[test]
fn sec_4_4_five_flattening_speeds_on_the_9_degree_slope_all_converge() {
    let b = Biped::new();
    let runs: Vec<Vec<Sample>> = [1.0, 0.7, 0.5, 0.35, 0.25]
        .iter()
        .map(|&d| {
            b.run(&Experiment {
                slope: 9f64.to_radians(),
                flatten_at: 9.5,
                flatten_in: d,
                gains: b.gains(0.2, 28.2, 0.18, Feedback::ForceDifference, true),
                seconds: 20.0,
                friction: 0.3,
            })
        })
        .collect();
    for (i, r) in runs.iter().enumerate() {
        assert!(r.iter().all(|s| !s.fell), "run {i} fell");
        let (peak, end) = swing(r, 9.5);
        println!(
            "Sec. 4.4 run {i}: CoP peak {peak:.4} m after 9.5 s, {end:.5} m in the last second"
        );
        assert!(end < 2e-3, "run {i}: the CoP still moves {end} m");
    }
    // Realign at the first |CoP| > 0.05 m after 9.5 s (else the peak), then mean and band.
    let align: Vec<usize> = runs
        .iter()
        .map(|r| {
            (9500..r.len())
                .find(|&k| r[k].cop_x.abs() > 0.05)
                .unwrap_or_else(|| {
                    (9500..r.len())
                        .max_by(|&a, &b| r[a].cop_x.abs().total_cmp(&r[b].cop_x.abs()))
                        .unwrap()
                })
        })
        .collect();
    let t95 = 2.776; // Student's t, 4 degrees of freedom, two-sided 95 %
    for dt in [0.0, 0.5, 1.0, 2.0, 5.0] {
        let at = |f: fn(&Sample) -> f64| -> (f64, f64) {
            let x: Vec<f64> = runs
                .iter()
                .zip(&align)
                .map(|(r, &a)| f(&r[(a + (dt * 1000.0) as usize).min(r.len() - 1)]))
                .collect();
            let mean = x.iter().sum::<f64>() / 5.0;
            let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 4.0).sqrt();
            (mean, t95 * sd / 5f64.sqrt())
        };
        let ((th, th_band), (cop, cop_band)) = (at(|s| s.theta), at(|s| s.cop_x));
        println!("Sec. 4.4 realigned +{dt:.1} s: theta {th:.4} ± {th_band:.4} rad, CoP {cop:.4} ± {cop_band:.4} m");
    }
}

/// The CoP's forward peak after the slope flattens (at 10 s) and how far it then swings
/// past the centre toward the heels, both [m].
fn overshoot_after_flattening(run: &[Sample]) -> (f64, f64) {
    let after = &run[10_000.min(run.len())..];
    let (k, peak) =
        after.iter().enumerate().fold(
            (0, 0.0),
            |a, (i, s)| if s.cop_x > a.1 { (i, s.cop_x) } else { a },
        );
    let past = after[k..].iter().map(|s| -s.cop_x).fold(0.0, f64::max);
    (peak, past)
}

/// Sec. 4.3 by the paper's method rather than its numbers: its gains came from "the
/// optimal control design with the weights P = diag[1000, 1, 1] and Q = 30 after the
/// identification of the joint friction" — an LQR of its own robot. The same design
/// (`balance_core::gain_design`) for this robot, its pendulum from the URDF and the two
/// ankles' simulated friction, gives K_f = √(1/30) = 0.18 as the paper's (that gain does
/// not depend on the plant), but K_p 11.6 and K_d 1.78 where the paper's robot got 28.2
/// and 0.2. With these gains the paper's claim holds: without gravity compensation the
/// loop is much less damped (eq. 25) and the CoP swings past the centre after the slope
/// flattens; with it, it does not. The bounds follow from eq. 25's damping ratios: a pole
/// pair with ζ > 0.9 overshoots by less than 0.2 % of the step, one with ζ < 0.6 by more
/// than 9 %; the sim must show < 1 % and > 5 %.
#[test]
fn sec_4_3_with_gains_designed_for_this_robot_the_cop_swings_past_the_centre_only_without_gravity_compensation(
) {
    use balance_core::gain_design::{design, DesignPlant, DesignWeights};
    const FRICTION: f64 = 0.3;
    let b = Biped::new();
    let (mass, l, inertia) = b.pendulum();
    let d = design(
        &DesignPlant {
            body_mass: mass,
            com_distance: l,
            body_inertia: inertia,
            foot_half_length: HALF_FOOT,
            friction: 2.0 * FRICTION,
            gravity: 9.81,
        },
        &DesignWeights::ITO_2017,
    )
    .unwrap();
    assert!((d.kf - 0.18).abs() < 0.005, "{d:?}");
    // The DDS graph designs from config/ito2017_sec43_designed.yaml: its pendulum (taken
    // from the URDF by the controller) and friction must be this one's.
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/ito2017_sec43_designed.yaml");
    let cfg: serde_yaml_ng::Value =
        serde_yaml_ng::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let ctl = &cfg["balance_controller"]["ros__parameters"];
    assert_eq!(ctl["model"]["urdf"].as_str(), Some("urdf/gifu_biped.urdf"));
    assert_eq!(
        ctl["model"]["pivots"],
        serde_yaml_ng::to_value(["l_ankle_pitch", "r_ankle_pitch"]).unwrap()
    );
    assert_eq!(ctl["model"]["foot_half_length"].as_f64(), Some(HALF_FOOT));
    assert_eq!(
        ctl["gain_design"]["friction"].as_f64(),
        Some(2.0 * FRICTION)
    );
    // The foot carries the net joint torque: K_d and the friction in both rows.
    let zeta = |rho: f64| b.damping_ratio(d.kd + 2.0 * FRICTION, d.kp, d.kf, 0.0, rho);
    let (z_with, z_without) = (zeta(1.0), zeta(0.0));
    // A pole pair's overshoot of a step: exp(−π ζ / √(1 − ζ²)).
    let pair = |z: f64| 100.0 * (-std::f64::consts::PI * z / (1.0 - z * z).sqrt()).exp();
    let run = |gc| {
        b.run(&Experiment {
            slope: 5f64.to_radians(),
            flatten_at: 10.0,
            flatten_in: 1.0,
            gains: b.gains(d.kd, d.kp, d.kf, Feedback::ForceDifference, gc),
            seconds: 20.0,
            friction: FRICTION,
        })
    };
    let (with, without) = (run(true), run(false));
    let (w_peak, w_past) = overshoot_after_flattening(&with);
    let (n_peak, n_past) = overshoot_after_flattening(&without);
    println!(
        "Sec. 4.3 with the LQR gains for this robot (K_d {:.3}, K_p {:.2}, K_f {:.4}): eq. 25 damping ratio {z_with:.3} with gravity compensation, {z_without:.3} without; after the flattening the CoP peaks at {w_peak:.4} m and swings {w_past:.5} m past the centre with, {n_peak:.4} m and {n_past:.5} m without ({:.1} % and {:.1} %; a pole pair of those ζ: {:.1} % and {:.1} %)",
        d.kd,
        d.kp,
        d.kf,
        100.0 * w_past / w_peak,
        100.0 * n_past / n_peak,
        pair(z_with),
        pair(z_without)
    );
    assert!(z_with > 0.9 && z_without < 0.6, "{z_with} {z_without}");
    assert!(with.iter().chain(&without).all(|s| !s.fell));
    assert!(w_peak > 0.01 && n_peak > 0.01, "{w_peak} {n_peak}");
    assert!(w_past < 0.01 * w_peak, "with: {w_past} past the centre");
    assert!(
        n_past > 0.05 * n_peak,
        "without: only {n_past} past the centre"
    );
    for r in [&with, &without] {
        let (_, end) = swing(r, 2.0);
        assert!(end < 2e-3, "the CoP still moves {end} m in the last second");
    }
}
