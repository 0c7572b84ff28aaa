//! `full_body.reach.*`: a reaching or force task for one task point of `kinematic_state`
//! (a hand, a swinging foot; Hyon 2007 Sec. III-B). The point's target starts where the
//! point is at the first sample, relative to the CoM target (or, with `world`, in the
//! world frame, as the paper gives the leg reach of Figs. 7–8) and moves by `offset` along
//! a raised cosine, by `sine` along a sine and by `lift` along an eased rise; eq. 33's PD
//! force on it relative to the CoM, plus a known force the point exerts while it lasts,
//! becomes joint torques by eq. 34. The known force (not the PD part, which only moves the
//! arm and is internal) relieves the desired GAF before the CoP is placed (eq. 35), when
//! `compensate` is on.

use crate::params::ControllerParams;
use balance_core::controller::TaskInput;
use balance_core::hyon::motion::{Ease, RaisedCosine, Sine};
use balance_msgs::KinematicState;
use nalgebra::Vector3;

/// The task as configured, anchored at the first sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Reach {
    /// The point's index in `task_names`.
    index: usize,
    /// Where the target starts [m]: relative to the CoM target, or in the world frame
    /// when `world`.
    start: Vector3<f64>,
    world: bool,
    shape: RaisedCosine,
    offset: Vector3<f64>,
    sine: (Sine, Vector3<f64>),
    lift: (Ease, Vector3<f64>),
    kp: f64,
    kd: f64,
    force: Vector3<f64>,
    force_window: (f64, f64),
    compensate: bool,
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
        let frame = &p.full_body.reach.frame;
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
        let r = &p.full_body.reach;
        Ok(Some(Self {
            index,
            start: if r.world {
                position
            } else {
                position - com_target
            },
            world: r.world,
            shape: RaisedCosine {
                frequency: r.frequency,
                start: r.start,
                cycles: r.cycles,
            },
            offset: xyz(&r.offset, "full_body.reach.offset")?,
            sine: (
                Sine {
                    frequency: r.frequency,
                    start: r.start,
                    cycles: r.cycles,
                },
                xyz(&r.sine, "full_body.reach.sine")?,
            ),
            lift: (
                Ease {
                    start: r.lift_start,
                    duration: r.lift_duration,
                },
                xyz(&r.lift, "full_body.reach.lift")?,
            ),
            kp: p.full_body.reach.kp,
            kd: p.full_body.reach.kd,
            force: xyz(&p.full_body.reach.force, "full_body.reach.force")?,
            force_window: (
                p.full_body.reach.force_start,
                p.full_body.reach.force_start + p.full_body.reach.force_duration,
            ),
            compensate: p.full_body.reach.compensate,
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
        // The point was found at the first sample; a later sample may list fewer.
        let rows = k
            .task_jacobians
            .get(self.index * per..(self.index + 1) * per)
            .ok_or_else(|| {
                format!(
                    "kinematic_state has {n} task points: the task's point {} is gone",
                    self.index
                )
            })?;
        if rows.iter().all(|x| x.is_finite()) {
            Ok(rows)
        } else {
            Err("kinematic_state has a non-finite task Jacobian".into())
        }
    }

    /// The task of the cycle at stamp time `t` for the point in `k`, checked: where the
    /// point is, its Jacobian rows, its target relative to the CoM, and the known force
    /// while its window lasts. The law turns it into eq. 33's force.
    pub fn task(&self, k: &KinematicState, t: f64) -> Result<TaskInput, String> {
        let jacobian = self.jacobian(k)?.to_vec();
        let (p, v) = match (
            k.task_positions.get(self.index),
            k.task_velocities.get(self.index),
        ) {
            (Some(p), Some(v)) => (p, v),
            _ => return Err("kinematic_state: the task point has no position or velocity".into()),
        };
        let position = Vector3::new(p.x, p.y, p.z);
        let velocity = Vector3::new(v.x, v.y, v.z);
        if !position
            .iter()
            .chain(velocity.iter())
            .all(|x| x.is_finite())
        {
            return Err("kinematic_state has a non-finite task point".into());
        }
        let known_force = if (self.force_window.0..self.force_window.1).contains(&t) {
            self.force
        } else {
            Vector3::zeros()
        };
        let (s, ds) = self.shape.at(t);
        let (sine, dsine) = self.sine.0.at(t);
        let (lift, dlift) = self.lift.0.at(t);
        let mut target = self.start + self.offset * s + self.sine.1 * sine + self.lift.1 * lift;
        let mut target_velocity = self.offset * ds + self.sine.1 * dsine + self.lift.1 * dlift;
        if self.world {
            // Eq. 33 acts on the point relative to the CoM.
            let (c, v) = (&k.com, &k.com_velocity);
            let (com, com_velocity) = (Vector3::new(c.x, c.y, c.z), Vector3::new(v.x, v.y, v.z));
            if !com.iter().chain(com_velocity.iter()).all(|x| x.is_finite()) {
                return Err("kinematic_state has a non-finite CoM or CoM velocity".into());
            }
            target -= com;
            target_velocity -= com_velocity;
        }
        Ok(TaskInput {
            position,
            velocity,
            jacobian,
            target,
            target_velocity,
            kp: self.kp,
            kd: self.kd,
            known_force,
            compensate: self.compensate,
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
        let mut p = ControllerParams::default();
        p.full_body.reach.frame = "l_hand".into();
        p.full_body.reach.force = vec![30.0, 0.0, 0.0];
        p.full_body.reach.force_start = 1.0;
        p.full_body.reach.force_duration = 2.0;
        p
    }

    #[test]
    fn an_unknown_frame_is_an_error_naming_the_task_points() {
        let mut p = params();
        p.full_body.reach.frame = "r_hand".into();
        let e = Reach::of(&p, &state(0.3), &Vector3::new(0.0, 0.0, 1.0)).unwrap_err();
        assert!(e.contains("`r_hand`") && e.contains("l_hand"), "{e}");
        let none = ControllerParams::default();
        assert_eq!(Reach::of(&none, &state(0.3), &Vector3::zeros()), Ok(None));
    }

    #[test]
    fn the_known_force_acts_only_in_its_window_and_the_target_starts_at_the_point() {
        let com = Vector3::new(0.0, 0.0, 1.0);
        let r = Reach::of(&params(), &state(0.3), &com).unwrap().unwrap();
        // Held where it started (offset zero); the known force only from 1 s to 3 s.
        let before = r.task(&state(0.3), 0.5).unwrap();
        assert_eq!(before.known_force, Vector3::zeros());
        assert!((before.target - Vector3::new(0.3, 0.2, 0.1)).norm() < 1e-12);
        assert!(before.compensate);
        let during = r.task(&state(0.29), 2.0).unwrap();
        assert_eq!(during.known_force, Vector3::new(30.0, 0.0, 0.0));
        assert_eq!(during.target, before.target);
        assert_eq!(during.position.x, 0.29);
        assert_eq!(during.jacobian, vec![0.1, 0.0, 0.0]);
        assert_eq!(
            r.task(&state(0.3), 3.0).unwrap().known_force,
            Vector3::zeros()
        );
    }

    #[test]
    fn a_world_target_lifts_then_swings_and_is_handed_on_relative_to_the_measured_com() {
        let mut p = params();
        p.full_body.reach.world = true;
        p.full_body.reach.lift = vec![0.0, 0.0, 0.08];
        p.full_body.reach.lift_start = 1.0;
        p.full_body.reach.lift_duration = 1.0;
        p.full_body.reach.sine = vec![0.1, 0.0, 0.0];
        p.full_body.reach.frequency = 0.25;
        p.full_body.reach.start = 2.0;
        p.full_body.reach.cycles = 1.0;
        // The CoM target does not enter a world target.
        let r = Reach::of(&p, &state(0.3), &Vector3::new(5.0, 5.0, 5.0))
            .unwrap()
            .unwrap();
        let mut k = state(0.3);
        k.com = Point {
            x: 0.02,
            y: -0.01,
            z: 0.9,
        };
        k.com_velocity = V3 {
            x: 0.1,
            y: 0.0,
            z: 0.0,
        };
        let com = Vector3::new(0.02, -0.01, 0.9);
        let at = |t: f64| r.task(&k, t).unwrap();
        // Before the lift: where the point was, relative to the CoM now.
        assert!((at(0.5).target - (Vector3::new(0.3, 0.2, 1.1) - com)).norm() < 1e-12);
        assert!((at(0.5).target_velocity - Vector3::new(-0.1, 0.0, 0.0)).norm() < 1e-12);
        // Lifted and held; a quarter of the sine's period later, at its top.
        let lifted = Vector3::new(0.3, 0.2, 1.18) - com;
        assert!((at(2.0).target - lifted).norm() < 1e-12);
        assert!((at(3.0).target - (lifted + Vector3::new(0.1, 0.0, 0.0))).norm() < 1e-12);
        k.com.x = f64::NAN;
        assert!(r.task(&k, 3.0).unwrap_err().contains("CoM"));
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
        // A later sample without the task point (it indexed past the end before).
        let gone = KinematicState {
            task_names: vec![],
            task_positions: vec![],
            task_velocities: vec![],
            task_jacobians: vec![],
            ..state(0.3)
        };
        let r = Reach { index: 1, ..r };
        let e = r.jacobian(&gone).unwrap_err();
        assert!(e.contains("is gone"), "{e}");
    }
}
