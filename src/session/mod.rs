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
mod event;

pub use batch::{Batch, Batcher};
pub use event::{Event, EventKind, History, MAX_HISTORY, apply_physics};

use crate::config::Parameters;
use crate::integrator::{Divergence, Sample, Simulation, TransitionEvent};
use thiserror::Error;

/// Where a run's outputs go.
pub trait Sink {
    /// The sample after `step` steps (0: the initial state).
    fn sample(&mut self, step: u64, sample: &Sample) -> Result<(), SinkError>;
    /// A transition located inside the step whose sample comes next.
    fn transition(&mut self, _event: &TransitionEvent) {}
}

/// A sink that cannot take more (a write failed); the run ends with it.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{0}")]
pub struct SinkError(pub String);

impl<S: Sink + ?Sized> Sink for &mut S {
    #[inline(always)]
    fn sample(&mut self, step: u64, sample: &Sample) -> Result<(), SinkError> {
        (**self).sample(step, sample)
    }
    #[inline(always)]
    fn transition(&mut self, event: &TransitionEvent) {
        (**self).transition(event)
    }
}

/// No sink, or one: `--out` not given is `None`.
impl<S: Sink> Sink for Option<S> {
    #[inline(always)]
    fn sample(&mut self, step: u64, sample: &Sample) -> Result<(), SinkError> {
        match self {
            Some(s) => s.sample(step, sample),
            None => Ok(()),
        }
    }
    #[inline(always)]
    fn transition(&mut self, event: &TransitionEvent) {
        if let Some(s) = self {
            s.transition(event)
        }
    }
}

/// Two sinks fed by one run (the first first).
impl<A: Sink, B: Sink> Sink for (A, B) {
    #[inline(always)]
    fn sample(&mut self, step: u64, sample: &Sample) -> Result<(), SinkError> {
        self.0.sample(step, sample)?;
        self.1.sample(step, sample)
    }
    #[inline(always)]
    fn transition(&mut self, event: &TransitionEvent) {
        self.0.transition(event);
        self.1.transition(event);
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

impl<S: Sink> Sink for Every<S> {
    #[inline(always)]
    fn sample(&mut self, step: u64, sample: &Sample) -> Result<(), SinkError> {
        if step.is_multiple_of(self.n) {
            self.inner.sample(step, sample)
        } else {
            Ok(())
        }
    }
    #[inline(always)]
    fn transition(&mut self, event: &TransitionEvent) {
        self.inner.transition(event)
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

/// A simulation and the one loop that advances it.
#[derive(Debug, Clone)]
pub struct Session {
    sim: Simulation,
}

impl Session {
    /// At t = 0, at rest, with `p`'s model, drive, integrator and baseline.
    pub fn new(p: &Parameters) -> Self {
        Self {
            sim: Simulation::new(p.model(), p.drive(), p.integration())
                .with_baseline(p.simulation.baseline),
        }
    }

    /// Around a simulation built otherwise (a state to continue from, a step that divides an
    /// excitation period: the forced response's steady points).
    pub fn from_simulation(sim: Simulation) -> Self {
        Self { sim }
    }

    /// With the undamped baseline on or off whatever the parameters say (a replay needs it).
    pub fn with_baseline(mut self, on: bool) -> Self {
        self.sim = self.sim.with_baseline(on);
        self
    }

    /// The simulation.
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// The simulation, to command (speed, excitation, model).
    pub fn simulation_mut(&mut self) -> &mut Simulation {
        &mut self.sim
    }

    /// One step alone, for a shell that fans its outputs out itself (the node, a replay): its
    /// sample, or the divergence that ends the run (the transitions of the step are in
    /// `simulation().step_events()`).
    #[inline(always)]
    pub fn advance(&mut self) -> Result<Sample, Divergence> {
        let s = self.sim.step();
        match self.sim.divergence() {
            None => Ok(s),
            Some(d) => Err(d),
        }
    }

    /// One step: its transitions, then its sample, into `sink`; a state that became
    /// non-finite goes nowhere and ends the run.
    #[inline(always)]
    pub fn step(&mut self, sink: &mut impl Sink) -> Result<Sample, SessionError> {
        let s = self.advance().map_err(SessionError::Diverged)?;
        for e in self.sim.step_events() {
            sink.transition(e);
        }
        sink.sample(self.sim.steps(), &s)?;
        Ok(s)
    }

    /// The current sample (the initial state of a new session), then `steps` steps, into
    /// `sink`; `progress(done)` every [`PROGRESS_EVERY`] steps.
    pub fn run(
        &mut self,
        steps: u64,
        sink: &mut impl Sink,
        mut progress: impl FnMut(u64),
    ) -> Result<(), SessionError> {
        sink.sample(self.sim.steps(), &self.sim.sample())?;
        for i in 1..=steps {
            self.step(sink)?;
            if i % PROGRESS_EVERY == 0 {
                progress(i);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let located = session.simulation().transition_counts().total() as usize;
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

    #[test]
    fn a_failing_sink_ends_the_run() {
        struct Full(u64);
        impl Sink for Full {
            fn sample(&mut self, step: u64, _: &Sample) -> Result<(), SinkError> {
                self.0 = step;
                if step == 7 {
                    return Err(SinkError("disk full".into()));
                }
                Ok(())
            }
        }
        let mut session = Session::new(&Parameters::default());
        let mut sink = Full(0);
        let e = session.run(100, &mut sink, |_| {}).unwrap_err();
        assert!(matches!(e, SessionError::Sink(_)) && e.to_string() == "disk full");
        assert_eq!((sink.0, session.simulation().steps()), (7, 7));
        // A failure on the initial sample: no step is taken.
        let mut session = Session::new(&Parameters::default());
        struct Refuses;
        impl Sink for Refuses {
            fn sample(&mut self, _: u64, _: &Sample) -> Result<(), SinkError> {
                Err(SinkError("read-only".into()))
            }
        }
        assert!(session.run(100, &mut Refuses, |_| {}).is_err());
        assert_eq!(session.simulation().steps(), 0);
    }
}
