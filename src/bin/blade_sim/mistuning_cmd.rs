//! `blade_sim disc mistuning` and `disc merge`: the amplification factor of the bladed disc's
//! worst blade over random mistuning (docs/disc.md, "Mistuning statistics"), with the dampers'
//! contacts free (μ = 0), by Monte Carlo: to convergence of its 95 % quantile, or a fixed number
//! of samples, split into shards that `disc merge` joins exactly.

use crate::params::{ParamArgs, parameters_or_exit};
use crate::{CliError, at};
use blade_dynamics::analysis::disc_balance::default_range;
use blade_dynamics::analysis::harmonic_balance::HbError;
use blade_dynamics::analysis::mistuning::{
    Band, MistuningSample, SampleError, Study, StudyModel, bootstrap_sd, quantile, whitehead_bound,
};
use blade_dynamics::config::ParameterSet;
use blade_dynamics::model::bladed_disc::ChainDamping;
use blade_dynamics::output::{parameters_file, write_table, write_text};
use blade_dynamics::settings::Configuration;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// The quantile whose convergence is watched.
const QUANTILE: f64 = 0.95;
/// Samples added between two convergence checks.
const CHUNK: u64 = 100;
/// Samples between two updates of the progress bar of a fixed number of samples.
const PROGRESS_CHUNK: usize = 1000;
/// Bootstrap resamples of a convergence check.
const RESAMPLES: usize = 200;

/// `blade_sim disc mistuning`.
#[derive(clap::Args, Debug)]
pub struct MistuningArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// A fixed number of samples (indices 0 to S-1); without it, samples are added 100 at a
    /// time until the 95 % quantile of AF has converged (3 bootstrap standard deviations below
    /// 5 % of it) or --max-samples is reached.
    #[arg(long, value_name = "S", allow_hyphen_values = true,
          value_parser = crate::ranges::count(1, crate::ranges::MAX_MISTUNING_SAMPLES))]
    pub samples: Option<usize>,
    /// The most samples of a run to convergence.
    #[arg(long, default_value_t = 10_000, value_name = "S", allow_hyphen_values = true,
          value_parser = crate::ranges::count(200, crate::ranges::MAX_MISTUNING_SAMPLES))]
    pub max_samples: usize,
    /// This shard of the samples, K of M (0 <= K < M): indices i with i mod M = K; needs
    /// --samples. `disc merge` joins the M shards' directories.
    #[arg(long, value_name = "K/M", value_parser = parse_shard)]
    pub shard: Option<(u64, u64)>,
    /// Hysteretic damping of loss factor ETA on the blades' (and the coupling's) stiffness
    /// instead of the sector's viscous blade.damping.
    #[arg(long, value_name = "ETA", allow_hyphen_values = true,
          value_parser = crate::ranges::number(|x| x > 0.0 && x <= 1.0, "a loss factor > 0 and <= 1"))]
    pub loss_factor: Option<f64>,
    /// The band of excitation frequency, FROM:TO in rad/s (default: the free blades' family of
    /// nodal diameters, widened by 3 sigma + 2 % on each side).
    #[arg(long, value_name = "FROM:TO", value_parser = parse_band)]
    pub band: Option<(f64, f64)>,
    /// Frequencies of the band's grid (the maxima are then refined between grid points);
    /// with --friction, the least points of each sample's continued curve. Default 2000, and
    /// 40 with --friction.
    #[arg(long, allow_hyphen_values = true,
          value_parser = crate::ranges::count(3, crate::ranges::MAX_FRF_POINTS))]
    pub points: Option<usize>,
    /// With the dampers' friction (contact.friction_coefficient, excitation.amplitude at
    /// disc.speed): each sample's full annulus continued over the band by harmonic balance
    /// (docs/disc.md), the tuned disc by its cyclic sector; the blades' viscous damping. The
    /// default band is then that of `disc frf`.
    #[arg(long, conflicts_with = "loss_factor")]
    pub friction: bool,
    /// With --friction: harmonics H of the balance (1 to 256).
    #[arg(long, default_value_t = 8, requires = "friction", allow_hyphen_values = true,
          value_parser = crate::ranges::count(1, crate::ranges::MAX_HARMONICS))]
    pub harmonics: usize,
    /// Write samples.csv, summary.json, study.json, worst.yaml (the worst sample's
    /// disc.stiffness_deviations, to rerun with `disc run --params`) and parameters.yaml here;
    /// without, the summary on stdout.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// A sweep instead of one study: `coupling:FROM:TO:POINTS` (kc / k1, log-spaced) or
    /// `scatter:FROM:TO:POINTS` (sigma, evenly spaced), each point a study of --samples
    /// (default 200); with --out, sweep.csv and af_sweep.png/.svg with Whitehead's bound.
    #[arg(long, value_name = "WHAT:FROM:TO:POINTS", value_parser = parse_sweep)]
    pub sweep: Option<AfSweep>,
    /// No progress on stderr.
    #[arg(short, long)]
    pub quiet: bool,
}

