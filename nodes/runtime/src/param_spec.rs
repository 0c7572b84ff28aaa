//! What a parameter is: name, type, default, allowed range and meaning.

use crate::param_value::{ParamType, ParamValue};

/// The values a parameter may take.
#[derive(Debug, Clone, PartialEq)]
pub enum Range {
    /// Any value of the type.
    Any,
    /// A closed interval for doubles (and every element of a double array).
    Float { min: f64, max: f64 },
    /// A closed interval for integers (and every element of an integer array).
    Int { min: i64, max: i64 },
    /// One of these strings.
    OneOf(&'static [&'static str]),
}

impl Range {
    pub fn float(min: f64, max: f64) -> Self {
        Range::Float { min, max }
    }
    pub fn int(min: i64, max: i64) -> Self {
        Range::Int { min, max }
    }

    /// Checks `v`; on failure says what was expected.
    pub fn check(&self, v: &ParamValue) -> Result<(), String> {
        let in_f = |x: f64, min: f64, max: f64| x.is_finite() && x >= min && x <= max;
        match (self, v) {
            (Range::Any, ParamValue::Double(x)) if !x.is_finite() => Err("a finite number".into()),
            (Range::Any, _) => Ok(()),
            (Range::Float { min, max }, ParamValue::Double(x)) if !in_f(*x, *min, *max) => {
                Err(format!("a finite number in [{min}, {max}]"))
            }
            (Range::Float { min, max }, ParamValue::DoubleArray(xs))
                if xs.iter().any(|x| !in_f(*x, *min, *max)) =>
            {
                Err(format!("every element a finite number in [{min}, {max}]"))
            }
            (Range::Int { min, max }, ParamValue::Integer(x)) if x < min || x > max => {
                Err(format!("an integer in [{min}, {max}]"))
            }
            (Range::Int { min, max }, ParamValue::IntegerArray(xs))
                if xs.iter().any(|x| x < min || x > max) =>
            {
                Err(format!("every element an integer in [{min}, {max}]"))
            }
            (Range::OneOf(opts), ParamValue::String(s)) if !opts.contains(&s.as_str()) => {
                Err(format!("one of {}", opts.join(" | ")))
            }
            _ => Ok(()),
        }
    }

    /// Human-readable form for `--help` and `describe`.
    pub fn describe(&self) -> String {
        match self {
            Range::Any => "any".to_string(),
            Range::Float { min, max } => format!("[{min}, {max}]"),
            Range::Int { min, max } => format!("[{min}, {max}]"),
            Range::OneOf(o) => o.join(" | "),
        }
    }
}

/// A declared parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSpec {
    /// Dotted name, e.g. `model.body_mass`.
    pub name: String,
    pub ty: ParamType,
    pub default: ParamValue,
    pub range: Range,
    /// What it means, with unit and the paper's equation where there is one.
    pub doc: &'static str,
    /// False for parameters that are fixed once the node runs (e.g. `mode`).
    pub dynamic: bool,
}
