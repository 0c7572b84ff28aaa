//! `report animate`: the robot of a recorded run drawn from the bag's TF as a GIF, side
//! (x–z), front (y–z) and top (x–y) views, a frame every `every` seconds of simulated
//! time: the links as a stick figure (every TF edge but those from `world`), the CoM and
//! its ground projection, the centre of pressure, the support polygon (the convex hull of
//! the contacts that touch), each contact's force as a line, the push when one acts, and
//! the time and the disturbance as text.
//!
//! The tree drawn is the simulator's ground truth (`ground_truth/…` frames) when the bag
//! has it, else the state estimator's estimate (`/tf_static` with `/tf`); the contact
//! forces, the CoP and the push are the simulator's (`/sim/robot_state`; a planar run's
//! `/sim/ground_truth`). Only the TF is needed: a URDF without visual or collision shapes
//! draws the same. A bag without `/tf` is an error naming it.

use crate::series::{bag_error, decode, stamp_key};
use crate::ReportError;
use balance_core::hyon::hull::Hull;
use balance_msgs::{GroundTruth, KinematicState, RobotGroundTruth, RosMessage, TFMessage};
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector2, Vector3};
use plotters::prelude::*;
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// Which TF tree to draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Tree {
    /// The ground truth when the bag has it, else the estimate.
    Auto,
    /// The simulator's ground truth (frames under `ground_truth/`).
    Truth,
    /// The state estimator's (frames without a prefix).
    Estimate,
}

/// What to draw and how.
#[derive(Debug, Clone)]
pub struct Options {
    /// Simulated time between frames [s].
    pub every: f64,
    /// The first and last time drawn [s].
    pub start: f64,
    pub end: f64,
    pub tree: Tree,
    /// The image size [px].
    pub size: (u32, u32),
}

/// The ground truth's frame prefix (sim_robot's `tf_prefix` default).
pub const TRUTH_PREFIX: &str = "ground_truth/";

/// child -> (parent, child's placement in the parent).
type Edges = HashMap<String, (String, Isometry3<f64>)>;

/// Everything read from the bag.
#[derive(Default)]
struct Recorded {
    statics: Edges,
    /// Per stamp, the truth's and the estimate's edges (prefix removed).
    truth_tf: BTreeMap<u64, Edges>,
    estimate_tf: BTreeMap<u64, Edges>,
    robot: BTreeMap<u64, RobotGroundTruth>,
    planar: BTreeMap<u64, GroundTruth>,
    com: BTreeMap<u64, Vector3<f64>>,
}

fn isometry(t: &balance_msgs::Transform) -> Isometry3<f64> {
    let r = &t.rotation;
    let q = UnitQuaternion::from_quaternion(Quaternion::new(r.w, r.x, r.y, r.z));
    let v = &t.translation;
    Isometry3::from_parts(Translation3::new(v.x, v.y, v.z), q)
}

fn insert_edges(into: &mut Edges, msg: &TFMessage, prefix: Option<&str>) {
    for t in &msg.transforms {
        let strip = |name: &str| match prefix {
            Some(p) => name.strip_prefix(p).map(str::to_string),
            None if name.starts_with(TRUTH_PREFIX) => None,
            None => Some(name.to_string()),
        };
        let parent = if t.header.frame_id == "world" {
            Some("world".to_string())
        } else {
            strip(&t.header.frame_id)
        };
        if let (Some(parent), Some(child)) = (parent, strip(&t.child_frame_id)) {
            if child != "world" {
                into.insert(child, (parent, isometry(&t.transform)));
            }
        }
    }
}

fn read(dir: &Path) -> Result<Recorded, ReportError> {
    let mut r = Recorded::default();
    rosbag::for_each_message(dir, |m| {
        match (m.topic, m.type_name) {
            ("/tf_static", TFMessage::TYPE_NAME) => {
                let msg: TFMessage = decode(m.topic, m.data)?;
                insert_edges(&mut r.statics, &msg, None);
            }
            ("/tf", TFMessage::TYPE_NAME) => {
                let msg: TFMessage = decode(m.topic, m.data)?;
                if let Some(first) = msg.transforms.first() {
                    let k = stamp_key(&first.header.stamp);
                    let truth = r.truth_tf.entry(k).or_default();
                    insert_edges(truth, &msg, Some(TRUTH_PREFIX));
                    let estimate = r.estimate_tf.entry(k).or_default();
                    insert_edges(estimate, &msg, None);
                }
            }
            ("/sim/robot_state", RobotGroundTruth::TYPE_NAME) => {
                let g: RobotGroundTruth = decode(m.topic, m.data)?;
                r.robot.insert(stamp_key(&g.header.stamp), g);
            }
            ("/sim/ground_truth", GroundTruth::TYPE_NAME) => {
                let g: GroundTruth = decode(m.topic, m.data)?;
                r.planar.insert(stamp_key(&g.header.stamp), g);
            }
            ("/kinematic_state", KinematicState::TYPE_NAME) => {
                let k: KinematicState = decode(m.topic, m.data)?;
                let c = &k.com;
                r.com
                    .insert(stamp_key(&k.header.stamp), Vector3::new(c.x, c.y, c.z));
            }
            _ => {}
        }
        Ok::<(), ReportError>(())
    })
    .map_err(|e| bag_error(dir, e))?;
    r.truth_tf.retain(|_, e| !e.is_empty());
    r.estimate_tf.retain(|_, e| !e.is_empty());
    Ok(r)
}

