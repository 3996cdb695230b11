//! The steady-state time t0 of a response (paper Section 3.2, Fig. 9): normalised
//! cross-correlation with the last excitation period, searched from back to front.
//!
//! # The algorithm
//!
//! The signal `y[0..N)` is sampled every `Δt` from `t_start`; `T` is the excitation period
//! (2π/ω0 for engine order 1) and `n = round(T/Δt)` the window length in samples.
//!
//! 1. **Reference**: the last period, `r = y[N−n .. N)`.
//! 2. **Windows**: the target window at start `i` is `y[i .. i+n)`, the same length as the
//!    reference; its coefficient `C(i)` is the maximum NCC over the lags within one period
//!    ([`super::correlation`]). A window is *steady* when `C(i) > flag` (default
//!    [`DEFAULT_FLAG`] = 0.999, the value the paper settles on with Fig. 10).
//! 3. **First window**: `i = N − 2n`, the period just before the reference. If it is not steady
//!    the record has no steady state ([`AnalysisError::NotSteady`]).
//! 4. **Bisection** ([`SearchMethod::Bisection`], the paper's method). Keep `k`, the start of the
//!    earliest window known to be steady (initially `N − 2n`), and a step `s` (initially `n`, one
//!    period). Repeat: if `k = 0`, stop; otherwise let `d = min(s, k)` and test the window at
//!    `i = k − d`. If it is steady, `k ← i` (move on with the same step). If not: stop if
//!    `d = 1`, else halve the step, `s ← ⌊d/2⌋`, and test again from `k`.
//! 5. **Linear scan** ([`SearchMethod::LinearScan`]): test `i = N − 2n, N − 2n − 1, …` with step 1
//!    and stop at the first window that is not steady; `k` is the window after it. Windows
//!    that a lower bound on C proves steady are not evaluated by FFT (see `linear_scan`); the
//!    result is that of evaluating every window, which a test checks against the sliding
//!    correlation of every window ([`correlation_trace`]).
//! 6. **Result**: `t0 = t_start + k·Δt`, the start of the earliest window of the chain of steady
//!    windows that the search walked; the window one sample earlier is the one that stopped it
//!    (none if `k = 0`: steady from the record's start).
//!
//! On a clean switch to periodicity (`C` falls monotonically going back) both methods stop at the
//! same window; the bisection needs about `(N − n − k)/n + log2 n` correlations, the scan
//! `N − 2n − k + 2`. Where `C` is not monotonic, e.g. when a decaying free vibration beats
//! against the forced response and `C` oscillates about `flag`, the bisection may step over a
//! short run of failing windows (shorter than its current step) and report an earlier t0 than
//! the scan: the scan gives the *last* failure going back, the bisection the first failure that
//! its coarse-to-fine walk happens to land on. [`correlation_trace`] shows C for every window,
//! which makes such jumps visible.

use super::AnalysisError;
use super::correlation::{Correlator, MIN_WINDOW, SlidingCorrelator};

/// The paper's threshold on the correlation coefficient C (Section 3.2, Fig. 10).
pub const DEFAULT_FLAG: f64 = 0.999;

/// A uniformly sampled signal with its name (for messages).
#[derive(Debug, Clone, Copy)]
pub struct Signal<'a> {
    /// Name, e.g. `y1` or `y1'` (used in errors and warnings).
    pub name: &'static str,
    /// Samples (signal unit).
    pub values: &'a [f64],
    /// Time of the first sample (s).
    pub start_time: f64,
    /// Sample interval Δt (s).
    pub interval: f64,
}

impl Signal<'_> {
    /// Time of sample `i` (s).
    pub fn time(&self, i: usize) -> f64 {
        self.start_time + i as f64 * self.interval
    }
}

/// How to walk the windows (module docs, steps 4 and 5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SearchMethod {
    /// Step halved on each failing window, from one period down to one sample (the paper's).
    Bisection,
    /// Step of one sample, stopping at the first failing window.
    LinearScan,
}

impl SearchMethod {
    /// Name used in output (`bisection`, `linear`).
    pub fn name(self) -> &'static str {
        match self {
            SearchMethod::Bisection => "bisection",
            SearchMethod::LinearScan => "linear",
        }
    }
}

/// Settings of the steady-state search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyStateSearch {
    /// Threshold on C (-): a window is steady while C > flag; 0 < flag < 1.
    pub flag: f64,
    /// Bisection or linear scan.
    pub method: SearchMethod,
}

impl Default for SteadyStateSearch {
    fn default() -> Self {
        Self {
            flag: DEFAULT_FLAG,
            method: SearchMethod::Bisection,
        }
    }
}

/// The window that stopped a search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FailingWindow {
    /// Start index of the window (samples).
    pub index: usize,
    /// Start time of the window (s).
    pub time: f64,
    /// Its coefficient C (-), at most `flag`.
    pub correlation: f64,
}

