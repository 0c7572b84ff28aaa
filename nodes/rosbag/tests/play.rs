//! What `bag_play` would publish, read from real bag files: selection, remaps, the start
//! offset and order; a killed recorder's bag played as far as it can be read; a missing or
//! broken bag refused naming it.

use balance_msgs::{cdr, type_hash::rihs01, JointState, RosMessage};
use rosbag::play::{load, PlayQos, Selection};
use rosbag::qos::{Durability, OfferedQos, Reliability};
use rosbag::{BagError, BagWriter, TopicSpec, WriterOptions};
use std::path::Path;

fn spec(name: &str, reliability: Reliability) -> TopicSpec {
    TopicSpec {
        name: name.into(),
        type_name: JointState::TYPE_NAME.into(),
        definition: JointState::definition(),
        type_hash: rihs01::<JointState>(),
        offered_qos: vec![OfferedQos::keep_last(10, reliability, Durability::Volatile)],
    }
}

fn message(i: u64) -> Vec<u8> {
    let m = JointState {
        name: vec!["ankle".into()],
        position: vec![i as f64 * 1e-3],
        ..Default::default()
    };
    cdr::encode(&m).unwrap()
}

/// `n` messages alternating over /a (reliable) and /b (best effort), 1 ms apart from 1 s.
fn write(dir: &Path, n: u64) -> BagWriter {
    let mut w = BagWriter::create(dir, WriterOptions::default()).unwrap();
    let a = w.add_topic(spec("/a", Reliability::Reliable));
    let b = w.add_topic(spec("/b", Reliability::BestEffort));
    for i in 0..n {
        let t = 1_000_000_000 + i * 1_000_000;
        let topic = if i.is_multiple_of(2) { a } else { b };
        w.write(topic, t, t, &message(i)).unwrap();
    }
    w
}

#[test]
fn a_bag_is_played_selected_renamed_from_its_offset_in_log_time_order() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    write(&dir, 1000).finish().unwrap();

    let all = load(&dir, &Selection::default()).unwrap();
    assert!(all.warnings.is_empty(), "{:?}", all.warnings);
    assert_eq!(all.messages.len(), 1000);
    assert_eq!(
        (all.bag_start_ns, all.bag_end_ns),
        (1_000_000_000, 1_999_000_000)
    );
    assert!(all
        .messages
        .windows(2)
        .all(|w| w[0].log_time <= w[1].log_time));
    assert!(all
        .messages
        .iter()
        .enumerate()
        .all(|(i, m)| m.data == message(i as u64)));
    let qos: Vec<_> = all
        .topics
        .iter()
        .map(|t| (t.name.as_str(), t.qos))
        .collect();
    assert_eq!(
        qos,
        [
            (
                "/a",
                PlayQos {
                    reliable: true,
                    transient_local: false
                }
            ),
            (
                "/b",
                PlayQos {
                    reliable: false,
                    transient_local: false
                }
            ),
        ]
    );
    assert_eq!(all.topics[0].type_name, "sensor_msgs/msg/JointState");

    // Half a second in, /a only, published as /x.
    let sel = Selection {
        topics: vec!["/a".into(), "/b".into()],
        exclude: vec!["/b".into()],
        remap: vec![("/a".into(), "/x".into())],
        start_offset_ns: 500_000_000,
    };
    let some = load(&dir, &sel).unwrap();
    assert_eq!(some.topics.len(), 1);
    assert_eq!(
        (
            some.topics[0].name.as_str(),
            some.topics[0].recorded_name.as_str()
        ),
        ("/x", "/a")
    );
    assert_eq!(some.messages.len(), 250);
    assert_eq!(some.topics[0].count, 250);
    assert_eq!(some.messages[0].log_time, 1_500_000_000);
    assert_eq!(some.messages[0].data, message(500));
    assert_eq!(some.start_ns(&sel), 1_500_000_000);

    // One file of it, given by path, plays the same.
    let file = load(&dir.join("run_0.mcap"), &Selection::default()).unwrap();
    assert_eq!(file.messages.len(), 1000);
}

#[test]
fn a_killed_recorders_bag_is_played_up_to_what_it_flushed_and_says_so() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("killed");
    let mut w = write(&dir, 600);
    w.flush().unwrap();
    // 200 more still in the open chunk when the "kill" happens.
    let late = w.add_topic(spec("/late", Reliability::Reliable));
    for i in 0..200 {
        w.write(late, 3_000_000_000 + i, 3_000_000_000 + i, &message(i))
            .unwrap();
    }
    std::mem::forget(w);
    // And a last chunk cut in the middle, as a kill during a write leaves it.
    let path = dir.join("killed_0.mcap");
    let mut bytes = std::fs::read(&path).unwrap();
    let whole = bytes.len();
    let torn = bytes[8..whole.min(400)].to_vec();
    bytes.extend_from_slice(&torn);
    std::fs::write(&path, &bytes).unwrap();

    let list = load(&dir, &Selection::default()).unwrap();
    assert_eq!(list.messages.len(), 600);
    assert!(list
        .messages
        .iter()
        .enumerate()
        .all(|(i, m)| m.data == message(i as u64)));
    let said = list.warnings.join("\n");
    assert!(said.contains("no metadata.yaml"), "{said}");
    assert!(said.contains("cut after 600 readable messages"), "{said}");
}

#[test]
fn no_bag_or_an_unreadable_one_is_refused_naming_it() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("nothing_here");
    let e = load(&missing, &Selection::default()).unwrap_err();
    assert!(
        matches!(e, BagError::Io { .. }) && e.to_string().contains("nothing_here"),
        "{e}"
    );

    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let e = load(&empty, &Selection::default()).unwrap_err();
    assert!(matches!(e, BagError::NoFiles(_)), "{e}");

    let garbage = tmp.path().join("garbage");
    std::fs::create_dir(&garbage).unwrap();
    std::fs::write(garbage.join("garbage_0.mcap"), b"not an mcap file at all").unwrap();
    let e = load(&garbage, &Selection::default()).unwrap_err();
    assert!(e.to_string().contains("garbage_0.mcap"), "{e}");
}
