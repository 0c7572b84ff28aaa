//! QoS presets equal to rclcpp's (ros2-client's own defaults differ: its subscription
//! default is best-effort depth 1), so our endpoints match rclpy/rclcpp peers that use
//! the stock profiles.

use ros2_client::qos::{Durability, History, Reliability, WhenFull};
use ros2_client::QosProfile;
use std::time::Duration;

/// A QoS profile: ros2-client's, behind the suite's own type, made by the presets below
/// and read by what the recorder stores.
#[derive(Debug, Clone)]
pub struct Qos(pub(crate) QosProfile);

impl Qos {
    pub fn is_reliable(&self) -> bool {
        matches!(self.0.reliability, Reliability::Reliable { .. })
    }

    pub fn is_transient_local(&self) -> bool {
        !matches!(self.0.durability, Durability::Volatile)
    }

    /// The history depth, `None` for keep-all.
    pub fn depth(&self) -> Option<usize> {
        match self.0.history {
            History::KeepLast { depth } => Some(depth),
            History::KeepAll => None,
        }
    }

    /// The ros2-client profile, for code written against ros2-client itself (the tests'
    /// hostile and noisy peers); nodes never need it.
    pub fn into_profile(self) -> QosProfile {
        self.0
    }

    /// The same profile with what a QoS overrides file says (each `None`: as it is):
    /// reliable or best effort, transient local or volatile, keep-last `depth` or
    /// (`Some(None)`) keep-all.
    pub fn overridden(
        mut self,
        reliable: Option<bool>,
        transient_local: Option<bool>,
        history: Option<Option<usize>>,
    ) -> Self {
        if let Some(r) = reliable {
            self.0.reliability = if r {
                Reliability::Reliable {
                    when_full: WHEN_FULL,
                }
            } else {
                Reliability::BestEffort
            };
        }
        if let Some(t) = transient_local {
            self.0.durability = if t {
                Durability::TransientLocal
            } else {
                Durability::Volatile
            };
        }
        if let Some(h) = history {
            self.0.history = match h {
                Some(depth) => History::KeepLast { depth },
                None => History::KeepAll,
            };
        }
        self
    }

    /// A short description: reliability, durability, history.
    pub fn describe(&self) -> String {
        format!(
            "{}, {}, {}",
            if self.is_reliable() {
                "reliable"
            } else {
                "best effort"
            },
            if self.is_transient_local() {
                "transient local"
            } else {
                "volatile"
            },
            self.depth()
                .map_or("keep all".into(), |d| format!("keep last {d}"))
        )
    }

    /// The same profile keeping the last `depth` samples.
    pub fn with_depth(mut self, depth: usize) -> Self {
        self.0.history = History::KeepLast { depth };
        self
    }
}

/// The DDS policies of a profile, for raw rustdds endpoints (the tests' peers).
impl From<&Qos> for rustdds::QosPolicies {
    fn from(q: &Qos) -> Self {
        (&q.0).into()
    }
}

fn profile(reliability: Reliability, depth: usize) -> Qos {
    Qos(QosProfile {
        reliability,
        durability: Durability::Volatile,
        history: History::KeepLast { depth },
        deadline: None,
        lifespan: None,
        liveliness: ros2_client::qos::Liveliness::Automatic,
        liveliness_lease: None,
    })
}

/// How long a reliable writer may block when the history is full before the publish
/// fails (rclcpp does not block; we wait briefly rather than lose a lockstep message).
const WHEN_FULL: WhenFull = WhenFull::Wait(Duration::from_millis(100));

/// rclcpp `QoS(10)` / `rmw_qos_profile_default`: reliable, volatile, keep-last 10.
pub fn default_qos() -> Qos {
    profile(
        Reliability::Reliable {
            when_full: WHEN_FULL,
        },
        10,
    )
}

/// rclcpp `SensorDataQoS` / `rmw_qos_profile_sensor_data`: best-effort, volatile, keep-last 5.
pub fn sensor_data() -> Qos {
    profile(Reliability::BestEffort, 5)
}

/// rclcpp `ClockQoS`: the sensor-data profile with depth 1 (best-effort, volatile).
pub fn clock() -> Qos {
    profile(Reliability::BestEffort, 1)
}

/// rclcpp's `QoS(1).transient_local()` (what `robot_state_publisher` gives
/// `/robot_description`): reliable, transient local, keep-last 1; a subscriber that comes
/// later gets the newest sample.
pub fn latched() -> Qos {
    let mut q = default_qos().with_depth(1);
    q.0.durability = Durability::TransientLocal;
    q
}

/// tf2_ros's `DynamicBroadcasterQoS` (`/tf`): reliable, volatile, keep-last 100.
pub fn tf() -> Qos {
    default_qos().with_depth(100)
}

/// `rmw_qos_profile_parameters` and `rmw_qos_profile_parameter_events`: reliable,
/// volatile, keep-last 1000.
pub fn parameters() -> Qos {
    profile(
        Reliability::Reliable {
            when_full: WHEN_FULL,
        },
        1000,
    )
}

/// The QoS of the loop's 1 kHz topics, by the `loop_qos` parameter every node has:
/// `reliable` (rclcpp's default reliability; lockstep needs it: a lost sample stalls the
/// loop), with [`LOOP_DEPTH`] samples of history on both sides, or `sensor_data`
/// (rclcpp's SensorDataQoS, best-effort, depth 5: what ROS uses for high-rate sensors; in
/// realtime a late sample is worthless and best-effort halves the packets, no heartbeats
/// or acknacks).
pub fn loop_qos(q: node_runtime::LoopQos) -> Qos {
    match q {
        node_runtime::LoopQos::SensorData => sensor_data(),
        node_runtime::LoopQos::Reliable => default_qos().with_depth(LOOP_DEPTH),
    }
}

/// The history depth of the loop's reliable topics, a second of the 1 kHz loop, on both
/// sides (rclcpp's default is 10; depth is not a requested-offered policy, so peers of any
/// depth still match):
/// - a writer can resend only what it still holds: a subscriber that falls behind (a
///   recorder descheduled on a busy machine, its socket buffer overflowing) asks for what
///   it missed. With 10, a recorder stalled 80 ms at a time in a lockstep run recorded
///   half its steps;
/// - a reader's history is shared by every writer of the topic: with 10, a peer publishing
///   on the topic (a broken one, 500 samples a second) pushed a real sample out of the
///   state estimator's history before it was taken, and the lockstep loop stalled.
pub const LOOP_DEPTH: usize = 1000;

/// What a bag player offers on a topic: the recorded publishers' reliability and
/// durability (rosbag2's rule, `rosbag::play::PlayQos`), keeping [`LOOP_DEPTH`] samples
/// when reliable so that a subscriber that falls behind can still be repaired.
pub fn playback(reliable: bool, transient_local: bool) -> Qos {
    let mut q = if reliable {
        default_qos().with_depth(LOOP_DEPTH)
    } else {
        sensor_data()
    };
    if transient_local {
        q.0.durability = Durability::TransientLocal;
    }
    q
}

/// A named preset, for parameters that choose one (`default`, `sensor_data`).
pub fn by_name(name: &str) -> Option<Qos> {
    match name {
        "default" | "reliable" => Some(default_qos()),
        "sensor_data" | "best_effort" => Some(sensor_data()),
        _ => None,
    }
}
