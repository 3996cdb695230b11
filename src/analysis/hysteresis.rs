//! The hysteresis loop of the contact: friction force f1 against the relative displacement
//! x = y1 − y2 over one steady period (paper Fig. 5b and 7b, with and without Coriolis).
//!
//! - **Dissipated energy per cycle** `W = ∮ f1 dx` (J), by the trapezoidal rule over the
//!   closed polygon of the samples. f1 is the contact spring's force on the blade, so the
//!   relative motion does work `f1 dx` on the contact; over a cycle that is what friction
//!   dissipates (positive for the clockwise loops of a Jenkins element). For the Jenkins
//!   element at constant N driven through `x = X sin ωt`, `W = 4μN(X − μN/kd)` for
//!   `X > μN/kd` (tested against [`crate::model::JenkinsElement`]).
//! - **Stick, slip and separated fractions**: shares of the period's samples in each state (-).
//! - **Asymmetry**: a loop of odd-harmonic motion is point-symmetric about its centre,
//!   `(x, f)(t + T/2) = −(x, f)(t)`. The asymmetry index is
//!   `rms(f(t) + f(t + T/2)) / (2 rms f)` over the period (0 for a symmetric loop, 1 at most);
//!   the Coriolis term makes N, and so the slip force `±μN`, differ between the two halves.

use super::AnalysisError;
use super::record::{Record, interpolate_cubic, interpolate_linear};
use crate::model::ContactKind;

/// Energy `∮ f dx` (J for N and m) around the closed polygon through the points `(x, f)` (the
/// last point joins the first).
pub fn loop_area(x: &[f64], f: &[f64]) -> f64 {
    let n = x.len().min(f.len());
    if n < 2 {
        return 0.0;
    }
    (0..n)
        .map(|i| {
            let j = (i + 1) % n;
            0.5 * (f[i] + f[j]) * (x[j] - x[i])
        })
        .sum()
}

/// Half-period antisymmetry index of a signal sampled over at least 1.5 periods of
/// `period_samples` (fractional) samples: `rms(y(t) + y(t + T/2)) / (2 rms y)` over the first
/// period (-).
pub fn half_period_asymmetry(y: &[f64], period_samples: f64, smooth: bool) -> f64 {
    let n = period_samples.floor() as usize;
    let half = period_samples / 2.0;
    if n == 0 || (y.len() as f64) < period_samples + half {
        return f64::NAN;
    }
    let at = |x: f64| {
        if smooth {
            interpolate_cubic(y, x)
        } else {
            interpolate_linear(y, x)
        }
    };
    let (mut num, mut den) = (0.0, 0.0);
    for (i, &a) in y.iter().enumerate().take(n) {
        let b = at(i as f64 + half);
        num += (a + b) * (a + b);
        den += a * a;
    }
    if den == 0.0 {
        0.0
    } else {
        (num / n as f64).sqrt() / (2.0 * (den / n as f64).sqrt())
    }
}

/// One steady period of the contact.
#[derive(Debug, Clone, PartialEq)]
pub struct HysteresisLoop {
    /// Start time of the period (s).
    pub start_time: f64,
    /// Relative displacement y1 − y2 of each sample (m).
    pub relative_displacement: Vec<f64>,
    /// Friction force f1 of each sample (N).
    pub friction_force: Vec<f64>,
    /// Normal load N of each sample (N).
    pub normal_load: Vec<f64>,
    /// Energy dissipated per cycle `∮ f1 d(y1 − y2)` (J).
    pub dissipated_energy: f64,
    /// Share of the period in stick (-).
    pub stick_fraction: f64,
    /// Share of the period in slip (-).
    pub slip_fraction: f64,
    /// Share of the period separated (-).
    pub separated_fraction: f64,
    /// Range of f1 over the period (N): (min, max).
    pub force_range: (f64, f64),
    /// Range of y1 − y2 over the period (m): (min, max).
    pub displacement_range: (f64, f64),
    /// Range of N over the period (N): (min, max).
    pub normal_load_range: (f64, f64),
    /// Half-period asymmetry index of f1 (-) (module docs).
    pub force_asymmetry: f64,
    /// Half-period asymmetry index of y1 − y2 (-).
    pub displacement_asymmetry: f64,
}

fn range(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        })
}

impl HysteresisLoop {
    /// The loop over the last period `period` (s) of `record` (needs y2, f1, N, contact).
    pub fn last_period(record: &Record, period: f64) -> Result<Self, AnalysisError> {
        let y1 = &record.y1;
        let y2 = record.require(&record.y2, "y2")?;
        let f1 = record.require(&record.friction_force, "friction_force")?;
        let normal = record.require(&record.normal_load, "normal_load")?;
        let contact = record.require(&record.contact, "contact_state")?;
        let per = period / record.interval;
        let n = per.round() as usize;
        let needed = (1.5 * per).ceil() as usize + 1;
        if record.len() < needed {
            return Err(AnalysisError::RecordTooShort {
                signal: "f1",
                samples: record.len(),
                needed,
            });
        }
        let first = record.len() - n;
        let x: Vec<f64> = (first..record.len()).map(|i| y1[i] - y2[i]).collect();
        let f = f1[first..].to_vec();
        let states = &contact[first..];
        let share = |k: ContactKind| states.iter().filter(|&&s| s == k).count() as f64 / n as f64;
        // The asymmetry needs 1.5 periods: the last period's first half shifted by T/2.
        let a0 = record.len() - needed;
        let xa: Vec<f64> = (a0..record.len()).map(|i| y1[i] - y2[i]).collect();
        Ok(Self {
            start_time: record.time(first),
            dissipated_energy: loop_area(&x, &f),
            stick_fraction: share(ContactKind::Stick),
            slip_fraction: share(ContactKind::Slip),
            separated_fraction: share(ContactKind::Separated),
            force_range: range(&f),
            displacement_range: range(&x),
            normal_load_range: range(&normal[first..]),
            force_asymmetry: half_period_asymmetry(&f1[a0..], per, false),
            displacement_asymmetry: half_period_asymmetry(&xa, per, true),
            relative_displacement: x,
            friction_force: f,
            normal_load: normal[first..].to_vec(),
        })
    }
}
