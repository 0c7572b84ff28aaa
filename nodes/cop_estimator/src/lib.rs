//! The CoP estimator's parameters and its message, without DDS: `main.rs` wires them to
//! topics, and the balance controller composes the same estimator in its process when it
//! reads the sensors itself (`inputs: sensors`, full-body law).

// Outside data (samples, files, command lines) is never indexed unchecked (#20).
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

use balance_core::cop::{CellConfig, CopError, CopEstimate, CopEstimator};
use balance_msgs::{CenterOfPressure, Header, LoadCellArray, Point};
use node_runtime::{LoopQos, Range};

node_runtime::parameters! {
    /// Parameters of the CoP estimator.
    pub struct CopParams {
        /// The load cells: the `cells.*` parameters.
        cells: group CopCellsParams;
        /// A foot is in contact above this normal force [N].
        contact_threshold: f64 = 1.0, Range::float(0.0, 1e5), dynamic;
        /// Plausible force range per cell [N]; readings outside are rejected.
        min_force: f64 = -50.0, Range::float(-1e6, 0.0), dynamic;
        /// Upper end of the plausible range [N].
        max_force: f64 = 2000.0, Range::float(0.0, 1e6), dynamic;
        /// Publish one invalid CoP when no load_cells arrived for this long [s] (wall time).
        stale_timeout: f64 = 0.05, Range::float(0.001, 60.0), dynamic;
        /// QoS of the 1 kHz loop topics: reliable (lockstep needs it) or sensor_data (best-effort, for realtime).
        loop_qos: LoopQos = LoopQos::Reliable, Range::OneOf(LoopQos::NAMES), fixed;
        /// frame_id of the CoP.
        frame_id: String = "foot".to_string(), Range::Any, fixed;
    }
}

node_runtime::parameters! {
    /// cop_estimator: the `cells.*` parameters.
    pub struct CopCellsParams {
        /// Load cell names, as in the load_cells message.
        names: Vec<String> = vec!["heel".to_string(), "toe".to_string()], Range::Any, fixed;
        /// The foot each cell belongs to (same length as cells.names).
        feet: Vec<String> = vec!["foot".to_string(), "foot".to_string()], Range::Any, fixed;
        /// Cell x positions in the CoP frame [m], positive toward the toe.
        x: Vec<f64> = vec![-0.06, 0.06], Range::float(-10.0, 10.0), fixed;
        /// Cell y positions [m], positive to the left.
        y: Vec<f64> = vec![0.0, 0.0], Range::float(-10.0, 10.0), fixed;
        /// Tare offsets [N] (empty: all 0); force = gain * (raw - offset).
        offsets: Vec<f64> = vec![], Range::float(-1e5, 1e5), fixed;
        /// Gains (empty: all 1).
        gains: Vec<f64> = vec![], Range::float(-1e5, 1e5), fixed;
    }
}

/// The estimator of `p`, its lists checked against each other (an error names the list).
pub fn estimator(p: &CopParams) -> Result<CopEstimator, String> {
    let n = p.cells.names.len();
    for (name, len) in [
        ("cells.feet", p.cells.feet.len()),
        ("cells.x", p.cells.x.len()),
        ("cells.y", p.cells.y.len()),
    ] {
        if len != n {
            return Err(format!(
                "{name} has {len} entries but cells.names has {n}: expected one per cell"
            ));
        }
    }
    for (name, v) in [
        ("cells.offsets", &p.cells.offsets),
        ("cells.gains", &p.cells.gains),
    ] {
        if !v.is_empty() && v.len() != n {
            return Err(format!(
                "{name} has {} entries but cells.names has {n}: expected none or one per cell",
                v.len()
            ));
        }
    }
    if n == 0 {
        return Err("cells.names is empty: expected at least one load cell".into());
    }
    let cells = p
        .cells
        .names
        .iter()
        .zip(&p.cells.feet)
        .zip(p.cells.x.iter().zip(&p.cells.y))
        .enumerate()
        .map(|(i, ((name, foot), (&x, &y)))| CellConfig {
            name: name.clone(),
            foot: foot.clone(),
            x,
            y,
            offset: p.cells.offsets.get(i).copied().unwrap_or(0.0),
            gain: p.cells.gains.get(i).copied().unwrap_or(1.0),
        })
        .collect();
    Ok(CopEstimator::new(
        cells,
        p.contact_threshold,
        p.min_force,
        p.max_force,
    ))
}

/// An invalid CoP saying `reason`, for the feet `feet`: NaN where a number would be.
pub fn invalid(header: Header, reason: String, feet: &[String]) -> CenterOfPressure {
    CenterOfPressure {
        header,
        valid: false,
        reason,
        cop: Point {
            x: f64::NAN,
            y: f64::NAN,
            z: 0.0,
        },
        normal_force: f64::NAN,
        foot_names: feet.to_vec(),
        foot_cop: vec![
            Point {
                x: f64::NAN,
                y: f64::NAN,
                z: 0.0
            };
            feet.len()
        ],
        foot_normal_force: vec![f64::NAN; feet.len()],
        foot_contact: vec![false; feet.len()],
    }
}

/// The CoP of one `load_cells` sample as `cop` carries it (`header`: the sample's stamp,
/// the CoP's frame): valid, or invalid with the reason; `scratch` as
/// [`CopEstimator::estimate`]'s. The one conversion, for the node and the controller.
pub fn cop_message(
    est: &CopEstimator,
    msg: &LoadCellArray,
    header: Header,
    scratch: &mut Vec<Option<f64>>,
) -> (CenterOfPressure, Option<CopError>) {
    let r: Vec<(&str, f64)> = msg
        .cells
        .iter()
        .map(|c| (c.name.as_str(), c.force))
        .collect();
    match est.estimate(&r, scratch) {
        Ok(c) => (valid(header, &c), None),
        Err(e) => (invalid(header, e.to_string(), &est.feet), Some(e)),
    }
}

/// A valid CoP from `c`.
fn valid(header: Header, c: &CopEstimate) -> CenterOfPressure {
    CenterOfPressure {
        header,
        valid: true,
        reason: String::new(),
        cop: Point {
            x: c.x,
            y: c.y,
            z: 0.0,
        },
        normal_force: c.normal_force,
        foot_names: c.feet.iter().map(|f| f.name.clone()).collect(),
        foot_cop: c
            .feet
            .iter()
            .map(|f| Point {
                x: f.x,
                y: f.y,
                z: 0.0,
            })
            .collect(),
        foot_normal_force: c.feet.iter().map(|f| f.normal_force).collect(),
        foot_contact: c.feet.iter().map(|f| f.contact).collect(),
    }
}
