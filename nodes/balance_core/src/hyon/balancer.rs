//! The CoP-constrained balancer (Hyon 2007 Sec. III-A): a PD law on the CoM gives the
//! user force f_u (eq. 29), gravity compensation adds M g (eq. 11: f̄_P = f_u + M g), the
//! "simple" ZMP of that GAF (eqs. 30–31) is the desired CoP, and when it leaves the
//! supporting hull (or, with [`CopRegion::Unilateral`], the part of it where the
//! distribution asks every contact point to push) it is moved to that region's edge and
//! the horizontal GAF with it, so that the moment still balances at the CoP (eq. 32).
//!
//! Signs: world frame, z up, g = (0, 0, −g); f̄_P is the force the robot applies to the
//! ground, so M c̈ = M g − f_P (eq. 5) and with f_P = f_u + M g, M c̈ = −f_u (eq. 10). The
//! CoM is then pulled to its target by f_u = K_P (c − c̄) + K_D (ċ − c̄̇): eq. 29 as
//! printed, −K_P(...), has the sign of the opposite convention for f_u and would push
//! it away under eq. 10.

use super::distribution::{unilateral_region_in, RegionWorkspace};
use super::hull::Hull;
use nalgebra::{Vector2, Vector3};

/// Where the desired CoP is kept (eq. 32).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CopRegion {
    /// The supporting hull, as the paper does. Near its edge the distribution (eq. 22)
    /// asks the far contact points to pull: that is what lifts a foot in Figs. 12–13.
    Hull,
    /// Where eq. 22 asks every contact point to push ([`unilateral_region`](super::distribution::unilateral_region)): desired
    /// forces never pull, but the CoP reaches less far (two feet side by side: about half
    /// way to a foot's outer edge).
    Unilateral,
}

/// The balancer's gains (eq. 29) and limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BalanceGains {
    /// Horizontal and vertical CoM stiffness [N/m] and damping [N s/m].
    pub kp_horizontal: f64,
    pub kd_horizontal: f64,
    pub kp_vertical: f64,
    pub kd_vertical: f64,
    /// The least normal force [N] the robot keeps pressing on the ground (the lower
    /// bound on the normal GAF that keeps every contact: Sec. III-A).
    pub min_normal_force: f64,
    /// Where the desired CoP is kept.
    pub cop_region: CopRegion,
}

impl BalanceGains {
    /// Hyon 2007 Sec. III-D's gains: (K_PC, K_DC) = (100, 50) horizontal, (5000, 500)
    /// vertical, with a 50 N least normal force and the CoP anywhere in the support
    /// hull.
    pub const HYON_2007: Self = Self {
        kp_horizontal: 100.0,
        kd_horizontal: 50.0,
        kp_vertical: 5000.0,
        kd_vertical: 500.0,
        min_normal_force: 50.0,
        cop_region: CopRegion::Hull,
    };
}

/// The balancer's view of the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoMState {
    pub com: Vector3<f64>,
    pub com_velocity: Vector3<f64>,
    pub target: Vector3<f64>,
    pub target_velocity: Vector3<f64>,
    pub mass: f64,
    pub gravity: f64,
    /// The sum of the task points' forces f̄_F (eqs. 33–35; zero without tasks): the GAF
    /// is relieved of it before the CoP is placed (eq. 35).
    pub task_force: Vector3<f64>,
}

/// The desired GAF and CoP.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Balance {
    /// f_u after the CoP constraint [N].
    pub f_u: Vector3<f64>,
    /// f̄_P = f_u + M g − Σ f̄_F [N] (eqs. 11, 35): what the contacts apply.
    pub f_p: Vector3<f64>,
    /// The desired CoP, relative to the CoM (z: the support's height below the CoM) [m].
    pub cop: Vector3<f64>,
    /// True when the ZMP of the unconstrained GAF lay outside the region (eq. 32 applied).
    pub constrained: bool,
}

/// Reused storage for [`balance_in`]: once grown to the contact count, a cycle allocates
/// nothing.
#[derive(Debug, Clone, Default)]
pub struct BalanceWorkspace {
    relative: Vec<Vector3<f64>>,
    region: Hull,
    sorted: Vec<Vector2<f64>>,
    unilateral: RegionWorkspace,
}

impl BalanceWorkspace {
    /// The last cycle's contact points relative to the CoM (world-aligned).
    pub fn relative(&self) -> &[Vector3<f64>] {
        &self.relative
    }
}

/// The desired GAF and CoP for the CoM state `s` over contact points `points` (world),
/// whose mean height is the support's, distributed with `weights` (footnote 2; empty:
/// all 1); `gravity_compensation_only` sets f_u = 0 (the robot is then passive:
/// property 2 of Sec. II-B).
pub fn balance(
    s: &CoMState,
    g: &BalanceGains,
    points: &[Vector3<f64>],
    weights: &[f64],
    gravity_compensation_only: bool,
) -> Balance {
    balance_in(
        &mut BalanceWorkspace::default(),
        s,
        g,
        points,
        weights,
        gravity_compensation_only,
    )
}

