//! `blade_sim run`: one simulation, written as `timeseries.csv`, `summary.json` and the
//! parameters used (`parameters.yaml`, which `blade_sim analyze` reads back), or printed.

use crate::params::{ParamArgs, parameters_or_exit, single_blade_or_exit};
use crate::progress::StepProgress;
use crate::{CliError, at};
use blade_dynamics::bag::Recording;
use blade_dynamics::config::Parameters;
use blade_dynamics::output::{CsvWriter, parameters_file, write_text};
use blade_dynamics::session::{Every, Session, SessionError, Sink, SinkError, System};
use blade_dynamics::settings::Configuration;
use blade_dynamics::summary::{RunSummary, SummaryAccumulator};
use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use signal_hook::flag;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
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
    single_blade_or_exit(&params, "run")?;
    let stop = Stop::install()?;
    run(&params, args, &stop)
}

/// The signals that stop a run: SIGINT (Ctrl-C), SIGTERM (`kill`, a supervisor) and SIGHUP
/// (the terminal went away). The run stops at its next step, its partial outputs are removed,
/// and it exits with 128 + the signal's number, as a shell reports a process the signal
/// ended; a second signal ends it at once.
const STOP_SIGNALS: [(i32, &str); 3] =
    [(SIGINT, "SIGINT"), (SIGTERM, "SIGTERM"), (SIGHUP, "SIGHUP")];

/// Which stop signal arrived (0: none yet), set by the handlers; a [`Sink`] that ends the run
/// once one has.
pub(crate) struct Stop(Arc<AtomicUsize>);

impl Stop {
    pub(crate) fn install() -> Result<Self, CliError> {
        let which = Arc::new(AtomicUsize::new(0));
        let stopping = Arc::new(AtomicBool::new(false));
        for (signal, name) in STOP_SIGNALS {
            let installed =
                flag::register_conditional_shutdown(signal, 128 + signal, Arc::clone(&stopping))
                    .and_then(|_| flag::register(signal, Arc::clone(&stopping)))
                    .and_then(|_| {
                        flag::register_usize(signal, Arc::clone(&which), signal as usize)
                    });
            installed.map_err(|e| CliError::Failure(format!("cannot handle {name}: {e}")))?;
        }
        Ok(Self(which))
    }

    /// The signal that arrived, with its name.
    pub(crate) fn signal(&self) -> Option<(i32, &'static str)> {
        let which = self.0.load(Ordering::Relaxed) as i32;
        STOP_SIGNALS.into_iter().find(|(s, _)| *s == which)
    }
}

impl<Y: System> Sink<Y> for &Stop {
    #[inline(always)]
    fn sample(&mut self, _step: u64, _sample: &Y::Sample) -> Result<(), SinkError> {
        // One load a step; the signal's name is looked up once one has arrived.
        if self.0.load(Ordering::Relaxed) == 0 {
            return Ok(());
        }
        match self.signal() {
            None => Ok(()),
            Some((_, name)) => Err(SinkError::Refused(format!("interrupted by {name}"))),
        }
    }
}

/// What a failed or stopped run of `system` (of `steps` steps) tells its user: the signal
/// that stopped it, the divergence, or the sink that failed, and that nothing was written.
pub(crate) fn run_failure(
    e: SessionError,
    stop: &Stop,
    system: &impl System,
    steps: u64,
) -> CliError {
    match (e, stop.signal()) {
        (_, Some((signal, name))) => CliError::Interrupted {
            signal,
            message: format!(
                "interrupted by {name} at t = {:.6} s (step {} of {steps}); the partial \
                 outputs were removed, nothing was written",
                system.time(),
                system.steps()
            ),
        },
        (SessionError::Diverged(d), None) => CliError::Input(format!("{d}; nothing was written")),
        (SessionError::Sink(e), None) => CliError::Failure(format!(
            "{e}; the run stopped at t = {:.6} s and its outputs were removed, nothing \
             was written",
            system.time()
        )),
    }
}

