//! `Model::pendulum` equal to Pinocchio's (fixtures/gifu_biped_pendulum.json, written by
//! fixtures/make_fixtures.py): the Gifu biped's body above its two ankle pitches — mass,
//! CoM, the CoM's distance from the ankle axis and the inertia about it — upright and with
//! the legs swung; and the pivots it refuses, by name.

use nalgebra::Isometry3;
use robot_model::{Data, Model, ModelError};
use serde_json::Value;
use std::path::Path;

fn gifu() -> Model {
    Model::from_file(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../urdf/gifu_biped.urdf"))
        .unwrap()
}

#[test]
fn the_body_above_the_ankles_equals_pinocchios() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let f: Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("fixtures/gifu_biped_pendulum.json")).unwrap(),
    )
    .unwrap();
    let m = gifu();
    let pivots = ["l_ankle_pitch", "r_ankle_pitch"];
    assert_eq!(f["pivots"], serde_json::json!(pivots));
    let cases = f["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    for case in cases {
        let mut q = vec![0.0; m.nq()];
        for (j, v) in case["q"].as_object().unwrap() {
            q[m.joint_index(j).unwrap()] = v.as_f64().unwrap();
        }
        let mut data = Data::new(&m);
        m.forward(&mut data, &Isometry3::identity(), &q).unwrap();
        let p = m.pendulum(&data, &pivots).unwrap();
        let close = |a: f64, b: &Value, what: &str| {
            let b = b.as_f64().unwrap();
            assert!(
                (a - b).abs() <= 1e-9 * (1.0 + b.abs()),
                "{what} at {}: {a} vs Pinocchio {b}",
                case["q"]
            );
        };
        close(p.mass, &case["mass"], "mass");
        close(p.com_distance, &case["com_distance"], "com_distance");
        close(p.inertia, &case["inertia"], "inertia");
        for k in 0..3 {
            close(p.com[k], &case["com"][k], "com");
        }
    }
}

#[test]
fn pivots_that_are_not_one_axis_are_refused_by_name() {
    let m = gifu();
    let mut data = Data::new(&m);
    m.forward(&mut data, &Isometry3::identity(), &vec![0.0; m.nq()])
        .unwrap();
    let e = m
        .pendulum(&data, &["l_ankle_pitch", "l_hip_roll"])
        .unwrap_err();
    assert!(
        matches!(&e, ModelError::Pivot { joint, .. } if joint == "l_hip_roll"),
        "{e}"
    );
    assert!(e.to_string().contains("must share one axis"), "{e}");
    // Legs swung apart: the two ankles no longer on one line.
    let mut q = vec![0.0; m.nq()];
    q[m.joint_index("l_hip_pitch").unwrap()] = 0.2;
    m.forward(&mut data, &Isometry3::identity(), &q).unwrap();
    let e = m
        .pendulum(&data, &["l_ankle_pitch", "r_ankle_pitch"])
        .unwrap_err();
    assert!(e.to_string().contains("pivot `r_ankle_pitch`"), "{e}");
    let e = m.pendulum(&data, &["l_ankle"]).unwrap_err();
    assert_eq!(e, ModelError::UnknownJoint("l_ankle".into()));
    let e = m.pendulum(&data, &[]).unwrap_err();
    assert!(e.to_string().contains("no pivot joint given"), "{e}");
}
