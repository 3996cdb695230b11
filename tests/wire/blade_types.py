"""Hand-written IDL types of the node's topics for a Cyclone DDS peer (static types: ros2-client
sends no XTypes type information, so dynamic tools cannot decode our topics)."""
from dataclasses import dataclass, field
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import float64, int32, int64, uint32, uint8, uint64, sequence


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@dataclass
class BladeState(IdlStruct, typename="blade_dynamics::msg::dds_::BladeState_"):
    header: Header
    blade_displacement: float64
    blade_velocity: float64
    damper_displacement: float64
    damper_velocity: float64
    relative_displacement: float64
    normal_load: float64
    friction_force: float64
    contact_state: uint8
    disc_speed: float64
    disc_acceleration: float64
    excitation_force: float64
    undamped_blade_displacement: float64


@dataclass
class BladeStateBatch(IdlStruct, typename="blade_dynamics::msg::dds_::BladeStateBatch_"):
    header: Header
    sample_period: float64
    blade_displacement: sequence[float64]
    blade_velocity: sequence[float64]
    damper_displacement: sequence[float64]
    normal_load: sequence[float64]
    friction_force: sequence[float64]
    contact_state: sequence[uint8]
    disc_speed: sequence[float64]
    excitation_force: sequence[float64]
    undamped_blade_displacement: sequence[float64]


@dataclass
class DiscSpeedCommand(IdlStruct, typename="blade_dynamics::msg::dds_::DiscSpeedCommand_"):
    target_speed: float64
    ramp_time: float64


@dataclass
class ExcitationCommand(IdlStruct, typename="blade_dynamics::msg::dds_::ExcitationCommand_"):
    amplitude: float64
    engine_order: float64
    phase_form: str


@dataclass
class SimulationStats(IdlStruct, typename="blade_dynamics::msg::dds_::SimulationStats_"):
    header: Header
    simulated_time: float64
    wall_time: float64
    real_time_factor: float64
    target_real_time_factor: float64
    steps: uint64
    transitions: uint64
    overruns: uint64
    dropped_samples: uint64
    keeping_up: bool


@dataclass
class Float64(IdlStruct, typename="std_msgs::msg::dds_::Float64_"):
    data: float64


@dataclass
class ShortFloat64(IdlStruct, typename="std_msgs::msg::dds_::Float64_"):
    """Not a Float64 on the wire: one byte where eight are due (an undecodable command)."""
    data: uint8


@dataclass
class Clock(IdlStruct, typename="rosgraph_msgs::msg::dds_::Clock_"):
    clock: Time


@dataclass
class JointState(IdlStruct, typename="sensor_msgs::msg::dds_::JointState_"):
    header: Header
    name: sequence[str]
    position: sequence[float64]
    velocity: sequence[float64]
    effort: sequence[float64]


@dataclass
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64
    y: float64
    z: float64


@dataclass
class Wrench(IdlStruct, typename="geometry_msgs::msg::dds_::Wrench_"):
    force: Vector3
    torque: Vector3


@dataclass
class WrenchStamped(IdlStruct, typename="geometry_msgs::msg::dds_::WrenchStamped_"):
    header: Header
    wrench: Wrench


@dataclass
class Log(IdlStruct, typename="rcl_interfaces::msg::dds_::Log_"):
    stamp: Time
    level: uint8
    name: str
    msg: str
    file: str
    function: str
    line: uint32


@dataclass
class ParameterValue(IdlStruct, typename="rcl_interfaces::msg::dds_::ParameterValue_"):
    type: uint8
    bool_value: bool
    integer_value: int64
    double_value: float64
    string_value: str
    byte_array_value: sequence[uint8]
    bool_array_value: sequence[bool]
    integer_array_value: sequence[int64]
    double_array_value: sequence[float64]
    string_array_value: sequence[str]


@dataclass
class Parameter(IdlStruct, typename="rcl_interfaces::msg::dds_::Parameter_"):
    name: str
    value: ParameterValue


@dataclass
class SetParametersRequest(IdlStruct, typename="rcl_interfaces::srv::dds_::SetParameters_Request_"):
    parameters: sequence[Parameter]


@dataclass
class SetParametersResult(IdlStruct, typename="rcl_interfaces::msg::dds_::SetParametersResult_"):
    successful: bool
    reason: str


@dataclass
class SetParametersResponse(IdlStruct, typename="rcl_interfaces::srv::dds_::SetParameters_Response_"):
    results: sequence[SetParametersResult]


def double_parameter(name, value):
    """A rcl_interfaces/Parameter of type double (PARAMETER_DOUBLE = 3)."""
    return Parameter(name=name, value=ParameterValue(
        type=3, bool_value=False, integer_value=0, double_value=value, string_value="",
        byte_array_value=[], bool_array_value=[], integer_array_value=[], double_array_value=[],
        string_array_value=[]))


# ---------------------------------------------------------------------------------------------
# Services (tests/wire/control_peer.py): std_srvs/Trigger and simulation_interfaces (1.x).
# Plain payload: the DDS-RPC "enhanced" mapping of rmw_fastrtps_cpp (the request id travels in
# inline QoS, which this peer does not set; the node falls back to the sample's own identity).
from cyclonedds.idl.types import uint16  # noqa: E402


@dataclass
class TriggerRequest(IdlStruct, typename="std_srvs::srv::dds_::Trigger_Request_"):
    structure_needs_at_least_one_member: uint8


@dataclass
class TriggerResponse(IdlStruct, typename="std_srvs::srv::dds_::Trigger_Response_"):
    success: bool
    message: str


