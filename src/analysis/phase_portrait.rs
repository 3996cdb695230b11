//! The phase portrait of the steady state, y1 against ẏ1 (paper Fig. 5a and 7a), and the check
//! that the steady motion has the excitation's period T and no shorter one.
//!
//! Periodicity residual at shift τ: `ρ(τ) = rms(y(t) − y(t − τ)) / rms(y)` over the last periods
//! (cubic interpolation for shifts that are not whole samples). A motion of period T has
//! `ρ(T) ≈ 0`; T is its *minimum* period if also `ρ(T/2)` and `ρ(T/3)` are far from 0 (an
//! odd-harmonic motion has `ρ(T/2) = 2`). Subharmonics, beating or chaos show as `ρ(T) > 0`.

use super::AnalysisError;
use super::record::{Record, interpolate_cubic};

/// Periodicity residuals (-) of a steady signal (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Periodicity {
    /// ρ(T).
    pub at_period: f64,
    /// ρ(T/2).
    pub at_half_period: f64,
    /// ρ(T/3).
    pub at_third_period: f64,
    /// ρ(2T), which a period-doubled motion would need to make small.
    pub at_double_period: f64,
    /// Whole periods compared.
    pub periods: usize,
}

impl Periodicity {
    /// Residuals of `y` sampled every `interval` (s), over the last `periods` periods before the
    /// end (needing `periods + 2` periods of samples).
    pub fn new(
        y: &[f64],
        interval: f64,
        period: f64,
        periods: usize,
    ) -> Result<Self, AnalysisError> {
        let per = period / interval;
        let m = (periods as f64 * per).round() as usize;
        let needed = m + (2.0 * per).ceil() as usize + 2;
        if y.len() < needed {
            return Err(AnalysisError::RecordTooShort {
                signal: "y1",
                samples: y.len(),
                needed,
            });
        }
        let first = y.len() - m;
        let rho = |shift: f64| {
            let (mut num, mut den) = (0.0, 0.0);
            for i in first..y.len() {
                let d = y[i] - interpolate_cubic(y, i as f64 - shift);
                num += d * d;
                den += y[i] * y[i];
            }
            if den > 0.0 { (num / den).sqrt() } else { 0.0 }
        };
        Ok(Self {
            at_period: rho(per),
            at_half_period: rho(per / 2.0),
            at_third_period: rho(per / 3.0),
            at_double_period: rho(2.0 * per),
            periods,
        })
    }

    /// Whether the motion has period T and no shorter one: ρ(T) < `tolerance` while ρ(T/2) and
    /// ρ(T/3) exceed 10 × `tolerance`.
    pub fn minimum_period_is_t(&self, tolerance: f64) -> bool {
        self.at_period < tolerance
            && self.at_half_period > 10.0 * tolerance
            && self.at_third_period > 10.0 * tolerance
    }
}

/// The steady trajectory in the (y1, ẏ1) plane.
#[derive(Debug, Clone, PartialEq)]
pub struct PhasePortrait {
    /// Start time of the trajectory (s).
    pub start_time: f64,
    /// y1 (m).
    pub displacement: Vec<f64>,
    /// ẏ1 (m/s).
    pub velocity: Vec<f64>,
    /// Periodicity of y1 over the steady part.
    pub periodicity: Periodicity,
}

impl PhasePortrait {
    /// The last `periods` periods of `record` that lie after `from` (s, usually t0), with the
    /// periodicity check over the same span.
    pub fn new(
        record: &Record,
        period: f64,
        from: f64,
        periods: usize,
    ) -> Result<Self, AnalysisError> {
        let v1 = record.require(&record.v1, "v1")?;
        let available = record.end_time() - from;
        let fit = ((available / period).floor() as usize).saturating_sub(2);
        let periods = periods.min(fit);
        if periods == 0 {
            return Err(AnalysisError::SteadyPartTooShort {
                what: "a phase portrait",
                needed: 3.0 * period,
                available,
            });
        }
        let m = (periods as f64 * period / record.interval).round() as usize + 1;
        let first = record.len() - m.min(record.len());
        Ok(Self {
            start_time: record.time(first),
            displacement: record.y1[first..].to_vec(),
            velocity: v1[first..].to_vec(),
            periodicity: Periodicity::new(&record.y1, record.interval, period, periods)?,
        })
    }
}
