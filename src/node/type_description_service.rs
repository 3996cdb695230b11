//! `~/get_type_description` (`type_description_interfaces/srv/GetTypeDescription`), which every
//! Jazzy/Kilted node serves: the description (and, if asked, the `.msg`/`.srv` texts) of any
//! type the node uses, so that a tool that has a topic's type hash but not its package can
//! decode it. Answers come from [`crate::type_hash`]; this module only maps the request.

use super::msg::{self, RosService};
use crate::config::{shown, shown_name};
use crate::type_hash::{
    self, TypeDescription, TypeHashError, node_definition, service_type_description,
};
use serde::{Deserialize, Serialize};

/// `type_description_interfaces/srv/GetTypeDescription` request.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct GetTypeDescriptionRequest {
    /// `pkg/msg/Name` or `pkg/srv/Name`.
    pub type_name: String,
    /// The RIHS01 hash the client has; empty for "any".
    pub type_hash: String,
    /// Whether to send the `.msg`/`.srv` texts as well.
    pub include_type_sources: bool,
}

/// `type_description_interfaces/msg/TypeSource`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TypeSource {
    /// `pkg/msg/Name`.
    pub type_name: String,
    /// `msg` or `srv`.
    pub encoding: String,
    /// The definition's text.
    pub raw_file_contents: String,
}

/// `type_description_interfaces/msg/KeyValue`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct KeyValue {
    /// Key.
    pub key: String,
    /// Value.
    pub value: String,
}

/// `type_description_interfaces/srv/GetTypeDescription` response.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GetTypeDescriptionResponse {
    /// Whether the type was found (and its hash matched).
    pub successful: bool,
    /// Why not.
    pub failure_reason: String,
    /// The description (empty when not successful).
    pub type_description: TypeDescription,
    /// The texts, when asked for.
    pub type_sources: Vec<TypeSource>,
    /// Nothing, for now.
    pub extra_information: Vec<KeyValue>,
}

impl ros2_client::Message for GetTypeDescriptionRequest {}
impl ros2_client::Message for GetTypeDescriptionResponse {}

impl RosService for msg::GetTypeDescription {
    type Request = GetTypeDescriptionRequest;
    type Response = GetTypeDescriptionResponse;
}

/// Service type `pkg/srv/Name` of the node's.
fn service_type(name: &str) -> Option<&'static msg::ServiceType> {
    msg::SERVICE_TYPES
        .iter()
        .find(|s| format!("{}/srv/{}", s.package, s.name) == name)
}

fn refusal(reason: String) -> GetTypeDescriptionResponse {
    GetTypeDescriptionResponse {
        successful: false,
        failure_reason: reason,
        type_description: TypeDescription::default(),
        type_sources: vec![],
        extra_information: vec![],
    }
}

/// The answer to `request`.
pub fn answer(request: &GetTypeDescriptionRequest) -> GetTypeDescriptionResponse {
    let name = request.type_name.as_str();
    let found: Option<(
        Result<TypeDescription, TypeHashError>,
        Result<String, TypeHashError>,
    )> = if name.contains("/srv/") {
        service_type(name).map(|s| {
            (
                service_type_description(s.package, s.name, s.definition),
                Ok(s.hashes.service.to_string()),
            )
        })
    } else if name.contains("/msg/") && node_definition(name).is_some() {
        Some((
            type_hash::type_description(name),
            msg::type_hash(name)
                .map(str::to_string)
                .ok_or_else(|| TypeHashError::UnknownType {
                    name: name.to_string(),
                }),
        ))
    } else {
        None
    };
    let Some((description, hash)) = found else {
        return refusal(format!(
            "type {} is not one this node uses: allowed are the `pkg/msg/Name` and \
             `pkg/srv/Name` types of its topics and services",
            shown(name)
        ));
    };
    let (description, hash) = match (description, hash) {
        (Ok(d), Ok(h)) => (d, h),
        (Err(e), _) | (_, Err(e)) => return refusal(e.to_string()),
    };
    if !request.type_hash.is_empty() && request.type_hash != hash {
        return refusal(format!(
            "type {name} has hash {hash} here, not {}",
            shown_name(&request.type_hash)
        ));
    }
    let type_sources = if request.include_type_sources {
        sources(name, &description)
    } else {
        vec![]
    };
    GetTypeDescriptionResponse {
        successful: true,
        failure_reason: String::new(),
        type_description: description,
        type_sources,
        extra_information: vec![],
    }
}

/// The texts of the type and of every message type it references.
fn sources(name: &str, description: &TypeDescription) -> Vec<TypeSource> {
    let mut out = Vec::new();
    if name.contains("/srv/") {
        if let Some(s) = service_type(name) {
            out.push(TypeSource {
                type_name: name.to_string(),
                encoding: "srv".into(),
                raw_file_contents: s.definition.to_string(),
            });
        }
    } else if let Some(text) = node_definition(name) {
        out.push(TypeSource {
            type_name: name.to_string(),
            encoding: "msg".into(),
            raw_file_contents: text.to_string(),
        });
    }
    for r in &description.referenced_type_descriptions {
        if let Some(text) = node_definition(&r.type_name) {
            out.push(TypeSource {
                type_name: r.type_name.clone(),
                encoding: "msg".into(),
                raw_file_contents: text.to_string(),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ask(name: &str, hash: &str) -> GetTypeDescriptionResponse {
        answer(&GetTypeDescriptionRequest {
            type_name: name.into(),
            type_hash: hash.into(),
            include_type_sources: true,
        })
    }

    #[test]
    fn describes_messages_and_services_of_the_node() {
        let r = ask("blade_dynamics/msg/BladeState", "");
        assert!(r.successful, "{}", r.failure_reason);
        assert_eq!(
            r.type_description.type_description.type_name,
            "blade_dynamics/msg/BladeState"
        );
        assert!(
            r.type_sources
                .iter()
                .any(|s| s.type_name == "std_msgs/msg/Header")
        );
        let h = type_hash::message_type_hash("blade_dynamics/msg/BladeState").unwrap();
        assert!(ask("blade_dynamics/msg/BladeState", &h).successful);
        let r = ask("std_srvs/srv/Trigger", "");
        assert!(r.successful, "{}", r.failure_reason);
        assert_eq!(r.type_sources[0].encoding, "srv");
    }

    #[test]
    fn refuses_unknown_types_and_wrong_hashes_with_a_reason() {
        let r = ask("nav_msgs/msg/Odometry", "");
        assert!(!r.successful && r.failure_reason.contains("allowed"));
        let r = ask("blade_dynamics/msg/BladeState", "RIHS01_00");
        assert!(!r.successful && r.failure_reason.contains("not RIHS01_00"));
        let long = "x".repeat(100_000);
        assert!(ask(&long, "").failure_reason.len() < 400, "the echo is cut");
    }
}
