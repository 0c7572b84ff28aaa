//! The messages the simulator publishes at one step, and the CSV record of the run.
// Outside data (samples, parameters) is never indexed unchecked here (#20).
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

use crate::csv_out::CsvOut;
use balance_core::disturbance::DisturbanceValue;
use balance_msgs::{Clock, GroundTruth, Header, JointState, LoadCell, LoadCellArray, Time};
use planar_sim::planar_model::{Contact, ContactForces, PlanarState};

/// What the simulator knows at step k.
#[derive(Debug, Clone, Copy)]
pub struct StepData {
    pub stamp_ns: u64,
    pub state: PlanarState,
    /// The torque being applied (the last command), which the contact forces reflect.
    pub tau: f64,
    pub forces: ContactForces,
    pub disturbance: DisturbanceValue,
}

pub fn header(stamp_ns: u64, frame: &str) -> Header {
    Header {
        stamp: Time::from_nanos(stamp_ns),
        frame_id: frame.to_string(),
    }
}

pub fn clock(s: &StepData) -> Clock {
    Clock {
        clock: Time::from_nanos(s.stamp_ns),
    }
}

pub fn joint_state(s: &StepData, joint: &str, frame: &str) -> JointState {
    JointState {
        header: header(s.stamp_ns, frame),
        name: vec![joint.to_string()],
        position: vec![s.state.theta],
        velocity: vec![s.state.theta_dot],
        effort: vec![s.tau],
    }
}

/// The heel's and the toe's cells, named by the first two of `names` (the parameters'
/// `cell_names`, which the planar model checks hold two; an empty name otherwise).
pub fn load_cells(s: &StepData, names: &[String], frame: &str) -> LoadCellArray {
    let name = |i: usize| names.get(i).cloned().unwrap_or_default();
    LoadCellArray {
        header: header(s.stamp_ns, frame),
        cells: vec![
            LoadCell {
                name: name(0),
                force: s.forces.heel,
            },
            LoadCell {
                name: name(1),
                force: s.forces.toe,
            },
        ],
    }
}

/// The ground truth of step `s`, with the realtime loop figures so far.
pub fn ground_truth(
    s: &StepData,
    half_length: f64,
    loop_latency: f64,
    deadline_misses: u64,
) -> GroundTruth {
    GroundTruth {
        header: header(s.stamp_ns, "world"),
        disturbance_force_x: s.disturbance.fx,
        disturbance_force_y: s.disturbance.fy,
        slope: s.disturbance.slope,
        theta: s.state.theta,
        theta_dot: s.state.theta_dot,
        heel_force: s.forces.heel,
        toe_force: s.forces.toe,
        cop: s.forces.cop(half_length),
        foot_angle: s.state.phi,
        contact_state: s.state.contact.name().to_string(),
        fell: s.state.contact == Contact::Fallen,
        loop_latency,
        deadline_misses,
    }
}

/// The planar run's trajectory.csv columns, one row a step (docs/experiments.md).
pub const CSV_HEADER: [&str; 15] = [
    "t",
    "theta",
    "theta_dot",
    "foot_angle",
    "tau",
    "heel_force",
    "toe_force",
    "cop",
    "slope",
    "fx",
    "fy",
    "contact",
    "fell",
    "command_latency_us",
    "command_timed_out",
];

/// Writes step `s` of the planar model as a row of [`CSV_HEADER`]; `latency_us` is the
/// command latency measured in realtime (NaN in lockstep).
pub fn csv_row(
    csv: &mut CsvOut,
    s: &StepData,
    half_length: f64,
    latency_us: f64,
    timed_out: bool,
) -> csv::Result<()> {
    csv.time(s.stamp_ns)?;
    for x in [
        s.state.theta,
        s.state.theta_dot,
        s.state.phi,
        s.tau,
        s.forces.heel,
        s.forces.toe,
        s.forces.cop(half_length),
        s.disturbance.slope,
        s.disturbance.fx,
        s.disturbance.fy,
    ] {
        csv.number(x)?;
    }
    csv.text(s.state.contact.name())?;
    csv.text(s.state.contact == Contact::Fallen)?;
    csv.text(latency_us)?;
    csv.text(timed_out)?;
    csv.end_row()
}

/// The effort for `joint` in a command, or why it cannot be used.
pub fn command_effort(cmd: &JointState, joint: &str) -> Result<f64, String> {
    let Some(i) = cmd.name.iter().position(|n| n == joint) else {
        return Err(format!(
            "/joint_commands has no joint `{joint}` (names: {:?})",
            cmd.name
        ));
    };
    if cmd.effort.len() != cmd.name.len() {
        return Err(format!(
            "/joint_commands has {} names but {} efforts: expected one effort per name",
            cmd.name.len(),
            cmd.effort.len()
        ));
    }
    let Some(&e) = cmd.effort.get(i) else {
        return Err(format!("/joint_commands has no effort for `{joint}`"));
    };
    if !e.is_finite() {
        return Err(format!(
            "/joint_commands effort for `{joint}` is {e}: expected a finite torque"
        ));
    }
    Ok(e)
}
