//! The in-process recorder: a thread that takes every output of the simulation thread (in
//! order, none dropped) and writes the node's topics to a rosbag2 MCAP bag. It flushes a chunk
//! and `metadata.yaml` every [`FLUSH_PERIOD`] of wall time, so that a killed node leaves a bag
//! readable up to its last flush, and finishes the bag when the simulation thread lets go of
//! the sink (a stop, a reset of the recording, SIGINT or SIGTERM). A write error (a full disk)
//! ends the recording with a report; the simulation goes on. What it writes and with which
//! log times is [`OutputWriter`]'s (storage, which knows no transport).

use super::runner::RecordSink;
use crate::bag::{BagError, BagMetadata, BagWriter, OutputWriter, Topic};
use crate::topics::{Output, Published};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

/// Wall time between two flushes (a chunk and `metadata.yaml`).
pub const FLUSH_PERIOD: Duration = Duration::from_millis(500);

/// Outputs queued between the simulation thread and the recorder, at most; when full, the
/// simulation waits (a recording loses nothing). A disc's recorder queues fewer
/// (`topics::output_queue_depth`).
pub const QUEUE_DEPTH: usize = 4096;

/// How a recording ended.
#[derive(Debug)]
pub struct Finished {
    /// The bag.
    pub dir: PathBuf,
    /// Its metadata, or why it could not be finished.
    pub result: Result<BagMetadata, BagError>,
    /// Why it ended by itself although finished cleanly (its size limit), if it did.
    pub ended: Option<BagError>,
}

/// A recording thread.
pub struct BagRecorder {
    dir: PathBuf,
    thread: std::thread::JoinHandle<Finished>,
}

impl BagRecorder {
    /// Creates the bag (errors here mean nothing was started) and its thread; the sink goes to
    /// the simulation thread.
    /// `size_limit`: see [`BagWriter::with_size_limit`]; reaching it ends the recording
    /// cleanly, with a finished bag.
    pub fn start(
        dir: &Path,
        published: &'static [Published],
        topics: Vec<Topic>,
        size_limit: Option<crate::bag::ByteLimit>,
    ) -> Result<(Self, RecordSink), BagError> {
        Self::start_with_depth(dir, published, topics, size_limit, QUEUE_DEPTH)
    }

    /// [`start`](Self::start) with a queue of `depth` outputs (`topics::output_queue_depth`:
    /// fewer for a disc's large batches, so that a recorder behind a slow disk holds a bounded
    /// memory while the simulation waits for it).
    pub fn start_with_depth(
        dir: &Path,
        published: &'static [Published],
        topics: Vec<Topic>,
        size_limit: Option<crate::bag::ByteLimit>,
        depth: usize,
    ) -> Result<(Self, RecordSink), BagError> {
        let writer = BagWriter::create(dir, topics)?.with_size_limit(size_limit);
        let (tx, rx) = std::sync::mpsc::sync_channel(depth.max(1));
        let thread = std::thread::Builder::new()
            .name("blade_rec".into())
            .spawn(move || record(writer, published, rx))
            .map_err(|e| BagError::Io {
                path: dir.to_path_buf(),
                source: e,
            })?;
        Ok((
            Self {
                dir: dir.to_path_buf(),
                thread,
            },
            tx,
        ))
    }

    /// The bag directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Whether the thread has ended (its sink dropped, or a write error).
    pub fn is_finished(&self) -> bool {
        self.thread.is_finished()
    }

    /// Waits for the thread (once the sink is dropped) and says how it ended.
    pub fn join(self) -> Finished {
        let dir = self.dir.clone();
        self.thread.join().unwrap_or_else(|_| Finished {
            dir: dir.clone(),
            result: Err(BagError::Format {
                path: dir,
                message: "the recorder thread panicked".into(),
            }),
            ended: None,
        })
    }
}

fn record(writer: BagWriter, published: &'static [Published], rx: Receiver<Output>) -> Finished {
    let dir = writer.dir().to_path_buf();
    let mut sink = OutputWriter::new(writer, published);
    let mut last_flush = Instant::now();
    let mut result: Result<(), BagError> = Ok(());
    loop {
        match rx.recv_timeout(FLUSH_PERIOD) {
            Ok(o) => result = sink.write(&o),
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => break,
        }
        if result.is_ok() && last_flush.elapsed() >= FLUSH_PERIOD {
            result = sink.flush();
            last_flush = Instant::now();
        }
        if result.is_err() {
            break;
        }
    }
    // Dropping the receiver tells the simulation thread the recording has ended.
    drop(rx);
    let (result, ended) = match result {
        Ok(()) => (sink.finish(), None),
        // The size limit: the bag is whole up to the last message that fitted.
        Err(e @ BagError::SizeLimit { .. }) => (sink.finish(), Some(e)),
        // Keep what is on disk (the writer's drop); the error is the report.
        Err(e) => (Err(e), None),
    };
    Finished { dir, result, ended }
}
