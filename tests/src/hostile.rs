//! A hostile peer on the graph's domain: it learns each topic's real samples (subscribing
//! as any peer may), then publishes, beside the real publishers, those samples broken in
//! every way a peer can break them — arrays of disagreeing lengths, empty arrays, names
//! duplicated, unknown or missing, NaN/±Inf/subnormal/huge values, stamps backwards, far
//! in the future, zero or with nanoseconds past a second, foreign frame ids, a 10 MB
//! array — and raw bytes that are not valid CDR for the type. What the nodes must do
//! about it is the tests' business (tests/tests/hostile_input.rs).

use balance_msgs::{
    CenterOfPressure, Clock, Header, Imu, JointState, KinematicState, LoadCellArray, LoopTiming,
    RosMessage, Time,
};
use rustdds::no_key::{DataReader, DataWriter, SerializerAdapter};
use rustdds::serialization::{CDRDeserializerAdapter, CDRSerializerAdapter};
use rustdds::{DomainParticipant, RepresentationIdentifier, TopicKind};
use serde::{de::DeserializeOwned, Serialize};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Bytes sent as they are, after a CDR little-endian encapsulation header.
pub struct RawBytes(pub Vec<u8>);

pub struct RawAdapter;

impl SerializerAdapter<RawBytes> for RawAdapter {
    type Error = std::convert::Infallible;
    fn output_encoding() -> RepresentationIdentifier {
        RepresentationIdentifier::CDR_LE
    }
    fn to_bytes(value: &RawBytes) -> Result<bytes::Bytes, Self::Error> {
        Ok(bytes::Bytes::from(value.0.clone()))
    }
}

/// Messages with a header whose stamp and frame the peer can break.
pub trait Stamped {
    fn header_mut(&mut self) -> &mut Header;
}

macro_rules! stamped {
    ($($t:ty),*) => {$(
        impl Stamped for $t {
            fn header_mut(&mut self) -> &mut Header {
                &mut self.header
            }
        }
    )*};
}
stamped!(
    JointState,
    Imu,
    LoadCellArray,
    CenterOfPressure,
    KinematicState,
    LoopTiming
);

/// The stamp and frame breakages of `m`.
fn stamps<T: Stamped + Clone>(m: &T) -> Vec<T> {
    let mut out = Vec::new();
    let mut push = |f: &dyn Fn(&mut Header)| out.push(edited(m, |x| f(x.header_mut())));
    push(&|h| h.stamp.sec -= 100); // backwards (negative early in a run)
    push(&|h| h.stamp.sec = i32::MAX); // far in the future
    push(&|h| {
        h.stamp.sec = 0;
        h.stamp.nanosec = 0
    });
    push(&|h| h.stamp.nanosec = 2_000_000_000);
    push(&|h| h.frame_id = "not_our_frame".into());
    push(&|h| h.frame_id = "x".repeat(100_000));
    out
}

/// The float breakages: NaN, ±Inf, the smallest subnormal, a huge value.
const BAD_FLOATS: [f64; 5] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 5e-324, 1e300];

/// A message type the peer knows how to break.
pub trait Breakable: RosMessage + Clone + Send + 'static {
    /// Every breakage of the real sample `m` (without the 10 MB one).
    fn broken(m: &Self) -> Vec<Self>;
    /// `m` with an array of about 10 MB.
    fn huge(m: &Self) -> Self;
}

/// A copy of `m` changed by `f`.
fn edited<T: Clone>(m: &T, f: impl FnOnce(&mut T)) -> T {
    let mut x = m.clone();
    f(&mut x);
    x
}

fn float_variants<T: Clone>(m: &T, set: &dyn Fn(&mut T, f64)) -> Vec<T> {
    BAD_FLOATS
        .iter()
        .map(|&v| edited(m, |x| set(x, v)))
        .collect()
}

fn first(v: &mut [f64], x: f64) {
    if let Some(a) = v.first_mut() {
        *a = x;
    }
}

const TEN_MB_F64: usize = 10 * 1024 * 1024 / 8;

