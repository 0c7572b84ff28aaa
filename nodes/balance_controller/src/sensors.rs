//! Direct sensor inputs (`inputs: sensors`): θ and θ̇ from `joint_states`, the CoP and the
//! normal force from the heel and toe cells of `load_cells` (Ito eq. 16 with the cells at
//! ∓l), with the cop_estimator's checks. Nothing here allocates unless a sample is bad.

use balance_msgs::{JointState, LoadCellArray};

/// The plausible range of one cell [N], as cop_estimator's defaults.
const MIN_FORCE: f64 = -50.0;
const MAX_FORCE: f64 = 2000.0;

/// Position and velocity of joint `name`, finite.
pub fn joint(msg: &JointState, name: &str) -> Result<(f64, f64), String> {
    let i = msg.name.iter().position(|n| n == name).ok_or_else(|| {
        format!(
            "joint_states has no joint `{name}` (joints: {:?})",
            msg.name
        )
    })?;
    match (msg.position.get(i), msg.velocity.get(i)) {
        (Some(q), Some(v)) if q.is_finite() && v.is_finite() => Ok((*q, *v)),
        (q, v) => Err(format!(
            "joint_states joint `{name}`: position {q:?}, velocity {v:?}: expected finite numbers"
        )),
    }
}

/// `(cop, normal force)` from the heel and toe cells; `half_length` is l.
pub fn cop(
    msg: &LoadCellArray,
    heel: &str,
    toe: &str,
    half_length: f64,
    contact_threshold: f64,
) -> Result<(f64, f64), String> {
    let read = |name: &str| -> Result<f64, String> {
        let mut found = msg.cells.iter().filter(|c| c.name == name);
        let c = found
            .next()
            .ok_or_else(|| format!("load cell `{name}` is missing from load_cells"))?;
        if found.next().is_some() {
            return Err(format!("load cell `{name}` appears twice in load_cells"));
        }
        if !c.force.is_finite() {
            return Err(format!(
                "load cell `{name}` reads {}: not a finite number",
                c.force
            ));
        }
        if !(MIN_FORCE..=MAX_FORCE).contains(&c.force) {
            return Err(format!(
                "load cell `{name}` reads {} N: outside the plausible range [{MIN_FORCE}, {MAX_FORCE}] N",
                c.force
            ));
        }
        Ok(c.force)
    };
    let (h, t) = (read(heel)?, read(toe)?);
    let n = h + t;
    if n <= contact_threshold {
        return Err(format!(
            "no contact: F_H + F_T = {n:.3} N is below the contact threshold {contact_threshold} N"
        ));
    }
    Ok(((t - h) * half_length / n, n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use balance_msgs::LoadCell;

    fn cells(h: f64, t: f64) -> LoadCellArray {
        LoadCellArray {
            cells: vec![
                LoadCell {
                    name: "heel".into(),
                    force: h,
                },
                LoadCell {
                    name: "toe".into(),
                    force: t,
                },
            ],
            ..Default::default()
        }
    }

    #[test]
    fn eq16_and_the_checks() {
        let (c, n) = cop(&cells(10.0, 30.0), "heel", "toe", 0.06, 1.0).unwrap();
        assert!((c - 0.03).abs() < 1e-15 && n == 40.0);
        assert!(cop(&cells(f64::NAN, 30.0), "heel", "toe", 0.06, 1.0)
            .unwrap_err()
            .contains("finite"));
        assert!(cop(&cells(0.2, 0.3), "heel", "toe", 0.06, 1.0)
            .unwrap_err()
            .contains("no contact"));
        assert!(cop(&cells(5e3, 0.3), "heel", "toe", 0.06, 1.0)
            .unwrap_err()
            .contains("range"));
        assert!(cop(&cells(1.0, 3.0), "heel", "ball", 0.06, 1.0)
            .unwrap_err()
            .contains("`ball`"));
    }
}
