//! One parameter set from simulation to analysis: [`simulate`] integrates the damped blade and
//! its undamped baseline into a [`Record`] (in memory), and [`RunAnalysis::new`] finds t0 and
//! t0' and computes the reduction rates, their companions and the warnings.
//!
//! # How long a run must be
//!
//! The reference of the steady-state search is the run's last period, so the run must end well
//! after the slowest blade has settled: with c1 = 1 N s/m the undamped blade's free vibration
//! decays as `exp(−c1 t / 2m1)`, a time constant of 1 s, and after the spin-up's resonance
//! crossing it starts some 30 times larger than the forced response. A run that ends too early
//! has residual free vibration in its reference, and t0' (and with it E_dt, A_dt, A_ds) moves
//! with the run length. [`DEFAULT_ANALYSIS_DURATION`] is chosen from a study of t0' against the
//! run length (docs/analysis.md), and [`RunAnalysis`] warns when less than
//! [`AnalysisOptions::steady_margin`] of steady state follows a blade's t0.

use super::AnalysisError;
use super::record::{Columns, Record, Recorder};
use super::reduction::{BladeMetrics, CompanionRates, Companions, ReductionRates};
use super::steady_state::{
    SearchMethod, Signal, SteadyState, SteadyStateSearch, steady_state_time,
};
use crate::config::{DiscProfile, Parameters};
use crate::session::{Every, Session, SessionError};
use crate::summary::{ContactRanges, Range};
use std::f64::consts::PI;

/// Default simulated duration (s) for analyses (`blade_sim sweep`, `blade_sim paper`): long
/// enough for both blades of the paper's cases to be steady for several seconds before the end
/// (module docs).
pub const DEFAULT_ANALYSIS_DURATION: f64 = 20.0;

/// Free-decay time constants of the undamped blade that must follow t0 before the end of a
/// run (without a warning): ln 100, so the free vibration left in the reference period is at
/// most 1 % of what `flag` admits at t0. At the paper's c1 = 1 N s/m and m1 = 0.5 kg the time
/// constant 2 m1/c1 is 1 s, so the margin is 4.6 s; the study in docs/analysis.md found t0'
/// settled to 0.3 ms with 5.2 s of margin and 39 ms off with 3.2 s.
pub const STEADY_MARGIN_TIME_CONSTANTS: f64 = 4.605_170_185_988_091;

/// Longest margin asked for (s) (for c1 = 0, where the free vibration never decays).
pub const MAX_STEADY_MARGIN: f64 = 60.0;

/// Least steady time (s) after t0 without a warning, for parameters `p`:
/// [`STEADY_MARGIN_TIME_CONSTANTS`] × 2 m1/c1, at most [`MAX_STEADY_MARGIN`].
pub fn steady_margin(p: &Parameters) -> f64 {
    let c1 = p.blade.damping;
    if c1 > 0.0 {
        (STEADY_MARGIN_TIME_CONSTANTS * 2.0 * p.blade.mass / c1).min(MAX_STEADY_MARGIN)
    } else {
        MAX_STEADY_MARGIN
    }
}

/// Whole periods of the companion steady power.
pub const DEFAULT_COMPANION_PERIODS: usize = 10;

/// Settings of a run's analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalysisOptions {
    /// Excitation period T (s): 2π/(EO·ω0).
    pub period: f64,
    /// Steady-state search (flag, method).
    pub search: SteadyStateSearch,
    /// Companion metrics.
    pub companions: Companions,
    /// Least steady time (s) after t0 without a warning ([`steady_margin`]).
    pub steady_margin: f64,
    /// Also search t0 with the other method (linear scan for bisection and back) and warn
    /// where the two differ.
    pub cross_check: bool,
    /// Time from which the disc turns at its working speed (s): the end of the spin-up, 0 at
    /// constant speed. A record that ends before it holds no response at the speed the
    /// period is that of, and is refused.
    pub at_speed_from: f64,
}

