//! The design curve: the resonant peak of the balance against a parameter, each peak refined by
//! a parabola through the curve's largest points.

use super::*;

/// What a design curve is asked for: the parameter sweep, and the frequency-response curve at
/// each of its points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignRequest {
    /// How the curve at each point is swept.
    pub kind: KindOf,
    /// Swept range of each curve (rad/s); `None`: [`default_range`] of each point's model.
    pub range: Option<(f64, f64)>,
    /// Least points of each continued curve.
    pub curve_points: usize,
    /// Harmonic-balance settings.
    pub hb: HbSettings,
    /// Time-domain settings of the spot checks.
    pub steady: SteadySettings,
    /// Spot-check the ends and the optimum in the time domain.
    pub checks: bool,
}

/// The resonant peak at one design point.
#[derive(Debug, Clone, PartialEq)]
pub struct ResonantPeak {
    /// Largest blade fundamental on the curve (m), refined ([`resonant_peak`]).
    pub amplitude: f64,
    /// Its excitation frequency (rad/s).
    pub omega: f64,
    /// Its swept value (rad/s).
    pub swept: f64,
    /// Stability there: by the Floquet multipliers of the curve's point nearest the peak, by
    /// the turning-point rule where they cannot be had.
    pub stable: Option<bool>,
    /// The largest Floquet multiplier's modulus there, if found.
    pub largest_multiplier: Option<f64>,
    /// Points of the continued curve.
    pub curve_points: usize,
    /// The undamped blade's resonant amplitude (m), closed form.
    pub undamped: f64,
    /// Wall time of the curve (s).
    pub seconds: f64,
    /// The balance solution at the curve point nearest the peak.
    pub solution: HbSolution,
}

/// One point of a design curve.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignPoint {
    /// Index in the sweep.
    pub index: usize,
    /// The swept parameter's value.
    pub value: f64,
    /// Linked parameters' values.
    pub linked: Vec<(String, f64)>,
    /// The peak, or why there is none.
    pub peak: Result<ResonantPeak, String>,
    /// The time-domain spot check at the peak's frequency, if made.
    pub check: Option<Checked>,
}

/// A design curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// The points in sweep order.
    pub points: Vec<DesignPoint>,
    /// The optimum: `(value, peak amplitude (m))`, refined by a parabola through the smallest
    /// peak and its neighbours when it is inside the range; `None` if no point has a peak.
    pub optimum: Option<(f64, f64)>,
    /// Wall time of the curves (s).
    pub seconds: f64,
}

/// Checks a design request against the base parameters before anything runs: the balance's
/// settings, the excitation, the sweep kind, the time-domain settings and the range's lowest
/// frequency.
pub fn check_design(
    base: &crate::config::Parameters,
    request: &DesignRequest,
) -> Result<(), ForcedError> {
    let model = base.model();
    let kind = request.kind.kind(base);
    HarmonicBalance::new(model, base.excitation.amplitude, kind, request.hb)?;
    request.steady.check()?;
    let (from, to) = request
        .range
        .unwrap_or_else(|| default_range(&model, &kind));
    period_step(
        kind.excitation_frequency(from.min(to)),
        request.steady.max_step,
    )?;
    Ok(())
}

/// The peak of the curve at one parameter set.
fn peak_of(
    p: &crate::config::Parameters,
    request: &DesignRequest,
) -> Result<(ResonantPeak, SweepKind), ForcedError> {
    let clock = Instant::now();
    let model = p.model();
    let force = p.excitation.amplitude;
    let kind = request.kind.kind(p);
    let (from, to) = request
        .range
        .unwrap_or_else(|| default_range(&model, &kind));
    let hb = HarmonicBalance::new(model, force, kind, request.hb)?;
    let curve = hb.continuation(
        kind.excitation_frequency(from),
        kind.excitation_frequency(to),
        request.curve_points.max(2),
    )?;
    let (amplitude, omega, i) = resonant_peak(&curve).ok_or(ForcedError::Invalid {
        name: "curve points",
        value: 0.0,
        allowed: "a curve with points",
    })?;
    let multipliers = floquet(&hb, &curve[i], request.steady.max_step)
        .ok()
        .flatten();
    Ok((
        ResonantPeak {
            amplitude,
            omega,
            swept: kind.swept(omega),
            stable: stability(multipliers.as_ref(), curve[i].stable),
            largest_multiplier: multipliers.map(|f| f.largest),
            curve_points: curve.len(),
            undamped: undamped_peak(&model, force).0,
            seconds: clock.elapsed().as_secs_f64(),
            solution: curve[i].clone(),
        },
        kind,
    ))
}

