//! The claims of Ito et al. 2017 Sec. 3 on the distributed planar loop: four real processes
//! over real DDS in lockstep, each test on its own ROS domain id.

use balance_core::controller::{PlanarIto, SafeHoldGains};
use balance_core::disturbance::{Disturbance, DisturbanceKind, Profile};
use balance_core::ito_law::{ItoGains, ItoLaw};
use integration_tests::{check_reference, lockstep, Row};
use planar_sim::planar_loop;
use planar_sim::planar_model::{PlanarModel, PlanarParams, PlanarState};
use std::time::Duration;

fn last(rows: &[Row]) -> &Row {
    rows.last().expect("an empty trajectory")
}

/// Largest |theta| excursion from `target` after time `t0`.
fn max_dev_after(rows: &[Row], t0: f64, target: f64) -> f64 {
    rows.iter()
        .filter(|r| r.t >= t0)
        .map(|r| (r.theta - target).abs())
        .fold(0.0, f64::max)
}

#[test]
fn table1_converges_to_minus_alpha_with_equal_forces_and_zero_torque() {
    // Figs. 4b-c, eqs. 11-12: theta -> theta_f = -alpha, F_H = F_T, tau = 0.
    let (code, rows, g) = lockstep(&[]);
    assert_eq!(code, 0, "{}", g.logs());
    let r = last(&rows);
    assert!((r.t - 15.0).abs() < 1e-9, "ran to {}", r.t);
    assert!((r.theta + 0.1).abs() < 1e-3, "theta {}", r.theta);
    assert!(
        (r.heel - r.toe).abs() < 1e-2,
        "F_H {} F_T {}",
        r.heel,
        r.toe
    );
    assert!(r.tau.abs() < 1e-3, "tau {}", r.tau);
    assert!(rows.iter().all(|r| r.contact == "flat"));

    // The same model and law in one process (no DDS) agree with the distributed run.
    let model = PlanarModel::new(PlanarParams::default());
    let mut controller = PlanarIto::new(
        ItoLaw::new(ItoGains::default()),
        model.p.foot_half_length,
        SafeHoldGains::default(),
    );
    let d = Disturbance {
        kind: DisturbanceKind::Slope { angle: 0.1 },
        profile: Profile::Onset {
            start: 0.0,
            ramp: 0.0,
        },
    };
    let lib = planar_loop::run(
        &model,
        &mut controller,
        &d,
        PlanarState::upright(0.0),
        1e-3,
        rows.len(),
    );
    assert_eq!(lib.len(), rows.len());
    // The node and the library loop run the same `Controller::update` (and the same
    // model, estimator and CoP code), and trajectory.csv writes every float so that it
    // reads back exactly: the two runs are equal bit for bit, every step.
    let first_difference = lib.iter().zip(&rows).position(|(a, b)| {
        a.theta.to_bits() != b.theta.to_bits()
            || a.theta_dot.to_bits() != b.theta_dot.to_bits()
            || a.tau.to_bits() != b.tau.to_bits()
    });
    assert_eq!(
        first_difference,
        None,
        "library and distributed runs differ from step {first_difference:?}: {:?} vs {:?}",
        first_difference.and_then(|i| lib.get(i)),
        first_difference.and_then(|i| rows.get(i)),
    );
    // And the run equals the one recorded before the controller moved behind
    // `Controller::update` (issue #23).
    check_reference(
        &g.dir.path().join("trajectory.csv"),
        "ito2017_table1",
        100,
        &["command_latency_us"],
    );
}

