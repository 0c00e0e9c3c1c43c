//! pingpong: the real-time software of a 5-DOF table-tennis robot.
//!
//! This umbrella crate re-exports the two libraries of the workspace:
//! - [`core`] (`pingpong-core`): the `no_std`, allocation-free timing-critical code
//!   (ball physics, estimation and prediction, ...), written once for `f32` and `f64`;
//! - [`sim`] (`pingpong-sim`): host-side tools around it (real ball-state data sets, ...).
//!
//! The end-to-end tests in `tests/` and the criterion benches in `benches/` belong to it.

pub use pingpong_core as core;
pub use pingpong_sim as sim;