/// The design curve: the resonant peak at each point of `sweep` over `base`, in parallel
/// (rayon); `done` after each point. The time-domain spot checks (first, last, optimum) run
/// after the curves.
pub fn design(
    base: &crate::config::Parameters,
    sweep: &crate::analysis::sweep::Sweep,
    request: &DesignRequest,
    done: &(dyn Fn() + Sync),
) -> Result<Design, crate::analysis::sweep::SweepError> {
    use rayon::prelude::*;
    sweep.check(base)?;
    if sweep.values.is_empty() {
        return Err(crate::analysis::sweep::SweepError::BadRange {
            from: f64::NAN,
            to: f64::NAN,
            points: 0,
            allowed: "a design curve needs at least one point",
        });
    }
    let clock = Instant::now();
    let mut points: Vec<(DesignPoint, Option<crate::config::Parameters>)> = (0..sweep.values.len())
        .into_par_iter()
        .map(|index| {
            let value = sweep.abscissa(index);
            let r = match sweep.point(base, index) {
                Err(e) => (Vec::new(), Err(e.to_string()), None),
                Ok((p, linked)) => match peak_of(&p, request) {
                    Ok((peak, _)) => (linked, Ok(peak), Some(p)),
                    Err(e) => (linked, Err(e.to_string()), None),
                },
            };
            done();
            (
                DesignPoint {
                    index,
                    value,
                    linked: r.0,
                    peak: r.1,
                    check: None,
                },
                r.2,
            )
        })
        .collect();
    let seconds = clock.elapsed().as_secs_f64();
    let amplitudes: Vec<Option<f64>> = points
        .iter()
        .map(|(d, _)| d.peak.as_ref().ok().map(|p| p.amplitude))
        .collect();
    let best = (0..amplitudes.len())
        .filter(|&i| amplitudes[i].is_some())
        .min_by(|&a, &b| amplitudes[a].unwrap().total_cmp(&amplitudes[b].unwrap()));
    let optimum = best.map(|i| {
        let (x, y) = (points[i].0.value, amplitudes[i].unwrap_or(f64::NAN));
        if i == 0 || i + 1 == points.len() {
            return (x, y);
        }
        match (amplitudes[i - 1], amplitudes[i + 1]) {
            (Some(y0), Some(y2)) => {
                let (x0, x2) = (points[i - 1].0.value, points[i + 1].0.value);
                parabola_minimum((x0, y0), (x, y), (x2, y2)).unwrap_or((x, y))
            }
            _ => (x, y),
        }
    });
    if request.checks {
        let mut which = vec![0, points.len() - 1];
        which.extend(best);
        which.sort_unstable();
        which.dedup();
        let checks: Vec<(usize, Checked)> = which
            .par_iter()
            .filter_map(|&i| {
                let (d, p) = &points[i];
                let (peak, p) = (d.peak.as_ref().ok()?, p.as_ref()?);
                let model = p.model();
                let force = p.excitation.amplitude;
                let kind = request.kind.kind(p);
                let w = peak.omega;
                let time = steady_point(
                    &model,
                    force,
                    &kind,
                    w,
                    &stuck_start(&model, w, force),
                    &request.steady,
                );
                let hb = time.as_ref().ok().map(|t| {
                    HarmonicBalance::new(model, force, kind, request.hb)
                        .and_then(|hb| hb.solve(w, Some(&t.coefficients(hb.harmonics()))))
                        .map_err(ForcedError::from)
                });
                Some((i, Checked { time, hb, force }))
            })
            .collect();
        for (i, c) in checks {
            points[i].0.check = Some(c);
        }
    }
    Ok(Design {
        points: points.into_iter().map(|(d, _)| d).collect(),
        optimum,
        seconds,
    })
}

/// The vertex of the parabola through three points, if it opens upwards.
fn parabola_minimum(a: (f64, f64), b: (f64, f64), c: (f64, f64)) -> Option<(f64, f64)> {
    let d1 = (b.1 - a.1) / (b.0 - a.0);
    let d2 = (c.1 - b.1) / (c.0 - b.0);
    let curvature = (d2 - d1) / (c.0 - a.0);
    if curvature.is_nan() || curvature <= 0.0 {
        return None;
    }
    let slope_b = d1 + curvature * (b.0 - a.0);
    let x = b.0 - slope_b / (2.0 * curvature);
    let x = x.clamp(a.0.min(c.0), a.0.max(c.0));
    let y = b.1 + slope_b * (x - b.0) + curvature * (x - b.0) * (x - b.0);
    Some((x, y))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_parabola_minimum_is_exact_for_a_parabola() {
        let y = |x: f64| 3.0 + 0.5 * (x - 2.2).powi(2);
        let (x, v) = parabola_minimum((1.0, y(1.0)), (2.0, y(2.0)), (4.0, y(4.0))).unwrap();
        assert!(
            (x - 2.2).abs() < 1e-12 && (v - 3.0).abs() < 1e-12,
            "{x} {v}"
        );
        // Opening downwards or flat: no minimum.
        assert_eq!(parabola_minimum((0.0, 0.0), (1.0, 1.0), (2.0, 0.0)), None);
        assert_eq!(parabola_minimum((0.0, 1.0), (1.0, 2.0), (2.0, 3.0)), None);
        // A vertex outside the three points is clamped to them.
        let (x, _) = parabola_minimum((0.0, y(0.0)), (0.5, y(0.5)), (1.0, y(1.0))).unwrap();
        assert_eq!(x, 1.0);
    }
}
