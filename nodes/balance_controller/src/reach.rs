//! `full_body.reach.*`: a reaching or force task for one task point of `kinematic_state`
//! (a hand, a swinging foot; Hyon 2007 Sec. III-B). The point's target, relative to the
//! CoM, starts where the point is at the first sample (relative to the CoM target) and
//! moves by `offset` along a raised cosine; eq. 33's PD force, plus a known force the point
//! exerts while it lasts, becomes joint torques by eq. 34. The known force (not the PD
//! part, which only moves the arm and is internal) relieves the desired GAF before the
//! CoP is placed (eq. 35), when `compensate` is on.

use crate::params::ControllerParams;
use balance_core::hyon::motion::RaisedCosine;
use balance_core::hyon::reaching::{task_force, TaskPoint};
use balance_msgs::KinematicState;
use nalgebra::Vector3;

/// The task as configured, anchored at the first sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Reach {
    /// The point's index in `task_names`.
    index: usize,
    /// Where the target starts, relative to the CoM target [m].
    start: Vector3<f64>,
    shape: RaisedCosine,
    offset: Vector3<f64>,
    kp: f64,
    kd: f64,
    force: Vector3<f64>,
    force_window: (f64, f64),
    compensate: bool,
}

/// One cycle of the task: the force the point applies (eq. 33 plus the known force), the
/// part of it the GAF is relieved of (eq. 35) and the point's target in the world.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachCycle {
    pub force: Vector3<f64>,
    pub relieved: Vector3<f64>,
    pub target: Vector3<f64>,
    pub position: Vector3<f64>,
}

fn xyz(v: &[f64], what: &str) -> Result<Vector3<f64>, String> {
    match v {
        [] => Ok(Vector3::zeros()),
        [x, y, z] => Ok(Vector3::new(*x, *y, *z)),
        _ => Err(format!(
            "{what} has {} values: expected x y z or nothing",
            v.len()
        )),
    }
}

impl Reach {
    /// The task of `p` for `k`'s robot, anchored at `k` with the CoM target `com_target`;
    /// None without `full_body.reach.frame`. A frame `k` does not carry is an error naming
    /// the ones it does.
    pub fn of(
        p: &ControllerParams,
        k: &KinematicState,
        com_target: &Vector3<f64>,
    ) -> Result<Option<Self>, String> {
        let frame = &p.full_body__reach__frame;
        if frame.is_empty() {
            return Ok(None);
        }
        let index = k.task_names.iter().position(|n| n == frame).ok_or_else(|| {
            format!(
                "full_body.reach.frame `{frame}` is not a task point of kinematic_state (task_names: {:?}; the state estimator's task_frames)",
                k.task_names
            )
        })?;
        let position = k
            .task_positions
            .get(index)
            .map(|p| Vector3::new(p.x, p.y, p.z))
            .filter(|p| p.iter().all(|x| x.is_finite()))
            .ok_or_else(|| {
                format!("kinematic_state: no finite position for task point `{frame}`")
            })?;
        Ok(Some(Self {
            index,
            start: position - com_target,
            shape: RaisedCosine {
                frequency: p.full_body__reach__frequency,
                start: p.full_body__reach__start,
                cycles: p.full_body__reach__cycles,
            },
            offset: xyz(&p.full_body__reach__offset, "full_body.reach.offset")?,
            kp: p.full_body__reach__kp,
            kd: p.full_body__reach__kd,
            force: xyz(&p.full_body__reach__force, "full_body.reach.force")?,
            force_window: (
                p.full_body__reach__force_start,
                p.full_body__reach__force_start + p.full_body__reach__force_duration,
            ),
            compensate: p.full_body__reach__compensate,
        }))
    }

