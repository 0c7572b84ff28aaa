//! A rigid-body model built once from a URDF, with Pinocchio's model/data split: a
//! [`Model`] (tree, inertias, joint axes) and a reusable [`Data`] workspace, so that
//! kinematic queries allocate nothing once the workspace exists.
//!
//! Supported joints: revolute, continuous, prismatic and fixed (and `<mimic>`), on a fixed
//! root or a free flyer ([`Root`], part of the model as Pinocchio's root joint). One
//! entry point per algorithm, each returning `Result` ([`ComputeError`] names an
//! argument of the wrong size): [`Model::forward`], [`Model::point_jacobian`],
//! [`Model::frame_jacobian`], [`Model::com_jacobian`], [`Model::gravity`],
//! [`Model::rnea`], [`Model::mass_matrix`], [`Model::forward_dynamics`].

pub mod aba;
pub mod crba;
pub mod dynamics;
pub mod floating;
pub mod frames;
pub mod gravity;
pub mod kinematics;
pub mod model;
pub mod pendulum;

pub use dynamics::{ComputeError, Method};
pub use frames::LinkTransform;
pub use kinematics::{jacobian_times, Data};
pub use model::{Model, ModelError, Root};
