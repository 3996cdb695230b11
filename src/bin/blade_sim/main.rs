//! `blade_sim`: the offline command-line shell around the simulation core and the analyses.
//!
//! ```text
//! cargo run --release --bin blade_sim -- run --out out/paper
//! cargo run --release --bin blade_sim -- run -p excitation.amplitude:=600 -p contact.coriolis:=false
//! cargo run --release --bin blade_sim -- params          # every parameter, unit and default
//! cargo run --release --bin blade_sim -- analyze out/paper
//! cargo run --release --bin blade_sim -- sweep --param excitation.amplitude --from 200 --to 800 --points 13 --out out/f0
//! cargo run --release --bin blade_sim -- paper --out out/section3
//! cargo run --release --bin blade_sim -- frf --up-down -p excitation.amplitude:=40 --out out/frf
//! cargo run --release --bin blade_sim -- design --param damper.mass --from 0.01 --to 0.2 --points 41 --out out/design
//! ```
//!
//! Exit status: 0 on success, 2 on bad input (nothing is written then), 1 on a failure while
//! working (I/O, or an analysis that the data do not allow); `run` stopped by SIGINT, SIGTERM
//! or SIGHUP removes its partial outputs and exits with 128 + the signal's number (130, 143,
//! 129). A closed stdout (`blade_sim params | head`) ends a command quietly with status 0.

#[macro_use]
mod console;
mod analyze;
mod disc_cmd;
mod frf_cmd;
mod mistuning_cmd;
mod paper;
mod params;
mod progress;
mod ranges;
mod run_cmd;
mod sweep_cmd;

use blade_dynamics::config::{Param, ParameterSet};
use blade_dynamics::settings::Configuration;
use clap::{Parser, Subcommand};
use std::process::ExitCode;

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
    Run(run_cmd::RunArgs),
    /// List every parameter with type, unit, default and description (or as YAML).
    Params {
        /// Print a complete ROS 2 parameters file instead of the table.
        #[arg(long, conflicts_with = "markdown")]
        yaml: bool,
        /// Print the table as Markdown (the table of docs/parameters.md).
        #[arg(long)]
        markdown: bool,
    },
    /// Analyse a `blade_sim run --out DIR` directory: t0, reduction rates, spectra, loop, plots.
    Analyze(analyze::AnalyzeArgs),
    /// Sweep one parameter (optionally with linked ones) in parallel; CSV and plots (20 s runs
    /// unless --duration says otherwise).
    Sweep(sweep_cmd::SweepArgs),
    /// Forced response at constant disc speed: harmonic balance with continuation over a
    /// frequency or speed range, checked by the time integration (stepping up and down).
    Frf(frf_cmd::FrfArgs),
    /// The bladed disc of N coupled sectors, each damper between two neighbouring blades
    /// (docs/disc.md): so far its linear modes per nodal diameter.
    #[command(subcommand)]
    Disc(disc_cmd::DiscCommand),
    /// Design curve: the resonant peak (harmonic balance) against a parameter, with
    /// time-domain spot checks and the optimum.
    Design(frf_cmd::DesignArgs),
    /// Reproduce the paper's Section 3 (Fig. 5-16) with plots, CSV and report.html (20 s runs
    /// unless --duration says otherwise).
    Paper(paper::PaperArgs),
}

/// A failure of a command: bad input (exit 2, nothing written) or a failure while working
/// (exit 1). There is no conversion from `std::io::Error`: each names its file ([`at`]).
#[derive(Debug)]
pub enum CliError {
    /// Bad arguments, parameters or input files.
    Input(String),
    /// I/O or analysis failure.
    Failure(String),
    /// Stopped by a signal (exit 128 + its number).
    Interrupted {
        /// The signal's number.
        signal: i32,
        /// What was stopped and what was left.
        message: String,
    },
    /// Stdout was closed (the reader of a pipe went away): exit 0, nothing more to say.
    Closed,
}

/// An I/O error on `path`, naming it.
pub fn at(path: &std::path::Path) -> impl Fn(std::io::Error) -> CliError + '_ {
    move |e| CliError::Failure(format!("{}: {e}", path.display()))
}

/// An analysis that cannot be done on its input (too short, ending in the spin-up) is bad
/// input (exit 2); anything else is a failure of the analysis (exit 1).
impl From<blade_dynamics::analysis::AnalysisError> for CliError {
    fn from(e: blade_dynamics::analysis::AnalysisError) -> Self {
        if e.is_bad_input() {
            CliError::Input(e.to_string())
        } else {
            CliError::Failure(e.to_string())
        }
    }
}

impl From<blade_dynamics::report::plot::PlotError> for CliError {
    fn from(e: blade_dynamics::report::plot::PlotError) -> Self {
        CliError::Failure(e.to_string())
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Params { yaml, markdown } => print_params(yaml, markdown),
        Command::Run(args) => run_cmd::run_command(&args),
        Command::Analyze(args) => analyze::analyze_command(&args),
        Command::Sweep(args) => sweep_cmd::sweep_command(&args),
        Command::Paper(args) => paper::paper_command(&args),
        Command::Frf(args) => frf_cmd::frf_command(&args),
        Command::Disc(command) => disc_cmd::disc_command(&command),
        Command::Design(args) => frf_cmd::design_command(&args),
    };
    match result {
        Ok(()) | Err(CliError::Closed) => ExitCode::SUCCESS,
        Err(CliError::Input(message)) => {
            errln!("blade_sim: {message}");
            ExitCode::from(2)
        }
        Err(CliError::Failure(message)) => {
            errln!("blade_sim: {message}");
            ExitCode::from(1)
        }
        Err(CliError::Interrupted { signal, message }) => {
            errln!("blade_sim: {message}");
            ExitCode::from(u8::try_from(128 + signal).unwrap_or(1))
        }
    }
}

fn print_params(yaml: bool, markdown: bool) -> Result<(), CliError> {
    if yaml {
        out!("{}", Configuration::default().to_yaml("/**"));
        return Ok(());
    }
    if markdown {
        outln!("| name | type | unit | default | allowed | live | description |");
        outln!("|---|---|---|---|---|---|---|");
        for s in Configuration::params() {
            let constraints = Configuration::constraints(s.name);
            outln!(
                "| `{}` | {} | {} | `{}` | {}{} | {} | {} |",
                s.name,
                s.type_name,
                s.unit,
                s.default_value(),
                s.rule.allowed(),
                if constraints.is_empty() {
                    String::new()
                } else {
                    format!("; {constraints}")
                },
                if s.live { "yes" } else { "no" },
                s.description.trim()
            );
        }
        return Ok(());
    }
    outln!(
        "{:<34} {:<8} {:<8} {:<12} description",
        "name",
        "type",
        "unit",
        "default"
    );
    for s in Configuration::params() {
        outln!(
            "{:<34} {:<8} {:<8} {:<12} {}{}",
            s.name,
            s.type_name,
            s.unit,
            s.default_value().to_string(),
            s.description.trim(),
            if s.live { "" } else { " (fixed while running)" }
        );
    }
    Ok(())
}
