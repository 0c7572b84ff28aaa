//! The planar inverted pendulum of Ito et al. 2017 (Fig. 2): a body of mass `M` whose CoM
//! is `L` from the ankle (inertia `I` about the ankle) on a symmetric foot of mass `m` and
//! half-length `l`, the ankle at ground height in the foot's centre.
//!
//! While the foot is flat the body follows eq. 3 and the contact forces are eqs. 4-5
//! (with `f_y` in both: vertical balance needs `F_H + F_T = m g + f_y`, as
//! docs/verification.md says). When a contact force would go negative the foot tips about
//! the other edge: the model becomes two links pivoting on the toe (or heel),
//! derived by Lagrange's equations below, until the foot lands again (a plastic impact
//! that conserves the body's angular momentum about the ankle) or falls over.
//!
//! Angles are clockwise-positive in the x-forward, y-up plane: `theta` > 0 leans the body
//! toward the toe, the direction a positive `F_x` pushes it; `phi` > 0 lifts the heel.

use balance_core::disturbance::DisturbanceValue;

/// Physical parameters (Table 1; `I = M L^2`, `m = 0.12 kg` by default).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarParams {
    pub body_mass: f64,
    pub com_distance: f64,
    pub body_inertia: f64,
    pub foot_half_length: f64,
    pub foot_mass: f64,
    pub gravity: f64,
    /// Foot angle [rad] beyond which the robot counts as fallen.
    pub fall_angle: f64,
    /// The foot held to the ground (Sec. 2.3.1's assumption "the foot segment does not
    /// lose its contact"): it never tips, and eq. 5's contact forces may go negative, as
    /// the paper's own simulations evidently did (Fig. 7: θ converges to -α while F_H is
    /// negative). `false`: the foot tips about an edge whose force would go negative.
    pub pinned_foot: bool,
}

impl Default for PlanarParams {
    fn default() -> Self {
        Self {
            body_mass: 4.0,
            com_distance: 0.15,
            body_inertia: 0.09,
            foot_half_length: 0.06,
            foot_mass: 0.12,
            gravity: 9.81,
            fall_angle: 0.5,
            pinned_foot: false,
        }
    }
}

impl PlanarParams {
    /// The foot's inertia about its centre: a uniform bar of length `2 l`.
    pub fn foot_inertia(&self) -> f64 {
        self.foot_mass * (2.0 * self.foot_half_length).powi(2) / 12.0
    }
}

/// How the foot touches the ground.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contact {
    /// Both edges on the ground (eq. 3 holds).
    Flat,
    /// Rotating about the toe (`phi` > 0) or the heel (`phi` < 0).
    TippingToe,
    TippingHeel,
    /// Beyond `fall_angle`, or the foot left the ground: the run is over.
    Fallen,
}

impl Contact {
    pub fn name(self) -> &'static str {
        match self {
            Contact::Flat => "flat",
            Contact::TippingToe => "tipping_toe",
            Contact::TippingHeel => "tipping_heel",
            Contact::Fallen => "fallen",
        }
    }
    fn pivot_sign(self) -> f64 {
        match self {
            Contact::TippingHeel => -1.0,
            _ => 1.0,
        }
    }
}

/// The simulated state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarState {
    pub theta: f64,
    pub theta_dot: f64,
    pub phi: f64,
    pub phi_dot: f64,
    pub contact: Contact,
}

impl PlanarState {
    pub fn upright(theta: f64) -> Self {
        Self {
            theta,
            theta_dot: 0.0,
            phi: 0.0,
            phi_dot: 0.0,
            contact: Contact::Flat,
        }
    }
}

/// Vertical contact forces at heel and toe [N].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactForces {
    pub heel: f64,
    pub toe: f64,
}

impl ContactForces {
    /// Eq. 16: CoP from the foot centre, positive toward the toe (NaN without load).
    pub fn cop(&self, half_length: f64) -> f64 {
        (self.toe - self.heel) * half_length / (self.toe + self.heel)
    }
}

/// The planar model with its parameters.
#[derive(Debug, Clone, Copy)]
pub struct PlanarModel {
    pub p: PlanarParams,
}

impl PlanarModel {
    pub fn new(p: PlanarParams) -> Self {
        Self { p }
    }

    /// Eq. 3 solved for the body's angular acceleration with the foot flat.
    pub fn flat_acceleration(&self, theta: f64, tau: f64, d: &DisturbanceValue) -> f64 {
        let p = &self.p;
        let l = p.com_distance;
        (p.body_mass * p.gravity * l * theta.sin() + d.fx * l * theta.cos()
            - d.fy * l * theta.sin()
            + tau)
            / p.body_inertia
    }