    /// The point's Jacobian rows in `k` (3 x columns), checked.
    pub fn jacobian<'a>(&self, k: &'a KinematicState) -> Result<&'a [f64], String> {
        let per = 3 * k.jacobian_columns as usize;
        let n = k.task_names.len();
        if k.task_positions.len() != n
            || k.task_velocities.len() != n
            || k.task_jacobians.len() != per * n
        {
            return Err(format!(
                "kinematic_state: {n} task names, {} positions, {} velocities, {} Jacobian entries: expected one position, velocity and 3 x {} Jacobian per name",
                k.task_positions.len(),
                k.task_velocities.len(),
                k.task_jacobians.len(),
                k.jacobian_columns
            ));
        }
        let rows = &k.task_jacobians[self.index * per..(self.index + 1) * per];
        if rows.iter().all(|x| x.is_finite()) {
            Ok(rows)
        } else {
            Err("kinematic_state has a non-finite task Jacobian".into())
        }
    }

    /// Eq. 33 at stamp time `t` for the point in `k` (checked by [`Self::jacobian`] first).
    pub fn cycle(
        &self,
        k: &KinematicState,
        t: f64,
        com: &Vector3<f64>,
        com_velocity: &Vector3<f64>,
    ) -> Result<ReachCycle, String> {
        let (p, v) = (
            &k.task_positions[self.index],
            &k.task_velocities[self.index],
        );
        let position = Vector3::new(p.x, p.y, p.z);
        let velocity = Vector3::new(v.x, v.y, v.z);
        if !position
            .iter()
            .chain(velocity.iter())
            .all(|x| x.is_finite())
        {
            return Err("kinematic_state has a non-finite task point".into());
        }
        let (s, ds) = self.shape.at(t);
        let point = TaskPoint {
            position,
            velocity,
            jacobian: &[],
            target: self.start + self.offset * s,
            target_velocity: self.offset * ds,
        };
        let known = if (self.force_window.0..self.force_window.1).contains(&t) {
            self.force
        } else {
            Vector3::zeros()
        };
        Ok(ReachCycle {
            force: task_force(&point, com, com_velocity, self.kp, self.kd) + known,
            relieved: if self.compensate {
                known
            } else {
                Vector3::zeros()
            },
            target: com + point.target,
            position,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use balance_msgs::{Point, Vector3 as V3};

    fn state(hand_x: f64) -> KinematicState {
        KinematicState {
            jacobian_columns: 1,
            com: Point {
                x: 0.0,
                y: 0.0,
                z: 1.0,
            },
            task_names: vec!["l_hand".into()],
            task_positions: vec![Point {
                x: hand_x,
                y: 0.2,
                z: 1.1,
            }],
            task_velocities: vec![V3 {
                x: 0.0,
                y: 0.0,
                z: 0.0,
            }],
            task_jacobians: vec![0.1, 0.0, 0.0],
            ..Default::default()
        }
    }

    fn params() -> ControllerParams {
        ControllerParams {
            full_body__reach__frame: "l_hand".into(),
            full_body__reach__force: vec![30.0, 0.0, 0.0],
            full_body__reach__force_start: 1.0,
            full_body__reach__force_duration: 2.0,
            ..Default::default()
        }
    }

    #[test]
    fn an_unknown_frame_is_an_error_naming_the_task_points() {
        let p = ControllerParams {
            full_body__reach__frame: "r_hand".into(),
            ..params()
        };
        let e = Reach::of(&p, &state(0.3), &Vector3::new(0.0, 0.0, 1.0)).unwrap_err();
        assert!(e.contains("`r_hand`") && e.contains("l_hand"), "{e}");
        let none = ControllerParams::default();
        assert_eq!(Reach::of(&none, &state(0.3), &Vector3::zeros()), Ok(None));
    }

    #[test]
    fn the_known_force_acts_and_relieves_the_gaf_only_in_its_window() {
        let com = Vector3::new(0.0, 0.0, 1.0);
        let r = Reach::of(&params(), &state(0.3), &com).unwrap().unwrap();
        // Held where it started: no PD force; the known force only from 1 s to 3 s.
        let before = r.cycle(&state(0.3), 0.5, &com, &Vector3::zeros()).unwrap();
        assert_eq!(before.force, Vector3::zeros());
        assert_eq!(before.relieved, Vector3::zeros());
        let during = r.cycle(&state(0.3), 2.0, &com, &Vector3::zeros()).unwrap();
        assert_eq!(during.force, Vector3::new(30.0, 0.0, 0.0));
        assert_eq!(during.relieved, Vector3::new(30.0, 0.0, 0.0));
        // 1 cm behind its target: the PD adds K_PF x 0.01, never relieved (internal).
        let moved = r.cycle(&state(0.29), 2.0, &com, &Vector3::zeros()).unwrap();
        assert!(
            (moved.force.x - (30.0 + 2000.0 * 0.01)).abs() < 1e-9,
            "{moved:?}"
        );
        assert_eq!(moved.relieved, Vector3::new(30.0, 0.0, 0.0));
        let off = Reach::of(
            &ControllerParams {
                full_body__reach__compensate: false,
                ..params()
            },
            &state(0.3),
            &com,
        )
        .unwrap()
        .unwrap();
        let c = off
            .cycle(&state(0.3), 2.0, &com, &Vector3::zeros())
            .unwrap();
        assert_eq!((c.force.x, c.relieved), (30.0, Vector3::zeros()));
    }

    #[test]
    fn a_task_jacobian_of_the_wrong_length_is_an_error() {
        let com = Vector3::new(0.0, 0.0, 1.0);
        let r = Reach::of(&params(), &state(0.3), &com).unwrap().unwrap();
        assert_eq!(r.jacobian(&state(0.3)).unwrap(), &[0.1, 0.0, 0.0]);
        let mut bad = state(0.3);
        bad.task_jacobians.pop();
        let e = r.jacobian(&bad).unwrap_err();
        assert!(e.contains("2 Jacobian entries"), "{e}");
    }
}
