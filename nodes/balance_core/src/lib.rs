//! The algorithms of the balance suite, with no DDS in them: unit-tested and benchmarked
//! directly, wired to topics by the node binaries.
//!
//! - [`planar_model`]: the inverted pendulum of Ito et al. 2017 (Fig. 2, eqs. 3-6), with the
//!   foot tipping about its toe or heel when a contact force would go negative.
//! - [`disturbance`]: the external force of eq. 21 (a slope) or a constant force, with onset,
//!   ramp and piecewise profiles in time.
//! - [`cop`]: centre of pressure from any number of load cells (eq. 16 and its N-cell form).
//! - [`ito_law`]: the ankle laws (1), (2), (20), (22).
//! - [`gain_design`]: the optimal (LQR) gains of the ankle law, the design of Sec. 4.3.
//! - [`stability`]: stationary posture, characteristic polynomial, Routh-Hurwitz and gain
//!   margin (eqs. 11-15, 23-30).
//! - [`watchdog`]: input deadlines and the safe behaviour.
//! - [`planar_loop`]: the whole loop in one process, the reference for the distributed one.

pub mod controller;
pub mod cop;
pub mod disturbance;
pub mod gain_design;
pub mod hyon;
pub mod ito_law;
pub mod planar_loop;
pub mod planar_model;
pub mod stability;
pub mod watchdog;
