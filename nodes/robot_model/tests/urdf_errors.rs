//! Every kind of bad URDF is an error naming the link or joint at fault, and the joint
//! kinds the model reads (continuous: unbounded limits) are read.

use robot_model::{Model, ModelError};

const INERTIA: &str = r#"<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#;

fn link(name: &str) -> String {
    format!(r#"<link name="{name}">{INERTIA}</link>"#)
}

fn joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="5" velocity="2"/></joint>"#
    )
}

fn robot(parts: &[String]) -> String {
    format!(r#"<robot name="r">{}</robot>"#, parts.concat())
}

fn err(text: &str) -> ModelError {
    Model::from_str(text).unwrap_err()
}

#[test]
fn bad_trees_name_the_link() {
    let two_roots = robot(&[
        link("a"),
        link("b"),
        link("c"),
        joint("j", "revolute", "a", "c"),
    ]);
    assert!(
        matches!(err(&two_roots), ModelError::Roots(2, ref names) if names.contains('a') && names.contains('b'))
    );
    let cycle = robot(&[
        link("a"),
        link("b"),
        link("c"),
        joint("j1", "revolute", "a", "b"),
        joint("j2", "revolute", "b", "c"),
        joint("j3", "revolute", "c", "a"),
    ]);
    assert!(
        matches!(err(&cycle), ModelError::Cycle(_)),
        "{}",
        err(&cycle)
    );
    let two_parents = robot(&[
        link("a"),
        link("b"),
        link("c"),
        joint("j1", "revolute", "a", "c"),
        joint("j2", "revolute", "b", "c"),
    ]);
    assert_eq!(err(&two_parents), ModelError::TwoParents("c".into()));
    let unknown_child = robot(&[link("a"), joint("j", "revolute", "a", "nope")]);
    assert!(err(&unknown_child).to_string().contains("`nope`"));
}

#[test]
fn bad_inertias_name_the_link() {
    let with = |inertia: &str| {
        robot(&[
            link("a"),
            format!(
                r#"<link name="b"><inertial><mass value="1"/><inertia {inertia}/></inertial></link>"#
            ),
            joint("j", "revolute", "a", "b"),
        ])
    };
    // Not positive definite; positive but against the triangle inequality (Ixx > Iyy + Izz).
    for bad in [
        r#"ixx="-0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1""#,
        r#"ixx="1.0" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1""#,
    ] {
        assert_eq!(
            err(&with(bad)),
            ModelError::Inertia { link: "b".into() },
            "{bad}"
        );
    }
    let massless_with_inertia = with(r#"ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1""#)
        .replace(
            r#"<link name="b"><inertial><mass value="1"/>"#,
            r#"<link name="b"><inertial><mass value="0"/>"#,
        );
    assert!(
        matches!(err(&massless_with_inertia), ModelError::Mass { ref link, .. } if link == "b")
    );
}

#[test]
fn unsupported_joint_types_and_bad_axes_name_the_joint() {
    for kind in ["planar", "spherical"] {
        let text = robot(&[link("a"), link("b"), joint("jj", kind, "a", "b")]);
        match err(&text) {
            ModelError::JointType { joint, .. } => assert_eq!(joint, "jj"),
            other => panic!("{kind}: {other}"),
        }
    }
    let zero_axis = robot(&[link("a"), link("b"), joint("jj", "revolute", "a", "b")])
        .replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 0"/>"#);
    assert!(matches!(err(&zero_axis), ModelError::Axis { ref joint, .. } if joint == "jj"));
}

#[test]
fn continuous_joints_are_unbounded_revolute_joints() {
    let text = robot(&[link("a"), link("b"), joint("spin", "continuous", "a", "b")]);
    let m = Model::from_str(&text).unwrap();
    assert_eq!(m.joint_names, ["spin"]);
    let l = m.limits[0];
    assert!(l.lower == f64::NEG_INFINITY && l.upper == f64::INFINITY);
    assert_eq!((l.effort, l.velocity), (5.0, 2.0));
}