impl Breakable for JointState {
    fn broken(m: &Self) -> Vec<Self> {
        let mut out = stamps(m);
        let mut with = |f: &dyn Fn(&mut Self)| out.push(edited(m, f));
        with(&|x| {
            x.position.pop();
        });
        with(&|x| x.velocity.push(0.0));
        with(&|x| x.effort = vec![0.0; x.name.len() + 3]);
        with(&|x| {
            x.name.clear();
            x.position.clear();
            x.velocity.clear();
            x.effort.clear();
        });
        with(&|x| {
            x.position.clear();
            x.velocity.clear();
            x.effort.clear();
        });
        with(&|x| {
            if let Some(n) = x.name.first().cloned() {
                x.name.push(n);
                x.position.push(0.0);
                x.velocity.push(0.0);
                x.effort.push(0.0);
            }
        });
        with(&|x| {
            if let Some(n) = x.name.first_mut() {
                *n = "not_our_joint".into();
            }
        });
        with(&|x| {
            x.name.pop();
            x.position.pop();
            x.velocity.pop();
            x.effort.pop();
        });
        out.extend(float_variants(m, &|x, v| first(&mut x.position, v)));
        out.extend(float_variants(m, &|x, v| first(&mut x.velocity, v)));
        out.extend(float_variants(m, &|x, v| {
            if x.effort.is_empty() {
                x.effort = vec![0.0; x.name.len()];
            }
            first(&mut x.effort, v)
        }));
        out
    }
    fn huge(m: &Self) -> Self {
        edited(m, |x| x.position = vec![0.0; TEN_MB_F64])
    }
}

impl Breakable for Imu {
    fn broken(m: &Self) -> Vec<Self> {
        let mut out = stamps(m);
        out.extend(float_variants(m, &|x, v| x.orientation.w = v));
        out.extend(float_variants(m, &|x, v| x.angular_velocity.x = v));
        out.extend(float_variants(m, &|x, v| x.linear_acceleration.z = v));
        out.extend(float_variants(m, &|x, v| x.orientation_covariance[0] = v));
        out.push(edited(m, |x| x.orientation.w = 2.0)); // not a unit quaternion
        out.push(edited(m, |x| x.orientation = Default::default())); // all zero
        out
    }
    fn huge(m: &Self) -> Self {
        // No arrays: the biggest an Imu gets is a long frame id.
        edited(m, |x| x.header.frame_id = "f".repeat(10 * 1024 * 1024))
    }
}

impl Breakable for LoadCellArray {
    fn broken(m: &Self) -> Vec<Self> {
        let mut out = stamps(m);
        let mut with = |f: &dyn Fn(&mut Self)| out.push(edited(m, f));
        with(&|x| x.cells.clear());
        with(&|x| {
            x.cells.pop();
        });
        with(&|x| {
            if let Some(c) = x.cells.first().cloned() {
                x.cells.push(c);
            }
        });
        with(&|x| {
            if let Some(c) = x.cells.first_mut() {
                c.name = "not_our_cell".into();
            }
        });
        with(&|x| {
            if let Some(c) = x.cells.first_mut() {
                c.name.clear();
            }
        });
        out.extend(float_variants(m, &|x, v| {
            if let Some(c) = x.cells.first_mut() {
                c.force = v;
            }
        }));
        out
    }
    fn huge(m: &Self) -> Self {
        let cell = m.cells.first().cloned().unwrap_or_default();
        edited(m, |x| x.cells = vec![cell; 10 * 1024 * 1024 / 16])
    }
}

impl Breakable for CenterOfPressure {
    fn broken(m: &Self) -> Vec<Self> {
        let mut out = stamps(m);
        let mut with = |f: &dyn Fn(&mut Self)| out.push(edited(m, f));
        with(&|x| {
            x.foot_cop.pop();
        });
        with(&|x| x.foot_contact.push(true));
        with(&|x| {
            x.foot_normal_force.clear();
        });
        with(&|x| {
            x.foot_names.clear();
            x.foot_cop.clear();
            x.foot_normal_force.clear();
            x.foot_contact.clear();
        });
        with(&|x| {
            if let Some(n) = x.foot_names.first_mut() {
                *n = "not_our_foot".into();
            }
        });
        with(&|x| {
            if let Some(n) = x.foot_names.first().cloned() {
                x.foot_names.push(n);
                x.foot_cop.push(Default::default());
                x.foot_normal_force.push(0.0);
                x.foot_contact.push(false);
            }
        });
        out.extend(float_variants(m, &|x, v| {
            x.valid = true;
            x.cop.x = v
        }));
        out.extend(float_variants(m, &|x, v| {
            x.valid = true;
            x.normal_force = v
        }));
        out.extend(float_variants(m, &|x, v| {
            first(&mut x.foot_normal_force, v)
        }));
        out
    }
    fn huge(m: &Self) -> Self {
        edited(m, |x| x.foot_normal_force = vec![0.0; TEN_MB_F64])
    }
}

