//! Writing a run's outputs ([`Output`]) as the node's topics: [`OutputWriter`] (what the
//! node's recorder thread runs) and [`Recording`], the [`Sink`] that records a session as the
//! node would record it from t = 0 (`blade_sim run --bag`, teed beside the CSV and summary).
//!
//! Log times are the wall time at the start of the recording plus the simulated time recorded
//! since (monotonic across resets), so that `ros2 bag play` replays simulated time in real
//! time; the header stamps carry the simulated time itself.

use super::{BagError, BagMetadata, BagWriter, Topic, qos_profile};
use crate::integrator::Simulation;
use crate::msg::concatenated_definition;
use crate::session::{Event, EventKind, Sink, SinkError};
use crate::settings::Configuration;
use crate::topics::{self, LATCHED_DEPTH, Output, Published, Streamed, Streams, VOLATILE_DEPTH};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

/// The bag's topics: `published` (what the node publishes but `/rosout`, [`Published::of`]
/// its parameters, in that order) for a node whose names `resolve` makes absolute.
pub fn node_topics(published: &[Published], resolve: impl Fn(&str) -> String) -> Vec<Topic> {
    published
        .iter()
        .map(|p| p.spec())
        .map(|t| Topic {
            name: resolve(t.name),
            type_name: t.type_name.replacen('/', "/msg/", 1),
            definition: concatenated_definition(t.type_name)
                .unwrap_or_else(|| unreachable!("no definition of {}", t.type_name)),
            type_hash: crate::msg::type_hash(t.type_name)
                .unwrap_or_else(|| unreachable!("no type hash of {}", t.type_name))
                .to_string(),
            qos: qos_profile(
                if t.latched {
                    LATCHED_DEPTH
                } else {
                    VOLATILE_DEPTH
                },
                t.latched,
            ),
        })
        .collect()
}

