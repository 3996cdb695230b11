//! Parameter values as ROS 2 types them (double, integer, bool, string), and the conversion of
//! each typed field to and from them.

use super::error::ConfigError;
use crate::model::PhaseForm;
use std::fmt;

/// A parameter value, with the ROS 2 parameter types.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// `double`.
    Double(f64),
    /// `integer`.
    Integer(i64),
    /// `bool`.
    Bool(bool),
    /// `string`.
    String(String),
    /// `double_array`: a list of numbers (`[0.01, -0.02]`).
    DoubleArray(Vec<f64>),
}

/// Most numbers in a `double_array` value ([`Value::parse_scalar`], the parameters file): a
/// list per blade of the largest disc.
pub const MAX_ARRAY_LEN: usize = 1024;

impl Value {
    /// The ROS 2 type name.
    pub fn type_name(&self) -> &'static str {
        match self {
            Value::Double(_) => "double",
            Value::Integer(_) => "integer",
            Value::Bool(_) => "bool",
            Value::String(_) => "string",
            Value::DoubleArray(_) => "double_array",
        }
    }

    /// Parses a scalar as YAML types it, as ROS 2 does for `-p name:=value`, and as the
    /// parameters file's parser does: YAML 1.2 core-schema integers (decimal, `0x` hex, `0o`
    /// octal), floats, booleans, else a string.
    pub fn parse_scalar(text: &str) -> Value {
        let t = text.trim();
        if let Some(list) = parse_double_array(t) {
            return Value::DoubleArray(list);
        }
        if let Ok(i) = t.parse::<i64>() {
            return Value::Integer(i);
        }
        let radix = |prefix: &str, radix: u32| {
            t.strip_prefix(prefix)
                .filter(|d| !d.is_empty() && !d.starts_with(['+', '-']))
                .and_then(|d| i64::from_str_radix(d, radix).ok())
        };
        if let Some(i) = radix("0x", 16).or_else(|| radix("0o", 8)) {
            return Value::Integer(i);
        }
        if let Some(f) = parse_yaml_float(t) {
            return Value::Double(f);
        }
        match t {
            "true" | "True" | "TRUE" => Value::Bool(true),
            "false" | "False" | "FALSE" => Value::Bool(false),
            _ => Value::String(t.trim_matches(|c| c == '"' || c == '\'').to_string()),
        }
    }
}

/// A flow list of numbers, `[a, b, ...]` (integers taken as doubles), of at most
/// [`MAX_ARRAY_LEN`] numbers; `None` for anything else (which then reads as a string and is
/// refused by the parameter's type, naming what was given).
fn parse_double_array(t: &str) -> Option<Vec<f64>> {
    let inner = t.strip_prefix('[')?.strip_suffix(']')?.trim();
    if inner.is_empty() {
        return Some(Vec::new());
    }
    if inner.len() > MAX_ARRAY_LEN * 32 {
        return None;
    }
    let items: Vec<&str> = inner.split(',').collect();
    if items.len() > MAX_ARRAY_LEN {
        return None;
    }
    items
        .iter()
        .map(|x| {
            let x = x.trim();
            x.parse::<i64>()
                .ok()
                .map(|i| i as f64)
                .or_else(|| parse_yaml_float(x))
        })
        .collect()
}

/// YAML 1.2 core-schema floats, including `.nan` and `.inf` (so that a NaN can be given and
/// then rejected by name rather than read as a string).
pub(crate) fn parse_yaml_float(t: &str) -> Option<f64> {
    match t {
        ".nan" | ".NaN" | ".NAN" | "nan" | "NaN" => return Some(f64::NAN),
        ".inf" | ".Inf" | ".INF" | "+.inf" | "+.Inf" | "+.INF" | "inf" => {
            return Some(f64::INFINITY);
        }
        "-.inf" | "-.Inf" | "-.INF" | "-inf" => return Some(f64::NEG_INFINITY),
        _ => {}
    }
    let looks_numeric = t
        .chars()
        .all(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '+' | '-'))
        && t.chars().any(|c| c.is_ascii_digit());
    if looks_numeric { t.parse().ok() } else { None }
}

/// Characters of a string value shown in messages; longer ones are cut ([`shown`]).
pub const SHOWN_CHARS: usize = 64;

/// `s` as messages show a value: quoted and escaped (a newline cannot forge a log line),
/// and cut after [`SHOWN_CHARS`] characters with its length (a 1 MB value is not echoed).
pub fn shown(s: &str) -> String {
    match s.char_indices().nth(SHOWN_CHARS) {
        None => format!("{s:?}"),
        Some((cut, _)) => format!("{:?}… ({} bytes)", &s[..cut], s.len()),
    }
}

/// A name as messages show it: as it is when it is a plain name (no control characters, at
/// most [`SHOWN_CHARS`] characters), else [`shown`].
pub fn shown_name(s: &str) -> String {
    if s.chars().count() <= SHOWN_CHARS && !s.chars().any(char::is_control) {
        s.to_string()
    } else {
        shown(s)
    }
}

