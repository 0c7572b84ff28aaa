//! What a viewer draws of the simulated robot's ground truth (#26), at low rates in
//! simulated time, off the loop's topics: the true link poses on `/tf` under a frame
//! prefix (`tf_rate`), and `markers` (visualization_msgs/MarkerArray, `markers_rate`) of
//! what the papers are about — the CoM and its ground projection, the centre of pressure
//! of the contact forces, the support polygon (the convex hull of the contacts that
//! touch), each contact's force as an arrow, the push while one acts, and the slope
//! board. Each has its own forward kinematics at the step's state (the simulator's
//! workspace holds a substep's).

use balance_core::hyon::hull::Hull;
use balance_msgs::{
    ColorRGBA, Header, Marker, MarkerArray, Point, Pose, Quaternion, TFMessage, Time, Vector3 as V3,
};
use dds_link::Publisher;
use multibody_sim::Simulator;
use nalgebra::{UnitQuaternion, Vector2, Vector3};
use robot_model::Data;

/// A grid of `period_ns` in the samples' time: due at the first stamp of each period.
pub struct Every {
    period_ns: u64,
    next_ns: u64,
}

impl Every {
    /// `rate` Hz; `None` for 0 (never).
    pub fn hz(rate: f64) -> Option<Self> {
        (rate > 0.0).then(|| Self {
            period_ns: ((1e9 / rate).round() as u64).max(1),
            next_ns: 0,
        })
    }

    /// True (once) when `stamp_ns` has reached the next point of the grid.
    pub fn due(&mut self, stamp_ns: u64) -> bool {
        if stamp_ns < self.next_ns {
            return false;
        }
        self.next_ns = (stamp_ns / self.period_ns + 1) * self.period_ns;
        true
    }
}

/// The ground truth's `/tf` and `markers` publishers and their rates.
pub struct TruthViz {
    pub tf: Option<(Publisher<TFMessage>, Every)>,
    pub markers: Option<(Publisher<MarkerArray>, Every)>,
    pub prefix: String,
    pub data: Data,
}

impl TruthViz {
    /// Publishes what is due at `stamp_ns`; `com` is the step's CoM.
    pub fn publish(
        &mut self,
        sim: &Simulator,
        com: &Vector3<f64>,
        stamp_ns: u64,
    ) -> anyhow::Result<()> {
        let tf_due = self.tf.as_mut().is_some_and(|(_, e)| e.due(stamp_ns));
        let markers_due = self.markers.as_mut().is_some_and(|(_, e)| e.due(stamp_ns));
        if !(tf_due || markers_due) {
            return Ok(());
        }
        sim.model
            .forward(&mut self.data, &sim.base, &sim.q)
            .map_err(|e| anyhow::anyhow!("ground truth for /tf and markers: {e}"))?;
        let stamp = Time::from_nanos(stamp_ns);
        if let (true, Some((publ, _))) = (tf_due, &self.tf) {
            let edges = sim
                .model
                .link_transforms(&self.data)
                .map(|l| (l.parent, l.child, l.transform));
            let msg = TFMessage::from_edges(edges, &stamp, "world", &self.prefix);
            dds_link::publish(publ, msg, "/tf")?;
        }
        if let (true, Some((publ, _))) = (markers_due, &self.markers) {
            dds_link::publish(publ, truth_markers(sim, &self.data, com, &stamp), "markers")?;
        }
        Ok(())
    }
}

fn point(v: &Vector3<f64>) -> Point {
    Point::from(v)
}

fn rgba(r: f32, g: f32, b: f32) -> ColorRGBA {
    ColorRGBA { r, g, b, a: 1.0 }
}

/// A marker in `world` of namespace `ns`, added.
fn marker(stamp: &Time, ns: &str, id: i32, type_: i32, color: ColorRGBA) -> Marker {
    Marker {
        header: Header {
            stamp: stamp.clone(),
            frame_id: "world".to_string(),
        },
        ns: ns.to_string(),
        id,
        type_,
        action: Marker::ADD,
        pose: Pose {
            position: Point::default(),
            orientation: Quaternion::identity(),
        },
        color,
        ..Marker::default()
    }
}

/// A sphere of diameter `d` at `at`.
fn sphere(stamp: &Time, ns: &str, at: &Vector3<f64>, d: f64, color: ColorRGBA) -> Marker {
    let mut m = marker(stamp, ns, 0, Marker::SPHERE, color);
    m.pose.position = point(at);
    m.scale = V3 { x: d, y: d, z: d };
    m
}

/// An arrow from `from` to `to` (shaft diameter `d`).
fn arrow(
    stamp: &Time,
    ns: &str,
    id: i32,
    from: &Vector3<f64>,
    to: &Vector3<f64>,
    d: f64,
    color: ColorRGBA,
) -> Marker {
    let mut m = marker(stamp, ns, id, Marker::ARROW, color);
    m.points = vec![point(from), point(to)];
    m.scale = V3 {
        x: d,
        y: 2.0 * d,
        z: 3.0 * d,
    };
    m
}

