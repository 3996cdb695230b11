//! Steady periodic points by time integration: the step that divides a period, one point run
//! until its mismatch a period apart says it is steady, and sweeps of them stepped up or down.

use super::*;

/// Settings of the time-domain steady points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadySettings {
    /// Estimated distance left to the periodic orbit, relative to the blade's amplitude, at
    /// which a point is steady (-).
    pub tolerance: f64,
    /// Simulated time allowed per point (s); a point not steady by then is reported so.
    pub max_time: f64,
    /// Largest integration step (s); the step used divides the period.
    pub max_step: f64,
}

impl Default for SteadySettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-6,
            max_time: 60.0,
            max_step: 2e-5,
        }
    }
}

impl SteadySettings {
    pub(super) fn check(&self) -> Result<(), ForcedError> {
        let positive = |name, value: f64, allowed| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(ForcedError::Invalid {
                    name,
                    value,
                    allowed,
                })
            }
        };
        positive("tolerance", self.tolerance, "a positive number")?;
        positive("max_time (s)", self.max_time, "a positive number")?;
        positive("max_step (s)", self.max_step, "a positive number")
    }
}

/// Where a time-domain point ended: the state to continue from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndState {
    /// `[y1, ẏ1, y2, ẏ2]` at a whole number of periods (m, m/s).
    pub state: [f64; 4],
    /// The contact state there.
    pub contact: Contact,
}

/// One steady point of the time integration.
#[derive(Debug, Clone, PartialEq)]
pub struct TimePoint {
    /// Excitation frequency Ω (rad/s).
    pub omega: f64,
    /// Disc speed ω (rad/s).
    pub disc_speed: f64,
    /// The last period's amplitudes, forces, shares and dissipation, as the balance reports
    /// them.
    pub period: crate::analysis::harmonic_balance::PeriodSummary,
    /// Periods integrated.
    pub periods: usize,
    /// The last period's mismatch with the one before (-).
    pub mismatch: f64,
    /// Estimated distance left to the periodic orbit (-) (module docs).
    pub remaining: f64,
    /// Whether `remaining` reached the tolerance within `max_time`.
    pub steady: bool,
    /// Integration step used (s).
    pub step: f64,
    /// Wall time of the point (s).
    pub wall_seconds: f64,
    /// The state it started from.
    pub start: EndState,
    /// The state it ended in.
    pub end: EndState,
    /// y1 and y2 over the last period, one sample per step, both ends included (m).
    pub last_period: [Vec<f64>; 2],
}

impl TimePoint {
    /// The harmonic coefficients up to H of the last period (m), as the balance orders them
    /// (`analysis::linear::harmonic_amplitude` at each kΩ; its real part is the sine's).
    pub fn coefficients(&self, harmonics: usize) -> DVector<f64> {
        let m = 2 * harmonics + 1;
        let mut x = DVector::zeros(2 * m);
        for (b, y) in self.last_period.iter().enumerate() {
            let n = y.len().saturating_sub(1).max(1);
            x[b * m] = y[..n].iter().sum::<f64>() / n as f64;
            for k in 1..=harmonics {
                let a = harmonic_amplitude(y, 0.0, self.step, k as f64 * self.omega)
                    .unwrap_or_default();
                x[b * m + 2 * k - 1] = a.im;
                x[b * m + 2 * k] = a.re;
            }
        }
        x
    }
}

/// The sink of a steady point's session: the samples of the period being integrated.
struct PeriodBuffer(Vec<Sample>);

impl Sink for PeriodBuffer {
    fn sample(&mut self, _step: u64, sample: &Sample) -> Result<(), SinkError> {
        self.0.push(*sample);
        Ok(())
    }
}

/// The model at constant disc speed under `F0 sin(Ω t)` for the time integration.
pub(crate) fn drive(kind: &SweepKind, omega: f64, force: f64) -> Drive {
    let disc_speed = kind.disc_speed(omega);
    Drive {
        disc: DiscMotion::constant(disc_speed),
        excitation: Excitation {
            amplitude: force,
            engine_order: omega / disc_speed,
            phase_form: PhaseForm::Integrated,
        },
    }
}

