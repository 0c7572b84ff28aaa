//! A floating-base robot from a URDF on compliant contacts (multibody_sim) as the loop's
//! plant: every joint commanded by effort, the IMU on the root link, a load cell under
//! each contact point, a board whose slope may change, pushes; `sim/robot_state` carries
//! the ground truth.

use crate::csv_out::CsvOut;
use crate::multibody_setup::{build, Built};
use crate::params::SimParams;
use crate::runner::{await_acknowledgment, Plant};
use crate::sensors::header;
use crate::truth_viz::TruthViz;
use anyhow::Context;
use balance_msgs::{
    Clock, Imu, JointState, LoadCell, LoadCellArray, Point, Quaternion, RobotGroundTruth, Time,
    Vector3 as V3,
};
use dds_link::{qos, qos::loop_qos, Publisher, RatedPublisher, RosNode};
use multibody_sim::{Gaussian, SensorNoise, Simulator};
use nalgebra::{Isometry3, Vector3};
use std::time::Instant;

pub struct MultibodyPlant {
    p: SimParams,
    sim: Simulator,
    imu_in_root: Isometry3<f64>,
    cell_names: Vec<String>,
    noise: SensorNoise,
    rng: Gaussian,
    stamp_ns: u64,
    fall_height: f64,
    /// The CoM and its velocity at the current step (once per step, for the ground
    /// truth, the CSV and the fall check).
    com: (Vector3<f64>, Vector3<f64>),
    joints: Publisher<JointState>,
    imu: Publisher<Imu>,
    cells: Publisher<LoadCellArray>,
    truth: Publisher<RobotGroundTruth>,
    clock: Publisher<Clock>,
    csv: CsvOut,
    viz: TruthViz,
}

/// The multibody run's trajectory.csv columns before the joints' `q_<joint>` and the
/// last, `command_timed_out` (docs/experiments.md).
const CSV_COLUMNS: [&str; 19] = [
    "t",
    "base_x",
    "base_y",
    "base_z",
    "qx",
    "qy",
    "qz",
    "qw",
    "com_x",
    "com_y",
    "com_z",
    "com_vx",
    "com_vy",
    "com_vz",
    "slope_pitch",
    "slope_roll",
    "normal_force",
    "fell",
    "command_latency_us",
];

impl MultibodyPlant {
    pub fn new(p: &SimParams, node: &mut RosNode) -> anyhow::Result<Self> {
        let Built {
            mut sim,
            imu_in_root,
            cell_names,
            fall_height,
        } = build(p)?;
        let header = CSV_COLUMNS
            .iter()
            .map(|c| c.to_string())
            .chain(sim.model.joint_names.iter().map(|j| format!("q_{j}")))
            .chain(["command_timed_out".to_string()]);
        let csv = CsvOut::create(&p.output_csv, header)
            .with_context(|| format!("output_csv `{}`", p.output_csv))?;
        Ok(Self {
            noise: SensorNoise {
                joint_position: p.noise.joint_position,
                joint_velocity: p.noise.joint_velocity,
                encoder_step: p.noise.encoder_step,
                gyro: p.noise.gyro,
                accelerometer: p.noise.accelerometer,
                load_cell: p.noise.load_cell,
                load_cell_step: p.noise.load_cell_step,
            },
            rng: Gaussian::new(p.noise.seed as u64),
            stamp_ns: 0,
            com: sim.com_state().map_err(|e| anyhow::anyhow!("{e}"))?,
            fall_height,
            imu_in_root,
            cell_names,
            joints: node.publisher("joint_states", loop_qos(p.loop_qos))?,
            imu: node.publisher("imu", loop_qos(p.loop_qos))?,
            cells: node.publisher("load_cells", loop_qos(p.loop_qos))?,
            truth: node.publisher("sim/robot_state", loop_qos(p.loop_qos))?,
            clock: node.publisher("/clock", qos::clock())?,
            csv,
            viz: TruthViz {
                tf: RatedPublisher::new(node, "/tf", qos::tf(), p.tf_rate)?,
                markers: RatedPublisher::new(node, "markers", qos::default_qos(), p.markers_rate)?,
                prefix: p.tf_prefix.clone(),
                data: robot_model::Data::new(&sim.model),
            },
            sim,
            p: p.clone(),
        })
    }
}

impl Plant for MultibodyPlant {
    type Command = Vec<f64>;

