//! The articulated-body algorithm against the independent mass-matrix solve (CRBA, RNEA,
//! Cholesky) at seeded random states, fixed and floating base, on the humanoid and the
//! test chain (prismatic, skewed axes, a branch). Pinocchio's `aba` is checked in
//! tests/pinocchio.rs and tests/floating.rs through `forward_dynamics`, which takes this
//! path for every model without mimic joints.

use nalgebra::Isometry3;
use robot_model::floating::base_pose;
use robot_model::{ComputeError, Data, Method, Model, Root};
use std::path::Path;

/// A small deterministic generator (xorshift), values in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn vec(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| scale * self.next()).collect()
    }
}

fn model(name: &str) -> Model {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    Model::from_file(&root.join(format!("../../urdf/{name}.urdf"))).unwrap()
}

fn assert_close(a: &[f64], b: &[f64], what: &str) {
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= 1e-9 * (1.0 + y.abs()),
            "{what}[{i}]: ABA {x} vs CRBA {y}"
        );
    }
}

#[test]
fn aba_equals_the_mass_matrix_solve() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for name in ["cb_humanoid", "test_chain"] {
        let m = model(name);
        assert!(m.supports_aba(), "{name}");
        let n = m.nq();
        let ff = m.clone().with_root(Root::FreeFlyer);
        let (mut data, mut fdata) = (Data::new(&m), Data::new(&ff));
        for case in 0..20 {
            let q = rng.vec(n, 1.5);
            let what = format!("{name} case {case}");
            m.forward(&mut data, &Isometry3::identity(), &q).unwrap();
            let (v, tau) = (rng.vec(n, 2.0), rng.vec(n, 20.0));
            let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
            data.method = Method::Aba;
            m.forward_dynamics(&mut data, &v, &tau, 9.81, &mut a)
                .unwrap();
            data.method = Method::Crba;
            m.forward_dynamics(&mut data, &v, &tau, 9.81, &mut b)
                .unwrap();
            assert_close(&a, &b, &what);

            let r = rng.vec(4, 1.0);
            let norm = r.iter().map(|x| x * x).sum::<f64>().sqrt();
            let pose = [
                r[0],
                r[1],
                0.8,
                r[0] / norm,
                r[1] / norm,
                r[2] / norm,
                r[3] / norm,
            ];
            let base = base_pose(&pose).unwrap();
            ff.forward(&mut fdata, &base, &q).unwrap();
            let (v, tau) = (rng.vec(n + 6, 2.0), rng.vec(n + 6, 20.0));
            let (mut a, mut b) = (vec![0.0; n + 6], vec![0.0; n + 6]);
            fdata.method = Method::Aba;
            ff.forward_dynamics(&mut fdata, &v, &tau, 9.81, &mut a)
                .unwrap();
            fdata.method = Method::Crba;
            ff.forward_dynamics(&mut fdata, &v, &tau, 9.81, &mut b)
                .unwrap();
            assert_close(&a, &b, &format!("{what} floating"));
        }
    }
}

#[test]
fn mimic_joints_refuse_aba_and_forward_dynamics_solves_instead() {
    let m = model("test_mimic");
    assert!(!m.supports_aba());
    let n = m.nq();
    let mut data = Data::new(&m);
    m.forward(&mut data, &Isometry3::identity(), &vec![0.2; n])
        .unwrap();
    let (v, tau) = (vec![0.1; n], vec![0.5; n]);
    let mut out = vec![0.0; n];
    data.method = Method::Aba;
    assert_eq!(
        m.forward_dynamics(&mut data, &v, &tau, 9.81, &mut out),
        Err(ComputeError::AbaWithMimic)
    );
    let mut want = vec![0.0; n];
    data.method = Method::Auto;
    m.forward_dynamics(&mut data, &v, &tau, 9.81, &mut out)
        .unwrap();
    data.method = Method::Crba;
    m.forward_dynamics(&mut data, &v, &tau, 9.81, &mut want)
        .unwrap();
    assert_eq!(out, want);
}
