//! A recorded run of a floating-base robot (`sim_robot model: urdf`): its series from the
//! bag (`/sim/robot_state`: CoM, contact forces, slope, push; `/cop`: the measured centre
//! of pressure; `/joint_states`: the joint angles; `/controller/status` of the full-body
//! law: the desired CoP of eqs. 30–32),
//! the figure panels (CoM, CoP, contacts, disturbance) and its summary. Times are the
//! stamps (simulated time) in seconds.

use crate::figures::{Axes, Line, Panel};
use crate::series::{decode, seconds, stamp_key};
use crate::task::{TaskSeries, TaskSummary};
use crate::ReportError;
use balance_msgs::{
    CenterOfPressure, ControllerStatus, JointState, KinematicState, MarkerArray, RobotGroundTruth,
    RosMessage,
};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// One sample of the simulator's ground truth for the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotSample {
    pub t: f64,
    pub com: [f64; 3],
    pub slope_pitch: f64,
    pub slope_roll: f64,
    pub push: [f64; 3],
    /// Sum of the contact points' vertical forces [N].
    pub normal_force: f64,
    /// The smallest vertical force of a contact point [N] (< 0 would pull the ground).
    pub min_point_force: f64,
    /// Contact points touching the ground, of `points`.
    pub active: usize,
    pub points: usize,
    pub fell: bool,
}

/// A recorded robot run.
#[derive(Debug, Clone)]
pub struct RobotRun {
    pub label: String,
    pub truth: Vec<RobotSample>,
    /// (t, x, y) of the valid `/cop` estimates.
    pub cop: Vec<(f64, f64, f64)>,
    /// (t, x, y) of the full-body balancer's desired CoP (`controller/status`).
    pub desired_cop: Vec<(f64, f64, f64)>,
    /// The joint names of `/joint_states` and (t, positions) of each sample.
    pub joint_names: Vec<String>,
    pub joints: Vec<(f64, Vec<f64>)>,
    /// The reach task's point and target, when the run has one.
    pub task: TaskSeries,
    /// The contact points' names and (t, vertical force of each [N], on the robot) from
    /// `/sim/robot_state`, for the samples whose names are the first sample's.
    pub contact_names: Vec<String>,
    pub contact_fz: Vec<(f64, Vec<f64>)>,
    /// The full-body law's contact points and (t, the desired vertical force each is to
    /// apply to the ground [N], negative: Hyon's f̄_zSj) from `/controller/status`, for
    /// the cycles whose names are the first's (the law's, not the safe hold's).
    pub desired_names: Vec<String>,
    pub desired_fz: Vec<(f64, Vec<f64>)>,
    /// (t, x, y, z) of the full-body law's CoM target (its `com_target` marker on
    /// `/controller/markers`, at the markers' rate; the state estimator's frame).
    pub com_target: Vec<(f64, [f64; 3])>,
}

