//! Streaming statistics of a run: peaks, ranges, transitions, energy. Pure: fed one
//! [`Sample`] at a time, it keeps no history and does no I/O.
//!
//! Peaks and ranges are refined between samples: where a signal's rate changes sign inside an
//! output interval, the cubic Hermite interpolant through both ends (value and rate) is
//! maximised, so the extremum converges like the integrator (O(h^4)) instead of like the
//! sampling (O(h^2)). y1 and N are continuously differentiable. f1 is not: at a stick→slip
//! transition its slope drops from `kd (ẏ1 − ẏ2)` to `s μ Ṅ`, and a Hermite interpolant across
//! that kink overshoots. f1 is therefore refined only between two samples in slip (where
//! `f1 = s μ N` is smooth); its extremes elsewhere are at transitions, where `|f1| = μN` is
//! bracketed by the slip samples around them.

use crate::integrator::{
    DiscSample, DiscSimulation, DiscTransition, EnergyAccount, Sample, TransitionCounts,
    TransitionEvent,
};
use crate::model::ContactKind;
use serde::Serialize;

/// Smallest and largest value seen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Range {
    /// Minimum.
    pub min: f64,
    /// Maximum.
    pub max: f64,
}

impl Default for Range {
    fn default() -> Self {
        Self {
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }
}

impl Range {
    fn observe(&mut self, x: f64) {
        self.min = self.min.min(x);
        self.max = self.max.max(x);
    }
}

/// Range of a signal with its rate, refined between samples.
#[derive(Debug, Clone, Copy, Default)]
pub struct RangeTracker {
    range: Range,
    last: Option<(f64, f64, f64)>,
}

impl RangeTracker {
    /// Feeds the sample `(t, y, ẏ)`; `smooth` says whether the signal is continuously
    /// differentiable since the previous sample (refinement is skipped if not).
    #[inline(always)]
    pub fn observe(&mut self, t: f64, y: f64, rate: f64, smooth: bool) {
        self.range.observe(y);
        if let Some((t0, y0, r0)) = self.last.filter(|_| smooth)
            && r0.signum() != rate.signum()
        {
            self.refine(t0, y0, r0, t, y, rate);
        }
        self.last = Some((t, y, rate));
    }

    /// The interior extremes of the interpolant between two samples whose rates differ in
    /// sign (a few in a thousand samples: out of the line of [`RangeTracker::observe`]).
    #[cold]
    #[inline(never)]
    fn refine(&mut self, t0: f64, y0: f64, r0: f64, t: f64, y: f64, rate: f64) {
        for (_, value) in hermite_critical_points(t0, y0, r0, t, y, rate)
            .into_iter()
            .flatten()
        {
            self.range.observe(value);
        }
    }

    /// The range so far.
    pub fn range(&self) -> Range {
        self.range
    }
}

/// Largest |x| of a signal and when it occurred.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Peak {
    /// max |x| (signal unit).
    pub value: f64,
    /// Time of the peak (s).
    pub time: f64,
}

/// Interior critical points `(time, value)` of the cubic Hermite interpolant on `[t0, t1]`
/// through `(y0, v0)` and `(y1, v1)`.
pub fn hermite_critical_points(
    t0: f64,
    y0: f64,
    v0: f64,
    t1: f64,
    y1: f64,
    v1: f64,
) -> [Option<(f64, f64)>; 2] {
    let h = t1 - t0;
    if h <= 0.0 {
        return [None, None];
    }
    // p(s) = a s^3 + b s^2 + c s + d on s in [0, 1], p' = 3a s^2 + 2b s + c.
    let (m0, m1) = (v0 * h, v1 * h);
    let a = 2.0 * y0 + m0 - 2.0 * y1 + m1;
    let b = -3.0 * y0 - 2.0 * m0 + 3.0 * y1 - m1;
    let c = m0;
    let p = |s: f64| ((a * s + b) * s + c) * s + y0;
    let roots: [Option<f64>; 2] = if (3.0 * a).abs() < 1e-300 {
        [(b != 0.0).then(|| -c / (2.0 * b)), None]
    } else {
        let disc = 4.0 * b * b - 12.0 * a * c;
        if disc < 0.0 {
            [None, None]
        } else {
            let q = -0.5 * (2.0 * b + (2.0 * b).signum() * disc.sqrt());
            let r1 = q / (3.0 * a);
            let r2 = if q != 0.0 { c / q } else { r1 };
            [Some(r1), Some(r2)]
        }
    };
    roots.map(|r| {
        r.filter(|s| (0.0..=1.0).contains(s))
            .map(|s| (t0 + s * h, p(s)))
    })
}

