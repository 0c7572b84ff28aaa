//! Once `Data` and `Dynamics` exist, no call allocates: counted by a global allocator
//! over many calls of every algorithm on the 22-joint humanoid and the mimic chain.

use nalgebra::DMatrix;
use robot_model::{Data, Dynamics, Model};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn no_allocation_in_calls(urdf: &str, frame: &str) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../urdf")
        .join(urdf);
    let model = Model::from_file(&path).unwrap();
    let n = model.nq();
    let body = model.frame_index(frame).unwrap();
    let mut data = Data::new(&model);
    let mut dynamics = Dynamics::new(&model);
    let (mut jac, mut jv, mut jw) = (
        DMatrix::zeros(3, n),
        DMatrix::zeros(3, n),
        DMatrix::zeros(3, n),
    );
    let mut mm = DMatrix::zeros(n, n);
    let (mut q, v, a) = (vec![0.1; n], vec![0.2; n], vec![-0.3; n]);
    let (mut tau, mut g, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for k in 0..200 {
        q[k % n] += 1e-3;
        model.forward(&q, &mut data);
        model.com_jacobian(&data, &mut jac);
        let p = model.frame_jacobian(&data, body, &mut jac);
        std::hint::black_box(p);
        model.gravity_torques(&data, 9.81, &mut jac, &mut g);
        model.mass_matrix(&data, &mut jv, &mut jw, &mut mm);
        model.rnea(&data, &mut dynamics, &v, &a, 9.81, &mut tau);
        assert!(model
            .forward_dynamics(&data, &mut dynamics, &v, &tau, 9.81, &mut qdd)
            .is_ok());
    }
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    assert_eq!(
        after - before,
        0,
        "{urdf}: {} allocations in 200 rounds",
        after - before
    );
    // RNEA then forward dynamics with its torques returns the accelerations it was given.
    for (x, y) in qdd.iter().zip(&a) {
        assert!((x - y).abs() < 1e-9, "{x} vs {y}");
    }
}

/// The floating-base calls, likewise.
fn no_allocation_floating(urdf: &str, frame: &str) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../urdf")
        .join(urdf);
    let model = Model::from_file(&path).unwrap();
    let (n, nv) = (model.nq(), model.nq() + 6);
    let body = model.frame_index(frame).unwrap();
    let mut data = Data::new(&model);
    let mut dynamics = Dynamics::floating(&model);
    let mut jac = DMatrix::zeros(3, nv);
    let mut mm = DMatrix::zeros(nv, nv);
    let base =
        robot_model::floating::base_pose(&[0.1, -0.2, 0.8, 0.1, 0.2, -0.1, 0.9695359714832659])
            .unwrap();
    let (mut q, v, a) = (vec![0.1; n], vec![0.2; nv], vec![-0.3; nv]);
    let (mut tau, mut g, mut acc) = (vec![0.0; nv], vec![0.0; nv], vec![0.0; nv]);
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for k in 0..200 {
        q[k % n] += 1e-3;
        model.forward_floating(&base, &q, &mut data);
        model.com_jacobian_floating(&data, &mut jac);
        std::hint::black_box(model.frame_jacobian_floating(&data, body, &mut jac));
        model.gravity_floating(&data, &mut dynamics, 9.81, &mut g);
        model.mass_matrix_floating(&data, &mut dynamics, &mut mm);
        model.rnea_floating(&data, &mut dynamics, &v, &a, 9.81, &mut tau);
        assert!(model
            .forward_dynamics(&data, &mut dynamics, &v, &tau, 9.81, &mut acc)
            .is_ok());
    }
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    assert_eq!(
        after - before,
        0,
        "{urdf} floating: {} allocations",
        after - before
    );
    for (x, y) in acc.iter().zip(&a) {
        assert!((x - y).abs() < 1e-9, "{x} vs {y}");
    }
}

// One test: the counter is global, and the test harness runs tests on parallel threads.
#[test]
fn calls_allocate_nothing() {
    no_allocation_in_calls("cb_humanoid.urdf", "l_sole_toe_out");
    no_allocation_in_calls("test_mimic.urdf", "tool");
    no_allocation_floating("cb_humanoid.urdf", "l_sole_toe_out");
    no_allocation_floating("gifu_biped.urdf", "l_cell_toe_left");
}
