//! The controller's configuration.

use super::error::ControlError;
use crate::ball::BallModel;
use crate::estimate::EstimatorParams;
use crate::math::{Real, lit};
use crate::plan::{DEFAULT_FOLLOW_THROUGH_S, DEFAULT_HOME};
use crate::robot::{AXES, GantryLimits};
use crate::strike::{LandingTarget, RacketParams, SelectParams, Strategy};

/// The paddle rubber's normal restitution ε the controller assumes (identified on the
/// paddle; the simulator's rubber: 0.80).
pub const DEFAULT_RACKET_RESTITUTION: f64 = 0.80;

/// The rubber's grip κ the controller assumes: 2/5, the rolling limit of a hollow ball on a
/// rubber that grips (the friction impulse that stops the contact point's slip:
/// `1 / (1 + m r² / I)` with `I = 2/3 m r²`). With κ > 0 the controller also accounts for
/// the ball's spin at the hit and the spin it leaves with ([`super::refine`]); κ = 0 is the
/// frictionless mirror law.
pub const DEFAULT_RACKET_GRIP: f64 = 0.4;

/// Everything the controller needs. Plain data; [`Default`] documents each value.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ControllerConfig<T: Real> {
    /// The ball model the estimator and the predictions use.
    pub model: BallModel<T>,
    /// The estimator's noise model and gates.
    pub estimator: EstimatorParams<T>,
    /// Axis travel, speed and acceleration (frame M).
    pub limits: GantryLimits<T>,
    /// Home pose `[X, Y, Z, S, P]` (frame M, m and rad).
    pub home: [T; AXES],
    /// The strike-point strategy (switchable at run time with [`Controller::set_strategy`](super::Controller::set_strategy)).
    pub strategy: Strategy<T>,
    /// Candidates, optimal region, racket, outgoing-velocity method.
    pub select: SelectParams<T>,
    /// Where the return should land (frame T, opponent's half).
    pub target: LandingTarget<T>,
    /// Time the paddle holds its strike velocity after the hit, s.
    pub follow_through_s: T,
    /// Distance from the paddle's centre to the ball's centre along the normal at the
    /// contact: the ball radius plus half the paddle's thickness (blade and rubbers), m
    /// (default 0.025: 20 mm + 5 mm). The strike pose puts the paddle centre this far behind
    /// the predicted ball centre, so that the face meets the ball at the strike time.
    pub paddle_offset_m: T,
    /// No re-selection or re-planning when less than this is left before the hit, s
    /// (default 30 ms: the plan is committed).
    pub commit_s: T,
    /// A re-selected strike replaces the current one only if its time differs by less than
    /// this (a refinement), s (default 40 ms); a larger jump must persist for
    /// `reselect_frames` frames in a row.
    pub hysteresis_s: T,
    /// Frames in a row a jumped selection must persist before it replaces the current one.
    pub reselect_frames: u8,
    /// In an approach, a frame whose prediction at the planned strike time is within
    /// `keep_pos_m` (position, m) and `keep_vel_mps` (velocity, m/s) of the planned ball keeps
    /// the plan without a re-selection (defaults 3 mm and 0.03 m/s; 0 re-selects on every
    /// frame).
    pub keep_pos_m: T,
    /// See `keep_pos_m`.
    pub keep_vel_mps: T,
    /// Frames in a row whose selection fails on a confident prediction, after the
    /// robot-half bounce was seen, before the ball is abandoned as unreachable.
    pub abandon_frames: u8,
    /// Radius of the paddle's face, m (default 0.075: a 15 cm blade). With
    /// `confidence_sigmas`, the error a prediction may have and still be struck.
    pub paddle_radius_m: T,
    /// A prediction is *confident* when `confidence_sigmas` times its largest per-axis
    /// position σ at the likely strike time is within `paddle_radius_m` (default 3: the
    /// 3σ box of the predicted ball fits on the face). A refused selection on a prediction
    /// that is not confident never abandons the ball.
    pub confidence_sigmas: T,
    /// While the selection refuses, the axes pre-position toward the likely strike point;
    /// it is re-targeted at most every this many accepted frames (default 3).
    pub preposition_frames: u8,
    /// … and only when the new target is farther than this from the current one, m
    /// (default 0.03).
    pub preposition_hysteresis_m: T,
    /// Without a frame for this long the controller coasts on its plan, µs (default 40 ms).
    /// Counted from the tick at which the newest frame arrived (not its capture stamp: a
    /// camera's latency is not a lost frame).
    pub coast_us: u64,
    /// Without a frame for this long it gives up: the track is dropped and the axes go
    /// home, µs (default 150 ms).
    pub give_up_us: u64,
}