/// The stuck linear response at t = 0 as a state: the first point's start.
pub fn stuck_start(model: &BladeDamper, omega: f64, force: f64) -> EndState {
    let r = linear_response(model, LinearContact::Stuck, omega, force);
    // y = Re(Y) sin Ωt + Im(Y) cos Ωt: at t = 0, y = Im(Y), ẏ = Ω Re(Y).
    EndState {
        state: [
            r.blade.im,
            omega * r.blade.re,
            r.damper.im,
            omega * r.damper.re,
        ],
        // The closed form's friction force is kd (y1 − y2): the slider at zero offset.
        contact: Contact::Stick { offset: 0.0 },
    }
}

/// Integrates at Ω (rad/s) from `start` until the response is periodic (module docs).
pub fn steady_point(
    model: &BladeDamper,
    force: f64,
    kind: &SweepKind,
    omega: f64,
    start: &EndState,
    settings: &SteadySettings,
) -> Result<TimePoint, ForcedError> {
    settings.check()?;
    if !(omega.is_finite() && omega > 0.0) {
        return Err(ForcedError::Invalid {
            name: "excitation frequency (rad/s)",
            value: omega,
            allowed: "a positive number",
        });
    }
    let clock = Instant::now();
    let period = std::f64::consts::TAU / omega;
    let (steps, step) = period_step(omega, settings.max_step)?;
    let integration = IntegrationSettings {
        step,
        ..IntegrationSettings::default()
    };
    let mut session = Session::from_system(
        Simulation::new(*model, drive(kind, omega, force), integration)
            .with_baseline(false)
            .with_initial_state(start.state, start.contact),
    );
    let max_periods = ((settings.max_time / period).ceil() as usize).max(4);
    let mut buffer = PeriodBuffer(Vec::with_capacity(steps + 1));
    let mut mismatches: Vec<f64> = Vec::new();
    let mut remaining = f64::INFINITY;
    let mut periods = 0;
    let diverged = |e: SessionError| match e {
        SessionError::Diverged(divergence) => ForcedError::Diverged { omega, divergence },
        SessionError::Sink(e) => ForcedError::Sink(e.to_string()),
    };
    loop {
        buffer.0.clear();
        buffer.0.push(session.system().sample());
        for _ in 0..steps {
            session.step(&mut buffer).map_err(diverged)?;
        }
        let samples = &buffer.0;
        periods += 1;
        let (a, b) = (&samples[0], &samples[steps]);
        let (lo, hi) = samples
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), s| {
                (l.min(s.y1), h.max(s.y1))
            });
        let amplitude = (0.5 * (hi - lo)).max(f64::MIN_POSITIVE);
        let r = [
            (b.y1 - a.y1) / amplitude,
            (b.y2 - a.y2) / amplitude,
            (b.v1 - a.v1) / (omega * amplitude),
            (b.v2 - a.v2) / (omega * amplitude),
        ]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
        mismatches.push(r);
        if let Some(d) = distance_left(&mismatches) {
            remaining = d;
            if r == 0.0 || remaining < settings.tolerance {
                break;
            }
        }
        if periods >= max_periods {
            break;
        }
    }
    let end = session.system().sample();
    let end_contact = session.system().contact();
    // The energy per cycle from the integrator's own account (the friction power integrated
    // with the steps' stages, and the spring energy released at separations) over one more
    // period from the end state: a trapezoid over the samples resolves a short slip phase
    // poorly.
    let mut account = Session::from_system(
        Simulation::new(
            *model,
            drive(kind, omega, force),
            IntegrationSettings {
                energy_account: true,
                ..integration
            },
        )
        .with_baseline(false)
        .with_initial_state([end.y1, end.v1, end.y2, end.v2], end_contact),
    );
    for _ in 0..steps {
        account
            .advance()
            .map_err(|divergence| ForcedError::Diverged { omega, divergence })?;
    }
    let energy = account
        .system()
        .energy()
        .map_or(f64::NAN, |e| e.friction + e.separation);
    let summary = period_summary(&buffer.0, omega, step, energy);
    Ok(TimePoint {
        omega,
        disc_speed: kind.disc_speed(omega),
        period: summary,
        periods,
        mismatch: *mismatches.last().unwrap_or(&f64::NAN),
        remaining,
        steady: remaining < settings.tolerance || mismatches.last() == Some(&0.0),
        step,
        wall_seconds: clock.elapsed().as_secs_f64(),
        start: *start,
        end: EndState {
            state: [end.y1, end.v1, end.y2, end.v2],
            contact: end_contact,
        },
        last_period: [
            buffer.0.iter().map(|s| s.y1).collect(),
            buffer.0.iter().map(|s| s.y2).collect(),
        ],
    })
}

