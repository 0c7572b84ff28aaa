//! Prints the outcome of the paper's planar scenarios through the library loop.
use balance_core::controller::{PlanarIto, SafeHoldGains};
use balance_core::disturbance::{Disturbance, DisturbanceKind, Profile};
use balance_core::ito_law::{ItoGains, ItoLaw};
use planar_sim::planar_loop::run;
use planar_sim::planar_model::{Contact, PlanarModel, PlanarParams, PlanarState};

fn report(name: &str, gains: ItoGains, angle: f64, start: f64, ramp: f64) {
    let m = PlanarModel::new(PlanarParams::default());
    let mut c = PlanarIto::new(
        ItoLaw::new(gains),
        m.p.foot_half_length,
        SafeHoldGains::default(),
    );
    let d = Disturbance {
        kind: DisturbanceKind::Slope { angle },
        profile: Profile::Onset { start, ramp },
    };
    let s = run(&m, &mut c, &d, PlanarState::upright(0.0), 1e-3, 15000);
    let last = s.last().unwrap();
    let min_heel = s
        .iter()
        .map(|x| x.forces.heel)
        .fold(f64::INFINITY, f64::min);
    let first_tip = s.iter().find(|x| x.contact != Contact::Flat).map(|x| x.t);
    let max_abs = s
        .iter()
        .filter(|x| x.t > 10.0)
        .map(|x| x.theta.abs())
        .fold(0.0, f64::max);
    let settle = s
        .iter()
        .rev()
        .find(|x| (x.theta - last.theta).abs() > 0.02 * angle.max(0.01))
        .map(|x| x.t);
    println!("{name:28} t_end {:.3} theta {:+.5} dF {:+.4} tau {:+.5} minFH {:.3} tip {:?} max|th|>10s {:.3} settle {:?} contact {:?}",
        last.t, last.theta, last.forces.heel - last.forces.toe, last.tau, min_heel, first_tip, max_abs, settle, last.contact);
}

fn main() {
    let g = ItoGains::default();
    for kf in [0.0, 0.025, 0.05, 0.075, 0.1, 0.2, 0.3] {
        report(&format!("eq2 kf={kf}"), ItoGains { kf, ..g }, 0.1, 0.0, 0.0);
    }
    for kf in [0.01, 0.025, 0.05] {
        report(
            &format!("eq1 kf={kf}"),
            ItoGains {
                kf,
                gravity_compensation: false,
                ..g
            },
            0.1,
            0.0,
            0.0,
        );
    }
    for da in [-0.15, -0.1, -0.05, 0.0, 0.05, 0.1] {
        report(
            &format!("eq22 da={da}"),
            ItoGains {
                gravity_compensation_offset: da,
                ..g
            },
            0.1,
            0.0,
            0.0,
        );
    }
    for a in [0.1, 0.15, 0.2, 0.25] {
        report(&format!("alpha={a} step@1"), g, a, 1.0, 0.0);
    }
    for dt in [0.0, 0.5, 1.0, 1.5, 2.0] {
        report(&format!("alpha=0.3 ramp {dt}"), g, 0.3, 1.0, dt);
    }
}
