//! The optimal distribution of a desired ground applied force (GAF) over the contact
//! points through a desired CoP (Hyon 2007 Sec. II-C): the normal forces by the
//! pseudo-inverse of the contact-force distribution matrix A_z (eqs. 21–22, weighted as
//! in footnote 2), the horizontal forces by A_x and A_y (eqs. 23–26) or, with a yaw
//! moment to generate, by C = [A_x; A_y; B] (eqs. 36–39). Positions are relative to the
//! CoM, world-aligned; forces are those the robot applies to the ground (a supporting
//! normal force is negative).

use super::hull::Hull;
use nalgebra::{Matrix3, SMatrix, SVector, Vector2, Vector3};

/// Why a distribution cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DistributionError {
    #[error("{what}: the contact points do not span it (A W⁻¹ Aᵀ is singular: fewer than 3 points, or all on one line)")]
    Degenerate { what: &'static str },
    #[error(
        "weights: {got} values for {points} contact points, each expected positive and finite"
    )]
    Weights { got: usize, points: usize },
}

/// y of the W-weighted least-norm solution x = W⁻¹ Aᵀ y, y = (A W⁻¹ Aᵀ)⁻¹ b, of A x = b,
/// for an A whose column k is `column(k)` and W⁻¹'s k-th entry `w_inv(k)`; then x_k =
/// w_inv(k) column(k) · y. A has R rows (3, 2 or 5 here) and any number of columns, so the
/// Gram matrix A W⁻¹ Aᵀ is R × R on the stack and its Cholesky factor too: no allocation.
fn weighted_pinv_dual<const R: usize>(
    columns: usize,
    column: impl Fn(usize) -> SVector<f64, R>,
    w_inv: impl Fn(usize) -> f64,
    b: &SVector<f64, R>,
    what: &'static str,
) -> Result<SVector<f64, R>, DistributionError> {
    let mut gram = SMatrix::<f64, R, R>::zeros();
    for k in 0..columns {
        let a = column(k);
        gram += a * a.transpose() * w_inv(k);
    }
    Ok(gram
        .cholesky()
        .ok_or(DistributionError::Degenerate { what })?
        .solve(b))
}

/// Reused storage for [`unilateral_region_in`]: once grown to the contact count, a cycle
/// allocates nothing.
#[derive(Debug, Clone, Default)]
pub struct RegionWorkspace {
    /// Each point's half-plane g_i(x, y) = c_i · [x, y, 1] ≥ 0.
    c: Vec<Vector3<f64>>,
    /// Where two half-planes' edges meet inside all the others.
    corners: Vec<Vector2<f64>>,
    sorted: Vec<Vector2<f64>>,
}

/// The desired CoPs (relative to the CoM) at which the normal-force distribution (eq. 22,
/// weighted as `distribute` weights it) pushes on every contact point: a convex polygon
/// inside the supporting hull. Eq. 22 is linear in the CoP, f̄_zSi = g_i(x_P, y_P) f̄_zP
/// with g_i = w_i⁻¹ a_iᵀ (A_z W⁻¹ A_zᵀ)⁻¹ [x_P, y_P, 1]ᵀ and a_i = [x_i, y_i, 1], so with a
/// downward GAF each point asks for a push exactly where g_i ≥ 0: the polygon is the
/// intersection of those half-planes. The paper's remark that a CoP inside the hull keeps
/// every force unilateral (after eq. 22) does not hold near the hull's edge: with two
/// feet side by side, a CoP at one foot's outer edge asks the far corners to pull.
pub fn unilateral_region(
    points: &[Vector3<f64>],
    weights: &[f64],
) -> Result<Hull, DistributionError> {
    let mut region = Hull::default();
    unilateral_region_in(
        points,
        weights,
        &mut RegionWorkspace::default(),
        &mut region,
    )?;
    Ok(region)
}

