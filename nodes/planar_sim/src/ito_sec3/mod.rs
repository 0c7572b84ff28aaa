//! The simulations of Ito et al. 2017 Sec. 3 (Figs. 4-9) as the paper describes them,
//! through the in-process loop ([`crate::planar_loop::run`], the same `update` as the
//! controller node), with the measures the paper's text quotes: the final angle, the
//! settling time, the inverse response, the smallest heel force and when the foot first
//! rotates.
//!
//! The paper does not give the body's inertia `I` about the ankle. [`identify_inertia`]
//! takes it from the one published result that bounds it: "K_f = 0.3 generates unstable
//! response in which the foot segment has rotated at the end" (Sec. 3.2). The figures are
//! then predictions at both `I = M L²` (a point mass, the default) and the identified `I`.

pub mod claims;

use crate::planar_loop::{run, Sample};
use crate::planar_model::{Contact, PlanarModel, PlanarParams, PlanarState};
use balance_core::controller::{PlanarIto, SafeHoldGains};
use balance_core::disturbance::{Disturbance, DisturbanceKind, Profile};
use balance_core::gain_design::{design, triple_pole, DesignPlant, DesignWeights, GainDesignError};
use balance_core::ito_law::{ItoGains, ItoLaw};
use balance_core::stability::{critical_inertia, StabilityInput};

/// The control period and integration step of Sec. 3.1 ("0.001 s step size") [s].
pub const DT: f64 = 1e-3;
/// Every simulation of Sec. 3 runs 15 s (Sec. 3.3: "simulated for 15 s").
pub const DURATION: f64 = 15.0;
/// The settling band: 2 % of the applied slope angle α (0.002 rad for Table 1's α).
pub const SETTLING_FRACTION: f64 = 0.02;

/// One simulated run of a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// The legend entry, e.g. `K_f = 0.075`.
    pub label: String,
    pub gains: ItoGains,
    /// The slope angle α of eq. 21 [rad].
    pub alpha: f64,
    /// When the force is applied [s] and over how long it rises (Fig. 8's ΔT) [s].
    pub start: f64,
    pub ramp: f64,
}

impl Case {
    pub fn disturbance(&self) -> Disturbance {
        Disturbance {
            kind: DisturbanceKind::Slope { angle: self.alpha },
            profile: Profile::Onset {
                start: self.start,
                ramp: self.ramp,
            },
        }
    }
}

/// One figure of Sec. 3: its runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// `fig4` ... `fig9`.
    pub id: &'static str,
    pub title: &'static str,
    pub cases: Vec<Case>,
}

/// Table 1 with `I` and the foot's contact (free to tip, or pinned) given.
pub fn table1_params(inertia: f64, pinned_foot: bool) -> PlanarParams {
    PlanarParams {
        body_inertia: inertia,
        pinned_foot,
        ..PlanarParams::default()
    }
}

/// `M L²`: the body as a point mass at its CoM, the simulator's default `I`.
pub fn point_mass_inertia() -> f64 {
    let p = PlanarParams::default();
    p.body_mass * p.com_distance * p.com_distance
}

fn case(label: String, gains: ItoGains, alpha: f64, start: f64, ramp: f64) -> Case {
    Case {
        label,
        gains,
        alpha,
        start,
        ramp,
    }
}

/// The K_f values of Fig. 4 ("various K_f values from 0 to 0.3").
pub const FIG4_KF: [f64; 7] = [0.0, 0.025, 0.05, 0.075, 0.1, 0.2, 0.3];
/// Law (1) without gravity compensation (Fig. 5): the paper names K_f = 0.05 as unstable
/// and says smaller ones are needed; these are the smaller values tried.
pub const FIG5_KF: [f64; 4] = [0.005, 0.01, 0.025, 0.05];
/// Fig. 6's Δα "from -0.15 to 0.1".
pub const FIG6_DALPHA: [f64; 6] = [-0.15, -0.1, -0.05, 0.0, 0.05, 0.1];
/// Fig. 7's α "from 0.1 to 0.25", applied at 1 s ("around 1.1 s for α = 0.25").
pub const FIG7_ALPHA: [f64; 4] = [0.1, 0.15, 0.2, 0.25];
/// Fig. 8's ramp durations ΔT to α = 0.3, from 1 s.
pub const FIG8_RAMP: [f64; 5] = [0.0, 0.25, 0.5, 1.0, 2.0];

