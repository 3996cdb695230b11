//! `blade_sim`: the offline command-line shell around the simulation core.
//!
//! ```text
//! cargo run --release --bin blade_sim -- run --out out/paper
//! cargo run --release --bin blade_sim -- run -p excitation.amplitude:=600 -p contact.coriolis:=false
//! cargo run --release --bin blade_sim -- params          # every parameter, unit and default
//! ```
//!
//! Exit status: 0 on success, 2 on bad input (nothing is written then), 1 on an I/O failure.

use blade_dynamics::config::{ConfigError, ConfigErrors, PARAMETERS, Parameters, Value};
use blade_dynamics::integrator::Simulation;
use blade_dynamics::output::CsvWriter;
use blade_dynamics::summary::{RunSummary, SummaryAccumulator};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// Fully qualified node name whose section of a parameters file applies (besides `/**`).
const NODE_NAME: &str = "/blade_node";

#[derive(Parser)]
#[command(
    name = "blade_sim",
    version,
    about = "Turbine blade with an under-platform friction damper on a rotating disc"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the damped blade and its undamped baseline; print or write the results.
    Run(RunArgs),
    /// List every parameter with type, unit, default and description (or as YAML).
    Params {
        /// Print a complete ROS 2 parameters file instead of the table.
        #[arg(long, conflicts_with = "markdown")]
        yaml: bool,
        /// Print the table as Markdown (the README's parameter table).
        #[arg(long)]
        markdown: bool,
    },
}

#[derive(clap::Args)]
struct RunArgs {
    /// ROS 2 parameters YAML file (section `/**` or `blade_node`); may be given more than once.
    #[arg(long = "params", value_name = "FILE")]
    params: Vec<PathBuf>,
    /// Override one parameter, as with ROS 2: `-p blade.mass:=0.5`.
    #[arg(short = 'p', value_name = "NAME:=VALUE")]
    overrides: Vec<String>,
    /// Simulated duration (s) (same as -p simulation.duration:=S).
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Write timeseries.csv and summary.json into this directory.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Params { yaml, markdown } => {
            print_params(yaml, markdown);
            ExitCode::SUCCESS
        }
        Command::Run(args) => match load_parameters(&args) {
            Err(errors) => {
                eprintln!("blade_sim: bad configuration, nothing was run:");
                for e in &errors.0 {
                    eprintln!("  {e}");
                }
                ExitCode::from(2)
            }
            Ok(params) => match run(&params, &args) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("blade_sim: {e}");
                    ExitCode::from(1)
                }
            },
        },
    }
}

/// Defaults, then each `--params` file in order, then `-p` overrides, then `--duration`;
/// validated as a whole.
fn load_parameters(args: &RunArgs) -> Result<Parameters, ConfigErrors> {
    let mut params = Parameters::default();
    for path in &args.params {
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::File {
            source_name: path.display().to_string(),
            message: format!("cannot read: {e}"),
        })?;
        params = params.with_yaml(&text, &path.display().to_string(), NODE_NAME)?;
    }
    let mut pairs = Vec::new();
    let mut errors = Vec::new();
    for o in &args.overrides {
        match o.split_once(":=") {
            Some((name, value)) if !name.is_empty() => {
                pairs.push((name.trim().to_string(), Value::parse_scalar(value)))
            }
            _ => errors.push(ConfigError::BadOverride { given: o.clone() }),
        }
    }
    if let Some(d) = args.duration {
        pairs.push(("simulation.duration".into(), Value::Double(d)));
    }
    if !errors.is_empty() {
        return Err(ConfigErrors(errors));
    }
    params.with_values(pairs.iter().map(|(n, v)| (n.as_str(), v)))
}

fn run(params: &Parameters, args: &RunArgs) -> std::io::Result<()> {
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
    let mut progress = Progress::new(steps, args.quiet);
    let start = Instant::now();
    for i in 1..=steps {
        let s = sim.step();
        for e in sim.step_events() {
            acc.observe_event(e);
        }
        acc.observe(&s);
        if i % every == 0 {
            if let Some(w) = csv.as_mut() {
                w.write(&s)?;
            }
        }
        if i % 16_384 == 0 {
            progress.update(i, start.elapsed());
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
    match (&args.out, csv) {
        (Some(dir), Some(w)) => {
            w.finish()?;
            write_summary(&dir.join("summary.json"), &summary)?;
            if !args.quiet {
                eprintln!(
                    "wrote {} and summary.json",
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

fn write_summary(path: &Path, summary: &RunSummary) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(summary).map_err(std::io::Error::other)?;
    let part = path.with_extension("json.part");
    std::fs::write(&part, text + "\n")?;
    std::fs::rename(part, path)
}

/// A progress bar on stderr that appears only once a run has taken more than a second.
struct Progress {
    total: u64,
    quiet: bool,
    bar: Option<ProgressBar>,
}

impl Progress {
    fn new(total: u64, quiet: bool) -> Self {
        Self {
            total,
            quiet,
            bar: None,
        }
    }

    fn update(&mut self, done: u64, elapsed: Duration) {
        if self.quiet {
            return;
        }
        if self.bar.is_none() && elapsed > Duration::from_secs(1) {
            let bar = ProgressBar::new(self.total);
            bar.set_style(
                ProgressStyle::with_template("{bar:40} {percent:>3}% steps {pos}/{len} eta {eta}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            self.bar = Some(bar);
        }
        if let Some(b) = &self.bar {
            b.set_position(done);
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

fn print_params(yaml: bool, markdown: bool) {
    if yaml {
        print!("{}", Parameters::default().to_yaml("/**"));
        return;
    }
    if markdown {
        println!("| name | type | unit | default | live | description |");
        println!("|---|---|---|---|---|---|");
        for s in PARAMETERS {
            println!(
                "| `{}` | {} | {} | `{}` | {} | {} |",
                s.name,
                s.type_name,
                s.unit,
                s.default_value(),
                if s.live { "yes" } else { "no" },
                s.description.trim()
            );
        }
        return;
    }
    println!(
        "{:<34} {:<8} {:<8} {:<12} description",
        "name", "type", "unit", "default"
    );
    for s in PARAMETERS {
        println!(
            "{:<34} {:<8} {:<8} {:<12} {}{}",
            s.name,
            s.type_name,
            s.unit,
            s.default_value().to_string(),
            s.description.trim(),
            if s.live { "" } else { " (fixed while running)" }
        );
    }
}
