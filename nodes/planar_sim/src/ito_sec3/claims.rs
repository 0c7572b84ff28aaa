//! Every quantitative statement of Ito 2017 Sec. 3 as a check on the simulated runs: the
//! paper's words, what we measure, and whether the statement holds. The same list makes
//! the docs' table (`report ito-sec3`) and the test that guards it.

use super::{FigureRuns, Run, FIG4_KF, FIG5_KF, FIG6_DALPHA, FIG7_ALPHA, FIG8_RAMP};
use super::{FIG9_SETTLING, SETTLING_FRACTION};

/// What one statement comes to on one plant.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// Our numbers, in words.
    pub ours: String,
    pub holds: bool,
}

/// One statement of the paper.
pub struct Claim {
    /// A short stable name (the test refers to it).
    pub id: &'static str,
    pub figure: &'static str,
    /// The paper's statement, quoted or closely paraphrased.
    pub paper: &'static str,
    evaluate: fn(&[FigureRuns]) -> Option<Verdict>,
}

impl Claim {
    /// The verdict on `figures` (the output of [`super::run_all`]); `None` when a run the
    /// statement needs is missing.
    pub fn evaluate(&self, figures: &[FigureRuns]) -> Option<Verdict> {
        (self.evaluate)(figures)
    }
}

fn fig<'a>(figures: &'a [FigureRuns], id: &str) -> Option<&'a FigureRuns> {
    figures.iter().find(|f| f.figure.id == id)
}

fn run<'a>(figures: &'a [FigureRuns], id: &str, i: usize) -> Option<&'a Run> {
    fig(figures, id)?.run(i)
}

fn secs(t: Option<f64>) -> String {
    t.map_or_else(|| "none".into(), |t| format!("{t:.2} s"))
}

fn index(values: &[f64], v: f64) -> usize {
    values.iter().position(|&x| x == v).unwrap_or(usize::MAX)
}

/// Every run of `f` settles at −α; the words name each run's end or fall.
fn all_converge(f: &FigureRuns) -> Option<Verdict> {
    let words: Vec<String> = f
        .runs
        .iter()
        .map(|r| match r.metrics.fell {
            Some(t) => format!("{} fell at {t:.2} s", r.case.label),
            None => format!("{} θ_end {:+.3}", r.case.label, r.metrics.final_theta),
        })
        .collect();
    Some(Verdict {
        ours: words.join(", "),
        holds: f.runs.iter().all(|r| r.metrics.settling_time.is_some()),
    })
}

