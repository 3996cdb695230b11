//! ROS 2 type hashes (RIHS01, REP 2011) and type descriptions of the node's message and
//! service types, computed from their `.msg` and `.srv` text in [`crate::msg`] the way
//! `rosidl_generator_type_description` computes them at build time.
//!
//! A ROS 2 endpoint announces the hash of its type in its DDS USER_DATA
//! (`typehash=RIHS01_<hex>;`), and `type_description_interfaces/srv/GetTypeDescription`
//! answers with the description the hash was taken of. Both come from here; nothing in this
//! module touches DDS.
//!
//! The algorithm, as in rosidl: each type becomes an individual description (its fields, not
//! its constants; an empty structure gets rosidl's `uint8 structure_needs_at_least_one_member`);
//! a type's full description is its own and, sorted by name, those of every type it uses,
//! directly or not; the hash is `RIHS01_` and the SHA-256 of that description written as Python's
//! `json.dumps(..., separators=(", ", ": "))` with every `default_value` removed.
//!
//! A service `pkg/srv/Name` is four types: `Name_Request` and `Name_Response` (the two halves
//! of the `.srv` text), `Name_Event` (`service_msgs/ServiceEventInfo info`, `Name_Request[<=1]
//! request`, `Name_Response[<=1] response`) and the service itself (`request_message`,
//! `response_message`, `event_message`).
//!
//! Which hash a service's DDS endpoints announce: rmw_fastrtps_cpp (since Iron, ros2/rmw_fastrtps
//! #680; the same in 9.x, Kilted) creates the server's `rq/<service>Request` reader and the
//! client's writer with `type_supports->request_typesupport->get_type_hash_func(...)`, and the
//! `rr/<service>Reply` topic's writer and reader with `response_typesupport`'s, and
//! rmw_cyclonedds_cpp does the same: the request topic carries the hash of
//! `pkg/srv/Name_Request`, the reply topic that of `pkg/srv/Name_Response`
//! ([`ServiceHashes::request`](crate::msg::ServiceHashes::request) and
//! [`ServiceHashes::response`](crate::msg::ServiceHashes::response)), which `build.rs` computes
//! with this module for every service. The hash of the service type itself
//! ([`ServiceHashes::service`](crate::msg::ServiceHashes::service), the service type support's own
//! `get_type_hash_func`) is in no DDS USER_DATA: rcl registers it in the node's type cache
//! (`rcl_service_init`), so it is the hash `GetTypeDescription` is asked with for a service, and
//! rmw_zenoh_cpp (no DDS) puts it in a service's liveliness token.

use crate::msg::all_definitions;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write;
use thiserror::Error;

/// The prefix of a version 1 ROS Interface Hashing Standard hash (REP 2011).
pub const RIHS01_PREFIX: &str = "RIHS01_";

/// `service_msgs/ServiceEventInfo` (ROS 2 Jazzy and later; comments left out): the `info` of
/// every service's `_Event` message, which is part of every service's description.
const SERVICE_EVENT_INFO: (&str, &str) = (
    "service_msgs/ServiceEventInfo",
    "uint8 REQUEST_SENT = 0\nuint8 REQUEST_RECEIVED = 1\nuint8 RESPONSE_SENT = 2\n\
     uint8 RESPONSE_RECEIVED = 3\nuint8 event_type\nbuiltin_interfaces/Time stamp\n\
     char[16] client_gid\nint64 sequence_number\n",
);

/// The field rosidl gives a structure that has none (`rosidl_parser`'s
/// `EMPTY_STRUCTURE_REQUIRED_MEMBER_NAME`).
const EMPTY_STRUCTURE_MEMBER: &str = "structure_needs_at_least_one_member";

/// Why a type hash or description could not be computed.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum TypeHashError {
    /// A message type name that is not one.
    #[error("type name {name:?}: allowed are `pkg/Name` and `pkg/msg/Name`")]
    BadName {
        /// The name given.
        name: String,
    },
    /// A type used or asked for that has no definition here.
    #[error(
        "no definition of {name}: known are the types of msg::all_definitions() and service_msgs/msg/ServiceEventInfo"
    )]
    UnknownType {
        /// `pkg/msg/Name`.
        name: String,
    },
    /// A line of a definition that rosidl would refuse.
    #[error("{type_name}, line {line} `{text}`: {reason}")]
    Definition {
        /// The type being read, `pkg/msg/Name` or `pkg/srv/Name_Request`.
        type_name: String,
        /// Line number in the `.msg` or `.srv` text, from 1.
        line: usize,
        /// The line.
        text: String,
        /// What is wrong, and what is allowed.
        reason: String,
    },
    /// A `.srv` text without exactly one `---` line.
    #[error(
        "{type_name}: a service definition needs exactly one `---` line between request and response, found {separators}"
    )]
    Separator {
        /// `pkg/srv/Name`.
        type_name: String,
        /// How many `---` lines there are.
        separators: usize,
    },
    /// A default value that is not one of its field's type, or whose rosidl rendering this
    /// module does not reproduce (only for [`type_description`]; hashes leave defaults out).
    #[error("{type_name}: field `{field}` has default `{value}`: {reason}")]
    DefaultValue {
        /// The type.
        type_name: String,
        /// The field.
        field: String,
        /// The default as written.
        value: String,
        /// What is wrong, and what is allowed.
        reason: String,
    },
}

/// `type_description_interfaces/msg/FieldType`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct FieldType {
    /// One of `FieldType.FIELD_TYPE_*`: the element type, plus 48 for an array, 96 for a
    /// bounded sequence, 144 for an unbounded sequence.
    pub type_id: u8,
    /// Array size or sequence bound; 0 for neither and for an unbounded sequence.
    pub capacity: u64,
    /// Bound of a bounded string (or of each bounded string in a collection); else 0.
    pub string_capacity: u64,
    /// `pkg/msg/Name` of a nested type; else empty.
    pub nested_type_name: String,
}

/// `type_description_interfaces/msg/Field`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Field {
    /// Field name.
    pub name: String,
    /// Field type.
    #[serde(rename = "type")]
    pub field_type: FieldType,
    /// The default as rosidl writes it (Python's `str` of the value), or empty.
    pub default_value: String,
}

/// `type_description_interfaces/msg/IndividualTypeDescription`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct IndividualTypeDescription {
    /// `pkg/msg/Name`, `pkg/srv/Name`, `pkg/srv/Name_Request`, ...
    pub type_name: String,
    /// Fields in order.
    pub fields: Vec<Field>,
}

/// `type_description_interfaces/msg/TypeDescription`: the `type_description_msg` of
/// rosidl's generated `<Name>.json`.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TypeDescription {
    /// The type.
    pub type_description: IndividualTypeDescription,
    /// Every type it uses, directly or not, sorted by name.
    pub referenced_type_descriptions: Vec<IndividualTypeDescription>,
}

