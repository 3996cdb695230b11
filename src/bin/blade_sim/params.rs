//! The parameter arguments common to `run`, `sweep` and `paper`: parameter files, `-p`
//! overrides and `--duration`, applied over the defaults and validated as a whole.

use crate::CliError;
use blade_dynamics::config::yaml::too_large;
use blade_dynamics::config::{
    ConfigError, ConfigErrors, MAX_PARAMETERS_FILE_BYTES, ParameterSet, Value,
};
use blade_dynamics::settings::Configuration;
use std::path::{Path, PathBuf};

/// Fully qualified node name whose section of a parameters file applies (besides `/**`).
pub const NODE_NAME: &str = "/blade_node";

/// `--params FILE`, `-p NAME:=VALUE`, `--duration S`.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct ParamArgs {
    /// ROS 2 parameters YAML file (section `/**` or `blade_node`); may be given more than once.
    #[arg(long = "params", value_name = "FILE")]
    pub params: Vec<PathBuf>,
    /// Override one parameter, as with ROS 2: `-p blade.mass:=0.5`.
    #[arg(short = 'p', value_name = "NAME:=VALUE")]
    pub overrides: Vec<String>,
    /// Simulated duration (s) (same as -p simulation.duration:=S).
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub duration: Option<f64>,
}

/// Defaults, then each `--params` file in order, then `-p` overrides, then `--duration`
/// (or `default_duration` if given and `--duration` is not); validated as a whole.
pub fn load_parameters(
    args: &ParamArgs,
    default_duration: Option<f64>,
) -> Result<Configuration, ConfigErrors> {
    let mut params = Configuration::default();
    for path in &args.params {
        let text = read_parameters_file(path)?;
        params = params.with_yaml(&text, &path.display().to_string(), NODE_NAME)?;
    }
    let mut pairs = Vec::new();
    let mut errors = ConfigErrors::new();
    if let Some(d) = default_duration {
        pairs.push(("simulation.duration".to_string(), Value::Double(d)));
    }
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
    errors.into_result()?;
    params.with_values(pairs.iter().map(|(n, v)| (n.as_str(), v)))
}

/// The text of parameters file `path`, read as the limit of a parameters file allows
/// ([`MAX_PARAMETERS_FILE_BYTES`]): a larger regular file is refused by its size before it
/// is read, and anything else (a pipe, `/dev/zero`) after the limit.
pub fn read_parameters_file(path: &Path) -> Result<String, ConfigError> {
    let error = |message: String| ConfigError::File {
        source_name: path.display().to_string(),
        message,
    };
    let file = std::fs::File::open(path).map_err(|e| error(format!("cannot read: {e}")))?;
    if let Ok(m) = file.metadata()
        && m.is_file()
        && m.len() > MAX_PARAMETERS_FILE_BYTES as u64
    {
        return Err(error(too_large(m.len(), false)));
    }
    blade_dynamics::output::read_parameters(file).map_err(|e| match e.kind() {
        std::io::ErrorKind::FileTooLarge | std::io::ErrorKind::InvalidData => error(e.to_string()),
        _ => error(format!("cannot read: {e}")),
    })
}

/// The same, with errors as the CLI reports them (exit status 2).
pub fn parameters_or_exit(
    args: &ParamArgs,
    default_duration: Option<f64>,
) -> Result<Configuration, CliError> {
    load_parameters(args, default_duration).map_err(|errors| {
        CliError::Input(format!(
            "bad configuration, nothing was run:\n  {}",
            errors.indented("  ")
        ))
    })
}

/// Refuses a configuration of the bladed disc (`disc.blades` >= 2) for `blade_sim <command>`,
/// which runs the paper's single sector.
pub fn single_blade_or_exit(cfg: &Configuration, command: &str) -> Result<(), CliError> {
    match cfg.physics.disc.blades {
        1 => Ok(()),
        n => Err(CliError::Input(format!(
            "disc.blades = {n}: `blade_sim {command}` runs the paper's single sector \
             (disc.blades = 1); the bladed disc runs in `blade_sim disc run` and its modes in \
             `blade_sim disc modes`"
        ))),
    }
}

/// Writes `parameters.yaml` (what the command ran with, as a parameters file: every parameter,
/// the node's settings too, so that `--params` of it runs the same) into an output directory.
pub fn write_parameters(dir: &Path, p: &Configuration) -> Result<(), CliError> {
    let path = dir.join("parameters.yaml");
    blade_dynamics::output::write_text(&path, &blade_dynamics::output::parameters_file(p))
        .map_err(crate::at(&path))
}
