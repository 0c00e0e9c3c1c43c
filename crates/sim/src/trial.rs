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
//! (sampled every [`Oracle::step_s`]) at which a full strike is feasible: the desired
//! outgoing velocity to the controller's landing target (the core's exact solver, nominal
//! model), the paddle state that the controller's racket model needs for it ([`racket_for`]:
//! wrist angles, paddle velocity), and [`plan_strike`] from home at rest, starting
//! [`Oracle::reaction_s`] after the launch (the camera's latency and a few frames), to that
//! pose and velocity at `t`, within the controller's limits. It is reported, never used by the
//! robot. [`OracleRecord::in_box`] keeps the plain geometric test.
//!
//! # Records and summary
//! [`TrialRecord`] (serde) per trial; [`Summary`] over a set of trials ([`summarise`]).
//! [`run_trials`] runs trials in parallel with rayon.

use std::collections::BTreeMap;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use pingpong_core::ball::BallState;
use pingpong_core::control::{
    AbandonReason, AxisDrivers, Commands, ControlEvent, Controller, ControllerConfig, DriveConfig,
    DriveStats, Phase, StrikeInfo,
};
use pingpong_core::estimate::Observation as CoreObservation;
use pingpong_core::frames::table_y_to_robot;
use pingpong_core::math::Vec3;
use pingpong_core::motion::AxisState;
use pingpong_core::plan::{AXES, StrikeInput, plan_strike};
use pingpong_core::strike::{
    OutgoingMethod, ShotPhysics, ShotRequest, Strategy, StrikeError, outgoing_velocity_exact,
    outgoing_velocity_paper, racket_for,
};

use crate::config::SimConfig;
use crate::drive::{DriveMismatch, axis_commands, check_limits, drive_config};
use crate::gantry::{AxisCommands, LimitReport};
use crate::launcher::{Launch, LaunchError};
use crate::referee::{MissReason, StrokeRecord, Verdict};
use crate::states::RealState;
use crate::truth_ball::{BallEventKind, PhysicsRecord, TruthBall, TruthPhysics};
use crate::vision::VisionStats;
use crate::world::{World, WorldEvent};

/// Why a trial could not be run.
#[derive(Debug)]
#[non_exhaustive]
pub enum TrialError {
    /// The world's configuration was refused.
    Config(crate::config::ConfigError),
    /// The controller's configuration was refused.
    Controller(StrikeError),
    /// The world and the controller do not fit together.
    Mismatch(DriveMismatch),
    /// The core's drivers failed.
    Drive(pingpong_core::control::DriveError),
    /// The parametric launcher found no shot.
    Launch(LaunchError),
    /// A setup value is out of range.
    Setup(&'static str),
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

impl From<pingpong_core::control::DriveError> for TrialError {
    fn from(e: pingpong_core::control::DriveError) -> Self {
        TrialError::Drive(e)
    }
}

/// The reachability oracle's settings (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Oracle {
    /// The robot starts from home at rest this long after the launch, s (default 50 ms:
    /// the camera's 20 ms latency and three frames).
    pub reaction_s: f64,
    /// Sampling of the true path, s (default 2 ms).
    pub step_s: f64,
}

impl Default for Oracle {
    fn default() -> Self {
        Self {
            reaction_s: 0.05,
            step_s: 0.002,
        }
    }
}

/// Everything a trial needs besides its seed and its ball.
#[derive(Clone, Debug)]
pub struct TrialSetup {
    /// The world.
    pub sim: SimConfig,
    /// The robot's controller (its strategy included).
    pub controller: ControllerConfig<f64>,
    /// The core's drivers, derived from `sim` ([`drive_config`]).
    pub drive: DriveConfig<f64>,
    /// A trial ends at this world time at the latest, s.
    pub max_time_s: f64,
    /// The reachability oracle.
    pub oracle: Oracle,
}

impl TrialSetup {
    /// Validates the world, the controller and their fit, derives the drivers, and sets the
    /// referee's landing target to the controller's (the landing error is measured from the
    /// point the robot aims at).
    pub fn new(mut sim: SimConfig, controller: ControllerConfig<f64>) -> Result<Self, TrialError> {
        let t = controller.target.point_xy_m;
        sim.referee.target_t = [t.x, t.y];
        sim.validate()?;
        Controller::new(controller).map_err(TrialError::Controller)?;
        check_limits(&sim, &controller.limits)?;
        if sim
            .gantry
            .home
            .iter()
            .zip(controller.home.iter())
            .any(|(a, b)| (a - b).abs() > 1e-9)
        {
            return Err(TrialError::Setup(
                "the world's home pose differs from the controller's",
            ));
        }
        let drive = drive_config(&sim, &controller.limits)?;
        let max_time_s = sim.referee.max_stroke_s + 1.0;
        Ok(Self {
            sim,
            controller,
            drive,
            max_time_s,
            oracle: Oracle::default(),
        })
    }

    /// The same setup with another strike strategy.
    #[must_use]
    pub fn with_strategy(mut self, strategy: Strategy<f64>) -> Self {
        self.controller.strategy = strategy;
        self
    }
}

/// The incoming ball of a trial.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Incoming {
    /// A real state of DeepMind's data set, as recorded.
    Real(RealState),
    /// A draw of the world's parametric launcher (from the trial's launcher stream).
    Launcher,
}

