//! ROS 2 message types on the wire: ours (`msg/*.msg`) and the standard ones the node uses.
//!
//! Each struct's fields are those of its `.msg` file in the same order with the same types
//! (checked by `tests/messages.rs`), so that CDR serialisation by serde matches what rosidl
//! generates. A ROS 2 subscriber matches on the DDS type name `pkg::msg::dds_::Type_`, which
//! [`RosMessage::type_name`] gives.

use ros2_client::MessageTypeName;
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
    /// The type name for ros2-client (DDS name `PACKAGE::msg::dds_::NAME_`).
    fn type_name() -> MessageTypeName {
        MessageTypeName::new(Self::PACKAGE, Self::NAME)
    }
}

/// The `.msg` definitions of every message type the node sends or receives and of the types
/// they contain, as `("pkg/Name", text)`: ours are the files in `msg/`; the standard ones are
/// those of ROS 2 Humble and later (comments left out). Bags embed them (see
/// [`concatenated_definition`]); `tests/messages.rs` parses each with the ROS 2 IDL parser.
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

macro_rules! ros_message {
    ($ty:ident, $pkg:literal, $name:literal) => {
        impl RosMessage for $ty {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $name;
        }
    };
}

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

// ---------------------------------------------------------------------------------------------
// Services: std_srvs/Trigger and the simulation_interfaces services (release 1.x).

/// A ROS 2 service type: `pkg/srv/Name` with its request and response messages.
pub trait RosService {
    /// Package.
    const PACKAGE: &'static str;
    /// Service name.
    const NAME: &'static str;
    /// The `.srv` text.
    const DEFINITION: &'static str;
    /// Request message.
    type Request: ros2_client::Message + Clone + Send + Sync + 'static;
    /// Response message.
    type Response: ros2_client::Message + Send + Sync + 'static;
    /// The type name for ros2-client (DDS `pkg::srv::dds_::Name_Request_` / `_Response_`).
    fn type_name() -> ros2_client::ServiceTypeName {
        ros2_client::ServiceTypeName::new(Self::PACKAGE, Self::NAME)
    }
}

macro_rules! ros_service {
    ($svc:ident, $pkg:literal, $name:literal, $req:ty, $resp:ty, $def:expr) => {
        #[doc = concat!("`", $pkg, "/srv/", $name, "`.")]
        #[derive(Debug, Clone, Copy)]
        pub struct $svc;
        impl RosService for $svc {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $name;
            const DEFINITION: &'static str = $def;
            type Request = $req;
            type Response = $resp;
        }
    };
}

/// An empty request: rosidl gives an empty structure this one member, one byte on the wire.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EmptyRequest {
    /// Always 0.
    pub structure_needs_at_least_one_member: u8,
}

/// `std_srvs/Trigger` response.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TriggerResponse {
    /// Whether it worked.
    pub success: bool,
    /// What happened, or why not.
    pub message: String,
}

ros_service!(
    Trigger,
    "std_srvs",
    "Trigger",
    EmptyRequest,
    TriggerResponse,
    "---\nbool success   # indicate successful run of triggered service\nstring message # informational, e.g. for error messages\n"
);

/// `simulation_interfaces/Result`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SimResult {
    /// [`SimResult::RESULT_OK`] and the other codes.
    pub result: u8,
    /// Why, when it failed.
    pub error_message: String,
}
ros_message!(SimResult, "simulation_interfaces", "Result");

impl SimResult {
    /// The feature is not supported.
    pub const RESULT_FEATURE_UNSUPPORTED: u8 = 0;
    /// Done.
    pub const RESULT_OK: u8 = 1;
    /// No match for the input.
    pub const RESULT_NOT_FOUND: u8 = 2;
    /// Wrong state for the call.
    pub const RESULT_INCORRECT_STATE: u8 = 3;
    /// Could not be done; see the message.
    pub const RESULT_OPERATION_FAILED: u8 = 4;

