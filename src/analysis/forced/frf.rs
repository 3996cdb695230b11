//! The frequency-response curve: the balance continued over the range, the time domain stepped
//! over its grid, and both compared on the same orbits; the harmonic convergence studies.

use super::*;

/// What a frequency-response computation is asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrfRequest {
    /// The swept kind.
    pub kind: SweepKind,
    /// First and last swept value (Ω or disc speed, rad/s).
    pub from: f64,
    /// Last swept value (rad/s).
    pub to: f64,
    /// Grid points of the time domain and of the balance's cross-check (≥ 2).
    pub points: usize,
    /// Least points of the continued curve (its steps are bounded by the range over this).
    pub curve_points: usize,
    /// Harmonic-balance settings.
    pub hb: HbSettings,
    /// Time-domain settings.
    pub steady: SteadySettings,
    /// Sweep the time domain down as well as up.
    pub up_down: bool,
    /// Integrate at all (the balance alone otherwise).
    pub time_domain: bool,
}

/// One grid point of the curve: the closed forms, and both methods.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfPoint {
    /// The swept value (rad/s).
    pub swept: f64,
    /// Excitation frequency Ω (rad/s).
    pub omega: f64,
    /// Disc speed ω (rad/s).
    pub disc_speed: f64,
    /// The undamped blade's amplitude (m), closed form.
    pub undamped: f64,
    /// The blade's amplitude with the damper stuck (m), closed form.
    pub stuck: f64,
    /// Time domain stepping up, and the balance solved from its harmonics.
    pub up: Option<Checked>,
    /// Time domain stepping down, and the balance solved from its harmonics.
    pub down: Option<Checked>,
}

/// A time-domain point and the balance on the same orbit.
#[derive(Debug, Clone, PartialEq)]
pub struct Checked {
    /// The time integration.
    pub time: Result<TimePoint, ForcedError>,
    /// The balance from the time domain's harmonics.
    pub hb: Option<Result<HbSolution, ForcedError>>,
    /// Excitation amplitude F0 (N): with the amplitude, the scale of the work per cycle.
    pub force: f64,
}

impl Checked {
    /// Relative difference of the blade's fundamental, balance against time domain.
    pub fn fundamental_difference(&self) -> Option<f64> {
        let (Ok(t), Some(Ok(h))) = (&self.time, &self.hb) else {
            return None;
        };
        Some((h.contact.y1_fundamental - t.period.y1_fundamental).abs() / t.period.y1_fundamental)
    }

    /// Relative difference of the energy per cycle, balance against time domain; relative to
    /// the time domain's, or to 1e-6 of the largest work the excitation can do per cycle
    /// (`π F0 |Y1|`) where the contact barely slips (stuck throughout, both are zero up to
    /// rounding).
    pub fn energy_difference(&self) -> Option<f64> {
        let (Ok(t), Some(Ok(h))) = (&self.time, &self.hb) else {
            return None;
        };
        let (a, b) = (h.contact.energy_per_cycle, t.period.energy_per_cycle);
        let floor = 1e-6 * std::f64::consts::PI * self.force * t.period.y1_fundamental;
        Some((a - b).abs() / b.abs().max(floor).max(f64::MIN_POSITIVE))
    }
}

/// A frequency-response computation.
#[derive(Debug, Clone, PartialEq)]
pub struct Frf {
    /// What was asked.
    pub request: FrfRequest,
    /// The continued balance curve, in order along it.
    pub curve: Vec<HbSolution>,
    /// Floquet multipliers of each curve point from the time integration ([`floquet`]);
    /// `None` where the section grazed a transition or the integration failed.
    pub floquet: Vec<Option<Floquet>>,
    /// Wall time of the Floquet analysis (s).
    pub floquet_seconds: f64,
    /// The grid, both methods.
    pub grid: Vec<FrfPoint>,
    /// Convergence in H at the curve's peak and on its steepest flank.
    pub convergence: Vec<Convergence>,
    /// AFT samples per period the balance used.
    pub samples: usize,
    /// Wall time of the continuation (s).
    pub curve_seconds: f64,
    /// Wall time of the time-domain sweeps (s).
    pub time_seconds: f64,
}