/// What `--sweep` varies, over which values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AfSweep {
    /// The coupling (kc / k1, log-spaced), else the scatter σ (evenly spaced).
    pub coupling: bool,
    /// From.
    pub from: f64,
    /// To.
    pub to: f64,
    /// Points (2 to 200).
    pub points: usize,
}

impl AfSweep {
    fn values(&self) -> Vec<f64> {
        (0..self.points)
            .map(|i| {
                let t = i as f64 / (self.points - 1) as f64;
                if self.coupling {
                    (self.from.ln() + t * (self.to.ln() - self.from.ln())).exp()
                } else {
                    self.from + t * (self.to - self.from)
                }
            })
            .collect()
    }
}

fn parse_sweep(s: &str) -> Result<AfSweep, String> {
    let bad = || {
        format!(
            "`{s}`: allowed is coupling:FROM:TO:POINTS (kc / k1, 0 < FROM < TO <= 1000) or \
             scatter:FROM:TO:POINTS (sigma, 0 < FROM < TO <= 0.5), POINTS from 2 to 200"
        )
    };
    let parts: Vec<&str> = s.split(':').collect();
    let [what, from, to, points] = parts[..] else {
        return Err(bad());
    };
    let (from, to): (f64, f64) = (
        from.parse().map_err(|_| bad())?,
        to.parse().map_err(|_| bad())?,
    );
    let points: usize = points.parse().map_err(|_| bad())?;
    let coupling = match what {
        "coupling" => true,
        "scatter" => false,
        _ => return Err(bad()),
    };
    let top = if coupling { 1000.0 } else { 0.5 };
    let fine = from.is_finite() && to.is_finite() && from > 0.0 && from < to && to <= top;
    if !(fine && (2..=200).contains(&points)) {
        return Err(bad());
    }
    Ok(AfSweep {
        coupling,
        from,
        to,
        points,
    })
}

/// `blade_sim disc merge`.
#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// The shards' output directories (`disc mistuning --shard K/M --out DIR`), every K of one
    /// study once.
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// Where to write the merged study (as one run of all its samples writes it).
    #[arg(long, value_name = "DIR", required = true)]
    pub out: PathBuf,
}

fn parse_shard(s: &str) -> Result<(u64, u64), String> {
    let bad = || format!("`{s}`: allowed is K/M with whole numbers 0 <= K < M, e.g. 0/4");
    let (k, m) = s.split_once('/').ok_or_else(bad)?;
    let (k, m): (u64, u64) = (
        k.trim().parse().map_err(|_| bad())?,
        m.trim().parse().map_err(|_| bad())?,
    );
    if k >= m {
        return Err(bad());
    }
    Ok((k, m))
}

fn parse_band(s: &str) -> Result<(f64, f64), String> {
    let bad = || format!("`{s}`: allowed is FROM:TO in rad/s, 0 < FROM < TO, e.g. 800:1000");
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if !(a.is_finite() && b.is_finite() && a > 0.0 && a < b) {
        return Err(bad());
    }
    Ok((a, b))
}

/// Refuses `--out DIR` for `what` if DIR exists: a study's files are never mixed with others.
fn new_dir(dir: &Path, what: &str) -> Result<(), CliError> {
    if dir.exists() {
        return Err(CliError::Input(format!(
            "--out {}: exists already; {what} needs a new directory",
            dir.display()
        )));
    }
    Ok(())
}

/// What defines a study (every shard of it the same): compared by `disc merge`.
fn definition(cfg: &Configuration, study: &Study, samples: Option<u64>) -> Value {
    json!({
        "parameters": parameters_file(cfg),
        "damping": model_json(study.model()),
        "band": study.band(),
        "samples": samples,
    })
}

