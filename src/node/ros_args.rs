//! The ROS 2 command line as users type it: `--ros-args` followed by `-p name:=value`,
//! `--params-file FILE`, `-r __ns:=/ns`, `-r __node:=name`, `-r from:=to` (also the long forms
//! `--param`, `--remap`), `--log-level LEVEL` (accepted, applied to the terminal log) and
//! `-e/--enclave ENCLAVE` (the DDS Security enclave, see [`super::security`]).
//! `--` or `--ros-args` ... `--` closes a ROS section; anything outside is the node's own.

use thiserror::Error;

/// What the ROS 2 arguments say.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RosArgs {
    /// `-p name:=value`, in order.
    pub parameters: Vec<(String, String)>,
    /// `--params-file FILE`, in order.
    pub params_files: Vec<String>,
    /// `-r __ns:=/ns`.
    pub namespace: Option<String>,
    /// `-r __node:=name`.
    pub node_name: Option<String>,
    /// `-r from:=to` for topics.
    pub remaps: Vec<(String, String)>,
    /// `--log-level LEVEL`.
    pub log_level: Option<String>,
    /// `-e/--enclave ENCLAVE`.
    pub enclave: Option<String>,
    /// Arguments that are not ROS arguments.
    pub other: Vec<String>,
}

/// A malformed ROS 2 argument.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum RosArgsError {
    /// A flag without its value.
    #[error("`{flag}` needs a value ({expected})")]
    MissingValue {
        /// The flag.
        flag: String,
        /// What should follow.
        expected: &'static str,
    },
    /// A `name:=value` or `from:=to` without `:=`.
    #[error("`{flag} {given}`: expected {expected}")]
    NotAnAssignment {
        /// The flag.
        flag: String,
        /// What was given.
        given: String,
        /// The form required.
        expected: &'static str,
    },
    /// An unknown flag inside `--ros-args`.
    #[error(
        "unknown ROS argument `{0}`; allowed: -p/--param, --params-file, -r/--remap, --log-level, -e/--enclave, --"
    )]
    Unknown(String),
    /// An argument outside `--ros-args` that the node does not have.
    #[error(
        "unknown argument `{0}`; blade_node takes --record-dir DIR, --record BAG and --help, then --ros-args with ROS arguments (see blade_node --help)"
    )]
    NotAnOption(String),
}

impl RosArgs {
    /// Parses the process arguments (without the program name).
    pub fn parse<I: IntoIterator<Item = String>>(args: I) -> Result<Self, RosArgsError> {
        let mut out = RosArgs::default();
        let mut it = args.into_iter();
        let mut in_ros = false;
        while let Some(a) = it.next() {
            if a == "--ros-args" {
                in_ros = true;
                continue;
            }
            if !in_ros {
                out.other.push(a);
                continue;
            }
            let mut value = |expected: &'static str| {
                it.next().ok_or_else(|| RosArgsError::MissingValue {
                    flag: a.clone(),
                    expected,
                })
            };
            match a.as_str() {
                "--" => in_ros = false,
                "-p" | "--param" => {
                    let v = value("name:=value")?;
                    out.parameters.push(split(&a, &v, "name:=value")?);
                }
                "--params-file" => out.params_files.push(value("a YAML file")?),
                "-r" | "--remap" => {
                    let v = value("from:=to")?;
                    let (from, to) = split(&a, &v, "from:=to, __ns:=/namespace or __node:=name")?;
                    match from.as_str() {
                        "__ns" => out.namespace = Some(to),
                        "__node" | "__name" => out.node_name = Some(to),
                        _ => out.remaps.push((from, to)),
                    }
                }
                "--log-level" => out.log_level = Some(value("debug, info, warn, error or fatal")?),
                "-e" | "--enclave" => {
                    out.enclave = Some(value("an enclave, e.g. /blade_dynamics")?)
                }
                other => return Err(RosArgsError::Unknown(other.to_string())),
            }
        }
        Ok(out)
    }

    /// The topic name after remapping: a rule matches the name as written (relative or
    /// absolute) or its fully qualified form in namespace `ns`.
    pub fn remap(&self, name: &str, ns: &str) -> String {
        let fq = if name.starts_with('/') {
            name.to_string()
        } else if ns == "/" {
            format!("/{name}")
        } else {
            format!("{ns}/{name}")
        };
        self.remaps
            .iter()
            .rev()
            .find(|(from, _)| from == name || *from == fq)
            .map(|(_, to)| to.clone())
            .unwrap_or_else(|| name.to_string())
    }
}

fn split(
    flag: &str,
    given: &str,
    expected: &'static str,
) -> Result<(String, String), RosArgsError> {
    match given.split_once(":=") {
        Some((a, b)) if !a.is_empty() => Ok((a.to_string(), b.to_string())),
        _ => Err(RosArgsError::NotAnAssignment {
            flag: flag.to_string(),
            given: given.to_string(),
            expected,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<RosArgs, RosArgsError> {
        RosArgs::parse(s.split_whitespace().map(String::from))
    }

    #[test]
    fn typical_command_lines() {
        let a = parse("--quiet --ros-args -p excitation.amplitude:=600 --params-file cfg.yaml -r __ns:=/disc/blade_00 -r __node:=b0 -r state:=blade_state --log-level warn -e /lab/blades").unwrap();
        assert_eq!(
            a.parameters,
            [("excitation.amplitude".to_string(), "600".to_string())]
        );
        assert_eq!(a.params_files, ["cfg.yaml"]);
        assert_eq!(a.namespace.as_deref(), Some("/disc/blade_00"));
        assert_eq!(a.node_name.as_deref(), Some("b0"));
        assert_eq!(a.remap("state", "/disc/blade_00"), "blade_state");
        assert_eq!(a.remap("stats", "/disc/blade_00"), "stats");
        assert_eq!(a.other, ["--quiet"]);
        assert_eq!(a.enclave.as_deref(), Some("/lab/blades"));
        let b = parse("--ros-args -r /disc/blade_00/disc_speed_cmd:=/disc/speed -- extra").unwrap();
        assert_eq!(b.remap("disc_speed_cmd", "/disc/blade_00"), "/disc/speed");
        assert_eq!(b.other, ["extra"]);
    }

    #[test]
    fn malformed_arguments_say_what_is_expected() {
        assert!(matches!(
            parse("--ros-args -p"),
            Err(RosArgsError::MissingValue { .. })
        ));
        let e = parse("--ros-args -p blade.mass=1").unwrap_err();
        assert!(e.to_string().contains("name:=value"), "{e}");
        assert!(matches!(
            parse("--ros-args --frobnicate"),
            Err(RosArgsError::Unknown(_))
        ));
    }
}