impl RobotRun {
    /// Reads the robot run recorded in `dir`; `None` when the bag has no
    /// `/sim/robot_state` (not a `model: urdf` run).
    pub fn load(dir: &Path, label: &str) -> Result<Option<Self>, ReportError> {
        // A planar run's bag is not read twice: its metadata says it has no robot state.
        let info =
            rosbag::BagInfo::read(dir).map_err(|e| crate::series::bag_error(dir, e.into()))?;
        if !info
            .topics_with_message_count
            .iter()
            .any(|t| t.topic_metadata.name == "/sim/robot_state" && t.message_count > 0)
        {
            return Ok(None);
        }
        let mut truth = BTreeMap::new();
        let mut cop = BTreeMap::new();
        let mut desired = BTreeMap::new();
        let mut joints = BTreeMap::new();
        let mut joint_names = Vec::new();
        let mut task = TaskSeries::default();
        let mut contact_names = Vec::new();
        let mut contact_fz = BTreeMap::new();
        let mut com_target = BTreeMap::new();
        let mut desired_names = Vec::new();
        let mut desired_fz = BTreeMap::new();
        rosbag::for_each_message(dir, |m| {
            match (m.topic, m.type_name) {
                ("/sim/robot_state", RobotGroundTruth::TYPE_NAME) => {
                    let g: RobotGroundTruth = decode(m.topic, m.data)?;
                    if contact_names.is_empty() {
                        contact_names = g.contact_names.clone();
                    }
                    if g.contact_names == contact_names
                        && g.contact_forces.len() == contact_names.len()
                    {
                        contact_fz.insert(
                            stamp_key(&g.header.stamp),
                            (
                                seconds(&g.header.stamp),
                                g.contact_forces.iter().map(|f| f.z).collect(),
                            ),
                        );
                    }
                    let fz = g.contact_forces.iter().map(|f| f.z);
                    truth.insert(
                        stamp_key(&g.header.stamp),
                        RobotSample {
                            t: seconds(&g.header.stamp),
                            com: [g.com.x, g.com.y, g.com.z],
                            slope_pitch: g.slope_pitch,
                            slope_roll: g.slope_roll,
                            push: [g.push_force.x, g.push_force.y, g.push_force.z],
                            normal_force: fz.clone().sum(),
                            min_point_force: fz.fold(f64::INFINITY, f64::min),
                            active: g.contact_active.iter().filter(|a| **a).count(),
                            points: g.contact_active.len(),
                            fell: g.fell,
                        },
                    );
                }
                ("/joint_states", JointState::TYPE_NAME) => {
                    let j: JointState = decode(m.topic, m.data)?;
                    if joint_names.is_empty() {
                        joint_names = j.name.clone();
                    }
                    if j.name == joint_names {
                        let t = seconds(&j.header.stamp);
                        joints.insert(stamp_key(&j.header.stamp), (t, j.position));
                    }
                }
                ("/cop", CenterOfPressure::TYPE_NAME) => {
                    let c: CenterOfPressure = decode(m.topic, m.data)?;
                    if c.valid {
                        let t = seconds(&c.header.stamp);
                        cop.insert(stamp_key(&c.header.stamp), (t, c.cop.x, c.cop.y));
                    }
                }
                ("/controller/status", ControllerStatus::TYPE_NAME) => {
                    let s: ControllerStatus = decode(m.topic, m.data)?;
                    // The full-body law reports [f_P (3), desired CoP (x, y)].
                    if s.law == "full_body" && s.integrator_state.len() >= 5 {
                        let t = seconds(&s.header.stamp);
                        let (x, y) = (s.integrator_state[3], s.integrator_state[4]);
                        desired.insert(stamp_key(&s.header.stamp), (t, x, y));
                        task.status(stamp_key(&s.header.stamp), &s);
                        if desired_names.is_empty() {
                            desired_names = s.contact_names.clone();
                        }
                        if !s.contact_names.is_empty()
                            && s.contact_names == desired_names
                            && s.desired_contact_forces.len() == desired_names.len()
                        {
                            let fz = s.desired_contact_forces.iter().map(|f| f.z).collect();
                            desired_fz.insert(stamp_key(&s.header.stamp), (t, fz));
                        }
                    }
                }
                ("/controller/markers", MarkerArray::TYPE_NAME) => {
                    let a: MarkerArray = decode(m.topic, m.data)?;
                    for mk in a.markers.iter().filter(|mk| mk.ns == "com_target") {
                        let p = &mk.pose.position;
                        com_target.insert(
                            stamp_key(&mk.header.stamp),
                            (seconds(&mk.header.stamp), [p.x, p.y, p.z]),
                        );
                    }
                }
                ("/kinematic_state", KinematicState::TYPE_NAME) => {
                    let k: KinematicState = decode(m.topic, m.data)?;
                    let t = seconds(&k.header.stamp);
                    task.kinematic(stamp_key(&k.header.stamp), t, &k);
                }
                _ => {}
            }
            Ok::<(), ReportError>(())
        })
        .map_err(|e| crate::series::bag_error(dir, e))?;
        if truth.is_empty() {
            return Ok(None);
        }
        task.finish();
        Ok(Some(Self {
            label: label.to_string(),
            truth: truth.into_values().collect(),
            cop: cop.into_values().collect(),
            desired_cop: desired.into_values().collect(),
            joint_names,
            joints: joints.into_values().collect(),
            task,
            contact_names,
            contact_fz: contact_fz.into_values().collect(),
            desired_names,
            desired_fz: desired_fz.into_values().collect(),
            com_target: com_target.into_values().collect(),
        }))
    }

