//! Joint velocity from positions, as on the robot of Ito 2017 Sec. 4.1: a finite
//! difference smoothed by a first-order low-pass (`alpha = exp(-2 pi f_c dt)`).

/// The differentiating filter of one set of joints.
#[derive(Debug, Clone)]
pub struct VelocityFilter {
    cutoff_hz: f64,
    last: Option<(u64, Vec<f64>)>,
    velocity: Vec<f64>,
}

impl VelocityFilter {
    pub fn new(cutoff_hz: f64, n: usize) -> Self {
        Self {
            cutoff_hz,
            last: None,
            velocity: vec![0.0; n],
        }
    }

    /// Feeds positions stamped `stamp_ns`; returns the filtered velocities.
    pub fn update(&mut self, stamp_ns: u64, q: &[f64]) -> &[f64] {
        if let Some((t0, q0)) = &mut self.last {
            if stamp_ns > *t0 {
                let dt = (stamp_ns - *t0) as f64 * 1e-9;
                let a = (-2.0 * std::f64::consts::PI * self.cutoff_hz * dt).exp();
                for ((v, &x), &x0) in self.velocity.iter_mut().zip(q).zip(q0.iter()) {
                    let raw = (x - x0) / dt;
                    *v = a * *v + (1.0 - a) * raw;
                }
                *t0 = stamp_ns;
                q0.copy_from_slice(q);
            }
        } else {
            self.last = Some((stamp_ns, q.to_vec()));
        }
        &self.velocity
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_velocity_converges() {
        let mut f = VelocityFilter::new(50.0, 1);
        let mut v = 0.0;
        for k in 0..200u64 {
            v = f.update(k * 1_000_000, &[0.5 * k as f64 * 1e-3])[0];
        }
        assert!((v - 0.5).abs() < 1e-9, "{v}");
    }
}
