//! The kinematic state from one joint-state sample (and, on a floating base, the IMU and
//! the CoP estimator's contact flags): CoM, CoM velocity, contact points and their
//! Jacobians, as `balance_msgs/KinematicState`. No DDS here: `main.rs` feeds it.

use crate::leg_odometry::LegOdometry;
use crate::velocity_filter::VelocityFilter;
use balance_msgs::{
    CenterOfPressure, Header, Imu, JointState, KinematicState, Point, Quaternion, Time, Vector3,
};
use nalgebra::{DMatrix, Isometry3, Translation3, UnitQuaternion, Vector3 as V3};
use robot_model::{jacobian_times, Data, Model, Root};

/// How the floating base is estimated: the IMU's frame (on the root body), the feet that
/// anchor the odometry, and which foot each contact point belongs to.
#[derive(Debug, Clone)]
pub struct FloatingSetup {
    /// The IMU's placement in the root link's frame.
    pub imu_in_root: Isometry3<f64>,
    /// The CoP estimator's foot names, in `odometry`'s foot order.
    pub foot_names: Vec<String>,
    pub odometry: LegOdometry,
    /// For each contact point, the index of its foot in `foot_names`.
    pub contact_foot: Vec<usize>,
}

/// The estimator of one robot.
pub struct Estimator {
    pub model: Model,
    data: Data,
    contacts: Vec<usize>,
    contact_names: Vec<String>,
    /// Task points (a hand, a swinging foot: Hyon eq. 34) and their names.
    tasks: Vec<usize>,
    task_names: Vec<String>,
    q: Vec<f64>,
    v: Vec<f64>,
    jac: DMatrix<f64>,
    filter: Option<VelocityFilter>,
    ignore_unknown: bool,
    floating: Option<FloatingSetup>,
    /// The generalised velocity with the base's, and one for the odometry's frame.
    v_full: Vec<f64>,
    v_rel: Vec<f64>,
    feet_contact: Vec<bool>,
}

/// A unit quaternion from a message, normalised within 1e-3 of unit norm.
fn unit_quaternion(q: &Quaternion, what: &str) -> Result<UnitQuaternion<f64>, String> {
    let n = (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt();
    if !n.is_finite() || (n - 1.0).abs() > 1e-3 {
        return Err(format!(
            "{what} ({}, {}, {}, {}) has norm {n}: expected a unit quaternion",
            q.x, q.y, q.z, q.w
        ));
    }
    Ok(UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        q.w, q.x, q.y, q.z,
    )))
}

fn finite3(v: &Vector3, what: &str) -> Result<V3<f64>, String> {
    let out = V3::new(v.x, v.y, v.z);
    if out.iter().all(|x| x.is_finite()) {
        Ok(out)
    } else {
        Err(format!("{what} {out:?}: expected finite numbers"))
    }
}

/// Appends a matrix's entries row by row (the messages' row-major layout) to `out`,
/// without a transposed copy: each row a strided walk of the column-major storage (a
/// flattened iterator of indexed reads took 15 % of an estimate).
fn push_rows(m: &DMatrix<f64>, out: &mut Vec<f64>) {
    out.reserve(m.len());
    for r in 0..m.nrows() {
        out.extend(m.row(r).iter().copied());
    }
}

impl Estimator {
    /// An estimator of `model` publishing the frames `contacts` (named `contact_names`);
    /// `floating` for a floating base.
    pub fn new(
        model: Model,
        contacts: Vec<usize>,
        contact_names: Vec<String>,
        filter: Option<VelocityFilter>,
        ignore_unknown: bool,
        floating: Option<FloatingSetup>,
    ) -> Self {
        let model = model.with_root(if floating.is_some() {
            Root::FreeFlyer
        } else {
            Root::Fixed
        });
        let n = model.nq();
        let nv = model.nv();
        let feet = floating.as_ref().map_or(0, |f| f.foot_names.len());
        Self {
            data: Data::new(&model),
            contacts,
            contact_names,
            tasks: Vec::new(),
            task_names: Vec::new(),
            q: vec![0.0; n],
            v: vec![0.0; n],
            jac: DMatrix::zeros(3, nv),
            filter,
            ignore_unknown,
            floating,
            v_full: vec![0.0; nv],
            v_rel: vec![0.0; nv],
            feet_contact: vec![false; feet],
            model,
        }
    }