    /// The mean angle of the joints `names` times `sign` over time (a plane's lean, as
    /// `ankle_biped` takes it), or the first name the run has no joint of.
    pub fn lean(&self, names: &[String], sign: f64) -> Result<Vec<(f64, f64)>, String> {
        let idx = names
            .iter()
            .map(|n| {
                self.joint_names
                    .iter()
                    .position(|m| m == n)
                    .ok_or(n.clone())
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(self
            .joints
            .iter()
            .map(|(t, q)| {
                let sum: f64 = idx
                    .iter()
                    .map(|&i| q.get(i).copied().unwrap_or(f64::NAN))
                    .sum();
                (*t, sign * sum / idx.len().max(1) as f64)
            })
            .collect())
    }

    /// The index of the first `/joint_states` sample at or after `t` [s] (to a nanosecond).
    pub fn joint_sample_at(&self, t: f64) -> Option<usize> {
        self.joints.iter().position(|(s, _)| *s >= t - 1e-9)
    }

    /// The pushes on the robot (the simulator's), one line per axis: f_x solid, f_y and
    /// f_z dashed.
    pub fn push_lines(&self) -> Vec<Line> {
        (0..3)
            .map(|axis| {
                Line::new(
                    ["f_x", "f_y", "f_z"][axis],
                    self.truth.iter().map(|s| (s.t, s.push[axis])).collect(),
                    axis,
                    axis > 0,
                )
            })
            .collect()
    }

    /// The largest |force| of the pushes on the robot [N].
    pub fn push_peak(&self) -> f64 {
        self.truth
            .iter()
            .map(|s| s.push.iter().map(|f| f * f).sum::<f64>().sqrt())
            .fold(0.0, f64::max)
    }

    /// (t, the true CoM's coordinate `axis` less its first value) [s, m].
    pub fn com_from_start(&self, axis: usize) -> Vec<(f64, f64)> {
        let Some(c0) = self.truth.first().map(|s| s.com) else {
            return vec![];
        };
        self.truth
            .iter()
            .map(|s| (s.t, s.com[axis] - c0[axis]))
            .collect()
    }

    /// (t, the true CoM's horizontal distance from its first position) [s, m]: how far the
    /// robot was pushed, and how far it came back.
    pub fn com_away_from_start(&self) -> Vec<(f64, f64)> {
        let Some(c0) = self.truth.first().map(|s| s.com) else {
            return vec![];
        };
        self.truth
            .iter()
            .map(|s| (s.t, (s.com[0] - c0[0]).hypot(s.com[1] - c0[1])))
            .collect()
    }

    /// (t, the desired CoP's x (`axis` 0) or y less its first value) [s, m]: the desired
    /// CoP is in the state estimator's frame, the true CoM in the simulator's, so each is
    /// drawn from its own start.
    pub fn desired_cop_from_start(&self, axis: usize) -> Vec<(f64, f64)> {
        let Some(&(_, x0, y0)) = self.desired_cop.first() else {
            return vec![];
        };
        self.desired_cop
            .iter()
            .map(|&(t, x, y)| (t, if axis == 0 { x - x0 } else { y - y0 }))
            .collect()
    }

    /// The intervals during which a push acts or the slope is not flat.
    pub fn disturbance_intervals(&self) -> Vec<(f64, f64)> {
        crate::series::intervals(self.truth.iter().map(|s| {
            let on =
                s.push.iter().any(|f| *f != 0.0) || s.slope_pitch != 0.0 || s.slope_roll != 0.0;
            (s.t, on)
        }))
    }
}

/// Hyon 2007 Figs. 14–16 ("if we push the hip, the hip moves first"): the joints in the
/// order in which each first moves more than `threshold` [rad] from where it was at
/// `after` [s] (the push's start), with how long after `after` [s]; joints that never do
/// are left out. From `/joint_states`.
pub fn yield_order(run: &RobotRun, after: f64, threshold: f64) -> Vec<(String, f64)> {
    let Some(k0) = run.joint_sample_at(after) else {
        return Vec::new();
    };
    let q0 = &run.joints[k0].1;
    let mut moved: Vec<Option<f64>> = vec![None; q0.len()];
    for (t, q) in &run.joints[k0 + 1..] {
        for ((m, a), b) in moved.iter_mut().zip(q).zip(q0) {
            if m.is_none() && (a - b).abs() > threshold {
                *m = Some(t - after);
            }
        }
    }
    let mut order: Vec<(String, f64)> = moved
        .iter()
        .zip(&run.joint_names)
        .filter_map(|(m, n)| m.map(|t| (n.clone(), t)))
        .collect();
    order.sort_by(|a, b| a.1.total_cmp(&b.1));
    order
}

/// How Ito 2017 draws its robot experiments (Figs. 11–13, and 14 (a, b) with its runs
/// overlaid): (a) one ankle's angle, (b) the CoP's anterior-posterior position, on the
/// experiment's time axis, with the protocol's events marked.
#[derive(Debug, Clone, PartialEq)]
pub struct AnkleCopFigure {
    /// The ankle drawn ("only the right ankle is depicted").
    pub joint: String,
    /// Its sign in the figure (the paper's angle grows as the body inclines forward).
    pub sign: f64,
    /// The time axis [s].
    pub time: (f64, f64),
    /// Times [s] of the broken vertical lines (the law switched on, the board flattened).
    pub marks: Vec<f64>,
    /// The foot's end from the ankle [m], dotted at ± (0.08 m on the Gifu-like model;
    /// the paper's Fig. 13 names "almost 0.06 m, the length from the ankle joint to the
    /// foot end" for feet that are 160 mm long).
    pub cop_limit: f64,
}

/// The two panels of [`AnkleCopFigure`] for `runs` (one colour each) and their axes: the
/// CoP axis symmetric, wide enough for the foot's ends and every sample in the time range.
/// Err names a joint a run does not have.
pub fn ankle_cop_panels(
    runs: &[RobotRun],
    f: &AnkleCopFigure,
) -> Result<(Vec<Panel>, Vec<Axes>), String> {
    let inside = |t: f64| (f.time.0..=f.time.1).contains(&t);
    let mut angle = Vec::new();
    let mut cop = Vec::new();
    let mut reach = f.cop_limit.abs();
    for (i, r) in runs.iter().enumerate() {
        let q = r
            .lean(std::slice::from_ref(&f.joint), f.sign)
            .map_err(|j| format!("{}: no joint {j} in /joint_states", r.label))?;
        angle.push(Line::new(&r.label, q, i, false));
        reach = r
            .cop
            .iter()
            .filter(|c| inside(c.0))
            .fold(reach, |m, c| m.max(c.1.abs()));
        let x = r.cop.iter().map(|c| (c.0, c.1)).collect();
        cop.push(Line::new(&r.label, x, i, false));
    }
    let axes = |y| Axes {
        x: Some(f.time),
        y,
        marks: f.marks.clone(),
        limits: Vec::new(),
    };
    let half = reach * 1.15;
    Ok((
        vec![
            Panel {
                title: format!("(a) ankle joint angle: {}", f.joint),
                y_label: "θ [rad]".into(),
                lines: angle,
            },
            Panel {
                title: "(b) CoP, anterior-posterior (dotted: the foot's ends)".into(),
                y_label: "CoP x [m]".into(),
                lines: cop,
            },
        ],
        vec![
            axes(None),
            Axes {
                limits: vec![-f.cop_limit.abs(), f.cop_limit.abs()],
                ..axes(Some((-half, half)))
            },
        ],
    ))
}

/// The robot figure's panels for `runs`: CoM x and y relative to the start, its height,
/// CoP (measured solid, desired dashed) in x and y, the contact points down, the slope.
/// Each run's x and y (pitch and roll) have colours of their own, `2 i` and `2 i + 1`, so
/// every series is told apart in the legend; the desired CoP shares its axis' colour,
/// dashed.
pub fn robot_panels(runs: &[RobotRun]) -> Vec<Panel> {
    let truth = |color: usize, r: &RobotRun, name: &str, f: &dyn Fn(&RobotSample) -> f64| Line {
        label: format!("{} {name}", r.label),
        points: r.truth.iter().map(|s| (s.t, f(s))).collect(),
        color,
        dashed: false,
    };
    let xy = |color: usize, label: String, pts: &[(f64, f64, f64)], y: bool, dashed: bool| Line {
        label,
        points: pts
            .iter()
            .map(|p| (p.0, if y { p.2 } else { p.1 }))
            .collect(),
        color,
        dashed,
    };
    let mut com = Vec::new();
    let mut height = Vec::new();
    let mut cop = Vec::new();
    let mut contacts = Vec::new();
    let mut slope = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        let (cx, cy) = (2 * i, 2 * i + 1);
        let c0 = r.truth[0].com;
        com.push(truth(cx, r, "x", &|s| s.com[0] - c0[0]));
        com.push(truth(cy, r, "y", &|s| s.com[1] - c0[1]));
        height.push(truth(i, r, "z", &|s| s.com[2] - c0[2]));
        cop.push(xy(cx, format!("{} x", r.label), &r.cop, false, false));
        cop.push(xy(cy, format!("{} y", r.label), &r.cop, true, false));
        if !r.desired_cop.is_empty() {
            cop.push(xy(
                cx,
                format!("{} desired x", r.label),
                &r.desired_cop,
                false,
                true,
            ));
            cop.push(xy(
                cy,
                format!("{} desired y", r.label),
                &r.desired_cop,
                true,
                true,
            ));
        }
        contacts.push(truth(i, r, "points down", &|s| s.active as f64));
        slope.push(truth(cx, r, "pitch", &|s| s.slope_pitch));
        slope.push(truth(cy, r, "roll", &|s| s.slope_roll));
    }
    vec![
        Panel {
            title: "CoM displacement from the start (grey: push or slope acting)".into(),
            y_label: "CoM [m]".into(),
            lines: com,
        },
        Panel {
            title: "CoM height from the start".into(),
            y_label: "CoM z [m]".into(),
            lines: height,
        },
        Panel {
            title: "Centre of pressure, measured (desired: dashed)".into(),
            y_label: "CoP [m]".into(),
            lines: cop,
        },
        Panel {
            title: "Contact points on the ground".into(),
            y_label: "points".into(),
            lines: contacts,
        },
        Panel {
            title: "Ground slope".into(),
            y_label: "slope [rad]".into(),
            lines: slope,
        },
    ]
}

/// What a robot run did, in numbers.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RobotSummary {
    pub label: String,
    pub duration: f64,
    /// The CoM at the last sample minus at the first [m].
    pub final_com_offset: [f64; 3],
    /// The largest horizontal distance of the CoM from its start [m], and when.
    pub max_com_excursion: f64,
    pub max_com_excursion_at: f64,
    /// The fewest contact points down at any sample, of `contact_points`.
    pub min_points_down: usize,
    pub contact_points: usize,
    /// The smallest vertical force of any contact point at any sample [N].
    pub min_point_force: f64,
    /// Valid CoP estimates: their range in x and y [m] ([min, max]).
    pub cop_x_range: Option<[f64; 2]>,
    pub cop_y_range: Option<[f64; 2]>,
    /// The CoP x range over the run's last second [m]: how far it still moves at the end.
    pub cop_x_last_second: Option<[f64; 2]>,
    /// The CoP x range over the window asked for (`--window FROM,TO`) [m], and the window.
    pub cop_x_window: Option<[f64; 2]>,
    pub window: Option<[f64; 2]>,
    /// When the ground reached its final slope, if it changed during the run [s] (Ito 2017
    /// Sec. 4: the board flattened).
    pub slope_settled_at: Option<f64>,
    /// The CoP x range from then to the end [m]: its max is (about) the forward peak the
    /// flattening caused, a negative min how far the CoP then swung past the centre.
    pub cop_x_after_slope_settled: Option<[f64; 2]>,
    pub fell: bool,
    pub fell_at: Option<f64>,
    /// The reach task, when the run has one.
    pub task: Option<TaskSummary>,
}

