//! Per-call times of the robot-model algorithms (median of repeated batches), fixed and
//! floating base, printed as JSON for launch_scripts/bench_model.sh, which sets them
//! beside Pinocchio's.
//!
//!   cargo run --release -p robot_model --example model_bench -- URDF FRAME,FRAME,...

use nalgebra::{DMatrix, Isometry3};
use robot_model::floating::base_pose;
use robot_model::{Data, Model, Root};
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
fn bench(model: &Model, frames: &[usize], root: Root) -> [f64; 4] {
    let model = model.clone().with_root(root);
    let (n, nv) = (model.nq(), model.nv());
    let mut data = Data::new(&model);
    let mut jac = DMatrix::zeros(3, nv);
    let mut mm = DMatrix::zeros(nv, nv);
    let q: Vec<f64> = (0..n).map(|i| 0.1 * (i as f64 + 1.0).sin()).collect();
    let (v, a, tau) = (vec![0.3; nv], vec![-0.2; nv], vec![0.5; nv]);
    let (mut out, mut g) = (vec![0.0; nv], vec![0.0; nv]);
    let h = 0.5f64.sqrt() * 0.2;
    let base = match root {
        Root::Fixed => Isometry3::identity(),
        Root::FreeFlyer => {
            base_pose(&[0.0, 0.0, 0.8, h, 0.0, 0.0, (1.0 - h * h).sqrt()]).expect("pose")
        }
    };
    let fwd = |data: &mut Data| {
        model
            .forward(data, &base, std::hint::black_box(&q))
            .expect("forward")
    };
    let kin = median_ns(|| {
        fwd(&mut data);
        model.com_jacobian(&data, &mut jac).expect("com");
        for &f in frames {
            std::hint::black_box(model.frame_jacobian(&data, f, &mut jac).expect("frame"));
        }
        model.gravity(&mut data, 9.81, &mut g).expect("gravity");
    });
    let rnea = median_ns(|| {
        fwd(&mut data);
        model.rnea(&mut data, &v, &a, 9.81, &mut out).expect("rnea");
    });
    let crba = median_ns(|| {
        fwd(&mut data);
        model.mass_matrix(&mut data, &mut mm).expect("crba");
    });
    let aba = median_ns(|| {
        fwd(&mut data);
        std::hint::black_box(
            model
                .forward_dynamics(&mut data, &v, &tau, 9.81, &mut out)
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
    let [kin, rnea, crba, aba] = bench(&model, &frames, Root::Fixed);
    let [fkin, frnea, fcrba, faba] = bench(&model, &frames, Root::FreeFlyer);
    println!(
        "{{\"nq\": {}, \"aba\": {}, \"com_jacobians_gravity_ns\": {kin:.1}, \"rnea_ns\": {rnea:.1}, \"crba_ns\": {crba:.1}, \"aba_ns\": {aba:.1}, \"floating_com_jacobians_gravity_ns\": {fkin:.1}, \"floating_rnea_ns\": {frnea:.1}, \"floating_crba_ns\": {fcrba:.1}, \"floating_aba_ns\": {faba:.1}}}",
        model.nq(),
        model.supports_aba()
    );
}
