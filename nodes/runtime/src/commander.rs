//! One commander per robot: which writer of `joint_commands` the robot side obeys, and
//! whether a controller may send while another writer is on its command topic.
//!
//! Arbitration is explicit, in the nodes, by the writer's DDS GUID (16 bytes, the `gid`
//! rmw puts in `ros_discovery_info`), not DDS `OWNERSHIP = EXCLUSIVE`: rustdds matches on
//! the ownership kind but does not filter samples by owner, ROS 2 QoS profiles have no
//! ownership policy (an rclpy or rclcpp publisher is always SHARED, and an exclusive
//! reader would not match it at all), and the DDS rule (the strongest live writer wins)
//! hands the robot to whoever configures the highest strength, which is the mistake this
//! guards against. Here the robot obeys one named node's one writer until a handover is
//! asked for (`docs/safety.md`).

use crate::logging::Repeated;
use std::collections::BTreeMap;

/// A DDS writer's GUID (prefix and entity id), as `ros_discovery_info` lists it.
pub type WriterId = [u8; 16];

/// How many distinct intruding writers are remembered by GUID (a peer creating writers
/// without end is counted past this, not remembered).
pub const MAX_TRACKED_WRITERS: usize = 256;

/// The GUID as rustdds prints it: the 12-byte prefix, then the entity id, in hex.
pub fn guid_hex(w: &WriterId) -> String {
    let hex = |b: &[u8]| b.iter().map(|x| format!("{x:02x}")).collect::<String>();
    format!("{}|{}", hex(&w[..12]), hex(&w[12..]))
}

/// What the robot side does with one valid command sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// From the commander: apply it.
    Accept,
    /// From the writer that has just become the commander (the first sample it sent, or the
    /// first after a handover to its node): apply it.
    Claimed,
    /// From another writer: dropped.
    Refused,
    /// From a writer whose node is not known (its `ros_discovery_info` has not arrived, or
    /// it publishes none), while the commander must be a named node: dropped until known.
    Unidentified,
}

impl Verdict {
    pub fn applies(self) -> bool {
        matches!(self, Verdict::Accept | Verdict::Claimed)
    }
}

#[derive(Debug, Default)]
struct Intruder {
    node: Option<String>,
    samples: u64,
}

/// The robot side's arbitration: the node it obeys (named, or the first to send), and the
/// one writer of that node it is bound to.
#[derive(Debug, Default)]
pub struct Arbiter {
    /// The node the commander must be (fully qualified); `None`: the first writer to send
    /// a valid command claims the robot (and its node is wanted from then on).
    wanted: Option<String>,
    bound: Option<(WriterId, String)>,
    intruders: BTreeMap<WriterId, Intruder>,
    /// Intruding writers beyond [`MAX_TRACKED_WRITERS`].
    untracked: Repeated,
    unidentified: Repeated,
    refused: u64,
    handovers: u64,
    /// Bumped whenever the commander (wanted node or bound writer) changes, for whoever
    /// announces it.
    revision: u64,
}

impl Arbiter {
    /// `wanted`: the commander's node, fully qualified, or empty: the first to send.
    pub fn new(wanted: &str) -> Self {
        Self {
            wanted: (!wanted.is_empty()).then(|| wanted.to_string()),
            revision: 1,
            ..Self::default()
        }
    }

    /// Judges one valid sample from writer `w`, of node `node` (`None`: not yet in
    /// `ros_discovery_info`). `bound_alive` is asked only when another writer of the
    /// commander's own node sends: whether the bound writer is still discovered (a
    /// respawned controller, same node, new writer, takes over from its dead self; a live
    /// duplicate of the node's name does not).
    pub fn judge(
        &mut self,
        w: WriterId,
        node: Option<&str>,
        bound_alive: impl FnOnce(&WriterId) -> bool,
    ) -> Verdict {
        if let Some((b, bound_node)) = &self.bound {
            if *b == w {
                return Verdict::Accept;
            }
            if node == Some(bound_node.as_str()) && !bound_alive(b) {
                log::warn!(
                    "the commander's writer {} ({bound_node}) is gone: its node's new writer {} takes over",
                    guid_hex(b),
                    guid_hex(&w)
                );
                self.bound = None;
            } else {
                return self.refuse(w, node);
            }
        }
        match (&self.wanted, node) {
            (Some(want), Some(n)) if want == n => self.bind(w, n),
            (Some(_), Some(_)) => self.refuse(w, node),
            (None, Some(n)) => {
                self.wanted = Some(n.to_string());
                self.bind(w, n)
            }
            (None, None) => {
                // A DDS peer that is no ROS node (it publishes no ros_discovery_info) can
                // only be named by its writer: that writer is the commander, and no node
                // name can take over from it.
                let label = format!("guid:{}", guid_hex(&w));
                self.wanted = Some(label.clone());
                self.bind(w, &label)
            }
            (Some(_), None) => {
                if let Some(k) = self.unidentified.hit() {
                    log::warn!(
                        "joint_commands from writer {} whose node is not in ros_discovery_info yet: not applied until it is known ({k} such samples so far)",
                        guid_hex(&w)
                    );
                }
                Verdict::Unidentified
            }
        }
    }

