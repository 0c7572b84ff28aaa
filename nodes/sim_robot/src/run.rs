//! `sim_robot`'s entry: the plant for the `model` parameter, then the loop.

use crate::multibody::MultibodyPlant;
use crate::params::SimParams;
use crate::planar::PlanarPlant;
use crate::runner::{wait_for_subscribers, Outcome, Plant, Runner};
use balance_msgs::{JointState, LoopTiming};
use dds_link::{qos, qos::loop_qos, Input, RosNode};
use node_runtime::{NodeConfig, Shutdown};

/// Runs `plant` to the end and returns the exit status.
fn drive<P: Plant>(
    plant: P,
    cfg: &NodeConfig<SimParams>,
    node: &mut RosNode,
    shutdown: Shutdown,
) -> anyhow::Result<u8> {
    let p = cfg.params.clone();
    let cmd = Input::new(
        node.subscription::<JointState>("joint_commands", loop_qos(p.loop_qos))?,
        "joint_commands",
    );
    let timing = node.publisher::<LoopTiming>("loop_timing", qos::default_qos())?;
    let params = dds_link::ParamServer::new(node, cfg.param_set.clone())?;
    let arbitration = crate::commander::Arbitration::new(node, &p.commander)?;
    let steps = (p.duration / p.dt).round() as u64;
    log::info!("{} mode, dt {} s, {} steps", p.mode, p.dt, steps);
    if !wait_for_subscribers(node, &p, &shutdown)? {
        return Ok(0);
    }
    let mut runner = Runner::new(plant, p.clone(), cmd, timing, params, arbitration, shutdown)?;
    let outcome = runner.run(steps)?;
    runner
        .stats
        .finish("sim_robot", cfg.common.stats.as_deref());
    drop(runner);
    Ok(match outcome {
        Outcome::Completed => {
            log::info!("run completed");
            0
        }
        Outcome::Fell(t) => {
            log::warn!("the robot fell at t = {t:.3} s");
            if p.stop_on_fall {
                3
            } else {
                0
            }
        }
        Outcome::Interrupted => {
            log::info!("interrupted");
            0
        }
    })
}

pub fn run(
    cfg: NodeConfig<SimParams>,
    mut node: RosNode,
    shutdown: Shutdown,
) -> anyhow::Result<u8> {
    let code = if cfg.params.model == crate::params::PlantModel::Urdf {
        let plant = MultibodyPlant::new(&cfg.params, &mut node)?;
        drive(plant, &cfg, &mut node, shutdown)?
    } else {
        let plant = PlanarPlant::new(&cfg.params, &mut node)?;
        drive(plant, &cfg, &mut node, shutdown)?
    };
    drop(node);
    Ok(code)
}