/// The hashes of a service type and of its messages, each `RIHS01_<64 hex digits>`, as
/// `build.rs` computes them for [`ServiceHashes`](crate::msg::ServiceHashes).
#[cfg_attr(not(test), allow(dead_code))]
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct ServiceTypeHashes {
    /// `pkg/srv/Name`.
    pub(crate) service: String,
    /// `pkg/srv/Name_Request`.
    pub(crate) request: String,
    /// `pkg/srv/Name_Response`.
    pub(crate) response: String,
    /// `pkg/srv/Name_Event`.
    pub(crate) event: String,
}

/// The type hash of message `pkg/Name` or `pkg/msg/Name` from the node's definitions
/// ([`all_definitions`]).
pub fn message_type_hash(name: &str) -> Result<String, TypeHashError> {
    let (types, type_name) = Interfaces::for_message(name, &project_definition)?;
    Ok(types.hash(&type_name))
}

/// The full type description of message `pkg/Name` or `pkg/msg/Name`, with default values as
/// rosidl writes them.
pub fn type_description(name: &str) -> Result<TypeDescription, TypeHashError> {
    let (types, type_name) = Interfaces::for_message(name, &project_definition)?;
    types.description(&type_name)
}

/// The full type description of service `package/srv/name` of `.srv` text `text` (its
/// request, response and event messages are among the referenced types).
pub fn service_type_description(
    package: &str,
    name: &str,
    text: &str,
) -> Result<TypeDescription, TypeHashError> {
    let types = Interfaces::for_service(package, name, text, &project_definition)?;
    types.description(&format!("{package}/srv/{name}"))
}

/// A message as code is generated from it: `build.rs` writes the structs of `crate::msg` from
/// these, with the same parse as their type hashes. (The crate itself uses them in tests only.)
#[cfg_attr(not(test), allow(dead_code))]
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MessageCode {
    /// Package.
    pub(crate) package: String,
    /// Message name.
    pub(crate) name: String,
    /// The comment block its `.msg` text starts with.
    pub(crate) comment: String,
    /// Fields in order.
    pub(crate) fields: Vec<FieldCode>,
    /// Constants in order.
    pub(crate) constants: Vec<ConstantCode>,
    /// RIHS01 type hash.
    pub(crate) hash: String,
}

/// A field of a [`MessageCode`].
#[cfg_attr(not(test), allow(dead_code))]
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FieldCode {
    /// Field name.
    pub(crate) name: String,
    /// Its Rust type (`f64`, `Vec<u8>`, `[u8; 16]`, `Header`).
    pub(crate) rust_type: String,
    /// The message it holds (`pkg/Name`), if it holds one.
    pub(crate) nested: Option<String>,
    /// Whether the Rust type is `Copy` but for what nested messages it holds.
    pub(crate) copy: bool,
    /// Its comment in the `.msg` text.
    pub(crate) comment: String,
}

/// A constant of a [`MessageCode`].
#[cfg_attr(not(test), allow(dead_code))]
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ConstantCode {
    /// Name.
    pub(crate) name: String,
    /// Rust type (`u8`, `&'static str`).
    pub(crate) rust_type: String,
    /// Rust literal.
    pub(crate) value: String,
    /// Its comment in the `.msg` text.
    pub(crate) comment: String,
}

/// Message `pkg/Name` (or `pkg/msg/Name`) of the node's definitions as code is generated from
/// it.
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) fn message_code(name: &str) -> Result<MessageCode, TypeHashError> {
    let (types, type_name) = Interfaces::for_message(name, &project_definition)?;
    let (package, short) = type_name
        .split_once("/msg/")
        .map(|(p, n)| (p.to_string(), n.to_string()))
        .unwrap_or_default();
    types.code(&type_name, package, short)
}

/// A service as code is generated from it: its request and response messages (named
/// `NameRequest` and `NameResponse`, as rosidl's `Name_Request` and `Name_Response`) and the
/// hashes of its four types.
#[cfg_attr(not(test), allow(dead_code))]
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ServiceCode {
    /// The request's fields and constants.
    pub(crate) request: MessageCode,
    /// The response's.
    pub(crate) response: MessageCode,
    /// The hashes of the service and of its request, response and event messages.
    pub(crate) hashes: ServiceTypeHashes,
}

/// Service `package/srv/name` of `.srv` text `text` as code is generated from it.
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) fn service_code(
    package: &str,
    name: &str,
    text: &str,
) -> Result<ServiceCode, TypeHashError> {
    let types = Interfaces::for_service(package, name, text, &project_definition)?;
    let service = format!("{package}/srv/{name}");
    Ok(ServiceCode {
        request: types.code(
            &format!("{service}_Request"),
            package.to_string(),
            format!("{name}Request"),
        )?,
        response: types.code(
            &format!("{service}_Response"),
            package.to_string(),
            format!("{name}Response"),
        )?,
        hashes: types.service_hashes(package, name),
    })
}

impl Interfaces {
    /// The hashes of service `package/srv/name`, which these interfaces hold.
    fn service_hashes(&self, package: &str, name: &str) -> ServiceTypeHashes {
        let name = format!("{package}/srv/{name}");
        ServiceTypeHashes {
            service: self.hash(&name),
            request: self.hash(&format!("{name}_Request")),
            response: self.hash(&format!("{name}_Response")),
            event: self.hash(&format!("{name}_Event")),
        }
    }

