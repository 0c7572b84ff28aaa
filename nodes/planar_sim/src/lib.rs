//! The planar robot of Ito et al. 2017 as a simulated plant, with no DDS: the simulation
//! side of the suite, kept apart from the control library (`balance_core`), which it
//! drives through the same `Controller::update` the controller node calls.
//!
//! - [`planar_model`]: the inverted pendulum of Fig. 2 (eqs. 3-6), with the foot tipping
//!   about its toe or heel when a contact force would go negative.
//! - [`planar_loop`]: the whole loop in one process (plant, load cells, CoP, law), the
//!   reference for the distributed one.
//! - [`ito_sec3`]: the simulations of the paper's Sec. 3 (Figs. 4-9) and the measures its
//!   text quotes, and the identification of the body's inertia from Fig. 4.

pub mod ito_sec3;
pub mod planar_loop;
pub mod planar_model;
