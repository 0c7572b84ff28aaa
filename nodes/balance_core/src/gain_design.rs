//! Optimal gains of the ankle law (Ito 2017 Sec. 4.3): "the gains were readjusted to
//! K_d = 0.2, K_p = 28.2 and K_f = 0.18 based on the optimal control design with the
//! weights P = diag[1000, 1, 1] and Q = 30 after the identification of the joint
//! friction".
//!
//! The design is the linear-quadratic regulator of the pendulum of Fig. 2 about upright on
//! flat ground, with the joint's viscous friction `c`, in the state of eq. 13
//! `x = (θ, θ̇, τ_f)`, `τ_f = ∫(F_H − F_T) dt` (eq. 2), and the joint torque `u` as input:
//!
//! ```text
//! I θ̈  = M g L θ − c θ̇ + u          (eq. 3 linearised)
//! τ̇_f = (u − c θ̇) / ℓ                (eq. 6: the foot carries the net joint torque)
//! ```
//!
//! minimising `∫ xᵀ P x + Q u² dt`. The optimal `u = −k x` is law (2) linearised, with the
//! gravity compensation's `−M g L sin θ` taken out of the angle gain:
//! `K_p = k_θ − M g L`, `K_d = k_θ̇`, `K_f = −k_τf`. For law (20), which feeds the CoP
//! back, `K_f` of the CoP form is `K_f N / ℓ` (`F_H − F_T = −P N / ℓ`, eq. 18).
//!
//! τ_f feeds nothing back (A's third column is zero), so the (3,3) entry of the Riccati
//! equation is `P₃₃ − (Bᵀ S)₃² / Q = 0`: `K_f = √(P₃₃ / Q)` whatever the robot — with the
//! paper's weights √(1/30) = 0.183, its 0.18. K_p and K_d depend on the robot.
//!
//! The Riccati equation is solved by the matrix sign function of the Hamiltonian (Roberts
//! 1971, with Byers' determinant scaling), which needs no stabilising start.

use nalgebra::{DMatrix, DVector};
use thiserror::Error;

/// The plant to design for: the body above the ankles as the paper's pendulum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignPlant {
    /// M [kg].
    pub body_mass: f64,
    /// L, the CoM's height above the ankle axis [m].
    pub com_distance: f64,
    /// I about the ankle axis [kg m²].
    pub body_inertia: f64,
    /// ℓ, ankle to toe (and to heel) [m].
    pub foot_half_length: f64,
    /// c, the viscous friction of the ankle joints together [N m s/rad] (identified on
    /// the paper's robot; a parameter of the simulated one).
    pub friction: f64,
    pub gravity: f64,
}

/// The weights: P = diag(`state`) on (θ, θ̇, τ_f), Q = `input` on u.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignWeights {
    pub state: [f64; 3],
    pub input: f64,
}

impl DesignWeights {
    /// The paper's weights (Sec. 4.3): P = diag[1000, 1, 1], Q = 30.
    pub const ITO_2017: DesignWeights = DesignWeights {
        state: [1000.0, 1.0, 1.0],
        input: 30.0,
    };
}

/// The designed gains of law (2) and the closed loop they give.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignedGains {
    pub kd: f64,
    pub kp: f64,
    /// K_f of the force-difference form (eq. 2).
    pub kf: f64,
    /// The optimal state feedback `k` (u = −k x).
    pub feedback: [f64; 3],
    /// Eigenvalues (re, im) of the closed loop A − B k.
    pub closed_loop: Vec<(f64, f64)>,
}

