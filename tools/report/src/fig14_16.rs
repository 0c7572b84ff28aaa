//! Hyon 2007 Figs. 14–16 from a recorded run of the full-body law pushed at one segment
//! (`report hyon-fig14-16`; the paper's figures are photographs of "a side push at the
//! back", "at the hip" and "a push at the knee"): "if we push the robot torso, the torso
//! compliantly follows first; then the lower body begins to compensate for the CoM error
//! ... if we push the knee, the knee joint follows compliantly ... then the remaining
//! joints generate compensatory torques", and the response is "immediate". The figure
//! draws that order: the push; the first joints to yield, each from where it was when the
//! push began, over the push's first [`ZOOM`] seconds with the time each first moved more
//! than [`THRESHOLD`] in its legend; and the CoM from its start over the whole run (the
//! compensation). Its numbers: the whole yield order ([`crate::robot::yield_order`]).

use crate::figures::{Axes, Line, Panel};
use crate::robot::{yield_order, RobotRun};
use serde::Serialize;

/// How far a joint must move to count as yielding [rad] (`report yield-order`'s default).
pub const THRESHOLD: f64 = 0.005;
/// How many of the first joints to yield are drawn.
pub const DRAWN: usize = 4;
/// The time drawn after the push began in panel (b) [s].
pub const ZOOM: f64 = 0.3;

/// The numbers behind Figs. 14–16.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Fig14Summary {
    /// When the first push began [s].
    pub push_start: f64,
    /// The largest |force| of the pushes [N].
    pub push_peak: f64,
    /// Every joint that moved more than [`THRESHOLD`] after the push began, with how long
    /// after [s], in that order.
    pub yield_order: Vec<(String, f64)>,
    /// The largest horizontal distance of the CoM from its start [m], and at the end.
    pub com_peak: f64,
    pub com_end: f64,
}

/// A drawn curve: its joints' names, when the first yielded [s], its points.
type Drawn = (String, f64, Vec<(f64, f64)>);

/// Whether two joints' curves are one to the eye and beyond: within 1e-6 rad at every
/// sample.
fn same_curve(a: &[(f64, f64)], b: &[(f64, f64)]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(p, q)| (p.1 - q.1).abs() < 1e-6)
}

