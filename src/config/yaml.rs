//! The ROS 2 parameters file format, read and written:
//!
//! ```yaml
//! /**:                      # or the node's name, e.g. blade_node or /ns/blade_node
//!   ros__parameters:
//!     blade:
//!       mass: 0.5           # nested groups or dotted keys (blade.mass: 0.5) alike
//! ```
//!
//! The text is parsed here; reading it (bounded, `output::read_parameters`) and opening the
//! file are the shells' business: the core does no I/O. A parameters file is at most [`MAX_PARAMETERS_FILE_BYTES`] long,
//! one YAML document of printable characters, without aliases: each is checked before the
//! YAML is loaded, since a loaded document takes about a hundred times its text.

use super::error::{ConfigError, ConfigErrors};
use super::value::{Value, parse_yaml_float};
use yaml_rust2::parser::{Event, MarkedEventReceiver, Parser};
use yaml_rust2::scanner::Marker;
use yaml_rust2::{Yaml, YamlLoader};

/// Largest parameters file accepted (bytes): 1 MiB. A complete file of every parameter with
/// its comments (`blade_sim params --yaml`) is about 6 kB.
pub const MAX_PARAMETERS_FILE_BYTES: usize = 1 << 20;

/// What a parameters file of `size` bytes (or more, when `at_least`) is told.
pub fn too_large(size: u64, at_least: bool) -> String {
    format!(
        "{}{size} bytes; a parameters file may hold at most {MAX_PARAMETERS_FILE_BYTES} bytes \
         (1 MiB)",
        if at_least { "more than " } else { "" }
    )
}

/// What one pass over a file's YAML events found: the line of its first alias (`*name`) and
/// of its second document, if any. A parameters file has no use for aliases, and expanding
/// them is how a few hundred bytes of YAML become gigabytes ("billion laughs"): they are
/// refused before anything is expanded. The scan is one pass over the events, in the parser's
/// bounded nesting.
#[derive(Default)]
struct Scan {
    first_alias: Option<usize>,
    documents: usize,
    second_document: Option<usize>,
}

impl MarkedEventReceiver for Scan {
    fn on_event(&mut self, ev: Event, mark: Marker) {
        match ev {
            Event::Alias(_) if self.first_alias.is_none() => self.first_alias = Some(mark.line()),
            Event::DocumentStart => {
                self.documents += 1;
                if self.documents == 2 {
                    self.second_document = Some(mark.line());
                }
            }
            _ => {}
        }
    }
}

fn scan(text: &str) -> Result<Scan, yaml_rust2::ScanError> {
    let mut found = Scan::default();
    Parser::new_from_str(text).load(&mut found, true)?;
    Ok(found)
}

/// Whether YAML allows `c` in a stream (YAML 1.2's c-printable: tab, line breaks and the
/// printable characters; no NUL or other control character).
fn printable(c: char) -> bool {
    matches!(c, '\t' | '\n' | '\r' | ' '..='~' | '\u{85}' | '\u{a0}'..='\u{d7ff}' | '\u{e000}'..='\u{fffd}')
        || c >= '\u{10000}'
}

/// The line and column (1-based) and the character of the first one YAML does not allow.
fn first_unprintable(text: &str) -> Option<(usize, usize, char)> {
    let (mut line, mut column) = (1, 1);
    for c in text.chars() {
        if !printable(c) {
            return Some((line, column, c));
        }
        if c == '\n' {
            line += 1;
            column = 1;
        } else {
            column += 1;
        }
    }
    None
}

/// Does the top-level key `key` of a parameters file address the node `fqn`
/// (fully qualified, e.g. `/blade_node` or `/disc/blade_00/blade_node`)?
pub fn key_matches_node(key: &str, fqn: &str) -> bool {
    let name = fqn.rsplit('/').next().unwrap_or(fqn);
    key == "/**"
        || key == fqn
        || key.trim_start_matches('/') == fqn.trim_start_matches('/')
        || key == format!("/**/{name}")
}

