//! Hyon 2007 Fig. 10 from a recorded run of the full-body law (`report hyon-fig10`): the
//! CoM and the desired CoP in x and y, and the vertical forces on the soles' fore and rear
//! corners (right, left, their sum) beside the weight, the pushes marked; and the figure's
//! claims in numbers: how far each push moved the CoM and the desired CoP, how much later
//! the CoM follows the CoP ("the desired CoP always leads the CoM"), and how far the load
//! moved to the heels.
//!
//! The paper's third row is the *desired* normal forces f̄_zSj (the desired GAF
//! distributed, eqs. 22-28), which the controller publishes in its status
//! (`desired_contact_forces`); drawn as the paper does, as the soles are to apply them
//! (negative), so their sum is −M g at rest, with the sum the simulator's contacts carried
//! (`/sim/robot_state`) beside them.

use crate::figures::{Axes, Line, Panel};
use crate::robot::RobotRun;
use crate::series::time_key as key;
use serde::Serialize;
use std::collections::BTreeMap;

/// One push's largest backward excursions from the start.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PushPeaks {
    /// When the push began [s].
    pub start: f64,
    /// The CoM's and the desired CoP's largest distance behind their start [m], and when [s].
    pub com_back: (f64, f64),
    pub cop_back: (f64, f64),
}

/// The numbers behind Fig. 10.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Fig10Summary {
    pub pushes: Vec<PushPeaks>,
    /// The lag [s] at which the CoM's x best follows the desired CoP's (cross-correlation
    /// of both from their start, lags within ±0.5 s): positive when the CoP leads.
    pub com_follows_cop_by: f64,
    /// Of the steps with the CoM more than 5 mm from its start in x: those whose desired
    /// CoP is further out the same way, and all.
    pub cop_beyond_com: (usize, usize),
    /// The heels' largest share of the soles' vertical load, measured.
    pub rear_share_max: f64,
    /// The same of the desired normal forces.
    pub desired_rear_share_max: f64,
    /// The soles' load at rest before the first push [N] (M g), measured and desired.
    pub weight: f64,
    pub desired_weight: f64,
}

/// The corner groups' vertical loads over `series` as the soles apply them (negative):
/// fore right, fore left, fore sum, rear right, rear left, rear sum, with the heels'
/// largest share of the load. `sign` turns a series' forces into the soles' (−1 for the
/// forces on the robot the simulator reports, 1 for those the law has the robot apply).
type CornerLines = [Vec<(f64, f64)>; 6];
fn corner_loads(
    groups: &[Vec<usize>; 4],
    series: &[(f64, Vec<f64>)],
    sign: f64,
) -> (CornerLines, f64) {
    let sum = |fz: &[f64], ids: &[usize]| -> f64 {
        sign * ids.iter().filter_map(|&i| fz.get(i)).sum::<f64>()
    };
    let mut rear_share_max = 0.0f64;
    let mut lines: CornerLines = Default::default();
    for (t, fz) in series {
        let g: Vec<f64> = groups.iter().map(|ids| sum(fz, ids)).collect();
        let (fore, rear) = (g[0] + g[1], g[2] + g[3]);
        if fore + rear < 0.0 {
            rear_share_max = rear_share_max.max(rear / (fore + rear));
        }
        for (l, v) in lines.iter_mut().zip([g[0], g[1], fore, g[2], g[3], rear]) {
            l.push((*t, v));
        }
    }
    (lines, rear_share_max)
}

/// The mean total load of `series` (times `sign`) before `until` [N].
fn mean_load(series: &[(f64, Vec<f64>)], until: f64, sign: f64) -> f64 {
    let rest: Vec<f64> = series
        .iter()
        .filter(|(t, _)| *t < until)
        .map(|(_, fz)| sign * fz.iter().sum::<f64>())
        .collect();
    rest.iter().sum::<f64>() / rest.len().max(1) as f64
}

