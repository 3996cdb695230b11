//! One run of the core, pushed into sinks: the step loop of every shell.
//!
//! A [`Session`] owns the [`Simulation`] and advances it; what a step produces (its sample and
//! the transitions located inside it) goes into a [`Sink`]. The CSV writer, the summary, the
//! analysis record and the node's outputs are sinks; a tuple of sinks is a sink, so one run
//! feeds several (`(summary, Every::new(n, csv))`). The vocabulary of a run's history (its
//! [`Event`]s) and the [`Batcher`] of lossless streams live here too, so that a recording is
//! read back (`crate::bag`) without the node.
//!
//! Pure: no ROS, files, threads or clocks; a sink does its own I/O.

mod batch;
mod columns;
mod event;

pub use batch::{Batch, Batcher};
pub use columns::{BLADE_COLUMNS, Column, ColumnValue, DISC_COLUMNS, SECTOR_COLUMNS, SectorRow};
pub use event::{Event, EventKind, History, MAX_HISTORY, apply_physics};

use crate::config::Parameters;
use crate::integrator::{
    DiscSample, DiscSimulation, DiscTransition, Divergence, Sample, Simulation, TransitionEvent,
};
use std::path::PathBuf;
use thiserror::Error;

/// What a session steps: a system of the core advanced one fixed step at a time, whose steps
/// produce samples and whose located transitions are events. The paper's blade
/// ([`Simulation`]) is one; a second system plugs into the same session, sinks and shells by
/// implementing this.
pub trait System {
    /// The state at one instant, as a step returns it.
    type Sample: Timed + 'static;
    /// A transition located inside a step.
    type Event;
    /// Advances one step and returns the sample at its end.
    fn step(&mut self) -> Self::Sample;
    /// The sample at the current time.
    fn sample(&self) -> Self::Sample;
    /// Steps taken.
    fn steps(&self) -> u64;
    /// Current time (s).
    fn time(&self) -> f64;
    /// The first quantity of the state that is no longer finite, if any.
    fn divergence(&self) -> Option<Divergence>;
    /// The transitions located inside the last step, in time order.
    fn step_events(&self) -> impl Iterator<Item = &Self::Event>;
    /// The sample's columns, in the order of a time-series file.
    const COLUMNS: &'static [Column<Self::Sample>];
}

/// A system's sample: the simulated time it is at (a batch is stamped with its first).
pub trait Timed: Clone {
    /// Simulated time t (s).
    fn time(&self) -> f64;
}

impl Timed for Sample {
    #[inline(always)]
    fn time(&self) -> f64 {
        self.time
    }
}

impl Timed for DiscSample {
    #[inline(always)]
    fn time(&self) -> f64 {
        self.time
    }
}

/// The paper's blade and damper, with the undamped baseline.
impl System for Simulation {
    type Sample = Sample;
    type Event = TransitionEvent;
    const COLUMNS: &'static [Column<Sample>] = BLADE_COLUMNS;
    #[inline(always)]
    fn step(&mut self) -> Sample {
        Simulation::step(self)
    }
    #[inline(always)]
    fn sample(&self) -> Sample {
        Simulation::sample(self)
    }
    #[inline(always)]
    fn steps(&self) -> u64 {
        Simulation::steps(self)
    }
    #[inline(always)]
    fn time(&self) -> f64 {
        Simulation::time(self)
    }
    #[inline(always)]
    fn divergence(&self) -> Option<Divergence> {
        Simulation::divergence(self)
    }
    #[inline(always)]
    fn step_events(&self) -> impl Iterator<Item = &TransitionEvent> {
        Simulation::step_events(self)
    }
}

/// The bladed disc: N sectors, each damper between two neighbouring blades, with the
/// undamped disc.
impl System for DiscSimulation {
    type Sample = DiscSample;
    type Event = DiscTransition;
    const COLUMNS: &'static [Column<DiscSample>] = DISC_COLUMNS;
    fn step(&mut self) -> DiscSample {
        DiscSimulation::step(self)
    }
    fn sample(&self) -> DiscSample {
        DiscSimulation::sample(self)
    }
    fn steps(&self) -> u64 {
        DiscSimulation::steps(self)
    }
    fn time(&self) -> f64 {
        DiscSimulation::time(self)
    }
    fn divergence(&self) -> Option<Divergence> {
        DiscSimulation::divergence(self)
    }
    fn step_events(&self) -> impl Iterator<Item = &DiscTransition> {
        DiscSimulation::step_events(self)
    }
}

