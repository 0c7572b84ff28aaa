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

#[test]
fn ito_sec3_writes_every_figure_and_the_statement_table() {
    let out = tempfile::tempdir().unwrap();
    let res = Command::new(bin("report"))
        .args(["ito-sec3", "-o"])
        .arg(out.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&res.stdout);
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    assert!(stdout.contains("I identified from Fig. 4"), "{stdout}");
    for plant in [
        "point_mass_pinned",
        "point_mass_free",
        "identified_pinned",
        "identified_free",
    ] {
        for fig in 4..=9 {
            for ext in ["png", "svg"] {
                let f = out.path().join(plant).join(format!("fig{fig}.{ext}"));
                let size = std::fs::metadata(&f).map(|m| m.len()).unwrap_or(0);
                assert!(size > 10_000, "{} has {size} bytes", f.display());
            }
        }
    }
    // One row per statement (the header, the rule and 17 rows), four verdicts in each.
    let table = std::fs::read_to_string(out.path().join("claims.md")).unwrap();
    let rows: Vec<&str> = table.lines().collect();
    assert_eq!(rows.len(), 2 + 17, "{table}");
    for r in &rows[2..] {
        assert_eq!(
            r.matches(" ✓ ").count() + r.matches(" ✗ ").count(),
            4,
            "{r}"
        );
    }
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("sec3.json")).unwrap())
            .unwrap();
    let i = json["identification"]["inertia"].as_f64().unwrap();
    assert!((i - 0.1269).abs() < 5e-4, "{i}");
    assert_eq!(json["settings"].as_array().unwrap().len(), 4);
}