    /// Type `type_name` (`pkg/msg/Name`, `pkg/srv/Name_Request`), which these interfaces hold,
    /// as code is generated from it, its struct named `name` of `package`.
    fn code(
        &self,
        type_name: &str,
        package: String,
        name: String,
    ) -> Result<MessageCode, TypeHashError> {
        let type_name = type_name.to_string();
        let interface = self
            .types
            .get(&type_name)
            .ok_or_else(|| TypeHashError::UnknownType {
                name: type_name.clone(),
            })?;
        let rust_element = |e: &Element| -> String {
            match e {
                Element::Primitive(p, _) => match *p {
                    "bool" => "bool",
                    "byte" | "char" | "uint8" => "u8",
                    "float32" => "f32",
                    "float64" => "f64",
                    "int8" => "i8",
                    "int16" => "i16",
                    "uint16" => "u16",
                    "int32" => "i32",
                    "uint32" => "u32",
                    "int64" => "i64",
                    "uint64" => "u64",
                    _ => "String",
                }
                .to_string(),
                Element::BoundedString { .. } => "String".into(),
                Element::Nested(n) => crate::msg::rust_name(&n.replace("/msg/", "/")),
            }
        };
        let fields = interface
            .members
            .iter()
            .map(|m| {
                let element = rust_element(&m.element);
                let element_copy = match &m.element {
                    Element::Primitive(p, _) => !matches!(*p, "string" | "wstring"),
                    Element::BoundedString { .. } => false,
                    Element::Nested(_) => true,
                };
                let (rust_type, copy) = match m.collection {
                    Collection::Single => (element, element_copy),
                    Collection::Array(n) => (format!("[{element}; {n}]"), element_copy),
                    Collection::BoundedSequence(_) | Collection::UnboundedSequence => {
                        (format!("Vec<{element}>"), false)
                    }
                };
                FieldCode {
                    name: m.name.clone(),
                    rust_type,
                    nested: m.nested_type_name().map(|n| n.replace("/msg/", "/")),
                    copy,
                    comment: m.comment.clone(),
                }
            })
            .collect();
        let constants = interface
            .constants
            .iter()
            .map(|c| {
                let error = |reason: &str| TypeHashError::DefaultValue {
                    type_name: type_name.clone(),
                    field: c.name.clone(),
                    value: c.value.clone(),
                    reason: reason.into(),
                };
                let (element, collection) =
                    parse_type(&c.type_string, &package).map_err(|r| error(&r))?;
                if collection != Collection::Single {
                    return Err(error("a constant is of a primitive type, not a collection"));
                }
                let (rust_type, value) = match &element {
                    Element::Primitive("string" | "wstring", _) | Element::BoundedString { .. } => {
                        let text = c.value.trim_matches(|q| q == '"' || q == '\'');
                        ("&'static str".to_string(), format!("{text:?}"))
                    }
                    Element::Primitive("bool", _) => (
                        "bool".into(),
                        match c.value.to_ascii_lowercase().as_str() {
                            "true" | "1" => "true".into(),
                            "false" | "0" => "false".into(),
                            _ => return Err(error("a bool constant is true or false")),
                        },
                    ),
                    Element::Primitive("float32" | "float64", _) => {
                        let x: f64 = c.value.parse().map_err(|_| error("not a number"))?;
                        (rust_element(&element), format!("{x:?}"))
                    }
                    Element::Primitive(p, _) => {
                        let x = python_int(&c.value).ok_or_else(|| error("not an integer"))?;
                        let (lo, hi) = integer_range(p);
                        if x < lo || x > hi {
                            return Err(error(&format!("out of the range of {p}, {lo} to {hi}")));
                        }
                        (rust_element(&element), x.to_string())
                    }
                    Element::Nested(_) => {
                        return Err(error("a constant is of a primitive type"));
                    }
                };
                Ok(ConstantCode {
                    name: c.name.clone(),
                    rust_type,
                    value,
                    comment: c.comment.clone(),
                })
            })
            .collect::<Result<_, _>>()?;
        Ok(MessageCode {
            package,
            name,
            comment: interface.comment.clone(),
            fields,
            constants,
            hash: self.hash(&type_name),
        })
    }
}

/// The `.msg` text of `pkg/Name`, as far as this module is concerned.
type Lookup<'a> = &'a dyn Fn(&str) -> Option<String>;

/// The `.msg` text of `pkg/Name` (or `pkg/msg/Name`) among the node's definitions:
/// [`all_definitions`] and `service_msgs/ServiceEventInfo`.
pub fn node_definition(name: &str) -> Option<&'static str> {
    let name = name.replace("/msg/", "/");
    all_definitions()
        .chain(std::iter::once(&SERVICE_EVENT_INFO))
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}

fn project_definition(name: &str) -> Option<String> {
    node_definition(name).map(str::to_string)
}

/// The element type of a field.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Element {
    /// A `.msg` primitive: its name and `FIELD_TYPE_*` id.
    Primitive(&'static str, u8),
    /// `string<=N` or `wstring<=N`.
    BoundedString { wide: bool, bound: u64 },
    /// `pkg/msg/Name`.
    Nested(String),
}

/// The `.msg` primitive types and their `FIELD_TYPE_*` ids, after rosidl_adapter's mapping to
/// IDL (`char` is `uint8`, `byte` is `octet`).
const PRIMITIVES: &[(&str, u8)] = &[
    ("bool", 15),
    ("byte", 16),
    ("char", 3),
    ("float32", 10),
    ("float64", 11),
    ("int8", 2),
    ("uint8", 3),
    ("int16", 4),
    ("uint16", 5),
    ("int32", 6),
    ("uint32", 7),
    ("int64", 8),
    ("uint64", 9),
    ("string", 17),
    ("wstring", 18),
];

/// How a field holds its elements.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Collection {
    /// One element.
    Single,
    /// `T[N]`.
    Array(u64),
    /// `T[<=N]`.
    BoundedSequence(u64),
    /// `T[]`.
    UnboundedSequence,
}

/// A field of a parsed definition.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Member {
    name: String,
    element: Element,
    collection: Collection,
    /// The default as written in the `.msg` text.
    default: Option<String>,
    /// Its comment in the `.msg` text (after it on its line, and on indented comment lines
    /// right below); not part of a description.
    comment: String,
}

impl Member {
    fn nested(name: &str, type_name: &str, collection: Collection) -> Self {
        Self {
            name: name.into(),
            element: Element::Nested(type_name.into()),
            collection,
            default: None,
            comment: String::new(),
        }
    }

    fn field_type(&self) -> FieldType {
        let element_id = match &self.element {
            Element::Primitive(_, id) => *id,
            Element::BoundedString { wide: false, .. } => 21,
            Element::BoundedString { wide: true, .. } => 22,
            Element::Nested(_) => 1,
        };
        let (offset, capacity) = match self.collection {
            Collection::Single => (0, 0),
            Collection::Array(n) => (48, n),
            Collection::BoundedSequence(n) => (96, n),
            Collection::UnboundedSequence => (144, 0),
        };
        FieldType {
            type_id: element_id + offset,
            capacity,
            string_capacity: match self.element {
                Element::BoundedString { bound, .. } => bound,
                _ => 0,
            },
            nested_type_name: self.nested_type_name().unwrap_or_default().to_string(),
        }
    }

    fn nested_type_name(&self) -> Option<&str> {
        match &self.element {
            Element::Nested(name) => Some(name),
            _ => None,
        }
    }
}

/// A constant of a `.msg` text (`uint8 STICK=0`): not part of a type description, but of the
/// generated code.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Constant {
    type_string: String,
    name: String,
    value: String,
    comment: String,
}

/// One type's fields: an individual type description before default values are rendered.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Interface {
    type_name: String,
    members: Vec<Member>,
    /// The comment block the text starts with.
    comment: String,
    constants: Vec<Constant>,
}

impl Interface {
    fn nested_type_names(&self) -> impl Iterator<Item = &str> {
        self.members.iter().filter_map(Member::nested_type_name)
    }
}

/// A type and every type it uses, by type name.
#[derive(Debug, Default)]
struct Interfaces {
    types: BTreeMap<String, Interface>,
}

impl Interfaces {
    /// Message `pkg/Name` or `pkg/msg/Name` and the types it uses; with its `pkg/msg/Name`.
    fn for_message(name: &str, lookup: Lookup) -> Result<(Self, String), TypeHashError> {
        let type_name = message_type_name(name)?;
        let mut types = Self::default();
        types.add_used(vec![type_name.clone()], lookup)?;
        Ok((types, type_name))
    }

