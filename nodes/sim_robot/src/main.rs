//! `sim_robot`: the planar model of Ito 2017 as a ROS 2 node. Publishes `/clock`,
//! `joint_states`, `load_cells` and `sim/ground_truth` for each step and applies the
//! effort on `joint_commands`. Lockstep: step k+1 only after the command stamped t_k
//! arrives (bit-reproducible); realtime: steps on the wall clock, holding the last command.
//! Exit status: 0 run completed, 3 the robot fell, 2 bad parameters, 1 a peer went silent.

// Outside data (samples, parameters, URDF files) is never indexed unchecked (#20).
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

mod commander;
mod csv_out;
mod multibody;
mod multibody_setup;
mod params;
mod planar;
mod run;
mod runner;
mod sensors;
mod truth_viz;

use clap::Parser;
use node_runtime::CommonArgs;
use params::SimParams;

/// Simulated robot (planar model of Ito et al. 2017).
#[derive(Parser, Debug)]
#[command(name = "sim_robot", version, about)]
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
    dds_link::run_node::<Cli, SimParams>(
        "sim_robot",
        |c| &c.common,
        |_cli, cfg, node, shutdown| run::run(cfg, node, shutdown),
    )
}