/// The `(dotted name, value)` pairs that a parameters file gives the node `fqn`, in file order
/// (a later section overrides an earlier one when applied in order).
pub fn parse(
    text: &str,
    source_name: &str,
    fqn: &str,
) -> Result<Vec<(String, Value)>, ConfigErrors> {
    let file_error = |message: String| ConfigError::File {
        source_name: source_name.to_string(),
        message,
    };
    if text.len() > MAX_PARAMETERS_FILE_BYTES {
        return Err(file_error(too_large(text.len() as u64, false)).into());
    }
    if let Some((line, column, c)) = first_unprintable(text) {
        return Err(file_error(format!(
            "line {line}, column {column}: the character U+{:04X} ({}) is not allowed in YAML; \
             a parameters file is text (tabs and line breaks, no NUL or other control \
             characters)",
            c as u32,
            if c == '\0' {
                "NUL".to_string()
            } else {
                format!("{c:?}")
            }
        ))
        .into());
    }
    let not_yaml = |e: yaml_rust2::ScanError| file_error(format!("not valid YAML: {e}"));
    let found = scan(text).map_err(not_yaml)?;
    if let Some(line) = found.first_alias {
        return Err(file_error(format!(
            "line {line}: YAML aliases (`*name`) are not accepted in a parameters file; write \
             the value out"
        ))
        .into());
    }
    if let Some(line) = found.second_document {
        return Err(file_error(format!(
            "line {line}: a second YAML document (after `---` or `...`); a parameters file is \
             one document: merge them, or give several files with --params"
        ))
        .into());
    }
    let docs = YamlLoader::load_from_str(text).map_err(not_yaml)?;
    let Some(Yaml::Hash(top)) = docs.first() else {
        return Err(file_error(
            "expected a mapping from node name (e.g. /** or blade_node) to `ros__parameters:`"
                .into(),
        )
        .into());
    };
    let mut out = Vec::new();
    let mut errors = ConfigErrors::new();
    let mut sections = Vec::new();
    let mut matched = false;
    for (key, body) in top {
        let key = yaml_key(key);
        sections.push(key.clone());
        if !key_matches_node(&key, fqn) {
            continue;
        }
        matched = true;
        let params = match body {
            Yaml::Hash(h) => h
                .iter()
                .find(|(k, _)| yaml_key(k) == "ros__parameters")
                .map(|(_, v)| v),
            _ => None,
        };
        match params {
            Some(Yaml::Hash(_)) => {
                let from = out.len();
                flatten("", params.unwrap_or(&Yaml::Null), &mut out, &mut errors);
                // `blade.mass` dotted and `blade: {mass}` nested name one parameter: given
                // both ways in one section, neither silently wins.
                let mut seen = std::collections::HashSet::new();
                for (name, _) in &out[from..] {
                    if !seen.insert(name.as_str()) {
                        errors.push(file_error(format!(
                            "section `{}` gives {} twice (as a dotted and as a nested key); \
                             give it once",
                            super::value::shown_name(&key),
                            super::value::shown_name(name)
                        )));
                    }
                }
            }
            Some(Yaml::Null) => {}
            _ => errors.push(file_error(format!(
                "section `{key}` has no `ros__parameters:` mapping"
            ))),
        }
    }
    if !matched {
        errors.push(file_error(format!(
            "no section for node `{fqn}`; the file has {}; use `/**:` to address every node",
            if sections.is_empty() {
                "none".to_string()
            } else {
                sections.join(", ")
            }
        )));
    }
    errors.into_result()?;
    Ok(out)
}

fn yaml_key(k: &Yaml) -> String {
    match k {
        Yaml::String(s) | Yaml::Real(s) => s.clone(),
        Yaml::Integer(i) => i.to_string(),
        Yaml::Boolean(b) => b.to_string(),
        _ => String::from("?"),
    }
}

