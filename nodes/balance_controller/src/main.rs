//! `balance_controller`: the balance laws of Ito 2017 and Hyon 2007 as a ROS 2 node, one
//! law per process (`law`): the planar ankle law (`ankle_planar.rs`), the biped ankle law
//! (`ankle_biped.rs`) or the full-body law (`full_body.rs`), each the library's
//! `balance_core::controller` implementation wired to topics. Reads `kinematic_state` (and
//! `cop`), publishes the efforts on `joint_commands` (sensor_msgs/JointState, stamped with
//! the sensor stamp it answers) and `controller/status`. A watchdog switches to a safe hold
//! when an input is late or invalid, says why in the status, and recovers when inputs return.

// Outside data (samples, parameters) is never indexed unchecked (#20): clippy's
// indexing_slicing is an error in this crate's code; its tests may index.
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

mod ankle_biped;
mod ankle_planar;
mod command_gate;
mod composed;
mod end_to_end;
mod full_body;
mod gain_design;
mod joint_hold;
mod joint_output;
mod model_from_urdf;
mod params;
mod reach;
mod sensors;
mod trip_log;

use clap::Parser;
use dds_link::RosNode;
use node_runtime::{CommonArgs, NodeConfig, Shutdown};
use params::ControllerParams;

/// Balance controller (Ito et al. 2017 ankle laws).
#[derive(Parser, Debug)]
#[command(name = "balance_controller", version, about)]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
}

/// Allocations counted per thread, so that the loop reports what it allocates at exit
/// (`node_runtime::alloc_count`).
#[global_allocator]
static ALLOCATOR: node_runtime::alloc_count::CountingAllocator =
    node_runtime::alloc_count::CountingAllocator;

fn main() -> std::process::ExitCode {
    dds_link::run_node::<Cli, ControllerParams>(
        "balance_controller",
        |c| &c.common,
        |_c, cfg, node, sd| run(cfg, node, sd),
    )
}

/// The parameters completed (the pendulum from the URDF, the designed gains), then the
/// configured law until shutdown.
fn run(
    mut cfg: NodeConfig<ControllerParams>,
    node: RosNode,
    shutdown: Shutdown,
) -> anyhow::Result<u8> {
    model_from_urdf::apply(&mut cfg)?;
    gain_design::apply(&mut cfg)?;
    match cfg.params.law {
        params::Law::FullBody => full_body::run(cfg, node, shutdown),
        params::Law::AnkleBiped => ankle_biped::run(cfg, node, shutdown),
        params::Law::AnkleGrf => ankle_planar::run(cfg, node, shutdown),
    }
}
