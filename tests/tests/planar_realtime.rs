//! The planar loop in realtime (1 kHz on the wall clock). These measure timing on two
//! cores, so they run one at a time (a lock) and in their own test binary.

use integration_tests::kill::kill_mid_run;
use integration_tests::{Graph, Table};
use std::sync::Mutex;
use std::time::{Duration, Instant};

static SERIAL: Mutex<()> = Mutex::new(());

const REALTIME: [&str; 2] = [
    "sim_robot:mode:=realtime",
    "balance_controller:mode:=realtime",
];

#[test]
fn table1_in_realtime_reaches_the_same_final_posture() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let mut g = Graph::start("config/ito2017_table1.yaml", &REALTIME);
    let (code, rows) = g.run_sim(Duration::from_secs(120));
    assert_eq!(code, 0, "{}", g.logs());
    let r = rows.last().unwrap();
    assert!((r.t - 15.0).abs() < 1e-9);
    // Same equilibrium as lockstep (theta_f = -alpha); a 1-2 ms loop delay only changes the
    // transient. 2e-3 rad allows for the slower settling of a delayed loop.
    assert!(
        (r.theta + 0.1).abs() < 2e-3,
        "theta {}; {}",
        r.theta,
        g.logs()
    );
    let lat: Vec<f64> = rows
        .iter()
        .map(|r| r.latency_us)
        .filter(|x| x.is_finite())
        .collect();
    assert!(lat.len() > 10_000, "commands measured: {}", lat.len());
    assert!(
        g.log("sim_robot").contains("realtime loop latency"),
        "{}",
        g.logs()
    );
}

#[test]
fn killing_the_cop_estimator_trips_the_watchdog_within_the_deadline() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let mut params = REALTIME.to_vec();
    params.push("sim_robot:duration:=8.0");
    // Well under way (the handshake takes a few hundred ms).
    let run = kill_mid_run(
        "config/ito2017_table1.yaml",
        &params,
        Duration::from_secs(4),
        "cop_estimator",
    );
    let (g, csv) = (&run.graph, &run.csv);
    assert_eq!(
        run.code,
        Some(0),
        "the robot must not fall in safe mode: {}",
        g.logs()
    );
    // A latency spike beyond the deadline before the kill is a real (and counted) trip;
    // the one that counts here is the safe mode after the kill, from the recorded
    // controller/status. Deadline 5 ms after the last /cop (which is at most ~1 ms older
    // than the kill), plus the 1 ms poll and scheduling on two busy cores. Measured on this
    // 2-core VM: 5-15 ms beside a CPU hog (10 runs), once 29.8 ms in a full suite on a
    // noisy host (the lockstep loop ran 5x slower then): 50 ms.
    let entry = run.safe_mode_after_kill(0.05, "cop older than 0.005 s");
    println!("planar safe mode after the kill: {entry:?}");
    assert!(
        g.log("balance_controller").contains("holding posture"),
        "{}",
        g.logs()
    );
    // The safe hold keeps the posture it entered with.
    let rows = integration_tests::read_csv(csv);
    let end = rows.last().unwrap();
    assert!(
        (end.theta + 0.1).abs() < 0.01,
        "theta {} after safe hold",
        end.theta
    );
    assert!(rows.iter().all(|r| r.contact == "flat"));
}

/// The simulator's realtime figures from its closing log line: (short-window misses,
/// rephased ticks, lag [ms]).
fn overrun_figures(log: &str) -> (u64, u64, f64) {
    let line = log
        .lines()
        .find(|l| l.contains("realtime loop latency"))
        .unwrap_or_else(|| panic!("no closing line:\n{log}"));
    let before = |tail: &str| -> f64 {
        let head = &line[..line.find(tail).unwrap_or_else(|| panic!("{tail}? {line}"))];
        head.split_whitespace().last().unwrap().parse().unwrap()
    };
    (
        before(" of them in a window") as u64,
        before(" late ticks rephased") as u64,
        before(" ms behind the wall clock"),
    )
}

/// Stops the simulator's process for `stall` mid-run (as a host that deschedules it) and
/// returns its log and the run's wall time from the handshake.
fn stalled_run(overrun: &str, stall: Duration) -> (String, Duration) {
    let mut params = REALTIME.to_vec();
    params.push("sim_robot:duration:=3.0");
    let g = Graph::start("config/ito2017_table1.yaml", &params);
    let (mut sim, _) = g.spawn_sim_with(&[&format!("sim_robot:realtime_overrun:={overrun}")]);
    g.wait_for_handshake(Duration::from_secs(30), Duration::from_millis(5));
    let running = Instant::now();
    std::thread::sleep(Duration::from_millis(1500));
    integration_tests::pause_process(&sim, stall);
    let status = sim.wait().unwrap();
    let wall = running.elapsed();
    assert_eq!(status.code(), Some(0), "{}", g.logs());
    (g.log("sim_robot"), wall)
}

