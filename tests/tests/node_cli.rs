//! Smoke tests of real node binaries: a parameter file and what the node reports, --help,
//! and bad input that must exit 2 with a message naming the problem.

use integration_tests::{bin, domain_id, root, Spawned};
use std::io::Write;
use std::process::Command;

fn run(name: &str, args: &[&str]) -> (i32, String, String) {
    run_on(domain_id(), name, args)
}

/// `name` with `args` on ROS domain `domain`: exit code, stdout, stderr.
fn run_on(domain: u16, name: &str, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(bin(name))
        .args(args)
        .current_dir(root())
        .env("ROS_DOMAIN_ID", domain.to_string())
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
    let domain = domain_id();
    let (code, _, err) = run_on(
        domain,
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
    assert!(err.contains(&format!("on domain {domain}")), "{err}");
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
        (
            [
                "-p",
                "gain_design.method:=lqr",
                "-p",
                "gain_design.state_weights:=[1.0,2.0]",
            ]
            .map(String::from)
            .to_vec(),
            "gain_design.state_weights has 2 values: expected 3",
        ),
        (
            ["-p", "gain_design.method:=lqr", "-p", "law:=full_body"]
                .map(String::from)
                .to_vec(),
            "law full_body has none",
        ),
        (
            [
                "-p",
                "gain_design.method:=lqr",
                "-p",
                "model.com_distance:=0.0",
            ]
            .map(String::from)
            .to_vec(),
            "gain design: com_distance = 0, expected a finite value > 0",
        ),
        (
            [
                "-p",
                "model.urdf:=/nonexistent.urdf",
                "-p",
                "model.pivots:=[a]",
            ]
            .map(String::from)
            .to_vec(),
            "model.urdf: /nonexistent.urdf",
        ),
        (
            ["-p", "model.urdf:=urdf/gifu_biped.urdf"]
                .map(String::from)
                .to_vec(),
            "model.pivots is empty",
        ),
        (
            [
                "-p",
                "model.urdf:=urdf/gifu_biped.urdf",
                "-p",
                "model.pivots:=[l_ankle_pitch,l_hip_roll]",
            ]
            .map(String::from)
            .to_vec(),
            "pendulum pivot `l_hip_roll`",
        ),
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
    let mut child = Spawned::new(
        Command::new(bin("cop_estimator"))
            .current_dir(root())
            .env("ROS_DOMAIN_ID", domain_id().to_string())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap(),
    );
    std::thread::sleep(std::time::Duration::from_millis(500));
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(0));
}

/// The floating-base modes refuse what they cannot use, naming it: the simulator's URDF,
/// contact frames, pushes and slope keys; the full-body law without a mass; the biped
/// ankle law without its joints; the estimator's feet.
#[test]
fn floating_base_modes_exit_2_naming_the_problem() {
    let hyon = root().join("config/hyon2007_push.yaml");
    let hyon = hyon.to_str().unwrap();
    let cases: Vec<(&str, Vec<&str>, &str)> = vec![
        (
            "sim_robot",
            vec!["-p", "urdf.file:=/nope.urdf"],
            "urdf.file",
        ),
        (
            "sim_robot",
            vec!["-p", "urdf.contact_frames:=[l_sole_heel_in,toe_x]"],
            "urdf.contact_frames: unknown link or frame `toe_x`",
        ),
        (
            "sim_robot",
            vec!["-p", "pushes.forces:=[1.0,2.0]"],
            "expected 3 force values, a start and a duration per frame",
        ),
        (
            "sim_robot",
            vec!["-p", "ground.times:=[1.0,2.0]", "-p", "ground.pitch:=[0.1]"],
            "ground.times has 2 entries, ground.pitch 1",
        ),
        (
            "sim_robot",
            vec![
                "-p",
                "ground.times:=[2.0,1.0]",
                "-p",
                "ground.pitch:=[0.1,0.0]",
            ],
            "expected increasing times",
        ),
        (
            "sim_robot",
            vec!["-p", "ground.blocks:=[0.0,0.1,0.0,0.1]"],
            "ground.blocks has 4 values",
        ),
        (
            "sim_robot",
            vec!["-p", "ground.blocks:=[0.1,0.0,0.0,0.1,0.04]"],
            "ground block 0",
        ),
        (
            "sim_robot",
            vec!["-p", "urdf.imu_frame:=l_foot"],
            "not rigidly attached to the root link",
        ),
        (
            "balance_controller",
            vec!["-p", "full_body.mass:=0.0"],
            "full_body.mass is 0",
        ),
        (
            "balance_controller",
            vec!["-p", "law:=ankle_biped"],
            "ankle_biped.pitch_joints",
        ),
        (
            "balance_controller",
            vec!["-p", "law:=ankle_biped", "-p", "inputs:=sensors"],
            "inputs: sensors is not available with law: ankle_biped",
        ),
        (
            "balance_controller",
            vec![
                "-p",
                "full_body.swing.joints:=[waist_pitch, waist_yaw]",
                "-p",
                "full_body.swing.amplitudes:=[0.3]",
            ],
            "full_body.swing.joints has 2 names, full_body.swing.amplitudes 1 values",
        ),
        (
            "state_estimator",
            vec!["-p", "feet.frames:=[l_foot]"],
            "feet.names has 2 entries and feet.frames 1",
        ),
        (
            "state_estimator",
            vec![
                "-p",
                "contact_feet:=[left,middle,left,left,right,right,right,right]",
            ],
            "contact_feet: `middle` is not one of feet.names",
        ),
        // The estimators composed into the controller (inputs: sensors) are checked as
        // the nodes check them, from their own sections of the same file, and named so.
        (
            "balance_controller",
            vec!["-p", "inputs:=sensors", "-p", "state_estimator:base:=fixed"],
            "the composed state_estimator has base: fixed",
        ),
        (
            "balance_controller",
            vec![
                "-p",
                "inputs:=sensors",
                "-p",
                "state_estimator:feet.frames:=[l_foot]",
            ],
            "the composed state_estimator: feet.names has 2 entries and feet.frames 1",
        ),
        (
            "balance_controller",
            vec![
                "-p",
                "inputs:=sensors",
                "-p",
                "cop_estimator:cells.x:=[0.1]",
            ],
            "the composed cop_estimator: cells.x has 1 entries but cells.names has 8",
        ),
        (
            "balance_controller",
            vec!["-p", "inputs:=sensors", "-p", "state_estimator:sync:=later"],
            "the composed state_estimator: ",
        ),
    ];
    for (node, extra, want) in cases {
        let mut args = vec!["--ros-args", "--params-file", hyon];
        args.extend(extra.iter().copied());
        let (code, _, err) = run(node, &args);
        assert_eq!(code, 2, "{node} {extra:?}: {err}");
        assert!(
            err.contains(want),
            "{node} {extra:?}: `{want}` not in\n{err}"
        );
    }
}