/// The critical point of largest magnitude, if any (see [`hermite_critical_points`]).
pub fn hermite_extremum(
    t0: f64,
    y0: f64,
    v0: f64,
    t1: f64,
    y1: f64,
    v1: f64,
) -> Option<(f64, f64)> {
    hermite_critical_points(t0, y0, v0, t1, y1, v1)
        .into_iter()
        .flatten()
        .max_by(|x, y| x.1.abs().total_cmp(&y.1.abs()))
}

/// Peak tracker for one displacement signal with its velocity.
#[derive(Debug, Clone, Copy, Default)]
pub struct PeakTracker {
    peak: Peak,
    last: Option<(f64, f64, f64)>,
}

impl PeakTracker {
    /// Feeds the sample `(t, y, v)`.
    #[inline(always)]
    pub fn observe(&mut self, t: f64, y: f64, v: f64) {
        if !y.is_finite() {
            return;
        }
        self.consider(t, y);
        if let Some((t0, y0, v0)) = self.last
            && v0.signum() != v.signum()
        {
            self.refine(t0, y0, v0, t, y, v);
        }
        self.last = Some((t, y, v));
    }

    #[inline(always)]
    fn consider(&mut self, time: f64, value: f64) {
        if value.abs() > self.peak.value {
            self.peak = Peak {
                value: value.abs(),
                time,
            };
        }
    }

    /// The extremum of the interpolant between two samples whose velocities differ in sign
    /// (out of the line of [`PeakTracker::observe`]).
    #[cold]
    #[inline(never)]
    fn refine(&mut self, t0: f64, y0: f64, v0: f64, t: f64, y: f64, v: f64) {
        if let Some((te, ye)) = hermite_extremum(t0, y0, v0, t, y, v) {
            self.consider(te, ye);
        }
    }

    /// The peak so far.
    pub fn peak(&self) -> Peak {
        self.peak
    }
}

/// Wall-clock nanoseconds per step (0 without steps).
fn ns_per_step(wall_time_s: f64, steps: u64) -> f64 {
    if steps > 0 {
        wall_time_s * 1e9 / steps as f64
    } else {
        0.0
    }
}

/// Simulated seconds per wall-clock second (0 without wall time).
fn real_time_factor(simulated_s: f64, wall_time_s: f64) -> f64 {
    if wall_time_s > 0.0 {
        simulated_s / wall_time_s
    } else {
        0.0
    }
}

/// Summary of a run (`summary.json` of `blade_sim run`; every key is documented in docs/analysis.md).
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// Simulated time at the end (s).
    pub simulated_time_s: f64,
    /// Integration steps.
    pub steps: u64,
    /// Peak |y1| of the damped blade (m).
    pub max_abs_y1_damped_m: Peak,
    /// Peak |y1'| of the undamped blade (m) (null without baseline).
    pub max_abs_y1_undamped_m: Option<Peak>,
    /// y1 of the damped blade at the end (m): what a comparison of integrators reads.
    pub final_y1_damped_m: f64,
    /// y1' of the undamped blade at the end (m) (null without baseline).
    pub final_y1_undamped_m: Option<f64>,
    /// Range of the normal load N over the run (N).
    pub normal_load_n: Range,
    /// Range of the friction force f1 over the run (N).
    pub friction_force_n: Range,
    /// Contact transitions by kind.
    pub transitions: TransitionCounts,
    /// Energy account (J) (null unless `integration.energy_account` is true).
    pub energy_j: Option<EnergyAccount>,
    /// Energy stored at the end (kinetic + elastic incl. contact spring) (J).
    pub stored_energy_j: f64,
    /// (input − stored − dissipated) / input: the energy balance residual (-) (null unless
    /// the energy account is kept).
    pub energy_balance_residual: Option<f64>,
    /// Wall-clock time of the integration (s).
    pub wall_time_s: f64,
    /// Wall-clock nanoseconds per integration step (both blades) (ns).
    pub ns_per_step: f64,
    /// Simulated seconds per wall-clock second (-).
    pub real_time_factor: f64,
}

