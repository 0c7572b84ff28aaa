//! Subscriptions that keep each sample's serialised bytes instead of decoding them: what
//! a recorder needs (rosbag2 stores the CDR as received, with its encapsulation header),
//! plus the publishers' offered QoS as discovery announced it.

use crate::LinkError;
use rustdds::dds::qos::policy;
use rustdds::no_key::{Decode, DefaultDecoder, DeserializerAdapter, SimpleDataReader};
use rustdds::{QosPolicies, RepresentationIdentifier, Timestamp};

/// One received sample: CDR bytes with the 4-byte encapsulation header, and stamps.
#[derive(Debug, Clone)]
pub struct RawSample {
    pub data: Vec<u8>,
}

/// The adapter that turns a payload back into header + bytes.
pub struct RawAdapter;

#[derive(Clone)]
pub struct RawDecoder;

const ENCODINGS: [RepresentationIdentifier; 2] = [
    RepresentationIdentifier::CDR_LE,
    RepresentationIdentifier::CDR_BE,
];

impl DeserializerAdapter<RawSample> for RawAdapter {
    type Error = std::convert::Infallible;
    type Decoded = RawSample;
    fn supported_encodings() -> &'static [RepresentationIdentifier] {
        &ENCODINGS
    }
    fn transform_decoded(decoded: RawSample) -> RawSample {
        decoded
    }
}

impl DefaultDecoder<RawSample> for RawAdapter {
    type Decoder = RawDecoder;
    const DECODER: RawDecoder = RawDecoder;
}

impl<'de> Decode<'de, RawSample> for RawDecoder {
    type Error = std::convert::Infallible;
    fn decode_bytes(
        self,
        input: &'de [u8],
        encoding: RepresentationIdentifier,
    ) -> Result<RawSample, Self::Error> {
        let mut data = Vec::with_capacity(input.len() + 4);
        data.extend_from_slice(&encoding.to_bytes());
        data.extend_from_slice(&[0, 0]);
        data.extend_from_slice(input);
        Ok(RawSample { data })
    }
}

/// A received sample with its receive time and source stamp [ns since the Unix epoch].
#[derive(Debug, Clone)]
pub struct Received {
    pub sample: RawSample,
    pub receive_ns: u64,
    pub source_ns: u64,
    /// The writer that sent it (GUID bytes) and its sequence number there.
    pub writer: [u8; 16],
    pub sequence: i64,
}

/// A reader of raw samples on one topic.
pub struct RawReader {
    reader: SimpleDataReader<RawSample, RawAdapter>,
    /// The DDS topic name (`rt/…`), to look the publishers up in discovery.
    pub dds_topic: String,
}

/// Nanoseconds since the epoch of an RTPS timestamp (2^-32 s fractions).
pub fn timestamp_ns(t: Timestamp) -> u64 {
    let ticks = t.to_ticks();
    (ticks >> 32) * 1_000_000_000 + (((ticks & 0xffff_ffff) * 1_000_000_000) >> 32)
}

/// A publisher's offered QoS as discovery tells it (history and depth are not announced
/// in DDS discovery; rosbag2 records them as `unknown`, 0 as well).
#[derive(Debug, Clone, PartialEq)]
pub struct OfferedPolicies {
    pub reliable: bool,
    pub transient_local: bool,
    pub deadline_ns: Option<i64>,
    pub lifespan_ns: Option<i64>,
    pub liveliness_manual_by_topic: bool,
    pub lease_ns: Option<i64>,
}

fn finite(d: rustdds::Duration) -> Option<i64> {
    (d != rustdds::Duration::INFINITE).then(|| d.to_nanoseconds())
}

impl RawReader {
    /// A reader of topic `full_name` (already resolved) of type `type_name`
    /// (`pkg/msg/Type`) with `qos`.
    pub fn new(
        node: &mut crate::RosNode,
        full_name: &str,
        type_name: &str,
        qos: crate::Qos,
    ) -> Result<Self, LinkError> {
        let (topic, dds_qos) = raw_topic(node, full_name, type_name, &qos)?;
        let err = |message: String| LinkError::Topic {
            topic: full_name.to_string(),
            message,
        };
        let subscriber = node
            .context
            .domain_participant()
            .create_subscriber(&dds_qos)
            .map_err(|e| err(format!("{e:?}")))?;
        let reader = subscriber
            .create_simple_datareader_no_key::<RawSample, RawAdapter>(&topic, Some(dds_qos))
            .map_err(|e| err(format!("{e:?}")))?;
        // Listed with the node in ros_discovery_info, as ros2-client's own readers are.
        node.node.add_reader(ros2_client::Gid::from(reader.guid()));
        Ok(Self {
            reader,
            dds_topic: rustdds::TopicDescription::name(&topic),
        })
    }

