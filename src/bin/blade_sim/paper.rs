//! `blade_sim paper` (stub).
use crate::CliError;
use std::path::PathBuf;
/// Arguments.
#[derive(clap::Args)]
pub struct PaperArgs {
    /// Directory.
    #[arg(long)]
    pub out: PathBuf,
}
/// Runs.
pub fn paper_command(_args: &PaperArgs) -> Result<(), CliError> {
    Ok(())
}
