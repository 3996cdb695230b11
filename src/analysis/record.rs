//! A run as uniformly sampled signals: the input of every analysis.
//!
//! A [`Record`] holds the columns of a run on the grid `t_n = start_time + n·interval` (SI
//! units). It is filled from [`Sample`]s by a [`Recorder`] (in memory, from the integrator) or
//! by the CSV reader of the shell (`blade_sim analyze`). Columns that a caller did not record are
//! empty; an analysis that needs one says so with [`AnalysisError::MissingSignal`].

use super::AnalysisError;
use crate::integrator::Sample;
use crate::model::ContactKind;

/// Which columns a [`Recorder`] keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Columns {
    /// y1, ẏ1 and the undamped y1', ẏ1': enough for t0, t0' and the reduction rates
    /// (what a sweep point needs; about 32 bytes per sample).
    Displacements,
    /// y1 and ẏ1 alone: the damped blade of a sweep's point whose undamped blade is another
    /// point's ([`crate::analysis::sweep::run_sweep`]).
    Damped,
    /// Every column: also y2, ẏ2, f1, N and the contact state (spectra, loops, portraits).
    Full,
}

/// A run sampled uniformly in time. Every non-empty column has [`Record::len`] values.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Record {
    /// Time of the first sample (s).
    pub start_time: f64,
    /// Sample interval Δt (s).
    pub interval: f64,
    /// Blade displacement y1 (m).
    pub y1: Vec<f64>,
    /// Blade velocity ẏ1 (m/s).
    pub v1: Vec<f64>,
    /// Damper displacement y2 (m).
    pub y2: Vec<f64>,
    /// Damper velocity ẏ2 (m/s).
    pub v2: Vec<f64>,
    /// Friction force f1 (N) (eq. 7).
    pub friction_force: Vec<f64>,
    /// Normal load N (N) (eq. 5).
    pub normal_load: Vec<f64>,
    /// Contact state.
    pub contact: Vec<ContactKind>,
    /// Undamped blade displacement y1' (m) (eq. 8–10).
    pub undamped_y1: Vec<f64>,
    /// Undamped blade velocity ẏ1' (m/s); may be empty (the CSV of `blade_sim run` has no
    /// such column), and peaks of y1' are then the sampled ones.
    pub undamped_v1: Vec<f64>,
}

impl Record {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.y1.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.y1.is_empty()
    }

    /// Time of sample `i` (s).
    pub fn time(&self, i: usize) -> f64 {
        self.start_time + i as f64 * self.interval
    }

    /// Time of the last sample (s).
    pub fn end_time(&self) -> f64 {
        self.time(self.len().saturating_sub(1))
    }

    /// Index of the first sample at or after time `t` (s), clamped to the record.
    pub fn index_at_or_after(&self, t: f64) -> usize {
        let x = ((t - self.start_time) / self.interval - 1e-9).ceil();
        (x.max(0.0) as usize).min(self.len())
    }

    /// The column `values` if it is complete, else [`AnalysisError::MissingSignal`].
    pub fn require<'a, T>(
        &self,
        values: &'a [T],
        name: &'static str,
    ) -> Result<&'a [T], AnalysisError> {
        if values.len() == self.len() && !values.is_empty() {
            Ok(values)
        } else {
            Err(AnalysisError::MissingSignal { name })
        }
    }

    /// The signal a sample column of that name goes into, and whether it may be NaN (the
    /// undamped baseline's, off with `simulation.baseline: false`); `None` for a column the
    /// record does not keep (a reader of `timeseries.csv` skips it).
    pub fn signal_mut(&mut self, name: &str) -> Option<(&mut Vec<f64>, bool)> {
        Some(match name {
            "y1" => (&mut self.y1, false),
            "v1" => (&mut self.v1, false),
            "y2" => (&mut self.y2, false),
            "v2" => (&mut self.v2, false),
            "friction_force" => (&mut self.friction_force, false),
            "normal_load" => (&mut self.normal_load, false),
            "undamped_y1" => (&mut self.undamped_y1, true),
            "undamped_v1" => (&mut self.undamped_v1, true),
            _ => return None,
        })
    }

    /// Whether the undamped baseline was recorded (and is not all NaN, as with
    /// `simulation.baseline: false`).
    pub fn has_baseline(&self) -> bool {
        self.undamped_y1.len() == self.len() && self.undamped_y1.iter().any(|y| y.is_finite())
    }
}

