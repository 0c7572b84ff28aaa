//! What a viewer needs to see the robot (#26), on the planar Table 1 run: the state
//! estimator publishes `/robot_description`, `/tf_static` and `/tf` as robot_state_publisher
//! would, the recorder records them by default, the tree read back by independent readers
//! is the URDF's and matches the forward kinematics, and `report animate` draws it. The
//! Sec. 4.2 and Hyon push runs are checked the same way in ito_slope.rs and full_body.rs
//! (with the simulator's ground-truth tree).

use integration_tests::{animate, bin, check_robot_state, record_lockstep, root, venv_python};
use std::process::Command;

#[test]
fn the_table1_bag_carries_the_robot_and_report_animate_draws_it() {
    let (_keep, bag) = record_lockstep("config/ito2017_table1.yaml", &["sim_robot:duration:=1.0"]);
    // 100 Hz of the samples' stamps over 1 s: 0, 10, ..., 1000 ms.
    check_robot_state(&bag, "urdf/planar_biped.urdf", None, 101);
    let gif = animate(&bag, &["--every", "0.02", "--size", "600x300"]);
    println!("{gif}");
    assert_eq!(gif["size"], serde_json::json!([600, 300]));
    assert_eq!(gif["frames"], 51, "a frame every 20 ms of 0..1 s");
    assert!(gif["durations"].as_array().unwrap().iter().all(|d| d == 20));
    // The stick figure (foot and body, blue) is in every frame, in each view.
    let blue = gif["pixels"]["blue"].as_array().unwrap();
    assert!(blue.iter().all(|n| n.as_u64().unwrap() > 100), "{gif}");
    // No push acts in Table 1: nothing magenta.
    let magenta = gif["pixels"]["magenta"].as_array().unwrap();
    assert!(magenta.iter().all(|n| n == 0), "{gif}");

    // The planar simulator has no ground-truth tree: asked for it, a clear error, exit 2.
    let res = Command::new(bin("report"))
        .arg("animate")
        .arg(&bag)
        .args(["-o", "/dev/null", "--tree", "truth"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("no /tf of the ground truth"), "{stderr}");

    // A bag from elsewhere without any TF (written by Python rosbags): exit 2, named.
    let foreign = bag.parent().unwrap().join("foreign");
    let wrote = Command::new(venv_python())
        .arg(root().join("tests/python/write_bag.py"))
        .arg(&foreign)
        .arg("20")
        .status()
        .unwrap();
    assert!(wrote.success());
    let res = Command::new(bin("report"))
        .arg("animate")
        .arg(&foreign)
        .args(["-o", "/dev/null"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("foreign: no /tf of the estimate"),
        "{stderr}"
    );
}
