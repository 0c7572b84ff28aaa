//! `noisy_peer`: one of [`integration_tests::noisy`]'s peers as its own process, as a
//! stranger on the domain would be (issue #20, item 5; run by `bench graph --noise`).
//!
//! `noisy_peer --domain D --seconds S churn|flood|stalled|stalled_reliable`: prints the
//! peer's count (participants joined, samples sent, readers made) when it ends, after S
//! seconds or on SIGINT/SIGTERM.

use clap::Parser;
use integration_tests::noisy::{Noise, Noisy};
use std::time::{Duration, Instant};

#[derive(Parser, Debug)]
#[command(
    name = "noisy_peer",
    about = "A peer that loads a graph without breaking a sample"
)]
struct Cli {
    /// ROS domain id.
    #[arg(long)]
    domain: u16,
    /// Seconds to run.
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    /// churn, flood, stalled or stalled_reliable.
    noise: String,
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let Some(noise) = Noise::by_name(&cli.noise) else {
        eprintln!(
            "noisy_peer: unknown noise {:?} (churn, flood, stalled, stalled_reliable)",
            cli.noise
        );
        return std::process::ExitCode::from(2);
    };
    let stop = match node_runtime::shutdown::Shutdown::install() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("noisy_peer: cannot install the signal handlers: {e}");
            return std::process::ExitCode::from(1);
        }
    };
    let peer = Noisy::start(cli.domain, noise);
    let start = Instant::now();
    while !stop.requested() && start.elapsed().as_secs_f64() < cli.seconds {
        std::thread::sleep(Duration::from_millis(10));
    }
    println!("{}", peer.finish());
    std::process::ExitCode::SUCCESS
}
