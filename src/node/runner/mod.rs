//! The simulation thread of the node: steps the session into the node's sink (the
//! `Fanout`), applies commands at the next step, picks the samples to publish (the
//! [`StreamRates`], in simulated time, so the stream is the same sample for sample at any
//! pacing), paces against the wall clock, and hands outputs to the publisher through a bounded
//! queue. It never waits on the network: when paced and the queue is full, a
//! sample is dropped and counted; only as fast as possible (real_time_factor 0) does it wait
//! for the publisher, which is then the pace.

mod fanout;
mod pacing;
mod queue;

use super::msg::{Header, SimulationStats, Time};
use crate::integrator::{DiscSimulation, Divergence, Simulation};
use crate::model::Excitation;
pub use crate::session::{Batch, Event, EventKind, apply_physics};
use crate::session::{Driven, History, MAX_HISTORY, Session, SessionError, Sink, SinkError, Timed};
use crate::settings::{Configuration, NodeParams};
pub use crate::topics::Output;
use crate::topics::{Level, StreamRates, Streamed, Streams};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TryRecvError, TrySendError as StdTrySendError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use thiserror::Error;
use tokio::sync::mpsc::Sender;
use tokio::sync::mpsc::error::TrySendError;

use fanout::*;
pub use pacing::MAX_CATCH_UP;
use pacing::*;
pub use queue::*;

