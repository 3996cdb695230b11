//! The node's configuration: its name, namespace, parameters, recording directory and ROS
//! arguments, and the names it resolves.

use super::*;

/// Everything the node needs to start, from the command line and the environment.
#[derive(Debug, Clone)]
pub struct NodeConfig {
    /// Validated parameters.
    pub parameters: Configuration,
    /// Namespace, e.g. `/` or `/disc/blade_00`.
    pub namespace: String,
    /// Node name.
    pub name: String,
    /// DDS domain.
    pub domain_id: u16,
    /// The ROS arguments (for remapping).
    pub ros_args: RosArgs,
    /// The directory recordings are confined to (`--record-dir`); empty: the working
    /// directory. `record.path` is relative to it.
    pub record_dir: std::path::PathBuf,
    /// DDS Security, as the environment decides ([`security`]).
    pub security: security::Decision,
}

impl NodeConfig {
    /// From the process arguments and the environment (`env` looks up `ROS_DOMAIN_ID` and
    /// the `ROS_SECURITY_*` variables); `read` reads a parameters file.
    pub fn from_args(
        args: Vec<String>,
        env: impl Fn(&str) -> Option<String>,
        read: impl Fn(&str) -> std::io::Result<String>,
    ) -> Result<Self, StartError> {
        let ros_args = RosArgs::parse(args)?;
        if let Some(a) = ros_args.other.first() {
            return Err(ros_args::RosArgsError::NotAnOption(crate::config::shown_name(a)).into());
        }
        let security = security::decide(&env, ros_args.enclave.as_deref())
            .map_err(|e| StartError::Security(e.to_string()))?;
        let domain_env = env("ROS_DOMAIN_ID");
        let namespace = ros_args.namespace.clone().unwrap_or_else(|| "/".into());
        let name = ros_args
            .node_name
            .clone()
            .unwrap_or_else(|| NODE_NAME.into());
        NodeName::new(&namespace, &name).map_err(|e| StartError::Name {
            name: format!("{namespace} {name}"),
            reason: format!("{e:?}"),
        })?;
        let fqn = if namespace == "/" {
            format!("/{name}")
        } else {
            format!("{namespace}/{name}")
        };
        let mut parameters = Configuration::default();
        for file in &ros_args.params_files {
            let text = read(file).map_err(|e| {
                ConfigErrors::from(ConfigError::File {
                    source_name: file.clone(),
                    message: format!("cannot read: {e}"),
                })
            })?;
            parameters = parameters.with_yaml(&text, file, &fqn)?;
        }
        let overrides: Vec<(String, Value)> = ros_args
            .parameters
            .iter()
            .map(|(n, v)| (n.clone(), Value::parse_scalar(v)))
            .collect();
        parameters = parameters.with_values(overrides.iter().map(|(n, v)| (n.as_str(), v)))?;
        parameters.validate_publishing()?;
        let domain_id = match domain_env.as_deref().map(str::trim) {
            None | Some("") => 0,
            Some(s) => s
                .parse::<u16>()
                .ok()
                .filter(|d| *d <= 232)
                .ok_or_else(|| StartError::Domain(s.to_string()))?,
        };
        Ok(Self {
            parameters,
            namespace,
            name,
            domain_id,
            ros_args,
            record_dir: std::path::PathBuf::new(),
            security,
        })
    }
}

impl NodeConfig {
    /// The directory of the node's next recording (`record.path` inside `--record-dir`, or a
    /// stamped name).
    pub fn next_bag_dir(&self) -> std::path::PathBuf {
        services::Controller::next_bag_dir(&self.record_dir, &self.parameters, &self.fqn())
    }

    /// The node's fully qualified name, `/ns/name`.
    pub fn fqn(&self) -> String {
        if self.namespace == "/" {
            format!("/{}", self.name)
        } else {
            format!("{}/{}", self.namespace, self.name)
        }
    }

    /// The absolute name of topic or service `name` after remapping (`/ns/name`).
    pub fn resolve(&self, name: &str) -> String {
        // Resolved here to an absolute name: ros2-client 0.12 turns a relative name in the
        // root namespace into `rt//name`, which no other ROS 2 implementation would match.
        let remapped = self.ros_args.remap(name, &self.namespace);
        if remapped.starts_with('/') {
            remapped
        } else if self.namespace == "/" {
            format!("/{remapped}")
        } else {
            format!("{}/{remapped}", self.namespace)
        }
    }
}
