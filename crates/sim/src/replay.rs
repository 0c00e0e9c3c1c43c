//! Closed-loop replay of recorded flights (`docs/real-flights.md`, "Closed-loop replay").
//!
//! A [`Replay`] is one recorded [`Flight`] (frame T, travelling toward −y) put on the sim's
//! clock: its first frame is at world t = 0.
//! - **The truth ball** follows the recording's smooth path ([`SmoothPath`]: per segment
//!   between the recorded bounces and per axis a cubic smoothing spline, C², whose weight
//!   comes from the recording's own noise, [`Replay::recorded_noise_m`]) until the paddle
//!   first touches it. The recorded points are measurements (ball + camera error); a curve
//!   through each of them would hand the physics a velocity with the camera's error
//!   differentiated (σ/h ≈ 0.4 m/s at 125 Hz and 3 mm). The world checks the path's chord of
//!   every sub-step against the moving paddle (the same parry time of impact as for its own
//!   ball); in the world step where a touch is found, or the one that runs past the last
//!   frame, the sim's physics takes over from the path's state at the step's start: its
//!   position and velocity, and the spin of the controller's latest strike prediction (its
//!   estimate of the incoming spin at the hit), or zero spin before the controller has
//!   predicted one. The physics then finds the contact itself in that step (its path
//!   differs from the spline's by micrometres over 1 ms).
//! - **The recorded bounces** ([`Flight::bounces`]) are the table events of the scripted
//!   ball (the referee counts them), at their measured touch times.
//! - **The camera** delivers the recorded points as frames at their own times (so with the
//!   recording's rate, jitter and gaps), stamped on the camera clock and delivered after the
//!   camera's latency, plus an optional extra Gaussian noise ([`Replay::noise_sigma_m`],
//!   none by default: the recording carries its own noise), without a covariance. No drops,
//!   outliers or occlusions are added.
//!   Only frames taken before the handover are delivered; after it the sim's camera sees the
//!   sim's ball as in the other trials. [`crate::vision::VisionStats`] counts only the sim
//!   camera's frames (the replayed ones are in the controller's `frames`).
//! - **The oracle** ([`crate::trial::reachability_of`]) flies the same script without the
//!   paddle: the smooth path to the last frame, then the drawn physics.

use pingpong_core::ball::BallState;
use pingpong_core::math::Vec3;

use std::collections::VecDeque;
use std::path::Path;

use crate::config::{BallConfig, VisionConfig};
use crate::paddle::find_contact;
use crate::rng::Rng;
use crate::tracks::{
    self, Flight, RigidTransform, SmoothPath, SplitOptions, StatsOptions, TableFit, TrackError,
    Turn,
};
use crate::trial::{
    TrialError, TrialRecord, TrialSetup, par_trials, reachability_of, run_trial_with,
};
use crate::truth_ball::{BallEvent, BallEventKind, PaddleInStep, TruthBall, TruthPhysics};
use crate::vision::{FrameTruth, Observation};

/// One recorded flight put on the sim's clock (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Replay {
    /// The flight's track id.
    pub track_id: String,
    /// Frame times, world s (the first at 0).
    pub t_s: Vec<f64>,
    /// Recorded ball centres, frame T.
    pub pos_m: Vec<Vec3<f64>>,
    /// Recorded table bounces: world time, velocity before and after.
    pub bounces: Vec<(f64, Vec3<f64>, Vec3<f64>)>,
    /// Extra camera noise σ per axis, m (default none).
    pub noise_sigma_m: [f64; 3],
    /// The recording's own noise σ per axis, m ([`tracks::track_stats`]; NaN when no window
    /// fits), which sets the truth's smoothing.
    pub recorded_noise_m: Vec3<f64>,
    path: SmoothPath,
}

impl Replay {
    /// The replay of `flight` (already in frame T, toward −y). `None` for a flight of fewer
    /// than 2 frames.
    pub fn new(flight: &Flight) -> Option<Self> {
        let t_rec = flight.track.t_s();
        let t0 = *t_rec.first()?;
        if t_rec.len() < 2 {
            return None;
        }
        let t_s: Vec<f64> = t_rec.iter().map(|t| t - t0).collect();
        let pos_m = flight.track.pos_m().to_vec();
        let bounces: Vec<(f64, Vec3<f64>, Vec3<f64>)> = flight
            .bounces
            .iter()
            .map(|b| (b.t_s - t0, b.vel_before_m_s, b.vel_after_m_s))
            .collect();
        let recorded_noise_m = tracks::track_stats(flight, &StatsOptions::default()).noise_m;
        let cuts: Vec<f64> = bounces.iter().map(|b| b.0).collect();
        let path = SmoothPath::new(&t_s, &pos_m, &cuts, recorded_noise_m)?;
        Some(Self {
            track_id: flight.track.id().to_string(),
            t_s,
            pos_m,
            bounces,
            noise_sigma_m: [0.0; 3],
            recorded_noise_m,
            path,
        })
    }

    /// The same replay with extra camera noise σ per axis, m.
    #[must_use]
    pub fn with_noise(mut self, sigma_m: [f64; 3]) -> Self {
        self.noise_sigma_m = sigma_m;
        self
    }

