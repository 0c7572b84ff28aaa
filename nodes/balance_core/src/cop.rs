//! Centre of pressure and normal force from load cells (Ito 2017 eq. 16 and its N-cell
//! extension of Sec. 4.1): `P = sum(f_i r_i) / sum(f_i)`, per foot and in total, after a
//! per-cell tare offset and gain. Bad input gives an invalid result that says why.

/// One configured load cell.
#[derive(Debug, Clone, PartialEq)]
pub struct CellConfig {
    pub name: String,
    /// Which foot the cell belongs to.
    pub foot: String,
    /// Position in the CoP frame [m] (x forward, y left).
    pub x: f64,
    pub y: f64,
    /// `force = gain * (raw - offset)`.
    pub offset: f64,
    pub gain: f64,
}

/// The CoP of one foot.
#[derive(Debug, Clone, PartialEq)]
pub struct FootCop {
    pub name: String,
    pub x: f64,
    pub y: f64,
    pub normal_force: f64,
    pub contact: bool,
}

/// A CoP estimate; `Err` says why there is none.
#[derive(Debug, Clone, PartialEq)]
pub struct CopEstimate {
    pub x: f64,
    pub y: f64,
    pub normal_force: f64,
    pub feet: Vec<FootCop>,
}

/// Why no CoP could be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CopError {
    #[error("load cell `{name}` reads {value}: not a finite number")]
    NotFinite { name: String, value: f64 },
    #[error("load cell `{name}` reads {value} N: outside the plausible range [{min}, {max}] N")]
    OutOfRange {
        name: String,
        value: f64,
        min: f64,
        max: f64,
    },
    #[error("load cell `{0}` is configured but missing from the message")]
    Missing(String),
    #[error("load cell `{0}` is not configured (known: {1})")]
    Unknown(String, String),
    #[error("load cell `{0}` appears twice in the message")]
    Duplicate(String),
    #[error("no foot in contact: total normal force {total:.3} N is below the contact threshold {threshold} N")]
    NoContact { total: f64, threshold: f64 },
}

/// The estimator: configured cells, contact threshold and plausible force range.
#[derive(Debug, Clone)]
pub struct CopEstimator {
    pub cells: Vec<CellConfig>,
    pub feet: Vec<String>,
    /// A foot is in contact when its normal force exceeds this [N].
    pub contact_threshold: f64,
    /// Readings outside [min_force, max_force] are rejected (sensor fault, overload).
    pub min_force: f64,
    pub max_force: f64,
    /// Allow cells in the message that are not configured (ignored) instead of an error.
    pub ignore_unknown: bool,
}

impl CopEstimator {
    pub fn new(
        cells: Vec<CellConfig>,
        contact_threshold: f64,
        min_force: f64,
        max_force: f64,
    ) -> Self {
        let mut feet: Vec<String> = Vec::new();
        for c in &cells {
            if !feet.contains(&c.foot) {
                feet.push(c.foot.clone());
            }
        }
        Self {
            cells,
            feet,
            contact_threshold,
            min_force,
            max_force,
            ignore_unknown: false,
        }
    }

