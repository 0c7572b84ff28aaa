//! Stationary posture and stability of the planar loop (Ito 2017 eqs. 11-15, 23-30).
//!
//! `rho = 1` is the law with gravity compensation (eq. 13), `rho = 0` without (eq. 23).
//! The characteristic polynomial (eq. 25) is
//! `I l s^3 + (K_d l - K_f I) s^2 + (C_f + K_p - (1 - rho) C_g) l s + K_f (C_g - C_f)`,
//! stable by Routh-Hurwitz iff all coefficients are positive and `p2 p1 > p0 p3`; the gain
//! margin of `K_f` is eq. 28 with `|H(j w0)|` of eq. 30.
//!
//! Reading the extracted text: eq. 25 written as `1 + K_f H(s)` gives
//! `H(s) = (-I s^2 + p0') / (I l s^3 + K_d l s^2 + p1' l s)`, so the `p'_1` of eqs. 27, 29
//! and 30 must carry the factor `l` (the extraction lost it): `w0 = sqrt(p1' l / (I l))`.
//! With it, the critical gain `1/|H(j w0)|` is exactly the Routh-Hurwitz bound, which the
//! tests check.

use nalgebra::Matrix3;

/// What the analysis needs: model, gains and the (constant) external force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilityInput {
    pub body_mass: f64,
    pub com_distance: f64,
    pub body_inertia: f64,
    pub foot_half_length: f64,
    pub gravity: f64,
    pub kd: f64,
    pub kp: f64,
    pub kf: f64,
    pub theta_d: f64,
    pub fx: f64,
    pub fy: f64,
    /// 1 with gravity compensation, 0 without (eq. 24).
    pub rho: f64,
}

/// The result.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityReport {
    /// Stationary ankle angle (eq. 12) [rad].
    pub theta_f: f64,
    /// Stationary integral (eq. 11).
    pub tau_f: f64,
    pub c_f: f64,
    pub c_g: f64,
    /// `[p3, p2, p1, p0]` of eq. 25.
    pub coefficients: [f64; 4],
    pub routh_hurwitz_stable: bool,
    /// Phase crossover `w0` (eq. 29) [rad/s], when `p1' > 0`.
    pub phase_crossover: Option<f64>,
    /// `|H(j w0)|` (eq. 30), the critical gain `1/|H|`, and `G_m = -log10(K_f |H|)` (eq. 28).
    pub h_at_crossover: Option<f64>,
    pub critical_kf: Option<f64>,
    pub gain_margin: Option<f64>,
    /// Eigenvalues of the linearised system (eq. 24), as (re, im).
    pub eigenvalues: Vec<(f64, f64)>,
}

