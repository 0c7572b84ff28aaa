//! Hyon 2007 over DDS: the real sim_robot (model: urdf, the 94.5 kg humanoid on 8
//! compliant sole corners), cop_estimator (contact flags), state_estimator (floating base:
//! IMU and leg odometry) and balance_controller (law: full_body) as four processes in
//! lockstep at 1 kHz, with the bag recorder, from config/hyon2007_push.yaml: pushed at the
//! chest with 60 N for 0.2 s at t = 1 s, the robot keeps its feet down and brings its CoM
//! back (Figs. 10, 14).

use integration_tests::{
    animate, check_reference, check_robot_state, experiment, node_log, read_bag, report_summary,
    Table,
};

/// Runs the push set-up (config/hyon2007_push.yaml) with the scenario `layer` of
/// config/ over it and `extra` arguments, with the recorder when `record`, and checks that
/// it completed; returns the experiment's directory.
fn on_push_setup(layer: &str, extra: &[&str], record: bool) -> tempfile::TempDir {
    let layer = integration_tests::root().join("config").join(layer);
    let mut args = vec!["--params-file", layer.to_str().unwrap()];
    args.extend(extra);
    let (code, out) = experiment("config/hyon2007_push.yaml", &args, record);
    assert_eq!(code, 0, "{}", node_log(out.path(), "sim_robot"));
    out
}

/// The push set-up recorded with its push at `frame` (`force`: "[x, y, z]" [N]) for
/// `duration` s; checks that it completed and returns its directory.
fn push_at(frame: &str, force: &str, duration: f64) -> tempfile::TempDir {
    let frames = format!("sim_robot:pushes.frames:=[{frame}]");
    let forces = format!("sim_robot:pushes.forces:={force}");
    let duration = format!("sim_robot:duration:={duration}");
    let args = ["-p", &frames, "-p", &forces, "-p", &duration];
    let (code, out) = experiment("config/hyon2007_push.yaml", &args, true);
    assert_eq!(
        code,
        0,
        "{frame}: experiment failed:\n{}",
        node_log(out.path(), "sim_robot")
    );
    out
}

/// The largest |q − q(0)| of joint `joint` in a trajectory [rad].
fn excursion(csv: &Table, joint: &str) -> f64 {
    let q = csv.column(&format!("q_{joint}"));
    q.iter().map(|v| (v - q[0]).abs()).fold(0.0, f64::max)
}