    fn bind(&mut self, w: WriterId, node: &str) -> Verdict {
        log::info!(
            "commander: {node} (writer {}); joint_commands from any other writer are refused",
            guid_hex(&w)
        );
        self.intruders.remove(&w);
        self.bound = Some((w, node.to_string()));
        self.revision += 1;
        Verdict::Claimed
    }

    fn refuse(&mut self, w: WriterId, node: Option<&str>) -> Verdict {
        self.refused += 1;
        let tracked = self.intruders.len() < MAX_TRACKED_WRITERS || self.intruders.contains_key(&w);
        if !tracked {
            if let Some(k) = self.untracked.hit() {
                log::error!(
                    "refused joint_commands from writer {} ({}): more than {MAX_TRACKED_WRITERS} intruding writers ({k} samples from untracked ones)",
                    guid_hex(&w),
                    node.unwrap_or("node unknown")
                );
            }
            return Verdict::Refused;
        }
        let commander = self.describe();
        let entry = self.intruders.entry(w).or_default();
        let first = entry.samples == 0;
        let named_now = entry.node.is_none() && node.is_some();
        entry.samples += 1;
        if named_now {
            entry.node = node.map(str::to_string);
        }
        if first || named_now {
            log::error!(
                "refused joint_commands from {} (writer {}): the robot obeys {commander}; a second commander needs a handover (set the commander parameter)",
                node.unwrap_or("a node not in ros_discovery_info yet"),
                guid_hex(&w)
            );
        }
        Verdict::Refused
    }

    /// Who is obeyed, for messages.
    fn describe(&self) -> String {
        match (&self.bound, &self.wanted) {
            (Some((w, n)), _) => format!("{n} (writer {})", guid_hex(w)),
            (None, Some(n)) => format!("{n} (not sending yet)"),
            (None, None) => "the first controller to send".to_string(),
        }
    }

    /// Hands the robot over to node `to` (fully qualified; empty: the first writer to send
    /// from now on). The bound writer is released at once: from the next sample on only
    /// `to`'s writer is obeyed.
    pub fn hand_over(&mut self, to: &str) {
        let from = self.describe();
        self.wanted = (!to.is_empty()).then(|| to.to_string());
        self.bound = None;
        self.handovers += 1;
        self.revision += 1;
        log::warn!(
            "handover: the robot obeyed {from}; from now on {}",
            self.describe()
        );
    }

    /// The node the commander must be (`None`: the first to send).
    pub fn wanted(&self) -> Option<&str> {
        self.wanted.as_deref()
    }

    /// The writer obeyed and its node, once one has sent.
    pub fn commander(&self) -> Option<(&WriterId, &str)> {
        self.bound.as_ref().map(|(w, n)| (w, n.as_str()))
    }

    /// Samples refused from writers other than the commander.
    pub fn refused_samples(&self) -> u64 {
        self.refused
    }

    /// Samples dropped because their writer's node was not yet known.
    pub fn unidentified_samples(&self) -> u64 {
        self.unidentified.count()
    }

    /// Distinct writers refused (up to [`MAX_TRACKED_WRITERS`]).
    pub fn intruders(&self) -> impl Iterator<Item = (&WriterId, Option<&str>, u64)> {
        self.intruders
            .iter()
            .map(|(w, i)| (w, i.node.as_deref(), i.samples))
    }

    pub fn handovers(&self) -> u64 {
        self.handovers
    }

    /// Changes whenever the wanted node or the bound writer does.
    pub fn revision(&self) -> u64 {
        self.revision
    }
}

/// What the robot side says about its commander (its `commander` topic), as a controller
/// sees it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Announced {
    /// The node obeyed, or the one a handover named while it has not sent yet; empty: the
    /// first to send.
    pub wanted: String,
    /// The writer obeyed (empty while none).
    pub writer: Option<WriterId>,
}

