//! `blade_sim analyze DIR` (stub).
use crate::CliError;
use std::path::PathBuf;
/// Arguments.
#[derive(clap::Args)]
pub struct AnalyzeArgs {
    /// Directory.
    pub dir: PathBuf,
}
/// Runs.
pub fn analyze_command(_args: &AnalyzeArgs) -> Result<(), CliError> {
    Ok(())
}
