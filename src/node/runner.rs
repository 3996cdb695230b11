//! The simulation thread of the node: steps the session into the node's sink (the
//! `Fanout`), applies commands at the next step, picks the samples to publish (the
//! [`StreamRates`], in simulated time, so the stream is the same sample for sample at any
//! pacing), paces against the wall clock, and hands outputs to the publisher through a bounded
//! queue. It never waits on the network: when paced and the queue is full, a
//! sample is dropped and counted; only as fast as possible (real_time_factor 0) does it wait
//! for the publisher, which is then the pace.

use super::msg::{Header, SimulationStats, Time};
use crate::config::{NodeParams, Parameters};
use crate::integrator::{Divergence, Sample, Simulation, TransitionEvent};
use crate::model::Excitation;
pub use crate::session::{Batch, Event, EventKind, apply_physics};
use crate::session::{Batcher, History, MAX_HISTORY, Session, SessionError, Sink, SinkError};
pub use crate::topics::Output;
use crate::topics::{Level, StreamRates};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TryRecvError, TrySendError as StdTrySendError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use thiserror::Error;
use tokio::sync::mpsc::Sender;
use tokio::sync::mpsc::error::TrySendError;

/// Where a service's answer goes: `Ok(message)` or `Err(reason)`.
pub type Reply = tokio::sync::oneshot::Sender<Result<String, String>>;

/// The sending end of a recording: every output in order, never dropped (a full queue makes
/// the simulation wait: a recording loses nothing).
pub type RecordSink = std::sync::mpsc::SyncSender<Output>;

/// A change for the simulation thread, applied at the next step.
#[derive(Debug)]
pub enum Command {
    /// Ramp the disc to `target` (rad/s) over `ramp_time` (s).
    DiscSpeed {
        /// Target speed (rad/s).
        target: f64,
        /// Ramp time (s).
        ramp_time: f64,
    },
    /// Replace the excitation.
    Excitation(Excitation),
    /// A new, validated parameter set (the live parameters take effect).
    Parameters(Box<Parameters>),
    /// Stop stepping (publication of already computed samples goes on).
    Pause(Reply),
    /// Go on stepping, paced as before.
    Resume(Reply),
    /// While paused: advance `count` integration steps as fast as possible, then stay paused.
    Step {
        /// Number of integration steps, 1 to [`MAX_STEPS_PER_REQUEST`].
        count: u64,
        /// Answered when the steps are done.
        reply: Reply,
    },
    /// Back to t = 0 with the current parameters (paused or playing as before).
    Reset(Reply),
    /// Start handing every output to a recording.
    StartRecording {
        /// Where outputs go.
        sink: RecordSink,
        /// Record every integration step on `state_batch` (else every `batch.sample_rate` sample).
        every_step: bool,
        /// Answered once the recording has its history.
        reply: Reply,
    },
    /// Stop recording: the partial batch is handed over and the sink dropped.
    StopRecording(Reply),
    /// Stop the thread.
    Stop,
}

/// Most integration steps one step request may ask for (200 s of simulated time at the
/// default step; about a second of wall time).
pub const MAX_STEPS_PER_REQUEST: u64 = 10_000_000;

/// Steps a step request advances between two looks at the command queue (a millisecond or
/// two of wall time), so that a pause or reset interrupts it and parameter sets go on being
/// taken.
pub const STEPS_PER_CHUNK: u64 = 10_000;

/// A step request in progress: one at a time.
struct PendingStep {
    /// Steps asked for.
    count: u64,
    /// Steps still to take.
    remaining: u64,
    reply: Reply,
}

/// Commands queued for the simulation thread; more are refused ([`QueueError::Full`]) until
/// it has taken some (it takes every queued command at each step).
pub const COMMAND_QUEUE_DEPTH: usize = 1024;

/// Why a command was not queued.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
pub enum QueueError {
    /// [`COMMAND_QUEUE_DEPTH`] commands are waiting already.
    #[error(
        "the simulation's command queue is full ({COMMAND_QUEUE_DEPTH} commands waiting): try again"
    )]
    Full,
    /// The simulation thread has ended.
    #[error("the simulation thread has ended")]
    Ended,
}

/// The sending end of the command queue (cheap to clone, usable from any thread).
#[derive(Debug, Clone)]
pub struct CommandSender {
    tx: SyncSender<Command>,
    pending: Arc<AtomicBool>,
    paused: Arc<AtomicBool>,
    undelivered: Arc<AtomicU64>,
    diverged: Arc<Mutex<Option<Divergence>>>,
}

