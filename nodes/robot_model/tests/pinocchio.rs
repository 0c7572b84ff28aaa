//! Kinematics equal to Pinocchio's (fixtures/*.json, written by fixtures/make_fixtures.py
//! with PyPI `pin`): every listed frame's world placement, the total mass, the CoM, the
//! CoM Jacobian, the generalised gravity, the mass matrix, RNEA, forward dynamics (ABA),
//! the joint limits and the translational frame Jacobians
//! (LOCAL_WORLD_ALIGNED) at 25 seeded
//! random configurations of a 5-joint 3D test chain (revolute about x, y, z and a skewed
//! axis, prismatic, rotated joint and inertial origins, a branch, fixed frames) and of
//! the planar model. Tolerance 1e-9 relative to the magnitudes (metres, ~1).

use nalgebra::{DMatrix, Isometry3};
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

fn close3(a: [f64; 3], b: [f64; 3], what: &str) {
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        close(*x, y, &format!("{what}[{k}]"));
    }
}

fn col_of(m: &DMatrix<f64>, j: usize) -> [f64; 3] {
    [m[(0, j)], m[(1, j)], m[(2, j)]]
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
    // Joint limits as Pinocchio reads the URDF's <limit> tags.
    for (name, want) in fx["limits"].as_object().unwrap() {
        let l = model.limits[model.joint_index(name).unwrap()];
        for (got, key) in [
            (l.lower, "lower"),
            (l.upper, "upper"),
            (l.effort, "effort"),
            (l.velocity, "velocity"),
        ] {
            close(
                got,
                want[key].as_f64().unwrap(),
                &format!("{robot} {name} {key}"),
            );
        }
    }
    let n = model.nq();
    let mut data = Data::new(&model);
    let mut jac = DMatrix::zeros(3, n);
    let cases = fx["cases"].as_array().unwrap();
    assert!(cases.len() >= 8, "{robot}: {} cases", cases.len());
    for (c, case) in cases.iter().enumerate() {
        let mut q = vec![0.0; n];
        for (name, v) in case["q"].as_object().unwrap() {
            q[model.joint_index(name).unwrap()] = v.as_f64().unwrap();
        }
        model
            .forward(&mut data, &Isometry3::identity(), &q)
            .unwrap();
        close3(
            data.com.into(),
            vec3(&case["com"]),
            &format!("{robot} case {c} com"),
        );
        let mut g = vec![0.0; n];
        model.gravity(&mut data, 9.81, &mut g).unwrap();
        for (name, v) in case["gravity"].as_object().unwrap() {
            let j = model.joint_index(name).unwrap();
            close(
                g[j],
                v.as_f64().unwrap(),
                &format!("{robot} case {c} g[{name}]"),
            );
        }
        let by_name = |key: &str| {
            let mut x = vec![0.0; n];
            for (name, v) in case[key].as_object().unwrap() {
                x[model.joint_index(name).unwrap()] = v.as_f64().unwrap();
            }
            x
        };
        let (v, a, tau_in) = (by_name("v"), by_name("a"), by_name("tau"));
        let mut tau = vec![0.0; n];
        model.rnea(&mut data, &v, &a, 9.81, &mut tau).unwrap();
        let want = by_name("rnea");
        for j in 0..n {
            close(
                tau[j],
                want[j],
                &format!("{robot} case {c} rnea[{}]", model.joint_names[j]),
            );
        }
        let mut qdd = vec![0.0; n];
        model
            .forward_dynamics(&mut data, &v, &tau_in, 9.81, &mut qdd)
            .unwrap();
        let want = by_name("aba");
        for j in 0..n {
            close(
                qdd[j],
                want[j],
                &format!("{robot} case {c} aba[{}]", model.joint_names[j]),
            );
        }
        let mut mm = DMatrix::zeros(n, n);
        model.mass_matrix(&mut data, &mut mm).unwrap();
        for (a, row) in case["mass_matrix"].as_object().unwrap() {
            for (b, v) in row.as_object().unwrap() {
                let (i, j) = (model.joint_index(a).unwrap(), model.joint_index(b).unwrap());
                close(
                    mm[(i, j)],
                    v.as_f64().unwrap(),
                    &format!("{robot} case {c} M[{a}, {b}]"),
                );
            }
        }
        model.com_jacobian(&data, &mut jac).unwrap();
        for (name, col) in case["com_jacobian"].as_object().unwrap() {
            let j = model.joint_index(name).unwrap();
            let what = format!("{robot} case {c} Jcom[{name}]");
            close3(col_of(&jac, j), vec3(col), &what);
        }
        for (frame, f) in case["frames"].as_object().unwrap() {
            let b = model.frame_index(frame).unwrap();
            let p = model.frame_jacobian(&data, b, &mut jac).unwrap();
            let what = format!("{robot} case {c} {frame}");
            close3(
                p.into(),
                vec3(&f["translation"]),
                &format!("{what} position"),
            );
            let rows: Vec<[f64; 3]> = f["rotation"].as_array().unwrap().iter().map(vec3).collect();
            let r = model
                .frame_placement(&data, b)
                .rotation
                .to_rotation_matrix();
            for (i, row) in rows.iter().enumerate() {
                let got = [r[(i, 0)], r[(i, 1)], r[(i, 2)]];
                close3(got, *row, &format!("{what} rotation row {i}"));
            }
            for (name, col) in f["jacobian"].as_object().unwrap() {
                let j = model.joint_index(name).unwrap();
                close3(col_of(&jac, j), vec3(col), &format!("{what} J[{name}]"));
            }
        }
    }
}

#[test]
fn test_chain_kinematics_equal_pinocchio() {
    check("test_chain");
}

#[test]
fn mimic_joints_equal_pinocchio() {
    // j_finger follows j_y (multiplier -0.7, offset 0.1): 5 configuration variables.
    check("test_mimic");
}

#[test]
fn gifu_biped_equals_pinocchio() {
    // Ito Sec. 4's robot: 4.12 kg, hips as variables, ankles coupled (mimic -1).
    check("gifu_biped");
}

#[test]
fn cb_humanoid_equals_pinocchio() {
    // A 22-joint, 94.5 kg humanoid like Hyon's CB.
    check("cb_humanoid");
}

#[test]
fn planar_model_kinematics_equal_pinocchio() {
    check("planar_biped");
}