/// [`balance`] with `ws`'s storage (the law's cycle).
pub fn balance_in(
    ws: &mut BalanceWorkspace,
    s: &CoMState,
    g: &BalanceGains,
    points: &[Vector3<f64>],
    weights: &[f64],
    gravity_compensation_only: bool,
) -> Balance {
    let e = s.com - s.target;
    let de = s.com_velocity - s.target_velocity;
    let mut f_u = if gravity_compensation_only {
        Vector3::zeros()
    } else {
        Vector3::new(
            g.kp_horizontal * e.x + g.kd_horizontal * de.x,
            g.kp_horizontal * e.y + g.kd_horizontal * de.y,
            g.kp_vertical * e.z + g.kd_vertical * de.z,
        )
    };
    let weight = s.mass * s.gravity;
    // Eq. 35, "in advance": what the contacts must apply once the task points apply
    // theirs; the CoP below is that force's.
    f_u -= s.task_force;
    // f_Pz = f_uz − m g must stay at or below −min_normal_force.
    f_u.z = f_u.z.min(weight - g.min_normal_force);
    let f_pz = f_u.z - weight;
    let support_z = points.iter().map(|p| p.z).sum::<f64>() / points.len().max(1) as f64;
    let z_p = support_z - s.com.z;
    // Eq. 30: the reaction through the CoM meets the ground at z_P f_P / f_Pz.
    let zmp = Vector2::new(z_p * f_u.x / f_pz, z_p * f_u.y / f_pz);
    ws.relative.clear();
    ws.relative.extend(points.iter().map(|p| p - s.com));
    let unilateral = g.cop_region == CopRegion::Unilateral
        && unilateral_region_in(&ws.relative, weights, &mut ws.unilateral, &mut ws.region).is_ok();
    if !unilateral {
        // The hull itself, also for points whose unilateral region spans no plane (the
        // distribution refuses them).
        ws.region
            .rebuild(ws.relative.iter().map(|p| p.xy()), &mut ws.sorted);
    }
    let cop = ws.region.clamp(&zmp);
    let constrained = cop != zmp;
    if constrained {
        // Eq. 32: the horizontal GAF that puts the ZMP at the clamped CoP.
        f_u.x = cop.x * f_pz / z_p;
        f_u.y = cop.y * f_pz / z_p;
    }
    Balance {
        f_u: f_u + s.task_force,
        f_p: f_u + Vector3::new(0.0, 0.0, -weight),
        cop: Vector3::new(cop.x, cop.y, z_p),
        constrained,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feet() -> Vec<Vector3<f64>> {
        let mut p = Vec::new();
        for y in [-0.16, -0.04, 0.04, 0.16] {
            for x in [-0.1, 0.17] {
                p.push(Vector3::new(x, y, 0.0));
            }
        }
        p
    }

    const GAINS: BalanceGains = BalanceGains::HYON_2007;

    fn state(com: Vector3<f64>) -> CoMState {
        CoMState {
            com,
            com_velocity: Vector3::zeros(),
            target: Vector3::new(0.0, 0.0, 0.8),
            target_velocity: Vector3::zeros(),
            mass: 94.5,
            gravity: 9.81,
            task_force: Vector3::zeros(),
        }
    }

    #[test]
    fn a_com_ahead_of_its_target_moves_the_cop_further_ahead_pushing_it_back() {
        let b = balance(
            &state(Vector3::new(0.02, 0.0, 0.8)),
            &GAINS,
            &feet(),
            &[],
            false,
        );
        // Ground reaction on the robot −f_P points back; the moment balances at the CoP.
        assert!(b.f_p.x > 0.0 && b.cop.x > 0.0 && !b.constrained);
        assert!(
            (b.cop.x / b.cop.z - b.f_p.x / b.f_p.z).abs() < 1e-12,
            "eq. 30"
        );
        assert!(
            (b.f_p.z + 94.5 * 9.81).abs() < 1e-9,
            "G-comp carries the weight"
        );
    }

    #[test]
    fn a_zmp_outside_the_hull_is_clamped_with_the_gaf() {
        let b = balance(
            &state(Vector3::new(0.5, 0.0, 0.8)),
            &GAINS,
            &feet(),
            &[],
            false,
        );
        assert!(b.constrained);
        // Relative to the CoM at x = 0.5, the front edge x = 0.17 is at −0.33: the CoP
        // lies on the hull's edge and the GAF still points through the CoM (eq. 32).
        assert!((b.cop.x - (0.17 - 0.5)).abs() < 1e-12, "{}", b.cop);
        assert!((b.cop.x / b.cop.z - b.f_p.x / b.f_p.z).abs() < 1e-12);
    }

    #[test]
    fn gravity_compensation_alone_puts_the_cop_under_the_com() {
        let b = balance(
            &state(Vector3::new(0.03, 0.01, 0.7)),
            &GAINS,
            &feet(),
            &[],
            true,
        );
        assert_eq!(b.f_u, Vector3::zeros());
        assert!(b.cop.x.abs() < 1e-15 && b.cop.y.abs() < 1e-15);
        // A CoM far above its target would let go of the ground: f_u is bounded so
        // that the feet stay pressed with the least normal force.
        let mut high = state(Vector3::new(0.0, 0.0, 0.8));
        high.target.z = 0.2;
        let b = balance(&high, &GAINS, &feet(), &[], false);
        assert!((b.f_p.z + GAINS.min_normal_force).abs() < 1e-9, "{}", b.f_p);
    }

    #[test]
    fn a_task_force_is_taken_off_the_gaf_before_the_cop_is_placed() {
        // Eq. 35: a hand exerting 30 N forward leaves the contacts 30 N less forward GAF,
        // and the CoP is that GAF's ZMP (eq. 30).
        let mut s = state(Vector3::new(0.0, 0.0, 0.8));
        s.task_force = Vector3::new(30.0, 0.0, 0.0);
        let b = balance(&s, &GAINS, &feet(), &[], false);
        assert!(
            (b.f_p - Vector3::new(-30.0, 0.0, -94.5 * 9.81)).norm() < 1e-9,
            "{}",
            b.f_p
        );
        assert!((b.f_u - Vector3::zeros()).norm() < 1e-9, "{}", b.f_u);
        assert!((b.cop.x / b.cop.z - b.f_p.x / b.f_p.z).abs() < 1e-12);
        assert!(
            b.cop.x < 0.0,
            "the CoP moves back to push the ground backward"
        );
    }
}
