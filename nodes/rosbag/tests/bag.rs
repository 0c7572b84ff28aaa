//! Writer, reader and reindex on real files: round trip, splitting, compression, and
//! recovery of a bag whose writer never finished (the process-kill case without a process:
//! the writer is leaked after a flush, so neither summary nor metadata is written).

use balance_msgs::{cdr, type_hash::rihs01, JointState, RosMessage};
use rosbag::qos::{Durability, OfferedQos, Reliability};
use rosbag::{reindex, BagInfo, BagWriter, Compression, TopicSpec, WriterOptions};
use std::path::Path;

fn spec(name: &str) -> TopicSpec {
    TopicSpec {
        name: name.into(),
        type_name: JointState::TYPE_NAME.into(),
        definition: JointState::definition(),
        type_hash: rihs01::<JointState>(),
        offered_qos: vec![OfferedQos::keep_last(
            10,
            Reliability::Reliable,
            Durability::Volatile,
        )],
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

/// Writes `n` messages alternating over two topics, 1 ms apart.
fn write(dir: &Path, opts: WriterOptions, n: u64) -> BagWriter {
    let mut w = BagWriter::create(dir, opts).unwrap();
    let a = w.add_topic(spec("/a"));
    let b = w.add_topic(spec("/b"));
    for i in 0..n {
        let t = 1_000_000_000 + i * 1_000_000;
        w.write(
            if i.is_multiple_of(2) { a } else { b },
            t,
            t - 500,
            &message(i),
        )
        .unwrap();
    }
    w
}

fn read_all(dir: &Path) -> Vec<(String, u64, u64, Vec<u8>)> {
    let mut out = Vec::new();
    rosbag::for_each_message(dir, |m| {
        out.push((
            m.topic.to_string(),
            m.log_time,
            m.publish_time,
            m.data.to_vec(),
        ));
        Ok::<(), rosbag::BagError>(())
    })
    .unwrap();
    out
}

#[test]
fn round_trip_keeps_every_message_and_metadata() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let info = write(&dir, WriterOptions::default(), 1000)
        .finish()
        .unwrap();
    assert_eq!(info.message_count, 1000);
    assert_eq!(info.relative_file_paths, vec!["run_0.mcap"]);
    assert_eq!(info.duration.nanoseconds, 999_000_000);
    assert_eq!(info.starting_time.nanoseconds_since_epoch, 1_000_000_000);
    let reread = BagInfo::read(&dir).unwrap();
    assert_eq!(reread, info);
    let counts: Vec<u64> = info
        .topics_with_message_count
        .iter()
        .map(|t| t.message_count)
        .collect();
    assert_eq!(counts, vec![500, 500]);
    let msgs = read_all(&dir);
    assert_eq!(msgs.len(), 1000);
    for (i, (topic, log, publ, data)) in msgs.iter().enumerate() {
        let i = i as u64;
        assert_eq!(topic, if i.is_multiple_of(2) { "/a" } else { "/b" });
        assert_eq!(*log, 1_000_000_000 + i * 1_000_000);
        assert_eq!(*publ, log - 500);
        assert_eq!(data, &message(i));
    }
}

#[test]
fn existing_directory_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let err = BagWriter::create(tmp.path(), WriterOptions::default())
        .err()
        .unwrap();
    assert!(err.to_string().contains("already exists"), "{err}");
}

#[test]
fn splits_by_duration_and_size_and_compresses() {
    let tmp = tempfile::tempdir().unwrap();
    let by_time = tmp.path().join("t");
    let opts = WriterOptions {
        max_file_duration_ns: Some(250_000_000),
        compression: Compression::Zstd,
        ..Default::default()
    };
    let info = write(&by_time, opts, 1000).finish().unwrap();
    assert_eq!(info.files.len(), 4, "{:?}", info.relative_file_paths);
    assert!(info.files.iter().all(|f| f.message_count == 250));
    assert_eq!(read_all(&by_time).len(), 1000);

    let by_size = tmp.path().join("s");
    let opts = WriterOptions {
        max_file_bytes: Some(20_000),
        compression: Compression::Lz4,
        ..Default::default()
    };
    let info = write(&by_size, opts, 2000).finish().unwrap();
    assert!(info.files.len() >= 3, "{:?}", info.files);
    assert_eq!(
        info.files.iter().map(|f| f.message_count).sum::<u64>(),
        2000
    );
    for f in &info.files[..info.files.len() - 1] {
        let len = std::fs::metadata(by_size.join(&f.path)).unwrap().len();
        assert!(len < 40_000, "{} is {len} bytes", f.path);
    }
    let msgs = read_all(&by_size);
    assert_eq!(msgs.len(), 2000);
    assert!(msgs
        .iter()
        .enumerate()
        .all(|(i, m)| m.3 == message(i as u64)));
}

