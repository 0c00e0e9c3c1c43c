//! pingpong-sim: the host side around the core — real ball-state data sets and the
//! closed-loop world the robot's controller is proven in before hardware
//! (`docs/simulator.md`).
//!
//! - [`world`]: [`World`] ties everything together on a fixed time grid;
//! - [`config`]: the world's serde-able configuration with defaults and validation;
//! - [`gantry`]: the 5-DOF rapier gantry, its stepper and servo drives, the limit monitor;
//! - [`truth_ball`]: the sim's own ball (sub-stepped flight, table, net, floor, paddle)
//!   with per-trial physics drawn around the nominal values;
//! - [`paddle`]: the paddle disc, parry time of impact, the rubber's impact model;
//! - [`vision`]: the camera system (rate, latency, drops, outliers, jitter) with an isotropic
//!   and a stereo model (pinhole cameras, occlusion, triangulation and its covariance);
//! - [`launcher`]: incoming balls from real states and a parametric launcher;
//! - [`opponent`]: a simple opponent returning balls for rallies;
//! - [`referee`]: legal returns, landing points and why a miss was a miss;
//! - [`replay`]: closed-loop replay of recorded flights (the truth ball on the smooth path of the
//!   recording until the paddle touches it, the recorded frames as the camera's);
//! - [`run_config`]: the run configuration (TOML) shared by the CLI and the Python package;
//! - [`rng`]: the seeded, value-stable random streams;
//! - [`states`]: loader of DeepMind's real post-hit ball states (JSON);
//! - [`tracks`]: recorded ball tracks (CSV, JSON): frame transforms, flights, bounces,
//!   statistics and the table fit (`docs/real-flights.md`);
//! - [`drive`]: the core's axis drivers on the world (one shared drive configuration);
//! - [`trial`]: trials (the controller against the world, judged), the reachability
//!   oracle, records, summaries, rallies; the `pingpong-sim` binary runs them;
//! - [`trace`]: one trial recorded tick by tick (ball, frames, planned and executed axes,
//!   the strike selection) for plots.

pub mod bridge;
pub mod config;
pub mod drive;
pub mod files;
pub mod gantry;
pub mod launcher;
pub mod opponent;
pub mod paddle;
pub mod referee;
pub mod region;
pub mod remote;
pub mod replay;
pub mod rng;
pub mod run_config;
pub mod states;
pub mod trace;
pub mod tracks;
pub mod trial;
pub mod truth_ball;
pub mod vision;
pub mod world;

pub use config::SimConfig;
pub use gantry::{AxisCommand, AxisCommands, JointState};
pub use referee::{MissReason, StrokeRecord, Verdict};
pub use run_config::{RunConfig, RunConfigError};
pub use vision::Observation;
pub use world::{StepOutput, World, WorldEvent};
