//! A ROS 2 node over ros2-client: a participant on the configured domain, a node with the
//! resolved name and namespace, and typed publishers/subscriptions on remapped topics.

use balance_msgs::RosMessage;
use node_runtime::NodeConfig;
use ros2_client::{
    Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, QosProfile,
};
use serde::{de::DeserializeOwned, Serialize};
use std::sync::{Arc, Weak};
use std::time::{Duration, Instant};

/// A typed publisher: ros2-client's, behind the suite's own type so node code is typed
/// against this layer, not the DDS library.
pub struct Publisher<T: Serialize> {
    /// Shared with the node's list of its writers ([`RosNode::flush`]), which holds it
    /// weakly: a dropped publisher is not waited for.
    pub(crate) inner: Arc<ros2_client::Publisher<T>>,
}

impl<T: Serialize + std::fmt::Debug> Publisher<T> {
    /// Publishes `msg` (ros2-client stamps it with the write time).
    pub fn publish(&self, msg: T) -> Result<(), LinkError> {
        self.inner.publish(msg).map_err(|e| LinkError::Publish {
            message: format!("{e:?}"),
        })
    }
}

impl<T: Serialize> Publisher<T> {
    /// Waits at most `max_wait` until every matched reliable subscriber has acknowledged
    /// what was published: `Ok(true)` when they have, `Ok(false)` when the time ran out.
    pub fn wait_for_acknowledgments(
        &self,
        max_wait: std::time::Duration,
    ) -> Result<bool, LinkError> {
        self.inner
            .wait_for_acknowledgments(max_wait)
            .map_err(|e| LinkError::Publish {
                message: format!("waiting for acknowledgments: {e:?}"),
            })
    }
}

/// A publisher at a low rate in the samples' time, beside a node's loop (`/tf`, markers):
/// a [`Publisher`] and its [`node_runtime::tick::StampGrid`].
pub struct RatedPublisher<T: Serialize> {
    publ: Publisher<T>,
    grid: node_runtime::tick::StampGrid,
    topic: String,
}

impl<T: RosMessage + Serialize + std::fmt::Debug + 'static> RatedPublisher<T> {
    /// A publisher on `topic` at `rate` Hz of the samples' time; `None` for a rate of 0
    /// (nothing is published, no endpoint is created).
    pub fn new(
        node: &mut RosNode,
        topic: &str,
        qos: crate::Qos,
        rate: f64,
    ) -> Result<Option<Self>, LinkError> {
        let Some(grid) = node_runtime::tick::StampGrid::hz(rate) else {
            return Ok(None);
        };
        Ok(Some(Self {
            publ: node.publisher(topic, qos)?,
            grid,
            topic: topic.to_string(),
        }))
    }

    /// True, once per period, when `stamp_ns` is due ([`node_runtime::tick::StampGrid::due`]).
    pub fn due(&mut self, stamp_ns: u64) -> bool {
        self.grid.due(stamp_ns)
    }

    /// Publishes `msg` (call when [`Self::due`] said so).
    pub fn publish(&self, msg: T) -> anyhow::Result<()> {
        publish(&self.publ, msg, &self.topic)
    }
}

/// A typed subscription, ros2-client's behind the suite's own type; it is an event source
/// for [`crate::Poller`], and [`crate::Input`] takes its samples.
pub struct Subscription<T> {
    pub(crate) inner: ros2_client::Subscription<T>,
}

impl<T: DeserializeOwned> rustdds::mio1::event::Source for Subscription<T> {
    fn register(
        &mut self,
        registry: &rustdds::mio1::Registry,
        token: rustdds::mio1::Token,
        interests: rustdds::mio1::Interest,
    ) -> std::io::Result<()> {
        self.inner.register(registry, token, interests)
    }

    fn reregister(
        &mut self,
        registry: &rustdds::mio1::Registry,
        token: rustdds::mio1::Token,
        interests: rustdds::mio1::Interest,
    ) -> std::io::Result<()> {
        self.inner.reregister(registry, token, interests)
    }

    fn deregister(&mut self, registry: &rustdds::mio1::Registry) -> std::io::Result<()> {
        self.inner.deregister(registry)
    }
}

/// What failed while setting up DDS.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    #[error("cannot create the DDS participant on domain {domain}: {message}")]
    Participant { domain: u16, message: String },
    #[error("cannot create node `{node}`: {message}")]
    Node { node: String, message: String },
    #[error("topic `{topic}`: {message}")]
    Topic { topic: String, message: String },
    #[error("publish: {message}")]
    Publish { message: String },
    /// Security was enforced and the enclave cannot be used (exit 2: the user's files).
    #[error(transparent)]
    Security(#[from] node_runtime::security::SecurityError),
}