/// A system a shell drives while it runs (the node): made from the parameters, commanded in
/// disc speed, excitation and live parameters, as its events record.
pub trait Driven: System + Sized {
    /// At t = 0, at rest, with `p`'s model, drive, integrator and baseline.
    fn of_parameters(p: &Parameters) -> Self;
    /// Commands the disc from its current state to `target` (rad/s) over `ramp_time` (s).
    fn command_disc_speed(&mut self, target: f64, ramp_time: f64);
    /// Takes the excitation of `p` from the next step on (a commanded excitation, already in
    /// `p`).
    fn take_excitation(&mut self, p: &Parameters);
    /// Applies the physics of parameter set `next` to the system running with `current`, as
    /// the node does at a parameter set (and a replay of its events must); true if anything
    /// changed.
    fn apply_physics(&mut self, current: &Parameters, next: &Parameters) -> bool;
}

impl Driven for Simulation {
    fn of_parameters(p: &Parameters) -> Self {
        Session::new(p).system
    }
    fn command_disc_speed(&mut self, target: f64, ramp_time: f64) {
        Simulation::command_disc_speed(self, target, ramp_time);
    }
    fn take_excitation(&mut self, p: &Parameters) {
        self.set_excitation(p.excitation());
    }
    fn apply_physics(&mut self, current: &Parameters, next: &Parameters) -> bool {
        apply_physics(self, current, next)
    }
}

impl Driven for DiscSimulation {
    fn of_parameters(p: &Parameters) -> Self {
        Session::disc(p).system
    }
    fn command_disc_speed(&mut self, target: f64, ramp_time: f64) {
        DiscSimulation::command_disc_speed(self, target, ramp_time);
    }
    fn take_excitation(&mut self, p: &Parameters) {
        self.set_excitation(p.excitation());
        let n = p.nodal_diameter().unwrap_or(0);
        if n % self.blades() != self.nodal_diameter() {
            self.set_disc(p.bladed_disc(), n);
        }
    }
    /// The disc's model (sector, coupling, blade stiffnesses, nodal diameter) and excitation;
    /// `disc.blades` is fixed while it runs (read-only on the node), and a `next` of another
    /// number of blades changes nothing of the disc.
    fn apply_physics(&mut self, current: &Parameters, next: &Parameters) -> bool {
        let model = next.bladed_disc() != current.bladed_disc()
            || next.nodal_diameter() != current.nodal_diameter();
        let excitation = next.excitation() != current.excitation();
        let model = model && self.set_disc(next.bladed_disc(), next.nodal_diameter().unwrap_or(0));
        if excitation {
            self.set_excitation(next.excitation());
        }
        model || excitation
    }
}

/// Where a run's outputs go, with a lifecycle: samples and transitions while the run goes,
/// then [`finish`](Sink::finish) when it went well (commit: flush, rename into place) or
/// [`abandon`](Sink::abandon) when it did not (roll back: leave nothing behind).
/// [`Session::run_to_end`] calls the one that applies, so a shell writes neither by hand.
pub trait Sink<Y: System = Simulation> {
    /// The sample after `step` steps (0: the initial state).
    fn sample(&mut self, step: u64, sample: &Y::Sample) -> Result<(), SinkError>;
    /// A transition located inside the step whose sample comes next.
    fn transition(&mut self, _event: &Y::Event) {}
    /// The run is over and whole: commit what was written. A sink that holds nothing to
    /// commit has nothing to do; after it, the sink takes no more.
    fn finish(&mut self) -> Result<(), SinkError> {
        Ok(())
    }
    /// The run failed or was stopped, or a later sink of it could not commit: drop what was
    /// written (a partial file is removed, and a file this sink committed too).
    fn abandon(&mut self) {}
}

/// Why a sink could not take more or could not commit what it holds; the run ends with it.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SinkError {
    /// Writing, flushing or renaming a file failed (a full disk, a removed directory).
    #[error("{}: {reason}", file.display())]
    File {
        /// The file (its `.part` while it is written).
        file: PathBuf,
        /// What the system said.
        reason: String,
    },
    /// The sink refused for a reason of its own (a stop signal, a limit).
    #[error("{0}")]
    Refused(String),
}

