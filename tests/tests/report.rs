//! The `report` tool end to end: a parameter sweep runs real experiments (recorded bags)
//! and overlays them; bad input exits 2 naming the problem.

use integration_tests::{bin, domain_id, root};
use serde_json::Value;
use std::process::Command;

#[test]
fn sweep_runs_each_value_shows_progress_and_overlays_the_runs() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().join("sweep");
    let res = Command::new(bin("report"))
        .args([
            "sweep",
            "config/ito2017_table1.yaml",
            "-o",
            dir.to_str().unwrap(),
        ])
        .args(["--param", "balance_controller:kf", "--values", "0,0.075"])
        .args(["-p", "sim_robot:duration:=2.0"])
        .current_dir(root())
        .env("BALANCE_BIN_DIR", root().join("target/release"))
        .env("ROS_DOMAIN_ID", domain_id().to_string())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&res.stderr);
    assert!(res.status.success(), "{stderr}");
    assert!(stderr.contains("[1/2] kf=0 ... completed"), "{stderr}");
    assert!(stderr.contains("[2/2] kf=0.075 ... completed"), "{stderr}");
    assert!(stderr.contains("ETA"), "{stderr}");
    let sums: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(sums.as_array().unwrap().len(), 2);
    assert_eq!(sums[0]["label"], "kf=0");
    // Without the integral term the slope is not compensated (θ goes uphill, Fig. 4);
    // with Table 1's K_f the body leans back toward −α.
    let th0 = sums[0]["final_theta"].as_f64().unwrap();
    let th1 = sums[1]["final_theta"].as_f64().unwrap();
    assert!(th0 > 0.05 && th1 < -0.05, "{th0} {th1}");
    // One overlay: both runs in each figure's legend.
    let svg = std::fs::read_to_string(dir.join("theta.svg")).unwrap();
    let texts: Vec<&str> = svg.lines().map(str::trim).collect();
    assert!(
        texts.contains(&"kf=0") && texts.contains(&"kf=0.075"),
        "legend lacks a run"
    );
    assert!(dir.join("kf=0/bag/metadata.yaml").exists());
}

#[test]
fn report_on_a_non_bag_exits_2_naming_it() {
    let out = tempfile::tempdir().unwrap();
    let res = Command::new(bin("report"))
        .args(["figures", out.path().to_str().unwrap(), "-o"])
        .arg(out.path().join("r"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("metadata.yaml"), "{stderr}");
}