/// [`unilateral_region`] into `region`, with `ws`'s storage; `region` is unspecified on
/// an error.
pub fn unilateral_region_in(
    points: &[Vector3<f64>],
    weights: &[f64],
    ws: &mut RegionWorkspace,
    region: &mut Hull,
) -> Result<(), DistributionError> {
    let w_inv = |i: usize| 1.0 / weights.get(i).copied().unwrap_or(1.0);
    let mut gram = Matrix3::zeros();
    for (i, p) in points.iter().enumerate() {
        let a = Vector3::new(p.x, p.y, 1.0);
        gram += a * a.transpose() * w_inv(i);
    }
    let degenerate = DistributionError::Degenerate {
        what: "the unilateral CoP region (A_z, eq. 21)",
    };
    let g_inv = gram.try_inverse().ok_or(degenerate.clone())?;
    // g_i(x, y) = c_i · [x, y, 1].
    let c = &mut ws.c;
    c.clear();
    c.extend(
        points
            .iter()
            .enumerate()
            .map(|(i, p)| g_inv * Vector3::new(p.x, p.y, 1.0) * w_inv(i)),
    );
    let scale = c.iter().map(|c| c.norm()).fold(0.0, f64::max);
    ws.corners.clear();
    for (i, ci) in c.iter().enumerate() {
        for cj in &c[i + 1..] {
            let det = ci.x * cj.y - ci.y * cj.x;
            if det.abs() <= 1e-12 * scale * scale {
                continue; // parallel edges meet nowhere
            }
            let v = Vector2::new(
                (-ci.z * cj.y + cj.z * ci.y) / det,
                (-ci.x * cj.z + cj.x * ci.z) / det,
            );
            if c.iter()
                .all(|c| c.x * v.x + c.y * v.y + c.z >= -1e-9 * scale)
            {
                ws.corners.push(v);
            }
        }
    }
    region.rebuild(ws.corners.iter().copied(), &mut ws.sorted);
    if region.vertices.len() < 3 {
        return Err(degenerate);
    }
    Ok(())
}

/// The desired contact forces f̄_S for a desired GAF `f_p` through the desired CoP
/// `cop` (both relative to the CoM), at contact points `points` (relative to the CoM),
/// weighted by `weights` (empty: all 1). `yaw_moment`: a desired moment T̄_z about the
/// vertical through the CoP (eq. 36, the points taken relative to the CoP), or None for
/// eqs. 25–26.
pub fn distribute(
    points: &[Vector3<f64>],
    weights: &[f64],
    cop: &Vector2<f64>,
    f_p: &Vector3<f64>,
    yaw_moment: Option<f64>,
) -> Result<Vec<Vector3<f64>>, DistributionError> {
    let mut forces = Vec::with_capacity(points.len());
    distribute_into(points, weights, cop, f_p, yaw_moment, &mut forces)?;
    Ok(forces)
}

