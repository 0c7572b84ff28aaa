//! The [`RosMessage`] trait and the [`ros_message!`] macro that defines a type together
//! with its field list and `.msg` text.

use serde::{de::DeserializeOwned, Serialize};

/// One field of a message as the Rust type declares it: name and Rust type as written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FieldSpec {
    pub name: &'static str,
    pub rust_type: &'static str,
}

/// The separator rosbag2 writes between a type's definition and each dependency.
pub const DEFINITION_SEPARATOR: &str =
    "================================================================================";

/// A ROS 2 message type: CDR-serialisable with serde, and self-describing.
pub trait RosMessage: Serialize + DeserializeOwned + Clone + std::fmt::Debug + PartialEq {
    /// Full ROS type name, e.g. `sensor_msgs/msg/JointState`.
    const TYPE_NAME: &'static str;
    /// The type's own `.msg` text.
    const MSG_TEXT: &'static str;
    /// The fields in declaration order.
    const FIELDS: &'static [FieldSpec];

    /// Appends this type and (depth first) all it depends on to `out`, once each.
    fn collect_definitions(out: &mut Vec<(&'static str, &'static str)>);

    /// The DDS type name ROS 2 uses on the wire, e.g. `sensor_msgs::msg::dds_::JointState_`.
    /// A service's request or response (`pkg/srv/Name_Request`) maps to
    /// `pkg::srv::dds_::Name_Request_`, as rosidl generates it.
    fn dds_type_name() -> String {
        let mut parts = Self::TYPE_NAME.split('/');
        let pkg = parts.next().unwrap_or_default();
        let kind = parts.next().unwrap_or("msg");
        let name = parts.next().unwrap_or_default();
        format!("{pkg}::{kind}::dds_::{name}_")
    }

    /// `(package, type)` as ros2-client's `MessageTypeName::new` wants it.
    fn package_and_name() -> (&'static str, &'static str) {
        let (pkg, rest) = Self::TYPE_NAME
            .split_once('/')
            .unwrap_or(("", Self::TYPE_NAME));
        let name = rest.rsplit('/').next().unwrap_or(rest);
        (pkg, name)
    }

    /// The complete definition in rosbag2's `ros2msg` schema form: this type's `.msg`,
    /// then every dependency after a line of 80 `=` and `MSG: pkg/Type`.
    fn definition() -> String {
        let mut all = Vec::new();
        Self::collect_definitions(&mut all);
        let mut text = String::from(Self::MSG_TEXT.trim_end());
        text.push('\n');
        for (name, msg) in all.iter().skip(1) {
            text.push_str(DEFINITION_SEPARATOR);
            text.push('\n');
            text.push_str("MSG: ");
            text.push_str(&short_type_name(name));
            text.push('\n');
            text.push_str(msg.trim_end());
            text.push('\n');
        }
        text
    }
}

/// `pkg/msg/Type` -> `pkg/Type`, the form rosbag2 uses after `MSG: `.
pub fn short_type_name(full: &str) -> String {
    let parts: Vec<&str> = full.split('/').collect();
    match parts.as_slice() {
        [pkg, _, name] => format!("{pkg}/{name}"),
        _ => full.to_string(),
    }
}

/// Defines a message struct (serde, Clone, Debug, PartialEq, Default) and its
/// [`RosMessage`] implementation. `deps` lists the message types its fields use.
#[macro_export]
macro_rules! ros_message {
    (
        $(#[$meta:meta])*
        pub struct $name:ident = $type_name:literal, $msg_file:literal, deps [$($dep:ty),*] {
            $( $(#[$fmeta:meta])* pub $field:ident : $fty:ty ),* $(,)?
        }
    ) => {
        $crate::ros_message! {
            $(#[$meta])*
            pub struct $name = $type_name, text include_str!($msg_file), deps [$($dep),*] {
                $( $(#[$fmeta])* pub $field : $fty ),*
            }
        }
    };
    (
        $(#[$meta:meta])*
        pub struct $name:ident = $type_name:expr, text $msg_text:expr, deps [$($dep:ty),*] {
            $( $(#[$fmeta:meta])* pub $field:ident : $fty:ty ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
        pub struct $name {
            $( $(#[$fmeta])* pub $field: $fty ),*
        }

        impl $crate::message::RosMessage for $name {
            const TYPE_NAME: &'static str = $type_name;
            const MSG_TEXT: &'static str = $msg_text;
            const FIELDS: &'static [$crate::message::FieldSpec] = &[
                $( $crate::message::FieldSpec { name: stringify!($field), rust_type: stringify!($fty) } ),*
            ];
            fn collect_definitions(out: &mut Vec<(&'static str, &'static str)>) {
                if out.iter().any(|(n, _)| *n == $type_name) {
                    return;
                }
                out.push(($type_name, $msg_text));
                $( <$dep as $crate::message::RosMessage>::collect_definitions(out); )*
            }
        }
    };
}

/// One half of a `.srv` text: the request (before the `---` line) or the response (after
/// it), as rosidl splits a service into two message types. `const`, so a service half
/// can be a message's [`RosMessage::MSG_TEXT`].
// A `const fn` over the program's own `.srv` text, where slice methods that check are not
// const: the loop's bound checks each index.
#[allow(clippy::indexing_slicing)]
pub const fn srv_half(srv: &'static str, response: bool) -> &'static str {
    let b = srv.as_bytes();
    let mut i = 0;
    while i + 3 <= b.len() {
        if b[i] == b'-' && b[i + 1] == b'-' && b[i + 2] == b'-' && (i == 0 || b[i - 1] == b'\n') {
            break;
        }
        i += 1;
    }
    if i + 3 > b.len() {
        // No separator: all request, empty response.
        return if response { "" } else { srv };
    }
    let (request, rest) = srv.split_at(i);
    if !response {
        return request;
    }
    let (_dashes, after) = rest.split_at(3);
    after
}
