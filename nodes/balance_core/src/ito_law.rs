//! The ankle balance laws of Ito et al. 2017:
//!
//! - eq. 1: `tau = -K_d thd + K_p (th_d - th) + K_f int(F_H - F_T) dt`
//! - eq. 2: eq. 1 `- M g L sin(th)` (gravity compensation)
//! - eq. 19/20: the integral of `F_H - F_T - F_d`, or of `P_d - P_cop` (the CoP form, whose
//!   `K_f` absorbs `1/K_w`, eq. 17)
//! - eq. 22: the gravity term with an offset, `M g L sin(th - dalpha)`.
//!
//! The integral is forward Euler at the control period; the torque of a cycle uses the
//! integral accumulated before it. A torque limit clamps the output.

/// Which ground-reaction quantity is integrated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feedback {
    /// `F_H - F_T - F_d` (eqs. 2, 19).
    ForceDifference,
    /// `P_d - P_cop` (eq. 20).
    Cop,
}

/// Gains and model belief of the law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ItoGains {
    pub kd: f64,
    pub kp: f64,
    pub kf: f64,
    pub theta_d: f64,
    pub feedback: Feedback,
    /// `P_d` of eq. 20 [m].
    pub desired_cop: f64,
    /// `F_d` of eq. 19 [N].
    pub desired_force_difference: f64,
    pub gravity_compensation: bool,
    /// `dalpha` of eq. 22 [rad].
    pub gravity_compensation_offset: f64,
    /// The controller's belief of `M`, `L` and `g`.
    pub body_mass: f64,
    pub com_distance: f64,
    pub gravity: f64,
    /// |tau| is clamped to this [N m].
    pub torque_limit: f64,
}

impl Default for ItoGains {
    /// Table 1 with eq. 2.
    fn default() -> Self {
        Self {
            kd: 1.25,
            kp: 6.0,
            kf: 0.075,
            theta_d: 0.0,
            feedback: Feedback::ForceDifference,
            desired_cop: 0.0,
            desired_force_difference: 0.0,
            gravity_compensation: true,
            gravity_compensation_offset: 0.0,
            body_mass: 4.0,
            com_distance: 0.15,
            gravity: 9.81,
            torque_limit: 50.0,
        }
    }
}

/// What the law reads each cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ItoInput {
    pub theta: f64,
    pub theta_dot: f64,
    /// `F_H - F_T` [N].
    pub force_difference: f64,
    /// `P_cop` [m].
    pub cop: f64,
}

/// `F_H - F_T` from the CoP and normal force, by eq. 16: `F_H - F_T = -P N / l`.
pub fn force_difference_from_cop(cop: f64, normal_force: f64, half_length: f64) -> f64 {
    -cop * normal_force / half_length
}

/// The law with its integrator state `tau_f`.
#[derive(Debug, Clone, PartialEq)]
pub struct ItoLaw {
    pub gains: ItoGains,
    /// The integral of eq. 7 / 19 (or of the CoP error, eq. 20).
    pub tau_f: f64,
}

impl ItoLaw {
    pub fn new(gains: ItoGains) -> Self {
        Self { gains, tau_f: 0.0 }
    }

    /// The gravity compensation term `M g L sin(th - dalpha)` (0 when disabled).
    pub fn gravity_term(&self, theta: f64) -> f64 {
        let g = &self.gains;
        if g.gravity_compensation {
            g.body_mass * g.gravity * g.com_distance * (theta - g.gravity_compensation_offset).sin()
        } else {
            0.0
        }
    }

    /// The torque for `input` with the current integral (eqs. 1, 2, 20, 22), clamped.
    pub fn torque(&self, input: &ItoInput) -> f64 {
        let g = &self.gains;
        let tau = -g.kd * input.theta_dot + g.kp * (g.theta_d - input.theta) + g.kf * self.tau_f
            - self.gravity_term(input.theta);
        tau.clamp(-g.torque_limit, g.torque_limit)
    }

    /// The integrated error of this cycle.
    pub fn error(&self, input: &ItoInput) -> f64 {
        match self.gains.feedback {
            Feedback::ForceDifference => {
                input.force_difference - self.gains.desired_force_difference
            }
            Feedback::Cop => self.gains.desired_cop - input.cop,
        }
    }

    /// One control cycle: the torque, then the integral advanced by `dt`.
    pub fn step(&mut self, input: &ItoInput, dt: f64) -> f64 {
        let tau = self.torque(input);
        self.tau_f += dt * self.error(input);
        tau
    }

    /// Changes `K_f` while running without a jump in torque: `K_f tau_f` is kept.
    pub fn set_kf(&mut self, kf: f64) {
        if kf != 0.0 {
            self.tau_f *= self.gains.kf / kf;
        }
        self.gains.kf = kf;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq2_terms() {
        let mut law = ItoLaw::new(ItoGains::default());
        law.tau_f = 2.0;
        let i = ItoInput {
            theta: -0.1,
            theta_dot: 0.5,
            force_difference: 1.0,
            cop: 0.0,
        };
        let want = -1.25 * 0.5 + 6.0 * 0.1 + 0.075 * 2.0 - 4.0 * 9.81 * 0.15 * (-0.1f64).sin();
        assert!((law.torque(&i) - want).abs() < 1e-15);
        let tau = law.step(&i, 0.001);
        assert!(
            (tau - want).abs() < 1e-15,
            "the torque uses the integral before this cycle"
        );
        assert!((law.tau_f - 2.001).abs() < 1e-15);
    }

    #[test]
    fn offset_and_cop_feedback() {
        let g = ItoGains {
            feedback: Feedback::Cop,
            desired_cop: 0.01,
            gravity_compensation_offset: -0.1,
            ..Default::default()
        };
        let law = ItoLaw::new(g);
        let i = ItoInput {
            theta: 0.0,
            theta_dot: 0.0,
            force_difference: 0.0,
            cop: 0.02,
        };
        assert!((law.error(&i) + 0.01).abs() < 1e-15);
        assert!((law.gravity_term(0.0) - 4.0 * 9.81 * 0.15 * 0.1f64.sin()).abs() < 1e-15);
        let off = ItoLaw::new(ItoGains {
            gravity_compensation: false,
            ..g
        });
        assert_eq!(off.gravity_term(0.3), 0.0);
    }

    #[test]
    fn kf_change_keeps_torque() {
        let mut law = ItoLaw::new(ItoGains::default());
        law.tau_f = 3.0;
        let i = ItoInput {
            theta: 0.05,
            theta_dot: 0.0,
            force_difference: 0.0,
            cop: 0.0,
        };
        let before = law.torque(&i);
        law.set_kf(0.2);
        assert!((law.torque(&i) - before).abs() < 1e-14);
    }

    #[test]
    fn torque_limit_clamps() {
        let law = ItoLaw::new(ItoGains {
            torque_limit: 0.5,
            ..Default::default()
        });
        let t = law.torque(&ItoInput {
            theta: 1.0,
            theta_dot: 0.0,
            force_difference: 0.0,
            cop: 0.0,
        });
        assert_eq!(t, -0.5);
    }

    #[test]
    fn force_difference_from_cop_inverts_eq16() {
        let (fh, ft, l) = (15.0, 25.0, 0.06);
        let cop = (ft - fh) * l / (ft + fh);
        assert!((force_difference_from_cop(cop, fh + ft, l) - (fh - ft)).abs() < 1e-12);
    }
}