    /// The last frame's world time, s.
    pub fn end_s(&self) -> f64 {
        self.t_s.last().copied().unwrap_or(0.0)
    }

    /// The truth's position and velocity at world time `t_s` (the recording's
    /// [`SmoothPath`]).
    pub fn at(&self, t_s: f64) -> (Vec3<f64>, Vec3<f64>) {
        self.path.at(t_s)
    }

    /// The scripted ball's state at `t_s` with `spin`.
    pub fn state(&self, t_s: f64, spin: Vec3<f64>) -> BallState<f64> {
        let (p, v) = self.at(t_s);
        BallState::new(p, v, spin)
    }

    /// Appends the recorded bounces in `(t0_s, t1_s]` as table events.
    pub fn bounce_events(&self, t0_s: f64, t1_s: f64, events: &mut Vec<BallEvent>) {
        for (t, before, after) in &self.bounces {
            if *t > t0_s && *t <= t1_s {
                let (p, _) = self.at(*t);
                events.push(BallEvent {
                    t_s: *t,
                    state: BallState::new(p, *before, Vec3::zeros()),
                    kind: BallEventKind::Table {
                        after: BallState::new(p, *after, Vec3::zeros()),
                    },
                });
            }
        }
    }
}

/// A replay running in a [`crate::World`]: the script until the handover, and the recorded
/// frames waiting for their delivery.
#[derive(Clone, Debug)]
pub(crate) struct ReplayRun {
    replay: Replay,
    /// World time of the handover to physics, s.
    handover_s: Option<f64>,
    /// The spin the physics starts with at the handover.
    spin: Vec3<f64>,
    /// `(delivery µs, frame, truth)`, in time order.
    frames: VecDeque<(u64, Observation, FrameTruth)>,
    /// Sub-steps per world step of the paddle check.
    substeps: u32,
}

impl ReplayRun {
    /// The run of `replay` on a camera with `vision`'s latency and clock, extra noise drawn
    /// from `rng` (one Gaussian triple per frame, always drawn).
    pub(crate) fn new(
        replay: &Replay,
        ball: &BallConfig,
        vision: &VisionConfig,
        mut rng: Rng,
    ) -> Self {
        let frames = replay
            .t_s
            .iter()
            .zip(&replay.pos_m)
            .map(|(t, p)| {
                let s = replay.noise_sigma_m;
                let noise = Vec3::new(rng.gauss(s[0]), rng.gauss(s[1]), rng.gauss(s[2]));
                let nominal = (t * 1e6).round() as u64;
                let t_us = nominal + vision.clock_offset_us;
                (
                    nominal + u64::from(vision.latency_us),
                    Observation {
                        t_us,
                        pos: p + noise,
                        cov: None,
                    },
                    FrameTruth {
                        t_us,
                        t_exposure_s: *t,
                        true_pos: *p,
                        outlier: false,
                    },
                )
            })
            .collect();
        Self {
            replay: replay.clone(),
            handover_s: None,
            spin: Vec3::zeros(),
            frames,
            substeps: ball.substeps.max(1),
        }
    }

    pub(crate) fn replay(&self) -> &Replay {
        &self.replay
    }

    /// `true` while the script carries the ball.
    pub(crate) fn scripted(&self) -> bool {
        self.handover_s.is_none()
    }

    /// Sets the spin the physics will start with.
    pub(crate) fn set_spin(&mut self, spin: Vec3<f64>) {
        if self.scripted() {
            self.spin = spin;
        }
    }

    /// One world step `(t0_s, t1_s]` of the script: `Some(state at t0_s)` when the physics
    /// takes over in this step (a paddle touch of the smooth path's chord, or past the last
    /// frame); otherwise the sub-step positions go to `trace`, the recorded bounces to
    /// `events`, and `ball` is placed on the smooth path at `t1_s`.
    pub(crate) fn step(
        &mut self,
        t0_s: f64,
        t1_s: f64,
        paddle: &PaddleInStep<'_>,
        ball: &mut TruthBall,
        trace: &mut Vec<(f64, Vec3<f64>)>,
        events: &mut Vec<BallEvent>,
    ) -> Option<BallState<f64>> {
        if !self.scripted() {
            return None;
        }
        let r = ball.physics().ball.radius_m;
        let n = self.substeps;
        let span = t1_s - t0_s;
        let touch = t1_s > self.replay.end_s()
            || (1..=n).any(|k| {
                let (a, b) = (
                    span * f64::from(k - 1) / f64::from(n),
                    span * f64::from(k) / f64::from(n),
                );
                let (p0, p1) = (self.replay.at(t0_s + a).0, self.replay.at(t0_s + b).0);
                find_contact(paddle.motion, paddle.shape, r, &p0, &p1, a, b).is_some()
            });
        if touch {
            self.handover_s = Some(t0_s);
            self.frames.retain(|(_, _, f)| f.t_exposure_s < t0_s);
            return Some(self.replay.state(t0_s, self.spin));
        }
        trace.push((t0_s, self.replay.at(t0_s).0));
        for k in 1..=n {
            let t = t0_s + span * f64::from(k) / f64::from(n);
            trace.push((t, self.replay.at(t).0));
        }
        self.replay.bounce_events(t0_s, t1_s, events);
        ball.place(self.replay.state(t1_s, self.spin), t1_s);
        None
    }

