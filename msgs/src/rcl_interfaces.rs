//! `rcl_interfaces`: the parameter messages and the six parameter services every ROS 2
//! node serves (`ros2 param get/set/list/describe` talk to them), plus `/parameter_events`.
//! A service is two message types, `pkg/srv/Name_Request` and `pkg/srv/Name_Response`,
//! as rosidl splits the `.srv` file; on DDS they are `pkg::srv::dds_::Name_Request_`.

use crate::message::srv_half;
use crate::{ros_message, Time};

/// rcl_interfaces/msg/ParameterType constants (the `type` byte of a value).
pub mod parameter_type {
    pub const NOT_SET: u8 = 0;
    pub const BOOL: u8 = 1;
    pub const INTEGER: u8 = 2;
    pub const DOUBLE: u8 = 3;
    pub const STRING: u8 = 4;
    pub const BYTE_ARRAY: u8 = 5;
    pub const BOOL_ARRAY: u8 = 6;
    pub const INTEGER_ARRAY: u8 = 7;
    pub const DOUBLE_ARRAY: u8 = 8;
    pub const STRING_ARRAY: u8 = 9;
}

ros_message! {
    /// A parameter value: `type` says which field holds it.
    pub struct ParameterValue = "rcl_interfaces/msg/ParameterValue", "../defs/rcl_interfaces/msg/ParameterValue.msg", deps [] {
        #[serde(rename = "type")]
        pub type_: u8,
        pub bool_value: bool,
        pub integer_value: i64,
        pub double_value: f64,
        pub string_value: String,
        pub byte_array_value: Vec<u8>,
        pub bool_array_value: Vec<bool>,
        pub integer_array_value: Vec<i64>,
        pub double_array_value: Vec<f64>,
        pub string_array_value: Vec<String>,
    }
}

ros_message! {
    /// A named parameter value.
    pub struct Parameter = "rcl_interfaces/msg/Parameter", "../defs/rcl_interfaces/msg/Parameter.msg", deps [ParameterValue] {
        pub name: String,
        pub value: ParameterValue,
    }
}

ros_message! {
    /// The allowed interval of a double parameter (`step` 0: continuous).
    pub struct FloatingPointRange = "rcl_interfaces/msg/FloatingPointRange", "../defs/rcl_interfaces/msg/FloatingPointRange.msg", deps [] {
        pub from_value: f64,
        pub to_value: f64,
        pub step: f64,
    }
}

ros_message! {
    /// The allowed interval of an integer parameter (`step` 0: any integer).
    pub struct IntegerRange = "rcl_interfaces/msg/IntegerRange", "../defs/rcl_interfaces/msg/IntegerRange.msg", deps [] {
        pub from_value: i64,
        pub to_value: i64,
        pub step: u64,
    }
}

ros_message! {
    /// What `ros2 param describe` prints.
    pub struct ParameterDescriptor = "rcl_interfaces/msg/ParameterDescriptor", "../defs/rcl_interfaces/msg/ParameterDescriptor.msg", deps [FloatingPointRange, IntegerRange] {
        pub name: String,
        #[serde(rename = "type")]
        pub type_: u8,
        pub description: String,
        pub additional_constraints: String,
        pub read_only: bool,
        pub dynamic_typing: bool,
        pub floating_point_range: Vec<FloatingPointRange>,
        pub integer_range: Vec<IntegerRange>,
    }
}

ros_message! {
    /// The outcome of setting one parameter (or an atomic set).
    pub struct SetParametersResult = "rcl_interfaces/msg/SetParametersResult", "../defs/rcl_interfaces/msg/SetParametersResult.msg", deps [] {
        pub successful: bool,
        pub reason: String,
    }
}

ros_message! {
    /// Parameter names and the dotted prefixes among them.
    pub struct ListParametersResult = "rcl_interfaces/msg/ListParametersResult", "../defs/rcl_interfaces/msg/ListParametersResult.msg", deps [] {
        pub names: Vec<String>,
        pub prefixes: Vec<String>,
    }
}

ros_message! {
    /// Published on `/parameter_events` when parameters are declared, changed or deleted.
    pub struct ParameterEvent = "rcl_interfaces/msg/ParameterEvent", "../defs/rcl_interfaces/msg/ParameterEvent.msg", deps [Time, Parameter] {
        pub stamp: Time,
        pub node: String,
        pub new_parameters: Vec<Parameter>,
        pub changed_parameters: Vec<Parameter>,
        pub deleted_parameters: Vec<Parameter>,
    }
}

/// Defines the request and response types of one service from its `.srv` file.
macro_rules! service {
    ($srv:literal, $file:literal,
     $req:ident [$($rdep:ty),*] { $( pub $rf:ident : $rt:ty ),* $(,)? },
     $resp:ident [$($pdep:ty),*] { $( pub $pf:ident : $pt:ty ),* $(,)? }) => {
        ros_message! {
            #[doc = concat!("The request of ", $srv, ".")]
            pub struct $req = concat!($srv, "_Request"), text srv_half(include_str!($file), false), deps [$($rdep),*] {
                $( pub $rf: $rt ),*
            }
        }
        ros_message! {
            #[doc = concat!("The response of ", $srv, ".")]
            pub struct $resp = concat!($srv, "_Response"), text srv_half(include_str!($file), true), deps [$($pdep),*] {
                $( pub $pf: $pt ),*
            }
        }
    };
}

service!("rcl_interfaces/srv/GetParameters", "../defs/rcl_interfaces/srv/GetParameters.srv",
    GetParametersRequest [] { pub names: Vec<String> },
    GetParametersResponse [ParameterValue] { pub values: Vec<ParameterValue> });
service!("rcl_interfaces/srv/GetParameterTypes", "../defs/rcl_interfaces/srv/GetParameterTypes.srv",
    GetParameterTypesRequest [] { pub names: Vec<String> },
    GetParameterTypesResponse [] { pub types: Vec<u8> });
service!("rcl_interfaces/srv/ListParameters", "../defs/rcl_interfaces/srv/ListParameters.srv",
    ListParametersRequest [] { pub prefixes: Vec<String>, pub depth: u64 },
    ListParametersResponse [ListParametersResult] { pub result: ListParametersResult });
service!("rcl_interfaces/srv/SetParameters", "../defs/rcl_interfaces/srv/SetParameters.srv",
    SetParametersRequest [Parameter] { pub parameters: Vec<Parameter> },
    SetParametersResponse [SetParametersResult] { pub results: Vec<SetParametersResult> });
service!("rcl_interfaces/srv/SetParametersAtomically", "../defs/rcl_interfaces/srv/SetParametersAtomically.srv",
    SetParametersAtomicallyRequest [Parameter] { pub parameters: Vec<Parameter> },
    SetParametersAtomicallyResponse [SetParametersResult] { pub result: SetParametersResult });
service!("rcl_interfaces/srv/DescribeParameters", "../defs/rcl_interfaces/srv/DescribeParameters.srv",
    DescribeParametersRequest [] { pub names: Vec<String> },
    DescribeParametersResponse [ParameterDescriptor] { pub descriptors: Vec<ParameterDescriptor> });