#[test]
fn reindex_recovers_what_was_flushed_before_a_kill() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("killed");
    let opts = WriterOptions {
        compression: Compression::Zstd,
        ..Default::default()
    };
    let mut w = write(&dir, opts, 600);
    w.flush().unwrap();
    // 200 more that are still in the open chunk when the "kill" happens.
    let a = w.add_topic(spec("/late"));
    for i in 0..200 {
        w.write(a, 3_000_000_000 + i, 3_000_000_000 + i, &message(i))
            .unwrap();
    }
    std::mem::forget(w);
    assert!(BagInfo::read(&dir).is_err(), "no metadata after a kill");

    let report = reindex(&dir).unwrap();
    assert_eq!(report.message_count, 600);
    assert!(report.files[0].rewritten);
    let info = BagInfo::read(&dir).unwrap();
    assert_eq!(info.message_count, 600);
    assert_eq!(info.topics_with_message_count.len(), 2);
    let t = &info.topics_with_message_count[0].topic_metadata;
    assert_eq!(t.type_description_hash, rihs01::<JointState>());
    assert_eq!(t.offered_qos_profiles[0].depth, 10);
    let msgs = read_all(&dir);
    assert_eq!(msgs.len(), 600);
    assert!(msgs
        .iter()
        .enumerate()
        .all(|(i, m)| m.3 == message(i as u64)));

    // A second reindex of the now complete file changes nothing.
    let again = reindex(&dir).unwrap();
    assert!(!again.files[0].rewritten);
    assert_eq!(BagInfo::read(&dir).unwrap(), info);
}

#[test]
fn metadata_with_null_custom_data_is_read() {
    // Python `rosbags` writes `custom_data: null` when there is none.
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let info = write(&dir, WriterOptions::default(), 10).finish().unwrap();
    let path = dir.join("metadata.yaml");
    let text = std::fs::read_to_string(&path).unwrap();
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("custom_data:"))
        .unwrap()
        .to_string();
    let nulled = text.replace(&line, "  custom_data: null");
    assert_ne!(nulled, text);
    std::fs::write(&path, nulled).unwrap();
    let back = BagInfo::read(&dir).unwrap();
    assert!(back.custom_data.is_empty());
    assert_eq!(back.message_count, info.message_count);
}

#[test]
fn fastwrite_writes_no_chunks_and_its_messages_in_log_time_order() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("fast");
    let opts = rosbag::StoragePreset::Fastwrite.apply(WriterOptions::default());
    let mut w = BagWriter::create(&dir, opts).unwrap();
    let a = w.add_topic(spec("/a"));
    let b = w.add_topic(spec("/b"));
    // Two topics taken in turn: /a's 10 samples of a round, then /b's of the same 10 ms.
    for round in 0..50u64 {
        for (topic, offset) in [(a, 0), (b, 500_000)] {
            for k in 0..10u64 {
                let t = 1_000_000_000 + round * 10_000_000 + k * 1_000_000 + offset;
                w.write(topic, t, t, &message(k)).unwrap();
            }
        }
    }
    assert_eq!(w.total(), 1000, "held ones count as accepted");
    // And one 300 ms late: written out of order, counted.
    w.write(a, 1_100_000_001, 0, &message(0)).unwrap();
    w.write(a, 2_000_000_000, 0, &message(0)).unwrap();
    assert_eq!(w.out_of_order(), 1);
    w.finish().unwrap();
    let msgs = read_all(&dir);
    assert_eq!(msgs.len(), 1002);
    let late = msgs.iter().position(|m| m.1 == 1_100_000_001).unwrap();
    let mut in_order = msgs.clone();
    in_order.remove(late);
    assert!(
        in_order.windows(2).all(|w| w[0].1 <= w[1].1),
        "not in log-time order"
    );
    let bytes = std::fs::read(dir.join("fast_0.mcap")).unwrap();
    let chunks = mcap::read::LinearReader::new(&bytes)
        .unwrap()
        .filter(|r| matches!(r, Ok(mcap::records::Record::Chunk { .. })))
        .count();
    assert_eq!(chunks, 0, "fastwrite writes no chunks");
}

#[test]
fn the_writer_thread_writes_everything_sent_and_reports_its_failure() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("threaded");
    let w = BagWriter::create(&dir, WriterOptions::default()).unwrap();
    let mut t = rosbag::WriterThread::spawn(w).unwrap();
    let a = t.add_topic(spec("/a")).unwrap();
    for i in 0..1000u64 {
        t.write(a, 1_000_000_000 + i, 0, message(i)).unwrap();
    }
    t.flush().unwrap();
    let done = t.finish().unwrap();
    assert_eq!(done.counts, [1000]);
    assert_eq!(done.info.message_count, 1000);
    assert_eq!(read_all(&dir).len(), 1000);

    // A topic this bag never added (an id from another bag with more topics): the
    // thread stops, and the next call says why.
    let mut other = BagWriter::create(&tmp.path().join("other"), WriterOptions::default()).unwrap();
    let mut foreign = other.add_topic(spec("/x"));
    for _ in 0..3 {
        foreign = other.add_topic(spec("/y"));
    }
    let dir = tmp.path().join("failing");
    let mut t =
        rosbag::WriterThread::spawn(BagWriter::create(&dir, WriterOptions::default()).unwrap())
            .unwrap();
    t.add_topic(spec("/a")).unwrap();
    let mut first_err = None;
    for i in 0..1000 {
        if let Err(e) = t.write(foreign, i, 0, message(i)) {
            first_err = Some(e);
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    let e = first_err.expect("the failure was never reported");
    assert!(matches!(e, rosbag::BagError::UnknownTopic(3)), "{e}");
}
