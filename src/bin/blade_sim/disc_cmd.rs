//! `blade_sim disc`: the bladed disc of N coupled sectors, each damper between two neighbouring
//! blades (docs/disc.md): its linear modes per nodal diameter (`disc modes`) and its run in
//! the time domain (`disc run`). The disc is `disc.blades` (N >= 2) and
//! `disc.coupling_stiffness`, mistuned by `mistuning.scatter` from `mistuning.seed`, forced
//! in `excitation.nodal_diameter`.

use crate::params::{ParamArgs, parameters_or_exit, write_parameters};
use crate::progress::StepProgress;
use crate::progress::job_bar;
use crate::run_cmd::{Stop, Written, run_failure, settle_outputs};
use crate::{CliError, at};
use blade_dynamics::analysis::disc::DiscTrace;
use blade_dynamics::analysis::disc_balance::{
    DiscBalance, DiscOrbit, Reduction, default_range, floquet as disc_floquet, time_sweep,
};
use blade_dynamics::analysis::forced::{Direction, Floquet, ForcedError};
use blade_dynamics::analysis::harmonic_balance::{HbError, HbSettings, SweepKind};
use blade_dynamics::bag::Recording;
use blade_dynamics::model::bladed_disc::BladedDisc;
use blade_dynamics::output::write_table;
use blade_dynamics::output::{DiscCsv, write_text};
use blade_dynamics::report::disc::{
    disc_frf_rows, modes_rows, time_domain_rows, worst_peak, write_disc_frf, write_modes,
    write_run_figures,
};
use blade_dynamics::session::{Every, Session};
use blade_dynamics::settings::Configuration;
use blade_dynamics::summary::DiscSummaryAccumulator;
use std::f64::consts::PI;
use std::path::PathBuf;
use std::time::Instant;

/// What `blade_sim disc` does.
#[derive(clap::Subcommand, Debug)]
pub enum DiscCommand {
    /// The tuned disc's natural frequencies per nodal diameter (0 to N/2), with the dampers'
    /// contacts stuck and free: a CSV on stdout, or with --out the CSV, the nodal-diameter
    /// diagram (with the excitation of `excitation.engine_order` at `disc.speed`) and the
    /// parameters.
    Modes(DiscArgs),
    /// The disc through the spin-up (or at constant speed): with --out a CSV per blade
    /// (blades/blade_NNN.csv), summary.json (per-blade peaks, the worst blade), the figures
    /// (envelopes, travelling wave, the worst blade's damper's loops) and parameters.yaml;
    /// without, the summary on stdout.
    Run(DiscArgs),
    /// The disc's forced response at constant speed by harmonic balance with continuation in
    /// excitation frequency, the dampers' friction by AFT over all 2N contacts: the tuned disc
    /// by its cyclic sector, a mistuned one over the full annulus; per-blade curves, the worst
    /// blade's, and the tuned reference (frf.csv, tuned.csv, frf.png/.svg, summary.json with
    /// the amplification factor of this disc's mistuning at this forcing).
    Frf(DiscFrfArgs),
    /// The amplification factor of the worst blade over random mistuning, the dampers' contacts
    /// free (mu = 0): a Monte Carlo study to convergence of its 95 % quantile, or of --samples
    /// (a shard of them with --shard K/M); samples.csv, summary.json, worst.yaml.
    Mistuning(crate::mistuning_cmd::MistuningArgs),
    /// Joins the shards of one `disc mistuning --shard K/M` study into what one run of all its
    /// samples writes.
    Merge(crate::mistuning_cmd::MergeArgs),
    /// The analyses of a `disc run --out DIR` directory, blade by blade: t0 and the reduction
    /// rates (eq. 8-10) against the undamped disc's same blade; DIR/analysis/disc_analysis.csv
    /// and .json, the table on stdout.
    Analyze(DiscAnalyzeArgs),
}

/// `blade_sim disc analyze`.
#[derive(clap::Args, Debug)]
pub struct DiscAnalyzeArgs {
    /// A directory written by `blade_sim disc run --out DIR` (blades/, parameters.yaml), or a
    /// disc bag: `disc run --bag`, or the disc node's recording from its start.
    pub dir: PathBuf,
    /// Threshold on C for t0 (-), strictly between 0 and 1.
    #[arg(long, default_value_t = 0.999, allow_hyphen_values = true,
          value_parser = crate::ranges::flag())]
    pub flag: f64,
    /// Where to write the results (default DIR/analysis).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// The most values a `disc frf` curve's points may hold, `--curve-points` times the