    /// Appends the recorded frames delivered in `(t0_us, t1_us]` (world µs).
    pub(crate) fn deliver(
        &mut self,
        t1_us: u64,
        out: &mut Vec<Observation>,
        truth: &mut Vec<FrameTruth>,
    ) {
        while let Some((d, o, f)) = self.frames.front().copied() {
            if d > t1_us {
                break;
            }
            self.frames.pop_front();
            out.push(o);
            truth.push(f);
        }
    }
}

/// The truth ball of the oracle for a replay: the script to its last frame, then physics.
pub(crate) struct ScriptedOracleBall<'a> {
    replay: &'a Replay,
    physics: TruthPhysics,
    cfg: &'a BallConfig,
    state: BallState<f64>,
    ball: Option<TruthBall>,
}

impl<'a> ScriptedOracleBall<'a> {
    pub(crate) fn new(replay: &'a Replay, physics: &TruthPhysics, cfg: &'a BallConfig) -> Self {
        Self {
            replay,
            physics: *physics,
            cfg,
            state: replay.state(0.0, Vec3::zeros()),
            ball: None,
        }
    }
}

impl crate::trial::OracleBall for ScriptedOracleBall<'_> {
    fn advance(
        &mut self,
        t0_s: f64,
        t1_s: f64,
        trace: &mut Vec<(f64, Vec3<f64>)>,
        events: &mut Vec<BallEvent>,
    ) {
        if self.ball.is_none() && t1_s > self.replay.end_s() {
            self.ball = Some(TruthBall::new(
                self.replay.state(t0_s, Vec3::zeros()),
                t0_s,
                &self.physics,
                self.cfg,
            ));
        }
        match self.ball.as_mut() {
            Some(b) => {
                b.advance(t0_s, t1_s, None, trace, events);
                self.state = *b.state();
            }
            None => {
                self.replay.bounce_events(t0_s, t1_s, events);
                self.state = self.replay.state(t1_s, Vec3::zeros());
            }
        }
    }
    fn state(&self) -> &BallState<f64> {
        &self.state
    }
    fn alive(&self) -> bool {
        self.ball.as_ref().is_none_or(TruthBall::alive)
    }
    fn in_table_contact(&self) -> bool {
        self.ball.as_ref().is_some_and(TruthBall::in_table_contact)
    }
}

/// Recorded flights ready for replay.
#[derive(Clone, Debug)]
pub struct LoadedReplays {
    /// One per flight of at least 2 frames, in the file's order.
    pub replays: Vec<Replay>,
    /// The table fit applied (`fit_table`).
    pub table: Option<TableFit>,
}

/// Loads `path` ([`tracks::load_tracks`]), splits it into flights, applies the table fit
/// when `fit_table` (ball radius `radius_m`), and turns the flights toward −y
/// ([`Turn::Auto`]).
///
/// # Errors
/// The loader's and the table fit's errors.
pub fn load_replays(
    path: impl AsRef<Path>,
    fit_table: bool,
    radius_m: f64,
) -> Result<LoadedReplays, TrackError> {
    let set = tracks::load_tracks(path)?;
    let split = tracks::split_flights(&set.tracks, &SplitOptions::default());
    let table = if fit_table {
        Some(tracks::fit_table(&split.flights, radius_m)?)
    } else {
        None
    };
    let transform = table
        .as_ref()
        .map_or_else(RigidTransform::identity, |t| t.transform);
    let flights = tracks::apply_to_flights(&split.flights, &transform, Turn::Auto);
    Ok(LoadedReplays {
        replays: flights.iter().filter_map(Replay::new).collect(),
        table,
    })
}

/// One closed-loop trial of `replay` (trial `index` of a run seeded `seed`).
///
/// # Errors
/// As [`crate::trial::run_trial`].
pub fn run_replay_trial(
    setup: &TrialSetup,
    seed: u64,
    index: u64,
    replay: &Replay,
) -> Result<TrialRecord, TrialError> {
    run_trial_with(
        setup,
        seed,
        index,
        &mut |world| {
            let launch = world.launch_replay(replay);
            let mut ball = ScriptedOracleBall::new(replay, world.physics(), &setup.sim.ball);
            Ok((launch, reachability_of(setup, &mut ball)))
        },
        &mut |_| {},
        &crate::remote::ControllerChoice::F64,
    )
}

/// [`run_replay_trial`] for every replay (trial `i` with `replays[i]`) on rayon's pool;
/// `progress` is called after each trial. Results are in trial order.
pub fn run_replay_trials(
    setup: &TrialSetup,
    seed: u64,
    replays: &[Replay],
    progress: &(dyn Fn(usize) + Sync),
) -> Vec<Result<TrialRecord, TrialError>> {
    par_trials(replays, progress, |i, r| {
        run_replay_trial(setup, seed, i, r)
    })
}
