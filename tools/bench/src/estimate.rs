//! The state estimate alone, in one process (issue #22): a floating-base robot's
//! kinematic state from a joint state, an IMU sample and the feet's contact flags, timed
//! per call, with the estimator the state estimator node and the controller's composed
//! one (`inputs: sensors`) build from the same `state_estimator` section of a parameter
//! file. The floor of the node's `compute`, with no DDS and nothing beside it.

use balance_msgs::{CenterOfPressure, Header, Imu, JointState, Quaternion, Time};
use node_runtime::histogram::Histogram;
use node_runtime::node_config::common_specs;
use node_runtime::param_file::load_for_node;
use node_runtime::{NodeParameters, ParamSet};
use serde_json::{json, Value};
use state_estimator::params::{estimator, StateParams};
use std::path::Path;
use std::time::Instant;

/// Times `samples` estimates of the robot of `config`'s `state_estimator` section, both
/// feet down, the joints bent and moving a little (a standing robot's inputs).
pub fn run(config: &Path, samples: u64) -> anyhow::Result<Value> {
    let mut specs = StateParams::specs();
    specs.extend(common_specs());
    let mut set = ParamSet::new(specs);
    let origin = format!("file {}", config.display());
    for (name, value) in load_for_node(config, "/state_estimator")? {
        set.set(&name, value, &origin)?;
    }
    let p = StateParams::from_set(&set)?;
    let (mut est, _) = estimator(&p).map_err(anyhow::Error::msg)?;
    anyhow::ensure!(
        est.is_floating(),
        "{}: state_estimator has base: fixed; the estimate timed here is the floating base's",
        config.display()
    );
    let names = est.model.joint_names.clone();
    let mut joints = JointState {
        position: (0..names.len()).map(|i| 0.1 * (i as f64).sin()).collect(),
        velocity: (0..names.len()).map(|i| 0.01 * (i as f64).cos()).collect(),
        name: names,
        ..Default::default()
    };
    let mut imu = Imu {
        orientation: Quaternion {
            w: 1.0,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut cop = CenterOfPressure {
        valid: true,
        foot_contact: vec![true; p.feet.names.len()],
        foot_names: p.feet.names.clone(),
        ..Default::default()
    };
    let mut h = Histogram::new();
    let mut com_x = 0.0;
    for k in 0..samples {
        let header = Header {
            stamp: Time::from_nanos(1_000_000 * (k + 1)),
            frame_id: String::new(),
        };
        joints.header = header.clone();
        imu.header = header.clone();
        cop.header = header;
        let t0 = Instant::now();
        let state = est
            .estimate_floating(&joints, &imu, &cop, "world")
            .map_err(anyhow::Error::msg)?;
        h.record(t0.elapsed().as_nanos() as u64);
        com_x = state.com.x;
    }
    Ok(json!({
        "config": config.display().to_string(),
        "model": est.model.name, "joints": est.model.nq(), "contacts": p.contact_frames.len(),
        "estimate": crate::histogram_json(&h), "com_x": com_x,
    }))
}