/// The statements, in the paper's order.
pub fn claims() -> Vec<Claim> {
    vec![
        Claim {
            id: "fig4_kf0_displaced",
            figure: "Fig. 4a, 4c",
            paper: "K_f = 0: the body stays displaced from upright (not at −α) and needs a nonzero ankle torque (broken line of Fig. 4c)",
            evaluate: |f| {
                let r = run(f, "fig4", index(&FIG4_KF, 0.0))?;
                let m = &r.metrics;
                Some(Verdict {
                    ours: format!("θ_end {:+.4} rad, τ_end {:+.3} N m", m.final_theta, m.final_torque),
                    holds: (m.final_theta - m.target_theta).abs() > 0.05 && m.final_torque.abs() > 0.1,
                })
            },
        },
        Claim {
            id: "fig4_kf0075_equal_forces",
            figure: "Fig. 4a-c",
            paper: "K_f = 0.075: θ converges to −α = −0.1, F_H = F_T, zero ankle torque",
            evaluate: |f| {
                let m = &run(f, "fig4", index(&FIG4_KF, 0.075))?.metrics;
                Some(Verdict {
                    ours: format!(
                        "θ_end {:+.4} rad, F_H − F_T {:+.4} N, τ_end {:+.5} N m",
                        m.final_theta, m.final_force_difference, m.final_torque
                    ),
                    holds: (m.final_theta + 0.1).abs() < 0.002
                        && m.final_force_difference.abs() < 0.05
                        && m.final_torque.abs() < 0.01,
                })
            },
        },
        Claim {
            id: "fig4_slower_for_smaller_kf",
            figure: "Fig. 4a",
            paper: "the speed of the convergence decreases for the smaller K_f",
            evaluate: |f| {
                let ts: Vec<Option<f64>> = [0.025, 0.05, 0.075, 0.1]
                    .iter()
                    .map(|&k| run(f, "fig4", index(&FIG4_KF, k)).and_then(|r| r.metrics.settling_time))
                    .collect();
                let holds = ts.iter().all(Option::is_some)
                    && ts.windows(2).all(|w| w[0] > w[1]);
                Some(Verdict {
                    ours: format!(
                        "settling (2 %) for K_f 0.025, 0.05, 0.075, 0.1: {}",
                        ts.iter().map(|t| secs(*t)).collect::<Vec<_>>().join(", ")
                    ),
                    holds,
                })
            },
        },
        Claim {
            id: "fig4_oscillative_for_larger_kf",
            figure: "Fig. 4a",
            paper: "the response becomes oscillative for the larger K_f",
            evaluate: |f| {
                let o = |k| run(f, "fig4", index(&FIG4_KF, k)).map(|r| r.metrics.overshoot);
                let (o1, o2) = (o(0.1)?, o(0.2)?);
                Some(Verdict {
                    ours: format!(
                        "overshoot beyond −α: {:.0} % at K_f 0.1, {:.0} % at 0.2",
                        100.0 * o1,
                        100.0 * o2
                    ),
                    holds: o2 > o1 + 0.05,
                })
            },
        },
        Claim {
            id: "fig4_kf03_unstable",
            figure: "Fig. 4a",
            paper: "K_f = 0.3 generates an unstable response in which the foot segment has rotated at the end (the published result `I` is identified from)",
            evaluate: |f| {
                let m = &run(f, "fig4", index(&FIG4_KF, 0.3))?.metrics;
                Some(Verdict {
                    ours: format!(
                        "a contact force reaches 0 at {}, overshoot {:.0} %, |θ + α| over the last 5 s up to {:.3} rad",
                        secs(m.first_rotation),
                        100.0 * m.overshoot,
                        m.late_amplitude
                    ),
                    holds: m.first_rotation.is_some(),
                })
            },
        },
        Claim {
            id: "fig5_kf005_unstable",
            figure: "Fig. 5",
            paper: "without gravity compensation (law (1)) the response is oscillative, even unstable at K_f = 0.05",
            evaluate: |f| {
                let m = &run(f, "fig5", index(&FIG5_KF, 0.05))?.metrics;
                Some(Verdict {
                    ours: format!(
                        "K_f 0.05: not settled in 15 s, |θ + α| over the last 5 s up to {:.2} rad{}",
                        m.late_amplitude.min(9.99),
                        m.fell.map_or_else(String::new, |t| format!(", fell at {t:.2} s"))
                    ),
                    holds: m.settling_time.is_none() && m.late_amplitude > 0.1,
                })
            },
        },
        Claim {
            id: "fig5_smaller_kf_no_faster",
            figure: "Fig. 5",
            paper: "to suppress such oscillations a smaller K_f has to be set, but it never hastens the convergence",
            evaluate: |f| {
                let table1 = run(f, "fig4", index(&FIG4_KF, 0.075))?.metrics.settling_time?;
                let unstable = run(f, "fig5", index(&FIG5_KF, 0.05))?.metrics.late_amplitude;
                let small: Vec<&Run> = FIG5_KF
                    .iter()
                    .filter(|&&k| k < 0.05)
                    .filter_map(|&k| run(f, "fig5", index(&FIG5_KF, k)))
                    .collect();
                let words: Vec<String> = small
                    .iter()
                    .map(|r| {
                        let m = &r.metrics;
                        match m.fell {
                            Some(t) => format!("{} fell at {t:.2} s", r.case.label),
                            None => format!(
                                "{} settling {}, late |θ + α| {:.2} rad",
                                r.case.label,
                                secs(m.settling_time),
                                m.late_amplitude
                            ),
                        }
                    })
                    .collect();
                let holds = small.iter().all(|r| {
                    let m = &r.metrics;
                    m.fell.is_none()
                        && m.late_amplitude < unstable
                        && m.settling_time.is_none_or(|t| t > table1)
                });
                Some(Verdict {
                    ours: words.join("; "),
                    holds,
                })
            },
        },
        Claim {
            id: "fig6_all_settle_within_3s",
            figure: "Fig. 6",
            paper: "all the responses (Δα from −0.15 to 0.1) converge to −0.1 with the settling time less than 3.0 s",
            evaluate: |f| {
                let rs = &fig(f, "fig6")?.runs;
                let worst = |five: bool| {
                    rs.iter()
                        .map(|r| {
                            let t = if five { r.metrics.settling_time_5 } else { r.metrics.settling_time };
                            t.unwrap_or(f64::INFINITY)
                        })
                        .fold(0.0, f64::max)
                };
                let (w2, w5) = (worst(false), worst(true));
                Some(Verdict {
                    ours: format!("slowest: {w2:.2} s (2 % band), {w5:.2} s (5 % band)"),
                    holds: w2 < 3.0,
                })
            },
        },
        Claim {
            id: "fig6_dalpha_m01_within_2s",
            figure: "Fig. 6",
            paper: "Δα = −0.1 quickly approaches; its settling time is within 2.0 s",
            evaluate: |f| {
                let m = &run(f, "fig6", index(&FIG6_DALPHA, -0.1))?.metrics;
                Some(Verdict {
                    ours: format!(
                        "{} (2 % band), {} (5 % band)",
                        secs(m.settling_time),
                        secs(m.settling_time_5)
                    ),
                    holds: m.settling_time.is_some_and(|t| t <= 2.0),
                })
            },
        },
        Claim {
            id: "fig6_inverse_response",
            figure: "Fig. 6",
            paper: "an inverse response appears for Δα > −0.1 (none at −0.1)",
            evaluate: |f| {
                let rs = &fig(f, "fig6")?.runs;
                let band = SETTLING_FRACTION * 0.1;
                let holds = rs.iter().zip(FIG6_DALPHA).all(|(r, da)| {
                    let inv = r.metrics.inverse_response;
                    if da > -0.1 { inv > band } else { inv <= band }
                });
                Some(Verdict {
                    ours: format!(
                        "largest θ > 0 (rad): {}",
                        rs.iter()
                            .map(|r| format!("{} {:.4}", r.case.label, r.metrics.inverse_response))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                    holds,
                })
            },
        },
        Claim {
            id: "fig6_overcompensation",
            figure: "Fig. 6",
            paper: "the over compensation of the gravitational force is observed at Δα = −0.15",
            evaluate: |f| {
                let m = &run(f, "fig6", index(&FIG6_DALPHA, -0.15))?.metrics;
                let m1 = &run(f, "fig6", index(&FIG6_DALPHA, -0.1))?.metrics;
                Some(Verdict {
                    ours: format!(
                        "θ passes −α by {:.1} % of α; settles in {} (Δα = −0.1: {})",
                        100.0 * m.overshoot,
                        secs(m.settling_time),
                        secs(m1.settling_time)
                    ),
                    holds: m.overshoot > SETTLING_FRACTION,
                })
            },
        },
        Claim {
            id: "fig6_not_oscillative",
            figure: "Fig. 6",
            paper: "the oscillative responses of Fig. 5 are not observed",
            evaluate: |f| {
                let worst = fig(f, "fig6")?
                    .runs
                    .iter()
                    .map(|r| r.metrics.overshoot)
                    .fold(0.0, f64::max);
                Some(Verdict {
                    ours: format!("largest overshoot beyond −α: {:.1} % of α", 100.0 * worst),
                    holds: worst <= SETTLING_FRACTION,
                })
            },
        },
        Claim {
            id: "fig7_converges_to_minus_alpha",
            figure: "Fig. 7a",
            paper: "θ converges to −α in all the cases (α from 0.1 to 0.25)",
            evaluate: |f| all_converge(fig(f, "fig7")?),
        },
        Claim {
            id: "fig7_heel_force_negative_at_025",
            figure: "Fig. 7b",
            paper: "F_H takes negative values immediately after the force is applied, around 1.1 s for α = 0.25: the balance is lost (the foot rotates about the toe)",
            evaluate: |f| {
                let m = &run(f, "fig7", index(&FIG7_ALPHA, 0.25))?.metrics;
                let m2 = &run(f, "fig7", index(&FIG7_ALPHA, 0.2))?.metrics;
                Some(Verdict {
                    ours: format!(
                        "α 0.25: F_H reaches 0 at {} (least {:.2} N); α 0.2: least F_H {:.2} N",
                        secs(m.first_rotation),
                        m.min_heel.0,
                        m2.min_heel.0
                    ),
                    holds: m.first_rotation.is_some_and(|t| (t - 1.1).abs() <= 0.1)
                        && m2.first_rotation.is_none(),
                })
            },
        },
        Claim {
            id: "fig8_converges_to_minus_03",
            figure: "Fig. 8",
            paper: "α = 0.3 ramped over ΔT: the ankle converges to −0.3 for every ΔT",
            evaluate: |f| all_converge(fig(f, "fig8")?),
        },
        Claim {
            id: "fig8_heel_force_positive_for_slow_ramps",
            figure: "Fig. 8",
            paper: "the ground reaction force stays positive if ΔT is set larger than 1 s, even for an α larger than Fig. 7's",
            evaluate: |f| {
                let rs = &fig(f, "fig8")?.runs;
                let words: Vec<String> = rs
                    .iter()
                    .map(|r| format!("{} least F_H {:+.2} N", r.case.label, r.metrics.min_heel.0))
                    .collect();
                let holds = rs.iter().zip(FIG8_RAMP).all(|(r, ramp)| {
                    let positive = r.metrics.min_heel.0 > 0.0;
                    if ramp > 1.0 { positive } else if ramp < 1.0 { !positive } else { true }
                });
                Some(Verdict {
                    ours: words.join(", "),
                    holds,
                })
            },
        },
        Claim {
            id: "fig9_fast_settling",
            figure: "Fig. 9",
            paper: "with larger gains the settling time is about 0.6 s, without inverse response",
            evaluate: |f| {
                let r = run(f, "fig9", 2)?;
                let m = &r.metrics;
                let lqr = &run(f, "fig9", 1)?.metrics;
                Some(Verdict {
                    ours: format!(
                        "{}: settling {} (2 %), {} (5 %), largest θ > 0 {:.4} rad; LQR with Sec. 4.3's weights: {}",
                        r.case.label,
                        secs(m.settling_time),
                        secs(m.settling_time_5),
                        m.inverse_response,
                        secs(lqr.settling_time)
                    ),
                    holds: m.settling_time.is_some_and(|t| (t - FIG9_SETTLING).abs() <= 0.1)
                        && m.inverse_response <= SETTLING_FRACTION * 0.1,
                })
            },
        },
    ]
}
