//! A floating-base robot's simulator built from `sim_robot`'s `urdf.*`, `contact.*`,
//! `ground.*` and `pushes.*` parameters, each checked with a message naming it: the model
//! and its contact points, the IMU's frame, the start posture standing on the board.

use crate::params::SimParams;
use dds_link::usage;
use multibody_sim::{Block, ContactParams, Ground, Push, SimConfig, Simulator, SlopeKey};
use nalgebra::{Isometry3, Vector3};
use robot_model::Model;

/// The simulator and what the plant needs beside it.
pub struct Built {
    pub sim: Simulator,
    pub imu_in_root: Isometry3<f64>,
    pub cell_names: Vec<String>,
    /// The CoM height above the ground below which the robot has fallen [m].
    pub fall_height: f64,
}

/// The ground from the `ground.*` parameters.
fn ground(p: &SimParams) -> Result<Ground, String> {
    let (t, pitch, roll) = (&p.ground.times, &p.ground.pitch, &p.ground.roll);
    if pitch.len() != t.len() || !(roll.is_empty() || roll.len() == t.len()) {
        return Err(format!(
            "ground.times has {} entries, ground.pitch {}, ground.roll {}: expected one pitch (and roll, or none) per time",
            t.len(),
            pitch.len(),
            roll.len()
        ));
    }
    let [x, y, z] = p.ground.pivot[..] else {
        return Err(format!(
            "ground.pivot has {} entries: expected x y z",
            p.ground.pivot.len()
        ));
    };
    if !p.ground.blocks.len().is_multiple_of(5) {
        return Err(format!(
            "ground.blocks has {} values: expected x_min x_max y_min y_max height per block",
            p.ground.blocks.len()
        ));
    }
    let g = Ground {
        blocks: p
            .ground
            .blocks
            .chunks_exact(5)
            .filter_map(|b| match *b {
                [x0, x1, y0, y1, height] => Some(Block {
                    x: (x0, x1),
                    y: (y0, y1),
                    height,
                }),
                _ => None,
            })
            .collect(),
        pivot: Vector3::new(x, y, z),
        keys: t
            .iter()
            .zip(pitch)
            .enumerate()
            .map(|(i, (&t, &pitch))| SlopeKey {
                t,
                pitch,
                roll: roll.get(i).copied().unwrap_or(0.0),
            })
            .collect(),
    };
    g.check().map_err(|e| format!("ground: {e}"))?;
    Ok(g)
}

/// The pushes from the `pushes.*` parameters.
fn pushes(p: &SimParams, model: &Model) -> Result<Vec<Push>, String> {
    let n = p.pushes.frames.len();
    if p.pushes.forces.len() != 3 * n
        || p.pushes.start.len() != n
        || p.pushes.duration.len() != n
        || !(p.pushes.offsets.is_empty() || p.pushes.offsets.len() == 3 * n)
    {
        return Err(format!(
            "pushes: {n} frames, {} force values, {} starts, {} durations, {} offset values: expected 3 force values, a start and a duration per frame, and 3 offset values per frame or none",
            p.pushes.forces.len(),
            p.pushes.start.len(),
            p.pushes.duration.len(),
            p.pushes.offsets.len()
        ));
    }
    let xyz = |c: &[f64]| match c {
        [x, y, z] => Vector3::new(*x, *y, *z),
        _ => Vector3::zeros(),
    };
    let mut offsets = p.pushes.offsets.chunks_exact(3);
    p.pushes
        .frames
        .iter()
        .zip(p.pushes.forces.chunks_exact(3))
        .zip(p.pushes.start.iter().zip(&p.pushes.duration))
        .map(|((name, f), (&start, &duration))| {
            let frame = model
                .frame_index(name)
                .map_err(|e| format!("pushes.frames: {e}"))?;
            Ok(Push {
                frame,
                offset: offsets.next().map_or_else(Vector3::zeros, xyz),
                force: xyz(f),
                start,
                duration,
            })
        })
        .collect()
}

