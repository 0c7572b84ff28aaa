//! Hyon 2007 Fig. 11 from a recorded run of the full-body law (`report hyon-fig11`): "the
//! human shakes the arm ... the GAF including the antigravitational force is distributed
//! not only to the legs and the torso, but also to the arms. The robot is responding to
//! the external force by the full-body compensatory motion." The paper shows photographs
//! and gives no numbers; the figure draws what those sentences claim: the force on the
//! robot (the simulator's pushes), the CoM from its start, the arms' joints (held where the
//! shake leaves them: their share of the GAF holds them against gravity) and the torso's
//! and left leg's pitch joints (the compensatory motion), each from its start, with the
//! desired normal forces' sum (the antigravitational force, distributed by eq. 22) beside
//! the measured one.

use crate::figures::{Axes, Line, Panel};
use crate::robot::RobotRun;
use serde::Serialize;
use std::collections::BTreeMap;

/// The arm joints drawn (the shaken one is the left in `config/hyon2007_arm_shake.yaml`).
pub const ARM_JOINTS: [&str; 4] = ["l_shoulder_pitch", "l_elbow", "r_shoulder_pitch", "r_elbow"];
/// The torso's and the legs' pitch joints whose motion is the full-body response.
pub const BODY_JOINTS: [&str; 7] = [
    "waist_pitch",
    "l_hip_pitch",
    "l_knee",
    "l_ankle_pitch",
    "r_hip_pitch",
    "r_knee",
    "r_ankle_pitch",
];

/// The numbers behind Fig. 11.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Fig11Summary {
    /// The largest horizontal distance of the CoM from its start [m], and the largest in
    /// the run's last 2 s.
    pub com_peak: f64,
    pub com_last_2s: f64,
    /// The largest |q − q(0)| of each of [`BODY_JOINTS`] and [`ARM_JOINTS`] [rad].
    pub excursions: BTreeMap<String, f64>,
    /// How far each of [`ARM_JOINTS`] moved over the run's second half [rad]: held, an
    /// arm stays where it was left.
    pub arm_drift_second_half: BTreeMap<String, f64>,
    /// The largest |force| of the pushes on the robot [N].
    pub push_peak: f64,
}

/// The column of `name` in `run.joint_names`, or an error naming it.
fn joint(run: &RobotRun, name: &str) -> Result<usize, String> {
    run.joint_names
        .iter()
        .position(|n| n == name)
        .ok_or_else(|| {
            format!(
                "joint {name} is not in /joint_states ({}): a run of the CB-like humanoid?",
                run.joint_names.join(", ")
            )
        })
}

