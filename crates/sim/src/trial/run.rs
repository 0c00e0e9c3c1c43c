//! One trial's loop ([`run_trial`]): the world stepping, the controller ticking, the
//! drivers turning its plan into commands; shared with the rallies.

use std::collections::VecDeque;
use std::time::Instant;

use pingpong_core::control::{Commands, ControlEvent, Controller, Phase, StrikeInfo};

use pingpong_core::drive::AxisDrivers;
use pingpong_core::estimate::Observation as CoreObservation;
use pingpong_core::motion::AxisState;
use pingpong_core::robot::AXES;

use super::record::{abandon_name, arr};
use super::{
    ControllerRecord, Incoming, OracleRecord, StrikeComparison, TrialError, TrialRecord,
    TrialSetup, reachability, trial_seed,
};
use crate::config::SimConfig;
use crate::drive::axis_commands;
use crate::gantry::AxisCommands;
use crate::launcher::Launch;
use crate::referee::{StrokeRecord, Verdict};
use crate::remote::{self, ControllerChoice, Remote};
use crate::world::{World, WorldEvent};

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
pub(super) struct Loop {
    pub(super) world: World,
    pub(super) ctrl: Controller<f64>,
    drivers: AxisDrivers<f64>,
    cmds: AxisCommands,
    frames: VecDeque<CoreObservation<f64>>,
    pub(super) stats: ControllerRecord,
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
    /// The controller across the wire, when the trial runs one (`crate::remote`): it
    /// ticks instead of `ctrl` and `drivers`, which then stay at home unused.
    remote: Option<Remote>,
    remote_phase: Phase,
}

impl Loop {
    pub(super) fn new(
        setup: &TrialSetup,
        sim: SimConfig,
        seed: u64,
        choice: &ControllerChoice,
    ) -> Result<Self, TrialError> {
        let clock_offset_us = sim.vision.clock_offset_us;
        let world = World::new(sim, seed)?;
        let ctrl = Controller::new(setup.controller).map_err(TrialError::Controller)?;
        let now = world.now_us();
        let mut ctrl = ctrl;
        let mut drivers = AxisDrivers::new(setup.drive, setup.controller.home, now)?;
        // The first tick: no frame, the axes hold home.
        let c = ctrl.tick(now, None, false);
        let out = drivers.update_from(&ctrl, &c, now, &world.joints().pos)?;
        let mut cmds = axis_commands(&out);
        let mut remote = None;
        if *choice != ControllerChoice::F64 {
            let hello = remote::hello(setup, now).map_err(TrialError::Remote)?;
            let mut r = Remote::connect(choice, &hello)
                .map_err(TrialError::Remote)?
                .ok_or(TrialError::Setup("no remote controller"))?;
            let reply = r
                .tick(now, None, &world.joints().pos)
                .map_err(TrialError::Remote)?;
            cmds = remote::axis_commands(&reply.commands);
            remote = Some(r);
        }
        Ok(Self {
            world,
            ctrl,
            drivers,
            cmds,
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
            remote,
            remote_phase: Phase::Waiting,
        })
    }

    /// The controller's phase after the last tick.
    pub(super) fn phase(&self) -> Phase {
        match self.remote {
            Some(_) => self.remote_phase,
            None => self.ctrl.phase(),
        }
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
    pub(super) fn step(&mut self, verdicts: &mut Vec<StrokeRecord>) -> Result<bool, TrialError> {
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
        if self.remote.is_some() {
            self.remote_step(now, frame.as_ref(), &measured)?;
            return Ok(opponent_missed);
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

    /// The tick of a controller across the wire: the same counts as the local tick's (no
    /// predicted covariance: the device does not send its estimator's).
    fn remote_step(
        &mut self,
        now: u64,
        frame: Option<&CoreObservation<f64>>,
        measured: &[f64; AXES],
    ) -> Result<(), TrialError> {
        let Some(r) = self.remote.as_mut() else {
            return Ok(());
        };
        let reply = r.tick(now, frame, measured).map_err(TrialError::Remote)?;
        self.stats.frames_refused += reply.frames_refused;
        self.remote_phase = reply.commands.phase.into();
        if reply.strike.is_some() {
            self.last_strike = reply.strike;
        }
        match reply.commands.event.map(ControlEvent::from) {
            Some(ControlEvent::Planned) => {
                self.stats.plans += 1;
                self.last_strike_cov = None;
            }
            Some(ControlEvent::Hit) => {
                self.stats.hits += 1;
                self.hit_strike = self.last_strike;
                self.hit_strike_cov = None;
            }
            Some(ControlEvent::Abandoned(a)) => {
                self.stats.abandons += 1;
                self.stats.abandoned.get_or_insert(abandon_name(a));
            }
            Some(ControlEvent::FrameRefused) => self.stats.frames_refused += 1,
            _ => {}
        }
        self.cmds = remote::axis_commands(&reply.commands);
        Ok(())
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

/// [`run_trial`] with the chosen controller (`crate::remote`).
pub fn run_trial_on(
    setup: &TrialSetup,
    seed: u64,
    index: u64,
    incoming: &Incoming,
    choice: &ControllerChoice,
) -> Result<TrialRecord, TrialError> {
    run_trial_with(
        setup,
        seed,
        index,
        &mut start_incoming(setup, incoming),
        &mut |_| {},
        choice,
    )
}

/// Puts `incoming` into play; returns it and the oracle's verdict.
fn start_incoming<'a>(
    setup: &'a TrialSetup,
    incoming: &'a Incoming,
) -> impl FnMut(&mut World) -> Result<(Launch, OracleRecord), TrialError> + 'a {
    move |world| {
        let launch = match incoming {
            Incoming::Real(s) => {
                let launch = Launch::real(s);
                world.launch(launch);
                launch
            }
            Incoming::Launcher => world.launch_drawn().map_err(TrialError::Launch)?,
        };
        Ok((launch, reachability(setup, world.physics(), &launch.state)))
    }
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
        &mut start_incoming(setup, incoming),
        observe,
        &ControllerChoice::F64,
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
    choice: &ControllerChoice,
) -> Result<TrialRecord, TrialError> {
    let wall = Instant::now();
    let tseed = trial_seed(seed, index);
    let mut sim = setup.sim.clone();
    sim.opponent.enabled = false;
    let mut l = Loop::new(setup, sim, tseed, choice)?;
    let (launch, oracle) = start(&mut l.world)?;
    let track_id = l.world.replay().map(|r| r.track_id.clone());
    let dt_s = setup.sim.dt_s();
    let max_steps = (setup.max_time_s / dt_s).ceil() as u64;
    let mut verdicts = Vec::with_capacity(2);
    let mut stroke: Option<StrokeRecord> = None;
    for _ in 0..max_steps {
        l.step(&mut verdicts)?;
        if l.remote.is_none() {
            observe(&l.tick_view());
        }
        if stroke.is_none() {
            stroke = verdicts.first().copied();
        }
        if stroke.is_some() && l.phase() == Phase::Waiting {
            break;
        }
    }
    l.stats.home_at_end = l.phase() == Phase::Waiting;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trial::setup::default_setup;
    use pingpong_core::control::ControllerConfig;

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
        let s = default_setup();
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