impl SinkError {
    /// A file's write failed: `file` and the system's reason.
    pub fn file(file: impl Into<PathBuf>, reason: impl std::fmt::Display) -> Self {
        Self::File {
            file: file.into(),
            reason: reason.to_string(),
        }
    }
}

impl<Y: System, S: Sink<Y> + ?Sized> Sink<Y> for &mut S {
    #[inline(always)]
    fn sample(&mut self, step: u64, sample: &Y::Sample) -> Result<(), SinkError> {
        (**self).sample(step, sample)
    }
    #[inline(always)]
    fn transition(&mut self, event: &Y::Event) {
        (**self).transition(event)
    }
    fn finish(&mut self) -> Result<(), SinkError> {
        (**self).finish()
    }
    fn abandon(&mut self) {
        (**self).abandon()
    }
}

/// No sink, or one: `--out` not given is `None`.
impl<Y: System, S: Sink<Y>> Sink<Y> for Option<S> {
    #[inline(always)]
    fn sample(&mut self, step: u64, sample: &Y::Sample) -> Result<(), SinkError> {
        match self {
            Some(s) => s.sample(step, sample),
            None => Ok(()),
        }
    }
    #[inline(always)]
    fn transition(&mut self, event: &Y::Event) {
        if let Some(s) = self {
            s.transition(event)
        }
    }
    fn finish(&mut self) -> Result<(), SinkError> {
        self.as_mut().map_or(Ok(()), |s| s.finish())
    }
    fn abandon(&mut self) {
        if let Some(s) = self {
            s.abandon()
        }
    }
}

/// Two sinks fed by one run (the first first). Finishing finishes the first, then the second;
/// when the first fails, the second is abandoned.
impl<Y: System, A: Sink<Y>, B: Sink<Y>> Sink<Y> for (A, B) {
    #[inline(always)]
    fn sample(&mut self, step: u64, sample: &Y::Sample) -> Result<(), SinkError> {
        self.0.sample(step, sample)?;
        self.1.sample(step, sample)
    }
    #[inline(always)]
    fn transition(&mut self, event: &Y::Event) {
        self.0.transition(event);
        self.1.transition(event);
    }
    fn finish(&mut self) -> Result<(), SinkError> {
        if let Err(e) = self.0.finish() {
            self.1.abandon();
            return Err(e);
        }
        self.1.finish()
    }
    fn abandon(&mut self) {
        self.0.abandon();
        self.1.abandon();
    }
}

/// Every `n`-th step of a run into `inner` (steps 0, n, 2n, ...: `integration.output_every`);
/// every transition.
#[derive(Debug)]
pub struct Every<S> {
    n: u64,
    /// The sink fed.
    pub inner: S,
}

impl<S> Every<S> {
    /// Every `n`-th step (`n` at least 1) into `inner`.
    pub fn new(n: u64, inner: S) -> Self {
        Self { n: n.max(1), inner }
    }
}

impl<Y: System, S: Sink<Y>> Sink<Y> for Every<S> {
    #[inline(always)]
    fn sample(&mut self, step: u64, sample: &Y::Sample) -> Result<(), SinkError> {
        if step.is_multiple_of(self.n) {
            self.inner.sample(step, sample)
        } else {
            Ok(())
        }
    }
    #[inline(always)]
    fn transition(&mut self, event: &Y::Event) {
        self.inner.transition(event)
    }
    fn finish(&mut self) -> Result<(), SinkError> {
        self.inner.finish()
    }
    fn abandon(&mut self) {
        self.inner.abandon()
    }
}

/// Why a run ended before its steps were done.
#[derive(Debug, Error)]
pub enum SessionError {
    /// The state became non-finite; nothing after it is meaningful.
    #[error("{0}")]
    Diverged(Divergence),
    /// A sink failed.
    #[error("{0}")]
    Sink(#[from] SinkError),
}

/// Steps between two calls of a run's progress callback.
pub const PROGRESS_EVERY: u64 = 16_384;

/// A system and the one loop that advances it.
#[derive(Debug, Clone)]
pub struct Session<Y = Simulation> {
    system: Y,
}

impl Session {
    /// At t = 0, at rest, with `p`'s model, drive, integrator and baseline.
    pub fn new(p: &Parameters) -> Self {
        Self {
            system: Simulation::new(p.model(), p.drive(), p.integration())
                .with_baseline(p.simulation.baseline),
        }
    }

