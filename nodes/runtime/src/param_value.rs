//! Parameter values and types, as ROS 2 (rcl_interfaces/ParameterType) knows them.

use std::fmt;

/// The type of a parameter (rcl_interfaces/msg/ParameterType).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamType {
    Bool,
    Integer,
    Double,
    String,
    BoolArray,
    IntegerArray,
    DoubleArray,
    StringArray,
}

impl ParamType {
    /// The name ROS tools print (`ros2 param describe`).
    pub fn name(self) -> &'static str {
        match self {
            ParamType::Bool => "bool",
            ParamType::Integer => "integer",
            ParamType::Double => "double",
            ParamType::String => "string",
            ParamType::BoolArray => "bool array",
            ParamType::IntegerArray => "integer array",
            ParamType::DoubleArray => "double array",
            ParamType::StringArray => "string array",
        }
    }
}

/// A parameter value.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    Bool(bool),
    Integer(i64),
    Double(f64),
    String(String),
    BoolArray(Vec<bool>),
    IntegerArray(Vec<i64>),
    DoubleArray(Vec<f64>),
    StringArray(Vec<String>),
}

impl ParamValue {
    /// The value's own type.
    pub fn param_type(&self) -> ParamType {
        match self {
            ParamValue::Bool(_) => ParamType::Bool,
            ParamValue::Integer(_) => ParamType::Integer,
            ParamValue::Double(_) => ParamType::Double,
            ParamValue::String(_) => ParamType::String,
            ParamValue::BoolArray(_) => ParamType::BoolArray,
            ParamValue::IntegerArray(_) => ParamType::IntegerArray,
            ParamValue::DoubleArray(_) => ParamType::DoubleArray,
            ParamValue::StringArray(_) => ParamType::StringArray,
        }
    }

    /// Converts to `want` where rcl's inference allows it: an integer is accepted as a
    /// double (`1` for a double parameter is 1.0), an integer array as a double array.
    /// Nothing else converts: a double for an integer parameter is an error.
    pub fn coerce(self, want: ParamType) -> Option<ParamValue> {
        if self.param_type() == want {
            return Some(self);
        }
        match (self, want) {
            (ParamValue::Integer(i), ParamType::Double) => Some(ParamValue::Double(i as f64)),
            (ParamValue::IntegerArray(v), ParamType::DoubleArray) => Some(ParamValue::DoubleArray(
                v.into_iter().map(|i| i as f64).collect(),
            )),
            // An empty YAML sequence has no element type: it fits any array.
            (ParamValue::StringArray(v), t) if v.is_empty() => match t {
                ParamType::BoolArray => Some(ParamValue::BoolArray(vec![])),
                ParamType::IntegerArray => Some(ParamValue::IntegerArray(vec![])),
                ParamType::DoubleArray => Some(ParamValue::DoubleArray(vec![])),
                _ => None,
            },
            _ => None,
        }
    }
}

impl fmt::Display for ParamValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamValue::Bool(b) => write!(f, "{b}"),
            ParamValue::Integer(i) => write!(f, "{i}"),
            ParamValue::Double(d) => write!(f, "{d:?}"),
            ParamValue::String(s) => write!(f, "'{s}'"),
            ParamValue::BoolArray(v) => write!(f, "{v:?}"),
            ParamValue::IntegerArray(v) => write!(f, "{v:?}"),
            ParamValue::DoubleArray(v) => write!(f, "{v:?}"),
            ParamValue::StringArray(v) => write!(f, "{v:?}"),
        }
    }
}

/// A Rust type that a parameter can have.
pub trait ParamKind: Sized + Clone {
    const TYPE: ParamType;
    fn to_value(&self) -> ParamValue;
    fn from_value(v: &ParamValue) -> Option<Self>;
}

macro_rules! kind {
    ($t:ty, $variant:ident) => {
        impl ParamKind for $t {
            const TYPE: ParamType = ParamType::$variant;
            fn to_value(&self) -> ParamValue {
                ParamValue::$variant(self.clone())
            }
            fn from_value(v: &ParamValue) -> Option<Self> {
                match v {
                    ParamValue::$variant(x) => Some(x.clone()),
                    _ => None,
                }
            }
        }
    };
}
kind!(bool, Bool);
kind!(i64, Integer);
kind!(f64, Double);
kind!(String, String);
kind!(Vec<bool>, BoolArray);
kind!(Vec<i64>, IntegerArray);
kind!(Vec<f64>, DoubleArray);
kind!(Vec<String>, StringArray);
