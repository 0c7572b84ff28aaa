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

/// One topic's entry of a QoS overrides file (`--qos-profile-overrides-path`, rosbag2's
/// format: the policies by their short names, each optional; durations as `{sec, nsec}`).
/// Only the policies that decide whether endpoints match, and the history, are applied;
/// the timing policies are accepted and said to be ignored.
#[derive(Debug, Clone, Default, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QosOverride {
    pub history: Option<History>,
    pub depth: Option<u32>,
    pub reliability: Option<Reliability>,
    pub durability: Option<Durability>,
    pub deadline: Option<QosDuration>,
    pub lifespan: Option<QosDuration>,
    pub liveliness: Option<Liveliness>,
    pub liveliness_lease_duration: Option<QosDuration>,
    pub avoid_ros_namespace_conventions: Option<bool>,
}

impl QosOverride {
    /// Reliable (`Some(true)`), best effort, or not overridden (also `system_default`).
    pub fn reliable(&self) -> Option<bool> {
        match self.reliability? {
            Reliability::Reliable => Some(true),
            Reliability::BestEffort => Some(false),
            _ => None,
        }
    }

    /// Transient local (`Some(true)`), volatile, or not overridden.
    pub fn transient_local(&self) -> Option<bool> {
        match self.durability? {
            Durability::TransientLocal => Some(true),
            Durability::Volatile => Some(false),
            _ => None,
        }
    }

    /// The history: `Some(Some(depth))` keep-last (the depth given, else 10, rclcpp's),
    /// `Some(None)` keep-all, `None` not overridden.
    pub fn history(&self) -> Option<Option<usize>> {
        match (self.history, self.depth) {
            (Some(History::KeepAll), _) => Some(None),
            (_, Some(d)) => Some(Some(d.max(1) as usize)),
            (Some(History::KeepLast), None) => Some(Some(10)),
            _ => None,
        }
    }

    /// The timing policies given, which are not applied.
    pub fn ignored(&self) -> Vec<&'static str> {
        [
            ("deadline", self.deadline.is_some()),
            ("lifespan", self.lifespan.is_some()),
            ("liveliness", self.liveliness.is_some()),
            (
                "liveliness_lease_duration",
                self.liveliness_lease_duration.is_some(),
            ),
        ]
        .into_iter()
        .filter_map(|(n, given)| given.then_some(n))
        .collect()
    }
}

/// A QoS overrides file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum OverridesError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Yaml { path: String, message: String },
}

/// Reads a QoS overrides file: topic name → its override.
pub fn read_overrides(
    path: &std::path::Path,
) -> Result<std::collections::BTreeMap<String, QosOverride>, OverridesError> {
    let text = std::fs::read_to_string(path).map_err(|source| OverridesError::Io {
        path: path.display().to_string(),
        source,
    })?;
    serde_yaml_ng::from_str(&text).map_err(|e| OverridesError::Yaml {
        path: path.display().to_string(),
        message: e.to_string(),
    })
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

    #[test]
    fn an_overrides_file_is_read_and_a_wrong_one_refused_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("qos.yaml");
        std::fs::write(
            &p,
            "/cop:\n  reliability: best_effort\n  depth: 5\n/clock:\n  durability: transient_local\n  deadline: {sec: 1, nsec: 0}\n",
        )
        .unwrap();
        let o = read_overrides(&p).unwrap();
        assert_eq!(o["/cop"].reliability, Some(Reliability::BestEffort));
        assert_eq!(o["/cop"].depth, Some(5));
        assert_eq!(o["/clock"].durability, Some(Durability::TransientLocal));
        assert_eq!(o["/clock"].ignored(), ["deadline"]);
        std::fs::write(&p, "/cop:\n  reliabilty: reliable\n").unwrap();
        let e = read_overrides(&p).unwrap_err().to_string();
        assert!(e.contains("qos.yaml") && e.contains("reliabilty"), "{e}");
    }
}