/// Summarises a robot run; `window` adds the CoP x range over it.
pub fn summarise(run: &RobotRun, window: Option<(f64, f64)>) -> RobotSummary {
    let (first, last) = (run.truth[0], run.truth[run.truth.len() - 1]);
    let (excursion, at) = run
        .com_away_from_start()
        .into_iter()
        .map(|(t, d)| (d, t))
        .fold((0.0, first.t), |a, b| if b.0 > a.0 { b } else { a });
    let range_within = |from: f64, to: f64, f: &dyn Fn(&(f64, f64, f64)) -> f64| {
        let mut it = run
            .cop
            .iter()
            .filter(|c| c.0 >= from && c.0 < to)
            .map(f)
            .peekable();
        it.peek().is_some().then(|| {
            it.fold([f64::INFINITY, f64::NEG_INFINITY], |r, v| {
                [r[0].min(v), r[1].max(v)]
            })
        })
    };
    let range_from =
        |from: f64, f: &dyn Fn(&(f64, f64, f64)) -> f64| range_within(from, f64::INFINITY, f);
    let range = |f: &dyn Fn(&(f64, f64, f64)) -> f64| range_from(f64::NEG_INFINITY, f);
    let fell_at = run.truth.iter().find(|s| s.fell).map(|s| s.t);
    let settled =
        |s: &RobotSample| s.slope_pitch == last.slope_pitch && s.slope_roll == last.slope_roll;
    let slope_settled_at = run
        .truth
        .iter()
        .rposition(|s| !settled(s))
        .and_then(|i| run.truth.get(i + 1))
        .map(|s| s.t);
    RobotSummary {
        label: run.label.clone(),
        duration: last.t - first.t,
        final_com_offset: [0, 1, 2].map(|k| last.com[k] - first.com[k]),
        max_com_excursion: excursion,
        max_com_excursion_at: at,
        min_points_down: run.truth.iter().map(|s| s.active).min().unwrap_or(0),
        contact_points: first.points,
        min_point_force: run
            .truth
            .iter()
            .map(|s| s.min_point_force)
            .fold(f64::INFINITY, f64::min),
        cop_x_range: range(&|c| c.1),
        cop_y_range: range(&|c| c.2),
        cop_x_last_second: range_from(last.t - 1.0, &|c| c.1),
        cop_x_window: window.and_then(|(a, b)| range_within(a, b, &|c| c.1)),
        window: window.map(|(a, b)| [a, b]),
        slope_settled_at,
        cop_x_after_slope_settled: slope_settled_at.and_then(|t| range_from(t, &|c| c.1)),
        fell: fell_at.is_some(),
        fell_at,
        task: run.task.summary(),
    }
}

