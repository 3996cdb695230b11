//! The forced response at constant disc speed: steady periodic points by time integration,
//! sweeps of them stepped up and down, the frequency-response curve of both methods side by
//! side, and the design curve (resonant peak against a parameter).
//!
//! **Time domain.** Each point integrates the paper's model (event-located RK4 of
//! [`crate::integrator`], stepped by a [`Session`] into a sink holding the period) at constant
//! disc speed under `F0 sin(Ω t)`, with a step that divides
//! the excitation period exactly (the largest not above `max_step`), so that the state one
//! period later is on the grid. After each period the mismatch `r` of the state with the one a
//! period before (displacements relative to the blade's amplitude, velocities to Ω times it)
//! measures how far the response is from periodic; with the contraction per period estimated
//! from successive mismatches, `ρ = r_k / r_{k−1}`, the distance left to the periodic orbit is
//! about `r ρ / (1 − ρ)`, and the point is steady when that is below `tolerance`. Points of a
//! sweep start from the state the previous one ended in (its phase is zero there: whole
//! periods), so multiple solutions and jumps show between the sweep up and the sweep down; the
//! first point starts from the stuck linear response.
//!
//! **Frequency domain.** [`crate::analysis::harmonic_balance`]. The curve is continued over
//! the range; at each time-domain point the balance is also solved from that point's own
//! harmonics, so the two methods are compared on the same orbit (at a frequency with several
//! periodic solutions, the one the sweep landed on).

use crate::analysis::harmonic_balance::{
    HarmonicBalance, HbError, HbSettings, HbSolution, SweepKind, harmonic_convergence,
};
use crate::analysis::linear::{
    LinearContact, harmonic_amplitude, linear_response, undamped_response,
};
use crate::integrator::{Divergence, IntegrationSettings, Sample, Simulation};
use crate::model::{BladeDamper, Contact, ContactKind, DiscMotion, Drive, Excitation, PhaseForm};
use crate::session::{Session, SessionError, Sink, SinkError};
use nalgebra::DVector;
use std::time::Instant;
use thiserror::Error;