/// The seed of trial `index` of a run seeded `seed` (SplitMix64 of both).
pub fn trial_seed(seed: u64, index: u64) -> u64 {
    let mut z = seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// What the oracle found.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct OracleRecord {
    /// A feasible strike exists (the trial's "reachable").
    pub reachable: bool,
    /// The true ball bounced on the robot's half.
    pub own_bounce: bool,
    /// After that bounce its centre passed through the workspace box.
    pub in_box: bool,
    /// First and last time in the box, s after the launch.
    pub box_window_s: Option<[f64; 2]>,
    /// The first sampled time with a feasible strike, s after the launch.
    pub first_feasible_s: Option<f64>,
    /// Why not reachable (`"reachable"` when it is).
    pub reason: &'static str,
}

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
    /// The world's seed ([`trial_seed`]).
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

fn arr(v: &Vec3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn abandon_name(r: AbandonReason) -> &'static str {
    match r {
        AbandonReason::Unreachable => "unreachable",
        AbandonReason::LostFrames => "lost_frames",
        AbandonReason::BallGone => "ball_gone",
    }
}

/// One control tick of a trial as an observer of [`run_trial_observed`] sees it, after
/// the world's step and the controller's tick (nothing in it feeds back into the trial).
pub struct Tick<'a> {
    /// The world after the step: time, truth ball, joints, the step's output (frames).
    pub world: &'a World,
    /// The controller after the tick.
    pub controller: &'a Controller<f64>,
    /// The tick's output: phase, the reference (the active plan's sample at the tick time,
    /// frame M), plan id, strike, event.
    pub commands: &'a Commands<f64>,
    /// The controller's reference at the tick time before the tick: the `current` of a
    /// selection made in this tick ([`Controller::evaluate_selection`]).
    pub reference_before: &'a [AxisState<f64>; AXES],
    /// The camera frame fed to the controller in this tick (camera clock, frame T).
    pub frame: Option<CoreObservation<f64>>,
}

/// The loop shared by trials and rallies: the world, the controller, the drivers.
struct Loop {
    world: World,
    ctrl: Controller<f64>,
    drivers: AxisDrivers<f64>,
    cmds: AxisCommands,
    frames: VecDeque<CoreObservation<f64>>,
    stats: ControllerRecord,
    last_strike: Option<StrikeInfo<f64>>,
    hit_strike: Option<StrikeInfo<f64>>,
    /// The predicted position covariance (frame T, m²) at the strike time of the last plan,
    /// from the estimate it was planned on; and the one of the strike that was hit.
    last_strike_cov: Option<[[f64; 3]; 3]>,
    hit_strike_cov: Option<[[f64; 3]; 3]>,
    clock_offset_us: u64,
    /// The last tick's output, its reference before the tick, and its frame.
    last: Commands<f64>,
    before: [AxisState<f64>; AXES],
    fed: Option<CoreObservation<f64>>,
}

impl Loop {
    fn new(setup: &TrialSetup, sim: SimConfig, seed: u64) -> Result<Self, TrialError> {
        let clock_offset_us = sim.vision.clock_offset_us;
        let world = World::new(sim, seed)?;
        let ctrl = Controller::new(setup.controller).map_err(TrialError::Controller)?;
        let now = world.now_us();
        let mut ctrl = ctrl;
        let mut drivers = AxisDrivers::new(setup.drive, setup.controller.home, now)?;
        // The first tick: no frame, the axes hold home.
        let c = ctrl.tick(now, None, false);
        let out = drivers.update_from(&ctrl, &c, now, &world.joints().pos)?;
        Ok(Self {
            world,
            ctrl,
            drivers,
            cmds: axis_commands(&out),
            frames: VecDeque::with_capacity(4),
            stats: ControllerRecord::default(),
            last_strike: None,
            hit_strike: None,
            last_strike_cov: None,
            hit_strike_cov: None,
            clock_offset_us,
            last: c,
            before: c.reference,
            fed: None,
        })
    }

