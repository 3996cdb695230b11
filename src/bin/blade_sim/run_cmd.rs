//! `blade_sim run`: one simulation, written as `timeseries.csv`, `summary.json` and the
//! parameters used (`parameters.yaml`, which `blade_sim analyze` reads back), or printed.

use crate::CliError;
use crate::params::{ParamArgs, parameters_or_exit};
use crate::progress::StepProgress;
use blade_dynamics::bag::Recording;
use blade_dynamics::config::Parameters;
use blade_dynamics::output::{CsvWriter, parameters_file, write_text};
use blade_dynamics::session::{Every, Session, SessionError};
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
    run(&params, args)
}

/// An I/O error that names the path it happened on.
fn at(path: &Path) -> impl Fn(std::io::Error) -> CliError + '_ {
    move |e| CliError::Failure(format!("{}: {e}", path.display()))
}

fn run(params: &Parameters, args: &RunArgs) -> Result<(), CliError> {
    if let Some(bag) = &args.bag {
        // A bag holds what the node would publish: the node's rules apply.
        params.validate_publishing().map_err(|e| {
            CliError::Input(format!("--bag: bad configuration for a recording:\n{e}"))
        })?;
        // Checked before the run, so that a bad directory costs nothing.
        if bag.exists() {
            return Err(CliError::Input(format!(
                "--bag {}: exists already; a bag needs a new directory",
                bag.display()
            )));
        }
    }
    if let Some(dir) = &args.out {
        check_room(params, dir, args.quiet)?;
    }
    let created = args.out.as_ref().filter(|dir| !dir.exists());
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir).map_err(at(dir))?;
    }
    let csv_path = args.out.as_ref().map(|dir| dir.join("timeseries.csv"));
    let csv_name = csv_path.as_deref().unwrap_or(Path::new("-"));
    let csv = match &csv_path {
        Some(path) => Some(CsvWriter::create(path).map_err(at(path))?),
        None => None,
    };
    let mut session = Session::new(params);
    let bag = match args
        .bag
        .as_ref()
        .map(|dir| Recording::create(dir, params, session.simulation()))
        .transpose()
    {
        Ok(bag) => bag,
        Err(e) => {
            leave_nothing(csv, None, created);
            return Err(CliError::Failure(format!("--bag: {e}")));
        }
    };
    let steps = params.steps();
    let every = params.integration.output_every.max(1) as u64;
    // One run into the summary, the CSV (every output_every-th step) and the bag.
    let mut sinks = (SummaryAccumulator::new(), (Every::new(every, csv), bag));
    let mut progress = StepProgress::new(steps, args.quiet);
    let start = Instant::now();
    let run = session.run(steps, &mut sinks, |i| progress.update(i));
    progress.finish();
    let (acc, (csv, bag)) = (sinks.0, (sinks.1.0.inner, sinks.1.1));
    if let Err(e) = run {
        leave_nothing(csv, bag, created);
        return Err(match e {
            SessionError::Diverged(d) => CliError::Input(format!("{d}; nothing was written")),
            SessionError::Sink(e) => CliError::Failure(format!("{e}; nothing was written")),
        });
    }
    let sim = session.simulation();
    let wall = start.elapsed().as_secs_f64();
    let summary = acc.finish(
        sim.steps(),
        sim.transition_counts(),
        sim.energy(),
        sim.stored_energy(),
        wall,
    );
    if let (Some(dir), Some(b)) = (&args.bag, bag) {
        let r = b
            .finish()
            .map_err(|e| CliError::Failure(format!("--bag: {e}")))?;
        if let Some(why) = &r.ended {
            eprintln!(
                "warning: --bag {}: {why}; the bag holds the run up to there",
                dir.display()
            );
        }
        if !args.quiet {
            eprintln!(
                "wrote bag {}: {} messages on {} topics",
                dir.display(),
                r.metadata.message_count,
                r.metadata.topics.len()
            );
        }
    }
    match (&args.out, csv) {
        (Some(dir), Some(w)) => {
            w.finish().map_err(at(csv_name))?;
            let summary_path = dir.join("summary.json");
            write_summary(&summary_path, &summary).map_err(at(&summary_path))?;
            let params_path = dir.join("parameters.yaml");
            write_text(&params_path, &parameters_file(params)).map_err(at(&params_path))?;
            if !args.quiet {
                eprintln!(
                    "wrote {}, summary.json and parameters.yaml",
                    dir.join("timeseries.csv").display()
                );
            }
        }
        _ => println!(
            "{}",
            serde_json::to_string_pretty(&summary).map_err(|e| CliError::Failure(e.to_string()))?
        ),
    }
    Ok(())
}

/// A run that failed leaves nothing behind: the partial CSV and bag go, and the directory if
/// this run made it (and it is still empty).
fn leave_nothing(csv: Option<CsvWriter>, bag: Option<Recording>, created: Option<&PathBuf>) {
    if let Some(w) = csv {
        w.abandon();
    }
    if let Some(b) = bag {
        b.abandon();
    }
    if let Some(dir) = created {
        let _ = std::fs::remove_dir(dir);
    }
}

/// Runs whose `timeseries.csv` may exceed this are announced with their size (bytes).
const ANNOUNCED_CSV_BYTES: u64 = 1 << 30;

/// Says how large a long run's `timeseries.csv` can grow, and refuses one that cannot fit in
/// the free space of `dir`'s file system, before anything is run or written.
fn check_room(params: &Parameters, dir: &Path, quiet: bool) -> Result<(), CliError> {
    let every = params.integration.output_every.max(1) as u64;
    let rows = params.steps() / every + 1;
    let bound = blade_dynamics::output::csv_size_bound(rows);
    let gb = |b: u64| b as f64 / 1e9;
    let size = format!(
        "{rows} rows of at most {} bytes (output_every = {every}), up to {:.3} GB",
        blade_dynamics::output::MAX_CSV_ROW_BYTES,
        gb(bound)
    );
    match blade_dynamics::output::free_bytes(dir) {
        Some(free) if bound > free => Err(CliError::Input(format!(
            "--out {}: timeseries.csv would take {size}, and its file system has {:.3} GB free: \
             raise integration.output_every or shorten simulation.duration",
            dir.display(),
            gb(free)
        ))),
        _ => {
            if bound > ANNOUNCED_CSV_BYTES && !quiet {
                eprintln!("this run: {} steps; timeseries.csv: {size}", params.steps());
            }
            Ok(())
        }
    }
}

fn write_summary(path: &Path, summary: &RunSummary) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(summary).map_err(std::io::Error::other)?;
    let part = path.with_extension("json.part");
    std::fs::write(&part, text + "\n")?;
    std::fs::rename(part, path)
}
