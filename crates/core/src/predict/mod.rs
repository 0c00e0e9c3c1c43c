//! Predictions from a ball-state estimate: the table bounce (time, point, state after it),
//! plane crossings (`z = h`, `y = c`) with the time left until them, and the post-bounce
//! path sampled without allocation.
//!
//! Queries are free functions on a [`BallState`](crate::ball::BallState) at a time `t_s`
//! (any time base; the results use the same one). `Ok(None)` means "not before the rollout
//! ends": the step cap `RolloutOptions::max_steps` (the horizon), the net, a table edge or
//! the floor. Every loop is bounded by that cap; crossing refinements by
//! `max_refine_iterations`. The robot stands at the −y end: its bounce is
//! [`BounceSelector::OwnHalf`], the first with `y < 0`.
//!
//! - [`bounce`] — [`predict_bounce`], [`Bounce`], [`BounceSelector`]; the robot-half bounce
//!   found ahead or behind the ball ([`BounceSearch`], [`RobotBounce`]);
//! - [`crossing`] — [`predict_crossing`], [`Plane`], [`Direction`], [`Crossing`],
//!   [`RefineStatus`];
//! - [`path`] — [`path_after_bounce`] ([`PathAfterBounce`]), [`fill_path_after_bounce`];
//!   [`walk_after_bounce`] (the path the strike candidates are placed on, [`PathEnd`]);
//! - [`search`] — the one crossing search inside a step ([`locate`] on [`FlightPoint`]s,
//!   for a [`Level`]), shared by the crossings and the strike candidates;
//! - [`options`] — [`PredictOptions`]; [`error`] — [`PredictError`].

pub mod bounce;
pub mod crossing;
pub mod error;
pub mod options;
pub mod path;
pub mod search;

pub use bounce::{Bounce, BounceFound, BounceSearch, BounceSelector, RobotBounce, predict_bounce};
pub use crossing::{Crossing, Direction, Plane, RefineStatus, predict_crossing};
pub use error::PredictError;
pub use options::{MAX_REFINE_ITERATIONS, PredictOptions};
pub use path::{
    NoBounce, PathAfterBounce, PathEnd, Walk, fill_path_after_bounce, path_after_bounce,
    walk_after_bounce,
};
pub use search::{FlightPoint, LOCATE_ITERATIONS, Level, Located, Refine, Way, locate};