/// Builds a [`Record`] from the samples of a run, keeping every sample it is given.
#[derive(Debug, Clone)]
pub struct Recorder {
    columns: Columns,
    record: Record,
}

impl Recorder {
    /// An empty recorder for samples `interval` (s) apart, with room for `capacity` samples.
    pub fn new(columns: Columns, interval: f64, capacity: usize) -> Self {
        Self::reusing(columns, interval, capacity, Record::default())
    }

    /// [`Recorder::new`], in the memory of `spent`, a record no longer needed: its values are
    /// cleared and its buffers kept, grown to `capacity` where they are smaller.
    pub fn reusing(columns: Columns, interval: f64, capacity: usize, spent: Record) -> Self {
        let full = columns == Columns::Full;
        let baseline = columns != Columns::Damped;
        let take = |mut v: Vec<f64>, keep: bool| {
            v.clear();
            if keep {
                v.reserve(capacity);
            }
            v
        };
        let mut contact = spent.contact;
        contact.clear();
        if full {
            contact.reserve(capacity);
        }
        Self {
            columns,
            record: Record {
                start_time: 0.0,
                interval,
                y1: take(spent.y1, true),
                v1: take(spent.v1, true),
                y2: take(spent.y2, full),
                v2: take(spent.v2, full),
                friction_force: take(spent.friction_force, full),
                normal_load: take(spent.normal_load, full),
                contact,
                undamped_y1: take(spent.undamped_y1, baseline),
                undamped_v1: take(spent.undamped_v1, baseline),
            },
        }
    }

    /// Appends one sample (the first one sets the record's start time).
    #[inline]
    pub fn observe(&mut self, s: &Sample) {
        let r = &mut self.record;
        if r.y1.is_empty() {
            r.start_time = s.time;
        }
        r.y1.push(s.y1);
        r.v1.push(s.v1);
        if self.columns == Columns::Damped {
            return;
        }
        r.undamped_y1.push(s.undamped_y1);
        r.undamped_v1.push(s.undamped_v1);
        if self.columns == Columns::Full {
            r.y2.push(s.y2);
            r.v2.push(s.v2);
            r.friction_force.push(s.friction_force);
            r.normal_load.push(s.normal_load);
            r.contact.push(s.contact);
        }
    }

    /// The record.
    pub fn finish(self) -> Record {
        self.record
    }
}

/// Value at fractional sample position `x` (in samples from the start) by linear
/// interpolation, clamped to the ends.
pub fn interpolate_linear(y: &[f64], x: f64) -> f64 {
    if y.is_empty() {
        return f64::NAN;
    }
    let last = (y.len() - 1) as f64;
    let x = x.clamp(0.0, last);
    let i = (x.floor() as usize).min(y.len().saturating_sub(2));
    let f = x - i as f64;
    if y.len() == 1 {
        return y[0];
    }
    y[i] + f * (y[i + 1] - y[i])
}

/// Value at fractional sample position `x` by four-point cubic Lagrange interpolation (error
/// O(Δt⁴) for a smooth signal), falling back to linear at the ends.
pub fn interpolate_cubic(y: &[f64], x: f64) -> f64 {
    let n = y.len();
    if n < 4 || x < 1.0 || x > (n - 2) as f64 {
        return interpolate_linear(y, x);
    }
    let i = (x.floor() as usize).clamp(1, n - 3);
    let u = x - i as f64;
    let (a, b, c, d) = (y[i - 1], y[i], y[i + 1], y[i + 2]);
    // Lagrange basis at nodes -1, 0, 1, 2.
    let wa = -u * (u - 1.0) * (u - 2.0) / 6.0;
    let wb = (u + 1.0) * (u - 1.0) * (u - 2.0) / 2.0;
    let wc = -(u + 1.0) * u * (u - 2.0) / 2.0;
    let wd = (u + 1.0) * u * (u - 1.0) / 6.0;
    wa * a + wb * b + wc * c + wd * d
}

