//! `blade_sim sweep`: one parameter over a range or a list, optionally with linked parameters,
//! every point simulated and analysed in parallel; a CSV of all per-point results and plots.
//!
//! ```text
//! blade_sim sweep --param damper.mass --from 0.04 --to 0.08 --points 41 \
//!     --link damper.equivalent_mass=damper.mass+0.009 --out out/m3
//! blade_sim sweep --param contact.coriolis --values true,false
//! ```

use crate::CliError;
use crate::params::{ParamArgs, parameters_or_exit};
use crate::progress::job_bar;
use blade_dynamics::analysis::expression::Link;
use blade_dynamics::analysis::run::{AnalysisOptions, DEFAULT_ANALYSIS_DURATION};
use blade_dynamics::analysis::steady_state::SearchMethod;
use blade_dynamics::analysis::sweep::{Sweep, SweepPoint, run_sweep};
use blade_dynamics::config::{Parameters, Value};
use blade_dynamics::output::{field, write_table};
use blade_dynamics::report::figures::{save_with_data, sweep_figures};
use std::path::{Path, PathBuf};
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
    /// Points of a range, both ends included.
    #[arg(long)]
    pub points: Option<usize>,
    /// Explicit values instead of a range, comma-separated (typed as YAML types them).
    #[arg(long, value_delimiter = ',', value_name = "V,V,...")]
    pub values: Vec<String>,
    /// Linked parameter, NAME=EXPR, set at each point after the swept one (repeatable), e.g.
    /// damper.equivalent_mass=damper.mass+0.009.
    #[arg(long, value_name = "NAME=EXPR")]
    pub link: Vec<String>,
    /// Threshold on C for t0 (-).
    #[arg(long, default_value_t = 0.999)]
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
    let base = parameters_or_exit(&args.params, Some(DEFAULT_ANALYSIS_DURATION))?;
    let sweep = sweep_from_args(args, &base)?;
    if !(args.flag > 0.0 && args.flag < 1.0) {
        return Err(CliError::Input(format!(
            "--flag {}: expected 0 < flag < 1",
            args.flag
        )));
    }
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
    let points = run_sweep_with_bar(&base, &sweep, &options, &args.param, args.quiet)?;
    let wall = start.elapsed().as_secs_f64();
    match &args.out {
        Some(dir) => {
            std::fs::create_dir_all(dir)?;
            write_sweep_csv(&dir.join("sweep.csv"), &sweep, &points)?;
            let title = blade_dynamics::report::figures::parameter_axis(&sweep.parameter, &[]).0;
            let title = title.split(" (").next().unwrap_or(&title).to_string();
            write_sweep_plots(dir, "sweep", &title, &sweep, &points)?;
            std::fs::write(
                dir.join("parameters.yaml"),
                crate::run_cmd::parameters_file(&base),
            )?;
            if !args.quiet {
                eprintln!(
                    "{} points in {wall:.1} s; wrote {}",
                    points.len(),
                    dir.join("sweep.csv").display()
                );
            }
        }
        None => print!("{}", sweep_csv_text(&sweep, &points)),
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
            Err(e) => eprintln!("point {} ({}): {e}", p.index, p.value),
            Ok(a) => {
                for w in &a.analysis.warnings {
                    eprintln!("point {} ({}): warning: {w}", p.index, p.value);
                }
            }
        }
    }
}

/// Column names of sweep.csv after the swept and linked parameters.
pub const SWEEP_COLUMNS: [&str; 31] = [
    "t0_s",
    "t0_undamped_s",
    "t0_bisection_s",
    "t0_linear_s",
    "t0_undamped_bisection_s",
    "t0_undamped_linear_s",
    "E_ds",
    "E_dt",
    "A_ds",
    "A_dt",
    "E_ds_last_periods",
    "E_dt_horizon",
    "A_ds_last_period",
    "A_dt_whole_run",
    "y1_transient_max_m",
    "y1_steady_max_m",
    "y1_undamped_transient_max_m",
    "y1_undamped_steady_max_m",
    "steady_power_m2",
    "steady_power_undamped_m2",
    "transient_power_m2",
    "transient_power_undamped_m2",
    "normal_load_min_n",
    "normal_load_max_n",
    "friction_force_min_n",
    "friction_force_max_n",
    "correlations",
    "correlations_undamped",
    "transitions",
    "warnings",
    "error",
];