    fn tick_view(&self) -> Tick<'_> {
        Tick {
            world: &self.world,
            controller: &self.ctrl,
            commands: &self.last,
            reference_before: &self.before,
            frame: self.fed,
        }
    }

    /// One world step and one controller tick; returns the step's verdicts and whether the
    /// opponent missed.
    fn step(&mut self, verdicts: &mut Vec<StrokeRecord>) -> Result<bool, TrialError> {
        if let Some(s) = self.last_strike {
            self.world.set_replay_spin(s.ball.spin);
        }
        let out = self.world.step(&self.cmds);
        let mut opponent_missed = false;
        for e in &out.events {
            match e {
                WorldEvent::Verdict(v) => verdicts.push(*v),
                WorldEvent::OpponentMiss => opponent_missed = true,
                _ => {}
            }
        }
        for f in &out.frames {
            // A frame with the camera system's covariance passes it on; the core refuses
            // an implausible one (the frame counts as refused, the track is kept).
            let obs = match f.cov {
                Some(cov) => CoreObservation::with_covariance(f.t_us, f.pos, cov),
                None => CoreObservation::new(f.t_us, f.pos),
            };
            match obs {
                Ok(o) => self.frames.push_back(o),
                Err(_) => self.stats.frames_refused += 1,
            }
        }
        let now = out.now_us;
        let measured = out.joints.pos;
        let frame = self.frames.pop_front();
        if frame.is_some() {
            self.stats.frames += 1;
        }
        self.before = self.ctrl.reference(now);
        self.fed = frame;
        let c = self.ctrl.tick(now, frame, false);
        self.last = c;
        match c.event {
            Some(ControlEvent::Planned) => {
                self.stats.plans += 1;
                self.last_strike_cov = c.strike.and_then(|s| {
                    let (_, p) = self
                        .ctrl
                        .estimator()
                        .predict_with_covariance(s.t_hit_us)
                        .ok()?;
                    Some(std::array::from_fn(|i| std::array::from_fn(|j| p[(i, j)])))
                });
            }
            Some(ControlEvent::Hit) => {
                self.stats.hits += 1;
                self.hit_strike = c.strike.or(self.last_strike);
                self.hit_strike_cov = self.last_strike_cov;
            }
            Some(ControlEvent::Abandoned(r)) => {
                self.stats.abandons += 1;
                self.stats.abandoned.get_or_insert(abandon_name(r));
            }
            Some(ControlEvent::FrameRefused) => self.stats.frames_refused += 1,
            _ => {}
        }
        if c.strike.is_some() {
            self.last_strike = c.strike;
        }
        let outputs = self.drivers.update_from(&self.ctrl, &c, now, &measured)?;
        self.cmds = axis_commands(&outputs);
        Ok(opponent_missed)
    }

    fn world_s(&self, t_us: u64) -> f64 {
        t_us.saturating_sub(self.clock_offset_us) as f64 * 1e-6
    }

    fn comparison(&self, stroke: Option<&StrokeRecord>) -> Option<StrikeComparison> {
        let s = self.hit_strike.or(self.last_strike)?;
        let cov = if self.hit_strike.is_some() {
            self.hit_strike_cov
        } else {
            self.last_strike_cov
        };
        let actual = stroke.and_then(|r| r.strike);
        let predicted_pos = arr(&s.ball.pos);
        let predicted_t_s = self.world_s(s.t_hit_us);
        let dist = |a: [f64; 3], b: [f64; 3]| {
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        };
        let desired = arr(&s.outgoing_velocity);
        Some(StrikeComparison {
            strategy: s.strategy.name(),
            predicted_t_s,
            predicted_pos,
            predicted_vel_in: arr(&s.ball.vel),
            predicted_spin_in: arr(&s.ball.spin),
            desired_vel_out: desired,
            planned_paddle_vel: arr(&s.paddle_velocity),
            planned_pose: s.pose,
            actual_t_s: actual.map(|a| a.t_s),
            actual_pos: actual.map(|a| a.ball_pos),
            error_m: actual.map(|a| dist(a.ball_pos, predicted_pos)),
            time_error_s: actual.map(|a| a.t_s - predicted_t_s),
            vel_out_error_mps: actual.map(|a| dist(a.vel_out, desired)),
            mahalanobis2: actual.zip(cov).and_then(|(a, c)| {
                let m = nalgebra::Matrix3::from_fn(|i, j| c[i][j]);
                let e = nalgebra::Vector3::from_fn(|i, _| a.ball_pos[i] - predicted_pos[i]);
                let d2 = (e.transpose() * m.cholesky()?.inverse() * e).x;
                d2.is_finite().then_some(d2)
            }),
        })
    }
}

/// Runs one trial (see the module docs).
pub fn run_trial(
    setup: &TrialSetup,
    seed: u64,
    index: u64,
    incoming: &Incoming,
) -> Result<TrialRecord, TrialError> {
    run_trial_observed(setup, seed, index, incoming, &mut |_| {})
}

