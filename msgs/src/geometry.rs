//! geometry_msgs values from nalgebra's, for the nodes that compute with nalgebra
//! (the floating-base simulator and state estimator).

use crate::standard::{Point, Quaternion, Vector3};

impl From<&nalgebra::Vector3<f64>> for Point {
    fn from(v: &nalgebra::Vector3<f64>) -> Self {
        Self {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

impl From<&nalgebra::Vector3<f64>> for Vector3 {
    fn from(v: &nalgebra::Vector3<f64>) -> Self {
        Self {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

impl From<&nalgebra::UnitQuaternion<f64>> for Quaternion {
    fn from(q: &nalgebra::UnitQuaternion<f64>) -> Self {
        Self {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        }
    }
}

impl From<&nalgebra::Isometry3<f64>> for crate::standard::Transform {
    fn from(t: &nalgebra::Isometry3<f64>) -> Self {
        Self {
            translation: Vector3::from(&t.translation.vector),
            rotation: Quaternion::from(&t.rotation),
        }
    }
}

impl crate::standard::TFMessage {
    /// A `/tf` or `/tf_static` message from `(parent, child, child's placement in parent)`
    /// edges stamped `stamp`, every link name after `prefix` (a simulator's ground truth
    /// beside the estimate: `ground_truth/`); an edge without a parent hangs from `world`.
    pub fn from_edges<'a>(
        edges: impl Iterator<Item = (Option<&'a str>, &'a str, nalgebra::Isometry3<f64>)>,
        stamp: &crate::standard::Time,
        world: &str,
        prefix: &str,
    ) -> Self {
        let transforms = edges
            .map(|(parent, child, t)| crate::standard::TransformStamped {
                header: crate::standard::Header {
                    stamp: stamp.clone(),
                    frame_id: parent.map_or_else(|| world.to_string(), |p| format!("{prefix}{p}")),
                },
                child_frame_id: format!("{prefix}{child}"),
                transform: (&t).into(),
            })
            .collect();
        Self { transforms }
    }
}
