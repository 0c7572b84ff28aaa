//! Parameters whose value is one of a few names (`law: full_body`, `mode: lockstep`),
//! typed: each is declared once with its names by [`param_enum!`], read from YAML and the
//! parameter services as a string (what ROS 2 tools show and set), parsed once when the
//! parameters are read, and compared as an enum after, never as a string in a loop.

/// Declares a parameter enum: the variants with their names, `NAMES` for the parameter's
/// `Range::OneOf`, `as_str`, `Display`, and [`crate::ParamKind`] (a string on the wire).
#[macro_export]
macro_rules! param_enum {
    (
        $(#[$meta:meta])*
        pub enum $name:ident {
            $( $(#[$vmeta:meta])* $variant:ident = $text:literal, )+
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum $name {
            $( $(#[$vmeta])* $variant, )+
        }

        impl $name {
            /// Every value's name, in declaration order.
            pub const NAMES: &'static [&'static str] = &[$($text),+];

            /// The value's name, as in a parameter file.
            pub fn as_str(self) -> &'static str {
                match self {
                    $( Self::$variant => $text, )+
                }
            }

            /// The value named `name`, if there is one.
            pub fn parse(name: &str) -> Option<Self> {
                match name {
                    $( $text => Some(Self::$variant), )+
                    _ => None,
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.as_str())
            }
        }

        impl $crate::ParamKind for $name {
            const TYPE: $crate::ParamType = $crate::ParamType::String;
            fn to_value(&self) -> $crate::ParamValue {
                $crate::ParamValue::String(self.as_str().to_string())
            }
            fn from_value(v: &$crate::ParamValue) -> Option<Self> {
                match v {
                    $crate::ParamValue::String(s) => Self::parse(s),
                    _ => None,
                }
            }
        }
    };
}

crate::param_enum! {
    /// How a node runs against the simulator: stepped by it (`lockstep`, every step
    /// answered before the next) or on the wall clock (`realtime`).
    pub enum Mode {
        Lockstep = "lockstep",
        Realtime = "realtime",
    }
}

crate::param_enum! {
    /// The QoS of the loop's 1 kHz topics (`dds_link::qos::loop_qos`).
    pub enum LoopQos {
        Reliable = "reliable",
        SensorData = "sensor_data",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ParamKind, ParamValue};

    #[test]
    fn a_parameter_enum_is_a_string_on_the_wire_and_parses_once() {
        assert_eq!(Mode::NAMES, &["lockstep", "realtime"]);
        assert_eq!(
            Mode::Realtime.to_value(),
            ParamValue::String("realtime".into())
        );
        assert_eq!(
            Mode::from_value(&ParamValue::String("lockstep".into())),
            Some(Mode::Lockstep)
        );
        assert_eq!(Mode::from_value(&ParamValue::String("fast".into())), None);
        assert_eq!(Mode::from_value(&ParamValue::Integer(1)), None);
        assert_eq!(LoopQos::SensorData.to_string(), "sensor_data");
    }
}
