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

/// A node's typed parameter struct, or one group of it, declared with
/// [`crate::parameters!`].
pub trait NodeParameters: Sized + Clone {
    /// The declared parameters with defaults, ranges and documentation, each name
    /// after `prefix` (a group's parameters are `group.name`).
    fn specs_at(prefix: &str) -> Vec<ParamSpec>;
    /// Reads the typed struct from a validated set, each name after `prefix`.
    fn from_set_at(set: &ParamSet, prefix: &str) -> Result<Self, ParamError>;

    /// The declared parameters of a node.
    fn specs() -> Vec<ParamSpec> {
        Self::specs_at("")
    }
    /// Reads a node's typed struct.
    fn from_set(set: &ParamSet) -> Result<Self, ParamError> {
        Self::from_set_at(set, "")
    }
}

/// The typed value of parameter `name` in a validated set.
pub fn typed_value<T: crate::ParamKind>(set: &ParamSet, name: &str) -> Result<T, ParamError> {
    let v = set.get(name).ok_or_else(|| ParamError::Unknown {
        name: name.to_string(),
        origin: "declaration".into(),
        suggestion: None,
    })?;
    T::from_value(v).ok_or_else(|| ParamError::WrongType {
        name: name.to_string(),
        value: v.to_string(),
        origin: "store".into(),
        expected: T::TYPE.name().to_string(),
    })
}

/// Declares a node's parameter struct, in the spirit of generate_parameter_library: each
/// field is a parameter with a type, default, range, doc and whether it may change at
/// run time, or a group (`name: group Type;`, `Type` declared by another
/// `parameters!`), whose parameters are `name.field` (a nested map in YAML) and which
/// reads as a nested struct (`params.name.field`).
///
/// ```ignore
/// parameters! {
///     pub struct ControllerParams {
///         /// Derivative gain K_d (eq. 2) [N m s/rad].
///         kd: f64 = 1.25, Range::float(0.0, 1e3), dynamic;
///         /// The gain design of Sec. 4.3.
///         gain_design: group GainDesignParams;
///     }
/// }
/// ```
#[macro_export]
macro_rules! parameters {
    (
        $(#[$meta:meta])*
        pub struct $name:ident { $($body:tt)* }
    ) => {
        $crate::parameters!(@munch [$(#[$meta])*] $name [] $($body)*);
    };
    // A group: its own parameters! struct under this field's name.
    (@munch $meta:tt $name:ident [$($done:tt)*]
        #[doc = $doc:literal] $field:ident : group $ty:ty; $($rest:tt)*
    ) => {
        $crate::parameters!(@munch $meta $name
            [$($done)* (group $doc $field $ty; <$ty as Default>::default(); $crate::Range::Any; fixed)]
            $($rest)*);
    };
    // A parameter.
    (@munch $meta:tt $name:ident [$($done:tt)*]
        #[doc = $doc:literal] $field:ident : $ty:ty = $default:expr, $range:expr, $dyn:ident; $($rest:tt)*
    ) => {
        $crate::parameters!(@munch $meta $name
            [$($done)* (leaf $doc $field $ty; $default; $range; $dyn)] $($rest)*);
    };
    (@munch [$($meta:tt)*] $name:ident
        [$( ($kind:ident $doc:literal $field:ident $ty:ty; $default:expr; $range:expr; $dyn:ident) )*]
    ) => {
        $($meta)*
        #[derive(Debug, Clone, PartialEq)]
        pub struct $name {
            $( #[doc = $doc] pub $field: $ty, )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $( $field: $default, )* }
            }
        }

        impl $crate::NodeParameters for $name {
            fn specs_at(prefix: &str) -> Vec<$crate::ParamSpec> {
                let mut out = Vec::new();
                $( $crate::parameters!(@spec $kind out prefix $doc $field $ty; $default; $range; $dyn); )*
                out
            }

            fn from_set_at(set: &$crate::ParamSet, prefix: &str) -> Result<Self, $crate::ParamError> {
                Ok(Self { $( $field: $crate::parameters!(@read $kind set prefix $field $ty), )* })
            }
        }
    };
    (@spec leaf $out:ident $prefix:ident $doc:literal $field:ident $ty:ty; $default:expr; $range:expr; $dyn:ident) => {
        $out.push($crate::ParamSpec {
            name: format!("{}{}", $prefix, stringify!($field)),
            ty: <$ty as $crate::ParamKind>::TYPE,
            default: $crate::ParamKind::to_value(&{ let d: $ty = $default; d }),
            range: $range,
            doc: $doc.trim(),
            dynamic: $crate::parameters!(@dyn $dyn),
        })
    };
    (@spec group $out:ident $prefix:ident $doc:literal $field:ident $ty:ty; $default:expr; $range:expr; $dyn:ident) => {
        $out.extend(<$ty as $crate::NodeParameters>::specs_at(
            &format!("{}{}.", $prefix, stringify!($field)),
        ))
    };
    (@read leaf $set:ident $prefix:ident $field:ident $ty:ty) => {
        $crate::typed_value::<$ty>($set, &format!("{}{}", $prefix, stringify!($field)))?
    };
    (@read group $set:ident $prefix:ident $field:ident $ty:ty) => {
        <$ty as $crate::NodeParameters>::from_set_at(
            $set,
            &format!("{}{}.", $prefix, stringify!($field)),
        )?
    };
    (@dyn dynamic) => { true };
    (@dyn fixed) => { false };
}
