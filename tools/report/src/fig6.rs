//! Hyon 2007 Fig. 6 from a recorded run of the full-body law (`report hyon-fig6`): "CoM
//! (x_C, y_C, z_C) and ZMP (x_P, y_P) ... along with their desired values", one panel
//! each, and how closely they followed in numbers.
//!
//! The CoM (the simulator's ground truth) and its target (the law's `com_target` marker,
//! in the state estimator's frame, at the markers' rate) are drawn from their starts: the
//! two frames differ. The CoPs are drawn as published: the measured one in the CoP
//! estimator's frame (its cells about the pelvis's ground projection at the standing
//! posture), the desired one in the state estimator's (`controller/status`), whose origin
//! is there too. (The first measured CoP, at t = 0, is the simulator's contacts before
//! they settle: 0.045 m against 0.015 m a step later in the squat.)

use crate::figures::{value_range, Axes, Line, Panel};
use crate::robot::RobotRun;
use crate::series::time_key as key;
use serde::Serialize;
use std::collections::BTreeMap;

/// The numbers behind Fig. 6 [m].
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Fig6Summary {
    /// The CoM's and its target's height range (the squat's depth).
    pub com_depth: f64,
    pub target_depth: f64,
    /// The largest |z_C − z_C.d| at the target's samples (from their starts).
    pub com_z_error: f64,
    /// The largest horizontal distance of the CoM from its start.
    pub com_horizontal: f64,
    /// The largest |x_P − x_P.d| and |y_P − y_P.d| at the measured CoP's stamps after the
    /// first.
    pub cop_error: (f64, f64),
}

