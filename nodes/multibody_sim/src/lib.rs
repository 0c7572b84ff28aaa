//! Floating-base multibody simulation of a URDF robot standing on compliant contacts:
//! the full-body simulator of Hyon 2007 (SD/FAST with a spring–damper ground) and of Ito
//! 2017's slope experiments (a board whose slope changes). No DDS: `sim_robot` wires it.
//!
//! - [`ground`]: the ground plane, its slope over time, its motion;
//! - [`contact`]: spring–damper normal force, Coulomb friction with stick and slip;
//! - [`sim`]: the robot on a free flyer, torques, pushes, integration;
//! - [`actuator`]: Coulomb friction, torque-tracking lag and delay of the joints' motors;
//! - [`sensors`]: encoders, IMU, load cells, noise and quantisation.

pub mod actuator;
pub mod contact;
pub mod ground;
pub mod sensors;
pub mod sim;

pub use actuator::ActuatorConfig;
pub use contact::{ContactForce, ContactParams};
pub use ground::{Block, Ground, SlopeKey};
pub use sensors::{Gaussian, ImuReading, SensorNoise};
pub use sim::{check_joint_stability, JointStops, Momentum, Push, SimConfig, SimError, Simulator};
