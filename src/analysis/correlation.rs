//! The normalised cross-correlation (NCC) of a target window with the reference period, as the
//! steady-state search of paper Section 3.2 uses it.
//!
//! Reference `r` and target `x` both have `n` samples, one excitation period. The correlation
//! coefficient is the largest normalised circular cross-correlation over the `n` lags within one
//! period:
//!
//! ```text
//! c[L] = Σ_k x[k] · r[(k + L) mod n],   L = 0 … n−1
//! C    = max_L c[L] / (‖x‖ ‖r‖)          (−1 ≤ C ≤ 1; C = 0 if ‖x‖ = 0)
//! ```
//!
//! Since `r` is one whole period of a periodic signal, shifting it circularly is shifting its
//! phase, so `C = 1` exactly when the window is a positive multiple of the reference at some
//! phase. The coefficient is not centred (no means are removed) and, as any NCC, it does not see
//! a change of scale: a window of the right shape but growing or decaying amplitude matches.
//! The maximum over integer lags is refined by a parabola through the largest value and its two
//! neighbours; for a sampled sinusoid this removes the `(ωΔt)²/8` loss of the integer-lag
//! maximum (about 2e-5 at the paper's defaults), leaving O((ωΔt)⁴).
//!
//! [`Correlator`] evaluates `C` for any window with two FFTs of length `n` (rustfft).
//! [`SlidingCorrelator`] moves the window back by one sample at a time in O(n) per window: with
//! `x_i[k] = y[i + k]`, `c_{i−1}[L] = c_i[L+1] + (y[i−1] − y[i+n−1]) · r[L]`. It re-evaluates
//! the correlation exactly by FFT every [`RESYNC_EVERY`] windows, so rounding cannot accumulate.

use super::AnalysisError;
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// Windows between exact re-evaluations of the sliding correlation.
pub const RESYNC_EVERY: usize = 1024;

/// Smallest window accepted (samples per excitation period).
pub const MIN_WINDOW: usize = 8;

/// NCC of windows against a fixed reference period, by FFT.
pub struct Correlator {
    n: usize,
    reference: Vec<f64>,
    /// The reference twice over, so that a circular shift of it is a contiguous slice.
    doubled: Vec<f64>,
    reference_norm: f64,
    reference_spectrum: Vec<Complex<f64>>,
    forward: Arc<dyn Fft<f64>>,
    inverse: Arc<dyn Fft<f64>>,
    buffer: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
    lags: Vec<f64>,
}

impl std::fmt::Debug for Correlator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Correlator").field("n", &self.n).finish()
    }
}

impl Correlator {
    /// A correlator for reference period `reference` (at least [`MIN_WINDOW`] samples, not all
    /// zero).
    pub fn new(reference: &[f64], signal: &'static str) -> Result<Self, AnalysisError> {
        let n = reference.len();
        if n < MIN_WINDOW {
            return Err(AnalysisError::PeriodTooShort {
                samples: n,
                minimum: MIN_WINDOW,
            });
        }
        let reference_norm = reference.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(reference_norm > 0.0 && reference_norm.is_finite()) {
            return Err(AnalysisError::ZeroReference { signal });
        }
        let mut planner = FftPlanner::new();
        let forward = planner.plan_fft_forward(n);
        let inverse = planner.plan_fft_inverse(n);
        let scratch_len = forward
            .get_inplace_scratch_len()
            .max(inverse.get_inplace_scratch_len());
        let mut reference_spectrum: Vec<Complex<f64>> =
            reference.iter().map(|&x| Complex::new(x, 0.0)).collect();
        let mut scratch = vec![Complex::default(); scratch_len];
        forward.process_with_scratch(&mut reference_spectrum, &mut scratch);
        Ok(Self {
            n,
            reference: reference.to_vec(),
            doubled: reference.iter().chain(reference).copied().collect(),
            reference_norm,
            reference_spectrum,
            forward,
            inverse,
            buffer: vec![Complex::default(); n],
            scratch,
            lags: vec![0.0; n],
        })
    }

    /// Window length n (samples).
    pub fn window(&self) -> usize {
        self.n
    }

    /// The reference period.
    pub fn reference(&self) -> &[f64] {
        &self.reference
    }

    /// The reference period twice over (2n samples): its circular shift by `L` is the
    /// contiguous slice `[L, L + n)`.
    pub fn doubled_reference(&self) -> &[f64] {
        &self.doubled
    }

    /// ‖r‖ (signal unit).
    pub fn reference_norm(&self) -> f64 {
        self.reference_norm
    }