/// Accumulates a [`RunSummary`] sample by sample.
#[derive(Debug, Clone, Default)]
pub struct SummaryAccumulator {
    damped: PeakTracker,
    undamped: PeakTracker,
    has_baseline: bool,
    contact: ContactRanges,
    last_time: f64,
    last_y1: f64,
    last_undamped_y1: f64,
}

/// The ranges of the normal load N and the friction force f1 over a run, refined between
/// samples (f1 only inside slip, where it is smooth) and including the values at located
/// transitions: the part of the summary that an analysis of a run keeps.
#[derive(Debug, Clone, Copy, Default)]
pub struct ContactRanges {
    normal_load: RangeTracker,
    friction_force: RangeTracker,
    slipping: bool,
    last_friction_sign: f64,
}

impl ContactRanges {
    /// Feeds one sample.
    #[inline(always)]
    pub fn observe(&mut self, s: &Sample) {
        self.normal_load
            .observe(s.time, s.normal_load, s.normal_load_rate, true);
        let slipping = s.contact == ContactKind::Slip;
        let smooth =
            slipping && self.slipping && s.friction_force.signum() == self.last_friction_sign;
        self.friction_force
            .observe(s.time, s.friction_force, s.friction_force_rate, smooth);
        self.slipping = slipping;
        self.last_friction_sign = s.friction_force.signum();
    }

    /// Feeds a transition located inside a step: N and f1 there are exact values between the
    /// samples (the extremes of |f1| are often at a stick→slip transition).
    pub fn observe_event(&mut self, e: &TransitionEvent) {
        self.normal_load.range.observe(e.normal_load);
        self.friction_force.range.observe(e.friction_force);
    }

    /// Range of N so far (N).
    pub fn normal_load(&self) -> Range {
        self.normal_load.range()
    }

    /// Range of f1 so far (N).
    pub fn friction_force(&self) -> Range {
        self.friction_force.range()
    }
}

/// The contact's ranges alone: every sample and every located transition.
impl crate::session::Sink for ContactRanges {
    #[inline(always)]
    fn sample(&mut self, _step: u64, s: &Sample) -> Result<(), crate::session::SinkError> {
        self.observe(s);
        Ok(())
    }
    fn transition(&mut self, e: &TransitionEvent) {
        self.observe_event(e);
    }
}

impl SummaryAccumulator {
    /// An empty accumulator.
    pub fn new() -> Self {
        Self::default()
    }

    /// Feeds one sample.
    #[inline(always)]
    pub fn observe(&mut self, s: &Sample) {
        self.damped.observe(s.time, s.y1, s.v1);
        if s.undamped_y1.is_finite() {
            self.has_baseline = true;
            self.undamped.observe(s.time, s.undamped_y1, s.undamped_v1);
        }
        self.contact.observe(s);
        self.last_time = s.time;
        self.last_y1 = s.y1;
        self.last_undamped_y1 = s.undamped_y1;
    }

    /// Feeds a transition located inside a step (see [`ContactRanges::observe_event`]).
    pub fn observe_event(&mut self, e: &TransitionEvent) {
        self.contact.observe_event(e);
    }

    /// The summary, given the integrator's totals and the wall time the shell measured.
    pub fn finish(
        &self,
        steps: u64,
        transitions: TransitionCounts,
        energy: Option<EnergyAccount>,
        stored_energy: f64,
        wall_time_s: f64,
    ) -> RunSummary {
        let residual = energy.map(|e| {
            if e.input != 0.0 {
                (e.input - stored_energy - e.dissipated()) / e.input
            } else {
                0.0
            }
        });
        RunSummary {
            simulated_time_s: self.last_time,
            steps,
            max_abs_y1_damped_m: self.damped.peak(),
            max_abs_y1_undamped_m: self.has_baseline.then(|| self.undamped.peak()),
            final_y1_damped_m: self.last_y1,
            final_y1_undamped_m: self.has_baseline.then_some(self.last_undamped_y1),
            normal_load_n: self.contact.normal_load(),
            friction_force_n: self.contact.friction_force(),
            transitions,
            energy_j: energy,
            stored_energy_j: stored_energy,
            energy_balance_residual: residual,
            wall_time_s,
            ns_per_step: ns_per_step(wall_time_s, steps),
            real_time_factor: real_time_factor(self.last_time, wall_time_s),
        }
    }
}

