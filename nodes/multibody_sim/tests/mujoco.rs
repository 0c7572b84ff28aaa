//! Contact-free dynamics against MuJoCo (fixtures/*_mujoco.json from
//! fixtures/make_mujoco_fixtures.py; MuJoCo loads the same URDF): at seeded random
//! states of a robot on a free joint and random joint torques, the generalised
//! acceleration our simulator integrates (the robot-model library's articulated-body
//! algorithm) equals MuJoCo's `mj_forward` with gravity and no constraints, to 1e-8
//! relative. MuJoCo's free-joint velocity is (world-frame linear, body-frame angular);
//! ours Pinocchio's (both body frame): converted here, derivative terms included.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use robot_model::floating::BASE_DOF;
use robot_model::{Data, Model};
use serde_json::Value;
use std::path::Path;

/// The URDF text, with the humanoid put on a floating joint as the fixture script does.
fn urdf(name: &str) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join(format!("../../urdf/{name}.urdf"))).unwrap();
    if name == "cb_humanoid" {
        text.replacen(
            "<robot name=\"cb_humanoid\">",
            "<robot name=\"cb_humanoid\"><link name=\"world\"/><joint name=\"root_free\" type=\"floating\"><parent link=\"world\"/><child link=\"pelvis\"/></joint>",
            1,
        )
    } else {
        text
    }
}

fn f(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn check(name: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let fx: Value = serde_json::from_str(
        &std::fs::read_to_string(root.join(format!("fixtures/{name}_mujoco.json"))).unwrap(),
    )
    .unwrap();
    let model = Model::from_str(&urdf(name)).unwrap();
    let origin = model.floating_joint.as_ref().unwrap().origin;
    let n = model.nq();
    let dof: Vec<usize> = fx["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| model.joint_index(j.as_str().unwrap()).unwrap())
        .collect();
    assert_eq!(dof.len(), n, "{name}: every joint is in the fixture");
    let mut data = Data::new(&model);
    let mut acc = vec![0.0; n + BASE_DOF];
    for (c, case) in fx["cases"].as_array().unwrap().iter().enumerate() {
        let (qpos, qvel, tau_mj, qacc) = (
            f(&case["qpos"]),
            f(&case["qvel"]),
            f(&case["tau"]),
            f(&case["qacc"]),
        );
        let rot =
            UnitQuaternion::from_quaternion(Quaternion::new(qpos[3], qpos[4], qpos[5], qpos[6]));
        let pose = Isometry3::from_parts(Translation3::new(qpos[0], qpos[1], qpos[2]), rot);
        let mut q = vec![0.0; n];
        let mut v = vec![0.0; n + BASE_DOF];
        let mut tau = vec![0.0; n + BASE_DOF];
        for (k, &j) in dof.iter().enumerate() {
            q[j] = qpos[7 + k];
            v[BASE_DOF + j] = qvel[6 + k];
            tau[BASE_DOF + j] = tau_mj[6 + k];
        }
        let v_world = Vector3::new(qvel[0], qvel[1], qvel[2]);
        let omega = Vector3::new(qvel[3], qvel[4], qvel[5]);
        let v_local = rot.inverse() * v_world;
        v[..3].copy_from_slice(v_local.as_slice());
        v[3..6].copy_from_slice(omega.as_slice());
        // The free flyer's motion after the floating joint's origin puts the root at `pose`.
        model
            .forward(&mut data, &(origin.inverse() * pose), &q)
            .unwrap();
        assert!((data.base.translation.vector - pose.translation.vector).norm() < 1e-12);
        model
            .forward_dynamics(&mut data, &v, &tau, 9.81, &mut acc)
            .unwrap();
        // MuJoCo's linear acceleration is d/dt of the world-frame velocity; Pinocchio's
        // spatial one in the body frame: R^T a_world - omega x v_local.
        let a_lin = rot.inverse() * Vector3::new(qacc[0], qacc[1], qacc[2]) - omega.cross(&v_local);
        let mut want = vec![0.0; n + BASE_DOF];
        want[..3].copy_from_slice(a_lin.as_slice());
        want[3..6].copy_from_slice(&qacc[3..6]);
        for (k, &j) in dof.iter().enumerate() {
            want[BASE_DOF + j] = qacc[6 + k];
        }
        let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        for (i, (a, b)) in acc.iter().zip(&want).enumerate() {
            assert!(
                (a - b).abs() <= 1e-8 * scale,
                "{name} case {c} dof {i}: ours {a} vs MuJoCo {b}"
            );
        }
    }
}

#[test]
fn test_chain_on_its_urdf_floating_joint_equals_mujoco() {
    check("test_free_flyer");
}

#[test]
fn humanoid_on_a_free_joint_equals_mujoco() {
    check("cb_humanoid");
}