/// Contact forces drawn at this length per newton: the 94.5 kg humanoid's weight 0.46 m.
pub const METRES_PER_NEWTON: f64 = 5e-4;

/// The markers of the simulator's state (world frame, every marker replaced each time:
/// a DELETEALL first, so a contact that let go leaves no stale arrow).
pub fn truth_markers(
    sim: &Simulator,
    data: &Data,
    com: &Vector3<f64>,
    stamp: &Time,
) -> MarkerArray {
    let mut out = vec![Marker {
        action: Marker::DELETEALL,
        ..marker(stamp, "", 0, Marker::SPHERE, rgba(0.0, 0.0, 0.0))
    }];
    let black = rgba(0.0, 0.0, 0.0);
    out.push(sphere(stamp, "com", com, 0.05, black));
    // The CoM's projection along the ground's normal onto the board.
    let below = com - sim.ground.normal(sim.t) * sim.ground.height(com, sim.t);
    out.push(sphere(
        stamp,
        "com_projection",
        &below,
        0.025,
        rgba(0.4, 0.4, 0.4),
    ));
    let mut line = marker(
        stamp,
        "com_projection",
        1,
        Marker::LINE_STRIP,
        rgba(0.4, 0.4, 0.4),
    );
    line.points = vec![point(com), point(&below)];
    line.scale.x = 0.005;
    out.push(line);
    // Contacts: where each frame is, the forces, the CoP and the support polygon.
    let mut touching = Vec::new();
    let (mut weighted, mut fz) = (Vector3::zeros(), 0.0);
    for (i, (frame, f)) in sim.contact_frames().iter().zip(&sim.forces).enumerate() {
        let p = sim.model.frame_placement(data, *frame).translation.vector;
        if f.in_contact {
            touching.push(p);
            weighted += p * f.normal;
            fz += f.normal;
        }
        if f.force.norm() > 0.0 {
            let to = p + f.force * METRES_PER_NEWTON;
            out.push(arrow(
                stamp,
                "contact_forces",
                i as i32,
                &p,
                &to,
                0.01,
                rgba(0.9, 0.1, 0.1),
            ));
        }
    }
    if fz > 0.0 {
        out.push(sphere(
            stamp,
            "cop",
            &(weighted / fz),
            0.03,
            rgba(1.0, 0.0, 0.0),
        ));
    }
    // The hull of the touching contacts seen from above, drawn through the contacts.
    let flat: Vec<Vector2<f64>> = touching.iter().map(|p| p.xy()).collect();
    let hull = Hull::of(&flat);
    let corner = |v: &Vector2<f64>| touching.iter().find(|p| p.xy() == *v).map(point);
    let mut ring: Vec<Point> = hull.vertices.iter().filter_map(corner).collect();
    if let Some(first) = ring.first().cloned() {
        ring.push(first);
        let mut poly = marker(
            stamp,
            "support_polygon",
            0,
            Marker::LINE_STRIP,
            rgba(0.0, 0.8, 0.0),
        );
        poly.points = ring;
        poly.scale.x = 0.008;
        out.push(poly);
    }
    // The push while it acts, drawn at its point of application.
    for (i, push) in sim
        .pushes
        .iter()
        .filter(|p| sim.t >= p.start && sim.t < p.start + p.duration)
        .enumerate()
    {
        let at = (sim.model.frame_placement(data, push.frame)
            * nalgebra::Point3::from(push.offset))
        .coords;
        // A 0.3 m arrow along the force, its size in newtons beside it.
        let to = at + push.force.normalize() * 0.3;
        let magenta = rgba(1.0, 0.0, 1.0);
        out.push(arrow(
            stamp,
            "push",
            2 * i as i32,
            &at,
            &to,
            0.02,
            magenta.clone(),
        ));
        let mut text = marker(
            stamp,
            "push",
            2 * i as i32 + 1,
            Marker::TEXT_VIEW_FACING,
            magenta,
        );
        text.pose.position = point(&(to + Vector3::new(0.0, 0.0, 0.05)));
        text.scale.z = 0.06;
        text.text = format!("{:.0} N", push.force.norm());
        out.push(text);
    }
    // The slope board: a 1 m square, 2 cm thick, its top face the ground plane.
    let mut board = marker(stamp, "slope_board", 0, Marker::CUBE, rgba(0.6, 0.5, 0.3));
    board.color.a = 0.5;
    let r = UnitQuaternion::from_rotation_matrix(&sim.ground.rotation(sim.t));
    let centre = sim.ground.pivot + r * Vector3::new(0.0, 0.0, -0.01);
    board.pose = Pose {
        position: point(&centre),
        orientation: Quaternion::from(&r),
    };
    board.scale = V3 {
        x: 1.0,
        y: 1.0,
        z: 0.02,
    };
    out.push(board);
    MarkerArray { markers: out }
}
