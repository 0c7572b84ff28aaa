//! rcl argument and parameter cases: files with wildcards and namespaced keys, override
//! order, type inference, ranges, arrays and the error messages.

use node_runtime::node_config::{load_params, params_help, parse};
use node_runtime::ros_args::split;
use node_runtime::*;
use std::io::Write;

node_runtime::parameters! {
    /// A test node's parameters.
    pub struct TestParams {
        /// Derivative gain [N m s/rad].
        kd: f64 = 1.25, Range::float(0.0, 100.0), dynamic;
        /// Number of cells.
        cells: i64 = 2, Range::int(1, 64), fixed;
        /// The law.
        law: String = "ankle_grf".to_string(), Range::OneOf(&["ankle_grf", "full_body"]), fixed;
        /// The model group.
        model: group TestModelParams;
        /// Cell x positions [m].
        positions: Vec<f64> = vec![-0.06, 0.06], Range::float(-1.0, 1.0), fixed;
        /// Enabled.
        enabled: bool = true, Range::Any, dynamic;
    }
}

node_runtime::parameters! {
    /// A nested group: `model.*`, read as `params.model.body_mass`.
    pub struct TestModelParams {
        /// Body mass [kg].
        body_mass: f64 = 4.0, Range::float(0.0, 1000.0), dynamic;
    }
}

fn argv(s: &str) -> Vec<String> {
    s.split_whitespace().map(str::to_string).collect()
}

fn file(text: &str) -> tempfile::NamedTempFile {
    let mut f = tempfile::Builder::new().suffix(".yaml").tempfile().unwrap();
    f.write_all(text.as_bytes()).unwrap();
    f
}

fn load(args: &str) -> Result<TestParams, ParamError> {
    let s = split(&argv(args)).unwrap();
    let id = NodeIdentity::resolve("ctl", &s.ros.remaps).unwrap();
    let set = load_params(TestParams::specs(), &s.ros, &id)?;
    TestParams::from_set(&set)
}

#[test]
fn defaults_and_dotted_names() {
    let p = load("x").unwrap();
    assert_eq!(p, TestParams::default());
    let names: Vec<String> = TestParams::specs().into_iter().map(|s| s.name).collect();
    assert!(names.contains(&"model.body_mass".to_string()));
}

#[test]
fn integer_accepted_for_double_but_not_double_for_integer() {
    let f = file("ctl:\n  ros__parameters:\n    kd: 1\n    positions: [0, 1]\n");
    let p = load(&format!(
        "x --ros-args --params-file {}",
        f.path().display()
    ))
    .unwrap();
    assert_eq!(p.kd, 1.0);
    assert_eq!(p.positions, vec![0.0, 1.0]);
    let f = file("ctl:\n  ros__parameters:\n    cells: 1.5\n");
    let e = load(&format!(
        "x --ros-args --params-file {}",
        f.path().display()
    ))
    .unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("`cells`") && msg.contains("1.5") && msg.contains("expected integer"),
        "{msg}"
    );
    assert!(msg.contains(&f.path().display().to_string()), "{msg}");
}

#[test]
fn later_sources_override_earlier_in_command_line_order() {
    let a = file("/**:\n  ros__parameters:\n    kd: 2.0\n    cells: 4\n");
    let b = file("ctl:\n  ros__parameters:\n    kd: 3.0\n");
    let args = format!(
        "x --ros-args -p kd:=9.0 --params-file {} --params-file {} -- --ros-args -p cells:=8",
        a.path().display(),
        b.path().display()
    );
    let p = load(&args).unwrap();
    assert_eq!(p.kd, 3.0);
    assert_eq!(p.cells, 8);
    let args = format!(
        "x --ros-args --params-file {} -p kd:=9.0",
        b.path().display()
    );
    assert_eq!(load(&args).unwrap().kd, 9.0);
}

