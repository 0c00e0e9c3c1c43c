//! Axis output: step/direction pulses for the stepper axes and velocity commands for the
//! servo axes, computed from the planned motion ([`crate::motion`]).
//!
//! - [`scaling`]: [`AxisScaling`] — steps per metre or radian (microstepping, gear ratio,
//!   direction), validated;
//! - [`config`]: [`StepperConfig`] — timer tick, pulse width, minimum step interval,
//!   direction set-up, maximum step rate, in ticks;
//! - [`step_times`]: the exact crossing solver (closed-form inverse of constant-velocity and
//!   constant-acceleration pieces, safeguarded Newton on the monotone, convex sub-segments
//!   of cubic ones);
//! - [`event`]: [`StepEvent`], one step (tick and direction), shared by both;
//! - [`stepper`]: the emitter — [`StepGenerator`] (batch: [`StepGenerator::fill_step_times`],
//!   up-front [`StepGenerator::check`]) and [`StepEmitter`] (per tick:
//!   [`StepEmitter::poll`] → [`StepDir`]) on the same generator;
//! - [`verify`]: [`verify_steps`], a `check_line`-style re-simulation of emitted steps
//!   against the plan;
//! - [`servo`]: [`ServoAxis`] — feed-forward plus bounded proportional correction at the
//!   servo rate, saturated at the axis limits, with flags;
//! - [`PulseError`]: the stage's error.
//!
//! **Convention and bound** (`docs/pulses.md`): the motor count is the planned position in
//! steps rounded to the nearest integer, so step `k` happens when `s·p(t)` crosses the
//! half-step boundary `k ± ½`. Every emitted step lies within one tick *before* its exact
//! crossing time (never late; plus a 2⁻¹⁶-tick floor guard in `f64`), so the emitted
//! position never differs from the planned one by more than ½ step + one tick's worth of
//! motion — except inside a cancelled reversal pair (a step and the step back closer than
//! the driver allows), where the excess is at most `v·W/2` (`v·W/4` for a
//! constant-acceleration reversal), `W` the reversal window.

pub mod config;
pub mod error;
pub mod event;
pub mod scaling;
pub mod servo;
pub mod step_times;
pub mod stepper;
pub mod verify;

pub use config::StepperConfig;
pub use error::PulseError;
pub use event::StepEvent;
pub use scaling::AxisScaling;
pub use servo::{Saturation, ServoAxis, ServoCommand, ServoConfig};
pub use stepper::{StepDir, StepEmitter, StepGenerator, StepSummary};
pub use verify::{VerifyOptions, VerifyReport, verify_steps};

#[cfg(test)]
mod tests;
