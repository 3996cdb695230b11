//! Lossless streams: every `every`-th sample of a run, grouped into batches (the node's
//! `state_batch`, and a recording of every step).

use super::{System, Timed};
use crate::integrator::Sample;

/// Samples of one batch period (of the paper's blade unless said: `Batch<DiscSample>`).
#[derive(Debug, Clone, PartialEq)]
pub struct Batch<S = Sample> {
    /// Simulated time of the first sample (s).
    pub start_time: f64,
    /// Time between samples (s).
    pub sample_period: f64,
    /// The samples.
    pub samples: Vec<S>,
}

impl<S> Default for Batch<S> {
    fn default() -> Self {
        Self {
            start_time: 0.0,
            sample_period: 0.0,
            samples: Vec::new(),
        }
    }
}

/// Collects every `every`-th sample into batches of `len`.
#[derive(Debug)]
pub struct Batcher<S = Sample> {
    every: u64,
    countdown: u64,
    len: usize,
    period: f64,
    current: Batch<S>,
}

impl<S: Timed> Batcher<S> {
    /// Starting after `steps` steps, on the grid of whole multiples of `every` steps.
    pub fn new(every: u64, len: usize, h: f64, steps: u64) -> Self {
        Self {
            every,
            countdown: every - steps % every,
            len,
            period: every as f64 * h,
            current: Batch {
                start_time: 0.0,
                sample_period: every as f64 * h,
                samples: Vec::with_capacity(len),
            },
        }
    }

    /// Takes the sample of one step; a batch when it is full.
    #[inline(always)]
    pub fn push(&mut self, s: &S) -> Option<Batch<S>> {
        self.countdown -= 1;
        if self.countdown != 0 {
            return None;
        }
        self.countdown = self.every;
        if self.current.samples.is_empty() {
            self.current.start_time = s.time();
        }
        self.current.samples.push(s.clone());
        (self.current.samples.len() == self.len).then(|| self.take())
    }

    /// A batcher starting at `sim`'s current step, holding its current sample first when that
    /// is on the grid: every sample from t = 0 (or a reset) on, the initial state included.
    pub fn starting_at<Y: System<Sample = S>>(every: u64, len: usize, h: f64, sim: &Y) -> Self {
        let mut b = Self::new(every, len, h, sim.steps());
        if sim.steps().is_multiple_of(every) {
            let s = sim.sample();
            b.current.start_time = s.time();
            b.current.samples.push(s);
        }
        b
    }

    /// The batch so far, possibly empty (left in place).
    pub fn current(&self) -> &Batch<S> {
        &self.current
    }

    /// The batch so far, possibly empty, leaving a new one.
    pub fn take(&mut self) -> Batch<S> {
        std::mem::replace(
            &mut self.current,
            Batch {
                start_time: 0.0,
                sample_period: self.period,
                samples: Vec::with_capacity(self.len),
            },
        )
    }
}