/// A short fixed-width table of robot summaries.
pub fn table(rows: &[RobotSummary]) -> String {
    let mut s = format!(
        "{:<24} {:>10} {:>10} {:>8} {:>12} {:>12} {:>6}\n",
        "run", "max CoM [m]", "at [s]", "min down", "min f_z [N]", "CoP x [m]", "fell"
    );
    for r in rows {
        let cop = r
            .cop_x_range
            .map_or("-".to_string(), |c| format!("{:.3}..{:.3}", c[0], c[1]));
        let fell = r.fell_at.map_or("no".to_string(), |t| format!("{t:.2}s"));
        s.push_str(&format!(
            "{:<24} {:>10.4} {:>10.3} {:>5}/{:<2} {:>12.2} {:>12} {:>6}\n",
            r.label,
            r.max_com_excursion,
            r.max_com_excursion_at,
            r.min_points_down,
            r.contact_points,
            r.min_point_force,
            cop,
            fell
        ));
        if let (Some(w), Some(c)) = (r.window, r.cop_x_window) {
            s.push_str(&format!(
                "{:<24} CoP x over [{}, {}) s: {:.3}..{:.3} m (peak to peak {:.3})\n",
                "",
                w[0],
                w[1],
                c[0],
                c[1],
                c[1] - c[0]
            ));
        }
    }
    s
}