    /// Also publishes the frames `tasks` (named `names`) as task points: position,
    /// velocity and Jacobian, for a reaching or force task (Hyon eqs. 33-34).
    pub fn with_tasks(mut self, tasks: Vec<usize>, names: Vec<String>) -> Self {
        self.tasks = tasks;
        self.task_names = names;
        self
    }

    /// The kinematics of the last estimate (forward kinematics at its joint values and
    /// base): what the robot's `/tf` is made from.
    pub fn data(&self) -> &Data {
        &self.data
    }

    /// True on a floating base (which needs the IMU and the contact flags).
    pub fn is_floating(&self) -> bool {
        self.floating.is_some()
    }

    /// Takes the joint positions and velocities of `msg` in model order (filtered if so
    /// configured). Unknown, missing or non-finite joints are an error naming them.
    fn joints(&mut self, msg: &JointState) -> Result<(), String> {
        let n = self.model.nq();
        if msg.position.len() != msg.name.len()
            || (!msg.velocity.is_empty() && msg.velocity.len() != msg.name.len())
        {
            return Err(format!(
                "joint_states has {} names, {} positions, {} velocities: expected equal lengths",
                msg.name.len(),
                msg.position.len(),
                msg.velocity.len()
            ));
        }
        let mut seen = vec![false; n];
        for (i, (name, &q)) in msg.name.iter().zip(&msg.position).enumerate() {
            let Ok(j) = self.model.joint_index(name) else {
                if self.ignore_unknown {
                    continue;
                }
                return Err(format!(
                    "joint `{name}` is not in the model `{}` (joints: {:?})",
                    self.model.name, self.model.joint_names
                ));
            };
            let v = msg.velocity.get(i).copied().unwrap_or(0.0);
            if !q.is_finite() || !v.is_finite() {
                return Err(format!(
                    "joint `{name}`: position {q}, velocity {v}: expected finite numbers"
                ));
            }
            // j < nq: the model named it.
            if let (Some(qj), Some(vj), Some(sj)) =
                (self.q.get_mut(j), self.v.get_mut(j), seen.get_mut(j))
            {
                (*qj, *vj, *sj) = (q, v, true);
            }
        }
        if let Some((name, _)) = self.model.joint_names.iter().zip(&seen).find(|(_, s)| !**s) {
            return Err(format!(
                "joint `{name}` of the model is missing from joint_states"
            ));
        }
        if let Some(f) = &mut self.filter {
            let v = f.update(msg.header.stamp.nanos(), &self.q);
            self.v.copy_from_slice(v);
        }
        Ok(())
    }

    /// The kinematic state of a fixed-base model from `msg`.
    pub fn estimate(&mut self, msg: &JointState, frame_id: &str) -> Result<KinematicState, String> {
        if self.floating.is_some() {
            return Err("a floating-base model needs the IMU and the contact flags".into());
        }
        self.joints(msg)?;
        let base = (Isometry3::identity(), V3::zeros(), V3::zeros());
        self.model
            .forward(&mut self.data, &base.0, &self.q)
            .map_err(|e| e.to_string())?;
        self.v_full.copy_from_slice(&self.v);
        self.state(&msg.header.stamp, frame_id, base)
    }