    /// Every joint of the model by name, a finite effort each; a name the model lacks is
    /// an error, so is a joint left out.
    fn command(&self, msg: &JointState) -> Result<Vec<f64>, String> {
        let m = &self.sim.model;
        if msg.effort.len() != msg.name.len() {
            return Err(format!(
                "/joint_commands has {} names but {} efforts: expected one effort per name",
                msg.name.len(),
                msg.effort.len()
            ));
        }
        let mut tau = vec![f64::NAN; m.nq()];
        for (name, e) in msg.name.iter().zip(&msg.effort) {
            let j = m.joint_index(name).map_err(|_| {
                format!(
                    "/joint_commands names `{name}`, which is not a joint of `{}`",
                    m.name
                )
            })?;
            if !e.is_finite() {
                return Err(format!(
                    "/joint_commands effort for `{name}` is {e}: expected a finite torque"
                ));
            }
            if let Some(t) = tau.get_mut(j) {
                *t = *e;
            }
        }
        if let Some((name, _)) = m.joint_names.iter().zip(&tau).find(|(_, t)| t.is_nan()) {
            return Err(format!("/joint_commands has no effort for joint `{name}`"));
        }
        Ok(tau)
    }

    fn stamp_ns(&self) -> u64 {
        self.stamp_ns
    }

    fn publish(&mut self, loop_latency: f64, deadline_misses: u64) -> anyhow::Result<()> {
        let f = &self.p.frame_id;
        let n = &self.noise;
        let cells: Vec<LoadCell> = self
            .sim
            .load_cells()
            .iter()
            .zip(&self.cell_names)
            .map(|(force, name)| LoadCell {
                name: name.clone(),
                force: self.rng.measure(*force, n.load_cell, n.load_cell_step),
            })
            .collect();
        dds_link::publish(
            &self.cells,
            LoadCellArray {
                header: header(self.stamp_ns, f),
                cells,
            },
            "load cells",
        )?;
        let (q, v) = self.sim.encoders();
        let position = q
            .iter()
            .map(|x| self.rng.measure(*x, n.joint_position, n.encoder_step))
            .collect();
        let velocity = v
            .iter()
            .map(|x| self.rng.measure(*x, n.joint_velocity, 0.0))
            .collect();
        dds_link::publish(
            &self.joints,
            JointState {
                header: header(self.stamp_ns, f),
                name: self.sim.model.joint_names.clone(),
                position,
                velocity,
                effort: self.sim.applied.clone(),
            },
            "joint states",
        )?;
        let r = self.sim.imu(&self.imu_in_root);
        let o = r.orientation;
        let noisy = |v: Vector3<f64>, s: f64, rng: &mut Gaussian| v.map(|x| rng.measure(x, s, 0.0));
        let gyro = noisy(r.angular_velocity, n.gyro, &mut self.rng);
        let acc = noisy(r.linear_acceleration, n.accelerometer, &mut self.rng);
        let var = |s: f64| {
            let mut c = [0.0; 9];
            c[0] = s * s;
            c[4] = s * s;
            c[8] = s * s;
            c
        };
        dds_link::publish(
            &self.imu,
            Imu {
                header: header(self.stamp_ns, f),
                orientation: Quaternion::from(&o),
                orientation_covariance: [0.0; 9],
                angular_velocity: V3::from(&gyro),
                angular_velocity_covariance: var(n.gyro),
                linear_acceleration: V3::from(&acc),
                linear_acceleration_covariance: var(n.accelerometer),
            },
            "imu",
        )?;
        let (com, com_v) = self.com;
        let s = &self.sim;
        let rot = s.base.rotation;
        // The free flyer's twist, in the root frame: the generalised velocity's first six.
        let [vx, vy, vz, wx, wy, wz] =
            *s.v.first_chunk::<6>()
                .context("the simulator's velocity has no free-flyer entries")?;
        let lin = rot * Vector3::new(vx, vy, vz);
        let ang = rot * Vector3::new(wx, wy, wz);
        let (pitch, roll) = s.ground.slope(s.t);
        let push: Vector3<f64> = s
            .pushes
            .iter()
            .filter(|p| s.t >= p.start && s.t < p.start + p.duration)
            .map(|p| p.force)
            .sum();
        let truth = RobotGroundTruth {
            header: header(self.stamp_ns, "world"),
            base_position: Point::from(&s.base.translation.vector),
            base_orientation: Quaternion::from(&rot),
            base_linear_velocity: V3::from(&lin),
            base_angular_velocity: V3::from(&ang),
            com: Point::from(&com),
            com_velocity: V3::from(&com_v),
            slope_pitch: pitch,
            slope_roll: roll,
            contact_names: self.cell_names.clone(),
            contact_forces: s.forces.iter().map(|c| V3::from(&c.force)).collect(),
            contact_active: s.forces.iter().map(|c| c.in_contact).collect(),
            contact_sliding: s.forces.iter().map(|c| c.sliding).collect(),
            push_force: V3::from(&push),
            fell: self.fallen(),
            loop_latency,
            deadline_misses,
        };
        dds_link::publish(&self.truth, truth, "robot state")?;
        dds_link::publish(
            &self.clock,
            Clock {
                clock: Time::from_nanos(self.stamp_ns),
            },
            "/clock",
        )?;
        // What a viewer draws, after everything the loop reads.
        self.viz.publish(&self.sim, &com, self.stamp_ns)?;
        Ok(())
    }

