//! `balance_controller`: the ankle law of Ito 2017 as a ROS 2 node. Reads `kinematic_state`
//! and `cop`, publishes the effort on `joint_commands` (sensor_msgs/JointState, stamped with
//! the sensor stamp it answers) and `controller/status`. A watchdog switches to a safe hold
//! when an input is late or invalid, says why in the status, and recovers when inputs return.

mod ankle_biped;
mod command_gate;
mod control;
mod end_to_end;
mod full_body;
mod gain_design;
mod joint_hold;
mod model_from_urdf;
mod params;
mod reach;
mod sensors;
mod trip_log;

use clap::Parser;
use node_runtime::CommonArgs;
use params::ControllerParams;

/// Balance controller (Ito et al. 2017 ankle laws).
#[derive(Parser, Debug)]
#[command(name = "balance_controller", version, about)]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
}

fn main() -> std::process::ExitCode {
    dds_link::run_node::<Cli, ControllerParams>(
        "balance_controller",
        |c| &c.common,
        |_c, cfg, node, sd| control::run(cfg, node, sd),
    )
}