impl AnalysisOptions {
    /// The defaults for parameter set `p`: `T = 2π/(EO·ω0)`, flag 0.999 with bisection, the
    /// companion horizon at the end of the spin-up (1 s for a constant speed).
    pub fn for_parameters(p: &Parameters) -> Self {
        let horizon = match p.disc.profile {
            DiscProfile::SpinUp => p.disc.spin_up_time,
            DiscProfile::Constant => 1.0,
        };
        Self {
            period: excitation_period(p),
            search: SteadyStateSearch::default(),
            companions: Companions {
                periods: DEFAULT_COMPANION_PERIODS,
                transient_horizon: horizon,
            },
            steady_margin: steady_margin(p),
            cross_check: false,
            at_speed_from: match p.disc.profile {
                DiscProfile::SpinUp => p.disc.spin_up_time,
                DiscProfile::Constant => 0.0,
            },
        }
    }
}

/// Steady excitation period T = 2π/(EO·ω0) (s) (Section 3: f_e = ω0/2π for EO = 1).
pub fn excitation_period(p: &Parameters) -> f64 {
    2.0 * PI / (p.excitation.engine_order * p.disc.speed)
}

/// A simulated run: the record and the ranges of N and f1 (refined between samples, as in
/// `summary.json`).
#[derive(Debug, Clone)]
pub struct SimulatedRun {
    /// The samples kept (every `integration.output_every`-th step).
    pub record: Record,
    /// Range of the normal load N over the run (N).
    pub normal_load: Range,
    /// Range of the friction force f1 over the run (N).
    pub friction_force: Range,
    /// Located contact transitions.
    pub transitions: u64,
}

/// Integrates `p` for `simulation.duration` and records it; `progress(done, total)` is called
/// every 65 536 steps. A run whose state becomes non-finite ends with
/// [`AnalysisError::Diverged`].
pub fn simulate(
    p: &Parameters,
    columns: Columns,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<SimulatedRun, AnalysisError> {
    simulate_reusing(p, columns, Record::default(), progress)
}

/// [`simulate`], recording into the memory of `spent`, a record that is no longer needed (its
/// values are cleared first). A sweep passes each point the record of its previous one: a
/// 20 s record is 32 MB, and memory fresh from the system costs a page fault per 4 KiB.
pub fn simulate_reusing(
    p: &Parameters,
    columns: Columns,
    spent: Record,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<SimulatedRun, AnalysisError> {
    let mut session = Session::new(p);
    let steps = p.steps();
    let every = p.integration.output_every.max(1) as u64;
    let recorder = Recorder::reusing(
        columns,
        p.integration.step * every as f64,
        (steps / every + 1) as usize,
        spent,
    );
    let mut sinks = (ContactRanges::default(), Every::new(every, recorder));
    let run = session.run(steps, &mut sinks, |i| progress(i, steps));
    match run {
        Ok(()) => {}
        Err(SessionError::Diverged(d)) => return Err(AnalysisError::Diverged(d)),
        Err(SessionError::Sink(e)) => return Err(AnalysisError::Sink(e)),
    }
    let (contact, recorder) = (sinks.0, sinks.1.inner);
    Ok(SimulatedRun {
        record: recorder.finish(),
        normal_load: contact.normal_load(),
        friction_force: contact.friction_force(),
        transitions: session.system().transition_counts().total(),
    })
}

/// Something a user should know about an analysis that still has a result.
#[derive(Debug, Clone, PartialEq)]
pub enum AnalysisWarning {
    /// Less than the margin of steady state follows t0: the reference may still hold
    /// transient, and t0 and the rates may move with the run length.
    ShortSteadyState {
        /// Signal (`y1` or `y1'`).
        signal: &'static str,
        /// Its t0 (s).
        steady_state_time: f64,
        /// End of the record (s).
        end_time: f64,
        /// The margin asked for (s).
        margin: f64,
    },
    /// The bisection stepped over failing windows that the linear scan would stop at.
    SteppedOverFailingWindows {
        /// Signal.
        signal: &'static str,
        /// Bisection t0 (s).
        bisection: f64,
        /// Linear-scan t0 (s).
        linear: f64,
    },
}

impl std::fmt::Display for AnalysisWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AnalysisWarning::ShortSteadyState {
                signal,
                steady_state_time,
                end_time,
                margin,
            } => write!(
                f,
                "run too short for {signal}: its t0 = {steady_state_time:.4} s leaves {:.3} s of \
                 steady state before the end ({end_time:.3} s), less than {margin:.2} s; t0 and \
                 the rates may move with the run length: run at least {:.1} s",
                end_time - steady_state_time,
                steady_state_time + margin
            ),
            AnalysisWarning::SteppedOverFailingWindows {
                signal,
                bisection,
                linear,
            } => write!(
                f,
                "{signal}: the bisection found t0 = {bisection:.4} s, the linear scan \
                 {linear:.4} s: the bisection stepped over failing windows (C near flag)"
            ),
        }
    }
}

