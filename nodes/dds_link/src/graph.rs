//! Who is on the graph: which ROS node owns a DDS writer (`ros_discovery_info`, what rmw
//! and ros2-client publish), and which writers discovery knows on a topic. What the robot
//! side needs to name its commander, and a controller to name the others on its topic.

use crate::raw_reader::{RawAdapter, RawSample};
use crate::{LinkError, RosNode};
use balance_msgs::discovery::{self, ParticipantEntitiesInfo};
use balance_msgs::validate::Validate;
use node_runtime::commander::WriterId;
use node_runtime::logging::Repeated;
use rustdds::dds::qos::policy;
use rustdds::no_key::SimpleDataReader;
use rustdds::{QosPolicies, QosPolicyBuilder, TopicKind};
use std::collections::HashMap;

/// How many `ros_discovery_info` samples the reader holds between looks: the topic has no
/// key, so every participant's updates share the history.
const HISTORY: i32 = 1000;

/// The node of every writer some participant lists in `ros_discovery_info`.
pub struct NodeDirectory {
    reader: SimpleDataReader<RawSample, RawAdapter>,
    /// Each participant's newest list (a new sample replaces the participant's old one).
    participants: HashMap<[u8; 16], ParticipantEntitiesInfo>,
    writers: HashMap<WriterId, String>,
    bad: Repeated,
}

impl NodeDirectory {
    /// A reader of `ros_discovery_info` on the node's participant (reliable and transient
    /// local, as rmw's, so the lists published before this node started arrive too).
    pub fn new(node: &RosNode) -> Result<Self, LinkError> {
        let err = |message: String| LinkError::Topic {
            topic: discovery::TOPIC.to_string(),
            message,
        };
        let qos: QosPolicies = QosPolicyBuilder::new()
            .durability(policy::Durability::TransientLocal)
            .reliability(policy::Reliability::Reliable {
                max_blocking_time: rustdds::Duration::ZERO,
            })
            .history(policy::History::KeepLast { depth: HISTORY })
            .build();
        let dp = node.context.domain_participant();
        let topic = dp
            .create_topic(
                discovery::TOPIC.to_string(),
                discovery::TYPE_NAME.to_string(),
                &qos,
                TopicKind::NoKey,
            )
            .map_err(|e| err(format!("{e:?}")))?;
        let reader = dp
            .create_subscriber(&qos)
            .map_err(|e| err(format!("{e:?}")))?
            .create_simple_datareader_no_key::<RawSample, RawAdapter>(&topic, Some(qos))
            .map_err(|e| err(format!("{e:?}")))?;
        Ok(Self {
            reader,
            participants: HashMap::new(),
            writers: HashMap::new(),
            bad: Repeated::default(),
        })
    }

    /// Takes the lists that arrived; true when any did.
    pub fn poll(&mut self) -> bool {
        self.reader.drain_read_notifications();
        let mut changed = false;
        loop {
            let sample = match self.reader.try_take_one() {
                Ok(Some(dcc)) => dcc.into_value(),
                Ok(None) => break,
                Err(e) => {
                    self.refuse(format!("cannot read: {e:?}"));
                    continue;
                }
            };
            match balance_msgs::cdr::decode::<ParticipantEntitiesInfo>(&sample.data) {
                Ok(info) => match info.validate() {
                    Ok(()) => {
                        log::debug!(
                            "ros_discovery_info from participant {}: {:?}",
                            node_runtime::commander::guid_hex(&info.gid.data),
                            info.node_entities_info_seq
                                .iter()
                                .map(|n| (n.fully_qualified_name(), n.writer_gid_seq.len()))
                                .collect::<Vec<_>>()
                        );
                        self.participants.insert(info.gid.data, info);
                        changed = true;
                    }
                    Err(e) => self.refuse(e.to_string()),
                },
                Err(e) => self.refuse(e.to_string()),
            }
        }
        if changed {
            self.writers.clear();
            for info in self.participants.values() {
                for n in &info.node_entities_info_seq {
                    let fqn = n.fully_qualified_name();
                    for w in &n.writer_gid_seq {
                        self.writers.insert(w.data, fqn.clone());
                    }
                }
            }
        }
        changed
    }

    fn refuse(&mut self, why: String) {
        if let Some(n) = self.bad.hit() {
            log::warn!("refused a ros_discovery_info sample ({n} so far): {why}");
        }
    }

    /// The node owning writer `w`, looking at newly arrived lists when it is not known.
    pub fn node_of(&mut self, w: &WriterId) -> Option<&str> {
        if !self.writers.contains_key(w) {
            self.poll();
        }
        self.writers.get(w).map(String::as_str)
    }

    /// The node owning `w` as far as the lists taken so far say (no look for new ones).
    pub fn known_node_of(&self, w: &WriterId) -> Option<&str> {
        self.writers.get(w).map(String::as_str)
    }

    /// Samples of `ros_discovery_info` refused (undecodable or invalid).
    pub fn refused(&self) -> u64 {
        self.bad.count()
    }
}

/// The writers of other participants that discovery knows on one topic.
pub struct TopicWriters {
    participant: rustdds::DomainParticipant,
    dds_topic: String,
}

impl TopicWriters {
    /// For `topic`, resolved and remapped here as the node's own endpoints are.
    pub fn new(node: &RosNode, topic: &str) -> Result<Self, LinkError> {
        Ok(Self {
            participant: node.context.domain_participant(),
            dds_topic: format!("rt{}", node.resolve(topic)?),
        })
    }

    /// Their GUIDs, as discovery knows them now (a copy of the discovery database's
    /// entries: not for every cycle of a 1 kHz loop).
    pub fn list(&self) -> Vec<WriterId> {
        self.participant
            .discovered_writers()
            .iter()
            .filter(|w| w.publication_topic_data.topic_name == self.dds_topic)
            .map(|w| ros2_client::Gid::from(w.writer_proxy.remote_writer_guid).to_bytes16())
            .collect()
    }

    /// Whether discovery still knows writer `w`.
    pub fn alive(&self, w: &WriterId) -> bool {
        self.list().contains(w)
    }
}

/// The GUID of one of our own writers, as peers see it.
pub fn writer_id<T: serde::Serialize>(publisher: &crate::Publisher<T>) -> WriterId {
    ros2_client::Gid::from(publisher.inner.guid()).to_bytes16()
}
