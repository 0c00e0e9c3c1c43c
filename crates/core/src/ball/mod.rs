//! The ball and the table: parameters, the flight model, the table-bounce impact map,
//! and bounded rollouts through them.
//!
//! - [`params`]: [`BallParams`], [`BounceParams`], [`Table`] and their sum [`BallModel`],
//!   with defaults from DeepMind's system-identified MuJoCo model (`docs/physics.md`);
//! - [`state`]: [`BallState`] (position, velocity, spin, table frame T);
//! - [`flight`]: `a = g − (k_d|v| + c_v) v + k_m ω×v`, `dω/dt = −c_w ω`, and its RK4 step;
//! - [`bounce`]: the table impact map with spin;
//! - [`net`]: exact distances to the net's box (the ball touches it within r of the box);
//! - [`rollout`]: a fixed-step, bounded iterator over the flight with table bounces, the
//!   net and the table edges as obstacles, and the floor as the end.

pub mod bounce;
pub mod error;
pub mod flight;
pub mod net;
pub mod params;
pub mod rollout;
pub mod state;

pub use bounce::table_bounce;
pub use error::ModelError;
pub use flight::{acceleration, derivative, rk4_step, spin_rate};
pub use params::{BallModel, BallParams, BounceParams, Table};
pub use rollout::{Event, Rollout, RolloutOptions, Sample};
pub use state::BallState;
