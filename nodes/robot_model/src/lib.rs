//! A rigid-body model built once from a URDF, with Pinocchio's model/data split: a
//! [`Model`] (tree, inertias, joint axes) and a reusable [`Data`] workspace, so that
//! kinematic queries allocate nothing once the workspace exists.
//!
//! Supported joints: revolute, continuous, prismatic and fixed (and `<mimic>`), on a fixed
//! base or a floating base (free flyer, [`floating`]).

pub mod aba;
pub mod crba;
pub mod dynamics;
pub mod floating;
pub mod frames;
pub mod gravity;
pub mod kinematics;
pub mod mass_matrix;
pub mod model;
pub mod pendulum;

pub use dynamics::{Dynamics, DynamicsError, Method, Root};
pub use kinematics::Data;
pub use model::{Model, ModelError};