    /// The kinematic state of a floating-base model from the joints `msg`, the base
    /// orientation and rate of `imu` and the feet's contact flags of `cop`.
    pub fn estimate_floating(
        &mut self,
        msg: &JointState,
        imu: &Imu,
        cop: &CenterOfPressure,
        frame_id: &str,
    ) -> Result<KinematicState, String> {
        let Some(fl) = &self.floating else {
            return Err("a fixed-base model takes no IMU".into());
        };
        if imu.orientation_covariance[0] == -1.0 {
            return Err("imu has no orientation (orientation_covariance[0] = -1): the base orientation must come from the IMU".into());
        }
        let r_imu = unit_quaternion(&imu.orientation, "imu orientation")?;
        let w_imu = finite3(&imu.angular_velocity, "imu angular_velocity")?;
        // A foot the CoP does not name is an error; an invalid CoP (no contact, a bad
        // cell) leaves every foot out of contact: the base coasts.
        for (name, contact) in fl.foot_names.iter().zip(self.feet_contact.iter_mut()) {
            let k = cop
                .foot_names
                .iter()
                .position(|f| f == name)
                .ok_or_else(|| {
                    format!(
                        "cop has no foot `{name}` (feet: {:?}): expected the feet of feet.names",
                        cop.foot_names
                    )
                })?;
            *contact = cop.valid && cop.foot_contact.get(k).copied().unwrap_or(false);
        }
        let imu_in_root = fl.imu_in_root.rotation;
        self.joints(msg)?;
        let rotation = r_imu * imu_in_root.inverse();
        let omega = r_imu * w_imu;
        let local_omega = rotation.inverse() * omega;
        // [0, Rᵀω, q̇]: v_rel is 6 + nq long, as the model's velocities.
        let base_rel = [0.0, 0.0, 0.0, local_omega.x, local_omega.y, local_omega.z];
        for (o, x) in self.v_rel.iter_mut().zip(base_rel.iter().chain(&self.v)) {
            *o = *x;
        }
        let at_origin = Isometry3::from_parts(Translation3::identity(), rotation);
        self.model
            .forward(&mut self.data, &at_origin, &self.q)
            .map_err(|e| e.to_string())?;
        let odometry = match self.floating.as_mut() {
            Some(fl) => &mut fl.odometry,
            None => return Err("a fixed-base model takes no IMU".into()),
        };
        let (position, velocity) = odometry
            .update(
                &self.model,
                &self.data,
                &self.v_rel,
                &self.feet_contact,
                msg.header.stamp.nanos(),
                &mut self.jac,
            )
            .map_err(|e| e.to_string())?;
        let base = Isometry3::from_parts(Translation3::from(position), rotation);
        self.model
            .forward(&mut self.data, &base, &self.q)
            .map_err(|e| e.to_string())?;
        let local_v = rotation.inverse() * velocity;
        for (o, x) in self
            .v_full
            .iter_mut()
            .zip(local_v.iter().chain(self.v_rel.iter().skip(3)))
        {
            *o = *x;
        }
        self.state(&msg.header.stamp, frame_id, (base, velocity, omega))
    }