impl Frf {
    /// Stability of curve point `i`: by its Floquet multipliers where they were found, by the
    /// turning-point rule otherwise.
    pub fn stable(&self, i: usize) -> Option<bool> {
        let turning = self.curve.get(i).and_then(|s| s.stable);
        stability(self.floquet.get(i).and_then(Option::as_ref), turning)
    }
}

/// The grid's swept values.
pub fn grid(from: f64, to: f64, points: usize) -> Vec<f64> {
    (0..points)
        .map(|i| from + (to - from) * i as f64 / (points - 1) as f64)
        .collect()
}

/// The resonant peak of a continued curve: the largest y1 fundamental, refined by a parabola
/// through it and its neighbours in arclength. `(amplitude (m), Ω (rad/s), index)`.
pub fn resonant_peak(curve: &[HbSolution]) -> Option<(f64, f64, usize)> {
    let a: Vec<f64> = curve.iter().map(|s| s.contact.y1_fundamental).collect();
    let i = (0..a.len()).max_by(|&x, &y| a[x].total_cmp(&a[y]))?;
    if i == 0 || i + 1 == a.len() {
        return Some((a[i], curve[i].omega, i));
    }
    // Arclength in (log amplitude, Ω/Ω_i): parameter of the parabola.
    let d = |p: usize, q: usize| {
        let da = (a[q] / a[p]).ln();
        let dw = (curve[q].omega - curve[p].omega) / curve[i].omega;
        da.hypot(dw)
    };
    let (s0, s2) = (-d(i - 1, i), d(i, i + 1));
    let fit = |y0: f64, y1: f64, y2: f64| {
        // Quadratic through (s0, y0), (0, y1), (s2, y2).
        let b0 = (y0 - y1) / s0;
        let b2 = (y2 - y1) / s2;
        let c = (b2 - b0) / (s2 - s0);
        let b = b0 - c * s0;
        (b, c)
    };
    let (b, c) = fit(a[i - 1], a[i], a[i + 1]);
    if c >= 0.0 {
        return Some((a[i], curve[i].omega, i));
    }
    let s = (-b / (2.0 * c)).clamp(s0, s2);
    let (bw, cw) = fit(curve[i - 1].omega, curve[i].omega, curve[i + 1].omega);
    Some((
        a[i] + b * s + c * s * s,
        curve[i].omega + bw * s + cw * s * s,
        i,
    ))
}

/// The blade's fundamental at one point of a curve as H doubles.
#[derive(Debug, Clone, PartialEq)]
pub struct Convergence {
    /// Where: "peak" or "steepest flank".
    pub at: &'static str,
    /// Excitation frequency (rad/s).
    pub omega: f64,
    /// `(H, y1 fundamental (m), relative change from the previous H)`, H = 1, 2, 4, … 64.
    pub rows: Vec<(usize, f64, Option<f64>)>,
}

/// The harmonics of the convergence studies.
pub const CONVERGENCE_HARMONICS: [usize; 7] = [1, 2, 4, 8, 16, 32, 64];

/// Convergence in H at the curve's resonant peak and where its amplitude changes fastest with
/// frequency (the flank, where the contact's stick/slip shares move fastest and truncation
/// shows first), each solved from the curve's point.
pub fn convergence_studies(
    model: &BladeDamper,
    force: f64,
    kind: SweepKind,
    curve: &[HbSolution],
) -> Vec<Convergence> {
    let mut at = Vec::new();
    if let Some((_, _, i)) = resonant_peak(curve) {
        at.push(("peak", i));
    }
    let slope = |i: usize| {
        let (a, b) = (&curve[i], &curve[i + 1]);
        ((b.contact.y1_fundamental / a.contact.y1_fundamental).ln() / (b.omega / a.omega).ln())
            .abs()
    };
    if let Some(i) =
        (0..curve.len().saturating_sub(1)).max_by(|&a, &b| slope(a).total_cmp(&slope(b)))
    {
        at.push(("steepest flank", i));
    }
    at.into_iter()
        .filter_map(|(what, i)| {
            let rows = harmonic_convergence(
                *model,
                force,
                kind,
                curve[i].omega,
                &CONVERGENCE_HARMONICS,
                Some(&curve[i]),
            )
            .ok()?;
            Some(Convergence {
                at: what,
                omega: curve[i].omega,
                rows,
            })
        })
        .collect()
}