/// The six figures for the plant `params` (Fig. 9's gains are designed for it).
pub fn figures(params: &PlanarParams) -> Result<Vec<Figure>, GainDesignError> {
    let g = ItoGains::default();
    let gains_label = |name: &str, x: &ItoGains| {
        format!("{name}: K_d {:.3}, K_p {:.2}, K_f {:.3}", x.kd, x.kp, x.kf)
    };
    let lqr = lqr_gains(params)?;
    let fast = fast_gains(params)?;
    Ok(vec![
        Figure {
            id: "fig4",
            title: "Fig. 4: law (2), K_f from 0 to 0.3",
            cases: FIG4_KF
                .iter()
                .map(|&kf| case(format!("K_f = {kf}"), ItoGains { kf, ..g }, 0.1, 0.0, 0.0))
                .collect(),
        },
        Figure {
            id: "fig5",
            title: "Fig. 5: law (1), no gravity compensation",
            cases: FIG5_KF
                .iter()
                .map(|&kf| {
                    let gains = ItoGains {
                        kf,
                        gravity_compensation: false,
                        ..g
                    };
                    case(format!("K_f = {kf}"), gains, 0.1, 0.0, 0.0)
                })
                .collect(),
        },
        Figure {
            id: "fig6",
            title: "Fig. 6: law (22), gravity compensation off by Δα",
            cases: FIG6_DALPHA
                .iter()
                .map(|&da| {
                    let gains = ItoGains {
                        gravity_compensation_offset: da,
                        ..g
                    };
                    case(format!("Δα = {da}"), gains, 0.1, 0.0, 0.0)
                })
                .collect(),
        },
        Figure {
            id: "fig7",
            title: "Fig. 7: slope α stepped at 1 s",
            cases: FIG7_ALPHA
                .iter()
                .map(|&a| case(format!("α = {a}"), g, a, 1.0, 0.0))
                .collect(),
        },
        Figure {
            id: "fig8",
            title: "Fig. 8: α = 0.3 ramped over ΔT from 1 s",
            cases: FIG8_RAMP
                .iter()
                .map(|&r| case(format!("ΔT = {r} s"), g, 0.3, 1.0, r))
                .collect(),
        },
        Figure {
            id: "fig9",
            title: "Fig. 9: faster gains",
            cases: vec![
                case(gains_label("Table 1", &g), g, 0.1, 0.0, 0.0),
                case(gains_label("LQR", &lqr), lqr, 0.1, 0.0, 0.0),
                case(gains_label("triple pole", &fast), fast, 0.1, 0.0, 0.0),
            ],
        },
    ])
}

/// Fig. 9's "about 0.6 s settling time" [s].
pub const FIG9_SETTLING: f64 = 0.6;

