//! A compliant unilateral contact between a point of the robot and the ground, as in
//! SD/FAST ground models (Hyon 2007 Sec. IV used one): a spring–damper normal force that
//! never pulls, and Coulomb friction with stick and slip by a tangential spring–damper to
//! an anchor on the ground. While |f_t| ≤ μ f_n the anchor stays (stick: the point can
//! only move elastically); beyond it the force is limited to μ f_n and the anchor is
//! dragged along (slip). The anchor lives in the board's coordinates, so it moves with a
//! tilting board.

use crate::ground::Ground;
use nalgebra::Vector3;

/// Contact stiffness, damping and friction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactParams {
    /// Normal stiffness [N/m] and damping [N s/m].
    pub k_normal: f64,
    pub c_normal: f64,
    /// Tangential (stick) stiffness [N/m] and damping [N s/m].
    pub k_tangent: f64,
    pub c_tangent: f64,
    /// Coulomb friction coefficient.
    pub mu: f64,
}

impl ContactParams {
    /// Checks that every number is finite and non-negative, stiffnesses positive.
    pub fn check(&self) -> Result<(), String> {
        let all = [
            self.k_normal,
            self.c_normal,
            self.k_tangent,
            self.c_tangent,
            self.mu,
        ];
        if all.iter().any(|x| !x.is_finite() || *x < 0.0)
            || self.k_normal <= 0.0
            || self.k_tangent <= 0.0
        {
            return Err(format!(
                "contact parameters {self:?}: expected finite, non-negative numbers and positive stiffnesses"
            ));
        }
        Ok(())
    }
}

/// What one contact point does at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactForce {
    /// The force the ground exerts on the point (world frame) [N].
    pub force: Vector3<f64>,
    /// Its component along the ground normal [N] (what a load cell under the point reads).
    pub normal: f64,
    pub in_contact: bool,
    pub sliding: bool,
}

/// One contact point's memory: its anchor on the board while it touches.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactPoint {
    anchor: Option<Vector3<f64>>,
}

impl ContactPoint {
    /// The ground's force on the point at world position `p` moving at `v`, at time `t`,
    /// updating the anchor (stick or slip).
    pub fn force(
        &mut self,
        p: &Vector3<f64>,
        v: &Vector3<f64>,
        ground: &Ground,
        t: f64,
        c: &ContactParams,
    ) -> ContactForce {
        let n = ground.normal(t);
        let depth = -ground.height(p, t);
        if depth <= 0.0 {
            self.anchor = None;
            return ContactForce::default();
        }
        let v_rel = v - ground.velocity_at(p, t);
        let vn = n.dot(&v_rel);
        // Unilateral: the damper may slow a separating point but never pull it down.
        let normal = (c.k_normal * depth - c.c_normal * vn).max(0.0);
        let anchor = match self.anchor {
            Some(a) => ground.from_board(&a, t),
            None => p + n * depth, // where the point went in
        };
        let tangential = |x: Vector3<f64>| x - n * n.dot(&x);
        let stretch = tangential(p - anchor);
        let v_t = tangential(v_rel);
        let mut f_t = -stretch * c.k_tangent - v_t * c.c_tangent;
        let limit = c.mu * normal;
        let sliding = f_t.norm() > limit;
        let anchor = if sliding {
            f_t *= if f_t.norm() > 0.0 {
                limit / f_t.norm()
            } else {
                0.0
            };
            // The anchor follows so that the spring alone holds the limited force.
            anchor + tangential(p - anchor) + f_t / c.k_tangent
        } else {
            anchor
        };
        self.anchor = Some(ground.to_board(&anchor, t));
        ContactForce {
            force: n * normal + f_t,
            normal,
            in_contact: true,
            sliding,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const C: ContactParams = ContactParams {
        k_normal: 1e4,
        c_normal: 10.0,
        k_tangent: 1e4,
        c_tangent: 10.0,
        mu: 0.5,
    };

    #[test]
    fn normal_force_is_a_spring_damper_that_never_pulls() {
        let g = Ground::flat();
        let mut c = ContactPoint::default();
        let f = c.force(
            &Vector3::new(0.0, 0.0, -0.001),
            &Vector3::zeros(),
            &g,
            0.0,
            &C,
        );
        assert!((f.normal - 10.0).abs() < 1e-12 && f.in_contact && !f.sliding);
        let f = c.force(
            &Vector3::new(0.0, 0.0, -0.001),
            &Vector3::new(0.0, 0.0, 5.0),
            &g,
            0.0,
            &C,
        );
        assert_eq!(f.normal, 0.0, "a fast separating point is not pulled back");
        let f = c.force(
            &Vector3::new(0.0, 0.0, 0.001),
            &Vector3::zeros(),
            &g,
            0.0,
            &C,
        );
        assert!(!f.in_contact && f.force == Vector3::zeros());
    }

    #[test]
    fn friction_sticks_below_mu_and_slips_at_mu() {
        let g = Ground::flat();
        let mut c = ContactPoint::default();
        let p0 = Vector3::new(0.0, 0.0, -0.001); // 10 N normal
        c.force(&p0, &Vector3::zeros(), &g, 0.0, &C);
        // 0.4 mm along x: 4 N < mu * 10 N: the spring holds.
        let f = c.force(&(p0 + Vector3::x() * 4e-4), &Vector3::zeros(), &g, 0.0, &C);
        assert!(!f.sliding && (f.force.x + 4.0).abs() < 1e-9);
        // 2 mm: 20 N would exceed 5 N: slip at exactly mu * normal, and the anchor follows.
        let p = p0 + Vector3::x() * 2e-3;
        let f = c.force(&p, &Vector3::zeros(), &g, 0.0, &C);
        assert!(f.sliding && (f.force.x + 5.0).abs() < 1e-9, "{f:?}");
        let f = c.force(&p, &Vector3::zeros(), &g, 0.0, &C);
        assert!(
            !f.sliding && (f.force.x + 5.0).abs() < 1e-9,
            "the anchor moved: {f:?}"
        );
    }
}
