//! Vibration reduction rates of the damper (paper eq. 8–10) and companions that depend on
//! neither t0 nor the run length.
//!
//! For one blade (damped y1 or undamped y1') with steady-state time t0 and period T:
//!
//! | quantity | definition | unit |
//! |---|---|---|
//! | steady power `P_s` | `∫_T y² dt / T` over the last period of the run | m² |
//! | transient power `P_t` | `∫_0^t0 y² dt / t0` (from the record's start) | m² |
//! | `y_tm`, `y_sm` | max \|y\| before t0, and from t0 on | m |
//!
//! and the rates, each `(undamped − damped) / undamped`, so positive means the damper reduces:
//!
//! ```text
//! E_ds = (P_s' − P_s) / P_s'      (eq. 8)     A_ds = (y'_sm − y_sm) / y'_sm   (eq. 10)
//! E_dt = (P_t' − P_t) / P_t'      (eq. 9)     A_dt = (y'_tm − y_tm) / y'_tm   (eq. 10)
//! ```
//!
//! where primes mark the undamped blade and its own t0'. E_dt and A_dt compare means and peaks
//! over different intervals ([0, t0] against [0, t0']), so they move with t0 and t0'; E_dt is
//! negative when the damped blade's mean power up to its t0 exceeds the undamped blade's up to
//! t0' (the paper reports this for large F0).
//!
//! Companions, reported beside them: `E_ds` from the mean power of the last
//! [`Companions::periods`] whole periods, `A_ds` from the peak of the last period, `E_dt` from
//! the mean power over a fixed horizon `[0, t_h]` common to both blades (default the spin-up
//! time), and `A_dt` from the peaks of the whole run. None of them needs t0, and for a run that
//! is steady at its end none moves with the run length.

use super::record::{integral_of_square, peak_abs};
use super::steady_state::{Signal, SteadyState};

/// The rate `(undamped − damped) / undamped` (-); NaN if the undamped value is 0.
pub fn reduction_rate(undamped: f64, damped: f64) -> f64 {
    if undamped == 0.0 {
        f64::NAN
    } else {
        (undamped - damped) / undamped
    }
}

/// A peak: the largest |y| (m) and when it occurred (s), as the run summary has it.
pub use crate::summary::Peak;

/// Settings of the companion metrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Companions {
    /// Whole periods at the end over which the companion steady power is taken.
    pub periods: usize,
    /// Horizon t_h (s) of the companion transient power, measured from the record's start.
    pub transient_horizon: f64,
}

/// The metrics of one blade that the rates are made of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BladeMetrics {
    /// t0 of this blade (s).
    pub steady_state_time: f64,
    /// Mean square over the last period, `∫_T y² dt / T` (m²).
    pub steady_power: f64,
    /// Mean square from the start to t0 (m²); `None` when t0 is the record's start.
    pub transient_power: Option<f64>,
    /// max |y| before t0 (m); `None` when t0 is the record's start.
    pub transient_peak: Option<Peak>,
    /// max |y| from t0 to the end (m).
    pub steady_peak: Peak,
    /// Companion: mean square over the last `periods` whole periods (m²).
    pub last_periods_power: f64,
    /// Companion: max |y| over the last period (m).
    pub last_period_peak: f64,
    /// Companion: mean square over `[start, start + t_h]` (m²).
    pub horizon_power: f64,
    /// Companion: max |y| over the whole record (m).
    pub overall_peak: Peak,
}

impl BladeMetrics {
    /// The metrics of `signal` (with velocities `velocity` for refined peaks, if known) given
    /// its steady state `steady` and period `period` (s).
    pub fn new(
        signal: &Signal<'_>,
        velocity: Option<&[f64]>,
        steady: &SteadyState,
        period: f64,
        companions: &Companions,
    ) -> Self {
        let y = signal.values;
        let (start, dt) = (signal.start_time, signal.interval);
        let len = y.len();
        let end = signal.time(len.saturating_sub(1));
        let t0 = steady.time;
        let mean_square = |a: f64, b: f64| {
            if b > a {
                integral_of_square(y, start, dt, a, b) / (b - a)
            } else {
                f64::NAN
            }
        };
        let peak = |range: std::ops::Range<usize>| {
            peak_abs(y, velocity, start, dt, range).map(|(value, time)| Peak { value, time })
        };
        let nan_peak = Peak {
            value: f64::NAN,
            time: f64::NAN,
        };
        let k = steady.index;
        let last_period_start = len.saturating_sub((period / dt).round() as usize + 1);
        let periods = companions.periods.max(1) as f64;
        let span = (periods * period).min(end - start);
        Self {
            steady_state_time: t0,
            steady_power: mean_square(end - period, end),
            transient_power: (k > 0).then(|| mean_square(start, t0)),
            transient_peak: if k > 0 { peak(0..k) } else { None },
            steady_peak: peak(k..len).unwrap_or(nan_peak),
            last_periods_power: mean_square(end - span, end),
            last_period_peak: peak(last_period_start..len).map_or(f64::NAN, |p| p.value),
            horizon_power: mean_square(start, (start + companions.transient_horizon).min(end)),
            overall_peak: peak(0..len).unwrap_or(nan_peak),
        }
    }
}

/// The paper's four reduction rates (-).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReductionRates {
    /// E_ds, eq. (8): reduction of the steady power over one period.
    pub steady_power: f64,
    /// E_dt, eq. (9): reduction of the mean transient power, each blade up to its own t0;
    /// `None` if either blade is steady from the start.
    pub transient_power: Option<f64>,
    /// A_ds, eq. (10): reduction of the peak |y1| after t0.
    pub steady_amplitude: f64,
    /// A_dt, eq. (10): reduction of the peak |y1| before t0; `None` as for E_dt.
    pub transient_amplitude: Option<f64>,
}

impl ReductionRates {
    /// The rates from the damped and undamped blades' metrics.
    pub fn new(damped: &BladeMetrics, undamped: &BladeMetrics) -> Self {
        Self {
            steady_power: reduction_rate(undamped.steady_power, damped.steady_power),
            transient_power: undamped
                .transient_power
                .zip(damped.transient_power)
                .map(|(u, d)| reduction_rate(u, d)),
            steady_amplitude: reduction_rate(undamped.steady_peak.value, damped.steady_peak.value),
            transient_amplitude: undamped
                .transient_peak
                .zip(damped.transient_peak)
                .map(|(u, d)| reduction_rate(u.value, d.value)),
        }
    }
}

/// The companion rates (-) (module docs), same sign convention.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompanionRates {
    /// E_ds from the mean power of the last whole periods.
    pub steady_power: f64,
    /// E_dt from the mean power over the fixed horizon `[0, t_h]`.
    pub transient_power: f64,
    /// A_ds from the peak of the last period.
    pub steady_amplitude: f64,
    /// A_dt from the peaks of the whole run.
    pub transient_amplitude: f64,
}

impl CompanionRates {
    /// The companion rates from the damped and undamped blades' metrics.
    pub fn new(damped: &BladeMetrics, undamped: &BladeMetrics) -> Self {
        Self {
            steady_power: reduction_rate(undamped.last_periods_power, damped.last_periods_power),
            transient_power: reduction_rate(undamped.horizon_power, damped.horizon_power),
            steady_amplitude: reduction_rate(undamped.last_period_peak, damped.last_period_peak),
            transient_amplitude: reduction_rate(
                undamped.overall_peak.value,
                damped.overall_peak.value,
            ),
        }
    }
}
