//! Publishers of samples that are already serialised: what a bag player needs (rosbag2
//! stores each sample's CDR as received, with its encapsulation header), for any type,
//! without knowing it.

use crate::LinkError;
use rustdds::no_key::SerializerAdapter;
use rustdds::{RTPSEntity, RepresentationIdentifier};

/// Little-endian CDR, the encapsulation every ROS 2 rmw on x86-64 and ARM writes.
const CDR_LE: [u8; 2] = [0x00, 0x01];

/// A serialised sample: the CDR payload after its 4-byte encapsulation header.
#[derive(Debug, Clone)]
pub struct RawPayload(Vec<u8>);

/// Why a sample cannot be published as it is.
#[derive(Debug, thiserror::Error)]
pub enum RawError {
    #[error("{0} bytes: shorter than a CDR encapsulation header")]
    TooShort(usize),
    #[error("encapsulation {0:02x?}: only little-endian CDR (00 01) can be re-published as it is")]
    Encoding([u8; 2]),
}

impl RawPayload {
    /// The payload of `data` (header + CDR, as recorded), if its encapsulation is
    /// little-endian CDR.
    pub fn from_recorded(data: &[u8]) -> Result<Self, RawError> {
        match data {
            [a, b, _, _, rest @ ..] if [*a, *b] == CDR_LE => Ok(Self(rest.to_vec())),
            [a, b, _, _, ..] => Err(RawError::Encoding([*a, *b])),
            _ => Err(RawError::TooShort(data.len())),
        }
    }
}

/// Writes a [`RawPayload`]'s bytes as they are, under a little-endian CDR header.
pub struct RawLeAdapter;

impl SerializerAdapter<RawPayload> for RawLeAdapter {
    type Error = std::convert::Infallible;
    fn output_encoding() -> RepresentationIdentifier {
        RepresentationIdentifier::CDR_LE
    }
    fn to_bytes(value: &RawPayload) -> Result<bytes::Bytes, Self::Error> {
        Ok(bytes::Bytes::copy_from_slice(&value.0))
    }
}

/// A publisher of serialised samples on one topic.
pub struct RawWriter {
    writer: rustdds::no_key::DataWriter<RawPayload, RawLeAdapter>,
    topic: String,
}

impl RawWriter {
    /// A publisher on `full_name` (already resolved) of type `type_name` (`pkg/msg/Type`)
    /// with `qos`, listed with the node in `ros_discovery_info`.
    pub fn new(
        node: &mut crate::RosNode,
        full_name: &str,
        type_name: &str,
        qos: crate::Qos,
    ) -> Result<Self, LinkError> {
        let (topic, dds_qos) = crate::raw_reader::raw_topic(node, full_name, type_name, &qos)?;
        let err = |message: String| LinkError::Topic {
            topic: full_name.to_string(),
            message,
        };
        let publisher = node
            .context
            .domain_participant()
            .create_publisher(&dds_qos)
            .map_err(|e| err(format!("{e:?}")))?;
        let writer = publisher
            .create_datawriter_no_key::<RawPayload, RawLeAdapter>(&topic, Some(dds_qos))
            .map_err(|e| err(format!("{e:?}")))?;
        node.node.add_writer(ros2_client::Gid::from(writer.guid()));
        Ok(Self {
            writer,
            topic: full_name.to_string(),
        })
    }

    /// How many subscriptions this writer has matched (see
    /// [`crate::RosNode::matched_subscriptions`]).
    pub fn matched_subscriptions(&self) -> usize {
        self.writer.matched_reader_count()
    }

    /// Publishes one sample.
    pub fn write(&self, payload: RawPayload) -> Result<(), LinkError> {
        self.writer
            .write(payload, None)
            .map_err(|e| LinkError::Publish {
                message: format!("{}: {e:?}", self.topic),
            })
    }

    /// Waits at most `max_wait` until every matched reliable subscriber has acknowledged
    /// what was written: `Ok(true)` when they have, `Ok(false)` when the time ran out.
    pub fn wait_for_acknowledgments(
        &self,
        max_wait: std::time::Duration,
    ) -> Result<bool, LinkError> {
        self.writer
            .wait_for_acknowledgments(max_wait)
            .map_err(|e| LinkError::Publish {
                message: format!("{}: waiting for acknowledgments: {e:?}", self.topic),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_recorded_sample_is_stripped_of_its_header_or_refused() {
        let p = RawPayload::from_recorded(&[0, 1, 0, 0, 7, 8]).unwrap();
        assert_eq!(p.0, [7, 8]);
        assert!(matches!(
            RawPayload::from_recorded(&[0, 0, 0, 0, 7]),
            Err(RawError::Encoding([0, 0]))
        ));
        assert!(matches!(
            RawPayload::from_recorded(&[0, 1]),
            Err(RawError::TooShort(2))
        ));
    }
}