/// ∫ y² dt over `[a, b]` (s) of a signal sampled from `start` (s) every `dt` (s): the trapezoidal
/// rule on the samples, with the partial intervals at both ends interpolated linearly. For a
/// periodic signal integrated over whole periods the trapezoidal rule is spectrally accurate.
pub fn integral_of_square(y: &[f64], start: f64, dt: f64, a: f64, b: f64) -> f64 {
    if y.len() < 2 || b <= a {
        return 0.0;
    }
    let xa = ((a - start) / dt).clamp(0.0, (y.len() - 1) as f64);
    let xb = ((b - start) / dt).clamp(0.0, (y.len() - 1) as f64);
    if xb <= xa {
        return 0.0;
    }
    let ia = xa.ceil() as usize;
    let ib = xb.floor() as usize;
    let ya = interpolate_linear(y, xa);
    let yb = interpolate_linear(y, xb);
    if ia > ib {
        // Both ends inside one interval.
        return 0.5 * (ya * ya + yb * yb) * (xb - xa) * dt;
    }
    let mut sum = 0.5 * (ya * ya + y[ia] * y[ia]) * (ia as f64 - xa);
    let mut inner = 0.0;
    for k in ia..ib {
        inner += 0.5 * (y[k] * y[k] + y[k + 1] * y[k + 1]);
    }
    sum += inner;
    sum += 0.5 * (y[ib] * y[ib] + yb * yb) * (xb - ib as f64);
    sum * dt
}

/// Largest |y| over samples `range` and its index; with velocities `v` (same length as `y`),
/// refined between samples by the cubic Hermite interpolant (as in `crate::summary`), so the
/// peak converges like the integrator. Returns `(value, time)` (signal unit, s), or `None` for
/// an empty range.
pub fn peak_abs(
    y: &[f64],
    v: Option<&[f64]>,
    start: f64,
    dt: f64,
    range: std::ops::Range<usize>,
) -> Option<(f64, f64)> {
    let range = range.start.min(y.len())..range.end.min(y.len());
    if range.is_empty() {
        return None;
    }
    // The first sample of largest |y| (NaN skipped), as a scan keeping the first strictly
    // larger value finds it; in two passes that vectorise.
    let samples = &y[range.clone()];
    let largest = largest_abs(samples);
    let mut best = match samples.iter().position(|x| x.abs() == largest) {
        Some(i) => (largest, start + (range.start + i) as f64 * dt),
        None => (f64::NEG_INFINITY, start),
    };
    if let Some(v) = v.filter(|v| v.len() == y.len()) {
        let intervals = range.start..range.end.saturating_sub(1);
        for_each_sign_change(&v[intervals.start..intervals.end + 1], |k| {
            let i = intervals.start + k;
            let t0 = start + i as f64 * dt;
            if let Some((te, ye)) =
                crate::summary::hermite_extremum(t0, y[i], v[i], t0 + dt, y[i + 1], v[i + 1])
                && ye.abs() > best.0
            {
                best = (ye.abs(), te);
            }
        });
    }
    Some(best)
}

/// Largest |x| of `x`, NaN skipped (−∞ if there is none).
fn largest_abs(x: &[f64]) -> f64 {
    const LANES: usize = 8;
    let mut lanes = [f64::NEG_INFINITY; LANES];
    let chunks = x.chunks_exact(LANES);
    let rest = chunks.remainder();
    for chunk in chunks {
        for (m, v) in lanes.iter_mut().zip(chunk) {
            let a = v.abs();
            *m = if a > *m { a } else { *m };
        }
    }
    let mut m = f64::NEG_INFINITY;
    for a in lanes.into_iter().chain(rest.iter().map(|v| v.abs())) {
        m = if a > m { a } else { m };
    }
    m
}

/// Calls `f(i)`, in increasing order, for every `i` with `v[i].signum() != v[i + 1].signum()`
/// (a sign change, or a NaN on either side). Runs of eight pairs without one are passed over
/// by a test on their sign bits.
fn for_each_sign_change(v: &[f64], mut f: impl FnMut(usize)) {
    const LANES: usize = 8;
    let pairs = v.len().saturating_sub(1);
    let changes = |i: usize| v[i].signum() != v[i + 1].signum();
    let mut i = 0;
    while i + LANES <= pairs {
        let a = &v[i..i + LANES];
        let b = &v[i + 1..i + 1 + LANES];
        let mut any = false;
        for (x, y) in a.iter().zip(b) {
            // The sign bits differ, or either is NaN: the cases where signum differs.
            any |= ((x.to_bits() ^ y.to_bits()) >> 63) != 0 || x.is_nan() || y.is_nan();
        }
        if any {
            for k in i..i + LANES {
                if changes(k) {
                    f(k);
                }
            }
        }
        i += LANES;
    }
    for k in i..pairs {
        if changes(k) {
            f(k);
        }
    }
}