    /// `c[L]` for all lags into `out` (length n) (module docs).
    pub fn cross_correlation_into(&mut self, x: &[f64], out: &mut [f64]) {
        debug_assert_eq!(x.len(), self.n);
        for (b, &v) in self.buffer.iter_mut().zip(x) {
            *b = Complex::new(v, 0.0);
        }
        self.forward
            .process_with_scratch(&mut self.buffer, &mut self.scratch);
        // Σ_k x[k] r[k+L] has the transform conj(X)·R.
        for (b, r) in self.buffer.iter_mut().zip(&self.reference_spectrum) {
            *b = b.conj() * r;
        }
        self.inverse
            .process_with_scratch(&mut self.buffer, &mut self.scratch);
        let scale = 1.0 / self.n as f64;
        for (o, b) in out.iter_mut().zip(&self.buffer) {
            *o = b.re * scale;
        }
    }

    /// The correlation coefficient C of window `x` (n samples) with the reference.
    pub fn coefficient(&mut self, x: &[f64]) -> f64 {
        self.evaluate(x).coefficient
    }

    /// C of window `x`, with the largest integer-lag correlation and the window's norm.
    pub fn evaluate(&mut self, x: &[f64]) -> Evaluation {
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut lags = std::mem::take(&mut self.lags);
        self.cross_correlation_into(x, &mut lags);
        let coefficient = normalised_peak(&lags, norm, self.reference_norm);
        let largest = lags.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        self.lags = lags;
        Evaluation {
            coefficient,
            largest_lag_correlation: largest,
        }
    }

    /// A lower bound of C of window `x` (n samples), from the lags `lag − 1, lag, lag + 1`
    /// (circular) alone, by direct sums: their largest `c[L]` over `‖x‖ ‖r‖`, and the lag
    /// that gave it. C is the maximum over every lag, refined upwards by the parabola
    /// ([`normalised_peak`]), so it is at least this bound (to rounding). It costs four
    /// sums of n products instead of two FFTs, and near a lag that was the best of the
    /// window before, it is within `(ωΔt)²/8` of C.
    pub fn lower_bound_near(&self, x: &[f64], lag: usize) -> (f64, usize) {
        debug_assert_eq!(x.len(), self.n);
        let n = self.n;
        let lags = [(lag + n - 1) % n, lag % n, (lag + 1) % n];
        let shifted = lags.map(|l| &self.doubled[l..l + n]);
        const LANES: usize = 4;
        let mut energy = [0.0; LANES];
        let mut sums = [[0.0; LANES]; 3];
        let chunks = n / LANES * LANES;
        for k in (0..chunks).step_by(LANES) {
            for j in 0..LANES {
                let v = x[k + j];
                energy[j] += v * v;
                for (s, r) in sums.iter_mut().zip(&shifted) {
                    s[j] += v * r[k + j];
                }
            }
        }
        let mut energy = energy.iter().sum::<f64>();
        let mut totals = sums.map(|s| s.iter().sum::<f64>());
        for k in chunks..n {
            energy += x[k] * x[k];
            for (t, r) in totals.iter_mut().zip(&shifted) {
                *t += x[k] * r[k];
            }
        }
        let (best, largest) =
            totals
                .iter()
                .enumerate()
                .fold((1, f64::NEG_INFINITY), |(bi, bv), (i, &v)| {
                    if v > bv { (i, v) } else { (bi, bv) }
                });
        let denominator = energy.sqrt() * self.reference_norm;
        let bound = if denominator > 0.0 && denominator.is_finite() {
            largest / denominator
        } else {
            f64::NEG_INFINITY
        };
        (bound, lags[best])
    }

    /// The lag of the largest `c[L]` of the last window given to [`Correlator::evaluate`].
    pub fn last_best_lag(&self) -> usize {
        last_largest(&self.lags).unwrap_or(0)
    }

    /// `c[L]` of the last window given to [`Correlator::evaluate`] (or `coefficient`).
    pub fn last_lags(&self) -> &[f64] {
        &self.lags
    }
}

/// One evaluation of [`Correlator::evaluate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// C (-).
    pub coefficient: f64,
    /// max over integer lags of `c[L]` (signal unit squared), before normalisation.
    pub largest_lag_correlation: f64,
}

