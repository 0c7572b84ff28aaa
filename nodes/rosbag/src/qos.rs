//! Offered QoS profiles as rosbag2 stores them: in `metadata.yaml` (version 9: policy
//! names as lower-case words, durations as `{sec, nsec}`) and, as the same YAML text, in
//! each MCAP channel's `offered_qos_profiles` metadata entry. `ros2 bag play` re-offers
//! these profiles, so they must be the publisher's, not the recorder's.

use serde::{Deserialize, Serialize};

/// History policy (`rmw_qos_history_policy_e`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum History {
    SystemDefault,
    KeepLast,
    KeepAll,
    Unknown,
}

/// Reliability policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reliability {
    SystemDefault,
    Reliable,
    BestEffort,
    Unknown,
}

/// Durability policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Durability {
    SystemDefault,
    TransientLocal,
    Volatile,
    Unknown,
}

/// Liveliness policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Liveliness {
    SystemDefault,
    Automatic,
    ManualByTopic,
    Unknown,
}

/// A duration as rmw writes it; [`QosDuration::INFINITE`] is `RMW_DURATION_INFINITE`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct QosDuration {
    pub sec: u64,
    pub nsec: u64,
}

impl QosDuration {
    /// `RMW_DURATION_INFINITE` (i64::MAX nanoseconds), what rosbag2 writes for "not set".
    pub const INFINITE: Self = Self {
        sec: 9_223_372_036,
        nsec: 854_775_807,
    };

    /// A finite duration, or infinite for `None`.
    pub fn from_std(d: Option<std::time::Duration>) -> Self {
        match d {
            Some(d) => Self {
                sec: d.as_secs(),
                nsec: u64::from(d.subsec_nanos()),
            },
            None => Self::INFINITE,
        }
    }
}

/// One offered QoS profile, in the field order of rosbag2's version-9 metadata.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct OfferedQos {
    pub history: History,
    pub depth: u32,
    pub reliability: Reliability,
    pub durability: Durability,
    pub deadline: QosDuration,
    pub lifespan: QosDuration,
    pub liveliness: Liveliness,
    pub liveliness_lease_duration: QosDuration,
    pub avoid_ros_namespace_conventions: bool,
}

impl OfferedQos {
    /// A keep-last profile with no deadline, lifespan or lease (automatic liveliness).
    pub fn keep_last(depth: u32, reliability: Reliability, durability: Durability) -> Self {
        Self {
            history: History::KeepLast,
            depth,
            reliability,
            durability,
            deadline: QosDuration::INFINITE,
            lifespan: QosDuration::INFINITE,
            liveliness: Liveliness::Automatic,
            liveliness_lease_duration: QosDuration::INFINITE,
            avoid_ros_namespace_conventions: false,
        }
    }
}

/// The YAML text of a profile list, as stored in an MCAP channel's metadata.
pub fn to_yaml(profiles: &[OfferedQos]) -> String {
    // Serialising plain structs of enums and integers cannot fail.
    serde_yaml_ng::to_string(profiles).unwrap_or_default()
}

/// Parses the YAML text of a profile list (the inverse of [`to_yaml`]).
pub fn from_yaml(text: &str) -> Result<Vec<OfferedQos>, serde_yaml_ng::Error> {
    serde_yaml_ng::from_str(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaml_round_trip_uses_rosbag2_v9_words() {
        let q = vec![OfferedQos::keep_last(
            10,
            Reliability::BestEffort,
            Durability::Volatile,
        )];
        let text = to_yaml(&q);
        assert!(text.contains("history: keep_last"), "{text}");
        assert!(text.contains("reliability: best_effort"), "{text}");
        assert!(text.contains("sec: 9223372036"), "{text}");
        assert_eq!(from_yaml(&text).unwrap(), q);
    }
}
