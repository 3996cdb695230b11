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
    /// The type name for ros2-client (DDS name `PACKAGE::msg::dds_::NAME_`).
    fn type_name() -> MessageTypeName {
        MessageTypeName::new(Self::PACKAGE, Self::NAME)
    }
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
