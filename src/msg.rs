//! ROS 2 message layouts: ours (`msg/*.msg`) and the standard ones the node publishes and
//! receives, with their CDR encoding. What a bag stores and what a subscriber receives; it knows
//! no transport (the node adds the DDS type names and the services, `node::msg`).
//!
//! Each struct's fields are those of its `.msg` file in the same order with the same types
//! (checked by `tests/messages.rs`), so that CDR serialisation by serde matches what rosidl
//! generates. A ROS 2 subscriber matches on the DDS type name `pkg::msg::dds_::Type_`, which
//! `node::msg::DdsTypeName` gives.

use serde::{Deserialize, Serialize};

/// A message type with its ROS 2 package and name.
pub trait RosMessage: Serialize + for<'de> Deserialize<'de> + 'static {
    /// ROS 2 package.
    const PACKAGE: &'static str;
    /// Message name.
    const NAME: &'static str;
    /// `pkg/Name`, as bags and `ros2 topic` write it (`pkg/msg/Name` is [`RosMessage::ros_type`]).
    fn full_name() -> String {
        format!("{}/{}", Self::PACKAGE, Self::NAME)
    }
    /// `pkg/msg/Name`.
    fn ros_type() -> String {
        format!("{}/msg/{}", Self::PACKAGE, Self::NAME)
    }
}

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
/// [`concatenated_definition`]); `tests/messages.rs` parses each with the ROS 2 IDL parser.
pub static DEFINITIONS: &[(&str, &str)] = &[
    (
        "blade_dynamics/BladeState",
        include_str!("../msg/BladeState.msg"),
    ),
    (
        "blade_dynamics/BladeStateBatch",
        include_str!("../msg/BladeStateBatch.msg"),
    ),
    (
        "blade_dynamics/DiscSpeedCommand",
        include_str!("../msg/DiscSpeedCommand.msg"),
    ),
    (
        "blade_dynamics/ExcitationCommand",
        include_str!("../msg/ExcitationCommand.msg"),
    ),
    (
        "blade_dynamics/SimulationEvent",
        include_str!("../msg/SimulationEvent.msg"),
    ),
    (
        "blade_dynamics/SimulationStats",
        include_str!("../msg/SimulationStats.msg"),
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
        include_str!("../msg/simulation_interfaces/msg/Result.msg"),
    ),
    (
        "simulation_interfaces/SimulationState",
        include_str!("../msg/simulation_interfaces/msg/SimulationState.msg"),
    ),
    (
        "simulation_interfaces/SimulatorFeatures",
        include_str!("../msg/simulation_interfaces/msg/SimulatorFeatures.msg"),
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

/// The `.msg` text of `pkg/Name` (or `pkg/msg/Name`), from [`DEFINITIONS`].
pub fn definition(name: &str) -> Option<&'static str> {
    let name = name.replace("/msg/", "/");
    DEFINITIONS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, d)| *d)
}

/// The field types of a `.msg` text that are messages, as `pkg/Name` (a bare `Name` is in
/// `package`), in order of first use.
pub fn nested_types(text: &str, package: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        let Some(ty) = line.split_whitespace().next() else {
            continue;
        };
        // Drop array and bound suffixes: `float64[]`, `string<=10`, `int8[3]`. Constants
        // (`uint8 STICK=0`) are always of a primitive type.
        let base = ty.split(['[', '<']).next().unwrap_or(ty);
        if matches!(
            base,
            "bool"
                | "byte"
                | "char"
                | "float32"
                | "float64"
                | "int8"
                | "uint8"
                | "int16"
                | "uint16"
                | "int32"
                | "uint32"
                | "int64"
                | "uint64"
                | "string"
                | "wstring"
        ) {
            continue;
        }
        let full = if base.contains('/') {
            base.replace("/msg/", "/")
        } else {
            format!("{package}/{base}")
        };
        if !out.contains(&full) {
            out.push(full);
        }
    }
    out
}

/// The separator rosbag2 writes between a message's definition and each dependency's.
pub const DEFINITION_SEPARATOR: &str =
    "================================================================================\n";

/// The `ros2msg` schema of `pkg/Name` as rosbag2 embeds it in MCAP: the type's own `.msg`
/// text, then each type it uses, depth first in sorted order and each once, after a newline,
/// [`DEFINITION_SEPARATOR`] and a `MSG: pkg/Name` line. `None` if a type is not in
/// [`DEFINITIONS`].
pub fn concatenated_definition(name: &str) -> Option<String> {
    fn append(name: &str, seen: &mut Vec<String>, text: &mut String) -> Option<()> {
        let mut used = deps(name)?;
        used.sort();
        for dep in used {
            if seen.contains(&dep) {
                continue;
            }
            seen.push(dep.clone());
            text.push('\n');
            text.push_str(DEFINITION_SEPARATOR);
            text.push_str(&format!("MSG: {dep}\n"));
            text.push_str(definition(&dep)?);
            append(&dep, seen, text)?;
        }
        Some(())
    }
    let name = name.replace("/msg/", "/");
    let mut text = definition(&name)?.to_string();
    append(&name, &mut vec![name.clone()], &mut text)?;
    Some(text)
}