/// `max_L c[L] / (‖x‖‖r‖)` with parabolic refinement of the maximum (circular neighbours),
/// clamped to [−1, 1]; 0 when either norm is 0.
pub fn normalised_peak(c: &[f64], x_norm: f64, r_norm: f64) -> f64 {
    let denominator = x_norm * r_norm;
    if !(denominator > 0.0 && denominator.is_finite()) || c.is_empty() {
        return 0.0;
    }
    let n = c.len();
    let m = last_largest(c).unwrap_or(0);
    let b = c[m];
    let a = c[(m + n - 1) % n];
    let d = c[(m + 1) % n];
    let curvature = a - 2.0 * b + d;
    let peak = if curvature < 0.0 {
        b - (d - a) * (d - a) / (8.0 * curvature)
    } else {
        b
    };
    (peak / denominator).clamp(-1.0, 1.0)
}

/// The index of the largest value of `c` by `f64::total_cmp`, the last of equals (what
/// `iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1))` gives); `None` if `c` is empty.
/// Where every value is finite and the largest is not zero (so that `==` and `total_cmp`
/// agree on it), the largest is found lane by lane and then its last position; otherwise
/// (NaN, infinities, signed zeros) by the comparison itself.
pub fn last_largest(c: &[f64]) -> Option<usize> {
    const LANES: usize = 8;
    let mut lanes = [f64::NEG_INFINITY; LANES];
    let mut finite = true;
    let chunks = c.chunks_exact(LANES);
    let rest = chunks.remainder();
    for chunk in chunks {
        for (m, &v) in lanes.iter_mut().zip(chunk) {
            finite &= v.is_finite();
            *m = if v > *m { v } else { *m };
        }
    }
    let mut largest = f64::NEG_INFINITY;
    for &v in lanes.iter().chain(rest) {
        finite &= v.is_finite();
        largest = if v > largest { v } else { largest };
    }
    if finite && largest != 0.0 {
        c.iter().rposition(|&v| v == largest)
    } else {
        c.iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(m, _)| m)
    }
}

/// C for the windows `y[i..i+n]` as `i` moves from a start index towards 0, one sample per
/// call, in O(n) per window (module docs).
#[derive(Debug)]
pub struct SlidingCorrelator<'a> {
    y: &'a [f64],
    correlator: Correlator,
    /// `c_i[L] = ring[(L + offset) mod n]`.
    ring: Vec<f64>,
    offset: usize,
    /// ‖x_i‖².
    energy: f64,
    index: usize,
    since_resync: usize,
}

impl<'a> SlidingCorrelator<'a> {
    /// Positioned at window start `index` (`index + n ≤ y.len()`).
    pub fn new(y: &'a [f64], correlator: Correlator, index: usize) -> Self {
        let n = correlator.window();
        let mut s = Self {
            y,
            correlator,
            ring: vec![0.0; n],
            offset: 0,
            energy: 0.0,
            index,
            since_resync: 0,
        };
        s.resync();
        s
    }

    fn resync(&mut self) {
        let n = self.correlator.window();
        let x = &self.y[self.index..self.index + n];
        self.correlator.cross_correlation_into(x, &mut self.ring);
        self.offset = 0;
        self.energy = x.iter().map(|v| v * v).sum();
        self.since_resync = 0;
    }

    /// Current window start.
    pub fn index(&self) -> usize {
        self.index
    }

    /// C of the current window.
    pub fn coefficient(&self) -> f64 {
        // The ring is c rotated by `offset`: the same values with the same circular
        // neighbours, which is all the refined maximum needs.
        normalised_peak(
            &self.ring,
            self.energy.max(0.0).sqrt(),
            self.correlator.reference_norm(),
        )
    }

