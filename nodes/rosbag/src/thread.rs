//! A [`BagWriter`] on a thread of its own, so that whoever takes the samples (the
//! recorder's loop) never waits for the disk or the compressor. Before it, a recorder
//! writing `zstd_small` chunks (4 MiB at zstd's slowest level) stopped taking samples for
//! the time a chunk took to compress; the simulator's reliable writers, which keep the
//! last 1 000 samples for repair, had moved on by more than that in a lockstep run, and
//! 117 of 1 001 steps of its topics were lost.
//!
//! File writes and compression are blocking work; a plain thread and a bounded channel
//! do it (an async runtime would hand them to a blocking thread all the same).

use crate::qos::OfferedQos;
use crate::{BagError, BagInfo, BagWriter, TopicId, TopicSpec};
use std::sync::mpsc;
use std::thread::JoinHandle;

/// How many messages may wait for the writer thread before `write` waits for it: a
/// second of the suite's loop topics many times over (at ~10 000 messages a second).
const QUEUE: usize = 200_000;

enum Op {
    Topic(TopicSpec),
    Qos(TopicId, Vec<OfferedQos>),
    Write {
        topic: TopicId,
        log_time: u64,
        publish_time: u64,
        data: Vec<u8>,
    },
    Flush,
}

/// What the writer thread did, when it is finished.
#[derive(Debug)]
pub struct Finished {
    pub info: BagInfo,
    /// Messages written per topic, in the order the topics were added.
    pub counts: Vec<u64>,
    /// Messages written out of log-time order (with `reorder_ns`).
    pub out_of_order: u64,
}

/// The sending side of a writer thread.
pub struct WriterThread {
    tx: Option<mpsc::SyncSender<Op>>,
    handle: Option<JoinHandle<Result<Finished, BagError>>>,
    topics: usize,
    dir: std::path::PathBuf,
}

impl WriterThread {
    /// Moves `writer` onto a thread of its own.
    pub fn spawn(writer: BagWriter) -> Result<Self, BagError> {
        let dir = writer.dir().to_path_buf();
        let (tx, rx) = mpsc::sync_channel::<Op>(QUEUE);
        let handle = std::thread::Builder::new()
            .name("bag-writer".into())
            .spawn(move || run(writer, rx))
            .map_err(|e| BagError::io(&dir, e))?;
        Ok(Self {
            tx: Some(tx),
            handle: Some(handle),
            topics: 0,
            dir,
        })
    }

    /// The bag directory.
    pub fn dir(&self) -> &std::path::Path {
        &self.dir
    }

    fn send(&mut self, op: Op) -> Result<(), BagError> {
        let sent = self.tx.as_ref().is_some_and(|tx| tx.send(op).is_ok());
        if sent {
            return Ok(());
        }
        // The thread stopped on an error: it is the one to report.
        self.tx = None;
        match self.handle.take().map(JoinHandle::join) {
            Some(Ok(Err(e))) => Err(e),
            _ => Err(BagError::Finished),
        }
    }

    /// [`BagWriter::add_topic`].
    pub fn add_topic(&mut self, spec: TopicSpec) -> Result<TopicId, BagError> {
        self.send(Op::Topic(spec))?;
        self.topics += 1;
        Ok(TopicId(self.topics - 1))
    }

    /// [`BagWriter::set_offered_qos`].
    pub fn set_offered_qos(
        &mut self,
        topic: TopicId,
        offered: Vec<OfferedQos>,
    ) -> Result<(), BagError> {
        self.send(Op::Qos(topic, offered))
    }

    /// [`BagWriter::write`], the bytes moved to the thread.
    pub fn write(
        &mut self,
        topic: TopicId,
        log_time: u64,
        publish_time: u64,
        data: Vec<u8>,
    ) -> Result<(), BagError> {
        self.send(Op::Write {
            topic,
            log_time,
            publish_time,
            data,
        })
    }

    /// [`BagWriter::flush`], once what was sent before it is written.
    pub fn flush(&mut self) -> Result<(), BagError> {
        self.send(Op::Flush)
    }

    /// Writes what is queued, finishes the bag and ends the thread.
    pub fn finish(mut self) -> Result<Finished, BagError> {
        self.tx = None;
        match self.handle.take().map(JoinHandle::join) {
            Some(Ok(r)) => r,
            _ => Err(BagError::Finished),
        }
    }
}

fn run(mut w: BagWriter, rx: mpsc::Receiver<Op>) -> Result<Finished, BagError> {
    // Ends when the sender is dropped (finish), after everything sent before.
    for op in rx {
        match op {
            Op::Topic(spec) => {
                w.add_topic(spec);
            }
            Op::Qos(t, q) => w.set_offered_qos(t, q),
            Op::Write {
                topic,
                log_time,
                publish_time,
                data,
            } => w.write(topic, log_time, publish_time, &data)?,
            Op::Flush => w.flush()?,
        }
    }
    let counts = (0..w.topic_count()).map(|i| w.count(TopicId(i))).collect();
    let out_of_order = w.out_of_order();
    let info = w.finish()?;
    Ok(Finished {
        info,
        counts,
        out_of_order,
    })
}
