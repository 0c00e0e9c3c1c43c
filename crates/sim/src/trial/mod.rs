//! Trials: the robot's own controller and drivers against the world, one incoming ball at a
//! time, judged by the referee; records, a summary, and rallies against the opponent.
//!
//! # One trial ([`run_trial`])
//! - a [`World`] seeded from `(seed, trial index)` ([`trial_seed`]): drawn physics, camera
//!   noise, launcher — deterministic per seed;
//! - one incoming ball ([`Incoming`]): a real state of DeepMind's data set or a draw of the
//!   parametric launcher, put into play at t = 0;
//! - the core's [`Controller`] ticking at 1 kHz on the camera clock, the world stepping
//!   1 ms: at the end of every step the frames the camera delivered in it are fed to the
//!   controller (one per tick, in order: the latency is the camera's; with the frame's
//!   covariance when the camera system provides it), the controller ticks,
//!   and the core's [`AxisDrivers`] turn its plan into step counts and servo velocities
//!   (closed on the world's measured joint positions) for the next step
//!   ([`crate::drive`]);
//! - until the referee's verdict *and* the controller is back home waiting (so that the
//!   follow-through and the return are limit-checked too), or [`TrialSetup::max_time_s`].
//!
//! # Reachability ([`Oracle`])
//! An oracle that knows the truth flies the trial's truth ball (the drawn physics) without
//! the paddle. The ball is **reachable** when, after its bounce on the robot's half and
//! before it touches anything else, its centre passes through the workspace box (frame M:
//! X −0.8…0.8, Y 0…1.5, Z 0.2…0.4 m — the controller's travel of X, Y, Z) at some time `t`
//! (sampled every [`Oracle::step_s`]) at which a full strike is feasible, checked as the
//! strategies check their points and with the controller's reach check
//! ([`check_strike_point`](pingpong_core::strike::check_strike_point) with
//! [`ExecutedReach`](pingpong_core::control::ExecutedReach)): from home at rest,
//! [`Oracle::reaction_s`] after the launch (the camera's latency and a few frames), the time
//! bound, the desired outgoing velocity to the controller's landing target (the exact solver,
//! nominal model, the paper's method only when it does not converge), the racket inverse and
//! the paddle's limits, and the planner on the pose the controller executes (refined for the
//! true ball's spin, offset by the paddle's thickness, home and follow-through). It is
//! reported, never used by the robot. [`OracleRecord::in_box`] keeps the plain geometric test.
//!
//! # Records and summary
//! [`TrialRecord`] (serde) per trial; [`Summary`] over a set of trials ([`summarise`]).
//! [`run_trials`] runs trials in parallel with rayon.
//!
//! # Files
//! `setup` (the setup, the incoming ball, the seeds), `run` (one trial's loop, shared with
//! the rallies), `oracle`, `record`, `batch` (the parallel loop, shared with
//! `crate::replay`), `summary`, `rally`.
//!
//! [`World`]: crate::world::World
//! [`Controller`]: pingpong_core::control::Controller
//! [`AxisDrivers`]: pingpong_core::drive::AxisDrivers

mod batch;
mod oracle;
mod rally;
mod record;
mod run;
mod setup;
mod summary;

pub(crate) use batch::par_trials;
pub use batch::{run_trials, run_trials_from, run_trials_on};
pub use oracle::{Oracle, OracleBall, OracleRecord, reachability, reachability_of};
pub use rally::{RallyRecord, run_rally};
pub use record::{ControllerRecord, DriveRecord, StrikeComparison, TrialRecord};
pub(crate) use run::run_trial_with;
pub use run::{Tick, run_trial, run_trial_observed, run_trial_on};
pub use setup::{Incoming, TrialSetup, trial_seed};
pub use summary::{Summary, summarise};

use crate::drive::DriveMismatch;
use crate::launcher::LaunchError;
use pingpong_core::control::ControlError;

/// Why a trial could not be run.
#[derive(Debug)]
#[non_exhaustive]
pub enum TrialError {
    /// The world's configuration was refused.
    Config(crate::config::ConfigError),
    /// The controller's configuration was refused.
    Controller(ControlError),
    /// The world and the controller do not fit together.
    Mismatch(DriveMismatch),
    /// The core's drivers failed.
    Drive(pingpong_core::drive::DriveError),
    /// The parametric launcher found no shot.
    Launch(LaunchError),
    /// A setup value is out of range.
    Setup(&'static str),
    /// The controller across the wire failed (`crate::remote`).
    Remote(crate::remote::RemoteError),
}

impl core::fmt::Display for TrialError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            TrialError::Config(e) => write!(f, "world configuration: {e}"),
            TrialError::Controller(e) => write!(f, "controller configuration: {e}"),
            TrialError::Mismatch(e) => write!(f, "{e}"),
            TrialError::Drive(e) => write!(f, "axis drivers: {e}"),
            TrialError::Launch(e) => write!(f, "launcher: {e}"),
            TrialError::Setup(e) => write!(f, "trial setup: {e}"),
            TrialError::Remote(e) => write!(f, "remote controller: {e}"),
        }
    }
}

impl std::error::Error for TrialError {}

impl From<crate::config::ConfigError> for TrialError {
    fn from(e: crate::config::ConfigError) -> Self {
        TrialError::Config(e)
    }
}

impl From<DriveMismatch> for TrialError {
    fn from(e: DriveMismatch) -> Self {
        TrialError::Mismatch(e)
    }
}

impl From<pingpong_core::drive::DriveError> for TrialError {
    fn from(e: pingpong_core::drive::DriveError) -> Self {
        TrialError::Drive(e)
    }
}
