//! One row of the parameter table, and the rules a single value must satisfy.

use super::error::ConfigError;
use super::value::{Mismatch, Value};

/// What a single parameter value may be (rules between parameters are in `validate`).
#[derive(Debug, Clone, Copy)]
pub enum Rule {
    /// Any value of the right type.
    Any,
    /// A finite number > 0.
    Positive,
    /// A finite number ≥ 0.
    NonNegative,
    /// An integer ≥ the bound.
    IntegerAtLeast(i64),
    /// An integer in `[min, max]`.
    IntegerWithin(i64, i64),
    /// A finite number in `[min, max]` (`max` infinite: no upper bound).
    Within(f64, f64),
    /// A finite number > 0 and ≤ the bound.
    PositiveAtMost(f64),
    /// A string that a rule of the table's owner checks (e.g. a bag directory name:
    /// `settings::BAG_PATH`).
    Text(&'static TextRule),
}

/// A rule on a string parameter, given by the table that owns it.
#[derive(Debug)]
pub struct TextRule {
    /// What it allows, in words.
    pub allowed: fn() -> String,
    /// What is wrong with a string, if anything.
    pub problem: fn(&str) -> Option<String>,
}

impl Rule {
    /// What the rule allows, in words.
    pub fn allowed(&self) -> String {
        match self {
            Rule::Any => "any value of the parameter's type".into(),
            Rule::Positive => "a finite number > 0".into(),
            Rule::NonNegative => "a finite number >= 0".into(),
            Rule::IntegerAtLeast(n) => format!("an integer >= {n}"),
            Rule::IntegerWithin(min, max) => format!("an integer from {min} to {max}"),
            Rule::Within(min, max) if max.is_infinite() => format!("a finite number >= {min:e}"),
            Rule::Within(min, max) => {
                format!("a finite number in [{}, {}]", bound(*min), bound(*max))
            }
            Rule::PositiveAtMost(max) => format!("a finite number > 0 and <= {}", bound(*max)),
            Rule::Text(t) => (t.allowed)(),
        }
    }

    /// What is wrong with `v` beyond what [`Rule::allowed`] says, where the rule can tell.
    fn problem(&self, v: &Value) -> Option<String> {
        match (self, v) {
            (Rule::Text(t), Value::String(s)) => (t.problem)(s),
            _ => None,
        }
    }

    fn admits(&self, v: &Value) -> bool {
        let x = match (self, v) {
            (Rule::Text(_), Value::String(_)) => return self.problem(v).is_none(),
            (_, Value::Double(x)) => *x,
            (_, Value::Integer(i)) => *i as f64,
            _ => return true,
        };
        match self {
            Rule::Any => true,
            Rule::Positive => x.is_finite() && x > 0.0,
            Rule::NonNegative => x.is_finite() && x >= 0.0,
            Rule::IntegerAtLeast(n) => matches!(v, Value::Integer(i) if i >= n),
            Rule::IntegerWithin(min, max) => {
                matches!(v, Value::Integer(i) if (*min..=*max).contains(i))
            }
            Rule::Within(min, max) => x.is_finite() && (*min..=*max).contains(&x),
            Rule::PositiveAtMost(max) => x.is_finite() && x > 0.0 && x <= *max,
            Rule::Text(_) => true,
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

/// What a parameter is, whichever table holds it: its dotted name, documentation and rule.
#[derive(Debug)]
pub struct ParamInfo {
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
}

/// One row of the table of parameter set `P`: what the parameter is, and its accessors.
#[derive(Debug)]
pub struct ParamSpec<P> {
    /// What it is.
    pub info: ParamInfo,
    /// Reads it.
    pub get: fn(&P) -> Value,
    /// Writes it (type-checked).
    pub set: fn(&mut P, &Value) -> Result<(), Mismatch>,
}

impl<P> std::ops::Deref for ParamSpec<P> {
    type Target = ParamInfo;
    fn deref(&self) -> &ParamInfo {
        &self.info
    }
}

/// A parameter of set `P`: a row of its table, or of one of the tables it joins
/// ([`super::ParameterSet`]).
pub trait Param<P: Default>: Copy {
    /// What it is.
    fn info(self) -> &'static ParamInfo;
    /// Its value in `p`.
    fn value_in(self, p: &P) -> Value;
    /// Writes `value` into `p` (type-checked, not rule-checked).
    fn write(self, p: &mut P, value: &Value) -> Result<(), Mismatch>;

    /// Checks `value` against this parameter's type and rule.
    fn check(self, value: &Value) -> Result<(), ConfigError> {
        let mut probe = P::default();
        self.write(&mut probe, value)
            .map_err(|m| m.into_error(self.info().name, value, self.info().type_name))?;
        let info = self.info();
        if info.rule.admits(value) {
            Ok(())
        } else {
            let problem = info.rule.problem(value).map(|p| format!(" (this one {p})"));
            Err(ConfigError::InvalidParameter {
                name: info.name.to_string(),
                value: value.to_string(),
                allowed: format!("{}{}", info.rule.allowed(), problem.unwrap_or_default()),
            })
        }
    }

    /// The default value.
    fn default_value(self) -> Value {
        self.value_in(&P::default())
    }
}

impl<P: Default + 'static> Param<P> for &'static ParamSpec<P> {
    fn info(self) -> &'static ParamInfo {
        &self.info
    }
    fn value_in(self, p: &P) -> Value {
        (self.get)(p)
    }
    fn write(self, p: &mut P, value: &Value) -> Result<(), Mismatch> {
        (self.set)(p, value)
    }
}