#[test]
fn the_same_lockstep_run_twice_is_bit_identical() {
    let params = [
        "sim_robot:duration:=3.0",
        "balance_controller:kf:=0.2",
        "balance_controller:use_sim_time:=true",
    ];
    let (c1, a, mut g1) = lockstep(&params);
    let (c2, b, _g2) = lockstep(&params);
    assert_eq!((c1, c2), (0, 0));
    // The controller followed the simulator's rosgraph_msgs/Clock (best-effort, as
    // rclcpp's ClockQoS): stopped now, it reports the sim time it reached.
    g1.signal("balance_controller", "INT");
    let log = g1.log("balance_controller");
    let line = log
        .lines()
        .find(|l| l.contains("sim time at exit:"))
        .unwrap_or_else(|| panic!("no sim time line:\n{log}"));
    let t: f64 = line
        .split("sim time at exit: ")
        .nth(1)
        .and_then(|x| x.split(' ').next())
        .and_then(|x| x.parse().ok())
        .unwrap();
    assert!((2.9..=3.0).contains(&t), "sim time at exit {t}: {line}");
    assert_eq!(a.len(), 3001);
    let first_diff = a.iter().zip(&b).position(|(x, y)| x.raw != y.raw);
    assert_eq!(first_diff, None, "runs differ from row {first_diff:?}");
}

/// Lockstep is defined by the stamps, not the wall clock: each of the three reactive nodes
/// stopped (SIGSTOP) for 150 ms mid-run, long enough for the CoP estimator's wall-clock
/// `stale_timeout` (50 ms) to send its notice, leaves the trajectory bit-identical to an
/// undisturbed run's.
#[test]
fn stalled_peers_leave_a_lockstep_run_bit_identical() {
    let params = ["sim_robot:duration:=8.0", "balance_controller:kf:=0.2"];
    let (code, reference, _g) = lockstep(&params);
    assert_eq!(code, 0);
    let g = integration_tests::Graph::start("config/ito2017_table1.yaml", &params);
    let (mut sim, csv) = g.spawn_sim();
    g.wait_for_handshake(Duration::from_secs(60), Duration::from_millis(5));
    for node in ["state_estimator", "balance_controller", "cop_estimator"] {
        std::thread::sleep(Duration::from_millis(100));
        g.pause(node, Duration::from_millis(150));
    }
    // Every stall fell inside the run: the simulator had not finished.
    assert!(
        sim.try_wait().unwrap().is_none(),
        "the run ended before the stalls: make it longer"
    );
    let code = sim.wait().unwrap().code();
    assert_eq!(code, Some(0), "{}", g.logs());
    assert!(
        g.log("cop_estimator").contains("no load_cells for"),
        "the stale notice never fired: {}",
        g.logs()
    );
    let rows = integration_tests::read_csv(&csv);
    assert_eq!(rows.len(), reference.len());
    let first_diff = reference
        .iter()
        .zip(&rows)
        .position(|(x, y)| x.raw != y.raw);
    assert_eq!(
        first_diff,
        None,
        "the stalled run differs from row {first_diff:?}: {}",
        g.logs()
    );
}

#[test]
fn without_force_feedback_the_posture_stays_displaced() {
    // Fig. 4 with K_f = 0: the body stays displaced from -alpha and the torque is nonzero.
    let (code, rows, g) = lockstep(&["balance_controller:kf:=0.0"]);
    assert_eq!(code, 0, "{}", g.logs());
    let r = last(&rows);
    assert!(
        (r.theta + 0.1).abs() > 0.1,
        "theta {} should stay away from -alpha",
        r.theta
    );
    assert!(r.tau.abs() > 0.5, "tau {}", r.tau);
    // It settled: with the integral off the PD law reaches its own equilibrium.
    assert!(max_dev_after(&rows, 12.0, r.theta) < 1e-4);
}