/// `x` where a triple real pole's step response `1 − e^{−x}(1 + x + x²/2)` stays within
/// `fraction` of its final value: the settling time is `x / ω`. About 8.4 for 2 %.
pub fn triple_pole_settling_constant(fraction: f64) -> f64 {
    let outside = |x: f64| (-x).exp() * (1.0 + x + 0.5 * x * x) > fraction;
    let (mut lo, mut hi) = (0.0, 100.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if outside(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

fn design_plant(params: &PlanarParams) -> DesignPlant {
    DesignPlant {
        body_mass: params.body_mass,
        com_distance: params.com_distance,
        body_inertia: params.body_inertia,
        foot_half_length: params.foot_half_length,
        friction: 0.0,
        gravity: params.gravity,
    }
}

fn law2(d: &balance_core::gain_design::DesignedGains) -> ItoGains {
    ItoGains {
        kd: d.kd,
        kp: d.kp,
        kf: d.kf,
        ..ItoGains::default()
    }
}

/// Fig. 9's faster gains, designed from the paper's number alone: all three poles of the
/// linearised loop (eq. 15, at Table 1's α) at `−ω` with `ω` such that the triple pole
/// alone would settle (2 % band) in [`FIG9_SETTLING`]. The simulated settling time is then
/// a prediction: the zeros and the nonlinearity move it.
pub fn fast_gains(params: &PlanarParams) -> Result<ItoGains, GainDesignError> {
    let omega = triple_pole_settling_constant(SETTLING_FRACTION) / FIG9_SETTLING;
    triple_pole(&design_plant(params), 0.1, omega).map(|d| law2(&d))
}

/// Fig. 9's gains: the paper says only that K_f was made larger for a faster response. Here
/// they are the LQR design (`gain_design`) of the same law for the Table 1 plant (no joint
/// friction, the simulated one has none) with the weights the paper used for its robot in
/// Sec. 4.3 (P = diag[1000, 1, 1], Q = 30) — a design, not a fit to the figure.
pub fn lqr_gains(params: &PlanarParams) -> Result<ItoGains, GainDesignError> {
    design(&design_plant(params), &DesignWeights::ITO_2017).map(|d| law2(&d))
}

/// Runs `case` for [`DURATION`] on the planar robot with `params`.
pub fn simulate(params: &PlanarParams, case: &Case) -> Vec<Sample> {
    let model = PlanarModel::new(*params);
    let mut controller = PlanarIto::new(
        ItoLaw::new(case.gains),
        params.foot_half_length,
        SafeHoldGains::default(),
    );
    let steps = (DURATION / DT).round() as usize + 1;
    run(
        &model,
        &mut controller,
        &case.disturbance(),
        PlanarState::upright(0.0),
        DT,
        steps,
    )
}

/// What the paper's text measures of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// θ at the end of the run [rad].
    pub final_theta: f64,
    /// The stationary posture the law aims at, `-α` (eq. 12 for the slope force).
    pub target_theta: f64,
    /// Time after the force is applied of the last exit from ±2 % α around `-α` [s];
    /// `None` when the run ends outside the band (did not converge, or fell).
    pub settling_time: Option<f64>,
    /// The same with a ±5 % band (the paper states no band; both are given).
    pub settling_time_5: Option<f64>,
    /// The largest excursion of θ away from `-α`'s side, i.e. the largest θ > 0 after the
    /// force is applied (θ first moves downhill before the law turns it uphill) [rad].
    pub inverse_response: f64,
    /// The largest excursion beyond `-α` (θ < -α), as a fraction of α.
    pub overshoot: f64,
    /// The smallest heel force F_H and when [N, s].
    pub min_heel: (f64, f64),
    /// When a contact force first reached 0, where a free foot begins to rotate (a pinned
    /// foot's force goes negative instead: the paper's "implies ... the foot rotation") [s].
    pub first_rotation: Option<f64>,
    /// When the foot passed the fall angle [s].
    pub fell: Option<f64>,
    /// τ and F_H − F_T at the end.
    pub final_torque: f64,
    pub final_force_difference: f64,
    /// The largest |θ + α| over the last 5 s: 0 for a converged run, growing for an
    /// unstable one [rad].
    pub late_amplitude: f64,
}

/// The measures of `samples`, a run of `case`.
pub fn metrics(case: &Case, samples: &[Sample]) -> Metrics {
    let target = -case.alpha;
    let band = SETTLING_FRACTION * case.alpha.abs();
    let onset = case.start;
    let last = samples.last();
    let end_t = last.map_or(0.0, |s| s.t);
    let complete = end_t >= DURATION - 0.5 * DT;
    let after: Vec<&Sample> = samples.iter().filter(|s| s.t >= onset).collect();
    let settling = |band: f64| {
        if complete && last.is_some_and(|s| (s.theta - target).abs() <= band) {
            let exit = after
                .iter()
                .rev()
                .find(|s| (s.theta - target).abs() > band)
                .map_or(onset, |s| s.t + DT);
            Some(exit - onset)
        } else {
            None
        }
    };
    let settling_time = settling(band);
    let settling_time_5 = settling(0.05 * case.alpha.abs());
    let inverse_response = after.iter().map(|s| s.theta).fold(0.0, f64::max);
    let overshoot = after
        .iter()
        .map(|s| (target - s.theta) / case.alpha.abs().max(f64::MIN_POSITIVE))
        .fold(0.0, f64::max);
    let min_heel =
        samples
            .iter()
            .map(|s| (s.forces.heel, s.t))
            .fold(
                (f64::INFINITY, f64::NAN),
                |a, b| if b.0 < a.0 { b } else { a },
            );
    let first_rotation = samples
        .iter()
        .find(|s| s.contact != Contact::Flat || s.forces.heel < 0.0 || s.forces.toe < 0.0)
        .map(|s| s.t);
    let fell = samples
        .iter()
        .find(|s| s.contact == Contact::Fallen)
        .map(|s| s.t);
    let late_amplitude = samples
        .iter()
        .filter(|s| s.t >= DURATION - 5.0)
        .map(|s| (s.theta - target).abs())
        .fold(0.0, f64::max);
    Metrics {
        final_theta: last.map_or(f64::NAN, |s| s.theta),
        target_theta: target,
        settling_time,
        settling_time_5,
        inverse_response,
        overshoot,
        min_heel,
        first_rotation,
        fell,
        final_torque: last.map_or(f64::NAN, |s| s.tau),
        final_force_difference: last.map_or(f64::NAN, |s| s.forces.heel - s.forces.toe),
        late_amplitude: if complete {
            late_amplitude
        } else {
            f64::INFINITY
        },
    }
}

/// Fig. 4's K_f = 0.3 run, the published instability that bounds `I`.
pub fn fig4_unstable_case() -> Case {
    case(
        "K_f = 0.3".into(),
        ItoGains {
            kf: 0.3,
            ..ItoGains::default()
        },
        0.1,
        0.0,
        0.0,
    )
}

/// Whether the foot rotates within the 15 s of Fig. 4's K_f = 0.3 run at inertia `i`.
pub fn foot_rotates(i: f64, pinned_foot: bool) -> bool {
    let c = fig4_unstable_case();
    metrics(&c, &simulate(&table1_params(i, pinned_foot), &c))
        .first_rotation
        .is_some()
}

/// The identification of `I` (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Identification {
    /// The smallest `I` at which Fig. 4's K_f = 0.3 run rotates the foot within 15 s
    /// (bisection to `tolerance`): the published result holds for every `I` at or above.
    pub inertia: f64,
    pub tolerance: f64,
    /// The Routh-Hurwitz bound of eq. 15 for K_f = 0.3: the linearised loop is unstable
    /// for `I` above it, `K_d ℓ (K_p + C_f) / (K_f (K_p + C_g))`.
    pub routh_hurwitz_bound: f64,
    /// The point-mass value `M L²` and the ratio of the identified `I` to it.
    pub point_mass: f64,
    pub ratio: f64,
    /// A uniform rod from the ankle to `2 L` has `I = 4/3 M L²`: the identified value
    /// beside the simplest body with extent.
    pub uniform_rod: f64,
}

/// The linearisation input of Fig. 4's K_f = 0.3 run with `gains` on `params` at inertia `i`
/// (the slope α = 0.1 at its full force, law (2)).
fn stability_input(gains: &ItoGains, params: &PlanarParams, i: f64) -> StabilityInput {
    let d = fig4_unstable_case()
        .disturbance()
        .at(DURATION, params.body_mass, params.gravity);
    StabilityInput {
        body_mass: params.body_mass,
        com_distance: params.com_distance,
        body_inertia: i,
        foot_half_length: params.foot_half_length,
        gravity: params.gravity,
        kd: gains.kd,
        kp: gains.kp,
        kf: gains.kf,
        theta_d: gains.theta_d,
        fx: d.fx,
        fy: d.fy,
        rho: 1.0,
    }
}

/// Scans `I` from `M L²` up in steps of 1 % for the first value whose K_f = 0.3 run
/// rotates the foot, then bisects the last step to `tolerance`.
pub fn identify_inertia(tolerance: f64, pinned_foot: bool) -> Option<Identification> {
    let ml2 = point_mass_inertia();
    let mut lo = ml2;
    if foot_rotates(lo, pinned_foot) {
        return None;
    }
    let mut hi = lo;
    while !foot_rotates(hi, pinned_foot) {
        lo = hi;
        hi *= 1.01;
        if hi > 10.0 * ml2 {
            return None;
        }
    }
    while hi - lo > tolerance {
        let mid = 0.5 * (lo + hi);
        if foot_rotates(mid, pinned_foot) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let p = PlanarParams::default();
    let c = fig4_unstable_case();
    let bound = critical_inertia(&stability_input(&c.gains, &p, 1.0));
    Some(Identification {
        inertia: hi,
        tolerance,
        routh_hurwitz_bound: bound,
        point_mass: ml2,
        ratio: hi / ml2,
        uniform_rod: 4.0 / 3.0 * ml2,
    })
}

/// One simulated case with its measures.
#[derive(Debug, Clone)]
pub struct Run {
    pub case: Case,
    pub samples: Vec<Sample>,
    pub metrics: Metrics,
}

/// A figure's runs.
#[derive(Debug, Clone)]
pub struct FigureRuns {
    pub figure: Figure,
    pub runs: Vec<Run>,
}

impl FigureRuns {
    /// The run of the `i`-th case (in the order of the `FIG*` tables).
    pub fn run(&self, i: usize) -> Option<&Run> {
        self.runs.get(i)
    }
}

/// Every case of every figure on the plant `params`.
pub fn run_all(params: &PlanarParams) -> Result<Vec<FigureRuns>, GainDesignError> {
    Ok(figures(params)?
        .into_iter()
        .map(|figure| {
            let runs = figure
                .cases
                .iter()
                .map(|c| {
                    let samples = simulate(params, c);
                    let metrics = metrics(c, &samples);
                    Run {
                        case: c.clone(),
                        samples,
                        metrics,
                    }
                })
                .collect();
            FigureRuns { figure, runs }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settling_is_measured_from_the_onset() {
        let c = case("x".into(), ItoGains::default(), 0.1, 1.0, 0.0);
        let s = simulate(&table1_params(point_mass_inertia(), false), &c);
        let m = metrics(&c, &s);
        // before the onset θ stays at 0, outside the band around -α: not counted.
        let t = m.settling_time.unwrap();
        assert!(t > 0.5 && t < 10.0, "{t}");
        assert!((m.final_theta + 0.1).abs() < 0.002);
    }

    #[test]
    fn routh_hurwitz_bound_is_where_the_eigenvalues_cross() {
        let id = identify_inertia(1e-3, true).unwrap();
        let (p, c) = (PlanarParams::default(), fig4_unstable_case());
        let at = |i: f64| {
            balance_core::stability::analyse(&stability_input(&c.gains, &p, i)).max_real_part()
        };
        assert!(at(id.routh_hurwitz_bound * 0.999) < 0.0);
        assert!(at(id.routh_hurwitz_bound * 1.001) > 0.0);
    }

    /// The identification is reproducible to within its bisection (the threshold is a
    /// property of the deterministic simulation; 5e-4 leaves room for another CPU's last
    /// bits), and lies just above the linear stability bound: the nonlinear run needs the
    /// linearised loop unstable before its oscillation can grow to lift an edge.
    #[test]
    fn identified_inertia_is_just_above_the_routh_hurwitz_bound() {
        for pinned in [true, false] {
            let id = identify_inertia(1e-4, pinned).unwrap();
            assert!((id.inertia - 0.1269).abs() < 5e-4, "{id:?}");
            assert!(id.inertia > id.routh_hurwitz_bound, "{id:?}");
            assert!(id.inertia < 1.02 * id.routh_hurwitz_bound, "{id:?}");
            assert!(!foot_rotates(id.inertia - 2.0 * id.tolerance, pinned));
            assert!(foot_rotates(id.inertia, pinned));
        }
    }

    /// The verdict of every Sec. 3 statement on the four plants, as docs/ito_sec3.md's
    /// table gives them (✓ = holds). A change of the plant, the law or a measure that
    /// turns one of them fails here, and the table must be regenerated with it.
    #[test]
    fn sec3_statements_hold_as_documented() {
        let id = identify_inertia(1e-4, true).unwrap();
        // columns: I = M L² pinned, M L² free, identified pinned, identified free.
        let expected: &[(&str, [bool; 4])] = &[
            ("fig4_kf0_displaced", [true, true, true, true]),
            ("fig4_kf0075_equal_forces", [true, true, true, true]),
            ("fig4_slower_for_smaller_kf", [true, true, true, true]),
            ("fig4_oscillative_for_larger_kf", [true, true, true, true]),
            ("fig4_kf03_unstable", [false, false, true, true]),
            ("fig5_kf005_unstable", [true, true, true, true]),
            ("fig5_smaller_kf_no_faster", [true, false, true, false]),
            ("fig6_all_settle_within_3s", [false, false, false, false]),
            ("fig6_dalpha_m01_within_2s", [false, false, false, false]),
            ("fig6_inverse_response", [true, true, true, true]),
            ("fig6_overcompensation", [false, false, false, false]),
            ("fig6_not_oscillative", [true, true, true, true]),
            ("fig7_converges_to_minus_alpha", [true, false, true, false]),
            ("fig7_heel_force_negative_at_025", [true, true, true, true]),
            ("fig8_converges_to_minus_03", [true, false, true, false]),
            (
                "fig8_heel_force_positive_for_slow_ramps",
                [true, true, true, true],
            ),
            ("fig9_fast_settling", [true, true, true, true]),
        ];
        let list = claims::claims();
        assert_eq!(list.len(), expected.len());
        let plants = [
            (point_mass_inertia(), true),
            (point_mass_inertia(), false),
            (id.inertia, true),
            (id.inertia, false),
        ];
        for (col, (i, pinned)) in plants.into_iter().enumerate() {
            let runs = run_all(&table1_params(i, pinned)).unwrap();
            for (c, (name, holds)) in list.iter().zip(expected) {
                assert_eq!(c.id, *name);
                let v = c.evaluate(&runs).unwrap();
                assert_eq!(
                    v.holds, holds[col],
                    "{name} at I = {i}, pinned {pinned}: {}",
                    v.ours
                );
            }
        }
    }
}
