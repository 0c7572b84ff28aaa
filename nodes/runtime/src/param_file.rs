//! ROS 2 parameter files: `node:` / `/ns/node:` / `/**:` / `/*` keys, then
//! `ros__parameters:`; nested maps become dotted names. Values are inferred from the YAML
//! as rcl does (plain `1` is an integer, `1.5` a double, `true` a bool, a sequence an
//! array of one element type).

use crate::param_error::ParamError;
use crate::param_value::ParamValue;
use serde_yaml_ng::Value;
use std::path::Path;

/// Parameters of one node found in one file, in file order, with the value's YAML origin.
pub type FoundParams = Vec<(String, ParamValue)>;

/// Reads `file` and returns the parameters that apply to the node `fqn` (`/ns/name`), in
/// order: later entries override earlier ones.
pub fn load_for_node(file: &Path, fqn: &str) -> Result<FoundParams, ParamError> {
    let fname = file.display().to_string();
    let text = std::fs::read_to_string(file).map_err(|e| ParamError::Io {
        file: fname.clone(),
        message: e.to_string(),
    })?;
    parse_for_node(&text, &fname, fqn)
}

/// As [`load_for_node`], from text; `fname` names the source in errors.
pub fn parse_for_node(text: &str, fname: &str, fqn: &str) -> Result<FoundParams, ParamError> {
    let doc: Value = serde_yaml_ng::from_str(text).map_err(|e| {
        let (line, column) = e
            .location()
            .map(|l| (l.line(), l.column()))
            .unwrap_or((0, 0));
        ParamError::Yaml {
            file: fname.to_string(),
            line,
            column,
            message: e.to_string(),
        }
    })?;
    let mut out = Vec::new();
    match doc {
        Value::Null => return Ok(out),
        Value::Mapping(_) => collect_nodes(&doc, "", fname, fqn, &mut out)?,
        _ => {
            return Err(ParamError::Structure {
                file: fname.to_string(),
                message: "expected a mapping of node names at the top level".into(),
            })
        }
    }
    Ok(out)
}

fn collect_nodes(
    v: &Value,
    prefix: &str,
    fname: &str,
    fqn: &str,
    out: &mut FoundParams,
) -> Result<(), ParamError> {
    let Value::Mapping(map) = v else {
        return Err(ParamError::Structure {
            file: fname.to_string(),
            message: format!("under `{prefix}`: expected a mapping with `ros__parameters`"),
        });
    };
    for (k, child) in map {
        let key = key_str(k, fname)?;
        if key == "ros__parameters" {
            if node_matches(prefix, fqn) {
                flatten(child, "", fname, out)?;
            }
            continue;
        }
        let path = join_node(prefix, &key);
        collect_nodes(child, &path, fname, fqn, out)?;
    }
    Ok(())
}

fn key_str(k: &Value, fname: &str) -> Result<String, ParamError> {
    match k {
        Value::String(s) => Ok(s.clone()),
        Value::Number(n) => Ok(n.to_string()),
        Value::Bool(b) => Ok(b.to_string()),
        other => Err(ParamError::Structure {
            file: fname.to_string(),
            message: format!("key {other:?} is not a name"),
        }),
    }
}

fn join_node(prefix: &str, key: &str) -> String {
    let key = key.trim_matches('/');
    if prefix.is_empty() {
        format!("/{key}")
    } else {
        format!("{prefix}/{key}")
    }
}

/// rcl's node-name patterns: `*` matches one name token, `**` any number (also none).
/// A key without a leading `/` is taken as absolute (`node` = `/node`).
pub fn node_matches(pattern: &str, fqn: &str) -> bool {
    let p: Vec<&str> = pattern.split('/').filter(|s| !s.is_empty()).collect();
    let n: Vec<&str> = fqn.split('/').filter(|s| !s.is_empty()).collect();
    fn m(p: &[&str], n: &[&str]) -> bool {
        match p.split_first() {
            None => n.is_empty(),
            Some((&"**", rest)) => (0..=n.len()).any(|k| n.get(k..).is_some_and(|t| m(rest, t))),
            Some((&"*", rest)) => n.split_first().is_some_and(|(_, t)| m(rest, t)),
            Some((tok, rest)) => n.split_first().is_some_and(|(h, t)| h == tok && m(rest, t)),
        }
    }
    m(&p, &n)
}

fn flatten(v: &Value, prefix: &str, fname: &str, out: &mut FoundParams) -> Result<(), ParamError> {
    let Value::Mapping(map) = v else {
        return Err(ParamError::Structure {
            file: fname.to_string(),
            message: format!(
                "`ros__parameters{}` must be a mapping of parameter names",
                if prefix.is_empty() {
                    String::new()
                } else {
                    format!(".{prefix}")
                }
            ),
        });
    };
    for (k, child) in map {
        let key = key_str(k, fname)?;
        let name = if prefix.is_empty() {
            key
        } else {
            format!("{prefix}.{key}")
        };
        if let Value::Mapping(_) = child {
            flatten(child, &name, fname, out)?;
        } else {
            let value = infer(child).map_err(|message| ParamError::BadValue {
                name: name.clone(),
                origin: format!("file {fname}"),
                message,
            })?;
            out.push((name, value));
        }
    }
    Ok(())
}