/// coefficients a point (the continuation keeps up to 20 times that many points): 800 MB at
/// the worst.
pub const MAX_CURVE_VALUES: usize = 5_000_000;

/// `blade_sim disc frf`.
#[derive(clap::Args, Debug)]
pub struct DiscFrfArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// First excitation frequency (rad/s); default 0.7 times the free blades' frequency of the
    /// forced nodal diameter, less 3 sigma of the mistuning.
    #[arg(long, requires = "to", allow_hyphen_values = true)]
    pub from: Option<f64>,
    /// Last excitation frequency (rad/s); default 1.3 times the diameter's first stuck
    /// frequency, plus 3 sigma.
    #[arg(long, requires = "from", allow_hyphen_values = true)]
    pub to: Option<f64>,
    /// Least points of each continued curve (2 to 100000).
    #[arg(long, default_value_t = 100, allow_hyphen_values = true,
          value_parser = crate::ranges::count(2, crate::ranges::MAX_FRF_POINTS))]
    pub curve_points: usize,
    /// Harmonics H of the balance (even and odd; 1 to 256): on the paper's blade 8 is within
    /// about 1e-2 of the frf's default 32 (docs/forced_response.md), at a 64th of the full
    /// annulus's cost per factorisation.
    #[arg(long, default_value_t = 8, allow_hyphen_values = true,
          value_parser = crate::ranges::count(1, crate::ranges::MAX_HARMONICS))]
    pub harmonics: usize,
    /// AFT samples per period (more than 2H, at most 65536; 0 chooses max(256, 16H) rounded
    /// up to a power of 2, then to a multiple of N).
    #[arg(long, default_value_t = 0, allow_hyphen_values = true,
          value_parser = crate::ranges::count(0, crate::ranges::MAX_AFT_SAMPLES))]
    pub samples: usize,
    /// Solve a tuned disc over the full annulus too, not by its cyclic sector (a mistuned one
    /// always is).
    #[arg(long)]
    pub full_annulus: bool,
    /// Also the Floquet multipliers of every point of the disc's curve, from the time
    /// integration (4N states and the sliders, two periods each): the stability the figure
    /// and frf.csv then say. Costly on a large disc (about 0.5 s a point at N = 24).
    #[arg(long)]
    pub floquet: bool,
    /// Also the time domain on a grid of this many points of the range, stepped up and down
    /// (in parallel), each point from the previous one's end state until steady (--tolerance,
    /// --max-time): time_domain.csv and the figure's markers, where jumps and multiple
    /// solutions show (2 to 100000; needs --out).
    #[arg(long, value_name = "POINTS", requires = "out", allow_hyphen_values = true,
          value_parser = crate::ranges::count(2, crate::ranges::MAX_FRF_POINTS))]
    pub time_domain: Option<usize>,
    /// Time domain: a point is steady when its estimated distance to the periodic orbit (from
    /// the blades' fundamentals' change per period and its contraction) is below this fraction
    /// of the largest blade's amplitude (> 0, at most 1).
    #[arg(long, default_value_t = 1e-6, requires = "time_domain", allow_hyphen_values = true,
          value_parser = crate::ranges::number(|x| x > 0.0 && x <= 1.0, "a fraction > 0 and at most 1"))]
    pub tolerance: f64,
    /// Time domain: simulated seconds allowed per point (> 0, at most 3600).
    #[arg(long, default_value_t = 20.0, value_name = "S", requires = "time_domain",
          allow_hyphen_values = true,
          value_parser = crate::ranges::number(|x| x > 0.0 && x <= crate::ranges::MAX_POINT_TIME,
                                "a time in seconds > 0 and at most 3600 (an hour per point)"))]
    pub max_time: f64,
    /// Write frf.csv, tuned.csv, frf.png/.svg, summary.json and parameters.yaml here; without,
    /// frf.csv on stdout.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No summary on stderr.
    #[arg(short, long)]
    pub quiet: bool,
}

