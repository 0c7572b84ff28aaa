//! Once `Data` exists, no call allocates: counted by a global allocator
//! over many calls of every algorithm on the 22-joint humanoid and the mimic chain.

use nalgebra::{DMatrix, Isometry3};
use robot_model::{Data, Model, Root};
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

/// Every algorithm 200 times on the model of `urdf` on `root`, counting allocations.
fn no_allocation_in_calls(urdf: &str, frame: &str, root: Root) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../urdf")
        .join(urdf);
    let model = Model::from_file(&path).unwrap().with_root(root);
    let (n, nv) = (model.nq(), model.nv());
    let body = model.frame_index(frame).unwrap();
    let mut data = Data::new(&model);
    let mut jac = DMatrix::zeros(3, nv);
    let mut mm = DMatrix::zeros(nv, nv);
    let base = match root {
        Root::Fixed => Isometry3::identity(),
        Root::FreeFlyer => {
            robot_model::floating::base_pose(&[0.1, -0.2, 0.8, 0.1, 0.2, -0.1, 0.9695359714832659])
                .unwrap()
        }
    };
    let (mut q, v, a) = (vec![0.1; n], vec![0.2; nv], vec![-0.3; nv]);
    let (mut tau, mut g, mut acc) = (vec![0.0; nv], vec![0.0; nv], vec![0.0; nv]);
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for k in 0..200 {
        q[k % n] += 1e-3;
        model.forward(&mut data, &base, &q).unwrap();
        model.com_jacobian(&data, &mut jac).unwrap();
        std::hint::black_box(model.frame_jacobian(&data, body, &mut jac).unwrap());
        model.gravity(&mut data, 9.81, &mut g).unwrap();
        model.mass_matrix(&mut data, &mut mm).unwrap();
        model.rnea(&mut data, &v, &a, 9.81, &mut tau).unwrap();
        assert!(model
            .forward_dynamics(&mut data, &v, &tau, 9.81, &mut acc)
            .is_ok());
    }
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    assert_eq!(
        after - before,
        0,
        "{urdf} on {root:?}: {} allocations in 200 rounds",
        after - before
    );
    // RNEA then forward dynamics with its torques returns the accelerations it was given.
    for (x, y) in acc.iter().zip(&a) {
        assert!((x - y).abs() < 1e-9, "{x} vs {y}");
    }
}

// One test: the counter is global, and the test harness runs tests on parallel threads.
#[test]
fn calls_allocate_nothing() {
    no_allocation_in_calls("cb_humanoid.urdf", "l_sole_toe_out", Root::Fixed);
    no_allocation_in_calls("test_mimic.urdf", "tool", Root::Fixed);
    no_allocation_in_calls("cb_humanoid.urdf", "l_sole_toe_out", Root::FreeFlyer);
    no_allocation_in_calls("gifu_biped.urdf", "l_cell_toe_left", Root::FreeFlyer);
}
