#![no_std]
#![warn(clippy::std_instead_of_core)]
//! pingpong-core: the timing-critical part of the pingpong table-tennis robot.
//!
//! `no_std`, no `alloc`: every buffer has its capacity in its type, every loop has an
//! iteration cap, and every fallible query returns a typed error. Generic over
//! [`math::Real`] (`f32` on the firmware, `f64` for analysis).
//!
//! Frames ([`frames`]): table frame T (origin at the centre of the table top, x across, y
//! along the length toward the opponent, z up) unless a name says otherwise; robot frame M =
//! T shifted by (0, −1.37, 0), origin at the centre of the robot's end line.
//!
//! Stages, one folder each:
//! - [`ball`]: ball and table parameters, the flight model, the table-bounce impact map,
//!   and rollouts through them;
//! - [`estimate`]: the ball-state estimator fed with timestamped stereo observations;
//! - [`predict`]: bounce, post-bounce path and plane crossings from an estimate.

#[cfg(test)]
extern crate std;

pub mod ball;
pub mod control;
pub mod drive;
pub mod error;
pub mod estimate;
pub mod frames;
pub mod math;
pub mod motion;
pub mod plan;
pub mod predict;
pub mod pulse;
pub mod robot;
pub mod strike;
#[cfg(any(test, feature = "testing"))]
pub mod testing;