#[test]
fn node_prefix_and_namespaced_keys() {
    let f = file("/robot/ctl:\n  ros__parameters:\n    kd: 5.0\nother:\n  ros__parameters:\n    bogus: 1\n/robot/*:\n  ros__parameters:\n    cells: 3\n");
    let p = load(&format!(
        "x --ros-args -r __ns:=/robot --params-file {} -p other:kd:=7.0 -p ctl:law:=full_body",
        f.path().display()
    ))
    .unwrap();
    assert_eq!(p.kd, 5.0);
    assert_eq!(p.cells, 3);
    assert_eq!(p.law, "full_body");
    // Renamed by __node: the file's `ctl` key no longer applies.
    let p = load(&format!(
        "x --ros-args -r __ns:=/robot -r __node:=c2 --params-file {}",
        f.path().display()
    ))
    .unwrap();
    assert_eq!(p.kd, 1.25);
    assert_eq!(p.cells, 3);
}

#[test]
fn unknown_parameter_names_it_and_the_closest() {
    let e = load("x --ros-args -p kdd:=1.0").unwrap_err();
    assert_eq!(
        e.to_string(),
        "unknown parameter `kdd` (from command line -p); did you mean `kd`?"
    );
    let f = file("ctl:\n  ros__parameters:\n    model:\n      body_mas: 3.0\n");
    let e = load(&format!(
        "x --ros-args --params-file {}",
        f.path().display()
    ))
    .unwrap_err();
    assert!(
        e.to_string().contains("`model.body_mas`") && e.to_string().contains("`model.body_mass`"),
        "{e}"
    );
}

#[test]
fn out_of_range_and_choices() {
    let e = load("x --ros-args -p kd:=-1.0").unwrap_err();
    assert_eq!(e.to_string(), "parameter `kd` (from command line -p): value -1.0 is out of range: expected a finite number in [0, 100]");
    let e = load("x --ros-args -p law:=pid").unwrap_err();
    assert!(
        e.to_string().contains("one of ankle_grf | full_body"),
        "{e}"
    );
    let e = load("x --ros-args -p positions:=[0.0,2.0]").unwrap_err();
    assert!(e.to_string().contains("every element"), "{e}");
    let e = load("x --ros-args -p kd:=.nan").unwrap_err();
    assert!(e.to_string().contains("finite"), "{e}");
    let e = load("x --ros-args -p enabled:=1").unwrap_err();
    assert!(e.to_string().contains("expected bool"), "{e}");
}

#[test]
fn malformed_yaml_and_missing_file() {
    let f = file("ctl:\n  ros__parameters:\n    kd: [1.0\n");
    let e = load(&format!(
        "x --ros-args --params-file {}",
        f.path().display()
    ))
    .unwrap_err();
    assert!(matches!(e, ParamError::Yaml { .. }), "{e}");
    assert!(
        e.to_string()
            .starts_with(&format!("{}:", f.path().display())),
        "{e}"
    );
    let e = load("x --ros-args --params-file /no/such.yaml").unwrap_err();
    assert!(
        e.to_string().starts_with("/no/such.yaml: cannot read"),
        "{e}"
    );
}

#[derive(clap::Parser, Debug)]
#[command(name = "test_node")]
struct Cli {
    #[command(flatten)]
    common: CommonArgs,
    /// An own option.
    #[arg(long, default_value_t = 1)]
    mine: u32,
}

#[test]
fn own_options_before_ros_args_and_help_lists_parameters() {
    let (cli, cfg) = parse::<Cli, TestParams>(
        "ctl",
        &argv("x --mine 3 --domain-id 42 --ros-args -p kd:=2.0 --log-level WARN"),
        |c| &c.common,
    )
    .unwrap()
    .unwrap();
    assert_eq!(cli.mine, 3);
    assert_eq!(cfg.domain_id, 42);
    assert_eq!(cfg.params.kd, 2.0);
    assert_eq!(cfg.log_level, "warn");
    assert_eq!(cfg.dds_log_level, None);
    assert!(!cfg.use_sim_time);
    let help = params_help(&TestParams::specs());
    assert!(
        help.contains("model.body_mass")
            && help.contains("double")
            && help.contains("[0, 1000]")
            && help.contains("Body mass [kg]."),
        "{help}"
    );
    let e = parse::<Cli, TestParams>("ctl", &argv("x --nope"), |c| &c.common).unwrap_err();
    assert!(e.to_string().contains("--nope"), "{e}");
}