/// The contact points of each corner group: (fore right, fore left, rear right, rear
/// left), by name (`toe`/`heel`, `l_`/`r_`); Err names a point that fits none.
fn corners(names: &[String]) -> Result<[Vec<usize>; 4], String> {
    let mut groups: [Vec<usize>; 4] = Default::default();
    for (i, n) in names.iter().enumerate() {
        let fore = n.contains("toe");
        let rear = n.contains("heel");
        let right = n.starts_with("r_");
        let left = n.starts_with("l_");
        let g = match (fore, rear, right, left) {
            (true, false, true, false) => 0,
            (true, false, false, true) => 1,
            (false, true, true, false) => 2,
            (false, true, false, true) => 3,
            _ => {
                return Err(format!(
                    "contact point `{n}`: expected a name with toe or heel, starting l_ or r_"
                ))
            }
        };
        groups[g].push(i);
    }
    Ok(groups)
}

/// The lag [s] in `lags` (steps of `dt`) maximising Σ a[k] b[k + lag].
fn best_lag(a: &[f64], b: &[f64], max_lag: i64, dt: f64) -> f64 {
    let score = |l: i64| -> f64 {
        a.iter()
            .enumerate()
            .filter_map(|(k, x)| {
                let j = usize::try_from(k as i64 + l).ok()?;
                Some(x * b.get(j)?)
            })
            .sum()
    };
    (-max_lag..=max_lag)
        .map(|l| (l, score(l)))
        .fold((0, f64::MIN), |m, c| if c.1 > m.1 { c } else { m })
        .0 as f64
        * dt
}

/// The CoM and the desired CoP along `axis` (0: x, 1: y), each from its start, as a
/// panel's two lines (Figs. 10 and 13 draw them so).
pub(crate) fn com_and_desired_cop(run: &RobotRun, axis: usize) -> Vec<Line> {
    vec![
        Line::new("CoM", run.com_from_start(axis), 0, false),
        Line::new("desired CoP", run.desired_cop_from_start(axis), 1, true),
    ]
}

