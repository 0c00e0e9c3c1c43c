//! The fixed-rate controller: the whole hitting cycle from one [`Controller::tick`].
//!
//! `tick(now_us, frame, estop) -> Commands`: waiting at home → tracking the ball (the
//! [`Estimator`](crate::estimate::Estimator)) → strike chosen and planned (a
//! [`Strategy`](crate::strike::Strategy) and [`plan_strike`](crate::plan::plan_strike)) →
//! approach → strike → follow-through → return home → waiting. It re-predicts, re-selects
//! (with hysteresis) and re-plans on every accepted frame until the plan is committed
//! shortly before the hit; it abandons unreachable balls and goes home; it coasts on the
//! plan through lost frames and gives up safely after a timeout; an e-stop brakes every axis
//! at its full deceleration. Every reference it outputs is a sample of a plan that the
//! planner built within the axis limits. No allocation, no panics; deterministic.
//!
//! - [`config`]: [`ControllerConfig`] (plain data, `Default`, `validate()`);
//! - [`controller`]: [`Controller`], [`Commands`], [`Phase`], [`ControlEvent`];
//! - [`ControlError`]: the stage's error, which keeps the refusing stage's error as its cause;
//! - `AxisDrivers::update_from`: the drive stage ([`crate::drive`], the plan → step counts
//!   and servo commands every tick) fed with the controller's plan;
//! - [`refine`]: the selected strike's paddle state with the ball's spin (racket grip) and
//!   the paddle's thickness;
//! - [`reach`]: the strategies' reach check answered by the planner ([`PoseReach`],
//!   [`ExecutedReach`]) and the one mapping of the planner's refusal ([`plan_refusal`]);
//! - [`replay`]: a recorded frame sequence through the controller, commands as text (the
//!   firmware image and its host twin).

pub mod config;
pub mod controller;
pub mod error;
pub mod reach;
pub mod refine;
pub mod replay;

pub use config::ControllerConfig;
pub use controller::{AbandonReason, Commands, ControlEvent, Controller, Phase, StrikeInfo};
pub use error::ControlError;
pub use reach::{ExecutedReach, PoseReach, plan_refusal};
