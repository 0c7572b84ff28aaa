//! The one node driver (issue #23): the loop every reactive node runs, written once. It
//! owns the poller, the `/clock` follower, the parameter services and the shutdown check,
//! and calls the node's [`NodeTask`] handlers: its sources registered once, `wake` after
//! every wake-up, `parameters` when a peer sets some. What a node does with its samples
//! stays the node's; how it waits for them, follows time and answers parameter requests
//! is the same for all, and the one place a realtime policy or a replay driver plugs in.

use crate::{NodeClock, ParamServer, Poller, RosNode};
use node_runtime::alloc_count::{PerPass, WARM_UP_PASSES};
use node_runtime::{NodeConfig, ParamSet, Shutdown};
use std::time::Duration;

/// What a node does between the driver's wake-ups.
pub trait NodeTask {
    /// Registers the task's own event sources (its subscriptions) on tokens below
    /// [`DRIVER_TOKENS`].
    fn register(&mut self, poller: &mut Poller) -> std::io::Result<()>;

    /// After each wake-up (a sample arrived, or the wait passed with none): take what
    /// arrived and act on it.
    fn wake(&mut self) -> anyhow::Result<()>;

    /// Parameters set at run time: the names in `changed`, with every value in `set`
    /// (already checked against their declared types and ranges). Default: nothing to do
    /// (the node's parameters are all read-only once it runs).
    fn parameters(&mut self, set: &ParamSet, changed: &[String]) {
        let _ = (set, changed);
    }
}

/// The poll tokens the driver keeps for itself (the `/clock` subscription) start here.
pub const DRIVER_TOKENS: usize = 1 << 20;

/// How long a stopping node waits for its reliable subscribers to acknowledge what it
/// published ([`RosNode::flush`]): a recorder that fell behind catches up from the
/// writer's history, which the process's exit would throw away. Below the 10 s that
/// launch_scripts/experiment.sh and the test graphs give a node between SIGINT and SIGKILL.
pub const EXIT_ACK_WAIT: Duration = Duration::from_secs(5);

/// What the driver did, for the node's exit report.
#[derive(Debug, Clone)]
pub struct Spun {
    /// Parameter requests answered.
    pub parameter_requests: u64,
    /// Allocations on the node's thread per pass of the loop (wait, `/clock`, parameter
    /// services, the task's `wake`: taking samples, computing, publishing), after the
    /// first [`WARM_UP_PASSES`]; all zero unless the binary counts
    /// ([`node_runtime::alloc_count::CountingAllocator`]).
    pub allocations: PerPass,
}

/// Runs `task` on `node` until shutdown: waits at most `wait` for a sample, follows
/// `/clock` when `use_sim_time` is set (as rclcpp does), answers the parameter services of
/// `cfg`'s parameters, and calls the task. A task's error ends the loop and is returned.
pub fn spin<P>(
    node: &mut RosNode,
    cfg: &NodeConfig<P>,
    shutdown: &Shutdown,
    wait: Duration,
    task: &mut impl NodeTask,
) -> anyhow::Result<Spun> {
    let mut poller = Poller::new()?;
    task.register(&mut poller)?;
    let mut clock = NodeClock::new(node, cfg.use_sim_time)?;
    clock.register(&mut poller, DRIVER_TOKENS)?;
    let mut params = ParamServer::new(node, cfg.param_set.clone())?;
    let mut allocations = PerPass::after_warm_up(WARM_UP_PASSES);
    allocations.lap(); // the first pass starts here
    while !shutdown.requested() {
        poller.wait(wait)?;
        clock.drain();
        let changed = params.poll_due();
        if !changed.is_empty() {
            task.parameters(params.params(), &changed);
        }
        task.wake()?;
        allocations.lap();
    }
    clock.log_exit();
    allocations.log("the node's thread per loop pass");
    for (topic, why) in node.flush(EXIT_ACK_WAIT) {
        log::warn!(
            "{topic}: a subscriber has not received everything published ({why} within {:.0} s of the stop); it misses the last samples",
            EXIT_ACK_WAIT.as_secs_f64()
        );
    }
    Ok(Spun {
        parameter_requests: params.served,
        allocations,
    })
}
