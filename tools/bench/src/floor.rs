//! The floors without DDS: the planar simulator alone and the whole loop in one process
//! through the same library code the nodes use.

use balance_core::controller::{PlanarIto, SafeHoldGains};
use balance_core::disturbance::{Disturbance, DisturbanceKind, Profile};
use balance_core::ito_law::{ItoGains, ItoLaw};
use planar_sim::planar_loop;
use planar_sim::planar_model::{Contact, PlanarModel, PlanarParams, PlanarState};
use serde_json::{json, Value};
use std::time::Instant;

fn table1() -> (PlanarModel, Disturbance) {
    (
        PlanarModel::new(PlanarParams::default()),
        Disturbance {
            kind: DisturbanceKind::Slope { angle: 0.1 },
            profile: Profile::Onset {
                start: 0.0,
                ramp: 0.0,
            },
        },
    )
}

/// Steps per second of `PlanarModel::step` (RK4 with contact checks) on the Table 1
/// slope, the torque from a two-multiply PD so the body stays up (a fallen model would
/// not integrate and would time nothing); the steps spent flat on the ground are counted.
pub fn simulator(steps: u64) -> Value {
    let (m, d) = table1();
    let dv = d.at(0.0, m.p.body_mass, m.p.gravity);
    let mut s = PlanarState::upright(0.0);
    let mut flat = 0u64;
    let t = Instant::now();
    for _ in 0..steps {
        let tau = -6.0 * (s.theta + 0.1) - 1.25 * s.theta_dot - 5.9 * s.theta.sin();
        m.step(&mut s, std::hint::black_box(tau), &dv, 1e-3);
        flat += u64::from(s.contact == Contact::Flat);
    }
    let wall = t.elapsed().as_secs_f64();
    json!({"steps": steps, "flat_steps": flat, "wall_s": wall, "steps_per_s": steps as f64 / wall})
}

/// Steps per second of the whole Table 1 loop in one process (estimation, law, model).
pub fn in_process(steps: usize, repeats: usize) -> Value {
    let (m, d) = table1();
    let mut best = f64::INFINITY;
    let mut theta = f64::NAN;
    for _ in 0..repeats {
        let mut c = PlanarIto::new(
            ItoLaw::new(ItoGains::default()),
            m.p.foot_half_length,
            SafeHoldGains::default(),
        );
        let t = Instant::now();
        let out = planar_loop::run(&m, &mut c, &d, PlanarState::upright(0.0), 1e-3, steps);
        best = best.min(t.elapsed().as_secs_f64());
        theta = out.last().map_or(f64::NAN, |s| s.theta);
    }
    json!({"steps": steps, "best_wall_s": best, "steps_per_s": steps as f64 / best, "final_theta": theta})
}
