//! Which topics the recorder subscribes to: by default every topic the suite publishes,
//! with its type and its publisher's QoS; on the command line, a name from that table or
//! `NAME:TYPE` for any other topic of a type the suite knows.

use balance_msgs::catalogue::{self, TypeInfo};
use dds_link::qos;
use dds_link::Qos;

/// The topics the suite's nodes publish: (name, type, the publisher's QoS).
pub fn suite() -> Vec<(&'static str, &'static str, Qos)> {
    vec![
        ("/clock", "rosgraph_msgs/msg/Clock", qos::clock()),
        (
            "joint_states",
            "sensor_msgs/msg/JointState",
            qos::default_qos(),
        ),
        (
            "load_cells",
            "balance_msgs/msg/LoadCellArray",
            qos::default_qos(),
        ),
        (
            "sim/ground_truth",
            "balance_msgs/msg/GroundTruth",
            qos::default_qos(),
        ),
        ("imu", "sensor_msgs/msg/Imu", qos::default_qos()),
        (
            "sim/robot_state",
            "balance_msgs/msg/RobotGroundTruth",
            qos::default_qos(),
        ),
        (
            "cop",
            "balance_msgs/msg/CenterOfPressure",
            qos::default_qos(),
        ),
        (
            "kinematic_state",
            "balance_msgs/msg/KinematicState",
            qos::default_qos(),
        ),
        (
            "joint_commands",
            "sensor_msgs/msg/JointState",
            qos::default_qos(),
        ),
        (
            "controller/status",
            "balance_msgs/msg/ControllerStatus",
            qos::default_qos(),
        ),
        (
            "loop_timing",
            "balance_msgs/msg/LoopTiming",
            qos::default_qos(),
        ),
        // Latched: the recorder gets the robot's commander even when it starts later.
        ("commander", "balance_msgs/msg/Commander", qos::latched()),
        // What robot_state_publisher would send (the state estimator, #26): the URDF and
        // the fixed joints latched, the moving ones at 100 Hz; a viewer draws the robot
        // from them.
        ("robot_description", "std_msgs/msg/String", qos::latched()),
        ("/tf_static", "tf2_msgs/msg/TFMessage", qos::latched()),
        ("/tf", "tf2_msgs/msg/TFMessage", qos::tf()),
        // The simulator's ground truth and the full-body law's aims as markers (20 Hz of
        // simulated time).
        (
            "markers",
            "visualization_msgs/msg/MarkerArray",
            qos::default_qos(),
        ),
        (
            "controller/markers",
            "visualization_msgs/msg/MarkerArray",
            qos::default_qos(),
        ),
    ]
}

/// One topic to record.
#[derive(Debug, Clone)]
pub struct Choice {
    /// As given (resolved against the node's namespace and remaps later).
    pub name: String,
    pub ty: TypeInfo,
    /// The publisher's QoS where the suite defines it; `None` for other topics.
    pub publisher_qos: Option<Qos>,
}

fn same_topic(a: &str, b: &str) -> bool {
    a.trim_start_matches('/') == b.trim_start_matches('/')
}

/// Parses the `--topics` arguments (empty: the whole suite table).
pub fn choose(args: &[String]) -> Result<Vec<Choice>, String> {
    let table = suite();
    let lookup = |ty: &str| {
        catalogue::find(ty).ok_or_else(|| {
            let known: Vec<&str> = catalogue::all().iter().map(|t| t.name).collect();
            format!(
                "type `{ty}` is not known to this recorder: expected one of {}",
                known.join(", ")
            )
        })
    };
    if args.is_empty() {
        return table
            .into_iter()
            .map(|(n, t, q)| {
                Ok(Choice {
                    name: n.to_string(),
                    ty: lookup(t)?,
                    publisher_qos: Some(q),
                })
            })
            .collect();
    }
    let mut out: Vec<Choice> = Vec::new();
    for arg in args {
        let choice = match arg.split_once(':') {
            Some((name, ty)) => Choice {
                name: name.to_string(),
                ty: lookup(ty).map_err(|e| format!("topic `{name}`: {e}"))?,
                publisher_qos: table
                    .iter()
                    .find(|(n, t, _)| same_topic(n, name) && *t == ty)
                    .map(|(_, _, q)| q.clone()),
            },
            None => {
                let (n, t, q) = table.iter().find(|(n, _, _)| same_topic(n, arg)).ok_or_else(|| {
                    let names: Vec<&str> = table.iter().map(|(n, _, _)| *n).collect();
                    format!(
                        "topic `{arg}` is not one the suite publishes ({}): give its type as `{arg}:pkg/msg/Type`",
                        names.join(", ")
                    )
                })?;
                Choice {
                    name: n.to_string(),
                    ty: lookup(t)?,
                    publisher_qos: Some(q.clone()),
                }
            }
        };
        if out.iter().any(|c| same_topic(&c.name, &choice.name)) {
            return Err(format!("topic `{}` is listed twice", choice.name));
        }
        out.push(choice);
    }
    Ok(out)
}