fn deps(name: &str) -> Option<Vec<String>> {
    let package = name.split('/').next()?;
    Some(nested_types(definition(name)?, package))
}

/// `RosMessage` for a layout: `ros_message!(Type, "pkg", "Name")`.
macro_rules! ros_message {
    ($ty:ident, $pkg:literal, $name:literal) => {
        impl RosMessage for $ty {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $name;
        }
    };
}
pub(crate) use ros_message;

/// `builtin_interfaces/Time`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds, 0 ≤ nanosec < 1e9.
    pub nanosec: u32,
}

impl Time {
    /// From seconds (s) of simulated time.
    pub fn from_seconds(t: f64) -> Self {
        let t = t.max(0.0);
        let mut sec = t.floor();
        let mut nanosec = ((t - sec) * 1e9).round();
        if nanosec >= 1e9 {
            sec += 1.0;
            nanosec -= 1e9;
        }
        Self {
            sec: sec.min(i32::MAX as f64) as i32,
            nanosec: nanosec as u32,
        }
    }

    /// As seconds (s).
    pub fn seconds(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
}

/// `std_msgs/Header`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Header {
    /// Simulated time of the data.
    pub stamp: Time,
    /// Coordinate frame: `disc` (y tangential, z radial, as in the paper's Fig. 1).
    pub frame_id: String,
}
ros_message!(Header, "std_msgs", "Header");

/// `blade_dynamics/BladeState` (msg/BladeState.msg).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BladeState {
    /// Stamp: simulated time.
    pub header: Header,
    /// y1 (m).
    pub blade_displacement: f64,
    /// dy1/dt (m/s).
    pub blade_velocity: f64,
    /// y2 (m).
    pub damper_displacement: f64,
    /// dy2/dt (m/s).
    pub damper_velocity: f64,
    /// y1 − y2 (m).
    pub relative_displacement: f64,
    /// N (N), eq. 5.
    pub normal_load: f64,
    /// f1 (N), eq. 7.
    pub friction_force: f64,
    /// [`BladeState::STICK`], [`BladeState::SLIP`] or [`BladeState::SEPARATED`].
    pub contact_state: u8,
    /// ω (rad/s).
    pub disc_speed: f64,
    /// α (rad/s²).
    pub disc_acceleration: f64,
    /// Q1 (N).
    pub excitation_force: f64,
    /// y1 of the undamped blade (m).
    pub undamped_blade_displacement: f64,
}
ros_message!(BladeState, "blade_dynamics", "BladeState");

impl BladeState {
    /// Contact stuck.
    pub const STICK: u8 = 0;
    /// Contact slipping.
    pub const SLIP: u8 = 1;
    /// Contact separated.
    pub const SEPARATED: u8 = 2;
}

/// `blade_dynamics/BladeStateBatch` (msg/BladeStateBatch.msg).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct BladeStateBatch {
    /// Stamp: simulated time of the first sample.
    pub header: Header,
    /// Time between samples (s).
    pub sample_period: f64,
    /// y1 (m).
    pub blade_displacement: Vec<f64>,
    /// dy1/dt (m/s).
    pub blade_velocity: Vec<f64>,
    /// y2 (m).
    pub damper_displacement: Vec<f64>,
    /// N (N).
    pub normal_load: Vec<f64>,
    /// f1 (N).
    pub friction_force: Vec<f64>,
    /// Contact states.
    pub contact_state: Vec<u8>,
    /// ω (rad/s).
    pub disc_speed: Vec<f64>,
    /// Q1 (N).
    pub excitation_force: Vec<f64>,
    /// y1 of the undamped blade (m).
    pub undamped_blade_displacement: Vec<f64>,
}
ros_message!(BladeStateBatch, "blade_dynamics", "BladeStateBatch");

/// `blade_dynamics/DiscSpeedCommand` (msg/DiscSpeedCommand.msg).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct DiscSpeedCommand {
    /// Target ω (rad/s).
    pub target_speed: f64,
    /// Ramp duration (s); 0 uses `disc.ramp_time`.
    pub ramp_time: f64,
}
ros_message!(DiscSpeedCommand, "blade_dynamics", "DiscSpeedCommand");

/// `blade_dynamics/ExcitationCommand` (msg/ExcitationCommand.msg).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ExcitationCommand {
    /// F0 (N).
    pub amplitude: f64,
    /// Engine order EO (-).
    pub engine_order: f64,
    /// `paper`, `integrated`, or empty for unchanged.
    pub phase_form: String,
}
ros_message!(ExcitationCommand, "blade_dynamics", "ExcitationCommand");