impl Announced {
    /// Whether this announcement names the writer `me_writer` of node `me_node` (by its
    /// writer once the robot has one, else by the node's name).
    pub fn names(&self, me_writer: &WriterId, me_node: &str) -> bool {
        match self.writer {
            Some(w) => w == *me_writer,
            None => self.wanted == me_node,
        }
    }
}

/// Whether a controller may send its commands.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Permission {
    /// No other writer on the command topic.
    Sole,
    /// Others are there, but the robot side names this controller (its writer, or its
    /// node while no writer is bound).
    Confirmed,
    /// Others are there and the robot side does not name this controller: with
    /// `exclusive` it sends nothing.
    Refused,
    /// Others are there, nothing confirms this controller, and it is not exclusive: it
    /// sends anyway (the robot side arbitrates).
    Shared,
}

impl Permission {
    pub fn may_send(&self) -> bool {
        !matches!(self, Permission::Refused)
    }

    /// The word the controller status carries.
    pub fn as_str(&self) -> &'static str {
        match self {
            Permission::Sole => "sole",
            Permission::Confirmed => "confirmed",
            Permission::Refused => "refused",
            Permission::Shared => "shared",
        }
    }
}

/// The controller's rule: alone on the topic, or named by the robot side, it sends; with
/// another writer there and not named, it sends only when not `exclusive`. A robot side
/// that announces nothing (an rclpy simulator, a driver without arbitration) names no one.
pub fn permission(
    me_writer: &WriterId,
    me_node: &str,
    others: usize,
    announced: Option<&Announced>,
    exclusive: bool,
) -> Permission {
    if others == 0 {
        return Permission::Sole;
    }
    let named = announced.is_some_and(|a| a.names(me_writer, me_node));
    if named {
        Permission::Confirmed
    } else if exclusive {
        Permission::Refused
    } else {
        Permission::Shared
    }
}