/// Fig. 6's panels, their axes and its numbers for `run`; Err when the run has no CoM
/// target or no desired CoP (not the full-body law, or its markers off).
pub fn fig6(run: &RobotRun) -> Result<(Vec<Panel>, Vec<Axes>, Fig6Summary), String> {
    let first = run.truth.first().ok_or("no /sim/robot_state samples")?;
    let (c0, end) = (first.com, run.truth.last().map_or(first.t, |s| s.t));
    let target0 = run.com_target.first().ok_or(
        "no com_target on /controller/markers: a run of the full-body law with full_body.markers_rate > 0?",
    )?;
    if run.desired_cop.is_empty() {
        return Err(
            "no desired CoP in /controller/status: is this a run of the full-body law?".into(),
        );
    }
    let com: BTreeMap<i64, [f64; 3]> = run
        .truth
        .iter()
        .map(|s| {
            (
                key(s.t),
                [s.com[0] - c0[0], s.com[1] - c0[1], s.com[2] - c0[2]],
            )
        })
        .collect();
    let target: Vec<(f64, [f64; 3])> = run
        .com_target
        .iter()
        .map(|(t, p)| {
            let p0 = target0.1;
            (*t, [p[0] - p0[0], p[1] - p0[1], p[2] - p0[2]])
        })
        .collect();
    let desired: BTreeMap<i64, (f64, f64)> = run
        .desired_cop
        .iter()
        .map(|&(t, x, y)| (key(t), (x, y)))
        .collect();
    let measured = &run.cop;
    let com_z_error = target
        .iter()
        .filter_map(|(t, p)| com.get(&key(*t)).map(|c| (c[2] - p[2]).abs()))
        .fold(0.0, f64::max);
    // After the first sample: at t = 0 the contacts have not settled.
    let cop_error = measured
        .iter()
        .filter(|c| c.0 > first.t)
        .filter_map(|&(t, x, y)| {
            desired
                .get(&key(t))
                .map(|d| ((x - d.0).abs(), (y - d.1).abs()))
        })
        .fold((0.0f64, 0.0f64), |m, e| (m.0.max(e.0), m.1.max(e.1)));
    let summary = Fig6Summary {
        com_depth: value_range(com.values().map(|c| c[2])),
        target_depth: value_range(target.iter().map(|p| p.1[2])),
        com_z_error,
        com_horizontal: com.values().map(|c| c[0].hypot(c[1])).fold(0.0, f64::max),
        cop_error,
    };
    let line = Line::new;
    let com_panel = |axis: usize, name: &str| Panel {
        title: format!("{name} from the start: CoM, desired dashed"),
        y_label: format!("{name} [m]"),
        lines: vec![
            line(name, run.com_from_start(axis), 0, false),
            line(
                &format!("{name}.d"),
                target.iter().map(|(t, p)| (*t, p[axis])).collect(),
                1,
                true,
            ),
        ],
    };
    let cop_panel = |axis: usize, name: &str| Panel {
        title: format!("{name}: CoP (ZMP) measured, desired dashed"),
        y_label: format!("{name} [m]"),
        lines: vec![
            line(
                name,
                measured
                    .iter()
                    .map(|&(t, x, y)| (t, if axis == 0 { x } else { y }))
                    .collect(),
                2,
                false,
            ),
            line(
                &format!("{name}.d"),
                run.desired_cop
                    .iter()
                    .map(|&(t, x, y)| (t, if axis == 0 { x } else { y }))
                    .collect(),
                3,
                true,
            ),
        ],
    };
    let panels = vec![
        com_panel(0, "x_C"),
        com_panel(1, "y_C"),
        com_panel(2, "z_C"),
        cop_panel(0, "x_P"),
        cop_panel(1, "y_P"),
    ];
    let axes = Axes::over(first.t, end, panels.len());
    Ok((panels, axes, summary))
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::robot::RobotSample;
    use crate::task::TaskSeries;

    fn at(t: f64, z: f64) -> RobotSample {
        RobotSample {
            t,
            com: [0.1, 0.0, z],
            slope_pitch: 0.0,
            slope_roll: 0.0,
            push: [0.0; 3],
            normal_force: 900.0,
            min_point_force: 50.0,
            active: 8,
            points: 8,
            fell: false,
        }
    }

    #[test]
    fn the_com_is_compared_with_its_target_from_their_starts() {
        let run = RobotRun {
            label: "r".into(),
            truth: vec![at(0.0, 0.8), at(0.5, 0.76), at(1.0, 0.72)],
            // The target's frame is another: only its changes count.
            com_target: vec![
                (0.0, [0.0, 0.0, 1.3]),
                (0.5, [0.0, 0.0, 1.25]),
                (1.0, [0.0, 0.0, 1.22]),
            ],
            cop: vec![(0.0, 0.5, 0.0), (0.5, 0.06, 0.0)],
            desired_cop: vec![(0.0, 0.05, 0.0), (0.5, 0.058, 0.001)],
            joint_names: vec![],
            joints: vec![],
            task: TaskSeries::default(),
            contact_names: vec![],
            contact_fz: vec![],
            desired_names: vec![],
            desired_fz: vec![],
        };
        let (panels, axes, s) = fig6(&run).unwrap();
        assert_eq!((panels.len(), axes.len()), (5, 5));
        assert!((s.com_depth - 0.08).abs() < 1e-12, "{s:?}");
        assert!((s.target_depth - 0.08).abs() < 1e-12, "{s:?}");
        assert!((s.com_z_error - 0.01).abs() < 1e-12, "{s:?}");
        assert!((s.cop_error.0 - 0.002).abs() < 1e-12 && (s.cop_error.1 - 0.001).abs() < 1e-12);
        let no_target = RobotRun {
            com_target: vec![],
            ..run
        };
        let Err(e) = fig6(&no_target) else {
            panic!("a figure without a target")
        };
        assert!(e.contains("com_target"), "{e}");
    }

    #[test]
    fn the_range_of_nothing_is_zero() {
        assert_eq!(value_range(std::iter::empty()), 0.0);
        assert_eq!(value_range([0.1, -0.03, 0.05].into_iter()), 0.13);
    }
}
