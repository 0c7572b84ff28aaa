//! REP 2011 type hashes (`RIHS01_<sha256>`), what Jazzy writes as `type_description_hash`
//! in bag metadata and what rmw announces in discovery: the SHA-256 of a JSON
//! type description (fields with type ids, capacities and nested type names; the type
//! itself and its referenced types sorted by name). Checked against Python `rosbags`
//! (`fixtures/type_hashes.json`).

use crate::message::RosMessage;
use crate::msg_file::{self, ArrayKind, MsgField};
use sha2::{Digest, Sha256};

/// `rosidl` field type ids of the primitive types (type_description_interfaces/FieldType).
fn primitive_id(base: &str) -> Option<u32> {
    Some(match base {
        "int8" => 2,
        "uint8" => 3,
        "int16" => 4,
        "uint16" => 5,
        "int32" => 6,
        "uint32" => 7,
        "int64" => 8,
        "uint64" => 9,
        "float32" => 10,
        "float64" => 11,
        "float128" => 12,
        "char" => 13,
        "bool" => 15,
        "byte" => 16,
        "string" => 17,
        _ => return None,
    })
}

/// A JSON string literal as Python's `json.dumps` writes it (ASCII names only here).
fn json_str(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 || (c as u32) > 0x7e => {
                out.push_str(&format!("\\u{:04x}", c as u32));
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn field_json(f: &MsgField, package: &str) -> String {
    let (increment, capacity) = match f.array {
        ArrayKind::Scalar => (0, 0),
        ArrayKind::Fixed(n) => (48, n),
        ArrayKind::Bounded(n) => (96, n),
        ArrayKind::Unbounded => (144, 0),
    };
    let (base, string_capacity) = match f.base_type.strip_prefix("string<=") {
        Some(n) => ("bounded_string", n.parse().unwrap_or(0)),
        None => (f.base_type.as_str(), 0usize),
    };
    let (id, nested) = match (base, primitive_id(base)) {
        ("bounded_string", _) => (21, String::new()),
        (_, Some(id)) => (id, String::new()),
        _ => {
            let full = msg_file::dependencies(std::slice::from_ref(f), package)
                .pop()
                .unwrap_or_default();
            (1, full)
        }
    };
    format!(
        "{{\"name\": {}, \"type\": {{\"type_id\": {}, \"capacity\": {capacity}, \"string_capacity\": {string_capacity}, \"nested_type_name\": {}}}}}",
        json_str(&f.name),
        id + increment,
        json_str(&nested)
    )
}

fn struct_json(type_name: &str, text: &str) -> String {
    let package = type_name.split('/').next().unwrap_or_default();
    // The texts are compiled-in `.msg` files that `tests/msg_files.rs` parses; a parse
    // failure there fails that test, here it yields the empty-struct placeholder.
    let fields = msg_file::parse_fields(text).unwrap_or_default();
    let fields: Vec<String> = if fields.is_empty() {
        let placeholder = MsgField {
            base_type: "uint8".into(),
            array: ArrayKind::Scalar,
            name: "structure_needs_at_least_one_member".into(),
        };
        vec![field_json(&placeholder, package)]
    } else {
        fields.iter().map(|f| field_json(f, package)).collect()
    };
    format!(
        "{{\"type_name\": {}, \"fields\": [{}]}}",
        json_str(type_name),
        fields.join(", ")
    )
}

/// The RIHS01 hash of a type given its own and its dependencies' `.msg` texts
/// (`defs[0]` is the type itself, as [`RosMessage::collect_definitions`] orders them).
pub fn rihs01_of(defs: &[(&str, &str)]) -> String {
    let Some((own, own_text)) = defs.first() else {
        return String::new();
    };
    let mut referenced: Vec<&(&str, &str)> = defs.iter().skip(1).collect();
    referenced.sort_by(|a, b| a.0.cmp(b.0));
    let refs: Vec<String> = referenced.iter().map(|(n, t)| struct_json(n, t)).collect();
    let json = format!(
        "{{\"type_description\": {}, \"referenced_type_descriptions\": [{}]}}",
        struct_json(own, own_text),
        refs.join(", ")
    );
    let digest = Sha256::digest(json.as_bytes());
    let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
    format!("RIHS01_{hex}")
}

/// The RIHS01 hash of `T`.
pub fn rihs01<T: RosMessage>() -> String {
    let mut defs = Vec::new();
    T::collect_definitions(&mut defs);
    rihs01_of(&defs)
}