/// rcl's type inference from a YAML value.
pub fn infer(v: &Value) -> Result<ParamValue, String> {
    match v {
        Value::Bool(b) => Ok(ParamValue::Bool(*b)),
        Value::Number(n) => {
            if let Some(i) = n.as_i64() {
                Ok(ParamValue::Integer(i))
            } else if n.is_f64() {
                Ok(ParamValue::Double(n.as_f64().unwrap_or(f64::NAN)))
            } else {
                Err(format!("integer {n} does not fit in 64 signed bits"))
            }
        }
        Value::String(s) => Ok(ParamValue::String(s.clone())),
        Value::Sequence(items) => infer_array(items),
        Value::Null => Err("no value given (null)".to_string()),
        Value::Tagged(t) => infer(&t.value),
        Value::Mapping(_) => Err("a mapping is not a parameter value".to_string()),
    }
}

fn infer_array(items: &[Value]) -> Result<ParamValue, String> {
    if items.is_empty() {
        return Ok(ParamValue::StringArray(vec![]));
    }
    let vals: Vec<ParamValue> = items.iter().map(infer).collect::<Result<_, _>>()?;
    let Some(first) = vals.first().map(ParamValue::param_type) else {
        return Ok(ParamValue::StringArray(vec![]));
    };
    if vals.iter().any(|v| v.param_type() != first) {
        return Err("array elements must all have one type (rcl does not mix bool, integer, double, string)".into());
    }
    macro_rules! collect {
        ($variant:ident) => {
            vals.into_iter()
                .filter_map(|v| {
                    if let ParamValue::$variant(x) = v {
                        Some(x)
                    } else {
                        None
                    }
                })
                .collect()
        };
    }
    use crate::param_value::ParamType as T;
    Ok(match first {
        T::Bool => ParamValue::BoolArray(collect!(Bool)),
        T::Integer => ParamValue::IntegerArray(collect!(Integer)),
        T::Double => ParamValue::DoubleArray(collect!(Double)),
        T::String => ParamValue::StringArray(collect!(String)),
        _ => return Err("nested arrays are not parameter values".into()),
    })
}

/// Parses the value of `-p name:=value` as a YAML scalar or flow sequence.
pub fn parse_override_value(text: &str) -> Result<ParamValue, String> {
    let v: Value =
        serde_yaml_ng::from_str(text).map_err(|e| format!("`{text}` is not a YAML value: {e}"))?;
    if let Value::Mapping(_) = v {
        return Err(format!("`{text}` is a mapping, not a parameter value"));
    }
    infer(&v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wildcards_and_namespaces() {
        assert!(node_matches("/**", "/ns/a"));
        assert!(node_matches("/**", "/a"));
        assert!(node_matches("/*", "/a"));
        assert!(!node_matches("/*", "/ns/a"));
        assert!(node_matches("/ns/*", "/ns/a"));
        assert!(node_matches("/**/a", "/x/y/a"));
        assert!(node_matches("/**/a", "/a"));
        assert!(node_matches("a", "/a"));
        assert!(!node_matches("a", "/ns/a"));
        assert!(node_matches("/ns/a", "/ns/a"));
    }

    #[test]
    fn file_keys_nested_and_ordered() {
        let text = "/**:\n  ros__parameters:\n    kd: 1\n    model:\n      body_mass: 4.0\nctl:\n  ros__parameters:\n    kd: 2.5\n/ns:\n  ctl:\n    ros__parameters:\n      kd: 9.0\n";
        let p = parse_for_node(text, "f.yaml", "/ctl").unwrap();
        assert_eq!(
            p,
            vec![
                ("kd".into(), ParamValue::Integer(1)),
                ("model.body_mass".into(), ParamValue::Double(4.0)),
                ("kd".into(), ParamValue::Double(2.5)),
            ]
        );
        let p = parse_for_node(text, "f.yaml", "/ns/ctl").unwrap();
        assert_eq!(
            p.last().unwrap(),
            &("kd".to_string(), ParamValue::Double(9.0))
        );
    }

    #[test]
    fn malformed_yaml_names_file_line_column() {
        let e = parse_for_node(
            "a:\n  ros__parameters:\n    kd: [1, 2\n",
            "cfg/x.yaml",
            "/a",
        )
        .unwrap_err();
        match &e {
            ParamError::Yaml {
                file, line, column, ..
            } => {
                assert_eq!(file, "cfg/x.yaml");
                assert!(*line >= 3, "{e}");
                assert!(*column > 0);
            }
            other => panic!("{other:?}"),
        }
        assert!(e.to_string().starts_with("cfg/x.yaml:"), "{e}");
    }

    #[test]
    fn arrays_and_inference() {
        assert_eq!(
            parse_override_value("[1, 2]").unwrap(),
            ParamValue::IntegerArray(vec![1, 2])
        );
        assert_eq!(parse_override_value("[1.0, 2]").unwrap_err(), "array elements must all have one type (rcl does not mix bool, integer, double, string)");
        assert_eq!(
            parse_override_value("true").unwrap(),
            ParamValue::Bool(true)
        );
        assert_eq!(
            parse_override_value("'1'").unwrap(),
            ParamValue::String("1".into())
        );
        assert_eq!(
            parse_override_value("ankle_grf").unwrap(),
            ParamValue::String("ankle_grf".into())
        );
        assert_eq!(
            parse_override_value("1e-3").unwrap(),
            ParamValue::Double(1e-3)
        );
        assert!(parse_override_value("").is_err());
    }

    #[test]
    fn structure_errors() {
        assert!(matches!(
            parse_for_node("- a\n", "f", "/a"),
            Err(ParamError::Structure { .. })
        ));
        assert!(matches!(
            parse_for_node("a:\n  ros__parameters: 3\n", "f", "/a"),
            Err(ParamError::Structure { .. })
        ));
        assert!(matches!(
            parse_for_node("a:\n  ros__parameters:\n    x: ~\n", "f", "/a"),
            Err(ParamError::BadValue { .. })
        ));
    }
}