/// The summary of a run: every sample and every located transition.
impl crate::session::Sink for SummaryAccumulator {
    #[inline(always)]
    fn sample(&mut self, _step: u64, s: &Sample) -> Result<(), crate::session::SinkError> {
        self.observe(s);
        Ok(())
    }
    fn transition(&mut self, e: &TransitionEvent) {
        self.observe_event(e);
    }
}
/// One blade of the disc's summary.
#[derive(Debug, Clone, Serialize)]
pub struct BladeSummary {
    /// The blade j (damper j sits between it and blade j+1).
    pub blade: usize,
    /// Peak |y1_j| of the damped disc's blade (m).
    pub max_abs_y1_damped_m: Peak,
    /// Peak |y1_j| of the undamped disc's blade (m) (null without baseline).
    pub max_abs_y1_undamped_m: Option<Peak>,
    /// Range of damper j's normal load N_j (N).
    pub normal_load_n: Range,
    /// Range of contact A's friction force (damper j on blade j) (N).
    pub friction_force_a_n: Range,
    /// Range of contact B's friction force (damper j on blade j+1) (N).
    pub friction_force_b_n: Range,
}

/// Summary of a run of the bladed disc (`summary.json` of `blade_sim disc run`; every key is
/// documented in docs/disc.md).
#[derive(Debug, Clone, Serialize)]
pub struct DiscSummary {
    /// Simulated time at the end (s).
    pub simulated_time_s: f64,
    /// Integration steps.
    pub steps: u64,
    /// Blades N.
    pub blades: usize,
    /// The forcing's nodal diameter n.
    pub nodal_diameter: usize,
    /// The blade whose peak |y1| is the largest.
    pub worst_blade: usize,
    /// Its peak |y1| (m).
    pub max_abs_y1_damped_m: Peak,
    /// The largest peak |y1| of the undamped disc's blades (m) (null without baseline).
    pub max_abs_y1_undamped_m: Option<Peak>,
    /// The worst blade's peak over the mean of every blade's peak (-): 1 when the blades
    /// respond alike, above 1 where mistuning localises the response.
    pub worst_over_mean: f64,
    /// Contact transitions by kind, over all 2N contacts.
    pub transitions: TransitionCounts,
    /// Each blade.
    pub per_blade: Vec<BladeSummary>,
    /// Wall-clock time of the integration (s).
    pub wall_time_s: f64,
    /// Wall-clock nanoseconds per integration step (the whole disc) (ns).
    pub ns_per_step: f64,
    /// Simulated seconds per wall-clock second (-).
    pub real_time_factor: f64,
}

/// Accumulates a [`DiscSummary`] sample by sample.
#[derive(Debug, Clone, Default)]
pub struct DiscSummaryAccumulator {
    damped: Vec<PeakTracker>,
    undamped: Vec<PeakTracker>,
    has_baseline: bool,
    normal_load: Vec<Range>,
    friction: Vec<[Range; 2]>,
    last_time: f64,
}

impl DiscSummaryAccumulator {
    /// An empty accumulator.
    pub fn new() -> Self {
        Self::default()
    }

    /// Feeds one sample.
    pub fn observe(&mut self, s: &DiscSample) {
        let n = s.sectors.len();
        if self.damped.len() != n {
            *self = Self {
                damped: vec![PeakTracker::default(); n],
                undamped: vec![PeakTracker::default(); n],
                normal_load: vec![Range::default(); n],
                friction: vec![[Range::default(); 2]; n],
                ..Self::default()
            };
        }
        for (j, b) in s.sectors.iter().enumerate() {
            self.damped[j].observe(s.time, b.y1, b.v1);
            if b.undamped_y1.is_finite() {
                self.has_baseline = true;
                self.undamped[j].observe(s.time, b.undamped_y1, b.undamped_v1);
            }
            self.normal_load[j].observe(b.normal_load);
            self.friction[j][0].observe(b.friction_force[0]);
            self.friction[j][1].observe(b.friction_force[1]);
        }
        self.last_time = s.time;
    }