    /// Service `package/srv/name` of `.srv` text `text`, its four types and the types they use.
    fn for_service(
        package: &str,
        name: &str,
        text: &str,
        lookup: Lookup,
    ) -> Result<Self, TypeHashError> {
        let service = format!("{package}/srv/{name}");
        let lines: Vec<&str> = text.lines().collect();
        let separators: Vec<usize> = (0..lines.len()).filter(|&i| lines[i] == "---").collect();
        let [separator] = separators[..] else {
            return Err(TypeHashError::Separator {
                type_name: service,
                separators: separators.len(),
            });
        };
        let request = format!("{service}_Request");
        let response = format!("{service}_Response");
        let event = format!("{service}_Event");
        let mut types = Self::default();
        for interface in [
            parse_message(&request, package, &lines[..separator], 1)?,
            parse_message(&response, package, &lines[separator + 1..], separator + 2)?,
            Interface {
                type_name: event.clone(),
                members: vec![
                    Member::nested(
                        "info",
                        "service_msgs/msg/ServiceEventInfo",
                        Collection::Single,
                    ),
                    Member::nested("request", &request, Collection::BoundedSequence(1)),
                    Member::nested("response", &response, Collection::BoundedSequence(1)),
                ],
                comment: String::new(),
                constants: Vec::new(),
            },
            Interface {
                type_name: service.clone(),
                members: vec![
                    Member::nested("request_message", &request, Collection::Single),
                    Member::nested("response_message", &response, Collection::Single),
                    Member::nested("event_message", &event, Collection::Single),
                ],
                comment: String::new(),
                constants: Vec::new(),
            },
        ] {
            types.types.insert(interface.type_name.clone(), interface);
        }
        let used = types
            .types
            .values()
            .flat_map(Interface::nested_type_names)
            .map(String::from)
            .collect();
        types.add_used(used, lookup)?;
        Ok(types)
    }

    /// Adds messages `pending` (`pkg/msg/Name`) and every type they use that is not here yet.
    fn add_used(&mut self, mut pending: Vec<String>, lookup: Lookup) -> Result<(), TypeHashError> {
        while let Some(type_name) = pending.pop() {
            if self.types.contains_key(&type_name) {
                continue;
            }
            let unknown = || TypeHashError::UnknownType {
                name: type_name.clone(),
            };
            let (package, name) = type_name.split_once("/msg/").ok_or_else(unknown)?;
            let text = lookup(&format!("{package}/{name}")).ok_or_else(unknown)?;
            let lines: Vec<&str> = text.lines().collect();
            let interface = parse_message(&type_name, package, &lines, 1)?;
            pending.extend(interface.nested_type_names().map(String::from));
            self.types.insert(type_name, interface);
        }
        Ok(())
    }

    /// `type_name` and, sorted by name, every type it uses directly or not.
    fn closure(&self, type_name: &str) -> (&Interface, Vec<&Interface>) {
        let top = &self.types[type_name];
        let mut used = BTreeSet::new();
        let mut pending: Vec<&str> = top.nested_type_names().collect();
        while let Some(name) = pending.pop() {
            if used.insert(name) {
                pending.extend(self.types[name].nested_type_names());
            }
        }
        (top, used.into_iter().map(|n| &self.types[n]).collect())
    }

    /// `RIHS01_` and the SHA-256 of `type_name`'s full description without default values.
    fn hash(&self, type_name: &str) -> String {
        let (top, used) = self.closure(type_name);
        let mut json = String::from("{\"type_description\": ");
        write_hashable(&mut json, top);
        json.push_str(", \"referenced_type_descriptions\": [");
        for (i, interface) in used.into_iter().enumerate() {
            if i > 0 {
                json.push_str(", ");
            }
            write_hashable(&mut json, interface);
        }
        json.push_str("]}");
        let digest = Sha256::digest(json.as_bytes());
        let mut hash = String::from(RIHS01_PREFIX);
        for byte in digest {
            let _ = write!(hash, "{byte:02x}");
        }
        hash
    }

    /// `type_name`'s full description, with default values.
    fn description(&self, type_name: &str) -> Result<TypeDescription, TypeHashError> {
        let (top, used) = self.closure(type_name);
        Ok(TypeDescription {
            type_description: individual_description(top)?,
            referenced_type_descriptions: used
                .into_iter()
                .map(individual_description)
                .collect::<Result<_, _>>()?,
        })
    }
}

/// `pkg/msg/Name` of `pkg/Name` or `pkg/msg/Name`.
fn message_type_name(name: &str) -> Result<String, TypeHashError> {
    let parts: Vec<&str> = name.split('/').collect();
    match parts[..] {
        [package, name] | [package, "msg", name]
            if is_valid_package_name(package) && is_valid_message_name(name) =>
        {
            Ok(format!("{package}/msg/{name}"))
        }
        _ => Err(TypeHashError::BadName { name: name.into() }),
    }
}

/// rosidl_adapter's package and field name pattern: `[a-z][a-z0-9_]*`, without `__` and
/// without a trailing `_`.
fn is_valid_package_name(name: &str) -> bool {
    name.starts_with(|c: char| c.is_ascii_lowercase())
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && !name.contains("__")
        && !name.ends_with('_')
}

/// rosidl_adapter's message name pattern: `[A-Z][A-Za-z0-9]*`.
fn is_valid_message_name(name: &str) -> bool {
    name.starts_with(|c: char| c.is_ascii_uppercase())
        && name.chars().all(|c| c.is_ascii_alphanumeric())
}

