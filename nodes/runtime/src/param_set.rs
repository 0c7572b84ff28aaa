//! The validated parameter store of one node: the declared specs and current values.
//! Loading from files, `-p` overrides and sets at run time all go through [`ParamSet::set`].

use crate::param_error::ParamError;
use crate::param_spec::ParamSpec;
use crate::param_value::ParamValue;
use std::collections::BTreeMap;

/// Declared parameters and their current values.
#[derive(Debug, Clone)]
pub struct ParamSet {
    specs: Vec<ParamSpec>,
    values: BTreeMap<String, ParamValue>,
}

impl ParamSet {
    /// All parameters at their defaults.
    pub fn new(specs: Vec<ParamSpec>) -> Self {
        let values = specs
            .iter()
            .map(|s| (s.name.clone(), s.default.clone()))
            .collect();
        Self { specs, values }
    }

    pub fn specs(&self) -> &[ParamSpec] {
        &self.specs
    }

    pub fn spec(&self, name: &str) -> Option<&ParamSpec> {
        self.specs.iter().find(|s| s.name == name)
    }

    pub fn get(&self, name: &str) -> Option<&ParamValue> {
        self.values.get(name)
    }

    /// Names in declaration order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.specs.iter().map(|s| s.name.as_str())
    }

    /// Checks `value` for `name` as the file loader does (known name, type with rcl's
    /// int-to-double inference, range) and returns the value to store.
    pub fn validate(
        &self,
        name: &str,
        value: ParamValue,
        origin: &str,
    ) -> Result<ParamValue, ParamError> {
        let Some(spec) = self.spec(name) else {
            return Err(ParamError::Unknown {
                name: name.to_string(),
                origin: origin.to_string(),
                suggestion: self.closest(name),
            });
        };
        let shown = value.to_string();
        let value = value.coerce(spec.ty).ok_or_else(|| ParamError::WrongType {
            name: name.to_string(),
            value: shown.clone(),
            origin: origin.to_string(),
            expected: spec.ty.name().to_string(),
        })?;
        spec.range
            .check(&value)
            .map_err(|expected| ParamError::OutOfRange {
                name: name.to_string(),
                value: shown,
                origin: origin.to_string(),
                expected,
            })?;
        Ok(value)
    }

    /// Validates and stores.
    pub fn set(&mut self, name: &str, value: ParamValue, origin: &str) -> Result<(), ParamError> {
        let v = self.validate(name, value, origin)?;
        self.values.insert(name.to_string(), v);
        Ok(())
    }

    /// The declared name closest to `name` (for "did you mean").
    fn closest(&self, name: &str) -> Option<String> {
        self.specs
            .iter()
            .map(|s| (strsim::levenshtein(&s.name, name), &s.name))
            .filter(|(d, n)| *d <= 3.max(n.len() / 3))
            .min_by_key(|(d, _)| *d)
            .map(|(_, n)| n.clone())
    }
}

/// A node's typed parameter struct, declared with [`crate::parameters!`].
pub trait NodeParameters: Sized + Clone {
    /// The declared parameters with defaults, ranges and documentation.
    fn specs() -> Vec<ParamSpec>;
    /// Reads the typed struct from a validated set.
    fn from_set(set: &ParamSet) -> Result<Self, ParamError>;
}

/// Declares a node's parameter struct: each field has a type, default, range and doc;
/// a field `a__b` is the parameter `a.b` (a nested map in YAML).
///
/// ```ignore
/// parameters! {
///     pub struct ControllerParams {
///         /// Derivative gain K_d (eq. 2) [N m s/rad].
///         kd: f64 = 1.25, Range::float(0.0, 1e3), dynamic;
///     }
/// }
/// ```
#[macro_export]
macro_rules! parameters {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $( #[doc = $doc:literal] $field:ident : $ty:ty = $default:expr, $range:expr, $dyn:ident; )*
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, PartialEq)]
        #[allow(non_snake_case)]
        pub struct $name {
            $( #[doc = $doc] pub $field: $ty, )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $( $field: $default, )* }
            }
        }

        impl $crate::NodeParameters for $name {
            fn specs() -> Vec<$crate::ParamSpec> {
                vec![ $(
                    $crate::ParamSpec {
                        name: stringify!($field).replace("__", "."),
                        ty: <$ty as $crate::ParamKind>::TYPE,
                        default: $crate::ParamKind::to_value(&{ let d: $ty = $default; d }),
                        range: $range,
                        doc: $doc.trim(),
                        dynamic: $crate::parameters!(@dyn $dyn),
                    },
                )* ]
            }

            fn from_set(set: &$crate::ParamSet) -> Result<Self, $crate::ParamError> {
                Ok(Self { $(
                    $field: {
                        let n = stringify!($field).replace("__", ".");
                        let v = set.get(&n).ok_or_else(|| $crate::ParamError::Unknown {
                            name: n.clone(), origin: "declaration".into(), suggestion: None })?;
                        <$ty as $crate::ParamKind>::from_value(v).ok_or_else(|| $crate::ParamError::WrongType {
                            name: n.clone(), value: v.to_string(), origin: "store".into(),
                            expected: <$ty as $crate::ParamKind>::TYPE.name().to_string() })?
                    },
                )* })
            }
        }
    };
    (@dyn dynamic) => { true };
    (@dyn fixed) => { false };
}