/// The result of a steady-state search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyState {
    /// Steady-state time t0 (s).
    pub time: f64,
    /// Sample index of t0.
    pub index: usize,
    /// Window length n (samples).
    pub window: usize,
    /// Number of windows whose coefficient C the method decides: every window it tests (for
    /// the linear scan, one per sample from `N − 2n` back to the failing window).
    pub correlations: usize,
    /// Of these, the ones whose C was computed (by FFT or by the sliding update); both methods
    /// certify the others steady by a lower bound of C (`linear_scan`, and the bisection when
    /// its windows are not traced: `search_windows`), which gives the same t0 at a fraction
    /// of the cost. (The traced bisection evaluates every window, as before 2026-12-25.)
    pub evaluations: usize,
    /// The window just before t0, which is not steady (none when steady from the start).
    pub failing: Option<FailingWindow>,
    /// Method used.
    pub method: SearchMethod,
    /// Threshold used (-).
    pub flag: f64,
}

/// Window length n = round(T/Δt) (samples) for period `period` (s) and interval `interval` (s).
pub fn window_samples(period: f64, interval: f64) -> Result<usize, AnalysisError> {
    if !(period > 0.0 && period.is_finite()) {
        return Err(AnalysisError::InvalidSetting {
            name: "period",
            value: period,
            allowed: "a finite period T > 0 s",
        });
    }
    if !(interval > 0.0 && interval.is_finite()) {
        return Err(AnalysisError::InvalidSetting {
            name: "interval",
            value: interval,
            allowed: "a finite sample interval > 0 s",
        });
    }
    let n = (period / interval).round();
    if n < MIN_WINDOW as f64 {
        return Err(AnalysisError::PeriodTooShort {
            samples: n as usize,
            minimum: MIN_WINDOW,
        });
    }
    Ok(n as usize)
}

fn check_flag(flag: f64) -> Result<(), AnalysisError> {
    if flag > 0.0 && flag < 1.0 {
        Ok(())
    } else {
        Err(AnalysisError::InvalidSetting {
            name: "flag",
            value: flag,
            allowed: "a threshold 0 < flag < 1",
        })
    }
}

/// Window length, and the check that the record holds the reference and one window before it.
fn prepare(signal: &Signal<'_>, period: f64) -> Result<(usize, Correlator), AnalysisError> {
    let n = window_samples(period, signal.interval)?;
    let len = signal.values.len();
    if len < 2 * n {
        return Err(AnalysisError::RecordTooShort {
            signal: signal.name,
            samples: len,
            needed: 2 * n,
        });
    }
    let correlator = Correlator::new(&signal.values[len - n..], signal.name)?;
    Ok((n, correlator))
}

/// t0 of `signal` for excitation period `period` (s) (module docs).
pub fn steady_state_time(
    signal: &Signal<'_>,
    period: f64,
    search: &SteadyStateSearch,
) -> Result<SteadyState, AnalysisError> {
    search_windows(signal, period, search, None)
}

/// The same, also returning every window the search evaluated as `(start time (s), C)`, in
/// the order evaluated (for the linear scan: one per sample from the back to t0).
pub fn steady_state_time_traced(
    signal: &Signal<'_>,
    period: f64,
    search: &SteadyStateSearch,
) -> Result<(SteadyState, Vec<(f64, f64)>), AnalysisError> {
    let mut path = Vec::new();
    let s = search_windows(
        signal,
        period,
        search,
        Some(&mut |i, c| path.push((signal.time(i), c))),
    )?;
    Ok((s, path))
}