/// Computes the curve, the grid of both methods, and the convergence in H.
/// `done` is called after each time-domain point.
pub fn frf(
    model: &BladeDamper,
    force: f64,
    request: &FrfRequest,
    done: &(dyn Fn() + Sync),
) -> Result<Frf, ForcedError> {
    if request.points < 2 || request.points > 100_000 {
        return Err(ForcedError::Invalid {
            name: "points",
            value: request.points as f64,
            allowed: "2 to 100000",
        });
    }
    request.steady.check()?;
    let kind = request.kind;
    let hb = HarmonicBalance::new(*model, force, kind, request.hb)?;
    let (w0, w1) = (
        kind.excitation_frequency(request.from),
        kind.excitation_frequency(request.to),
    );
    // The lowest frequency bounds the steps per period of the time domain and the Floquet
    // runs: refused before anything runs.
    period_step(w0.min(w1), request.steady.max_step)?;
    let clock = Instant::now();
    let curve = hb.continuation(w0, w1, request.curve_points.max(2))?;
    let curve_seconds = clock.elapsed().as_secs_f64();
    let clock = Instant::now();
    let floquet_of: Vec<Option<Floquet>> = {
        use rayon::prelude::*;
        curve
            .par_iter()
            .map(|s| floquet(&hb, s, request.steady.max_step).ok().flatten())
            .collect()
    };
    let floquet_seconds = clock.elapsed().as_secs_f64();
    let convergence = convergence_studies(model, force, kind, &curve);
    let swept = grid(request.from, request.to, request.points);
    let omegas: Vec<f64> = swept
        .iter()
        .map(|&x| kind.excitation_frequency(x))
        .collect();
    let clock = Instant::now();
    let run = |d: Direction| time_sweep(model, force, &kind, &omegas, d, &request.steady, done);
    let (up, down) = if !request.time_domain {
        (None, None)
    } else if request.up_down {
        let (u, d) = rayon::join(|| run(Direction::Up), || run(Direction::Down));
        (Some(u), Some(d))
    } else {
        (Some(run(Direction::Up)), None)
    };
    let time_seconds = clock.elapsed().as_secs_f64();
    let check = |t: Result<TimePoint, ForcedError>| {
        let hb_point = t.as_ref().ok().map(|p| {
            hb.solve(p.omega, Some(&p.coefficients(hb.harmonics())))
                .map_err(ForcedError::from)
        });
        Checked {
            time: t,
            hb: hb_point,
            force,
        }
    };
    let mut up = up.map(|v| v.into_iter());
    let mut down = down.map(|v| v.into_iter());
    let grid = swept
        .iter()
        .zip(&omegas)
        .map(|(&s, &w)| FrfPoint {
            swept: s,
            omega: w,
            disc_speed: kind.disc_speed(w),
            undamped: undamped_response(model, w, force).norm(),
            stuck: linear_response(model, LinearContact::Stuck, w, force)
                .blade
                .norm(),
            up: up.as_mut().and_then(|i| i.next()).map(check),
            down: down.as_mut().and_then(|i| i.next()).map(check),
        })
        .collect();
    Ok(Frf {
        request: *request,
        curve,
        floquet: floquet_of,
        floquet_seconds,
        grid,
        convergence,
        samples: hb.samples(),
        curve_seconds,
        time_seconds,
    })
}

/// How the swept kind follows from a parameter set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KindOf {
    /// Excitation frequency at the set's `disc.speed`.
    Frequency,
    /// Disc speed at the set's `excitation.engine_order`.
    Speed,
}

impl KindOf {
    /// The sweep kind for parameters `p`.
    pub fn kind(&self, p: &crate::config::Parameters) -> SweepKind {
        match self {
            KindOf::Frequency => SweepKind::Frequency {
                disc_speed: p.disc.speed,
            },
            KindOf::Speed => SweepKind::Speed {
                engine_order: p.excitation.engine_order,
            },
        }
    }