/// Which topics beyond the fixed list are recorded when discovery finds them, and which
/// are left out of both.
#[derive(Debug, Default)]
pub struct Filter {
    /// Every discovered topic (`--all`).
    pub all: bool,
    /// The discovered topics whose names match (`--regex`).
    pub regex: Option<regex::Regex>,
    /// Left out (`--exclude-regex`).
    pub exclude_regex: Option<regex::Regex>,
    /// Left out (`--exclude-topics`).
    pub exclude: Vec<String>,
}

impl Filter {
    /// The filter of the options; a regular expression that does not parse is refused,
    /// naming it.
    pub fn new(
        all: bool,
        regex: Option<&str>,
        exclude_regex: Option<&str>,
        exclude: &[String],
    ) -> Result<Self, String> {
        let compile = |flag: &str, r: Option<&str>| {
            r.map(|r| regex::Regex::new(r).map_err(|e| format!("{flag} `{r}`: {e}")))
                .transpose()
        };
        Ok(Self {
            all,
            regex: compile("--regex", regex)?,
            exclude_regex: compile("--exclude-regex", exclude_regex)?,
            exclude: exclude.to_vec(),
        })
    }

    /// Whether discovered topics are looked for at all.
    pub fn discovers(&self) -> bool {
        self.all || self.regex.is_some()
    }

    /// Whether `name` (resolved) is left out.
    pub fn excludes(&self, name: &str) -> bool {
        self.exclude.iter().any(|e| same_topic(e, name))
            || self
                .exclude_regex
                .as_ref()
                .is_some_and(|r| r.is_match(name))
    }

    /// Whether a discovered topic `name` (resolved) is recorded.
    pub fn wants(&self, name: &str) -> bool {
        (self.all || self.regex.as_ref().is_some_and(|r| r.is_match(name))) && !self.excludes(name)
    }
}

/// The suite's publisher QoS of a topic, where the suite publishes it with that type.
pub fn suite_qos(name: &str, type_name: &str) -> Option<Qos> {
    suite()
        .into_iter()
        .find(|(n, t, _)| same_topic(n, name) && *t == type_name)
        .map(|(_, _, q)| q)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_the_suite_and_bad_names_are_refused() {
        assert_eq!(choose(&[]).unwrap().len(), suite().len());
        let c = choose(&["cop".into(), "/ft:geometry_msgs/msg/WrenchStamped".into()]).unwrap();
        assert_eq!(c[0].ty.name, "balance_msgs/msg/CenterOfPressure");
        assert!(c[1].publisher_qos.is_none());
        let e = choose(&["/nope".into()]).unwrap_err();
        assert!(e.contains("`/nope`") && e.contains("pkg/msg/Type"), "{e}");
        let e = choose(&["/odom:nav_msgs/msg/Odometry".into()]).unwrap_err();
        assert!(
            e.contains("nav_msgs/msg/Odometry") && e.contains("expected one of"),
            "{e}"
        );
        assert!(choose(&["cop".into(), "/cop".into()])
            .unwrap_err()
            .contains("twice"));
    }

    #[test]
    fn discovered_topics_are_matched_then_excluded() {
        let f = Filter::new(
            false,
            Some("^/(cop|joint_.*)$"),
            Some("commands"),
            &["joint_states".into()],
        )
        .unwrap();
        assert!(f.discovers());
        assert!(f.wants("/cop"));
        assert!(!f.wants("/joint_commands"), "excluded by the regex");
        assert!(!f.wants("/joint_states"), "excluded by name");
        assert!(!f.wants("/imu"), "not matched");
        assert!(Filter::new(true, None, None, &[])
            .unwrap()
            .wants("/anything"));
        assert!(!Filter::default().discovers());
        let e = Filter::new(false, Some("(("), None, &[]).unwrap_err();
        assert!(e.contains("--regex `((`"), "{e}");
    }
}
