//! The world: gantry, truth ball, camera, launcher, opponent and referee on one fixed
//! time grid.
//!
//! [`World::step`] advances everything by `dt` (1 ms by default) in this order:
//! 1. the gantry applies the commands and rapier steps; the paddle's motion over the step
//!    is the rigid motion between its rapier poses before and after;
//! 2. the truth ball flies through the step (sub-stepped), meeting the table, the net and
//!    the moving paddle;
//! 3. the camera exposes the frames that fall in the step (from the ball's sub-step trace)
//!    and delivers those whose latency has elapsed;
//! 4. the opponent (if enabled) watches the ball and may return it;
//! 5. the referee judges the step.
//!
//! Everything is seeded: [`World::new`] draws the trial's physics from the seed's
//! `Physics` stream, the camera uses the `Vision` stream, the launcher and the opponent
//! theirs ([`crate::rng::Stream`]). The same seed and the same commands give the same
//! outputs, bit for bit, on the same build.

use std::collections::VecDeque;

use pingpong_core::ball::BallState;
use pingpong_core::math::Vec3;

use crate::config::{ConfigError, PATH_HISTORY_US, SimConfig, VisionModel};
use crate::gantry::{AxisCommands, Gantry, JointState, LimitEvent, LimitReport};
use crate::launcher::{Launch, LaunchError, Launcher};
use crate::opponent::{Opponent, OpponentAction};
use crate::paddle::PaddleMotion;
use crate::referee::{Referee, StepView, StrokeRecord};
use crate::replay::{Replay, ReplayRun};
use crate::rng::{Rng, Stream};
use crate::truth_ball::{BallEvent, PaddleInStep, TruthBall, TruthPhysics};
use crate::vision::occlusion::Occluders;
use crate::vision::{FrameTruth, Observation, Vision, VisionStats, interpolate};

/// Something that happened in a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WorldEvent {
    /// A ball was put into play by [`World::launch`].
    Launch(Launch),
    /// The opponent returned the ball.
    OpponentHit(Launch),
    /// The opponent missed the ball.
    OpponentMiss,
    /// The ball's own events (bounces, paddle hits, net, floor, …).
    Ball(BallEvent),
    /// An axis started to exceed a limit.
    Limit(LimitEvent),
    /// Commands whose kind did not match the axis's drive (ignored, treated as hold).
    CommandMismatch(u32),
    /// The referee's verdict on a stroke.
    Verdict(StrokeRecord),
}

/// What one step produced.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepOutput {
    /// World time at the end of the step, µs (0 at [`World::new`]).
    pub t_us: u64,
    /// The camera clock at the end of the step, µs (`t_us` + the camera's clock offset):
    /// the `now` a controller ticking at this step sees.
    pub now_us: u64,
    /// Frames delivered during the step, in order.
    pub frames: Vec<Observation>,
    /// The truth behind each delivered frame (same order) — for records, not for the
    /// controller.
    pub frame_truth: Vec<FrameTruth>,
    /// The gantry's measured joint state at the end of the step, frame M.
    pub joints: JointState,
    /// Events of the step, in order: launches, limits, ball events, opponent, verdicts.
    pub events: Vec<WorldEvent>,
}

/// The closed-loop world of one trial.
pub struct World {
    cfg: SimConfig,
    seed: u64,
    dt_s: f64,
    steps: u64,
    gantry: Gantry,
    physics: TruthPhysics,
    ball: Option<TruthBall>,
    vision: Vision,
    launcher: Launcher,
    opponent: Option<Opponent>,
    referee: Referee,
    out: StepOutput,
    pending: Vec<WorldEvent>,
    records: Vec<StrokeRecord>,
    trace: Vec<(f64, Vec3<f64>)>,
    /// The ball's path over the last [`PATH_HISTORY_US`] (the camera's exposures reach
    /// back into earlier steps); cleared at a launch.
    history: VecDeque<(f64, Vec3<f64>)>,
    /// What can hide the ball from the stereo cameras (posed each step when they look).
    occluders: Option<Occluders>,
    ball_events: Vec<BallEvent>,
    limit_events: Vec<LimitEvent>,
    verdicts: Vec<StrokeRecord>,
    replay: Option<ReplayRun>,
}