/// A number as messages show it: plain for magnitudes from 1e-4 to 1e7 (`0.05`, `600`),
/// else with an exponent (`1e300`, `2.5e-9`); the shortest form that reads back the same, so
/// at most about 24 characters whatever the number (Rust's `{}` writes 1e300 with 301 digits).
pub fn shown_number(x: f64) -> String {
    if !x.is_finite() {
        format!("{x:?}")
    } else if x == 0.0 || (1e-4..1e7).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `text` cut after `max` characters, saying how long it was (for `Debug` output of values
/// from outside).
pub fn cut(text: String, max: usize) -> String {
    match text.char_indices().nth(max) {
        None => text,
        Some((at, _)) => format!("{}… ({} bytes)", &text[..at], text.len()),
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Double(x) => write!(f, "{x:?}"),
            Value::Integer(i) => write!(f, "{i}"),
            Value::Bool(b) => write!(f, "{b}"),
            Value::String(s) => f.write_str(&shown(s)),
            Value::DoubleArray(a) => {
                let shown: Vec<String> = a.iter().take(8).map(|x| format!("{x:?}")).collect();
                let more = if a.len() > 8 {
                    format!(", … ({} numbers)", a.len())
                } else {
                    String::new()
                };
                write!(f, "[{}{more}]", shown.join(", "))
            }
        }
    }
}

/// A field type that parameters can have.
pub trait ParamType: Sized {
    /// The ROS 2 type name.
    const TYPE_NAME: &'static str;
    /// This value as a parameter value.
    fn to_value(&self) -> Value;
    /// Converts from a parameter value, or says why not (the name is filled in by the caller).
    fn from_value(v: &Value) -> Result<Self, Mismatch>;
}

/// Why a value does not convert: wrong type, or a string not among the choices.
#[derive(Debug, Clone, PartialEq)]
pub enum Mismatch {
    /// Different type.
    Type,
    /// A string not among `choices`.
    Choice(&'static [&'static str]),
}

impl Mismatch {
    pub(crate) fn into_error(self, name: &str, v: &Value, expected: &'static str) -> ConfigError {
        match self {
            Mismatch::Type => ConfigError::WrongType {
                name: name.to_string(),
                found: v.type_name(),
                value: v.to_string(),
                expected,
            },
            Mismatch::Choice(choices) => ConfigError::InvalidParameter {
                name: name.to_string(),
                value: v.to_string(),
                allowed: format!("one of {}", choices.join(", ")),
            },
        }
    }
}

impl ParamType for f64 {
    const TYPE_NAME: &'static str = "double";
    fn to_value(&self) -> Value {
        Value::Double(*self)
    }
    fn from_value(v: &Value) -> Result<Self, Mismatch> {
        match v {
            Value::Double(x) => Ok(*x),
            // `k1: 400000` in a file is an integer to YAML; a user means the number.
            Value::Integer(i) => Ok(*i as f64),
            _ => Err(Mismatch::Type),
        }
    }
}

impl ParamType for i64 {
    const TYPE_NAME: &'static str = "integer";
    fn to_value(&self) -> Value {
        Value::Integer(*self)
    }
    fn from_value(v: &Value) -> Result<Self, Mismatch> {
        match v {
            Value::Integer(i) => Ok(*i),
            _ => Err(Mismatch::Type),
        }
    }
}

impl ParamType for bool {
    const TYPE_NAME: &'static str = "bool";
    fn to_value(&self) -> Value {
        Value::Bool(*self)
    }
    fn from_value(v: &Value) -> Result<Self, Mismatch> {
        match v {
            Value::Bool(b) => Ok(*b),
            _ => Err(Mismatch::Type),
        }
    }
}

impl ParamType for String {
    const TYPE_NAME: &'static str = "string";
    fn to_value(&self) -> Value {
        Value::String(self.clone())
    }
    fn from_value(v: &Value) -> Result<Self, Mismatch> {
        match v {
            Value::String(s) => Ok(s.clone()),
            _ => Err(Mismatch::Type),
        }
    }
}

impl ParamType for Vec<f64> {
    const TYPE_NAME: &'static str = "double_array";
    fn to_value(&self) -> Value {
        Value::DoubleArray(self.clone())
    }
    fn from_value(v: &Value) -> Result<Self, Mismatch> {
        match v {
            Value::DoubleArray(a) => Ok(a.clone()),
            _ => Err(Mismatch::Type),
        }
    }
}

impl ParamType for PhaseForm {
    const TYPE_NAME: &'static str = "string";
    fn to_value(&self) -> Value {
        Value::String(self.name().to_string())
    }
    fn from_value(v: &Value) -> Result<Self, Mismatch> {
        match v {
            Value::String(s) => PhaseForm::from_name(s).ok_or(Mismatch::Choice(PhaseForm::NAMES)),
            _ => Err(Mismatch::Type),
        }
    }
}

/// How the disc moves from t = 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DiscProfile {
    /// The paper's spin-up from rest over `disc.spin_up_time`, then uniform rotation.
    SpinUp,
    /// Uniform rotation at `disc.speed` from t = 0.
    Constant,
}

impl DiscProfile {
    /// Names accepted in configuration.
    pub const NAMES: &'static [&'static str] = &["spin_up", "constant"];
    /// Configuration name.
    pub fn name(self) -> &'static str {
        match self {
            DiscProfile::SpinUp => "spin_up",
            DiscProfile::Constant => "constant",
        }
    }
}

impl ParamType for DiscProfile {
    const TYPE_NAME: &'static str = "string";
    fn to_value(&self) -> Value {
        Value::String(self.name().to_string())
    }
    fn from_value(v: &Value) -> Result<Self, Mismatch> {
        match v {
            Value::String(s) if s == "spin_up" => Ok(DiscProfile::SpinUp),
            Value::String(s) if s == "constant" => Ok(DiscProfile::Constant),
            Value::String(_) => Err(Mismatch::Choice(DiscProfile::NAMES)),
            _ => Err(Mismatch::Type),
        }
    }
}
