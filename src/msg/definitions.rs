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

/// A ROS 2 service type's name and `.srv` text (`pkg/srv/Name`): what its type hashes are
/// computed from (`crate::type_hash`); the node's services add their wire types to it
/// (`node::msg::RosService`).
pub trait ServiceDefinition {
    /// Package.
    const PACKAGE: &'static str;
    /// Service name.
    const NAME: &'static str;
    /// The `.srv` text.
    const DEFINITION: &'static str;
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