/// The writers of `writers` (each with its node's name, where known) whose node is named
/// `wanted`, when they belong to more than one DDS participant (the first 12 bytes of a
/// GUID): two processes run a node of that name, and the robot cannot tell which is its
/// commander. ROS 2 requires node names to be unique on a domain; two launches of the same
/// graph on one domain break that. Empty when the name is unambiguous.
pub fn ambiguous(wanted: &str, writers: &[(WriterId, Option<&str>)]) -> Vec<WriterId> {
    let named: Vec<WriterId> = writers
        .iter()
        .filter(|(_, n)| *n == Some(wanted))
        .map(|(w, _)| *w)
        .collect();
    let participant = |w: &WriterId| *w.first_chunk::<12>().unwrap_or(&[0; 12]);
    let first = named.first().map(participant);
    if named.iter().any(|w| Some(participant(w)) != first) {
        named
    } else {
        Vec::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: WriterId = [1; 16];
    const B: WriterId = [2; 16];
    const C: WriterId = [3; 16];

    #[test]
    fn a_named_commander_is_obeyed_and_every_other_writer_refused() {
        let mut a = Arbiter::new("/balance_controller");
        assert_eq!(
            a.judge(B, Some("/rogue_controller"), |_| true),
            Verdict::Refused
        );
        assert_eq!(a.judge(C, None, |_| true), Verdict::Unidentified);
        assert_eq!(
            a.judge(A, Some("/balance_controller"), |_| true),
            Verdict::Claimed
        );
        assert_eq!(
            a.judge(A, Some("/balance_controller"), |_| true),
            Verdict::Accept
        );
        // A second writer of the same node while the first is alive: a duplicate name.
        assert_eq!(
            a.judge(C, Some("/balance_controller"), |_| true),
            Verdict::Refused
        );
        assert_eq!(
            a.judge(B, Some("/rogue_controller"), |_| true),
            Verdict::Refused
        );
        assert_eq!(a.refused_samples(), 3);
        assert_eq!(a.unidentified_samples(), 1);
        let seen: Vec<_> = a
            .intruders()
            .map(|(w, n, k)| (*w, n.map(str::to_string), k))
            .collect();
        assert_eq!(
            seen,
            vec![
                (B, Some("/rogue_controller".to_string()), 2),
                (C, Some("/balance_controller".to_string()), 1)
            ]
        );
    }

    #[test]
    fn the_first_to_send_claims_and_its_node_is_kept_when_its_writer_dies() {
        let mut a = Arbiter::new("");
        assert_eq!(a.judge(A, Some("/one"), |_| true), Verdict::Claimed);
        assert_eq!(a.judge(B, Some("/two"), |_| false), Verdict::Refused);
        // The commander's writer gone: another node still does not take over...
        assert_eq!(a.judge(B, Some("/two"), |_| false), Verdict::Refused);
        // ...but the commander's node respawned (a new writer) does.
        assert_eq!(a.judge(C, Some("/one"), |_| false), Verdict::Claimed);
        assert_eq!(a.commander(), Some((&C, "/one")));
        assert_eq!(a.judge(A, Some("/one"), |_| true), Verdict::Refused);
    }

    #[test]
    fn the_first_to_send_may_be_a_plain_dds_writer_and_then_nothing_else_is_obeyed() {
        let mut a = Arbiter::new("");
        assert_eq!(a.judge(A, None, |_| true), Verdict::Claimed);
        assert_eq!(a.judge(A, None, |_| true), Verdict::Accept);
        assert_eq!(a.judge(B, Some("/two"), |_| false), Verdict::Refused);
        assert_eq!(a.judge(C, None, |_| false), Verdict::Refused);
        assert!(a.wanted().is_some_and(|w| w.starts_with("guid:")));
    }

    #[test]
    fn a_handover_releases_the_writer_and_obeys_the_new_node_only() {
        let mut a = Arbiter::new("/one");
        assert!(a.judge(A, Some("/one"), |_| true).applies());
        let r = a.revision();
        a.hand_over("/two");
        assert!(a.revision() > r);
        assert_eq!(a.commander(), None);
        assert_eq!(a.wanted(), Some("/two"));
        assert_eq!(a.judge(A, Some("/one"), |_| true), Verdict::Refused);
        assert_eq!(a.judge(B, Some("/two"), |_| true), Verdict::Claimed);
        assert_eq!(a.judge(B, Some("/two"), |_| true), Verdict::Accept);
        assert_eq!(a.handovers(), 1);
    }

    #[test]
    fn intruders_beyond_the_tracked_number_are_counted_not_remembered() {
        let mut a = Arbiter::new("/one");
        for i in 0..(MAX_TRACKED_WRITERS + 10) {
            let mut w = [0u8; 16];
            w[..8].copy_from_slice(&(i as u64).to_le_bytes());
            assert_eq!(a.judge(w, Some("/x"), |_| true), Verdict::Refused);
        }
        assert_eq!(a.intruders().count(), MAX_TRACKED_WRITERS);
        assert_eq!(a.refused_samples(), MAX_TRACKED_WRITERS as u64 + 10);
    }

    #[test]
    fn a_controller_sends_alone_or_named_and_an_exclusive_one_refuses_otherwise() {
        let named_node = Announced {
            wanted: "/me".into(),
            writer: None,
        };
        let bound_me = Announced {
            wanted: "/me".into(),
            writer: Some(A),
        };
        let bound_other = Announced {
            wanted: "/me".into(),
            writer: Some(B),
        };
        assert_eq!(permission(&A, "/me", 0, None, true), Permission::Sole);
        assert_eq!(permission(&A, "/me", 1, None, true), Permission::Refused);
        assert_eq!(permission(&A, "/me", 1, None, false), Permission::Shared);
        assert_eq!(
            permission(&A, "/me", 1, Some(&named_node), true),
            Permission::Confirmed
        );
        assert_eq!(
            permission(&A, "/me", 1, Some(&bound_me), true),
            Permission::Confirmed
        );
        // Our node's name, another writer bound (a duplicate of our name is commanding).
        assert_eq!(
            permission(&A, "/me", 1, Some(&bound_other), true),
            Permission::Refused
        );
        assert!(!Permission::Refused.may_send());
        assert!(Permission::Shared.may_send());
    }

    #[test]
    fn guids_print_as_rustdds_does() {
        let mut w = [0u8; 16];
        w[0] = 0x01;
        w[15] = 0x03;
        assert_eq!(guid_hex(&w), "010000000000000000000000|00000003");
    }

    #[test]
    fn a_commander_name_in_two_participants_is_ambiguous() {
        let w = |p: u8, e: u8| {
            let mut g = [p; 16];
            g[15] = e;
            g
        };
        let one = [
            (w(1, 3), Some("/ctl")),
            (w(1, 4), Some("/ctl")),
            (w(2, 3), Some("/other")),
        ];
        assert!(
            ambiguous("/ctl", &one).is_empty(),
            "one process, two writers"
        );
        let two = [
            (w(1, 3), Some("/ctl")),
            (w(2, 3), Some("/ctl")),
            (w(3, 3), None),
        ];
        assert_eq!(ambiguous("/ctl", &two), vec![w(1, 3), w(2, 3)]);
        assert!(ambiguous("/nobody", &two).is_empty());
    }
}
