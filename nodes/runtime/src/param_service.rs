//! The six parameter services of a ROS 2 node (`rcl_interfaces/srv/*Parameters*`) answered
//! from a [`ParamSet`], shaped as rclcpp's `ParameterService` answers them, and the
//! `/parameter_events` messages that report changes. No DDS here: the node's transport
//! hands requests in and sends the responses out.
//!
//! rclcpp behaviour kept: `get_parameters` and `describe_parameters` answer an empty list
//! when any name is undeclared (rclcpp catches `ParameterNotDeclaredException`);
//! `get_parameter_types` answers `PARAMETER_NOT_SET` for an undeclared name;
//! `list_parameters` applies prefixes and depth with `.` as separator and reports the
//! prefixes of the names it lists; `set_parameters` sets each parameter on its own,
//! `set_parameters_atomically` all or none. A set is validated exactly as the file loader
//! validates (via [`ParamSet::validate`]), and a parameter declared `fixed` is read-only.

use crate::param_error::ParamError;
use crate::param_set::ParamSet;
use crate::param_spec::Range;
use crate::param_value::{ParamType, ParamValue};
use balance_msgs::rcl_interfaces::{
    parameter_type as pt, DescribeParametersRequest, DescribeParametersResponse,
    FloatingPointRange, GetParameterTypesRequest, GetParameterTypesResponse, GetParametersRequest,
    GetParametersResponse, IntegerRange, ListParametersRequest, ListParametersResponse,
    ListParametersResult, Parameter, ParameterDescriptor, ParameterEvent, ParameterValue,
    SetParametersAtomicallyRequest, SetParametersAtomicallyResponse, SetParametersRequest,
    SetParametersResponse, SetParametersResult,
};

/// Where a run-time set comes from, in error messages.
pub const SERVICE_ORIGIN: &str = "set_parameters service";

/// The `ParameterType` byte of a type.
pub fn type_byte(t: ParamType) -> u8 {
    match t {
        ParamType::Bool => pt::BOOL,
        ParamType::Integer => pt::INTEGER,
        ParamType::Double => pt::DOUBLE,
        ParamType::String => pt::STRING,
        ParamType::BoolArray => pt::BOOL_ARRAY,
        ParamType::IntegerArray => pt::INTEGER_ARRAY,
        ParamType::DoubleArray => pt::DOUBLE_ARRAY,
        ParamType::StringArray => pt::STRING_ARRAY,
    }
}

/// A value as `rcl_interfaces/msg/ParameterValue`.
pub fn to_msg(v: &ParamValue) -> ParameterValue {
    let mut m = ParameterValue {
        type_: type_byte(v.param_type()),
        ..Default::default()
    };
    match v {
        ParamValue::Bool(b) => m.bool_value = *b,
        ParamValue::Integer(i) => m.integer_value = *i,
        ParamValue::Double(d) => m.double_value = *d,
        ParamValue::String(s) => m.string_value = s.clone(),
        ParamValue::BoolArray(x) => m.bool_array_value = x.clone(),
        ParamValue::IntegerArray(x) => m.integer_array_value = x.clone(),
        ParamValue::DoubleArray(x) => m.double_array_value = x.clone(),
        ParamValue::StringArray(x) => m.string_array_value = x.clone(),
    }
    m
}