/// Fixtures of the figures' unit tests: a run with only the states and joints a test gives.
#[cfg(test)]
pub(crate) mod fixtures {
    use super::{RobotRun, RobotSample};
    use crate::task::TaskSeries;

    /// The state at `t` [s]: the CoM at (x, 0, 0.8), a push of `push` [N] along x, 900 N on
    /// all 8 points.
    pub fn at(t: f64, x: f64, push: f64) -> RobotSample {
        RobotSample {
            t,
            com: [x, 0.0, 0.8],
            slope_pitch: 0.0,
            slope_roll: 0.0,
            push: [push, 0.0, 0.0],
            normal_force: 900.0,
            min_point_force: 50.0,
            active: 8,
            points: 8,
            fell: false,
        }
    }

    /// A run of `truth` and of `joints` (positions of `joint_names`), nothing else.
    pub fn run(
        truth: Vec<RobotSample>,
        joint_names: &[&str],
        joints: Vec<(f64, Vec<f64>)>,
    ) -> RobotRun {
        RobotRun {
            label: "r".into(),
            truth,
            cop: vec![],
            desired_cop: vec![],
            joint_names: joint_names.iter().map(|n| n.to_string()).collect(),
            joints,
            task: TaskSeries::default(),
            contact_names: vec![],
            contact_fz: vec![],
            desired_names: vec![],
            desired_fz: vec![],
            com_target: vec![],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, x: f64, y: f64, active: usize, fz: f64) -> RobotSample {
        RobotSample {
            t,
            com: [x, y, 0.8],
            slope_pitch: 0.0,
            slope_roll: 0.0,
            push: [if (1.0..1.2).contains(&t) { 60.0 } else { 0.0 }, 0.0, 0.0],
            normal_force: 900.0,
            min_point_force: fz,
            active,
            points: 8,
            fell: false,
        }
    }

    #[test]
    fn the_summary_finds_the_largest_excursion_the_fewest_points_and_the_cop_range() {
        let run = RobotRun {
            truth: vec![
                sample(0.0, 0.1, 0.0, 8, 50.0),
                sample(1.1, 0.13, 0.04, 6, 0.0),
                sample(2.0, 0.05, 0.0, 8, 20.0),
            ],
            cop: vec![(0.0, 0.01, -0.02), (1.1, 0.09, 0.0)],
            ..fixtures::run(vec![], &[], vec![])
        };
        let s = summarise(&run, None);
        assert_eq!(s.task, None);
        assert!((s.max_com_excursion - 0.05).abs() < 1e-12);
        assert_eq!(s.max_com_excursion_at, 1.1);
        assert_eq!((s.min_points_down, s.contact_points), (6, 8));
        assert_eq!(s.min_point_force, 0.0);
        assert_eq!(s.cop_x_range, Some([0.01, 0.09]));
        assert_eq!(s.cop_y_range, Some([-0.02, 0.0]));
        assert_eq!(s.cop_x_last_second, Some([0.09, 0.09]));
        assert_eq!(
            (s.slope_settled_at, s.cop_x_after_slope_settled),
            (None, None)
        );
        assert!((s.final_com_offset[0] + 0.05).abs() < 1e-12);
        assert_eq!(run.disturbance_intervals(), vec![(1.1, 2.0)]);
    }

    #[test]
    fn the_cop_after_the_slope_settles() {
        let tilted = |t: f64, pitch: f64| RobotSample {
            slope_pitch: pitch,
            ..sample(t, 0.1, 0.0, 8, 20.0)
        };
        let run = RobotRun {
            truth: vec![
                tilted(0.0, -0.1),
                tilted(1.0, -0.05),
                tilted(2.0, 0.0),
                tilted(3.0, 0.0),
            ],
            cop: vec![
                (0.5, -0.03, 0.0),
                (1.5, 0.02, 0.0),
                (2.0, 0.025, 0.0),
                (2.5, -0.004, 0.0),
                (3.0, 0.0, 0.0),
            ],
            ..fixtures::run(vec![], &[], vec![])
        };
        let s = summarise(&run, None);
        assert_eq!(s.slope_settled_at, Some(2.0));
        assert_eq!(s.cop_x_after_slope_settled, Some([-0.004, 0.025]));
    }

    #[test]
    fn the_ankle_cop_figure_draws_one_ankle_on_the_papers_axes() {
        let run = RobotRun {
            // The sample at 25 s is outside the time axis: it does not widen the CoP axis.
            cop: vec![(1.0, -0.03, 0.0), (11.0, 0.09, 0.0), (25.0, 0.5, 0.0)],
            ..fixtures::run(
                vec![sample(0.0, 0.1, 0.0, 8, 20.0)],
                &["l_ankle_pitch", "r_ankle_pitch"],
                vec![(0.0, vec![0.3, 0.1]), (1.0, vec![0.3, -0.2])],
            )
        };
        let f = AnkleCopFigure {
            joint: "r_ankle_pitch".into(),
            sign: -1.0,
            time: (0.0, 20.0),
            marks: vec![2.0, 10.0],
            cop_limit: 0.08,
        };
        let (panels, axes) = ankle_cop_panels(std::slice::from_ref(&run), &f).unwrap();
        assert_eq!(panels[0].lines[0].points, vec![(0.0, -0.1), (1.0, 0.2)]);
        assert_eq!(axes[0].x, Some((0.0, 20.0)));
        assert_eq!(axes[0].y, None);
        assert_eq!(axes[1].limits, vec![-0.08, 0.08]);
        let (lo, hi) = axes[1].y.unwrap();
        assert!((hi - 0.09 * 1.15).abs() < 1e-12 && lo == -hi, "{lo} {hi}");
        assert!(axes.iter().all(|a| a.marks == [2.0, 10.0]));
        let missing = AnkleCopFigure {
            joint: "r_knee".into(),
            ..f
        };
        let Err(e) = ankle_cop_panels(&[run], &missing) else {
            panic!("a missing joint drew a figure")
        };
        assert!(e.contains("no joint r_knee"), "{e}");
    }

    #[test]
    fn the_yield_order_is_by_first_departure_after_the_push() {
        let run = super::fixtures::run(
            vec![sample(0.0, 0.1, 0.0, 8, 20.0)],
            &["a", "b", "c"],
            vec![
                (0.9, vec![0.5, 0.0, 0.0]),
                (1.0, vec![0.1, 0.0, 0.0]),
                (1.01, vec![0.1, 0.004, -0.006]),
                (1.02, vec![0.1, 0.02, 0.0]),
            ],
        );
        // `a` moved before the push only; `c` past 5 mrad at 10 ms, `b` at 20 ms.
        let order = yield_order(&run, 1.0, 0.005);
        let names: Vec<&str> = order.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["c", "b"]);
        assert!((order[0].1 - 0.01).abs() < 1e-12 && (order[1].1 - 0.02).abs() < 1e-12);
    }
}
