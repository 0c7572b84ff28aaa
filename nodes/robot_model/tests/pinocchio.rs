//! Kinematics equal to Pinocchio's (fixtures/*.json, written by fixtures/make_fixtures.py
//! with PyPI `pin`): every listed frame's world placement, the total mass, the CoM, the
//! CoM Jacobian and the translational frame Jacobians (LOCAL_WORLD_ALIGNED) at 25 seeded
//! random configurations of a 5-joint 3D test chain (revolute about x, y, z and a skewed
//! axis, prismatic, rotated joint and inertial origins, a branch, fixed frames) and of
//! the planar model. Tolerance 1e-9 relative to the magnitudes (metres, ~1).

use nalgebra::{DMatrix, Matrix3};
use robot_model::{Data, Model};
use serde_json::Value;
use std::path::Path;

const TOL: f64 = 1e-9;

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    ]
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= TOL * (1.0 + b.abs()),
        "{what}: {a} vs Pinocchio {b}"
    );
}

fn check(robot: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let fx: Value = serde_json::from_str(
        &std::fs::read_to_string(root.join(format!("fixtures/{robot}.json"))).unwrap(),
    )
    .unwrap();
    let model = Model::from_file(&root.join(format!("../../urdf/{robot}.urdf"))).unwrap();
    close(
        model.total_mass,
        fx["total_mass"].as_f64().unwrap(),
        "total mass",
    );
    let n = model.nq();
    let mut data = Data::new(&model);
    let mut jac = DMatrix::zeros(3, n);
    let cases = fx["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 25);
    for (c, case) in cases.iter().enumerate() {
        let mut q = vec![0.0; n];
        for (name, v) in case["q"].as_object().unwrap() {
            q[model.joint_index(name).unwrap()] = v.as_f64().unwrap();
        }
        model.forward(&q, &mut data);
        let com = vec3(&case["com"]);
        for k in 0..3 {
            close(data.com[k], com[k], &format!("{robot} case {c} com[{k}]"));
        }
        model.com_jacobian(&data, &mut jac);
        for (name, col) in case["com_jacobian"].as_object().unwrap() {
            let j = model.joint_index(name).unwrap();
            let want = vec3(col);
            for k in 0..3 {
                close(
                    jac[(k, j)],
                    want[k],
                    &format!("{robot} case {c} Jcom[{k}, {name}]"),
                );
            }
        }
        for (frame, f) in case["frames"].as_object().unwrap() {
            let b = model.body_index(frame).unwrap();
            let p = model.frame_jacobian(&data, b, &mut jac);
            let want = vec3(&f["translation"]);
            for k in 0..3 {
                close(
                    p[k],
                    want[k],
                    &format!("{robot} case {c} {frame} position[{k}]"),
                );
            }
            let rows: Vec<[f64; 3]> = f["rotation"].as_array().unwrap().iter().map(vec3).collect();
            let r_want = Matrix3::from_fn(|i, j| rows[i][j]);
            let r = data.placements[b].rotation.to_rotation_matrix();
            for i in 0..3 {
                for j in 0..3 {
                    close(
                        r[(i, j)],
                        r_want[(i, j)],
                        &format!("{robot} case {c} {frame} R[{i}{j}]"),
                    );
                }
            }
            for (name, col) in f["jacobian"].as_object().unwrap() {
                let j = model.joint_index(name).unwrap();
                let want = vec3(col);
                for k in 0..3 {
                    close(
                        jac[(k, j)],
                        want[k],
                        &format!("{robot} case {c} J_{frame}[{k}, {name}]"),
                    );
                }
            }
        }
    }
}

#[test]
fn test_chain_kinematics_equal_pinocchio() {
    check("test_chain");
}

#[test]
fn planar_model_kinematics_equal_pinocchio() {
    check("planar_biped");
}
