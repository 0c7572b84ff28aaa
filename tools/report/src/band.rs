//! Repeated runs as Ito 2017 Sec. 4.4 shows them (Fig. 14): each run realigned at the
//! instant its CoP first passes a threshold after the disturbance begins (or, where it
//! never does, at its largest excursion that way), then the mean and the 95 % confidence band
//! of the mean (Student's t with n − 1 degrees of freedom) of the lean θ and the CoP over
//! the time since that instant.

use crate::figures::{Line, Panel};
use crate::robot::RobotRun;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// The mean and the half width of its 95 % band at each offset.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Band {
    pub mean: Vec<f64>,
    pub half_width: Vec<f64>,
}

/// The realigned runs.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Realigned {
    pub labels: Vec<String>,
    /// Each run's alignment instant [s, its own time].
    pub align_times: Vec<f64>,
    /// The two-sided 95 % Student's t quantile used (n − 1 degrees of freedom).
    pub t95: f64,
    /// Time since the alignment instant [s].
    pub offsets: Vec<f64>,
    pub lean: Band,
    pub cop: Band,
}

/// The alignment instant of `cop` ((t, x) samples): the first after `after` beyond
/// `threshold` on its side (x > threshold for a positive one, toward the toes; x <
/// threshold for a negative one), else the largest excursion to that side after `after`;
/// `None` with no sample after it. Signed, because a board that starts to move at once can
/// jerk the CoP the other way for a step before it runs forward.
pub fn align_time(cop: &[(f64, f64)], after: f64, threshold: f64) -> Option<f64> {
    let side = if threshold < 0.0 { -1.0 } else { 1.0 };
    let late = || cop.iter().filter(|c| c.0 >= after);
    late()
        .find(|c| side * c.1 > side * threshold)
        .or_else(|| late().max_by(|a, b| (side * a.1).total_cmp(&(side * b.1))))
        .map(|c| c.0)
}

/// The value of the sorted series `s` at time `t`: the first sample at or after `t`, the
/// last one past its end.
pub fn at(s: &[(f64, f64)], t: f64) -> f64 {
    let i = s
        .partition_point(|p| p.0 < t - 1e-9)
        .min(s.len().saturating_sub(1));
    s.get(i).map_or(f64::NAN, |p| p.1)
}

/// The two-sided 95 % quantile of Student's t with `dof` degrees of freedom.
pub fn t95(dof: usize) -> f64 {
    StudentsT::new(0.0, 1.0, dof.max(1) as f64).map_or(f64::NAN, |t| t.inverse_cdf(0.975))
}

