//! Ball-state estimation from timestamped stereo observations.
//!
//! An extended Kalman filter on the 9-D state `[p, v, ω]` (position, velocity, spin; table
//! frame T) whose propagation *is* the ball model: the mean runs through the model's own
//! [`Rollout`](crate::ball::Rollout) (flight, table bounce, contact dwell) and the
//! covariance through the analytic Jacobian of the flight law and the saltation matrix of
//! the bounce. The spin is observable through the Magnus term (and through a bounce); it
//! starts from a weak zero-mean prior. `docs/estimation.md` gives the method and why, the
//! noise model, the gate, the bounce detection, the quality measure and the accuracy
//! measured against DeepMind's MuJoCo model.
//!
//! - [`observation`] — [`Observation`] and the ring [`ObservationWindow`];
//! - [`params`] — [`EstimatorParams`] (plain data, `Default`, `validate()`);
//! - [`estimator`] — [`Estimator`], [`Estimate`], [`UpdateOutcome`], [`BounceSeen`];
//! - `ekf` — the filter's two steps on a track: the propagation through the ball model and
//!   the gated measurement update;
//! - [`quality`] — [`Quality`] and its [`usable`](Quality::usable) flag;
//! - [`noise`] — [`MeasurementNoise`]: the measurement noise adapted from the innovations;
//! - [`bounce_learning`] — [`BounceLearning`]: the table's bounce learned from the bounces seen;
//! - [`spin_prior`] — [`SpinPrior`]: the incoming balls' spin learned as the next track's prior;
//! - [`jacobian`] — the linearisations (flight Jacobian, bounce Jacobian, saltation);
//! - [`error`] — [`EstimateError`].
//!
//! ```
//! use pingpong_core::ball::BallModel;
//! use pingpong_core::estimate::{Estimator, EstimatorParams, Observation};
//! use pingpong_core::math::Vec3;
//! use pingpong_core::predict::{Plane, PredictOptions, predict_crossing};
//!
//! let model = BallModel::<f64>::default();
//! let mut est = Estimator::<f64>::new(EstimatorParams::default(), model)?;
//! for k in 0..20u64 {
//!     // A ball flying toward the robot (−y), one stereo frame every 10 ms.
//!     let t = k as f64 * 0.01;
//!     let pos = Vec3::new(0.1, 0.8 - 4.0 * t, 0.3 - 4.9 * t * t);
//!     est.update(Observation::new(1_000_000 + k * 10_000, pos)?)?;
//! }
//! let e = est.estimate().expect("tracking");
//! assert!(est.quality().usable());
//! // The rising crossing of z = 0.25 m after the robot's bounce, from the estimate's time.
//! let plane = Plane::height_rising_after_own_bounce(0.25);
//! let opts = PredictOptions::default().with_contact_left_s(e.contact_left_s);
//! if let Some(c) = predict_crossing(&e.state, 0.0, &model, plane, opts)? {
//!     assert!(c.dt_s > 0.0 && c.state.pos.y < 0.0);
//! }
//! # Ok::<(), Box<dyn core::error::Error>>(())
//! ```

pub mod bounce_learning;
mod ekf;
pub mod error;
pub mod estimator;
mod init;
pub mod jacobian;
pub mod noise;
pub mod observation;
pub mod params;
pub mod quality;
pub mod spin_prior;

pub use bounce_learning::{BounceLearning, BounceSample};
pub use ekf::MAX_SUBSTEPS;
pub use error::EstimateError;
pub use estimator::{BounceSeen, Estimate, Estimator, MAX_PREDICT_US, ReinitKind, UpdateOutcome};
pub use jacobian::{Mat9, Vec9};
pub use noise::MeasurementNoise;
pub use observation::{MAX_FRAME_SIGMA_M, MIN_FRAME_SIGMA_M, Observation, ObservationWindow};
pub use params::{EstimatorParams, MIN_INIT_FRAMES};
pub use quality::Quality;
pub use spin_prior::SpinPrior;