    /// Moves the window back by one sample; false at index 0.
    pub fn step_back(&mut self) -> bool {
        if self.index == 0 {
            return false;
        }
        let n = self.ring.len();
        let i = self.index;
        let entering = self.y[i - 1];
        let leaving = self.y[i + n - 1];
        self.index -= 1;
        self.since_resync += 1;
        if self.since_resync >= RESYNC_EVERY {
            self.resync();
            return true;
        }
        let d = entering - leaving;
        self.offset = (self.offset + 1) % n;
        let o = self.offset;
        let r = self.correlator.reference();
        // ring[(L + o) mod n] += d r[L], in two contiguous pieces.
        let (head, tail) = self.ring.split_at_mut(o);
        let split = n - o;
        for (c, rv) in tail.iter_mut().zip(&r[..split]) {
            *c += d * rv;
        }
        for (c, rv) in head.iter_mut().zip(&r[split..]) {
            *c += d * rv;
        }
        self.energy += entering * entering - leaving * leaving;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn signal(len: usize) -> Vec<f64> {
        (0..len)
            .map(|i| {
                let t = i as f64 * 1e-3;
                (37.0 * t).sin() + 0.3 * (111.0 * t).cos() + 0.1 * (5.0 * t).sin()
            })
            .collect()
    }

    #[test]
    fn fft_correlation_matches_direct_sum() {
        let y = signal(400);
        let n = 50;
        let mut c = Correlator::new(&y[300..350], "y").unwrap();
        let mut out = vec![0.0; n];
        c.cross_correlation_into(&y[10..60], &mut out);
        for (l, o) in out.iter().enumerate() {
            let direct: f64 = (0..n).map(|k| y[10 + k] * y[300 + (k + l) % n]).sum();
            assert!((o - direct).abs() < 1e-12, "lag {l}: {o} vs {direct}");
        }
    }

    #[test]
    fn sliding_matches_fresh_evaluation() {
        let y = signal(5000);
        let n = 64;
        let start = y.len() - 2 * n;
        let mut fresh = Correlator::new(&y[y.len() - n..], "y").unwrap();
        let mut sliding =
            SlidingCorrelator::new(&y, Correlator::new(&y[y.len() - n..], "y").unwrap(), start);
        loop {
            let i = sliding.index();
            let expected = fresh.coefficient(&y[i..i + n]);
            assert!(
                (sliding.coefficient() - expected).abs() < 1e-12,
                "window {i}: {} vs {expected}",
                sliding.coefficient()
            );
            if !sliding.step_back() {
                break;
            }
        }
    }

    /// The bound near a lag is C at most, and within the integer-lag loss of C at the best
    /// lag.
    #[test]
    fn the_bound_near_the_best_lag_is_below_c_and_close_to_it() {
        let y = signal(5000);
        let n = 170;
        let mut c = Correlator::new(&y[y.len() - n..], "y").unwrap();
        for i in (0..y.len() - n).step_by(97) {
            let x = &y[i..i + n];
            let exact = c.coefficient(x);
            let best = c.last_best_lag();
            for lag in [best, (best + 1) % n, (best + n - 1) % n, (best + 40) % n] {
                let (bound, at) = c.lower_bound_near(x, lag);
                assert!(
                    bound <= exact + 1e-12,
                    "window {i} lag {lag}: {bound} > {exact}"
                );
                let direct: f64 = (0..n).map(|k| x[k] * c.reference()[(k + at) % n]).sum();
                let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt() * c.reference_norm();
                assert!((bound - direct / norm).abs() < 1e-12, "lag {at}");
            }
            let (bound, at) = c.lower_bound_near(x, best);
            assert_eq!(at, best);
            assert!(exact - bound < 1e-3, "window {i}: {bound} vs {exact}");
        }
    }

    /// The fast position of the largest value is that of `max_by(total_cmp)`, on ties,
    /// signed zeros, NaN and infinities.
    #[test]
    fn last_largest_is_max_by_total_cmp() {
        let reference = |c: &[f64]| {
            c.iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map(|(m, _)| m)
        };
        let base: Vec<f64> = (0..37).map(|i| ((i * 7919) % 23) as f64 - 11.0).collect();
        let mut cases = vec![base.clone(), Vec::new(), vec![0.0; 9], vec![-3.0; 20]];
        for (i, v) in [
            (3, 11.0),
            (30, f64::NAN),
            (5, f64::INFINITY),
            (8, -0.0),
            (2, f64::NEG_INFINITY),
            (36, -f64::NAN),
        ] {
            let mut c = base.clone();
            c[i] = v;
            cases.push(c);
        }
        cases.push(vec![
            -0.0, 0.0, -0.0, -1.0, 0.0, -0.0, -2.0, -0.0, -5.0, -0.0,
        ]);
        cases.push(vec![-0.0; 12]);
        for c in &cases {
            assert_eq!(last_largest(c), reference(c), "{c:?}");
        }
    }

    #[test]
    fn a_shifted_period_correlates_to_one() {
        // One period of 100 samples; a window starting 37 samples later is the same period at
        // another phase.
        let y: Vec<f64> = (0..400)
            .map(|i| {
                let p = 2.0 * std::f64::consts::PI * i as f64 / 100.0;
                p.sin() + 0.2 * (3.0 * p).sin()
            })
            .collect();
        let mut c = Correlator::new(&y[300..400], "y").unwrap();
        assert!((c.coefficient(&y[37..137]) - 1.0).abs() < 1e-12);
    }
}