/// Reads the fields of `.msg` text `lines` (line `first_line` of its file first) as type
/// `type_name` of package `package`, as rosidl_adapter's `parse_message_string` does, with
/// the constants and comments aside (a type description has neither; generated code has both).
fn parse_message(
    type_name: &str,
    package: &str,
    lines: &[&str],
    first_line: usize,
) -> Result<Interface, TypeHashError> {
    let mut members: Vec<Member> = Vec::new();
    let mut constants: Vec<Constant> = Vec::new();
    // The file's leading comment block; a comment block above constants (their group's);
    // whether the line before was a member (1) or a constant (2), for continued comments.
    let (mut leading, mut leading_open) = (Vec::new(), true);
    let mut group = String::new();
    let mut previous = 0;
    for (i, raw) in lines.iter().enumerate() {
        let error = |reason: &str| TypeHashError::Definition {
            type_name: type_name.into(),
            line: first_line + i,
            text: raw.trim().into(),
            reason: reason.into(),
        };
        let line = raw.replace('\t', " ");
        let (code, comment) = match line.split_once('#') {
            Some((code, comment)) => (code.trim(), comment.trim()),
            None => (line.trim(), ""),
        };
        if code.is_empty() {
            if comment.is_empty() {
                leading_open = false;
                group.clear();
                previous = 0;
            } else if previous != 0 && line.starts_with(' ') {
                let last = match previous {
                    1 => members.last_mut().map(|m| &mut m.comment),
                    _ => constants.last_mut().map(|c| &mut c.comment),
                };
                if let Some(last) = last {
                    last.push(' ');
                    last.push_str(comment);
                }
            } else if leading_open {
                leading.push(comment.to_string());
            } else {
                if !group.is_empty() {
                    group.push(' ');
                }
                group.push_str(comment);
                previous = 0;
            }
            continue;
        }
        leading_open = false;
        let Some((type_string, rest)) = code.split_once(' ') else {
            return Err(error(
                "a field is `type name [default]`, a constant `type NAME=value`",
            ));
        };
        let rest = rest.trim_start();
        if let Some((name, value)) = rest.split_once('=') {
            constants.push(Constant {
                type_string: type_string.into(),
                name: name.trim().into(),
                value: value.trim().into(),
                comment: if comment.is_empty() {
                    group.clone()
                } else {
                    comment.into()
                },
            });
            previous = 2;
            continue;
        }
        let (name, default) = match rest.split_once(' ') {
            Some((name, default)) => (name, Some(default.trim_start().to_string())),
            None => (rest, None),
        };
        if !is_valid_field_name(name) {
            return Err(error(
                "a field name is lower case letters, digits and single underscores, starting with a letter and not ending with `_`",
            ));
        }
        let (element, collection) = parse_type(type_string, package).map_err(|r| error(&r))?;
        if default.is_some() && matches!(element, Element::Nested(_)) {
            return Err(error(
                "only a field of a primitive type can have a default value",
            ));
        }
        members.push(Member {
            name: name.into(),
            element,
            collection,
            default,
            comment: comment.into(),
        });
        group.clear();
        previous = 1;
    }
    if members.is_empty() {
        members.push(Member {
            name: EMPTY_STRUCTURE_MEMBER.into(),
            element: Element::Primitive("uint8", 3),
            collection: Collection::Single,
            default: None,
            comment: "Always 0: rosidl gives an empty structure this one member.".into(),
        });
    }
    Ok(Interface {
        type_name: type_name.into(),
        members,
        comment: leading.join("\n"),
        constants,
    })
}

fn is_valid_field_name(name: &str) -> bool {
    is_valid_package_name(name)
}

/// A `.msg` field type: `float64`, `string<=8`, `int8[3]`, `Vector3[<=4]`, `std_msgs/Header[]`;
/// a bare message name is in `package`.
fn parse_type(type_string: &str, package: &str) -> Result<(Element, Collection), String> {
    let positive = |s: &str| {
        s.parse::<u64>()
            .ok()
            .filter(|n| *n > 0)
            .ok_or_else(|| format!("`{s}` in `{type_string}`: a size or bound is an integer > 0"))
    };
    let (base, collection) = match type_string.strip_suffix(']') {
        None => (type_string, Collection::Single),
        Some(inner) => {
            let Some((base, size)) = inner.rsplit_once('[') else {
                return Err(format!("`{type_string}` ends with `]` but has no `[`"));
            };
            let collection = if size.is_empty() {
                Collection::UnboundedSequence
            } else if let Some(bound) = size.strip_prefix("<=") {
                Collection::BoundedSequence(positive(bound)?)
            } else {
                Collection::Array(positive(size)?)
            };
            (base, collection)
        }
    };
    if let Some(&(name, id)) = PRIMITIVES.iter().find(|(n, _)| *n == base) {
        return Ok((Element::Primitive(name, id), collection));
    }
    for (prefix, wide) in [("string<=", false), ("wstring<=", true)] {
        if let Some(bound) = base.strip_prefix(prefix) {
            let bound = positive(bound)?;
            return Ok((Element::BoundedString { wide, bound }, collection));
        }
    }
    if matches!(base, "time" | "duration") {
        return Err(format!(
            "`{base}` is a ROS 1 type: use builtin_interfaces/Time or builtin_interfaces/Duration"
        ));
    }
    let (type_package, name) = match base.split('/').collect::<Vec<_>>()[..] {
        [name] => (package, name),
        [type_package, name] => (type_package, name),
        _ => {
            return Err(format!(
                "`{base}`: a type is a primitive, `Name` or `pkg/Name`"
            ));
        }
    };
    if !is_valid_package_name(type_package) || !is_valid_message_name(name) {
        return Err(format!(
            "`{base}`: a type is a primitive, `Name` or `pkg/Name`, with `pkg` lower case and `Name` CamelCase"
        ));
    }
    Ok((
        Element::Nested(format!("{type_package}/msg/{name}")),
        collection,
    ))
}

/// Writes `interface` as Python's `json.dumps` with `separators=(", ", ": ")` writes it once
/// rosidl has removed the default values.
fn write_hashable(json: &mut String, interface: &Interface) {
    json.push_str("{\"type_name\": ");
    write_json_string(json, &interface.type_name);
    json.push_str(", \"fields\": [");
    for (i, member) in interface.members.iter().enumerate() {
        if i > 0 {
            json.push_str(", ");
        }
        let t = member.field_type();
        json.push_str("{\"name\": ");
        write_json_string(json, &member.name);
        let _ = write!(
            json,
            ", \"type\": {{\"type_id\": {}, \"capacity\": {}, \"string_capacity\": {}, \"nested_type_name\": ",
            t.type_id, t.capacity, t.string_capacity
        );
        write_json_string(json, &t.nested_type_name);
        json.push_str("}}");
    }
    json.push_str("]}");
}

/// A JSON string as Python's `json.dumps` with `ensure_ascii=True` writes it.
fn write_json_string(json: &mut String, s: &str) {
    json.push('"');
    for c in s.chars() {
        match c {
            '"' => json.push_str("\\\""),
            '\\' => json.push_str("\\\\"),
            '\n' => json.push_str("\\n"),
            '\r' => json.push_str("\\r"),
            '\t' => json.push_str("\\t"),
            '\u{8}' => json.push_str("\\b"),
            '\u{c}' => json.push_str("\\f"),
            ' '..='~' => json.push(c),
            _ => {
                let mut units = [0u16; 2];
                for unit in c.encode_utf16(&mut units) {
                    let _ = write!(json, "\\u{unit:04x}");
                }
            }
        }
    }
    json.push('"');
}

fn individual_description(
    interface: &Interface,
) -> Result<IndividualTypeDescription, TypeHashError> {
    let fields = interface
        .members
        .iter()
        .map(|member| {
            let default_value = match &member.default {
                None => String::new(),
                Some(value) => rendered_default(member, value).map_err(|reason| {
                    TypeHashError::DefaultValue {
                        type_name: interface.type_name.clone(),
                        field: member.name.clone(),
                        value: value.clone(),
                        reason,
                    }
                })?,
            };
            Ok(Field {
                name: member.name.clone(),
                field_type: member.field_type(),
                default_value,
            })
        })
        .collect::<Result<_, TypeHashError>>()?;
    Ok(IndividualTypeDescription {
        type_name: interface.type_name.clone(),
        fields,
    })
}

