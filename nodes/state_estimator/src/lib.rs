//! The state estimator's logic, without DDS: joint velocities (measured or filtered),
//! leg odometry for a floating base, and the kinematic state built from them.

pub mod estimator;
pub mod leg_odometry;
pub mod velocity_filter;
