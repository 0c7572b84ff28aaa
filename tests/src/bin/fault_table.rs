//! `fault_table`: the loop across two hosts under each network fault, as a Markdown table
//! (README, "The loop across two hosts"). Each case is Table 1 in realtime with the
//! simulator and a recorder on the robot's host and the estimators and the controller on
//! the other, joined by `fault_link` ([`integration_tests::two_hosts`]). Run by
//! `launch_scripts/faults.sh`; needs root (network namespaces).
//!
//! `fault_table [SECONDS] [CASE...]`: each run's length (default 10 s) and the cases to
//! run by name (default all).

use integration_tests::noisy::Noise;
use integration_tests::two_hosts::{run_case, Case, Heal, Outcome};
use std::time::Duration;

fn cases(seconds: f64) -> Vec<Case> {
    let mut partition = Case::new("partition 2 s", &[], seconds);
    partition.partitions = vec![(Duration::from_secs(3), Heal::After(Duration::from_secs(2)))];
    let mut short = Case::new("partition 0.1 s", &[], seconds);
    short.partitions = vec![(
        Duration::from_secs(3),
        Heal::After(Duration::from_millis(100)),
    )];
    let mut one_host = Case::new("one host (loopback, no link)", &[], seconds);
    one_host.one_host = true;
    let mut churn = Case::new("one host, a participant joining every 100 ms", &[], seconds);
    churn.one_host = true;
    churn.noise = Some(Noise::Churn {
        period: Duration::from_millis(100),
    });
    let mut flood = Case::new(
        "one host, 100 kHz of joint_commands from a stranger",
        &[],
        seconds,
    );
    flood.one_host = true;
    flood.noise = Some(Noise::Flood { rate: 100_000 });
    vec![
        one_host,
        Case::new("no fault", &[], seconds),
        Case::new("loss 1 %", &["--loss", "1"], seconds),
        Case::new("loss 5 %", &["--loss", "5"], seconds),
        Case::new(
            "delay 2 ms ± 0.5 ms",
            &["--delay-ms", "2", "--jitter-ms", "0.5"],
            seconds,
        ),
        Case::new("duplicate 5 %", &["--duplicate", "5"], seconds),
        Case::new(
            "reorder 25 % (delay 1 ms)",
            &["--delay-ms", "1", "--reorder", "25"],
            seconds,
        ),
        short,
        partition,
        churn,
        flood,
    ]
}

fn ms(x: Option<f64>) -> String {
    x.map_or("–".into(), |s| format!("{:.1}", s * 1e3))
}

fn row(o: &Outcome) -> String {
    let first = o.cuts.first();
    let lost = |d: &str| {
        o.link[d]["lost"].as_u64().unwrap_or(0) + o.link[d]["partitioned"].as_u64().unwrap_or(0)
    };
    let packets = |d: &str| o.link[d]["packets"].as_u64().unwrap_or(0);
    format!(
        "| {} | {} | {:.2} % | {} | {} | {} | {} | {:.4} | {} of {} / {} of {} | {} of {} | {} of {} |",
        o.case.name,
        o.steps,
        100.0 * o.deadline_misses as f64 / o.steps.max(1) as f64,
        o.command_timeouts,
        ms(first.and_then(|c| c.to_timeout_s)),
        ms(first.and_then(|c| c.to_recover_s)),
        o.fell_at
            .map_or("no".to_string(), |t| format!("at {t:.2} s")),
        o.theta_end,
        lost("a_to_b"),
        packets("a_to_b"),
        lost("b_to_a"),
        packets("b_to_a"),
        o.recorder.1,
        o.recorder.0,
        o.joint_states_steps_recorded,
        o.steps + 1
    )
}

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seconds = args
        .first()
        .and_then(|a| a.parse::<f64>().ok())
        .unwrap_or(10.0);
    let wanted: Vec<&String> = args.iter().filter(|a| a.parse::<f64>().is_err()).collect();
    println!(
        "| case | steps | deadline misses | robot-side timeouts | partition → timeout [ms] | heal → commands [ms] | fell | θ end [rad] | packets dropped robot→ctl / ctl→robot | bag: written of received | steps in the bag's joint_states |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for case in cases(seconds) {
        if !wanted.is_empty() && !wanted.iter().any(|w| case.name.starts_with(w.as_str())) {
            continue;
        }
        eprintln!("fault_table: {} ({} s)", case.name, case.seconds);
        match run_case(&case) {
            Ok(o) => {
                if std::env::var_os("FAULT_TABLE_LOGS").is_some() {
                    eprintln!("{}\n{}", o.sim_log, o.logs);
                }
                if let Some(n) = o.noise_count {
                    eprintln!(
                        "fault_table: the noisy peer: {n} (participants joined or samples sent)"
                    );
                }
                for l in o
                    .sim_log
                    .lines()
                    .filter(|l| l.contains("realtime loop latency"))
                {
                    eprintln!("fault_table: {l}");
                }
                println!("{}", row(&o));
            }
            Err(e) => {
                eprintln!("fault_table: {}: {e:?}", case.name);
                return std::process::ExitCode::from(2);
            }
        }
    }
    std::process::ExitCode::SUCCESS
}