/// The model `model_json` wrote.
fn model_of_json(v: &Value) -> StudyModel {
    if let Some(h) = v["friction"]["harmonics"].as_u64() {
        return StudyModel::Friction {
            harmonics: h as usize,
        };
    }
    match v["loss_factor"].as_f64() {
        Some(eta) => StudyModel::Free(ChainDamping::Hysteretic(eta)),
        None => StudyModel::Free(ChainDamping::Viscous),
    }
}

/// How study.json says a study's model and damping ([`model_of_json`] reads it back).
fn model_json(m: StudyModel) -> Value {
    match m {
        StudyModel::Free(ChainDamping::Viscous) => json!({"viscous": "blade.damping"}),
        StudyModel::Free(ChainDamping::Hysteretic(eta)) => json!({"loss_factor": eta}),
        StudyModel::Friction { harmonics } => {
            json!({"viscous": "blade.damping", "friction": {"harmonics": harmonics}})
        }
    }
}

/// The model `args` ask for.
fn model_of(args: &MistuningArgs) -> StudyModel {
    if args.friction {
        StudyModel::Friction {
            harmonics: args.harmonics,
        }
    } else {
        StudyModel::Free(
            args.loss_factor
                .map_or(ChainDamping::Viscous, ChainDamping::Hysteretic),
        )
    }
}

/// Samples between two convergence checks, and between two updates of the progress bar.
fn chunks(model: StudyModel) -> (u64, usize) {
    match model {
        StudyModel::Free(_) => (CHUNK, PROGRESS_CHUNK),
        // A sample is a continued curve: fewer at a time.
        StudyModel::Friction { .. } => (20, 4),
    }
}

/// A sample's failure as the command's.
fn sample_error(e: SampleError) -> CliError {
    match e.error {
        HbError::Invalid { .. } => CliError::Input(e.to_string()),
        _ => CliError::Failure(e.to_string()),
    }
}

/// The summary of `samples` (in index order): the same for one run and for merged shards.
fn summary(
    cfg: &Configuration,
    study: &Study,
    samples: &[MistuningSample],
    converged: Option<bool>,
) -> Value {
    let p = &cfg.physics;
    let af: Vec<f64> = samples.iter().map(|s| s.af).collect();
    let worst = samples
        .iter()
        .fold(None::<&MistuningSample>, |w, s| match w {
            Some(w) if w.af >= s.af => Some(w),
            _ => Some(s),
        });
    let mean = af.iter().sum::<f64>() / af.len().max(1) as f64;
    json!({
        "blades": p.disc.blades,
        "nodal_diameter": p.nodal_diameter(),
        "coupling_stiffness_n_per_m": p.disc.coupling_stiffness,
        "scatter": p.mistuning.scatter,
        "seed": p.mistuning.seed,
        "tuned_peak": study.tuned,
        "samples": samples.len(),
        "af": {
            "q95": quantile(&af, QUANTILE),
            "q95_bootstrap_sd": bootstrap_sd(&af, QUANTILE, RESAMPLES, p.mistuning.seed as u64),
            "mean": mean,
            "min": af.iter().copied().fold(f64::INFINITY, f64::min),
            "max": af.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        },
        "converged": converged,
        "whitehead_bound": whitehead_bound(p.disc.blades.max(1) as usize),
        "worst": worst.map(|w| json!({"index": w.index, "af": w.af, "blade": w.peak.blade, "frequency_rad_per_s": w.peak.frequency})),
    })
}

const SAMPLE_COLUMNS: [&str; 5] = [
    "index",
    "af",
    "worst_blade",
    "frequency_rad_per_s",
    "peak_m",
];

fn sample_rows(samples: &[MistuningSample]) -> Vec<Vec<String>> {
    samples
        .iter()
        .map(|s| {
            vec![
                s.index.to_string(),
                s.af.to_string(),
                s.peak.blade.to_string(),
                s.peak.frequency.to_string(),
                s.peak.amplitude.to_string(),
            ]
        })
        .collect()
}