/// Amplitudes, forces and shares over one period of samples (one per step, both ends
/// included, the period starting at phase zero), with the contact's `energy` per cycle (J).
fn period_summary(
    period: &[Sample],
    omega: f64,
    step: f64,
    energy: f64,
) -> crate::analysis::harmonic_balance::PeriodSummary {
    let last = &period[..period.len() - 1];
    let n = last.len() as f64;
    let range = |f: &dyn Fn(&Sample) -> f64| {
        last.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), s| {
                (l.min(f(s)), h.max(f(s)))
            })
    };
    let half = |r: (f64, f64)| 0.5 * (r.1 - r.0);
    let fundamental = |f: &dyn Fn(&Sample) -> f64| {
        let values: Vec<f64> = period.iter().map(f).collect();
        harmonic_amplitude(&values, 0.0, step, omega).map_or(f64::NAN, |a| a.norm())
    };
    let mut shares = [0.0; 3];
    for s in last {
        let k = match s.contact {
            ContactKind::Stick => 0,
            ContactKind::Slip => 1,
            ContactKind::Separated => 2,
        };
        shares[k] += 1.0 / n;
    }
    crate::analysis::harmonic_balance::PeriodSummary {
        y1_peak: half(range(&|s| s.y1)),
        y1_fundamental: fundamental(&|s| s.y1),
        y2_peak: half(range(&|s| s.y2)),
        y2_fundamental: fundamental(&|s| s.y2),
        friction_force: range(&|s| s.friction_force),
        normal_load: range(&|s| s.normal_load),
        shares,
        energy_per_cycle: energy,
    }
}

/// The distance left to a periodic orbit from the mismatches of successive periods (module
/// docs): the last one times `ρ / (1 − ρ)`, with ρ the slowest contraction of the last three
/// periods, kept below 1; `None` before four periods. The disc's steady orbits
/// ([`crate::analysis::disc_balance::steady_orbit`]) use it too.
pub(crate) fn distance_left(mismatches: &[f64]) -> Option<f64> {
    let k = mismatches.len();
    if k < 4 {
        return None;
    }
    let rho = (1..4)
        .map(|j| mismatches[k - j] / mismatches[k - j - 1].max(f64::MIN_POSITIVE))
        .fold(0.0f64, f64::max)
        .min(0.999_999);
    Some(mismatches[k - 1] * rho / (1.0 - rho))
}

/// The most steps one excitation period may take (20 s at the default 2e-5 s step): below
/// Ω = 2π / (this × step) a point would hold more than a period's samples in memory than is
/// reasonable, and a run would take hours.
pub const MAX_STEPS_PER_PERIOD: f64 = 1e6;

/// The largest step not above `max_step` that divides the period of Ω into whole steps.
pub(crate) fn period_step(omega: f64, max_step: f64) -> Result<(usize, f64), ForcedError> {
    let period = std::f64::consts::TAU / omega;
    let steps = (period / max_step).ceil().max(8.0);
    if steps.is_nan() || steps > MAX_STEPS_PER_PERIOD {
        return Err(ForcedError::Invalid {
            name: "excitation frequency (rad/s)",
            value: omega,
            allowed: "at least 2π / (1e6 × integration.step): a period of at most a million steps",
        });
    }
    let steps = steps as usize;
    Ok((steps, period / steps as f64))
}