/// `blade_sim disc modes` and `disc run`.
#[derive(clap::Args, Debug)]
pub struct DiscArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// Write the command's files here with parameters.yaml (modes: modes.csv, .png, .svg;
    /// run: blades/blade_NNN.csv, summary.json and the figures).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// `disc run` only: also write the run as the disc node would record it from t = 0, a
    /// rosbag2 directory (MCAP storage) holding every topic the node publishes (without
    /// `stats`); DIR must not exist. `disc analyze DIR` reads it.
    #[arg(long, value_name = "DIR")]
    pub bag: Option<PathBuf>,
    /// No progress bar and no summary on stderr.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Runs `blade_sim disc ...`.
pub fn disc_command(command: &DiscCommand) -> Result<(), CliError> {
    match command {
        DiscCommand::Modes(args) => modes_command(args),
        DiscCommand::Run(args) => run_command(args),
        DiscCommand::Analyze(args) => analyze_command(args),
        DiscCommand::Frf(args) => frf_command(args),
        DiscCommand::Mistuning(args) => crate::mistuning_cmd::mistuning_command(args),
        DiscCommand::Merge(args) => crate::mistuning_cmd::merge_command(args),
    }
}

/// The configuration of `params`, which must be a disc (`disc.blades` >= `fewest`).
fn disc_parameters(params: &ParamArgs, fewest: i64) -> Result<Configuration, CliError> {
    let cfg = parameters_or_exit(params, None)?;
    let n = cfg.physics.disc.blades;
    if cfg.physics.integration.energy_account {
        return Err(CliError::Input(
            "integration.energy_account = true: the disc keeps no energy account (false, the \
             default; `blade_sim run` keeps the single blade's)"
                .into(),
        ));
    }
    if n < fewest {
        return Err(CliError::Input(format!(
            "disc.blades = {n}: the disc needs at least {fewest} blades (-p disc.blades:=24); \
             `blade_sim run` runs the single sector"
        )));
    }
    Ok(cfg)
}

fn modes_command(args: &DiscArgs) -> Result<(), CliError> {
    if let Some(bag) = &args.bag {
        return Err(CliError::Input(format!(
            "--bag {}: disc modes runs nothing to record; --bag is for disc run",
            bag.display()
        )));
    }
    let cfg = disc_parameters(&args.params, 2)?;
    let p = &cfg.physics;
    let disc = p.bladed_disc();
    match &args.out {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(at(dir))?;
            let png = write_modes(dir, &disc, p.excitation.engine_order, p.disc.speed)?;
            write_parameters(dir, &cfg)?;
            if !args.quiet {
                errln!(
                    "{} blades, {} nodal diameters; wrote {} and modes.csv beside it",
                    disc.blades(),
                    disc.nodal_diameters().count(),
                    png.display()
                );
            }
            Ok(())
        }
        None => crate::frf_cmd::print_csv(modes_rows(&disc)),
    }
}

/// Excitation periods at the end of a run that its figures' travelling wave and loops show.
const TAIL_PERIODS: f64 = 2.0;

