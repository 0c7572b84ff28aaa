//! A full-body run's task point (Hyon 2007 Sec. III-B: `full_body.reach.*`): the point's
//! position relative to the estimated CoM from `/kinematic_state` (its first task point)
//! and the reach target the controller reports in `/controller/status`
//! (`integrator_state[5..8]`, world frame), their panel and their summary.

use crate::figures::{Line, Panel};
use balance_msgs::{ControllerStatus, KinematicState};
use serde::Serialize;
use std::collections::BTreeMap;

/// The task point and its target over a run, keyed by stamp.
#[derive(Debug, Clone, Default)]
pub struct TaskSeries {
    /// The task point's name (the first of `task_names`).
    pub frame: String,
    /// (t, point − CoM) [s, m].
    points: BTreeMap<u64, (f64, [f64; 3])>,
    /// (t, target − CoM): the status's target less the same stamp's CoM [m].
    targets: BTreeMap<u64, [f64; 3]>,
    /// The estimated CoM by stamp (the state estimator's world).
    com: BTreeMap<u64, [f64; 3]>,
    /// The raw world targets by stamp until the CoM of that stamp is known.
    world_targets: BTreeMap<u64, [f64; 3]>,
}

impl TaskSeries {
    /// Takes a `/kinematic_state` sample at `key` (time `t`).
    pub fn kinematic(&mut self, key: u64, t: f64, k: &KinematicState) {
        let com = [k.com.x, k.com.y, k.com.z];
        self.com.insert(key, com);
        if let (Some(name), Some(p)) = (k.task_names.first(), k.task_positions.first()) {
            if self.frame.is_empty() {
                self.frame = name.clone();
            }
            self.points
                .insert(key, (t, [p.x - com[0], p.y - com[1], p.z - com[2]]));
        }
    }

    /// Takes a full-body `/controller/status` at `key`: its reach target when it has one.
    pub fn status(&mut self, key: u64, s: &ControllerStatus) {
        if let [_, _, _, _, _, x, y, z, ..] = s.integrator_state[..] {
            self.world_targets.insert(key, [x, y, z]);
        }
    }

    /// True when the run has a task point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Relates the targets to the CoM of their stamp (after the whole bag is read).
    pub fn finish(&mut self) {
        for (key, w) in std::mem::take(&mut self.world_targets) {
            if let Some(c) = self.com.get(&key) {
                self.targets
                    .insert(key, [w[0] - c[0], w[1] - c[1], w[2] - c[2]]);
            }
        }
    }

    /// The point, its target and the estimated CoM in the state estimator's world frame
    /// at the stamps that have the point and the CoM. Valid after [`TaskSeries::finish`].
    pub fn world(&self) -> Vec<WorldSample> {
        let add = |a: &[f64; 3], c: &[f64; 3]| [a[0] + c[0], a[1] + c[1], a[2] + c[2]];
        self.points
            .iter()
            .filter_map(|(k, (t, p))| {
                let c = self.com.get(k)?;
                Some(WorldSample {
                    t: *t,
                    point: add(p, c),
                    target: self.targets.get(k).map(|g| add(g, c)),
                    com: *c,
                })
            })
            .collect()
    }

    /// The panel's lines of run `run` labelled `label`: the point's x and z relative to
    /// the CoM from their first values (target dashed; z in the next colour).
    pub fn lines(&self, run: usize, label: &str) -> Vec<Line> {
        let Some((_, first)) = self.points.values().next().copied() else {
            return vec![];
        };
        let mut out = Vec::new();
        for (axis, name) in [(0, "x"), (2, "z")] {
            let color = 2 * run + axis / 2;
            out.push(Line {
                label: format!("{label} {} {name}", self.frame),
                points: self
                    .points
                    .values()
                    .map(|(t, p)| (*t, p[axis] - first[axis]))
                    .collect(),
                color,
                dashed: false,
            });
            out.push(Line {
                label: format!("{label} target {name}"),
                points: self
                    .targets
                    .iter()
                    .filter_map(|(k, g)| {
                        self.points.get(k).map(|(t, _)| (*t, g[axis] - first[axis]))
                    })
                    .collect(),
                color,
                dashed: true,
            });
        }
        out
    }

