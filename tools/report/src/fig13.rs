//! Hyon 2007 Fig. 13 from a recorded run of the full-body law pushed sideways
//! (`report hyon-fig13`, `config/hyon2007_lateral.yaml`; Fig. 12 is its photographs): "the
//! positions of CoM and the desired CoP", and how the desired normal forces of one foot
//! "become nearly zero" so that it lifts off. The CoM and the desired CoP in y (the push's
//! direction) and x from their starts, the pushes marked; the desired and measured vertical
//! loads of each foot (as the soles apply them, negative); and in numbers: when each foot
//! was off the ground (measured load under 5 N, the CoP estimator's contact threshold in
//! the shipped configs), the largest lateral excursions, and where the CoM ended.

use crate::figures::{Axes, Line, Panel};
use crate::robot::RobotRun;
use serde::Serialize;

/// A foot off the ground from `start` to `end` [s].
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Lift {
    pub start: f64,
    pub end: f64,
}

/// The numbers behind Fig. 13.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Fig13Summary {
    /// The times each foot's measured load was under the threshold (left, right), gaps
    /// shorter than [`LIFT_GAP`] closed (a landing foot's contacts chatter).
    pub left_lifts: Vec<Lift>,
    pub right_lifts: Vec<Lift>,
    /// The least load each foot carried, measured and desired (left, right) [N].
    pub min_load: [f64; 2],
    pub desired_min_load: [f64; 2],
    /// The largest |y| of the CoM and of the desired CoP from their starts [m].
    pub com_y_peak: f64,
    pub cop_y_peak: f64,
    /// The CoM's horizontal distance from its start at the end [m].
    pub com_end: f64,
}

/// The load under which a foot counts as off the ground [N].
pub const LIFT_THRESHOLD: f64 = 5.0;
/// Lifts less than this apart are one [s].
pub const LIFT_GAP: f64 = 0.02;

/// The indices of the left and right feet's points in `names` (`l_`/`r_` prefixes); Err
/// names a point of neither.
fn feet(names: &[String]) -> Result<[Vec<usize>; 2], String> {
    let mut out: [Vec<usize>; 2] = Default::default();
    for (i, n) in names.iter().enumerate() {
        match (n.starts_with("l_"), n.starts_with("r_")) {
            (true, false) => out[0].push(i),
            (false, true) => out[1].push(i),
            _ => {
                return Err(format!(
                    "contact point `{n}`: expected a name starting l_ or r_"
                ))
            }
        }
    }
    Ok(out)
}

/// Each foot's load over `series` times `sign` (the soles' loads, negative).
fn loads(feet: &[Vec<usize>; 2], series: &[(f64, Vec<f64>)], sign: f64) -> [Vec<(f64, f64)>; 2] {
    feet.clone().map(|ids| {
        series
            .iter()
            .map(|(t, fz)| {
                (
                    *t,
                    sign * ids.iter().filter_map(|&i| fz.get(i)).sum::<f64>(),
                )
            })
            .collect()
    })
}

/// The intervals of `load` (negative: pressing) with less than [`LIFT_THRESHOLD`].
fn lifts(load: &[(f64, f64)]) -> Vec<Lift> {
    let mut out: Vec<Lift> = Vec::new();
    let mut open: Option<f64> = None;
    for &(t, f) in load {
        match (open, -f < LIFT_THRESHOLD) {
            (None, true) => open = Some(t),
            (Some(start), false) => {
                out.push(Lift { start, end: t });
                open = None;
            }
            _ => {}
        }
    }
    if let (Some(start), Some(&(end, _))) = (open, load.last()) {
        out.push(Lift { start, end });
    }
    let mut merged: Vec<Lift> = Vec::new();
    for l in out {
        match merged.last_mut() {
            Some(m) if l.start - m.end < LIFT_GAP => m.end = l.end,
            _ => merged.push(l),
        }
    }
    merged
}

/// The least load (positive: carried) of each foot's series.
fn least(loads: &[Vec<(f64, f64)>; 2]) -> [f64; 2] {
    [0, 1].map(|f| loads[f].iter().map(|p| -p.1).fold(f64::INFINITY, f64::min))
}