impl<T: Real> Default for ControllerConfig<T> {
    /// Default model, estimator, Su's table-1 limits, home at [`DEFAULT_HOME`], the fuzzy
    /// strategy, the default selection with the racket of [`DEFAULT_RACKET_RESTITUTION`] and
    /// [`DEFAULT_RACKET_GRIP`], a target in the middle of the opponent's half (0, 0.8) m of
    /// frame T at 4 m/s, 20 ms of follow-through, a 25 mm paddle offset.
    fn default() -> Self {
        Self {
            model: BallModel::default(),
            estimator: EstimatorParams::default(),
            limits: GantryLimits::default(),
            home: DEFAULT_HOME.map(lit),
            strategy: Strategy::default(),
            select: SelectParams::default().with_racket(
                RacketParams::new(lit(DEFAULT_RACKET_RESTITUTION))
                    .with_grip(lit(DEFAULT_RACKET_GRIP)),
            ),
            target: LandingTarget::new(crate::math::Vec2::new(T::zero(), lit(0.8)), lit(4.0)),
            follow_through_s: lit(DEFAULT_FOLLOW_THROUGH_S),
            paddle_offset_m: lit(0.025),
            commit_s: lit(0.03),
            hysteresis_s: lit(0.04),
            reselect_frames: 3,
            keep_pos_m: lit(0.003),
            keep_vel_mps: lit(0.03),
            abandon_frames: 3,
            paddle_radius_m: lit(0.075),
            confidence_sigmas: lit(3.0),
            preposition_frames: 3,
            preposition_hysteresis_m: lit(0.03),
            coast_us: 40_000,
            give_up_us: 150_000,
        }
    }
}

impl<T: Real> ControllerConfig<T> {
    /// Checks every part.
    pub fn validate(&self) -> Result<(), ControlError> {
        self.model.validate().map_err(ControlError::Model)?;
        self.estimator.validate()?;
        self.limits.validate().map_err(ControlError::Limits)?;
        for (h, lim) in self.home.iter().zip(self.limits.axes.iter()) {
            if !h.is_finite() || *h < lim.min || *h > lim.max {
                return Err(ControlError::InvalidInput("home outside the travel"));
            }
        }
        self.target.validate(&self.model.table)?;
        let nonneg = |x: T| x.is_finite() && x >= T::zero();
        if !nonneg(self.paddle_offset_m) || self.paddle_offset_m > lit(0.2) {
            return Err(ControlError::InvalidInput(
                "paddle_offset_m must be in [0, 0.2] m",
            ));
        }
        if !nonneg(self.follow_through_s) || !nonneg(self.commit_s) || !nonneg(self.hysteresis_s) {
            return Err(ControlError::InvalidInput(
                "follow_through_s, commit_s and hysteresis_s must be finite and >= 0",
            ));
        }
        if self.coast_us > self.give_up_us || self.give_up_us == 0 {
            return Err(ControlError::InvalidInput(
                "need 0 < coast_us <= give_up_us",
            ));
        }
        if self.reselect_frames == 0 || self.abandon_frames == 0 || self.preposition_frames == 0 {
            return Err(ControlError::InvalidInput(
                "reselect_frames, abandon_frames and preposition_frames must be >= 1",
            ));
        }
        let positive = |x: T| x.is_finite() && x > T::zero();
        if !positive(self.paddle_radius_m) || self.paddle_radius_m > lit(0.5) {
            return Err(ControlError::InvalidInput(
                "paddle_radius_m must be in (0, 0.5] m",
            ));
        }
        if !positive(self.confidence_sigmas) || self.confidence_sigmas > lit(10.0) {
            return Err(ControlError::InvalidInput(
                "confidence_sigmas must be in (0, 10]",
            ));
        }
        if !nonneg(self.keep_pos_m) || !nonneg(self.keep_vel_mps) {
            return Err(ControlError::InvalidInput(
                "keep_pos_m and keep_vel_mps must be finite and >= 0",
            ));
        }
        if !nonneg(self.preposition_hysteresis_m) || self.preposition_hysteresis_m > lit(1.0) {
            return Err(ControlError::InvalidInput(
                "preposition_hysteresis_m must be in [0, 1] m",
            ));
        }
        Ok(())
    }
}
