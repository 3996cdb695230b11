//! The simulation thread of the node: steps the core, applies commands at the next step, picks
//! the samples to publish (rates in simulated time, so the stream is the same sample for
//! sample at any pacing), paces against the wall clock, and hands outputs to the publisher
//! through a bounded queue. It never waits on the network: when paced and the queue is full, a
//! sample is dropped and counted; only as fast as possible (real_time_factor 0) does it wait
//! for the publisher, which is then the pace.

use super::msg::{Header, SimulationStats, Time};
use crate::config::Parameters;
use crate::integrator::{Sample, Simulation};
use crate::model::Excitation;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender as StdSender, TryRecvError};
use std::time::{Duration, Instant};
use tokio::sync::mpsc::Sender;
use tokio::sync::mpsc::error::TrySendError;

/// A change for the simulation thread, applied at the next step.
#[derive(Debug, Clone)]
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
    /// Stop the thread.
    Stop,
}

/// The sending end of the command queue (cheap to clone, usable from any thread).
#[derive(Debug, Clone)]
pub struct CommandSender {
    tx: StdSender<Command>,
    pending: Arc<AtomicBool>,
}

impl CommandSender {
    /// Queues `c` for the next step; false if the simulation thread has ended.
    pub fn send(&self, c: Command) -> bool {
        let ok = self.tx.send(c).is_ok();
        self.pending.store(true, Ordering::Release);
        ok
    }
}

/// The receiving end, read by the simulation thread. A flag says whether anything is queued,
/// so that a step costs one relaxed load rather than a channel poll.
#[derive(Debug)]
pub struct CommandQueue {
    rx: Receiver<Command>,
    pending: Arc<AtomicBool>,
}

/// A command queue.
pub fn command_queue() -> (CommandSender, CommandQueue) {
    let (tx, rx) = std::sync::mpsc::channel();
    let pending = Arc::new(AtomicBool::new(false));
    (
        CommandSender {
            tx,
            pending: Arc::clone(&pending),
        },
        CommandQueue { rx, pending },
    )
}

/// Samples of one batch period, column-wise.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Batch {
    /// Simulated time of the first sample (s).
    pub start_time: f64,
    /// Time between samples (s).
    pub sample_period: f64,
    /// The samples.
    pub samples: Vec<Sample>,
}

/// What the simulation thread hands to the publisher.
#[derive(Debug, Clone)]
pub enum Output {
    /// A sample at `publish_rate`; `clock` says whether `/clock` goes out with it.
    State {
        /// The sample.
        sample: Sample,
        /// Publish `/clock` too.
        clock: bool,
    },
    /// A full batch.
    Batch(Batch),
    /// Pacing statistics.
    Stats(SimulationStats),
    /// A line for `/rosout`: (is a warning, text).
    Log(bool, String),
}

