//! A small parser of `.msg` text (rosidl's field grammar), used to check that the Rust
//! types agree with their `.msg` files, and by readers of bag schemas.

/// How a field repeats.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ArrayKind {
    /// A single value.
    Scalar,
    /// `T[]`, unbounded sequence.
    Unbounded,
    /// `T[<=N]`, bounded sequence.
    Bounded(usize),
    /// `T[N]`, fixed-size array.
    Fixed(usize),
}

/// One field declaration of a `.msg` file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MsgField {
    /// Base type as written, without array suffix: `float64`, `Header`, `std_msgs/Header`.
    pub base_type: String,
    pub array: ArrayKind,
    pub name: String,
}

/// A line of a `.msg` file that could not be parsed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {message}: `{text}`")]
pub struct MsgParseError {
    pub line: usize,
    pub text: String,
    pub message: String,
}

/// Parses the field declarations of `.msg` text; comments, blank lines and constants
/// (`TYPE NAME=VALUE`) are skipped. Default values (`TYPE NAME VALUE`) are allowed.
pub fn parse_fields(text: &str) -> Result<Vec<MsgField>, MsgParseError> {
    let mut fields = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let err = |message: &str| MsgParseError {
            line: i + 1,
            text: raw.to_string(),
            message: message.to_string(),
        };
        let mut parts = line.split_whitespace();
        let ty = parts.next().ok_or_else(|| err("missing type"))?;
        let rest: String = parts.collect::<Vec<_>>().join(" ");
        if rest.is_empty() {
            return Err(err("missing field name"));
        }
        // A constant is `TYPE NAME=VALUE` (spaces around `=` allowed); a default value
        // follows the name after whitespace and may itself contain `=`.
        let name_end = rest
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .unwrap_or(rest.len());
        if rest[name_end..].trim_start().starts_with('=') {
            continue;
        }
        let name = rest[..name_end].to_string();
        if !is_valid_field_name(&name) {
            return Err(err(
                "field names must be lower snake_case starting with a letter",
            ));
        }
        let (base_type, array) = split_array(ty).ok_or_else(|| err("bad array suffix"))?;
        fields.push(MsgField {
            base_type,
            array,
            name,
        });
    }
    Ok(fields)
}

fn split_array(ty: &str) -> Option<(String, ArrayKind)> {
    let Some(open) = ty.find('[') else {
        return Some((ty.to_string(), ArrayKind::Scalar));
    };
    let base = ty[..open].to_string();
    let inner = ty[open + 1..].strip_suffix(']')?;
    let kind = if inner.is_empty() {
        ArrayKind::Unbounded
    } else if let Some(n) = inner.strip_prefix("<=") {
        ArrayKind::Bounded(n.parse().ok()?)
    } else {
        ArrayKind::Fixed(inner.parse().ok()?)
    };
    Some((base, kind))
}

/// rosidl's rule: lower case letters, digits and underscores, starting with a letter,
/// no double or trailing underscore.
pub fn is_valid_field_name(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_lowercase())
        && name
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && !name.contains("__")
        && !name.ends_with('_')
}

/// The primitive `.msg` types and the Rust types that carry them in CDR.
pub fn primitive_rust_type(base: &str) -> Option<&'static str> {
    Some(match base {
        "bool" => "bool",
        "byte" | "char" | "uint8" => "u8",
        "int8" => "i8",
        "int16" => "i16",
        "uint16" => "u16",
        "int32" => "i32",
        "uint32" => "u32",
        "int64" => "i64",
        "uint64" => "u64",
        "float32" => "f32",
        "float64" => "f64",
        "string" | "wstring" => "String",
        _ => return None,
    })
}

/// The Rust type (as `stringify!` writes it) a field must have.
pub fn expected_rust_type(field: &MsgField) -> String {
    let base = primitive_rust_type(&field.base_type)
        .map(str::to_string)
        .unwrap_or_else(|| {
            field
                .base_type
                .rsplit('/')
                .next()
                .unwrap_or(&field.base_type)
                .to_string()
        });
    match field.array {
        ArrayKind::Scalar => base,
        ArrayKind::Unbounded | ArrayKind::Bounded(_) => format!("Vec<{base}>"),
        ArrayKind::Fixed(n) => format!("[{base}; {n}]"),
    }
}

/// The full names (`pkg/msg/Type`) of the message types a file depends on, in order of
/// first use. `own_package` resolves names written without a package.
pub fn dependencies(fields: &[MsgField], own_package: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for f in fields {
        if primitive_rust_type(&f.base_type).is_some() {
            continue;
        }
        let full = match f.base_type.split_once('/') {
            Some((pkg, name)) => format!("{pkg}/msg/{name}"),
            None if f.base_type == "Header" => "std_msgs/msg/Header".to_string(),
            None => format!("{own_package}/msg/{}", f.base_type),
        };
        if !out.contains(&full) {
            out.push(full);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_arrays_defaults_and_constants() {
        let text = "# c\nfloat64[9] cov\nstring[] names\nint32[<=4] few\nfloat64 w 1\nuint8 MODE_A=1\nuint8 MODE_B = 2\nstd_msgs/Header header\n";
        let f = parse_fields(text).unwrap();
        assert_eq!(f.len(), 5);
        assert_eq!(f[0].array, ArrayKind::Fixed(9));
        assert_eq!(expected_rust_type(&f[0]), "[f64; 9]");
        assert_eq!(expected_rust_type(&f[1]), "Vec<String>");
        assert_eq!(f[2].array, ArrayKind::Bounded(4));
        assert_eq!(f[3].name, "w");
        assert_eq!(expected_rust_type(&f[4]), "Header");
        assert_eq!(
            dependencies(&f, "x"),
            vec!["std_msgs/msg/Header".to_string()]
        );
    }

    #[test]
    fn rejects_bad_names() {
        let e = parse_fields("float64 BadName\n").unwrap_err();
        assert_eq!(e.line, 1);
        assert!(e.to_string().contains("BadName"));
        assert!(parse_fields("float64[x] a\n").is_err());
    }
}
