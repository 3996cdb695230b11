//! One row of the parameter table, and the rules a single value must satisfy.

use super::Parameters;
use super::error::ConfigError;
use super::value::{Mismatch, Value};

/// What a single parameter value may be (rules between parameters are in `validate`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rule {
    /// Any value of the right type.
    Any,
    /// A finite number > 0.
    Positive,
    /// A finite number ≥ 0.
    NonNegative,
    /// An integer ≥ the bound.
    IntegerAtLeast(i64),
    /// A finite number in `[min, max]` (`max` infinite: no upper bound).
    Within(f64, f64),
    /// A finite number > 0 and ≤ the bound.
    PositiveAtMost(f64),
    /// A bag directory name: empty, or a plain relative path inside the recording directory
    /// ([`bag_path_problem`]).
    BagPath,
}

impl Rule {
    /// What the rule allows, in words.
    pub fn allowed(&self) -> String {
        match self {
            Rule::Any => "any value of the parameter's type".into(),
            Rule::Positive => "a finite number > 0".into(),
            Rule::NonNegative => "a finite number >= 0".into(),
            Rule::IntegerAtLeast(n) => format!("an integer >= {n}"),
            Rule::Within(min, max) if max.is_infinite() => format!("a finite number >= {min:e}"),
            Rule::Within(min, max) => {
                format!("a finite number in [{}, {}]", bound(*min), bound(*max))
            }
            Rule::PositiveAtMost(max) => format!("a finite number > 0 and <= {}", bound(*max)),
            Rule::BagPath => format!(
                "empty, or a relative path inside the node's recording directory (--record-dir): \
                 components of 1 to {MAX_BAG_COMPONENT} bytes separated by `/`, none `.` or `..`, \
                 no control characters, at most {MAX_BAG_PATH} bytes in all"
            ),
        }
    }

    /// What is wrong with `v` beyond what [`Rule::allowed`] says, where the rule can tell.
    fn problem(&self, v: &Value) -> Option<String> {
        match (self, v) {
            (Rule::BagPath, Value::String(s)) => bag_path_problem(s),
            _ => None,
        }
    }

    fn admits(&self, v: &Value) -> bool {
        let x = match (self, v) {
            (Rule::BagPath, Value::String(_)) => return self.problem(v).is_none(),
            (_, Value::Double(x)) => *x,
            (_, Value::Integer(i)) => *i as f64,
            _ => return true,
        };
        match self {
            Rule::Any => true,
            Rule::Positive => x.is_finite() && x > 0.0,
            Rule::NonNegative => x.is_finite() && x >= 0.0,
            Rule::IntegerAtLeast(n) => matches!(v, Value::Integer(i) if i >= n),
            Rule::Within(min, max) => x.is_finite() && (*min..=*max).contains(&x),
            Rule::PositiveAtMost(max) => x.is_finite() && x > 0.0 && x <= *max,
            Rule::BagPath => true,
        }
    }
}

/// A bound as a rule states it: plain from 1e-3 to 1e4 (`0`, `10`, `1000`), else with an
/// exponent (`1e6`, `1e-9`).
fn bound(x: f64) -> String {
    if x == 0.0 || (1e-3..1e4).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Longest `record.path` (bytes).
pub const MAX_BAG_PATH: usize = 1024;
/// Longest component of `record.path` (bytes; `NAME_MAX` of Linux file systems).
pub const MAX_BAG_COMPONENT: usize = 255;

/// What is wrong with `path` as a bag directory name inside the recording directory, if
/// anything: absolute, `..` or `.`, an empty component, a control character (a newline would
/// forge log lines), a backslash, or too long. Empty is allowed (a name from the time).
pub fn bag_path_problem(path: &str) -> Option<String> {
    if path.is_empty() {
        return None;
    }
    if path.len() > MAX_BAG_PATH {
        return Some(format!("{} bytes long", path.len()));
    }
    if let Some(c) = path.chars().find(|c| c.is_control()) {
        return Some(format!("contains the control character {c:?}"));
    }
    if path.starts_with('/') {
        return Some("is absolute".into());
    }
    if path.contains('\\') {
        return Some("contains a backslash".into());
    }
    for c in path.split('/') {
        match c {
            "" => return Some("has an empty component (`//` or a trailing `/`)".into()),
            "." | ".." => return Some(format!("has a `{c}` component")),
            c if c.len() > MAX_BAG_COMPONENT => {
                return Some(format!("has a component of {} bytes", c.len()));
            }
            _ => {}
        }
    }
    None
}

/// One parameter: its dotted name, documentation and accessors.
#[derive(Debug)]
pub struct ParamSpec {
    /// Dotted name, e.g. `blade.mass`: the ROS 2 parameter name and YAML path.
    pub name: &'static str,
    /// What it is and where it comes from in the paper.
    pub description: &'static str,
    /// SI unit (`-` for dimensionless or non-numeric).
    pub unit: &'static str,
    /// ROS 2 type name: double, integer, bool or string.
    pub type_name: &'static str,
    /// Rule on its value.
    pub rule: Rule,
    /// Whether it may change while a simulation runs (taking effect at the next step).
    pub live: bool,
    /// Reads it.
    pub get: fn(&Parameters) -> Value,
    /// Writes it (type-checked).
    pub set: fn(&mut Parameters, &Value) -> Result<(), Mismatch>,
}

impl ParamSpec {
    /// Checks `value` against this parameter's type and rule.
    pub fn check(&self, value: &Value) -> Result<(), ConfigError> {
        let mut probe = Parameters::default();
        (self.set)(&mut probe, value)
            .map_err(|m| m.into_error(self.name, value, self.type_name))?;
        if self.rule.admits(value) {
            Ok(())
        } else {
            let problem = self.rule.problem(value).map(|p| format!(" (this one {p})"));
            Err(ConfigError::InvalidParameter {
                name: self.name.to_string(),
                value: value.to_string(),
                allowed: format!("{}{}", self.rule.allowed(), problem.unwrap_or_default()),
            })
        }
    }

    /// The default value.
    pub fn default_value(&self) -> Value {
        (self.get)(&Parameters::default())
    }
}