/// [`run_trial`] with `observe` called after every control tick (the trial is the same:
/// the observer only reads); `crate::trace` records a trial this way.
pub fn run_trial_observed(
    setup: &TrialSetup,
    seed: u64,
    index: u64,
    incoming: &Incoming,
    observe: &mut dyn FnMut(&Tick<'_>),
) -> Result<TrialRecord, TrialError> {
    run_trial_with(
        setup,
        seed,
        index,
        &mut |world| {
            let launch = match incoming {
                Incoming::Real(s) => {
                    let launch = Launch::real(s);
                    world.launch(launch);
                    launch
                }
                Incoming::Launcher => world.launch_drawn().map_err(TrialError::Launch)?,
            };
            Ok((launch, reachability(setup, world.physics(), &launch.state)))
        },
        observe,
    )
}

/// Puts a trial's ball into play in its world; returns it and the oracle's verdict.
pub(crate) type StartTrial<'a> =
    dyn FnMut(&mut World) -> Result<(Launch, OracleRecord), TrialError> + 'a;

/// A trial whose ball `start` puts into play (returning it and the oracle's verdict).
pub(crate) fn run_trial_with(
    setup: &TrialSetup,
    seed: u64,
    index: u64,
    start: &mut StartTrial<'_>,
    observe: &mut dyn FnMut(&Tick<'_>),
) -> Result<TrialRecord, TrialError> {
    let wall = Instant::now();
    let tseed = trial_seed(seed, index);
    let mut sim = setup.sim.clone();
    sim.opponent.enabled = false;
    let mut l = Loop::new(setup, sim, tseed)?;
    let (launch, oracle) = start(&mut l.world)?;
    let track_id = l.world.replay().map(|r| r.track_id.clone());
    let dt_s = setup.sim.dt_s();
    let max_steps = (setup.max_time_s / dt_s).ceil() as u64;
    let mut verdicts = Vec::with_capacity(2);
    let mut stroke: Option<StrokeRecord> = None;
    for _ in 0..max_steps {
        l.step(&mut verdicts)?;
        observe(&l.tick_view());
        if stroke.is_none() {
            stroke = verdicts.first().copied();
        }
        if stroke.is_some() && l.ctrl.phase() == Phase::Waiting {
            break;
        }
    }
    l.stats.home_at_end = l.ctrl.phase() == Phase::Waiting;
    let verdict = stroke.map(|s| s.verdict);
    let limits = *l.world.limits();
    let landing = stroke.and_then(|s| s.landing);
    let strike = l.comparison(stroke.as_ref());
    let s = launch.state;
    Ok(TrialRecord {
        index,
        seed: tseed,
        strategy: setup.controller.strategy.kind().name(),
        real_id: launch.real_id,
        track_id,
        incoming: [arr(&s.pos), arr(&s.vel), arr(&s.spin)],
        verdict: verdict.map_or("no_verdict", |v| v.label()),
        legal: verdict == Some(Verdict::Legal),
        miss_reason: match verdict {
            Some(Verdict::Miss(r)) => Some(r),
            _ => None,
        },
        in_play: !matches!(verdict, Some(Verdict::NotInPlay)),
        stroke,
        landing_xy: landing.map(|x| [x.pos[0], x.pos[1]]),
        landing_error_m: landing.map(|x| x.distance_to_target_m),
        strike,
        reachable: oracle.reachable,
        oracle,
        controller: l.stats,
        drive: l.drivers.stats().into(),
        limit_violations: limits.violations(),
        limits,
        command_mismatches: l.world.gantry().command_mismatches(),
        vision: *l.world.vision_stats(),
        physics: l.world.physics().record(),
        sim_time_s: l.world.time_s(),
        wall_time_s: wall.elapsed().as_secs_f64(),
    })
}

/// The oracle (see the module docs): flies the truth ball without the paddle and looks for
/// a feasible strike on its post-bounce path.
pub fn reachability(
    setup: &TrialSetup,
    physics: &TruthPhysics,
    state: &BallState<f64>,
) -> OracleRecord {
    reachability_of(
        setup,
        &mut TruthBall::new(*state, 0.0, physics, &setup.sim.ball),
    )
}

/// The truth ball as the oracle flies it, without the paddle, from world t = 0.
pub trait OracleBall {
    /// Advances from `t0_s` to `t1_s` (as [`TruthBall::advance`] without the paddle).
    fn advance(
        &mut self,
        t0_s: f64,
        t1_s: f64,
        trace: &mut Vec<(f64, Vec3<f64>)>,
        events: &mut Vec<crate::truth_ball::BallEvent>,
    );
    /// The state now.
    fn state(&self) -> &BallState<f64>;
    /// `false` after a terminal event.
    fn alive(&self) -> bool;
    /// Sliding on the table after a bounce.
    fn in_table_contact(&self) -> bool;
}

impl OracleBall for TruthBall {
    fn advance(
        &mut self,
        t0_s: f64,
        t1_s: f64,
        trace: &mut Vec<(f64, Vec3<f64>)>,
        events: &mut Vec<crate::truth_ball::BallEvent>,
    ) {
        TruthBall::advance(self, t0_s, t1_s, None, trace, events);
    }
    fn state(&self) -> &BallState<f64> {
        TruthBall::state(self)
    }
    fn alive(&self) -> bool {
        TruthBall::alive(self)
    }
    fn in_table_contact(&self) -> bool {
        TruthBall::in_table_contact(self)
    }
}

/// [`reachability`] of any truth path (a replay's: `crate::replay`).
pub fn reachability_of(setup: &TrialSetup, ball: &mut dyn OracleBall) -> OracleRecord {
    let cfg = &setup.controller;
    let lim = &cfg.limits;
    let dt = setup.oracle.step_s.max(1e-4);
    let mut trace = Vec::with_capacity(16);
    let mut events = Vec::with_capacity(4);
    let mut rec = OracleRecord {
        reachable: false,
        own_bounce: false,
        in_box: false,
        box_window_s: None,
        first_feasible_s: None,
        reason: "no bounce on the robot's half",
    };
    let shot = ShotPhysics::from_ball(&cfg.model.ball);
    let rest = cfg.home.map(|pos| AxisState {
        pos,
        vel: 0.0,
        acc: 0.0,
    });
    let steps = (3.0 / dt) as usize;
    let mut t = 0.0;
    'flight: for _ in 0..steps {
        let t1 = t + dt;
        trace.clear();
        events.clear();
        ball.advance(t, t1, &mut trace, &mut events);
        t = t1;
        for e in &events {
            match e.kind {
                BallEventKind::Table { .. } if e.state.pos.y < 0.0 => {
                    if rec.own_bounce {
                        break 'flight;
                    }
                    rec.own_bounce = true;
                }
                k if k.is_terminal() => break 'flight,
                _ => {}
            }
        }
        if !ball.alive() {
            break;
        }
        if !rec.own_bounce || ball.in_table_contact() {
            continue;
        }
        let b = *ball.state();
        let m = [b.pos.x, table_y_to_robot(b.pos.y), b.pos.z];
        let inside = (0..3).all(|i| lim.axes[i].contains(m[i], 0.0));
        if !inside {
            continue;
        }
        rec.in_box = true;
        rec.box_window_s = Some(match rec.box_window_s {
            Some([a, _]) => [a, t],
            None => [t, t],
        });
        if rec.first_feasible_s.is_some() {
            continue;
        }
        let left = t - setup.oracle.reaction_s;
        if left <= 0.0 {
            continue;
        }
        let req = ShotRequest::new(b.pos, cfg.target.point_xy_m, cfg.target.speed_xy_mps);
        let v_out = match cfg.select.outgoing {
            OutgoingMethod::Exact => outgoing_velocity_exact(&req, &shot, cfg.select.exact)
                .map(|s| s.velocity)
                .or_else(|_| {
                    outgoing_velocity_paper(&req, &shot, cfg.select.paper).map(|s| s.velocity)
                }),
            OutgoingMethod::Paper => {
                outgoing_velocity_paper(&req, &shot, cfg.select.paper).map(|s| s.velocity)
            }
        };
        let Ok(v_out) = v_out else { continue };
        let Ok(paddle) = racket_for(&b.vel, &v_out, &cfg.select.racket) else {
            continue;
        };
        let v = paddle.velocity;
        let pose = [m[0], m[1], m[2], paddle.yaw_rad, paddle.pitch_rad];
        let input = StrikeInput::new(rest, pose, [v.x, v.y, v.z, 0.0, 0.0], left)
            .with_home(cfg.home)
            .with_follow_through_s(cfg.follow_through_s);
        if plan_strike(&input, lim).is_ok() {
            rec.first_feasible_s = Some(t);
            rec.reachable = true;
        }
    }
    rec.reason = if rec.reachable {
        "reachable"
    } else if !rec.own_bounce {
        "no bounce on the robot's half"
    } else if !rec.in_box {
        "never in the workspace box"
    } else {
        "no feasible strike in the box"
    };
    rec
}

/// Runs `incoming.len()` trials (trial `i` with `incoming[i]`) in parallel on rayon's pool;
/// `progress` is called after each trial. Results are in trial order.
pub fn run_trials(
    setup: &TrialSetup,
    seed: u64,
    incoming: &[Incoming],
    progress: &(dyn Fn(usize) + Sync),
) -> Vec<Result<TrialRecord, TrialError>> {
    run_trials_from(setup, seed, 0, incoming, progress)
}

/// [`run_trials`] for a slice of a run that starts at trial `first_index`: trial
/// `first_index + i` with `incoming[i]` (its seed `trial_seed(seed, first_index + i)`), so a
/// run split into consecutive slices gives the same records as in one call.
pub fn run_trials_from(
    setup: &TrialSetup,
    seed: u64,
    first_index: u64,
    incoming: &[Incoming],
    progress: &(dyn Fn(usize) + Sync),
) -> Vec<Result<TrialRecord, TrialError>> {
    let done = AtomicUsize::new(0);
    incoming
        .par_iter()
        .enumerate()
        .map(|(i, inc)| {
            let r = run_trial(setup, seed, first_index + i as u64, inc);
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress(n);
            r
        })
        .collect()
}

/// A summary of a set of trials.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// The strategy.
    pub strategy: String,
    /// The run's seed.
    pub seed: u64,
    /// Trials run.
    pub trials: usize,
    /// Trials that failed with an error (not in the other counts).
    pub errors: usize,
    /// Trials counted against the robot (verdict other than `not_in_play`).
    pub in_play: usize,
    /// Trials whose ball the oracle found reachable.
    pub reachable: usize,
    /// Legal returns.
    pub returned: usize,
    /// Legal returns of reachable balls.
    pub returned_reachable: usize,
    /// Legal returns that the oracle found unreachable.
    pub returned_unreachable: usize,
    /// `returned / trials`.
    pub return_rate: f64,
    /// `returned / in_play`.
    pub return_rate_in_play: f64,
    /// `returned_reachable / reachable`.
    pub return_rate_reachable: f64,
    /// Median distance of the legal returns' landing to the target, m.
    pub median_landing_error_m: Option<f64>,
    /// 90th percentile of the same, m.
    pub p90_landing_error_m: Option<f64>,
    /// Median |actual − predicted| ball centre at the hit, m (trials with a hit).
    pub median_strike_error_m: Option<f64>,
    /// Median |actual − predicted| hit time, ms.
    pub median_strike_time_error_ms: Option<f64>,
    /// Calibration of the predicted strike point: the fraction of hits whose actual ball
    /// centre is inside the estimator's predicted 2σ ellipsoid (squared Mahalanobis
    /// distance ≤ 4; a calibrated Gaussian puts 73.8 % there in 3-D).
    pub strike_within_2sigma: Option<f64>,
    /// The median of the hits' squared Mahalanobis distances (2.37 for a calibrated 3-D
    /// Gaussian: larger, the predicted σ are too small; smaller, too large).
    pub strike_mahalanobis2_median: Option<f64>,
    /// Verdicts other than `legal`, all trials.
    pub misses: BTreeMap<String, usize>,
    /// Verdicts other than `legal`, reachable balls.
    pub misses_reachable: BTreeMap<String, usize>,
    /// The oracle's reasons for the unreachable balls.
    pub unreachable_reasons: BTreeMap<String, usize>,
    /// Travel + speed violation steps, all trials (must be 0).
    pub limit_violations: u64,
    /// Trials with at least one violation step.
    pub trials_with_violations: usize,
    /// Steps with a stepper lagging beyond its stall threshold (reported, not a violation).
    pub stall_steps: u64,
    /// Smallest travel margin seen per axis `[X, Y, Z, S, P]`, m or rad.
    pub min_travel_margin: [f64; 5],
    /// Largest |v| / v_max seen per axis.
    pub max_speed_ratio: [f64; 5],
    /// World time simulated, s.
    pub sim_time_s: f64,
    /// Sum of the trials' wall times, s (one core's work).
    pub trial_wall_time_s: f64,
    /// Simulated time per second of one core's work: `sim_time_s / trial_wall_time_s`.
    pub realtime_factor_per_core: f64,
    /// Wall time of the whole run, s (filled by the caller; 0 when not measured).
    pub wall_time_s: f64,
    /// `sim_time_s / wall_time_s`: simulated seconds per wall second with every thread.
    pub realtime_factor: f64,
    /// Threads used.
    pub threads: usize,
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    quantile(&mut v, 0.5)
}

