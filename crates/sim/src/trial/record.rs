//! What a trial records ([`TrialRecord`], serde): the strike against the actual hit, the
//! controller's and the drivers' counters.

use serde::Serialize;

use pingpong_core::control::AbandonReason;

use pingpong_core::drive::DriveStats;
use pingpong_core::math::Vec3;

use super::OracleRecord;
use crate::gantry::LimitReport;
use crate::referee::{MissReason, StrokeRecord};
use crate::truth_ball::PhysicsRecord;
use crate::vision::VisionStats;

/// The controller's strike against the actual hit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StrikeComparison {
    /// The strategy that chose the strike.
    pub strategy: &'static str,
    /// Predicted hit time, world s.
    pub predicted_t_s: f64,
    /// Predicted ball centre at the hit, frame T.
    pub predicted_pos: [f64; 3],
    /// Predicted incoming ball velocity at the hit.
    pub predicted_vel_in: [f64; 3],
    /// Predicted incoming ball spin at the hit, rad/s.
    pub predicted_spin_in: [f64; 3],
    /// Desired outgoing velocity.
    pub desired_vel_out: [f64; 3],
    /// Planned paddle velocity at the hit.
    pub planned_paddle_vel: [f64; 3],
    /// Planned strike pose `[X, Y, Z, S, P]` (frame M).
    pub planned_pose: [f64; 5],
    /// Actual contact time, world s (when the paddle hit the ball).
    pub actual_t_s: Option<f64>,
    /// Actual ball centre at the contact.
    pub actual_pos: Option<[f64; 3]>,
    /// |actual − predicted| ball centre at the hit, m (the strike prediction error).
    pub error_m: Option<f64>,
    /// Actual − predicted hit time, s.
    pub time_error_s: Option<f64>,
    /// |actual − desired| outgoing velocity, m/s.
    pub vel_out_error_mps: Option<f64>,
    /// Squared Mahalanobis distance of the actual ball centre at the contact from the
    /// predicted one, under the estimator's predicted position covariance at the strike
    /// time (from the estimate the strike was planned on): ≤ 4 is inside the 2σ ellipsoid.
    pub mahalanobis2: Option<f64>,
}

/// Counters of the controller over a trial.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
pub struct ControllerRecord {
    /// Frames fed.
    pub frames: u32,
    /// Frames it refused.
    pub frames_refused: u32,
    /// Plans issued.
    pub plans: u32,
    /// Strikes executed (its `Hit` event).
    pub hits: u32,
    /// The first abandon, if any (`unreachable`, `lost_frames`, `ball_gone`).
    pub abandoned: Option<&'static str>,
    /// Abandons.
    pub abandons: u32,
    /// The controller ended back home, waiting.
    pub home_at_end: bool,
}

/// The drivers' counters (serde view of the core's [`DriveStats`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
pub struct DriveRecord {
    /// Plans loaded.
    pub plans_loaded: u32,
    /// Steps emitted by all stepper axes.
    pub steps: u64,
    /// Steps delayed at a window boundary.
    pub delayed_steps: u64,
    /// Steps by which a window started off the count (0 expected).
    pub resync_steps: u64,
    /// Servo commands that met a limit.
    pub servo_saturated: u64,
    /// Servo commands clamped at the velocity limit.
    pub servo_velocity_limited: u64,
}

impl From<DriveStats> for DriveRecord {
    fn from(s: DriveStats) -> Self {
        Self {
            plans_loaded: s.plans_loaded,
            steps: s.steps,
            delayed_steps: s.delayed_steps,
            resync_steps: s.resync_steps,
            servo_saturated: s.servo_saturated,
            servo_velocity_limited: s.servo_velocity_limited,
        }
    }
}

/// One trial, judged and measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrialRecord {
    /// Index of the trial in its run.
    pub index: u64,
    /// The world's seed ([`trial_seed`](super::trial_seed)).
    pub seed: u64,
    /// The controller's strategy (`fuzzy`, `fixed-height`, `virtual-plane`).
    pub strategy: &'static str,
    /// The data set's id of a real state.
    pub real_id: Option<u64>,
    /// The track id of a replayed recorded flight (`crate::replay`).
    pub track_id: Option<String>,
    /// The incoming ball at t = 0: position, velocity, spin (frame T).
    pub incoming: [[f64; 3]; 3],
    /// `legal`, `not_in_play`, a miss reason (`no_hit`, `net`, …), or `no_verdict`.
    pub verdict: &'static str,
    /// A legal return.
    pub legal: bool,
    /// Why it was missed.
    pub miss_reason: Option<MissReason>,
    /// Counted against the robot (not `not_in_play`).
    pub in_play: bool,
    /// The referee's record of the stroke.
    pub stroke: Option<StrokeRecord>,
    /// Where a legal return landed, frame T (x, y).
    pub landing_xy: Option<[f64; 2]>,
    /// Its distance to the landing target, m.
    pub landing_error_m: Option<f64>,
    /// The controller's strike against the actual hit.
    pub strike: Option<StrikeComparison>,
    /// The oracle.
    pub oracle: OracleRecord,
    /// `oracle.reachable`.
    pub reachable: bool,
    /// The controller's counters.
    pub controller: ControllerRecord,
    /// The drivers' counters.
    pub drive: DriveRecord,
    /// The world's limit monitor.
    pub limits: LimitReport,
    /// Travel + speed violation steps (must be 0).
    pub limit_violations: u64,
    /// Commands of the wrong kind for an axis's drive (must be 0).
    pub command_mismatches: u64,
    /// The camera's counters.
    pub vision: VisionStats,
    /// The drawn physics (never shown to the controller).
    pub physics: PhysicsRecord,
    /// World time simulated, s.
    pub sim_time_s: f64,
    /// Wall time of the trial on its thread, s (not deterministic: excluded when records
    /// are compared).
    pub wall_time_s: f64,
}

pub(super) fn arr(v: &Vec3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

pub(super) fn abandon_name(r: AbandonReason) -> &'static str {
    match r {
        AbandonReason::Unreachable => "unreachable",
        AbandonReason::LostFrames => "lost_frames",
        AbandonReason::BallGone => "ball_gone",
    }
}