/// Why no gains could be designed.
#[derive(Debug, Error, PartialEq)]
pub enum GainDesignError {
    #[error("gain design: {name} = {value}, expected a finite value > 0")]
    NotPositive { name: &'static str, value: f64 },
    #[error("gain design: {name} = {value}, expected a finite value >= 0")]
    Negative { name: &'static str, value: f64 },
    #[error("gain design: the Riccati equation has no stabilising solution (residual {residual:e}, largest closed-loop real part {max_real:e})")]
    NoStabilisingSolution { residual: f64, max_real: f64 },
}

/// The LQR design of law (2) for `plant` with `weights` (module docs).
pub fn design(
    plant: &DesignPlant,
    weights: &DesignWeights,
) -> Result<DesignedGains, GainDesignError> {
    let positive = [
        ("body_mass", plant.body_mass),
        ("com_distance", plant.com_distance),
        ("body_inertia", plant.body_inertia),
        ("foot_half_length", plant.foot_half_length),
        ("gravity", plant.gravity),
        ("input weight Q", weights.input),
    ];
    for (name, value) in positive {
        if !(value.is_finite() && value > 0.0) {
            return Err(GainDesignError::NotPositive { name, value });
        }
    }
    let non_negative = [
        ("friction", plant.friction),
        ("state weight P[0]", weights.state[0]),
        ("state weight P[1]", weights.state[1]),
        ("state weight P[2]", weights.state[2]),
    ];
    for (name, value) in non_negative {
        if !(value.is_finite() && value >= 0.0) {
            return Err(GainDesignError::Negative { name, value });
        }
    }
    let (i, l, c) = (plant.body_inertia, plant.foot_half_length, plant.friction);
    let c_g = plant.body_mass * plant.gravity * plant.com_distance;
    #[rustfmt::skip]
    let a = DMatrix::from_row_slice(3, 3, &[
        0.0, 1.0, 0.0,
        c_g / i, -c / i, 0.0,
        0.0, -c / l, 0.0,
    ]);
    let b = DMatrix::from_column_slice(3, 1, &[0.0, 1.0 / i, 1.0 / l]);
    let p = DMatrix::from_diagonal(&DVector::from_row_slice(&weights.state));
    let k = lqr(&a, &b, &p, weights.input)?;
    let closed = &a - &b * &k;
    let closed_loop = closed
        .complex_eigenvalues()
        .iter()
        .map(|e| (e.re, e.im))
        .collect();
    Ok(DesignedGains {
        kd: k[(0, 1)],
        kp: k[(0, 0)] - c_g,
        kf: -k[(0, 2)],
        feedback: [k[(0, 0)], k[(0, 1)], k[(0, 2)]],
        closed_loop,
    })
}

/// The optimal feedback `k = Q⁻¹ Bᵀ S` of a single-input plant, S the stabilising solution
/// of `Aᵀ S + S A − S B Q⁻¹ Bᵀ S + P = 0`.
pub fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    p: &DMatrix<f64>,
    q: f64,
) -> Result<DMatrix<f64>, GainDesignError> {
    let n = a.nrows();
    let g = b * b.transpose() / q;
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(-&g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-p));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let fail = |residual: f64| GainDesignError::NoStabilisingSolution {
        residual,
        max_real: f64::NAN,
    };
    // sign(H) by the scaled Newton iteration Z ← (Z / γ + γ Z⁻¹) / 2, γ = |det Z|^(1/2n).
    let mut z = h;
    for _ in 0..100 {
        let inv = z.clone().try_inverse().ok_or_else(|| fail(f64::INFINITY))?;
        let gamma = z.determinant().abs().powf(1.0 / (2 * n) as f64);
        if !(gamma.is_finite() && gamma > 0.0) {
            return Err(fail(f64::INFINITY));
        }
        let next = (&z / gamma + inv * gamma) * 0.5;
        let change = (&next - &z).norm();
        z = next;
        if change <= 1e-13 * z.norm() {
            break;
        }
    }
    // The stable invariant subspace [I; S] is the kernel of sign(H) + I.
    let id = DMatrix::<f64>::identity(n, n);
    let mut lhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n))
        .copy_from(&z.view((0, n), (n, n)));
    lhs.view_mut((n, 0), (n, n))
        .copy_from(&(z.view((n, n), (n, n)) + &id));
    let mut rhs = DMatrix::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n))
        .copy_from(&(-(z.view((0, 0), (n, n)) + &id)));
    rhs.view_mut((n, 0), (n, n))
        .copy_from(&(-z.view((n, 0), (n, n))));
    let s = lhs
        .svd(true, true)
        .solve(&rhs, 1e-14)
        .map_err(|_| fail(f64::INFINITY))?;
    let s = (&s + s.transpose()) * 0.5;
    let residual = (a.transpose() * &s + &s * a - &s * &g * &s + p).norm();
    let k = b.transpose() * &s / q;
    let max_real = (a - b * &k)
        .complex_eigenvalues()
        .iter()
        .map(|e| e.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let scale = 1.0 + p.norm() + (&s * &g * &s).norm();
    if !(residual <= 1e-8 * scale && max_real < 0.0) {
        return Err(GainDesignError::NoStabilisingSolution { residual, max_real });
    }
    Ok(k)
}