/// Why a forced-response point or curve could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ForcedError {
    /// The harmonic balance failed.
    #[error(transparent)]
    Hb(#[from] HbError),
    /// The time integration diverged.
    #[error("time domain at Ω = {omega} rad/s: {divergence}")]
    Diverged {
        /// Excitation frequency (rad/s).
        omega: f64,
        /// What diverged.
        divergence: Divergence,
    },
    /// A sink of the session refused a sample (the period's buffer never does).
    #[error("forced response: {0}")]
    Sink(String),
    /// A setting is out of range.
    #[error("forced response: {name} = {value}: expected {allowed}")]
    Invalid {
        /// Setting.
        name: &'static str,
        /// Value given.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
}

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
    fn check(&self) -> Result<(), ForcedError> {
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
fn drive(kind: &SweepKind, omega: f64, force: f64) -> Drive {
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
        if mismatches.len() >= 4 {
            let k = mismatches.len();
            // The slowest contraction of the last three periods, kept below 1.
            let rho = (1..4)
                .map(|j| mismatches[k - j] / mismatches[k - j - 1].max(f64::MIN_POSITIVE))
                .fold(0.0f64, f64::max)
                .min(0.999_999);
            remaining = r * rho / (1.0 - rho);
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

/// Floquet multipliers of a periodic orbit, from the time integration.
#[derive(Debug, Clone, PartialEq)]
pub struct Floquet {
    /// The multipliers (eigenvalues of the period map's Jacobian).
    pub multipliers: Vec<crate::analysis::linear::Complex64>,
    /// The largest modulus: the orbit is stable if it is below 1.
    pub largest: f64,
}

impl Floquet {
    /// Stable: every multiplier inside the unit circle.
    pub fn stable(&self) -> bool {
        self.largest < 1.0
    }
}

/// The most steps one excitation period may take (20 s at the default 2e-5 s step): below
/// Ω = 2π / (this × step) a point would hold more than a period's samples in memory than is
/// reasonable, and a run would take hours.
pub const MAX_STEPS_PER_PERIOD: f64 = 1e6;

/// A point's stability: by its Floquet multipliers where they were found, by the continuation's
/// turning-point rule otherwise.
pub fn stability(floquet: Option<&Floquet>, turning_point_rule: Option<bool>) -> Option<bool> {
    floquet.map(Floquet::stable).or(turning_point_rule)
}

/// The largest step not above `max_step` that divides the period of Ω into whole steps.
fn period_step(omega: f64, max_step: f64) -> Result<(usize, f64), ForcedError> {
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

/// Floquet multipliers of the balance's orbit `sol`: the Jacobian of the time integration's
/// map over one period, by central differences about the orbit's state at phase zero. The
/// state is `[y1, ẏ1, y2, ẏ2]`, and the slider's offset too where the contact sticks there
/// (a slip or separation in the period wipes the element's memory). Transitions are located by
/// the integrator, so the differences carry the jumps of the non-smooth flow (saltation).
/// `None` if a perturbed run ends in another contact state (the section grazes a transition).
pub fn floquet(
    hb: &HarmonicBalance,
    sol: &HbSolution,
    max_step: f64,
) -> Result<Option<Floquet>, ForcedError> {
    let (x0, contact) = hb.start_state(sol);
    let model = *hb.model();
    let kind = hb.kind();
    let (steps, step) = period_step(sol.omega, max_step)?;
    let integration = IntegrationSettings {
        step,
        ..IntegrationSettings::default()
    };
    // Stuck throughout, the slider's offset is neutral (every offset is a periodic orbit, a
    // multiplier of exactly 1): it is held, and the map is of the four states.
    let stick = matches!(contact, Contact::Stick { .. }) && sol.contact.shares[0] < 1.0;
    let dim = if stick { 5 } else { 4 };
    let pack = |x: [f64; 4], c: Contact| -> Option<Vec<f64>> {
        let mut v = x.to_vec();
        match (c, stick) {
            (Contact::Stick { offset }, true) => v.push(offset),
            (_, true) => return None,
            (c, false) if c.kind() != contact.kind() => return None,
            _ => {}
        }
        Some(v)
    };
    let run = |v: &[f64]| -> Result<Option<Vec<f64>>, ForcedError> {
        let c = match contact {
            Contact::Stick { .. } if stick => Contact::Stick { offset: v[4] },
            other => other,
        };
        let mut session = Session::from_system(
            Simulation::new(model, drive(&kind, sol.omega, hb.force()), integration)
                .with_baseline(false)
                .with_initial_state([v[0], v[1], v[2], v[3]], c),
        );
        for _ in 0..steps {
            session
                .advance()
                .map_err(|divergence| ForcedError::Diverged {
                    omega: sol.omega,
                    divergence,
                })?;
        }
        let s = session.system().sample();
        Ok(pack([s.y1, s.v1, s.y2, s.v2], session.system().contact()))
    };
    let base = pack(x0, contact).unwrap_or_default();
    let a = sol.contact.y1_peak.max(f64::MIN_POSITIVE);
    let scale = [a, a * sol.omega, a, a * sol.omega, a];
    let mut jac = nalgebra::DMatrix::zeros(dim, dim);
    for j in 0..dim {
        // Large enough that the transitions, located to 1e-12 s, do not blur the
        // difference; small enough to stay in the linear range.
        let d = 1e-4 * scale[j];
        let mut plus = base.clone();
        let mut minus = base.clone();
        plus[j] += d;
        minus[j] -= d;
        let (Some(fp), Some(fm)) = (run(&plus)?, run(&minus)?) else {
            return Ok(None);
        };
        for i in 0..dim {
            jac[(i, j)] = (fp[i] - fm[i]) / (2.0 * d);
        }
    }
    let multipliers: Vec<_> = jac.complex_eigenvalues().iter().copied().collect();
    let largest = multipliers.iter().map(|z| z.norm()).fold(0.0, f64::max);
    Ok(Some(Floquet {
        multipliers,
        largest,
    }))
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
