//! The `.msg` and `.srv` texts this crate knows: ours (the files in `msg/`) and the standard
//! ones the node sends, receives or describes. Pure data: `build.rs` includes this file too, and
//! generates the message structs of [`crate::msg`] and their type hashes from it.

/// Every `.msg` definition this crate knows, ours and the standard ones, as `("pkg/Name",
/// text)`: [`DEFINITIONS`], [`SIMULATION_INTERFACES_MSGS`], [`RCL_INTERFACES_MSGS`],
/// [`RMW_DDS_COMMON_MSGS`] and [`TYPE_DESCRIPTION_INTERFACES_MSGS`] (what type hashes and
/// descriptions are computed from, `crate::type_hash`).
pub fn all_definitions() -> impl Iterator<Item = &'static (&'static str, &'static str)> {
    DEFINITIONS
        .iter()
        .chain(SIMULATION_INTERFACES_MSGS)
        .chain(RCL_INTERFACES_MSGS)
        .chain(RMW_DDS_COMMON_MSGS)
        .chain(TYPE_DESCRIPTION_INTERFACES_MSGS)
}

/// A ROS 2 service type (`pkg/srv/Name`): its name, its `.srv` text and the hashes of its
/// types. `build.rs` implements it for every service of [`SERVICES`]; the node adds their wire
/// types (`node::msg::RosService`).
pub trait ServiceDefinition {
    /// Package.
    const PACKAGE: &'static str;
    /// Service name.
    const NAME: &'static str;
    /// The `.srv` text.
    const DEFINITION: &'static str;
    /// The RIHS01 hashes of the service and of its messages, computed at build time from
    /// [`DEFINITION`](Self::DEFINITION) (`crate::type_hash`).
    const HASHES: ServiceHashes;
}

/// The hashes of a service type and of its messages, each `RIHS01_<64 hex digits>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServiceHashes {
    /// `pkg/srv/Name`: what `GetTypeDescription` is asked with for the service.
    pub service: &'static str,
    /// `pkg/srv/Name_Request`: what `rq/<service>Request` endpoints announce.
    pub request: &'static str,
    /// `pkg/srv/Name_Response`: what `rr/<service>Reply` endpoints announce.
    pub response: &'static str,
    /// `pkg/srv/Name_Event`: what service introspection's `<service>/_service_event` announces.
    pub event: &'static str,
}

/// A service type of [`SERVICE_TYPES`](super::SERVICE_TYPES): what [`ServiceDefinition`] says of
/// it, as data.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServiceType {
    /// Package.
    pub package: &'static str,
    /// Service name.
    pub name: &'static str,
    /// The `.srv` text.
    pub definition: &'static str,
    /// The hashes of the service and of its messages.
    pub hashes: ServiceHashes,
}

/// Where a service's request and response structs come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WireTypes {
    /// Generated from its `.srv` text by `build.rs`, beside the messages (`NameRequest`,
    /// `NameResponse`).
    Generated,
    /// A crate's own: ros2-client's `rcl_interfaces` types, or the node's
    /// `GetTypeDescription` (whose response holds the type description's own structs).
    External,
}