fn quantile(v: &mut [f64], q: f64) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let pos = q * (v.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    let f = pos - lo as f64;
    Some(v[lo] * (1.0 - f) + v[hi] * f)
}

fn rate(a: usize, b: usize) -> f64 {
    if b == 0 { 0.0 } else { a as f64 / b as f64 }
}

/// Summarises trials (`errors` counts the failed ones); `wall_time_s` of the whole run and
/// the threads used come from the caller.
pub fn summarise(
    strategy: &str,
    seed: u64,
    records: &[TrialRecord],
    errors: usize,
    wall_time_s: f64,
    threads: usize,
) -> Summary {
    let n = records.len();
    let in_play = records.iter().filter(|r| r.in_play).count();
    let reachable = records.iter().filter(|r| r.reachable).count();
    let returned = records.iter().filter(|r| r.legal).count();
    let returned_reachable = records.iter().filter(|r| r.legal && r.reachable).count();
    let mut misses = BTreeMap::new();
    let mut misses_reachable = BTreeMap::new();
    let mut unreachable_reasons = BTreeMap::new();
    for r in records {
        if !r.legal {
            *misses.entry(r.verdict.to_string()).or_insert(0) += 1;
            if r.reachable {
                *misses_reachable.entry(r.verdict.to_string()).or_insert(0) += 1;
            }
        }
        if !r.reachable {
            *unreachable_reasons
                .entry(r.oracle.reason.to_string())
                .or_insert(0) += 1;
        }
    }
    let mut landing: Vec<f64> = records.iter().filter_map(|r| r.landing_error_m).collect();
    let strike_err: Vec<f64> = records
        .iter()
        .filter_map(|r| r.strike.and_then(|s| s.error_m))
        .collect();
    let strike_d2: Vec<f64> = records
        .iter()
        .filter_map(|r| r.strike.and_then(|s| s.mahalanobis2))
        .collect();
    let strike_t: Vec<f64> = records
        .iter()
        .filter_map(|r| r.strike.and_then(|s| s.time_error_s))
        .map(|t| t.abs() * 1e3)
        .collect();
    let mut min_margin = [f64::INFINITY; 5];
    let mut max_ratio = [0.0f64; 5];
    for r in records {
        for i in 0..5 {
            min_margin[i] = min_margin[i].min(r.limits.min_travel_margin[i]);
            max_ratio[i] = max_ratio[i].max(r.limits.max_speed_ratio[i]);
        }
    }
    let sim_time_s: f64 = records.iter().map(|r| r.sim_time_s).sum();
    let trial_wall: f64 = records.iter().map(|r| r.wall_time_s).sum();
    Summary {
        strategy: strategy.to_string(),
        seed,
        trials: n,
        errors,
        in_play,
        reachable,
        returned,
        returned_reachable,
        returned_unreachable: returned - returned_reachable,
        return_rate: rate(returned, n),
        return_rate_in_play: rate(returned, in_play),
        return_rate_reachable: rate(returned_reachable, reachable),
        p90_landing_error_m: quantile(&mut landing, 0.9),
        median_landing_error_m: median(landing),
        median_strike_error_m: median(strike_err),
        median_strike_time_error_ms: median(strike_t),
        strike_within_2sigma: (!strike_d2.is_empty()).then(|| {
            strike_d2.iter().filter(|d| **d <= 4.0).count() as f64 / strike_d2.len() as f64
        }),
        strike_mahalanobis2_median: median(strike_d2),
        misses,
        misses_reachable,
        unreachable_reasons,
        limit_violations: records.iter().map(|r| r.limit_violations).sum(),
        trials_with_violations: records.iter().filter(|r| r.limit_violations > 0).count(),
        stall_steps: records
            .iter()
            .map(|r| r.limits.stall_steps.iter().sum::<u64>())
            .sum(),
        min_travel_margin: min_margin,
        max_speed_ratio: max_ratio,
        sim_time_s,
        trial_wall_time_s: trial_wall,
        realtime_factor_per_core: if trial_wall > 0.0 {
            sim_time_s / trial_wall
        } else {
            0.0
        },
        wall_time_s,
        realtime_factor: if wall_time_s > 0.0 {
            sim_time_s / wall_time_s
        } else {
            0.0
        },
        threads,
    }
}

