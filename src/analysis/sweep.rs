//! Parameter sweeps (paper Fig. 11–16): any parameter over a range or a list, optionally with
//! linked parameters set from expressions at each point (the paper's mass sweep sets
//! m2 = m3 + 0.009 kg: [`Link`] `damper.equivalent_mass=damper.mass+0.009`). Each point is a
//! whole run ([`super::run::simulate`], then [`RunAnalysis`]); the points run in parallel over
//! all cores with rayon, and come back in sweep order. The undamped blade does not depend on
//! the damper or the contact: points that would integrate the same one share it (the first
//! runs both blades, the others the damped blade alone), with the same results to the last
//! bit ([`run_sweep`]). [`run_sweeps`] runs several sweeps as one parallel job.
//!
//! At each point the swept value is set first, then each link in order (a link may refer to
//! the swept parameter and to earlier links), and the parameter set is validated as a whole; a
//! point whose parameters are rejected (e.g. m3 ≥ m2) reports that error and the others go on.

use super::AnalysisError;
use super::expression::{ExpressionError, Link};
use super::record::Columns;
use super::record::Record;
use super::run::{AnalysisOptions, BaselineAnalysis, RunAnalysis, SimulatedRun, simulate_reusing};
use crate::config::{ConfigError, ConfigErrors, ParameterSet, Parameters, Value};
use crate::summary::Range;
use rayon::prelude::*;
use thiserror::Error;

/// Why a sweep, or one of its points, could not be done.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SweepError {
    /// The swept or linked parameter does not exist.
    #[error("{0}")]
    Parameter(ConfigError),
    /// A linked parameter or a name in an expression is not a number.
    #[error("parameter `{name}` is a {type_name}; a {role} must be numeric (double)")]
    NotNumeric {
        /// Dotted name.
        name: String,
        /// Its type.
        type_name: &'static str,
        /// `linked parameter` or `range sweep`.
        role: &'static str,
    },
    /// A range that is not a range.
    #[error("sweep range from {from} to {to} with {points} points: {allowed}")]
    BadRange {
        /// Start.
        from: f64,
        /// End.
        to: f64,
        /// Points.
        points: usize,
        /// What is allowed.
        allowed: &'static str,
    },
    /// A link's expression failed.
    #[error("{0}")]
    Expression(#[from] ExpressionError),
    /// The point's parameters are invalid.
    #[error("parameters rejected: {0}")]
    Parameters(ConfigErrors),
    /// The point's analysis failed.
    #[error("{0}")]
    Analysis(#[from] AnalysisError),
    /// The baseline is off, so there are no reduction rates.
    #[error("simulation.baseline is false: a sweep needs the undamped baseline for its rates")]
    NoBaseline,
}

/// What to sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Dotted name of the swept parameter.
    pub parameter: String,
    /// Its values, in order.
    pub values: Vec<Value>,
    /// Parameters set from expressions at each point, in order.
    pub links: Vec<Link>,
}

impl Sweep {
    /// `points` evenly spaced values from `from` to `to`, both included (one point: `from`).
    pub fn range(parameter: &str, from: f64, to: f64, points: usize) -> Result<Self, SweepError> {
        let bad = |allowed| SweepError::BadRange {
            from,
            to,
            points,
            allowed,
        };
        if !(from.is_finite() && to.is_finite()) {
            return Err(bad("both ends must be finite numbers"));
        }
        if points == 0 {
            return Err(bad("at least one point is needed"));
        }
        let values = (0..points)
            .map(|i| {
                let x = if points == 1 {
                    from
                } else {
                    from + (to - from) * i as f64 / (points - 1) as f64
                };
                Value::Double(x)
            })
            .collect();
        Ok(Self {
            parameter: parameter.to_string(),
            values,
            links: Vec::new(),
        })
    }

    /// The given values.
    pub fn list(parameter: &str, values: Vec<Value>) -> Self {
        Self {
            parameter: parameter.to_string(),
            values,
            links: Vec::new(),
        }
    }