/// The end of a run whose outputs were being written (`finished`): kept when they were
/// written whole and no stop signal arrived meanwhile, else removed (`remove`) with the reason.
pub(crate) fn settle_outputs(
    finished: Result<(), CliError>,
    stop: &Stop,
    remove: impl FnOnce(),
) -> Result<(), CliError> {
    match (finished, stop.signal()) {
        (Ok(()), None) => Ok(()),
        // The outputs are whole; only the printed summary's reader went away.
        (Err(CliError::Closed), None) => Err(CliError::Closed),
        (Ok(()), Some((signal, name))) => {
            remove();
            Err(CliError::Interrupted {
                signal,
                message: format!(
                    "interrupted by {name} while the outputs were written; they were removed, \
                     nothing was written"
                ),
            })
        }
        (Err(e), _) => {
            remove();
            Err(match e {
                CliError::Failure(m) => CliError::Failure(format!(
                    "{m}; this run's outputs were removed, nothing was written"
                )),
                other => other,
            })
        }
    }
}

/// What this run has put in place, so that a run whose later outputs fail or that is stopped
/// while they are written leaves none of it: the files renamed into place, the finished bag,
/// and the output directory if this run made it (and it is empty then). The sinks' own
/// partial files are theirs to remove (`Sink::abandon`, `Session::run_to_end`).
#[derive(Default)]
pub(crate) struct Written {
    pub(crate) files: Vec<PathBuf>,
    pub(crate) bag: Option<PathBuf>,
    /// Directories this run made inside the output directory (`disc run`'s `blades/`),
    /// removed once their files are.
    pub(crate) subdirs: Vec<PathBuf>,
    pub(crate) dir: Option<PathBuf>,
}

impl Written {
    pub(crate) fn remove(self) {
        if let Some(dir) = &self.bag {
            let _ = std::fs::remove_dir_all(dir);
        }
        for f in &self.files {
            let _ = std::fs::remove_file(f);
        }
        for d in &self.subdirs {
            let _ = std::fs::remove_dir(d);
        }
        if let Some(dir) = &self.dir {
            let _ = std::fs::remove_dir(dir);
        }
    }
}

fn run(cfg: &Configuration, args: &RunArgs, stop: &Stop) -> Result<(), CliError> {
    let params = &cfg.physics;
    if let Some(bag) = &args.bag {
        check_bag(cfg, bag)?;
    }
    if let Some(dir) = &args.out {
        check_room(params, dir, args.quiet)?;
    }
    let mut written = Written {
        dir: args.out.clone().filter(|dir| !dir.exists()),
        ..Written::default()
    };
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir).map_err(at(dir))?;
    }
    let csv_path = args.out.as_ref().map(|dir| dir.join("timeseries.csv"));
    let csv = match &csv_path {
        Some(path) => match CsvWriter::create(path) {
            Ok(w) => Some(w),
            Err(e) => {
                written.remove();
                return Err(at(&blade_dynamics::output::part_path(path))(e));
            }
        },
        None => None,
    };
    let mut session = Session::new(params);
    let bag = match open_bag(args.bag.as_deref(), cfg, session.system()) {
        Ok(bag) => bag,
        Err(e) => {
            drop(csv);
            written.remove();
            return Err(e);
        }
    };
    let steps = params.steps();
    let every = params.integration.output_every.max(1) as u64;
    // One run into the summary, the CSV (every output_every-th step) and the bag, stopped by
    // a stop signal before the step's sample reaches them; at its end the CSV and the bag
    // are committed, or, when it failed, removed.
    let mut sinks = (
        stop,
        (SummaryAccumulator::new(), (Every::new(every, csv), bag)),
    );
    let mut progress = StepProgress::new(steps, args.quiet);
    let start = Instant::now();
    let run = session.run_to_end(steps, &mut sinks, |i| progress.update(i));
    progress.finish();
    let wall = start.elapsed().as_secs_f64();
    let (acc, bag) = (sinks.1.0, sinks.1.1.1);
    if let Err(e) = run {
        written.remove();
        let sim = session.system();
        return Err(run_failure(e, stop, sim, steps));
    }
    if let Some(path) = csv_path {
        written.files.push(path);
    }
    if let Some(b) = &bag {
        written.bag = Some(b.dir().to_path_buf());
    }
    let sim = session.system();
    let summary = acc.finish(
        sim.steps(),
        sim.transition_counts(),
        sim.energy(),
        sim.stored_energy(),
        wall,
    );
    let finished = finish_outputs(args, cfg, &summary, bag.as_ref(), &mut written);
    settle_outputs(finished, stop, || written.remove())
}

