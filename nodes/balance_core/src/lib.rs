//! The control algorithms of the balance suite, with no DDS and no simulated robot in
//! them (the planar plant is `planar_sim`'s, the multibody one `multibody_sim`'s):
//! unit-tested and benchmarked directly, wired to topics by the node binaries.
//!
//! - [`controller`]: the one controller interface and its three laws (planar and biped
//!   Ito, Hyon's full body).
//! - [`disturbance`]: the external force of eq. 21 (a slope) or a constant force, with onset,
//!   ramp and piecewise profiles in time.
//! - [`cop`]: centre of pressure from any number of load cells (eq. 16 and its N-cell form).
//! - [`ito_law`]: the ankle laws (1), (2), (20), (22).
//! - [`gain_design`]: the optimal (LQR) gains of the ankle law, the design of Sec. 4.3.
//! - [`stability`]: stationary posture, characteristic polynomial, Routh-Hurwitz and gain
//!   margin (eqs. 11-15, 23-30).
//! - [`watchdog`]: input deadlines and the safe behaviour.

pub mod controller;
pub mod cop;
pub mod disturbance;
pub mod gain_design;
pub mod hyon;
pub mod ito_law;
pub mod stability;
pub mod watchdog;