/// The figure's panels, their axes and its numbers for `run`; Err when the run has no
/// push, or no joint yields to it.
pub fn fig14_16(run: &RobotRun) -> Result<(Vec<Panel>, Vec<Axes>, Fig14Summary), String> {
    let first = run.truth.first().ok_or("no /sim/robot_state samples")?;
    let end = run.truth.last().map_or(first.t, |s| s.t);
    let push_start = run
        .disturbance_intervals()
        .first()
        .map(|i| i.0)
        .ok_or("no push in the run (the simulator's /sim/robot_state records none)")?;
    let order = yield_order(run, push_start, THRESHOLD);
    if order.is_empty() {
        return Err(format!(
            "no joint moved more than {THRESHOLD} rad after the push at {push_start} s"
        ));
    }
    let q0 = run
        .joint_sample_at(push_start)
        .and_then(|k| run.joints.get(k))
        .map(|(_, q)| q.as_slice())
        .ok_or("no /joint_states sample after the push began")?;
    let line = Line::new;
    // Each drawn joint's curve, a mirror pair (the two hips of a push in the sagittal
    // plane) as one curve under both names.
    let mut zoomed: Vec<Drawn> = Vec::new();
    for (name, after) in &order {
        if zoomed.len() == DRAWN {
            break;
        }
        let Some(j) = run.joint_names.iter().position(|n| n == name) else {
            continue;
        };
        let start = q0.get(j).copied().unwrap_or(0.0);
        let points: Vec<(f64, f64)> = run
            .joints
            .iter()
            .filter(|(t, _)| (push_start..=push_start + ZOOM).contains(t))
            .filter_map(|(t, q)| q.get(j).map(|v| (t - push_start, v - start)))
            .collect();
        match zoomed.iter_mut().find(|z| same_curve(&z.2, &points)) {
            Some(z) => z.0 = format!("{} = {name}", z.0),
            None => zoomed.push((name.clone(), *after, points)),
        }
    }
    let zoomed = zoomed
        .into_iter()
        .enumerate()
        .map(|(k, (names, after, points))| {
            line(
                &format!("{names} ({:.0} ms)", after * 1e3),
                points,
                k,
                k % 2 == 1,
            )
        })
        .collect();
    let away = run.com_away_from_start();
    let summary = Fig14Summary {
        push_start,
        push_peak: run.push_peak(),
        com_peak: away.iter().map(|p| p.1).fold(0.0, f64::max),
        com_end: away.last().map_or(0.0, |p| p.1),
        yield_order: order,
    };
    let panels = vec![
        Panel {
            title: "(a) the push on the robot".into(),
            y_label: "force [N]".into(),
            lines: run.push_lines(),
        },
        Panel {
            title: format!(
                "(b) the first joints to yield, from the push's start (in the legend: when each moved {:.0} mrad)",
                THRESHOLD * 1e3
            ),
            y_label: "[rad]".into(),
            lines: zoomed,
        },
        Panel {
            title: "(c) CoM from its start: the rest of the body compensates".into(),
            y_label: "[m]".into(),
            lines: vec![
                line("x_C", run.com_from_start(0), 0, false),
                line("y_C", run.com_from_start(1), 1, true),
            ],
        },
    ];
    let mut axes = Axes::over(first.t, end, panels.len());
    let marks = vec![push_start];
    for a in [0, 2] {
        if let Some(ax) = axes.get_mut(a) {
            ax.marks.clone_from(&marks);
        }
    }
    if let Some(ax) = axes.get_mut(1) {
        ax.x = Some((0.0, ZOOM));
    }
    Ok((panels, axes, summary))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::fixtures::at;

    /// Three joints at rest until a push at 1 s: `b` and `c` (its mirror) move at 1.02 s,
    /// `a` at 1.05 s.
    fn run(pushed: bool) -> RobotRun {
        let push = if pushed { 40.0 } else { 0.0 };
        crate::robot::fixtures::run(
            vec![
                at(0.0, 0.1, 0.0),
                at(1.0, 0.1, push),
                at(1.5, 0.14, 0.0),
                at(3.0, 0.11, 0.0),
            ],
            &["a", "b", "c"],
            vec![
                (0.0, vec![0.2, 0.0, 0.5]),
                (1.0, vec![0.2, 0.0, 0.5]),
                (1.02, vec![0.2, 0.01, 0.51]),
                (1.05, vec![0.19, 0.02, 0.52]),
                (3.0, vec![0.2, 0.0, 0.5]),
            ],
        )
    }

    #[test]
    fn the_joints_are_drawn_in_the_order_they_yield_from_the_push() {
        let (panels, axes, s) = fig14_16(&run(true)).unwrap();
        assert_eq!(s.push_start, 1.0);
        assert_eq!(s.push_peak, 40.0);
        let names: Vec<&str> = s.yield_order.iter().map(|o| o.0.as_str()).collect();
        assert_eq!(names, ["b", "c", "a"]);
        assert!((s.yield_order[0].1 - 0.02).abs() < 1e-12, "{s:?}");
        assert!((s.com_peak - 0.04).abs() < 1e-12, "{s:?}");
        assert!((s.com_end - 0.01).abs() < 1e-12, "{s:?}");
        let zoomed = &panels[1].lines;
        assert_eq!(zoomed.len(), 2, "the mirror pair is one curve");
        assert_eq!(zoomed[0].label, "b = c (20 ms)");
        assert_eq!(zoomed[1].label, "a (50 ms)");
        // From the push's start, each from where it was then; the last sample is past the
        // zoom.
        assert_eq!(zoomed[1].points.len(), 3);
        assert!((zoomed[1].points[2].0 - 0.05).abs() < 1e-12);
        assert!((zoomed[1].points[2].1 + 0.01).abs() < 1e-12);
        assert_eq!(axes[1].x, Some((0.0, ZOOM)));
        assert_eq!(axes[0].marks, vec![1.0]);
    }

    #[test]
    fn a_run_without_a_push_is_refused_saying_so() {
        let Err(e) = fig14_16(&run(false)) else {
            panic!("a figure of no push")
        };
        assert!(e.contains("no push"), "{e}");
    }
}
