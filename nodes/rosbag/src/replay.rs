//! A node re-run on a bag's inputs, without DDS: the recorded inputs grouped into steps by
//! their header stamps, the recorded outputs by the stamp they answer, and the comparison
//! of a replayed output with the recorded one (bytes first; a `sensor_msgs/JointState`
//! field by field when they differ).
//!
//! Every input and output type must begin with a `std_msgs/Header`, as every stamped ROS
//! message does: the stamp is read from the CDR bytes without knowing the rest of the type.

use crate::play::{load, PlayMessage, PlayTopic, Playlist, Selection};
use crate::BagError;
use std::collections::btree_map::Entry;
use std::collections::BTreeMap;
use std::path::Path;

/// The header stamp [ns] of a stamped message's CDR (little-endian, header first):
/// `sec` (i32) and `nanosec` (u32) right after the 4-byte encapsulation.
pub fn header_stamp_ns(cdr: &[u8]) -> Option<u64> {
    let sec = i32::from_le_bytes(cdr.get(4..8)?.try_into().ok()?);
    let nanosec = u32::from_le_bytes(cdr.get(8..12)?.try_into().ok()?);
    (cdr.get(..2)? == [0x00, 0x01] && sec >= 0 && nanosec < 1_000_000_000)
        .then(|| sec as u64 * 1_000_000_000 + u64::from(nanosec))
}

/// Why a bag cannot be replayed.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error(transparent)]
    Bag(#[from] BagError),
    #[error("{bag}: no message on `{topic}` (its topics: {have})")]
    NoTopic {
        bag: String,
        topic: String,
        have: String,
    },
    #[error("{topic}: a message without a readable header stamp (little-endian CDR, a std_msgs/Header first)")]
    NoStamp { topic: String },
}

/// One step: its stamp and the first recorded message of each input topic with it.
#[derive(Debug, Clone)]
pub struct Step {
    pub stamp_ns: u64,
    /// (input index, CDR bytes as recorded).
    pub inputs: Vec<(usize, Vec<u8>)>,
}

/// What a replay feeds and what it expects.
#[derive(Debug, Clone)]
pub struct Recorded {
    pub inputs: Vec<PlayTopic>,
    pub outputs: Vec<PlayTopic>,
    /// In stamp order: every stamp of the step topic (the first input).
    pub steps: Vec<Step>,
    /// Per output: the first recorded answer for each stamp.
    pub answers: Vec<BTreeMap<u64, Vec<u8>>>,
    /// Per output: recorded answers for a stamp already answered (a re-sent step's).
    pub repeated: Vec<u64>,
    pub warnings: Vec<String>,
}

/// Reads the `inputs` and `outputs` of the bag at `bag`: the steps are the stamps of the
/// first input.
pub fn load_recorded(
    bag: &Path,
    inputs: &[String],
    outputs: &[String],
) -> Result<Recorded, ReplayError> {
    let sel = Selection {
        topics: inputs.iter().chain(outputs).cloned().collect(),
        ..Selection::default()
    };
    let list = load(bag, &sel)?;
    let index = |name: &String| -> Result<usize, ReplayError> {
        list.topics
            .iter()
            .position(|t| &t.recorded_name == name)
            .ok_or_else(|| ReplayError::NoTopic {
                bag: bag.display().to_string(),
                topic: name.clone(),
                have: have(&list),
            })
    };
    let in_idx: Vec<usize> = inputs.iter().map(index).collect::<Result<_, _>>()?;
    let out_idx: Vec<usize> = outputs.iter().map(index).collect::<Result<_, _>>()?;
    let stamp = |m: &PlayMessage| -> Result<u64, ReplayError> {
        header_stamp_ns(&m.data).ok_or_else(|| ReplayError::NoStamp {
            topic: list
                .topics
                .get(m.topic)
                .map_or_else(String::new, |t| t.recorded_name.clone()),
        })
    };
    // Per input: stamp → its first message.
    let mut by_stamp: Vec<BTreeMap<u64, Vec<u8>>> = vec![BTreeMap::new(); in_idx.len()];
    let mut answers: Vec<BTreeMap<u64, Vec<u8>>> = vec![BTreeMap::new(); out_idx.len()];
    let mut repeated = vec![0u64; out_idx.len()];
    for m in &list.messages {
        if let Some(i) = in_idx.iter().position(|&t| t == m.topic) {
            if let Some(map) = by_stamp.get_mut(i) {
                map.entry(stamp(m)?).or_insert_with(|| m.data.clone());
            }
        }
        if let Some(o) = out_idx.iter().position(|&t| t == m.topic) {
            let s = stamp(m)?;
            if let (Some(map), Some(r)) = (answers.get_mut(o), repeated.get_mut(o)) {
                match map.entry(s) {
                    Entry::Vacant(e) => {
                        e.insert(m.data.clone());
                    }
                    Entry::Occupied(_) => *r += 1,
                }
            }
        }
    }
    let steps = by_stamp
        .first()
        .map(|first| {
            first
                .keys()
                .map(|&s| Step {
                    stamp_ns: s,
                    inputs: by_stamp
                        .iter()
                        .enumerate()
                        .filter_map(|(i, map)| map.get(&s).map(|d| (i, d.clone())))
                        .collect(),
                })
                .collect()
        })
        .unwrap_or_default();
    let pick = |idx: &[usize]| -> Vec<PlayTopic> {
        idx.iter()
            .filter_map(|&i| list.topics.get(i).cloned())
            .collect()
    };
    Ok(Recorded {
        inputs: pick(&in_idx),
        outputs: pick(&out_idx),
        steps,
        answers,
        repeated,
        warnings: list.warnings,
    })
}

