//! The controller's state machine.

use super::config::ControllerConfig;
use super::error::ControlError;
use super::reach::{ExecutedReach, plan_refusal};
use super::refine::refine_strike;
use crate::ball::BallState;
use crate::drive::{AxisDrivers, AxisOutput, DriveError};
use crate::estimate::{Estimate, Estimator, Observation};
use crate::frames::{robot_y_to_table, table_to_robot};
use crate::math::{Real, Vec3, lit, secs_from_us, us_from_secs};
use crate::motion::AxisState;
use crate::plan::{
    PlanError, StrikeInput, StrikeTrajectory, check_strike, plan_stop, plan_strike_into,
};
use crate::predict::{
    BounceSelector, Direction, FlightPoint, Plane, PredictOptions, predict_crossing,
};
use crate::robot::AXES;
use crate::strike::{
    BounceSearch, Robot, SelectParams, Strategy, StrategyKind, StrikeEvaluation, choose_strike,
    evaluate_strike,
};

/// Frames of the estimator's window.
pub const WINDOW: usize = 16;

/// The step of the prediction that decides whether a frame keeps the plan, s (the strike
/// candidates' step, `strike::CandidateOptions`).
const KEEP_STEP_S: f64 = 0.02;
/// At most this many steps (2 s ahead): beyond, the frame re-selects.
const KEEP_MAX_STEPS: usize = 100;

/// Where the hitting cycle is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// At home, no ball (or no usable track yet).
    Waiting,
    /// A usable track, no strike planned yet (none reachable so far).
    Tracking,
    /// A strike is planned; the axes move toward it.
    Approach,
    /// After the hit: the paddle holds its velocity, then brakes.
    FollowThrough,
    /// Going home (after a strike, an abandon, or lost frames).
    Return,
    /// Emergency stop: every axis braked at full deceleration and held (latched until
    /// [`Controller::reset`]).
    EStop,
}

/// Why a ball was given up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AbandonReason {
    /// No strategy point was reachable in time within the limits on a confident
    /// prediction (the paper's case 3). The track is kept: a later feasible selection still
    /// plans a strike.
    Unreachable,
    /// The track was lost (no frame for `give_up_us`).
    LostFrames,
    /// The ball left without a strike (passed the robot or went back).
    BallGone,
}

/// Something that happened in this tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ControlEvent {
    /// The estimator produced a usable track.
    Tracking,
    /// A new plan was issued (the first for this ball, or a re-plan).
    Planned,
    /// The strike time was reached.
    Hit,
    /// The ball was given up; the axes go home.
    Abandoned(AbandonReason),
    /// The selection still refuses: the axes were sent toward the likely strike point
    /// (a pre-positioning move, no strike planned).
    Prepositioned,
    /// The axes are home at rest.
    Home,
    /// The e-stop was taken.
    EStop,
    /// A frame was refused (non-finite, out of order); the controller carried on.
    FrameRefused,
}

/// The strike being executed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrikeInfo<T: Real> {
    /// Planned time of the hit, µs (the clock of `tick`).
    pub t_hit_us: u64,
    /// Strike pose `[X, Y, Z, S, P]` (frame M).
    pub pose: [T; AXES],
    /// Paddle velocity at the hit (frame M = frame T for velocities), m/s.
    pub paddle_velocity: Vec3<T>,
    /// The predicted incoming ball at the strike point (frame T).
    pub ball: BallState<T>,
    /// The desired outgoing velocity (frame T), m/s.
    pub outgoing_velocity: Vec3<T>,
    /// The strategy that chose it.
    pub strategy: StrategyKind,
}

/// The output of one tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Commands<T: Real> {
    /// The phase after this tick.
    pub phase: Phase,
    /// Where every axis should be now: position, velocity, acceleration `[X, Y, Z, S, P]`
    /// (a sample of the active plan, within the axis limits).
    pub reference: [AxisState<T>; AXES],
    /// Increments whenever a new plan is issued: axis drivers reload
    /// [`Controller::plan`] when it changes.
    pub plan_id: u32,
    /// The strike being executed, if any.
    pub strike: Option<StrikeInfo<T>>,
    /// What happened in this tick.
    pub event: Option<ControlEvent>,
}