/// One frame of the animation, in world coordinates.
#[derive(Debug, Clone, Default)]
pub struct Scene {
    pub t: f64,
    /// The stick figure: parent origin -> child origin.
    pub segments: Vec<(Point3<f64>, Point3<f64>)>,
    pub com: Option<Point3<f64>>,
    pub cop: Option<Point3<f64>>,
    /// The contacts that touch, and every contact's force [N].
    pub support: Vec<Point3<f64>>,
    pub forces: Vec<(Point3<f64>, Vector3<f64>)>,
    pub push: Option<Vector3<f64>>,
    /// The disturbance in words (push, slope, force), empty when none acts.
    pub disturbance: String,
}

/// The world placement of every frame of `edges` reachable from `world`.
fn placements(edges: &Edges) -> HashMap<&str, Isometry3<f64>> {
    let mut world: HashMap<&str, Isometry3<f64>> = HashMap::new();
    world.insert("world", Isometry3::identity());
    // Parents first, however the edges are ordered: a tree of n frames needs n passes at most.
    for _ in 0..=edges.len() {
        let before = world.len();
        for (child, (parent, t)) in edges {
            if !world.contains_key(child.as_str()) {
                if let Some(p) = world.get(parent.as_str()) {
                    let w = p * t;
                    world.insert(child.as_str(), w);
                }
            }
        }
        if world.len() == before {
            break;
        }
    }
    world
}

/// The newest entry at or before `k`.
fn at<T>(map: &BTreeMap<u64, T>, k: u64) -> Option<&T> {
    map.range(..=k).next_back().map(|(_, v)| v)
}

/// The scenes of the bag at `dir`, one per `every` seconds from `start` to `end` (or the
/// last stamp of the chosen tree).
pub fn scenes(dir: &Path, o: &Options) -> Result<Vec<Scene>, ReportError> {
    let r = read(dir)?;
    let use_truth = match o.tree {
        Tree::Auto => !r.truth_tf.is_empty(),
        Tree::Truth => true,
        Tree::Estimate => false,
    };
    let tf = if use_truth {
        &r.truth_tf
    } else {
        &r.estimate_tf
    };
    let (Some(first), Some(last)) = (tf.keys().next(), tf.keys().next_back()) else {
        return Err(ReportError::NoTf {
            path: dir.display().to_string(),
            tree: if use_truth {
                format!("ground truth (`{TRUTH_PREFIX}` frames)")
            } else {
                "estimate".to_string()
            },
        });
    };
    let (first, last) = (*first as f64 * 1e-9, *last as f64 * 1e-9);
    let mut out = Vec::new();
    let mut k = 0u64;
    loop {
        let t = o.start.max(first) + k as f64 * o.every;
        if t > o.end.min(last) + 1e-9 {
            break;
        }
        k += 1;
        let ns = (t * 1e9).round() as u64;
        let Some(edges) = at(tf, ns) else { continue };
        let mut all = if use_truth {
            Edges::new()
        } else {
            r.statics.clone()
        };
        all.extend(edges.iter().map(|(c, e)| (c.clone(), e.clone())));
        let world = placements(&all);
        let origin = |name: &str| world.get(name).map(|w| Point3::from(w.translation.vector));
        let segments = all
            .iter()
            .filter(|(_, (p, _))| p != "world")
            .filter_map(|(c, (p, _))| Some((origin(p)?, origin(c)?)))
            .filter(|(a, b)| (a - b).norm() > 1e-6)
            .collect();
        let mut scene = Scene {
            t,
            segments,
            ..Scene::default()
        };
        if let Some(g) = at(&r.robot, ns) {
            let mut weighted = Vector3::zeros();
            let mut fz = 0.0;
            for ((name, f), touching) in g
                .contact_names
                .iter()
                .zip(&g.contact_forces)
                .zip(&g.contact_active)
            {
                let Some(p) = origin(name) else { continue };
                let f = Vector3::new(f.x, f.y, f.z);
                if *touching {
                    scene.support.push(p);
                    weighted += p.coords * f.z;
                    fz += f.z;
                }
                scene.forces.push((p, f));
            }
            scene.cop = (fz > 0.0).then(|| Point3::from(weighted / fz));
            let push = Vector3::new(g.push_force.x, g.push_force.y, g.push_force.z);
            if push.norm() > 0.0 {
                scene.push = Some(push);
                scene.disturbance = format!("push {:.0} N", push.norm());
            } else if g.slope_pitch != 0.0 || g.slope_roll != 0.0 {
                scene.disturbance = format!(
                    "slope pitch {:.2}°, roll {:.2}°",
                    g.slope_pitch.to_degrees(),
                    g.slope_roll.to_degrees()
                );
            }
            scene.com = if use_truth {
                Some(Point3::new(g.com.x, g.com.y, g.com.z))
            } else {
                at(&r.com, ns).map(|c| Point3::from(*c))
            };
        } else if let Some(g) = at(&r.planar, ns) {
            // The planar model: the foot at the origin, the CoP along it, the heel and
            // toe load cells at its contact frames.
            scene.cop = Some(Point3::new(g.cop, 0.0, 0.0));
            for (name, fz) in [("heel_contact", g.heel_force), ("toe_contact", g.toe_force)] {
                if let Some(p) = origin(name) {
                    if fz > 0.0 {
                        scene.support.push(p);
                    }
                    scene.forces.push((p, Vector3::new(0.0, 0.0, fz)));
                }
            }
            scene.com = at(&r.com, ns).map(|c| Point3::from(*c));
            if g.slope != 0.0 {
                scene.disturbance = format!("slope {:.2}°", g.slope.to_degrees());
            } else if g.disturbance_force_x != 0.0 || g.disturbance_force_y != 0.0 {
                scene.disturbance = format!(
                    "force {:.1} N",
                    g.disturbance_force_x.hypot(g.disturbance_force_y)
                );
            }
        } else {
            scene.com = at(&r.com, ns).map(|c| Point3::from(*c));
        }
        out.push(scene);
    }
    Ok(out)
}