/// A `.msg` default as rosidl writes it into a type description: the value goes through
/// rosidl_adapter (`parse_value_string`), an IDL `@default` literal and rosidl_parser, and is
/// written with Python's `str`. Arrays of strings and strings with `\`, `"` or characters
/// outside printable ASCII take paths through escaping that this does not reproduce.
fn rendered_default(member: &Member, value: &str) -> Result<String, String> {
    let scalar = |text: &str| match &member.element {
        Element::Primitive("bool", _) => match text.to_ascii_lowercase().as_str() {
            "true" | "1" => Ok("True".to_string()),
            "false" | "0" => Ok("False".to_string()),
            _ => Err("a bool is true, false, 1 or 0".to_string()),
        },
        Element::Primitive(name @ ("float32" | "float64"), _) => text
            .parse::<f64>()
            .ok()
            .and_then(python_float)
            .ok_or_else(|| format!("a {name} default is a finite number")),
        Element::Primitive("string" | "wstring", _) => python_string(text, None),
        Element::BoundedString { bound, .. } => python_string(text, Some(*bound)),
        Element::Primitive(name, _) => {
            let (low, high) = integer_range(name);
            python_int(text)
                .filter(|v| (low..=high).contains(v))
                .map(|v| v.to_string())
                .ok_or_else(|| format!("a {name} is an integer from {low} to {high}"))
        }
        Element::Nested(_) => Err("a nested type has no default".to_string()),
    };
    if member.collection == Collection::Single {
        return scalar(value);
    }
    if matches!(
        member.element,
        Element::Primitive("string" | "wstring", _) | Element::BoundedString { .. }
    ) {
        return Err("string array defaults are not rendered here".into());
    }
    let Some(inner) = value.strip_prefix('[').and_then(|v| v.strip_suffix(']')) else {
        return Err("an array default is `[a, b, ...]`".into());
    };
    let elements: Vec<String> = if inner.is_empty() {
        Vec::new()
    } else {
        inner
            .split(',')
            .map(|e| scalar(e.trim()))
            .collect::<Result<_, _>>()?
    };
    let count = elements.len() as u64;
    match member.collection {
        Collection::Array(n) if count != n => {
            return Err(format!("the array needs exactly {n} elements, not {count}"));
        }
        Collection::BoundedSequence(n) if count > n => {
            return Err(format!(
                "the sequence takes at most {n} elements, not {count}"
            ));
        }
        _ => {}
    }
    // Python's `repr` of a tuple.
    Ok(match elements.len() {
        1 => format!("({},)", elements[0]),
        _ => format!("({})", elements.join(", ")),
    })
}

/// The range of a `.msg` integer type (`byte` and `char` are 0 to 255).
fn integer_range(name: &str) -> (i128, i128) {
    match name {
        "int8" => (i8::MIN.into(), i8::MAX.into()),
        "int16" => (i16::MIN.into(), i16::MAX.into()),
        "int32" => (i32::MIN.into(), i32::MAX.into()),
        "int64" => (i64::MIN.into(), i64::MAX.into()),
        "uint16" => (0, u16::MAX.into()),
        "uint32" => (0, u32::MAX.into()),
        "uint64" => (0, u64::MAX.into()),
        _ => (0, u8::MAX.into()),
    }
}

/// An integer as Python's `int(text)` or, failing that, `int(text, 0)` reads it: a sign,
/// decimal digits or `0x`, `0o`, `0b` and digits, single `_` between digits.
fn python_int(text: &str) -> Option<i128> {
    let (negative, body) = match text.strip_prefix('-') {
        Some(body) => (true, body),
        None => (false, text.strip_prefix('+').unwrap_or(text)),
    };
    let lower = body.to_ascii_lowercase();
    let (radix, digits) = [("0x", 16), ("0o", 8), ("0b", 2)]
        .iter()
        .find_map(|(prefix, radix)| {
            lower
                .strip_prefix(prefix)
                .map(|d| (*radix, d.strip_prefix('_').unwrap_or(d)))
        })
        .unwrap_or((10, lower.as_str()));
    if digits.is_empty()
        || digits.starts_with('_')
        || digits.ends_with('_')
        || digits.contains("__")
        || !digits.chars().all(|c| c == '_' || c.is_digit(radix))
    {
        return None;
    }
    let magnitude = i128::from_str_radix(&digits.replace('_', ""), radix).ok()?;
    Some(if negative { -magnitude } else { magnitude })
}

/// Python's `repr` of a float: the shortest digits that read back to it, in positional form
/// for decimal exponents from -4 to 15 (always with a `.`), else as `1.5e-07` or `1e+16`.
/// `None` for infinities and NaN, which have no IDL literal.
fn python_float(x: f64) -> Option<String> {
    if !x.is_finite() {
        return None;
    }
    let scientific = format!("{x:e}");
    let (mantissa, exponent) = scientific.split_once('e')?;
    let exponent: i32 = exponent.parse().ok()?;
    let (sign, mantissa) = match mantissa.strip_prefix('-') {
        Some(m) => ("-", m),
        None => ("", mantissa),
    };
    if !(-4..16).contains(&exponent) {
        let exponent_sign = if exponent < 0 { '-' } else { '+' };
        return Some(format!(
            "{sign}{mantissa}e{exponent_sign}{:02}",
            exponent.unsigned_abs()
        ));
    }
    let digits = mantissa.replace('.', "");
    let positional = match usize::try_from(exponent) {
        Ok(exponent) => {
            let whole = exponent + 1;
            if digits.len() <= whole {
                format!("{digits}{}.0", "0".repeat(whole - digits.len()))
            } else {
                format!("{}.{}", &digits[..whole], &digits[whole..])
            }
        }
        Err(_) => format!(
            "0.{}{digits}",
            "0".repeat(exponent.unsigned_abs() as usize - 1)
        ),
    };
    Some(format!("{sign}{positional}"))
}

