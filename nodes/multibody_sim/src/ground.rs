//! The ground: a plane through a pivot whose slope may change with time, as the board of
//! Ito 2017 Sec. 4.2 tilted by a support that is pulled away. The board turns about the
//! pivot by a pitch (about the world y axis; positive: the ground falls toward +x) and
//! then a roll (about the board's x axis), each a piecewise-linear function of time given
//! by key frames. Flat-topped blocks may raise it in places (a step under one foot: the
//! contact points of Hyon 2007 need not lie in one plane).

use nalgebra::{Rotation3, Vector3};

/// One key frame of the slope: from `t` on the angles move linearly to the next key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlopeKey {
    pub t: f64,
    /// Rotation about the world y axis [rad]: positive tilts the board so that the
    /// ground rises toward −x (a robot facing +x stands on a downhill slope).
    pub pitch: f64,
    /// Rotation about the board's x axis [rad].
    pub roll: f64,
}

/// The ground plane.
#[derive(Debug, Clone)]
pub struct Ground {
    /// A point of the plane on the board's axis of rotation.
    pub pivot: Vector3<f64>,
    /// Key frames, sorted by time; before the first and after the last the slope holds.
    pub keys: Vec<SlopeKey>,
    /// Blocks on the board, raising the surface over their footprint.
    pub blocks: Vec<Block>,
}

/// A flat-topped block on the board: over `x` × `y` (board coordinates, from the pivot
/// [m]) the surface is `height` higher. Only contact points meet the ground, so its sides
/// are not modelled: a point that moves onto a block from the side is lifted onto it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Block {
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub height: f64,
}

impl Ground {
    /// A flat ground at height 0.
    pub fn flat() -> Self {
        Self::constant(0.0, 0.0)
    }

    /// A board at a constant slope through the origin.
    pub fn constant(pitch: f64, roll: f64) -> Self {
        Self {
            pivot: Vector3::zeros(),
            blocks: Vec::new(),
            keys: vec![SlopeKey {
                t: 0.0,
                pitch,
                roll,
            }],
        }
    }

    /// Angles and their rates at time `t`.
    fn angles(&self, t: f64) -> (f64, f64, f64, f64) {
        let k = &self.keys;
        let Some(first) = k.first() else {
            return (0.0, 0.0, 0.0, 0.0);
        };
        if t <= first.t {
            return (first.pitch, first.roll, 0.0, 0.0);
        }
        for w in k.windows(2) {
            let (a, b) = (w[0], w[1]);
            if t < b.t {
                let span = b.t - a.t;
                let s = (t - a.t) / span;
                let (dp, dr) = ((b.pitch - a.pitch) / span, (b.roll - a.roll) / span);
                return (
                    a.pitch + s * (b.pitch - a.pitch),
                    a.roll + s * (b.roll - a.roll),
                    dp,
                    dr,
                );
            }
        }
        let last = k[k.len() - 1];
        (last.pitch, last.roll, 0.0, 0.0)
    }

    /// The board's pitch and roll at `t` [rad].
    pub fn slope(&self, t: f64) -> (f64, f64) {
        let (p, r, _, _) = self.angles(t);
        (p, r)
    }