/// Values a node derives at start-up land in both the typed parameters and the set the
/// parameter services answer from; one out of range sets none of them and names its origin.
#[test]
fn derived_values_are_validated_and_set_together() {
    let (_, mut cfg) = parse::<Cli, TestParams>("ctl", &argv("x"), |c| &c.common)
        .unwrap()
        .unwrap();
    cfg.set_derived(
        &[
            ("kd", ParamValue::Double(3.5)),
            ("model.body_mass", ParamValue::Double(3.6)),
        ],
        "the design",
    )
    .unwrap();
    assert_eq!((cfg.params.kd, cfg.params.model.body_mass), (3.5, 3.6));
    assert_eq!(cfg.param_set.get("kd"), Some(&ParamValue::Double(3.5)));
    let e = cfg
        .set_derived(
            &[
                ("kd", ParamValue::Double(7.0)),
                ("model.body_mass", ParamValue::Double(-1.0)),
            ],
            "the design",
        )
        .unwrap_err();
    assert!(
        e.to_string()
            .contains("parameter `model.body_mass` (from the design): value -1"),
        "{e}"
    );
    assert_eq!(cfg.params.kd, 3.5);
    assert_eq!(cfg.param_set.get("kd"), Some(&ParamValue::Double(3.5)));
}

#[test]
fn domain_id_from_env_and_option() {
    use node_runtime::node_config::domain_id;
    assert_eq!(domain_id(None, None).unwrap(), 0);
    assert_eq!(domain_id(None, Some("17".into())).unwrap(), 17);
    assert_eq!(domain_id(Some(3), Some("17".into())).unwrap(), 3);
    assert!(domain_id(None, Some("abc".into()))
        .unwrap_err()
        .to_string()
        .contains("ROS_DOMAIN_ID=`abc`"));
    assert!(domain_id(Some(300), None).is_err());
}

/// A node composed into another's process reads its own section of the same files in the
/// host's namespace and the overrides that name it; overrides naming no node are the
/// host's, and a bad value in its section is an error naming the parameter.
#[test]
fn a_composed_node_reads_its_own_section_and_overrides() {
    let f = file(
        "/robot/ctl:\n  ros__parameters:\n    kd: 2.0\n/robot/est:\n  ros__parameters:\n    kd: 3.0\n    cells: 8\nest:\n  ros__parameters:\n    kd: 99.0\n",
    );
    let args = format!(
        "x --ros-args -r __ns:=/robot --params-file {} -p kd:=4.0 -p est:model.body_mass:=7.5",
        f.path().display()
    );
    let (_, cfg) = parse::<Cli, TestParams>("ctl", &argv(&args), |c| &c.common)
        .unwrap()
        .unwrap();
    assert_eq!(cfg.params.kd, 4.0, "the bare override is the host's");
    let est: TestParams = cfg.composed("est").unwrap();
    assert_eq!(
        (est.kd, est.cells, est.model.body_mass),
        (3.0, 8, 7.5),
        "its namespaced section and its own override, not the host's"
    );
    let bad = file("/robot/est:\n  ros__parameters:\n    cells: 0\n");
    let args = format!(
        "x --ros-args -r __ns:=/robot --params-file {}",
        bad.path().display()
    );
    let (_, cfg) = parse::<Cli, TestParams>("ctl", &argv(&args), |c| &c.common)
        .unwrap()
        .unwrap();
    let e = cfg.composed::<TestParams>("est").unwrap_err().to_string();
    assert!(e.contains("cells"), "{e}");
}

/// `--log-level rustdds:=LEVEL` sets the DDS libraries' level and leaves the node's; a
/// name:=LEVEL for another node sets neither.
#[test]
fn the_dds_libraries_have_a_log_level_of_their_own() {
    let (_, cfg) = parse::<Cli, TestParams>(
        "ctl",
        &argv("x --ros-args --log-level rustdds:=DEBUG --log-level other:=error"),
        |c| &c.common,
    )
    .unwrap()
    .unwrap();
    assert_eq!(cfg.dds_log_level.as_deref(), Some("debug"));
    assert_eq!(cfg.log_level, "info");
    let (_, cfg) =
        parse::<Cli, TestParams>("ctl", &argv("x --ros-args --log-level ctl:=warn"), |c| {
            &c.common
        })
        .unwrap()
        .unwrap();
    assert_eq!((cfg.log_level.as_str(), cfg.dds_log_level), ("warn", None));
}
