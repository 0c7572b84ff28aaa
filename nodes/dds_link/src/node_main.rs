//! The edge of every node binary: parse the command line, start logging, create the DDS
//! node, run the body, and map failures to exit codes (2: bad input, 1: runtime failure).

use crate::ros_node::RosNode;
use node_runtime::{
    logging, node_config, CommonArgs, NodeConfig, NodeParameters, Shutdown, StartupError,
};
use std::process::ExitCode;

/// Runs a node: `body` gets the parsed options, the configuration, the DDS node and the
/// shutdown flag, and returns the exit code.
pub fn run_node<C, P>(
    default_name: &str,
    common: fn(&C) -> &CommonArgs,
    body: impl FnOnce(C, NodeConfig<P>, RosNode, Shutdown) -> anyhow::Result<u8>,
) -> ExitCode
where
    C: clap::Parser,
    P: NodeParameters,
{
    let argv: Vec<String> = std::env::args().collect();
    let (cli, cfg) = match node_config::parse::<C, P>(default_name, &argv, common) {
        Ok(Some(x)) => x,
        Ok(None) => return ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("[FATAL] [{default_name}]: {e}");
            return ExitCode::from(node_runtime::EXIT_USAGE);
        }
    };
    logging::init(
        &cfg.identity.name,
        &cfg.log_level,
        cfg.dds_log_level.as_deref(),
    );
    let shutdown = match Shutdown::install() {
        Ok(s) => s,
        Err(e) => {
            log::error!("cannot install signal handlers: {e}");
            return ExitCode::from(1);
        }
    };
    // Before the DDS threads exist, so that they inherit the policy.
    let realtime = node_runtime::realtime::apply(cfg.common.rt_priority, cfg.common.mlockall);
    let _ = node_runtime::realtime::pin(&cfg.common.cpus);
    // Held until the node returns: the kernel keeps the limit while the file is open.
    let _cpu_latency =
        node_runtime::cpu_latency::request(cfg.common.cpu_latency_us, &cfg.common.cpus);
    let node = match RosNode::new(&cfg) {
        Ok(n) => n,
        Err(e) => {
            log::error!("{e}");
            // An unusable enclave is the user's files (bad input); anything else failed.
            let usage = matches!(e, crate::LinkError::Security(_));
            return ExitCode::from(if usage { node_runtime::EXIT_USAGE } else { 1 });
        }
    };
    if realtime.is_some_and(|r| r.fifo.is_ok()) {
        demote_discovery();
    }
    log::info!("started as {} on domain {}", node.fqn(), cfg.domain_id);
    match body(cli, cfg, node, shutdown) {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            if let Some(s) = e.downcast_ref::<StartupError>() {
                log::error!("{s}");
                ExitCode::from(node_runtime::EXIT_USAGE)
            } else {
                log::error!("{e:#}");
                ExitCode::from(1)
            }
        }
    }
}

/// rustdds's discovery thread (`std::thread::Builder::name` "RustDDS discovery thread",
/// as the kernel keeps it: 15 bytes).
const DISCOVERY_THREAD: &str = "RustDDS discove";

/// Puts rustdds's discovery thread back on the normal scheduler. It is off the loop's
/// path (samples travel through the participant's event-loop thread, which keeps the
/// node's SCHED_FIFO), but at the node's priority a participant joining the domain had
/// every node answer it at once, each unpreemptible on the loop's CPU until done: with a
/// participant joining every 100 ms the loop's p99 was 1.8–2.2 ms, 0.8–1.3 ms with the
/// thread demoted (docs/robustness.md).
fn demote_discovery() {
    match node_runtime::realtime::demote_threads(DISCOVERY_THREAD) {
        Ok(1) => log::info!("DDS discovery thread on the normal scheduler"),
        Ok(n) => log::warn!(
            "expected one DDS discovery thread ({DISCOVERY_THREAD:?}) to put on the normal scheduler, found {n}"
        ),
        Err(e) => log::warn!("cannot put the DDS discovery thread on the normal scheduler: {e}"),
    }
}

/// A configuration error found after parsing (exit code 2).
pub fn usage(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(StartupError::Usage(msg.into()))
}