/// The hitting cycle (see the module docs). Generic over the scalar; `f32` on the MCU.
#[derive(Clone, Debug)]
pub struct Controller<T: Real> {
    cfg: ControllerConfig<T>,
    est: Estimator<T, WINDOW>,
    phase: Phase,
    plan: StrikeTrajectory<T>,
    plan_t0_us: u64,
    plan_id: u32,
    has_plan: bool,
    hold: [T; AXES],
    strike: Option<StrikeInfo<T>>,
    /// Tick time (µs, the clock of `tick`) at which the newest frame arrived: coasting and
    /// giving up count from the arrival, not from the frame's capture stamp, so the
    /// vision latency is not mistaken for lost frames.
    last_arrival_us: Option<u64>,
    jump_frames: u8,
    fail_frames: u8,
    /// The ball was abandoned as unreachable but is still coming: the track is kept and
    /// every frame re-selects; no pre-positioning, no second abandon.
    given_up: bool,
    /// The current pre-positioning target `[X, Y, Z]` (frame M), if one was issued.
    pre_target: Option<[T; 3]>,
    /// Refused frames since the last pre-positioning target.
    pre_frames: u8,
}

/// The point where the strike is most likely, from a prediction (see
/// [`Controller::likely_strike`]).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Likely<T: Real> {
    /// The point, frame M (clamped into the travel box).
    pos_m: [T; 3],
    /// Largest per-axis position σ of the prediction there, m (`None`: no predicted
    /// crossing, or beyond the estimator's horizon).
    sigma_m: Option<T>,
    /// `false` when no crossing was predicted and `pos_m` is the optimal region's centre.
    predicted: bool,
}

