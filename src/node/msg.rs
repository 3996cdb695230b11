//! The node's side of the messages: the message layouts (`crate::msg`, re-exported here) with
//! their DDS type names for ros2-client, and the services the node serves.

pub use crate::msg::*;
use ros2_client::MessageTypeName;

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

// ---------------------------------------------------------------------------------------------
// Services: std_srvs/Trigger, the simulation_interfaces services (release 1.x), the parameter
// services and GetTypeDescription. Their types, texts and hashes are generated
// (`crate::msg::SERVICES`); so are the wire types of the first two groups, and their
// `RosService` below.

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

include!(concat!(env!("OUT_DIR"), "/services_node.rs"));

impl SimResult {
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

// The parameter services (rcl_interfaces), which the node serves itself
// (`node::parameter_services`): the wire types are ros2-client's.

use ros2_client::rcl_interfaces as rcl;

/// `RosService` of a service whose wire types are a crate's own.
macro_rules! external_wire_types {
    ($($svc:ident: $req:ty, $resp:ty;)*) => {
        $(impl RosService for $svc {
            type Request = $req;
            type Response = $resp;
        })*
    };
}

external_wire_types! {
    ListParameters: rcl::ListParametersRequest, rcl::ListParametersResponse;
    GetParameters: rcl::GetParametersRequest, rcl::GetParametersResponse;
    GetParameterTypes: rcl::GetParameterTypesRequest, rcl::GetParameterTypesResponse;
    SetParameters: rcl::SetParametersRequest, rcl::SetParametersResponse;
    SetParametersAtomically: rcl::SetParametersRequest, rcl::SetParametersAtomicallyResponse;
    DescribeParameters: rcl::DescribeParametersRequest, rcl::DescribeParametersResponse;
}