/// One view: which world axes go right and up.
#[derive(Clone, Copy)]
struct View {
    name: &'static str,
    right: usize,
    up: usize,
}

const VIEWS: [View; 3] = [
    View {
        name: "side: x, z [m]",
        right: 0,
        up: 2,
    },
    View {
        name: "front: y, z [m]",
        right: 1,
        up: 2,
    },
    View {
        name: "top: x, y [m]",
        right: 0,
        up: 1,
    },
];

/// The range of every point drawn along each world axis, with a margin, the same for
/// every frame so the robot moves in a fixed picture.
fn bounds(scenes: &[Scene]) -> [(f64, f64); 3] {
    let mut b = [(f64::MAX, f64::MIN); 3];
    let mut add = |p: &Point3<f64>| {
        for (i, r) in b.iter_mut().enumerate() {
            r.0 = r.0.min(p[i]);
            r.1 = r.1.max(p[i]);
        }
    };
    for s in scenes {
        for (a, c) in &s.segments {
            add(a);
            add(c);
        }
        s.com.iter().chain(&s.cop).for_each(&mut add);
        add(&Point3::origin());
    }
    b.map(|(lo, hi)| {
        let pad = 0.1 * (hi - lo).max(0.1);
        (lo - pad, hi + pad)
    })
}

/// Ranges of equal scale on both axes for a panel of `w` x `h` pixels.
fn equal_scale(x: (f64, f64), y: (f64, f64), w: f64, h: f64) -> ((f64, f64), (f64, f64)) {
    let (sx, sy) = ((x.1 - x.0) / w, (y.1 - y.0) / h);
    let s = sx.max(sy);
    let grow = |r: (f64, f64), px: f64| {
        let c = 0.5 * (r.0 + r.1);
        (c - 0.5 * s * px, c + 0.5 * s * px)
    };
    (grow(x, w), grow(y, h))
}

