//! ROS 2 security (SROS2) settings as rcl reads them: which enclave of which keystore a
//! node's participant uses, and what happens when it cannot.
//!
//! rcl's rules (`rcl/security.c`), kept here so a user's environment means the same to our
//! nodes as to an rclcpp or rclpy node:
//! - security is on only when `ROS_SECURITY_ENABLE` is exactly `true`;
//! - `ROS_SECURITY_STRATEGY=Enforce` (exactly) makes a missing or unusable enclave fatal;
//!   anything else is Permissive: a warning and an unsecured participant;
//! - the enclave is `ROS_SECURITY_ENCLAVE_OVERRIDE` if set, else `--ros-args --enclave`,
//!   else `/`; it must be an absolute path of name tokens, as a namespace;
//! - its directory is `$ROS_SECURITY_KEYSTORE/enclaves/<enclave>`, holding the six files
//!   of [`ENCLAVE_FILES`] (the names rmw_dds_common expects).
//!
//! What the files contain (a certificate that expired, one from another CA, a permissions
//! document whose signature does not verify) is checked where the DDS security plugins
//! are, in `dds_link`, which passes that check to [`resolve`]: a bad file is then fatal
//! or a warning by the same rule as a missing one.

use std::path::{Path, PathBuf};

/// The files of an enclave directory, as rmw_dds_common names them.
pub const ENCLAVE_FILES: [&str; 6] = [
    "identity_ca.cert.pem",
    "cert.pem",
    "key.pem",
    "permissions_ca.cert.pem",
    "governance.p7s",
    "permissions.p7s",
];

/// `ROS_SECURITY_STRATEGY`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Strategy {
    /// A node without a usable enclave does not start.
    Enforce,
    /// A node without a usable enclave starts unsecured and says so.
    Permissive,
}

/// What a node's participant does about security.
#[derive(Debug, Clone, PartialEq)]
pub enum Security {
    /// `ROS_SECURITY_ENABLE` is not `true`: an ordinary participant.
    Off,
    /// A secured participant with the enclave in `dir`.
    Enclave { enclave: String, dir: PathBuf },
    /// Permissive, and the enclave cannot be used: an unsecured participant, with the
    /// reason to warn about.
    Unsecured { reason: String },
}

/// Why security was asked for and cannot be had (fatal under Enforce).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SecurityError {
    #[error("security: ROS_SECURITY_ENABLE is true but ROS_SECURITY_KEYSTORE is not set")]
    NoKeystore,
    #[error(
        "security: enclave `{0}` is not an absolute path of name tokens (as `/robot1/sim_robot`)"
    )]
    BadEnclave(String),
    #[error("security: enclave `{enclave}`: no directory {}", dir.display())]
    NoEnclaveDir { enclave: String, dir: PathBuf },
    #[error("security: enclave `{enclave}`: {} is missing", file.display())]
    MissingFile { enclave: String, file: PathBuf },
    #[error("security: enclave `{enclave}`: {} is unusable: {reason}", file.display())]
    BadFile {
        enclave: String,
        file: PathBuf,
        reason: String,
    },
}

/// The enclave name in effect: the override, the command line's, or `/`.
fn enclave_name(env: &dyn Fn(&str) -> Option<String>, enclave_arg: Option<&str>) -> String {
    env("ROS_SECURITY_ENCLAVE_OVERRIDE")
        .filter(|s| !s.is_empty())
        .or_else(|| enclave_arg.map(str::to_string))
        .unwrap_or_else(|| "/".to_string())
}

fn valid_enclave(name: &str) -> bool {
    if name == "/" {
        return true;
    }
    let Some(rest) = name.strip_prefix('/') else {
        return false;
    };
    rest.split('/').all(|tok| {
        let mut chars = tok.chars();
        matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
            && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
    })
}

/// The enclave directory of `enclave` in `keystore`.
pub fn enclave_dir(keystore: &Path, enclave: &str) -> PathBuf {
    let mut dir = keystore.join("enclaves");
    for tok in enclave.split('/').filter(|t| !t.is_empty()) {
        dir.push(tok);
    }
    dir
}