    /// Computes the CoP from `(name, raw force)` readings. `scratch` holds the forces in
    /// configured order and is reused (no allocation per call once sized).
    pub fn estimate(
        &self,
        readings: &[(&str, f64)],
        scratch: &mut Vec<Option<f64>>,
    ) -> Result<CopEstimate, CopError> {
        scratch.clear();
        scratch.resize(self.cells.len(), None);
        for (name, raw) in readings {
            let Some(i) = self.cells.iter().position(|c| c.name == *name) else {
                if self.ignore_unknown {
                    continue;
                }
                let known: Vec<&str> = self.cells.iter().map(|c| c.name.as_str()).collect();
                return Err(CopError::Unknown(name.to_string(), known.join(", ")));
            };
            if !raw.is_finite() {
                return Err(CopError::NotFinite {
                    name: name.to_string(),
                    value: *raw,
                });
            }
            if scratch[i].is_some() {
                return Err(CopError::Duplicate(name.to_string()));
            }
            let c = &self.cells[i];
            let f = c.gain * (raw - c.offset);
            if f < self.min_force || f > self.max_force {
                return Err(CopError::OutOfRange {
                    name: name.to_string(),
                    value: f,
                    min: self.min_force,
                    max: self.max_force,
                });
            }
            scratch[i] = Some(f);
        }
        if let Some(i) = scratch.iter().position(Option::is_none) {
            return Err(CopError::Missing(self.cells[i].name.clone()));
        }
        let mut feet = Vec::with_capacity(self.feet.len());
        let (mut fx, mut fy, mut ft) = (0.0, 0.0, 0.0);
        for foot in &self.feet {
            let (mut sx, mut sy, mut sf) = (0.0, 0.0, 0.0);
            for (c, f) in self.cells.iter().zip(scratch.iter()) {
                if &c.foot == foot {
                    let f = f.unwrap_or(0.0);
                    sx += f * c.x;
                    sy += f * c.y;
                    sf += f;
                }
            }
            let contact = sf > self.contact_threshold;
            let (x, y) = if contact {
                (sx / sf, sy / sf)
            } else {
                (f64::NAN, f64::NAN)
            };
            feet.push(FootCop {
                name: foot.clone(),
                x,
                y,
                normal_force: sf,
                contact,
            });
            if contact {
                fx += sx;
                fy += sy;
                ft += sf;
            }
        }
        if !feet.iter().any(|f| f.contact) {
            let total: f64 = feet.iter().map(|f| f.normal_force).sum();
            return Err(CopError::NoContact {
                total,
                threshold: self.contact_threshold,
            });
        }
        Ok(CopEstimate {
            x: fx / ft,
            y: fy / ft,
            normal_force: ft,
            feet,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(name: &str, foot: &str, x: f64, y: f64) -> CellConfig {
        CellConfig {
            name: name.into(),
            foot: foot.into(),
            x,
            y,
            offset: 0.0,
            gain: 1.0,
        }
    }

    fn two_cells() -> CopEstimator {
        CopEstimator::new(
            vec![
                cell("heel", "foot", -0.06, 0.0),
                cell("toe", "foot", 0.06, 0.0),
            ],
            1.0,
            -1.0,
            500.0,
        )
    }

    #[test]
    fn two_cells_is_eq16() {
        let e = two_cells();
        let (fh, ft) = (12.0, 28.0);
        let r = e
            .estimate(&[("heel", fh), ("toe", ft)], &mut Vec::new())
            .unwrap();
        assert!((r.x - (ft - fh) * 0.06 / (ft + fh)).abs() < 1e-15);
        assert_eq!(r.normal_force, 40.0);
        // eq. 18: P = -K_w (F_H - F_T), K_w = l / (F_T + F_H)
        assert!((r.x + 0.06 / 40.0 * (fh - ft)).abs() < 1e-15);
    }

    #[test]
    fn eight_cells_two_feet() {
        let mut cells = Vec::new();
        for (foot, y0) in [("left", 0.05), ("right", -0.05)] {
            for (i, (x, y)) in [(0.08, 0.03), (0.08, -0.03), (-0.08, 0.03), (-0.08, -0.03)]
                .iter()
                .enumerate()
            {
                cells.push(cell(&format!("{foot}_{i}"), foot, *x, y0 + y));
            }
        }
        let e = CopEstimator::new(cells, 1.0, -1.0, 500.0);
        let forces = [10.0, 10.0, 10.0, 10.0, 30.0, 10.0, 0.0, 0.0];
        let names: Vec<String> = e.cells.iter().map(|c| c.name.clone()).collect();
        let readings: Vec<(&str, f64)> = names.iter().map(|s| s.as_str()).zip(forces).collect();
        let r = e.estimate(&readings, &mut Vec::new()).unwrap();
        assert!((r.feet[0].x).abs() < 1e-15);
        assert!((r.feet[0].y - 0.05).abs() < 1e-15);
        assert!((r.feet[1].x - 0.08).abs() < 1e-15);
        let want_x: f64 = e
            .cells
            .iter()
            .zip(forces)
            .map(|(c, f)| c.x * f)
            .sum::<f64>()
            / 80.0;
        assert!((r.x - want_x).abs() < 1e-15);
    }

    #[test]
    fn tare_and_gain() {
        let mut e = two_cells();
        e.cells[0].offset = 2.0;
        e.cells[0].gain = 2.0;
        let r = e
            .estimate(&[("heel", 12.0), ("toe", 20.0)], &mut Vec::new())
            .unwrap();
        assert_eq!(r.normal_force, 40.0);
        assert!(r.x.abs() < 1e-15);
    }

    #[test]
    fn bad_input_is_an_error_naming_the_cell() {
        let e = two_cells();
        let s = &mut Vec::new();
        assert_eq!(
            e.estimate(&[("heel", f64::NAN), ("toe", 1.0)], s)
                .unwrap_err()
                .to_string(),
            "load cell `heel` reads NaN: not a finite number"
        );
        assert!(
            matches!(e.estimate(&[("heel", 10.0)], s), Err(CopError::Missing(n)) if n == "toe")
        );
        assert!(matches!(
            e.estimate(&[("heel", 1.0), ("toe", 1.0), ("mid", 1.0)], s),
            Err(CopError::Unknown(..))
        ));
        assert!(matches!(
            e.estimate(&[("heel", 1.0), ("heel", 1.0)], s),
            Err(CopError::Duplicate(..))
        ));
        assert!(matches!(
            e.estimate(&[("heel", 1e6), ("toe", 1.0)], s),
            Err(CopError::OutOfRange { .. })
        ));
        assert!(matches!(
            e.estimate(&[("heel", 0.2), ("toe", 0.3)], s),
            Err(CopError::NoContact { .. })
        ));
    }
}
