//! A rigid-body model built once from a URDF, with Pinocchio's model/data split: a
//! [`Model`] (tree, inertias, joint axes) and a reusable [`Data`] workspace, so that
//! kinematic queries allocate nothing once the workspace exists.
//!
//! Supported joints: revolute, continuous, prismatic and fixed, on a fixed base.

pub mod crba;
pub mod dynamics;
pub mod gravity;
pub mod kinematics;
pub mod mass_matrix;
pub mod model;

pub use dynamics::Dynamics;
pub use kinematics::Data;
pub use model::{Model, ModelError};