    /// The summary: the largest distance from the target and the largest displacement
    /// relative to the CoM along each axis (signed, of the largest magnitude).
    pub fn summary(&self) -> Option<TaskSummary> {
        let (_, first) = *self.points.values().next()?;
        let max_error = self
            .targets
            .iter()
            .filter_map(|(k, g)| {
                let (_, p) = self.points.get(k)?;
                Some(((p[0] - g[0]).powi(2) + (p[1] - g[1]).powi(2) + (p[2] - g[2]).powi(2)).sqrt())
            })
            .fold(None, |m: Option<f64>, e| Some(m.map_or(e, |m| m.max(e))));
        let mut displacement = [0.0f64; 3];
        for (_, p) in self.points.values() {
            for k in 0..3 {
                let d = p[k] - first[k];
                if d.abs() > displacement[k].abs() {
                    displacement[k] = d;
                }
            }
        }
        Some(TaskSummary {
            frame: self.frame.clone(),
            max_error,
            max_displacement: displacement,
        })
    }
}

/// One stamp of a task point in the world frame [s, m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldSample {
    pub t: f64,
    pub point: [f64; 3],
    /// The reach target, when the status of the stamp had one.
    pub target: Option<[f64; 3]>,
    pub com: [f64; 3],
}

/// A task point's run in numbers.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TaskSummary {
    pub frame: String,
    /// The largest distance of the point from the reach target [m]; None without targets.
    pub max_error: Option<f64>,
    /// The point's largest displacement relative to the CoM from its start, per axis [m].
    pub max_displacement: [f64; 3],
}

/// The task panel of `runs` (label, series), when any has a task point.
pub fn task_panel<'a>(runs: impl Iterator<Item = (&'a str, &'a TaskSeries)>) -> Option<Panel> {
    let lines: Vec<Line> = runs
        .enumerate()
        .flat_map(|(i, (label, s))| s.lines(i, label))
        .collect();
    (!lines.is_empty()).then(|| Panel {
        title: "Task point relative to the CoM, from its start (target dashed)".into(),
        y_label: "task point [m]".into(),
        lines,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use balance_msgs::{Header, Point, Time};

    fn kin(sec: i32, com_x: f64, hand_x: f64) -> KinematicState {
        KinematicState {
            header: Header {
                stamp: Time { sec, nanosec: 0 },
                frame_id: String::new(),
            },
            com: Point {
                x: com_x,
                y: 0.0,
                z: 1.0,
            },
            task_names: vec!["l_hand".into()],
            task_positions: vec![Point {
                x: hand_x,
                y: 0.2,
                z: 1.2,
            }],
            ..Default::default()
        }
    }

    fn status(target_x: f64) -> ControllerStatus {
        ControllerStatus {
            integrator_state: vec![0.0, 0.0, 900.0, 0.0, 0.0, target_x, 0.2, 1.2],
            ..Default::default()
        }
    }

    #[test]
    fn the_summary_relates_point_and_target_to_the_com_of_their_stamp() {
        let mut s = TaskSeries::default();
        // The CoM moves 0.01 forward; the hand goes 0.16 forward of where it was, 0.15
        // relative to the CoM; its target is 0.02 ahead of it at the second sample.
        s.kinematic(0, 0.0, &kin(0, 0.0, 0.3));
        s.status(0, &status(0.3));
        s.kinematic(1, 1.0, &kin(1, 0.01, 0.46));
        s.status(1, &status(0.48));
        // A status without a target (no reach) adds none.
        s.status(
            2,
            &ControllerStatus {
                integrator_state: vec![0.0; 5],
                ..Default::default()
            },
        );
        s.finish();
        let sum = s.summary().unwrap();
        assert_eq!(sum.frame, "l_hand");
        assert!((sum.max_error.unwrap() - 0.02).abs() < 1e-12, "{sum:?}");
        assert!((sum.max_displacement[0] - 0.15).abs() < 1e-12, "{sum:?}");
        assert_eq!(sum.max_displacement[2], 0.0);
        let lines = s.lines(0, "run");
        assert_eq!(lines.len(), 4);
        assert_eq!(lines[1].points.len(), 2, "the target line has both samples");
        // In the world frame: the hand where it was measured, the target where it was set.
        let w = s.world();
        assert_eq!(w.len(), 2);
        assert!((w[1].point[0] - 0.46).abs() < 1e-12);
        assert!((w[1].target.unwrap()[0] - 0.48).abs() < 1e-12);
        assert_eq!((w[1].t, w[1].com[0]), (1.0, 0.01));
    }

    #[test]
    fn a_run_without_task_points_has_no_summary_and_no_panel() {
        let mut s = TaskSeries::default();
        s.kinematic(0, 0.0, &KinematicState::default());
        s.finish();
        assert!(s.is_empty());
        assert_eq!(s.summary(), None);
        assert!(task_panel(std::iter::once(("r", &s))).is_none());
    }
}