/// [`distribute`] into `forces` (cleared first; unspecified on an error), allocating
/// nothing once `forces` has grown to the contact count: each pseudo-inverse solves with
/// its R × R Gram matrix (R = 3 for A_z, 2 for A_x and A_y, 5 for C), never forming A.
pub fn distribute_into(
    points: &[Vector3<f64>],
    weights: &[f64],
    cop: &Vector2<f64>,
    f_p: &Vector3<f64>,
    yaw_moment: Option<f64>,
    forces: &mut Vec<Vector3<f64>>,
) -> Result<(), DistributionError> {
    let n = points.len();
    if !(weights.is_empty() || weights.len() == n)
        || weights.iter().any(|w| !(w.is_finite() && *w > 0.0))
    {
        return Err(DistributionError::Weights {
            got: weights.len(),
            points: n,
        });
    }
    let w_inv = |i: usize| 1.0 / weights.get(i).copied().unwrap_or(1.0);
    let p = |i: usize| points.get(i).copied().unwrap_or_else(Vector3::zeros);
    // Eqs. 21–22: A_z's column i is [x_i, y_i, 1].
    let az = |i: usize| Vector3::new(p(i).x, p(i).y, 1.0);
    let bz = Vector3::new(cop.x * f_p.z, cop.y * f_p.z, f_p.z);
    let yz = weighted_pinv_dual(n, az, w_inv, &bz, "normal forces (A_z, eq. 21)")?;
    forces.clear();
    match yaw_moment {
        None => {
            // Eqs. 23–26: each horizontal component has its first moment at the CoP;
            // A_x's column i is [x_i, 1], A_y's [y_i, 1].
            let ax = |i: usize| Vector2::new(p(i).x, 1.0);
            let ay = |i: usize| Vector2::new(p(i).y, 1.0);
            let bx = Vector2::new(cop.x * f_p.x, f_p.x);
            let by = Vector2::new(cop.y * f_p.y, f_p.y);
            let yx = weighted_pinv_dual(n, ax, w_inv, &bx, "horizontal forces (A_x, eq. 23)")?;
            let yy = weighted_pinv_dual(n, ay, w_inv, &by, "horizontal forces (A_y, eq. 24)")?;
            forces.extend(
                (0..n).map(|i| {
                    w_inv(i) * Vector3::new(ax(i).dot(&yx), ay(i).dot(&yy), az(i).dot(&yz))
                }),
            );
        }
        Some(tz) => {
            // Eqs. 37–39: C = [A_x 0; 0 A_y; B] over (f_x; f_y), B = [−(y − y_P), (x − x_P)]:
            // the column of f_xi is [x_i, 1, 0, 0, −(y_i − y_P)], that of f_yi
            // [0, 0, y_i, 1, x_i − x_P]; columns 0..n are the f_x, n..2n the f_y.
            let cx = |i: usize| SVector::<f64, 5>::new(p(i).x, 1.0, 0.0, 0.0, -(p(i).y - cop.y));
            let cy = |i: usize| SVector::<f64, 5>::new(0.0, 0.0, p(i).y, 1.0, p(i).x - cop.x);
            let column = |k: usize| if k < n { cx(k) } else { cy(k - n) };
            let b = SVector::<f64, 5>::new(cop.x * f_p.x, f_p.x, cop.y * f_p.y, f_p.y, tz);
            let y = weighted_pinv_dual(
                2 * n,
                column,
                |k| w_inv(k % n.max(1)),
                &b,
                "horizontal forces with yaw moment (C, eq. 38)",
            )?;
            forces
                .extend((0..n).map(|i| {
                    w_inv(i) * Vector3::new(cx(i).dot(&y), cy(i).dot(&y), az(i).dot(&yz))
                }));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// The 8 sole corners of two feet, 0.8 m below the CoM.
    fn corners() -> Vec<Vector3<f64>> {
        let mut p = Vec::new();
        for y in [-0.16, -0.04, 0.04, 0.16] {
            for x in [-0.1, 0.17] {
                p.push(Vector3::new(x, y, -0.8));
            }
        }
        p
    }

    #[test]
    fn forces_sum_to_the_gaf_with_their_cop_where_asked() {
        let p = corners();
        let f_p = Vector3::new(12.0, -5.0, -927.0);
        let cop = Vector2::new(0.03, -0.02);
        for yaw in [None, Some(4.0)] {
            let f = distribute(&p, &[], &cop, &f_p, yaw).unwrap();
            let total: Vector3<f64> = f.iter().sum();
            assert!((total - f_p).norm() < 1e-9, "eq. 20: {total}");
            let fz: f64 = f.iter().map(|f| f.z).sum();
            let x: f64 = p.iter().zip(&f).map(|(p, f)| p.x * f.z).sum::<f64>() / fz;
            let y: f64 = p.iter().zip(&f).map(|(p, f)| p.y * f.z).sum::<f64>() / fz;
            assert!(
                (x - cop.x).abs() < 1e-12 && (y - cop.y).abs() < 1e-12,
                "eq. 19"
            );
            // Inside the hull with a downward GAF every corner pushes down (unilateral).
            assert!(f.iter().all(|f| f.z < 0.0));
            if let Some(tz) = yaw {
                let t: f64 = p
                    .iter()
                    .zip(&f)
                    .map(|(p, f)| (p.x - cop.x) * f.y - (p.y - cop.y) * f.x)
                    .sum();
                assert!((t - tz).abs() < 1e-9, "eq. 36: {t}");
            }
        }
    }

    #[test]
    fn the_pseudo_inverse_is_the_least_norm_solution_and_weights_shift_the_load() {
        let p = corners();
        let f_p = Vector3::new(0.0, 0.0, -800.0);
        let cop = Vector2::new(0.035, 0.0);
        let f = distribute(&p, &[], &cop, &f_p, None).unwrap();
        // Any other solution of eq. 21 is larger: add a null-space direction of A_z.
        let norm = |f: &[Vector3<f64>]| f.iter().map(|f| f.z * f.z).sum::<f64>();
        let az = DMatrix::from_fn(3, 8, |r, c| [p[c].x, p[c].y, 1.0][r]);
        // r minus its projection on the row space of A_z: a direction A_z does not see.
        let r = DVector::from_fn(8, |i, _| ((i * 7 + 3) % 5) as f64 - 2.0);
        let gram = &az * az.transpose();
        let null = &r - az.transpose() * gram.cholesky().unwrap().solve(&(&az * &r));
        assert!((&az * &null).norm() < 1e-12);
        let other: Vec<Vector3<f64>> = f
            .iter()
            .enumerate()
            .map(|(i, f)| Vector3::new(0.0, 0.0, f.z + 10.0 * null[i]))
            .collect();
        assert!(norm(&other) > norm(&f));
        // Heavier weight on the right foot (y < 0) moves normal load to the left foot.
        let w: Vec<f64> = p
            .iter()
            .map(|p| if p.y < 0.0 { 4.0 } else { 1.0 })
            .collect();
        let fw = distribute(&p, &w, &cop, &f_p, None).unwrap();
        let left = |f: &[Vector3<f64>]| -> f64 {
            p.iter()
                .zip(f)
                .filter(|(p, _)| p.y > 0.0)
                .map(|(_, f)| f.z)
                .sum()
        };
        assert!(left(&fw) < left(&f), "the left foot carries more");
        assert!(
            distribute(&p[..2], &[], &cop, &f_p, None).is_err(),
            "two points span no plane"
        );
    }

    #[test]
    fn the_unilateral_region_is_where_no_corner_pulls() {
        let p = corners();
        for weights in [vec![], vec![1.0, 2.0, 1.0, 0.5, 1.0, 1.0, 3.0, 1.0]] {
            let region = unilateral_region(&p, &weights).unwrap();
            let hull = Hull::of(&p.iter().map(|p| p.xy()).collect::<Vec<_>>());
            let f_p = Vector3::new(0.0, 0.0, -927.0);
            // On a grid over the hull: a CoP in the region gives no pulling force, one
            // outside it (but in the hull) gives at least one.
            let (mut inside, mut outside) = (0, 0);
            for i in 0..=40 {
                for j in 0..=40 {
                    let cop = Vector2::new(
                        -0.1 + 0.27 * i as f64 / 40.0,
                        -0.16 + 0.32 * j as f64 / 40.0,
                    );
                    let f = distribute(&p, &weights, &cop, &f_p, None).unwrap();
                    let pushes = f.iter().all(|f| f.z <= 1e-9);
                    assert!(hull.contains(&cop));
                    if region.contains(&cop) {
                        inside += 1;
                        assert!(pushes, "{cop} in the region pulls: {f:?}");
                    } else {
                        outside += 1;
                        assert!(!pushes, "{cop} outside the region pushes everywhere");
                    }
                }
            }
            // The region is smaller than the hull: both kinds occur.
            assert!(inside > 100 && outside > 100, "{inside} {outside}");
            // Its vertices are where the forces just reach zero.
            for v in &region.vertices {
                let f = distribute(&p, &weights, v, &f_p, None).unwrap();
                assert!(f.iter().all(|f| f.z <= 1e-6) && f.iter().any(|f| f.z.abs() < 1e-6));
            }
        }
    }
}
