//! Per-call times of the robot-model algorithms (median of repeated batches), fixed and
//! floating base, printed as JSON for launch_scripts/bench_model.sh, which sets them
//! beside Pinocchio's.
//!
//!   cargo run --release -p robot_model --example model_bench -- URDF FRAME,FRAME,...

use nalgebra::DMatrix;
use robot_model::floating::{base_pose, BASE_DOF};
use robot_model::{Data, Dynamics, Model};
use std::time::Instant;

fn median_ns(mut f: impl FnMut()) -> f64 {
    let (batches, per) = (31, 2000);
    let mut t: Vec<f64> = (0..batches)
        .map(|_| {
            let s = Instant::now();
            for _ in 0..per {
                f();
            }
            s.elapsed().as_nanos() as f64 / per as f64
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[batches / 2]
}

/// The four figures (CoM + Jacobians + gravity, RNEA, CRBA, forward dynamics) on a fixed
/// base, or on a free flyer at a tilted pose 0.8 m up.
fn bench(model: &Model, frames: &[usize], floating: bool) -> [f64; 4] {
    let n = model.nq();
    let nv = n + if floating { BASE_DOF } else { 0 };
    let mut data = Data::new(model);
    let mut dy = if floating {
        Dynamics::floating(model)
    } else {
        Dynamics::new(model)
    };
    let mut jac = DMatrix::zeros(3, nv);
    let mut mm = DMatrix::zeros(nv, nv);
    let q: Vec<f64> = (0..n).map(|i| 0.1 * (i as f64 + 1.0).sin()).collect();
    let (v, a, tau) = (vec![0.3; nv], vec![-0.2; nv], vec![0.5; nv]);
    let (mut out, mut g) = (vec![0.0; nv], vec![0.0; nv]);
    let h = 0.5f64.sqrt() * 0.2;
    let base = base_pose(&[0.0, 0.0, 0.8, h, 0.0, 0.0, (1.0 - h * h).sqrt()]).expect("pose");
    let fwd = |data: &mut Data| {
        if floating {
            model.forward_floating(&base, std::hint::black_box(&q), data)
        } else {
            model.forward(std::hint::black_box(&q), data)
        }
    };
    let kin = median_ns(|| {
        fwd(&mut data);
        if floating {
            model.com_jacobian_floating(&data, &mut jac);
            for &f in frames {
                std::hint::black_box(model.frame_jacobian_floating(&data, f, &mut jac));
            }
            model.gravity_floating(&data, &mut dy, 9.81, &mut g);
        } else {
            model.com_jacobian(&data, &mut jac);
            for &f in frames {
                std::hint::black_box(model.frame_jacobian(&data, f, &mut jac));
            }
            model.gravity_torques(&data, 9.81, &mut jac, &mut g);
        }
    });
    let rnea = median_ns(|| {
        fwd(&mut data);
        if floating {
            model.rnea_floating(&data, &mut dy, &v, &a, 9.81, &mut out);
        } else {
            model.rnea(&data, &mut dy, &v, &a, 9.81, &mut out);
        }
    });
    let mut composite = vec![nalgebra::Matrix6::zeros(); model.bodies.len()];
    let crba = median_ns(|| {
        fwd(&mut data);
        if floating {
            model.mass_matrix_floating(&data, &mut dy, &mut mm);
        } else {
            model.mass_matrix_crba(&data, &mut composite, &mut mm);
        }
    });
    let aba = median_ns(|| {
        fwd(&mut data);
        // The workspace knows its root (fixed or floating, as `floating` made it).
        std::hint::black_box(
            model
                .forward_dynamics(&data, &mut dy, &v, &tau, 9.81, &mut out)
                .is_ok(),
        );
    });
    [kin, rnea, crba, aba]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let model = Model::from_file(std::path::Path::new(&args[1])).expect("URDF");
    let frames: Vec<usize> = args[2]
        .split(',')
        .map(|f| model.frame_index(f).expect("frame"))
        .collect();
    let [kin, rnea, crba, aba] = bench(&model, &frames, false);
    let [fkin, frnea, fcrba, faba] = bench(&model, &frames, true);
    println!(
        "{{\"nq\": {}, \"aba\": {}, \"com_jacobians_gravity_ns\": {kin:.1}, \"rnea_ns\": {rnea:.1}, \"crba_ns\": {crba:.1}, \"aba_ns\": {aba:.1}, \"floating_com_jacobians_gravity_ns\": {fkin:.1}, \"floating_rnea_ns\": {frnea:.1}, \"floating_crba_ns\": {fcrba:.1}, \"floating_aba_ns\": {faba:.1}}}",
        model.nq(),
        model.supports_aba()
    );
}