#[test]
fn without_gravity_compensation_kf_005_oscillates_and_diverges() {
    // Fig. 5 and eq. 25 with rho = 0: K_f = 0.05 is beyond the critical gain.
    let (code, rows, g) = lockstep(&[
        "balance_controller:kf:=0.05",
        "balance_controller:gravity_compensation:=false",
    ]);
    // Oscillation: theta crosses the stationary posture -alpha several times...
    let crossings = rows
        .windows(2)
        .filter(|w| (w[0].theta + 0.1) * (w[1].theta + 0.1) < 0.0)
        .count();
    assert!(
        crossings >= 3,
        "only {crossings} crossings of -alpha; {}",
        g.logs()
    );
    // ...with growing amplitude, until the foot tips and the robot falls.
    let peak = |t0: f64, t1: f64| {
        rows.iter()
            .filter(|r| r.t >= t0 && r.t < t1)
            .map(|r| (r.theta + 0.1).abs())
            .fold(0.0, f64::max)
    };
    let fell = rows.iter().any(|r| r.fell);
    assert!(
        fell || peak(10.0, 15.0) > peak(2.0, 7.0),
        "neither fell nor grew"
    );
    assert_eq!(code, if fell { 3 } else { 0 }, "{}", g.logs());
    // The same gain with gravity compensation converges (the margin of Sec. 5).
    let (code, rows, g) = lockstep(&["balance_controller:kf:=0.05"]);
    assert_eq!(code, 0, "{}", g.logs());
    assert!((last(&rows).theta + 0.1).abs() < 1e-3);
}

#[test]
fn a_wrong_gravity_compensation_offset_still_converges() {
    // Fig. 6: dalpha from -0.15 to 0.1, all converge to -alpha.
    for da in ["-0.15", "-0.1", "-0.05", "0.0", "0.05", "0.1"] {
        let (code, rows, g) = lockstep(&[&format!(
            "balance_controller:gravity_compensation_offset:={da}"
        )]);
        assert_eq!(code, 0, "dalpha {da}: {}", g.logs());
        let r = last(&rows);
        assert!(
            (r.theta + 0.1).abs() < 1e-3,
            "dalpha {da}: theta {}",
            r.theta
        );
    }
}

#[test]
fn a_large_step_tips_the_foot_but_a_slow_ramp_does_not() {
    // Fig. 7b: alpha = 0.25 applied at 1 s makes F_H vanish soon after: the foot rotates
    // about the toe (our simulator tips it rather than letting F_H go negative).
    let (code, rows, g) = lockstep(&[
        "sim_robot:disturbance.angle:=0.25",
        "sim_robot:disturbance.start_time:=1.0",
    ]);
    let tip = rows
        .iter()
        .find(|r| r.contact != "flat")
        .unwrap_or_else(|| panic!("never tipped; {}", g.logs()));
    assert_eq!(tip.contact, "tipping_toe");
    assert!(
        tip.t > 1.0 && tip.t < 1.5,
        "tipped at {} s; the paper sees F_H < 0 around 1.1 s",
        tip.t
    );
    assert!(rows.iter().filter(|r| r.t < tip.t).all(|r| r.heel > 0.0));
    if rows.iter().any(|r| r.fell) {
        assert_eq!(code, 3, "a fall must show in the exit status");
    }
    // Fig. 8: alpha = 0.3 ramped over 1 s keeps F_H positive and converges to -0.3.
    let (code, rows, g) = lockstep(&[
        "sim_robot:disturbance.angle:=0.3",
        "sim_robot:disturbance.start_time:=1.0",
        "sim_robot:disturbance.ramp_time:=1.0",
    ]);
    assert_eq!(code, 0, "{}", g.logs());
    let min_heel = rows.iter().map(|r| r.heel).fold(f64::INFINITY, f64::min);
    assert!(min_heel > 0.0, "F_H fell to {min_heel}");
    assert!(
        (last(&rows).theta + 0.3).abs() < 1e-3,
        "theta {}",
        last(&rows).theta
    );
}

#[test]
fn a_slope_that_flattens_moves_the_posture_back() {
    // Sec. 4.2's profile on the planar model: 0.11 rad until 10 s, flat within 0.5 s.
    let (code, rows, g) = lockstep(&[
        "sim_robot:disturbance.angle:=0.0",
        "sim_robot:disturbance.profile_times:=[10.0, 10.5]",
        "sim_robot:disturbance.profile_values:=[0.11, 0.0]",
        "sim_robot:duration:=20.0",
    ]);
    assert_eq!(code, 0, "{}", g.logs());
    let at = |t: f64| rows.iter().find(|r| (r.t - t).abs() < 5e-4).unwrap();
    assert!(
        (at(9.9).theta + 0.11).abs() < 2e-3,
        "on the slope: {}",
        at(9.9).theta
    );
    assert!(
        last(&rows).theta.abs() < 2e-3,
        "flat again: {}",
        last(&rows).theta
    );
    assert!(last(&rows).cop.abs() < 1e-3);
}