/// A string default as rosidl_adapter reads it (outer `"` or `'` removed) and as it comes out
/// of the IDL literal, for printable ASCII without `\` and `"`.
fn python_string(text: &str, bound: Option<u64>) -> Result<String, String> {
    let mut value = text;
    for quote in ['"', '\''] {
        if value.starts_with(quote) && value.ends_with(quote) {
            value = value.get(1..value.len() - 1).unwrap_or_default();
            if value.contains(quote) {
                return Err(format!(
                    "a quote inside a {quote}-quoted string needs a `\\`"
                ));
            }
            break;
        }
    }
    if value.contains(['\\', '"']) || !value.chars().all(|c| matches!(c, ' '..='~')) {
        return Err(
            "string defaults with `\\`, `\"` or characters outside printable ASCII are not rendered here"
                .into(),
        );
    }
    if let Some(bound) = bound
        && value.len() as u64 > bound
    {
        return Err(format!("the string is bounded to {bound} characters"));
    }
    Ok(value.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn code_of_a_message_has_its_fields_constants_and_comments() {
        let m = message_code("blade_dynamics/BladeState").unwrap();
        assert_eq!(
            (m.package.as_str(), m.name.as_str()),
            ("blade_dynamics", "BladeState")
        );
        assert!(
            m.comment
                .starts_with("One sample of the blade-damper simulation")
        );
        assert_eq!(m.fields[0].name, "header");
        assert_eq!(m.fields[0].nested.as_deref(), Some("std_msgs/Header"));
        let contact = m.fields.iter().find(|f| f.name == "contact_state").unwrap();
        assert_eq!((contact.rust_type.as_str(), contact.copy), ("u8", true));
        assert_eq!(contact.comment, "STICK, SLIP or SEPARATED");
        let names: Vec<(&str, &str)> = m
            .constants
            .iter()
            .map(|c| (c.name.as_str(), c.value.as_str()))
            .collect();
        assert_eq!(names, [("STICK", "0"), ("SLIP", "1"), ("SEPARATED", "2")]);
        assert!(m.constants.iter().all(|c| {
            c.rust_type == "u8"
                && c.comment
                    .starts_with("Contact states of the Jenkins friction element")
        }));
        assert_eq!(
            Some(m.hash.as_str()),
            crate::msg::type_hash("blade_dynamics/BladeState")
        );
        // A comment continued on indented lines below its field is the field's.
        let e = message_code("blade_dynamics/SimulationEvent").unwrap();
        let parameters = e.fields.iter().find(|f| f.name == "parameters").unwrap();
        assert!(
            parameters.comment.ends_with("PAUSE and RESUME (unchanged)"),
            "{}",
            parameters.comment
        );
        // Collections and nested types.
        let g = message_code("rmw_dds_common/Gid").unwrap();
        assert_eq!(
            (g.fields[0].rust_type.as_str(), g.fields[0].copy),
            ("[u8; 16]", true)
        );
        let b = message_code("blade_dynamics/BladeStateBatch").unwrap();
        assert!(b.fields.iter().any(|f| f.rust_type == "Vec<u8>" && !f.copy));
    }

    /// The hashes of `std_srvs/srv/Trigger.json` as rosidl_generator_type_description 4.9.5
    /// writes them (`target/ros-venv/share/std_srvs/srv/Trigger.json`): service, request,
    /// response, event.
    const TRIGGER_HASHES: [&str; 4] = [
        "RIHS01_eeff2cd6fa5ad9d27cdf4dec64818317839b62f212a91e6b5304b634b2062c5f",
        "RIHS01_d010825374ce8918e72bfd826c82603e60f45419e932ea976f807b74a863a199",
        "RIHS01_2d946c21e2fc3f1e9ca6986a8191d85fcc70097a8bb7771a053564bc47009cdf",
        "RIHS01_ec4a1d26b0575e61906890342aba9523a2360e9845857c5590fa6e23bc39e1c2",
    ];

    #[test]
    fn code_of_a_service_has_its_halves_their_constants_and_its_hashes() {
        let (_, text, _) = crate::msg::SERVICES
            .iter()
            .find(|(n, ..)| *n == "std_srvs/Trigger")
            .unwrap();
        let t = service_code("std_srvs", "Trigger", text).unwrap();
        assert_eq!(
            (t.request.name.as_str(), t.response.name.as_str()),
            ("TriggerRequest", "TriggerResponse")
        );
        // rosidl's one member of an empty structure.
        let request: Vec<(&str, &str)> = t
            .request
            .fields
            .iter()
            .map(|f| (f.name.as_str(), f.rust_type.as_str()))
            .collect();
        assert_eq!(request, [(EMPTY_STRUCTURE_MEMBER, "u8")]);
        let response: Vec<(&str, &str)> = t
            .response
            .fields
            .iter()
            .map(|f| (f.name.as_str(), f.rust_type.as_str()))
            .collect();
        assert_eq!(response, [("success", "bool"), ("message", "String")]);
        let h = &t.hashes;
        assert_eq!(
            [&h.service, &h.request, &h.response, &h.event].map(String::as_str),
            TRIGGER_HASHES
        );
        // The built-in hashes are these.
        let built_in = <crate::msg::Trigger as crate::msg::ServiceDefinition>::HASHES;
        assert_eq!(
            [
                built_in.service,
                built_in.request,
                built_in.response,
                built_in.event
            ],
            TRIGGER_HASHES
        );
        // Constants after the separator belong to the response; a nested message has its Rust
        // name (simulation_interfaces/Result is SimResult).
        let s = service_code(
            "simulation_interfaces",
            "SetSimulationState",
            "SimulationState state\n---\nuint8 ALREADY_IN_TARGET_STATE = 101\nResult result\n",
        )
        .unwrap();
        assert!(s.request.constants.is_empty());
        assert_eq!(
            (
                s.response.constants[0].name.as_str(),
                s.response.constants[0].value.as_str()
            ),
            ("ALREADY_IN_TARGET_STATE", "101")
        );
        assert_eq!(s.response.fields[0].rust_type, "SimResult");
        assert_eq!(s.request.fields[0].rust_type, "SimulationState");
        // A text without one separator is refused, naming the service.
        let e = service_code("std_srvs", "Broken", "bool a\n").unwrap_err();
        assert!(e.to_string().contains("std_srvs/srv/Broken"), "{e}");
    }

    /// `type_hashes[0].hash_string` of `std_msgs/msg/Float64.json` as rosidl_generator_type_description
    /// 4.9.5 writes it (`target/ros-venv/share/std_msgs/msg/Float64.json`).
    const FLOAT64_HASH: &str =
        "RIHS01_705ba9c3d1a09df43737eb67095534de36fd426c0587779bda2bc51fe790182a";
    /// The same for `builtin_interfaces/msg/Time` (`target/ros-venv/share/builtin_interfaces/msg/Time.json`).
    const TIME_HASH: &str =
        "RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197";

    fn no_definitions(_: &str) -> Option<String> {
        None
    }

    fn fields(text: &str) -> Result<Vec<FieldType>, TypeHashError> {
        let lines: Vec<&str> = text.lines().collect();
        let interface = parse_message("pkg/msg/Test", "pkg", &lines, 1)?;
        Ok(interface.members.iter().map(Member::field_type).collect())
    }

    #[test]
    fn float64_hash_is_sha256_of_its_description_as_rosidl_writes_it() {
        // The description in Float64.json with its `default_value`s removed, as Python's
        // json.dumps(..., separators=(", ", ": ")) writes it.
        let expected = r#"{"type_description": {"type_name": "std_msgs/msg/Float64", "fields": [{"name": "data", "type": {"type_id": 11, "capacity": 0, "string_capacity": 0, "nested_type_name": ""}}]}, "referenced_type_descriptions": []}"#;
        let (types, name) =
            Interfaces::for_message("std_msgs/Float64", &project_definition).unwrap();
        let mut json = String::from("{\"type_description\": ");
        write_hashable(&mut json, &types.types[&name]);
        json.push_str(", \"referenced_type_descriptions\": []}");
        assert_eq!(json, expected);
        assert_eq!(message_type_hash("std_msgs/Float64").unwrap(), FLOAT64_HASH);
        assert_eq!(
            message_type_hash("std_msgs/msg/Float64").unwrap(),
            FLOAT64_HASH
        );
        assert_eq!(
            message_type_hash("builtin_interfaces/Time").unwrap(),
            TIME_HASH
        );
    }

    #[test]
    fn field_types_follow_rosidl_ids_and_capacities() {
        let types = fields(
            "# comment\nuint8 A=1\nstring B = x\nbyte b\nchar c\nbool f\nint8[3] a\nfloat64[] s\n\
             uint16[<=4] q\nstring<=5 n\nwstring<=2[<=3] w\nVector3[2] v\nstd_msgs/Header h  # c\n",
        )
        .unwrap();
        let ids: Vec<(u8, u64, u64, &str)> = types
            .iter()
            .map(|t| {
                (
                    t.type_id,
                    t.capacity,
                    t.string_capacity,
                    t.nested_type_name.as_str(),
                )
            })
            .collect();
        assert_eq!(
            ids,
            [
                (16, 0, 0, ""),
                (3, 0, 0, ""),
                (15, 0, 0, ""),
                (50, 3, 0, ""),
                (155, 0, 0, ""),
                (101, 4, 0, ""),
                (21, 0, 5, ""),
                (118, 3, 2, ""),
                (49, 2, 0, "pkg/msg/Vector3"),
                (1, 0, 0, "std_msgs/msg/Header"),
            ]
        );
    }

    #[test]
    fn an_empty_structure_gets_rosidls_member() {
        let lines = ["uint8 ONLY_A_CONSTANT=1", "# and a comment"];
        let interface = parse_message("pkg/msg/Empty", "pkg", &lines, 1).unwrap();
        assert_eq!(interface.members.len(), 1);
        assert_eq!(interface.members[0].name, EMPTY_STRUCTURE_MEMBER);
        assert_eq!(interface.members[0].field_type().type_id, 3);
    }

    #[test]
    fn bad_definitions_are_errors_with_the_line() {
        let e = fields("float64 x\nfloat64\n").unwrap_err();
        assert!(
            matches!(e, TypeHashError::Definition { line: 2, .. }),
            "{e}"
        );
        let e = fields("int8[0] x\n").unwrap_err();
        assert!(e.to_string().contains("integer > 0"), "{e}");
        let e = fields("float64 Bad\n").unwrap_err();
        assert!(e.to_string().contains("field name"), "{e}");
        let e = fields("a/b/C x\n").unwrap_err();
        assert!(e.to_string().contains("pkg/Name"), "{e}");
        let e = fields("Header h 1\n").unwrap_err();
        assert!(e.to_string().contains("primitive"), "{e}");
        let e = fields("int8[3 x\n").unwrap_err();
        assert!(matches!(e, TypeHashError::Definition { .. }), "{e}");
        let e = Interfaces::for_service("pkg", "S", "int8 a\n", &no_definitions).unwrap_err();
        assert_eq!(
            e,
            TypeHashError::Separator {
                type_name: "pkg/srv/S".into(),
                separators: 0
            }
        );
        let e = message_type_hash("std_msgs/NoSuchType").unwrap_err();
        assert!(matches!(e, TypeHashError::UnknownType { .. }), "{e}");
        let e = message_type_hash("std_msgs/srv/Float64").unwrap_err();
        assert!(matches!(e, TypeHashError::BadName { .. }), "{e}");
        let e = message_type_hash("").unwrap_err();
        assert!(matches!(e, TypeHashError::BadName { .. }), "{e}");
    }

    #[test]
    fn defaults_are_written_as_python_writes_them() {
        let lines = [
            "float64 a 1",
            "float32 b 1e-5",
            "float64 c -2.5e16",
            "float64 d 0.0001",
            "bool e TRUE",
            "int16 f -0x10",
            "string g \"hello world\"",
            "int32[2] h [1, 2]",
            "float64[<=3] i [1.5]",
            "uint8 j 300",
            "string k 'a\\'b'",
        ];
        let interface = parse_message("pkg/msg/D", "pkg", &lines, 1).unwrap();
        let rendered: Vec<Result<String, String>> = interface
            .members
            .iter()
            .map(|m| rendered_default(m, m.default.as_deref().unwrap_or_default()))
            .collect();
        let ok: Vec<&str> = rendered[..9]
            .iter()
            .map(|r| r.as_deref().unwrap())
            .collect();
        assert_eq!(
            ok,
            [
                "1.0",
                "1e-05",
                "-2.5e+16",
                "0.0001",
                "True",
                "-16",
                "hello world",
                "(1, 2)",
                "(1.5,)"
            ]
        );
        assert!(rendered[9].as_ref().unwrap_err().contains("0 to 255"));
        assert!(rendered[10].is_err());
        let e = individual_description(&interface).unwrap_err();
        assert!(
            matches!(e, TypeHashError::DefaultValue { ref field, .. } if field == "j"),
            "{e}"
        );
    }

    #[test]
    fn python_float_repr() {
        for (x, repr) in [
            (0.0, "0.0"),
            (-0.0, "-0.0"),
            (1.0, "1.0"),
            (0.1, "0.1"),
            (1e15, "1000000000000000.0"),
            (1e16, "1e+16"),
            (1.25e-5, "1.25e-05"),
            (123.456, "123.456"),
            (f64::MAX, "1.7976931348623157e+308"),
        ] {
            assert_eq!(python_float(x).as_deref(), Some(repr));
        }
        assert_eq!(python_float(f64::NAN), None);
    }

    #[test]
    fn a_service_is_four_types() {
        let text = "int8 a\n---\n";
        let types = Interfaces::for_service("pkg", "S", text, &project_definition).unwrap();
        let names: Vec<&str> = types.types.keys().map(String::as_str).collect();
        assert_eq!(
            names,
            [
                "builtin_interfaces/msg/Time",
                "pkg/srv/S",
                "pkg/srv/S_Event",
                "pkg/srv/S_Request",
                "pkg/srv/S_Response",
                "service_msgs/msg/ServiceEventInfo",
            ]
        );
        let (_, used) = types.closure("pkg/srv/S_Request");
        assert!(used.is_empty());
        let (_, used) = types.closure("pkg/srv/S");
        assert_eq!(used.len(), 5);
        assert_eq!(
            types.types["pkg/srv/S_Response"].members[0].name,
            EMPTY_STRUCTURE_MEMBER
        );
    }
}