/// Gains of law (2) that place all three closed-loop poles of eq. 15 at `-omega`:
/// matching `I ℓ s³ + (K_d ℓ − K_f I) s² + (K_p + C_f) ℓ s + K_f (C_g − C_f)` to
/// `I ℓ (s + ω)³` gives `K_f = I ℓ ω³ / (C_g − C_f)`, `K_p = 3 I ω² − C_f` and
/// `K_d = 3 I ω + K_f I / ℓ`. `C_f` and `C_g` (eq. 14) are those of the slope `alpha`
/// (eq. 21) at its stationary posture `θ_f = −α`. A triple real pole has no overshoot of
/// its own; the zeros from the slope's force to θ still shape the response.
pub fn triple_pole(
    plant: &DesignPlant,
    alpha: f64,
    omega: f64,
) -> Result<DesignedGains, GainDesignError> {
    for (name, value) in [
        ("body_mass", plant.body_mass),
        ("com_distance", plant.com_distance),
        ("body_inertia", plant.body_inertia),
        ("foot_half_length", plant.foot_half_length),
        ("gravity", plant.gravity),
        ("omega", omega),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(GainDesignError::NotPositive { name, value });
        }
    }
    let (m, lc, i, l, g) = (
        plant.body_mass,
        plant.com_distance,
        plant.body_inertia,
        plant.foot_half_length,
        plant.gravity,
    );
    let d = crate::disturbance::slope_force(alpha, m, g);
    let (_, c_f, c_g) = crate::stability::stationary(m, lc, g, d.fx, d.fy);
    let kf = i * l * omega.powi(3) / (c_g - c_f);
    let kp = 3.0 * i * omega * omega - c_f;
    let kd = 3.0 * i * omega + kf * i / l;
    Ok(DesignedGains {
        kd,
        kp,
        kf,
        feedback: [kp + c_g, kd, -kf],
        closed_loop: vec![(-omega, 0.0); 3],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixture() -> Vec<serde_json::Value> {
        serde_json::from_str(include_str!("../fixtures/lqr.json")).unwrap()
    }

    fn plant(c: &serde_json::Value) -> (DesignPlant, DesignWeights) {
        let f = |k: &str| c[k].as_f64().unwrap();
        let p = &c["state_weights"];
        (
            DesignPlant {
                body_mass: f("body_mass"),
                com_distance: f("com_distance"),
                body_inertia: f("body_inertia"),
                foot_half_length: f("foot_half_length"),
                friction: f("friction"),
                gravity: f("gravity"),
            },
            DesignWeights {
                state: [0, 1, 2].map(|i| p[i].as_f64().unwrap()),
                input: f("input_weight"),
            },
        )
    }

    /// The design for the Gifu biped's pendulum (fixture case 1) with other weights.
    fn gifu_with(state: [f64; 3], input: f64) -> Result<DesignedGains, GainDesignError> {
        let (p, _) = plant(&fixture()[1]);
        design(&p, &DesignWeights { state, input })
    }

    #[test]
    fn agrees_with_scipy() {
        for c in fixture() {
            let (plant, weights) = plant(&c);
            let d = design(&plant, &weights).unwrap();
            for (i, k) in d.feedback.iter().enumerate() {
                let want = c["k"][i].as_f64().unwrap();
                assert!(
                    (k - want).abs() <= 1e-7 * (1.0 + want.abs()),
                    "k[{i}] {k} vs SciPy {want} for {plant:?} {weights:?}"
                );
            }
            assert!(d.closed_loop.iter().all(|e| e.0 < 0.0), "{d:?}");
        }
    }

    /// τ_f feeds nothing back (A's third column is zero), so the (3,3) entry of the
    /// Riccati equation is `P₃₃ − (Bᵀ S)₃² / Q = 0`: K_f = √(P₃₃ / Q) for every plant. With
    /// the paper's weights that is √(1/30) = 0.183, its "K_f = 0.18".
    #[test]
    fn integral_gain_is_the_square_root_of_its_weight_over_q() {
        for c in fixture() {
            let (plant, weights) = plant(&c);
            let d = design(&plant, &weights).unwrap();
            let closed = (weights.state[2] / weights.input).sqrt();
            assert!(
                (d.kf - closed).abs() < 1e-8 * closed,
                "{} vs {closed}",
                d.kf
            );
        }
        let (p, _) = plant(&fixture()[1]);
        let d = design(&p, &DesignWeights::ITO_2017).unwrap();
        assert!((d.kf - 0.18).abs() < 0.005, "{}", d.kf);
    }

    /// What plant the paper's Sec. 4.3 gains (K_d 0.2, K_p 28.2) are optimal for, with the
    /// simulated Gifu biped's M L and foot: half its inertia about the ankle (0.115 kg m²)
    /// and 44 times its ankles' friction (0.6 N m s/rad). The README quotes this.
    #[test]
    fn the_papers_gains_are_optimal_for_an_implausible_plant() {
        let p = DesignPlant {
            body_mass: 3.602,
            com_distance: 0.1687,
            body_inertia: 0.0558,
            foot_half_length: 0.08,
            friction: 26.5,
            gravity: 9.81,
        };
        let d = design(&p, &DesignWeights::ITO_2017).unwrap();
        assert!(
            (d.kp - 28.2).abs() < 0.1 && (d.kd - 0.2).abs() < 0.01,
            "{d:?}"
        );
    }

    /// With no weight on τ_f its integrator (eigenvalue 0) is invisible to the cost: the
    /// optimal law leaves it on the imaginary axis, so there is no stabilising solution,
    /// and the design says so rather than return gains that do not integrate.
    #[test]
    fn an_unweighted_integral_has_no_stabilising_design() {
        let e = gifu_with([1000.0, 1.0, 0.0], 30.0).unwrap_err();
        assert!(
            matches!(e, GainDesignError::NoStabilisingSolution { .. }),
            "{e}"
        );
    }

    #[test]
    fn bad_plants_are_named() {
        let (p, w) = plant(&fixture()[0]);
        let e = design(
            &DesignPlant {
                body_inertia: f64::NAN,
                ..p
            },
            &w,
        )
        .unwrap_err();
        assert!(e.to_string().contains("body_inertia = NaN"), "{e}");
        let e = design(
            &DesignPlant {
                friction: -1.0,
                ..p
            },
            &w,
        )
        .unwrap_err();
        assert!(e.to_string().contains("friction = -1"), "{e}");
        let e = design(&p, &DesignWeights { input: 0.0, ..w }).unwrap_err();
        assert!(e.to_string().contains("input weight Q = 0"), "{e}");
    }

    /// With no weight on θ and θ̇ the cost does not see the pendulum's unstable mode; the
    /// stabilising solution must still be found (it mirrors the unstable pole).
    #[test]
    fn unweighted_angle_is_still_stabilised() {
        let d = gifu_with([0.0, 0.0, 1.0], 1.0).unwrap();
        assert!(d.closed_loop.iter().all(|e| e.0 < 0.0), "{d:?}");
    }

    #[test]
    fn triple_pole_gains_give_a_triple_root_of_eq15() {
        use crate::disturbance::slope_force;
        use crate::stability::{analyse, StabilityInput};
        let plant = DesignPlant {
            body_mass: 4.0,
            com_distance: 0.15,
            body_inertia: 0.09,
            foot_half_length: 0.06,
            friction: 0.0,
            gravity: 9.81,
        };
        let g = triple_pole(&plant, 0.1, 14.0).unwrap();
        let d = slope_force(0.1, 4.0, 9.81);
        let r = analyse(&StabilityInput {
            body_mass: 4.0,
            com_distance: 0.15,
            body_inertia: 0.09,
            foot_half_length: 0.06,
            gravity: 9.81,
            kd: g.kd,
            kp: g.kp,
            kf: g.kf,
            theta_d: 0.0,
            fx: d.fx,
            fy: d.fy,
            rho: 1.0,
        });
        let [p3, p2, p1, p0] = r.coefficients;
        let w = 14.0;
        for (got, want) in [
            (p2 / p3, 3.0 * w),
            (p1 / p3, 3.0 * w * w),
            (p0 / p3, w * w * w),
        ] {
            assert!((got - want).abs() < 1e-9 * want, "{got} vs {want}");
        }
        assert!(r.routh_hurwitz_stable);
        assert!(matches!(
            triple_pole(&plant, 0.1, 0.0),
            Err(GainDesignError::NotPositive { name: "omega", .. })
        ));
    }
}