impl<T: Real> Controller<T> {
    /// A controller at rest at home.
    pub fn new(cfg: ControllerConfig<T>) -> Result<Self, ControlError> {
        cfg.validate()?;
        let est = Estimator::new(cfg.estimator, cfg.model)?;
        Ok(Self {
            cfg,
            est,
            phase: Phase::Waiting,
            plan: StrikeTrajectory::default(),
            plan_t0_us: 0,
            plan_id: 0,
            has_plan: false,
            hold: cfg.home,
            strike: None,
            last_arrival_us: None,
            jump_frames: 0,
            fail_frames: 0,
            given_up: false,
            pre_target: None,
            pre_frames: 0,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &ControllerConfig<T> {
        &self.cfg
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The active plan (meaningful while [`Commands::plan_id`] is not 0) and the tick time
    /// (µs) its time 0 corresponds to.
    pub fn plan(&self) -> (&StrikeTrajectory<T>, u64) {
        (&self.plan, self.plan_t0_us)
    }

    /// The estimator.
    pub fn estimator(&self) -> &Estimator<T, WINDOW> {
        &self.est
    }

    /// Switches the strike strategy (takes effect at the next selection).
    pub fn set_strategy(&mut self, strategy: Strategy<T>) {
        self.cfg.strategy = strategy;
    }

    /// Releases a latched e-stop and forgets the ball; the axes must be at rest at the
    /// reference the e-stop left them (they are: it brakes to rest and holds).
    pub fn reset(&mut self, now_us: u64) {
        let rest = self.reference(now_us).map(|s| s.pos);
        self.hold = rest;
        self.has_plan = false;
        self.phase = Phase::Waiting;
        self.strike = None;
        self.forget_ball();
    }

    /// Drops the track: the estimator, the failure counts, the pre-positioning target.
    fn forget_ball(&mut self) {
        self.est.reset();
        self.last_arrival_us = None;
        self.jump_frames = 0;
        self.fail_frames = 0;
        self.given_up = false;
        self.pre_target = None;
        self.pre_frames = 0;
    }

    /// Where every axis should be at `now_us`.
    pub fn reference(&self, now_us: u64) -> [AxisState<T>; AXES] {
        if self.has_plan {
            self.plan.at_time(self.plan_time(now_us))
        } else {
            self.hold.map(|pos| AxisState {
                pos,
                vel: T::zero(),
                acc: T::zero(),
            })
        }
    }

    fn plan_time(&self, now_us: u64) -> T {
        // The difference is small (a plan lasts seconds), so f32 keeps µs resolution.
        secs_from_us(now_us.saturating_sub(self.plan_t0_us))
    }

    fn commands(&self, now_us: u64, event: Option<ControlEvent>) -> Commands<T> {
        Commands {
            phase: self.phase,
            reference: self.reference(now_us),
            plan_id: self.plan_id,
            strike: self.strike,
            event,
        }
    }

    fn issue(&mut self, plan: StrikeTrajectory<T>, now_us: u64) {
        self.plan = plan;
        self.issued(now_us);
    }

    /// `self.plan`, written in place, is the new plan from `now_us`.
    fn issued(&mut self, now_us: u64) {
        self.plan_t0_us = now_us;
        self.has_plan = true;
        self.plan_id = self.plan_id.wrapping_add(1).max(1);
    }

    /// Brakes and goes home (or only brakes, for the e-stop). The planner refuses only a
    /// state that cannot stop within the travel, which a planned reference never is; if it
    /// still did, the last plan keeps running (it stays within the limits by construction).
    fn stop(&mut self, now_us: u64, go_home: bool) {
        let current = self.reference(now_us);
        let home = go_home.then_some(self.cfg.home);
        if let Ok(p) = plan_stop(&current, home, &self.cfg.limits) {
            self.issue(p, now_us);
        }
        self.strike = None;
    }

    /// One controller step at time `now_us` with the newest stereo frame, if one arrived
    /// since the last tick, and the e-stop input.
    pub fn tick(&mut self, now_us: u64, frame: Option<Observation<T>>, estop: bool) -> Commands<T> {
        if estop && self.phase != Phase::EStop {
            self.stop(now_us, false);
            self.phase = Phase::EStop;
            return self.commands(now_us, Some(ControlEvent::EStop));
        }
        if self.phase == Phase::EStop {
            return self.commands(now_us, None);
        }
        let mut event = None;
        let mut fresh = false;
        if let Some(obs) = frame {
            match self.est.update(obs) {
                Ok(_) => {
                    self.last_arrival_us = Some(now_us);
                    fresh = true;
                }
                Err(_) => event = Some(ControlEvent::FrameRefused),
            }
        }
        let t = self.plan_time(now_us);
        let ev = match self.phase {
            Phase::Waiting | Phase::Tracking | Phase::Approach => self.before_hit(now_us, t, fresh),
            Phase::FollowThrough => {
                if t >= self.plan.t_stopped_s() {
                    self.phase = Phase::Return;
                }
                None
            }
            Phase::Return => {
                // After an unreachable abandon the ball is still watched: a feasible
                // selection plans a strike from wherever the return is.
                let ev = if self.given_up {
                    self.before_hit(now_us, t, fresh)
                } else {
                    None
                };
                if self.phase == Phase::Return {
                    ev.or(self.returning(now_us, t))
                } else {
                    ev
                }
            }
            Phase::EStop => None,
        };
        self.commands(now_us, ev.or(event))
    }

    fn returning(&mut self, now_us: u64, t: T) -> Option<ControlEvent> {
        if self.has_plan && t < self.plan.duration_s() {
            return None;
        }
        self.hold = self.reference(now_us).map(|s| s.pos);
        self.has_plan = false;
        self.phase = Phase::Waiting;
        self.strike = None;
        // Home after a strike or a lost ball: the next frames are a new flight. Home after
        // an unreachable abandon: the ball is still coming, its track (and bounce) is kept.
        if !self.given_up {
            self.forget_ball();
        }
        Some(ControlEvent::Home)
    }

    fn lost_for_us(&self, now_us: u64) -> Option<u64> {
        self.last_arrival_us.map(|t| now_us.saturating_sub(t))
    }

    /// Gives the ball up and sends the axes home. `Unreachable` keeps the track (the ball is
    /// still coming: its seen bounce must survive, and a later feasible selection still
    /// plans); the other reasons drop it. A ball already given up is dropped silently.
    fn abandon(&mut self, now_us: u64, why: AbandonReason) -> Option<ControlEvent> {
        let event = (!self.given_up).then_some(ControlEvent::Abandoned(why));
        if why == AbandonReason::Unreachable {
            self.given_up = true;
            self.fail_frames = 0;
            self.jump_frames = 0;
            self.pre_target = None;
            self.pre_frames = 0;
        } else {
            self.forget_ball();
        }
        match self.phase {
            // Already going home.
            Phase::Return => {}
            // Moving (a strike or a pre-positioning plan): brake and go home.
            Phase::Approach | Phase::Tracking if self.has_plan => {
                self.stop(now_us, true);
                self.phase = Phase::Return;
            }
            _ => self.phase = Phase::Waiting,
        }
        event
    }

    fn before_hit(&mut self, now_us: u64, t: T, fresh: bool) -> Option<ControlEvent> {
        // The strike time reached: follow through on the committed plan.
        if self.phase == Phase::Approach && t >= self.plan.t_hit_s() {
            self.phase = Phase::FollowThrough;
            return Some(ControlEvent::Hit);
        }
        // Lost frames: coast on the plan, then give up.
        let lost = self.lost_for_us(now_us).unwrap_or(0);
        if (self.phase != Phase::Waiting || self.given_up) && lost >= self.cfg.give_up_us {
            return self.abandon(now_us, AbandonReason::LostFrames);
        }
        if !fresh || lost >= self.cfg.coast_us {
            return None;
        }
        let quality = self.est.quality();
        if !quality.usable() {
            return None;
        }
        // Committed: no more re-planning close to the hit.
        if self.phase == Phase::Approach && self.plan.t_hit_s() - t < self.cfg.commit_s {
            return None;
        }
        let Ok(now) = self.est.predict(now_us) else {
            return None;
        };
        let ball = now.state;
        // A ball moving away from the robot (returned, or never coming) or past its end is
        // gone; one that was never tracked is only forgotten.
        if ball.vel.y >= T::zero() || self.ball_passed(&ball) {
            if self.phase == Phase::Waiting && !self.given_up {
                self.forget_ball();
                return None;
            }
            return self.abandon(now_us, AbandonReason::BallGone);
        }
        if self.keeps_plan(now_us, &now) {
            return None;
        }
        let mut event = None;
        if self.phase == Phase::Waiting && !self.given_up {
            self.phase = Phase::Tracking;
            event = Some(ControlEvent::Tracking);
        }
        let (select, robot) = self.selection_inputs(self.reference(now_us));
        let reach = ExecutedReach::new(&self.cfg);
        let choice = choose_strike(
            &self.cfg.strategy,
            &ball,
            T::zero(),
            self.est.model(),
            &robot,
            &self.cfg.target,
            &select,
            &reach,
        );
        let planned = choice.and_then(|(kind, s)| {
            // The reach check refined the strike it accepted last (the selected one) and
            // checked this very request with the planner.
            let (refined, checked) = match reach.refined(&s) {
                Some(r) => (r, true),
                None => (refine_strike(&self.cfg, &s)?, false),
            };
            let (pose, v) = (refined.pose, refined.paddle.velocity);
            let input = StrikeInput::new(
                robot.current,
                pose,
                [v.x, v.y, v.z, T::zero(), T::zero()],
                s.time_left_s,
            )
            .with_home(self.cfg.home)
            .with_follow_through_s(self.cfg.follow_through_s);
            if !checked {
                check_strike(&input, &self.cfg.limits).map_err(plan_refusal)?;
            }
            Ok((input, s, kind, refined))
        });
        match planned {
            Ok((input, s, kind, refined)) => {
                self.fail_frames = 0;
                let t_hit_us = now_us.saturating_add(us_from_secs(s.time_left_s));
                // Hysteresis: a refinement (close in time) replaces the strike at once; a
                // jump must persist for `reselect_frames` frames.
                if let Some(cur) = self.strike {
                    let jump: T = secs_from_us(t_hit_us.abs_diff(cur.t_hit_us));
                    if jump > self.cfg.hysteresis_s {
                        self.jump_frames = self.jump_frames.saturating_add(1);
                        if self.jump_frames < self.cfg.reselect_frames {
                            return event;
                        }
                    }
                }
                self.jump_frames = 0;
                self.given_up = false;
                self.pre_target = None;
                self.pre_frames = 0;
                // Planned in place (no trajectory on the stack). `check_strike` accepted
                // this request, so the planner cannot refuse it; if it still did (its plan
                // cleared), brake from the reference and go home.
                if plan_strike_into(&input, &self.cfg.limits, &mut self.plan).is_err() {
                    if let Ok(p) = plan_stop(&robot.current, Some(self.cfg.home), &self.cfg.limits)
                    {
                        self.issue(p, now_us);
                    }
                    self.strike = None;
                    self.phase = Phase::Return;
                    return event;
                }
                self.issued(now_us);
                self.strike = Some(StrikeInfo {
                    t_hit_us,
                    pose: refined.pose,
                    paddle_velocity: refined.paddle.velocity,
                    ball: s.ball,
                    outgoing_velocity: refined.outgoing_velocity,
                    strategy: kind,
                });
                self.phase = Phase::Approach;
                Some(ControlEvent::Planned)
            }
            Err(_) => {
                // With a strike planned, keep it: the plan was feasible when it was made and
                // stays within the limits. The selection checks its candidates from the
                // current state (bound and planner), but a noisy prediction still refuses
                // frames in the approach (no bounce seen yet, a point leaving the box, a
                // new strike time the moving axes cannot make); dropping the plan then
                // costs 848 → 342 fuzzy returns of 859 reachable (`docs/control.md`).
                // Given up already: keep watching (the axes go or stay home).
                if self.phase == Phase::Approach || self.given_up {
                    return event;
                }
                if self.est.own_half_bounce_seen() && self.below_reach(&ball) {
                    return self.abandon(now_us, AbandonReason::BallGone).or(event);
                }
                self.refused(now_us, &now, robot.current).or(event)
            }
        }
    }

    /// A refused selection while tracking: abandon on a confident prediction (after
    /// `abandon_frames` in a row, once the robot-half bounce was seen), else pre-position.
    fn refused(
        &mut self,
        now_us: u64,
        now: &Estimate<T>,
        current: [AxisState<T>; AXES],
    ) -> Option<ControlEvent> {
        let likely = self.likely_strike(now_us, now);
        let confident = likely
            .sigma_m
            .is_some_and(|s| self.cfg.confidence_sigmas * s <= self.cfg.paddle_radius_m);
        if confident {
            self.fail_frames = self.fail_frames.saturating_add(1);
        } else {
            self.fail_frames = 0;
        }
        if confident
            && self.fail_frames >= self.cfg.abandon_frames
            && self.est.own_half_bounce_seen()
        {
            return self.abandon(now_us, AbandonReason::Unreachable);
        }
        // Without a predicted crossing, keep the current target (a prediction flickering
        // between "no crossing" and a crossing must not swing the axes to the centre).
        if !likely.predicted && self.pre_target.is_some() {
            return None;
        }
        self.preposition(now_us, likely.pos_m, current)
    }

    /// Moves the axes toward `target` (frame M, inside the travel) at rest, at most every
    /// `preposition_frames` refused frames and only when it moved by more than
    /// `preposition_hysteresis_m`: the time-optimal move within the limits
    /// ([`plan_strike`] to the target at rest, home there, at its earliest feasible time),
    /// the wrist at home's angles. `None` when nothing was issued.
    fn preposition(
        &mut self,
        now_us: u64,
        target: [T; 3],
        current: [AxisState<T>; AXES],
    ) -> Option<ControlEvent> {
        self.pre_frames = self.pre_frames.saturating_add(1);
        if let Some(cur) = self.pre_target {
            if self.pre_frames < self.cfg.preposition_frames {
                return None;
            }
            let d2 = cur
                .iter()
                .zip(target.iter())
                .fold(T::zero(), |a, (c, n)| a + (*c - *n) * (*c - *n));
            if d2 <= self.cfg.preposition_hysteresis_m * self.cfg.preposition_hysteresis_m {
                return None;
            }
        }
        let [x, y, z] = target;
        let [_, _, _, s, p] = self.cfg.home;
        let pose = [x, y, z, s, p];
        let input = StrikeInput::new(current, pose, [T::zero(); AXES], lit(1e-3))
            .with_home(pose)
            .with_follow_through_s(T::zero());
        // Planned in place: on a refusal `self.plan` is left as it was.
        let lim = self.cfg.limits;
        let planned = match plan_strike_into(&input, &lim, &mut self.plan) {
            Err(PlanError::TimeInfeasible {
                earliest_t_hit_s, ..
            }) => {
                let t = lit::<T>(earliest_t_hit_s);
                plan_strike_into(&input.with_t_hit_s(t), &lim, &mut self.plan)
                    .or_else(|_| {
                        let later = input.with_t_hit_s(t * lit(1.001) + lit(1e-4));
                        plan_strike_into(&later, &lim, &mut self.plan)
                    })
                    .or_else(|_| plan_stop(&current, Some(pose), &lim).map(|p| self.plan = p))
            }
            other => other,
        };
        planned.ok()?;
        self.issued(now_us);
        self.pre_target = Some(target);
        self.pre_frames = 0;
        Some(ControlEvent::Prepositioned)
    }

    /// Where the strike is most likely, from the prediction `now` (at `now_us`): the
    /// predicted crossing of the strategy's strike plane on the post-bounce path — z =
    /// `z_m` rising (fixed height), the bottom of the optimal region rising (fuzzy, margin), the
    /// plane Y_M = `y_m` coming toward the robot (virtual plane); once the robot-half
    /// bounce was seen, the next crossing either way — clamped into the travel box, with
    /// the estimator's largest position σ predicted to that time. Without a crossing (or
    /// a prediction beyond the estimator's horizon): the optimal region's centre, no σ.
    fn likely_strike(&self, now_us: u64, now: &Estimate<T>) -> Likely<T> {
        let region = &self.cfg.select.region;
        let half = lit::<T>(0.5);
        let mut centre = (region.pos_min_m + region.pos_max_m) * half;
        let seen = self.est.own_half_bounce_seen();
        let after = (!seen).then_some(BounceSelector::OwnHalf);
        let plane = match self.cfg.strategy {
            Strategy::FixedHeight { z_m } => {
                centre.z = z_m;
                Plane::Height {
                    z_m,
                    direction: Direction::Rising,
                    after,
                }
            }
            Strategy::Fuzzy(_) | Strategy::Margin(_) => Plane::Height {
                z_m: region.pos_min_m.z,
                direction: Direction::Rising,
                after,
            },
            Strategy::VirtualPlane { y_m } => {
                centre.y = y_m;
                let y_t = robot_y_to_table(y_m);
                Plane::Y {
                    y_m: y_t,
                    direction: Direction::Falling,
                    after,
                }
            }
        };
        let plane = if seen {
            plane.with_direction(match plane {
                Plane::Height { .. } => Direction::Either,
                Plane::Y { .. } => Direction::Falling,
            })
        } else {
            plane
        };
        let opts = PredictOptions::default()
            .with_dt_s(lit(0.01))
            .with_max_steps(150)
            .with_contact_left_s(now.contact_left_s)
            .with_time_tol_s(lit(1e-4));
        let clamp = |p: Vec3<T>| {
            let [x, y, z, ..] = &self.cfg.limits.axes;
            [
                p.x.max(x.min).min(x.max),
                p.y.max(y.min).min(y.max),
                p.z.max(z.min).min(z.max),
            ]
        };
        let crossing = predict_crossing(&now.state, T::zero(), self.est.model(), plane, opts);
        let Ok(Some(c)) = crossing else {
            return Likely {
                pos_m: clamp(centre),
                sigma_m: None,
                predicted: false,
            };
        };
        let t_us = now_us.saturating_add(us_from_secs(c.dt_s));
        Likely {
            pos_m: clamp(table_to_robot(&c.state.pos)),
            sigma_m: self.est.predict(t_us).ok().map(|e| e.pos_sigma_m),
            predicted: true,
        }
    }

    /// `true` in an approach when the new estimate, predicted to the planned strike time, is
    /// within `keep_pos_m` and `keep_vel_mps` of the planned ball: the plan stands without a
    /// re-selection (the paddle meets the ball as planned within that tolerance).
    /// The state alone is predicted (the model's rollout in steps of `KEEP_STEP_S`, a table
    /// touch bounced inside its step, the last step to the strike time), not its covariance.
    fn keeps_plan(&self, now_us: u64, now: &Estimate<T>) -> bool {
        let Some(cur) = self.strike.filter(|_| self.phase == Phase::Approach) else {
            return false;
        };
        if !(self.cfg.keep_pos_m > T::zero() && self.cfg.keep_vel_mps > T::zero()) {
            return false;
        }
        let left: T = secs_from_us(cur.t_hit_us.saturating_sub(now_us));
        let step = lit::<T>(KEEP_STEP_S);
        let mut at = FlightPoint {
            t_s: T::zero(),
            state: now.state,
            dwell_left_s: now.contact_left_s,
        };
        for _ in 0..KEEP_MAX_STEPS {
            let h = (left - at.t_s).min(step);
            if h <= T::zero() {
                break;
            }
            at = at.advance(h, self.est.model());
        }
        at.t_s >= left
            && (at.state.pos - cur.ball.pos).norm() <= self.cfg.keep_pos_m
            && (at.state.vel - cur.ball.vel).norm() <= self.cfg.keep_vel_mps
    }

    /// `true` when the ball, after its robot-half bounce, is falling below the lowest
    /// strike height (the Z travel's bottom): no strategy can reach it any more.
    fn below_reach(&self, ball: &BallState<T>) -> bool {
        ball.vel.z < T::zero() && ball.pos.z < self.cfg.limits.z().min
    }

    /// The selection's parameters and robot for a selection from the reference `current`:
    /// the bounce search follows the estimator (behind once the robot-half bounce was seen).
    fn selection_inputs(&self, current: [AxisState<T>; AXES]) -> (SelectParams<T>, Robot<T>) {
        let mut select = self.cfg.select;
        select.candidates.bounce = if self.est.own_half_bounce_seen() {
            BounceSearch::Behind
        } else {
            BounceSearch::Ahead
        };
        let robot = Robot {
            limits: self.cfg.limits,
            current,
            home: self.cfg.home,
        };
        (select, robot)
    }

    /// The strike selection that [`tick`](Self::tick) runs, with every candidate and its
    /// criteria ([`evaluate_strike`], which [`select_strike`] wraps): the estimator's
    /// prediction at `now_us`, the robot at the reference `current`, the configured strategy,
    /// model and target, strike times relative to `now_us` (s). Called after a tick that
    /// planned at `now_us` with the reference of before that tick, it gives the tables of the
    /// strike that was planned (for records and plots; the controller does not use it).
    pub fn evaluate_selection(
        &self,
        now_us: u64,
        current: [AxisState<T>; AXES],
    ) -> Result<StrikeEvaluation<T>, ControlError> {
        let now = self.est.predict(now_us)?;
        let (select, robot) = self.selection_inputs(current);
        Ok(evaluate_strike(
            &self.cfg.strategy,
            &now.state,
            T::zero(),
            self.est.model(),
            &robot,
            &self.cfg.target,
            &select,
            &ExecutedReach::new(&self.cfg),
        )?)
    }

    /// `true` once the ball is past the robot's end of the table (frame T).
    fn ball_passed(&self, ball: &BallState<T>) -> bool {
        ball.pos.y < -self.cfg.model.table.half_length_m - lit::<T>(0.3)
    }
}

impl<T: Real> AxisDrivers<T> {
    /// [`AxisDrivers::update`] with the controller's plan and plan id (the drive stage is
    /// below `control`: this is the one place that joins them).
    pub fn update_from(
        &mut self,
        controller: &Controller<T>,
        commands: &Commands<T>,
        now_us: u64,
        measured: &[T; AXES],
    ) -> Result<[AxisOutput<T>; AXES], DriveError> {
        let (plan, t0) = controller.plan();
        self.update(commands.plan_id, plan, t0, now_us, measured)
    }
}

#[cfg(test)]
#[path = "controller_tests.rs"]
mod tests;