fn flatten(prefix: &str, node: &Yaml, out: &mut Vec<(String, Value)>, errors: &mut ConfigErrors) {
    let Yaml::Hash(h) = node else { return };
    for (k, v) in h {
        let name = if prefix.is_empty() {
            yaml_key(k)
        } else {
            format!("{prefix}.{}", yaml_key(k))
        };
        match v {
            Yaml::Hash(_) => flatten(&name, v, out, errors),
            Yaml::Real(s) => {
                out.push((name, Value::Double(parse_yaml_float(s).unwrap_or(f64::NAN))))
            }
            Yaml::Integer(i) => out.push((name, Value::Integer(*i))),
            Yaml::Boolean(b) => out.push((name, Value::Bool(*b))),
            Yaml::String(s) => out.push((name, Value::String(s.clone()))),
            Yaml::Array(items) if items.len() <= super::value::MAX_ARRAY_LEN => {
                let numbers: Option<Vec<f64>> = items
                    .iter()
                    .map(|y| match y {
                        Yaml::Real(s) => parse_yaml_float(s),
                        Yaml::Integer(i) => Some(*i as f64),
                        _ => None,
                    })
                    .collect();
                match numbers {
                    Some(a) => out.push((name, Value::DoubleArray(a))),
                    None => errors.push_with(|| ConfigError::WrongType {
                        name,
                        found: "array",
                        value: super::value::cut(format!("{v:?}"), super::value::SHOWN_CHARS),
                        expected: "a list of numbers (a double_array)",
                    }),
                }
            }
            other => errors.push_with(|| ConfigError::WrongType {
                name,
                found: match other {
                    Yaml::Array(_) => "array",
                    Yaml::Null => "null",
                    _ => "unsupported YAML value",
                },
                value: super::value::cut(format!("{other:?}"), super::value::SHOWN_CHARS),
                expected: "a double, integer, bool, string or list of at most 1024 numbers",
            }),
        }
    }
}

/// `s` as a YAML double-quoted scalar: `"` and `\` escaped, control characters as `\uNNNN`
/// (YAML's escapes, which Rust's `{:?}` does not write); the rest as it is (YAML is UTF-8).
pub fn quote(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            c if c.is_control() => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A value as a YAML scalar that every YAML reader types back the same way: doubles always carry
/// a decimal point (`2.0e-5`, not `2e-5`, which YAML 1.1 readers take for a string).
fn yaml_scalar(v: &Value) -> String {
    match v {
        // A plain scalar only where YAML reads it back as this string: not empty, not a
        // number, bool or null, no special characters; else double-quoted.
        Value::String(s)
            if !s.is_empty()
                && s.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "_-/.".contains(c))
                && matches!(Value::parse_scalar(s), Value::String(_))
                && !matches!(
                    s.to_ascii_lowercase().as_str(),
                    "null" | "~" | "yes" | "no" | "on" | "off"
                ) =>
        {
            s.clone()
        }
        Value::String(s) => quote(s),
        Value::Double(x) if x.is_nan() => ".nan".into(),
        Value::Double(x) if x.is_infinite() => if *x > 0.0 { ".inf" } else { "-.inf" }.into(),
        Value::Double(x) => {
            let s = format!("{x:?}");
            match s.find('e') {
                Some(i) if !s[..i].contains('.') => format!("{}.0{}", &s[..i], &s[i..]),
                _ => s,
            }
        }
        Value::DoubleArray(a) => {
            let items: Vec<String> = a.iter().map(|x| yaml_scalar(&Value::Double(*x))).collect();
            format!("[{}]", items.join(", "))
        }
        other => other.to_string(),
    }
}

/// A ROS 2 parameters file for section `key` (e.g. `/**`) holding `params` (name, unit,
/// description, value) in order: grouped by the dotted names' first part, each line with its
/// unit and description as a comment ([`super::ParameterSet::to_yaml`]).
pub fn write(
    key: &str,
    params: impl Iterator<Item = (&'static str, &'static str, &'static str, Value)>,
) -> String {
    let mut s = format!("{key}:\n  ros__parameters:\n");
    let mut group = "";
    for (name, unit, description, value) in params {
        let (g, field) = name.split_once('.').unwrap_or(("", name));
        let indent = if g.is_empty() { "    " } else { "      " };
        if g != group && !g.is_empty() {
            s.push_str(&format!("    {g}:\n"));
        }
        group = g;
        let value = yaml_scalar(&value);
        let unit = if unit == "-" {
            String::new()
        } else {
            format!(" [{unit}]")
        };
        s.push_str(&format!(
            "{indent}{field}: {value}  #{unit} {}\n",
            description.trim()
        ));
    }
    s
}
