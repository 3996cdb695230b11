//! The six ROS 2 parameter services (`rcl_interfaces`), served by the node itself so that
//! `ros2 param describe` and `rclpy.parameter_client` get full descriptors from the parameter
//! table: description with unit, type, range where the rule has one, `read_only` for what
//! cannot change while running, and the rules between parameters as `additional_constraints`.
//! (ros2-client's own services answer "description missing, not implemented".)
//!
//! | service (under the node's name) | type |
//! |---|---|
//! | `~/list_parameters` | `rcl_interfaces/srv/ListParameters` |
//! | `~/get_parameters` | `rcl_interfaces/srv/GetParameters` |
//! | `~/get_parameter_types` | `rcl_interfaces/srv/GetParameterTypes` |
//! | `~/set_parameters` | `rcl_interfaces/srv/SetParameters` |
//! | `~/set_parameters_atomically` | `rcl_interfaces/srv/SetParametersAtomically` |
//! | `~/describe_parameters` | `rcl_interfaces/srv/DescribeParameters` |
//!
//! Requests reach the node's main loop, which owns the parameters; a set goes through
//! ros2-client's `Node::set_parameter`, so the node's validator and set action run and
//! `/parameter_events` is published, as for any ROS 2 node.

use super::{check_parameter_set, check_ros_type};
use crate::config::{Param, ParamInfo, ParameterSet, Rule};
use crate::settings::Configuration;
use ros2_client::ParameterValue;
use ros2_client::parameters::raw::{
    self, FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType, SetParametersResult,
};
use ros2_client::rcl_interfaces::{
    DescribeParametersRequest, DescribeParametersResponse, GetParameterTypesRequest,
    GetParameterTypesResponse, GetParametersRequest, GetParametersResponse, ListParametersRequest,
    ListParametersResponse, ListParametersResult, SetParametersAtomicallyResponse,
    SetParametersRequest, SetParametersResponse,
};
use tokio::sync::oneshot;

/// Most names or parameters one request may carry; a longer one is refused with the reason
/// (its reply would be larger than a reader may be able to take).
pub const MAX_NAMES_PER_REQUEST: usize = 1000;

/// A parameter-service request, with where its answer goes.
#[derive(Debug)]
pub enum ParameterRequest {
    /// `list_parameters`.
    List(
        ListParametersRequest,
        oneshot::Sender<ListParametersResponse>,
    ),
    /// `get_parameters`.
    Get(GetParametersRequest, oneshot::Sender<GetParametersResponse>),
    /// `get_parameter_types`.
    Types(
        GetParameterTypesRequest,
        oneshot::Sender<GetParameterTypesResponse>,
    ),
    /// `set_parameters`.
    Set(SetParametersRequest, oneshot::Sender<SetParametersResponse>),
    /// `set_parameters_atomically`.
    SetAtomically(
        SetParametersRequest,
        oneshot::Sender<SetParametersAtomicallyResponse>,
    ),
    /// `describe_parameters`.
    Describe(
        DescribeParametersRequest,
        oneshot::Sender<DescribeParametersResponse>,
    ),
}

/// What the parameter services need of the node: its current values and a way to set one
/// (ros2-client's `Node::set_parameter`, which validates, applies and publishes the event).
pub trait ParameterHost {
    /// The value of `name`, if it is a parameter of the node.
    fn value(&self, name: &str) -> Option<ParameterValue>;
    /// Every parameter name of the node.
    fn names(&self) -> Vec<String>;
    /// The node's parameters now.
    fn parameters(&self) -> Configuration;
    /// Sets `name`; the reason if refused.
    fn set(&self, name: &str, value: ParameterValue) -> Result<(), String>;
}

/// Answers `request` (a dropped answer channel only means the client's server task is gone).
pub fn handle(host: &dyn ParameterHost, request: ParameterRequest) {
    match request {
        ParameterRequest::List(r, tx) => {
            let _ = tx.send(ListParametersResponse {
                result: list(&host.names(), &r.prefixes, r.depth),
            });
        }
        ParameterRequest::Get(r, tx) => {
            let values = bounded(&r.names)
                .iter()
                .map(|n| host.value(n).unwrap_or(ParameterValue::NotSet).into())
                .collect();
            let _ = tx.send(GetParametersResponse { values });
        }
        ParameterRequest::Types(r, tx) => {
            let values = bounded(&r.names)
                .iter()
                .map(|n| {
                    host.value(n)
                        .map(|v| raw::ParameterValue::from(v).ptype)
                        .unwrap_or(ParameterType::NOT_SET)
                })
                .collect();
            let _ = tx.send(GetParameterTypesResponse { values });
        }
        ParameterRequest::Describe(r, tx) => {
            let values = bounded(&r.names)
                .iter()
                .map(|n| describe(n, host.value(n).as_ref()))
                .collect();
            let _ = tx.send(DescribeParametersResponse { values });
        }
        ParameterRequest::Set(r, tx) => {
            let results = if r.parameter.len() > MAX_NAMES_PER_REQUEST {
                // One result per parameter, all the same refusal, would be the oversized reply
                // this limit is there to avoid: one result says why.
                vec![refused(too_many(r.parameter.len()))]
            } else {
                r.parameter
                    .into_iter()
                    .map(|p| match host.set(&p.name, p.value.into()) {
                        Ok(()) => accepted(),
                        Err(reason) => refused(reason),
                    })
                    .collect()
            };
            let _ = tx.send(SetParametersResponse { results });
        }
        ParameterRequest::SetAtomically(r, tx) => {
            let result = set_atomically(host, r);
            let _ = tx.send(SetParametersAtomicallyResponse { result });
        }
    }
}

