//! Errors of parameter loading and setting: each names the file, parameter and value.

/// What is wrong with a parameter file, override or value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    #[error("{file}: cannot read parameter file: {message}")]
    Io { file: String, message: String },
    #[error("{file}:{line}:{column}: malformed YAML: {message}")]
    Yaml {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{file}: {message}")]
    Structure { file: String, message: String },
    #[error("unknown parameter `{name}` (from {origin}){}", suggestion.as_ref().map(|s| format!("; did you mean `{s}`?")).unwrap_or_default())]
    Unknown {
        name: String,
        origin: String,
        suggestion: Option<String>,
    },
    #[error(
        "parameter `{name}` (from {origin}): value {value} has the wrong type: expected {expected}"
    )]
    WrongType {
        name: String,
        value: String,
        origin: String,
        expected: String,
    },
    #[error(
        "parameter `{name}` (from {origin}): value {value} is out of range: expected {expected}"
    )]
    OutOfRange {
        name: String,
        value: String,
        origin: String,
        expected: String,
    },
    #[error("parameter `{name}` (from {origin}): {message}")]
    BadValue {
        name: String,
        origin: String,
        message: String,
    },
    #[error("parameter `{name}` cannot change while the node runs")]
    ReadOnly { name: String },
}