fn run_command(args: &DiscArgs) -> Result<(), CliError> {
    // One blade is allowed: the disc's exact reduction to the paper's sector.
    let cfg = disc_parameters(&args.params, 1)?;
    let p = &cfg.physics;
    let stop = Stop::install()?;
    let n = p.disc.blades as usize;
    let mut written = Written {
        dir: args.out.clone().filter(|dir| !dir.exists()),
        ..Written::default()
    };
    if let Some(bag) = &args.bag {
        if n < 2 {
            return Err(CliError::Input(format!(
                "--bag {}: disc.blades = {n}: a disc node's bag needs at least 2 blades; \
                 `blade_sim run --bag` records the single sector",
                bag.display()
            )));
        }
        crate::run_cmd::check_bag(&cfg, bag)?;
    }
    if let Some(dir) = &args.out {
        check_room(p, dir)?;
    }
    let csv = match &args.out {
        Some(dir) => {
            let blades = dir.join("blades");
            if !blades.exists() {
                written.subdirs.push(blades.clone());
            }
            match std::fs::create_dir_all(&blades).and_then(|()| DiscCsv::create(&blades, n)) {
                Ok(csv) => Some(csv),
                Err(e) => {
                    written.remove();
                    return Err(at(&blades)(e));
                }
            }
        }
        None => None,
    };
    let mut session = Session::disc(p);
    let bag = match crate::run_cmd::open_bag(args.bag.as_deref(), &cfg, session.system()) {
        Ok(bag) => bag,
        Err(e) => {
            drop(csv);
            written.remove();
            return Err(e);
        }
    };
    let steps = p.steps();
    let every = p.integration.output_every.max(1) as u64;
    let period = 2.0 * PI / (p.excitation.engine_order * p.drive().disc.target().max(1e-9));
    // At most 2^16 samples and 2^21 sectors' worth (about 200 MB), whatever N and the speed.
    let tail = ((TAIL_PERIODS * period / p.integration.step).ceil() as usize)
        .min(1 << 16)
        .min((1 << 21) / n.max(1));
    let trace = DiscTrace::new(steps, 400, tail);
    let mut sinks = (
        &stop,
        (
            DiscSummaryAccumulator::new(),
            ((Every::new(every, csv), trace), bag),
        ),
    );
    let mut progress = StepProgress::new(steps, args.quiet);
    let start = Instant::now();
    let run = session.run_to_end(steps, &mut sinks, |i| progress.update(i));
    progress.finish();
    let wall = start.elapsed().as_secs_f64();
    if let Err(e) = run {
        written.remove();
        let sim = session.system();
        return Err(run_failure(e, &stop, sim, steps));
    }
    let sim = session.system();
    let (acc, trace, bag) = (&sinks.1.0, &sinks.1.1.0.1, &sinks.1.1.1);
    if let (Some(dir), Some(r)) = (&args.bag, bag.as_ref().and_then(Recording::recorded)) {
        written.bag = Some(dir.clone());
        crate::run_cmd::report_bag(dir, r, args.quiet);
    }
    let summary = acc.finish(
        sim.steps(),
        sim.nodal_diameter(),
        sim.transition_counts(),
        wall,
    );
    let json =
        serde_json::to_string_pretty(&summary).map_err(|e| CliError::Failure(e.to_string()))?;
    let Some(dir) = &args.out else {
        outln!("{json}");
        return Ok(());
    };
    written
        .files
        .extend((0..n).map(|j| DiscCsv::blade_file(&dir.join("blades"), j)));
    let finished = (|| {
        let path = dir.join("summary.json");
        write_text(&path, &(json + "\n")).map_err(at(&path))?;
        written.files.push(path);
        write_parameters(dir, &cfg)?;
        written.files.push(dir.join("parameters.yaml"));
        let mut figures = Vec::new();
        let drawn = write_run_figures(dir, trace, &summary, period, &mut figures);
        written.files.extend(figures);
        drawn?;
        Ok::<_, CliError>(())
    })();
    settle_outputs(finished, &stop, || written.remove())?;
    if !args.quiet {
        errln!(
            "{n} blades, nodal diameter {}: worst blade {} (peak |y1| {:.4} mm at t = {:.3} s, \
             {:.3} times the mean blade's); wrote {} and blades/, summary.json, the figures",
            summary.nodal_diameter,
            summary.worst_blade,
            summary.max_abs_y1_damped_m.value * 1e3,
            summary.max_abs_y1_damped_m.time,
            summary.worst_over_mean,
            dir.display()
        );
    }
    Ok(())
}

/// Refuses a run whose blade files cannot fit in the free space of `dir`'s file system, before
/// anything is run or written.
fn check_room(
    p: &blade_dynamics::config::Parameters,
    dir: &std::path::Path,
) -> Result<(), CliError> {
    use blade_dynamics::output::{free_bytes, max_row_bytes};
    use blade_dynamics::session::SECTOR_COLUMNS;
    let rows = p.steps() / p.integration.output_every.max(1) as u64 + 1;
    let bytes = rows
        .saturating_mul(max_row_bytes(SECTOR_COLUMNS))
        .saturating_mul(p.disc.blades.max(1) as u64);
    match free_bytes(dir) {
        Some(free) if bytes > free => Err(CliError::Input(format!(
            "--out {}: the {} blade files would take up to {:.3} GB ({rows} rows each), and its \
             file system has {:.3} GB free: raise integration.output_every or shorten \
             simulation.duration",
            dir.display(),
            p.disc.blades,
            bytes as f64 / 1e9,
            free as f64 / 1e9
        ))),
        _ => Ok(()),
    }
}