/// The participant's security, from the ROS 2 environment and `--enclave`
/// ([`node_runtime::security`]), the enclave's files checked ([`crate::security`]) and
/// given to rustdds's plugins; under Permissive an unusable enclave is a warning and an
/// unsecured participant, as with rcl.
fn secured(
    options: ContextOptions,
    enclave_arg: Option<&str>,
) -> Result<ContextOptions, LinkError> {
    use node_runtime::security::{resolve, Security};
    let env = |k: &str| std::env::var(k).ok();
    match resolve(&env, enclave_arg, &crate::security::check_enclave)? {
        Security::Off => Ok(options),
        Security::Unsecured { reason } => {
            log::warn!("{reason}; running unsecured (ROS_SECURITY_STRATEGY is not Enforce)");
            Ok(options)
        }
        Security::Enclave { enclave, dir } => {
            log::info!("security: enclave {enclave} ({})", dir.display());
            // SROS2's keys are unencrypted PEM: no password.
            Ok(options.enable_security(&dir, String::new()))
        }
    }
}

/// A running ROS 2 node. Dropping it removes the participant, so peers see it leave.
pub struct RosNode {
    pub(crate) node: Node,
    pub(crate) context: Context,
    fqn: String,
    remaps: Vec<node_runtime::ros_args::Remap>,
    identity: node_runtime::NodeIdentity,
    /// Every publisher made by [`Self::publisher`], by resolved topic, with the QoS it
    /// offers, for [`Self::flush`] and [`Self::publisher_matches`].
    writers: Vec<OwnWriter>,
}

/// One of the node's publishers, held weakly: a dropped publisher is not waited for.
struct OwnWriter {
    topic: String,
    offered: rustdds::QosPolicies,
    writer: Weak<dyn Acknowledged>,
}

/// A writer whose reliable subscribers can be waited for.
trait Acknowledged {
    fn wait(&self, max_wait: Duration) -> Result<bool, String>;
    /// The subscriptions the writer has matched.
    fn matched(&self) -> usize;
}

impl<T: Serialize> Acknowledged for ros2_client::Publisher<T> {
    fn wait(&self, max_wait: Duration) -> Result<bool, String> {
        self.wait_for_acknowledgments(max_wait)
            .map_err(|e| format!("{e:?}"))
    }

    fn matched(&self) -> usize {
        self.matched_subscription_count()
    }
}

impl RosNode {
    /// Creates the participant on `cfg.domain_id` and the node `cfg.identity`.
    pub fn new<P>(cfg: &NodeConfig<P>) -> Result<Self, LinkError> {
        let options = secured(
            ContextOptions::new().domain_id(cfg.domain_id),
            cfg.ros.enclave.as_deref(),
        )?;
        let context = Context::with_options(options).map_err(|e| LinkError::Participant {
            domain: cfg.domain_id,
            message: format!("{e:?}"),
        })?;
        let fqn = cfg.identity.fqn();
        let name = NodeName::new(&cfg.identity.namespace, &cfg.identity.name).map_err(|e| {
            LinkError::Node {
                node: fqn.clone(),
                message: format!("{e:?}"),
            }
        })?;
        let node = context
            .new_node(name, NodeOptions::new().enable_rosout(true))
            .map_err(|e| LinkError::Node {
                node: fqn.clone(),
                message: format!("{e:?}"),
            })?;
        // Our log records go to /rosout as rcl_interfaces/msg/Log, named like rcl's
        // loggers (`robot1.cop_estimator`) and stamped with the wall clock.
        let handle = node.logging_handle();
        let logger_name = cfg.identity.logger_name();
        node_runtime::logging::set_sink(Box::new(move |level, msg, file, line| {
            use ros2_client::RosoutRaw;
            let lvl = match level {
                log::Level::Error => ros2_client::log::LogLevel::Error,
                log::Level::Warn => ros2_client::log::LogLevel::Warn,
                log::Level::Info => ros2_client::log::LogLevel::Info,
                _ => ros2_client::log::LogLevel::Debug,
            };
            handle.rosout_raw(
                ros2_client::builtin_interfaces::Time::now(),
                lvl,
                &logger_name,
                msg,
                file,
                "",
                line,
            );
        }));
        Ok(Self {
            node,
            context,
            fqn,
            remaps: cfg.remaps.clone(),
            identity: cfg.identity.clone(),
            writers: Vec::new(),
        })
    }

    /// The node's fully qualified name.
    pub fn fqn(&self) -> &str {
        &self.fqn
    }

    /// The node's name and namespace.
    pub fn identity(&self) -> &node_runtime::NodeIdentity {
        &self.identity
    }

    /// The topic name after namespace expansion and remapping.
    pub fn resolve(&self, topic: &str) -> Result<String, LinkError> {
        self.identity
            .resolve_topic(topic, &self.remaps)
            .map_err(|e| LinkError::Topic {
                topic: topic.to_string(),
                message: e.to_string(),
            })
    }

    fn topic<T: RosMessage>(
        &self,
        topic: &str,
        qos: &QosProfile,
    ) -> Result<(String, rustdds::Topic), LinkError> {
        let full = self.resolve(topic)?;
        let name = Name::parse(&full).map_err(|e| LinkError::Topic {
            topic: full.clone(),
            message: format!("{e:?}"),
        })?;
        let (pkg, ty) = T::package_and_name();
        let t = self
            .node
            .create_topic(&name, MessageTypeName::new(pkg, ty), qos)
            .map_err(|e| LinkError::Topic {
                topic: full.clone(),
                message: format!("{e:?}"),
            })?;
        Ok((full, t))
    }

