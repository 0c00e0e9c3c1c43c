//! Planned motion of the axes: piecewise-cubic position profiles in time.
//!
//! The planners produce it, the pulse generators and servo commands consume it. A
//! [`Piece`] is one cubic `p(τ) = c0 + c1 τ + c2 τ² + c3 τ³` over `τ ∈ [0, duration]`
//! (constant jerk; constant acceleration when `c3 = 0`). An [`AxisTrajectory`] is a
//! fixed-capacity, time-ordered, gap-free sequence of pieces for one axis. Units are the
//! axis's own (m for X, Y, Z; rad for S, P).

pub mod axis;
pub mod piece;

pub use axis::{AxisTrajectory, MotionError};
pub use piece::{AxisState, Piece};