/// Every service the node serves, as `("pkg/Name", .srv text, where its wire types come
/// from)`: `std_srvs/Trigger`, the `simulation_interfaces` services (release 1.x, the files in
/// `msg/simulation_interfaces/srv/`), the parameter services of `rcl_interfaces` and
/// `type_description_interfaces/GetTypeDescription` (Kilted; comments left out). `build.rs`
/// generates a type of each name (`crate::msg::ResetSimulation`) implementing
/// [`ServiceDefinition`].
pub static SERVICES: &[(&str, &str, WireTypes)] = &[
    (
        "std_srvs/Trigger",
        "---\nbool success   # indicate successful run of triggered service\nstring message # informational, e.g. for error messages\n",
        WireTypes::Generated,
    ),
    (
        "simulation_interfaces/ResetSimulation",
        include_str!("../../msg/simulation_interfaces/srv/ResetSimulation.srv"),
        WireTypes::Generated,
    ),
    (
        "simulation_interfaces/StepSimulation",
        include_str!("../../msg/simulation_interfaces/srv/StepSimulation.srv"),
        WireTypes::Generated,
    ),
    (
        "simulation_interfaces/GetSimulationState",
        include_str!("../../msg/simulation_interfaces/srv/GetSimulationState.srv"),
        WireTypes::Generated,
    ),
    (
        "simulation_interfaces/SetSimulationState",
        include_str!("../../msg/simulation_interfaces/srv/SetSimulationState.srv"),
        WireTypes::Generated,
    ),
    (
        "simulation_interfaces/GetSimulatorFeatures",
        include_str!("../../msg/simulation_interfaces/srv/GetSimulatorFeatures.srv"),
        WireTypes::Generated,
    ),
    (
        "rcl_interfaces/ListParameters",
        "uint64 DEPTH_RECURSIVE=0\nstring[] prefixes\nuint64 depth\n---\nListParametersResult result\n",
        WireTypes::External,
    ),
    (
        "rcl_interfaces/GetParameters",
        "string[] names\n---\nParameterValue[] values\n",
        WireTypes::External,
    ),
    (
        "rcl_interfaces/GetParameterTypes",
        "string[] names\n---\nuint8[] types\n",
        WireTypes::External,
    ),
    (
        "rcl_interfaces/SetParameters",
        "Parameter[] parameters\n---\nSetParametersResult[] results\n",
        WireTypes::External,
    ),
    (
        "rcl_interfaces/SetParametersAtomically",
        "Parameter[] parameters\n---\nSetParametersResult result\n",
        WireTypes::External,
    ),
    (
        "rcl_interfaces/DescribeParameters",
        "string[] names\n---\nParameterDescriptor[] descriptors\n",
        WireTypes::External,
    ),
    (
        "type_description_interfaces/GetTypeDescription",
        "string type_name\nstring type_hash\nbool include_type_sources true\n---\nbool successful\nstring failure_reason\nTypeDescription type_description\nTypeSource[] type_sources\nKeyValue[] extra_information\n",
        WireTypes::External,
    ),
];

/// The Rust name of message `pkg/Name`'s struct: its name, but where that would shadow a name
/// of Rust's prelude (`simulation_interfaces/Result` is `SimResult`).
pub fn rust_name(name: &str) -> String {
    match name {
        "simulation_interfaces/Result" => "SimResult".to_string(),
        _ => name.rsplit('/').next().unwrap_or(name).to_string(),
    }
}

/// The `.msg` definitions of every message type the node sends or receives and of the types
/// they contain, as `("pkg/Name", text)`: ours are the files in `msg/`; the standard ones are
/// those of ROS 2 Humble and later (comments left out). Bags embed them (see
/// [`concatenated_definition`](super::concatenated_definition)); `tests/messages.rs` parses each with the ROS 2 IDL parser.
pub static DEFINITIONS: &[(&str, &str)] = &[
    (
        "blade_dynamics/BladeState",
        include_str!("../../msg/BladeState.msg"),
    ),
    (
        "blade_dynamics/BladeStateBatch",
        include_str!("../../msg/BladeStateBatch.msg"),
    ),
    (
        "blade_dynamics/BladedDiscState",
        include_str!("../../msg/BladedDiscState.msg"),
    ),
    (
        "blade_dynamics/BladedDiscStateBatch",
        include_str!("../../msg/BladedDiscStateBatch.msg"),
    ),
    (
        "blade_dynamics/DiscSpeedCommand",
        include_str!("../../msg/DiscSpeedCommand.msg"),
    ),
    (
        "blade_dynamics/ExcitationCommand",
        include_str!("../../msg/ExcitationCommand.msg"),
    ),
    (
        "blade_dynamics/SimulationEvent",
        include_str!("../../msg/SimulationEvent.msg"),
    ),
    (
        "blade_dynamics/SimulationStats",
        include_str!("../../msg/SimulationStats.msg"),
    ),
    ("builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n"),
    (
        "std_msgs/Header",
        "builtin_interfaces/Time stamp\nstring frame_id\n",
    ),
    ("std_msgs/Float64", "float64 data\n"),
    ("rosgraph_msgs/Clock", "builtin_interfaces/Time clock\n"),
    (
        "sensor_msgs/JointState",
        "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n",
    ),
    ("geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"),
    ("geometry_msgs/Wrench", "Vector3 force\nVector3 torque\n"),
    (
        "geometry_msgs/WrenchStamped",
        "std_msgs/Header header\nWrench wrench\n",
    ),
];