/// Fig. 11's panels, their axes and its numbers for `run`; Err when the run lacks a joint
/// of [`ARM_JOINTS`] or [`BODY_JOINTS`] or the law's desired forces.
pub fn fig11(run: &RobotRun) -> Result<(Vec<Panel>, Vec<Axes>, Fig11Summary), String> {
    let first = run.truth.first().ok_or("no /sim/robot_state samples")?;
    let end = run.truth.last().map_or(first.t, |s| s.t);
    if run.desired_fz.is_empty() {
        return Err(
            "no desired contact forces in /controller/status: is this a run of the full-body law?"
                .into(),
        );
    }
    let (_, q0) = run.joints.first().ok_or("no /joint_states samples")?;
    let line = Line::new;
    let mut excursions = BTreeMap::new();
    let mut arm_drift = BTreeMap::new();
    let half = first.t + 0.5 * (end - first.t);
    let mut joint_lines = |names: &[&str]| -> Result<Vec<Line>, String> {
        let mut lines = Vec::new();
        for (k, &name) in names.iter().enumerate() {
            let j = joint(run, name)?;
            let start = q0.get(j).copied().unwrap_or(0.0);
            let points: Vec<(f64, f64)> = run
                .joints
                .iter()
                .filter_map(|(t, q)| q.get(j).map(|v| (*t, v - start)))
                .collect();
            let peak = points.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
            excursions.insert(name.to_string(), peak);
            if ARM_JOINTS.contains(&name) {
                let at_half = points.iter().find(|p| p.0 >= half).map_or(0.0, |p| p.1);
                let last = points.last().map_or(0.0, |p| p.1);
                arm_drift.insert(name.to_string(), (last - at_half).abs());
            }
            lines.push(line(name, points, k, k % 2 == 1));
        }
        Ok(lines)
    };
    let arms = joint_lines(&ARM_JOINTS)?;
    let body = joint_lines(&BODY_JOINTS)?;
    let away = run.com_away_from_start();
    let summary = Fig11Summary {
        com_peak: away.iter().map(|p| p.1).fold(0.0, f64::max),
        com_last_2s: away
            .iter()
            .filter(|p| p.0 >= end - 2.0)
            .map(|p| p.1)
            .fold(0.0, f64::max),
        excursions,
        arm_drift_second_half: arm_drift,
        push_peak: run.push_peak(),
    };
    let sum = |series: &[(f64, Vec<f64>)], sign: f64| -> Vec<(f64, f64)> {
        series
            .iter()
            .map(|(t, fz)| (*t, sign * fz.iter().sum::<f64>()))
            .collect()
    };
    let panels = vec![
        Panel {
            title: "the force on the robot (the shake at the hand)".into(),
            y_label: "force [N]".into(),
            lines: run.push_lines(),
        },
        Panel {
            title: "CoM from its start".into(),
            y_label: "[m]".into(),
            lines: vec![
                line("x_C", run.com_from_start(0), 0, false),
                line("y_C", run.com_from_start(1), 1, true),
            ],
        },
        Panel {
            title: "the arms from their start: held by their share of the GAF".into(),
            y_label: "[rad]".into(),
            lines: arms,
        },
        Panel {
            title: "torso and legs from their start: the full-body response".into(),
            y_label: "[rad]".into(),
            lines: body,
        },
        Panel {
            title: "vertical forces on the soles: desired (eq. 22) and measured".into(),
            y_label: "[N]".into(),
            lines: vec![
                line("desired sum", sum(&run.desired_fz, 1.0), 0, true),
                // The simulator reports the forces on the robot; the soles apply −those.
                line("measured sum", sum(&run.contact_fz, -1.0), 1, false),
            ],
        },
    ];
    let axes = Axes::over(first.t, end, panels.len());
    Ok((panels, axes, summary))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::fixtures::at;

    fn run(joint_names: Vec<String>) -> RobotRun {
        let n = joint_names.len();
        // Every joint at 0, then 0.1 at 1 s, 0.11 at 2 s and 0.12 at 4 s (the end).
        let q = |v: f64| vec![v; n];
        let names: Vec<&str> = joint_names.iter().map(String::as_str).collect();
        RobotRun {
            contact_names: vec!["a".into()],
            contact_fz: vec![(0.0, vec![927.0])],
            desired_names: vec!["a".into()],
            desired_fz: vec![(0.0, vec![-927.0])],
            ..crate::robot::fixtures::run(
                vec![at(0.0, 0.1, 0.0), at(1.0, 0.13, 10.0), at(4.0, 0.105, 0.0)],
                &names,
                vec![(0.0, q(0.0)), (1.0, q(0.1)), (2.0, q(0.11)), (4.0, q(0.12))],
            )
        }
    }

    #[test]
    fn the_numbers_are_the_excursions_from_the_start() {
        let names = ARM_JOINTS
            .iter()
            .chain(BODY_JOINTS.iter())
            .map(|s| s.to_string())
            .collect();
        let (panels, axes, s) = fig11(&run(names)).unwrap();
        assert_eq!((panels.len(), axes.len()), (5, 5));
        assert!((s.com_peak - 0.03).abs() < 1e-12, "{s:?}");
        // The last 2 s hold only the sample at 4 s.
        assert!((s.com_last_2s - 0.005).abs() < 1e-12, "{s:?}");
        assert!((s.excursions["l_knee"] - 0.12).abs() < 1e-12, "{s:?}");
        // From the half (2 s) to the end.
        assert!(
            (s.arm_drift_second_half["l_elbow"] - 0.01).abs() < 1e-12,
            "{s:?}"
        );
        assert_eq!(s.push_peak, 10.0);
        assert_eq!(s.excursions.len(), ARM_JOINTS.len() + BODY_JOINTS.len());
    }

    #[test]
    fn a_run_without_the_joints_or_the_law_is_refused_naming_what_is_missing() {
        let Err(e) = fig11(&run(vec!["ankle".into()])) else {
            panic!("a figure without the humanoid's joints")
        };
        assert!(e.contains("l_shoulder_pitch"), "{e}");
        let mut no_law = run(vec![]);
        no_law.desired_fz.clear();
        let Err(e) = fig11(&no_law) else {
            panic!("a figure without the law's forces")
        };
        assert!(e.contains("desired contact forces"), "{e}");
    }
}