    /// The command-line name.
    pub fn name(&self) -> &'static str {
        match self {
            KindOf::Frequency => "frequency",
            KindOf::Speed => "speed",
        }
    }
}

/// The swept range `(from, to)` that covers the blade's own resonance and the stuck system's
/// first, `[0.7 ω_blade, 1.3 ω_stuck]` in excitation frequency, as swept values of `kind`.
pub fn default_range(model: &BladeDamper, kind: &SweepKind) -> (f64, f64) {
    let (lo, hi) = (
        0.7 * model.blade_frequency(),
        1.3 * model.stuck_mode_frequencies()[0],
    );
    (kind.swept(lo), kind.swept(hi))
}

/// The undamped blade's resonant amplitude (m), closed form: `F0 / (c1 ω_d)` at
/// `Ω = sqrt(k1/m1 − c1²/(2 m1²))`, the maximum of `|F0 / (k1 − Ω² m1 + i Ω c1)|`.
pub fn undamped_peak(model: &BladeDamper, force: f64) -> (f64, f64) {
    let b = &model.blade;
    let w2 = b.stiffness / b.mass - b.damping * b.damping / (2.0 * b.mass * b.mass);
    let w = w2.max(0.0).sqrt();
    (undamped_response(model, w, force).norm(), w)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::harmonic_balance::PeriodSummary;

    #[test]
    fn the_grid_holds_both_ends_evenly_spaced() {
        let g = grid(100.0, 200.0, 5);
        assert_eq!(g, [100.0, 125.0, 150.0, 175.0, 200.0]);
        let down = grid(200.0, 100.0, 3);
        assert_eq!(down, [200.0, 150.0, 100.0]);
    }

    fn point(omega: f64, amplitude: f64) -> HbSolution {
        HbSolution {
            omega,
            disc_speed: 600.0,
            coefficients: DVector::zeros(6),
            iterations: 0,
            residual: 0.0,
            contact: PeriodSummary {
                y1_fundamental: amplitude,
                ..PeriodSummary::default()
            },
            stable: None,
        }
    }

    #[test]
    fn the_resonant_peak_is_refined_between_the_curve_points() {
        // A peak 1e-3 (1 − ((Ω − 503.4)/40)²) sampled every 2 rad/s, as a continuation resolves
        // it (the amplitude changing by well under 10 % a step): its top lies between the
        // samples at 502 and 504, and the refined peak is nearer it than either. (On a curve
        // sampled every 10 rad/s the log-amplitude part of the arclength makes the parabola
        // lopsided: seen, a peak at 503 rad/s came out at 496; continued curves are finer.)
        let a = |w: f64| 1e-3 * (1.0 - ((w - 503.4) / 40.0).powi(2));
        let curve: Vec<HbSolution> = (0..51)
            .map(|i| 450.0 + 2.0 * i as f64)
            .map(|w| point(w, a(w)))
            .collect();
        let (peak, omega, i) = resonant_peak(&curve).unwrap();
        assert_eq!(curve[i].omega, 504.0);
        assert!(peak >= a(504.0) && peak <= 1e-3 * (1.0 + 1e-9), "{peak}");
        assert!((omega - 503.4).abs() < 0.6, "{omega}");
        // At an end of the curve the peak is that end's point.
        let rising: Vec<HbSolution> = (0..4).map(|i| point(400.0 + i as f64, i as f64)).collect();
        assert_eq!(resonant_peak(&rising), Some((3.0, 403.0, 3)));
        assert_eq!(resonant_peak(&[]), None);
    }

    #[test]
    fn the_default_range_brackets_both_resonances() {
        let model = crate::config::Parameters::default().model();
        let kind = SweepKind::Frequency { disc_speed: 600.0 };
        let (from, to) = default_range(&model, &kind);
        let blade = (model.blade.stiffness / model.blade.mass).sqrt();
        assert!(
            from < blade && from > 0.0 && to > blade,
            "{from} {to} {blade}"
        );
        let (amplitude, at) = undamped_peak(&model, 1.0);
        assert!(
            amplitude > 0.0 && (at - blade).abs() < 0.05 * blade,
            "{amplitude} at {at}"
        );
    }
}
