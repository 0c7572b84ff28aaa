//! Peers in other DDS stacks: the Cyclone DDS and Python scripts of the test venv.

use super::*;
use std::process::{Command, Stdio};

/// Starts the Cyclone DDS peer (sim_py/ros_cyclone.py) with `args`.
pub fn cyclone_peer(args: &[&str]) -> Spawned {
    python_peer("ros_cyclone.py", args)
}

/// Starts the Python script `sim_py/<script>` of the test venv with `args`, its output piped.
pub fn python_peer(script: &str, args: &[&str]) -> Spawned {
    Spawned::new(
        Command::new(venv_python())
            .arg(root().join("sim_py").join(script))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap(),
    )
}

/// Waits for a peer started by [`cyclone_peer`] and parses the JSON it printed.
pub fn peer_result(child: Spawned) -> serde_json::Value {
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "ros_cyclone.py failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}