    /// With the undamped baseline on or off whatever the parameters say (a replay needs it).
    pub fn with_baseline(mut self, on: bool) -> Self {
        self.system = self.system.with_baseline(on);
        self
    }
}

impl Session<DiscSimulation> {
    /// The bladed disc of `p` at t = 0 at rest: [`Parameters::bladed_disc`], forced in
    /// [`Parameters::nodal_diameter`] (0 where that has none: validation refuses it on a disc),
    /// with `p`'s drive, integrator and baseline.
    pub fn disc(p: &Parameters) -> Self {
        Self {
            system: DiscSimulation::new(
                p.bladed_disc(),
                p.nodal_diameter().unwrap_or(0),
                p.drive(),
                p.integration(),
            )
            .with_baseline(p.simulation.baseline),
        }
    }
}

impl<Y: System> Session<Y> {
    /// Around a system built otherwise (a state to continue from, a step that divides an
    /// excitation period: the forced response's steady points).
    pub fn from_system(system: Y) -> Self {
        Self { system }
    }

    /// The system.
    pub fn system(&self) -> &Y {
        &self.system
    }

    /// The system, to command (speed, excitation, model).
    pub fn system_mut(&mut self) -> &mut Y {
        &mut self.system
    }

    /// One step alone, for a shell that fans its outputs out itself (the node, a replay): its
    /// sample, or the divergence that ends the run (the transitions of the step are in
    /// `system().step_events()`).
    #[inline(always)]
    pub fn advance(&mut self) -> Result<Y::Sample, Divergence> {
        let s = self.system.step();
        match self.system.divergence() {
            None => Ok(s),
            Some(d) => Err(d),
        }
    }

    /// One step: its transitions, then its sample, into `sink`; a state that became
    /// non-finite goes nowhere and ends the run.
    #[inline(always)]
    pub fn step(&mut self, sink: &mut impl Sink<Y>) -> Result<Y::Sample, SessionError> {
        let s = self.system.step();
        self.deliver(sink, &s)?;
        Ok(s)
    }

    /// The divergence check, then the step's transitions and its sample `s` into `sink`. The
    /// sample is read where the step wrote it: moved through a `Result`, its fields written
    /// 8 bytes at a time were copied 16 at a time, which misses the store-to-load forwarding
    /// and stalled a sixth of a step (in a profile).
    #[inline(always)]
    fn deliver(&mut self, sink: &mut impl Sink<Y>, s: &Y::Sample) -> Result<(), SessionError> {
        if let Some(d) = self.system.divergence() {
            return Err(SessionError::Diverged(d));
        }
        for e in self.system.step_events() {
            sink.transition(e);
        }
        sink.sample(self.system.steps(), s)?;
        Ok(())
    }

    /// The current sample (the initial state of a new session), then `steps` steps, into
    /// `sink`; `progress(done)` every [`PROGRESS_EVERY`] steps. The sink is neither finished
    /// nor abandoned: [`run_to_end`](Self::run_to_end) does that.
    pub fn run(
        &mut self,
        steps: u64,
        sink: &mut impl Sink<Y>,
        mut progress: impl FnMut(u64),
    ) -> Result<(), SessionError> {
        sink.sample(self.system.steps(), &self.system.sample())?;
        for i in 1..=steps {
            let s = self.system.step();
            self.deliver(sink, &s)?;
            if i % PROGRESS_EVERY == 0 {
                progress(i);
            }
        }
        Ok(())
    }

