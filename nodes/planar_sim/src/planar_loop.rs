//! The planar loop in one process, through the same library code the nodes use and with
//! the same timing as the distributed lockstep run: at step k the sensors show the state
//! at `t_k` and the contact forces under the torque still applied (`tau_{k-1}`); the
//! controller computes `tau_k` with the same [`Controller::update`] as the controller
//! node; the simulator integrates to `t_{k+1}` with it.

use crate::planar_model::{Contact, ContactForces, PlanarModel, PlanarState};
use balance_core::controller::{Controller, CopReading, PlanarInput, PlanarIto};
use balance_core::cop::{CellConfig, CopEstimator};
use balance_core::disturbance::Disturbance;

/// One recorded step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub theta: f64,
    pub theta_dot: f64,
    pub forces: ContactForces,
    pub tau: f64,
    pub cop: f64,
    pub contact: Contact,
}

/// The two-cell estimator of the planar foot (heel at -l, toe at +l). A pinned foot's
/// cells also read tension (a negative force), down to -1e4 N; a free foot's read at
/// least -1 N.
pub fn planar_cells(half_length: f64, pinned: bool) -> CopEstimator {
    let cell = |name: &str, x: f64| CellConfig {
        name: name.into(),
        foot: "foot".into(),
        x,
        y: 0.0,
        offset: 0.0,
        gain: 1.0,
    };
    CopEstimator::new(
        vec![cell("heel", -half_length), cell("toe", half_length)],
        1.0,
        if pinned { -1e4 } else { -1.0 },
        1e4,
    )
}

/// Runs `steps` control cycles of `dt` from `state` with `controller` (which knows the
/// foot half-length for eq. 16). An unusable CoP (no contact) runs its safe hold, as in
/// the node; a state that is no longer finite ends the run.
pub fn run(
    model: &PlanarModel,
    controller: &mut PlanarIto,
    disturbance: &Disturbance,
    mut state: PlanarState,
    dt: f64,
    steps: usize,
) -> Vec<Sample> {
    let est = planar_cells(model.p.foot_half_length, model.p.pinned_foot);
    let mut out = Vec::with_capacity(steps);
    let mut tau_prev = 0.0;
    let mut scratch = Vec::new();
    for k in 0..steps {
        let t = k as f64 * dt;
        let d = disturbance.at(t, model.p.body_mass, model.p.gravity);
        let forces = model.forces(&state, tau_prev, &d);
        let cop = est
            .estimate(&[("heel", forces.heel), ("toe", forces.toe)], &mut scratch)
            .map(|c| CopReading {
                x: c.x,
                normal_force: c.normal_force,
            })
            .map_err(|e| e.to_string());
        let input = PlanarInput {
            theta: state.theta,
            theta_dot: state.theta_dot,
            cop,
        };
        let mut tau = tau_prev;
        let usable = controller.update(t, dt, &input, &mut tau).is_ok();
        out.push(Sample {
            t,
            theta: state.theta,
            theta_dot: state.theta_dot,
            forces,
            tau: tau_prev,
            cop: input.cop.as_ref().map_or(f64::NAN, |c| c.x),
            contact: state.contact,
        });
        if state.contact == Contact::Fallen || !usable {
            break;
        }
        model.step(&mut state, tau, &d, dt);
        tau_prev = tau;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planar_model::PlanarParams;
    use balance_core::controller::SafeHoldGains;
    use balance_core::disturbance::{DisturbanceKind, Profile};
    use balance_core::ito_law::{ItoGains, ItoLaw};

    fn slope(angle: f64, start: f64, ramp: f64) -> Disturbance {
        Disturbance {
            kind: DisturbanceKind::Slope { angle },
            profile: Profile::Onset { start, ramp },
        }
    }

    #[test]
    fn table1_converges_to_minus_alpha() {
        let m = PlanarModel::new(PlanarParams::default());
        let mut c = PlanarIto::new(
            ItoLaw::new(ItoGains::default()),
            m.p.foot_half_length,
            SafeHoldGains::default(),
        );
        let s = run(
            &m,
            &mut c,
            &slope(0.1, 0.0, 0.0),
            PlanarState::upright(0.0),
            1e-3,
            15000,
        );
        let last = s.last().unwrap();
        assert!((last.theta + 0.1).abs() < 1e-3, "theta {}", last.theta);
        assert!((last.forces.heel - last.forces.toe).abs() < 0.05);
        assert!(last.tau.abs() < 1e-2);
    }
}