/// Runs `blade_sim disc mistuning`.
pub fn mistuning_command(args: &MistuningArgs) -> Result<(), CliError> {
    let cfg = parameters_or_exit(&args.params, None)?;
    let p = &cfg.physics;
    if p.disc.blades < 2 {
        return Err(CliError::Input(format!(
            "disc.blades = {}: a mistuning study needs a disc of at least 2 blades (-p disc.blades:=24)",
            p.disc.blades
        )));
    }
    if !p.disc.stiffness_deviations.is_empty() {
        return Err(CliError::Input(
            "disc.stiffness_deviations is given: a mistuning study draws every sample's deviations from mistuning.scatter and mistuning.seed; leave it empty ([])".into(),
        ));
    }
    if p.mistuning.scatter <= 0.0 && args.sweep.is_none_or(|s| s.coupling) {
        return Err(CliError::Input(
            "mistuning.scatter = 0: every sample would be the tuned disc (AF = 1); give sigma, e.g. -p mistuning.scatter:=0.02".into(),
        ));
    }
    if let Some(sweep) = args.sweep {
        return sweep_command(args, &cfg, sweep);
    }
    if args.shard.is_some() && args.samples.is_none() {
        return Err(CliError::Input(
            "--shard needs --samples: a shard is a fixed part of a fixed set of samples (a run to convergence is not shardable)".into(),
        ));
    }
    if let Some(dir) = &args.out {
        new_dir(dir, "a study")?;
    }
    let model = model_of(args);
    let (chunk, progress_chunk) = chunks(model);
    let study = study_of(args, p, model)?;
    let (samples, converged) = match (args.samples.map(|s| s as u64), args.shard) {
        (Some(s), shard) => {
            let (k, m) = shard.unwrap_or((0, 1));
            let indices: Vec<u64> = (k..s).step_by(m as usize).collect();
            // In chunks, for the progress bar (the samples are the same: each is alone).
            let bar = crate::progress::sample_bar(indices.len() as u64, args.quiet);
            let mut all = Vec::with_capacity(indices.len());
            for part in indices.chunks(progress_chunk) {
                all.extend(
                    study
                        .run_parallel(part.iter().copied())
                        .map_err(sample_error)?,
                );
                bar.set_position(all.len() as u64);
            }
            bar.finish_and_clear();
            (all, None)
        }
        (None, _) => {
            let mut all = Vec::new();
            let mut converged = false;
            while all.len() < args.max_samples {
                let from = all.len() as u64;
                let to = (from + chunk).min(args.max_samples as u64);
                all.extend(study.run_parallel(from..to).map_err(sample_error)?);
                let af: Vec<f64> = all.iter().map(|s: &MistuningSample| s.af).collect();
                let q = quantile(&af, QUANTILE);
                let sd = bootstrap_sd(&af, QUANTILE, RESAMPLES, p.mistuning.seed as u64);
                if !args.quiet {
                    errln!(
                        "{} samples: AF q95 = {q:.5}, bootstrap sd {sd:.2e} ({:.2} % of it, 3 sd)",
                        all.len(),
                        300.0 * sd / q
                    );
                }
                if all.len() >= 200 && 3.0 * sd < 0.05 * q {
                    converged = true;
                    break;
                }
            }
            if !converged {
                errln!(
                    "warning: the 95 % quantile did not converge in --max-samples = {} samples; the figures are those of the samples run",
                    args.max_samples
                );
            }
            (all, Some(converged))
        }
    };
    let s = summary(&cfg, &study, &samples, converged);
    let Some(dir) = &args.out else {
        outln!(
            "{}",
            serde_json::to_string_pretty(&s).map_err(|e| CliError::Failure(e.to_string()))?
        );
        return Ok(());
    };
    let shard = args.shard.map(|(k, m)| json!({"k": k, "m": m}));
    write_study(
        dir,
        &cfg,
        &study,
        args.samples.map(|s| s as u64),
        shard,
        &samples,
        &s,
    )?;
    if !args.quiet {
        errln!(
            "{} samples: AF q95 = {}, max {} (sample {}); Whitehead's bound {:.4}; wrote {}",
            samples.len(),
            s["af"]["q95"],
            s["af"]["max"],
            s["worst"]["index"],
            s["whitehead_bound"].as_f64().unwrap_or(f64::NAN),
            dir.display()
        );
    }
    Ok(())
}

