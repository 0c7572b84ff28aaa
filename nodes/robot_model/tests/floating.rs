//! The model on a floating base (free flyer) equal to Pinocchio's (fixtures/*_floating.json
//! from fixtures/make_fixtures.py, JointModelFreeFlyer at the root): frame placements and
//! LOCAL_WORLD_ALIGNED Jacobians, CoM and its Jacobian, gravity, RNEA, the mass matrix and
//! forward dynamics, base entries first in Pinocchio's order and frames, at seeded random
//! base poses and joint states. Tolerance 1e-9 relative to the magnitudes.

use nalgebra::DMatrix;
use robot_model::floating::{base_pose, BASE_DOF};
use robot_model::{Data, Model, Root};
use serde_json::Value;
use std::path::Path;

const TOL: f64 = 1e-9;
const BASE: [&str; 6] = [
    "base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz",
];

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= TOL * (1.0 + b.abs()),
        "{what}: {a} vs Pinocchio {b}"
    );
}

fn check(robot: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text =
        std::fs::read_to_string(root.join(format!("fixtures/{robot}_floating.json"))).unwrap();
    let fx: Value = serde_json::from_str(&text).unwrap();
    let model = Model::from_file(&root.join(format!("../../urdf/{robot}.urdf")))
        .unwrap()
        .with_root(Root::FreeFlyer);
    let n = model.nq();
    let nv = model.nv();
    assert_eq!(nv, n + BASE_DOF);
    // Our index of each degree of freedom name.
    let dof = |name: &str| -> usize {
        BASE.iter()
            .position(|b| *b == name)
            .unwrap_or_else(|| BASE_DOF + model.joint_index(name).unwrap())
    };
    let dofs: Vec<(String, usize)> = fx["cases"][0]["v"]
        .as_object()
        .unwrap()
        .keys()
        .map(|k| (k.clone(), dof(k)))
        .collect();
    assert_eq!(dofs.len(), nv, "{robot}: every velocity is in the fixture");
    let gen = |v: &Value| -> Vec<f64> {
        let mut out = vec![0.0; nv];
        for (name, i) in &dofs {
            out[*i] = v[name].as_f64().unwrap();
        }
        out
    };
    let mut data = Data::new(&model);
    let mut jac = DMatrix::zeros(3, nv);
    let mut m = DMatrix::zeros(nv, nv);
    let mut out = vec![0.0; nv];
    for (c, case) in fx["cases"].as_array().unwrap().iter().enumerate() {
        let b: Vec<f64> = case["base"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let base = base_pose(&[b[0], b[1], b[2], b[3], b[4], b[5], b[6]]).unwrap();
        let mut q = vec![0.0; n];
        for (name, v) in case["q"].as_object().unwrap() {
            q[model.joint_index(name).unwrap()] = v.as_f64().unwrap();
        }
        model.forward(&mut data, &base, &q).unwrap();
        for k in 0..3 {
            close(
                data.com[k],
                case["com"][k].as_f64().unwrap(),
                &format!("{robot} case {c} com[{k}]"),
            );
        }
        model.com_jacobian(&data, &mut jac).unwrap();
        for (name, i) in &dofs {
            for r in 0..3 {
                let want = case["com_jacobian"][name][r].as_f64().unwrap();
                close(
                    jac[(r, *i)],
                    want,
                    &format!("{robot} case {c} com_jacobian {name}[{r}]"),
                );
            }
        }
        for (frame, f) in case["frames"].as_object().unwrap() {
            let body = model.frame_index(frame).unwrap();
            let p = model.frame_jacobian(&data, body, &mut jac).unwrap();
            for r in 0..3 {
                close(
                    p[r],
                    f["translation"][r].as_f64().unwrap(),
                    &format!("{robot} case {c} {frame} position"),
                );
                for (name, i) in &dofs {
                    let want = f["jacobian"][name][r].as_f64().unwrap();
                    close(
                        jac[(r, *i)],
                        want,
                        &format!("{robot} case {c} {frame} jacobian {name}[{r}]"),
                    );
                }
            }
        }
        let g = 9.81;
        let compare = |what: &str, got: &[f64], want: &[f64]| {
            for (i, (a, b)) in got.iter().zip(want).enumerate() {
                close(*a, *b, &format!("{robot} case {c} {what}[{i}]"));
            }
        };
        model.gravity(&mut data, g, &mut out).unwrap();
        compare("gravity", &out, &gen(&case["gravity"]));
        let (v, a, tau) = (gen(&case["v"]), gen(&case["a"]), gen(&case["tau"]));
        model.rnea(&mut data, &v, &a, g, &mut out).unwrap();
        compare("rnea", &out, &gen(&case["rnea"]));
        model.mass_matrix(&mut data, &mut m).unwrap();
        for (r, i) in &dofs {
            for (col, j) in &dofs {
                let want = case["mass_matrix"][r][col].as_f64().unwrap();
                close(
                    m[(*i, *j)],
                    want,
                    &format!("{robot} case {c} M[{r}][{col}]"),
                );
            }
        }
        model
            .forward_dynamics(&mut data, &v, &tau, g, &mut out)
            .unwrap();
        compare("aba", &out, &gen(&case["aba"]));
    }
}

#[test]
fn gifu_biped_on_a_free_flyer_equals_pinocchio() {
    check("gifu_biped");
}

#[test]
fn cb_humanoid_on_a_free_flyer_equals_pinocchio() {
    check("cb_humanoid");
}

#[test]
fn mimic_chain_on_a_free_flyer_equals_pinocchio() {
    check("test_mimic");
}

/// The URDF declares the free flyer itself (a `floating` joint from a massless world link,
/// with an offset, turned origin): Pinocchio's URDF reading, the same numbers.
#[test]
fn urdf_floating_joint_equals_pinocchio() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let model = Model::from_file(&root.join("../../urdf/test_free_flyer.urdf")).unwrap();
    let j = model.floating_joint.as_ref().unwrap();
    assert_eq!(j.name, "root_free");
    assert!(
        model.frame_index("world").is_err(),
        "the world link is not part of the robot"
    );
    check("test_free_flyer");
}

/// A floating joint anywhere but from a massless root link is an error naming it.
#[test]
fn misplaced_floating_joints_are_errors() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("../../urdf/test_free_flyer.urdf")).unwrap();
    let heavy = text.replace(
        "<link name=\"world\"/>",
        "<link name=\"world\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>",
    );
    let mid = text.replace(
        "<joint name=\"j_y\" type=\"revolute\">",
        "<joint name=\"j_y\" type=\"floating\">",
    );
    assert_ne!(mid, text, "the test edits a joint that exists");
    let mid_only = mid.replace(
        "name=\"root_free\" type=\"floating\"",
        "name=\"root_free\" type=\"fixed\"",
    );
    for (urdf, joint, want) in [
        (heavy, "root_free", "has mass"),
        (mid, "root_free", "one of 2 floating joints"),
        (mid_only, "j_y", "is not the root link"),
    ] {
        let e = Model::from_str(&urdf).unwrap_err().to_string();
        assert!(e.contains(joint) && e.contains(want), "{e}");
    }
}

#[test]
fn a_bad_base_quaternion_is_an_error() {
    let e = base_pose(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5]).unwrap_err();
    assert!(e.to_string().contains("unit quaternion"), "{e}");
    assert!(base_pose(&[f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]).is_err());
}