/// A `ParameterValue` message as our value; `name` for the error. `PARAMETER_NOT_SET`
/// would undeclare the parameter and byte arrays have no use here: both are refused.
pub fn from_msg(name: &str, m: &ParameterValue) -> Result<ParamValue, ParamError> {
    let bad = |message: String| ParamError::BadValue {
        name: name.to_string(),
        origin: SERVICE_ORIGIN.to_string(),
        message,
    };
    Ok(match m.type_ {
        pt::BOOL => ParamValue::Bool(m.bool_value),
        pt::INTEGER => ParamValue::Integer(m.integer_value),
        pt::DOUBLE => ParamValue::Double(m.double_value),
        pt::STRING => ParamValue::String(m.string_value.clone()),
        pt::BOOL_ARRAY => ParamValue::BoolArray(m.bool_array_value.clone()),
        pt::INTEGER_ARRAY => ParamValue::IntegerArray(m.integer_array_value.clone()),
        pt::DOUBLE_ARRAY => ParamValue::DoubleArray(m.double_array_value.clone()),
        pt::STRING_ARRAY => ParamValue::StringArray(m.string_array_value.clone()),
        pt::NOT_SET => {
            return Err(bad(
                "type PARAMETER_NOT_SET would undeclare it: declared parameters cannot be deleted"
                    .into(),
            ))
        }
        pt::BYTE_ARRAY => {
            return Err(bad(
                "byte arrays are not a type any of this node's parameters has".into(),
            ))
        }
        other => {
            return Err(bad(format!(
                "unknown ParameterType {other}: expected 1..=9"
            )))
        }
    })
}

/// `get_parameters`: the values in request order; empty if any name is undeclared.
pub fn get(set: &ParamSet, req: &GetParametersRequest) -> GetParametersResponse {
    let values: Option<Vec<ParameterValue>> =
        req.names.iter().map(|n| set.get(n).map(to_msg)).collect();
    GetParametersResponse {
        values: values.unwrap_or_default(),
    }
}

/// `get_parameter_types`: each type, `PARAMETER_NOT_SET` for an undeclared name.
pub fn get_types(set: &ParamSet, req: &GetParameterTypesRequest) -> GetParameterTypesResponse {
    GetParameterTypesResponse {
        types: req
            .names
            .iter()
            .map(|n| set.spec(n).map_or(pt::NOT_SET, |s| type_byte(s.ty)))
            .collect(),
    }
}

/// `list_parameters`: rclcpp's `NodeParameters::list_parameters` (depth 0 is recursive).
pub fn list(set: &ParamSet, req: &ListParametersRequest) -> ListParametersResponse {
    let depth = req.depth;
    let dots = |s: &str| s.matches('.').count() as u64;
    let mut result = ListParametersResult::default();
    for name in set.names() {
        let all = req.prefixes.is_empty() && (depth == 0 || dots(name) < depth);
        let by_prefix = req.prefixes.iter().any(|p| {
            name == p
                || name
                    .strip_prefix(p.as_str())
                    .and_then(|rest| rest.strip_prefix('.'))
                    .is_some_and(|rest| depth == 0 || dots(rest) < depth)
        });
        if all || by_prefix {
            result.names.push(name.to_string());
            if let Some((prefix, _)) = name.rsplit_once('.') {
                if !result.prefixes.iter().any(|p| p == prefix) {
                    result.prefixes.push(prefix.to_string());
                }
            }
        }
    }
    ListParametersResponse { result }
}

/// The descriptor `ros2 param describe` shows: type, documentation, range, read-only.
pub fn descriptor(set: &ParamSet, name: &str) -> Option<ParameterDescriptor> {
    let s = set.spec(name)?;
    let mut d = ParameterDescriptor {
        name: s.name.clone(),
        type_: type_byte(s.ty),
        description: s.doc.to_string(),
        read_only: !s.dynamic,
        dynamic_typing: false,
        ..Default::default()
    };
    match s.range {
        Range::Float { min, max } => d.floating_point_range.push(FloatingPointRange {
            from_value: min,
            to_value: max,
            step: 0.0,
        }),
        Range::Int { min, max } => d.integer_range.push(IntegerRange {
            from_value: min,
            to_value: max,
            step: 0,
        }),
        Range::OneOf(_) => d.additional_constraints = format!("one of {}", s.range.describe()),
        Range::Any => {}
    }
    Some(d)
}

/// `describe_parameters`: descriptors in request order; empty if any name is undeclared.
pub fn describe(set: &ParamSet, req: &DescribeParametersRequest) -> DescribeParametersResponse {
    let d: Option<Vec<_>> = req.names.iter().map(|n| descriptor(set, n)).collect();
    DescribeParametersResponse {
        descriptors: d.unwrap_or_default(),
    }
}

