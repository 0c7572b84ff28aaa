//! Ito 2017 Sec. 4.2 on the simulated Gifu biped, in one process at 1 kHz: standing on a
//! 0.11 rad (6.3°) upward slope that flattens at 10 s within 1 s, law (20) at the ankles
//! in the sagittal and frontal planes (K_d = 0.001, K_p = 20, K_f = 90, gravity
//! compensation) from 2 s on, the CoP from the 8 load cells. As in the paper the CoP is
//! brought to the foot centre on the slope, runs forward when the slope flattens and comes
//! back, and the ankle moves by the difference of the two postures whose CoM stands over
//! the foot centre. That difference is the model's: this URDF's parallel linkage keeps the
//! trunk parallel to the soles (its CoM 37.5 mm above the hips), which gives 0.19 rad; the
//! paper's 0.156 rad (0.161 measured) is its robot's, a pendulum 65 mm above the soles.

use balance_core::ito_law::{Feedback, ItoGains, ItoInput, ItoLaw};
use multibody_sim::{ContactParams, Ground, SimConfig, Simulator, SlopeKey};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use robot_model::Model;
use std::path::Path;

fn gains() -> ItoGains {
    ItoGains {
        kd: 0.001,
        kp: 20.0,
        kf: 90.0,
        theta_d: 0.0,
        feedback: Feedback::Cop,
        desired_cop: 0.0,
        desired_force_difference: 0.0,
        gravity_compensation: true,
        gravity_compensation_offset: 0.0,
        // The body above the ankles as a pendulum: trunk 3.0 kg at the hips 0.15 m up,
        // legs 0.6 kg at 0.075 m (M L = 0.495 kg m; the trunk stays parallel to the feet).
        body_mass: 3.6,
        com_distance: 0.1375,
        gravity: 9.81,
        torque_limit: 10.0,
    }
}