/// `blade_dynamics/SimulationStats` (msg/SimulationStats.msg).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SimulationStats {
    /// Stamp: simulated time.
    pub header: Header,
    /// Simulated time (s).
    pub simulated_time: f64,
    /// Wall time since start (s).
    pub wall_time: f64,
    /// Achieved real-time factor over the last stats period (-).
    pub real_time_factor: f64,
    /// Target real-time factor (-); 0 = as fast as possible.
    pub target_real_time_factor: f64,
    /// Integration steps.
    pub steps: u64,
    /// Contact transitions.
    pub transitions: u64,
    /// Late publication instants.
    pub overruns: u64,
    /// Samples dropped at a full queue.
    pub dropped_samples: u64,
    /// No overrun or drop in the last period.
    pub keeping_up: bool,
}
ros_message!(SimulationStats, "blade_dynamics", "SimulationStats");

/// `blade_dynamics/SimulationEvent` (msg/SimulationEvent.msg).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SimulationEvent {
    /// Stamp: simulated time at which it took effect.
    pub header: Header,
    /// Number of this event since the node started.
    pub sequence: u64,
    /// [`SimulationEvent::START`] ... [`SimulationEvent::RESUME`].
    pub kind: u8,
    /// Integration steps done before it took effect.
    pub step: u64,
    /// Target ω (rad/s) of a DISC_SPEED event, else NaN.
    pub target_speed: f64,
    /// Ramp time (s) of a DISC_SPEED event, else NaN.
    pub ramp_time: f64,
    /// The parameters in force after it (ROS 2 parameters YAML).
    pub parameters: String,
}
ros_message!(SimulationEvent, "blade_dynamics", "SimulationEvent");

impl SimulationEvent {
    /// The simulation started.
    pub const START: u8 = 0;
    /// It was reset to t = 0.
    pub const RESET: u8 = 1;
    /// A disc speed command took effect.
    pub const DISC_SPEED: u8 = 2;
    /// An excitation command took effect.
    pub const EXCITATION: u8 = 3;
    /// A parameter set took effect.
    pub const PARAMETERS: u8 = 4;
    /// Stepping paused.
    pub const PAUSE: u8 = 5;
    /// Stepping resumed.
    pub const RESUME: u8 = 6;
}

/// `std_msgs/Float64`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Float64 {
    /// The value.
    pub data: f64,
}
ros_message!(Float64, "std_msgs", "Float64");

/// `rosgraph_msgs/Clock`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Clock {
    /// Simulated time.
    pub clock: Time,
}
ros_message!(Clock, "rosgraph_msgs", "Clock");

/// `sensor_msgs/JointState`: joints `blade` and `damper`, position = displacement relative to
/// the disc (m), velocity (m/s), effort = force on the body from the contact (N).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct JointState {
    /// Stamp: simulated time.
    pub header: Header,
    /// Joint names.
    pub name: Vec<String>,
    /// Positions (m).
    pub position: Vec<f64>,
    /// Velocities (m/s).
    pub velocity: Vec<f64>,
    /// Efforts (N).
    pub effort: Vec<f64>,
}
ros_message!(JointState, "sensor_msgs", "JointState");

/// `geometry_msgs/Vector3`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vector3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `geometry_msgs/Wrench`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Wrench {
    /// Force (N).
    pub force: Vector3,
    /// Torque (N m).
    pub torque: Vector3,
}

/// `geometry_msgs/WrenchStamped`: the contact force on the blade's platform in the `disc`
/// frame: `force.y` = tangential friction force on the blade (−f1), `force.z` = normal load N.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct WrenchStamped {
    /// Stamp: simulated time.
    pub header: Header,
    /// The wrench.
    pub wrench: Wrench,
}
ros_message!(WrenchStamped, "geometry_msgs", "WrenchStamped");

/// CDR encapsulation header of little-endian plain CDR (`CDR_LE`).
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// `m` as CDR little endian with its encapsulation header.
pub fn cdr<M: RosMessage>(m: &M) -> Vec<u8> {
    let mut out = CDR_LE_HEADER.to_vec();
    // Writing to a Vec fails only if a type cannot be serialised, which ours all can.
    if let Err(e) = cdr_encoding::to_writer::<M, byteorder::LittleEndian, _>(&mut out, m) {
        unreachable!("CDR serialisation of {} failed: {e}", M::NAME);
    }
    out
}

/// Decodes CDR with its encapsulation header (either byte order).
pub fn from_cdr<M: RosMessage>(data: &[u8]) -> Result<M, String> {
    if data.len() < 4 {
        return Err(format!("{} bytes: shorter than the CDR header", data.len()));
    }
    let body = &data[4..];
    let r = match data[1] {
        0x01 | 0x03 => cdr_encoding::from_bytes::<M, byteorder::LittleEndian>(body),
        0x00 | 0x02 => cdr_encoding::from_bytes::<M, byteorder::BigEndian>(body),
        k => return Err(format!("encapsulation kind {k:#04x}: not plain CDR")),
    };
    r.map(|(m, _)| m)
        .map_err(|e| format!("{}: {e}", M::full_name()))
}
