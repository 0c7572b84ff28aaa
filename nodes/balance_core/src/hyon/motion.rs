//! The motions of Hyon 2007 Figs. 5–6 given "simply by sinusoidal trajectories": the
//! desired CoM height of a balanced squat and the torso orientation, each a raised
//! cosine that starts and ends at rest, and the joint-space PD that makes the torso follow
//! its trajectory on top of the full-body law. The torso's orientation is taken relative
//! to the pelvis (the waist joints), since `kinematic_state` carries no rotational
//! Jacobian of the torso; the reaction of that PD on the legs is not compensated, as in
//! Fig. 5 ("no compensation (42) has been applied"). [`Sine`] and [`Ease`] shape the leg
//! reach of Figs. 7–8: the foot lifted and held, then moved by sinusoids.

use std::f64::consts::TAU;

/// `cycles` periods of `(1 − cos(2π f (t − start))) / 2` from `start`, zero outside: it
/// rises from 0 to 1 and back each period, with zero rate at both ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RaisedCosine {
    pub frequency: f64,
    pub start: f64,
    pub cycles: f64,
}

impl RaisedCosine {
    /// The value and its time derivative at `t`.
    pub fn at(&self, t: f64) -> (f64, f64) {
        let s = t - self.start;
        if self.frequency <= 0.0 || s < 0.0 || s > self.cycles / self.frequency {
            return (0.0, 0.0);
        }
        let w = TAU * self.frequency;
        (0.5 * (1.0 - (w * s).cos()), 0.5 * w * (w * s).sin())
    }
}

/// `cycles` periods of `sin(2π f (t − start))` from `start`, zero outside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sine {
    pub frequency: f64,
    pub start: f64,
    pub cycles: f64,
}

impl Sine {
    /// The value and its time derivative at `t`.
    pub fn at(&self, t: f64) -> (f64, f64) {
        let s = t - self.start;
        if self.frequency <= 0.0 || s < 0.0 || s > self.cycles / self.frequency {
            return (0.0, 0.0);
        }
        let w = TAU * self.frequency;
        ((w * s).sin(), w * (w * s).cos())
    }
}

/// A rise from 0 to 1 over `duration` from `start` by half a cosine, `(1 − cos(π s)) / 2`
/// with s the fraction of the time gone, then held at 1: it starts and ends at rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ease {
    pub start: f64,
    pub duration: f64,
}

impl Ease {
    /// The value and its time derivative at `t`.
    pub fn at(&self, t: f64) -> (f64, f64) {
        if self.duration <= 0.0 {
            return (if t >= self.start { 1.0 } else { 0.0 }, 0.0);
        }
        let s = ((t - self.start) / self.duration).clamp(0.0, 1.0);
        let rate = if s > 0.0 && s < 1.0 {
            0.5 * std::f64::consts::PI / self.duration * (std::f64::consts::PI * s).sin()
        } else {
            0.0
        };
        (0.5 * (1.0 - (std::f64::consts::PI * s).cos()), rate)
    }
}

/// A joint-space PD toward `q0 + amplitude · shape(t)`: the torques to add to the law's.
#[derive(Debug, Clone, PartialEq)]
pub struct PostureSwing {
    pub shape: RaisedCosine,
    /// Joint indices (model order), the posture they are held about and the swing's
    /// amplitude for each [rad].
    pub joints: Vec<usize>,
    pub q0: Vec<f64>,
    pub amplitudes: Vec<f64>,
    pub kp: f64,
    pub kd: f64,
}

impl PostureSwing {
    /// Adds `kp (q_d − q) + kd (q̇_d − q̇)` to `tau` for each swing joint at time `t`.
    pub fn add(&self, t: f64, q: &[f64], qd: &[f64], tau: &mut [f64]) {
        let (s, ds) = self.shape.at(t);
        for (k, &j) in self.joints.iter().enumerate() {
            let (target, rate) = (self.q0[k] + self.amplitudes[k] * s, self.amplitudes[k] * ds);
            if let (Some(q), Some(v), Some(t)) = (q.get(j), qd.get(j), tau.get_mut(j)) {
                *t += self.kp * (target - q) + self.kd * (rate - v);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_raised_cosine_starts_and_ends_at_rest_and_peaks_at_half_period() {
        let c = RaisedCosine {
            frequency: 0.5,
            start: 1.0,
            cycles: 2.0,
        };
        assert_eq!(c.at(0.5), (0.0, 0.0));
        assert_eq!(c.at(1.0), (0.0, 0.0));
        let (v, d) = c.at(2.0);
        assert!((v - 1.0).abs() < 1e-12 && d.abs() < 1e-12);
        let (v, d) = c.at(1.5);
        assert!((v - 0.5).abs() < 1e-12 && (d - 0.5 * std::f64::consts::PI).abs() < 1e-12);
        // The rate is the derivative of the value.
        let h = 1e-6;
        let num = (c.at(1.3 + h).0 - c.at(1.3 - h).0) / (2.0 * h);
        assert!((num - c.at(1.3).1).abs() < 1e-6);
        assert_eq!(c.at(5.0 + 1e-9), (0.0, 0.0));
    }

    #[test]
    fn the_sine_and_the_ease_have_their_derivatives_and_rest_outside() {
        let sine = Sine {
            frequency: 0.2,
            start: 8.0,
            cycles: 2.0,
        };
        let ease = Ease {
            start: 7.0,
            duration: 1.0,
        };
        assert_eq!(sine.at(7.9), (0.0, 0.0));
        assert_eq!(sine.at(18.0 + 1e-9), (0.0, 0.0));
        let (v, _) = sine.at(8.0 + 1.25);
        assert!((v - 1.0).abs() < 1e-12, "a quarter period: {v}");
        assert_eq!(ease.at(6.0), (0.0, 0.0));
        assert_eq!(ease.at(9.0), (1.0, 0.0));
        let (v, d) = ease.at(7.5);
        assert!((v - 0.5).abs() < 1e-12 && (d - 0.5 * std::f64::consts::PI).abs() < 1e-12);
        let h = 1e-6;
        for (f, t) in [
            (&(|t| sine.at(t)) as &dyn Fn(f64) -> (f64, f64), 9.7),
            (&|t| ease.at(t), 7.3),
        ] {
            let num = (f(t + h).0 - f(t - h).0) / (2.0 * h);
            assert!((num - f(t).1).abs() < 1e-6, "{num} vs {}", f(t).1);
        }
    }

    #[test]
    fn the_swing_pulls_toward_its_trajectory() {
        let s = PostureSwing {
            shape: RaisedCosine {
                frequency: 1.0,
                start: 0.0,
                cycles: 1.0,
            },
            joints: vec![1],
            q0: vec![0.1],
            amplitudes: vec![0.2],
            kp: 100.0,
            kd: 10.0,
        };
        let mut tau = vec![0.0, 1.0, 0.0];
        s.add(0.5, &[0.0, 0.3, 0.0], &[0.0, 0.0, 0.0], &mut tau);
        // At the peak the target is 0.3 at rest: no torque beyond the law's.
        assert!((tau[1] - 1.0).abs() < 1e-12 && tau[0] == 0.0 && tau[2] == 0.0);
        let mut tau = vec![0.0; 3];
        s.add(0.5, &[0.0, 0.1, 0.0], &[0.0, 0.5, 0.0], &mut tau);
        assert!((tau[1] - (100.0 * 0.2 - 10.0 * 0.5)).abs() < 1e-12);
    }
}