/// Fig. 13's panels, their axes and its numbers for `run`; Err when the run has no desired
/// CoP or forces (not the full-body law) or a contact point of no foot.
pub fn fig13(run: &RobotRun) -> Result<(Vec<Panel>, Vec<Axes>, Fig13Summary), String> {
    let first = run.truth.first().ok_or("no /sim/robot_state samples")?;
    let (c0, end) = (first.com, run.truth.last().map_or(first.t, |s| s.t));
    let p0 = *run
        .desired_cop
        .first()
        .ok_or("no desired CoP in /controller/status: is this a run of the full-body law?")?;
    if run.desired_fz.is_empty() {
        return Err("no desired contact forces in /controller/status".into());
    }
    let measured = loads(&feet(&run.contact_names)?, &run.contact_fz, -1.0);
    let desired = loads(&feet(&run.desired_names)?, &run.desired_fz, 1.0);
    let summary = Fig13Summary {
        left_lifts: lifts(&measured[0]),
        right_lifts: lifts(&measured[1]),
        min_load: least(&measured),
        desired_min_load: least(&desired),
        com_y_peak: run
            .truth
            .iter()
            .map(|s| (s.com[1] - c0[1]).abs())
            .fold(0.0, f64::max),
        cop_y_peak: run
            .desired_cop
            .iter()
            .map(|c| (c.2 - p0.2).abs())
            .fold(0.0, f64::max),
        com_end: run.com_away_from_start().last().map_or(0.0, |p| p.1),
    };
    let line = Line::new;
    let xy = |axis: usize| crate::fig10::com_and_desired_cop(run, axis);
    let [ml, mr] = measured;
    let [dl, dr] = desired;
    let panels = vec![
        Panel {
            title: "(a) CoM and desired CoP, y from the start (broken lines: the pushes)".into(),
            y_label: "y [m]".into(),
            lines: xy(1),
        },
        Panel {
            title: "(b) CoM and desired CoP, x from the start".into(),
            y_label: "x [m]".into(),
            lines: xy(0),
        },
        Panel {
            title: "(c) the feet's vertical loads: desired (eq. 28) dashed, measured solid".into(),
            y_label: "f_z [N]".into(),
            lines: vec![
                line("left", ml, 2, false),
                line("left, desired", dl, 2, true),
                line("right", mr, 3, false),
                line("right, desired", dr, 3, true),
            ],
        },
    ];
    let marks: Vec<f64> = run.disturbance_intervals().iter().map(|i| i.0).collect();
    let axes = Axes::over(first.t, end, panels.len())
        .into_iter()
        .map(|a| Axes {
            marks: marks.clone(),
            ..a
        })
        .collect();
    Ok((panels, axes, summary))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_foot_is_off_while_its_load_is_under_the_threshold() {
        let load = [
            (0.0, -400.0),
            (1.0, -3.0),
            (1.1, -0.0),
            (1.2, -50.0),
            // A touch shorter than LIFT_GAP: the same lift.
            (1.21, -3.0),
            (1.3, -50.0),
            (2.0, -1.0),
        ];
        assert_eq!(
            lifts(&load),
            vec![
                Lift {
                    start: 1.0,
                    end: 1.3
                },
                // Still off at the end of the run.
                Lift {
                    start: 2.0,
                    end: 2.0
                }
            ]
        );
        assert_eq!(least(&[load.to_vec(), vec![(0.0, -9.0)]]), [0.0, 9.0]);
        assert!(lifts(&[(0.0, -400.0)]).is_empty());
    }

    #[test]
    fn the_feet_are_told_apart_by_name_and_anything_else_is_an_error() {
        let names: Vec<String> = ["l_sole_toe", "r_sole_toe", "l_sole_heel"]
            .map(String::from)
            .to_vec();
        let f = feet(&names).unwrap();
        assert_eq!(f, [vec![0, 2], vec![1]]);
        let e = feet(&["pelvis".to_string()]).unwrap_err();
        assert!(e.contains("`pelvis`"), "{e}");
        let l = loads(&f, &[(0.5, vec![100.0, 200.0, 50.0])], -1.0);
        assert_eq!(l, [vec![(0.5, -150.0)], vec![(0.5, -200.0)]]);
    }
}
