//! What `bag_play` publishes and when, without DDS: the messages of a bag (a rosbag2
//! directory or one MCAP file) selected by topic, renamed by remaps, from a start offset,
//! in log-time order (the receive time the recorder stored, what `ros2 bag play` times
//! by), with each topic's type and recorded offered QoS.
//!
//! A bag whose recorder was killed has no `metadata.yaml` and its last file ends in the
//! middle of a chunk: its MCAP files are read in name order up to the first record that
//! cannot be read, and what was cut is said in [`Playlist::warnings`].

use crate::qos::{self, Durability, OfferedQos, Reliability};
use crate::{BagError, BagInfo};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Which messages to play.
#[derive(Debug, Clone, Default)]
pub struct Selection {
    /// Only these topics (recorded names); empty: all.
    pub topics: Vec<String>,
    /// Not these topics (recorded names), also when `topics` names them.
    pub exclude: Vec<String>,
    /// Recorded name → published name (`ros2 bag play --remap from:=to`).
    pub remap: Vec<(String, String)>,
    /// Skip this much of the bag from its first message [ns].
    pub start_offset_ns: u64,
}

impl Selection {
    fn wants(&self, topic: &str) -> bool {
        (self.topics.is_empty() || self.topics.iter().any(|t| t == topic))
            && !self.exclude.iter().any(|t| t == topic)
    }

    fn published_name(&self, topic: &str) -> String {
        self.remap
            .iter()
            .find(|(from, _)| from == topic)
            .map_or_else(|| topic.to_string(), |(_, to)| to.clone())
    }
}

/// The QoS a topic is played with: rosbag2's rule, the recorded publishers' profile when
/// they all offered the same reliability and durability, else rclcpp's default
/// (reliable, volatile), which every subscriber matches but a transient-local one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlayQos {
    pub reliable: bool,
    pub transient_local: bool,
}

impl PlayQos {
    /// rclcpp's default profile's policies.
    pub const DEFAULT: Self = Self {
        reliable: true,
        transient_local: false,
    };

    /// The profile to offer for these recorded offers, and whether they disagreed (or
    /// none was recorded), so the default was taken.
    pub fn from_offers(offers: &[OfferedQos]) -> (Self, bool) {
        let policy = |o: &OfferedQos| Self {
            reliable: !matches!(o.reliability, Reliability::BestEffort),
            transient_local: matches!(o.durability, Durability::TransientLocal),
        };
        let mut it = offers.iter().map(policy);
        match it.next() {
            Some(first) if it.all(|p| p == first) => (first, false),
            _ => (Self::DEFAULT, true),
        }
    }
}

/// One topic to publish.
#[derive(Debug, Clone)]
pub struct PlayTopic {
    /// The name it was recorded under.
    pub recorded_name: String,
    /// The name it is published under (after `--remap`).
    pub name: String,
    /// `pkg/msg/Type`.
    pub type_name: String,
    /// The recorded schema's text (`ros2msg`, every nested definition) and REP 2011 type
    /// hash, empty when the bag has none: what a bag written from these messages needs.
    pub definition: String,
    pub type_hash: String,
    pub qos: PlayQos,
    /// Messages of it in the playlist.
    pub count: u64,
}

/// One message to publish: its topic (an index into [`Playlist::topics`]), its log time
/// [ns] and its CDR bytes with the encapsulation header.
#[derive(Debug, Clone)]
pub struct PlayMessage {
    pub topic: usize,
    pub log_time: u64,
    pub data: Vec<u8>,
}

/// The messages to play, in log-time order.
#[derive(Debug, Clone, Default)]
pub struct Playlist {
    pub topics: Vec<PlayTopic>,
    pub messages: Vec<PlayMessage>,
    /// The log time of the bag's first message (before the start offset) [ns].
    pub bag_start_ns: u64,
    /// The log time of its last message [ns].
    pub bag_end_ns: u64,
    /// What could not be read, or was read in a way the user should know of (a killed
    /// recorder's bag, a topic whose recorded QoS could not be used).
    pub warnings: Vec<String>,
}

impl Playlist {
    /// The log time playing starts from [ns]: the first message's plus the offset.
    pub fn start_ns(&self, sel: &Selection) -> u64 {
        self.bag_start_ns.saturating_add(sel.start_offset_ns)
    }
}

