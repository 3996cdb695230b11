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
}

impl Rule {
    /// What the rule allows, in words.
    pub fn allowed(&self) -> String {
        match self {
            Rule::Any => "any value of the parameter's type".into(),
            Rule::Positive => "a finite number > 0".into(),
            Rule::NonNegative => "a finite number >= 0".into(),
            Rule::IntegerAtLeast(n) => format!("an integer >= {n}"),
        }
    }

    fn admits(&self, v: &Value) -> bool {
        let x = match v {
            Value::Double(x) => *x,
            Value::Integer(i) => *i as f64,
            _ => return true,
        };
        match self {
            Rule::Any => true,
            Rule::Positive => x.is_finite() && x > 0.0,
            Rule::NonNegative => x.is_finite() && x >= 0.0,
            Rule::IntegerAtLeast(n) => matches!(v, Value::Integer(i) if i >= n),
        }
    }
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
            Err(ConfigError::InvalidParameter {
                name: self.name.to_string(),
                value: value.to_string(),
                allowed: self.rule.allowed(),
            })
        }
    }

    /// The default value.
    pub fn default_value(&self) -> Value {
        (self.get)(&Parameters::default())
    }
}