/// One rally against the world's opponent.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RallyRecord {
    /// The world's seed.
    pub seed: u64,
    /// The controller's strategy.
    pub strategy: &'static str,
    /// The robot's strokes, judged, in order.
    pub strokes: Vec<StrokeRecord>,
    /// Per stroke, whether the oracle found its incoming ball reachable (from the launch or
    /// the opponent's hit).
    pub strokes_reachable: Vec<bool>,
    /// Legal returns by the robot.
    pub legal_returns: u32,
    /// The opponent's returns.
    pub opponent_hits: u32,
    /// How the rally ended: `robot_missed`, `opponent_missed` (the opponent's miss),
    /// `opponent_fault` (its ball did not bounce on the robot's half), `max_strokes`,
    /// `ball_dead`, `time_limit`.
    pub end: &'static str,
    /// The world's limit monitor.
    pub limits: LimitReport,
    /// Travel + speed violation steps.
    pub limit_violations: u64,
    /// The controller's counters.
    pub controller: ControllerRecord,
    /// World time simulated, s.
    pub sim_time_s: f64,
    /// Wall time, s.
    pub wall_time_s: f64,
}

/// A rally: the opponent enabled, a first ball from the launcher, then robot and opponent
/// in turn until a miss, `max_strokes` robot strokes, or a time limit.
pub fn run_rally(
    setup: &TrialSetup,
    seed: u64,
    max_strokes: u32,
) -> Result<RallyRecord, TrialError> {
    if max_strokes == 0 {
        return Err(TrialError::Setup("max_strokes must be >= 1"));
    }
    let wall = Instant::now();
    let mut sim = setup.sim.clone();
    sim.opponent.enabled = true;
    let mut l = Loop::new(setup, sim, seed)?;
    let first = l.world.launch_drawn().map_err(TrialError::Launch)?;
    let mut reach = VecDeque::new();
    reach.push_back(reachability(setup, l.world.physics(), &first.state).reachable);
    let dt_s = setup.sim.dt_s();
    let max_steps = (f64::from(max_strokes) * setup.max_time_s / dt_s).ceil() as u64;
    let mut strokes = Vec::new();
    let mut strokes_reachable = Vec::new();
    let mut verdicts = Vec::with_capacity(2);
    let mut opponent_hits = 0u32;
    let mut end = "time_limit";
    let mut dead_steps = 0u32;
    for _ in 0..max_steps {
        verdicts.clear();
        let opponent_missed = l.step(&mut verdicts)?;
        for e in &l.world.output().events {
            if let WorldEvent::OpponentHit(hit) = e {
                opponent_hits += 1;
                reach.push_back(reachability(setup, l.world.physics(), &hit.state).reachable);
            }
        }
        let mut stop = None;
        for v in &verdicts {
            strokes.push(*v);
            strokes_reachable.push(reach.pop_front().unwrap_or(false));
            match v.verdict {
                Verdict::Legal => {}
                Verdict::NotInPlay => stop = Some("opponent_fault"),
                Verdict::Miss(_) => stop = Some("robot_missed"),
            }
        }
        if let Some(e) = stop {
            end = e;
            break;
        }
        if opponent_missed {
            end = "opponent_missed";
            break;
        }
        if strokes.len() >= max_strokes as usize {
            end = "max_strokes";
            break;
        }
        dead_steps = if l.world.ball().is_none() {
            dead_steps + 1
        } else {
            0
        };
        if dead_steps > 500 {
            end = "ball_dead";
            break;
        }
    }
    l.stats.home_at_end = l.ctrl.phase() == Phase::Waiting;
    let limits = *l.world.limits();
    Ok(RallyRecord {
        seed,
        strategy: setup.controller.strategy.kind().name(),
        legal_returns: strokes
            .iter()
            .filter(|s| s.verdict == Verdict::Legal)
            .count() as u32,
        strokes,
        strokes_reachable,
        opponent_hits,
        end,
        limit_violations: limits.violations(),
        limits,
        controller: l.stats,
        sim_time_s: l.world.time_s(),
        wall_time_s: wall.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use pingpong_core::math::Vec3;

    fn setup() -> TrialSetup {
        TrialSetup::new(SimConfig::default(), ControllerConfig::default()).expect("fits")
    }

    #[test]
    fn the_oracle_sees_the_box_and_the_bounce() {
        let s = setup();
        let nominal = TruthPhysics::nominal(&s.sim.ball, &s.sim.paddle);
        // A rally ball toward the middle of the robot's half: reachable.
        let good = BallState::new(
            Vec3::new(0.1, 1.2, 0.40),
            Vec3::new(-0.3, -5.0, 0.8),
            Vec3::new(-20.0, 0.0, 5.0),
        );
        let r = reachability(&s, &nominal, &good);
        assert!(r.reachable && r.own_bounce && r.in_box, "{r:?}");
        let [a, b] = r.box_window_s.expect("a window");
        let first = r.first_feasible_s.expect("feasible");
        assert!(a <= first && first <= b, "{r:?}");
        // A ball going away from the robot never bounces on its half.
        let away = BallState::new(
            Vec3::new(0.0, 0.5, 0.3),
            Vec3::new(0.0, 4.0, 1.0),
            Vec3::zeros(),
        );
        let r = reachability(&s, &nominal, &away);
        assert!(!r.reachable && !r.own_bounce, "{r:?}");
        assert_eq!(r.reason, "no bounce on the robot's half");
        // A ball far to the side bounces but leaves the travel box sideways.
        let wide = BallState::new(
            Vec3::new(0.6, 1.2, 0.35),
            Vec3::new(2.5, -5.0, 0.8),
            Vec3::zeros(),
        );
        let r = reachability(&s, &nominal, &wide);
        assert!(!r.reachable, "{r:?}");
    }

    #[test]
    fn setups_that_do_not_fit_are_refused() {
        let mut c = ControllerConfig::<f64>::default();
        c.home[1] = 0.4;
        assert!(matches!(
            TrialSetup::new(SimConfig::default(), c),
            Err(TrialError::Setup(_))
        ));
        let mut sim = SimConfig::default();
        sim.gantry.axes[0].max_speed = 3.0;
        assert!(matches!(
            TrialSetup::new(sim, ControllerConfig::default()),
            Err(TrialError::Mismatch(_))
        ));
        let mut sim = SimConfig::default();
        sim.vision.drop_probability = 2.0;
        assert!(matches!(
            TrialSetup::new(sim, ControllerConfig::default()),
            Err(TrialError::Config(_))
        ));
        // The referee judges against the controller's target.
        let s = setup();
        let t = s.controller.target.point_xy_m;
        assert_eq!(s.sim.referee.target_t, [t.x, t.y]);
        assert!(matches!(run_rally(&s, 1, 0), Err(TrialError::Setup(_))));
    }

    #[test]
    fn seeds_and_quantiles() {
        let seeds: std::collections::BTreeSet<u64> = (0..1000).map(|i| trial_seed(7, i)).collect();
        assert_eq!(seeds.len(), 1000);
        assert_ne!(trial_seed(7, 0), trial_seed(8, 0));
        assert_eq!(median(vec![3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(vec![4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(Vec::new()), None);
        let mut v = vec![0.0, 10.0];
        assert_eq!(quantile(&mut v, 0.9), Some(9.0));
        assert_eq!(rate(1, 0), 0.0);
    }

    /// The stereo model's frames reach the controller with their covariance when the
    /// camera system provides it, and the ball is returned.
    #[test]
    fn stereo_frames_carry_their_covariance_to_the_controller() {
        let mut sim = SimConfig::default();
        sim.vision.model = crate::config::VisionModel::Stereo;
        sim.vision.provides_covariance = true;
        let s = TrialSetup::new(sim, ControllerConfig::default()).expect("fits");
        let (mut fed, mut with_cov) = (0, 0);
        let r = run_trial_observed(&s, 11, 0, &Incoming::Launcher, &mut |t| {
            if let Some(f) = t.frame {
                fed += 1;
                with_cov += usize::from(f.cov.is_some());
            }
        })
        .expect("runs");
        assert!(fed > 20 && with_cov == fed, "{with_cov} of {fed}");
        assert!(r.legal, "{:?} {:?}", r.verdict, r.controller);
        // Without provides_covariance none does.
        let mut s2 = s.clone();
        s2.sim.vision.provides_covariance = false;
        let mut any = false;
        run_trial_observed(&s2, 11, 0, &Incoming::Launcher, &mut |t| {
            any |= t.frame.is_some_and(|f| f.cov.is_some());
        })
        .expect("runs");
        assert!(!any);
    }

    /// One trial end to end: a hit, judged, within the limits, home at the end.
    #[test]
    fn a_launched_ball_is_returned() {
        let s = setup();
        let r = run_trial(&s, 11, 0, &Incoming::Launcher).expect("runs");
        assert_eq!(r.limit_violations, 0);
        assert_eq!(r.command_mismatches, 0);
        assert!(r.controller.home_at_end);
        assert!(r.stroke.is_some(), "{r:?}");
        assert!(r.reachable, "{:?}", r.oracle);
        assert!(r.legal, "{:?} {:?}", r.verdict, r.controller);
        let s = r.strike.expect("a strike");
        assert!(s.error_m.expect("a hit") < 0.03, "{s:?}");
    }
}