    /// Eqs. 4-5 with the foot flat: heel and toe forces for the given state and torque.
    pub fn flat_forces(
        &self,
        theta: f64,
        theta_dot: f64,
        tau: f64,
        d: &DisturbanceValue,
    ) -> ContactForces {
        let p = &self.p;
        let (m, l) = (p.body_mass, p.com_distance);
        let acc = self.flat_acceleration(theta, tau, d);
        let fy = -m * l * acc * theta.sin() - m * l * theta_dot * theta_dot * theta.cos()
            + m * p.gravity
            - d.fy;
        let half = 0.5 * (p.foot_mass * p.gravity + fy);
        let diff = 0.5 * tau / p.foot_half_length;
        ContactForces {
            heel: half + diff,
            toe: half - diff,
        }
    }

    /// Accelerations `(phi_ddot, theta_ddot)` while pivoting on the edge `s l` (s = +1 toe,
    /// -1 heel), from `M(q) qdd + C + G = Q + [0, tau]`.
    fn pivot_accelerations(
        &self,
        s: f64,
        x: &[f64; 4],
        tau: f64,
        d: &DisturbanceValue,
    ) -> (f64, f64) {
        let p = &self.p;
        let [phi, theta, phi_dot, theta_dot] = *x;
        let (mb, lc, lf, g) = (p.body_mass, p.com_distance, p.foot_half_length, p.gravity);
        let psi = phi + theta;
        let m11 = p.foot_mass * lf * lf + p.foot_inertia() + mb * lf * lf
            - 2.0 * mb * s * lf * lc * theta.sin()
            + p.body_inertia;
        let m12 = p.body_inertia - mb * s * lf * lc * theta.sin();
        let m22 = p.body_inertia;
        let h = mb * s * lf * lc * theta.cos();
        let c1 = -h * (2.0 * phi_dot * theta_dot + theta_dot * theta_dot);
        let c2 = h * phi_dot * phi_dot;
        let g1 = (p.foot_mass + mb) * g * s * lf * phi.cos() - mb * g * lc * psi.sin();
        let g2 = -mb * g * lc * psi.sin();
        let q2 = lc * (d.fx * psi.cos() - d.fy * psi.sin());
        let q1 = s * lf * (d.fx * phi.sin() + d.fy * phi.cos()) + q2;
        let r1 = q1 - c1 - g1;
        let r2 = q2 + tau - c2 - g2;
        let det = m11 * m22 - m12 * m12;
        ((m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det)
    }

    /// The vertical force at the pivot while tipping: total vertical momentum rate plus weight.
    fn pivot_force(&self, s: f64, x: &[f64; 4], acc: (f64, f64), d: &DisturbanceValue) -> f64 {
        let p = &self.p;
        let [phi, theta, phi_dot, theta_dot] = *x;
        let (lf, lc) = (p.foot_half_length, p.com_distance);
        let psi = phi + theta;
        let psi_dot = phi_dot + theta_dot;
        let psi_dd = acc.0 + acc.1;
        // A_y = s l sin(phi), C_y = A_y + L cos(psi)
        let ay_dd = s * lf * (acc.0 * phi.cos() - phi_dot * phi_dot * phi.sin());
        let cy_dd = ay_dd - lc * (psi_dd * psi.sin() + psi_dot * psi_dot * psi.cos());
        (p.foot_mass + p.body_mass) * p.gravity + p.foot_mass * ay_dd + p.body_mass * cy_dd - d.fy
    }

    /// Contact forces of `state` under torque `tau`.
    pub fn forces(&self, state: &PlanarState, tau: f64, d: &DisturbanceValue) -> ContactForces {
        match state.contact {
            Contact::Flat => self.flat_forces(state.theta, state.theta_dot, tau, d),
            Contact::TippingToe | Contact::TippingHeel => {
                let s = state.contact.pivot_sign();
                let x = [state.phi, state.theta, state.phi_dot, state.theta_dot];
                let n = self.pivot_force(s, &x, self.pivot_accelerations(s, &x, tau, d), d);
                if s > 0.0 {
                    ContactForces { heel: 0.0, toe: n }
                } else {
                    ContactForces { heel: n, toe: 0.0 }
                }
            }
            Contact::Fallen => ContactForces::default(),
        }
    }

    fn derivative(
        &self,
        contact: Contact,
        x: &[f64; 4],
        tau: f64,
        d: &DisturbanceValue,
    ) -> [f64; 4] {
        match contact {
            Contact::Flat => [0.0, x[3], 0.0, self.flat_acceleration(x[1], tau, d)],
            Contact::TippingToe | Contact::TippingHeel => {
                let (a_phi, a_theta) = self.pivot_accelerations(contact.pivot_sign(), x, tau, d);
                [x[2], x[3], a_phi, a_theta]
            }
            Contact::Fallen => [0.0; 4],
        }
    }

    /// Advances `state` by `dt` with the torque held (RK4, as the paper), after switching
    /// the contact mode if a force went negative or the foot landed.
    pub fn step(&self, state: &mut PlanarState, tau: f64, d: &DisturbanceValue, dt: f64) {
        self.update_contact(state, tau, d);
        if state.contact == Contact::Fallen {
            return;
        }
        let x0 = [state.phi, state.theta, state.phi_dot, state.theta_dot];
        let c = state.contact;
        let add = |a: &[f64; 4], k: &[f64; 4], h: f64| {
            [
                a[0] + h * k[0],
                a[1] + h * k[1],
                a[2] + h * k[2],
                a[3] + h * k[3],
            ]
        };
        let k1 = self.derivative(c, &x0, tau, d);
        let k2 = self.derivative(c, &add(&x0, &k1, dt / 2.0), tau, d);
        let k3 = self.derivative(c, &add(&x0, &k2, dt / 2.0), tau, d);
        let k4 = self.derivative(c, &add(&x0, &k3, dt), tau, d);
        let mut x = [0.0; 4];
        for i in 0..4 {
            x[i] = x0[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        state.phi = x[0];
        state.theta = x[1];
        state.phi_dot = x[2];
        state.theta_dot = x[3];
        if state.phi.abs() > self.p.fall_angle {
            state.contact = Contact::Fallen;
        }
    }

    fn update_contact(&self, state: &mut PlanarState, tau: f64, d: &DisturbanceValue) {
        if self.p.pinned_foot {
            return;
        }
        match state.contact {
            Contact::Flat => {
                let f = self.flat_forces(state.theta, state.theta_dot, tau, d);
                if f.heel + f.toe < 0.0 {
                    state.contact = Contact::Fallen;
                } else if f.heel < 0.0 {
                    state.contact = Contact::TippingToe;
                } else if f.toe < 0.0 {
                    state.contact = Contact::TippingHeel;
                }
                state.phi = 0.0;
                state.phi_dot = 0.0;
            }
            Contact::TippingToe | Contact::TippingHeel => {
                let s = state.contact.pivot_sign();
                if s * state.phi <= 0.0 && s * state.phi_dot <= 0.0 {
                    // Plastic landing: the body's angular momentum about the ankle is kept.
                    let p = &self.p;
                    let k =
                        p.body_mass * s * p.foot_half_length * p.com_distance * state.theta.sin()
                            / p.body_inertia;
                    state.theta_dot += state.phi_dot - k * state.phi_dot;
                    state.phi = 0.0;
                    state.phi_dot = 0.0;
                    state.contact = Contact::Flat;
                    // The landing may immediately tip about the other edge.
                    self.update_contact(state, tau, d);
                } else {
                    let f = self.forces(state, tau, d);
                    if f.heel + f.toe < 0.0 {
                        state.contact = Contact::Fallen;
                    }
                }
            }
            Contact::Fallen => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use balance_core::disturbance::slope_force;

    #[test]
    fn flat_forces_satisfy_eq6_and_vertical_balance() {
        let m = PlanarModel::new(PlanarParams::default());
        let d = slope_force(0.1, 4.0, 9.81);
        let f = m.flat_forces(-0.05, 0.2, 0.3, &d);
        assert!((f.heel - f.toe - 0.3 / 0.06).abs() < 1e-12, "eq. 6");
        // At rest upright with no torque each edge carries half the weight.
        let f = m.flat_forces(0.0, 0.0, 0.0, &DisturbanceValue::default());
        assert!((f.heel - 4.12 * 9.81 / 2.0).abs() < 1e-12);
        assert!((f.cop(0.06)).abs() < 1e-15);
    }

    #[test]
    fn passive_pendulum_conserves_energy_flat() {
        // No torque, no disturbance, start near upright: energy I w^2/2 + M g L cos(theta) is kept.
        let m = PlanarModel::new(PlanarParams {
            fall_angle: 10.0,
            ..Default::default()
        });
        let mut s = PlanarState::upright(0.01);
        let e =
            |s: &PlanarState| 0.5 * 0.09 * s.theta_dot.powi(2) + 4.0 * 9.81 * 0.15 * s.theta.cos();
        let e0 = e(&s);
        for _ in 0..100 {
            m.step(&mut s, 0.0, &DisturbanceValue::default(), 1e-3);
        }
        assert_eq!(s.contact, Contact::Flat);
        assert!(
            (e(&s) - e0).abs() < 1e-9 * e0,
            "energy drift {}",
            e(&s) - e0
        );
    }

    #[test]
    fn pivot_equations_reduce_to_eq3_when_the_foot_is_held() {
        // With phi = 0 and phi_dot = 0, the theta row of the pivot dynamics with the foot
        // acceleration set to zero is eq. 3.
        let m = PlanarModel::new(PlanarParams::default());
        let d = slope_force(0.2, 4.0, 9.81);
        let (theta, tau): (f64, f64) = (-0.1, 0.4);
        let p = &m.p;
        // Row 2: m12 * phi_dd + m22 * theta_dd = q2 + tau - c2 - g2; with phi_dd = 0:
        let psi = theta;
        let q2 = p.com_distance * (d.fx * psi.cos() - d.fy * psi.sin());
        let g2 = -p.body_mass * p.gravity * p.com_distance * psi.sin();
        let theta_dd = (q2 + tau - g2) / p.body_inertia;
        assert!((theta_dd - m.flat_acceleration(theta, tau, &d)).abs() < 1e-12);
    }

    #[test]
    fn large_heel_ward_torque_tips_about_the_toe_and_falls() {
        let m = PlanarModel::new(PlanarParams::default());
        let mut s = PlanarState::upright(0.0);
        let d = DisturbanceValue::default();
        // tau < -l (m+M) g lifts the heel
        let tau = -0.06 * 4.12 * 9.81 * 1.5;
        m.step(&mut s, tau, &d, 1e-3);
        assert_eq!(s.contact, Contact::TippingToe);
        for _ in 0..3000 {
            m.step(&mut s, tau, &d, 1e-3);
        }
        assert_eq!(s.contact, Contact::Fallen);
    }

    #[test]
    fn tipping_energy_is_conserved_without_torque() {
        // Pivoting on the toe with zero torque and no disturbance: kinetic + potential energy
        // of both links is constant (checks the Lagrangian terms).
        let p = PlanarParams {
            fall_angle: 10.0,
            ..Default::default()
        };
        let m = PlanarModel::new(p);
        let energy = |x: &[f64; 4]| {
            let [phi, theta, pd, td]: [f64; 4] = *x;
            let s = 1.0;
            let (lf, lc) = (p.foot_half_length, p.com_distance);
            let psi = phi + theta;
            let a = [s * lf * phi.sin(), s * lf * phi.cos()];
            let e = [psi.cos(), -psi.sin()];
            let va = [a[0] * pd, a[1] * pd];
            let vc = [va[0] + lc * e[0] * (pd + td), va[1] + lc * e[1] * (pd + td)];
            let ic = p.body_inertia - p.body_mass * lc * lc;
            let t = 0.5 * p.foot_mass * (va[0].powi(2) + va[1].powi(2))
                + 0.5 * p.foot_inertia() * pd * pd
                + 0.5 * p.body_mass * (vc[0].powi(2) + vc[1].powi(2))
                + 0.5 * ic * (pd + td).powi(2);
            let ay = s * lf * phi.sin();
            let cy = ay + lc * psi.cos();
            t + p.foot_mass * p.gravity * ay + p.body_mass * p.gravity * cy
        };
        let mut x = [0.05, 0.1, 0.3, -0.2];
        let e0 = energy(&x);
        let d = DisturbanceValue::default();
        let dt = 1e-4;
        for _ in 0..2000 {
            let add = |a: &[f64; 4], k: &[f64; 4], h: f64| {
                [
                    a[0] + h * k[0],
                    a[1] + h * k[1],
                    a[2] + h * k[2],
                    a[3] + h * k[3],
                ]
            };
            let k1 = m.derivative(Contact::TippingToe, &x, 0.0, &d);
            let k2 = m.derivative(Contact::TippingToe, &add(&x, &k1, dt / 2.0), 0.0, &d);
            let k3 = m.derivative(Contact::TippingToe, &add(&x, &k2, dt / 2.0), 0.0, &d);
            let k4 = m.derivative(Contact::TippingToe, &add(&x, &k3, dt), 0.0, &d);
            for i in 0..4 {
                x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        assert!(
            (energy(&x) - e0).abs() < 1e-8 * e0.abs(),
            "drift {}",
            energy(&x) - e0
        );
    }
}