#[test]
fn a_stalled_simulator_rephases_or_catches_up_as_configured() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let stall = Duration::from_millis(60);
    // rephase (the default): the world waits out the stall; no window is cut short, and
    // the run takes the stall longer on the wall clock.
    let (log, wall) = stalled_run("rephase", stall);
    let (short, rephased, lag_ms) = overrun_figures(&log);
    assert!(rephased >= 1, "{log}");
    assert!(lag_ms >= 55.0, "lag {lag_ms} ms: {log}");
    assert_eq!(short, 0, "{log}");
    assert!(wall >= Duration::from_millis(3055), "{wall:?}");
    // catch_up: the ~60 steps the stall skipped follow back to back, and their commands
    // cannot be in: each is a miss in a window the simulator's own late tick cut short.
    let (log, _) = stalled_run("catch_up", stall);
    let (short, rephased, lag_ms) = overrun_figures(&log);
    assert_eq!((rephased, lag_ms), (0, 0.0), "{log}");
    assert!(short >= 40, "{short} short-window misses: {log}");
}

/// The robot side times out (sim_robot's `command_timeout`, default 20 ms of simulated
/// time since the step the newest command answered): with the controller killed, the
/// simulator stops applying its last torque within the timeout and one period, and damps
/// the ankle instead (tau = -D theta', D = `command_timeout_damping`), saying so in its log
/// and trajectory.csv, to the end of the run (with no ankle torque the body may fall).
#[test]
fn killing_the_controller_times_the_command_out_on_the_robot_side() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let mut params = REALTIME.to_vec();
    params.push("sim_robot:duration:=5.0");
    let mut g = Graph::start("config/ito2017_table1.yaml", &params);
    let (mut sim, csv) = g.spawn_sim();
    g.wait_for_handshake(Duration::from_secs(60), Duration::from_millis(10));
    std::thread::sleep(Duration::from_secs(2));
    g.signal("balance_controller", "KILL");
    let code = sim.wait().unwrap().code();
    assert!(
        matches!(code, Some(0) | Some(3)),
        "{:?}: {}",
        code,
        g.logs()
    );
    let log = g.log("sim_robot");
    let line = log
        .lines()
        .find(|l| l.contains("command timeout at t = "))
        .unwrap_or_else(|| panic!("no command timeout: {log}"));
    let number_after = |tag: &str| -> f64 {
        let rest = &line[line.find(tag).unwrap() + tag.len()..];
        rest.split_whitespace().next().unwrap().parse().unwrap()
    };
    let (at, answered) = (
        number_after("command timeout at t = "),
        number_after("answered t = "),
    );
    println!("command timeout at t = {at} s, the newest command answered t = {answered} s");
    assert!(
        at - answered <= 0.020 + 0.001 + 1e-9,
        "timed out {} s after the newest command's step",
        at - answered
    );
    assert!(!log.contains("commands again"), "{log}");
    let rows = Table::read(&csv);
    let (t, tau, rate) = (
        rows.column("t"),
        rows.column("tau"),
        rows.column("theta_dot"),
    );
    let flags = rows.text("command_timed_out");
    let k0 = t.iter().position(|&x| x >= at - 1e-9).unwrap();
    assert!(k0 > 0 && flags[k0 - 1] == "false", "timed out before {at}");
    for k in k0..t.len() {
        assert_eq!(flags[k], "true", "t = {}", t[k]);
        // The step to k applied -D theta' of step k-1 (D = 1 N m s/rad, the default).
        let damping = 1.0;
        let expected = -damping * rate[k - 1];
        assert!(
            (tau[k] - expected).abs() <= 1e-12 * expected.abs().max(1.0),
            "t = {}: tau {} instead of {expected}",
            t[k],
            tau[k]
        );
    }
    // The last command (2 s into Table 1's transient: about -0.07 N m) was not kept.
    assert!(
        (tau[k0] - tau[k0 - 1]).abs() > 1e-3,
        "the last torque {} went on: {}",
        tau[k0 - 1],
        tau[k0]
    );
}

/// A CoP estimator that comes 2 s after the simulator began its step-0 handshake (over a
/// lossy link between two hosts its discovery can take that long): the controller answers
/// nothing before its first CoP, so the run starts only once every path is connected, and
/// the robot balances. Before, the watchdog tripped on the handshake's 200 ms re-sends,
/// the safe hold answered step 0, the robot started, and when the hold recovered no
/// command came without a CoP: the robot side timed out and the robot fell 0.6 s in (what
/// 2 of 10 runs with 5 % loss between two hosts showed, `launch_scripts/faults.sh`).
#[test]
fn a_cop_estimator_started_late_delays_the_start_and_the_robot_balances() {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let params = [REALTIME[0], REALTIME[1], "sim_robot:duration:=8.0"];
    let (g, code, csv) = Graph::run_with_late_cop_estimator(
        "config/ito2017_table1.yaml",
        &params,
        Duration::from_secs(2),
    );
    // 3: the robot fell.
    assert_eq!(code, Some(0), "{}", g.logs());
    let rows = integration_tests::read_csv(&csv);
    let last = rows.last().unwrap();
    assert!((last.t - 8.0).abs() < 1e-9);
    assert!(
        (last.theta + 0.1).abs() < 5e-3,
        "theta {}; {}",
        last.theta,
        g.logs()
    );
    let log = g.log("balance_controller");
    assert!(log.contains("waiting for the first cop"), "{}", g.logs());
    // The handshake lasted until the CoP estimator was up: at least the 2 s it came late.
    let took = g.handshake_seconds();
    assert!(took > 1.5, "handshake took {took} s: {}", g.logs());
}
