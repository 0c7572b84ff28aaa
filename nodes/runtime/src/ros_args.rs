//! The ROS 2 command line (`--ros-args ... [--]`), parsed with rcl's semantics.
//!
//! Arguments outside `--ros-args` blocks belong to the node's own `clap` parser. Inside a
//! block: `-p/--param [node:]name:=value`, `--params-file FILE`, `-r/--remap [node:]from:=to`
//! (with `__node`/`__name` and `__ns`), `--log-level [name:=]LEVEL`, `-e/--enclave X`, and
//! the rosout/stdout/external-lib log switches. Several blocks are allowed; `--` ends one.
//! An unknown ROS flag is an error, as in rclcpp.

use std::path::PathBuf;

/// Where a parameter value comes from, in command-line order.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamSource {
    /// `--params-file FILE`.
    File(PathBuf),
    /// `-p [node:]name:=value`, the value still YAML text.
    Override {
        node: Option<String>,
        name: String,
        value: String,
    },
}

/// A remapping rule `[node:]from:=to`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Remap {
    pub node: Option<String>,
    pub from: String,
    pub to: String,
}

/// Everything the ROS part of the command line said.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RosArgs {
    /// Parameter files and overrides in the order given (later ones win).
    pub params: Vec<ParamSource>,
    /// Remap rules in the order given (the first matching one applies, as in rcl).
    pub remaps: Vec<Remap>,
    /// `--log-level LEVEL` (default for all loggers) and `--log-level name:=LEVEL`.
    pub log_levels: Vec<(Option<String>, String)>,
    pub enclave: Option<String>,
    pub rosout_logs: Option<bool>,
    pub stdout_logs: Option<bool>,
}

/// The command line split in two: the node's own arguments (with `argv[0]`) and ROS's.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SplitArgs {
    pub node_args: Vec<String>,
    pub ros: RosArgs,
}

/// What is wrong with the ROS arguments.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RosArgsError {
    #[error("--ros-args: `{flag}` expects a value ({expected}), but the command line ends")]
    MissingValue {
        flag: String,
        expected: &'static str,
    },
    #[error("--ros-args: `{flag} {value}` is malformed: expected {expected}")]
    Malformed {
        flag: String,
        value: String,
        expected: &'static str,
    },
    #[error("--ros-args: unknown ROS argument `{0}` (known: -p/--param, --params-file, -r/--remap, --log-level, -e/--enclave, --enable/--disable-rosout-logs, --enable/--disable-stdout-logs)")]
    Unknown(String),
    #[error("--ros-args: log level `{0}` is not one of debug, info, warn, error, fatal")]
    LogLevel(String),
}

/// The log levels rcl accepts (case-insensitive).
pub const LOG_LEVELS: [&str; 5] = ["debug", "info", "warn", "error", "fatal"];

/// Splits `argv` (including `argv[0]`) into the node's own arguments and the ROS arguments.
pub fn split(argv: &[String]) -> Result<SplitArgs, RosArgsError> {
    let mut out = SplitArgs::default();
    let mut i = 0;
    let mut in_ros = false;
    while let Some(a) = argv.get(i) {
        if !in_ros {
            if a == "--ros-args" {
                in_ros = true;
            } else {
                out.node_args.push(a.clone());
            }
            i += 1;
            continue;
        }
        let value = |i: usize, expected: &'static str| -> Result<String, RosArgsError> {
            argv.get(i + 1)
                .cloned()
                .ok_or_else(|| RosArgsError::MissingValue {
                    flag: argv.get(i).cloned().unwrap_or_default(),
                    expected,
                })
        };
        // `[node:]lhs:=rhs` as the value of flag i.
        let rule = |i: usize, expected: &'static str| {
            let v = value(i, expected)?;
            split_rule(&v).ok_or_else(|| RosArgsError::Malformed {
                flag: argv.get(i).cloned().unwrap_or_default(),
                value: v.clone(),
                expected,
            })
        };
        match a.as_str() {
            "--" => in_ros = false,
            "--ros-args" => {}
            "-p" | "--param" => {
                let (node, name, val) = rule(i, "[node:]name:=value")?;
                out.ros.params.push(ParamSource::Override {
                    node,
                    name,
                    value: val,
                });
                i += 1;
            }
            "--params-file" => {
                let v = value(i, "a YAML file")?;
                out.ros.params.push(ParamSource::File(PathBuf::from(v)));
                i += 1;
            }
            "-r" | "--remap" => {
                let (node, from, to) = rule(i, "[node:]from:=to")?;
                out.ros.remaps.push(Remap { node, from, to });
                i += 1;
            }
            "--log-level" => {
                let v = value(i, "LEVEL or name:=LEVEL")?;
                let (name, level) = match v.split_once(":=") {
                    Some((n, l)) => (Some(n.to_string()), l.to_string()),
                    None => (None, v.clone()),
                };
                let lower = level.to_ascii_lowercase();
                if !LOG_LEVELS.contains(&lower.as_str()) {
                    return Err(RosArgsError::LogLevel(level));
                }
                out.ros.log_levels.push((name, lower));
                i += 1;
            }
            "-e" | "--enclave" => {
                out.ros.enclave = Some(value(i, "an enclave name")?);
                i += 1;
            }
            "--enable-rosout-logs" => out.ros.rosout_logs = Some(true),
            "--disable-rosout-logs" => out.ros.rosout_logs = Some(false),
            "--enable-stdout-logs" => out.ros.stdout_logs = Some(true),
            "--disable-stdout-logs" => out.ros.stdout_logs = Some(false),
            "--enable-external-lib-logs" | "--disable-external-lib-logs" => {}
            "--log-config-file" => i += 1,
            other => return Err(RosArgsError::Unknown(other.to_string())),
        }
        i += 1;
    }
    Ok(out)
}

