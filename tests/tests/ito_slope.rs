//! Ito 2017 Sec. 4.2 over DDS: the real sim_robot (model: urdf, the Gifu biped on its 8
//! load cells, a 0.11 rad upward slope that flattens at 10 s within 1 s), cop_estimator,
//! state_estimator (floating base) and balance_controller (law: ankle_biped, law 20 in
//! both planes, K_d 0.001, K_p 20, K_f 90) in lockstep from config/ito2017_gifu_slope.yaml.
//! The CoM is brought over the foot centre on the slope and again on the flat, and the
//! ankle moves by the difference of the two standing postures of this model.

use integration_tests::{experiment, node_log, report_summary, Table};

/// The lean both hip pitches give, between standing with the CoM over the centre of the
/// soles on the 0.11 rad upward slope and on the flat, for urdf/gifu_biped.urdf: computed
/// from its kinematics by `standing_lean` in nodes/multibody_sim/tests/ito_biped.rs, which
/// asserts the same closed loop run in one process against it. (The paper's 0.156 rad is
/// its robot's geometry; this URDF's trunk stays parallel to the soles: see that file.)
const STANDING_CHANGE: f64 = 0.1909;

#[test]
fn on_the_flattening_slope_the_cop_returns_and_the_ankle_follows_the_posture() {
    let (code, out) = experiment("config/ito2017_gifu_slope.yaml", &[], true);
    let log = |n: &str| node_log(out.path(), n);
    assert_eq!(
        code,
        0,
        "experiment failed:\n{}\n{}",
        log("sim_robot"),
        log("balance_controller")
    );
    let csv = Table::read(&out.path().join("trajectory.csv"));
    assert_eq!(csv.len(), 20_001);
    assert!(
        csv.text("fell").iter().all(|f| *f == "false"),
        "the robot fell"
    );
    let (cx, lp, rp) = (
        csv.column("com_x"),
        csv.column("q_l_hip_pitch"),
        csv.column("q_r_hip_pitch"),
    );
    let lean = |k: usize| 0.5 * (lp[k] + rp[k]);
    // The feet stand at the board's pivot, x = 0.3 m, on the slope and on the flat.
    let off = |k: usize| cx[k] - 0.3;
    println!(
        "CoM ahead of the foot centre: {:.4} m at 2 s, {:.5} m at 10 s, {:.5} m at 20 s; lean {:.4} -> {:.4} rad",
        off(2000), off(10_000), off(20_000), lean(10_000), lean(20_000)
    );
    assert!(
        off(2000) < -0.02,
        "the set-up posture has the CoM behind the centre"
    );
    assert!(
        off(10_000).abs() < 5e-4 && off(20_000).abs() < 5e-4,
        "the CoM is not over the foot centre"
    );
    let change = lean(10_000) - lean(20_000);
    assert!(
        (change - STANDING_CHANGE).abs() < 0.03 * STANDING_CHANGE,
        "ankle change {change} rad vs {STANDING_CHANGE}"
    );
    // The report from the bag: its figures, a summary that agrees with the CSV, and the
    // measured CoP inside the 160 mm soles throughout, forward of the centre once the
    // board flattens (Fig. 9: the CoP runs ahead, then returns).
    let s = report_summary(out.path(), &["com", "cop", "contacts", "slope"]);
    let cy = csv.column("com_y");
    let excursion = (0..cx.len())
        .map(|k| (cx[k] - cx[0]).hypot(cy[k] - cy[0]))
        .fold(0.0, f64::max);
    assert!(
        (s["max_com_excursion"].as_f64().unwrap() - excursion).abs() < 1e-12,
        "{s} vs {excursion}"
    );
    assert_eq!(s["min_points_down"], 8, "{s}");
    let cop = &s["cop_x_range"];
    let (lo, hi) = (cop[0].as_f64().unwrap(), cop[1].as_f64().unwrap());
    assert!(lo > -0.08 && hi < 0.08, "CoP x {lo}..{hi} leaves the soles");
    assert!(hi > 0.01, "the CoP never ran forward: {lo}..{hi}");
}