    /// Adds a linked parameter.
    pub fn with_link(mut self, link: Link) -> Self {
        self.links.push(link);
        self
    }

    /// Checks names and types against the parameter table before anything runs.
    pub fn check(&self, base: &Parameters) -> Result<(), SweepError> {
        base.get(&self.parameter).map_err(SweepError::Parameter)?;
        for link in &self.links {
            let v = base.get(&link.parameter).map_err(SweepError::Parameter)?;
            if !matches!(v, Value::Double(_)) {
                return Err(SweepError::NotNumeric {
                    name: link.parameter.clone(),
                    type_name: v.type_name(),
                    role: "linked parameter",
                });
            }
            for name in link.expression.names() {
                match base.get(&name) {
                    Ok(Value::Double(_) | Value::Integer(_)) => {}
                    Ok(v) => {
                        return Err(SweepError::NotNumeric {
                            name,
                            type_name: v.type_name(),
                            role: "name in an expression",
                        });
                    }
                    Err(e) => return Err(SweepError::Parameter(e)),
                }
            }
        }
        Ok(())
    }

    /// The parameters of point `index`: the swept value, then the links, validated.
    /// Returns them with the linked values (SI units).
    pub fn point(
        &self,
        base: &Parameters,
        index: usize,
    ) -> Result<(Parameters, Vec<(String, f64)>), SweepError> {
        let value = &self.values[index];
        let mut p = base.clone();
        p.set(&self.parameter, &coerce(base, &self.parameter, value))
            .map_err(|e| SweepError::Parameters(e.into()))?;
        let mut linked = Vec::with_capacity(self.links.len());
        for link in &self.links {
            let lookup = |name: &str| match p.get(name) {
                Ok(Value::Double(x)) => Some(x),
                Ok(Value::Integer(i)) => Some(i as f64),
                _ => None,
            };
            let x = link.expression.evaluate(&lookup)?;
            p.set(&link.parameter, &Value::Double(x))
                .map_err(|e| SweepError::Parameters(e.into()))?;
            linked.push((link.parameter.clone(), x));
        }
        p.validate().map_err(SweepError::Parameters)?;
        Ok((p, linked))
    }

    /// The abscissa of point `index` for plots: the value if numeric, else the index.
    pub fn abscissa(&self, index: usize) -> f64 {
        match &self.values[index] {
            Value::Double(x) => *x,
            Value::Integer(i) => *i as f64,
            _ => index as f64,
        }
    }
}

/// An integer parameter swept over a range gets its value rounded when it is integral.
fn coerce(base: &Parameters, name: &str, v: &Value) -> Value {
    match (base.get(name), v) {
        (Ok(Value::Integer(_)), Value::Double(x)) if x.fract() == 0.0 => Value::Integer(*x as i64),
        _ => v.clone(),
    }
}

/// The result at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct PointAnalysis {
    /// t0, t0', rates, companions, warnings.
    pub analysis: RunAnalysis,
    /// Range of N over the run (N).
    pub normal_load: Range,
    /// Range of f1 over the run (N).
    pub friction_force: Range,
    /// Located contact transitions.
    pub transitions: u64,
}

/// One point of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// Position in the sweep.
    pub index: usize,
    /// The swept value.
    pub value: Value,
    /// Abscissa for plots ([`Sweep::abscissa`]).
    pub abscissa: f64,
    /// Linked parameters and their values (SI units).
    pub linked: Vec<(String, f64)>,
    /// The analysis, or why there is none.
    pub outcome: Result<PointAnalysis, SweepError>,
}

/// Simulates and analyses one point.
pub fn run_point(p: &Parameters, options: &AnalysisOptions) -> Result<PointAnalysis, SweepError> {
    run_leader(p, options, &mut Record::default()).0
}

