//! Per-call times of the robot-model algorithms (median of repeated batches), printed as
//! JSON for launch_scripts/bench_model.sh, which sets them beside Pinocchio's.
//!
//!   cargo run --release -p robot_model --example model_bench -- URDF FRAME,FRAME,...

use nalgebra::DMatrix;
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

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let model = Model::from_file(std::path::Path::new(&args[1])).expect("URDF");
    let frames: Vec<usize> = args[2]
        .split(',')
        .map(|f| model.frame_index(f).expect("frame"))
        .collect();
    let n = model.nq();
    let mut data = Data::new(&model);
    let mut dy = Dynamics::new(&model);
    let (mut jac, mut jv, mut jw) = (
        DMatrix::zeros(3, n),
        DMatrix::zeros(3, n),
        DMatrix::zeros(3, n),
    );
    let mut mm = DMatrix::zeros(n, n);
    let q: Vec<f64> = (0..n).map(|i| 0.1 * (i as f64 + 1.0).sin()).collect();
    let (v, a, tau) = (vec![0.3; n], vec![-0.2; n], vec![0.5; n]);
    let (mut out, mut g) = (vec![0.0; n], vec![0.0; n]);
    let kin = median_ns(|| {
        model.forward(std::hint::black_box(&q), &mut data);
        model.com_jacobian(&data, &mut jac);
        for &b in &frames {
            std::hint::black_box(model.frame_jacobian(&data, b, &mut jac));
        }
        model.gravity_torques(&data, 9.81, &mut jac, &mut g);
    });
    let rnea = median_ns(|| {
        model.forward(std::hint::black_box(&q), &mut data);
        model.rnea(&data, &mut dy, &v, &a, 9.81, &mut out);
    });
    let mut composite = vec![nalgebra::Matrix6::zeros(); model.bodies.len()];
    let crba = median_ns(|| {
        model.forward(std::hint::black_box(&q), &mut data);
        model.mass_matrix_crba(&data, &mut composite, &mut mm);
    });
    let jacobian_form = median_ns(|| {
        model.forward(std::hint::black_box(&q), &mut data);
        model.mass_matrix(&data, &mut jv, &mut jw, &mut mm);
    });
    let aba = median_ns(|| {
        model.forward(std::hint::black_box(&q), &mut data);
        std::hint::black_box(model.forward_dynamics(&data, &mut dy, &v, &tau, 9.81, &mut out));
    });
    println!(
        "{{\"nq\": {n}, \"com_jacobians_gravity_ns\": {kin:.1}, \"rnea_ns\": {rnea:.1}, \"crba_ns\": {crba:.1}, \"mass_matrix_jacobian_form_ns\": {jacobian_form:.1}, \"aba_ns\": {aba:.1}}}"
    );
}