/// Whole steps between two events at `rate` (Hz) of simulated time, at least 1.
fn steps_per(rate: f64, step: f64) -> u64 {
    ((1.0 / (rate * step)).round() as u64).max(1)
}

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

    /// Waits until simulated time `t` is due; counts a late instant (by more than `slack`)
    /// as an overrun and re-anchors if far behind, so a stall is not followed by a burst.
    fn wait_for(&mut self, t: f64, slack: Duration) {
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
            if late > Duration::from_millis(100) {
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

/// Runs the simulation until [`Command::Stop`] or until the publisher goes away.
pub fn run(mut params: Parameters, commands: CommandQueue, out: Sender<Output>) {
    let mut sim = Simulation::new(params.model(), params.drive(), params.integration())
        .with_baseline(params.simulation.baseline);
    let h = params.integration.step;
    let mut publish_every = steps_per(params.node.publish_rate, h);
    let batch_every = steps_per(params.batch.sample_rate, h);
    // Countdowns to the next batch sample and publication (a division per step would cost more).
    let (mut to_batch, mut to_publish) = (batch_every, publish_every);
    let batch_len = ((params.batch.period * params.batch.sample_rate).round() as usize).max(1);
    let mut batch = Batch {
        start_time: 0.0,
        sample_period: batch_every as f64 * h,
        samples: Vec::with_capacity(batch_len),
    };
    let start = Instant::now();
    let mut pacing = Pacing::new(params.node.real_time_factor, 0.0);
    let mut dropped = 0u64;
    let mut last_stats = (Instant::now(), 0.0, 0u64, 0u64);
    let send = |o: Output, factor: f64, dropped: &mut u64| -> bool {
        match out.try_send(o) {
            Ok(()) => true,
            // As fast as possible: wait for the publisher (the slow path, taken only when full).
            Err(TrySendError::Full(o)) if factor <= 0.0 => out.blocking_send(o).is_ok(),
            Err(TrySendError::Full(_)) => {
                *dropped += 1;
                true
            }
            Err(TrySendError::Closed(_)) => false,
        }
    };
    // The initial state goes out first.
    if !send(
        Output::State {
            sample: sim.sample(),
            clock: params.node.publish_clock,
        },
        params.node.real_time_factor,
        &mut dropped,
    ) {
        return;
    }
    loop {
        while commands.pending.load(Ordering::Relaxed) {
            commands.pending.store(false, Ordering::Relaxed);
            match commands.rx.try_recv() {
                Ok(Command::Stop) | Err(TryRecvError::Disconnected) => return,
                Ok(Command::DiscSpeed { target, ramp_time }) => {
                    sim.command_disc_speed(target, ramp_time)
                }
                Ok(Command::Excitation(e)) => sim.set_excitation(e),
                Ok(Command::Parameters(p)) => {
                    let p = *p;
                    if p.model() != params.model() {
                        sim.set_model(p.model());
                    }
                    if p.excitation() != params.excitation() {
                        sim.set_excitation(p.excitation());
                    }
                    if p.node.real_time_factor != params.node.real_time_factor {
                        pacing = Pacing {
                            overruns: pacing.overruns,
                            ..Pacing::new(p.node.real_time_factor, sim.time())
                        };
                    }
                    let every = steps_per(p.node.publish_rate, h);
                    if every != publish_every {
                        publish_every = every;
                        to_publish = every - sim.steps() % every;
                    }
                    params = p;
                }
                Err(TryRecvError::Empty) => break,
            }
            // More may be queued behind this one.
            commands.pending.store(true, Ordering::Relaxed);
        }
        let factor = params.node.real_time_factor;
        let s = sim.step();
        let n = sim.steps();
        to_batch -= 1;
        to_publish -= 1;
        if to_batch == 0 && params.batch.enabled {
            if batch.samples.is_empty() {
                batch.start_time = s.time;
            }
            batch.samples.push(s);
            if batch.samples.len() == batch_len {
                let full = std::mem::replace(
                    &mut batch,
                    Batch {
                        start_time: 0.0,
                        sample_period: batch_every as f64 * h,
                        samples: Vec::with_capacity(batch_len),
                    },
                );
                if !send(Output::Batch(full), factor, &mut dropped) {
                    return;
                }
            }
        }
        if to_batch == 0 {
            to_batch = batch_every;
        }
        if to_publish == 0 {
            to_publish = publish_every;
            pacing.wait_for(
                s.time,
                Duration::from_secs_f64(publish_every as f64 * h / factor.max(1e-9)),
            );
            if !send(
                Output::State {
                    sample: s,
                    clock: params.node.publish_clock,
                },
                factor,
                &mut dropped,
            ) {
                return;
            }
            let since = last_stats.0.elapsed();
            if since.as_secs_f64() * params.node.stats_rate >= 1.0 {
                let stats = SimulationStats {
                    header: Header {
                        stamp: Time::from_seconds(s.time),
                        frame_id: "disc".into(),
                    },
                    simulated_time: s.time,
                    wall_time: start.elapsed().as_secs_f64(),
                    real_time_factor: (s.time - last_stats.1) / since.as_secs_f64(),
                    target_real_time_factor: factor,
                    steps: n,
                    transitions: sim.transition_counts().total(),
                    overruns: pacing.overruns,
                    dropped_samples: dropped,
                    keeping_up: pacing.overruns == last_stats.2 && dropped == last_stats.3,
                };
                if !stats.keeping_up {
                    let text = format!(
                        "not keeping up: {} late publication instants and {} dropped samples in the last {:.1} s (real_time_factor {factor})",
                        pacing.overruns - last_stats.2,
                        dropped - last_stats.3,
                        since.as_secs_f64()
                    );
                    let _ = send(Output::Log(true, text), factor, &mut dropped);
                }
                last_stats = (Instant::now(), s.time, pacing.overruns, dropped);
                if !send(Output::Stats(stats), factor, &mut dropped) {
                    return;
                }
            }
        }
    }
}