/// [`run_point`] into the memory of `spent` (left holding this point's record), with the
/// undamped blade's analysis for the points that share it; none where the simulation failed
/// (the point's error).
fn run_leader(
    p: &Parameters,
    options: &AnalysisOptions,
    spent: &mut Record,
) -> (Result<PointAnalysis, SweepError>, Option<Baseline>) {
    if !p.simulation.baseline {
        return (Err(SweepError::NoBaseline), None);
    }
    let run = match simulate_reusing(
        p,
        Columns::Displacements,
        std::mem::take(spent),
        &mut |_, _| {},
    ) {
        Ok(run) => run,
        Err(e) => return (Err(e.into()), None),
    };
    let baseline = BaselineAnalysis::of(&run.record, options);
    let point = point_of(&run, &baseline, options);
    *spent = run.record;
    (point, Some(baseline))
}

/// A point's parameters, its linked values and its analysis options.
type Prepared = (Parameters, Vec<(String, f64)>, AnalysisOptions);

/// The analysis of a point whose undamped blade is shared.
type Baseline = Result<Option<BaselineAnalysis>, AnalysisError>;

/// A point whose undamped blade is that of its group's leader: the damped blade alone is
/// integrated (the undamped blade's response does not depend on the damper or the contact:
/// [`BaselineKey`]).
fn run_member(
    p: &Parameters,
    options: &AnalysisOptions,
    baseline: &Baseline,
    spent: &mut Record,
) -> Result<PointAnalysis, SweepError> {
    let mut damped_only = p.clone();
    damped_only.simulation.baseline = false;
    let run = simulate_reusing(
        &damped_only,
        Columns::Damped,
        std::mem::take(spent),
        &mut |_, _| {},
    )?;
    let point = point_of(&run, baseline, options);
    *spent = run.record;
    point
}

fn point_of(
    run: &SimulatedRun,
    baseline: &Baseline,
    options: &AnalysisOptions,
) -> Result<PointAnalysis, SweepError> {
    Ok(PointAnalysis {
        analysis: RunAnalysis::with_baseline(&run.record, baseline, options)?,
        normal_load: run.normal_load,
        friction_force: run.friction_force,
        transitions: run.transitions,
    })
}

/// What the undamped blade's record and analysis depend on: the blade, the drive, the
/// integration, the run's length and sampling, and the analysis options. Points of a sweep
/// with equal keys have the same baseline to the last bit.
#[derive(Debug)]
#[expect(
    dead_code,
    reason = "read through its Debug text, the key of the grouping"
)]
struct BaselineKey {
    blade: crate::model::Oscillator,
    drive: crate::model::Drive,
    integration: crate::integrator::IntegrationSettings,
    steps: u64,
    output_every: i64,
    options: AnalysisOptions,
}

impl BaselineKey {
    fn of(p: &Parameters, options: &AnalysisOptions) -> Self {
        Self {
            blade: p.model().blade,
            drive: p.drive(),
            integration: p.integration(),
            steps: p.steps(),
            output_every: p.integration.output_every,
            options: *options,
        }
    }
}

/// Runs every point of `sweep` on top of `base`, in parallel; `options(p)` gives the analysis
/// settings of a point's parameters and `done(index)` is called as each point finishes (from
/// the worker threads).
///
/// Points whose undamped blade is the same (equal blade, drive, integration, length, sampling
/// and analysis options: a sweep over a damper's or the contact's parameter) share it: the first of them runs both blades, the others the damped
/// blade alone against its baseline's analysis. The results are those of [`run_point`] at
/// every point, to the last bit (a test checks it).
pub fn run_sweep(
    base: &Parameters,
    sweep: &Sweep,
    options: &(dyn Fn(&Parameters) -> AnalysisOptions + Sync),
    done: &(dyn Fn(usize) + Sync),
) -> Result<Vec<SweepPoint>, SweepError> {
    let mut all = run_sweeps(base, &[sweep], options, &|_, index| done(index))?;
    Ok(all.pop().unwrap_or_default())
}