/// t0 and metrics of one blade.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BladeAnalysis {
    /// The steady-state search's result.
    pub steady_state: SteadyState,
    /// The metrics the rates are made of.
    pub metrics: BladeMetrics,
}

impl BladeAnalysis {
    /// Analyses one blade's displacement `values` (with velocities `velocity` if known).
    pub fn new(
        signal: &Signal<'_>,
        velocity: Option<&[f64]>,
        options: &AnalysisOptions,
    ) -> Result<Self, AnalysisError> {
        let steady_state = steady_state_time(signal, options.period, &options.search)?;
        let metrics = BladeMetrics::new(
            signal,
            velocity,
            &steady_state,
            options.period,
            &options.companions,
        );
        Ok(Self {
            steady_state,
            metrics,
        })
    }
}

/// The analysis of one run: both blades' t0, the rates and their companions.
#[derive(Debug, Clone, PartialEq)]
pub struct RunAnalysis {
    /// Options used.
    pub options: AnalysisOptions,
    /// End of the record (s).
    pub end_time: f64,
    /// The damped blade y1.
    pub damped: BladeAnalysis,
    /// The undamped blade y1' (None without a baseline).
    pub undamped: Option<BladeAnalysis>,
    /// E_ds, E_dt, A_ds, A_dt (None without a baseline).
    pub rates: Option<ReductionRates>,
    /// The companions (None without a baseline).
    pub companions: Option<CompanionRates>,
    /// t0 of both blades by the other search method, with [`AnalysisOptions::cross_check`].
    pub cross_check: Option<CrossCheck>,
    /// Warnings.
    pub warnings: Vec<AnalysisWarning>,
}

/// t0 by the other search method (same flag).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CrossCheck {
    /// The damped blade.
    pub damped: SteadyState,
    /// The undamped blade.
    pub undamped: Option<SteadyState>,
    /// The reduction rates with these t0 (None without a baseline).
    pub rates: Option<ReductionRates>,
}

/// One blade's analysis, and its t0 by the other search method with the metrics at that t0
/// (with [`AnalysisOptions::cross_check`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct CheckedBlade {
    main: BladeAnalysis,
    other: Option<(SteadyState, BladeMetrics)>,
}

impl CheckedBlade {
    fn new(
        signal: &Signal<'_>,
        velocity: Option<&[f64]>,
        options: &AnalysisOptions,
    ) -> Result<Self, AnalysisError> {
        let main = BladeAnalysis::new(signal, velocity, options)?;
        let other = if options.cross_check {
            let search = SteadyStateSearch {
                flag: options.search.flag,
                method: match options.search.method {
                    SearchMethod::Bisection => SearchMethod::LinearScan,
                    SearchMethod::LinearScan => SearchMethod::Bisection,
                },
            };
            let state = steady_state_time(signal, options.period, &search)?;
            // The metrics read t0 alone: at the same t0 they are the main ones.
            let metrics =
                if (state.index, state.time) == (main.steady_state.index, main.steady_state.time) {
                    main.metrics
                } else {
                    BladeMetrics::new(
                        signal,
                        velocity,
                        &state,
                        options.period,
                        &options.companions,
                    )
                };
            Some((state, metrics))
        } else {
            None
        };
        Ok(Self { main, other })
    }
}

/// The undamped blade's analysis of a record, which every run with the same blade, drive,
/// step, duration and analysis options shares: its response does not depend on the damper
/// or the contact. A sweep over a damper's or the contact's parameter analyses it once
/// ([`super::sweep::run_sweep`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaselineAnalysis {
    blade: CheckedBlade,
}

impl BaselineAnalysis {
    /// The undamped blade of `record` (`None` if the record has none).
    pub fn of(record: &Record, options: &AnalysisOptions) -> Result<Option<Self>, AnalysisError> {
        if !record.has_baseline() {
            return Ok(None);
        }
        check_end(record, options)?;
        let uv = (record.undamped_v1.len() == record.len()
            && record.undamped_v1.iter().all(|v| v.is_finite()))
        .then_some(&record.undamped_v1[..]);
        let blade = CheckedBlade::new(
            &record_signal(record, "y1'", &record.undamped_y1),
            uv,
            options,
        )?;
        Ok(Some(Self { blade }))
    }
}