/// The recording of `--bag DIR` (if given) of a run of `sim` from its start.
pub(crate) fn open_bag<Y: blade_dynamics::topics::Streamed>(
    bag: Option<&std::path::Path>,
    cfg: &Configuration,
    sim: &Y,
) -> Result<Option<Recording<Y>>, CliError> {
    bag.map(|dir| Recording::create(dir, cfg, sim))
        .transpose()
        .map_err(|e| CliError::Failure(format!("--bag: {e}")))
}

/// Refuses `--bag DIR` before anything runs: a bag holds what the node would publish (the
/// node's rules apply), and needs a new directory.
pub(crate) fn check_bag(cfg: &Configuration, bag: &std::path::Path) -> Result<(), CliError> {
    cfg.validate_publishing()
        .map_err(|e| CliError::Input(format!("--bag: bad configuration for a recording:\n{e}")))?;
    if bag.exists() {
        return Err(CliError::Input(format!(
            "--bag {}: exists already; a bag needs a new directory",
            bag.display()
        )));
    }
    Ok(())
}

/// Says what the finished bag `dir` holds (unless `quiet`), and why it stopped before the run
/// ended, if it did.
pub(crate) fn report_bag(dir: &std::path::Path, r: &blade_dynamics::bag::Recorded, quiet: bool) {
    if let Some(why) = &r.ended {
        errln!(
            "warning: --bag {}: {why}; the bag holds the run up to there",
            dir.display()
        );
    }
    if !quiet {
        errln!(
            "wrote bag {}: {} messages on {} topics",
            dir.display(),
            r.metadata.message_count,
            r.metadata.topics.len()
        );
    }
}

/// Reports the finished bag and writes `summary.json` and `parameters.yaml` beside the
/// committed CSV (or prints the summary), noting in `written` each that is in place.
fn finish_outputs(
    args: &RunArgs,
    params: &Configuration,
    summary: &RunSummary,
    bag: Option<&Recording>,
    written: &mut Written,
) -> Result<(), CliError> {
    if let (Some(dir), Some(r)) = (&args.bag, bag.and_then(Recording::recorded)) {
        report_bag(dir, r, args.quiet);
    }
    match &args.out {
        Some(dir) => {
            let csv_path = dir.join("timeseries.csv");
            let summary_path = dir.join("summary.json");
            write_summary(&summary_path, summary).map_err(at(&summary_path))?;
            written.files.push(summary_path);
            let params_path = dir.join("parameters.yaml");
            write_text(&params_path, &parameters_file(params)).map_err(at(&params_path))?;
            written.files.push(params_path);
            if !args.quiet {
                errln!(
                    "wrote {}, summary.json and parameters.yaml",
                    csv_path.display()
                );
            }
        }
        None => outln!(
            "{}",
            serde_json::to_string_pretty(summary).map_err(|e| CliError::Failure(e.to_string()))?
        ),
    }
    Ok(())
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
                errln!("this run: {} steps; timeseries.csv: {size}", params.steps());
            }
            Ok(())
        }
    }
}

fn write_summary(path: &Path, summary: &RunSummary) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(summary).map_err(std::io::Error::other)?;
    write_text(path, &(text + "\n"))
}
