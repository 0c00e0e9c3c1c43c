#![no_std]
#![warn(clippy::std_instead_of_core)]
// No panicking index, unwrap, expect or panic in the product code (tests may).
#![cfg_attr(
    not(test),
    deny(
        clippy::indexing_slicing,
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic
    )
)]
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
//! Shared modules: [`math`] (the scalar and vector types), [`linalg`] (the Cholesky and LU
//! solves, bit for bit nalgebra's, without its panicking paths), [`frames`] (T, M and the
//! transforms), [`robot`] (the five axes and their limits), [`error`] (the error kinds every
//! stage shares: `NonFinite`, `NonPositive`, `OutOfRange`).
//!
//! Stages, one folder each, each with its own error type; a stage imports only the stages
//! before it in this list, and [`control`] is the one that combines them:
//! - [`ball`]: ball and table parameters, the flight model, the table-bounce impact map,
//!   and rollouts through them;
//! - [`estimate`]: the ball-state estimator fed with timestamped stereo observations;
//! - [`predict`]: bounce, post-bounce path and plane crossings from an estimate;
//! - [`strike`]: the strike point (Su's fuzzy decision and the plane strategies), the
//!   outgoing velocity and the racket model;
//! - [`motion`]: piecewise-cubic axis profiles, what the planners hand to the pulses;
//! - [`plan`]: Yang's paper planner and the limit-aware 5-axis strike planner;
//! - [`pulse`]: step times and emitters for the stepper axes, velocity commands for the
//!   servo axes;
//! - [`drive`]: the axis drivers, from a plan to each axis's output every tick;
//! - [`control`]: the fixed-rate controller (one `tick` per period) and its replay.
//!
//! `testing` (tests, and the `testing` feature for the other crates' tests): shared test
//! support.

#[cfg(test)]
extern crate std;

pub mod ball;
pub mod control;
pub mod drive;
pub mod error;
pub mod estimate;
pub mod frames;
pub mod linalg;
pub mod math;
pub mod motion;
pub mod plan;
pub mod predict;
pub mod pulse;
pub mod robot;
pub mod strike;
#[cfg(any(test, feature = "testing"))]
pub mod testing;