impl StabilityReport {
    /// The largest real part of the eigenvalues: the decay (< 0) or growth rate.
    pub fn max_real_part(&self) -> f64 {
        self.eigenvalues
            .iter()
            .map(|e| e.0)
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Eqs. 12 and 14: the stationary posture `θ_f` under the constant force `(fx, fy)` and
/// the coefficients `(C_f, C_g)` of the linearisation about it.
pub fn stationary(
    body_mass: f64,
    com_distance: f64,
    gravity: f64,
    fx: f64,
    fy: f64,
) -> (f64, f64, f64) {
    let theta_f = (-fx).atan2(body_mass * gravity - fy);
    let c_f = fx * com_distance * theta_f.sin() + fy * com_distance * theta_f.cos();
    let c_g = body_mass * gravity * com_distance * theta_f.cos();
    (theta_f, c_f, c_g)
}

/// The body inertia above which the linearised loop of `x` (its own `body_inertia`
/// ignored) is unstable: Routh-Hurwitz's `p2 p1 > p0 p3` of eq. 25 solved for `I`,
/// `K_d ℓ p1' / (K_f (p1' + C_g − C_f))` with `p1' = C_f + K_p − (1 − ρ) C_g`. (Its other
/// condition `p2 > 0`, `I < K_d ℓ / K_f`, is the looser one while `p1' < p1' + C_g − C_f`.)
pub fn critical_inertia(x: &StabilityInput) -> f64 {
    let (_, c_f, c_g) = stationary(x.body_mass, x.com_distance, x.gravity, x.fx, x.fy);
    let p1_prime = c_f + x.kp - (1.0 - x.rho) * c_g;
    x.kd * x.foot_half_length * p1_prime / (x.kf * (p1_prime + c_g - c_f))
}

/// Eqs. 11-12, 14, 24-25, 28-30.
pub fn analyse(x: &StabilityInput) -> StabilityReport {
    let (m, l_c, i, l, g) = (
        x.body_mass,
        x.com_distance,
        x.body_inertia,
        x.foot_half_length,
        x.gravity,
    );
    let (theta_f, c_f, c_g) = stationary(m, l_c, g, x.fx, x.fy);
    let tau_f = if x.kf != 0.0 {
        (x.kp * (theta_f - x.theta_d) + x.rho * m * g * l_c * theta_f.sin()) / x.kf
    } else {
        f64::NAN
    };
    let p3 = i * l;
    let p2 = x.kd * l - x.kf * i;
    let p1_prime = c_f + x.kp - (1.0 - x.rho) * c_g;
    let p1 = p1_prime * l;
    let p0_prime = c_g - c_f;
    let p0 = x.kf * p0_prime;
    let routh = p3 > 0.0 && p2 > 0.0 && p1 > 0.0 && p0 > 0.0 && p2 * p1 > p0 * p3;
    let p21 = x.kd * l;
    let p20 = -i;
    let (w0, h) = if p1_prime > 0.0 && p21 != 0.0 {
        (
            Some((p1 / p3).sqrt()),
            Some(p3 * p0_prime / (p21 * p1) - p20 / p21),
        )
    } else {
        (None, None)
    };
    let critical_kf = h.map(|h| 1.0 / h);
    let gain_margin = h.filter(|_| x.kf > 0.0).map(|h| -(x.kf * h).log10());
    let a = linearised_matrix(x, c_f, c_g);
    let eigenvalues = a
        .complex_eigenvalues()
        .iter()
        .map(|c| (c.re, c.im))
        .collect();
    StabilityReport {
        theta_f,
        tau_f,
        c_f,
        c_g,
        coefficients: [p3, p2, p1, p0],
        routh_hurwitz_stable: routh,
        phase_crossover: w0,
        h_at_crossover: h,
        critical_kf,
        gain_margin,
        eigenvalues,
    }
}

/// The matrix of eq. 24. Its (3,1) entry is `(-rho C_g - K_p) / l`: the extracted text of
/// eq. 24 lost the minus sign, which eq. 13 (rho = 1), eq. 9 and eq. 25 all require.
pub fn linearised_matrix(x: &StabilityInput, c_f: f64, c_g: f64) -> Matrix3<f64> {
    let (i, l) = (x.body_inertia, x.foot_half_length);
    Matrix3::new(
        0.0,
        1.0,
        0.0,
        ((1.0 - x.rho) * c_g - c_f - x.kp) / i,
        -x.kd / i,
        x.kf / i,
        (-x.rho * c_g - x.kp) / l,
        -x.kd / l,
        x.kf / l,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::disturbance::slope_force;

    fn table1(kf: f64, rho: f64) -> StabilityInput {
        let d = slope_force(0.1, 4.0, 9.81);
        StabilityInput {
            body_mass: 4.0,
            com_distance: 0.15,
            body_inertia: 0.09,
            foot_half_length: 0.06,
            gravity: 9.81,
            kd: 1.25,
            kp: 6.0,
            kf,
            theta_d: 0.0,
            fx: d.fx,
            fy: d.fy,
            rho,
        }
    }

    #[test]
    fn stationary_posture_is_minus_alpha() {
        let r = analyse(&table1(0.075, 1.0));
        assert!((r.theta_f + 0.1).abs() < 1e-12);
        // C_f = -M g L (1 - cos alpha) for the slope force
        assert!((r.c_f + 4.0 * 9.81 * 0.15 * (1.0 - 0.1f64.cos())).abs() < 1e-12);
    }

    #[test]
    fn polynomial_is_the_determinant_of_eq24() {
        for (kf, rho) in [(0.075, 1.0), (0.05, 0.0), (0.3, 1.0)] {
            let x = table1(kf, rho);
            let r = analyse(&x);
            let a = linearised_matrix(&x, r.c_f, r.c_g);
            let [p3, p2, p1, p0] = r.coefficients;
            for s in [0.3, -1.7, 2.5] {
                let det = (Matrix3::identity() * s - a).determinant();
                let poly = p3 * s * s * s + p2 * s * s + p1 * s + p0;
                assert!(
                    (det * p3 - poly).abs() < 1e-12 * (1.0 + poly.abs()),
                    "kf {kf} rho {rho} s {s}"
                );
            }
        }
    }

    #[test]
    fn gravity_compensation_stabilises_kf_005() {
        // Fig. 5: without gravity compensation K_f = 0.05 is unstable; with it, stable.
        let without = analyse(&table1(0.05, 0.0));
        assert!(!without.routh_hurwitz_stable);
        assert!(without.max_real_part() > 0.0);
        assert!(without.gain_margin.unwrap() < 0.0);
        let with = analyse(&table1(0.05, 1.0));
        assert!(with.routh_hurwitz_stable);
        assert!(with.max_real_part() < 0.0);
        assert!(with.gain_margin.unwrap() > 0.0);
        // Sec. 5: |H(j w0)| decreases with rho, so the margin is larger with compensation.
        assert!(with.h_at_crossover.unwrap() < without.h_at_crossover.unwrap());
    }

    #[test]
    fn routh_hurwitz_agrees_with_eigenvalues_and_critical_gain() {
        for rho in [0.0, 1.0] {
            let crit = analyse(&table1(0.01, rho)).critical_kf.unwrap();
            for kf in [0.2 * crit, 0.9 * crit, 1.1 * crit, 2.0 * crit] {
                let r = analyse(&table1(kf, rho));
                assert_eq!(
                    r.routh_hurwitz_stable,
                    r.max_real_part() < 0.0,
                    "kf {kf} rho {rho}"
                );
                assert_eq!(
                    r.routh_hurwitz_stable,
                    kf < crit,
                    "kf {kf} rho {rho} crit {crit}"
                );
            }
        }
    }
}
