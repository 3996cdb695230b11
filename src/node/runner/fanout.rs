//! The node's sink: a session's samples become, as `topics::Streams` decides, the batches, the
//! recording's batches and the states at `publish_rate`, here with the pacing and statistics,
//! handed to the publisher and the recorder.

use super::*;

/// The node's sink: what one step of the session becomes (batches, the recording's batches,
/// the published states with pacing and stats), handed to the publisher and the recording.
pub(super) struct Fanout<Y: Streamed> {
    pub(super) h: f64,
    pub(super) node: NodeParams,
    /// What each sample becomes, for the publisher and the recording.
    pub(super) streams: Streams<Y::Sample>,
    /// The recording in progress.
    pub(super) recording: Option<RecordSink>,
    pub(super) pacing: Pacing,
    /// Wait for the wall clock at publication instants (not while stepping on request).
    pub(super) paced: bool,
    pub(super) dropped: u64,
    /// Transitions the session reported since the last start or reset.
    pub(super) transitions: u64,
    pub(super) start: Instant,
    pub(super) last_stats: (Instant, f64, u64, u64),
    pub(super) out: Sender<Output>,
    /// Outputs the publisher could not deliver ([`CommandSender::count_undelivered`]).
    pub(super) undelivered: Arc<AtomicU64>,
}

/// The publisher has gone: the thread ends.
pub(super) const PUBLISHER_GONE: &str = "the publisher has ended";

impl<Y: Streamed> Fanout<Y> {
    pub(super) fn new(
        p: &Configuration,
        sim: &Y,
        out: Sender<Output>,
        queue: &CommandQueue,
    ) -> Self {
        Self {
            h: p.physics.integration.step,
            node: p.settings.node.clone(),
            streams: Streams::new(p, p.settings.batch.enabled, sim),
            recording: None,
            pacing: Pacing::new(p.settings.node.real_time_factor, 0.0),
            paced: true,
            dropped: 0,
            transitions: 0,
            start: Instant::now(),
            last_stats: (Instant::now(), 0.0, 0, 0),
            out,
            undelivered: Arc::clone(&queue.undelivered),
        }
    }

    /// Back to t = 0 (a reset, `sim` being the new simulation): new batches, the publication
    /// grid from 0, the pacing anchored at 0.
    pub(super) fn reset(&mut self, batch_enabled: bool, sim: &Y) {
        self.streams.reset(batch_enabled, sim);
        self.transitions = 0;
        self.re_anchor(0.0);
    }

    /// The pacing starts again from simulated time `t` (its overruns kept).
    pub(super) fn re_anchor(&mut self, t: f64) {
        self.pacing = Pacing {
            overruns: self.pacing.overruns,
            ..Pacing::new(self.node.real_time_factor, t)
        };
    }

    /// New live parameters (those of the node and `publish_rate`) after `steps` steps.
    pub(super) fn set_parameters(&mut self, p: &Configuration, steps: u64, t: f64) {
        let rtf_changed = p.settings.node.real_time_factor != self.node.real_time_factor;
        self.node = p.settings.node.clone();
        if rtf_changed {
            self.re_anchor(t);
        }
        self.streams
            .set_publish_every(StreamRates::of(p).publish_every, steps);
    }

    /// Hands `o` to the publisher (and the recording); `Err` once the publisher is gone.
    pub(super) fn send(&mut self, o: Output) -> Result<(), Ended> {
        if let Some(sink) = &self.recording {
            let to_record = match &o {
                Output::Batch(_) | Output::DiscBatch(_) => self.streams.recording_takes_published(),
                Output::Log(..) => false,
                _ => true,
            };
            if to_record && sink.send(o.clone()).is_err() {
                // The recorder ended (it reports why itself); the simulation goes on.
                self.end_recording();
            }
        }
        match self.out.try_send(o) {
            Ok(()) => Ok(()),
            // As fast as possible: wait for the publisher (the slow path, taken only when full).
            Err(TrySendError::Full(o)) if self.node.real_time_factor <= 0.0 => {
                self.out.blocking_send(o).map_err(|_| Ended)
            }
            Err(TrySendError::Full(_)) => {
                self.dropped += 1;
                Ok(())
            }
            Err(TrySendError::Closed(_)) => Err(Ended),
        }
    }

