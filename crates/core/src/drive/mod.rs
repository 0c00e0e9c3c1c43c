//! The drive stage — axis drivers: from the controller's plan to what each axis's hardware takes every tick —
//! the absolute step count of a stepper axis, the velocity command of a servo axis.
//!
//! [`AxisDrivers::update`] runs once per controller tick, after
//! [`Controller::tick`](crate::control::Controller::tick) (`AxisDrivers::update_from` in
//! [`crate::control`] takes the controller's plan):
//! - when the plan id ([`Commands::plan_id`](crate::control::Commands::plan_id)) changed, it
//!   copies the new plan ([`Controller::plan`](crate::control::Controller::plan)). A new
//!   plan starts at the reference the old one had at that tick (the controller plans from
//!   its own reference), so position, velocity and the step count carry on continuously;
//! - **stepper axis**: it generates the steps of the window from the end of the previous
//!   window to the end of the coming tick (`now + period`) with the pulse stage's
//!   [`StepGenerator`] over the plan clipped to the window, and returns the absolute motor
//!   count after them (the count the axis must have at the end of the coming tick). The
//!   generator's convention — the count is the planned position in steps rounded to the
//!   nearest integer — makes the count at a window's end equal to the start count of the
//!   next window, across plan changes too. The window's step events are handed to a sink
//!   ([`AxisDrivers::update_with`]) with absolute timer ticks, for a step queue;
//! - **servo axis**: [`ServoAxis`] gives the velocity command of the coming tick from the
//!   plan and the measured position — feed-forward plus a bounded proportional correction —
//!   with the feed-forward the inverse of the drive's dynamics: a velocity-mode drive that
//!   applies a command after a transport delay `d` (`delay_s`) and follows it with a
//!   first-order lag `τ` (`time_constant_s`) is commanded, over the period `[t + d, t + d + T]`
//!   in which the command acts, the plan's mean velocity there plus τ times its change from
//!   the period before, over T (the backward-difference inverse of `τ dv/dt = u − v`). It
//!   tracks a constant acceleration as the plan's velocity at `t + d + τ` does, and also
//!   leaves an acceleration with the plan's velocity, where the `t + d + τ` sample lags by
//!   ≈ a τ / e (4 mm/s per m/s² at τ = 4 ms: the paddle came 34 mm/s slow to the ball at the
//!   end of a strike's run-up, `docs/control.md`). The correction is still closed on the
//!   plan's position *now* (the measurement is shifted by the displacement to the period's
//!   start before [`ServoAxis::update`]).
//!
//! Why a generator per window: [`StepGenerator`] borrows the trajectory it runs over, and a
//! driver that owns its plan copy cannot hold a generator borrowing it across ticks. A window
//! is one tick long and holds at most [`STRIKE_PIECES`] + 1 clipped pieces, so building the
//! generator costs little more than the steps it emits. Across a window boundary the
//! generator's own spacing checks do not see the previous window's last step: the driver
//! checks that spacing itself and, in the rare case of a reversal straddling the boundary
//! closer than the driver's set-up time, delays the step to the earliest allowed tick
//! (counted in [`DriveStats::delayed_steps`]).
//!
//! `no_std`, no allocation, no panics; generic over [`Real`].
//!
//! - [`config`]: [`DriveConfig`] — per axis a stepper ([`StepperAxisConfig`]) or a servo
//!   ([`ServoAxisConfig`]), and the tick; validated;
//! - [`drivers`]: [`AxisDrivers`] — the plan copy and the per-window step generation and
//!   servo commands, [`AxisOutput`], [`DriveStats`];
//! - [`DriveError`]: the stage's error.

pub mod config;
pub mod drivers;
pub mod error;

pub use config::{AxisDriveConfig, DriveConfig, ServoAxisConfig, StepperAxisConfig};
pub use drivers::{AxisDrivers, AxisOutput, DriveStats};
pub use error::DriveError;
