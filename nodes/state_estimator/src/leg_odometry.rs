//! Base position and velocity of a floating-base robot by leg odometry: a foot in contact
//! does not move, so the base is where the kinematic chain from that foot puts it.
//!
//! With the base orientation R and angular velocity ω known (the IMU), the kinematics at a
//! base placed at the origin with orientation R give each foot's offset r_i from the base
//! and its velocity relative to the base, ṙ_i = ω × r_i + J_q,i q̇. While a foot stays
//! in contact, p_base = p_i − r_i and v_base = −ṙ_i, averaged over the anchored feet. A
//! foot that touches down is anchored where it is (p_i = p_base + r_i) with the base as
//! the feet already anchored place it (or as predicted from its last velocity when none
//! is), so a change of support adds no error. With no foot in contact (flight, or no valid CoP) the base coasts at its last
//! velocity and every anchor is dropped; a foot landing again is anchored afresh.

use nalgebra::{DMatrix, Vector3};
use robot_model::{jacobian_times, ComputeError, Data, Model};

/// The odometry of one robot: its feet's frames and their anchors.
#[derive(Debug, Clone)]
pub struct LegOdometry {
    feet: Vec<usize>,
    anchors: Vec<Option<Vector3<f64>>>,
    /// Each foot's offset from the base in the last update (world-aligned).
    offsets: Vec<Vector3<f64>>,
    /// Which feet touched down in the last update.
    landing: Vec<bool>,
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    last_stamp: Option<u64>,
}

impl LegOdometry {
    /// Odometry over the frames `feet`, the base starting at `initial_position` at rest.
    pub fn new(feet: Vec<usize>, initial_position: Vector3<f64>) -> Self {
        Self {
            anchors: vec![None; feet.len()],
            offsets: vec![Vector3::zeros(); feet.len()],
            landing: vec![false; feet.len()],
            feet,
            position: initial_position,
            velocity: Vector3::zeros(),
            last_stamp: None,
        }
    }

    /// The base position and world-aligned linear velocity at `stamp_ns`. `data` holds
    /// [`Model::forward`] (a free-flyer model) with the base at the origin and orientation R; `v_rel`
    /// is the generalised velocity with a zero base linear velocity (`[0, Rᵀω, q̇]`);
    /// `contact[i]` says whether foot i is in contact; `jac` is a 3 x (6 + nq) workspace.
    pub fn update(
        &mut self,
        model: &Model,
        data: &Data,
        v_rel: &[f64],
        contact: &[bool],
        stamp_ns: u64,
        jac: &mut DMatrix<f64>,
    ) -> Result<(Vector3<f64>, Vector3<f64>), ComputeError> {
        let dt = self
            .last_stamp
            .map_or(0.0, |t| stamp_ns.saturating_sub(t) as f64 * 1e-9);
        self.last_stamp = Some(stamp_ns);
        let predicted = self.position + self.velocity * dt;
        // Feet anchored before this sample place the base; a foot that lands now is
        // anchored where they (or, with none, the prediction) put it, so a change of
        // support adds no error. Its own velocity counts only when no other foot does.
        let mut old = (Vector3::zeros(), Vector3::zeros(), 0usize);
        let mut new = (Vector3::zeros(), 0usize);
        let feet = self
            .feet
            .iter()
            .zip(self.anchors.iter_mut())
            .zip(self.offsets.iter_mut())
            .zip(self.landing.iter_mut());
        for (i, (((&frame, anchor), offset), landing)) in feet.enumerate() {
            *landing = false;
            if !contact.get(i).copied().unwrap_or(false) {
                *anchor = None;
                continue;
            }
            let r = model.frame_jacobian(data, frame, jac)?;
            let r_dot = jacobian_times(jac, v_rel);
            *offset = r;
            match *anchor {
                Some(anchor) => {
                    old.0 += anchor - r;
                    old.1 -= r_dot;
                    old.2 += 1;
                }
                None => {
                    *landing = true;
                    new.0 -= r_dot;
                    new.1 += 1;
                }
            }
        }
        (self.position, self.velocity) = match (old.2, new.1) {
            (0, 0) => (predicted, self.velocity),
            (0, n) => (predicted, new.0 / n as f64),
            (n, _) => (old.0 / n as f64, old.1 / n as f64),
        };
        let landed = self
            .anchors
            .iter_mut()
            .zip(&self.offsets)
            .zip(&self.landing);
        for ((anchor, offset), &landing) in landed {
            if landing {
                *anchor = Some(self.position + offset);
            }
        }
        Ok((self.position, self.velocity))
    }
}
