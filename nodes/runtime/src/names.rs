//! ROS names: node name and namespace from `__node`/`__ns`, topic name expansion and
//! remapping with rcl's rules (relative names join the namespace, `~` is the node's
//! private namespace, the first matching remap rule applies).

use crate::ros_args::Remap;

/// A validated node identity.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeIdentity {
    pub name: String,
    /// Absolute namespace, `/` for the root.
    pub namespace: String,
}

/// What is wrong with a name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NameError {
    #[error(
        "invalid node name `{0}`: use letters, digits and underscores, not starting with a digit"
    )]
    NodeName(String),
    #[error("invalid namespace `{0}`: expected an absolute name like /robot1")]
    Namespace(String),
    #[error("invalid topic name `{0}`")]
    Topic(String),
}

fn is_token(t: &str) -> bool {
    !t.is_empty()
        && !t.starts_with(|c: char| c.is_ascii_digit())
        && t.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

impl NodeIdentity {
    /// Applies the `__node`/`__name`/`__ns` rules that target this node (no prefix, or the
    /// prefix equal to `default_name`) to the defaults.
    pub fn resolve(default_name: &str, remaps: &[Remap]) -> Result<Self, NameError> {
        let mut name = default_name.to_string();
        let mut namespace = "/".to_string();
        for r in remaps
            .iter()
            .filter(|r| r.node.as_deref().is_none_or(|n| n == default_name))
        {
            match r.from.as_str() {
                "__node" | "__name" => name = r.to.clone(),
                "__ns" => namespace = r.to.clone(),
                _ => {}
            }
        }
        if !is_token(&name) {
            return Err(NameError::NodeName(name));
        }
        if !namespace.starts_with('/')
            || (namespace != "/" && !namespace[1..].split('/').all(is_token))
        {
            return Err(NameError::Namespace(namespace));
        }
        if namespace.len() > 1 && namespace.ends_with('/') {
            return Err(NameError::Namespace(namespace));
        }
        Ok(Self { name, namespace })
    }

    /// Fully qualified name `/ns/name`.
    pub fn fqn(&self) -> String {
        if self.namespace == "/" {
            format!("/{}", self.name)
        } else {
            format!("{}/{}", self.namespace, self.name)
        }
    }

    /// The node's logger name as rcl makes it, which `/rosout` records carry: the fully
    /// qualified name without its leading `/` and with `.` for `/` (`/robot1/cop_estimator`
    /// logs as `robot1.cop_estimator`; `/cop_estimator` as `cop_estimator`).
    pub fn logger_name(&self) -> String {
        self.fqn().trim_start_matches('/').replace('/', ".")
    }

    /// Expands a topic name: absolute stays, `~` or `~/x` is the private namespace,
    /// relative joins the namespace.
    pub fn expand(&self, topic: &str) -> Result<String, NameError> {
        let full = if let Some(rest) = topic.strip_prefix('~') {
            format!("{}{}", self.fqn(), rest)
        } else if topic.starts_with('/') {
            topic.to_string()
        } else if self.namespace == "/" {
            format!("/{topic}")
        } else {
            format!("{}/{topic}", self.namespace)
        };
        if full.len() < 2 || !full[1..].split('/').all(is_token) {
            return Err(NameError::Topic(topic.to_string()));
        }
        Ok(full)
    }

    /// The name a topic is published or subscribed under after remapping.
    pub fn resolve_topic(&self, topic: &str, remaps: &[Remap]) -> Result<String, NameError> {
        let expanded = self.expand(topic)?;
        for r in remaps {
            if r.from.starts_with("__") {
                continue;
            }
            if r.node.as_deref().is_some_and(|n| n != self.name) {
                continue;
            }
            if self.expand(&r.from).ok().as_deref() == Some(expanded.as_str()) {
                return self.expand(&r.to);
            }
        }
        Ok(expanded)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn remap(node: Option<&str>, from: &str, to: &str) -> Remap {
        Remap {
            node: node.map(str::to_string),
            from: from.into(),
            to: to.into(),
        }
    }

    #[test]
    fn node_and_namespace() {
        let id = NodeIdentity::resolve(
            "ctl",
            &[remap(None, "__ns", "/robot1"), remap(None, "__node", "c2")],
        )
        .unwrap();
        assert_eq!(id.fqn(), "/robot1/c2");
        assert_eq!(id.logger_name(), "robot1.c2");
        let id = NodeIdentity::resolve("ctl", &[remap(Some("other"), "__node", "x")]).unwrap();
        assert_eq!(id.fqn(), "/ctl");
        assert_eq!(id.logger_name(), "ctl");
        assert!(NodeIdentity::resolve("ctl", &[remap(None, "__ns", "robot")]).is_err());
        assert!(NodeIdentity::resolve("ctl", &[remap(None, "__node", "9x")]).is_err());
    }

    #[test]
    fn topic_expansion_and_remap_order() {
        let id = NodeIdentity {
            name: "ctl".into(),
            namespace: "/r1".into(),
        };
        assert_eq!(id.expand("cop").unwrap(), "/r1/cop");
        assert_eq!(id.expand("/cop").unwrap(), "/cop");
        assert_eq!(id.expand("~/status").unwrap(), "/r1/ctl/status");
        let rules = [
            remap(None, "cop", "cop_a"),
            remap(None, "/r1/cop", "/never"),
            remap(Some("x"), "joint_states", "/no"),
        ];
        assert_eq!(id.resolve_topic("cop", &rules).unwrap(), "/r1/cop_a");
        assert_eq!(
            id.resolve_topic("joint_states", &rules).unwrap(),
            "/r1/joint_states"
        );
        assert!(id.expand("bad topic").is_err());
    }
}
