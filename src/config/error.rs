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
pub struct ConfigErrors(pub Vec<ConfigError>);

/// Most errors a message lists; the rest are counted (a file of a million unknown keys is not
/// echoed a million times).
pub const MAX_LISTED_ERRORS: usize = 20;

impl std::fmt::Display for ConfigErrors {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for (i, e) in self.0.iter().take(MAX_LISTED_ERRORS).enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        if self.0.len() > MAX_LISTED_ERRORS {
            write!(
                f,
                "\n… and {} more errors (the first {MAX_LISTED_ERRORS} are listed)",
                self.0.len() - MAX_LISTED_ERRORS
            )?;
        }
        Ok(())
    }
}

impl From<ConfigError> for ConfigErrors {
    fn from(e: ConfigError) -> Self {
        ConfigErrors(vec![e])
    }
}
