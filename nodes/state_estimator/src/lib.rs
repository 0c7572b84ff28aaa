//! The state estimator's logic, without DDS: joint velocities (measured or filtered),
//! leg odometry for a floating base, and the kinematic state built from them.

// Outside data (samples, parameters, URDF files) is never indexed unchecked (#20).
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

pub mod estimator;
pub mod leg_odometry;
pub mod params;
pub mod sync;
pub mod velocity_filter;