#[test]
fn the_paper_figures_runs_are_what_the_graph_does_with_a_pinned_foot() {
    // docs/ito_sec3.md's figures come from the in-process loop; here one of them (Fig. 7,
    // α = 0.25 at 1 s, the identified I, the foot pinned as the paper's simulation had it)
    // runs through the four processes and must be the same run, bit for bit. With the
    // foot pinned, F_H goes negative (the paper's "the balance was lost") and θ still
    // converges toward −α, as Fig. 7a shows.
    use planar_sim::ito_sec3::{figures, identify_inertia, simulate, table1_params};
    let id = identify_inertia(1e-4, true).expect("an inertia");
    let params = table1_params(id.inertia, true);
    let case = figures(&params).unwrap()[3].cases[3].clone();
    assert_eq!(case.label, "α = 0.25");
    let inertia = format!("sim_robot:planar.body_inertia:={}", id.inertia);
    let (code, rows, g) = lockstep(&[
        "sim_robot:planar.pinned_foot:=true",
        &inertia,
        "sim_robot:disturbance.angle:=0.25",
        "sim_robot:disturbance.start_time:=1.0",
        "sim_robot:duration:=4.0",
    ]);
    assert_eq!(code, 0, "{}", g.logs());
    let lib = simulate(&params, &case);
    assert_eq!(rows.len(), 4001);
    let first_difference = lib.iter().zip(&rows).position(|(a, b)| {
        a.theta.to_bits() != b.theta.to_bits()
            || a.tau.to_bits() != b.tau.to_bits()
            || a.forces.heel.to_bits() != b.heel.to_bits()
    });
    assert_eq!(first_difference, None, "{}", g.logs());
    assert!(rows.iter().all(|r| r.contact == "flat"));
    let min_heel = rows.iter().map(|r| r.heel).fold(f64::INFINITY, f64::min);
    assert!(min_heel < -1.0, "F_H only fell to {min_heel}");
    assert!(last(&rows).theta < -0.2, "θ {}", last(&rows).theta);
}

/// Nodes started in no particular order, as a launch file starts them: a CoP estimator
/// that comes 2.5 s after the simulator began its step-0 handshake (more than twice the
/// controller's 1 s `watchdog.lockstep_deadline`) leaves the run bit-identical to one
/// started in order. The controller does not answer a step before its first CoP has come
/// (the deadline is for an input that stopped, not for one that has not started yet), and
/// the simulator re-sends step 0 until it is answered. Before, the controller answered
/// steps 0 and 1 with its safe hold, one deadline each, and the run differed from step 2:
/// what `tests/rclpy`'s rclpy-simulator run once showed in CI (torque −0.008181 instead of
/// −0.008200 at step 2, the hold's −K_p θ − K_d θ' without gravity compensation).
#[test]
fn a_cop_estimator_started_late_leaves_the_lockstep_run_bit_identical() {
    let params = ["sim_robot:duration:=2.0"];
    let (code, reference, _g) = lockstep(&params);
    assert_eq!(code, 0);
    let (g, code, csv) = integration_tests::Graph::run_with_late_cop_estimator(
        "config/ito2017_table1.yaml",
        &params,
        Duration::from_millis(2500),
    );
    assert_eq!(code, Some(0), "{}", g.logs());
    let rows = integration_tests::read_csv(&csv);
    assert_eq!(rows.len(), reference.len(), "{}", g.logs());
    let first_diff = reference
        .iter()
        .zip(&rows)
        .position(|(x, y)| x.raw != y.raw);
    assert_eq!(
        first_diff,
        None,
        "the run with a late CoP estimator differs from row {first_diff:?}: {}",
        g.logs()
    );
    assert!(
        g.log("balance_controller")
            .contains("waiting for the first cop"),
        "the controller never said it waited: {}",
        g.logs()
    );
}