/// The study of `p` as `args` set its band, damping checked to give the tuned disc a peak.
fn study_of(
    args: &MistuningArgs,
    p: &blade_dynamics::config::Parameters,
    model: StudyModel,
) -> Result<Study, CliError> {
    let tuned = {
        let mut t = p.clone();
        t.disc.stiffness_deviations = vec![0.0; p.disc.blades as usize];
        t.bladed_disc()
    };
    let friction = matches!(model, StudyModel::Friction { .. });
    let points = args.points.unwrap_or(if friction { 40 } else { 2000 });
    if let StudyModel::Friction { harmonics } = model {
        // A sample's curve holds up to 20 times 4 times (the retry) --points points of every
        // sector's coefficients, one curve a thread: bounded as `disc frf`'s.
        let stored = 2 * (2 * harmonics + 1) * p.disc.blades.max(1) as usize;
        if (4 * points).saturating_mul(stored) > crate::disc_cmd::MAX_CURVE_VALUES {
            return Err(CliError::Input(format!(
                "--points {points} with --friction and {stored} coefficients a point \
                 (2 N (2H + 1)): expected at most {} (4 times --points times the coefficients \
                 at most {}: a sample's memory bounded)",
                crate::disc_cmd::MAX_CURVE_VALUES / (4 * stored),
                crate::disc_cmd::MAX_CURVE_VALUES
            )));
        }
    }
    let band = match (args.band, friction) {
        (Some((from, to)), _) => Band { from, to, points },
        (None, false) => Band::around(&tuned, 3.0 * p.mistuning.scatter + 0.02, points),
        (None, true) => {
            let (from, to) =
                default_range(&tuned, p.nodal_diameter().unwrap_or(0), p.mistuning.scatter);
            Band { from, to, points }
        }
    };
    make_study(p, model, band)
}

/// The study of `p` of `model` over `band`, its tuned disc checked to have a peak.
fn make_study(
    p: &blade_dynamics::config::Parameters,
    model: StudyModel,
    band: Band,
) -> Result<Study, CliError> {
    let study = match model {
        StudyModel::Free(damping) => Study::new(p, damping, band),
        StudyModel::Friction { harmonics } => {
            Study::with_friction(p, harmonics, band).map_err(sample_error)?
        }
    };
    if !(study.tuned.amplitude.is_finite() && study.tuned.amplitude > 0.0) {
        return Err(CliError::Input(format!(
            "the tuned disc has no finite peak in the band {}..{} rad/s (undamped: blade.damping = 0 without --loss-factor?)",
            band.from, band.to
        )));
    }
    Ok(study)
}