/// Fig. 10's panels, their axes and its numbers for `run`; Err when the run has no
/// desired CoP (not the full-body law), no contact forces, or contact names of no corner.
pub fn fig10(run: &RobotRun) -> Result<(Vec<Panel>, Vec<Axes>, Fig10Summary), String> {
    let first = run.truth.first().ok_or("no /sim/robot_state samples")?;
    let c0 = first.com;
    if run.desired_cop.is_empty() {
        return Err(
            "no desired CoP in /controller/status: is this a run of the full-body law?".into(),
        );
    }
    let groups = corners(&run.contact_names)?;
    if run.desired_fz.is_empty() {
        return Err("no desired contact forces in /controller/status".into());
    }
    let desired_groups = corners(&run.desired_names)?;
    let pushes: Vec<f64> = run.disturbance_intervals().iter().map(|i| i.0).collect();
    let end = run.truth.last().map_or(first.t, |s| s.t);
    // Each from its own start: the desired CoP is in the state estimator's frame (leg
    // odometry), the CoM in the simulator's, and at rest the one is under the other.
    // Joined by stamp.
    let p0 = run.desired_cop[0];
    let com: BTreeMap<i64, [f64; 3]> = run.truth.iter().map(|s| (key(s.t), s.com)).collect();
    let pairs: Vec<(f64, f64, f64)> = run
        .desired_cop
        .iter()
        .filter_map(|&(t, x, _)| com.get(&key(t)).map(|c| (t, c[0] - c0[0], x - p0.1)))
        .collect();
    let mut peaks: Vec<PushPeaks> = pushes
        .iter()
        .map(|&start| PushPeaks {
            start,
            com_back: (0.0, start),
            cop_back: (0.0, start),
        })
        .collect();
    let (mut out, mut beyond) = (0, 0);
    for &(t, dc, dp) in &pairs {
        if let Some(p) = peaks.iter_mut().rev().find(|p| t >= p.start) {
            if -dc > p.com_back.0 {
                p.com_back = (-dc, t);
            }
            if -dp > p.cop_back.0 {
                p.cop_back = (-dp, t);
            }
        }
        if dc.abs() > 0.005 {
            out += 1;
            beyond += usize::from(dp * dc > 0.0 && dp.abs() > dc.abs());
        }
    }
    let com_x: Vec<f64> = pairs.iter().map(|p| p.1).collect();
    let cop_x: Vec<f64> = pairs.iter().map(|p| p.2).collect();
    let dt = match pairs.as_slice() {
        [a, b, ..] => b.0 - a.0,
        _ => 1e-3,
    };
    let lag = best_lag(&cop_x, &com_x, (0.5 / dt).round() as i64, dt);
    // The corner groups' loads, as the soles apply them (negative).
    let rest_until = pushes.first().copied().unwrap_or(end);
    let weight = mean_load(&run.contact_fz, rest_until, 1.0);
    let desired_weight = mean_load(&run.desired_fz, rest_until, -1.0);
    let (measured, rear_share_max) = corner_loads(&groups, &run.contact_fz, -1.0);
    let (lines, desired_rear_share_max) = corner_loads(&desired_groups, &run.desired_fz, 1.0);
    let [_, _, measured_fore, _, _, measured_rear] = measured;
    let [fr, fl, fs, rr, rl, rs] = lines;
    let line = Line::new;
    let xy = |axis: usize| com_and_desired_cop(run, axis);
    let panels = vec![
        Panel {
            title: "(a) CoM and desired CoP, x from the start (broken lines: the pushes)".into(),
            y_label: "x [m]".into(),
            lines: xy(0),
        },
        Panel {
            title: "(b) CoM and desired CoP, y from the start".into(),
            y_label: "y [m]".into(),
            lines: xy(1),
        },
        Panel {
            title: "(c) desired normal forces (eq. 28) on the fore corners (toes); dotted: −M g"
                .into(),
            y_label: "f_z [N]".into(),
            lines: vec![
                line("right", fr, 2, false),
                line("left", fl, 3, true),
                line("sum", fs, 0, false),
                line("sum, measured", measured_fore, 1, true),
            ],
        },
        Panel {
            title: "(d) desired normal forces (eq. 28) on the rear corners (heels); dotted: −M g"
                .into(),
            y_label: "f_z [N]".into(),
            lines: vec![
                line("right", rr, 2, false),
                line("left", rl, 3, true),
                line("sum", rs, 0, false),
                line("sum, measured", measured_rear, 1, true),
            ],
        },
    ];
    let time = Axes {
        x: Some((first.t, end)),
        marks: pushes.clone(),
        ..Axes::default()
    };
    let force = Axes {
        y: Some((-1.1 * weight, 0.05 * weight)),
        limits: vec![-weight],
        ..time.clone()
    };
    Ok((
        panels,
        vec![time.clone(), time, force.clone(), force],
        Fig10Summary {
            pushes: peaks,
            com_follows_cop_by: lag,
            cop_beyond_com: (beyond, out),
            rear_share_max,
            desired_rear_share_max,
            weight,
            desired_weight,
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corners_are_told_by_name() {
        let names: Vec<String> = [
            "l_sole_heel_in",
            "l_sole_toe_out",
            "r_sole_toe_in",
            "r_sole_heel_out",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        assert_eq!(
            corners(&names).unwrap(),
            [vec![2], vec![1], vec![3], vec![0]]
        );
        let e = corners(&["l_knee".to_string()]).unwrap_err();
        assert!(e.contains("l_knee"), "{e}");
    }

    #[test]
    fn the_best_lag_is_the_shift_between_two_pulses() {
        let pulse = |c: usize| -> Vec<f64> {
            (0..400)
                .map(|k| (-((k as f64 - c as f64) / 20.0).powi(2)).exp())
                .collect()
        };
        // b is a 83 steps later: the best lag is +83 steps.
        let (a, b) = (pulse(150), pulse(233));
        assert!((best_lag(&a, &b, 200, 1e-3) - 0.083).abs() < 1e-12);
        assert!((best_lag(&b, &a, 200, 1e-3) + 0.083).abs() < 1e-12);
    }
}