impl CommandSender {
    /// Queues `c` for the next step, unless the queue is full or the thread has ended.
    pub fn send(&self, c: Command) -> Result<(), QueueError> {
        let r = self.tx.try_send(c).map_err(|e| match e {
            StdTrySendError::Full(_) => QueueError::Full,
            StdTrySendError::Disconnected(_) => QueueError::Ended,
        });
        self.pending.store(true, Ordering::Release);
        r
    }

    /// Queues `c`, waiting while the queue is full (for what must not be refused: the stop
    /// at shutdown, an offline recording); false if the thread has ended.
    pub fn send_waiting(&self, c: Command) -> bool {
        // Flagged first, so that a full queue is drained while this waits.
        self.pending.store(true, Ordering::Release);
        let ok = self.tx.send(c).is_ok();
        self.pending.store(true, Ordering::Release);
        ok
    }

    /// Whether the simulation is paused (as of its last command).
    pub fn paused(&self) -> bool {
        self.paused.load(Ordering::Acquire)
    }

    /// Why the simulation paused by itself, if it did: its state became non-finite (until a
    /// reset).
    pub fn diverged(&self) -> Option<Divergence> {
        *self.diverged.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The publisher could not deliver `n` more outputs (samples, batches): they count in
    /// `stats.dropped_samples` as the ones the thread dropped itself.
    pub fn count_undelivered(&self, n: u64) {
        self.undelivered.fetch_add(n, Ordering::Relaxed);
    }
}

/// The receiving end, read by the simulation thread. A flag says whether anything is queued,
/// so that a step costs one relaxed load rather than a channel poll.
#[derive(Debug)]
pub struct CommandQueue {
    rx: Receiver<Command>,
    pending: Arc<AtomicBool>,
    paused: Arc<AtomicBool>,
    undelivered: Arc<AtomicU64>,
    diverged: Arc<Mutex<Option<Divergence>>>,
}

/// A command queue.
pub fn command_queue() -> (CommandSender, CommandQueue) {
    let (tx, rx) = std::sync::mpsc::sync_channel(COMMAND_QUEUE_DEPTH);
    let pending = Arc::new(AtomicBool::new(false));
    let paused = Arc::new(AtomicBool::new(false));
    let undelivered = Arc::new(AtomicU64::new(0));
    let diverged = Arc::new(Mutex::new(None));
    (
        CommandSender {
            tx,
            pending: Arc::clone(&pending),
            paused: Arc::clone(&paused),
            undelivered: Arc::clone(&undelivered),
            diverged: Arc::clone(&diverged),
        },
        CommandQueue {
            rx,
            pending,
            paused,
            undelivered,
            diverged,
        },
    )
}

/// The most publication instants the node sends back to back when it is late: half the
/// default subscription depth of 10 (rclpy, rclcpp), so that a subscriber that takes one
/// message per period loses nothing to a catch-up.
pub const MAX_CATCH_UP: u32 = 5;

struct Pacing {
    factor: f64,
    wall_ref: Instant,
    sim_ref: f64,
    overruns: u64,
}

impl Pacing {
    fn new(factor: f64, sim_now: f64) -> Self {
        Self {
            factor,
            wall_ref: Instant::now(),
            sim_ref: sim_now,
            overruns: 0,
        }
    }

