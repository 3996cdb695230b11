//! The steady response of one run, as the paper shows it in Fig. 5–8: the hysteresis loop and
//! the phase portrait over the steady state, and the spectra of y1 and f1 with their harmonic
//! content. Gathers [`super::hysteresis`], [`super::phase_portrait`] and [`super::spectrum`]
//! for a full [`Record`] and its t0.

use super::AnalysisError;
use super::hysteresis::HysteresisLoop;
use super::phase_portrait::PhasePortrait;
use super::record::Record;
use super::spectrum::{HarmonicContent, Spectrum};
use super::steady_state::Signal;

/// Harmonic orders in the harmonic tables.
pub const HARMONIC_ORDERS: usize = 15;

/// Periods shown in phase portraits (and compared for periodicity).
pub const PORTRAIT_PERIODS: usize = 5;

/// Loop, portrait and spectra of a run's steady state.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyResponse {
    /// f1 against y1 − y2 over the last period.
    pub hysteresis: HysteresisLoop,
    /// y1 against ẏ1 over the last periods, with the periodicity check.
    pub portrait: PhasePortrait,
    /// Amplitude spectrum of y1 (m) over whole periods after t0.
    pub spectrum_y1: Spectrum,
    /// Amplitude spectrum of f1 (N) over the same periods.
    pub spectrum_f1: Spectrum,
    /// Harmonic content of y1.
    pub harmonics_y1: HarmonicContent,
    /// Harmonic content of f1.
    pub harmonics_f1: HarmonicContent,
}

impl SteadyResponse {
    /// The steady response of a full `record` with period `period` (s) after `t0` (s).
    pub fn new(record: &Record, period: f64, t0: f64) -> Result<Self, AnalysisError> {
        let f1 = record.require(&record.friction_force, "friction_force")?;
        let signal = |name, values| Signal {
            name,
            values,
            start_time: record.start_time,
            interval: record.interval,
        };
        let spectrum_y1 = Spectrum::new(&signal("y1", &record.y1), period, t0)?;
        let spectrum_f1 = Spectrum::new(&signal("f1", f1), period, t0)?;
        Ok(Self {
            hysteresis: HysteresisLoop::last_period(record, period)?,
            portrait: PhasePortrait::new(record, period, t0, PORTRAIT_PERIODS)?,
            harmonics_y1: HarmonicContent::new(&spectrum_y1, HARMONIC_ORDERS),
            harmonics_f1: HarmonicContent::new(&spectrum_f1, HARMONIC_ORDERS),
            spectrum_y1,
            spectrum_f1,
        })
    }
}
