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
