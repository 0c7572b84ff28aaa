//! Start-up of a node: the command line (the node's own `clap` options, then
//! `--ros-args`), its identity, its typed parameters and the domain id.

use crate::names::{NameError, NodeIdentity};
use crate::param_error::ParamError;
use crate::param_file::{load_for_node, parse_override_value};
use crate::param_set::{NodeParameters, ParamSet};
use crate::param_spec::{ParamSpec, Range};
use crate::param_value::ParamValue;
use crate::ros_args::{split, ParamSource, Remap, RosArgs, RosArgsError};

/// Options every node has, flattened into its `clap` parser.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct CommonArgs {
    /// ROS domain id (0-232); overrides the ROS_DOMAIN_ID environment variable.
    #[arg(long, value_name = "ID")]
    pub domain_id: Option<u16>,
    /// Run with SCHED_FIFO at this priority (1-99; all threads, DDS's included); 0: off.
    #[arg(long, value_name = "PRIO", default_value_t = 0, value_parser = clap::value_parser!(u8).range(0..=99))]
    pub rt_priority: u8,
    /// Pin the node (all its threads, DDS's included) to these CPUs, e.g. `0` or `0,1`.
    /// On a small VM, one core for the whole loop avoids cross-CPU wake-ups.
    #[arg(long, value_name = "CPUS", value_delimiter = ',')]
    pub cpus: Vec<usize>,
    /// Lock all memory (mlockall) so page faults cannot stall the loop.
    #[arg(long)]
    pub mlockall: bool,
    /// Keep the idle wake-up latency of the node's CPUs (--cpus; without it every CPU's)
    /// at or below this many µs while the node runs (PM QoS; 0: idle CPUs poll instead of
    /// halting). On a VM a halted vCPU can wake a 1 ms timer milliseconds late.
    #[arg(long, value_name = "US")]
    pub cpu_latency_us: Option<u32>,
    /// At exit, write the node's timing statistics (JSON) to this file.
    #[arg(long, value_name = "FILE")]
    pub stats: Option<std::path::PathBuf>,
}

/// Why a node cannot start: every case exits with code 2.
#[derive(Debug, thiserror::Error)]
pub enum StartupError {
    #[error(transparent)]
    RosArgs(#[from] RosArgsError),
    #[error(transparent)]
    Name(#[from] NameError),
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error("ROS_DOMAIN_ID=`{0}` is not a domain id: expected an integer in 0..=232")]
    DomainEnv(String),
    #[error("--domain-id {0} is out of range: expected 0..=232")]
    DomainArg(u16),
    #[error("{0}")]
    Usage(String),
}

/// Everything a node binary knows after start-up.
#[derive(Debug, Clone)]
pub struct NodeConfig<P> {
    pub identity: NodeIdentity,
    pub params: P,
    pub param_set: ParamSet,
    pub remaps: Vec<Remap>,
    pub ros: RosArgs,
    pub domain_id: u16,
    pub use_sim_time: bool,
    pub log_level: String,
    /// `--log-level rustdds:=LEVEL`: the DDS libraries' level ([`crate::logging::DDS_LOGGER`]).
    pub dds_log_level: Option<String>,
    /// The options every node has.
    pub common: CommonArgs,
}

impl<P: NodeParameters> NodeConfig<P> {
    /// Sets parameters the node derives at start-up from its other parameters (gains it
    /// designs, a model it reads from a file), so that the typed parameters, the parameter
    /// services (`ros2 param get`) and later run-time changes all see the derived values.
    /// Each is validated against its declared type and range, with `origin` naming where
    /// it came from in the error; nothing is set unless all of them are.
    pub fn set_derived(
        &mut self,
        values: &[(&str, ParamValue)],
        origin: &str,
    ) -> Result<(), ParamError> {
        let mut set = self.param_set.clone();
        for (name, value) in values {
            set.set(name, value.clone(), origin)?;
        }
        self.params = P::from_set(&set)?;
        self.param_set = set;
        Ok(())
    }
}

impl<P> NodeConfig<P> {
    /// The parameters of node `name` composed into this node's process (a ROS 2
    /// component in the same container): its section of the same parameter files, in this
    /// node's namespace, and the `-p name:param:=value` overrides naming it; overrides
    /// that name no node are this node's own. An error names the parameter and where it
    /// came from, as the node's own start-up would.
    pub fn composed<Q: NodeParameters>(&self, name: &str) -> Result<Q, ParamError> {
        let id = NodeIdentity {
            name: name.to_string(),
            namespace: self.identity.namespace.clone(),
        };
        let mut specs = Q::specs();
        specs.extend(common_specs());
        let ros = RosArgs {
            params: self
                .ros
                .params
                .iter()
                .filter(|s| !matches!(s, ParamSource::Override { node: None, .. }))
                .cloned()
                .collect(),
            ..self.ros.clone()
        };
        Q::from_set(&load_params(specs, &ros, &id)?)
    }