/// Splits `[node:]lhs:=rhs`. The node prefix is the part before a single `:` that is not
/// part of `:=`.
fn split_rule(rule: &str) -> Option<(Option<String>, String, String)> {
    let (lhs, rhs) = rule.split_once(":=")?;
    if lhs.is_empty() {
        return None;
    }
    match lhs.split_once(':') {
        Some((node, name)) if !node.is_empty() && !name.is_empty() => {
            Some((Some(node.to_string()), name.to_string(), rhs.to_string()))
        }
        Some(_) => None,
        None => Some((None, lhs.to_string(), rhs.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn argv(s: &str) -> Vec<String> {
        s.split_whitespace().map(str::to_string).collect()
    }

    #[test]
    fn node_args_and_several_blocks() {
        let a = split(&argv(
            "prog --mine 1 --ros-args -p kd:=1.5 --params-file a.yaml -- --other --ros-args -r __node:=ctl -p ctl:kf:=0.1 --log-level DEBUG",
        ))
        .unwrap();
        assert_eq!(a.node_args, argv("prog --mine 1 --other"));
        assert_eq!(
            a.ros.params,
            vec![
                ParamSource::Override {
                    node: None,
                    name: "kd".into(),
                    value: "1.5".into()
                },
                ParamSource::File("a.yaml".into()),
                ParamSource::Override {
                    node: Some("ctl".into()),
                    name: "kf".into(),
                    value: "0.1".into()
                },
            ]
        );
        assert_eq!(
            a.ros.remaps,
            vec![Remap {
                node: None,
                from: "__node".into(),
                to: "ctl".into()
            }]
        );
        assert_eq!(a.ros.log_levels, vec![(None, "debug".to_string())]);
    }

    #[test]
    fn remap_with_node_prefix_and_values_with_colons() {
        let a = split(&argv("p --ros-args -r sim:/cop:=/cop2 -p frame:=a:b")).unwrap();
        assert_eq!(
            a.ros.remaps[0],
            Remap {
                node: Some("sim".into()),
                from: "/cop".into(),
                to: "/cop2".into()
            }
        );
        assert_eq!(
            a.ros.params[0],
            ParamSource::Override {
                node: None,
                name: "frame".into(),
                value: "a:b".into()
            }
        );
    }

    #[test]
    fn errors_name_the_flag() {
        assert_eq!(
            split(&argv("p --ros-args -p")).unwrap_err(),
            RosArgsError::MissingValue {
                flag: "-p".into(),
                expected: "[node:]name:=value"
            }
        );
        let e = split(&argv("p --ros-args -p kd=1")).unwrap_err();
        assert!(e.to_string().contains("kd=1"), "{e}");
        assert_eq!(
            split(&argv("p --ros-args --bogus")).unwrap_err(),
            RosArgsError::Unknown("--bogus".into())
        );
        assert_eq!(
            split(&argv("p --ros-args --log-level loud")).unwrap_err(),
            RosArgsError::LogLevel("loud".into())
        );
    }

    #[test]
    fn trailing_double_dash_returns_to_node_args() {
        let a = split(&argv("p --ros-args -- --ros-args")).unwrap();
        assert_eq!(a.node_args, argv("p"));
    }
}