/// [`run_sweep`] of several sweeps on the same base as one parallel job (no core idles at the
/// end of one sweep while the next waits), their points sharing baselines across sweeps too;
/// `done(sweep, index)` as each point finishes. One result per sweep, in order.
pub fn run_sweeps(
    base: &Parameters,
    sweeps: &[&Sweep],
    options: &(dyn Fn(&Parameters) -> AnalysisOptions + Sync),
    done: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<Vec<SweepPoint>>, SweepError> {
    for sweep in sweeps {
        sweep.check(base)?;
    }
    // Every point of every sweep, as (sweep, index) and its parameters.
    let jobs: Vec<(usize, usize)> = sweeps
        .iter()
        .enumerate()
        .flat_map(|(s, sweep)| (0..sweep.values.len()).map(move |i| (s, i)))
        .collect();
    let prepared: Vec<Result<Prepared, SweepError>> = jobs
        .iter()
        .map(|&(s, index)| {
            sweeps[s].point(base, index).map(|(p, linked)| {
                let o = options(&p);
                (p, linked, o)
            })
        })
        .collect();
    // The group of each job: the first job with its key. The key's Debug text writes every
    // number so that it reads back to the same bits: equal texts are equal keys.
    let mut groups = std::collections::HashMap::new();
    let leader: Vec<usize> = prepared
        .iter()
        .enumerate()
        .map(|(j, point)| match point {
            Ok((p, _, o)) if p.simulation.baseline => *groups
                .entry(format!("{:?}", BaselineKey::of(p, o)))
                .or_insert(j),
            _ => j,
        })
        .collect();
    let outcome = |j: usize, outcome: Result<PointAnalysis, SweepError>| {
        done(jobs[j].0, jobs[j].1);
        outcome
    };
    // The leaders (and every job without a group), then the members against their leader's
    // baseline.
    let first: Vec<(usize, Result<PointAnalysis, SweepError>, Option<Baseline>)> = (0..jobs.len())
        .filter(|&j| leader[j] == j)
        .collect::<Vec<_>>()
        .into_par_iter()
        .map_init(Record::default, |spent, j| match &prepared[j] {
            Ok((p, _, o)) => {
                let (point, baseline) = run_leader(p, o, spent);
                (j, outcome(j, point), baseline)
            }
            Err(e) => (j, outcome(j, Err(e.clone())), None),
        })
        .collect();
    // Each leader's baseline by job index (none for a job that is no leader or has none).
    let mut baselines: Vec<Option<&Baseline>> = vec![None; jobs.len()];
    for (j, _, baseline) in &first {
        baselines[*j] = baseline.as_ref();
    }
    let baseline_of = |j: usize| baselines[leader[j]];
    let members: Vec<(usize, Result<PointAnalysis, SweepError>)> = (0..jobs.len())
        .filter(|&j| leader[j] != j)
        .collect::<Vec<_>>()
        .into_par_iter()
        .map_init(Record::default, |spent, j| {
            let point = match (&prepared[j], baseline_of(j)) {
                (Ok((p, _, o)), Some(baseline)) => run_member(p, o, baseline, spent),
                // The leader's run ended before its baseline: each point on its own.
                (Ok((p, _, o)), None) => run_leader(p, o, spent).0,
                (Err(e), _) => Err(e.clone()),
            };
            (j, outcome(j, point))
        })
        .collect();
    // Every job is a leader or a member, once.
    let mut outcomes: Vec<(usize, Result<PointAnalysis, SweepError>)> = first
        .into_iter()
        .map(|(j, point, _)| (j, point))
        .chain(members)
        .collect();
    outcomes.sort_by_key(|(j, _)| *j);
    let mut results: Vec<Vec<SweepPoint>> = sweeps.iter().map(|_| Vec::new()).collect();
    for ((j, outcome), linked) in outcomes.into_iter().zip(prepared) {
        let (s, index) = jobs[j];
        let sweep = sweeps[s];
        results[s].push(SweepPoint {
            index,
            value: sweep.values[index].clone(),
            abscissa: sweep.abscissa(index),
            linked: linked.map_or_else(|_| Vec::new(), |(_, linked, _)| linked),
            outcome,
        });
    }
    Ok(results)
}