    /// Success with a message.
    pub fn ok(message: impl Into<String>) -> Self {
        Self {
            result: Self::RESULT_OK,
            error_message: message.into(),
        }
    }

    /// Failure `code` with its reason.
    pub fn failed(code: u8, message: impl Into<String>) -> Self {
        Self {
            result: code,
            error_message: message.into(),
        }
    }
}

/// `simulation_interfaces/SimulationState`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SimulationState {
    /// [`SimulationState::STATE_STOPPED`] and the others.
    pub state: u8,
}
ros_message!(SimulationState, "simulation_interfaces", "SimulationState");

impl SimulationState {
    /// Stopped: paused at t = 0 after a reset.
    pub const STATE_STOPPED: u8 = 0;
    /// Playing.
    pub const STATE_PLAYING: u8 = 1;
    /// Paused.
    pub const STATE_PAUSED: u8 = 2;
    /// The simulator is quitting.
    pub const STATE_QUITTING: u8 = 3;
    /// No world loaded.
    pub const STATE_NO_WORLD: u8 = 4;
    /// A world is loading.
    pub const STATE_LOADING_WORLD: u8 = 5;
}

/// `simulation_interfaces/SimulatorFeatures`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SimulatorFeatures {
    /// Feature codes ([`SimulatorFeatures::SIMULATION_RESET`] ...).
    pub features: Vec<u16>,
    /// Spawn formats (none here).
    pub spawn_formats: Vec<String>,
    /// Free text.
    pub custom_info: String,
}
ros_message!(
    SimulatorFeatures,
    "simulation_interfaces",
    "SimulatorFeatures"
);

impl SimulatorFeatures {
    /// ResetSimulation.
    pub const SIMULATION_RESET: u8 = 20;
    /// ResetSimulation with SCOPE_TIME.
    pub const SIMULATION_RESET_TIME: u8 = 21;
    /// ResetSimulation with SCOPE_STATE.
    pub const SIMULATION_RESET_STATE: u8 = 22;
    /// GetSimulationState.
    pub const SIMULATION_STATE_GETTING: u8 = 24;
    /// SetSimulationState.
    pub const SIMULATION_STATE_SETTING: u8 = 25;
    /// SetSimulationState to STATE_PAUSED.
    pub const SIMULATION_STATE_PAUSE: u8 = 26;
    /// StepSimulation with steps = 1.
    pub const STEP_SIMULATION_SINGLE: u8 = 31;
    /// StepSimulation with steps > 1.
    pub const STEP_SIMULATION_MULTIPLE: u8 = 32;
}

/// `simulation_interfaces/ResetSimulation` request.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ResetSimulationRequest {
    /// Bit field of SCOPE_* values.
    pub scope: u8,
}

impl ResetSimulationRequest {
    /// Same as SCOPE_ALL.
    pub const SCOPE_DEFAULT: u8 = 0;
    /// Simulation time.
    pub const SCOPE_TIME: u8 = 1;
    /// State.
    pub const SCOPE_STATE: u8 = 2;
    /// Spawned entities.
    pub const SCOPE_SPAWNED: u8 = 4;
    /// Everything.
    pub const SCOPE_ALL: u8 = 255;
}

/// A response holding only a `Result`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ResultResponse {
    /// The result.
    pub result: SimResult,
}

/// `simulation_interfaces/StepSimulation` request.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StepSimulationRequest {
    /// Integration steps to advance.
    pub steps: u64,
}

/// `simulation_interfaces/GetSimulationState` response.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct GetSimulationStateResponse {
    /// The state.
    pub state: SimulationState,
    /// The result.
    pub result: SimResult,
}

/// `simulation_interfaces/SetSimulationState` request.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct SetSimulationStateRequest {
    /// The target state.
    pub state: SimulationState,
}

/// `SetSimulationState` result code: already in the target state.
pub const ALREADY_IN_TARGET_STATE: u8 = 101;
/// `SetSimulationState` result code: the transition failed.
pub const STATE_TRANSITION_ERROR: u8 = 102;
/// `SetSimulationState` result code: a transition that is not allowed.
pub const INCORRECT_TRANSITION: u8 = 103;