impl Breakable for KinematicState {
    fn broken(m: &Self) -> Vec<Self> {
        let mut out = stamps(m);
        let mut with = |f: &dyn Fn(&mut Self)| out.push(edited(m, f));
        with(&|x| {
            x.joint_positions.pop();
        });
        with(&|x| x.joint_velocities.push(0.0));
        with(&|x| {
            x.com_jacobian.pop();
        });
        with(&|x| x.jacobian_columns = u32::MAX);
        with(&|x| x.jacobian_columns += 1);
        with(&|x| {
            x.contact_active.pop();
        });
        with(&|x| {
            x.contact_positions.push(Default::default());
        });
        with(&|x| {
            x.contact_jacobians.truncate(x.contact_jacobians.len() / 2);
        });
        with(&|x| {
            x.task_positions.push(Default::default());
        });
        with(&|x| {
            x.joint_names.clear();
            x.joint_positions.clear();
            x.joint_velocities.clear();
            x.com_jacobian.clear();
            x.contact_names.clear();
            x.contact_active.clear();
            x.contact_positions.clear();
            x.contact_jacobians.clear();
            x.jacobian_columns = 0;
        });
        with(&|x| {
            if let Some(n) = x.joint_names.first().cloned() {
                x.joint_names.push(n);
                x.joint_positions.push(0.0);
                x.joint_velocities.push(0.0);
            }
        });
        with(&|x| {
            if let Some(n) = x.joint_names.first_mut() {
                *n = "not_our_joint".into();
            }
        });
        with(&|x| x.base_orientation.w = 3.0);
        out.extend(float_variants(m, &|x, v| x.com.x = v));
        out.extend(float_variants(m, &|x, v| x.com_velocity.y = v));
        out.extend(float_variants(m, &|x, v| first(&mut x.joint_positions, v)));
        out.extend(float_variants(m, &|x, v| first(&mut x.com_jacobian, v)));
        out.extend(float_variants(m, &|x, v| x.base_orientation.x = v));
        out
    }
    fn huge(m: &Self) -> Self {
        edited(m, |x| x.com_jacobian = vec![0.0; TEN_MB_F64])
    }
}

impl Breakable for LoopTiming {
    fn broken(m: &Self) -> Vec<Self> {
        let mut out = stamps(m);
        out.extend(float_variants(m, &|x, v| x.loop_latency = v));
        out.extend(float_variants(m, &|x, v| x.loop_latency_max = v));
        out.push(edited(m, |x| x.steps = u64::MAX));
        out.push(edited(m, |x| x.deadline_misses = u64::MAX));
        out
    }
    fn huge(m: &Self) -> Self {
        edited(m, |x| x.header.frame_id = "f".repeat(10 * 1024 * 1024))
    }
}

impl Breakable for Clock {
    fn broken(m: &Self) -> Vec<Self> {
        let mut out = Vec::new();
        for (sec, nanosec) in [
            (m.clock.sec - 100, m.clock.nanosec),
            (i32::MAX, 0),
            (0, 0),
            (m.clock.sec, 2_000_000_000),
            (-1, 0),
        ] {
            out.push(edited(m, |x| x.clock = Time { sec, nanosec }));
        }
        out
    }
    fn huge(m: &Self) -> Self {
        m.clone()
    }
}

/// What the peer sent, by topic: (broken samples, garbage samples, 10 MB samples).
pub type Sent = BTreeMap<String, (u64, u64, u64)>;

/// The hostile peer, running in its own thread until [`Hostile::finish`].
pub struct Hostile {
    stop: Arc<AtomicBool>,
    go: Arc<AtomicBool>,
    thread: std::thread::JoinHandle<Sent>,
}

/// One topic the peer attacks: it reads a real sample, then publishes broken ones.
struct Target<T: Breakable + Serialize + DeserializeOwned> {
    topic: String,
    reader: DataReader<T, CDRDeserializerAdapter<T>>,
    writer: DataWriter<T, CDRSerializerAdapter<T>>,
    raw: DataWriter<RawBytes, RawAdapter>,
    template: Option<T>,
    variants: Vec<T>,
    next: usize,
    sent: (u64, u64, u64),
}

trait Attack: Send {
    fn topic(&self) -> &str;
    /// Learns a template if none yet; then sends one broken sample and one of garbage.
    fn round(&mut self, k: u64, rng: &mut u64, huge: bool, go: bool);
    fn sent(&self) -> (u64, u64, u64);
}

fn xorshift(s: &mut u64) -> u64 {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    *s
}