    /// A topic name after namespace expansion and remapping.
    pub fn topic(&self, name: &str) -> Result<String, NameError> {
        self.identity.resolve_topic(name, &self.remaps)
    }
}

/// The parameters every node has in addition to its own.
pub fn common_specs() -> Vec<ParamSpec> {
    vec![ParamSpec {
        name: "use_sim_time".into(),
        ty: crate::ParamType::Bool,
        default: ParamValue::Bool(false),
        range: Range::Any,
        doc: "Follow /clock (rosgraph_msgs/msg/Clock) instead of the system clock.",
        dynamic: false,
    }]
}

/// Builds the parameter set of node `fqn` from the ROS arguments: defaults, then every
/// `--params-file` and `-p` in command-line order (later wins).
pub fn load_params(
    specs: Vec<ParamSpec>,
    ros: &RosArgs,
    id: &NodeIdentity,
) -> Result<ParamSet, ParamError> {
    let mut set = ParamSet::new(specs);
    let fqn = id.fqn();
    for src in &ros.params {
        match src {
            ParamSource::File(path) => {
                let origin = format!("file {}", path.display());
                for (name, value) in load_for_node(path, &fqn)? {
                    set.set(&name, value, &origin)?;
                }
            }
            ParamSource::Override { node, name, value } => {
                if node.as_deref().is_some_and(|n| n != id.name && n != fqn) {
                    continue;
                }
                let origin = "command line -p".to_string();
                let v = parse_override_value(value).map_err(|message| ParamError::BadValue {
                    name: name.clone(),
                    origin: origin.clone(),
                    message,
                })?;
                set.set(name, v, &origin)?;
            }
        }
    }
    Ok(set)
}

/// The table of parameters that `--help` prints.
pub fn params_help(specs: &[ParamSpec]) -> String {
    let mut s =
        String::from("Parameters (set with --ros-args -p name:=value or --params-file FILE):\n");
    for p in specs {
        s.push_str(&format!(
            "  {:<34} {:<13} default {:<12} range {}{}\n      {}\n",
            p.name,
            p.ty.name(),
            p.default.to_string(),
            p.range.describe(),
            if p.dynamic {
                ""
            } else {
                "  (read-only at run time)"
            },
            p.doc
        ));
    }
    s
}

/// The domain id: `--domain-id`, else `ROS_DOMAIN_ID`, else 0.
pub fn domain_id(cli: Option<u16>, env: Option<String>) -> Result<u16, StartupError> {
    if let Some(d) = cli {
        return if d <= 232 {
            Ok(d)
        } else {
            Err(StartupError::DomainArg(d))
        };
    }
    match env {
        None => Ok(0),
        Some(s) if s.trim().is_empty() => Ok(0),
        Some(s) => match s.trim().parse::<u16>() {
            Ok(d) if d <= 232 => Ok(d),
            _ => Err(StartupError::DomainEnv(s)),
        },
    }
}

/// Parses the command line of a node whose own options are `C` and whose parameters are
/// `P`. Returns `Ok(None)` when `--help` or `--version` was printed.
pub fn parse<C, P>(
    default_name: &str,
    argv: &[String],
    common: impl Fn(&C) -> &CommonArgs,
) -> Result<Option<(C, NodeConfig<P>)>, StartupError>
where
    C: clap::Parser,
    P: NodeParameters,
{
    let split = split(argv)?;
    let mut specs = P::specs();
    specs.extend(common_specs());
    let cmd = <C as clap::CommandFactory>::command()
        .after_help(params_help(&specs))
        .after_long_help(params_help(&specs));
    let matches = match cmd.try_get_matches_from(&split.node_args) {
        Ok(m) => m,
        Err(e)
            if matches!(
                e.kind(),
                clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion
            ) =>
        {
            let _ = e.print();
            return Ok(None);
        }
        Err(e) => return Err(StartupError::Usage(e.render().to_string())),
    };
    let cli = <C as clap::FromArgMatches>::from_arg_matches(&matches)
        .map_err(|e| StartupError::Usage(e.to_string()))?;
    let identity = NodeIdentity::resolve(default_name, &split.ros.remaps)?;
    let set = load_params(specs, &split.ros, &identity)?;
    let params = P::from_set(&set)?;
    let use_sim_time = matches!(set.get("use_sim_time"), Some(ParamValue::Bool(true)));
    let common_args = common(&cli).clone();
    let domain = domain_id(common_args.domain_id, std::env::var("ROS_DOMAIN_ID").ok())?;
    // The last `--log-level [name:=]LEVEL` whose logger name passes `wanted`, as rcl.
    let last_level = |wanted: &dyn Fn(Option<&str>) -> bool| {
        split
            .ros
            .log_levels
            .iter()
            .rev()
            .find(|(n, _)| wanted(n.as_deref()))
            .map(|(_, l)| l.clone())
    };
    let log_level =
        last_level(&|n| n.is_none_or(|n| n == identity.name)).unwrap_or_else(|| "info".into());
    let dds_log_level = last_level(&|n| n == Some(crate::logging::DDS_LOGGER));
    Ok(Some((
        cli,
        NodeConfig {
            identity,
            params,
            param_set: set,
            remaps: split.ros.remaps.clone(),
            ros: split.ros,
            domain_id: domain,
            use_sim_time,
            log_level,
            dds_log_level,
            common: common_args,
        },
    )))
}
