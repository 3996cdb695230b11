//! The node's side of the messages: the message layouts (`crate::msg`, re-exported here) with
//! their DDS type names for ros2-client, and the services the node serves.

pub use crate::msg::*;
use ros2_client::MessageTypeName;
use serde::{Deserialize, Serialize};

/// A message layout's type name for ros2-client (DDS name `PACKAGE::msg::dds_::NAME_`).
pub trait DdsTypeName {
    /// The type name.
    fn type_name() -> MessageTypeName;
}

impl<M: RosMessage> DdsTypeName for M {
    fn type_name() -> MessageTypeName {
        MessageTypeName::new(M::PACKAGE, M::NAME)
    }
}

/// `RosMessage` for a layout: `ros_message!(Type, "pkg", "Name")`.
macro_rules! ros_message {
    ($ty:ident, $pkg:literal, $name:literal) => {
        impl RosMessage for $ty {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $name;
            const FULL_NAME: &'static str = concat!($pkg, "/", $name);
        }
    };
}

// ---------------------------------------------------------------------------------------------
// Services: std_srvs/Trigger and the simulation_interfaces services (release 1.x).

/// A ROS 2 service type: `pkg/srv/Name` with its request and response messages.
pub trait RosService: ServiceDefinition {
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
        impl ServiceDefinition for $svc {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $name;
            const DEFINITION: &'static str = $def;
        }
        impl RosService for $svc {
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