/// Mean and 95 % band over the runs of `series`, each read at its `t0` + offset.
pub fn band(series: &[Vec<(f64, f64)>], t0: &[f64], offsets: &[f64]) -> Band {
    let n = series.len() as f64;
    let q = t95(series.len().saturating_sub(1));
    let (mut mean, mut half_width) = (Vec::new(), Vec::new());
    for &dt in offsets {
        let x: Vec<f64> = series.iter().zip(t0).map(|(s, t)| at(s, t + dt)).collect();
        let m = x.iter().sum::<f64>() / n;
        let sd = (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
        mean.push(m);
        half_width.push(q * sd / n.sqrt());
    }
    Band { mean, half_width }
}

/// Realigns `runs` (the CoP's x and the lean of `lean_joints` times `lean_sign`) as
/// Sec. 4.4 does and takes mean and band from `from` to `to` seconds around the instant
/// at `step` spacing. Errors name the run that lacks a joint or a CoP after `after`.
#[allow(clippy::too_many_arguments)]
pub fn realign(
    runs: &[RobotRun],
    after: f64,
    threshold: f64,
    lean_joints: &[String],
    lean_sign: f64,
    from: f64,
    to: f64,
    step: f64,
) -> Result<Realigned, String> {
    let mut align_times = Vec::new();
    let mut leans = Vec::new();
    let mut cops = Vec::new();
    for r in runs {
        let cop: Vec<(f64, f64)> = r.cop.iter().map(|c| (c.0, c.1)).collect();
        let t = align_time(&cop, after, threshold)
            .ok_or_else(|| format!("{}: no CoP sample after {after} s", r.label))?;
        let lean = r
            .lean(lean_joints, lean_sign)
            .map_err(|j| format!("{}: no joint `{j}` in /joint_states", r.label))?;
        align_times.push(t);
        leans.push(lean);
        cops.push(cop);
    }
    let n = ((to - from) / step).round() as usize;
    let offsets: Vec<f64> = (0..=n).map(|k| from + k as f64 * step).collect();
    Ok(Realigned {
        labels: runs.iter().map(|r| r.label.clone()).collect(),
        t95: t95(runs.len().saturating_sub(1)),
        lean: band(&leans, &align_times, &offsets),
        cop: band(&cops, &align_times, &offsets),
        align_times,
        offsets,
    })
}

/// The two panels of Fig. 14: lean and CoP, mean (solid) and its 95 % band (dashed).
pub fn band_panels(r: &Realigned) -> Vec<Panel> {
    let lines = |b: &Band, what: &str| {
        let pts = |f: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> {
            r.offsets
                .iter()
                .enumerate()
                .map(|(i, t)| (*t, f(i)))
                .collect()
        };
        vec![
            Line {
                label: format!("{what}: mean of {}", r.labels.len()),
                points: pts(&|i| b.mean[i]),
                color: 0,
                dashed: false,
            },
            Line {
                label: "95 % band".into(),
                points: pts(&|i| b.mean[i] + b.half_width[i]),
                color: 3,
                dashed: true,
            },
            Line {
                label: String::new(),
                points: pts(&|i| b.mean[i] - b.half_width[i]),
                color: 3,
                dashed: true,
            },
        ]
    };
    vec![
        Panel {
            title: "Lean θ, realigned (time since the CoP left the threshold)".into(),
            y_label: "θ [rad]".into(),
            lines: lines(&r.lean, "θ"),
        },
        Panel {
            title: "Centre of pressure x, realigned".into(),
            y_label: "CoP [m]".into(),
            lines: lines(&r.cop, "CoP"),
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_t_quantile_is_the_tabulated_one() {
        assert!((t95(4) - 2.776).abs() < 1e-3);
        assert!((t95(1) - 12.706).abs() < 1e-3);
        assert!((t95(1000) - 1.962).abs() < 1e-3);
    }

    #[test]
    fn alignment_takes_the_first_crossing_or_else_the_peak() {
        let cop = [
            (9.0, 0.2),
            (9.5, 0.01),
            (9.6, -0.06),
            (9.7, 0.09),
            (9.8, 0.07),
        ];
        assert_eq!(align_time(&cop, 9.5, 0.05), Some(9.7));
        assert_eq!(align_time(&cop, 9.5, -0.05), Some(9.6));
        assert_eq!(align_time(&cop, 9.5, 0.5), Some(9.7), "the forward peak");
        assert_eq!(align_time(&cop, 10.0, 0.05), None);
    }

    #[test]
    fn the_band_of_shifted_ramps_is_their_mean_and_t_scaled_spread() {
        // Five runs x_i(t) = t − t_i + c_i, aligned at t_i: at every offset the values are
        // offset + c_i, so the mean is offset + mean(c) and the band t95 · sd(c) / √5.
        let c = [0.0, 1.0, 2.0, 3.0, 4.0];
        let t0 = [1.0, 1.5, 2.0, 2.5, 3.0];
        let series: Vec<Vec<(f64, f64)>> = (0..5)
            .map(|i| {
                (0..10_000)
                    .map(|k| {
                        let t = k as f64 * 1e-3;
                        (t, t - t0[i] + c[i])
                    })
                    .collect()
            })
            .collect();
        let b = band(&series, &t0, &[0.0, 0.5]);
        let sd = (10.0f64 / 4.0).sqrt();
        for (k, off) in [0.0, 0.5].iter().enumerate() {
            assert!((b.mean[k] - (off + 2.0)).abs() < 1e-9, "{b:?}");
            assert!((b.half_width[k] - t95(4) * sd / 5f64.sqrt()).abs() < 1e-9);
        }
    }
}