/// The analysis record: every sample it is given (thin it with `session::Every`).
impl crate::session::Sink for Recorder {
    #[inline]
    fn sample(&mut self, _step: u64, s: &Sample) -> Result<(), crate::session::SinkError> {
        self.observe(s);
        Ok(())
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integral_of_square_of_sine_over_a_period_is_half() {
        // ∫ sin²(2πt) over any whole period = 1/2, also when the period does not fall on samples.
        let dt = 1.0 / 523.6;
        let y: Vec<f64> = (0..3000)
            .map(|i| (2.0 * std::f64::consts::PI * i as f64 * dt).sin())
            .collect();
        let v = integral_of_square(&y, 0.0, dt, 0.31, 1.31);
        assert!((v - 0.5).abs() < 1e-4, "{v}");
    }

    /// The scan `peak_abs` replaced: the first strictly larger |y|, then the Hermite extrema
    /// of every interval whose velocity changes sign, in order.
    fn peak_abs_by_plain_scan(
        y: &[f64],
        v: Option<&[f64]>,
        start: f64,
        dt: f64,
        range: std::ops::Range<usize>,
    ) -> Option<(f64, f64)> {
        let range = range.start.min(y.len())..range.end.min(y.len());
        if range.is_empty() {
            return None;
        }
        let mut best = (f64::NEG_INFINITY, start);
        for i in range.clone() {
            if y[i].abs() > best.0 {
                best = (y[i].abs(), start + i as f64 * dt);
            }
        }
        if let Some(v) = v.filter(|v| v.len() == y.len()) {
            for i in range.start..range.end.saturating_sub(1) {
                if v[i].signum() != v[i + 1].signum() {
                    let t0 = start + i as f64 * dt;
                    if let Some((te, ye)) = crate::summary::hermite_extremum(
                        t0,
                        y[i],
                        v[i],
                        t0 + dt,
                        y[i + 1],
                        v[i + 1],
                    ) && ye.abs() > best.0
                    {
                        best = (ye.abs(), te);
                    }
                }
            }
        }
        Some(best)
    }

    /// The same value and time, bit for bit, as the plain scan: on a sampled oscillation, and
    /// with ties, signed zeros, NaN and infinities, over ranges of every length and offset.
    #[test]
    fn peak_abs_is_the_plain_scan() {
        let dt = 1e-3;
        let mut y: Vec<f64> = (0..300)
            .map(|i| (0.37 * i as f64).sin() * (1.0 + 0.01 * i as f64))
            .collect();
        let mut v: Vec<f64> = (0..300)
            .map(|i| 0.37 * (0.37 * i as f64).cos() / dt)
            .collect();
        let same = |y: &[f64], v: &[f64]| {
            for a in 0..40 {
                for b in (a..y.len() + 3).step_by(7) {
                    for vel in [None, Some(v)] {
                        let fast = peak_abs(y, vel, 0.5, dt, a..b);
                        let plain = peak_abs_by_plain_scan(y, vel, 0.5, dt, a..b);
                        assert_eq!(
                            fast.map(|(p, t)| (p.to_bits(), t.to_bits())),
                            plain.map(|(p, t)| (p.to_bits(), t.to_bits())),
                            "range {a}..{b}, velocity {}: {fast:?} vs {plain:?}",
                            vel.is_some()
                        );
                    }
                }
            }
        };
        same(&y, &v);
        // Ties (a repeated largest value), signed zeros in both signals, NaN and infinities.
        y[50] = 2.5;
        y[120] = -2.5;
        y[121] = 2.5;
        y[7] = -0.0;
        v[9] = -0.0;
        v[10] = 0.0;
        v[33] = f64::NAN;
        y[200] = f64::NAN;
        same(&y, &v);
        y[260] = f64::NEG_INFINITY;
        v[140] = f64::INFINITY;
        same(&y, &v);
        let nan = vec![f64::NAN; 20];
        same(&nan, &nan);
    }

    #[test]
    fn cubic_interpolation_is_exact_for_cubics() {
        let y: Vec<f64> = (0..10)
            .map(|i| (i as f64).powi(3) - 2.0 * i as f64)
            .collect();
        let x = 4.37_f64;
        assert!((interpolate_cubic(&y, x) - (x.powi(3) - 2.0 * x)).abs() < 1e-9);
    }
}