@dataclass
class SimResult(IdlStruct, typename="simulation_interfaces::msg::dds_::Result_"):
    result: uint8
    error_message: str


@dataclass
class SimulationState(IdlStruct, typename="simulation_interfaces::msg::dds_::SimulationState_"):
    state: uint8


@dataclass
class SimulatorFeatures(IdlStruct, typename="simulation_interfaces::msg::dds_::SimulatorFeatures_"):
    features: sequence[uint16]
    spawn_formats: sequence[str]
    custom_info: str


@dataclass
class StepSimulationRequest(IdlStruct, typename="simulation_interfaces::srv::dds_::StepSimulation_Request_"):
    steps: uint64


@dataclass
class StepSimulationResponse(IdlStruct, typename="simulation_interfaces::srv::dds_::StepSimulation_Response_"):
    result: SimResult


@dataclass
class ResetSimulationRequest(IdlStruct, typename="simulation_interfaces::srv::dds_::ResetSimulation_Request_"):
    scope: uint8


@dataclass
class ResetSimulationResponse(IdlStruct, typename="simulation_interfaces::srv::dds_::ResetSimulation_Response_"):
    result: SimResult


@dataclass
class GetSimulationStateRequest(IdlStruct, typename="simulation_interfaces::srv::dds_::GetSimulationState_Request_"):
    structure_needs_at_least_one_member: uint8


@dataclass
class GetSimulationStateResponse(IdlStruct, typename="simulation_interfaces::srv::dds_::GetSimulationState_Response_"):
    state: SimulationState
    result: SimResult


@dataclass
class SetSimulationStateRequest(IdlStruct, typename="simulation_interfaces::srv::dds_::SetSimulationState_Request_"):
    state: SimulationState


@dataclass
class SetSimulationStateResponse(IdlStruct, typename="simulation_interfaces::srv::dds_::SetSimulationState_Response_"):
    result: SimResult


@dataclass
class GetSimulatorFeaturesRequest(IdlStruct, typename="simulation_interfaces::srv::dds_::GetSimulatorFeatures_Request_"):
    structure_needs_at_least_one_member: uint8


@dataclass
class GetSimulatorFeaturesResponse(IdlStruct, typename="simulation_interfaces::srv::dds_::GetSimulatorFeatures_Response_"):
    features: SimulatorFeatures


# The same services in rmw_cyclonedds_cpp's mapping: every request and reply payload starts
# with `uint64 guid; int64 seq` (the reply echoes the request's), then the fields. Same DDS type
# names as above: one process uses one mapping.
@dataclass
class CycloneTriggerRequest(IdlStruct, typename="std_srvs::srv::dds_::Trigger_Request_"):
    guid: uint64
    seq: int64
    structure_needs_at_least_one_member: uint8


@dataclass
class CycloneTriggerResponse(IdlStruct, typename="std_srvs::srv::dds_::Trigger_Response_"):
    guid: uint64
    seq: int64
    success: bool
    message: str


@dataclass
class CycloneStepSimulationRequest(IdlStruct, typename="simulation_interfaces::srv::dds_::StepSimulation_Request_"):
    guid: uint64
    seq: int64
    steps: uint64


@dataclass
class CycloneStepSimulationResponse(IdlStruct, typename="simulation_interfaces::srv::dds_::StepSimulation_Response_"):
    guid: uint64
    seq: int64
    result: SimResult


@dataclass
class CycloneResetSimulationRequest(IdlStruct, typename="simulation_interfaces::srv::dds_::ResetSimulation_Request_"):
    guid: uint64
    seq: int64
    scope: uint8


@dataclass
class CycloneResetSimulationResponse(IdlStruct, typename="simulation_interfaces::srv::dds_::ResetSimulation_Response_"):
    guid: uint64
    seq: int64
    result: SimResult


@dataclass
class CycloneGetSimulationStateRequest(IdlStruct, typename="simulation_interfaces::srv::dds_::GetSimulationState_Request_"):
    guid: uint64
    seq: int64
    structure_needs_at_least_one_member: uint8


@dataclass
class CycloneGetSimulationStateResponse(IdlStruct, typename="simulation_interfaces::srv::dds_::GetSimulationState_Response_"):
    guid: uint64
    seq: int64
    state: SimulationState
    result: SimResult


@dataclass
class CycloneSetSimulationStateRequest(IdlStruct, typename="simulation_interfaces::srv::dds_::SetSimulationState_Request_"):
    guid: uint64
    seq: int64
    state: SimulationState


@dataclass
class CycloneSetSimulationStateResponse(IdlStruct, typename="simulation_interfaces::srv::dds_::SetSimulationState_Response_"):
    guid: uint64
    seq: int64
    result: SimResult


@dataclass
class CycloneGetSimulatorFeaturesRequest(IdlStruct, typename="simulation_interfaces::srv::dds_::GetSimulatorFeatures_Request_"):
    guid: uint64
    seq: int64
    structure_needs_at_least_one_member: uint8


@dataclass
class CycloneGetSimulatorFeaturesResponse(IdlStruct, typename="simulation_interfaces::srv::dds_::GetSimulatorFeatures_Response_"):
    guid: uint64
    seq: int64
    features: SimulatorFeatures


@dataclass
class SimulationEvent(IdlStruct, typename="blade_dynamics::msg::dds_::SimulationEvent_"):
    header: Header
    sequence: uint64
    kind: uint8
    step: uint64
    target_speed: float64
    ramp_time: float64
    parameters: str
