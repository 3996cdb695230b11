//! The bridge between the node's parameters and ros2-client's: values both ways, the check of
//! a parameter set, the mirror of the owner's parameters into ros2-client's store, and the
//! host the parameter services serve from.

use super::*;

/// A parameter value in ROS 2 form.
pub fn to_ros(v: &Value) -> ParameterValue {
    match v {
        Value::Double(x) => ParameterValue::Double(*x),
        Value::Integer(i) => ParameterValue::Integer(*i),
        Value::Bool(b) => ParameterValue::Boolean(*b),
        Value::String(s) => ParameterValue::String(s.clone()),
        Value::DoubleArray(a) => ParameterValue::DoubleArray(a.clone()),
    }
}

/// A ROS 2 parameter value in our form, if it is of a type we have.
pub fn from_ros(v: &ParameterValue) -> Option<Value> {
    Some(match v {
        ParameterValue::Double(x) => Value::Double(*x),
        ParameterValue::Integer(i) => Value::Integer(*i),
        ParameterValue::Boolean(b) => Value::Bool(*b),
        ParameterValue::String(s) => Value::String(s.clone()),
        ParameterValue::DoubleArray(a) => Value::DoubleArray(a.clone()),
        _ => return None,
    })
}

/// Refuses a set that would change a declared parameter's ROS type, as rclcpp and rclpy do
/// (an integer for a double: give 50.0, not 50); what the parameter services check first.
pub(crate) fn check_ros_type(
    current: &Configuration,
    name: &str,
    value: &ParameterValue,
) -> Result<(), String> {
    let Some(spec) = Configuration::spec(name) else {
        return Ok(());
    };
    let declared = to_ros(&spec.value_in(current));
    if std::mem::discriminant(value) == std::mem::discriminant(&declared) {
        return Ok(());
    }
    Err(format!(
        "parameter `{name}` is a {}: a set keeps a parameter's type, so {} is refused{}",
        spec.type_name,
        crate::config::cut(format!("{value:?}"), crate::config::SHOWN_CHARS),
        match (&declared, value) {
            (ParameterValue::Double(_), ParameterValue::Integer(i)) => {
                format!(" (write it with a decimal point: {i}.0)")
            }
            _ => String::new(),
        }
    ))
}

/// Checks a parameter set coming from a ROS 2 client against the current parameters:
/// the new parameter set, or the reason for refusing it.
pub fn check_parameter_set(
    current: &Configuration,
    name: &str,
    value: &ParameterValue,
) -> Result<Configuration, String> {
    let spec = Configuration::spec(name).ok_or_else(|| {
        ConfigError::UnknownParameter {
            name: name.into(),
            suggestion: Configuration::suggest(name),
        }
        .to_string()
    })?;
    let v = from_ros(value).ok_or_else(|| {
        format!(
            "parameter `{name}` takes a {}, not {}",
            spec.type_name,
            crate::config::cut(format!("{value:?}"), crate::config::SHOWN_CHARS)
        )
    })?;
    // Setting a value to what it is changes nothing (and is how declaration looks).
    if spec.value_in(current) == v {
        return Ok(current.clone());
    }
    if !spec.live {
        return Err(ConfigError::ReadOnly {
            name: name.into(),
            hint: if name == "disc.speed" {
                "to change the speed while running, publish the target on disc_speed_cmd (std_msgs/Float64, rad/s)"
            } else {
                "set it at start with -p name:=value or --params-file"
            },
        }
        .to_string());
    }
    let next = current
        .with_values([(name, &v)])
        .map_err(|e| e.to_string())?;
    next.validate_publishing().map_err(|e| e.to_string())?;
    Ok(next)
}

/// Brings ros2-client's parameter store (and through it `/parameter_events`) in line with the
/// owner's parameters: the one direction in which they flow.
pub(super) fn sync_parameters(node: &Node, owner: &ParameterOwner) {
    let current = owner.current();
    for spec in Configuration::params() {
        let v = to_ros(&spec.value_in(&current));
        if node.get_parameter(spec.name).as_ref() != Some(&v) {
            let _ = node.set_parameter(spec.name, v);
        }
    }
}

/// The node's parameters as the parameter services see them: ours from the owner, others
/// (`use_sim_time`) from ros2-client's store. A set of ours is checked and applied by the
/// owner (with its effects: the simulation thread's copy, a recording started or stopped),
/// then mirrored into ros2-client's store.
pub(super) struct NodeParameters<'a> {
    pub(super) node: &'a Node,
    pub(super) owner: &'a ParameterOwner,
    pub(super) commands: &'a runner::CommandSender,
    pub(super) control: &'a tokio::sync::mpsc::Sender<Control>,
    pub(super) log: &'a log::Log,
    pub(super) fqn: &'a str,
    pub(super) record_dir: &'a std::path::Path,
}

impl NodeParameters<'_> {
    /// Sets one of ours: validated against the current set, a recording to start checked
    /// for its directory, the change handed to the simulation thread, then stored.
    pub(super) fn set_ours(&self, name: &str, value: &ParameterValue) -> Result<(), String> {
        self.owner.update(|current| {
            check_ros_type(current, name, value)?;
            let next = check_parameter_set(current, name, value)?;
            if next == *current {
                return Ok(());
            }
            if next.settings.record.enabled != current.settings.record.enabled {
                if next.settings.record.enabled {
                    let dir = services::Controller::next_bag_dir(self.record_dir, &next, self.fqn);
                    if dir.exists() {
                        return Err(format!(
                            "record.path {} exists already: set record.path to a new directory first",
                            dir.display()
                        ));
                    }
                }
                self.control
                    .try_send(if next.settings.record.enabled {
                        Control::StartRecording(None)
                    } else {
                        Control::StopRecording(None)
                    })
                    .map_err(|_| "the node is busy (its control queue is full): try again")?;
            }
            self.commands
                .send(Command::Parameters(Box::new(next.clone())))
                .map_err(|e| e.to_string())?;
            *current = next;
            self.log.send(false, format!("parameter {name} set to {value:?}"));
            Ok(())
        })?;
        sync_parameters(self.node, self.owner);
        Ok(())
    }
}

impl parameter_services::ParameterHost for NodeParameters<'_> {
    fn value(&self, name: &str) -> Option<ParameterValue> {
        match Configuration::spec(name) {
            Some(spec) => Some(to_ros(&spec.value_in(&self.owner.lock()))),
            None => self.node.get_parameter(name),
        }
    }
    fn names(&self) -> Vec<String> {
        self.node.list_parameters()
    }
    fn parameters(&self) -> Configuration {
        self.owner.current()
    }
    fn set(&self, name: &str, value: ParameterValue) -> Result<(), String> {
        if self.owner.lock().settings.control.read_only {
            return Err(
                "the node is read-only (control.read_only, fixed at start): no parameter can be set"
                    .into(),
            );
        }
        if Configuration::spec(name).is_some() {
            self.set_ours(name, &value)
        } else if self.node.has_parameter(name) {
            // ros2-client's own (`use_sim_time`), which it checks itself.
            self.node.set_parameter(name, value)
        } else {
            // Undeclared: say what is wrong and what is allowed.
            check_parameter_set(&self.owner.current(), name, &value).map(|_| ())
        }
    }
}
