//! The controller's side of one commander per robot (`docs/safety.md`): it watches its
//! `joint_commands` topic for other writers and the robot side's `commander`
//! announcement. Alone, or named by the robot, it sends; with another writer there and
//! not named, an `exclusive` controller (the default) sends nothing, holding its newest
//! command, until the conflict is gone or a handover names it (then the held command goes
//! out: in lockstep, the one for the step the robot is waiting on). Every other writer is
//! logged once by node name, and the state goes into `controller/status`.

use balance_msgs::{Commander, ControllerStatus, JointState};
use dds_link::{Input, NodeDirectory, Publisher, RosNode, TopicWriters};
use node_runtime::commander::{guid_hex, permission, Announced, Permission, WriterId};
use node_runtime::NodeStats;
use std::collections::BTreeSet;
use std::time::{Duration, Instant};

/// How often discovery is asked for the topic's writers (a copy of the discovery
/// database: not every cycle of the 1 kHz loop).
const CHECK_EVERY: Duration = Duration::from_millis(100);

/// How many robot sides' announcements are kept (the oldest goes first).
const MAX_ROBOTS: usize = 16;

pub struct CommandGate {
    cmd: Publisher<JointState>,
    me: WriterId,
    me_node: String,
    exclusive: bool,
    writers: TopicWriters,
    directory: NodeDirectory,
    announcements: Input<Commander>,
    /// Each robot side's newest announcement, by the writer that announced it, the one
    /// heard from last at the end: on a domain with two robots (two launches of a graph)
    /// each names its own commander, and this controller sends when any names it.
    robots: Vec<(WriterId, Announced)>,
    others: Vec<WriterId>,
    /// Others already logged (by GUID), with whether their node was known then.
    logged: BTreeSet<(WriterId, bool)>,
    permission: Permission,
    last_check: Option<Instant>,
    held: Option<JointState>,
    withheld: u64,
    most_others: usize,
}

impl CommandGate {
    /// The `joint_commands` publisher with `qos`, and its watch.
    pub fn new(node: &mut RosNode, qos: dds_link::Qos, exclusive: bool) -> anyhow::Result<Self> {
        let cmd = node.publisher::<JointState>("joint_commands", qos)?;
        let me = dds_link::writer_id(&cmd);
        let announcements = Input::new(
            node.subscription::<Commander>("commander", dds_link::qos::latched())?,
            "commander",
        );
        Ok(Self {
            me,
            me_node: node.fqn().to_string(),
            exclusive,
            writers: TopicWriters::new(node, "joint_commands")?,
            directory: NodeDirectory::new(node)?,
            announcements,
            robots: Vec::new(),
            others: Vec::new(),
            logged: BTreeSet::new(),
            permission: Permission::Sole,
            last_check: None,
            held: None,
            withheld: 0,
            most_others: 0,
            cmd,
        })
    }

    /// Looks at the announcements and (every [`CHECK_EVERY`]) at the topic's writers;
    /// sends the held command when the controller may send again. Call it every loop
    /// iteration.
    pub fn poll(&mut self) -> anyhow::Result<()> {
        let mut changed = false;
        while let Some(t) = self.announcements.take() {
            let a = Announced {
                wanted: t.msg.node.clone(),
                writer: t.msg.writer(),
            };
            self.robots.retain(|(w, _)| *w != t.writer);
            // Bounded against a peer announcing from ever new writers.
            if self.robots.len() >= MAX_ROBOTS {
                self.robots.remove(0);
            }
            self.robots.push((t.writer, a));
            changed = true;
        }
        if self.last_check.is_none_or(|t| t.elapsed() >= CHECK_EVERY) {
            self.last_check = Some(Instant::now());
            let mut others = self.writers.list();
            others.retain(|w| *w != self.me);
            others.sort_unstable();
            if others != self.others {
                self.others = others;
                self.most_others = self.most_others.max(self.others.len());
                changed = true;
            }
            // A writer whose node is not known yet is named once its ros_discovery_info
            // comes (from a Fast DDS participant, with its next heartbeat: up to 3 s).
            let directory = &self.directory;
            changed |= self
                .others
                .iter()
                .any(|w| directory.known_node_of(w).is_none());
        }
        if changed {
            self.judge();
        }
        if self.permission.may_send() {
            if let Some(cmd) = self.held.take() {
                dds_link::publish(&self.cmd, cmd, "joint_commands")?;
            }
        }
        Ok(())
    }

    fn judge(&mut self) {
        if !self.others.is_empty() {
            self.directory.poll();
        }
        for w in &self.others {
            let node = self.directory.known_node_of(w);
            if self.logged.insert((*w, node.is_some())) {
                log::error!(
                    "another writer on joint_commands: {} (writer {}); one robot obeys one controller{}",
                    node.unwrap_or("a node not in ros_discovery_info yet"),
                    guid_hex(w),
                    if self.exclusive {
                        " (exclusive: this controller sends only while the robot side names it)"
                    } else {
                        " (exclusive is false: this controller sends anyway)"
                    }
                );
            }
        }
        // The announcement that names this controller, if a robot side does; else the
        // newest one heard.
        let robot = self
            .robots
            .iter()
            .map(|(_, a)| a)
            .find(|a| a.names(&self.me, &self.me_node))
            .or_else(|| self.robots.last().map(|(_, a)| a));
        let p = permission(
            &self.me,
            &self.me_node,
            self.others.len(),
            robot,
            self.exclusive,
        );
        if p != self.permission {
            let who = match robot {
                Some(a) if !a.wanted.is_empty() => format!("the robot side names {}", a.wanted),
                Some(_) => "the robot side names no commander yet".to_string(),
                None => "no robot side announces a commander".to_string(),
            };
            match p {
                Permission::Refused => log::error!(
                    "not sending joint_commands: {} other writer(s) on the topic and {who}",
                    self.others.len()
                ),
                _ => log::warn!(
                    "joint_commands: {} ({} other writer(s); {who})",
                    p.as_str(),
                    self.others.len()
                ),
            }
            self.permission = p;
        }
    }

    /// Sends `cmd`, or holds it (replacing an older held one) while refused.
    pub fn send(&mut self, cmd: JointState) -> anyhow::Result<()> {
        if self.permission.may_send() {
            dds_link::publish(&self.cmd, cmd, "joint_commands")
        } else {
            self.withheld += 1;
            self.held = Some(cmd);
            Ok(())
        }
    }

    /// `status` with the command state and the other writers.
    pub fn stamped(&self, mut status: ControllerStatus) -> ControllerStatus {
        status.command_state = self.permission.as_str().to_string();
        status.other_commanders = self
            .others
            .iter()
            .map(|w| {
                self.directory
                    .known_node_of(w)
                    .map_or_else(|| guid_hex(w), str::to_string)
            })
            .collect();
        status
    }

    /// The tallies into the node's stats.
    pub fn report(&self, stats: &mut NodeStats) {
        stats.add("commands_withheld", self.withheld);
        stats.add("other_writers_seen", self.most_others as u64);
    }
}
