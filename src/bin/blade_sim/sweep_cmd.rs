//! `blade_sim sweep`: one parameter over a range or a list, optionally with linked parameters,
//! every point simulated and analysed in parallel; a CSV of all per-point results and plots.
//!
//! ```text
//! blade_sim sweep --param damper.mass --from 0.04 --to 0.08 --points 41 \
//!     --link damper.equivalent_mass=damper.mass+0.009 --out out/m3
//! blade_sim sweep --param contact.coriolis --values true,false
//! ```

use crate::params::{ParamArgs, parameters_or_exit, write_parameters};
use crate::progress::job_bar;
use crate::ranges::{MAX_SWEEP_POINTS, count, flag};
use crate::{CliError, at};
use blade_dynamics::analysis::expression::Link;
use blade_dynamics::analysis::run::{AnalysisOptions, DEFAULT_ANALYSIS_DURATION};
use blade_dynamics::analysis::steady_state::SearchMethod;
use blade_dynamics::analysis::sweep::{Sweep, SweepPoint, run_sweep};
use blade_dynamics::config::{Parameters, Value};
use blade_dynamics::report::sweep::{sweep_csv_text, write_sweep_csv, write_sweep_plots};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `blade_sim sweep`.
#[derive(clap::Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// Dotted name of the swept parameter, e.g. damper.stiffness.
    #[arg(long, value_name = "NAME")]
    pub param: String,
    /// First value of a range (SI unit of the parameter).
    #[arg(long, requires_all = ["to", "points"], conflicts_with = "values", allow_hyphen_values = true)]
    pub from: Option<f64>,
    /// Last value of a range.
    #[arg(long, allow_hyphen_values = true)]
    pub to: Option<f64>,
    /// Points of a range, both ends included (1 to 10000).
    #[arg(long, value_name = "K", allow_hyphen_values = true,
          value_parser = count(1, MAX_SWEEP_POINTS))]
    pub points: Option<usize>,
    /// Explicit values instead of a range, comma-separated (typed as YAML types them; at most
    /// 10000).
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "V,V,...",
        allow_hyphen_values = true
    )]
    pub values: Vec<String>,
    /// Linked parameter, NAME=EXPR, set at each point after the swept one (repeatable), e.g.
    /// damper.equivalent_mass=damper.mass+0.009.
    #[arg(long, value_name = "NAME=EXPR")]
    pub link: Vec<String>,
    /// Threshold on C for t0 (-), strictly between 0 and 1.
    #[arg(long, default_value_t = 0.999, allow_hyphen_values = true, value_parser = flag())]
    pub flag: f64,
    /// Steady-state search: bisection (the paper's) or linear.
    #[arg(long, default_value = "bisection", value_parser = ["bisection", "linear"])]
    pub method: String,
    /// Also find t0 with the other method and report both (columns t0_bisection_s,
    /// t0_linear_s, ...).
    #[arg(long)]
    pub cross_check: bool,
    /// Write sweep.csv and the plots here (default: print the CSV on stdout).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// The sweep described by the arguments, on top of `base`.
fn sweep_from_args(args: &SweepArgs, base: &Parameters) -> Result<Sweep, CliError> {
    let input = |e: String| CliError::Input(e);
    let mut sweep = match (args.from, args.to, args.points, args.values.is_empty()) {
        (Some(a), Some(b), Some(k), true) => {
            Sweep::range(&args.param, a, b, k).map_err(|e| input(e.to_string()))?
        }
        (None, None, None, false) if args.values.len() > MAX_SWEEP_POINTS => {
            return Err(input(format!(
                "--values: {} values; a sweep has at most {MAX_SWEEP_POINTS} points",
                args.values.len()
            )));
        }
        (None, None, None, false) => Sweep::list(
            &args.param,
            args.values.iter().map(|v| Value::parse_scalar(v)).collect(),
        ),
        _ => {
            return Err(input(
                "give either --from A --to B --points K, or --values V,V,...".into(),
            ));
        }
    };
    for l in &args.link {
        sweep = sweep.with_link(Link::parse(l).map_err(|e| input(e.to_string()))?);
    }
    sweep.check(base).map_err(|e| input(e.to_string()))?;
    Ok(sweep)
}

/// Runs the command.
pub fn sweep_command(args: &SweepArgs) -> Result<(), CliError> {
    let cfg = parameters_or_exit(&args.params, Some(DEFAULT_ANALYSIS_DURATION))?;
    crate::params::single_blade_or_exit(&cfg, "sweep")?;
    let base = &cfg.physics;
    let sweep = sweep_from_args(args, base)?;
    let method = if args.method == "linear" {
        SearchMethod::LinearScan
    } else {
        SearchMethod::Bisection
    };
    let flag = args.flag;
    let cross_check = args.cross_check;
    let options = move |p: &Parameters| {
        let mut o = AnalysisOptions::for_parameters(p);
        o.search.flag = flag;
        o.search.method = method;
        o.cross_check = cross_check;
        o
    };
    let start = Instant::now();
    let points = run_sweep_with_bar(base, &sweep, &options, &args.param, args.quiet)?;
    let wall = start.elapsed().as_secs_f64();
    if points.iter().all(|p| p.outcome.is_err()) {
        report_point_errors(&points);
        return Err(CliError::Failure(format!(
            "every point of the sweep failed ({} of {}; each is listed above), nothing was \
             written",
            points.len(),
            points.len()
        )));
    }
    match &args.out {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(at(dir))?;
            let csv = dir.join("sweep.csv");
            write_sweep_csv(&csv, &sweep, &points).map_err(at(&csv))?;
            let title = blade_dynamics::report::figures::parameter_axis(&sweep.parameter, &[]).0;
            let title = title.split(" (").next().unwrap_or(&title).to_string();
            write_sweep_plots(dir, "sweep", &title, &sweep, &points)?;
            write_parameters(dir, &cfg)?;
            if !args.quiet {
                errln!(
                    "{} points in {wall:.1} s; wrote {}",
                    points.len(),
                    dir.join("sweep.csv").display()
                );
            }
        }
        None => out!("{}", sweep_csv_text(&sweep, &points)),
    }
    report_point_errors(&points);
    Ok(())
}

/// Runs a sweep with a progress bar (points done, elapsed, ETA).
pub fn run_sweep_with_bar(
    base: &Parameters,
    sweep: &Sweep,
    options: &(dyn Fn(&Parameters) -> AnalysisOptions + Sync),
    what: &str,
    quiet: bool,
) -> Result<Vec<SweepPoint>, CliError> {
    let bar = job_bar(sweep.values.len(), what, quiet);
    let points = run_sweep(base, sweep, options, &|_| bar.inc(1))
        .map_err(|e| CliError::Input(e.to_string()))?;
    bar.finish_and_clear();
    Ok(points)
}

/// Prints the errors and warnings of individual points on stderr.
pub fn report_point_errors(points: &[SweepPoint]) {
    for p in points {
        match &p.outcome {
            Err(e) => errln!("point {} ({}): {e}", p.index, p.value),
            Ok(a) => {
                for w in &a.analysis.warnings {
                    errln!("point {} ({}): warning: {w}", p.index, p.value);
                }
            }
        }
    }
}