/// A sweep's direction through its grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// From the first grid value to the last.
    Up,
    /// From the last to the first.
    Down,
}

/// Steady points over `omegas` (rad/s, in grid order) in `direction`, each from the previous
/// one's end (the first from the stuck linear response); `done` is called after each point.
/// The results in grid order; a point that failed holds its error, and the next starts again
/// from the stuck linear response.
pub fn time_sweep(
    model: &BladeDamper,
    force: f64,
    kind: &SweepKind,
    omegas: &[f64],
    direction: Direction,
    settings: &SteadySettings,
    done: &(dyn Fn() + Sync),
) -> Vec<Result<TimePoint, ForcedError>> {
    let order: Vec<usize> = match direction {
        Direction::Up => (0..omegas.len()).collect(),
        Direction::Down => (0..omegas.len()).rev().collect(),
    };
    let mut out: Vec<Option<Result<TimePoint, ForcedError>>> = vec![None; omegas.len()];
    let mut start: Option<EndState> = None;
    for i in order {
        let w = omegas[i];
        let from = start.unwrap_or_else(|| stuck_start(model, w, force));
        let r = steady_point(model, force, kind, w, &from, settings);
        start = r.as_ref().ok().map(|p| p.end);
        out[i] = Some(r);
        done();
    }
    out.into_iter().flatten().collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Parameters;

    #[test]
    fn the_step_is_the_largest_that_divides_the_period() {
        for omega in [3.0, 100.0, 523.6, 2000.0, 1e5] {
            let (steps, step) = period_step(omega, 2e-5).unwrap();
            let period = std::f64::consts::TAU / omega;
            assert!(
                (steps as f64 * step - period).abs() <= 1e-12 * period,
                "{omega}"
            );
            assert!(step <= 2e-5 * (1.0 + 1e-12), "{omega}: {step}");
            // One step fewer would be longer than allowed (but at the least 8 a period).
            assert!(steps == 8 || period / (steps - 1) as f64 > 2e-5, "{omega}");
        }
        // Below 2π / (1e6 × step) a period is more than a million steps: refused, with why.
        let e = period_step(0.2, 2e-5).unwrap_err();
        assert!(e.to_string().contains("a million steps"), "{e}");
    }

    #[test]
    fn a_point_that_never_slips_is_the_stuck_closed_form() {
        // μ so large that the contact sticks throughout: the system is linear, and its steady
        // response is the stuck closed form (`linear_response`).
        let mut model = Parameters::default().model();
        model.contact.friction_coefficient = 1e6;
        let kind = SweepKind::Frequency { disc_speed: 600.0 };
        let (omega, force) = (700.0, 2.0);
        let start = EndState {
            state: [0.0; 4],
            contact: Contact::Stick { offset: 0.0 },
        };
        let p = steady_point(
            &model,
            force,
            &kind,
            omega,
            &start,
            &SteadySettings::default(),
        )
        .unwrap();
        assert!(p.steady, "{p:?}");
        let [stick, slip, separated] = p.period.shares;
        assert!(
            stick > 1.0 - 1e-9 && slip == 0.0 && separated == 0.0,
            "{:?}",
            p.period.shares
        );
        let r = linear_response(&model, LinearContact::Stuck, omega, force);
        let expected = r.blade.re.hypot(r.blade.im);
        let rel = (p.period.y1_fundamental - expected).abs() / expected;
        assert!(
            rel < 1e-5,
            "{} vs {expected}: {rel:e}",
            p.period.y1_fundamental
        );
        // Started from the closed form's own state, it is steady at once.
        let q = steady_point(
            &model,
            force,
            &kind,
            omega,
            &stuck_start(&model, omega, force),
            &SteadySettings::default(),
        )
        .unwrap();
        assert!(
            q.steady && q.periods < p.periods,
            "{} vs {}",
            q.periods,
            p.periods
        );
    }
}