impl<T: Breakable + Serialize + DeserializeOwned> Attack for Target<T> {
    fn topic(&self) -> &str {
        &self.topic
    }
    fn round(&mut self, k: u64, rng: &mut u64, huge: bool, go: bool) {
        if self.template.is_none() {
            if let Ok(Some(s)) = self.reader.take_next_sample() {
                let m = s.value().clone();
                self.variants = T::broken(&m);
                self.template = Some(m);
            }
            return;
        }
        if !go {
            return;
        }
        if let Some(v) = self.variants.get(self.next % self.variants.len().max(1)) {
            if self.writer.write(v.clone(), None).is_ok() {
                self.sent.0 += 1;
            }
        }
        self.next += 1;
        // Garbage: 0 to 200 random bytes, sometimes a huge claimed sequence length.
        let n = (xorshift(rng) % 200) as usize;
        let mut bytes: Vec<u8> = (0..n).map(|_| xorshift(rng) as u8).collect();
        if k.is_multiple_of(7) && bytes.len() >= 12 {
            bytes[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
        }
        if self.raw.write(RawBytes(bytes), None).is_ok() {
            self.sent.1 += 1;
        }
        // One 10 MB sample per topic, early on.
        if huge && self.sent.2 == 0 && self.next == 20 {
            if let Some(t) = &self.template {
                if self.writer.write(T::huge(t), None).is_ok() {
                    self.sent.2 += 1;
                }
            }
        }
    }
    fn sent(&self) -> (u64, u64, u64) {
        self.sent
    }
}

fn target<T: Breakable + Serialize + DeserializeOwned>(
    dp: &DomainParticipant,
    topic: &str,
) -> Box<dyn Attack> {
    // Reliable, keep-last 10: what our nodes and rclcpp publish with.
    let qos: rustdds::QosPolicies = (&dds_link::qos::default_qos()).into();
    let best_effort: rustdds::QosPolicies = (&dds_link::qos::sensor_data()).into();
    let dds_name = format!("rt{topic}");
    let t = dp
        .create_topic(dds_name, T::dds_type_name(), &qos, TopicKind::NoKey)
        .unwrap();
    let sub = dp.create_subscriber(&best_effort).unwrap();
    let reader = sub
        .create_datareader_no_key::<T, CDRDeserializerAdapter<T>>(&t, Some(best_effort.clone()))
        .unwrap();
    let publ = dp.create_publisher(&qos).unwrap();
    let writer = publ
        .create_datawriter_no_key::<T, CDRSerializerAdapter<T>>(&t, Some(qos.clone()))
        .unwrap();
    let raw = publ
        .create_datawriter_no_key::<RawBytes, RawAdapter>(&t, Some(qos))
        .unwrap();
    Box::new(Target {
        topic: topic.to_string(),
        reader,
        writer,
        raw,
        template: None,
        variants: Vec::new(),
        next: 0,
        sent: (0, 0, 0),
    })
}

impl Hostile {
    /// Starts the peer on `domain`, attacking every topic the nodes read, every `period`;
    /// with `huge`, also one 10 MB sample per topic.
    /// It only listens (learning the topics' samples) until [`Hostile::attack`].
    pub fn start(domain: u16, period: Duration, huge: bool) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let go = Arc::new(AtomicBool::new(false));
        let (flag, attacking) = (stop.clone(), go.clone());
        let thread = std::thread::spawn(move || {
            let dp = DomainParticipant::new(domain).unwrap();
            let mut targets: Vec<Box<dyn Attack>> = vec![
                target::<JointState>(&dp, "/joint_states"),
                target::<Imu>(&dp, "/imu"),
                target::<LoadCellArray>(&dp, "/load_cells"),
                target::<CenterOfPressure>(&dp, "/cop"),
                target::<KinematicState>(&dp, "/kinematic_state"),
                target::<JointState>(&dp, "/joint_commands"),
                target::<LoopTiming>(&dp, "/loop_timing"),
                target::<Clock>(&dp, "/clock"),
            ];
            // HOSTILE_TOPICS=/cop,/imu: attack only those (to find which one a node acts on).
            if let Ok(only) = std::env::var("HOSTILE_TOPICS") {
                let only: Vec<&str> = only.split(',').collect();
                targets.retain(|t| only.contains(&t.topic()));
            }
            let mut rng = 0x9e37_79b9_7f4a_7c15u64;
            let mut k = 0;
            let mut next = Instant::now();
            while !flag.load(Ordering::Relaxed) {
                let go = attacking.load(Ordering::Relaxed);
                for t in &mut targets {
                    t.round(k, &mut rng, huge, go);
                }
                k += 1;
                next += period;
                std::thread::sleep(next.saturating_duration_since(Instant::now()));
            }
            targets
                .iter()
                .map(|t| (t.topic().to_string(), t.sent()))
                .collect()
        });
        Self { stop, go, thread }
    }

    /// From now on the peer publishes its broken samples (on the topics it has learned, and
    /// on the others once it has).
    pub fn attack(&self) {
        self.go.store(true, Ordering::Relaxed);
    }

    /// Stops the peer; what it sent, by topic.
    pub fn finish(self) -> Sent {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.join().unwrap()
    }
}