fn figure_error(path: &Path, e: impl std::fmt::Display) -> ReportError {
    ReportError::Figure {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes `scenes` as a GIF to `out`, one frame each, shown `every` seconds apart;
/// progress on stderr every 100 frames.
pub fn write_gif(scenes: &[Scene], out: &Path, o: &Options) -> Result<(), ReportError> {
    crate::font::register()?;
    let err = |e: &dyn std::fmt::Display| figure_error(out, e);
    // GIF delays are in hundredths of a second: real time at 10 ms a frame.
    let delay = ((o.every * 1000.0).round() as u32).max(10);
    let root = BitMapBackend::gif(out, o.size, delay)
        .map_err(|e| err(&e))?
        .into_drawing_area();
    let b = bounds(scenes);
    // Forces drawn so that the robot's weight is a quarter of the picture's height.
    let weight = scenes
        .iter()
        .map(|s| s.forces.iter().map(|(_, f)| f.z.max(0.0)).sum::<f64>())
        .fold(0.0, f64::max);
    let height = b[2].1 - b[2].0;
    let per_newton = if weight > 0.0 {
        0.25 * height / weight
    } else {
        0.0
    };
    let (w, h) = (o.size.0 as f64 / 3.0 - 50.0, o.size.1 as f64 - 80.0);
    for (i, s) in scenes.iter().enumerate() {
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (head, body) = root.split_vertically(28);
        let text = format!("t = {:.2} s   {}", s.t, s.disturbance);
        head.draw_text(&text, &("sans-serif", 18).into_text_style(&head), (10, 6))
            .map_err(|e| err(&e))?;
        for (area, v) in body.split_evenly((1, 3)).iter().zip(VIEWS) {
            let (xr, yr) = equal_scale(b[v.right], b[v.up], w, h);
            let mut chart = ChartBuilder::on(area)
                .margin(6)
                .caption(v.name, ("sans-serif", 14))
                .x_label_area_size(20)
                .y_label_area_size(36)
                .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_labels(4)
                .y_labels(4)
                .label_style(("sans-serif", 11))
                .draw()
                .map_err(|e| err(&e))?;
            let pt = |p: &Point3<f64>| (p[v.right], p[v.up]);
            if v.up == 2 {
                chart
                    .draw_series(LineSeries::new([(xr.0, 0.0), (xr.1, 0.0)], BLACK.mix(0.4)))
                    .map_err(|e| err(&e))?;
            }
            // The support polygon: its hull in the top view, its extent on the ground else.
            let flat: Vec<(f64, f64)> = s.support.iter().map(pt).collect();
            if v.up == 2 {
                if let (Some(lo), Some(hi)) = (
                    flat.iter().map(|q| q.0).reduce(f64::min),
                    flat.iter().map(|q| q.0).reduce(f64::max),
                ) {
                    let ground = s.support.iter().map(|p| p.z).fold(f64::MAX, f64::min);
                    chart
                        .draw_series(LineSeries::new(
                            [(lo, ground), (hi, ground)],
                            GREEN.stroke_width(5),
                        ))
                        .map_err(|e| err(&e))?;
                }
            } else {
                let pts: Vec<Vector2<f64>> =
                    flat.iter().map(|&(x, y)| Vector2::new(x, y)).collect();
                let mut poly: Vec<(f64, f64)> =
                    Hull::of(&pts).vertices.iter().map(|v| (v.x, v.y)).collect();
                if let Some(&first) = poly.first() {
                    poly.push(first);
                    chart
                        .draw_series(LineSeries::new(poly, GREEN.stroke_width(2)))
                        .map_err(|e| err(&e))?;
                }
            }
            chart
                .draw_series(
                    s.segments
                        .iter()
                        .map(|(a, c)| PathElement::new([pt(a), pt(c)], BLUE.stroke_width(3))),
                )
                .map_err(|e| err(&e))?;
            chart
                .draw_series(
                    s.forces
                        .iter()
                        .filter(|(_, f)| f.norm() > 0.0)
                        .map(|(p, f)| {
                            let q = p + f * per_newton;
                            PathElement::new([pt(p), pt(&q)], RED.mix(0.7).stroke_width(1))
                        }),
                )
                .map_err(|e| err(&e))?;
            if let Some(c) = &s.com {
                let ground = Point3::new(c.x, c.y, 0.0);
                chart
                    .draw_series([
                        Circle::new(pt(c), 6, BLACK.filled()),
                        Circle::new(pt(&ground), 4, BLACK.stroke_width(1)),
                    ])
                    .map_err(|e| err(&e))?;
                if let Some(push) = &s.push {
                    let to = c + push / push.norm() * 0.15 * height;
                    chart
                        .draw_series([PathElement::new([pt(c), pt(&to)], MAGENTA.stroke_width(3))])
                        .map_err(|e| err(&e))?;
                }
            }
            if let Some(p) = &s.cop {
                chart
                    .draw_series([Cross::new(pt(p), 6, RED.stroke_width(2))])
                    .map_err(|e| err(&e))?;
            }
        }
        root.present().map_err(|e| err(&e))?;
        if (i + 1) % 100 == 0 || i + 1 == scenes.len() {
            eprintln!("report animate: frame {} of {}", i + 1, scenes.len());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placements_compose_parents_first_in_any_order() {
        let mut e = Edges::new();
        e.insert(
            "b".into(),
            ("a".into(), Isometry3::translation(0.0, 0.0, 1.0)),
        );
        e.insert(
            "a".into(),
            ("world".into(), Isometry3::translation(1.0, 0.0, 0.0)),
        );
        e.insert("lost".into(), ("nowhere".into(), Isometry3::identity()));
        let w = placements(&e);
        assert!((w["b"].translation.vector - Vector3::new(1.0, 0.0, 1.0)).norm() < 1e-15);
        assert!(!w.contains_key("lost"));
    }
}