/// All or nothing: every value is checked against the parameters as the earlier ones leave
/// them, and only if all pass are they set.
fn set_atomically(host: &dyn ParameterHost, r: SetParametersRequest) -> SetParametersResult {
    if r.parameter.len() > MAX_NAMES_PER_REQUEST {
        return refused(too_many(r.parameter.len()));
    }
    let values: Vec<(String, ParameterValue)> = r
        .parameter
        .into_iter()
        .map(|p| (p.name, p.value.into()))
        .collect();
    let mut next = host.parameters();
    for (name, value) in &values {
        match check_ros_type(&next, name, value)
            .and_then(|()| check_parameter_set(&next, name, value))
        {
            Ok(p) => next = p,
            Err(reason) => return refused(reason),
        }
    }
    for (name, value) in values {
        if let Err(reason) = host.set(&name, value) {
            // Checked above against the same parameters: only a concurrent change gets here.
            return refused(format!("{reason} (the parameters before it were set)"));
        }
    }
    accepted()
}

fn bounded(names: &[String]) -> &[String] {
    // Names past the limit get no answer rather than an oversized reply; rclpy and rclcpp
    // check that the reply has one entry per name and report the mismatch.
    &names[..names.len().min(MAX_NAMES_PER_REQUEST)]
}

fn too_many(n: usize) -> String {
    format!("{n} parameters in one request: at most {MAX_NAMES_PER_REQUEST} are allowed")
}

fn accepted() -> SetParametersResult {
    SetParametersResult {
        successful: true,
        reason: String::new(),
    }
}

fn refused(reason: String) -> SetParametersResult {
    SetParametersResult {
        successful: false,
        reason,
    }
}

/// `ListParameters` as rclcpp answers it: with no prefixes, the names with fewer than `depth`
/// dots (0: any number); otherwise the names equal to a prefix or below `prefix.` within
/// `depth` further levels. `prefixes` are the distinct namespaces of the names listed.
pub fn list(names: &[String], prefixes: &[String], depth: u64) -> ListParametersResult {
    let levels = |s: &str| s.matches('.').count() as u64;
    let within = |extra_dots: u64| depth == 0 || extra_dots < depth;
    let mut result = ListParametersResult {
        names: vec![],
        prefixes: vec![],
    };
    for name in names {
        let listed = if prefixes.is_empty() {
            within(levels(name))
        } else {
            prefixes.iter().any(|p| {
                name == p
                    || name
                        .strip_prefix(p.as_str())
                        .and_then(|rest| rest.strip_prefix('.'))
                        .is_some_and(|rest| within(levels(rest) + 1))
            })
        };
        if listed {
            result.names.push(name.clone());
            if let Some((namespace, _)) = name.rsplit_once('.')
                && !result.prefixes.iter().any(|p| p == namespace)
            {
                result.prefixes.push(namespace.to_string());
            }
        }
    }
    result
}

/// The descriptor of `name`: from the parameter table for ours, a plain one for the others
/// the node has (`use_sim_time`), an empty one (type NOT_SET) for names it does not have.
pub fn describe(name: &str, value: Option<&ParameterValue>) -> ParameterDescriptor {
    let ptype = value
        .map(|v| raw::ParameterValue::from(v.clone()).ptype)
        .unwrap_or(ParameterType::NOT_SET);
    match Configuration::spec(name) {
        Some(spec) => descriptor(spec.info()),
        None => ParameterDescriptor {
            name: name.to_string(),
            r#type: ptype,
            description: match value {
                Some(_) if name == "use_sim_time" => {
                    "whether the node's ROS time follows /clock (ROS 2 built-in)".into()
                }
                Some(_) => String::new(),
                None => "no such parameter".into(),
            },
            additional_constraints: String::new(),
            read_only: false,
            dynamic_typing: false,
            floating_point_range: vec![],
            integer_range: vec![],
        },
    }
}

