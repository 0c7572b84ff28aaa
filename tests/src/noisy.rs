//! Peers that load a graph without breaking any sample: a participant that joins and
//! leaves the domain every 100 ms (discovery churn), a writer flooding `joint_commands`
//! with well-formed commands that the robot side refuses (it is not the commander) after
//! decoding each, and a subscriber of every loop topic that never reads. For the fault
//! table's and the bench's "a slow or stalled peer cannot stall the others" rows (issue
//! #20, item 5); `noisy_peer` runs one as its own process.

use balance_msgs::{Header, JointState, RosMessage, Time};
use rustdds::no_key::DataWriter;
use rustdds::serialization::CDRSerializerAdapter;
use rustdds::{DomainParticipant, TopicKind};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// What a noisy peer does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Noise {
    /// A new participant, with a reader of `joint_states`, every `period`; each leaves
    /// when the next joins.
    Churn { period: Duration },
    /// `rate` samples a second of a well-formed `joint_commands` (best effort), in bursts
    /// every millisecond.
    Flood { rate: u32 },
    /// A reader of each of the loop's topics (`joint_states`, `load_cells`, `imu`, `cop`,
    /// `kinematic_state`, `joint_commands`), none of which is ever read: best effort (the
    /// realtime loop's `sensor_data`) or reliable with the loop's depth (lockstep's).
    Stalled { reliable: bool },
}

impl Noise {
    /// The noise of a name: `churn`, `flood`, `stalled` (best effort, as the realtime
    /// loop) or `stalled_reliable` (the lockstep loop's QoS).
    pub fn by_name(name: &str) -> Option<Self> {
        Some(match name {
            "churn" => Self::Churn {
                period: Duration::from_millis(100),
            },
            "flood" => Self::Flood { rate: 100_000 },
            "stalled" => Self::Stalled { reliable: false },
            "stalled_reliable" => Self::Stalled { reliable: true },
            _ => return None,
        })
    }
}

/// The topics the loop's nodes publish, with their DDS type names, each read by
/// [`Noise::Stalled`].
fn loop_topics() -> [(&'static str, String); 6] {
    [
        ("rt/joint_states", JointState::dds_type_name()),
        (
            "rt/load_cells",
            balance_msgs::LoadCellArray::dds_type_name(),
        ),
        ("rt/imu", balance_msgs::Imu::dds_type_name()),
        ("rt/cop", balance_msgs::CenterOfPressure::dds_type_name()),
        (
            "rt/kinematic_state",
            balance_msgs::KinematicState::dds_type_name(),
        ),
        ("rt/joint_commands", JointState::dds_type_name()),
    ]
}

/// A running noisy peer; [`Noisy::finish`] stops it.
pub struct Noisy {
    stop: Arc<AtomicBool>,
    thread: std::thread::JoinHandle<u64>,
}

/// A reader of `joint_states` with its participant (dropped together: it leaves).
type Reader = (
    rustdds::no_key::DataReader<
        JointState,
        rustdds::serialization::CDRDeserializerAdapter<JointState>,
    >,
    DomainParticipant,
);

fn joint_states_reader(domain: u16) -> Option<Reader> {
    let dp = DomainParticipant::new(domain).ok()?;
    let qos: rustdds::QosPolicies = (&dds_link::qos::sensor_data()).into();
    let t = dp
        .create_topic(
            "rt/joint_states".into(),
            JointState::dds_type_name(),
            &qos,
            TopicKind::NoKey,
        )
        .ok()?;
    let sub = dp.create_subscriber(&qos).ok()?;
    let reader = sub
        .create_datareader_no_key::<JointState, rustdds::serialization::CDRDeserializerAdapter<JointState>>(
            &t,
            Some(qos.clone()),
        )
        .ok()?;
    Some((reader, dp))
}

impl Noisy {
    /// Starts `noise` on `domain`.
    pub fn start(domain: u16, noise: Noise) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::spawn(move || match noise {
            Noise::Churn { period } => {
                let mut joined = 0;
                let mut current: Option<Reader> = None;
                while !flag.load(Ordering::Relaxed) {
                    drop(current.take());
                    current = joint_states_reader(domain);
                    joined += u64::from(current.is_some());
                    std::thread::sleep(period);
                }
                drop(current);
                joined
            }
            Noise::Flood { rate } => {
                let Ok(dp) = DomainParticipant::new(domain) else {
                    return 0;
                };
                let qos: rustdds::QosPolicies = (&dds_link::qos::sensor_data()).into();
                let Some(writer) = dp
                    .create_topic(
                        "rt/joint_commands".into(),
                        JointState::dds_type_name(),
                        &qos,
                        TopicKind::NoKey,
                    )
                    .ok()
                    .and_then(|t| {
                        let p = dp.create_publisher(&qos).ok()?;
                        p.create_datawriter_no_key::<JointState, CDRSerializerAdapter<JointState>>(
                            &t,
                            Some(qos.clone()),
                        )
                        .ok()
                    })
                else {
                    return 0;
                };
                flood(&writer, rate, &flag)
            }
            Noise::Stalled { reliable } => {
                let Ok(dp) = DomainParticipant::new(domain) else {
                    return 0;
                };
                let qos = dds_link::qos::loop_qos(if reliable {
                    node_runtime::LoopQos::Reliable
                } else {
                    node_runtime::LoopQos::SensorData
                });
                let qos: rustdds::QosPolicies = (&qos).into();
                let Ok(sub) = dp.create_subscriber(&qos) else {
                    return 0;
                };
                // Raw bytes: the type name is all matching needs, and nothing is decoded.
                let readers: Vec<_> = loop_topics()
                    .into_iter()
                    .filter_map(|(name, ty)| {
                        let t = dp
                            .create_topic(name.into(), ty, &qos, TopicKind::NoKey)
                            .ok()?;
                        sub.create_datareader_no_key::<JointState, rustdds::serialization::CDRDeserializerAdapter<JointState>>(
                            &t,
                            Some(qos.clone()),
                        )
                        .ok()
                    })
                    .collect();
                let n = readers.len() as u64;
                while !flag.load(Ordering::Relaxed) {
                    std::thread::sleep(Duration::from_millis(10));
                }
                drop(readers);
                n
            }
        });
        Self { stop, thread }
    }

    /// Stops the peer: participants joined (churn), samples sent (flood) or readers made
    /// (stalled).
    pub fn finish(self) -> u64 {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.join().unwrap_or(0)
    }
}

fn flood(
    writer: &DataWriter<JointState, CDRSerializerAdapter<JointState>>,
    rate: u32,
    stop: &AtomicBool,
) -> u64 {
    let per_ms = u64::from(rate / 1000).max(1);
    let mut sent = 0u64;
    let start = Instant::now();
    let mut next = start;
    while !stop.load(Ordering::Relaxed) {
        for _ in 0..per_ms {
            let stamp = Time::from_nanos(start.elapsed().as_nanos() as u64);
            let msg = JointState {
                header: Header {
                    stamp,
                    frame_id: String::new(),
                },
                name: vec!["ankle_pitch".into()],
                position: vec![],
                velocity: vec![],
                effort: vec![0.0],
            };
            if writer.write(msg, None).is_ok() {
                sent += 1;
            }
        }
        next += Duration::from_millis(1);
        std::thread::sleep(next.saturating_duration_since(Instant::now()));
    }
    sent
}
