//! Configuration errors: each names the parameter, the value and what is allowed.

use thiserror::Error;

/// One thing wrong with a configuration.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    /// A value outside what the parameter allows.
    #[error("invalid parameter `{name}` = {value}: allowed is {allowed}")]
    InvalidParameter {
        /// Dotted parameter name.
        name: String,
        /// The offending value as given.
        value: String,
        /// What would have been accepted.
        allowed: String,
    },
    /// A name that is not a parameter.
    #[error("unknown parameter `{}`{}", super::value::shown_name(.name), did_you_mean(.suggestion))]
    UnknownParameter {
        /// The name as given.
        name: String,
        /// The closest known name, if one is close.
        suggestion: Option<String>,
    },
    /// A value of the wrong type.
    #[error("parameter `{name}` has the wrong type: got {found} `{value}`, expected {expected}")]
    WrongType {
        /// Dotted parameter name.
        name: String,
        /// The type given.
        found: &'static str,
        /// The value as given.
        value: String,
        /// The type required.
        expected: &'static str,
    },
    /// A parameter that cannot change while the simulation runs.
    #[error("parameter `{name}` cannot be changed while the simulation runs; {hint}")]
    ReadOnly {
        /// Dotted parameter name.
        name: String,
        /// What to do instead.
        hint: &'static str,
    },
    /// A file that could not be read or parsed.
    #[error("{source_name}: {message}")]
    File {
        /// File name or other source.
        source_name: String,
        /// What went wrong.
        message: String,
    },
    /// A `name:=value` override that is not of that form.
    #[error("override `{given}` is not of the form name:=value (e.g. blade.mass:=0.5)")]
    BadOverride {
        /// The argument as given.
        given: String,
    },
}

fn did_you_mean(s: &Option<String>) -> String {
    match s {
        Some(s) => format!(" (did you mean `{s}`?)"),
        None => " (run `blade_sim params` for the list)".to_string(),
    }
}

/// All errors found in one configuration, reported together.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("\n"))]
pub struct ConfigErrors(pub Vec<ConfigError>);

impl From<ConfigError> for ConfigErrors {
    fn from(e: ConfigError) -> Self {
        ConfigErrors(vec![e])
    }
}