    /// A publisher of `T` on `topic` (resolved and remapped) with `qos`.
    pub fn publisher<T: RosMessage + Serialize + 'static>(
        &mut self,
        topic: &str,
        qos: crate::Qos,
    ) -> Result<Publisher<T>, LinkError> {
        let qos = qos.0;
        let (full, t) = self.topic::<T>(topic, &qos)?;
        let offered = rustdds::QosPolicies::from(&qos);
        let inner =
            Arc::new(
                self.node
                    .create_publisher(&t, Some(qos))
                    .map_err(|e| LinkError::Topic {
                        topic: full.clone(),
                        message: format!("{e:?}"),
                    })?,
            );
        let writer: Weak<dyn Acknowledged> = Arc::downgrade(&inner) as Weak<dyn Acknowledged>;
        self.writers.push(OwnWriter {
            topic: full,
            offered,
            writer,
        });
        Ok(Publisher { inner })
    }

    /// How many subscriptions the node's publishers on `topic` (resolved and remapped
    /// here) have matched: the ones a message published now reaches. Discovery may list
    /// a subscription before the writer has matched it, and a volatile writer never sends
    /// what it published before the match.
    pub fn matched_subscriptions(&self, topic: &str) -> Result<usize, LinkError> {
        let full = self.resolve(topic)?;
        Ok(self
            .writers
            .iter()
            .filter(|w| w.topic == full)
            .filter_map(|w| w.writer.upgrade())
            .map(|w| w.matched())
            .sum())
    }

    /// For each of the node's publishers: (topic, the subscriptions it has matched, those
    /// discovery lists for its topic in other participants with a QoS it can serve).
    /// Discovery lists a subscription some time before the writer matches it (in
    /// rustdds's event loop), and a volatile writer never sends that subscription what
    /// it published in between: matched ≥ listed everywhere means every subscription
    /// known so far gets what is published from now on.
    pub fn publisher_matches(&self) -> Vec<(String, usize, usize)> {
        let dp = self.context.domain_participant();
        let ours = rustdds::RTPSEntity::guid(&dp).prefix;
        let readers = dp.discovered_readers();
        self.writers
            .iter()
            .filter_map(|w| {
                let writer = w.writer.upgrade()?;
                let dds = format!("rt{}", w.topic);
                let listed = readers
                    .iter()
                    .filter(|r| {
                        let t = &r.subscription_topic_data;
                        *t.topic_name() == dds
                            && r.reader_proxy.remote_reader_guid.prefix != ours
                            && w.offered.compliance_failure_wrt(&t.qos()).is_none()
                    })
                    .count();
                Some((w.topic.clone(), writer.matched(), listed))
            })
            .collect()
    }

    /// Waits, at most `max_wait` in all, until the reliable subscribers of every publisher
    /// the node still has have acknowledged all it published, and returns the topics where
    /// they had not when the time ran out (or the wait failed, with why).
    ///
    /// A node calls it before it exits: its writer is the only copy of a sample a
    /// subscriber has not received yet (a recorder that fell behind on a busy machine asks
    /// for repairs), and the process's end would lose it. rclcpp does not wait; a bag
    /// that lost the last second of a run because a node stopped first is what this
    /// prevents.
    pub fn flush(&mut self, max_wait: Duration) -> Vec<(String, String)> {
        let until = Instant::now() + max_wait;
        self.writers.retain(|w| w.writer.strong_count() > 0);
        let mut late = Vec::new();
        for own in &self.writers {
            let Some(w) = own.writer.upgrade() else {
                continue;
            };
            let topic = &own.topic;
            match w.wait(until.saturating_duration_since(Instant::now())) {
                Ok(true) => {}
                Ok(false) => late.push((topic.clone(), "not acknowledged in time".to_string())),
                Err(e) => late.push((topic.clone(), e)),
            }
        }
        late
    }

    /// A subscription to `T` on `topic` (resolved and remapped) with `qos`.
    pub fn subscription<T: RosMessage + DeserializeOwned + 'static>(
        &mut self,
        topic: &str,
        qos: crate::Qos,
    ) -> Result<Subscription<T>, LinkError> {
        let qos = qos.0;
        let (full, t) = self.topic::<T>(topic, &qos)?;
        self.node
            .create_subscription(&t, Some(qos))
            .map(|inner| Subscription { inner })
            .map_err(|e| LinkError::Topic {
                topic: full,
                message: format!("{e:?}"),
            })
    }
}

/// Publishes `msg`; a failure becomes an error naming `topic`.
pub fn publish<T: Serialize + std::fmt::Debug>(
    publisher: &Publisher<T>,
    msg: T,
    topic: &str,
) -> anyhow::Result<()> {
    publisher
        .publish(msg)
        .map_err(|e| anyhow::anyhow!("publishing {topic}: {e}"))
}