/// The search of the module docs. With `visit`, every window the method tests is evaluated
/// and passed to it as `(start index, C)`. Without, the bisection decides a window by the
/// lower bound of C near the best lag of the window before
/// ([`Correlator::lower_bound_near`]) where that bound exceeds `flag`, and evaluates C only
/// where it does not: the same windows are tested with the same outcome, so t0, the failing
/// window and its C are those of evaluating every window, at a fraction of the cost
/// (`evaluations` counts the windows whose C was computed).
fn search_windows(
    signal: &Signal<'_>,
    period: f64,
    search: &SteadyStateSearch,
    mut visit: Option<&mut dyn FnMut(usize, f64)>,
) -> Result<SteadyState, AnalysisError> {
    check_flag(search.flag)?;
    let (n, mut correlator) = prepare(signal, period)?;
    let y = signal.values;
    let first = y.len() - 2 * n;
    let flag = search.flag;
    let not_steady = |c: f64| AnalysisError::NotSteady {
        signal: signal.name,
        correlation: c,
        flag,
    };
    let mut evaluations = 0;
    let (index, correlations, failing) = match search.method {
        SearchMethod::Bisection => {
            let c = correlator.coefficient(&y[first..first + n]);
            if let Some(visit) = visit.as_mut() {
                visit(first, c);
            }
            if c <= flag {
                return Err(not_steady(c));
            }
            // The lag of the largest correlation of the last window decided (module docs).
            let mut lag = correlator.last_best_lag();
            let certify = visit.is_none();
            let mut k = first;
            let mut step = n;
            let mut count = 1;
            evaluations = 1;
            let mut failing = None;
            while k > 0 {
                let d = step.min(k);
                let i = k - d;
                let x = &y[i..i + n];
                count += 1;
                let steady = if certify {
                    let (bound, at) = correlator.lower_bound_near(x, lag);
                    lag = at;
                    bound > flag + CERTIFY_MARGIN
                } else {
                    false
                };
                if !steady {
                    let c = correlator.coefficient(x);
                    evaluations += 1;
                    lag = correlator.last_best_lag();
                    if let Some(visit) = visit.as_mut() {
                        visit(i, c);
                    }
                    if c <= flag {
                        failing = Some((i, c));
                        if d == 1 {
                            break;
                        }
                        step = d / 2;
                        continue;
                    }
                }
                k = i;
            }
            // The search ends on a failure with step 1 (the window at k − 1) or at k = 0.
            let failing = if k == 0 { None } else { failing };
            (k, count, failing)
        }
        SearchMethod::LinearScan => {
            let (count, failing) = linear_scan(
                y,
                correlator,
                first,
                flag,
                &mut evaluations,
                visit.unwrap_or(&mut |_, _| {}),
            );
            match failing {
                Some((i, c)) if i == first => return Err(not_steady(c)),
                Some((i, c)) => (i + 1, count, Some((i, c))),
                None => (0, count, None),
            }
        }
    };
    Ok(SteadyState {
        time: signal.time(index),
        index,
        window: n,
        correlations,
        evaluations,
        failing: failing.map(|(i, c)| FailingWindow {
            index: i,
            time: signal.time(i),
            correlation: c,
        }),
        method: search.method,
        flag,
    })
}

/// C for every window of a signal (module docs): `values[i]` is C of the window starting at
/// sample `i`, for `i = 0 ..= N − 2n`.
#[derive(Debug, Clone, PartialEq)]
pub struct CorrelationTrace {
    /// Time of sample 0 (s).
    pub start_time: f64,
    /// Sample interval (s).
    pub interval: f64,
    /// Window length n (samples).
    pub window: usize,
    /// C of each window (-).
    pub values: Vec<f64>,
}

impl CorrelationTrace {
    /// The linear scan's t0 (s) for threshold `flag`: the start of the window after the last
    /// failing one (none if the first window fails).
    pub fn linear_scan_time(&self, flag: f64) -> Option<f64> {
        let last = self.values.len().checked_sub(1)?;
        if self.values[last] <= flag {
            return None;
        }
        let k = match self.values.iter().rposition(|&c| c <= flag) {
            Some(i) => i + 1,
            None => 0,
        };
        Some(self.start_time + k as f64 * self.interval)
    }

    /// Start times (s) of the windows with `C ≤ flag` that lie after `from` (s), i.e. failing
    /// windows that a search ending at `from` stepped over.
    pub fn failing_after(&self, flag: f64, from: f64) -> Vec<f64> {
        self.values
            .iter()
            .enumerate()
            .map(|(i, &c)| (self.start_time + i as f64 * self.interval, c))
            .filter(|&(t, c)| t > from && c <= flag)
            .map(|(t, _)| t)
            .collect()
    }
}

/// C of every window of `signal` from `N − 2n` back to 0, by the sliding correlation.
pub fn correlation_trace(
    signal: &Signal<'_>,
    period: f64,
) -> Result<CorrelationTrace, AnalysisError> {
    let (n, correlator) = prepare(signal, period)?;
    let first = signal.values.len() - 2 * n;
    let mut values = vec![0.0; first + 1];
    let mut sliding = SlidingCorrelator::new(signal.values, correlator, first);
    loop {
        values[sliding.index()] = sliding.coefficient();
        if !sliding.step_back() {
            break;
        }
    }
    Ok(CorrelationTrace {
        start_time: signal.start_time,
        interval: signal.interval,
        window: n,
        values,
    })
}

/// Safety added to `flag` before a window is certified steady by the bound (covers rounding
/// in the running sums).
const CERTIFY_MARGIN: f64 = 1e-9;

/// Lags on each side of the best one whose correlation the linear scan tracks between exact
/// evaluations (the best lag drifts when the period is not a whole number of samples).
const TRACKED_LAGS: usize = 3;

