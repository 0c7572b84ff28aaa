//! The probe CLI on a real URDF: its JSON equals the Pinocchio fixture at a fixture
//! configuration, and bad input exits 2 naming the problem.

use serde_json::Value;
use std::path::Path;
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn probe(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_robot_probe"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The probe's JSON for `urdf` (under the repository's urdf/) at `case`'s joint values,
/// with `extra` arguments; it must exit 0.
fn probe_at(urdf: &str, case: &Value, extra: &[&str]) -> Value {
    let urdf = root().join("../../urdf").join(urdf);
    let q = q_arg(case);
    let mut args = vec![urdf.to_str().unwrap(), "--q", &q];
    args.extend(extra);
    let (code, out, err) = probe(&args);
    assert_eq!(code, Some(0), "{args:?}: {err}");
    serde_json::from_str(&out).unwrap()
}

/// Case `i` of the Pinocchio fixture `fixtures/<name>.json`.
fn fixture_case(name: &str, i: usize) -> Value {
    let fx: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join(format!("fixtures/{name}.json"))).unwrap(),
    )
    .unwrap();
    fx["cases"][i].clone()
}

/// The `--q` argument (`joint=value,...`) of a fixture case.
fn q_arg(case: &Value) -> String {
    let q: Vec<String> = case["q"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, v)| format!("{k}={}", v.as_f64().unwrap()))
        .collect();
    q.join(",")
}

/// The names in the probe output's list `key` (joint_order, velocity_order).
fn names<'a>(v: &'a Value, key: &str) -> Vec<&'a str> {
    v[key]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j.as_str().unwrap())
        .collect()
}

#[test]
fn probe_prints_what_pinocchio_computes() {
    let case = &fixture_case("test_chain", 3);
    let v = probe_at("test_chain.urdf", case, &["--frames", "tool,sensor"]);
    let order = names(&v, "joint_order");
    assert_probe_is_pinocchio(&v, case, &order, "tool", "sensor");
}

/// The probe's CoM, gravity torques, CoM Jacobian and the position of frame `at` and
/// Jacobian of frame `jac` equal the Pinocchio fixture `case` (to 1e-9 relative), in the
/// probe's velocity `order`; the mass matrix too where the probe printed one.
fn assert_probe_is_pinocchio(v: &Value, case: &Value, order: &[&str], at: &str, jac: &str) {
    let close = |a: &Value, b: &Value| {
        let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
        (a - b).abs() < 1e-9 * (1.0 + b.abs())
    };
    for k in 0..3 {
        assert!(close(&v["com"][k], &case["com"][k]), "com {v}");
        assert!(close(
            &v["frames"][at]["position"][k],
            &case["frames"][at]["translation"][k]
        ));
    }
    for (j, name) in order.iter().enumerate() {
        assert!(
            close(&v["gravity_torques"][j], &case["gravity"][name]),
            "g[{name}]"
        );
        for k in 0..3 {
            assert!(close(
                &v["com_jacobian"][k][j],
                &case["com_jacobian"][name][k]
            ));
            assert!(close(
                &v["frames"][jac]["jacobian"][k][j],
                &case["frames"][jac]["jacobian"][name][k]
            ));
        }
        if !case["mass_matrix"].is_null() {
            for (i, other) in order.iter().enumerate() {
                assert!(
                    close(&v["mass_matrix"][i][j], &case["mass_matrix"][other][name]),
                    "M[{other}][{name}]"
                );
            }
        }
    }
}

/// `--pendulum`: the Gifu biped above its ankle pitches, as Pinocchio computes it (the
/// fixture's swung-legs case), which is what the controller's `model.*` take.
#[test]
fn probe_prints_the_pendulum_above_the_ankles() {
    let f: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("fixtures/gifu_biped_pendulum.json")).unwrap(),
    )
    .unwrap();
    let case = &f["cases"][1];
    let v = probe_at(
        "gifu_biped.urdf",
        case,
        &["--pendulum", "l_ankle_pitch,r_ankle_pitch"],
    );
    for key in ["mass", "com_distance", "inertia"] {
        let (a, b) = (
            v["pendulum"][key].as_f64().unwrap(),
            case[key].as_f64().unwrap(),
        );
        assert!((a - b).abs() < 1e-9, "{key}: {a} vs Pinocchio {b}");
    }
}

/// With `--base` the Gifu biped floats: the probe's JSON equals Pinocchio's free-flyer
/// model (the floating fixture) at a fixture pose, base columns included.
#[test]
fn probe_with_a_floating_base_prints_what_pinocchio_computes() {
    let case = &fixture_case("gifu_biped_floating", 1);
    let base: Vec<String> = case["base"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap().to_string())
        .collect();
    let urdf = root().join("../../urdf/gifu_biped.urdf");
    let mut args = vec![
        urdf.to_str().unwrap().to_string(),
        "--q".into(),
        q_arg(case),
    ];
    args.push("--base".into());
    args.extend(base);
    args.extend(["--frames".to_string(), "l_foot".to_string()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, out, err) = probe(&args);
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let order = names(&v, "velocity_order");
    assert_eq!(order.len(), 6 + case["q"].as_object().unwrap().len());
    assert_eq!(
        order[..6],
        ["base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz"]
    );
    assert!(!case["mass_matrix"].is_null(), "the floating fixture has M");
    assert_probe_is_pinocchio(&v, case, &order, "l_foot", "l_foot");
}

#[test]
fn probe_refuses_bad_input_with_exit_2() {
    let urdf = root().join("../../urdf/test_chain.urdf");
    let u = urdf.to_str().unwrap();
    let bad = std::env::temp_dir().join("robot_probe_bad.urdf");
    std::fs::write(&bad, "<robot name=\"x\"><link name=\"a\"/><joint name=\"j\" type=\"revolute\"><parent link=\"nope\"/><child link=\"a\"/><axis xyz=\"0 0 1\"/><limit lower=\"0\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint></robot>").unwrap();
    let mimic = std::env::temp_dir().join("robot_probe_mimic.urdf");
    let text = std::fs::read_to_string(root().join("../../urdf/test_mimic.urdf"))
        .unwrap()
        .replace("<mimic joint=\"j_y\"", "<mimic joint=\"j_nope\"");
    std::fs::write(&mimic, text).unwrap();
    let limits = std::env::temp_dir().join("robot_probe_limits.urdf");
    let text = std::fs::read_to_string(&urdf).unwrap().replacen(
        "lower=\"-3\" upper=\"3\"",
        "lower=\"3\" upper=\"-3\"",
        1,
    );
    std::fs::write(&limits, text).unwrap();
    for (args, want) in [
        (vec![limits.to_str().unwrap()], "limit lower 3 upper -3"),
        (
            vec![mimic.to_str().unwrap()],
            "joint `j_finger`: mimics `j_nope`, which is not a joint of this URDF",
        ),
        (vec![u, "--q", "j_knee=0.1"], "j_knee"),
        (vec![u, "--q", "j_z=abc"], "not a finite number"),
        (vec![u, "--frames", "hand"], "hand"),
        (
            vec![u, "--pendulum", "j_nope"],
            "--pendulum: unknown joint `j_nope`",
        ),
        (
            vec![u, "--base", "0", "0", "1", "0", "0", "0", "2"],
            "unit quaternion",
        ),
        (
            vec![u, "--base", "0", "0", "nan", "0", "0", "0", "1"],
            "--base",
        ),
        (vec![bad.to_str().unwrap()], "nope"),
        (vec!["/nonexistent.urdf"], "nonexistent"),
    ] {
        let (code, _, err) = probe(&args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: `{want}` not in {err}");
    }
}