    /// Waits until simulated time `t` is due (`period` is the wall time between two
    /// publications); counts a late instant (by more than a period) as an overrun. Late
    /// instants are caught up back to back, but never more than [`MAX_CATCH_UP`] of them: a
    /// longer delay re-anchors the clock (simulated time then trails wall time by it), so that
    /// a stall is not followed by a burst larger than a subscriber's queue.
    fn wait_for(&mut self, t: f64, period: Duration) {
        let slack = period;
        if self.factor <= 0.0 {
            return;
        }
        let due =
            self.wall_ref + Duration::from_secs_f64(((t - self.sim_ref) / self.factor).max(0.0));
        let now = Instant::now();
        if now > due {
            let late = now - due;
            if late > slack {
                self.overruns += 1;
            }
            if late > period * MAX_CATCH_UP {
                *self = Self {
                    overruns: self.overruns,
                    ..Self::new(self.factor, t)
                };
            }
            return;
        }
        // Sleep most of the way, then spin the last stretch for a precise instant. A sleep
        // shorter than about 100 µs overshoots by its timer slack, so below a 1 ms publication
        // period the thread spins all the way (a core's worth of CPU, for p99 jitter in µs).
        let spin = if slack < Duration::from_millis(1) {
            Duration::from_millis(1)
        } else {
            Duration::from_micros(150)
        };
        if due - now > spin {
            std::thread::sleep(due - now - spin);
        }
        while Instant::now() < due {
            std::hint::spin_loop();
        }
    }
}

/// A recording in progress.
struct Recording {
    sink: RecordSink,
    /// Recording every step.
    every_step: bool,
    /// Its own batches when it records every step (or nothing is published); else it takes
    /// the published ones.
    batcher: Option<Batcher>,
}

/// The node's sink: what one step of the session becomes (batches, the recording's batches,
/// the published states with pacing and stats), handed to the publisher and the recording.
struct Fanout {
    h: f64,
    node: NodeParams,
    rates: StreamRates,
    to_publish: u64,
    batcher: Option<Batcher>,
    recording: Option<Recording>,
    pacing: Pacing,
    /// Wait for the wall clock at publication instants (not while stepping on request).
    paced: bool,
    dropped: u64,
    /// Transitions the session reported since the last start or reset.
    transitions: u64,
    start: Instant,
    last_stats: (Instant, f64, u64, u64),
    out: Sender<Output>,
    /// Outputs the publisher could not deliver ([`CommandSender::count_undelivered`]).
    undelivered: Arc<AtomicU64>,
}

/// The publisher has gone: the thread ends.
const PUBLISHER_GONE: &str = "the publisher has ended";

impl Fanout {
    fn new(p: &Parameters, sim: &Simulation, out: Sender<Output>, queue: &CommandQueue) -> Self {
        let rates = StreamRates::of(p);
        let h = p.integration.step;
        Self {
            h,
            node: p.node.clone(),
            rates,
            to_publish: rates.publish_every,
            batcher: p.batch.enabled.then(|| rates.batcher(h, sim)),
            recording: None,
            pacing: Pacing::new(p.node.real_time_factor, 0.0),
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
    fn reset(&mut self, batch_enabled: bool, sim: &Simulation) {
        self.batcher = batch_enabled.then(|| self.rates.batcher(self.h, sim));
        if let Some(every_step) = self.recording.as_ref().map(|r| r.every_step) {
            let batcher = self.recording_batcher(every_step, sim);
            if let Some(r) = self.recording.as_mut() {
                r.batcher = batcher;
            }
        }
        self.to_publish = self.rates.publish_every;
        self.transitions = 0;
        self.re_anchor(0.0);
    }

    /// The pacing starts again from simulated time `t` (its overruns kept).
    fn re_anchor(&mut self, t: f64) {
        self.pacing = Pacing {
            overruns: self.pacing.overruns,
            ..Pacing::new(self.node.real_time_factor, t)
        };
    }

    /// New live parameters (those of the node and `publish_rate`) after `steps` steps.
    fn set_parameters(&mut self, p: &Parameters, steps: u64, t: f64) {
        let rtf_changed = p.node.real_time_factor != self.node.real_time_factor;
        self.node = p.node.clone();
        if rtf_changed {
            self.re_anchor(t);
        }
        let every = StreamRates::of(p).publish_every;
        if every != self.rates.publish_every {
            self.rates.publish_every = every;
            self.to_publish = every - steps % every;
        }
    }

    /// Hands `o` to the publisher (and the recording); `Err` once the publisher is gone.
    fn send(&mut self, o: Output) -> Result<(), Ended> {
        if let Some(r) = &self.recording {
            let to_record = match &o {
                Output::Batch(_) => r.batcher.is_none(),
                Output::Log(..) => false,
                _ => true,
            };
            if to_record && r.sink.send(o.clone()).is_err() {
                // The recorder ended (it reports why itself); the simulation goes on.
                self.recording = None;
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

    /// The batcher of a recording that needs its own (every step, or nothing published),
    /// starting at the current step and with the current sample when it is on its grid, so
    /// that a recording from t = 0 holds the initial state as `blade_sim run` writes it.
    fn recording_batcher(&self, every_step: bool, sim: &Simulation) -> Option<Batcher> {
        (every_step || self.batcher.is_none())
            .then(|| self.rates.recording_batcher(every_step, self.h, sim))
    }

    /// The partial batch so far, to the recording: its own, or a copy of the published one.
    fn flush_recording_batch(&mut self) {
        let Some(r) = self.recording.as_mut() else {
            return;
        };
        let partial = match r.batcher.as_mut() {
            Some(b) => b.take(),
            None => self
                .batcher
                .as_ref()
                .map(|b| b.current().clone())
                .unwrap_or_default(),
        };
        if !partial.samples.is_empty() && r.sink.send(Output::Batch(partial)).is_err() {
            self.recording = None;
        }
    }

    fn stop_recording(&mut self) {
        self.flush_recording_batch();
        self.recording = None;
    }

    /// A publication instant: waits for the wall clock when paced, then the state and, at
    /// `stats_rate` of wall time, the stats.
    #[inline(never)]
    fn publish(&mut self, step: u64, s: Sample) -> Result<(), Ended> {
        let factor = self.node.real_time_factor;
        if self.paced {
            self.pacing.wait_for(
                s.time,
                Duration::from_secs_f64(
                    self.rates.publish_every as f64 * self.h / factor.max(1e-9),
                ),
            );
        }
        self.send(Output::State {
            sample: s,
            clock: self.node.publish_clock,
        })?;
        let since = self.last_stats.0.elapsed();
        if since.as_secs_f64() * self.node.stats_rate >= 1.0 {
            let (overruns, dropped) = (
                self.pacing.overruns,
                self.dropped + self.undelivered.load(Ordering::Relaxed),
            );
            let stats = SimulationStats {
                header: Header {
                    stamp: Time::from_seconds(s.time),
                    frame_id: "disc".into(),
                },
                simulated_time: s.time,
                wall_time: self.start.elapsed().as_secs_f64(),
                real_time_factor: (s.time - self.last_stats.1) / since.as_secs_f64(),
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
            self.last_stats = (Instant::now(), s.time, overruns, dropped);
            self.send(Output::Stats(stats))?;
        }
        Ok(())
    }
}

impl Sink for Fanout {
    #[inline(always)]
    fn sample(&mut self, step: u64, s: &Sample) -> Result<(), SinkError> {
        let gone = |_: Ended| SinkError::Refused(PUBLISHER_GONE.into());
        if let Some(b) = self.batcher.as_mut().and_then(|b| b.push(s)) {
            self.send(Output::Batch(b)).map_err(gone)?;
        }
        if let Some(r) = self.recording.as_mut()
            && let Some(b) = r.batcher.as_mut().and_then(|b| b.push(s))
            && r.sink.send(Output::Batch(b)).is_err()
        {
            self.recording = None;
        }
        self.to_publish -= 1;
        if self.to_publish == 0 {
            self.to_publish = self.rates.publish_every;
            self.publish(step, *s).map_err(gone)?;
        }
        Ok(())
    }

    #[inline(always)]
    fn transition(&mut self, _event: &TransitionEvent) {
        self.transitions += 1;
    }
}

/// The simulation thread's state: the session, its history and the commands' effects; what
/// a step becomes is the [`Fanout`]'s.
struct Runner {
    /// The thread's parameters: each change arrives whole ([`Command::Parameters`]) from the
    /// node's one owner.
    params: Parameters,
    session: Session,
    h: f64,
    fan: Fanout,
    /// Events since the last start or reset: a recording begins with them, so that it can be
    /// replayed from t = 0.
    history: History,
    events: u64,
    paused: bool,
    /// What [`CommandSender::paused`] reads, set before a pause or resume is answered.
    paused_flag: Arc<AtomicBool>,
    /// The state became non-finite: paused until a reset ([`CommandSender::diverged`]).
    diverged: Option<Divergence>,
    diverged_shared: Arc<Mutex<Option<Divergence>>>,
    /// The step request being taken, chunk by chunk ([`STEPS_PER_CHUNK`]).
    stepping: Option<PendingStep>,
}

/// Why the thread ends.
struct Ended;

impl Runner {
    fn new(params: Parameters, out: Sender<Output>, queue: &CommandQueue) -> Self {
        let session = Session::new(&params);
        let fan = Fanout::new(&params, session.system(), out, queue);
        Self {
            h: params.integration.step,
            params,
            session,
            fan,
            history: History::default(),
            events: 0,
            paused: false,
            paused_flag: Arc::clone(&queue.paused),
            diverged: None,
            diverged_shared: Arc::clone(&queue.diverged),
            stepping: None,
        }
    }

    /// Ends the step request in progress, if any, with `why` (a pause, resume or reset came).
    fn interrupt_stepping(&mut self, why: &str) {
        if let Some(s) = self.stepping.take() {
            Self::reply(
                s.reply,
                Err(format!(
                    "interrupted by {why} after {} of {} steps, at t = {} s",
                    s.count - s.remaining,
                    s.count,
                    self.sim().time()
                )),
            );
        }
    }

    /// Takes up to [`STEPS_PER_CHUNK`] steps of the step request in progress, and answers it
    /// when it is done or the state diverged.
    fn step_chunk(&mut self) -> Result<(), Ended> {
        let Some(mut s) = self.stepping.take() else {
            return Ok(());
        };
        let chunk = s.remaining.min(STEPS_PER_CHUNK);
        for _ in 0..chunk {
            self.step(false)?;
            s.remaining -= 1;
            if self.diverged.is_some() {
                break;
            }
        }
        if let Some(why) = self.diverged_refusal() {
            Self::reply(
                s.reply,
                Err(format!(
                    "after {} of {} steps: {why}",
                    s.count - s.remaining,
                    s.count
                )),
            );
        } else if s.remaining == 0 {
            Self::reply(
                s.reply,
                Ok(format!(
                    "stepped {} steps to t = {} s",
                    s.count,
                    self.sim().time()
                )),
            );
        } else {
            self.stepping = Some(s);
        }
        Ok(())
    }

    /// The state became non-finite: the sample is not handed on, the simulation pauses, and
    /// `/rosout` and `get_simulation_state` say why, until a reset.
    #[cold]
    fn diverge(&mut self, d: Divergence) -> Result<(), Ended> {
        self.diverged = Some(d);
        *self
            .diverged_shared
            .lock()
            .unwrap_or_else(|p| p.into_inner()) = Some(d);
        self.set_paused(true);
        self.event(EventKind::Pause, None)?;
        self.send(Output::Log(
            Level::Error,
            format!("{d}; paused: change the parameters and reset (the reset service) to go on"),
        ))
    }

    /// The simulation being run.
    fn sim(&self) -> &Simulation {
        self.session.system()
    }

    /// The refusal of a resume or step after a divergence.
    fn diverged_refusal(&self) -> Option<String> {
        self.diverged
            .map(|d| format!("{d}; reset (the reset service) to go on"))
    }

    /// Hands `o` to the publisher (and the recording); `Err` once the publisher is gone.
    fn send(&mut self, o: Output) -> Result<(), Ended> {
        self.fan.send(o)
    }

    fn event(&mut self, kind: EventKind, disc_speed: Option<(f64, f64)>) -> Result<(), Ended> {
        let e = Event {
            sequence: self.events,
            kind,
            step: self.sim().steps(),
            time: self.sim().time(),
            parameters: kind
                .carries_parameters()
                .then(|| Box::new(self.params.clone())),
            disc_speed,
        };
        self.events += 1;
        if self.history.push(e.clone()) {
            self.send(Output::Log(
                super::log::Level::Warn,
                format!(
                    "more than {MAX_HISTORY} events since the last start or reset: the node lets \
                     go of them, so a recording started from now on cannot be replayed from t = 0 \
                     (blade_sim analyze then uses its samples as recorded); reset for a complete \
                     history"
                ),
            ))?;
        }
        self.send(Output::Event(Box::new(e)))
    }

    fn reply(reply: Reply, r: Result<String, String>) {
        let _ = reply.send(r);
    }

    /// Applies one command; `Err` to end the thread.
    fn apply(&mut self, c: Command) -> Result<(), Ended> {
        match c {
            Command::Stop => {
                self.interrupt_stepping("the node's shutdown");
                return Err(Ended);
            }
            Command::DiscSpeed { target, ramp_time } => {
                self.session
                    .system_mut()
                    .command_disc_speed(target, ramp_time);
                self.event(EventKind::DiscSpeed, Some((target, ramp_time)))?;
            }
            Command::Excitation(e) => {
                self.session.system_mut().set_excitation(e);
                let p = &mut self.params.excitation;
                p.amplitude = e.amplitude;
                p.engine_order = e.engine_order;
                p.phase = e.phase_form;
                self.event(EventKind::Excitation, None)?;
            }
            Command::Parameters(p) => {
                let p = *p;
                let physics_changed = apply_physics(self.session.system_mut(), &self.params, &p);
                let (steps, t) = (self.sim().steps(), self.sim().time());
                self.fan.set_parameters(&p, steps, t);
                self.params = p;
                if physics_changed {
                    self.event(EventKind::Parameters, None)?;
                }
            }
            Command::Pause(reply) => {
                if self.stepping.is_some() {
                    self.interrupt_stepping("a pause");
                    Self::reply(
                        reply,
                        Ok(format!(
                            "paused at t = {} s; the step request in progress was stopped",
                            self.sim().time()
                        )),
                    );
                } else if self.paused {
                    Self::reply(
                        reply,
                        Ok(format!("already paused at t = {} s", self.sim().time())),
                    );
                } else {
                    self.set_paused(true);
                    self.event(EventKind::Pause, None)?;
                    Self::reply(reply, Ok(format!("paused at t = {} s", self.sim().time())));
                }
            }
            Command::Resume(reply) => {
                self.interrupt_stepping("an unpause");
                if let Some(why) = self.diverged_refusal() {
                    Self::reply(reply, Err(why));
                } else if self.paused {
                    self.set_paused(false);
                    self.event(EventKind::Resume, None)?;
                    Self::reply(reply, Ok(format!("resumed at t = {} s", self.sim().time())));
                } else {
                    Self::reply(
                        reply,
                        Ok(format!("already running at t = {} s", self.sim().time())),
                    );
                }
            }
            Command::Step { count, reply } => {
                if let Some(why) = self.diverged_refusal() {
                    Self::reply(reply, Err(why));
                } else if !self.paused {
                    Self::reply(
                        reply,
                        Err("the simulation is running: pause it first (pause service or set_simulation_state PAUSED), then step".into()),
                    );
                } else if count == 0 || count > MAX_STEPS_PER_REQUEST {
                    Self::reply(
                        reply,
                        Err(format!(
                            "steps = {count}: allowed is 1 to {MAX_STEPS_PER_REQUEST} integration steps of {} s per request",
                            self.h
                        )),
                    );
                } else if let Some(s) = &self.stepping {
                    Self::reply(
                        reply,
                        Err(format!(
                            "a step request of {} steps is in progress ({} done, t = {} s): one at \
                             a time; wait for its answer, or pause or reset to stop it",
                            s.count,
                            s.count - s.remaining,
                            self.sim().time()
                        )),
                    );
                } else {
                    // Taken chunk by chunk by the thread's loop, between commands.
                    self.stepping = Some(PendingStep {
                        count,
                        remaining: count,
                        reply,
                    });
                }
            }
            Command::Reset(reply) => {
                self.interrupt_stepping("a reset");
                // The samples so far are data: the partial batch goes out before the reset.
                if let Some(b) = self.fan.batcher.as_mut().map(Batcher::take)
                    && !b.samples.is_empty()
                {
                    self.send(Output::Batch(b))?;
                }
                self.fan.flush_recording_batch();
                self.session = Session::new(&self.params);
                self.diverged = None;
                *self
                    .diverged_shared
                    .lock()
                    .unwrap_or_else(|p| p.into_inner()) = None;
                self.fan
                    .reset(self.params.batch.enabled, self.session.system());
                self.event(EventKind::Reset, None)?;
                let sample = self.sim().sample();
                self.send(Output::State {
                    sample,
                    clock: self.fan.node.publish_clock,
                })?;
                Self::reply(
                    reply,
                    Ok("reset to t = 0 with the current parameters".into()),
                );
            }
            Command::StartRecording {
                sink,
                every_step,
                reply,
            } => {
                self.fan.stop_recording();
                // The history first, so the recording replays from t = 0.
                let complete = self.history.complete();
                for e in complete.unwrap_or_default() {
                    if sink.send(Output::Event(Box::new(e.clone()))).is_err() {
                        Self::reply(reply, Err("the recorder ended before it started".into()));
                        return Ok(());
                    }
                }
                let replayable = complete.is_some();
                let _ = sink.send(Output::State {
                    sample: self.sim().sample(),
                    clock: true,
                });
                let batcher = self
                    .fan
                    .recording_batcher(every_step, self.session.system());
                self.fan.recording = Some(Recording {
                    sink,
                    every_step,
                    batcher,
                });
                Self::reply(
                    reply,
                    Ok(format!(
                        "recording from t = {} s{}",
                        self.sim().time(),
                        if replayable {
                            String::new()
                        } else {
                            format!(
                                " (without the run's history: more than {MAX_HISTORY} events since the last reset; it cannot be replayed from t = 0)"
                            )
                        }
                    )),
                );
            }
            Command::StopRecording(reply) => {
                let was = self.fan.recording.is_some();
                self.fan.stop_recording();
                Self::reply(
                    reply,
                    if was {
                        Ok(format!("recording stopped at t = {} s", self.sim().time()))
                    } else {
                        Err("not recording".into())
                    },
                );
            }
        }
        Ok(())
    }

    fn set_paused(&mut self, paused: bool) {
        self.paused = paused;
        self.paused_flag.store(paused, Ordering::Release);
        if !paused {
            let t = self.sim().time();
            self.fan.re_anchor(t);
        }
    }

    /// One integration step into the fan-out; `paced` waits for the wall clock.
    #[inline(always)]
    fn step(&mut self, paced: bool) -> Result<(), Ended> {
        self.fan.paced = paced;
        match self.session.step(&mut self.fan) {
            Ok(_) => Ok(()),
            Err(SessionError::Diverged(d)) => self.diverge(d),
            Err(SessionError::Sink(_)) => Err(Ended),
        }
    }
}

/// Runs the simulation until [`Command::Stop`] or until the publisher goes away.
pub fn run(params: Parameters, commands: CommandQueue, out: Sender<Output>) {
    let _ = run_until(params, commands, out, None);
}

/// As [`run`], ending by itself after `steps` steps if given (for offline recording); true if
/// it ran them all.
pub fn run_until(
    params: Parameters,
    commands: CommandQueue,
    out: Sender<Output>,
    steps: Option<u64>,
) -> bool {
    let mut r = Runner::new(params, out, &commands);
    let result = (|| -> Result<(), Ended> {
        r.event(EventKind::Start, None)?;
        // The initial state goes out first.
        let sample = r.session.system().sample();
        r.send(Output::State {
            sample,
            clock: r.fan.node.publish_clock,
        })?;
        loop {
            if r.paused && r.stepping.is_none() {
                // Nothing to do until a command arrives.
                match commands.rx.recv() {
                    Ok(c) => r.apply(c)?,
                    Err(_) => return Err(Ended),
                }
                continue;
            }
            while commands.pending.load(Ordering::Relaxed) {
                commands.pending.store(false, Ordering::Relaxed);
                match commands.rx.try_recv() {
                    Ok(c) => r.apply(c)?,
                    Err(TryRecvError::Disconnected) => return Err(Ended),
                    Err(TryRecvError::Empty) => break,
                }
                // More may be queued behind this one.
                commands.pending.store(true, Ordering::Relaxed);
            }
            if r.paused {
                // A step request, if one is in progress: a chunk of it, then the commands.
                r.step_chunk()?;
                continue;
            }
            r.step(true)?;
            if let Some(n) = steps {
                if r.diverged.is_some() {
                    // Offline, nobody resets it.
                    return Err(Ended);
                }
                if r.session.system().steps() >= n {
                    return Ok(());
                }
            }
        }
    })();
    // Whatever ends the thread, a recording gets its partial batch.
    r.fan.stop_recording();
    result.is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Publication instants the pacing lets through at once, without waiting, when it is
    /// `late` behind at `period` per instant.
    fn burst_after_delay(late: Duration, period: Duration) -> u32 {
        let mut pacing = Pacing::new(1.0, 0.0);
        pacing.wall_ref -= late;
        let mut burst = 0;
        for k in 1..10_000u32 {
            let before = Instant::now();
            pacing.wait_for(k as f64 * period.as_secs_f64(), period);
            if before.elapsed() >= period / 2 {
                // It had to wait: the catch-up is over.
                return burst;
            }
            burst += 1;
        }
        burst
    }

    /// Outputs the publisher could not deliver count in `stats.dropped_samples` and make
    /// `keeping_up` false, as at real_time_factor 0 nothing else would show them.
    #[test]
    fn undelivered_outputs_show_in_the_stats() {
        let mut p = Parameters::default();
        p.node.real_time_factor = 0.0;
        p.node.stats_rate = 1000.0;
        let (tx, rx) = command_queue();
        let (out_tx, mut out_rx) = tokio::sync::mpsc::channel(1 << 16);
        tx.count_undelivered(3);
        let sim = std::thread::spawn(move || run_until(p, rx, out_tx, Some(200_000)));
        let mut stats = Vec::new();
        while let Some(o) = out_rx.blocking_recv() {
            if let Output::Stats(s) = o {
                stats.push((s.dropped_samples, s.keeping_up));
            }
        }
        assert!(sim.join().unwrap());
        assert!(!stats.is_empty());
        // Counted from the first stats on, and not keeping up in that period only.
        assert_eq!(stats[0], (3, false), "{stats:?}");
        assert!(stats[1..].iter().all(|s| *s == (3, true)), "{stats:?}");
    }

    /// After a stall the node catches up with at most MAX_CATCH_UP instants back to back
    /// (plus the one that finds it late), so that a depth-10 subscriber keeps them all.
    #[test]
    fn a_stall_is_followed_by_a_bounded_burst() {
        let period = Duration::from_millis(1);
        for late in [10, 100, 1000] {
            let burst = burst_after_delay(Duration::from_millis(late), period);
            assert!(
                burst <= MAX_CATCH_UP + 1,
                "{burst} instants at once after {late} ms late"
            );
        }
        // A delay shorter than the bound is caught up (the clock keeps its anchor); a longer
        // one re-anchors it.
        let period = Duration::from_millis(10);
        for (late, re_anchored) in [(25, false), (100, true)] {
            let mut pacing = Pacing::new(1.0, 0.0);
            pacing.wall_ref -= period + Duration::from_millis(late);
            let anchor = pacing.wall_ref;
            pacing.wait_for(period.as_secs_f64(), period);
            assert_eq!(pacing.wall_ref != anchor, re_anchored, "{late} ms late");
            assert_eq!(pacing.overruns, 1);
        }
    }

    /// A stream of accepted speed commands (a set-point stream at 1 kHz for 30 s) keeps the
    /// node's history bounded and lean: the commands carry no parameters, and past
    /// MAX_HISTORY the history is let go of, with one warning, until a reset.
    #[test]
    fn accepted_commands_keep_the_history_bounded_and_lean() {
        let (_tx, queue) = command_queue();
        let (out, mut rx) = tokio::sync::mpsc::channel(64);
        let mut r = Runner::new(Parameters::default(), out, &queue);
        r.event(EventKind::Start, None)
            .unwrap_or_else(|_| panic!("start"));
        let mut warnings = 0;
        for i in 0..30_000 {
            let target = 100.0 + (i % 500) as f64;
            r.apply(Command::DiscSpeed {
                target,
                ramp_time: 0.01,
            })
            .unwrap_or_else(|_| panic!("command {i}"));
            while let Ok(o) = rx.try_recv() {
                match o {
                    Output::Log(_, text) if text.contains("lets go of them") => warnings += 1,
                    Output::Event(e) if e.kind == EventKind::DiscSpeed => {
                        assert!(e.parameters.is_none());
                        assert_eq!(crate::topics::simulation_event(&e).parameters, "");
                    }
                    _ => {}
                }
            }
            assert!(r.history.complete().is_none_or(|h| h.len() <= MAX_HISTORY));
        }
        assert_eq!(warnings, 1);
        assert!(r.history.complete().is_none());
        // A recording started now says that it cannot be replayed from t = 0.
        let (sink, recorded) = std::sync::mpsc::sync_channel(16);
        let (reply, mut answer) = tokio::sync::oneshot::channel();
        r.apply(Command::StartRecording {
            sink,
            every_step: false,
            reply,
        })
        .unwrap_or_else(|_| panic!("recording"));
        let said = answer.try_recv().unwrap().unwrap();
        assert!(said.contains("cannot be replayed from t = 0"), "{said}");
        assert!(
            !recorded.try_iter().any(|o| matches!(o, Output::Event(_))),
            "no partial history"
        );
        // A reset begins a complete history again.
        let (reply, _answer) = tokio::sync::oneshot::channel();
        r.apply(Command::Reset(reply))
            .unwrap_or_else(|_| panic!("reset"));
        assert_eq!(r.history.complete().map(<[Event]>::len), Some(1));
    }

    /// A step request is taken in chunks between commands (issue 19.6: 99 requests of 10 000 000
    /// steps held every service for 5 minutes): one at a time, and a pause or reset stops it.
    #[test]
    fn a_step_request_goes_in_chunks_one_at_a_time_and_a_pause_or_reset_stops_it() {
        let (_tx, queue) = command_queue();
        let (out, mut rx) = tokio::sync::mpsc::channel(1 << 16);
        let mut r = Runner::new(Parameters::default(), out, &queue);
        let drain = |rx: &mut tokio::sync::mpsc::Receiver<Output>| while rx.try_recv().is_ok() {};
        let ask = |r: &mut Runner, c: fn(Reply) -> Command| {
            let (reply, answer) = tokio::sync::oneshot::channel();
            r.apply(c(reply)).unwrap_or_else(|_| panic!("command"));
            answer
        };
        let step = |r: &mut Runner, count: u64| {
            let (reply, answer) = tokio::sync::oneshot::channel();
            r.apply(Command::Step { count, reply })
                .unwrap_or_else(|_| panic!("step"));
            answer
        };
        ask(&mut r, Command::Pause);
        let count = 2 * STEPS_PER_CHUNK + 7;
        let mut first = step(&mut r, count);
        assert!(first.try_recv().is_err(), "not answered before any step");
        // A second request while the first is in progress is refused, with why.
        let refused = step(&mut r, 5).blocking_recv().unwrap().unwrap_err();
        assert!(refused.contains("in progress (0 done"), "{refused}");
        for done in [STEPS_PER_CHUNK, 2 * STEPS_PER_CHUNK] {
            r.step_chunk().unwrap_or_else(|_| panic!("chunk"));
            drain(&mut rx);
            assert_eq!(r.sim().steps(), done);
            assert!(first.try_recv().is_err(), "still in progress at {done}");
        }
        r.step_chunk().unwrap_or_else(|_| panic!("chunk"));
        assert_eq!(r.sim().steps(), count);
        let said = first.try_recv().unwrap().unwrap();
        assert!(
            said.starts_with(&format!("stepped {count} steps")),
            "{said}"
        );
        assert!(r.stepping.is_none());
        // A pause stops the next one, a reset the one after.
        for (stop, why) in [
            (Command::Pause as fn(Reply) -> Command, "a pause"),
            (Command::Reset, "a reset"),
        ] {
            let mut long = step(&mut r, MAX_STEPS_PER_REQUEST);
            r.step_chunk().unwrap_or_else(|_| panic!("chunk"));
            drain(&mut rx);
            let mut stopped = ask(&mut r, stop);
            let stopped = stopped.try_recv().unwrap().unwrap();
            let interrupted = long.try_recv().unwrap().unwrap_err();
            assert!(
                interrupted.starts_with(&format!(
                    "interrupted by {why} after {STEPS_PER_CHUNK} of {MAX_STEPS_PER_REQUEST} steps"
                )),
                "{interrupted}"
            );
            assert!(r.stepping.is_none(), "{stopped}");
            assert!(r.paused);
        }
        assert_eq!(r.sim().steps(), 0, "the reset went back to t = 0");
    }
}