/// Checks one requested parameter as the loader would, plus read-only and the exact type:
/// the value to store. A request's value carries its type, and rclcpp refuses a value of
/// another type for a declared parameter (`ros2 param set kf 1` sends an INTEGER, which a
/// double parameter does not take); rcl's int-to-double inference is for YAML text only.
fn check(set: &ParamSet, p: &Parameter) -> Result<ParamValue, ParamError> {
    let value = from_msg(&p.name, &p.value)?;
    if let Some(spec) = set.spec(&p.name) {
        if value.param_type() != spec.ty {
            return Err(ParamError::WrongType {
                name: p.name.clone(),
                value: format!("{value} ({})", value.param_type().name()),
                origin: SERVICE_ORIGIN.to_string(),
                expected: spec.ty.name().to_string(),
            });
        }
    }
    let value = set.validate(&p.name, value, SERVICE_ORIGIN)?;
    match set.spec(&p.name) {
        Some(s) if !s.dynamic => Err(ParamError::ReadOnly {
            name: p.name.clone(),
        }),
        _ => Ok(value),
    }
}

fn result(r: Result<(), ParamError>) -> SetParametersResult {
    match r {
        Ok(()) => SetParametersResult {
            successful: true,
            reason: String::new(),
        },
        Err(e) => SetParametersResult {
            successful: false,
            reason: e.to_string(),
        },
    }
}

/// `set_parameters`: each parameter set or refused on its own. Returns the response and
/// the parameters that changed (for `/parameter_events` and the node to apply).
pub fn set_each(
    set: &mut ParamSet,
    req: &SetParametersRequest,
) -> (SetParametersResponse, Vec<Parameter>) {
    let mut changed = Vec::new();
    let mut results = Vec::with_capacity(req.parameters.len());
    for p in &req.parameters {
        let r = check(set, p).and_then(|v| {
            let stored = to_msg(&v);
            set.set(&p.name, v, SERVICE_ORIGIN)?;
            changed.push(Parameter {
                name: p.name.clone(),
                value: stored,
            });
            Ok(())
        });
        results.push(result(r));
    }
    (SetParametersResponse { results }, changed)
}

/// `set_parameters_atomically`: all parameters or none; the reason names the first refused.
pub fn set_atomically(
    set: &mut ParamSet,
    req: &SetParametersAtomicallyRequest,
) -> (SetParametersAtomicallyResponse, Vec<Parameter>) {
    let checked: Result<Vec<(String, ParamValue)>, ParamError> = req
        .parameters
        .iter()
        .map(|p| check(set, p).map(|v| (p.name.clone(), v)))
        .collect();
    let (r, changed) = match checked {
        Err(e) => (Err(e), Vec::new()),
        Ok(values) => {
            let mut changed = Vec::with_capacity(values.len());
            let mut r = Ok(());
            for (name, v) in values {
                let stored = to_msg(&v);
                if let Err(e) = set.set(&name, v, SERVICE_ORIGIN) {
                    r = Err(e); // cannot happen: validated above with the same set
                    break;
                }
                changed.push(Parameter {
                    name,
                    value: stored,
                });
            }
            (r, changed)
        }
    };
    (
        SetParametersAtomicallyResponse { result: result(r) },
        changed,
    )
}

/// Every current value, for the `new_parameters` event a node publishes when it starts.
pub fn all_parameters(set: &ParamSet) -> Vec<Parameter> {
    set.names()
        .filter_map(|n| {
            set.get(n).map(|v| Parameter {
                name: n.to_string(),
                value: to_msg(v),
            })
        })
        .collect()
}

/// A `/parameter_events` message of node `fqn` at `stamp_ns` (wall clock, ns).
pub fn event(
    fqn: &str,
    stamp_ns: u64,
    new: Vec<Parameter>,
    changed: Vec<Parameter>,
) -> ParameterEvent {
    ParameterEvent {
        stamp: balance_msgs::Time::from_nanos(stamp_ns),
        node: fqn.to_string(),
        new_parameters: new,
        changed_parameters: changed,
        deleted_parameters: Vec::new(),
    }
}