/// The `.msg` files of `simulation_interfaces` the services use (release 1.x; comments left
/// out), kept in `msg/simulation_interfaces/` so that a workspace without that package can
/// build them (`launch_scripts/setup_ros.sh`).
pub static SIMULATION_INTERFACES_MSGS: &[(&str, &str)] = &[
    (
        "simulation_interfaces/Result",
        include_str!("../../msg/simulation_interfaces/msg/Result.msg"),
    ),
    (
        "simulation_interfaces/SimulationState",
        include_str!("../../msg/simulation_interfaces/msg/SimulationState.msg"),
    ),
    (
        "simulation_interfaces/SimulatorFeatures",
        include_str!("../../msg/simulation_interfaces/msg/SimulatorFeatures.msg"),
    ),
];

/// The `.msg` files of `rcl_interfaces` the parameter services use, and those of `/rosout` and
/// `/parameter_events` (Kilted; comments left out).
pub static RCL_INTERFACES_MSGS: &[(&str, &str)] = &[
    (
        "rcl_interfaces/ListParametersResult",
        "string[] names\nstring[] prefixes\n",
    ),
    (
        "rcl_interfaces/Parameter",
        "string name\nParameterValue value\n",
    ),
    (
        "rcl_interfaces/ParameterValue",
        "uint8 type\nbool bool_value\nint64 integer_value\nfloat64 double_value\nstring string_value\nbyte[] byte_array_value\nbool[] bool_array_value\nint64[] integer_array_value\nfloat64[] double_array_value\nstring[] string_array_value\n",
    ),
    (
        "rcl_interfaces/ParameterDescriptor",
        "string name\nuint8 type\nstring description\nstring additional_constraints\nbool read_only false\nbool dynamic_typing false\nFloatingPointRange[<=1] floating_point_range\nIntegerRange[<=1] integer_range\n",
    ),
    (
        "rcl_interfaces/FloatingPointRange",
        "float64 from_value\nfloat64 to_value\nfloat64 step\n",
    ),
    (
        "rcl_interfaces/IntegerRange",
        "int64 from_value\nint64 to_value\nuint64 step\n",
    ),
    (
        "rcl_interfaces/SetParametersResult",
        "bool successful\nstring reason\n",
    ),
    (
        "rcl_interfaces/Log",
        "uint8 DEBUG=10\nuint8 INFO=20\nuint8 WARN=30\nuint8 ERROR=40\nuint8 FATAL=50\n\
         builtin_interfaces/Time stamp\nuint8 level\nstring name\nstring msg\nstring file\n\
         string function\nuint32 line\n",
    ),
    (
        "rcl_interfaces/ParameterEvent",
        "builtin_interfaces/Time stamp\nstring node\nParameter[] new_parameters\n\
         Parameter[] changed_parameters\nParameter[] deleted_parameters\n",
    ),
];

/// The `.msg` files of `type_description_interfaces` (Kilted; comments and `FieldType`'s
/// constants left out), which `GetTypeDescription`, the service every node offers, answers with.
pub static TYPE_DESCRIPTION_INTERFACES_MSGS: &[(&str, &str)] = &[
    (
        "type_description_interfaces/Field",
        "string name\nFieldType type\nstring default_value\n",
    ),
    (
        "type_description_interfaces/FieldType",
        "uint8 type_id 0\nuint64 capacity\nuint64 string_capacity\nstring<=255 nested_type_name\n",
    ),
    (
        "type_description_interfaces/IndividualTypeDescription",
        "string<=255 type_name\nField[] fields\n",
    ),
    (
        "type_description_interfaces/KeyValue",
        "string key\nstring value\n",
    ),
    (
        "type_description_interfaces/TypeDescription",
        "IndividualTypeDescription type_description\n\
         IndividualTypeDescription[] referenced_type_descriptions\n",
    ),
    (
        "type_description_interfaces/TypeSource",
        "string type_name\nstring encoding\nstring raw_file_contents\n",
    ),
];

/// The `.msg` files of `rmw_dds_common` (Kilted; comments left out): what every ROS 2
/// participant publishes on `ros_discovery_info`, the graph of its nodes' endpoints.
pub static RMW_DDS_COMMON_MSGS: &[(&str, &str)] = &[
    ("rmw_dds_common/Gid", "char[16] data\n"),
    (
        "rmw_dds_common/NodeEntitiesInfo",
        "string<=256 node_namespace\nstring<=256 node_name\nGid[] reader_gid_seq\n\
         Gid[] writer_gid_seq\n",
    ),
    (
        "rmw_dds_common/ParticipantEntitiesInfo",
        "Gid gid\nNodeEntitiesInfo[] node_entities_info_seq\n",
    ),
];