fn sweep_rows(sweep: &Sweep, points: &[SweepPoint]) -> (Vec<String>, Vec<Vec<String>>) {
    let mut header = vec!["index".to_string(), sweep.parameter.clone()];
    header.extend(sweep.links.iter().map(|l| l.parameter.clone()));
    header.extend(SWEEP_COLUMNS.iter().map(|s| s.to_string()));
    let opt = |v: Option<f64>| v.map_or(String::new(), field);
    let rows = points
        .iter()
        .map(|p| {
            let mut row = vec![p.index.to_string(), value_field(&p.value)];
            for l in &sweep.links {
                row.push(
                    p.linked
                        .iter()
                        .find(|(n, _)| *n == l.parameter)
                        .map_or(String::new(), |(_, v)| field(*v)),
                );
            }
            match &p.outcome {
                Ok(a) => {
                    let d = &a.analysis.damped;
                    let u = a.analysis.undamped.as_ref();
                    let r = a.analysis.rates;
                    let c = a.analysis.companions;
                    let x = a.analysis.cross_check;
                    let by = |method: SearchMethod, undamped: bool| -> Option<f64> {
                        let main = if undamped {
                            u.map(|u| u.steady_state)
                        } else {
                            Some(d.steady_state)
                        };
                        let other =
                            x.and_then(|x| if undamped { x.undamped } else { Some(x.damped) });
                        [main, other]
                            .into_iter()
                            .flatten()
                            .find(|s| s.method == method)
                            .map(|s| s.time)
                    };
                    row.extend([
                        field(d.steady_state.time),
                        opt(u.map(|u| u.steady_state.time)),
                        opt(by(SearchMethod::Bisection, false)),
                        opt(by(SearchMethod::LinearScan, false)),
                        opt(by(SearchMethod::Bisection, true)),
                        opt(by(SearchMethod::LinearScan, true)),
                        opt(r.map(|r| r.steady_power)),
                        opt(r.and_then(|r| r.transient_power)),
                        opt(r.map(|r| r.steady_amplitude)),
                        opt(r.and_then(|r| r.transient_amplitude)),
                        opt(c.map(|c| c.steady_power)),
                        opt(c.map(|c| c.transient_power)),
                        opt(c.map(|c| c.steady_amplitude)),
                        opt(c.map(|c| c.transient_amplitude)),
                        opt(d.metrics.transient_peak.map(|p| p.value)),
                        field(d.metrics.steady_peak.value),
                        opt(u.and_then(|u| u.metrics.transient_peak).map(|p| p.value)),
                        opt(u.map(|u| u.metrics.steady_peak.value)),
                        field(d.metrics.steady_power),
                        opt(u.map(|u| u.metrics.steady_power)),
                        opt(d.metrics.transient_power),
                        opt(u.and_then(|u| u.metrics.transient_power)),
                        field(a.normal_load.min),
                        field(a.normal_load.max),
                        field(a.friction_force.min),
                        field(a.friction_force.max),
                        d.steady_state.correlations.to_string(),
                        u.map_or(String::new(), |u| u.steady_state.correlations.to_string()),
                        a.transitions.to_string(),
                        a.analysis
                            .warnings
                            .iter()
                            .map(|w| w.to_string())
                            .collect::<Vec<_>>()
                            .join("; "),
                        String::new(),
                    ]);
                }
                Err(e) => {
                    row.extend(std::iter::repeat_n(String::new(), SWEEP_COLUMNS.len() - 1));
                    row.push(e.to_string());
                }
            }
            row
        })
        .collect();
    (header, rows)
}

fn value_field(v: &Value) -> String {
    match v {
        Value::Double(x) => field(*x),
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Writes sweep.csv: one row per point, the swept and linked values and every result (SI
/// units; rates as fractions; empty where undefined, with the point's error in `error`).
pub fn write_sweep_csv(path: &Path, sweep: &Sweep, points: &[SweepPoint]) -> std::io::Result<()> {
    let (header, rows) = sweep_rows(sweep, points);
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    write_table(path, &header, &rows)
}

fn sweep_csv_text(sweep: &Sweep, points: &[SweepPoint]) -> String {
    let (header, rows) = sweep_rows(sweep, points);
    let mut w = csv::Writer::from_writer(Vec::new());
    let _ = w.write_record(&header);
    for r in rows {
        let _ = w.write_record(&r);
    }
    String::from_utf8_lossy(&w.into_inner().unwrap_or_default()).into_owned()
}

/// Writes `<prefix>_power`, `<prefix>_amplitude` and `<prefix>_t0_peaks` (PNG, SVG, CSV);
/// returns the PNG paths in that order.
pub fn write_sweep_plots(
    dir: &Path,
    prefix: &str,
    title: &str,
    sweep: &Sweep,
    points: &[SweepPoint],
) -> Result<Vec<PathBuf>, CliError> {
    let [power, amplitude, t0] = sweep_figures(title, &sweep.parameter, points);
    Ok(vec![
        save_with_data(&power, &dir.join(format!("{prefix}_power")))?,
        save_with_data(&amplitude, &dir.join(format!("{prefix}_amplitude")))?,
        save_with_data(&t0, &dir.join(format!("{prefix}_t0_peaks")))?,
    ])
}
