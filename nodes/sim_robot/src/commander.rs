//! The robot side's one commander (`docs/safety.md`): `joint_commands` are applied only
//! from the writer of the node the `commander` parameter names (or, when it is empty, of
//! the first node to send); any other writer's samples are dropped, counted and logged
//! once with the writer's node and GUID. Setting `commander` at run time is the handover.
//! The choice is announced on `commander` (latched), for controllers and for users.

use balance_msgs::{Commander, Header, Time};
use dds_link::{NodeDirectory, Publisher, RosNode, TopicWriters};
use node_runtime::commander::{ambiguous, guid_hex, Arbiter};
use node_runtime::{NodeIdentity, NodeStats, ParamValue};
use std::time::{Duration, Instant};

/// How often the arbitration looks for a second process running its commander's name.
const AMBIGUITY_CHECK: Duration = Duration::from_millis(200);

/// The arbitration of one command topic, with what it needs of the graph.
pub struct Arbitration {
    arbiter: Arbiter,
    directory: NodeDirectory,
    writers: TopicWriters,
    announce: Publisher<Commander>,
    /// The revision and intruder count last announced.
    announced: Option<(u64, usize)>,
    /// This node's identity: a relative `commander` is in its namespace.
    identity: NodeIdentity,
    /// The stamp [ns] at the newest handover (0: none), for the stats.
    handover_stamp: u64,
    /// The writers named as the commander in more than one process, when last looked
    /// (`ambiguous`), and when that was: while there are any, a robot without a commander
    /// obeys nothing.
    contenders: Vec<[u8; 16]>,
    checked: Option<Instant>,
    ambiguous_samples: u64,
}

impl Arbitration {
    /// For the topic `joint_commands`, obeying `commander` (a node name; empty: the first
    /// to send).
    pub fn new(node: &mut RosNode, commander: &str) -> anyhow::Result<Self> {
        let identity = node.identity().clone();
        let wanted = qualify(&identity, commander)?;
        let arbiter = Arbiter::new(&wanted);
        match arbiter.wanted() {
            Some(n) => log::info!("commander: {n}; joint_commands from any other node are refused"),
            None => log::info!(
                "commander: the first controller to send (commander is empty); then only it"
            ),
        }
        Ok(Self {
            arbiter,
            directory: NodeDirectory::new(node)?,
            writers: TopicWriters::new(node, "joint_commands")?,
            announce: node.publisher("commander", dds_link::qos::latched())?,
            announced: None,
            identity,
            handover_stamp: 0,
            contenders: Vec::new(),
            checked: None,
            ambiguous_samples: 0,
        })
    }

    /// Whether a valid sample from writer `w` is applied (the commander's) or dropped.
    pub fn admit(&mut self, w: &[u8; 16]) -> bool {
        if self.checked.is_none_or(|t| t.elapsed() >= AMBIGUITY_CHECK) {
            self.checked = Some(Instant::now());
            self.check_ambiguity();
        }
        // Before it has a commander the robot cannot choose between two processes of the
        // name; once it has one (chosen while the name was unique) it keeps it, and the
        // judge refuses the other as any other writer.
        if !self.contenders.is_empty() && self.arbiter.commander().is_none() {
            self.ambiguous_samples += 1;
            return false;
        }
        let (directory, writers) = (&mut self.directory, &self.writers);
        let node = directory.node_of(w);
        self.arbiter.judge(*w, node, |b| writers.alive(b)).applies()
    }

    /// Whether the commander's name is run by more than one process now (two launches of
    /// one graph on a domain), said once per episode: a robot without a commander yet then
    /// obeys neither, since it cannot tell which is its own (in realtime the command
    /// timeout takes over, in lockstep the run waits and its handshake names the cause).
    fn check_ambiguity(&mut self) {
        let Some(wanted) = self.arbiter.wanted().map(str::to_string) else {
            return;
        };
        self.directory.poll();
        let directory = &self.directory;
        let listed: Vec<([u8; 16], Option<&str>)> = self
            .writers
            .list()
            .into_iter()
            .map(|w| (w, directory.known_node_of(&w)))
            .collect();
        let now = ambiguous(&wanted, &listed);
        if now.is_empty() && !self.contenders.is_empty() {
            log::warn!("one process runs {wanted} again: its joint_commands are obeyed again");
        } else if !now.is_empty() && self.contenders.is_empty() {
            let what = match self.arbiter.commander() {
                Some((w, _)) => format!(
                    "it keeps obeying writer {}, chosen while the name was unique, and refuses the others",
                    guid_hex(w)
                ),
                None => "the robot cannot tell which one is its own, so it obeys neither".into(),
            };
            log::error!(
                "{} writers of joint_commands in different processes belong to a node named {wanted}, the commander ({}): ROS 2 node names must be unique on a domain; {what}; give the other graph its own ROS_DOMAIN_ID or namespace",
                now.len(),
                now.iter().map(guid_hex).collect::<Vec<_>>().join(", ")
            );
        }
        self.contenders = now;
    }

