//! The supporting convex hull of the contact points' ground projections, and the nearest
//! point inside it: the CoP-constrained balancer (Hyon 2007 Sec. III-A) keeps the desired
//! CoP there.

use nalgebra::Vector2;

/// A convex polygon, counter-clockwise.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Hull {
    pub vertices: Vec<Vector2<f64>>,
}

fn cross(o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

impl Hull {
    /// The convex hull of `points` (Andrew's monotone chain).
    pub fn of(points: &[Vector2<f64>]) -> Self {
        let mut hull = Self {
            vertices: Vec::with_capacity(2 * points.len()),
        };
        hull.rebuild(
            points.iter().copied(),
            &mut Vec::with_capacity(points.len()),
        );
        hull
    }

    /// Makes `self` the convex hull of `points`, as [`Hull::of`], reusing its vertices'
    /// storage and `sorted` for the points in order: a cycle of the balance law builds
    /// its support hull without allocating once both have grown to the contact count.
    pub fn rebuild(
        &mut self,
        points: impl IntoIterator<Item = Vector2<f64>>,
        sorted: &mut Vec<Vector2<f64>>,
    ) {
        sorted.clear();
        sorted.extend(points);
        sorted.sort_unstable_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
        sorted.dedup();
        let h = &mut self.vertices;
        h.clear();
        if sorted.len() < 3 {
            h.extend_from_slice(sorted);
            return;
        }
        // The lower chain left to right, then the upper chain right to left; each drops
        // its last point, the other chain's first.
        for pass in 0..2 {
            let start = h.len();
            for k in 0..sorted.len() {
                let q = sorted[if pass == 0 { k } else { sorted.len() - 1 - k }];
                while h.len() >= start + 2 && cross(&h[h.len() - 2], &h[h.len() - 1], &q) <= 0.0 {
                    h.pop();
                }
                h.push(q);
            }
            h.pop();
        }
    }

    /// True when `p` is inside or on the hull.
    pub fn contains(&self, p: &Vector2<f64>) -> bool {
        let v = &self.vertices;
        if v.len() < 3 {
            return false;
        }
        (0..v.len()).all(|i| cross(&v[i], &v[(i + 1) % v.len()], p) >= -1e-12)
    }

    /// `p` itself when inside, else the nearest point of the hull's boundary.
    pub fn clamp(&self, p: &Vector2<f64>) -> Vector2<f64> {
        if self.contains(p) || self.vertices.is_empty() {
            return *p;
        }
        let v = &self.vertices;
        let mut best = v[0];
        for i in 0..v.len() {
            let (a, b) = (v[i], v[(i + 1) % v.len()]);
            let ab = b - a;
            let s = if ab.norm_squared() > 0.0 {
                ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let c = a + ab * s;
            if (c - p).norm() < (best - p).norm() {
                best = c;
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_soles_make_one_hull_and_points_outside_clamp_to_its_edge() {
        // Two 0.27 x 0.12 m soles 0.2 m apart (the humanoid's), their 8 corners.
        let mut pts = Vec::new();
        for y in [-0.16, -0.04, 0.04, 0.16] {
            for x in [-0.1, 0.17] {
                pts.push(Vector2::new(x, y));
            }
        }
        let h = Hull::of(&pts);
        assert_eq!(h.vertices.len(), 4, "the inner corners are not vertices");
        assert!(h.contains(&Vector2::new(0.0, 0.0)));
        assert!(!h.contains(&Vector2::new(0.2, 0.0)));
        let c = h.clamp(&Vector2::new(0.3, 0.05));
        assert!((c - Vector2::new(0.17, 0.05)).norm() < 1e-12);
        let corner = h.clamp(&Vector2::new(1.0, 1.0));
        assert!((corner - Vector2::new(0.17, 0.16)).norm() < 1e-12);
    }
}
