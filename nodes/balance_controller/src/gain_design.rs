//! `gain_design.method: lqr`: K_d, K_p and K_f of the ankle law designed at start-up, as
//! Ito 2017 Sec. 4.3 designed its robot's ("the optimal control design with the weights
//! P = diag[1000, 1, 1] and Q = 30 after the identification of the joint friction"),
//! by `balance_core::gain_design` for the controller's model of the robot (`model.*`) and
//! `gain_design.friction`. The designed gains are written into the parameters, so
//! `ros2 param get` shows what the law uses and a later change of any parameter keeps them.

use crate::params::{ControllerParams, FeedbackParam, GainDesign, Law};
use balance_core::gain_design::{design, DesignPlant, DesignWeights};
use dds_link::usage;
use node_runtime::{NodeConfig, ParamValue};

/// Designs the gains when asked to (else leaves `cfg` as it is) and logs them.
pub fn apply(cfg: &mut NodeConfig<ControllerParams>) -> anyhow::Result<()> {
    let p = &cfg.params;
    if p.gain_design.method != GainDesign::Lqr {
        return Ok(());
    }
    if p.law == Law::FullBody {
        return Err(usage(
            "gain_design.method = lqr designs the ankle law's K_d, K_p, K_f; law full_body has none (expected law ankle_grf or ankle_biped)",
        ));
    }
    let w = &p.gain_design.state_weights;
    let state: [f64; 3] = w.as_slice().try_into().map_err(|_| {
        usage(format!(
            "gain_design.state_weights has {} values: expected 3 (theta, theta_dot, tau_f)",
            w.len()
        ))
    })?;
    let plant = DesignPlant {
        body_mass: p.model.body_mass,
        com_distance: p.model.com_distance,
        body_inertia: p.model.body_inertia,
        foot_half_length: p.model.foot_half_length,
        friction: p.gain_design.friction,
        gravity: p.gravity,
    };
    let weights = DesignWeights {
        state,
        input: p.gain_design.input_weight,
    };
    let d = design(&plant, &weights).map_err(|e| usage(e.to_string()))?;
    // Law (20) integrates the CoP error, the stability analysis maps it back the same way.
    let kf = if p.feedback == FeedbackParam::Cop {
        d.kf * p.cop_kf_per_force_kf()
    } else {
        d.kf
    };
    let designed =
        [("kd", d.kd), ("kp", d.kp), ("kf", kf)].map(|(n, v)| (n, ParamValue::Double(v)));
    cfg.set_derived(&designed, "the gain design")
        .map_err(|e| usage(e.to_string()))?;
    log::info!(
        "gain design (LQR, Ito 2017 Sec. 4.3; P = diag{:?}, Q = {}; pendulum M {:.4} kg, L {:.5} m, I {:.5} kg m^2, l {} m, friction {} N m s/rad): K_d {:.4}, K_p {:.4}, K_f {:.4} ({}); closed-loop eigenvalues {:?}",
        weights.state,
        weights.input,
        plant.body_mass,
        plant.com_distance,
        plant.body_inertia,
        plant.foot_half_length,
        plant.friction,
        d.kd,
        d.kp,
        kf,
        cfg.params.feedback,
        d.closed_loop
    );
    Ok(())
}