/// The lean θ (both hip pitches) at which the CoM stands vertically over the centre of
/// the soles on a board at `pitch`, by bisection on the model's kinematics.
fn standing_lean(model: &Model, cells: &[usize], pitch: f64) -> f64 {
    let (lp, rp) = (
        model.joint_index("l_hip_pitch").unwrap(),
        model.joint_index("r_hip_pitch").unwrap(),
    );
    let mut data = robot_model::Data::new(model);
    let board = UnitQuaternion::from_euler_angles(0.0, pitch, 0.0);
    let mut offset = |th: f64| {
        let mut q = vec![0.0; model.nq()];
        q[lp] = th;
        q[rp] = th;
        // The trunk parallel to the soles, which lie on the board.
        model.forward_floating(
            &Isometry3::from_parts(Translation3::identity(), board),
            &q,
            &mut data,
        );
        let sole = cells
            .iter()
            .map(|&c| model.frame_placement(&data, c).translation.vector)
            .sum::<Vector3<f64>>()
            / cells.len() as f64;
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

#[test]
fn on_a_slope_that_flattens_the_cop_returns_to_the_foot_centre() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let model = Model::from_file(&root.join("../../urdf/gifu_biped.urdf")).unwrap();
    let cells: Vec<usize> = model
        .frames
        .iter()
        .enumerate()
        .filter(|(_, f)| f.name.contains("_cell_"))
        .map(|(i, _)| i)
        .collect();
    let cell_x: Vec<f64> = cells
        .iter()
        .map(|&c| {
            if model.frames[c].name.contains("toe") {
                0.08
            } else {
                -0.08
            }
        })
        .collect();
    let cell_y: Vec<f64> = cells
        .iter()
        .map(|&c| {
            let f = &model.frames[c];
            let side = if f.name.starts_with("l_") {
                0.05
            } else {
                -0.05
            };
            side + if f.name.ends_with("left") {
                0.04
            } else {
                -0.04
            }
        })
        .collect();
    let idx = |n: &str| model.joint_index(n).unwrap();
    let (lp, rp, lr, rr) = (
        idx("l_hip_pitch"),
        idx("r_hip_pitch"),
        idx("l_hip_roll"),
        idx("r_hip_roll"),
    );
    // Upward slope: the ground rises toward +x (negative pitch), flat from 11 s.
    let ground = Ground {
        pivot: Vector3::new(0.3, 0.0, 0.0),
        keys: vec![
            SlopeKey {
                t: 10.0,
                pitch: -0.11,
                roll: 0.0,
            },
            SlopeKey {
                t: 11.0,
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
    let mut data = robot_model::Data::new(&model);
    model.forward(&[0.0; 4], &mut data);
    let low = cells
        .iter()
        .map(|&c| model.frame_placement(&data, c).translation.z)
        .sum::<f64>()
        / 8.0;
    let r = ground.rotation(0.0);
    let sag = model.total_mass * 9.81 / (8.0 * contact.k_normal);
    let base_pos = ground.pivot - r * Vector3::new(0.0, 0.0, low) - r * Vector3::z() * sag;
    let base = Isometry3::from_parts(base_pos.into(), UnitQuaternion::from_rotation_matrix(&r));
    // K_d = 0.001 leaves the damping to the joints' own friction (the paper identified
    // its robot's, Sec. 4.3): 0.3 N m s/rad of viscous friction; with none the loop
    // oscillates and the robot falls within 3 s of the law's start.
    let config = SimConfig {
        gravity: 9.81,
        substeps: 10,
        contact,
        joint_damping: 0.3,
    };
    let (slope_lean, flat_lean) = (
        standing_lean(&model, &cells, -0.11),
        standing_lean(&model, &cells, 0.0),
    );
    let expected = slope_lean - flat_lean;
    let mut sim = Simulator::new(model, cells, ground, config, base, vec![0.0; 4]).unwrap();
    sim.step(&[0.0; 4], 0.0).unwrap(); // the contact forces of the start
    let (mut sagittal, mut frontal) = (ItoLaw::new(gains()), ItoLaw::new(gains()));
    let mut log = Vec::new();
    for k in 0..20_000 {
        let f = sim.load_cells();
        let n: f64 = f.iter().sum();
        let cop_x = f.iter().zip(&cell_x).map(|(f, x)| f * x).sum::<f64>() / n;
        let cop_y = f.iter().zip(&cell_y).map(|(f, y)| f * y).sum::<f64>() / n;
        let (q, v) = sim.encoders();
        // Lean toward the toes (+x) is +q of the hip pitch; toward +y is −q of the roll.
        let th = 0.5 * (q[lp] + q[rp]);
        let thd = 0.5 * (v[lp] + v[rp]);
        let ph = -0.5 * (q[lr] + q[rr]);
        let phd = -0.5 * (v[lr] + v[rr]);
        let (tp, tr) = if k < 2000 {
            // The first 2 s hold the initial posture (as the experiment did).
            (-20.0 * th - 0.5 * thd, -(-20.0 * ph - 0.5 * phd))
        } else {
            let ts = sagittal.step(
                &ItoInput {
                    theta: th,
                    theta_dot: thd,
                    force_difference: 0.0,
                    cop: cop_x,
                },
                1e-3,
            );
            let tf = frontal.step(
                &ItoInput {
                    theta: ph,
                    theta_dot: phd,
                    force_difference: 0.0,
                    cop: cop_y,
                },
                1e-3,
            );
            (ts, -tf)
        };
        let mut tau = vec![0.0; 4];
        tau[lp] = 0.5 * tp;
        tau[rp] = 0.5 * tp;
        tau[lr] = 0.5 * tr;
        tau[rr] = 0.5 * tr;
        if let Err(e) = sim.step(&tau, 1e-3) {
            panic!(
                "t {}: {e}; th {th} cop {cop_x} {cop_y} n {n}",
                k as f64 * 1e-3
            );
        }
        log.push((th, cop_x, cop_y));
    }
    let at = |t: f64| log[(t * 1000.0) as usize];
    let (on_slope, flat) = (at(10.0), at(19.999));
    let change = on_slope.0 - flat.0;
    let peak_cop = log[10_000..].iter().map(|l| l.1).fold(f64::MIN, f64::max);
    println!(
        "CoP before the law {:.4} m, at 10 s {:.5} m, peak after the slope flattens {peak_cop:.4} m, at 20 s {:.5} m; ankle {:.4} -> {:.4} rad: change {change:.4} rad (static CoM over the sole centre: {expected:.4}; the paper: 0.156 expected, 0.161 measured)",
        at(1.999).1, on_slope.1, flat.1, on_slope.0, flat.0
    );
    // The law starts from a CoP behind the centre (the robot set up on the slope) ...
    assert!(at(1.999).1 < -0.02);
    // ... and brings it to the centre by 10 s (within 0.5 mm of the 80 mm half-foot).
    assert!(on_slope.1.abs() < 5e-4, "CoP {} m at 10 s", on_slope.1);
    // When the slope flattens the CoP runs forward, and the feedback brings it back.
    assert!(peak_cop > 0.01, "the CoP did not move forward: {peak_cop}");
    assert!(flat.1.abs() < 5e-4, "CoP {} m at 20 s", flat.1);
    // The frontal plane stays centred (the slope is sagittal).
    assert!(log.iter().all(|l| l.2.abs() < 1e-6));
    // The ankle moves by the change of standing posture: each posture within 5 mrad of
    // its static one (the integral still closes in at 10 s and 20 s: 2.6 and 1.2 mrad
    // here; the run is deterministic).
    assert!(
        (on_slope.0 - slope_lean).abs() < 5e-3,
        "lean {} on the slope vs {slope_lean}",
        on_slope.0
    );
    assert!(
        (flat.0 - flat_lean).abs() < 5e-3,
        "lean {} on the flat vs {flat_lean}",
        flat.0
    );
    assert!(
        (change - expected).abs() < 0.03 * expected,
        "ankle change {change} vs {expected}"
    );
}