/// The names of a node in the root namespace: `state` is `/state`.
pub fn root_namespace(name: &str) -> String {
    format!("/{}", name.trim_start_matches('/'))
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

/// A run's outputs into a bag: every message of [`topics::messages`] (with `/clock`), with log
/// times as the module docs say.
pub struct OutputWriter {
    writer: BagWriter,
    published: &'static [Published],
    clock: LogClock,
}

impl OutputWriter {
    /// Writes into `writer`, whose topics are [`node_topics`] of `published`.
    pub fn new(writer: BagWriter, published: &'static [Published]) -> Self {
        Self {
            writer,
            published,
            clock: LogClock::new(),
        }
    }

    /// The bag directory.
    pub fn dir(&self) -> &Path {
        self.writer.dir()
    }

    /// Writes the messages of one output.
    pub fn write(&mut self, o: &Output) -> Result<(), BagError> {
        let sample = !matches!(o, Output::Event(_));
        if let Output::Event(e) = o
            && e.kind == EventKind::Reset
        {
            self.clock.reset();
        }
        let mut result = Ok(());
        topics::messages(o, true, |m| {
            if result.is_ok() {
                let t = self.clock.log_time(m.time(), sample);
                result = match self.published.iter().position(|p| *p == m.topic()) {
                    Some(i) => self.writer.write(i, t, &m.to_cdr()),
                    None => Err(BagError::Format {
                        path: self.writer.dir().to_path_buf(),
                        message: format!(
                            "a message of topic {} that this bag does not hold",
                            m.topic().spec().name
                        ),
                    }),
                };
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

/// A finished [`Recording`].
#[derive(Debug)]
pub struct Recorded {
    /// The bag's metadata.
    pub metadata: BagMetadata,
    /// Why it stopped recording before the run ended (its size limit, `record.max_size`), if
    /// it did; the bag is whole up to there.
    pub ended: Option<BagError>,
}

/// A session recorded as the node records a run from t = 0, with the node's streams
/// ([`Streams`], publishing nothing): the START event with the parameters, the initial state,
/// then every state at `publish_rate` (with `/clock`) and the batches at `batch.sample_rate`
/// (every step with `record.every_step`). There are no `stats`: pacing against a wall clock is the node's.
/// A [`Sink`]: the first sample it takes is the run's first.
pub struct Recording<Y: Streamed = Simulation> {
    /// `None` once finished or abandoned.
    out: Option<OutputWriter>,
    /// Publishing nothing, recording from the start.
    streams: Streams<Y::Sample>,
    /// The START event, written with the first sample.
    start: Option<Box<Event<Configuration>>>,
    ended: Option<BagError>,
    recorded: Option<Recorded>,
    dir: PathBuf,
}

impl<Y: Streamed> Recording<Y> {
    /// Creates bag `dir` (which must not exist) for a run of `c` starting at `sim`'s state,
    /// with the topics and names of a node of `Y` in the root namespace; `record.max_size`
    /// bounds it.
    pub fn create(dir: &Path, c: &Configuration, sim: &Y) -> Result<Self, BagError> {
        let record = &c.settings.record;
        let limit = super::ByteLimit::max_size(record.max_size);
        let writer =
            BagWriter::create(dir, node_topics(Y::TOPICS, root_namespace))?.with_size_limit(limit);
        // Nothing is published offline: the recording's batches are its own.
        let mut streams = Streams::new(c, false, sim);
        streams.start_recording(record.every_step, sim);
        Ok(Self {
            out: Some(OutputWriter::new(writer, Y::TOPICS)),
            streams,
            start: Some(Box::new(Event {
                sequence: 0,
                kind: EventKind::Start,
                step: sim.steps(),
                time: sim.time(),
                parameters: Some(Box::new(c.clone())),
                disc_speed: None,
            })),
            ended: None,
            recorded: None,
            dir: dir.to_path_buf(),
        })
    }

    fn write(&mut self, s: &Y::Sample) -> Result<(), BagError> {
        let Some(out) = self.out.as_mut() else {
            return Ok(());
        };
        if let Some(e) = self.start.take() {
            // The batcher holds the first sample already.
            out.write(&Output::Event(e))?;
            return out.write(&Y::state(s.clone(), true));
        }
        let made = self.streams.push(s);
        if let Some(b) = made.recorded {
            out.write(&Y::batch(b))?;
        }
        if made.state {
            out.write(&Y::state(s.clone(), true))?;
        }
        Ok(())
    }

    /// The partial batch, the summary and `metadata.yaml` (what [`Sink::finish`] does).
    fn commit(&mut self) -> Result<(), BagError> {
        let Some(mut out) = self.out.take() else {
            return Ok(());
        };
        let partial = self.streams.stop_recording();
        if let Some(partial) = partial.filter(|_| self.ended.is_none()) {
            match out.write(&Y::batch(partial)) {
                Ok(()) => {}
                Err(e @ BagError::SizeLimit { .. }) => self.ended = Some(e),
                Err(e) => {
                    drop(out);
                    self.remove();
                    return Err(e);
                }
            }
        }
        match out.finish() {
            Ok(metadata) => {
                self.recorded = Some(Recorded {
                    metadata,
                    ended: self.ended.take(),
                });
                Ok(())
            }
            Err(e) => {
                self.remove();
                Err(e)
            }
        }
    }

    /// The finished bag: its metadata and why it stopped early, if it did; `None` before
    /// [`Sink::finish`] succeeded.
    pub fn recorded(&self) -> Option<&Recorded> {
        self.recorded.as_ref()
    }

    /// The bag's directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Removes the bag, finished or not (the directory is this recording's: it did not exist).
    fn remove(&mut self) {
        drop(self.out.take());
        self.recorded = None;
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// Unfinished: the bag is removed (a finished one stays).
impl<Y: Streamed> Drop for Recording<Y> {
    fn drop(&mut self) {
        if self.out.is_some() {
            self.remove();
        }
    }
}

impl<Y: Streamed> Sink<Y> for Recording<Y> {
    fn sample(&mut self, _step: u64, sample: &Y::Sample) -> Result<(), SinkError> {
        if self.ended.is_some() {
            return Ok(());
        }
        match self.write(sample) {
            Ok(()) => Ok(()),
            // The bag is whole up to the last message that fitted; the run goes on.
            Err(e @ BagError::SizeLimit { .. }) => {
                self.ended = Some(e);
                Ok(())
            }
            Err(e) => Err(e.into()),
        }
    }

    fn finish(&mut self) -> Result<(), SinkError> {
        self.commit().map_err(SinkError::from)
    }

    fn abandon(&mut self) {
        self.remove()
    }
}
