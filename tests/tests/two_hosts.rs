//! The loop across two hosts: the simulator (and a recorder) in one network namespace, the
//! estimators and the controller in another, talking UDP over a link (`fault_link`) that
//! is cut twice mid-run: for 0.1 s, then until the robot falls. Needs root for `ip netns`; where it is refused the test says
//! so and skips, unless `BALANCE_REQUIRE_NETNS=1` (the test command sets it when it runs
//! as root), which makes the refusal a failure.

use integration_tests::two_hosts::{run_case, Case, CaseError, Heal};
use std::time::Duration;

/// Skips, saying why (this machine cannot make network namespaces), or fails when the
/// test command asked for two hosts.
fn skip(err: &str) {
    if std::env::var("BALANCE_REQUIRE_NETNS").is_ok_and(|v| v == "1") {
        panic!("two hosts required (BALANCE_REQUIRE_NETNS=1) but: {err}");
    }
    eprintln!("SKIPPED: cannot make two hosts here ({err}); run as root to test across namespaces");
}

/// The margin of the robot side's timeout over its deadline (command_timeout + one
/// period): what the newest command was already old when the link went down (one loop
/// latency) and the simulator's tick lateness.
const MARGIN_S: f64 = 0.010;

#[test]
fn a_partition_times_the_robot_out_within_the_deadline_and_the_loop_recovers_when_it_heals() {
    // A 0.1 s cut (the robot outlives it), then one that lasts until the run ends (an
    // inverted pendulum without ankle torque does not outlive it: it falls in the damped
    // stop, and the run ends there). How long the fall takes depends on how close to its
    // (unstable) balance the controller had brought the body: 2.1 s of simulated time
    // from 4.1 s in, measured; from a deviation of 1e-16 rad (rounding), e^(5.7 t) would
    // take 6.3 s, so 12 s of run leave room for the worst.
    let mut case = Case::new("partitions 0.1 s and until the fall", &[], 12.0);
    case.partitions = vec![
        (
            Duration::from_secs(2),
            Heal::After(Duration::from_millis(100)),
        ),
        (
            Duration::from_secs(2),
            Heal::WhenTheSimulatorExits {
                at_most: Duration::from_secs(20),
            },
        ),
    ];
    let o = match run_case(&case) {
        Ok(o) => o,
        Err(CaseError::NoHosts(e)) => return skip(&e),
        Err(CaseError::Failed(e)) => panic!("{e}"),
    };
    println!("{o:#?}");
    // The link really carried the loop, and was really cut: the sensors crossed one way
    // and the commands the other (thousands of packets each), and the sensors of the
    // cuts (2 a step) were dropped; the controller's side, which answers sensors, then
    // sent only discovery traffic.
    for d in ["a_to_b", "b_to_a"] {
        assert!(
            o.link[d]["delivered"].as_u64().unwrap_or(0) > 4_000,
            "{d}: {}",
            o.link
        );
    }
    let cut = o.link["a_to_b"]["partitioned"].as_u64().unwrap_or(0);
    assert!(
        cut > 2_000,
        "{cut} sensor packets dropped by the partitions"
    );
    let deadline = 0.020 + 0.001; // command_timeout (the default) + one period
    for (i, cut) in o.cuts.iter().enumerate() {
        let to_timeout = cut
            .to_timeout_s
            .unwrap_or_else(|| panic!("cut {i}: no command timeout:\n{}", o.sim_log));
        assert!(
            to_timeout <= deadline + MARGIN_S,
            "cut {i}: command timeout {to_timeout} s after it"
        );
        // Not before the deadline either (the newest command was then at most one
        // loop latency old).
        assert!(
            to_timeout >= 0.020 - 0.005,
            "cut {i}: timed out {to_timeout} s after it"
        );
    }
    // Healed, the loop runs again at once: best-effort topics, nothing to repair, the
    // participants still matched (their lease is far longer than 2 s). 100 ms:
    // measured in milliseconds (README's table).
    let first = o.cuts[0];
    let to_recover = first
        .to_recover_s
        .unwrap_or_else(|| panic!("no commands after the short cut healed:\n{}", o.sim_log));
    assert!(
        to_recover <= 0.1,
        "commands again {to_recover} s after the heal"
    );
    // It fell in the long cut's damped stop, with no command since the cut.
    let t = o.fell_at.unwrap_or_else(|| {
        panic!(
            "the robot outlived the second cut (exit {:?}, theta {} rad at the end):\n{}",
            o.code, o.theta_end, o.sim_log
        )
    });
    assert_eq!(o.code, Some(3), "fell at {t} s but exit {:?}", o.code);
    assert!(o.timed_out_at_end, "fell at {t} s, not in the timeout");
    // The recorder on the robot's host wrote all it received, through both cuts. The
    // simulator's joint_states beside it are best effort (as experiment.sh --realtime):
    // under load a sample can be dropped before the recorder reads it, so 99 % of the
    // steps, as in recording.rs (measured: every step, also with a build beside it).
    assert_eq!(o.recorder.0, o.recorder.1, "the recorder lost messages");
    let steps = o.steps + 1;
    assert!(
        o.joint_states_steps_recorded as f64 >= 0.99 * steps as f64
            && o.joint_states_steps_recorded <= steps,
        "steps of joint_states recorded on the robot's host: {} of {steps}",
        o.joint_states_steps_recorded
    );
}
