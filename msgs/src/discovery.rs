//! `rmw_dds_common/msg/ParticipantEntitiesInfo`, what every ROS 2 participant publishes on
//! the DDS topic `ros_discovery_info`: its nodes and each node's readers and writers by
//! GUID. It is how a DDS writer's GUID is mapped to the ROS node that owns it (the robot
//! side names its commander by node). Since Iron a `Gid` is 16 bytes (`char[16] data`).
//! Not in the catalogue: nothing records or republishes it.

use serde::{Deserialize, Serialize};

/// The DDS type name of the topic.
pub const TYPE_NAME: &str = "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_";
/// The DDS topic (no `rt/` prefix: it is not a ROS topic).
pub const TOPIC: &str = "ros_discovery_info";

/// `rmw_dds_common/msg/Gid`: a participant's, reader's or writer's GUID.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
pub struct Gid {
    pub data: [u8; 16],
}

/// `rmw_dds_common/msg/NodeEntitiesInfo`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct NodeEntitiesInfo {
    pub node_namespace: String,
    pub node_name: String,
    pub reader_gid_seq: Vec<Gid>,
    pub writer_gid_seq: Vec<Gid>,
}

impl NodeEntitiesInfo {
    /// `/ns/name` (`/name` in the root namespace).
    pub fn fully_qualified_name(&self) -> String {
        if self.node_namespace.ends_with('/') {
            format!("{}{}", self.node_namespace, self.node_name)
        } else {
            format!("{}/{}", self.node_namespace, self.node_name)
        }
    }
}

/// `rmw_dds_common/msg/ParticipantEntitiesInfo`: one participant's nodes (each new sample
/// from a participant replaces its previous one).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct ParticipantEntitiesInfo {
    pub gid: Gid,
    pub node_entities_info_seq: Vec<NodeEntitiesInfo>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_qualified_as_rcl_does() {
        let mut n = NodeEntitiesInfo {
            node_namespace: "/".into(),
            node_name: "talker".into(),
            ..Default::default()
        };
        assert_eq!(n.fully_qualified_name(), "/talker");
        n.node_namespace = "/robot1".into();
        assert_eq!(n.fully_qualified_name(), "/robot1/talker");
    }

    #[test]
    fn a_gid_is_sixteen_bytes_on_the_wire() {
        let info = ParticipantEntitiesInfo {
            gid: Gid { data: [7; 16] },
            node_entities_info_seq: vec![],
        };
        let bytes = crate::cdr::encode(&info).unwrap();
        // encapsulation (4) + gid (16) + sequence length (4)
        assert_eq!(bytes.len(), 24);
        let back: ParticipantEntitiesInfo = crate::cdr::decode(&bytes).unwrap();
        assert_eq!(back, info);
    }
}
