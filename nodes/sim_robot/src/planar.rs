//! The planar model of Ito 2017 (Fig. 2) as the loop's plant: one ankle joint, heel and
//! toe load cells, the planar ground truth.

use crate::csv_out::CsvOut;
use crate::params::SimParams;
use crate::runner::{await_acknowledgment, Plant};
use crate::sensors::{self, command_effort, csv_row, StepData, CSV_HEADER};
use anyhow::Context;
use balance_core::disturbance::Disturbance;
use balance_msgs::{Clock, GroundTruth, JointState, LoadCellArray};
use dds_link::{qos, qos::loop_qos, usage, Publisher, RosNode};
use planar_sim::planar_model::{Contact, PlanarModel, PlanarState};
use std::time::Instant;

pub struct PlanarPlant {
    p: SimParams,
    model: PlanarModel,
    dist: Disturbance,
    s: StepData,
    clock: Publisher<Clock>,
    joints: Publisher<JointState>,
    cells: Publisher<LoadCellArray>,
    truth: Publisher<GroundTruth>,
    csv: CsvOut,
}

impl PlanarPlant {
    pub fn new(p: &SimParams, node: &mut RosNode) -> anyhow::Result<Self> {
        let dist = p.disturbance().map_err(usage)?;
        if p.cell_names.len() != 2 {
            return Err(usage(format!(
                "cell_names has {} entries: the planar foot has exactly two cells (heel, toe)",
                p.cell_names.len()
            )));
        }
        let csv = CsvOut::create(&p.output_csv, CSV_HEADER)
            .with_context(|| format!("output_csv `{}`", p.output_csv))?;
        log::info!("planar model, disturbance {dist:?}");
        let model = PlanarModel::new(p.planar());
        let s = step_data(&model, &dist, 0, PlanarState::upright(p.initial_theta), 0.0);
        Ok(Self {
            model,
            dist,
            s,
            clock: node.publisher("/clock", qos::clock())?,
            joints: node.publisher("joint_states", loop_qos(p.loop_qos))?,
            cells: node.publisher("load_cells", loop_qos(p.loop_qos))?,
            truth: node.publisher("sim/ground_truth", loop_qos(p.loop_qos))?,
            csv,
            p: p.clone(),
        })
    }
}

/// What the simulator knows at `stamp_ns` in `state` with torque `tau` applied.
fn step_data(
    model: &PlanarModel,
    dist: &Disturbance,
    stamp_ns: u64,
    state: PlanarState,
    tau: f64,
) -> StepData {
    let d = dist.at(stamp_ns as f64 * 1e-9, model.p.body_mass, model.p.gravity);
    StepData {
        stamp_ns,
        state,
        tau,
        forces: model.forces(&state, tau, &d),
        disturbance: d,
    }
}

impl Plant for PlanarPlant {
    type Command = f64;

    fn command(&self, msg: &JointState) -> Result<f64, String> {
        command_effort(msg, &self.p.joint_name)
    }

    fn stamp_ns(&self) -> u64 {
        self.s.stamp_ns
    }

    /// The load cells before the joints, so that a controller cycling on the joint sample
    /// has the same step's CoP.
    fn publish(&mut self, loop_latency: f64, deadline_misses: u64) -> anyhow::Result<()> {
        let (s, f) = (&self.s, &self.p.frame_id);
        dds_link::publish(
            &self.cells,
            sensors::load_cells(s, &self.p.cell_names, f),
            "load cells",
        )?;
        dds_link::publish(
            &self.joints,
            sensors::joint_state(s, &self.p.joint_name, f),
            "joint states",
        )?;
        let truth = sensors::ground_truth(
            s,
            self.model.p.foot_half_length,
            loop_latency,
            deadline_misses,
        );
        dds_link::publish(&self.truth, truth, "ground truth")?;
        dds_link::publish(&self.clock, sensors::clock(s), "/clock")?;
        Ok(())
    }

    fn step(&mut self, cmd: &f64, stamp_ns: u64) -> anyhow::Result<()> {
        let mut state = self.s.state;
        self.model
            .step(&mut state, *cmd, &self.s.disturbance, self.p.dt);
        self.s = step_data(&self.model, &self.dist, stamp_ns, state, *cmd);
        Ok(())
    }

    fn fallen(&self) -> bool {
        self.s.state.contact == Contact::Fallen
    }

    fn log(&mut self, latency_us: f64, timed_out: bool) -> anyhow::Result<()> {
        csv_row(
            &mut self.csv,
            &self.s,
            self.model.p.foot_half_length,
            latency_us,
            timed_out,
        )
        .with_context(|| format!("output_csv `{}`", self.p.output_csv))
    }

    /// The ankle damped: tau = -D theta' (theta' the joint velocity joint_states reports).
    fn timeout_command(&self, damping: f64) -> f64 {
        -damping * self.s.state.theta_dot
    }

    fn finish(&mut self) -> anyhow::Result<()> {
        self.csv.finish()?;
        Ok(())
    }

    fn await_acknowledgments(&self, what: &str, until: Instant) {
        await_acknowledgment("joint_states", &self.joints, what, until);
        await_acknowledgment("load_cells", &self.cells, what, until);
        await_acknowledgment("sim/ground_truth", &self.truth, what, until);
    }
}
