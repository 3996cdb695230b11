//! The in-process recorder: a thread that takes every output of the simulation thread (in
//! order, none dropped) and writes the node's topics to a rosbag2 MCAP bag. It flushes a chunk
//! and `metadata.yaml` every [`FLUSH_PERIOD`] of wall time, so that a killed node leaves a bag
//! readable up to its last flush, and finishes the bag when the simulation thread lets go of
//! the sink (a stop, a reset of the recording, SIGINT or SIGTERM). A write error (a full disk)
//! ends the recording with a report; the simulation goes on.
//!
//! Log times are the wall time at the start of the recording plus the simulated time recorded
//! since (monotonic across resets), so that `ros2 bag play` replays simulated time in real
//! time; the header stamps carry the simulated time itself.

use super::msg::concatenated_definition;
use super::runner::{Output, RecordSink};
use super::topics::{self, PUBLISHED};
use crate::bag::{BagError, BagMetadata, BagWriter, Topic, qos_profile};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// Wall time between two flushes (a chunk and `metadata.yaml`).
pub const FLUSH_PERIOD: Duration = Duration::from_millis(500);

/// Outputs queued between the simulation thread and the recorder; when full, the simulation
/// waits (a recording loses nothing).
pub const QUEUE_DEPTH: usize = 4096;

/// The bag's topics for a node whose names `resolve` makes absolute.
pub fn bag_topics(resolve: impl Fn(&str) -> String) -> Vec<Topic> {
    PUBLISHED
        .iter()
        .map(|t| Topic {
            name: resolve(t.name),
            type_name: t.type_name.replacen('/', "/msg/", 1),
            definition: concatenated_definition(t.type_name)
                .unwrap_or_else(|| unreachable!("no definition of {}", t.type_name)),
            qos: qos_profile(if t.latched { super::LATCHED_DEPTH } else { 10 }, t.latched),
        })
        .collect()
}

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
pub struct Recorder {
    dir: PathBuf,
    thread: std::thread::JoinHandle<Finished>,
}

impl Recorder {
    /// Creates the bag (errors here mean nothing was started) and its thread; the sink goes to
    /// the simulation thread.
    /// `size_limit`: see [`BagWriter::with_size_limit`]; reaching it ends the recording
    /// cleanly, with a finished bag.
    pub fn start(
        dir: &Path,
        topics: Vec<Topic>,
        size_limit: Option<u64>,
    ) -> Result<(Self, RecordSink), BagError> {
        let writer = BagWriter::create(dir, topics)?.with_size_limit(size_limit);
        let (tx, rx) = std::sync::mpsc::sync_channel(QUEUE_DEPTH);
        let thread = std::thread::Builder::new()
            .name("blade_rec".into())
            .spawn(move || record(writer, rx))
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

/// Maps simulated time to log time: the wall time at the start of the recording plus the
/// simulated time recorded since, never decreasing. A batch is stamped with its first sample
/// and goes out after later states, so it takes the latest log time so far; a reset adds the
/// time reached before it; events of the history (before the first sample) take the start.
struct LogClock {
    anchor_ns: u64,
    /// Simulated time of the first sample of the recording.
    first: Option<f64>,
    /// Simulated time recorded before the last reset.
    offset: f64,
    /// Latest simulated time since the last reset.
    reached: f64,
    last_ns: u64,
}

impl LogClock {
    fn new() -> Self {
        let now = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map(|d| d.as_nanos() as u64)
            .unwrap_or(0);
        Self {
            anchor_ns: now,
            first: None,
            offset: 0.0,
            reached: 0.0,
            last_ns: now,
        }
    }

    /// A reset: simulated time starts again at 0, log time goes on.
    fn reset(&mut self) {
        if let Some(first) = self.first {
            self.offset += self.reached - first;
            self.first = Some(0.0);
            self.reached = 0.0;
        }
    }

    /// Log time of a message at simulated time `t`; `sample` for the samples (not events).
    fn log_time(&mut self, t: f64, sample: bool) -> u64 {
        if self.first.is_none() {
            if !sample {
                return self.last_ns;
            }
            self.first = Some(t);
            self.reached = t;
        }
        let first = self.first.unwrap_or(t);
        self.reached = self.reached.max(t);
        let since = (t - first + self.offset).max(0.0);
        let ns = self.anchor_ns + (since * 1e9).round() as u64;
        self.last_ns = self.last_ns.max(ns);
        self.last_ns
    }
}

/// The node's outputs into a bag: every message of [`topics::messages`] (with `/clock`), with
/// log times as the module docs say. What the recorder thread runs; public for the benchmark.
pub struct BagSink {
    writer: BagWriter,
    clock: LogClock,
}

impl BagSink {
    /// Writes into `writer`.
    pub fn new(writer: BagWriter) -> Self {
        Self {
            writer,
            clock: LogClock::new(),
        }
    }

    /// Writes the messages of one output.
    pub fn write(&mut self, o: &Output) -> Result<(), BagError> {
        let sample = !matches!(o, Output::Event(_));
        if let Output::Event(e) = o
            && e.kind == crate::session::EventKind::Reset
        {
            self.clock.reset();
        }
        let mut result = Ok(());
        topics::messages(o, true, |m| {
            if result.is_ok() {
                let t = self.clock.log_time(m.time(), sample);
                result = self.writer.write(m.topic(), t, &m.to_cdr());
            }
        });
        result
    }

    /// See [`BagWriter::flush`].
    pub fn flush(&mut self) -> Result<(), BagError> {
        self.writer.flush()
    }

    /// See [`BagWriter::finish`].
    pub fn finish(self) -> Result<BagMetadata, BagError> {
        self.writer.finish()
    }
}

fn record(writer: BagWriter, rx: Receiver<Output>) -> Finished {
    let dir = writer.dir().to_path_buf();
    let mut sink = BagSink::new(writer);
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

/// Runs the node's simulation thread offline, as fast as possible, for `params`'
/// `simulation.duration`, recording what the node would publish to bag `dir` (the root
/// namespace's topic names). The same bag as `blade_node --record` gives, without DDS.
pub fn record_offline(
    params: &crate::config::Parameters,
    dir: &Path,
) -> Result<BagMetadata, BagError> {
    let mut p = params.clone();
    p.node.real_time_factor = 0.0;
    let steps = p.steps();
    let topics = bag_topics(|n| {
        if n.starts_with('/') {
            n.to_string()
        } else {
            format!("/{n}")
        }
    });
    let limit = u64::try_from(p.record.max_size).ok().filter(|n| *n > 0);
    let (recorder, sink) = Recorder::start(dir, topics, limit)?;
    let (cmd_tx, cmd_rx) = super::runner::command_queue();
    let (reply, _answer) = tokio::sync::oneshot::channel();
    cmd_tx.send_waiting(super::runner::Command::StartRecording {
        sink,
        every_step: p.record.every_step,
        reply,
    });
    let (out_tx, mut out_rx) = tokio::sync::mpsc::channel(1024);
    let drain = std::thread::spawn(move || while out_rx.blocking_recv().is_some() {});
    super::runner::run_until(p, cmd_rx, out_tx, Some(steps));
    let _ = drain.join();
    drop(cmd_tx);
    recorder.join().result
}
