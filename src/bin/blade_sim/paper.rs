//! `blade_sim paper --out DIR`: the paper's Section 3 from its parameters, in one command.
//!
//! ```text
//! blade_sim paper --out out/section3            # Fig. 5-16, CSV behind each, report.html
//! blade_sim paper --out out/quick --points 11   # coarser sweeps
//! ```
//!
//! The cases, sweeps, checks, figures and report are `blade_dynamics::report::paper` and
//! `report::paper_report`; this command runs them with progress and timing.

use crate::params::{ParamArgs, parameters_or_exit};
use crate::{CliError, at};
use blade_dynamics::analysis::run::DEFAULT_ANALYSIS_DURATION;
use blade_dynamics::analysis::sweep::run_sweeps;
use blade_dynamics::output::write_text;
use blade_dynamics::report::full::FullAnalysis;
use blade_dynamics::report::paper::{self, SteadyCase, conclusions};
use blade_dynamics::report::paper_report::{self, Cases, Timing, headline_json, report_html};
use rayon::prelude::*;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `blade_sim paper`.
#[derive(clap::Args)]
pub struct PaperArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Points per sweep (Fig. 11-16), 2 to 10000.
    #[arg(long, default_value_t = 41, allow_hyphen_values = true,
          value_parser = crate::ranges::count(2, crate::ranges::MAX_SWEEP_POINTS))]
    pub points: usize,
    /// No progress bars.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs the command.
pub fn paper_command(args: &PaperArgs) -> Result<(), CliError> {
    let started = Instant::now();
    let sweeps =
        paper::sweeps(args.points).map_err(|e| CliError::Input(format!("--points: {e}")))?;
    let cfg = parameters_or_exit(&args.params, Some(DEFAULT_ANALYSIS_DURATION))?;
    crate::params::single_blade_or_exit(&cfg, "paper")?;
    let base = cfg.physics.clone();
    let case_params = paper::case_parameters(&base)
        .map_err(|e| CliError::Input(format!("paper case parameters rejected: {e}")))?;
    std::fs::create_dir_all(&args.out).map_err(at(&args.out))?;
    blade_dynamics::report::plot::ensure_font()?;

    // 1. The four steady cases with Fig. 10's analysis, and 2. the sweeps: one parallel job,
    // so that no core waits at the end of one part while the next has work.
    let t = Instant::now();
    if !args.quiet {
        errln!("steady cases (Table 2 and 3, with and without Coriolis) and sweeps ...");
    }
    let fig10_options = paper::options(&base);
    let bar = crate::progress::job_bar(
        sweeps.iter().map(|(_, _, _, s)| s.values.len()).sum(),
        "sweeps",
        args.quiet,
    );
    let (steady, sweep_results) = rayon::join(
        || -> Result<_, CliError> {
            let steady: Vec<SteadyCase> = case_params
                .par_iter()
                .map(SteadyCase::compute)
                .collect::<Result<_, _>>()
                .map_err(|e| CliError::Failure(e.to_string()))?;
            let fig10 = FullAnalysis::new(&steady[0].record, &fig10_options)?;
            Ok((steady, fig10, t.elapsed().as_secs_f64()))
        },
        || {
            let list: Vec<&_> = sweeps.iter().map(|(_, _, _, sweep)| sweep).collect();
            let points = run_sweeps(&base, &list, &paper::options, &|_, _| bar.inc(1))
                .map_err(|e| CliError::Input(e.to_string()));
            (points, t.elapsed().as_secs_f64())
        },
    );
    bar.finish_and_clear();
    let (steady, fig10, steady_time) = steady?;
    let (sweep_results, sweep_time) = sweep_results;
    let sweep_results = sweep_results?;

    // 3. Figures, CSV, report.
    let t = Instant::now();
    let out = &args.out;
    let cases = Cases {
        base: &base,
        table3: &case_params[2],
        settings: &cfg.settings,
        steady: &steady,
        fig10: &fig10,
        period: fig10_options.period,
    };
    paper_report::write_figures_and_tables(out, &cases, &sweeps, &sweep_results)
        .map_err(|e| CliError::Failure(e.to_string()))?;
    let checks = conclusions(&steady, &sweeps, &sweep_results);
    let figures_time = t.elapsed().as_secs_f64();
    let total = started.elapsed().as_secs_f64();
    let timing = Timing {
        steady: steady_time,
        sweeps: sweep_time,
        figures: figures_time,
        total,
        points: args.points,
    };
    let headline = headline_json(&steady, &fig10, &sweeps, &sweep_results, &checks, &timing);
    let headline_path = out.join("headline.json");
    let headline =
        serde_json::to_string_pretty(&headline).map_err(|e| CliError::Failure(e.to_string()))?;
    write_text(&headline_path, &(headline + "\n")).map_err(at(&headline_path))?;
    let report_path = out.join("report.html");
    write_text(
        &report_path,
        &report_html(
            &base,
            &cfg.settings,
            &case_params[2],
            &steady,
            &fig10,
            &sweeps,
            &sweep_results,
            &checks,
            &timing,
        ),
    )
    .map_err(at(&report_path))?;
    if !args.quiet {
        for p in sweep_results.iter().flatten() {
            if let Err(e) = &p.outcome {
                errln!("sweep point {} ({}): {e}", p.index, p.value);
            }
        }
    }
    outln!(
        "paper: {} sweep points done after {:.1} s and the steady cases after {:.1} s (side by side), figures {:.1} s, total {:.1} s; wrote {}",
        3 * args.points,
        sweep_time,
        steady_time,
        figures_time,
        total,
        out.join("report.html").display()
    );
    Ok(())
}
