//! Hyon 2007 Fig. 8 from a recorded run of the full-body law with a leg reach
//! (`report hyon-fig8`, `config/hyon2007_leg_reach.yaml`): "the target foot positions
//! indicated by x_F.d, y_F.d, z_F.d are given by 0.2 Hz sinusoidal functions. The
//! horizontal position of CoM x_C, y_C is regulated to the center of the foot." One panel
//! per foot coordinate with its target (dashed), and the CoM's x and y with the CoM
//! target (dashed; with `full_body.com_to_support` it is the support sole's centre once
//! moved there), all in the state estimator's world frame, where the law works: the task
//! point from `/kinematic_state`, its target from `/controller/status`, the CoM target
//! from `/controller/markers`.

use crate::figures::{value_range, Axes, Line, Panel};
use crate::robot::RobotRun;
use serde::Serialize;

/// The numbers behind Fig. 8 [m].
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Fig8Summary {
    /// The task point (the swinging foot).
    pub frame: String,
    /// The largest distance of the point from its target, over the samples with both
    /// (the whole task: its lift included).
    pub foot_error: f64,
    /// The range of each of the point's coordinates (how far it was moved).
    pub foot_range: [f64; 3],
    /// The largest horizontal distance of the CoM from its target at the target's
    /// samples (the whole run: the move over the support included).
    pub com_error: f64,
}

/// Fig. 8's panels, their axes and its numbers for `run`; Err when the run has no task
/// point or no CoM target.
pub fn fig8(run: &RobotRun) -> Result<(Vec<Panel>, Vec<Axes>, Fig8Summary), String> {
    if run.task.is_empty() {
        return Err("no task point in /kinematic_state: a run with full_body.reach.frame and the state estimator's task_frames?".into());
    }
    if run.com_target.is_empty() {
        return Err(
            "no com_target on /controller/markers: a run of the full-body law with full_body.markers_rate > 0?"
                .into(),
        );
    }
    let w = run.task.world();
    let foot_error = w
        .iter()
        .filter_map(|s| {
            let g = s.target?;
            Some(
                (0..3)
                    .map(|a| (s.point[a] - g[a]).powi(2))
                    .sum::<f64>()
                    .sqrt(),
            )
        })
        .fold(0.0, f64::max);
    // The CoM at each CoM target's time (the first sample at or after it; both in time
    // order).
    let mut next = 0;
    let com_error = run
        .com_target
        .iter()
        .filter_map(|(t, g)| {
            while w.get(next).is_some_and(|s| s.t < *t - 1e-9) {
                next += 1;
            }
            let c = w.get(next)?.com;
            Some((c[0] - g[0]).hypot(c[1] - g[1]))
        })
        .fold(0.0, f64::max);
    let summary = Fig8Summary {
        frame: run.task.frame.clone(),
        foot_error,
        foot_range: [0, 1, 2].map(|a| value_range(w.iter().map(|s| s.point[a]))),
        com_error,
    };
    let line = Line::new;
    let of = |f: fn(&crate::task::WorldSample) -> Option<[f64; 3]>, a: usize| -> Vec<(f64, f64)> {
        w.iter().filter_map(|s| f(s).map(|p| (s.t, p[a]))).collect()
    };
    let foot = |a: usize, name: &str| Panel {
        title: format!(
            "the swinging foot's {name} ({}), target dashed",
            run.task.frame
        ),
        y_label: format!("{name}_F [m]"),
        lines: vec![
            line(&format!("{name}_F"), of(|s| Some(s.point), a), a, false),
            line(&format!("{name}_F.d"), of(|s| s.target, a), a, true),
        ],
    };
    let target =
        |a: usize| -> Vec<(f64, f64)> { run.com_target.iter().map(|(t, p)| (*t, p[a])).collect() };
    let panels = vec![
        foot(0, "x"),
        foot(1, "y"),
        foot(2, "z"),
        Panel {
            title: "CoM, its target (the support sole's centre) dashed".into(),
            y_label: "[m]".into(),
            lines: vec![
                line("x_C", of(|s| Some(s.com), 0), 3, false),
                line("x_C.d", target(0), 3, true),
                line("y_C", of(|s| Some(s.com), 1), 4, false),
                line("y_C.d", target(1), 4, true),
            ],
        },
    ];
    let (start, end) = (
        w.first().map_or(0.0, |s| s.t),
        w.last().map_or(0.0, |s| s.t),
    );
    let axes = Axes::over(start, end, panels.len());
    Ok((panels, axes, summary))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::TaskSeries;
    use balance_msgs::{ControllerStatus, Header, KinematicState, Point, Time};

    fn kin(ms: u32, com_x: f64, foot_x: f64) -> KinematicState {
        KinematicState {
            header: Header {
                stamp: Time {
                    sec: 0,
                    nanosec: ms * 1_000_000,
                },
                frame_id: String::new(),
            },
            com: Point {
                x: com_x,
                y: 0.0,
                z: 0.8,
            },
            task_names: vec!["l_foot".into()],
            task_positions: vec![Point {
                x: foot_x,
                y: 0.2,
                z: 0.1,
            }],
            ..Default::default()
        }
    }

    fn run() -> RobotRun {
        let mut task = TaskSeries::default();
        for (ms, com_x, foot_x, target_x) in [(0, 0.0, 0.0, 0.0), (1, 0.01, 0.05, 0.06)] {
            let key = u64::from(ms);
            task.kinematic(key, f64::from(ms) * 1e-3, &kin(ms, com_x, foot_x));
            task.status(
                key,
                &ControllerStatus {
                    integrator_state: vec![0.0, 0.0, 900.0, 0.0, 0.0, target_x, 0.2, 0.1],
                    ..Default::default()
                },
            );
        }
        task.finish();
        RobotRun {
            label: "r".into(),
            truth: vec![],
            cop: vec![],
            desired_cop: vec![],
            joint_names: vec![],
            joints: vec![],
            task,
            contact_names: vec![],
            contact_fz: vec![],
            desired_names: vec![],
            desired_fz: vec![],
            com_target: vec![(0.0, [0.0, 0.0, 0.8]), (0.001, [0.02, 0.0, 0.8])],
        }
    }

    #[test]
    fn the_foot_and_the_com_are_compared_with_their_targets_in_the_world_frame() {
        let (panels, axes, s) = fig8(&run()).unwrap();
        assert_eq!((panels.len(), axes.len()), (4, 4));
        assert_eq!(s.frame, "l_foot");
        assert!((s.foot_error - 0.01).abs() < 1e-12, "{s:?}");
        assert!((s.foot_range[0] - 0.05).abs() < 1e-12, "{s:?}");
        assert!((s.com_error - 0.01).abs() < 1e-12, "{s:?}");
    }

    #[test]
    fn a_run_without_a_task_or_a_com_target_is_refused_naming_it() {
        let mut r = run();
        r.com_target.clear();
        let Err(e) = fig8(&r) else {
            panic!("a figure without a CoM target")
        };
        assert!(e.contains("com_target"), "{e}");
        r.task = TaskSeries::default();
        let Err(e) = fig8(&r) else {
            panic!("a figure without a task point")
        };
        assert!(e.contains("task point"), "{e}");
    }
}