/// The MCAP files to read: the one given, a bag directory's as its metadata lists them,
/// or (no `metadata.yaml`: a killed recorder's bag) every `*.mcap` in it by name.
fn bag_files(path: &Path, warnings: &mut Vec<String>) -> Result<Vec<PathBuf>, BagError> {
    if path.is_file() {
        return Ok(vec![path.to_path_buf()]);
    }
    if !path.is_dir() {
        return Err(BagError::io(
            path,
            std::io::Error::new(std::io::ErrorKind::NotFound, "no such bag"),
        ));
    }
    if path.join(crate::metadata::FILE_NAME).exists() {
        let info = BagInfo::read(path)?;
        return Ok(info
            .relative_file_paths
            .iter()
            .map(|p| path.join(p))
            .collect());
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(path)
        .map_err(|e| BagError::io(path, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
        .collect();
    if files.is_empty() {
        return Err(BagError::NoFiles(path.display().to_string()));
    }
    files.sort();
    warnings.push(format!(
        "{}: no {} (its recorder was killed?): playing its {} MCAP file(s) as far as they can be read; `bag_reindex` repairs it",
        path.display(),
        crate::metadata::FILE_NAME,
        files.len()
    ));
    Ok(files)
}

/// Reads the bag at `path` (a rosbag2 directory or one `.mcap` file) into the playlist
/// `sel` selects. Fails naming the path when there is no bag there or nothing in it can
/// be read; a file that breaks off is played up to its last readable message, with a
/// warning.
pub fn load(path: &Path, sel: &Selection) -> Result<Playlist, BagError> {
    let mut list = Playlist::default();
    let files = bag_files(path, &mut list.warnings)?;
    let mut topic_index: BTreeMap<String, usize> = BTreeMap::new();
    let (mut first, mut last) = (u64::MAX, 0u64);
    let mut read_any = false;
    for file in &files {
        let buf = std::fs::read(file).map_err(|e| BagError::io(file, e))?;
        let stream = match mcap::MessageStream::new(&buf) {
            Ok(s) => s,
            Err(e) => {
                if read_any {
                    list.warnings
                        .push(format!("{}: not played: {e}", file.display()));
                    continue;
                }
                return Err(BagError::mcap(file, e));
            }
        };
        for (in_file, m) in stream.enumerate() {
            let m = match m {
                Ok(m) => m,
                Err(e) => {
                    list.warnings.push(format!(
                        "{}: cut after {in_file} readable messages ({e}): the rest of it is not played",
                        file.display()
                    ));
                    break;
                }
            };
            read_any = true;
            first = first.min(m.log_time);
            last = last.max(m.log_time);
            let recorded = m.channel.topic.as_str();
            if !sel.wants(recorded) {
                continue;
            }
            let topic = match topic_index.get(recorded) {
                Some(&i) => i,
                None => {
                    let schema = m.channel.schema.as_ref();
                    let type_name = schema.map_or_else(String::new, |s| s.name.clone());
                    let definition = schema.map_or_else(String::new, |s| {
                        String::from_utf8_lossy(&s.data).into_owned()
                    });
                    let type_hash = m
                        .channel
                        .metadata
                        .get("topic_type_hash")
                        .cloned()
                        .unwrap_or_default();
                    let offers = m
                        .channel
                        .metadata
                        .get("offered_qos_profiles")
                        .map(|y| qos::from_yaml(y));
                    let qos = match offers {
                        Some(Ok(o)) => {
                            let (q, defaulted) = PlayQos::from_offers(&o);
                            if defaulted && !o.is_empty() {
                                list.warnings.push(format!(
                                    "{recorded}: its recorded publishers offered different reliability or durability: played reliable, volatile"
                                ));
                            }
                            q
                        }
                        Some(Err(e)) => {
                            list.warnings.push(format!(
                                "{recorded}: its offered_qos_profiles cannot be read ({e}): played reliable, volatile"
                            ));
                            PlayQos::DEFAULT
                        }
                        None => PlayQos::DEFAULT,
                    };
                    list.topics.push(PlayTopic {
                        recorded_name: recorded.to_string(),
                        name: sel.published_name(recorded),
                        type_name,
                        definition,
                        type_hash,
                        qos,
                        count: 0,
                    });
                    let i = list.topics.len() - 1;
                    topic_index.insert(recorded.to_string(), i);
                    i
                }
            };
            list.messages.push(PlayMessage {
                topic,
                log_time: m.log_time,
                data: m.data.into_owned(),
            });
        }
    }
    if !read_any {
        let why = list.warnings.last().cloned();
        return Err(BagError::NoMessages {
            path: path.display().to_string(),
            why: why.unwrap_or_else(|| "the files hold none".into()),
        });
    }
    list.bag_start_ns = first;
    list.bag_end_ns = last;
    let from = list.start_ns(sel);
    list.messages.retain(|m| m.log_time >= from);
    // Stable: messages of one log time keep the order they were written in.
    list.messages.sort_by_key(|m| m.log_time);
    for m in &list.messages {
        if let Some(t) = list.topics.get_mut(m.topic) {
            t.count += 1;
        }
    }
    for t in &list.topics {
        if t.type_name.is_empty() {
            list.warnings.push(format!(
                "{}: recorded without a schema (type unknown)",
                t.recorded_name
            ));
        }
    }
    Ok(list)
}

/// Bag time against wall time while playing: at `rate` times real time from where it was
/// started or last resumed, standing still while paused. A message is due when the bag
/// time reaches its log time.
#[derive(Debug, Clone)]
pub struct PlayClock {
    rate: f64,
    origin_wall: Instant,
    origin_bag_ns: u64,
    /// The bag time it stands at while paused.
    paused: Option<u64>,
}

/// A playback rate that is not a positive finite number.
#[derive(Debug, thiserror::Error)]
#[error("rate {0}: expected a positive number (1: the recorded speed)")]
pub struct BadRate(pub f64);

impl PlayClock {
    /// A clock at bag time `bag_ns` now, running (or paused, `paused`) at `rate`.
    pub fn new(rate: f64, now: Instant, bag_ns: u64, paused: bool) -> Result<Self, BadRate> {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(BadRate(rate));
        }
        Ok(Self {
            rate,
            origin_wall: now,
            origin_bag_ns: bag_ns,
            paused: paused.then_some(bag_ns),
        })
    }

    pub fn is_paused(&self) -> bool {
        self.paused.is_some()
    }

    /// The bag time at wall time `now` [ns].
    pub fn bag_at(&self, now: Instant) -> u64 {
        match self.paused {
            Some(b) => b,
            None => {
                let wall = now.saturating_duration_since(self.origin_wall).as_nanos() as f64;
                self.origin_bag_ns.saturating_add((wall * self.rate) as u64)
            }
        }
    }

    /// When a message logged at `log_time` is due; `None` while paused.
    pub fn due(&self, log_time: u64) -> Option<Instant> {
        if self.paused.is_some() {
            return None;
        }
        let bag = log_time.saturating_sub(self.origin_bag_ns) as f64;
        Some(self.origin_wall + Duration::from_nanos((bag / self.rate) as u64))
    }

    /// Stops the bag time where it is at `now`.
    pub fn pause(&mut self, now: Instant) {
        if self.paused.is_none() {
            self.paused = Some(self.bag_at(now));
        }
    }

    /// Runs on from where it was paused.
    pub fn resume(&mut self, now: Instant) {
        if let Some(b) = self.paused.take() {
            self.origin_wall = now;
            self.origin_bag_ns = b;
        }
    }

    /// While paused, moves the bag time on to `log_time` (a message played by a step).
    pub fn step_to(&mut self, log_time: u64) {
        if let Some(b) = self.paused.as_mut() {
            *b = (*b).max(log_time);
        }
    }

    /// Starts over at bag time `bag_ns` (a loop), paused or not as it was.
    pub fn restart(&mut self, now: Instant, bag_ns: u64) {
        self.origin_wall = now;
        self.origin_bag_ns = bag_ns;
        if self.paused.is_some() {
            self.paused = Some(bag_ns);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::qos::OfferedQos;

    fn offer(r: Reliability, d: Durability) -> OfferedQos {
        OfferedQos::keep_last(10, r, d)
    }

    #[test]
    fn the_recorded_qos_is_offered_when_the_publishers_agreed() {
        let be = offer(Reliability::BestEffort, Durability::Volatile);
        let latched = offer(Reliability::Reliable, Durability::TransientLocal);
        assert_eq!(
            PlayQos::from_offers(&[be.clone(), be.clone()]),
            (
                PlayQos {
                    reliable: false,
                    transient_local: false
                },
                false
            )
        );
        assert_eq!(
            PlayQos::from_offers(&[latched]),
            (
                PlayQos {
                    reliable: true,
                    transient_local: true
                },
                false
            )
        );
        let reliable = offer(Reliability::Reliable, Durability::Volatile);
        assert_eq!(
            PlayQos::from_offers(&[be, reliable]),
            (PlayQos::DEFAULT, true)
        );
        assert_eq!(PlayQos::from_offers(&[]), (PlayQos::DEFAULT, true));
    }

    #[test]
    fn topics_are_selected_then_excluded_then_renamed() {
        let sel = Selection {
            topics: vec!["/a".into(), "/b".into()],
            exclude: vec!["/b".into()],
            remap: vec![("/a".into(), "/x".into())],
            start_offset_ns: 0,
        };
        assert!(sel.wants("/a") && !sel.wants("/b") && !sel.wants("/c"));
        assert_eq!(sel.published_name("/a"), "/x");
        assert_eq!(sel.published_name("/c"), "/c");
    }

    #[test]
    fn the_clock_runs_at_its_rate_stands_while_paused_and_steps() {
        let t0 = Instant::now();
        let ms = Duration::from_millis;
        let mut c = PlayClock::new(2.0, t0, 1_000_000_000, false).unwrap();
        // At twice the speed, bag time 1.5 s is due 0.25 s in.
        assert_eq!(c.due(1_500_000_000), Some(t0 + ms(250)));
        assert_eq!(c.bag_at(t0 + ms(100)), 1_200_000_000);
        c.pause(t0 + ms(100));
        assert_eq!(c.due(1_500_000_000), None);
        assert_eq!(c.bag_at(t0 + ms(900)), 1_200_000_000, "stands while paused");
        c.step_to(1_300_000_000);
        c.step_to(1_250_000_000);
        assert_eq!(
            c.bag_at(t0 + ms(900)),
            1_300_000_000,
            "a step never goes back"
        );
        c.resume(t0 + ms(1000));
        assert_eq!(c.due(1_500_000_000), Some(t0 + ms(1100)));
        c.restart(t0 + ms(2000), 1_000_000_000);
        assert_eq!(c.bag_at(t0 + ms(2050)), 1_100_000_000);
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(PlayClock::new(bad, t0, 0, false).is_err(), "{bad}");
        }
    }
}
