//! What the bladed disc's figures need of a run, gathered as it goes: each blade's envelope
//! (its peak |y1| per window of steps, damped and undamped) and the last samples of the run
//! (the travelling wave across the blades and each damper's hysteresis loops).
//!
//! Pure: a [`Sink`] of the disc's samples, holding a bounded amount whatever the run's length.

use crate::integrator::{DiscSample, DiscSimulation};
use crate::session::{Sink, SinkError};
use std::collections::VecDeque;

/// One window of the envelope: its end and each blade's peaks inside it.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopePoint {
    /// Time at the window's end (s).
    pub time: f64,
    /// Peak |y1_j| of each blade in the window (m).
    pub damped: Vec<f64>,
    /// Peak |y1_j| of each blade of the undamped disc (m) (NaN without baseline).
    pub undamped: Vec<f64>,
}

/// The envelope and the tail of a disc's run.
#[derive(Debug, Clone)]
pub struct DiscTrace {
    window: u64,
    /// The first step the tail keeps (`steps - tail_len`).
    tail_from: u64,
    current: Option<EnvelopePoint>,
    /// The envelope, window by window.
    pub envelope: Vec<EnvelopePoint>,
    tail: VecDeque<DiscSample>,
    tail_len: usize,
}

impl DiscTrace {
    /// For a run of `steps` steps: an envelope of about `points` windows, and the last
    /// `tail_len` samples kept (from step `steps - tail_len` on).
    pub fn new(steps: u64, points: usize, tail_len: usize) -> Self {
        Self {
            window: (steps / points.max(1) as u64).max(1),
            tail_from: steps.saturating_sub(tail_len as u64),
            current: None,
            envelope: Vec::with_capacity(points + 2),
            tail: VecDeque::with_capacity(tail_len + 1),
            tail_len: tail_len.max(1),
        }
    }

    /// The last samples of the run, oldest first.
    pub fn tail(&self) -> impl ExactSizeIterator<Item = &DiscSample> {
        self.tail.iter()
    }

    /// The envelope with the window in progress closed (what the figures plot).
    pub fn closed_envelope(&self) -> Vec<EnvelopePoint> {
        let mut e = self.envelope.clone();
        e.extend(self.current.clone());
        e
    }
}

impl Sink<DiscSimulation> for DiscTrace {
    fn sample(&mut self, step: u64, s: &DiscSample) -> Result<(), SinkError> {
        let n = s.sectors.len();
        let point = self.current.get_or_insert_with(|| EnvelopePoint {
            time: s.time,
            damped: vec![0.0; n],
            undamped: vec![0.0; n],
        });
        point.time = s.time;
        for (j, b) in s.sectors.iter().enumerate() {
            point.damped[j] = point.damped[j].max(b.y1.abs());
            point.undamped[j] = if b.undamped_y1.is_finite() {
                point.undamped[j].max(b.undamped_y1.abs())
            } else {
                f64::NAN
            };
        }
        if step.is_multiple_of(self.window)
            && let Some(p) = self.current.take()
        {
            self.envelope.push(p);
        }
        // Only the run's end is kept: a run stopped early keeps what it reached of it.
        if step >= self.tail_from {
            if self.tail.len() == self.tail_len {
                self.tail.pop_front();
            }
            self.tail.push_back(s.clone());
        }
        Ok(())
    }
}