/// `simulation_interfaces/GetSimulatorFeatures` response.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct GetSimulatorFeaturesResponse {
    /// The features.
    pub features: SimulatorFeatures,
}

impl ros2_client::Message for EmptyRequest {}
impl ros2_client::Message for TriggerResponse {}
impl ros2_client::Message for ResetSimulationRequest {}
impl ros2_client::Message for ResultResponse {}
impl ros2_client::Message for StepSimulationRequest {}
impl ros2_client::Message for GetSimulationStateResponse {}
impl ros2_client::Message for SetSimulationStateRequest {}
impl ros2_client::Message for GetSimulatorFeaturesResponse {}

ros_service!(
    ResetSimulation,
    "simulation_interfaces",
    "ResetSimulation",
    ResetSimulationRequest,
    ResultResponse,
    include_str!("../../msg/simulation_interfaces/srv/ResetSimulation.srv")
);
ros_service!(
    StepSimulation,
    "simulation_interfaces",
    "StepSimulation",
    StepSimulationRequest,
    ResultResponse,
    include_str!("../../msg/simulation_interfaces/srv/StepSimulation.srv")
);
ros_service!(
    GetSimulationState,
    "simulation_interfaces",
    "GetSimulationState",
    EmptyRequest,
    GetSimulationStateResponse,
    include_str!("../../msg/simulation_interfaces/srv/GetSimulationState.srv")
);
ros_service!(
    SetSimulationState,
    "simulation_interfaces",
    "SetSimulationState",
    SetSimulationStateRequest,
    ResultResponse,
    include_str!("../../msg/simulation_interfaces/srv/SetSimulationState.srv")
);
ros_service!(
    GetSimulatorFeatures,
    "simulation_interfaces",
    "GetSimulatorFeatures",
    EmptyRequest,
    GetSimulatorFeaturesResponse,
    include_str!("../../msg/simulation_interfaces/srv/GetSimulatorFeatures.srv")
);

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

// The parameter services (rcl_interfaces), which the node serves itself
// (`node::parameter_services`); the wire types are ros2-client's.

use ros2_client::rcl_interfaces as rcl;

ros_service!(
    ListParameters,
    "rcl_interfaces",
    "ListParameters",
    rcl::ListParametersRequest,
    rcl::ListParametersResponse,
    "uint64 DEPTH_RECURSIVE=0\nstring[] prefixes\nuint64 depth\n---\nListParametersResult result\n"
);
ros_service!(
    GetParameters,
    "rcl_interfaces",
    "GetParameters",
    rcl::GetParametersRequest,
    rcl::GetParametersResponse,
    "string[] names\n---\nParameterValue[] values\n"
);
ros_service!(
    GetParameterTypes,
    "rcl_interfaces",
    "GetParameterTypes",
    rcl::GetParameterTypesRequest,
    rcl::GetParameterTypesResponse,
    "string[] names\n---\nuint8[] types\n"
);
ros_service!(
    SetParameters,
    "rcl_interfaces",
    "SetParameters",
    rcl::SetParametersRequest,
    rcl::SetParametersResponse,
    "Parameter[] parameters\n---\nSetParametersResult[] results\n"
);
ros_service!(
    SetParametersAtomically,
    "rcl_interfaces",
    "SetParametersAtomically",
    rcl::SetParametersRequest,
    rcl::SetParametersAtomicallyResponse,
    "Parameter[] parameters\n---\nSetParametersResult result\n"
);
ros_service!(
    DescribeParameters,
    "rcl_interfaces",
    "DescribeParameters",
    rcl::DescribeParametersRequest,
    rcl::DescribeParametersResponse,
    "string[] names\n---\nParameterDescriptor[] descriptors\n"
);

/// The `.msg` files of `rcl_interfaces` the parameter services use (Kilted; comments left out).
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
];
