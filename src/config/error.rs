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

/// The errors found in one configuration, reported together: the first
/// [`MAX_LISTED_ERRORS`] in full, the rest only counted (a file of a million unknown keys is
/// neither echoed a million times nor given a million suggestions).
#[derive(Debug, Clone, PartialEq, Default, Error)]
pub struct ConfigErrors {
    listed: Vec<ConfigError>,
    unlisted: usize,
}

/// Most errors a configuration's errors keep and a message lists; the rest are counted.
pub const MAX_LISTED_ERRORS: usize = 20;

impl ConfigErrors {
    /// No errors yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `e`: kept while fewer than [`MAX_LISTED_ERRORS`] are, else counted.
    pub fn push(&mut self, e: ConfigError) {
        self.push_with(|| e);
    }

    /// Adds the error `make` builds, building it only if it is to be kept (a suggestion for
    /// an unknown name costs a comparison with every parameter).
    pub fn push_with(&mut self, make: impl FnOnce() -> ConfigError) {
        if self.is_full() {
            self.unlisted += 1;
        } else {
            self.listed.push(make());
        }
    }

    /// Counts an error found once the list is full ([`ConfigErrors::is_full`]), without
    /// building it.
    pub fn count(&mut self) {
        debug_assert!(self.is_full(), "errors are pushed until the list is full");
        self.unlisted += 1;
    }

    /// Whether [`MAX_LISTED_ERRORS`] are kept: later ones are only counted, and a caller may
    /// check them the cheap way.
    pub fn is_full(&self) -> bool {
        self.listed.len() >= MAX_LISTED_ERRORS
    }

    /// Whether there is no error.
    pub fn is_empty(&self) -> bool {
        self.listed.is_empty()
    }

    /// Errors found, kept or counted.
    pub fn len(&self) -> usize {
        self.listed.len() + self.unlisted
    }

    /// The errors kept, in the order found.
    pub fn listed(&self) -> &[ConfigError] {
        &self.listed
    }

    /// Errors found beyond those kept.
    pub fn unlisted(&self) -> usize {
        self.unlisted
    }

    /// The first error.
    pub fn first(&self) -> Option<&ConfigError> {
        self.listed.first()
    }

    /// The errors kept, in the order found.
    pub fn into_vec(self) -> Vec<ConfigError> {
        self.listed
    }

    /// `Ok` if there is no error.
    pub fn into_result(self) -> Result<(), ConfigErrors> {
        if self.is_empty() { Ok(()) } else { Err(self) }
    }

    /// The message with every line after the first indented by `indent` (the CLI lists the
    /// errors under a heading).
    pub fn indented(&self, indent: &str) -> String {
        self.to_string().replace('\n', &format!("\n{indent}"))
    }
}

impl std::fmt::Display for ConfigErrors {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for (i, e) in self.listed.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        if self.unlisted > 0 {
            write!(
                f,
                "\n… and {} more errors (the first {MAX_LISTED_ERRORS} are listed)",
                self.unlisted
            )?;
        }
        Ok(())
    }
}

impl From<ConfigError> for ConfigErrors {
    fn from(e: ConfigError) -> Self {
        let mut errors = ConfigErrors::new();
        errors.push(e);
        errors
    }
}

impl<'a> IntoIterator for &'a ConfigErrors {
    type Item = &'a ConfigError;
    type IntoIter = std::slice::Iter<'a, ConfigError>;
    fn into_iter(self) -> Self::IntoIter {
        self.listed.iter()
    }
}