    /// Feeds a transition located inside a step (its force and load are exact values
    /// between the samples).
    pub fn observe_event(&mut self, e: &DiscTransition) {
        if let Some(r) = self.friction.get_mut(e.damper) {
            r[e.side as usize].observe(e.friction_force);
            self.normal_load[e.damper].observe(e.normal_load);
        }
    }

    /// The summary, given the integrator's totals and the wall time the shell measured.
    pub fn finish(
        &self,
        steps: u64,
        nodal_diameter: usize,
        transitions: TransitionCounts,
        wall_time_s: f64,
    ) -> DiscSummary {
        let per_blade: Vec<BladeSummary> = (0..self.damped.len())
            .map(|j| BladeSummary {
                blade: j,
                max_abs_y1_damped_m: self.damped[j].peak(),
                max_abs_y1_undamped_m: self.has_baseline.then(|| self.undamped[j].peak()),
                normal_load_n: self.normal_load[j],
                friction_force_a_n: self.friction[j][0],
                friction_force_b_n: self.friction[j][1],
            })
            .collect();
        let worst = per_blade
            .iter()
            .max_by(|a, b| {
                a.max_abs_y1_damped_m
                    .value
                    .total_cmp(&b.max_abs_y1_damped_m.value)
            })
            .map_or(0, |b| b.blade);
        let peak = per_blade
            .get(worst)
            .map_or(Peak::default(), |b| b.max_abs_y1_damped_m);
        let mean = per_blade
            .iter()
            .map(|b| b.max_abs_y1_damped_m.value)
            .sum::<f64>()
            / per_blade.len().max(1) as f64;
        DiscSummary {
            simulated_time_s: self.last_time,
            steps,
            blades: per_blade.len(),
            nodal_diameter,
            worst_blade: worst,
            max_abs_y1_damped_m: peak,
            max_abs_y1_undamped_m: self.has_baseline.then(|| {
                per_blade
                    .iter()
                    .filter_map(|b| b.max_abs_y1_undamped_m)
                    .max_by(|a, b| a.value.total_cmp(&b.value))
                    .unwrap_or_default()
            }),
            worst_over_mean: if mean > 0.0 { peak.value / mean } else { 1.0 },
            transitions,
            per_blade,
            wall_time_s,
            ns_per_step: ns_per_step(wall_time_s, steps),
            real_time_factor: real_time_factor(self.last_time, wall_time_s),
        }
    }
}

/// The summary of a disc's run: every sample and every located transition.
impl crate::session::Sink<DiscSimulation> for DiscSummaryAccumulator {
    fn sample(&mut self, _step: u64, s: &DiscSample) -> Result<(), crate::session::SinkError> {
        self.observe(s);
        Ok(())
    }
    fn transition(&mut self, e: &DiscTransition) {
        self.observe_event(e);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite_finds_peak_of_cosine_between_samples() {
        // y = cos(t) peaks at t = 0, between samples at -3h/8 and 5h/8. The cubic Hermite
        // interpolant's error is bounded by h^4 max|y(4)| / 384, so the refined peak converges
        // as h^4 while the best sample is off by about (3h/8)^2 / 2.
        for h in [0.08_f64, 0.04, 0.02] {
            let (t0, t1) = (-3.0 * h / 8.0, 5.0 * h / 8.0);
            let (te, ye) =
                hermite_extremum(t0, t0.cos(), -t0.sin(), t1, t1.cos(), -t1.sin()).unwrap();
            assert!(te.abs() < h * 1e-2, "{te}");
            assert!((ye - 1.0).abs() <= h.powi(4) / 384.0, "h = {h}: {ye}");
            assert!((ye - 1.0).abs() < (1.0 - t0.cos()) / 100.0);
        }
    }
}