impl core::fmt::Debug for World {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("World")
            .field("seed", &self.seed)
            .field("t_us", &self.time_us())
            .field("physics", &self.physics)
            .field("gantry", &self.gantry)
            .field("ball", &self.ball.as_ref().map(|b| *b.state()))
            .finish_non_exhaustive()
    }
}

impl World {
    /// A world at t = 0 with the gantry at home and no ball, its physics drawn from
    /// `seed`.
    pub fn new(config: SimConfig, seed: u64) -> Result<Self, ConfigError> {
        config.validate()?;
        let cfg = config;
        let dt_s = cfg.dt_s();
        let mut physics_rng = Rng::stream(seed, Stream::Physics);
        let physics = TruthPhysics::draw(&cfg.ball, &cfg.paddle, &cfg.randomise, &mut physics_rng);
        let nominal = cfg.ball.model();
        let gantry = Gantry::new(&cfg.gantry, &cfg.paddle, dt_s);
        let vision = Vision::new(&cfg.vision, Rng::stream(seed, Stream::Vision));
        let launcher = Launcher::new(&cfg.launcher, &nominal, Rng::stream(seed, Stream::Launcher));
        let opponent = cfg.opponent.enabled.then(|| {
            Opponent::new(
                &cfg.opponent,
                &cfg.launcher,
                &nominal,
                Rng::stream(seed, Stream::Opponent),
            )
        });
        let referee = Referee::new(&cfg.referee, &physics.table, physics.ball.radius_m);
        let occluders = (cfg.vision.model == VisionModel::Stereo && cfg.vision.stereo.occlusion)
            .then(Occluders::none);
        let out = StepOutput {
            joints: *gantry.state(),
            now_us: cfg.vision.clock_offset_us,
            ..StepOutput::default()
        };
        Ok(Self {
            cfg,
            seed,
            dt_s,
            steps: 0,
            gantry,
            physics,
            ball: None,
            vision,
            launcher,
            opponent,
            referee,
            out,
            pending: Vec::new(),
            records: Vec::new(),
            trace: Vec::with_capacity(32),
            history: VecDeque::with_capacity(128),
            occluders,
            ball_events: Vec::with_capacity(8),
            limit_events: Vec::with_capacity(8),
            verdicts: Vec::with_capacity(2),
            replay: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.cfg
    }

    /// The trial's seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// World time, µs.
    pub fn time_us(&self) -> u64 {
        self.steps * u64::from(self.cfg.dt_us)
    }

    /// World time, s.
    pub fn time_s(&self) -> f64 {
        self.time_us() as f64 * 1e-6
    }

    /// The camera clock now, µs.
    pub fn now_us(&self) -> u64 {
        self.time_us() + self.cfg.vision.clock_offset_us
    }

    /// The trial's drawn physics (for records; never for the controller).
    pub fn physics(&self) -> &TruthPhysics {
        &self.physics
    }

    /// The gantry.
    pub fn gantry(&self) -> &Gantry {
        &self.gantry
    }

    /// The measured joint state now.
    pub fn joints(&self) -> &JointState {
        self.gantry.state()
    }

    /// The limit monitor's counters.
    pub fn limits(&self) -> &LimitReport {
        self.gantry.limits()
    }

    /// The camera's counters.
    pub fn vision_stats(&self) -> &VisionStats {
        self.vision.stats()
    }

    /// The true ball state now, if a ball is in flight (for oracles and records).
    pub fn ball(&self) -> Option<&BallState<f64>> {
        self.ball.as_ref().filter(|b| b.alive()).map(|b| b.state())
    }

    /// Every verdict so far.
    pub fn records(&self) -> &[StrokeRecord] {
        &self.records
    }

    /// The referee's landing target, frame T (x, y).
    pub fn target(&self) -> [f64; 2] {
        self.referee.target()
    }

    /// Sets the referee's landing target, frame T (x, y).
    pub fn set_target(&mut self, target: [f64; 2]) {
        self.referee.set_target(target);
    }

    /// The output of the last step.
    pub fn output(&self) -> &StepOutput {
        &self.out
    }

    /// Puts a ball into play now; the referee opens a stroke.
    pub fn launch(&mut self, launch: Launch) {
        let t = self.time_s();
        self.ball = Some(TruthBall::new(
            launch.state,
            t,
            &self.physics,
            &self.cfg.ball,
        ));
        self.history.clear();
        self.referee.start(t, &mut self.verdicts);
        self.pending.push(WorldEvent::Launch(launch));
    }

    /// Puts a recorded flight into play now (`crate::replay`): the truth ball follows its smooth
    /// path and the camera delivers its frames until the paddle touches the ball. The
    /// world's clock must be at 0 (the replay's first frame).
    pub fn launch_replay(&mut self, replay: &Replay) -> Launch {
        let state = replay.state(0.0, Vec3::zeros());
        let launch = Launch {
            state,
            aimed_bounce: None,
            real_id: None,
        };
        self.launch(launch);
        self.replay = Some(ReplayRun::new(
            replay,
            &self.cfg.ball,
            &self.cfg.vision,
            Rng::stream(self.seed, Stream::Replay),
        ));
        launch
    }

    /// The spin a replayed ball gets from the physics at the handover (the controller's
    /// estimate; ignored when no replay is being scripted).
    pub fn set_replay_spin(&mut self, spin: Vec3<f64>) {
        if let Some(r) = self.replay.as_mut() {
            r.set_spin(spin);
        }
    }

    /// The replay in play, if any.
    pub fn replay(&self) -> Option<&Replay> {
        self.replay.as_ref().map(ReplayRun::replay)
    }

    /// `true` while a replayed recording carries the truth ball.
    pub fn replay_scripted(&self) -> bool {
        self.replay.as_ref().is_some_and(ReplayRun::scripted)
    }

    /// Draws a ball from the parametric launcher and puts it into play.
    pub fn launch_drawn(&mut self) -> Result<Launch, LaunchError> {
        let l = self.launcher.draw()?;
        self.launch(l);
        Ok(l)
    }

    /// Advances the world by one step with `cmds`; returns what the step produced.
    pub fn step(&mut self, cmds: &AxisCommands) -> &StepOutput {
        let dt_us = u64::from(self.cfg.dt_us);
        let t0_us = self.time_us();
        let t1_us = t0_us + dt_us;
        let (t0_s, t1_s) = (t0_us as f64 * 1e-6, t1_us as f64 * 1e-6);
        self.out.frames.clear();
        self.out.frame_truth.clear();
        self.out.events.clear();
        self.out.events.append(&mut self.pending);
        self.trace.clear();
        self.ball_events.clear();
        self.limit_events.clear();

        // 1. The gantry.
        let pose0 = self.gantry.paddle_pose().pose;
        let mismatched = self.gantry.step(cmds, &mut self.limit_events);
        let pose1 = self.gantry.paddle_pose().pose;
        let motion = PaddleMotion::between(&pose0, &pose1, self.dt_s);
        if mismatched > 0 {
            self.out
                .events
                .push(WorldEvent::CommandMismatch(mismatched));
        }
        self.out
            .events
            .extend(self.limit_events.iter().map(|e| WorldEvent::Limit(*e)));

        // 2. The ball.
        let ball_alive = self.ball.as_ref().is_some_and(|b| b.alive());
        let mut scripted = false;
        if let Some(ball) = self.ball.as_mut().filter(|b| b.alive()) {
            let paddle = PaddleInStep {
                motion: &motion,
                shape: self.gantry.paddle_shape(),
            };
            if let Some(run) = self.replay.as_mut().filter(|r| r.scripted()) {
                match run.step(
                    t0_s,
                    t1_s,
                    &paddle,
                    ball,
                    &mut self.trace,
                    &mut self.ball_events,
                ) {
                    Some(handover) => {
                        *ball = TruthBall::new(handover, t0_s, &self.physics, &self.cfg.ball);
                    }
                    None => scripted = true,
                }
            }
        }
        if let Some(ball) = self.ball.as_mut().filter(|b| b.alive() && !scripted) {
            self.trace.push((ball.t_s(), ball.state().pos));
            let paddle = PaddleInStep {
                motion: &motion,
                shape: self.gantry.paddle_shape(),
            };
            ball.advance(
                t0_s,
                t1_s,
                Some(paddle),
                &mut self.trace,
                &mut self.ball_events,
            );
        }

        // 3. The camera.
        self.history.extend(self.trace.iter().copied());
        let keep_from = t1_s - PATH_HISTORY_US as f64 * 1e-6;
        while self.history.len() > 1 && self.history.get(1).is_some_and(|p| p.0 <= keep_from) {
            self.history.pop_front();
        }
        let history = self.history.make_contiguous();
        let end_of_life = self
            .ball_events
            .iter()
            .find(|e| e.kind.is_terminal())
            .map(|e| e.t_s);
        if let Some(occ) = self.occluders.as_mut() {
            occ.update(&self.physics.table, &self.gantry);
        }
        let occluders = self.occluders.as_ref();
        let handover_s = match self.replay.as_mut() {
            Some(run) => {
                run.deliver(t1_us, &mut self.out.frames, &mut self.out.frame_truth);
                if scripted {
                    Some(f64::INFINITY)
                } else {
                    Some(t0_s)
                }
            }
            None => None,
        };
        self.vision.step(
            t0_us,
            t1_us,
            |t| {
                if !ball_alive
                    || end_of_life.is_some_and(|te| t > te)
                    || handover_s.is_some_and(|th| t <= th)
                {
                    return None;
                }
                interpolate(history, t)
            },
            |a, b| occluders.is_none_or(|o| o.clear(a, b)),
            &mut self.out.frames,
            &mut self.out.frame_truth,
        );

        // 4. The opponent.
        let mut opponent_event = None;
        if let Some(opp) = self.opponent.as_mut() {
            for e in &self.ball_events {
                opp.observe(e);
            }
            if let Some(ball) = self.ball.as_mut().filter(|b| b.alive()) {
                match opp.act(ball.state()) {
                    Some(OpponentAction::Hit(l)) => {
                        ball.set_state(l.state);
                        opponent_event = Some(WorldEvent::OpponentHit(l));
                    }
                    Some(OpponentAction::Miss) => opponent_event = Some(WorldEvent::OpponentMiss),
                    None => {}
                }
            }
        }

        // 5. The referee.
        self.out
            .events
            .extend(self.ball_events.iter().map(|e| WorldEvent::Ball(*e)));
        let ball_state = self.ball.as_ref().filter(|b| b.alive()).map(|b| *b.state());
        self.referee.update(
            &StepView {
                t_end_s: t1_s,
                events: &self.ball_events,
                trace: &self.trace,
                ball: ball_state.as_ref(),
                paddle_pose: &pose1,
                paddle_shape: self.gantry.paddle_shape(),
            },
            &mut self.verdicts,
        );
        if let Some(e) = opponent_event {
            if matches!(e, WorldEvent::OpponentHit(_)) {
                self.referee.start(t1_s, &mut self.verdicts);
            }
            self.out.events.push(e);
        }
        for v in self.verdicts.drain(..) {
            self.records.push(v);
            self.out.events.push(WorldEvent::Verdict(v));
        }

        self.steps += 1;
        self.out.t_us = t1_us;
        self.out.now_us = t1_us + self.cfg.vision.clock_offset_us;
        self.out.joints = *self.gantry.state();
        &self.out
    }
}