    /// The message from `data` (forward kinematics done) and `v_full`; `base` is the
    /// base pose and its world-aligned linear and angular velocity.
    fn state(
        &mut self,
        stamp: &Time,
        frame_id: &str,
        base: (Isometry3<f64>, V3<f64>, V3<f64>),
    ) -> Result<KinematicState, String> {
        let floating = self.floating.is_some();
        let nv = self.v_full.len();
        self.model
            .com_jacobian(&self.data, &mut self.jac)
            .map_err(|e| e.to_string())?;
        let com_velocity = jacobian_times(&self.jac, &self.v_full);
        let mut com_jacobian = Vec::new();
        push_rows(&self.jac, &mut com_jacobian);
        let mut contact_positions = Vec::with_capacity(self.contacts.len());
        let mut contact_jacobians = Vec::with_capacity(3 * nv * self.contacts.len());
        for &f in &self.contacts {
            let pos = self
                .model
                .frame_jacobian(&self.data, f, &mut self.jac)
                .map_err(|e| e.to_string())?;
            contact_positions.push(Point::from(&pos));
            push_rows(&self.jac, &mut contact_jacobians);
        }
        let mut task_positions = Vec::with_capacity(self.tasks.len());
        let mut task_velocities = Vec::with_capacity(self.tasks.len());
        let mut task_jacobians = Vec::with_capacity(3 * nv * self.tasks.len());
        for &f in &self.tasks {
            let pos = self
                .model
                .frame_jacobian(&self.data, f, &mut self.jac)
                .map_err(|e| e.to_string())?;
            task_positions.push(Point::from(&pos));
            task_velocities.push(Vector3::from(&jacobian_times(&self.jac, &self.v_full)));
            push_rows(&self.jac, &mut task_jacobians);
        }
        let contact_active = match &self.floating {
            Some(fl) => fl
                .contact_foot
                .iter()
                .map(|&i| self.feet_contact.get(i).copied().unwrap_or(false))
                .collect(),
            None => vec![true; self.contacts.len()],
        };
        let (pose, v_base, w_base) = base;
        let r = pose.rotation;
        Ok(KinematicState {
            header: Header {
                stamp: stamp.clone(),
                frame_id: frame_id.to_string(),
            },
            floating_base: floating,
            base_position: Point::from(&pose.translation.vector),
            base_orientation: Quaternion::from(&r),
            base_linear_velocity: Vector3::from(&v_base),
            base_angular_velocity: Vector3::from(&w_base),
            com: Point::from(&self.data.com),
            com_velocity: Vector3::from(&com_velocity),
            joint_names: self.model.joint_names.clone(),
            joint_positions: self.q.clone(),
            joint_velocities: self.v.clone(),
            jacobian_columns: nv as u32,
            com_jacobian,
            contact_names: self.contact_names.clone(),
            contact_active,
            contact_positions,
            contact_jacobians,
            task_names: self.task_names.clone(),
            task_positions,
            task_velocities,
            task_jacobians,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GIFU: &str = include_str!("../../../urdf/gifu_biped.urdf");

    fn floating() -> Estimator {
        let model = Model::from_str(GIFU).unwrap();
        let feet = vec![
            model.frame_index("l_foot").unwrap(),
            model.frame_index("r_foot").unwrap(),
        ];
        let contacts = vec![model.frame_index("l_cell_toe_left").unwrap()];
        let setup = FloatingSetup {
            imu_in_root: Isometry3::identity(),
            foot_names: vec!["left".into(), "right".into()],
            odometry: LegOdometry::new(feet, V3::new(0.0, 0.0, 0.15)),
            contact_foot: vec![0],
        };
        Estimator::new(
            model,
            contacts,
            vec!["toe".into()],
            None,
            false,
            Some(setup),
        )
    }

    fn inputs(e: &Estimator) -> (JointState, Imu, CenterOfPressure) {
        let joints = JointState {
            name: e.model.joint_names.clone(),
            position: vec![0.0; e.model.nq()],
            ..Default::default()
        };
        let imu = Imu {
            orientation: Quaternion {
                w: 1.0,
                ..Default::default()
            },
            ..Default::default()
        };
        let cop = CenterOfPressure {
            valid: true,
            foot_names: vec!["left".into(), "right".into()],
            foot_contact: vec![true, false],
            ..Default::default()
        };
        (joints, imu, cop)
    }

    #[test]
    fn standing_on_the_left_foot_keeps_the_base_where_it_started() {
        let mut e = floating();
        let (j, i, c) = inputs(&e);
        for _ in 0..3 {
            let k = e.estimate_floating(&j, &i, &c, "world").unwrap();
            assert!((k.base_position.z - 0.15).abs() < 1e-15);
            // The base's 6 and one per joint (the Gifu biped's 6).
            assert_eq!(k.jacobian_columns, 12);
            assert_eq!(k.contact_active, vec![true]);
        }
    }

    #[test]
    fn bad_imu_and_cop_are_rejected_naming_the_problem() {
        let mut e = floating();
        let (j, i, c) = inputs(&e);
        let mut bad = i.clone();
        bad.orientation.w = 2.0;
        let err = e.estimate_floating(&j, &bad, &c, "world").unwrap_err();
        assert!(
            err.contains("imu orientation") && err.contains("unit quaternion"),
            "{err}"
        );
        let mut bad = i.clone();
        bad.angular_velocity.y = f64::NAN;
        let err = e.estimate_floating(&j, &bad, &c, "world").unwrap_err();
        assert!(err.contains("imu angular_velocity"), "{err}");
        let mut bad = i.clone();
        bad.orientation_covariance[0] = -1.0;
        let err = e.estimate_floating(&j, &bad, &c, "world").unwrap_err();
        assert!(err.contains("no orientation"), "{err}");
        let mut bad = c.clone();
        bad.foot_names = vec!["front".into(), "right".into()];
        let err = e.estimate_floating(&j, &i, &bad, "world").unwrap_err();
        assert!(err.contains("no foot `left`"), "{err}");
        assert!(
            e.estimate(&j, "world").is_err(),
            "a floating model needs the IMU"
        );
    }
}
