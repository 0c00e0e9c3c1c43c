//! Planning: from a chosen strike (point, time, ball velocity) to a paddle path with a
//! speed profile and a paddle posture.
//!
//! - [`yang`](yang_plan): Yang et al. 2010, "paper mode" — mode selection (abandon,
//!   straight, curved), the line/arc path of eqs 1-13, the speed plan of eqs 14-20 (with its
//!   timing feasibility reported, never NaN) and the posture of eqs 21-22
//!   (`docs/planning-yang.md`);
//! - [`Path`], [`SpeedProfile`]: the planar line/arc path type and the piecewise speed
//!   profile it is sampled with, by arc length or by time;
//! - [`plan_strike`], [`check_strike`], [`plan_stop`]: the limit-aware planner of all five
//!   axes (frame M, [`crate::robot`] limits) from the current state through the strike
//!   (pose and velocity at `t_hit`) and a follow-through back home, as a
//!   [`StrikeTrajectory`] of [`crate::motion`] profiles: per-axis closed forms
//!   (`axis_profile.rs`) and, with jerk limits, jerk-limited profiles (`jerk_profile.rs`);
//!   `TimeInfeasible` gives the earliest feasible time;
//! - [`PlanError`]: the stage's error.
//!
//! Cargo features (both default): `yang` (the paper-mode planner, [`Path`] and
//! [`SpeedProfile`]) and `jerk` (the jerk-limited profiles); the firmware builds without them.

mod axis_profile;
mod error;
#[cfg(feature = "jerk")]
mod jerk_profile;
#[cfg(feature = "yang")]
mod path;
mod strike_plan;
#[cfg(feature = "yang")]
mod yang;

pub use error::PlanError;
#[cfg(feature = "yang")]
pub use path::{
    PATH_CAPACITY, PROFILE_CAPACITY, Path, PathPoint, Segment, SegmentGeom, SpeedPhase,
    SpeedProfile, TimeSample, Turn, wrap_angle,
};
pub use strike_plan::{
    DEFAULT_FOLLOW_THROUGH_S, DEFAULT_HOME, STRIKE_PIECES, StrikeInput, StrikeTrajectory,
    check_strike, plan_stop, plan_strike, plan_strike_into,
};
#[cfg(feature = "yang")]
pub use yang::{Infeasibility, YangMode, YangParams, YangPlan, yang_plan};