fn analyze_command(args: &DiscAnalyzeArgs) -> Result<(), CliError> {
    use blade_dynamics::analysis::run::{AnalysisOptions, RunAnalysis};
    use blade_dynamics::output::read_blade_timeseries;
    use rayon::prelude::*;
    let blades = args.dir.join("blades");
    let bag = if crate::analyze::is_bag(&args.dir, "blades") {
        let run = crate::analyze::without_panic_output(|| {
            blade_dynamics::bag::disc::read_disc_run(&args.dir)
        })
        .map_err(|e| CliError::Input(e.to_string()))?;
        let r = &run.report;
        errln!(
            "bag: {} samples per blade from {} messages on {}, {} events",
            r.samples,
            r.messages,
            r.topic,
            r.events
        );
        for w in &r.warnings {
            errln!("warning: {w}");
        }
        Some(run)
    } else {
        None
    };
    let p = match &bag {
        Some(run) => run.parameters.clone(),
        None => crate::analyze::run_parameters(&args.dir, None)?,
    };
    let n = p.disc.blades.max(1) as usize;
    let mut options = AnalysisOptions::for_parameters(&p);
    options.search.flag = args.flag;
    // In parallel, then in blade order: the error reported is the first blade's.
    let results: Vec<Result<RunAnalysis, CliError>> = (0..n)
        .into_par_iter()
        .map(|j| {
            if let Some(run) = &bag {
                return RunAnalysis::new(&run.blades[j], &options).map_err(|e| {
                    CliError::Input(format!("{} blade {j}: {e}", args.dir.display()))
                });
            }
            let path = DiscCsv::blade_file(&blades, j);
            let record =
                read_blade_timeseries(&path).map_err(|e| CliError::Input(e.to_string()))?;
            RunAnalysis::new(&record, &options)
                .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))
        })
        .collect();
    let analyses = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    let out = args.out.clone().unwrap_or_else(|| {
        if args.dir.is_file() {
            args.dir.with_extension("analysis")
        } else {
            args.dir.join("analysis")
        }
    });
    std::fs::create_dir_all(&out).map_err(at(&out))?;
    let (header, rows) = blade_dynamics::report::disc::analysis_rows(&analyses);
    let csv = out.join("disc_analysis.csv");
    let names: Vec<&str> = header.iter().map(String::as_str).collect();
    blade_dynamics::output::write_table(&csv, &names, &rows).map_err(at(&csv))?;
    let json = serde_json::json!({
        "blades": n,
        "flag": args.flag,
        "per_blade": rows.iter().map(|r| {
            names.iter().zip(r).map(|(k, v)| ((*k).to_string(), serde_json::Value::from(v.parse::<f64>().ok()))).collect::<serde_json::Map<_, _>>()
        }).collect::<Vec<_>>(),
        "warnings": analyses.iter().enumerate().flat_map(|(j, a)| a.warnings.iter().map(move |w| format!("blade {j}: {w}"))).collect::<Vec<_>>(),
    });
    let path = out.join("disc_analysis.json");
    let text = serde_json::to_string_pretty(&json).map_err(|e| CliError::Failure(e.to_string()))?;
    write_text(&path, &(text + "\n")).map_err(at(&path))?;
    for (j, a) in analyses.iter().enumerate() {
        for w in &a.warnings {
            errln!("warning: blade {j}: {w}");
        }
    }
    crate::frf_cmd::print_csv((header, rows))
}

/// The balance's failure as the command's: a bad setting is the user's input.
fn hb_error(e: HbError) -> CliError {
    match e {
        HbError::Invalid { .. } => CliError::Input(e.to_string()),
        _ => CliError::Failure(e.to_string()),
    }
}

