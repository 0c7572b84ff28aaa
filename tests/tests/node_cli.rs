//! Smoke tests of real node binaries: a parameter file and what the node reports, --help,
//! and bad input that must exit 2 with a message naming the problem.

use integration_tests::{bin, root};
use std::io::Write;
use std::process::Command;

fn run(name: &str, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(bin(name))
        .args(args)
        .current_dir(root())
        .env("ROS_DOMAIN_ID", "199")
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn yaml(text: &str) -> tempfile::NamedTempFile {
    let mut f = tempfile::Builder::new().suffix(".yaml").tempfile().unwrap();
    f.write_all(text.as_bytes()).unwrap();
    f
}

#[test]
fn help_lists_parameters_with_type_default_range_and_meaning() {
    let (code, out, _) = run("balance_controller", &["--help"]);
    assert_eq!(code, 0);
    for want in [
        "kf",
        "double",
        "0.075",
        "[0, 100000]",
        "Integral gain",
        "gravity_compensation_offset",
        "--domain-id",
    ] {
        assert!(out.contains(want), "--help lacks `{want}`:\n{out}");
    }
}

#[test]
fn sim_with_a_parameter_file_reports_what_it_loaded() {
    // A short lockstep run with no controller: the simulator reports its configuration
    // from the file (and the -p override), then gives up the handshake with a clear error.
    let f = yaml("sim_robot:\n  ros__parameters:\n    duration: 2.5\n    disturbance: {kind: slope, angle: 0.2}\n");
    let path = f.path().display().to_string();
    let (code, _, err) = run(
        "sim_robot",
        &[
            "--ros-args",
            "--params-file",
            &path,
            "-p",
            "handshake_timeout:=0.3",
        ],
    );
    assert!(
        err.contains("lockstep mode, dt 0.001 s, 2500 steps"),
        "{err}"
    );
    assert!(err.contains("Slope { angle: 0.2 }"), "{err}");
    assert!(err.contains("on domain 199"), "{err}");
    assert_eq!(code, 1, "no controller answered: {err}");
    assert!(err.contains("handshake_timeout = 0.3 s"), "{err}");
}

#[test]
fn bad_parameters_exit_2_naming_the_problem() {
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["-p".into(), "kff:=0.1".into()],
            "unknown parameter `kff` (from command line -p); did you mean `kf`?",
        ),
        (
            vec!["-p".into(), "kp:=-1.0".into()],
            "parameter `kp` (from command line -p): value -1.0 is out of range",
        ),
        (
            vec!["-p".into(), "feedback:=pid".into()],
            "one of force_difference | cop",
        ),
        (
            vec!["-p".into(), "gravity_compensation:=3".into()],
            "expected bool",
        ),
        (vec!["--bogus".into()], "unknown ROS argument `--bogus`"),
    ];
    for (extra, want) in cases {
        let mut args = vec!["--ros-args".to_string()];
        args.extend(extra);
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, _, err) = run("balance_controller", &a);
        assert_eq!(code, 2, "{a:?}: {err}");
        assert!(err.contains(want), "{a:?}: `{want}` not in\n{err}");
    }
    let f = yaml("balance_controller:\n  ros__parameters:\n    kd: [1.0\n");
    let path = f.path().display().to_string();
    let (code, _, err) = run(
        "balance_controller",
        &["--ros-args", "--params-file", &path],
    );
    assert_eq!(code, 2);
    assert!(
        err.contains(&format!("{path}:")) && err.contains("malformed YAML"),
        "{err}"
    );
    let f = yaml("balance_controller:\n  ros__parameters:\n    kp: 6\n    torque_limit: 1\n");
    let path = f.path().display().to_string();
    let (code, _, err) = run(
        "balance_controller",
        &[
            "--ros-args",
            "--params-file",
            &path,
            "-p",
            "kd:=1.5",
            "--",
            "--ros-args",
            "-p",
            "kd:=abc",
        ],
    );
    assert_eq!(code, 2, "a string for a double: {err}");
    assert!(
        err.contains("`kd`") && err.contains("'abc'") && err.contains("expected double"),
        "{err}"
    );
}

#[test]
fn bad_files_and_arrays_exit_2() {
    let (code, _, err) = run(
        "state_estimator",
        &["--ros-args", "-p", "urdf_file:=/no/such.urdf"],
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("/no/such.urdf"), "{err}");
    let (code, _, err) = run(
        "state_estimator",
        &["--ros-args", "-p", "contact_frames:=[heel_contact, nose]"],
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("unknown link or frame `nose`"), "{err}");
    let (code, _, err) = run("cop_estimator", &["--ros-args", "-p", "cells.x:=[0.0]"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("cells.x has 1 entries but cells.names has 2"),
        "{err}"
    );
    let (code, _, err) = run(
        "sim_robot",
        &["--ros-args", "-p", "disturbance.profile_times:=[1.0, 2.0]"],
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("disturbance.profile_values has 0"), "{err}");
    let (code, _, err) = run("sim_robot", &["--domain-id", "300"]);
    assert_eq!(code, 2, "{err}");
    let out = Command::new(bin("sim_robot"))
        .env("ROS_DOMAIN_ID", "x1")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("ROS_DOMAIN_ID=`x1`"));
}

#[test]
fn sigterm_stops_a_node_cleanly() {
    let mut child = Command::new(bin("cop_estimator"))
        .current_dir(root())
        .env("ROS_DOMAIN_ID", "198")
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(500));
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(0));
}