fn have(list: &Playlist) -> String {
    let names: Vec<&str> = list
        .topics
        .iter()
        .map(|t| t.recorded_name.as_str())
        .collect();
    if names.is_empty() {
        "none of those asked for".into()
    } else {
        names.join(", ")
    }
}

/// How a replayed output differs from the recorded one; `None` when the bytes are equal.
/// A `sensor_msgs/msg/JointState` is compared field by field (names, and the largest
/// difference of each array); any other type by its first differing byte.
pub fn difference(type_name: &str, recorded: &[u8], replayed: &[u8]) -> Option<String> {
    if recorded == replayed {
        return None;
    }
    if type_name == "sensor_msgs/msg/JointState" {
        if let (Ok(a), Ok(b)) = (
            balance_msgs::cdr::decode::<balance_msgs::JointState>(recorded),
            balance_msgs::cdr::decode::<balance_msgs::JointState>(replayed),
        ) {
            let mut parts = Vec::new();
            if a.name != b.name {
                parts.push(format!("name {:?} -> {:?}", a.name, b.name));
            }
            for (field, x, y) in [
                ("position", &a.position, &b.position),
                ("velocity", &a.velocity, &b.velocity),
                ("effort", &a.effort, &b.effort),
            ] {
                if x.len() != y.len() {
                    parts.push(format!("{field}: {} values -> {}", x.len(), y.len()));
                } else if let Some((i, d)) = x
                    .iter()
                    .zip(y)
                    .map(|(p, q)| (q - p).abs())
                    .enumerate()
                    .filter(|(_, d)| *d > 0.0 || d.is_nan())
                    .max_by(|l, r| l.1.total_cmp(&r.1))
                {
                    let (p, q) = (x.get(i).copied(), y.get(i).copied());
                    parts.push(format!(
                        "{field}[{i}] {} -> {} (|diff| {d:.3e})",
                        p.unwrap_or(f64::NAN),
                        q.unwrap_or(f64::NAN)
                    ));
                }
            }
            if a.header != b.header {
                parts.push(format!("header {:?} -> {:?}", a.header, b.header));
            }
            if !parts.is_empty() {
                return Some(parts.join("; "));
            }
        }
    }
    let at = recorded
        .iter()
        .zip(replayed)
        .position(|(a, b)| a != b)
        .unwrap_or(recorded.len().min(replayed.len()));
    Some(format!(
        "{} bytes -> {}, first different at byte {at}",
        recorded.len(),
        replayed.len()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use balance_msgs::{cdr, Header, JointState, Time};

    fn cmd(stamp_ns: u64, effort: f64) -> Vec<u8> {
        cdr::encode(&JointState {
            header: Header {
                stamp: Time::from_nanos(stamp_ns),
                frame_id: String::new(),
            },
            name: vec!["ankle".into()],
            effort: vec![effort],
            ..Default::default()
        })
        .unwrap()
    }

    #[test]
    fn the_stamp_is_read_from_the_header() {
        assert_eq!(
            header_stamp_ns(&cmd(1_234_000_001, 0.0)),
            Some(1_234_000_001)
        );
        assert_eq!(header_stamp_ns(&[0, 1, 0]), None);
        let mut be = cmd(5, 0.0);
        be[1] = 0; // big-endian: not read
        assert_eq!(header_stamp_ns(&be), None);
    }

    #[test]
    fn a_joint_state_differs_by_field_and_equal_bytes_do_not() {
        assert_eq!(
            difference("sensor_msgs/msg/JointState", &cmd(7, 1.5), &cmd(7, 1.5)),
            None
        );
        let d = difference("sensor_msgs/msg/JointState", &cmd(7, 1.5), &cmd(7, 1.25)).unwrap();
        assert!(d.contains("effort[0] 1.5 -> 1.25"), "{d}");
        let d = difference("other/msg/Type", &[0, 1, 0, 0, 5], &[0, 1, 0, 0, 6]).unwrap();
        assert!(d.contains("byte 4"), "{d}");
    }
}
