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
    ColorRGBA, Marker, MarkerArray, Point, Pose, Quaternion, TFMessage, Time, Vector3 as V3,
};
use dds_link::RatedPublisher;
use multibody_sim::Simulator;
use nalgebra::{UnitQuaternion, Vector2, Vector3};
use robot_model::Data;

/// The ground truth's `/tf` and `markers` publishers and their rates.
pub struct TruthViz {
    pub tf: Option<RatedPublisher<TFMessage>>,
    pub markers: Option<RatedPublisher<MarkerArray>>,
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
        let tf_due = self.tf.as_mut().is_some_and(|p| p.due(stamp_ns));
        let markers_due = self.markers.as_mut().is_some_and(|p| p.due(stamp_ns));
        if !(tf_due || markers_due) {
            return Ok(());
        }
        sim.model
            .forward(&mut self.data, &sim.base, &sim.q)
            .map_err(|e| anyhow::anyhow!("ground truth for /tf and markers: {e}"))?;
        let stamp = Time::from_nanos(stamp_ns);
        if let (true, Some(publ)) = (tf_due, &self.tf) {
            let edges = sim
                .model
                .link_transforms(&self.data)
                .map(|l| (l.parent, l.child, l.transform));
            let msg = TFMessage::from_edges(edges, &stamp, "world", &self.prefix);
            publ.publish(msg)?;
        }
        if let (true, Some(publ)) = (markers_due, &self.markers) {
            publ.publish(truth_markers(sim, &self.data, com, &stamp))?;
        }
        Ok(())
    }
}

fn point(v: &Vector3<f64>) -> Point {
    Point::from(v)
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
    const W: &str = "world";
    let black = ColorRGBA::rgb(0.0, 0.0, 0.0);
    let grey = ColorRGBA::rgb(0.4, 0.4, 0.4);
    let red = ColorRGBA::rgb(0.9, 0.1, 0.1);
    let mut out = vec![Marker::delete_all(stamp, W)];
    out.push(Marker::sphere(stamp, W, "com", point(com), 0.05, black));
    // The CoM's projection along the ground's normal onto the board.
    let below = com - sim.ground.normal(sim.t) * sim.ground.height(com, sim.t);
    out.push(Marker::sphere(
        stamp,
        W,
        "com_projection",
        point(&below),
        0.025,
        grey.clone(),
    ));
    let mut line = Marker::new(stamp, W, "com_projection", 1, Marker::LINE_STRIP, grey);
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
            let id = i as i32;
            out.push(Marker::arrow(
                stamp,
                W,
                "contact_forces",
                id,
                [point(&p), point(&to)],
                0.01,
                red.clone(),
            ));
        }
    }
    if fz > 0.0 {
        let cop = point(&(weighted / fz));
        out.push(Marker::sphere(
            stamp,
            W,
            "cop",
            cop,
            0.03,
            ColorRGBA::rgb(1.0, 0.0, 0.0),
        ));
    }
    // The hull of the touching contacts seen from above, drawn through the contacts.
    let flat: Vec<Vector2<f64>> = touching.iter().map(|p| p.xy()).collect();
    let hull = Hull::of(&flat);
    let corner = |v: &Vector2<f64>| touching.iter().find(|p| p.xy() == *v).map(point);
    let mut ring: Vec<Point> = hull.vertices.iter().filter_map(corner).collect();
    if let Some(first) = ring.first().cloned() {
        ring.push(first);
        let green = ColorRGBA::rgb(0.0, 0.8, 0.0);
        let mut poly = Marker::new(stamp, W, "support_polygon", 0, Marker::LINE_STRIP, green);
        poly.points = ring;
        poly.scale.x = 0.008;
        out.push(poly);
    }
    // The push while it acts, at its point of application: a 0.3 m arrow along the
    // force, its size in newtons beside it.
    let magenta = ColorRGBA::rgb(1.0, 0.0, 1.0);
    for (i, push) in sim
        .pushes
        .iter()
        .filter(|p| sim.t >= p.start && sim.t < p.start + p.duration)
        .enumerate()
    {
        let placement = sim.model.frame_placement(data, push.frame);
        let at = (placement * nalgebra::Point3::from(push.offset)).coords;
        let to = at + push.force.normalize() * 0.3;
        let id = 2 * i as i32;
        out.push(Marker::arrow(
            stamp,
            W,
            "push",
            id,
            [point(&at), point(&to)],
            0.02,
            magenta.clone(),
        ));
        let mut text = Marker::new(
            stamp,
            W,
            "push",
            id + 1,
            Marker::TEXT_VIEW_FACING,
            magenta.clone(),
        );
        text.pose.position = point(&(to + Vector3::new(0.0, 0.0, 0.05)));
        text.scale.z = 0.06;
        text.text = format!("{:.0} N", push.force.norm());
        out.push(text);
    }
    // The slope board: a 1 m square, 2 cm thick, its top face the ground plane.
    let mut board = Marker::new(
        stamp,
        W,
        "slope_board",
        0,
        Marker::CUBE,
        ColorRGBA::rgb(0.6, 0.5, 0.3),
    );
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