/// The simulator for the parameters `p`, its robot standing on the board at rest.
pub fn build(p: &SimParams) -> anyhow::Result<Built> {
    let model = Model::from_file(std::path::Path::new(&p.urdf.file))
        .map_err(|e| usage(format!("urdf.file: {e}")))?;
    let frames = model
        .frame_indices(&p.urdf.contact_frames)
        .map_err(|e| usage(format!("urdf.contact_frames: {e}")))?;
    if frames.is_empty() {
        return Err(usage(
            "urdf.contact_frames is empty: the robot needs contact points to stand on",
        ));
    }
    let cell_names = if p.urdf.cell_names.is_empty() {
        p.urdf.contact_frames.clone()
    } else if p.urdf.cell_names.len() == frames.len() {
        p.urdf.cell_names.clone()
    } else {
        return Err(usage(format!(
            "urdf.cell_names has {} entries for {} contact frames: expected one name per frame (or none)",
            p.urdf.cell_names.len(),
            frames.len()
        )));
    };
    let root = model
        .frames
        .first()
        .map(|f| f.name.clone())
        .ok_or_else(|| usage(format!("urdf.file {}: the model has no links", p.urdf.file)))?;
    let imu_frame = if p.urdf.imu_frame.is_empty() {
        &root
    } else {
        &p.urdf.imu_frame
    };
    let imu = model
        .frame_index(imu_frame)
        .map_err(|e| usage(format!("urdf.imu_frame: {e}")))?;
    let imu_in_root = match model.frames.get(imu) {
        Some(f) if f.body == 0 => f.placement,
        _ => {
            return Err(usage(format!(
                "urdf.imu_frame `{imu_frame}` is not rigidly attached to the root link `{root}`"
            )))
        }
    };
    if p.urdf.initial_joints.len() != p.urdf.initial_positions.len() {
        return Err(usage(format!(
            "urdf.initial_joints has {} names, urdf.initial_positions {} values: expected one value per name",
            p.urdf.initial_joints.len(),
            p.urdf.initial_positions.len()
        )));
    }
    let mut q = vec![0.0; model.nq()];
    for (name, v) in p.urdf.initial_joints.iter().zip(&p.urdf.initial_positions) {
        let j = model
            .joint_index(name)
            .map_err(|e| usage(format!("urdf.initial_joints: {e}")))?;
        if let Some(qj) = q.get_mut(j) {
            *qj = *v;
        }
    }
    let ground = ground(p).map_err(usage)?;
    let pushes = pushes(p, &model).map_err(usage)?;
    let contact = ContactParams {
        k_normal: p.contact.k_normal,
        c_normal: p.contact.c_normal,
        k_tangent: p.contact.k_tangent,
        c_tangent: p.contact.c_tangent,
        mu: p.contact.mu,
    };
    // Standing: the contact points' mean height on the board at the root's x y, less
    // the static sag of the springs under the robot's weight.
    let [x, y] = p.urdf.initial_xy[..] else {
        return Err(usage(format!(
            "urdf.initial_xy has {} entries: expected x y",
            p.urdf.initial_xy.len()
        )));
    };
    let mut data = robot_model::Data::new(&model);
    model
        .forward(&mut data, &Isometry3::identity(), &q)
        .map_err(|e| usage(format!("urdf.initial_q: {e}")))?;
    let mean = frames
        .iter()
        .map(|&f| model.frame_placement(&data, f).translation.vector)
        .sum::<Vector3<f64>>()
        / frames.len() as f64;
    let sag = model.total_mass * p.gravity / (frames.len() as f64 * contact.k_normal);
    let r = ground.rotation(0.0);
    let on_board = ground.pivot + Vector3::new(x, y, 0.0);
    // On blocks, the points stand that much higher on average (board coordinates of a
    // point: the root's x y plus its offset from the points' mean).
    let raise = frames
        .iter()
        .map(|&f| {
            let p = model.frame_placement(&data, f).translation.vector - mean;
            ground.block_height(x + p.x, y + p.y)
        })
        .sum::<f64>()
        / frames.len() as f64;
    let base_pos = on_board - r * mean - r * Vector3::z() * (sag - raise);
    let base = Isometry3::from_parts(
        base_pos.into(),
        nalgebra::UnitQuaternion::from_rotation_matrix(&r),
    );
    let config = SimConfig {
        gravity: p.gravity,
        substeps: p.urdf.substeps as usize,
        contact,
        joint_damping: p.urdf.joint_damping,
        actuator: multibody_sim::ActuatorConfig {
            coulomb_friction: p.actuator.coulomb_friction,
            coulomb_velocity: p.actuator.coulomb_velocity,
            torque_lag: p.actuator.torque_lag,
            delay_steps: (p.actuator.delay / p.dt).round() as usize,
            backlash: p.actuator.backlash,
            gear_stiffness: p.actuator.gear_stiffness,
            motor_inertia: p.actuator.motor_inertia,
        },
        joint_stops: p.urdf.joint_stops.then_some(multibody_sim::JointStops {
            stiffness: p.urdf.stop_stiffness,
            damping: p.urdf.stop_damping,
        }),
    };
    log::info!(
        "urdf model `{}`: {} joints, {:.2} kg, {} contact points, {} pushes, slope keys {:?}",
        model.name,
        model.nq(),
        model.total_mass,
        frames.len(),
        pushes.len(),
        ground.keys
    );
    let mut sim =
        Simulator::new(model, frames, ground, config, base, q).map_err(|e| usage(e.to_string()))?;
    sim.pushes = pushes;
    // Stops and friction the integrator cannot hold at this step: refused before step 0.
    sim.check_joint_stability(p.dt)
        .map_err(|e| usage(format!("urdf.substeps, urdf.stop_*: {e}")))?;
    // The first evaluation of the forces, so that step 0's load cells read the weight.
    sim.step(&vec![0.0; sim.model.nq()], 0.0)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let com0 = sim.com_state().map_err(|e| anyhow::anyhow!("{e}"))?.0;
    let fall_height = p.urdf.fall_fraction * sim.ground.height(&com0, 0.0);
    Ok(Built {
        sim,
        imu_in_root,
        cell_names,
        fall_height,
    })
}
