//! `model.urdf`: the controller's pendulum (`model.body_mass`, `model.com_distance`,
//! `model.body_inertia`) from the robot's URDF at start-up — the body above `model.pivots`
//! at q = 0 as one rigid body about their axis (`robot_model::Model::pendulum`, what
//! `robot_probe --pendulum` prints) — instead of numbers carried by hand. The values are
//! written into the parameters, so the gravity compensation, the gain design and the
//! stability analysis use them and `ros2 param get` reads them back.

use crate::params::ControllerParams;
use dds_link::usage;
use nalgebra::Isometry3;
use node_runtime::{NodeConfig, ParamValue};
use robot_model::{Data, Model};
use std::path::Path;

/// Takes the pendulum from `model.urdf` when one is named (else leaves `cfg` as it is).
pub fn apply(cfg: &mut NodeConfig<ControllerParams>) -> anyhow::Result<()> {
    let p = cfg.params.clone();
    if p.model.urdf.is_empty() {
        return Ok(());
    }
    if p.model.pivots.is_empty() {
        return Err(usage(
            "model.urdf is set but model.pivots is empty: expected the pivot joints (a biped's ankle pitches)",
        ));
    }
    let model = Model::from_file(Path::new(&p.model.urdf))
        .map_err(|e| usage(format!("model.urdf: {e}")))?;
    let mut data = Data::new(&model);
    model
        .forward(&mut data, &Isometry3::identity(), &vec![0.0; model.nq()])
        .map_err(|e| usage(format!("model.urdf {}: {e}", p.model.urdf)))?;
    let pivots: Vec<&str> = p.model.pivots.iter().map(String::as_str).collect();
    let pendulum = model
        .pendulum(&data, &pivots)
        .map_err(|e| usage(format!("model.pivots in {}: {e}", p.model.urdf)))?;
    let derived = [
        ("model.body_mass", pendulum.mass),
        ("model.com_distance", pendulum.com_distance),
        ("model.body_inertia", pendulum.inertia),
    ]
    .map(|(n, v)| (n, ParamValue::Double(v)));
    cfg.set_derived(&derived, &format!("model.urdf {}", p.model.urdf))
        .map_err(|e| usage(e.to_string()))?;
    log::info!(
        "model from {}: the body above {pivots:?} weighs {:.4} kg, its CoM {:.5} m from their axis, I {:.5} kg m^2 about it",
        p.model.urdf,
        pendulum.mass,
        pendulum.com_distance,
        pendulum.inertia
    );
    Ok(())
}