    /// The writers of `joint_commands` discovery knows, each with its node where
    /// ros_discovery_info named it: what a failed handshake reports, so that a
    /// controller never discovered is told apart from one whose commands never arrived.
    pub fn describe_writers(&mut self) -> String {
        let writers = self.writers.list();
        if writers.is_empty() {
            return "no writer of joint_commands discovered".to_string();
        }
        let named: Vec<String> = writers
            .iter()
            .map(|w| {
                format!(
                    "{} ({})",
                    self.directory.node_of(w).unwrap_or("node unknown"),
                    guid_hex(w)
                )
            })
            .collect();
        format!(
            "{} writer(s) of joint_commands discovered: {}; {} sample(s) refused, {} from a writer whose node was unknown",
            writers.len(),
            named.join(", "),
            self.arbiter.refused_samples(),
            self.arbiter.unidentified_samples()
        ) + &if self.ambiguous_samples > 0 {
            format!(
                "; {} refused while two processes ran the commander's name",
                self.ambiguous_samples
            )
        } else {
            String::new()
        }
    }

    /// A new value of the `commander` parameter at `stamp_ns`: the handover.
    pub fn on_param(&mut self, value: Option<&ParamValue>, stamp_ns: u64) -> anyhow::Result<()> {
        let name = match value {
            Some(ParamValue::String(s)) => s.clone(),
            other => anyhow::bail!("commander must be a string, got {other:?}"),
        };
        let to = qualify(&self.identity, &name)?;
        self.arbiter.hand_over(&to);
        self.handover_stamp = stamp_ns;
        Ok(())
    }

    /// Announces the commander on `commander` when it or the intruders changed.
    pub fn announce(&mut self, stamp_ns: u64) -> anyhow::Result<()> {
        let intruders = self.arbiter.intruders().count();
        let now = (self.arbiter.revision(), intruders);
        if self.announced == Some(now) {
            return Ok(());
        }
        self.announced = Some(now);
        let (node, writer_guid) = match self.arbiter.commander() {
            Some((w, n)) => (n.to_string(), guid_hex(w)),
            None => (
                self.arbiter.wanted().unwrap_or_default().to_string(),
                String::new(),
            ),
        };
        let msg = Commander {
            header: Header {
                stamp: Time::from_nanos(stamp_ns),
                frame_id: String::new(),
            },
            node,
            writer_guid,
            handovers: self.arbiter.handovers(),
            intruders: intruders as u64,
            refused_samples: self.arbiter.refused_samples(),
        };
        dds_link::publish(&self.announce, msg, "commander")
    }

    /// The tallies into the node's stats, and each intruder into the log once more.
    pub fn report(&self, stats: &mut NodeStats, dt_ns: u64) {
        stats.add(
            "commands_from_other_writers",
            self.arbiter.refused_samples(),
        );
        stats.add("commands_unidentified", self.arbiter.unidentified_samples());
        stats.add("commands_ambiguous", self.ambiguous_samples);
        stats.add("other_writers", self.arbiter.intruders().count() as u64);
        stats.add("handovers", self.arbiter.handovers());
        stats.add("handover_step", self.handover_stamp / dt_ns.max(1));
        for (w, node, n) in self.arbiter.intruders() {
            log::warn!(
                "refused {n} joint_commands from {} (writer {})",
                node.unwrap_or("a node never in ros_discovery_info"),
                guid_hex(w)
            );
        }
    }
}

/// `name` fully qualified in the node's namespace, as ROS resolves a relative node name;
/// absolute names stay, and empty (the first to send) stays empty.
fn qualify(identity: &NodeIdentity, name: &str) -> anyhow::Result<String> {
    if name.is_empty() {
        return Ok(String::new());
    }
    identity
        .expand(name)
        .map_err(|e| anyhow::anyhow!("commander `{name}` is not a node name: {e}"))
}

#[cfg(test)]
mod tests {
    use node_runtime::NodeIdentity;

    #[test]
    fn relative_names_join_the_namespace() {
        let id = |ns: &str| NodeIdentity {
            name: "sim_robot".into(),
            namespace: ns.into(),
        };
        let q = |ns: &str, n: &str| super::qualify(&id(ns), n).unwrap();
        assert_eq!(q("/", "ctl"), "/ctl");
        assert_eq!(q("/robot1", "ctl"), "/robot1/ctl");
        assert_eq!(q("/robot1", "/other/ctl"), "/other/ctl");
        assert_eq!(q("/robot1", ""), "");
        assert!(super::qualify(&id("/"), "bad name!").is_err());
    }
}