    /// A recording starts into `sink` at `sim`'s current step (of every step when
    /// `every_step`); one in progress ends first.
    pub(super) fn start_recording(&mut self, sink: RecordSink, every_step: bool, sim: &Y) {
        self.stop_recording();
        self.streams.start_recording(every_step, sim);
        self.recording = Some(sink);
    }

    /// The partial batch so far, to the recording: its own, or a copy of the published one.
    pub(super) fn flush_recording_batch(&mut self) {
        if let Some(sink) = &self.recording
            && let Some(partial) = self.streams.recording_partial()
            && sink.send(Y::batch(partial)).is_err()
        {
            self.end_recording();
        }
    }

    /// The recording ends with its partial batch.
    pub(super) fn stop_recording(&mut self) {
        self.flush_recording_batch();
        self.end_recording();
    }

    /// The recording ends as it is (its recorder has gone, or its partial batch went out).
    fn end_recording(&mut self) {
        self.recording = None;
        self.streams.drop_recording();
    }

    /// A publication instant: waits for the wall clock when paced, then the state and, at
    /// `stats_rate` of wall time, the stats.
    #[inline(never)]
    pub(super) fn publish(&mut self, step: u64, s: Y::Sample) -> Result<(), Ended> {
        let factor = self.node.real_time_factor;
        let time = s.time();
        if self.paced {
            self.pacing.wait_for(
                time,
                Duration::from_secs_f64(
                    self.streams.rates().publish_every as f64 * self.h / factor.max(1e-9),
                ),
            );
        }
        self.send(Y::state(s, self.node.publish_clock))?;
        let since = self.last_stats.0.elapsed();
        if since.as_secs_f64() * self.node.stats_rate >= 1.0 {
            let (overruns, dropped) = (
                self.pacing.overruns,
                self.dropped + self.undelivered.load(Ordering::Relaxed),
            );
            let stats = SimulationStats {
                header: Header {
                    stamp: Time::from_seconds(time),
                    frame_id: "disc".into(),
                },
                simulated_time: time,
                wall_time: self.start.elapsed().as_secs_f64(),
                real_time_factor: (time - self.last_stats.1) / since.as_secs_f64(),
                target_real_time_factor: factor,
                steps: step,
                transitions: self.transitions,
                overruns,
                dropped_samples: dropped,
                keeping_up: overruns == self.last_stats.2 && dropped == self.last_stats.3,
            };
            if !stats.keeping_up && self.paced {
                let text = format!(
                    "not keeping up: {} late publication instants and {} dropped samples in the last {:.1} s (real_time_factor {factor})",
                    overruns - self.last_stats.2,
                    dropped - self.last_stats.3,
                    since.as_secs_f64()
                );
                self.send(Output::Log(Level::Warn, text))?;
            }
            self.last_stats = (Instant::now(), time, overruns, dropped);
            self.send(Output::Stats(stats))?;
        }
        Ok(())
    }
}

impl<Y: Streamed> Sink<Y> for Fanout<Y> {
    #[inline(always)]
    fn sample(&mut self, step: u64, s: &Y::Sample) -> Result<(), SinkError> {
        let gone = |_: Ended| SinkError::Refused(PUBLISHER_GONE.into());
        let made = self.streams.push(s);
        if let Some(b) = made.published {
            self.send(Y::batch(b)).map_err(gone)?;
        }
        if let Some(b) = made.recorded
            && let Some(sink) = &self.recording
            && sink.send(Y::batch(b)).is_err()
        {
            self.end_recording();
        }
        if made.state {
            self.publish(step, s.clone()).map_err(gone)?;
        }
        Ok(())
    }

    #[inline(always)]
    fn transition(&mut self, _event: &Y::Event) {
        self.transitions += 1;
    }
}