    /// The next waiting sample, if any.
    pub fn take(&self) -> Result<Option<Received>, LinkError> {
        self.reader.drain_read_notifications();
        match self.reader.try_take_one() {
            Ok(Some(dcc)) => {
                let receive_ns = timestamp_ns(dcc.receive_instant);
                let source_ns = dcc.source_timestamp().map_or(receive_ns, timestamp_ns);
                let writer = ros2_client::Gid::from(dcc.writer_guid).to_bytes16();
                let sequence = i64::from(dcc.sequence_number);
                Ok(Some(Received {
                    sample: dcc.into_value(),
                    receive_ns,
                    source_ns,
                    writer,
                    sequence,
                }))
            }
            Ok(None) => Ok(None),
            Err(e) => Err(LinkError::Topic {
                topic: self.dds_topic.clone(),
                message: format!("{e:?}"),
            }),
        }
    }

    /// The reader, to register with a [`crate::Poller`].
    pub fn source(&mut self) -> &mut SimpleDataReader<RawSample, RawAdapter> {
        &mut self.reader
    }
}

/// The DDS topic of a raw endpoint on `full_name` (resolved) of type `type_name`
/// (`pkg/msg/Type`), and the DDS policies of `qos`.
pub(crate) fn raw_topic(
    node: &mut crate::RosNode,
    full_name: &str,
    type_name: &str,
    qos: &crate::Qos,
) -> Result<(rustdds::Topic, QosPolicies), LinkError> {
    let err = |message: String| LinkError::Topic {
        topic: full_name.to_string(),
        message,
    };
    let name = ros2_client::Name::parse(full_name).map_err(|e| err(format!("{e:?}")))?;
    let mut parts = type_name.split('/');
    let pkg = parts.next().unwrap_or_default();
    let ty = parts.next_back().unwrap_or_default();
    if pkg.is_empty() || ty.is_empty() {
        return Err(err(format!("type `{type_name}`: expected pkg/msg/Type")));
    }
    let topic = node
        .node
        .create_topic(&name, ros2_client::MessageTypeName::new(pkg, ty), &qos.0)
        .map_err(|e| err(format!("{e:?}")))?;
    Ok((topic, (&qos.0).into()))
}

/// The offered QoS of every publisher discovery knows on topic `full_name` (resolved,
/// e.g. `/cop`).
pub fn offered_on(node: &crate::RosNode, full_name: &str) -> Vec<OfferedPolicies> {
    let dds_topic = format!("rt{full_name}");
    node.context
        .domain_participant()
        .discovered_writers()
        .into_iter()
        .filter(|w| w.publication_topic_data.topic_name == dds_topic)
        .map(|w| {
            let d = &w.publication_topic_data;
            let (manual, lease) = match d.liveliness {
                Some(policy::Liveliness::ManualByTopic { lease_duration }) => {
                    (true, finite(lease_duration))
                }
                Some(policy::Liveliness::Automatic { lease_duration })
                | Some(policy::Liveliness::ManualByParticipant { lease_duration }) => {
                    (false, finite(lease_duration))
                }
                None => (false, None),
            };
            OfferedPolicies {
                reliable: matches!(d.reliability, Some(policy::Reliability::Reliable { .. })),
                transient_local: matches!(
                    d.durability,
                    Some(policy::Durability::TransientLocal)
                        | Some(policy::Durability::Transient)
                        | Some(policy::Durability::Persistent)
                ),
                deadline_ns: d.deadline.and_then(|x| finite(x.0)),
                lifespan_ns: d.lifespan.and_then(|x| finite(x.duration)),
                liveliness_manual_by_topic: manual,
                lease_ns: lease,
            }
        })
        .collect()
}

/// The ROS type name of a DDS one (`sensor_msgs::msg::dds_::JointState_` →
/// `sensor_msgs/msg/JointState`), as rmw names types; `None` for a type not named so.
pub fn ros_type_name(dds: &str) -> Option<String> {
    let parts: Vec<&str> = dds.split("::").collect();
    match parts.as_slice() {
        [pkg, kind, "dds_", ty] if !pkg.is_empty() && ty.len() > 1 => {
            Some(format!("{pkg}/{kind}/{}", ty.strip_suffix('_')?))
        }
        _ => None,
    }
}

/// Every ROS topic some publisher on the domain writes, as discovery knows it now: (name,
/// ROS type name), sorted, each once (a topic written with two types is listed twice).
/// Topics outside the ROS namespace (`rt/`) and types not named as rmw names them are
/// left out.
pub fn discovered_topics(node: &crate::RosNode) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = node
        .context
        .domain_participant()
        .discovered_writers()
        .into_iter()
        .filter_map(|w| {
            let d = &w.publication_topic_data;
            let name = d.topic_name.strip_prefix("rt")?;
            Some((name.to_string(), ros_type_name(&d.type_name)?))
        })
        .filter(|(n, _)| n.starts_with('/'))
        .collect();
    out.sort();
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dds_type_names_become_ros_ones() {
        assert_eq!(
            ros_type_name("sensor_msgs::msg::dds_::JointState_").as_deref(),
            Some("sensor_msgs/msg/JointState")
        );
        assert_eq!(ros_type_name("JointState"), None);
        assert_eq!(ros_type_name("a::msg::dds_::_"), None);
    }
}
