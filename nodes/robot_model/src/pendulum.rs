//! The robot as the inverted pendulum of Ito 2017 (Fig. 2): the bodies above a pivot
//! joint (a biped's two ankle pitches, its root being the trunk) taken as one rigid body
//! turning about the pivot's axis. Its mass M, the distance L of its CoM from the axis and
//! its moment of inertia I about the axis are what the ankle law's gravity compensation
//! (eq. 2) and the gain design and stability analysis (eqs. 13-15, 25) need.

use crate::{Data, Model, ModelError};
use nalgebra::{Point3, Vector3};

/// M, L and I of the body above the pivots, at one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pendulum {
    /// M [kg].
    pub mass: f64,
    /// L: the CoM's distance from the pivot axis [m].
    pub com_distance: f64,
    /// I about the pivot axis [kg m²].
    pub inertia: f64,
    /// The CoM in the world [m].
    pub com: Vector3<f64>,
}

impl Model {
    /// The bodies outside the subtrees of the joints `pivots` as one rigid body turning
    /// about the first pivot's world axis, at the configuration `data` was computed for
    /// ([`Model::forward`]). Every pivot must turn about
    /// the same line (a biped's two ankle pitches at q = 0): a pivot elsewhere is an
    /// error, as is an unknown or fixed joint.
    pub fn pendulum(&self, data: &Data, pivots: &[&str]) -> Result<Pendulum, ModelError> {
        let body_of = |name: &str| {
            self.bodies
                .iter()
                .position(|b| b.joint_name == name)
                .ok_or_else(|| ModelError::UnknownJoint(name.to_string()))
        };
        let pivot_bodies = pivots
            .iter()
            .map(|n| body_of(n))
            .collect::<Result<Vec<_>, _>>()?;
        let pivot = |joint: &str, why: String| ModelError::Pivot {
            joint: joint.to_string(),
            why,
        };
        let first = *pivot_bodies
            .first()
            .ok_or_else(|| pivot("", "no pivot joint given".into()))?;
        let (p, u) = (data.joint_origins[first], data.joint_axes[first]);
        if u.norm() == 0.0 {
            return Err(pivot(pivots[0], "a fixed joint has no axis".into()));
        }
        let u = u.normalize();
        for (&b, name) in pivot_bodies.iter().zip(pivots) {
            let (o, a) = (data.joint_origins[b], data.joint_axes[b]);
            let off_line = (o - p).cross(&u).norm();
            if a.norm() == 0.0 || a.normalize().cross(&u).norm() > 1e-9 || off_line > 1e-9 {
                return Err(pivot(
                    name,
                    format!(
                        "its axis (through {o:?} along {a:?}) is not the line of `{}` (through {p:?} along {u:?}); the pivots must share one axis",
                        pivots[0]
                    ),
                ));
            }
        }
        let below = |mut i: usize| loop {
            if pivot_bodies.contains(&i) {
                return true;
            }
            match self.bodies[i].parent {
                Some(k) => i = k,
                None => return false,
            }
        };
        let (mut mass, mut moment, mut inertia) = (0.0, Vector3::zeros(), 0.0);
        for (i, body) in self.bodies.iter().enumerate() {
            if below(i) {
                continue;
            }
            let pose = data.placements[i];
            let c = (pose * Point3::from(body.com)).coords;
            let r = pose.rotation.to_rotation_matrix();
            let i_world = r.matrix() * body.inertia * r.matrix().transpose();
            let arm = (c - p).cross(&u).norm();
            mass += body.mass;
            moment += body.mass * c;
            inertia += u.dot(&(i_world * u)) + body.mass * arm * arm;
        }
        if mass <= 0.0 {
            return Err(pivot(
                pivots[0],
                "no body with mass is above the pivots".into(),
            ));
        }
        let com = moment / mass;
        Ok(Pendulum {
            mass,
            com_distance: (com - p).cross(&u).norm(),
            inertia,
            com,
        })
    }
}
