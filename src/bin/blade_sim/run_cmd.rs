//! `blade_sim run`: one simulation, written as `timeseries.csv`, `summary.json` and the
//! parameters used (`parameters.yaml`, which `blade_sim analyze` reads back), or printed.

use crate::CliError;
use crate::params::{ParamArgs, parameters_or_exit};
use crate::progress::StepProgress;
use blade_dynamics::config::Parameters;
use blade_dynamics::integrator::Simulation;
use blade_dynamics::output::{CsvWriter, write_text};
use blade_dynamics::summary::{RunSummary, SummaryAccumulator};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `blade_sim run`.
#[derive(clap::Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// Write timeseries.csv, summary.json and parameters.yaml into this directory.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Also write the run as the node would record it: a rosbag2 directory (MCAP storage)
    /// holding every topic the node publishes; DIR must not exist.
    #[arg(long, value_name = "DIR")]
    pub bag: Option<PathBuf>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs the command.
pub fn run_command(args: &RunArgs) -> Result<(), CliError> {
    let params = parameters_or_exit(&args.params, None)?;
    run(&params, args).map_err(CliError::from)
}

fn run(params: &Parameters, args: &RunArgs) -> std::io::Result<()> {
    if let Some(bag) = &args.bag {
        // Checked before the run, so that a bad directory costs nothing.
        if bag.exists() {
            return Err(std::io::Error::other(format!(
                "--bag {}: exists already; a bag needs a new directory",
                bag.display()
            )));
        }
    }
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)?;
    }
    let mut csv = match &args.out {
        Some(dir) => Some(CsvWriter::create(&dir.join("timeseries.csv"))?),
        None => None,
    };
    let mut sim = Simulation::new(params.model(), params.drive(), params.integration())
        .with_baseline(params.simulation.baseline);
    let steps = params.steps();
    let every = params.integration.output_every.max(1) as u64;
    let mut acc = SummaryAccumulator::new();
    let first = sim.sample();
    acc.observe(&first);
    if let Some(w) = csv.as_mut() {
        w.write(&first)?;
    }
    let mut progress = StepProgress::new(steps, args.quiet);
    let start = Instant::now();
    for i in 1..=steps {
        let s = sim.step();
        for e in sim.step_events() {
            acc.observe_event(e);
        }
        acc.observe(&s);
        if i % every == 0
            && let Some(w) = csv.as_mut()
        {
            w.write(&s)?;
        }
        if i % 16_384 == 0 {
            progress.update(i);
        }
    }
    let wall = start.elapsed().as_secs_f64();
    progress.finish();
    let summary = acc.finish(
        sim.steps(),
        sim.transition_counts(),
        sim.energy(),
        sim.stored_energy(),
        wall,
    );
    if let Some(bag) = &args.bag {
        let m = blade_dynamics::node::recorder::record_offline(params, bag)
            .map_err(|e| std::io::Error::other(e.to_string()))?;
        if !args.quiet {
            eprintln!(
                "wrote bag {}: {} messages on {} topics",
                bag.display(),
                m.message_count,
                m.topics.len()
            );
        }
    }
    match (&args.out, csv) {
        (Some(dir), Some(w)) => {
            w.finish()?;
            write_summary(&dir.join("summary.json"), &summary)?;
            write_text(&dir.join("parameters.yaml"), &parameters_file(params))?;
            if !args.quiet {
                eprintln!(
                    "wrote {}, summary.json and parameters.yaml",
                    dir.join("timeseries.csv").display()
                );
            }
        }
        _ => println!(
            "{}",
            serde_json::to_string_pretty(&summary).map_err(std::io::Error::other)?
        ),
    }
    Ok(())
}

/// The parameters of a run as a ROS 2 parameters file, with a header saying what it is.
pub fn parameters_file(params: &Parameters) -> String {
    format!(
        "# The parameters of this run (blade_sim {}); `blade_sim run --params` reads it back.\n{}",
        env!("CARGO_PKG_VERSION"),
        params.to_yaml("/**")
    )
}

fn write_summary(path: &Path, summary: &RunSummary) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(summary).map_err(std::io::Error::other)?;
    let part = path.with_extension("json.part");
    std::fs::write(&part, text + "\n")?;
    std::fs::rename(part, path)
}