fn frf_command(args: &DiscFrfArgs) -> Result<(), CliError> {
    let cfg = disc_parameters(&args.params, 2)?;
    let p = &cfg.physics;
    // The parameters' own check has refused a fractional EO with the diameter following it.
    let n = p.nodal_diameter().ok_or_else(|| {
        CliError::Failure("excitation.nodal_diameter: no diameter for this engine order".into())
    })?;
    let disc = p.bladed_disc();
    let force = p.excitation.amplitude;
    let kind = SweepKind::Frequency {
        disc_speed: p.disc.speed,
    };
    let (from, to) = match (args.from, args.to) {
        (Some(a), Some(b)) => (a, b),
        _ => default_range(&disc, n, p.mistuning.scatter),
    };
    crate::frf_cmd::check_range(("--from", "--to"), (from, to), &kind, p)?;
    let settings = HbSettings {
        harmonics: args.harmonics,
        samples: args.samples,
        ..HbSettings::default()
    };
    let mistuned = !disc.is_tuned();
    let tuned_disc = BladedDisc::tuned(disc.sector, disc.blades(), disc.coupling_stiffness);
    let reference = DiscBalance::new(tuned_disc, n, force, kind, settings, Reduction::Cyclic)
        .map_err(hb_error)?;
    let reduction = if mistuned || args.full_annulus {
        Reduction::FullAnnulus
    } else {
        Reduction::Cyclic
    };
    let hb =
        DiscBalance::new(disc.clone(), n, force, kind, settings, reduction).map_err(hb_error)?;
    // A curve holds up to 20 times --curve-points points, each with every sector's
    // coefficients (a cyclic point's spread over the annulus): bounded.
    let stored = 2 * (2 * args.harmonics + 1) * disc.blades();
    if args.curve_points.saturating_mul(stored) > MAX_CURVE_VALUES {
        return Err(CliError::Input(format!(
            "--curve-points {} with {stored} coefficients a point (2 N (2H + 1)): expected at \
             most {} points here (--curve-points times the coefficients at most \
             {MAX_CURVE_VALUES}: a curve's memory bounded)",
            args.curve_points,
            MAX_CURVE_VALUES / stored
        )));
    }
    let clock = Instant::now();
    let tuned = reference
        .continuation(from, to, args.curve_points)
        .map_err(hb_error)?;
    let curve = if reduction == Reduction::Cyclic {
        tuned.clone()
    } else {
        if !args.quiet {
            errln!(
                "continuing the full annulus: {} unknowns, {} blades, H = {}",
                hb.unknowns(),
                disc.blades(),
                args.harmonics
            );
        }
        hb.continuation(from, to, args.curve_points)
            .map_err(hb_error)?
    };
    let multipliers: Vec<Option<Floquet>> = if args.floquet {
        use rayon::prelude::*;
        let bar = job_bar(curve.len(), "Floquet multipliers", args.quiet);
        let out = curve
            .par_iter()
            .map(|point| {
                // A perturbed run that diverges leaves that point without multipliers.
                let f = disc_floquet(&hb, point, p.integration.step)
                    .map_err(|e| {
                        errln!(
                            "warning: Floquet multipliers at Ω = {} rad/s: {e}",
                            point.omega
                        )
                    })
                    .ok()
                    .flatten();
                bar.inc(1);
                f
            })
            .collect::<Vec<_>>();
        bar.finish_and_clear();
        out
    } else {
        Vec::new()
    };
    let (up, down) = match args.time_domain {
        Some(points) => {
            let grid: Vec<f64> = (0..points)
                .map(|i| from + (to - from) * i as f64 / (points - 1) as f64)
                .collect();
            let step = p.integration.step;
            let bar = job_bar(2 * points, "time domain", args.quiet);
            let sweep = |direction| {
                time_sweep(
                    &hb,
                    &grid,
                    direction,
                    step,
                    args.tolerance,
                    args.max_time,
                    &|| bar.inc(1),
                )
            };
            let (up, down) = rayon::join(|| sweep(Direction::Up), || sweep(Direction::Down));
            bar.finish_and_clear();
            // A point that failed is said and left out; the sweep went on from the stuck disc.
            let keep = |r: Vec<Result<DiscOrbit, ForcedError>>, direction: &str| {
                r.into_iter()
                    .filter_map(|o| {
                        o.map_err(|e| errln!("warning: time domain, swept {direction}: {e}"))
                            .ok()
                    })
                    .collect::<Vec<_>>()
            };
            let (up, down) = (keep(up, "up"), keep(down, "down"));
            let unsteady = up.iter().chain(&down).filter(|o| !o.steady).count();
            if unsteady > 0 {
                errln!(
                    "warning: {unsteady} time-domain points not steady to --tolerance {} in \
                     --max-time {} s (time_domain.csv's `steady` column)",
                    args.tolerance,
                    args.max_time
                );
            }
            (up, down)
        }
        None => (Vec::new(), Vec::new()),
    };
    let seconds = clock.elapsed().as_secs_f64();
    let (peak, tuned_peak) = (worst_peak(&curve), worst_peak(&tuned));
    let summary = match (peak, tuned_peak) {
        (Some((w, j, a)), Some((wt, _, at))) => serde_json::json!({
            "blades": disc.blades(),
            "nodal_diameter": n,
            "excitation_amplitude_n": force,
            "disc_speed_rad_s": p.disc.speed,
            "harmonics": args.harmonics,
            "aft_samples": hb.samples(),
            "reduction": if reduction == Reduction::Cyclic { "cyclic" } else { "full annulus" },
            "points": curve.len(),
            "tuned_points": tuned.len(),
            "worst_blade": j,
            "worst_peak_m": a,
            "worst_peak_frequency_rad_s": w,
            "tuned_peak_m": at,
            "tuned_peak_frequency_rad_s": wt,
            "amplification_factor": a / at,
            "seconds": seconds,
        }),
        _ => {
            return Err(CliError::Failure(
                "the continuation returned no point".into(),
            ));
        }
    };
    let report = format!(
        "{} blades, nodal diameter {n}, F0 = {force} N at {} rad/s: worst blade {} peaks at \
         {:.4e} m (Ω = {:.2} rad/s); the tuned disc at {:.4e} m (Ω = {:.2} rad/s): AF = {:.4} \
         ({} and {} points, {seconds:.2} s)",
        disc.blades(),
        p.disc.speed,
        summary["worst_blade"],
        summary["worst_peak_m"].as_f64().unwrap_or(f64::NAN),
        summary["worst_peak_frequency_rad_s"]
            .as_f64()
            .unwrap_or(f64::NAN),
        summary["tuned_peak_m"].as_f64().unwrap_or(f64::NAN),
        summary["tuned_peak_frequency_rad_s"]
            .as_f64()
            .unwrap_or(f64::NAN),
        summary["amplification_factor"].as_f64().unwrap_or(f64::NAN),
        curve.len(),
        tuned.len(),
    );
    match &args.out {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(at(dir))?;
            for (name, points, f) in [
                ("frf.csv", &curve, &multipliers[..]),
                ("tuned.csv", &tuned, &[][..]),
            ] {
                let (header, rows) = disc_frf_rows(points, f);
                let header: Vec<&str> = header.iter().map(String::as_str).collect();
                let csv = dir.join(name);
                write_table(&csv, &header, &rows).map_err(at(&csv))?;
            }
            let json = dir.join("summary.json");
            write_text(&json, &format!("{:#}\n", summary)).map_err(at(&json))?;
            let title = format!(
                "{} blades, nodal diameter {n}, F0 = {force} N, {} rad/s",
                disc.blades(),
                p.disc.speed
            );
            if args.time_domain.is_some() {
                let (header, rows) = time_domain_rows(&up, &down);
                let header: Vec<&str> = header.iter().map(String::as_str).collect();
                let csv = dir.join("time_domain.csv");
                write_table(&csv, &header, &rows).map_err(at(&csv))?;
            }
            let png = write_disc_frf(
                &dir.join("frf"),
                &title,
                &curve,
                &multipliers,
                &tuned,
                (&up, &down),
            )?;
            write_parameters(dir, &cfg)?;
            if !args.quiet {
                errln!("{report}");
                errln!("wrote {} and the CSVs beside it", png.display());
            }
            Ok(())
        }
        None => {
            crate::frf_cmd::print_csv(disc_frf_rows(&curve, &multipliers))?;
            if !args.quiet {
                errln!("{report}");
            }
            Ok(())
        }
    }
}
