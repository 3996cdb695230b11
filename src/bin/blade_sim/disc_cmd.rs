//! `blade_sim disc`: the bladed disc of N coupled sectors (docs/disc.md). So far its linear
//! modes per nodal diameter (`disc modes`).

use crate::params::{ParamArgs, parameters_or_exit, write_parameters};
use crate::ranges::{count, number};
use crate::{CliError, at};
use blade_dynamics::model::bladed_disc::BladedDisc;
use blade_dynamics::report::disc::{modes_rows, write_modes};
use std::path::PathBuf;

/// Most blades on a disc (`--blades`): the largest turbomachinery stages have around a hundred
/// and fifty; the full mistuned problem is 2N × 2N.
pub const MAX_BLADES: usize = 1024;

/// What `blade_sim disc` does.
#[derive(clap::Subcommand, Debug)]
pub enum DiscCommand {
    /// The tuned disc's natural frequencies per nodal diameter (0 to N/2), with the dampers'
    /// contacts stuck and free: a CSV on stdout, or with --out the CSV, the nodal-diameter
    /// diagram (with the excitation of `excitation.engine_order` at `disc.speed`) and the
    /// parameters.
    Modes(ModesArgs),
}

/// `blade_sim disc modes`.
#[derive(clap::Args, Debug)]
pub struct ModesArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// Blades on the disc N (2 to 1024); each damper sits between two neighbours.
    #[arg(long, value_name = "N", value_parser = count(2, MAX_BLADES))]
    pub blades: usize,
    /// Blade-to-blade coupling stiffness through the disc kc (N/m, finite, >= 0).
    #[arg(long, value_name = "N_PER_M", allow_hyphen_values = true,
          value_parser = number(|x| x.is_finite() && x >= 0.0, "a finite stiffness >= 0 (N/m)"))]
    pub coupling_stiffness: f64,
    /// Write modes.csv, modes.png, modes.svg and parameters.yaml here.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No summary on stderr.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Runs `blade_sim disc ...`.
pub fn disc_command(command: &DiscCommand) -> Result<(), CliError> {
    match command {
        DiscCommand::Modes(args) => modes_command(args),
    }
}

fn modes_command(args: &ModesArgs) -> Result<(), CliError> {
    let cfg = parameters_or_exit(&args.params, None)?;
    let p = &cfg.physics;
    let disc = BladedDisc::tuned(p.model(), args.blades, args.coupling_stiffness);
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