/// Decides from the environment (`env`: a variable's value) and the `--enclave` argument;
/// `check` looks into an enclave's files once they are all there. Err only under Enforce;
/// under Permissive a problem is [`Security::Unsecured`].
pub fn resolve(
    env: &dyn Fn(&str) -> Option<String>,
    enclave_arg: Option<&str>,
    check: &dyn Fn(&str, &Path) -> Result<(), SecurityError>,
) -> Result<Security, SecurityError> {
    if env("ROS_SECURITY_ENABLE").as_deref() != Some("true") {
        return Ok(Security::Off);
    }
    let strategy = if env("ROS_SECURITY_STRATEGY").as_deref() == Some("Enforce") {
        Strategy::Enforce
    } else {
        Strategy::Permissive
    };
    let found = locate(env, enclave_arg)
        .and_then(|(enclave, dir)| check(&enclave, &dir).map(|()| (enclave, dir)));
    match (found, strategy) {
        (Ok((enclave, dir)), _) => Ok(Security::Enclave { enclave, dir }),
        (Err(e), Strategy::Enforce) => Err(e),
        (Err(e), Strategy::Permissive) => Ok(Security::Unsecured {
            reason: e.to_string(),
        }),
    }
}

fn locate(
    env: &dyn Fn(&str) -> Option<String>,
    enclave_arg: Option<&str>,
) -> Result<(String, PathBuf), SecurityError> {
    let enclave = enclave_name(env, enclave_arg);
    if !valid_enclave(&enclave) {
        return Err(SecurityError::BadEnclave(enclave));
    }
    let keystore = env("ROS_SECURITY_KEYSTORE")
        .filter(|s| !s.is_empty())
        .ok_or(SecurityError::NoKeystore)?;
    let dir = enclave_dir(Path::new(&keystore), &enclave);
    if !dir.is_dir() {
        return Err(SecurityError::NoEnclaveDir { enclave, dir });
    }
    for f in ENCLAVE_FILES {
        let file = dir.join(f);
        if !file.is_file() {
            return Err(SecurityError::MissingFile { enclave, file });
        }
    }
    Ok((enclave, dir))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn env_of(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let m: HashMap<String, String> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |k| m.get(k).cloned()
    }

    fn no_check(_: &str, _: &Path) -> Result<(), SecurityError> {
        Ok(())
    }

    fn keystore_with(enclave: &str, files: &[&str]) -> tempfile::TempDir {
        let ks = tempfile::tempdir().unwrap();
        let dir = enclave_dir(ks.path(), enclave);
        std::fs::create_dir_all(&dir).unwrap();
        for f in files {
            std::fs::write(dir.join(f), "x").unwrap();
        }
        ks
    }

    #[test]
    fn off_unless_enable_is_exactly_true() {
        for v in ["", "false", "TRUE", "1", "True"] {
            let env = env_of(&[
                ("ROS_SECURITY_ENABLE", v),
                ("ROS_SECURITY_STRATEGY", "Enforce"),
            ]);
            assert_eq!(
                resolve(&env, Some("/x"), &no_check).unwrap(),
                Security::Off,
                "{v}"
            );
        }
        assert_eq!(
            resolve(&env_of(&[]), None, &no_check).unwrap(),
            Security::Off
        );
    }

    #[test]
    fn the_enclave_directory_follows_the_override_then_the_argument_then_root() {
        let ks = keystore_with("/robot1/sim", &ENCLAVE_FILES);
        let root = ks.path().to_str().unwrap();
        let env = env_of(&[
            ("ROS_SECURITY_ENABLE", "true"),
            ("ROS_SECURITY_STRATEGY", "Enforce"),
            ("ROS_SECURITY_KEYSTORE", root),
        ]);
        match resolve(&env, Some("/robot1/sim"), &no_check).unwrap() {
            Security::Enclave { enclave, dir } => {
                assert_eq!(enclave, "/robot1/sim");
                assert_eq!(dir, ks.path().join("enclaves/robot1/sim"));
            }
            other => panic!("{other:?}"),
        }
        // The override wins over the argument; the default `/` is `enclaves/` itself,
        // which has none of the files here.
        let env = env_of(&[
            ("ROS_SECURITY_ENABLE", "true"),
            ("ROS_SECURITY_STRATEGY", "Enforce"),
            ("ROS_SECURITY_KEYSTORE", root),
            ("ROS_SECURITY_ENCLAVE_OVERRIDE", "/robot1/sim"),
        ]);
        assert!(matches!(
            resolve(&env, Some("/other"), &no_check).unwrap(),
            Security::Enclave { .. }
        ));
        let env = env_of(&[
            ("ROS_SECURITY_ENABLE", "true"),
            ("ROS_SECURITY_STRATEGY", "Enforce"),
            ("ROS_SECURITY_KEYSTORE", root),
        ]);
        assert_eq!(
            resolve(&env, None, &no_check).unwrap_err(),
            SecurityError::MissingFile {
                enclave: "/".into(),
                file: ks.path().join("enclaves/identity_ca.cert.pem")
            }
        );
        assert!(matches!(
            resolve(&env, Some("/robot2/sim"), &no_check).unwrap_err(),
            SecurityError::NoEnclaveDir { enclave, .. } if enclave == "/robot2/sim"
        ));
    }

    #[test]
    fn enforce_names_what_is_missing_and_permissive_runs_unsecured() {
        let ks = keystore_with("/a", &ENCLAVE_FILES[..5]);
        let root = ks.path().to_str().unwrap();
        let enforce = env_of(&[
            ("ROS_SECURITY_ENABLE", "true"),
            ("ROS_SECURITY_STRATEGY", "Enforce"),
            ("ROS_SECURITY_KEYSTORE", root),
        ]);
        let err = resolve(&enforce, Some("/a"), &no_check).unwrap_err();
        assert!(
            err.to_string().contains("permissions.p7s is missing"),
            "{err}"
        );
        let permissive = env_of(&[
            ("ROS_SECURITY_ENABLE", "true"),
            ("ROS_SECURITY_STRATEGY", "Permissive"),
            ("ROS_SECURITY_KEYSTORE", root),
        ]);
        match resolve(&permissive, Some("/a"), &no_check).unwrap() {
            Security::Unsecured { reason } => assert!(reason.contains("permissions.p7s")),
            other => panic!("{other:?}"),
        }
        // No strategy is Permissive, as in rcl.
        let unset = env_of(&[("ROS_SECURITY_ENABLE", "true")]);
        assert!(matches!(
            resolve(&unset, Some("/a"), &no_check).unwrap(),
            Security::Unsecured { reason } if reason.contains("ROS_SECURITY_KEYSTORE")
        ));
    }

    #[test]
    fn a_bad_file_follows_the_strategy_as_a_missing_one_does() {
        let ks = keystore_with("/a", &ENCLAVE_FILES);
        let root = ks.path().to_str().unwrap();
        let expired = |enclave: &str, dir: &Path| {
            Err(SecurityError::BadFile {
                enclave: enclave.to_string(),
                file: dir.join("cert.pem"),
                reason: "expired".into(),
            })
        };
        let enforce = env_of(&[
            ("ROS_SECURITY_ENABLE", "true"),
            ("ROS_SECURITY_STRATEGY", "Enforce"),
            ("ROS_SECURITY_KEYSTORE", root),
        ]);
        assert!(matches!(
            resolve(&enforce, Some("/a"), &expired).unwrap_err(),
            SecurityError::BadFile { reason, .. } if reason == "expired"
        ));
        let permissive = env_of(&[
            ("ROS_SECURITY_ENABLE", "true"),
            ("ROS_SECURITY_KEYSTORE", root),
        ]);
        assert!(matches!(
            resolve(&permissive, Some("/a"), &expired).unwrap(),
            Security::Unsecured { reason } if reason.contains("cert.pem is unusable: expired")
        ));
    }

    #[test]
    fn enclave_names_are_checked() {
        for bad in ["a", "/a/", "//a", "/1a", "/a-b", ""] {
            let env = env_of(&[
                ("ROS_SECURITY_ENABLE", "true"),
                ("ROS_SECURITY_STRATEGY", "Enforce"),
                ("ROS_SECURITY_KEYSTORE", "/nonexistent"),
            ]);
            assert_eq!(
                resolve(&env, Some(bad), &no_check).unwrap_err(),
                SecurityError::BadEnclave(bad.to_string()),
                "{bad}"
            );
        }
    }
}