    fn step(&mut self, cmd: &Vec<f64>, stamp_ns: u64) -> anyhow::Result<()> {
        let dt = stamp_ns.saturating_sub(self.stamp_ns) as f64 * 1e-9;
        let t0 = self.sim.t;
        self.sim
            .step(cmd, dt)
            .map_err(|e| anyhow::anyhow!("simulation at t = {:.3} s: {e}", self.sim.t))?;
        self.stamp_ns = stamp_ns;
        // A joint whose first time beyond its limits fell in this step is logged now.
        for (j, (_, first)) in self.sim.beyond_limits.iter().enumerate() {
            let Some(t) = first.filter(|&t| t >= t0) else {
                continue;
            };
            if let (Some(name), Some(l)) = (
                self.sim.model.joint_names.get(j),
                self.sim.model.limits.get(j),
            ) {
                log::warn!(
                    "joint {name} went beyond its URDF limits [{}, {}] at t = {t:.4} s: {}",
                    l.lower,
                    l.upper,
                    if self.sim.config.joint_stops.is_some() {
                        "the stop pushes it back"
                    } else {
                        "not enforced (urdf.joint_stops: false)"
                    }
                );
            }
        }
        self.com = self
            .sim
            .com_state()
            .map_err(|e| anyhow::anyhow!("simulation at t = {:.3} s: {e}", self.sim.t))?;
        Ok(())
    }

    fn fallen(&self) -> bool {
        let c = self.com.0;
        self.sim.ground.height(&c, self.sim.t) < self.fall_height
    }

    /// Every joint damped: tau_j = -D q'_j (the joint rates: the last nq entries of the
    /// generalised velocity, after the free flyer's six).
    fn timeout_command(&self, damping: f64) -> Vec<f64> {
        let nq = self.sim.q.len();
        let rates = self.sim.v.get(self.sim.v.len().saturating_sub(nq)..);
        rates
            .unwrap_or_default()
            .iter()
            .map(|v| -damping * v)
            .collect()
    }

    fn log(&mut self, latency_us: f64, timed_out: bool) -> anyhow::Result<()> {
        if !self.csv.is_open() {
            return Ok(());
        }
        let (c, v) = self.com;
        let s = &self.sim;
        let (b, r) = (s.base.translation.vector, s.base.rotation);
        let (pitch, roll) = s.ground.slope(s.t);
        let normal: f64 = s.load_cells().iter().sum();
        let fell = self.fallen();
        let csv = &mut self.csv;
        let mut row = || -> csv::Result<()> {
            csv.time(self.stamp_ns)?;
            for x in [
                b.x, b.y, b.z, r.i, r.j, r.k, r.w, c.x, c.y, c.z, v.x, v.y, v.z, pitch, roll,
                normal,
            ] {
                csv.number(x)?;
            }
            csv.text(fell)?;
            csv.text(latency_us)?;
            for &q in &s.q {
                csv.number(q)?;
            }
            csv.text(timed_out)?;
            csv.end_row()
        };
        row().with_context(|| format!("output_csv `{}`", self.p.output_csv))
    }

    fn finish(&mut self) -> anyhow::Result<()> {
        self.csv.finish()?;
        for (name, (substeps, first)) in self
            .sim
            .model
            .joint_names
            .iter()
            .zip(&self.sim.beyond_limits)
        {
            if let Some(t) = first {
                log::info!(
                    "joint {name}: {substeps} substeps beyond its URDF limits, the first at t = {t:.4} s"
                );
            }
        }
        Ok(())
    }

    fn await_acknowledgments(&self, what: &str, until: Instant) {
        await_acknowledgment("joint_states", &self.joints, what, until);
        await_acknowledgment("imu", &self.imu, what, until);
        await_acknowledgment("load_cells", &self.cells, what, until);
        await_acknowledgment("sim/robot_state", &self.truth, what, until);
    }
}