/// `--sweep`: a study of `--samples` (default 200) at each value.
fn sweep_command(
    args: &MistuningArgs,
    cfg: &Configuration,
    sweep: AfSweep,
) -> Result<(), CliError> {
    use blade_dynamics::report::disc::{AfPoint, write_af_sweep};
    if args.shard.is_some() {
        return Err(CliError::Input(
            "--shard with --sweep: a sweep is not sharded; shard one study at a time".into(),
        ));
    }
    if let Some(dir) = &args.out {
        new_dir(dir, "a sweep")?;
    }
    let model = model_of(args);
    let samples = args.samples.unwrap_or(200) as u64;
    let k1 = cfg.physics.blade.stiffness;
    let mut rows = Vec::new();
    let mut points = Vec::new();
    let friction = matches!(model, StudyModel::Friction { .. });
    let stats = |af: &[f64]| AfPoint {
        x: 0.0,
        q95: quantile(af, QUANTILE),
        mean: af.iter().sum::<f64>() / af.len() as f64,
        max: af.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    };
    let mut free_points = Vec::new();
    for v in sweep.values() {
        let mut p = cfg.physics.clone();
        if sweep.coupling {
            p.disc.coupling_stiffness = v * k1;
        } else {
            p.mistuning.scatter = v;
        }
        let x = if sweep.coupling { v.log10() } else { v };
        let run = |study: &Study| -> Result<Vec<f64>, CliError> {
            Ok(study
                .run_parallel(0..samples)
                .map_err(sample_error)?
                .iter()
                .map(|s| s.af)
                .collect())
        };
        let point = AfPoint {
            x,
            ..stats(&run(&study_of(args, &p, model)?)?)
        };
        // With friction, the same samples with the contacts free (the viscous chain, its own
        // default grid of 2000 points), for the figure's reference.
        let free = if friction {
            let tuned = {
                let mut t = p.clone();
                t.disc.stiffness_deviations = vec![0.0; p.disc.blades as usize];
                t.bladed_disc()
            };
            let band = match args.band {
                Some((from, to)) => Band {
                    from,
                    to,
                    points: 2000,
                },
                None => Band::around(&tuned, 3.0 * p.mistuning.scatter + 0.02, 2000),
            };
            let study = make_study(&p, StudyModel::Free(ChainDamping::Viscous), band)?;
            Some(AfPoint {
                x,
                ..stats(&run(&study)?)
            })
        } else {
            None
        };
        if !args.quiet {
            errln!(
                "{} = {v:.4e}: AF q95 {:.4}, mean {:.4}, max {:.4}{}",
                if sweep.coupling { "kc / k1" } else { "sigma" },
                point.q95,
                point.mean,
                point.max,
                free.map_or(String::new(), |f| format!(
                    "; contacts free: q95 {:.4}, max {:.4}",
                    f.q95, f.max
                ))
            );
        }
        let mut row = vec![
            v.to_string(),
            p.disc.coupling_stiffness.to_string(),
            p.mistuning.scatter.to_string(),
            point.q95.to_string(),
            point.mean.to_string(),
            point.max.to_string(),
        ];
        if let Some(f) = free {
            row.extend([f.q95.to_string(), f.mean.to_string(), f.max.to_string()]);
            free_points.push(f);
        }
        rows.push(row);
        points.push(point);
    }
    let all = [
        "value",
        "coupling_stiffness_n_per_m",
        "scatter",
        "af_q95",
        "af_mean",
        "af_max",
        "af_free_q95",
        "af_free_mean",
        "af_free_max",
    ];
    let header = &all[..if friction { 9 } else { 6 }];
    let Some(dir) = &args.out else {
        return crate::frf_cmd::print_csv((header.iter().map(|h| h.to_string()).collect(), rows));
    };
    std::fs::create_dir_all(dir).map_err(at(dir))?;
    let csv = dir.join("sweep.csv");
    write_table(&csv, header, &rows).map_err(at(&csv))?;
    let n = cfg.physics.disc.blades as usize;
    let with_dampers = if friction {
        format!(", dampers at F0 = {} N", cfg.physics.excitation.amplitude)
    } else {
        String::new()
    };
    let (title, x_label) = if sweep.coupling {
        (
            format!(
                "{n} blades, sigma = {}{}: AF against the coupling",
                cfg.physics.mistuning.scatter, with_dampers
            ),
            "log10(kc / k1)",
        )
    } else {
        (
            format!(
                "{n} blades, kc = {} N/m{}: AF against the scatter",
                cfg.physics.disc.coupling_stiffness, with_dampers
            ),
            "sigma (-)",
        )
    };
    let png = write_af_sweep(
        &dir.join("af_sweep"),
        &title,
        x_label,
        &points,
        &free_points,
        whitehead_bound(n),
    )
    .map_err(|e| CliError::Failure(e.to_string()))?;
    crate::params::write_parameters(dir, cfg)?;
    if !args.quiet {
        errln!("wrote {} and sweep.csv beside it", png.display());
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn write_study(
    dir: &Path,
    cfg: &Configuration,
    study: &Study,
    samples_asked: Option<u64>,
    shard: Option<Value>,
    samples: &[MistuningSample],
    summary: &Value,
) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(at(dir))?;
    let csv = dir.join("samples.csv");
    write_table(&csv, &SAMPLE_COLUMNS, &sample_rows(samples)).map_err(at(&csv))?;
    let json_file = |name: &str, v: &Value| {
        let path = dir.join(name);
        let text = serde_json::to_string_pretty(v).map_err(|e| CliError::Failure(e.to_string()))?;
        write_text(&path, &(text + "\n")).map_err(at(&path))
    };
    json_file("summary.json", summary)?;
    json_file(
        "study.json",
        &json!({"definition": definition(cfg, study, samples_asked), "shard": shard}),
    )?;
    crate::params::write_parameters(dir, cfg)?;
    if let Some(index) = summary["worst"]["index"].as_u64() {
        let mut worst = cfg.clone();
        worst.physics.disc.stiffness_deviations = cfg.physics.sample_deviations(index);
        worst.physics.mistuning.scatter = 0.0;
        let path = dir.join("worst.yaml");
        write_text(&path, &parameters_file(&worst)).map_err(at(&path))?;
    }
    Ok(())
}

/// Runs `blade_sim disc merge`: the shards of one study into the files one run of all its
/// samples writes, bit for bit.
pub fn merge_command(args: &MergeArgs) -> Result<(), CliError> {
    new_dir(&args.out, "the merged study")?;
    let mut definition: Option<Value> = None;
    let mut shards = std::collections::BTreeSet::new();
    let mut modulus = None;
    let mut samples: Vec<MistuningSample> = Vec::new();
    for dir in &args.shards {
        let path = dir.join("study.json");
        let text = std::fs::read_to_string(&path).map_err(at(&path))?;
        let study: Value = serde_json::from_str(&text)
            .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
        let (Some(k), Some(m)) = (study["shard"]["k"].as_u64(), study["shard"]["m"].as_u64())
        else {
            return Err(CliError::Input(format!(
                "{}: not a shard (written without --shard K/M)",
                path.display()
            )));
        };
        match (&definition, modulus) {
            (None, _) => {
                definition = Some(study["definition"].clone());
                modulus = Some(m);
            }
            (Some(d), Some(mm)) if *d == study["definition"] && mm == m => {}
            _ => {
                return Err(CliError::Input(format!(
                    "{}: a shard of another study (its parameters, damping, band, samples or M differ from {}'s)",
                    dir.display(),
                    args.shards[0].display()
                )));
            }
        }
        if !shards.insert(k) {
            return Err(CliError::Input(format!(
                "{}: shard {k}/{m} given twice",
                dir.display()
            )));
        }
        let csv = dir.join("samples.csv");
        samples.extend(read_samples(&csv)?);
    }
    let (Some(definition), Some(m)) = (definition, modulus) else {
        return Err(CliError::Input("no shard given".into()));
    };
    let missing: Vec<u64> = (0..m).filter(|k| !shards.contains(k)).collect();
    if !missing.is_empty() {
        return Err(CliError::Input(format!(
            "shards {missing:?} of {m} are missing: give every shard K/{m} of the study once"
        )));
    }
    let yaml = definition["parameters"].as_str().unwrap_or_default();
    let cfg = Configuration::default()
        .with_yaml(yaml, "study.json", "/blade_node")
        .map_err(|e| CliError::Input(format!("study.json's parameters: {e}")))?;
    let model = model_of_json(&definition["damping"]);
    let band: Band = serde_json::from_value(definition["band"].clone())
        .map_err(|e| CliError::Input(format!("study.json's band: {e}")))?;
    let total = definition["samples"].as_u64().unwrap_or(0);
    samples.sort_by_key(|s| s.index);
    if samples.len() as u64 != total || samples.iter().enumerate().any(|(i, s)| s.index != i as u64)
    {
        return Err(CliError::Input(format!(
            "the shards hold {} samples, not each of the study's {total} once",
            samples.len()
        )));
    }
    let study = make_study(&cfg.physics, model, band)?;
    let s = summary(&cfg, &study, &samples, None);
    write_study(&args.out, &cfg, &study, Some(total), None, &samples, &s)?;
    errln!(
        "merged {m} shards, {} samples, into {}",
        samples.len(),
        args.out.display()
    );
    Ok(())
}

/// The samples of a `samples.csv`, every field checked.
fn read_samples(path: &Path) -> Result<Vec<MistuningSample>, CliError> {
    use blade_dynamics::analysis::mistuning::BandPeak;
    let mut reader = csv::Reader::from_path(path)
        .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?
        .iter()
        .map(String::from)
        .collect();
    if header != SAMPLE_COLUMNS {
        return Err(CliError::Input(format!(
            "{}: columns {header:?}, expected {SAMPLE_COLUMNS:?}",
            path.display()
        )));
    }
    let mut out = Vec::new();
    for (line, row) in reader.records().enumerate() {
        let bad =
            |what: String| CliError::Input(format!("{} line {}: {what}", path.display(), line + 2));
        let row = row.map_err(|e| bad(e.to_string()))?;
        let number = |i: usize| -> Result<f64, CliError> {
            let t = row.get(i).unwrap_or("");
            t.parse::<f64>()
                .map_err(|_| bad(format!("`{t}` in {} is not a number", SAMPLE_COLUMNS[i])))
        };
        let whole = |i: usize| -> Result<u64, CliError> {
            let t = row.get(i).unwrap_or("");
            t.parse::<u64>().map_err(|_| {
                bad(format!(
                    "`{t}` in {} is not a whole number",
                    SAMPLE_COLUMNS[i]
                ))
            })
        };
        out.push(MistuningSample {
            index: whole(0)?,
            af: number(1)?,
            peak: BandPeak {
                blade: whole(2)? as usize,
                frequency: number(3)?,
                amplitude: number(4)?,
            },
        });
    }
    Ok(out)
}
