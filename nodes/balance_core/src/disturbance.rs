//! External force on the body (Ito 2017 Sec. 3.1): a slope of angle alpha is the force
//! `F_x = M g sin(alpha)`, `F_y = M g (1 - cos(alpha))` (eq. 21); a constant force is given
//! directly. Both scale with a profile in time: zero before `start_time`, a linear ramp over
//! `ramp_time` (Fig. 8), or a piecewise-linear list of (time, value) breakpoints (Sec. 4.2).

/// What the disturbance is.
#[derive(Debug, Clone, PartialEq)]
pub enum DisturbanceKind {
    None,
    /// A slope of `angle` rad (eq. 21).
    Slope {
        angle: f64,
    },
    /// A constant force on the body's CoM [N].
    Force {
        fx: f64,
        fy: f64,
    },
}

/// How it changes in time.
#[derive(Debug, Clone, PartialEq)]
pub enum Profile {
    /// 0 before `start`, rising linearly to 1 over `ramp` seconds (a step when `ramp` is 0).
    Onset { start: f64, ramp: f64 },
    /// Piecewise-linear through `(t, value)` points, held constant outside them. For a
    /// slope the value is the angle in rad; for a force, the factor on (fx, fy).
    Piecewise(Vec<(f64, f64)>),
}

/// A disturbance: kind and profile.
#[derive(Debug, Clone, PartialEq)]
pub struct Disturbance {
    pub kind: DisturbanceKind,
    pub profile: Profile,
}

/// The disturbance at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DisturbanceValue {
    pub fx: f64,
    pub fy: f64,
    /// Slope angle [rad] (0 for a force).
    pub slope: f64,
}

impl Disturbance {
    pub fn none() -> Self {
        Self {
            kind: DisturbanceKind::None,
            profile: Profile::Onset {
                start: 0.0,
                ramp: 0.0,
            },
        }
    }

    /// The slope angle α at time `t` [rad] (0 for a force disturbance): what Fig. 8a
    /// plots, independent of the body it acts on.
    pub fn slope_angle(&self, t: f64) -> f64 {
        match (&self.kind, &self.profile) {
            (DisturbanceKind::Slope { angle }, Profile::Onset { start, ramp }) => {
                angle * onset(t, *start, *ramp)
            }
            (DisturbanceKind::Slope { .. }, Profile::Piecewise(pts)) => piecewise(pts, t),
            _ => 0.0,
        }
    }

    /// The force on a body of mass `body_mass` at time `t`.
    pub fn at(&self, t: f64, body_mass: f64, gravity: f64) -> DisturbanceValue {
        match (&self.kind, &self.profile) {
            (DisturbanceKind::None, _) => DisturbanceValue::default(),
            (DisturbanceKind::Slope { .. }, _) => {
                slope_force(self.slope_angle(t), body_mass, gravity)
            }
            (DisturbanceKind::Force { fx, fy }, p) => {
                let k = match p {
                    Profile::Onset { start, ramp } => onset(t, *start, *ramp),
                    Profile::Piecewise(pts) => piecewise(pts, t),
                };
                DisturbanceValue {
                    fx: fx * k,
                    fy: fy * k,
                    slope: 0.0,
                }
            }
        }
    }
}

/// Eq. 21.
pub fn slope_force(alpha: f64, body_mass: f64, gravity: f64) -> DisturbanceValue {
    let w = body_mass * gravity;
    DisturbanceValue {
        fx: w * alpha.sin(),
        fy: w * (1.0 - alpha.cos()),
        slope: alpha,
    }
}

fn onset(t: f64, start: f64, ramp: f64) -> f64 {
    if t < start {
        0.0
    } else if ramp <= 0.0 || t >= start + ramp {
        1.0
    } else {
        (t - start) / ramp
    }
}

fn piecewise(pts: &[(f64, f64)], t: f64) -> f64 {
    match pts {
        [] => 0.0,
        [(_, v)] => *v,
        _ => {
            if t <= pts[0].0 {
                return pts[0].1;
            }
            for w in pts.windows(2) {
                let ((t0, v0), (t1, v1)) = (w[0], w[1]);
                if t <= t1 {
                    return if t1 > t0 {
                        v0 + (v1 - v0) * (t - t0) / (t1 - t0)
                    } else {
                        v1
                    };
                }
            }
            pts[pts.len() - 1].1
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_is_eq21_and_ramps() {
        let d = Disturbance {
            kind: DisturbanceKind::Slope { angle: 0.3 },
            profile: Profile::Onset {
                start: 1.0,
                ramp: 2.0,
            },
        };
        assert_eq!(d.at(0.5, 4.0, 9.81), DisturbanceValue::default());
        let v = d.at(2.0, 4.0, 9.81);
        assert!((v.slope - 0.15).abs() < 1e-12);
        assert!((v.fx - 4.0 * 9.81 * 0.15f64.sin()).abs() < 1e-12);
        assert!((v.fy - 4.0 * 9.81 * (1.0 - 0.15f64.cos())).abs() < 1e-12);
        assert!((d.at(5.0, 4.0, 9.81).slope - 0.3).abs() < 1e-12);
    }

    #[test]
    fn piecewise_slope_flattens() {
        let d = Disturbance {
            kind: DisturbanceKind::Slope { angle: 0.0 },
            profile: Profile::Piecewise(vec![(10.0, 0.11), (10.5, 0.0)]),
        };
        assert_eq!(d.at(3.0, 4.0, 9.81).slope, 0.11);
        assert!((d.at(10.25, 4.0, 9.81).slope - 0.055).abs() < 1e-12);
        assert_eq!(d.at(11.0, 4.0, 9.81).slope, 0.0);
    }
}