fn record_signal<'a>(record: &Record, name: &'static str, values: &'a [f64]) -> Signal<'a> {
    Signal {
        name,
        values,
        start_time: record.start_time,
        interval: record.interval,
    }
}

/// A record that ends before the disc reaches its working speed is refused.
fn check_end(record: &Record, options: &AnalysisOptions) -> Result<(), AnalysisError> {
    let end = record.start_time + record.len().saturating_sub(1) as f64 * record.interval;
    if end <= options.at_speed_from {
        return Err(AnalysisError::EndsBeforeWorkingSpeed {
            end,
            at_speed_from: options.at_speed_from,
        });
    }
    Ok(())
}

impl RunAnalysis {
    /// Analyses `record` with `options`.
    pub fn new(record: &Record, options: &AnalysisOptions) -> Result<Self, AnalysisError> {
        Self::with_baseline(record, &BaselineAnalysis::of(record, options), options)
    }

    /// Analyses the damped blade of `record` against `baseline`: the undamped blade's
    /// analysis ([`BaselineAnalysis::of`]) of a record with the same blade, drive,
    /// integration, duration and options (the record's own baseline, if any, is not read).
    /// It equals [`RunAnalysis::new`] of the record that holds both blades, errors included:
    /// the damped blade's come first, then the baseline's.
    pub fn with_baseline(
        record: &Record,
        baseline: &Result<Option<BaselineAnalysis>, AnalysisError>,
        options: &AnalysisOptions,
    ) -> Result<Self, AnalysisError> {
        check_end(record, options)?;
        let v1 = (record.v1.len() == record.len()).then_some(&record.v1[..]);
        let damped = CheckedBlade::new(&record_signal(record, "y1", &record.y1), v1, options)?;
        let baseline = baseline.clone()?;
        Ok(Self::assemble(record, options, damped, baseline))
    }

    fn assemble(
        record: &Record,
        options: &AnalysisOptions,
        damped: CheckedBlade,
        baseline: Option<BaselineAnalysis>,
    ) -> Self {
        let undamped = baseline.map(|b| b.blade);
        let end_time = record.end_time();
        let mut warnings = Vec::new();
        let blades = [("y1", Some(&damped)), ("y1'", undamped.as_ref())];
        for (name, blade) in blades {
            if let Some(b) = blade
                && end_time - b.main.steady_state.time < options.steady_margin
            {
                warnings.push(AnalysisWarning::ShortSteadyState {
                    signal: name,
                    steady_state_time: b.main.steady_state.time,
                    end_time,
                    margin: options.steady_margin,
                });
            }
        }
        let cross_check = damped.other.map(|(d, d_metrics)| {
            let u = undamped.and_then(|u| u.other);
            let pairs = [
                ("y1", Some(damped.main.steady_state), Some(d)),
                (
                    "y1'",
                    undamped.map(|u| u.main.steady_state),
                    u.map(|(state, _)| state),
                ),
            ];
            for (name, main, alt) in pairs {
                if let (Some(a), Some(b)) = (main, alt)
                    && a.index != b.index
                {
                    let (bisection, linear) = if a.method == SearchMethod::Bisection {
                        (a.time, b.time)
                    } else {
                        (b.time, a.time)
                    };
                    warnings.push(AnalysisWarning::SteppedOverFailingWindows {
                        signal: name,
                        bisection,
                        linear,
                    });
                }
            }
            CrossCheck {
                damped: d,
                undamped: u.map(|(state, _)| state),
                rates: u.map(|(_, u_metrics)| ReductionRates::new(&d_metrics, &u_metrics)),
            }
        });
        let rates = undamped.map(|u| ReductionRates::new(&damped.main.metrics, &u.main.metrics));
        let companions =
            undamped.map(|u| CompanionRates::new(&damped.main.metrics, &u.main.metrics));
        Self {
            options: *options,
            end_time,
            damped: damped.main,
            undamped: undamped.map(|u| u.main),
            rates,
            companions,
            cross_check,
            warnings,
        }
    }
}