/// The simulation thread's state: the session of system `Y` (the paper's blade or the bladed
/// disc), its history and the commands' effects; what a step becomes is the [`Fanout`]'s.
struct Runner<Y: Streamed + Driven> {
    /// The thread's parameters: each change arrives whole ([`Command::Parameters`]) from the
    /// node's one owner.
    params: Configuration,
    session: Session<Y>,
    h: f64,
    fan: Fanout<Y>,
    /// Events since the last start or reset: a recording begins with them, so that it can be
    /// replayed from t = 0.
    history: History<Configuration>,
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

impl<Y: Streamed + Driven> Runner<Y> {
    fn new(params: Configuration, out: Sender<Output>, queue: &CommandQueue) -> Self {
        let session = Session::from_system(Y::of_parameters(&params.physics));
        let fan = Fanout::new(&params, session.system(), out, queue);
        Self {
            h: params.physics.integration.step,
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
    fn sim(&self) -> &Y {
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
                let p = &mut self.params.physics.excitation;
                p.amplitude = e.amplitude;
                p.engine_order = e.engine_order;
                p.phase = e.phase_form;
                self.session
                    .system_mut()
                    .take_excitation(&self.params.physics);
                self.event(EventKind::Excitation, None)?;
            }
            Command::Parameters(p) => {
                let p = *p;
                let physics_changed = self
                    .session
                    .system_mut()
                    .apply_physics(&self.params.physics, &p.physics);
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
                if let Some(b) = self.fan.streams.take_published() {
                    self.send(Y::batch(b))?;
                }
                self.fan.flush_recording_batch();
                self.session = Session::from_system(Y::of_parameters(&self.params.physics));
                self.diverged = None;
                *self
                    .diverged_shared
                    .lock()
                    .unwrap_or_else(|p| p.into_inner()) = None;
                self.fan
                    .reset(self.params.settings.batch.enabled, self.session.system());
                self.event(EventKind::Reset, None)?;
                let sample = self.sim().sample();
                self.send(Y::state(sample, self.fan.node.publish_clock))?;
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
                let _ = sink.send(Y::state(self.sim().sample(), true));
                self.fan
                    .start_recording(sink, every_step, self.session.system());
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
pub fn run(params: Configuration, commands: CommandQueue, out: Sender<Output>) {
    let _ = run_until(params, commands, out, None);
}

/// As [`run`], ending by itself after `steps` steps if given (for offline recording); true if
/// it ran them all.
pub fn run_until(
    params: Configuration,
    commands: CommandQueue,
    out: Sender<Output>,
    steps: Option<u64>,
) -> bool {
    if params.physics.bladed_disc_on() {
        run_system::<DiscSimulation>(params, commands, out, steps)
    } else {
        run_system::<Simulation>(params, commands, out, steps)
    }
}

/// [`run_until`] of system `Y`.
fn run_system<Y: Streamed + Driven>(
    params: Configuration,
    commands: CommandQueue,
    out: Sender<Output>,
    steps: Option<u64>,
) -> bool {
    let mut r = Runner::<Y>::new(params, out, &commands);
    let result = (|| -> Result<(), Ended> {
        r.event(EventKind::Start, None)?;
        // The initial state goes out first.
        let sample = r.session.system().sample();
        r.send(Y::state(sample, r.fan.node.publish_clock))?;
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
        let mut p = Configuration::default();
        p.settings.node.real_time_factor = 0.0;
        p.settings.node.stats_rate = 1000.0;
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
        let mut r = Runner::<Simulation>::new(Configuration::default(), out, &queue);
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
        assert_eq!(
            r.history.complete().map(<[Event<Configuration>]>::len),
            Some(1)
        );
    }

    /// The node's thread runs the bladed disc when `disc.blades` >= 2: its states and batches
    /// go out as the disc's, every batch sample there; an excitation command moves the
    /// forcing's nodal diameter with the engine order, and a parameter set reaches the disc.
    #[test]
    fn the_thread_runs_the_disc_and_commands_reach_it() {
        let mut p = Configuration::default();
        p.physics.disc.blades = 4;
        p.physics.disc.coupling_stiffness = 2e4;
        p.settings.node.real_time_factor = 0.0;
        let (_tx, queue) = command_queue();
        let (out, mut rx) = tokio::sync::mpsc::channel(1 << 16);
        let sim = std::thread::spawn({
            let p = p.clone();
            move || run_until(p, queue, out, Some(2_000))
        });
        let (mut states, mut samples) = (0, 0);
        while let Some(o) = rx.blocking_recv() {
            match o {
                Output::DiscState { sample, .. } => {
                    assert_eq!(sample.sectors.len(), 4);
                    states += 1;
                }
                Output::DiscBatch(b) => samples += b.samples.len(),
                Output::State { .. } | Output::Batch(_) => panic!("a blade's output"),
                _ => {}
            }
        }
        assert!(sim.join().unwrap());
        // The initial state and one every 500 steps (100 Hz); 10 kHz samples from t = 0 in
        // batches of 100: 401 samples, four batches whole.
        assert_eq!((states, samples), (1 + 4, 400));
        let (_tx, queue) = command_queue();
        let (out, mut rx) = tokio::sync::mpsc::channel(1 << 16);
        let mut r = Runner::<DiscSimulation>::new(p.clone(), out, &queue);
        assert_eq!(r.sim().nodal_diameter(), 1);
        r.apply(Command::Excitation(Excitation {
            engine_order: 6.0,
            ..p.physics.excitation()
        }))
        .unwrap_or_else(|_| panic!("excitation"));
        assert_eq!(r.sim().nodal_diameter(), 2, "EO 6 on 4 blades");
        let mut next = p.clone();
        next.physics.contact.friction_coefficient = 0.5;
        next.physics.excitation.engine_order = 6.0;
        r.apply(Command::Parameters(Box::new(next)))
            .unwrap_or_else(|_| panic!("parameters"));
        let mu = |r: &Runner<DiscSimulation>| r.sim().disc().sector.contact.friction_coefficient;
        assert_eq!(mu(&r), 0.5);
        let kinds: Vec<EventKind> = std::iter::from_fn(|| rx.try_recv().ok())
            .filter_map(|o| match o {
                Output::Event(e) => Some(e.kind),
                _ => None,
            })
            .collect();
        assert_eq!(kinds, [EventKind::Excitation, EventKind::Parameters]);
    }

    /// A step request is taken in chunks between commands (issue 19.6: 99 requests of 10 000 000
    /// steps held every service for 5 minutes): one at a time, and a pause or reset stops it.
    #[test]
    fn a_step_request_goes_in_chunks_one_at_a_time_and_a_pause_or_reset_stops_it() {
        let (_tx, queue) = command_queue();
        let (out, mut rx) = tokio::sync::mpsc::channel(1 << 16);
        let mut r = Runner::<Simulation>::new(Configuration::default(), out, &queue);
        let drain = |rx: &mut tokio::sync::mpsc::Receiver<Output>| while rx.try_recv().is_ok() {};
        let ask = |r: &mut Runner<Simulation>, c: fn(Reply) -> Command| {
            let (reply, answer) = tokio::sync::oneshot::channel();
            r.apply(c(reply)).unwrap_or_else(|_| panic!("command"));
            answer
        };
        let step = |r: &mut Runner<Simulation>, count: u64| {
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