    /// [`run`](Self::run), then the sink's lifecycle: finished when the run went well
    /// (what it wrote committed), abandoned when it did not or the commit failed (nothing
    /// left behind).
    pub fn run_to_end(
        &mut self,
        steps: u64,
        sink: &mut impl Sink<Y>,
        progress: impl FnMut(u64),
    ) -> Result<(), SessionError> {
        let run = self
            .run(steps, sink, progress)
            .and_then(|()| sink.finish().map_err(SessionError::Sink));
        if run.is_err() {
            sink.abandon();
        }
        run
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::ParameterSet;

    #[derive(Default)]
    struct Count {
        samples: Vec<u64>,
        transitions: usize,
    }

    impl Sink for Count {
        fn sample(&mut self, step: u64, _: &Sample) -> Result<(), SinkError> {
            self.samples.push(step);
            Ok(())
        }
        fn transition(&mut self, _: &TransitionEvent) {
            self.transitions += 1;
        }
    }

    #[test]
    fn one_run_feeds_every_sink_the_same_steps_and_transitions() {
        let p = Parameters::default();
        let mut session = Session::new(&p);
        let (mut all, mut thinned) = (Count::default(), Every::new(10, Count::default()));
        let mut both = (&mut all, &mut thinned);
        session.run(2000, &mut both, |_| {}).unwrap();
        assert_eq!(all.samples, (0..=2000).collect::<Vec<_>>());
        assert_eq!(
            thinned.inner.samples,
            (0..=200).map(|i| i * 10).collect::<Vec<_>>()
        );
        let located = session.system().transition_counts().total() as usize;
        assert_eq!(all.transitions, located);
        assert_eq!(thinned.inner.transitions, located);
    }

    #[test]
    fn a_diverging_run_ends_with_the_time_and_nothing_non_finite_reaches_a_sink() {
        let p = Parameters::default()
            .with_values([("blade.damping", &crate::config::Value::Double(1e9))])
            .unwrap();
        let mut session = Session::new(&p);
        struct Finite;
        impl Sink for Finite {
            fn sample(&mut self, _: u64, s: &Sample) -> Result<(), SinkError> {
                assert!(s.y1.is_finite() && s.v1.is_finite());
                Ok(())
            }
        }
        let Err(SessionError::Diverged(d)) = session.run(1000, &mut Finite, |_| {}) else {
            panic!("no divergence")
        };
        assert!(d.time > 0.0 && d.time < 1000.0 * p.integration.step, "{d}");
        assert!(!d.value.is_finite());
    }

    /// A sink that commits or refuses to, and records its lifecycle.
    struct Lifecycle {
        fails: bool,
        calls: Vec<&'static str>,
    }

    impl Sink for Lifecycle {
        fn sample(&mut self, _: u64, _: &Sample) -> Result<(), SinkError> {
            Ok(())
        }
        fn finish(&mut self) -> Result<(), SinkError> {
            self.calls.push("finish");
            if self.fails {
                Err(SinkError::Refused("full".into()))
            } else {
                Ok(())
            }
        }
        fn abandon(&mut self) {
            self.calls.push("abandon");
        }
    }

    #[test]
    fn run_to_end_commits_every_sink_or_rolls_every_one_back() {
        let p = Parameters::default();
        let sink = |fails| Lifecycle {
            fails,
            calls: Vec::new(),
        };
        let mut ok = (sink(false), sink(false));
        Session::new(&p).run_to_end(10, &mut ok, |_| {}).unwrap();
        assert_eq!((ok.0.calls, ok.1.calls), (vec!["finish"], vec!["finish"]));
        // The second cannot commit: the first, committed already, is rolled back too.
        let mut late = (sink(false), sink(true));
        let e = Session::new(&p)
            .run_to_end(10, &mut late, |_| {})
            .unwrap_err();
        assert_eq!(e.to_string(), "full");
        assert_eq!(late.0.calls, ["finish", "abandon"]);
        assert_eq!(late.1.calls, ["finish", "abandon"]);
        // The first cannot: the second is never committed.
        let mut early = (sink(true), sink(false));
        assert!(Session::new(&p).run_to_end(10, &mut early, |_| {}).is_err());
        assert_eq!(early.0.calls, ["finish", "abandon"]);
        assert_eq!(early.1.calls, ["abandon", "abandon"]);
    }

    #[test]
    fn a_failing_sink_ends_the_run() {
        struct Full(u64);
        impl Sink for Full {
            fn sample(&mut self, step: u64, _: &Sample) -> Result<(), SinkError> {
                self.0 = step;
                if step == 7 {
                    return Err(SinkError::Refused("disk full".into()));
                }
                Ok(())
            }
        }
        let mut session = Session::new(&Parameters::default());
        let mut sink = Full(0);
        let e = session.run(100, &mut sink, |_| {}).unwrap_err();
        assert!(matches!(e, SessionError::Sink(_)) && e.to_string() == "disk full");
        assert_eq!((sink.0, session.system().steps()), (7, 7));
        // A failure on the initial sample: no step is taken.
        let mut session = Session::new(&Parameters::default());
        struct Refuses;
        impl Sink for Refuses {
            fn sample(&mut self, _: u64, _: &Sample) -> Result<(), SinkError> {
                Err(SinkError::Refused("read-only".into()))
            }
        }
        assert!(session.run(100, &mut Refuses, |_| {}).is_err());
        assert_eq!(session.system().steps(), 0);
    }
}