/// `report hyon-<name>` on the run in `out`: checks that it drew the figure and returns
/// its numbers (`<name>.json`).
fn hyon_figure(out: &std::path::Path, name: &str) -> serde_json::Value {
    let fig = out.join(name);
    let o = std::process::Command::new(integration_tests::bin("report"))
        .arg(format!("hyon-{name}"))
        .arg(out)
        .args(["-o", fig.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        std::fs::read(fig.join(format!("{name}.png")))
            .unwrap()
            .len()
            > 10_000
    );
    serde_json::from_str(&std::fs::read_to_string(fig.join(format!("{name}.json"))).unwrap())
        .unwrap()
}

/// `inputs: sensors` (#22): the controller composes the state and CoP estimators into its
/// process, configured by their sections of the same file, and reads joint_states, imu and
/// load_cells itself. In lockstep the law sees the kinematic state the state estimator
/// would have published, so the run is the four-process run: the same reference, the same
/// tolerance.
#[test]
fn the_push_with_the_estimators_composed_into_the_controller_is_the_same_run() {
    let (code, out) = experiment(
        "config/hyon2007_push.yaml",
        &["-p", "balance_controller:inputs:=sensors"],
        false,
    );
    let ctl = node_log(out.path(), "balance_controller");
    assert_eq!(code, 0, "{}\n{ctl}", node_log(out.path(), "sim_robot"));
    assert!(
        ctl.contains("composed from the state_estimator and cop_estimator parameters"),
        "{ctl}"
    );
    assert!(ctl.contains("rejected 0, invalid_cop 0"), "{ctl}");
    check_reference(
        &out.path().join("trajectory.csv"),
        "hyon2007_push",
        50,
        &["command_latency_us"],
    );
}

#[test]
fn the_humanoid_recovers_from_a_chest_push_through_the_dds_graph() {
    let (code, out) = experiment("config/hyon2007_push.yaml", &[], true);
    let log = |n: &str| node_log(out.path(), n);
    assert_eq!(
        code,
        0,
        "experiment failed:\n{}\n{}",
        log("sim_robot"),
        log("balance_controller")
    );
    let csv = Table::read(&out.path().join("trajectory.csv"));
    assert_eq!(csv.len(), 8001, "one row per step");
    // The run equals the one recorded before the laws moved behind `Controller::update`
    // (issue #23): bit for bit on the recording machine, within the stated tolerance on any.
    check_reference(
        &out.path().join("trajectory.csv"),
        "hyon2007_push",
        50,
        &["command_latency_us"],
    );
    // What a viewer draws (#26): the estimate's and the ground truth's TF trees, 100 Hz
    // over the 8 s, against the forward kinematics.
    let v = check_robot_state(
        &out.path().join("bag"),
        "urdf/cb_humanoid.urdf",
        Some(&out.path().join("trajectory.csv")),
        801,
    );
    // The law's own markers (20 Hz): the desired CoP where its status says, in the
    // estimate's frame.
    let law = &v["law_markers"];
    assert_eq!(law["messages"], 161, "{v}");
    assert_eq!(law["stamps_without_status"], 0, "{v}");
    assert_eq!(law["frames"], serde_json::json!(["world"]), "{v}");
    assert!(law["max_cop_error"].as_f64().unwrap() < 1e-12, "{v}");
    // And its animation around the push (60 N at 1.0-1.2 s): the push arrow (magenta) in
    // the frames while it acts and in no other.
    let gif = animate(
        &out.path().join("bag"),
        &["--start", "0.9", "--end", "1.4", "--every", "0.02"],
    );
    assert_eq!(gif["frames"], 26, "{gif}");
    let magenta: Vec<u64> = gif["pixels"]["magenta"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_u64().unwrap())
        .collect();
    // Frames at 0.9 + 0.02 k s: k = 6..=14 inside the push, k <= 4 and k >= 16 outside
    // (the frames at its two ends, 1.0 and 1.2 s, are left out: the simulator's time is a
    // sum of steps, so which side of the edge a stamp falls is not asserted).
    for (k, &m) in magenta.iter().enumerate() {
        let t = 0.9 + 0.02 * k as f64;
        match k {
            6..=14 => assert!(m > 20, "frame {k} (t = {t:.2} s): no push drawn, {gif}"),
            5 | 15 => {}
            _ => assert_eq!(m, 0, "frame {k} (t = {t:.2} s): a push drawn, {gif}"),
        }
    }
    let (t, x, normal) = (
        csv.column("t"),
        csv.column("com_x"),
        csv.column("normal_force"),
    );
    let (x0, weight) = (x[0], normal[0]);
    assert!(
        (weight - 94.5 * 9.81).abs() < 1.0,
        "the corners carry {weight} N at rest"
    );
    let t = &t;
    let since = |from: f64| (0..t.len()).filter(move |&k| t[k] >= from);
    let ahead = since(1.0).map(|k| x[k] - x0).fold(f64::MIN, f64::max);
    let back = since(3.0).map(|k| x[k] - x0).fold(f64::MAX, f64::min);
    // 12 N s into 94.5 kg: the CoM runs 8.5 cm ahead (the in-process loop of
    // multibody_sim/tests/hyon_balance.rs with the true state gives 0.0851 m), then the
    // CoM law (ω = 1.03 rad/s, damping ratio 0.26) brings it back through its start.
    assert!(
        (0.07..0.10).contains(&ahead),
        "CoM {ahead} m ahead of its start"
    );
    assert!(
        back < 0.0,
        "the CoM never came back: at least {back} m ahead after 3 s"
    );
    assert!(
        csv.text("fell").iter().all(|f| *f == "false"),
        "the robot fell"
    );
    // Unilateral support: at no step do the 8 corners carry less than a third of the weight.
    let least = normal.iter().copied().fold(f64::MAX, f64::min);
    assert!(least > weight / 3.0, "normal force down to {least} N");
    assert!(
        !log("balance_controller").contains("unusable kinematic_state"),
        "{}",
        log("balance_controller")
    );
    assert!(
        log("state_estimator").contains("counters: rejected 0,"),
        "{}",
        log("state_estimator")
    );
    // The recorder missed nothing its publishers sent on a reliable topic.
    assert!(
        !log("bag_recorder").contains("never arrived (reliable"),
        "{}",
        log("bag_recorder")
    );
    // The bag holds the floating-base topics, readable by the independent readers.
    let v = read_bag(&out.path().join("bag"));
    for t in [
        "/imu",
        "/sim/robot_state",
        "/kinematic_state",
        "/joint_commands",
    ] {
        let n = v["rosbags"]["topics"][t]["count"].as_u64().unwrap_or(0);
        assert!(
            n >= 8001,
            "{t}: {n} messages in the bag\n{}\n{}",
            log("bag_recorder"),
            log("state_estimator")
        );
    }

    // The report from the bag: its figures, and a summary that agrees with the CSV.
    let s = report_summary(out.path(), &["com", "cop", "contacts", "slope"]);
    let y = csv.column("com_y");
    let (excursion, _) = (0..t.len())
        .map(|k| ((x[k] - x0).hypot(y[k] - y[0]), t[k]))
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
    assert!(
        (s["max_com_excursion"].as_f64().unwrap() - excursion).abs() < 1e-12,
        "{s} vs {excursion}"
    );
    assert_eq!(s["min_points_down"], 8, "{s}");
    assert_eq!(s["fell"], false);
    assert!(s["min_point_force"].as_f64().unwrap() >= 0.0, "{s}");
}

/// Figs. 14–16 over DDS: the same graph pushed at the hip (the pelvis, 60 N) and at the
/// knee (the left shank's top, 40 N backward) for 0.2 s at 1 s, 10 s long. As in one
/// process (multibody_sim/tests/hyon_balance.rs): the push moves the CoM (there 6.8 and
/// 2.4 cm), the law brings it back (in the last 2 s within a third of the largest
/// excursion: damping ratio 0.26 with Sec. III-D's gains), and no corner lets go.
#[test]
fn the_humanoid_recovers_from_hip_and_knee_pushes_through_the_dds_graph() {
    for (frame, force, least) in [
        ("pelvis", "[60.0, 0.0, 0.0]", 0.05),
        ("l_shank", "[-40.0, 0.0, 0.0]", 0.02),
    ] {
        let out = push_at(frame, force, 10.0);
        let csv = Table::read(&out.path().join("trajectory.csv"));
        let (t, x, y) = (csv.column("t"), csv.column("com_x"), csv.column("com_y"));
        let d = |k: usize| (x[k] - x[0]).hypot(y[k] - y[0]);
        let worst = (0..t.len()).map(d).fold(0.0, f64::max);
        let late = (0..t.len())
            .filter(|&k| t[k] >= 8.0)
            .map(d)
            .fold(0.0, f64::max);
        println!("push at {frame} over DDS: largest CoM excursion {worst:.4} m, in the last 2 s {late:.4} m");
        assert!(
            worst > least,
            "{frame}: the push moved the CoM only {worst} m"
        );
        assert!(
            late < worst / 3.0,
            "{frame}: still {late} m off after 8 s (pushed {worst} m)"
        );
        let s = report_summary(out.path(), &["com", "cop", "contacts", "slope"]);
        assert_eq!(s["min_points_down"], 8, "{frame}: a foot lifted: {s}");
        assert!((s["max_com_excursion"].as_f64().unwrap() - worst).abs() < 1e-12);
        assert_eq!(s["fell"], false);
    }
}

/// Figs. 5–6 over DDS, config/hyon2007_squat.yaml on the push set-up: a balanced squat
/// (8 cm at 0.5 Hz, twice) with the torso swinging 0.3 rad forward and back over 1–3 s (a
/// joint PD on the waist pitch on top of the law, balance_core::hyon::motion). As in one
/// process (multibody_sim/tests/hyon_balance.rs): the robot squats to the target depth
/// (within 15 %), the torso follows its raised cosine (recomputed here), the horizontal
/// CoM stays within 3 cm of its start and no corner lets go.
#[test]
fn the_humanoid_squats_with_its_torso_swinging_through_the_dds_graph() {
    let out = on_push_setup("hyon2007_squat.yaml", &[], true);
    let csv = Table::read(&out.path().join("trajectory.csv"));
    let (t, x, y, z) = (
        csv.column("t"),
        csv.column("com_x"),
        csv.column("com_y"),
        csv.column("com_z"),
    );
    let waist = csv.column("q_waist_pitch");
    let depth = z[0] - z.iter().copied().fold(f64::MAX, f64::min);
    let wander = (0..t.len())
        .map(|k| (x[k] - x[0]).hypot(y[k] - y[0]))
        .fold(0.0, f64::max);
    // The torso's target: a raised cosine of 0.3 rad from 1 s to 3 s at 0.5 Hz.
    let want = |t: f64| {
        if (1.0..=3.0).contains(&t) {
            0.15 * (1.0 - (std::f64::consts::PI * (t - 1.0)).cos())
        } else {
            0.0
        }
    };
    let track = (0..t.len())
        .map(|k| (waist[k] - waist[0] - want(t[k])).abs())
        .fold(0.0, f64::max);
    let peak = waist.iter().map(|q| q - waist[0]).fold(f64::MIN, f64::max);
    println!("squat with torso swing over DDS: {depth:.4} m deep, torso up to {peak:.3} rad, tracking error at most {track:.4} rad, CoM within {wander:.4} m horizontally");
    assert!((depth - 0.08).abs() < 0.15 * 0.08, "squatted {depth} m");
    assert!((peak - 0.3).abs() < 0.05, "the torso swung {peak} rad");
    assert!(track < 0.05, "torso tracking error {track} rad");
    assert!(wander < 0.03, "the CoM strayed {wander} m");
    let s = report_summary(out.path(), &["com", "height", "cop", "contacts", "slope"]);
    assert_eq!(s["min_points_down"], 8, "{s}");
    assert_eq!(s["fell"], false);
    // Fig. 6 from the bag (`report hyon-fig6`): the target went 8 cm down, the CoM as the
    // CSV has it, and the measured CoP followed the desired one within 1 cm (measured 3.4
    // mm when this was written).
    let v = hyon_figure(out.path(), "fig6");
    let f = |k: &str| v[k].as_f64().unwrap();
    assert!((f("target_depth") - 0.08).abs() < 1e-6, "{v}");
    let z_range =
        z.iter().copied().fold(f64::MIN, f64::max) - z.iter().copied().fold(f64::MAX, f64::min);
    assert!(
        (f("com_depth") - z_range).abs() < 1e-6,
        "{v} vs the CSV's {z_range}"
    );
    assert!(
        (f("com_horizontal") - wander).abs() < 1e-6,
        "{v} vs the CSV's {wander}"
    );
    assert!(v["cop_error"][0].as_f64().unwrap() < 0.01, "{v}");
}

/// The base heading of the pelvis over a run: yaw from the CSV's base quaternion.
fn headings(csv: &Table) -> Vec<f64> {
    let (x, y, z, w) = (
        csv.column("qx"),
        csv.column("qy"),
        csv.column("qz"),
        csv.column("qw"),
    );
    (0..x.len())
        .map(|k| (2.0 * (w[k] * z[k] + x[k] * y[k])).atan2(1.0 - 2.0 * (y[k] * y[k] + z[k] * z[k])))
        .collect()
}

/// Eqs. 36–40 over DDS, config/hyon2007_twist.yaml on the push set-up: a couple at the
/// shoulders (6.6 N m about the vertical for 0.3 s) turns the pelvis. With the base
/// heading control (K_PY 200, K_DY 50) it turns back (as in one process: peak 0.017 rad,
/// then 0); without it (eqs. 25–26 only) nothing answers the yaw error and the pelvis
/// stays turned (0.475 rad).
#[test]
fn the_yaw_moment_control_turns_the_humanoid_back_through_the_dds_graph() {
    let run = |yaw: bool| {
        let off = [
            "-p",
            "balance_controller:full_body.yaw_kp:=0.0",
            "-p",
            "balance_controller:full_body.yaw_kd:=0.0",
        ];
        let out = on_push_setup("hyon2007_twist.yaml", if yaw { &[] } else { &off }, false);
        headings(&Table::read(&out.path().join("trajectory.csv")))
    };
    let (with, without) = std::thread::scope(|s| {
        let a = s.spawn(|| run(true));
        let b = s.spawn(|| run(false));
        (a.join().unwrap(), b.join().unwrap())
    });
    let peak = |h: &[f64]| h.iter().map(|x| x.abs()).fold(0.0, f64::max);
    let (wp, we) = (peak(&with), with[with.len() - 1]);
    let (np, ne) = (peak(&without), without[without.len() - 1]);
    println!("twist over DDS: with eq. 40 peak {wp:.4} rad, end {we:.5}; without peak {np:.4}, end {ne:.4} rad");
    assert!(np > 0.1, "the couple did not turn the robot: {np} rad");
    assert!(
        ne.abs() > 0.5 * np,
        "without yaw control the heading came back: {ne} of {np}"
    );
    assert!(
        wp < 0.2 * np,
        "with eq. 40 the pelvis still turned {wp} rad"
    );
    assert!(
        we.abs() < 0.1 * wp,
        "with eq. 40 the heading stays at {we} rad (peak {wp})"
    );
}

/// Figs. 12–13 over DDS with the URDF's joint limits not enforced
/// (`sim_robot:urdf.joint_stops:=false`; they are by default, below),
/// config/hyon2007_lateral.yaml on the push set-up: 150 N sideways at the pelvis for 0.2 s
/// with stiffer horizontal CoM gains (4000, 500; the paper does not give its experiments'
/// gains). As in one process (multibody_sim/tests/hyon_balance.rs, whose simulator has no
/// stops): the desired CoP goes to the support foot's edge, the far foot is asked to pull
/// and half the corners leave the ground, the robot comes down on both feet again and its
/// CoM returns over them, here with the state from the IMU and leg odometry across the lift.
#[test]
fn without_joint_stops_a_large_lateral_push_rolls_a_foot_onto_its_edge_and_the_humanoid_rebalances()
{
    let out = on_push_setup(
        "hyon2007_lateral.yaml",
        &["-p", "sim_robot:urdf.joint_stops:=false"],
        true,
    );
    let s = report_summary(out.path(), &["com", "cop", "contacts"]);
    let csv = Table::read(&out.path().join("trajectory.csv"));
    let (t, x, y) = (csv.column("t"), csv.column("com_x"), csv.column("com_y"));
    let off = |k: usize| (x[k] - x[0]).hypot(y[k] - y[0]);
    let late = (0..t.len())
        .filter(|&k| t[k] >= 6.0)
        .map(off)
        .fold(0.0, f64::max);
    println!("lateral push over DDS: {s}; CoM within {late:.4} m of its start after 6 s");
    assert_eq!(s["fell"], false);
    assert!(
        s["min_points_down"].as_u64().unwrap() <= 4,
        "no foot lifted: {s}"
    );
    assert!(late < 0.02, "the CoM is still {late} m off after 6 s");
    // At rest again at the end: the corners carry the weight.
    let normal = csv.column("normal_force");
    assert!((normal[normal.len() - 1] - 94.5 * 9.81).abs() < 5.0);
    // This recovery leaves the URDF's joint ranges (not enforced here, and the simulator
    // says so): the right ankle rolls 0.37 rad past its 0.5 rad limit.
    let log = node_log(out.path(), "sim_robot");
    assert!(
        log.contains("joint r_ankle_roll went beyond its URDF limits"),
        "{log}"
    );
    let roll = csv.column("q_r_ankle_roll");
    let beyond = roll.iter().map(|q| q.abs() - 0.5).fold(f64::MIN, f64::max);
    println!("lateral push: the right ankle roll {beyond:.3} rad beyond its limit");
    assert!(beyond > 0.1, "{beyond}");
}

/// The lateral push as shipped, the URDF's joint limits enforced (`sim_robot`'s
/// `urdf.joint_stops`, true by default), drawn by `report hyon-fig13`. The robot stands, its right ankle
/// held at its roll stop (within 0.05 rad of the 0.5 rad limit: the stop's spring yields),
/// and it does what the paper describes: the right foot leaves the ground altogether (its
/// measured load 0 for 0.33 s when this was written; without the stops no foot does, one
/// rolls onto its edge instead) and lands further out, and the robot balances in that
/// other stance (the feet 0.53 m apart instead of 0.18, the estimated CoM back at its
/// target; the true CoM 5.8 cm from its start, which the leg odometry lost at the
/// landing's impact).
#[test]
fn a_large_lateral_push_lifts_a_foot_off_and_the_humanoid_rebalances_through_the_dds_graph() {
    let out = on_push_setup("hyon2007_lateral.yaml", &[], true);
    let csv = Table::read(&out.path().join("trajectory.csv"));
    assert!(csv.text("fell").iter().all(|f| *f == "false"));
    let roll = csv.column("q_r_ankle_roll");
    let beyond = roll.iter().map(|q| q.abs() - 0.5).fold(f64::MIN, f64::max);
    let log = node_log(out.path(), "sim_robot");
    assert!(log.contains("the stop pushes it back"), "{log}");
    let fig = hyon_figure(out.path(), "fig13");
    let off: f64 = ["left_lifts", "right_lifts"]
        .iter()
        .flat_map(|f| fig[f].as_array().unwrap())
        .map(|l| l["end"].as_f64().unwrap() - l["start"].as_f64().unwrap())
        .fold(0.0, f64::max);
    println!(
        "lateral push with the joint stops: ankle roll {beyond:.4} rad beyond its limit at most; a foot off the ground for {off:.3} s; {fig}"
    );
    assert!(
        beyond < 0.05,
        "the stop did not hold the ankle: {beyond} rad"
    );
    assert!(off > 0.1, "no foot left the ground: {fig}");
}

/// Contact points off one plane over DDS, config/hyon2007_step.yaml on the push set-up:
/// the left foot on a 4 cm block (`ground.blocks`), its leg bent to reach it, the right
/// one on the floor; the chest push moves the CoM as on flat ground (8.56 cm in one
/// process, 8.51 flat) and it comes back, every corner carrying load throughout.
#[test]
fn on_a_step_under_one_foot_the_humanoid_recovers_from_the_push_through_the_dds_graph() {
    let out = on_push_setup("hyon2007_step.yaml", &[], true);
    let s = report_summary(out.path(), &["com", "cop", "contacts"]);
    assert_eq!(s["min_points_down"], 8, "a corner left the ground: {s}");
    let csv = Table::read(&out.path().join("trajectory.csv"));
    let (t, x, y) = (csv.column("t"), csv.column("com_x"), csv.column("com_y"));
    let off = |k: usize| (x[k] - x[0]).hypot(y[k] - y[0]);
    let worst = (0..t.len()).map(off).fold(0.0, f64::max);
    let late = (0..t.len())
        .filter(|&k| t[k] >= 6.0)
        .map(|k| x[k] - x[0])
        .fold(f64::MAX, f64::min);
    let normal = csv.column("normal_force");
    println!("step over DDS: CoM {worst:.4} m at most, back to {late:.4} m after 6 s");
    assert!((0.07..0.10).contains(&worst), "the CoM went {worst} m");
    assert!(
        late < 0.0,
        "the CoM did not come back through its start: {late} m"
    );
    assert!(csv.text("fell").iter().all(|f| *f == "false"));
    assert!(
        (normal[0] - 94.5 * 9.81).abs() < 5.0,
        "the corners carry {} N at the start",
        normal[0]
    );
}

/// Property 2 of Sec. II-B over DDS, config/hyon2007_gcomp_only.yaml on the push set-up:
/// with gravity compensation alone (f_u = 0) a 20 N push at the chest for 0.1 s sets the
/// CoM moving and it keeps its velocity (in one process 0.887 of it from 0.5 s to 1.1 s:
/// eq. 10 neglects some dynamics); under the balancing law it loses most of it (0.41).
#[test]
fn with_gravity_compensation_alone_the_pushed_com_coasts_through_the_dds_graph() {
    let run = |gcomp_only: bool| {
        let flag = format!("balance_controller:full_body.gravity_compensation_only:={gcomp_only}");
        let out = on_push_setup("hyon2007_gcomp_only.yaml", &["-p", &flag], false);
        let csv = Table::read(&out.path().join("trajectory.csv"));
        let (t, v) = (csv.column("t"), csv.column("com_vx"));
        let at = |s: f64| v[t.iter().position(|&x| x >= s - 1e-9).unwrap()];
        (at(0.5), at(1.1))
    };
    let ((g0, g1), (b0, b1)) = std::thread::scope(|s| {
        let g = s.spawn(|| run(true));
        let b = s.spawn(|| run(false));
        (g.join().unwrap(), b.join().unwrap())
    });
    println!("CoM velocity at 0.5 s and 1.1 s over DDS: G-comp only {g0:.4} -> {g1:.4} m/s, balancing {b0:.4} -> {b1:.4} m/s");
    // 2 N s into 94.5 kg: about 0.02 m/s.
    assert!(g0 > 0.01, "the push did not set the CoM moving: {g0}");
    assert!(
        g1 > 0.85 * g0,
        "G-comp only: the CoM slowed from {g0} to {g1} m/s"
    );
    assert!(
        b1 < 0.5 * b0,
        "the balancing law does not slow the CoM: {b0} -> {b1} m/s"
    );
}

/// Hyon Figs. 7-8 through the DDS graph (`config/hyon2007_leg_reach.yaml` on the push
/// set-up: single support on the right sole, the CoM target moved over its centre, the
/// left foot lifted 8 cm at 7 s and moved by 0.2 Hz sinusoids in the world frame from 8 s,
/// two periods), measured from the bag by tests/python/leg_reach.py (rosbags). The same
/// claims and bounds as the one-process check (`a_leg_reaches_in_single_support_…`, which
/// measured a foot error of 4.1 mm, the CoM 1.3 cm from the sole's centre, 2.4 mrad of
/// heading; this graph 4.1 mm, 1.35 cm and 1.6 mrad when it was written): the robot
/// stands, the swinging foot never touches down, it reaches 0.1 m
/// forward and 0.05 m out (within 5 mm) and follows its target within 1 cm, the CoM stays
/// within 2 cm of the support sole's centre, the support foot does not slide and the
/// heading moves less than 0.03 rad.
#[test]
fn a_leg_reaches_in_single_support_through_the_dds_graph() {
    let out = on_push_setup("hyon2007_leg_reach.yaml", &[], true);
    let bag = out.path().join("bag");
    let v = integration_tests::python_json(
        "leg_reach.py",
        &[
            bag.to_str().unwrap(),
            "8.0",
            "l_sole",
            "r_sole_heel_in",
            "r_sole_heel_out",
            "r_sole_toe_in",
            "r_sole_toe_out",
        ],
    );
    println!("leg reach over DDS: {v}");
    let f = |name: &str| v[name].as_f64().unwrap();
    assert_eq!(v["fell"], false, "{v}");
    assert!(v["samples"].as_u64().unwrap() > 9000, "{v}");
    assert_eq!(v["touchdown"], 0, "the swinging foot touched down: {v}");
    assert_eq!(v["sliding"], 0, "the support foot slid: {v}");
    let (x, y) = (
        v["reach"][0].as_f64().unwrap(),
        v["reach"][1].as_f64().unwrap(),
    );
    assert!(
        (x - 0.1).abs() < 0.005 && (y - 0.05).abs() < 0.005,
        "the foot reached {x} forward, {y} out"
    );
    assert!(f("foot_error") < 0.01, "{v}");
    assert!(f("com_error") < 0.02, "{v}");
    assert!(f("heading") < 0.03, "{v}");
    // The figure (report hyon-fig8, our bag reader): its foot error is over the whole
    // task, lift included, so at least the swing's that rosbags gave, and within 2 cm.
    let fig = hyon_figure(out.path(), "fig8");
    let e = fig["foot_error"].as_f64().unwrap();
    assert!(e >= f("foot_error") - 1e-9 && e < 0.02, "{fig} vs {v}");
}

/// Hyon Fig. 9 through the DDS graph (`config/hyon2007_fig9.yaml` on the push set-up:
/// the balanced squat with the arms held forward). The first command's arm torques,
/// computed by the controller from the state estimator's CoM Jacobian (eq. 28's −J_Cᵀ f̄_P
/// with f_u zero at rest), are Pinocchio's generalized gravity at the first joint state
/// (tests/python/arm_gravity.py) within 1e-9 of the largest (they came out equal to
/// 2e-15 N m: at rest the estimate is exact): what holds the arms up. In the squat the
/// arms move (f_u drives them too, property 3: the shoulders sag about 0.24 rad, printed)
/// and stay up: the elbows within half of their 1 rad bend of where they started
/// (unheld, they fall the whole 1 rad to hanging, as the one-process check `fig_9_…`
/// measured; the shoulders hardly move then, so they are not what tells).
#[test]
fn the_squat_s_gaf_holds_the_arms_up_through_the_dds_graph() {
    let out = on_push_setup("hyon2007_fig9.yaml", &[], true);
    let csv = Table::read(&out.path().join("trajectory.csv"));
    // The arm joints, from the trajectory's joint columns.
    let arms: Vec<&str> = csv
        .names()
        .iter()
        .filter_map(|c| c.strip_prefix("q_"))
        .filter(|j| j.contains("shoulder") || j.contains("elbow"))
        .collect();
    assert_eq!(arms.len(), 8, "{:?}", csv.names());
    let urdf = integration_tests::root().join("urdf/cb_humanoid.urdf");
    let bag = out.path().join("bag");
    let mut args = vec![bag.to_str().unwrap(), urdf.to_str().unwrap()];
    args.extend(&arms);
    let g = integration_tests::python_json("arm_gravity.py", &args);
    let pair = |j: &str| (g[j][0].as_f64().unwrap(), g[j][1].as_f64().unwrap());
    let largest = arms.iter().map(|j| pair(j).1.abs()).fold(0.0, f64::max);
    assert!(largest > 5.0, "the pose hardly loads the arms: {g}");
    let worst = arms
        .iter()
        .map(|j| (pair(j).0 - pair(j).1).abs())
        .fold(0.0, f64::max);
    assert!(csv.text("fell").iter().all(|f| *f == "false"));
    let moved = |joint: &str| excursion(&csv, joint);
    let z = csv.column("com_z");
    let depth = z[0] - z.iter().copied().fold(f64::MAX, f64::min);
    let (shoulders, elbows) = (
        moved("l_shoulder_pitch").max(moved("r_shoulder_pitch")),
        moved("l_elbow").max(moved("r_elbow")),
    );
    println!(
        "Fig. 9 over DDS: first arm torques against Pinocchio's gravity (largest {largest:.3} N m): worst difference {worst:.2e} N m; squat {depth:.4} m deep; the shoulders moved up to {shoulders:.4} rad, the elbows {elbows:.4}"
    );
    assert!(worst <= 1e-9 * largest, "{g}");
    assert!((depth - 0.08).abs() < 0.15 * 0.08, "squatted {depth} m");
    assert!(shoulders.max(elbows) > 1e-3, "the arms did not move");
    assert!(
        elbows < 0.5,
        "the arms were not held up: the elbows sagged {elbows} rad"
    );
}

/// Hyon Fig. 11 through the DDS graph (`config/hyon2007_arm_shake.yaml` on the push
/// set-up: the arms held forward, the left hand shaken along x by a 10 N, 1 Hz sine for
/// 3 s, unknown to the law; 12 s). The same claims as the one-process check
/// (`hyon_balance.rs`, `fig_11_…`, which has no heading control): every corner stays
/// down; the CoM moves with the shake and swings back (at most half its peak in the last
/// 2 s); the legs and the torso take part (every pitch joint of them moves more than
/// 10 mrad); the shaken arm is held where the shake left it (its shoulder moves less than
/// 20 mrad over the last 6 s), by its share of the GAF.
#[test]
fn the_arm_shaken_the_whole_body_responds_through_the_dds_graph() {
    let out = on_push_setup("hyon2007_arm_shake.yaml", &[], true);
    let s = report_summary(out.path(), &["com", "cop", "contacts"]);
    assert_eq!(s["min_points_down"], 8, "a corner left the ground: {s}");
    let csv = Table::read(&out.path().join("trajectory.csv"));
    assert!(csv.text("fell").iter().all(|f| *f == "false"));
    let (t, x, y) = (csv.column("t"), csv.column("com_x"), csv.column("com_y"));
    let away: Vec<f64> = (0..t.len())
        .map(|k| (x[k] - x[0]).hypot(y[k] - y[0]))
        .collect();
    let peak = away.iter().copied().fold(0.0, f64::max);
    let last = (0..t.len())
        .filter(|&k| t[k] >= 10.0)
        .map(|k| away[k])
        .fold(0.0, f64::max);
    // The torso's and the legs' pitch joints, from the trajectory's joint columns.
    let excursions: Vec<(&str, f64)> = csv
        .names()
        .iter()
        .filter_map(|c| c.strip_prefix("q_"))
        .filter(|j| j.contains("pitch") && !j.contains("shoulder") || j.contains("knee"))
        .map(|j| (j, excursion(&csv, j)))
        .collect();
    assert_eq!(excursions.len(), 7, "{excursions:?}");
    let shoulder = csv.column("q_l_shoulder_pitch");
    let at6 = t.iter().position(|&v| v >= 6.0 - 1e-9).unwrap();
    let drift = (shoulder[shoulder.len() - 1] - shoulder[at6]).abs();
    println!(
        "arm shaken over DDS: CoM up to {peak:.4} m away, at most {last:.4} m in the last 2 s; shoulder drift {drift:.4} rad over the last 6 s; body joints [rad]: {excursions:?}"
    );
    assert!((0.002..0.05).contains(&peak), "the CoM went {peak} m");
    assert!(
        last < 0.5 * peak,
        "the CoM did not come back: {last} m in the last 2 s, {peak} m at most"
    );
    assert!(drift < 0.02, "the shaken arm was not held: {drift} rad");
    for &(j, m) in &excursions {
        assert!(m > 0.01, "{j} took no part in the response: {m} rad");
    }
    // The figure's numbers, from the bag (/sim/robot_state, /joint_states), are the
    // trajectory's.
    let f = hyon_figure(out.path(), "fig11");
    let close = |a: f64, b: f64, what: &str| {
        assert!(
            (a - b).abs() <= 1e-6,
            "{what}: the figure says {a}, the CSV {b}: {f}"
        );
    };
    close(f["com_peak"].as_f64().unwrap(), peak, "CoM peak");
    close(
        f["com_last_2s"].as_f64().unwrap(),
        last,
        "CoM in the last 2 s",
    );
    for (j, m) in excursions {
        close(f["excursions"][j].as_f64().unwrap(), m, j);
    }
    close(
        f["arm_drift_second_half"]["l_shoulder_pitch"]
            .as_f64()
            .unwrap(),
        drift,
        "shoulder drift",
    );
    assert!(
        (f["push_peak"].as_f64().unwrap() - 9.8769).abs() < 1e-9,
        "{f}"
    );
}

/// Hyon Fig. 10 through the DDS graph (`config/hyon2007_fig10.yaml`: two backward pushes
/// at the chest), drawn and measured from the bag by `report hyon-fig10`: each push moves
/// the CoM back 1-3 cm and the desired CoP more than twice as far, the CoM follows the
/// desired CoP 50-150 ms later, the CoP is the further out in more than 80 % of the steps
/// with the CoM out by 5 mm, and the heels take more than 90 % of the load. The one-process
/// check (`hyon_balance.rs`, `fig_10_…`) measured 1.7 cm, 9.5 cm, 83 ms, 800 of 894, 97 %;
/// this graph gave 1.74 cm, 9.2 cm, 82 ms, 812 of 911, 97.5 % when it was written.
#[test]
fn two_backward_pushes_the_desired_cop_leads_the_com_through_the_dds_graph() {
    let out = on_push_setup("hyon2007_fig10.yaml", &[], true);
    let v = hyon_figure(out.path(), "fig10");
    let pushes = v["pushes"].as_array().unwrap();
    assert_eq!(pushes.len(), 2, "{v}");
    for p in pushes {
        let com = p["com_back"][0].as_f64().unwrap();
        let cop = p["cop_back"][0].as_f64().unwrap();
        assert!((0.01..0.03).contains(&com), "CoM back {com} m: {v}");
        assert!(
            cop > 2.0 * com,
            "desired CoP back {cop} m, CoM {com} m: {v}"
        );
    }
    let lag = v["com_follows_cop_by"].as_f64().unwrap();
    assert!(
        (0.05..0.15).contains(&lag),
        "the CoM follows the CoP by {lag} s"
    );
    let (beyond, out_steps) = (
        v["cop_beyond_com"][0].as_u64().unwrap(),
        v["cop_beyond_com"][1].as_u64().unwrap(),
    );
    assert!(out_steps > 300 && beyond * 10 > out_steps * 8, "{v}");
    assert!(v["rear_share_max"].as_f64().unwrap() > 0.9, "{v}");
    // The paper's third row, the desired normal forces of the status: at rest they carry
    // the weight the simulator's contacts measure (1 %: the CoM's height error's share),
    // and the pushes move them to the heels as the measured load moves.
    let (weight, desired) = (
        v["weight"].as_f64().unwrap(),
        v["desired_weight"].as_f64().unwrap(),
    );
    assert!((desired - weight).abs() < 0.01 * weight, "{v}");
    assert!(v["desired_rear_share_max"].as_f64().unwrap() > 0.9, "{v}");
}

/// Hyon Figs. 14–16 through the DDS graph: the pushed segment's joints are the first to
/// move 5 mrad (`report yield-order` from the bag), as in one process
/// (`hyon_balance.rs`, `figs_14_16_…`): the chest pushed forward 60 N bends the waist
/// first, the pelvis pushed sideways 60 N the hip rolls, the left shank pushed back 40 N
/// the left knee. (The model has no waist roll: the back push is forward.)
#[test]
fn the_pushed_segment_yields_first_through_the_dds_graph() {
    for (frame, force, first) in [
        ("chest", "[60.0, 0.0, 0.0]", &["waist_pitch"][..]),
        (
            "pelvis",
            "[0.0, 60.0, 0.0]",
            &["l_hip_roll", "r_hip_roll"][..],
        ),
        ("l_shank", "[-40.0, 0.0, 0.0]", &["l_knee"][..]),
    ] {
        let out = push_at(frame, force, 1.5);
        let o = std::process::Command::new(integration_tests::bin("report"))
            .arg("yield-order")
            .arg(out.path())
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let order: Vec<(String, f64)> = serde_json::from_slice(&o.stdout).unwrap();
        println!(
            "push at {frame} over DDS: {:?}",
            &order[..order.len().min(6)]
        );
        assert!(
            order
                .first()
                .is_some_and(|(n, _)| first.contains(&n.as_str())),
            "push at {frame}: {order:?}"
        );
        // The paper-layout figure draws the same order, from the same push.
        let fig = hyon_figure(out.path(), "fig14-16");
        let drawn: Vec<(String, f64)> = serde_json::from_value(fig["yield_order"].clone()).unwrap();
        assert_eq!(drawn, order, "push at {frame}: {fig}");
        // The push starts at 1 s: the first state with it on is the step after.
        let start = fig["push_start"].as_f64().unwrap();
        assert!((1.0..=1.001 + 1e-9).contains(&start), "{fig}");
    }
}