    /// The board's orientation at `t`: Ry(pitch) Rx(roll).
    pub fn rotation(&self, t: f64) -> Rotation3<f64> {
        let (p, r, _, _) = self.angles(t);
        Rotation3::from_axis_angle(&Vector3::y_axis(), p)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), r)
    }

    /// The board's angular velocity at `t` (world frame).
    pub fn angular_velocity(&self, t: f64) -> Vector3<f64> {
        let (p, _, dp, dr) = self.angles(t);
        Vector3::y() * dp + Rotation3::from_axis_angle(&Vector3::y_axis(), p) * Vector3::x() * dr
    }

    /// The plane's unit normal (up, out of the ground) at `t`.
    pub fn normal(&self, t: f64) -> Vector3<f64> {
        self.rotation(t) * Vector3::z()
    }

    /// How far world point `p` is above the plane at `t` (negative: below it).
    pub fn height(&self, p: &Vector3<f64>, t: f64) -> f64 {
        let h = self.normal(t).dot(&(p - self.pivot));
        if self.blocks.is_empty() {
            return h;
        }
        let b = self.to_board(p, t);
        h - self.block_height(b.x, b.y)
    }

    /// How high the blocks raise the surface at board coordinates `x`, `y` (the highest
    /// block there; 0 off every block).
    pub fn block_height(&self, x: f64, y: f64) -> f64 {
        self.blocks
            .iter()
            .filter(|k| (k.x.0..=k.x.1).contains(&x) && (k.y.0..=k.y.1).contains(&y))
            .map(|k| k.height)
            .fold(0.0, f64::max)
    }

    /// The velocity of the board's material point at world point `p`.
    pub fn velocity_at(&self, p: &Vector3<f64>, t: f64) -> Vector3<f64> {
        self.angular_velocity(t).cross(&(p - self.pivot))
    }

    /// World point `p` in the board's own coordinates (they move with it) and back.
    pub fn to_board(&self, p: &Vector3<f64>, t: f64) -> Vector3<f64> {
        self.rotation(t).inverse() * (p - self.pivot)
    }

    pub fn from_board(&self, b: &Vector3<f64>, t: f64) -> Vector3<f64> {
        self.rotation(t) * b + self.pivot
    }

    /// The slope's angle from horizontal at `t` [rad].
    pub fn inclination(&self, t: f64) -> f64 {
        self.normal(t).z.clamp(-1.0, 1.0).acos()
    }

    /// Checks the key frames: finite and in increasing time.
    pub fn check(&self) -> Result<(), String> {
        for w in self.keys.windows(2) {
            if w[1].t <= w[0].t {
                return Err(format!(
                    "slope key frames at {} s and {} s: expected increasing times",
                    w[0].t, w[1].t
                ));
            }
        }
        if self
            .keys
            .iter()
            .any(|k| !(k.t.is_finite() && k.pitch.is_finite() && k.roll.is_finite()))
            || !self.pivot.iter().all(|x| x.is_finite())
        {
            return Err("slope key frames and pivot: expected finite numbers".into());
        }
        for (i, k) in self.blocks.iter().enumerate() {
            let finite = [k.x.0, k.x.1, k.y.0, k.y.1, k.height]
                .iter()
                .all(|v| v.is_finite());
            if !finite || k.x.0 >= k.x.1 || k.y.0 >= k.y.1 || k.height < 0.0 {
                return Err(format!(
                    "ground block {i} ({k:?}): expected finite ranges from low to high and a height >= 0"
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_board_that_flattens_turns_at_the_keyed_rate() {
        let g = Ground {
            blocks: Vec::new(),
            pivot: Vector3::new(0.5, 0.0, 0.0),
            keys: vec![
                SlopeKey {
                    t: 10.0,
                    pitch: 0.11,
                    roll: 0.0,
                },
                SlopeKey {
                    t: 11.0,
                    pitch: 0.0,
                    roll: 0.0,
                },
            ],
        };
        assert!((g.inclination(5.0) - 0.11).abs() < 1e-12);
        assert!((g.inclination(10.5) - 0.055).abs() < 1e-12);
        assert!(g.inclination(12.0).abs() < 1e-12);
        assert!((g.angular_velocity(10.5).y + 0.11).abs() < 1e-12);
        // The pivot does not move; a point 1 m before it moves at 0.11 m/s.
        assert!(g.velocity_at(&g.pivot, 10.5).norm() < 1e-15);
        let v = g.velocity_at(&(g.pivot - Vector3::x()), 10.5);
        assert!((v.norm() - 0.11).abs() < 1e-12);
        // Board coordinates go and come back.
        let p = Vector3::new(0.1, 0.2, 0.3);
        assert!((g.from_board(&g.to_board(&p, 10.3), 10.3) - p).norm() < 1e-15);
    }

    #[test]
    fn a_block_raises_the_surface_over_its_footprint_only() {
        let mut g = Ground::constant(0.1, 0.0);
        g.blocks.push(Block {
            x: (0.0, 0.2),
            y: (-0.1, 0.1),
            height: 0.04,
        });
        let on = g.from_board(&Vector3::new(0.1, 0.0, 0.05), 0.0);
        let off = g.from_board(&Vector3::new(0.3, 0.0, 0.05), 0.0);
        assert!((g.height(&on, 0.0) - 0.01).abs() < 1e-12);
        assert!((g.height(&off, 0.0) - 0.05).abs() < 1e-12);
        assert!(g.check().is_ok());
        g.blocks[0].x = (0.2, 0.0);
        let e = g.check().unwrap_err();
        assert!(e.contains("ground block 0"), "{e}");
    }
}
