//! Ito 2017 Sec. 4.2 over DDS: the real sim_robot (model: urdf, the Gifu biped on its 8
//! load cells, a 0.11 rad upward slope that flattens at 10 s within 1 s), cop_estimator,
//! state_estimator (floating base) and balance_controller (law: ankle_biped, law 20 in
//! both planes, K_d 0.001, K_p 20, K_f 90) in lockstep from config/ito2017_gifu_slope.yaml.
//! The CoM is brought over the foot centre on the slope and again on the flat, and the
//! ankle moves by the difference of the two standing postures of this model.

use integration_tests::{
    animate, check_reference, check_robot_state, experiment, node_log, read_bag, report_summary,
    root, Table,
};

/// The lean both ankle pitches give (hips straight), between standing with the CoM over the
/// centre of the soles on the 0.11 rad upward slope and on the flat, for
/// urdf/gifu_biped.urdf: computed from its kinematics by `standing_lean` in
/// nodes/multibody_sim/tests/ito_biped.rs, which asserts the same closed loop run in one
/// process against it. The paper expected 0.156 rad (the slope corrected for the 65 mm
/// ankle height) and measured 0.161.
const STANDING_CHANGE: f64 = 0.1556;

#[test]
fn on_the_flattening_slope_the_cop_returns_and_the_ankle_follows_the_posture() {
    let (code, out) = experiment("config/ito2017_gifu_slope.yaml", &[], true);
    let log = |n: &str| node_log(out.path(), n);
    assert_eq!(
        code,
        0,
        "experiment failed:\n{}\n{}\n{}\n{}",
        log("sim_robot"),
        log("balance_controller"),
        log("state_estimator"),
        log("cop_estimator")
    );
    let csv = Table::read(&out.path().join("trajectory.csv"));
    assert_eq!(csv.len(), 20_001);
    // The run equals the one recorded before the laws moved behind `Controller::update`
    // (issue #23): bit for bit on the recording machine, within the stated tolerance on any.
    check_reference(
        &out.path().join("trajectory.csv"),
        "ito2017_gifu_slope",
        100,
        &["command_latency_us"],
    );
    // What a viewer draws (#26): the estimate's and the ground truth's TF trees, 100 Hz
    // over the 20 s, against the forward kinematics.
    check_robot_state(
        &out.path().join("bag"),
        "urdf/gifu_biped.urdf",
        Some(&out.path().join("trajectory.csv")),
        2001,
    );
    // Its animation while the board flattens: the robot (blue) and its support polygon
    // (green) in every frame, and no push (magenta).
    let gif = animate(
        &out.path().join("bag"),
        &["--start", "4.0", "--end", "5.0", "--every", "0.1"],
    );
    assert_eq!(gif["frames"], 11, "{gif}");
    for colour in ["blue", "green"] {
        let px = gif["pixels"][colour].as_array().unwrap();
        assert!(
            px.iter().all(|n| n.as_u64().unwrap() > 100),
            "{colour}: {gif}"
        );
    }
    let magenta = gif["pixels"]["magenta"].as_array().unwrap();
    assert!(magenta.iter().all(|n| n == 0), "{gif}");
    assert!(
        csv.text("fell").iter().all(|f| *f == "false"),
        "the robot fell"
    );
    let (cx, lp, rp) = (
        csv.column("com_x"),
        csv.column("q_l_ankle_pitch"),
        csv.column("q_r_ankle_pitch"),
    );
    // The lean toward the toes is minus the ankle pitch.
    let lean = |k: usize| -0.5 * (lp[k] + rp[k]);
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
    assert!(
        (change - 0.156).abs() < 5e-3,
        "ankle change {change} rad vs the paper's 0.156"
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

/// Sec. 4.3's pair of runs on the Sec. 4.2 set-up with the parameter files `layers`
/// (paths from the repository root), gravity compensation on and off, side by side on two
/// cores: for each, the report summary, the run's directory and the controller's log.
fn with_and_without_gravity_compensation(
    layers: &[&str],
) -> [(serde_json::Value, tempfile::TempDir, String); 2] {
    let run = |on: &str| {
        let gc = format!("balance_controller:gravity_compensation:={on}");
        let mut args: Vec<String> = layers
            .iter()
            .flat_map(|l| {
                [
                    "--params-file".to_string(),
                    root().join(l).display().to_string(),
                ]
            })
            .collect();
        args.extend(["-p".to_string(), gc.clone()]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, out) = experiment("config/ito2017_gifu_slope.yaml", &args, true);
        assert_eq!(code, 0, "{gc}: {}", node_log(out.path(), "sim_robot"));
        let ctl = node_log(out.path(), "balance_controller");
        assert!(
            ctl.contains(&format!("gravity compensation {on}")),
            "{gc} did not reach the controller:\n{ctl}"
        );
        let s = report_summary(out.path(), &["com", "cop", "contacts", "slope"]);
        (s, out, ctl)
    };
    std::thread::scope(|sc| {
        let w = sc.spawn(|| run("true"));
        let n = sc.spawn(|| run("false"));
        [w.join().unwrap(), n.join().unwrap()]
    })
}

/// Sec. 4.3 (Figs. 12–13) over DDS, config/ito2017_sec43_5deg.yaml on the Sec. 4.2 set-up:
/// the 5° slope flattened at 10 s, K_d 0.2, K_p 28.2, K_f 0.18 (eq. 2). With gravity
/// compensation the flattening moves the CoP forward and it settles at the foot centre
/// (as in one process, multibody_sim/tests/ito_biped.rs). Without it the paper's robot
/// oscillated near the foot edge; this model does not (its joint friction is fixed at
/// 0.3 N m s/rad for every run, not identified): that run is printed and must only stay
/// up. (With the gains the paper's design gives this robot, it swings past the centre:
/// the next test.)
#[test]
fn sec_4_3_with_gravity_compensation_the_cop_settles_after_the_5_degree_slope() {
    let [(with, with_out, ctl), (without, _b, _)] =
        with_and_without_gravity_compensation(&["config/ito2017_sec43_5deg.yaml"]);
    assert!(
        ctl.contains("K_d 0.2 K_p 28.2 K_f 0.18 (force_difference)"),
        "the layered parameters did not reach the controller:\n{ctl}"
    );
    let range =
        |s: &serde_json::Value, k: &str| (s[k][0].as_f64().unwrap(), s[k][1].as_f64().unwrap());
    let (w_lo, w_hi) = range(&with, "cop_x_range");
    let (w_end_lo, w_end_hi) = range(&with, "cop_x_last_second");
    let (n_lo, n_hi) = range(&without, "cop_x_range");
    let (n_end_lo, n_end_hi) = range(&without, "cop_x_last_second");
    println!(
        "Sec. 4.3 over DDS: with gravity compensation CoP {w_lo:.4}..{w_hi:.4} m, last second {w_end_lo:.5}..{w_end_hi:.5} m; without {n_lo:.4}..{n_hi:.4} m, last second {n_end_lo:.5}..{n_end_hi:.5} m (the foot's edge: 0.08 m)"
    );
    assert_eq!(with["fell"], false);
    assert_eq!(without["fell"], false);
    // The biped law's status: its own latency and compute time, and the loop's end to end.
    let (_, misses) =
        integration_tests::check_end_to_end(&read_bag(&with_out.path().join("bag")), 20_001);
    assert_eq!(misses, 0, "lockstep waits for every command");
    assert!(w_hi > 0.01, "the flattening did not move the CoP: {with}");
    assert!(
        w_end_lo.abs() < 2e-3 && w_end_hi.abs() < 2e-3,
        "with gravity compensation the CoP has not settled at the centre: {with}"
    );
}

/// Sec. 4.3 by the paper's method over DDS: config/ito2017_sec43_designed.yaml on the 5°
/// slope has the controller design its gains at start-up (`gain_design.method: lqr`, the
/// paper's weights, the URDF's pendulum and the ankles' simulated friction), as
/// multibody_sim/tests/ito_biped.rs does in one process. With gravity compensation the
/// CoP comes back from the flattening without passing the centre (eq. 25: ζ 0.98);
/// without it, it swings past (ζ 0.48: a pole pair overshoots by 18 %). The bounds are
/// those of the in-process test.
#[test]
fn sec_4_3_with_gains_designed_for_this_robot_the_cop_swings_past_the_centre_only_without_gravity_compensation(
) {
    let [(with, _a, ctl), (without, _b, _)] = with_and_without_gravity_compensation(&[
        "config/ito2017_sec43_5deg.yaml",
        "config/ito2017_sec43_designed.yaml",
    ]);
    let design = ctl
        .lines()
        .find_map(|l| l.split_once("gain design (LQR").map(|(_, d)| d.to_string()))
        .unwrap_or_else(|| panic!("no gain design in the log:\n{ctl}"));
    assert!(design.contains("K_f 0.1826 (force_difference)"), "{design}");
    assert!(
        ctl.contains("model from urdf/gifu_biped.urdf: the body above [\"l_ankle_pitch\", \"r_ankle_pitch\"] weighs 3.6020 kg, its CoM 0.16874 m from their axis, I 0.11502 kg m^2"),
        "the controller did not take its pendulum from the URDF:\n{ctl}"
    );
    let after = |s: &serde_json::Value| {
        let r = &s["cop_x_after_slope_settled"];
        (-r[0].as_f64().unwrap(), r[1].as_f64().unwrap())
    };
    let ((w_past, w_peak), (n_past, n_peak)) = (after(&with), after(&without));
    println!(
        "Sec. 4.3 with designed gains over DDS ({design}): after the flattening the CoP peaks at {w_peak:.4} m and swings {w_past:.5} m past the centre with gravity compensation, {n_peak:.4} m and {n_past:.5} m without"
    );
    let settled = with["slope_settled_at"].as_f64().unwrap_or(f64::NAN);
    assert!((11.0..11.01).contains(&settled), "{with}");
    for s in [&with, &without] {
        assert_eq!(s["fell"], false, "{s}");
        let end = &s["cop_x_last_second"];
        assert!(
            end[0].as_f64().unwrap().abs() < 2e-3 && end[1].as_f64().unwrap().abs() < 2e-3,
            "the CoP has not settled: {s}"
        );
    }
    assert!(w_peak > 0.01 && n_peak > 0.01, "{w_peak} {n_peak}");
    assert!(w_past < 0.01 * w_peak, "with: {w_past} m past the centre");
    assert!(
        n_past > 0.05 * n_peak,
        "without: only {n_past} m past the centre"
    );
}

/// Sec. 4.4 (Fig. 14) over DDS, config/ito2017_sec44_9deg.yaml on the Sec. 4.2 set-up: the
/// 9° slope flattened from 9.5 s within 1, 0.7, 0.5, 0.35 and 0.25 s (the paper's five
/// pulls by hand). Every run keeps its balance and its CoP settles at the foot centre;
/// `report band` realigns them as the paper does (at the first CoP > 0.05 m, toward the
/// toes, after 9.5 s, or the forward peak) and its mean and 95 % band agree with the runs' own trajectories.
#[test]
fn sec_4_4_five_flattening_speeds_realigned_mean_and_band() {
    let layer = root().join("config/ito2017_sec44_9deg.yaml");
    let speeds = [1.0, 0.7, 0.5, 0.35, 0.25];
    let run = |d: f64| {
        let times = format!("sim_robot:ground.times:=[9.5,{:.3}]", 9.5 + d);
        let args = ["--params-file", layer.to_str().unwrap(), "-p", &times];
        let (code, out) = experiment("config/ito2017_gifu_slope.yaml", &args, true);
        assert_eq!(code, 0, "{d} s: {}", node_log(out.path(), "sim_robot"));
        out
    };
    // Two graphs at a time on two cores.
    let mut outs = Vec::new();
    for pair in speeds.chunks(2) {
        outs.extend(std::thread::scope(|sc| {
            let hs: Vec<_> = pair.iter().map(|&d| sc.spawn(move || run(d))).collect();
            hs.into_iter()
                .map(|h| h.join().unwrap())
                .collect::<Vec<_>>()
        }));
    }
    for (d, out) in speeds.iter().zip(&outs) {
        let s = report_summary(out.path(), &["com", "cop", "contacts", "slope"]);
        assert_eq!(s["fell"], false, "{d} s");
        let end = &s["cop_x_last_second"];
        let worst = end[0]
            .as_f64()
            .unwrap()
            .abs()
            .max(end[1].as_f64().unwrap().abs());
        assert!(
            worst < 2e-3,
            "flattened in {d} s: the CoP still at {end} m at the end"
        );
    }
    let band_dir = outs[0].path().join("band");
    let o = std::process::Command::new(integration_tests::bin("report"))
        .arg("band")
        .args(outs.iter().map(|o| o.path()))
        .args([
            "-o",
            band_dir.to_str().unwrap(),
            "--after",
            "9.5",
            "--threshold",
            "0.05",
        ])
        .args(["--lean-joints", "l_ankle_pitch,r_ankle_pitch"])
        .args(["--lean-sign", "-1"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(band_dir.join("band.png")).unwrap().len() > 10_000);
    // Fig. 14 (a, b) in the paper's layout from the same bags; a joint the robot does not
    // have is named, not drawn.
    let ankle = |dir: &std::path::Path, joint: &str| {
        std::process::Command::new(integration_tests::bin("report"))
            .arg("ankle-cop")
            .args(outs.iter().map(|o| o.path()))
            .args([
                "-o",
                dir.to_str().unwrap(),
                "--marks",
                "2,9.5",
                "--joint",
                joint,
            ])
            .output()
            .unwrap()
    };
    let fig14 = outs[0].path().join("fig14");
    let o = ankle(&fig14, "r_ankle_pitch");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(fig14.join("ankle_cop.png")).unwrap().len() > 10_000);
    let o = ankle(&fig14, "r_wrist");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("no joint r_wrist"),
        "{err}"
    );
    let b: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(band_dir.join("band.json")).unwrap())
            .unwrap();
    let align: Vec<f64> = b["align_times"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(align.len(), 5);
    assert!(align.iter().all(|t| (9.5..12.0).contains(t)), "{align:?}");
    // The lean at each run's alignment instant, from its CSV: mean and band as the paper
    // computes them (Student's t, 4 degrees of freedom: 2.776).
    let lean: Vec<f64> = outs
        .iter()
        .zip(&align)
        .map(|(o, &t)| {
            let csv = Table::read(&o.path().join("trajectory.csv"));
            let k = csv.column("t").iter().position(|&x| x >= t - 1e-9).unwrap();
            -0.5 * (csv.column("q_l_ankle_pitch")[k] + csv.column("q_r_ankle_pitch")[k])
        })
        .collect();
    let mean = lean.iter().sum::<f64>() / 5.0;
    let sd = (lean.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 4.0).sqrt();
    let offsets = b["offsets"].as_array().unwrap();
    let zero = offsets
        .iter()
        .position(|v| v.as_f64().unwrap().abs() < 1e-9)
        .unwrap();
    let (m0, h0) = (
        b["lean"]["mean"][zero].as_f64().unwrap(),
        b["lean"]["half_width"][zero].as_f64().unwrap(),
    );
    assert!(
        (m0 - mean).abs() < 1e-9,
        "band mean {m0} vs the CSVs' {mean}"
    );
    assert!(
        (h0 - 2.776 * sd / 5f64.sqrt()).abs() < 1e-3 * h0.max(1e-6),
        "{h0}"
    );
    for dt in [0.0, 0.5, 1.0, 2.0, 5.0] {
        let k = offsets
            .iter()
            .position(|v| (v.as_f64().unwrap() - dt).abs() < 1e-9)
            .unwrap();
        println!(
            "Sec. 4.4 over DDS, realigned +{dt:.1} s: θ {:.4} ± {:.4} rad, CoP {:.4} ± {:.4} m",
            b["lean"]["mean"][k].as_f64().unwrap(),
            b["lean"]["half_width"][k].as_f64().unwrap(),
            b["cop"]["mean"][k].as_f64().unwrap(),
            b["cop"]["half_width"][k].as_f64().unwrap()
        );
    }
}

#[test]
fn the_robot_side_actuator_delay_shows_in_the_efforts_it_reports() {
    // sim_robot's actuator.delay (#24): the torque the motors produce over step k is the
    // command of step k - 1 - d (d = 5 steps of 1 ms here), and joint_states reports what
    // they produce, so in the recorded bag effort(t_k) = command(t_{k-1-d}) for every
    // joint, and nothing before the first delayed command arrives.
    use balance_msgs::{cdr, JointState, RosMessage};
    use std::collections::BTreeMap;
    let (code, out) = experiment(
        "config/ito2017_gifu_slope.yaml",
        &[
            "-p",
            "sim_robot:duration:=3.0",
            "-p",
            "sim_robot:actuator.delay:=0.005",
        ],
        true,
    );
    assert_eq!(code, 0, "{}", node_log(out.path(), "sim_robot"));
    let mut states: BTreeMap<i64, Vec<f64>> = BTreeMap::new();
    let mut commands: BTreeMap<i64, Vec<f64>> = BTreeMap::new();
    rosbag::for_each_message(&out.path().join("bag"), |m| {
        if m.type_name == JointState::TYPE_NAME {
            let j: JointState = cdr::decode(m.data).unwrap();
            let k = (j.header.stamp.sec as i64 * 1_000_000_000 + j.header.stamp.nanosec as i64)
                / 1_000_000;
            match m.topic {
                "/joint_states" => states.insert(k, j.effort),
                "/joint_commands" => commands.insert(k, j.effort),
                _ => None,
            };
        }
        Ok::<(), rosbag::BagError>(())
    })
    .unwrap();
    assert_eq!(states.len(), 3001);
    let mut checked = 0;
    for (&k, effort) in &states {
        match commands.get(&(k - 6)) {
            Some(c) => {
                assert_eq!(
                    effort,
                    c,
                    "effort at {k} ms is not the command of {} ms",
                    k - 6
                );
                checked += 1;
            }
            None => assert!(
                effort.iter().all(|&e| e == 0.0),
                "effort at {k} ms: {effort:?}"
            ),
        }
    }
    assert_eq!(checked, 3001 - 6);
}

/// Nodes started in no particular order, on the biped: a CoP estimator that comes 2.5 s
/// after the simulator began its handshake leaves the lockstep run bit-identical to one
/// started in order (the law answers only a kinematic state and a CoP of one stamp; the
/// simulator re-sends step 0 until it is answered), and the graph says what it waits for
/// (the floating-base state estimator, whose contact flags come with the CoP), instead of
/// leaving the simulator's handshake timeout as the only word.
#[test]
fn a_cop_estimator_started_late_leaves_the_biped_run_bit_identical() {
    let config = "config/ito2017_gifu_slope.yaml";
    let params = ["sim_robot:duration:=3.0"];
    let mut reference = integration_tests::Graph::start(config, &params);
    let (code, rows) = reference.run_sim(std::time::Duration::from_secs(120));
    assert_eq!(code, 0, "{}", reference.logs());
    let (g, code, csv) = integration_tests::Graph::run_with_late_cop_estimator(
        config,
        &params,
        std::time::Duration::from_millis(2500),
    );
    assert_eq!(code, Some(0), "{}", g.logs());
    let late = integration_tests::read_csv(&csv);
    assert_eq!(late.len(), rows.len(), "{}", g.logs());
    let first_diff = rows.iter().zip(&late).position(|(a, b)| a.raw != b.raw);
    assert_eq!(
        first_diff,
        None,
        "differs from row {first_diff:?}: {}",
        g.logs()
    );
    let log = g.log("state_estimator");
    assert!(
        log.contains("waits for imu") && log.contains("cop (newest none yet)"),
        "{}",
        g.logs()
    );
}