/// A parameter's full descriptor, from its row of the parameter table.
pub fn descriptor(spec: &ParamInfo) -> ParameterDescriptor {
    let r#type = match spec.type_name {
        "double" => ParameterType::DOUBLE,
        "integer" => ParameterType::INTEGER,
        "bool" => ParameterType::BOOL,
        "double_array" => ParameterType::DOUBLE_ARRAY,
        _ => ParameterType::STRING,
    };
    let text = spec.description.trim();
    let description = if spec.unit == "-" {
        text.to_string()
    } else {
        format!("{text} [{}]", spec.unit)
    };
    let mut constraints = Vec::new();
    let (mut floating_point_range, mut integer_range) = (vec![], vec![]);
    match (spec.rule, r#type) {
        (Rule::Positive, ParameterType::DOUBLE) => {
            // A range is closed: > 0 is the smallest positive normal number and up, and
            // said in words as well.
            floating_point_range.push(FloatingPointRange {
                from_value: f64::MIN_POSITIVE,
                to_value: f64::MAX,
                step: 0.0,
            });
            constraints.push("must be finite and > 0".to_string());
        }
        (Rule::NonNegative, ParameterType::DOUBLE) => {
            floating_point_range.push(FloatingPointRange {
                from_value: 0.0,
                to_value: f64::MAX,
                step: 0.0,
            });
            constraints.push("must be finite and >= 0".to_string());
        }
        (Rule::Within(min, max), ParameterType::DOUBLE) => {
            floating_point_range.push(FloatingPointRange {
                from_value: min,
                to_value: max.min(f64::MAX),
                step: 0.0,
            });
            constraints.push(format!("must be {}", spec.rule.allowed()));
        }
        (Rule::PositiveAtMost(max), ParameterType::DOUBLE) => {
            floating_point_range.push(FloatingPointRange {
                from_value: f64::MIN_POSITIVE,
                to_value: max,
                step: 0.0,
            });
            constraints.push(format!("must be {}", spec.rule.allowed()));
        }
        (Rule::Positive, ParameterType::INTEGER) => integer_range.push(IntegerRange {
            from_value: 1,
            to_value: i64::MAX,
            step: 0,
        }),
        (Rule::NonNegative, ParameterType::INTEGER) => integer_range.push(IntegerRange {
            from_value: 0,
            to_value: i64::MAX,
            step: 0,
        }),
        (Rule::IntegerWithin(from_value, to_value), _) => integer_range.push(IntegerRange {
            from_value,
            to_value,
            step: 1,
        }),
        (Rule::IntegerAtLeast(n), _) => integer_range.push(IntegerRange {
            from_value: n,
            to_value: i64::MAX,
            step: 0,
        }),
        (Rule::Text(_), _) => constraints.push(format!("must be {}", spec.rule.allowed())),
        _ => {}
    }
    let between = Configuration::constraints(spec.name);
    if !between.is_empty() {
        constraints.push(between);
    }
    if !spec.live {
        constraints.push(if spec.name == "disc.speed" {
            "fixed while running: command the speed on disc_speed_cmd".to_string()
        } else {
            "fixed while running: set it at start (-p or --params-file)".to_string()
        });
    }
    ParameterDescriptor {
        name: spec.name.to_string(),
        r#type,
        description,
        additional_constraints: constraints.join("; "),
        read_only: !spec.live,
        dynamic_typing: false,
        floating_point_range,
        integer_range,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn list_follows_rclcpp() {
        let all = names(&["a", "b.c", "b.d.e", "use_sim_time"]);
        assert_eq!(list(&all, &[], 0).names, all);
        assert_eq!(list(&all, &[], 1).names, names(&["a", "use_sim_time"]));
        assert_eq!(
            list(&all, &[], 2).names,
            names(&["a", "b.c", "use_sim_time"])
        );
        // As rclcpp counts: the rest after the prefix, ".c", has one dot, not fewer than 1.
        assert!(list(&all, &names(&["b"]), 1).names.is_empty());
        let r = list(&all, &names(&["b"]), 2);
        assert_eq!(r.names, names(&["b.c"]));
        assert_eq!(r.prefixes, names(&["b"]));
        assert_eq!(
            list(&all, &names(&["b"]), 0).names,
            names(&["b.c", "b.d.e"])
        );
    }

    #[test]
    fn descriptors_carry_unit_range_and_read_only() {
        let d = descriptor(Configuration::spec("damper.mass").unwrap().info());
        assert!(d.description.ends_with("[kg]"), "{}", d.description);
        assert!(!d.read_only, "the damper mass may change while running");
        assert_eq!(d.floating_point_range.len(), 1);
        assert!(d.additional_constraints.contains("damper.equivalent_mass"));
        let d = descriptor(Configuration::spec("excitation.amplitude").unwrap().info());
        assert!(!d.read_only, "a live parameter");
        let d = descriptor(Configuration::spec("integration.step").unwrap().info());
        assert!(d.read_only && d.additional_constraints.contains("fixed while running"));
        assert_eq!(d.r#type, ParameterType::DOUBLE);
        let unknown = describe("no.such", None);
        assert_eq!(unknown.r#type, ParameterType::NOT_SET);
        for spec in Configuration::params() {
            let d = descriptor(spec.info());
            assert_eq!(d.name, spec.name);
            assert!(
                !d.description.is_empty(),
                "{} has no description",
                spec.name
            );
            assert_eq!(d.read_only, !spec.live, "{}", spec.name);
        }
    }
}