/// The linear scan from window `first` towards 0, stopping at the first window with
/// `C ≤ flag`. Returns the windows decided and the failing window, if any.
///
/// Exactly the plain step-1 scan, done faster. Moving the window back by one sample changes
/// the circular correlation by `c_{j−1}[L−1] = c_j[L] + d_{j−1} r[L−1]` with
/// `d_m = y[m] − y[m+n]`. After an exact (FFT) evaluation at window `i`, the scan carries
/// the exact values of the best lag and of [`TRACKED_LAGS`] lags on each side along this
/// recursion, O(1) per lag and window, together with the window's energy. The largest tracked
/// value is a lower bound of `max_L c_j[L]`, so `C(j)` is at least that value over
/// `‖x_j‖ ‖r‖` (the parabolic refinement only raises C). Windows whose bound exceeds `flag`
/// are steady without a full evaluation; at the first window whose bound does not, the scan
/// evaluates exactly again. In steady state the tracked lag stays the best one for many
/// periods, so a few evaluations cover the whole steady part.
fn linear_scan(
    y: &[f64],
    mut correlator: Correlator,
    first: usize,
    flag: f64,
    evaluations: &mut usize,
    visit: &mut dyn FnMut(usize, f64),
) -> (usize, Option<(usize, f64)>) {
    const WIDTH: usize = 2 * TRACKED_LAGS + 1;
    let n = correlator.window();
    let r_norm = correlator.reference_norm();
    // The reference twice over: the tracked lags `base .. base + WIDTH` (mod n) are one
    // contiguous slice of it.
    let doubled = correlator.doubled_reference().to_vec();
    // A window is certified when largest² > (flag + margin)² ‖x‖² ‖r‖² with largest > 0:
    // `largest / (‖x‖ ‖r‖) > flag + margin` without a root or a division per window.
    let threshold = (flag + CERTIFY_MARGIN) * (flag + CERTIFY_MARGIN) * r_norm * r_norm;
    let mut value = [0.0f64; WIDTH];
    let mut i = first;
    loop {
        let x = &y[i..i + n];
        let c = correlator.evaluate(x).coefficient;
        *evaluations += 1;
        visit(i, c);
        if c <= flag {
            return (first - i + 1, Some((i, c)));
        }
        let lags = correlator.last_lags();
        let best = correlator.last_best_lag();
        // The lag of value[0]; value[k] is the lag base + k (mod n).
        let mut base = (best + n - TRACKED_LAGS) % n;
        for (k, v) in value.iter_mut().enumerate() {
            *v = lags[(base + k) % n];
        }
        let mut energy = x.iter().map(|v| v * v).sum::<f64>();
        // Walk back while the bound certifies the next window.
        let mut j = i;
        while j > 0 {
            let (entering, leaving) = (y[j - 1], y[j - 1 + n]);
            let d = entering - leaving;
            base = if base == 0 { n - 1 } else { base - 1 };
            let r = &doubled[base..base + WIDTH];
            let mut largest = f64::NEG_INFINITY;
            for (v, rv) in value.iter_mut().zip(r) {
                *v += d * rv;
                largest = if *v > largest { *v } else { largest };
            }
            energy += entering * entering - leaving * leaving;
            if !(largest > 0.0 && energy > 0.0 && largest * largest > threshold * energy) {
                break;
            }
            j -= 1;
        }
        if j == 0 {
            return (first + 1, None);
        }
        // Window j − 1 is not certified: evaluate it.
        i = j - 1;
    }
}

/// The bisection and the linear scan on the same signal, and the failing windows that the
/// bisection stepped over (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct MethodComparison {
    /// The paper's bisection.
    pub bisection: SteadyState,
    /// The linear scan.
    pub linear: SteadyState,
    /// The windows the bisection evaluated, as (start time (s), C), in order.
    pub bisection_path: Vec<(f64, f64)>,
    /// C of every window.
    pub trace: CorrelationTrace,
    /// Failing windows (C ≤ flag) that start after the bisection's t0: the ones it stepped
    /// over (0 when both agree).
    pub stepped_over: usize,
}

impl MethodComparison {
    /// Both searches on `signal` with threshold `flag` (-).
    pub fn new(signal: &Signal<'_>, period: f64, flag: f64) -> Result<Self, AnalysisError> {
        let search = |method| SteadyStateSearch { flag, method };
        let (bisection, bisection_path) =
            steady_state_time_traced(signal, period, &search(SearchMethod::Bisection))?;
        let linear = steady_state_time(signal, period, &search(SearchMethod::LinearScan))?;
        let trace = correlation_trace(signal, period)?;
        let stepped_over = trace.values[bisection.index.min(trace.values.len())..]
            .iter()
            .filter(|&&c| c <= flag)
            .count();
        Ok(Self {
            bisection,
            linear,
            bisection_path,
            trace,
            stepped_over,
        })
    }
}
