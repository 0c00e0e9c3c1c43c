//! Axis drivers: from the controller's plan to what each axis's hardware takes every tick —
//! the absolute step count of a stepper axis, the velocity command of a servo axis.
//!
//! [`AxisDrivers::update`] runs once per controller tick, after [`Controller::tick`]:
//! - when [`Commands::plan_id`] changed, it copies the new plan ([`Controller::plan`]). A new
//!   plan starts at the reference the old one had at that tick (the controller plans from
//!   its own reference), so position, velocity and the step count carry on continuously;
//! - **stepper axis**: it generates the steps of the window from the end of the previous
//!   window to the end of the coming tick (`now + period`) with the pulse stage's
//!   [`StepGenerator`] over the plan clipped to the window, and returns the absolute motor
//!   count after them (the count the axis must have at the end of the coming tick). The
//!   generator's convention — the count is the planned position in steps rounded to the
//!   nearest integer — makes the count at a window's end equal to the start count of the
//!   next window, across plan changes too. The window's step events are handed to a sink
//!   ([`AxisDrivers::update_with`]) with absolute timer ticks, for a step queue;
//! - **servo axis**: [`ServoAxis`] gives the velocity command of the coming tick from the
//!   plan and the measured position — feed-forward plus a bounded proportional correction —
//!   with the feed-forward taken `lead_s` ahead: a velocity-mode drive that applies a
//!   command after a transport delay `d` and follows it with a first-order lag `τ` tracks
//!   the plan when it is commanded the plan's velocity at `t + d + τ`. The correction is
//!   still closed on the plan's position *now* (the measurement is shifted by the lead's
//!   displacement before [`ServoAxis::update`]).
//!
//! Why a generator per window: [`StepGenerator`] borrows the trajectory it runs over, and a
//! driver that owns its plan copy cannot hold a generator borrowing it across ticks. A window
//! is one tick long and holds at most [`STRIKE_PIECES`] + 1 clipped pieces, so building the
//! generator costs little more than the steps it emits. Across a window boundary the
//! generator's own spacing checks do not see the previous window's last step: the driver
//! checks that spacing itself and, in the rare case of a reversal straddling the boundary
//! closer than the driver's set-up time, delays the step to the earliest allowed tick
//! (counted in [`DriveStats::delayed_steps`]).
//!
//! `no_std`, no allocation, no panics; generic over [`Real`].

use super::controller::{Commands, Controller};
use crate::math::{Real, lit, to_f64};
use crate::motion::{AxisState, AxisTrajectory, Piece};
use crate::plan::{AXES, Axis, STRIKE_PIECES, StrikeTrajectory};
use crate::pulse::{
    AxisScaling, PulseError, ServoAxis, ServoCommand, ServoConfig, StepEvent, StepGenerator,
    StepperConfig,
};

/// Why a driver configuration or an update was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum DriveError {
    /// The named configuration value is invalid.
    Config(&'static str),
    /// The pulse stage refused a configuration or a window's motion.
    Pulse(PulseError),
    /// The tick time went backwards.
    TimeReversed,
}

impl core::fmt::Display for DriveError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            DriveError::Config(n) => write!(f, "invalid drive configuration: {n}"),
            DriveError::Pulse(e) => write!(f, "pulse stage: {e}"),
            DriveError::TimeReversed => write!(f, "the tick time went backwards"),
        }
    }
}

impl core::error::Error for DriveError {}

impl From<PulseError> for DriveError {
    fn from(e: PulseError) -> Self {
        DriveError::Pulse(e)
    }
}

/// A stepper axis: its steps per unit and the driver's timing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepperAxisConfig<T: Real> {
    /// Axis units → motor steps (microsteps, gear, direction).
    pub scaling: AxisScaling<T>,
    /// Timer tick and driver timing; `tick_hz` must be a whole multiple of 1 MHz (the
    /// controller's clock is in µs).
    pub timing: StepperConfig,
}

/// A servo axis in velocity mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoAxisConfig<T: Real> {
    /// Gain, clamps and limits of the velocity command; its `rate_hz` must be the tick rate.
    pub servo: ServoConfig<T>,
    /// How far ahead of the tick the feed-forward samples the plan, s: the drive's command
    /// delay plus its velocity-loop time constant (0: plain feed-forward).
    pub lead_s: T,
}

/// How one axis is driven.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AxisDriveConfig<T: Real> {
    /// Step/direction pulses, open loop.
    Stepper(StepperAxisConfig<T>),
    /// Velocity commands closed on the measured position.
    Servo(ServoAxisConfig<T>),
}

/// The drivers of the five axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveConfig<T: Real> {
    /// `[X, Y, Z, S, P]`.
    pub axes: [AxisDriveConfig<T>; AXES],
    /// The controller's tick, µs (1000: 1 kHz).
    pub period_us: u32,
}

impl<T: Real> DriveConfig<T> {
    /// Checks every axis and the tick.
    pub fn validate(&self) -> Result<(), DriveError> {
        if self.period_us == 0 {
            return Err(DriveError::Config("period_us must be >= 1"));
        }
        for a in &self.axes {
            match a {
                AxisDriveConfig::Stepper(s) => {
                    s.scaling.validate()?;
                    s.timing.validate()?;
                    if s.timing.tick_hz % 1_000_000 != 0 {
                        return Err(DriveError::Config(
                            "stepper tick_hz must be a whole multiple of 1 MHz",
                        ));
                    }
                }
                AxisDriveConfig::Servo(s) => {
                    s.servo.validate()?;
                    let rate_period = 1_000_000u64.checked_div(u64::from(s.servo.rate_hz));
                    if rate_period != Some(u64::from(self.period_us))
                        || 1_000_000 % s.servo.rate_hz != 0
                    {
                        return Err(DriveError::Config(
                            "servo rate_hz must be the tick rate (1e6 / period_us)",
                        ));
                    }
                    if !(s.lead_s.is_finite() && s.lead_s >= T::zero() && s.lead_s <= T::one()) {
                        return Err(DriveError::Config("servo lead_s must be in [0, 1] s"));
                    }
                }
            }
        }
        Ok(())
    }
}

/// What one axis must do in the coming tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AxisOutput<T: Real> {
    /// A stepper's absolute motor count at the end of the coming tick.
    Steps(i64),
    /// A servo's velocity command for the coming tick.
    Velocity(ServoCommand<T>),
}

impl<T: Real> AxisOutput<T> {
    /// The step count, for a stepper.
    pub fn steps(&self) -> Option<i64> {
        match self {
            AxisOutput::Steps(n) => Some(*n),
            AxisOutput::Velocity(_) => None,
        }
    }

    /// The commanded velocity (axis units/s), for a servo.
    pub fn velocity(&self) -> Option<T> {
        match self {
            AxisOutput::Steps(_) => None,
            AxisOutput::Velocity(c) => Some(c.velocity),
        }
    }
}

/// Counters of the drivers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct DriveStats {
    /// Plans loaded (plan id changes seen).
    pub plans_loaded: u32,
    /// Stepper windows generated.
    pub windows: u64,
    /// Steps emitted, all stepper axes.
    pub steps: u64,
    /// Steps delayed at a window boundary to keep the driver's spacing (see the module docs).
    pub delayed_steps: u64,
    /// Steps by which a window's start count differed from the count so far (0 by the
    /// generator's convention; a non-zero value would be a discontinuous plan).
    pub resync_steps: u64,
    /// Servo commands that met a limit (correction clamp, velocity or acceleration limit).
    pub servo_saturated: u64,
    /// Servo commands clamped at the velocity limit.
    pub servo_velocity_limited: u64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct StepperState<T: Real> {
    cfg: StepperAxisConfig<T>,
    ticks_per_us: u64,
    count: i64,
    /// End of the last generated window, µs.
    window_end_us: u64,
    /// The last emitted step (absolute tick).
    last: Option<StepEvent>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct ServoState<T: Real> {
    axis: ServoAxis<T>,
    lead_s: T,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Driver<T: Real> {
    Stepper(StepperState<T>),
    Servo(ServoState<T>),
}

/// The five axis drivers and their copy of the active plan.
#[derive(Clone, Debug)]
pub struct AxisDrivers<T: Real> {
    cfg: DriveConfig<T>,
    plan: StrikeTrajectory<T>,
    plan_t0_us: u64,
    plan_id: u32,
    hold: [T; AXES],
    last_now_us: Option<u64>,
    drivers: [Driver<T>; AXES],
    stats: DriveStats,
}

impl<T: Real> AxisDrivers<T> {
    /// Drivers for axes at rest at `start` (`[X, Y, Z, S, P]`, frame M) at `now_us`: the
    /// stepper counts start at the counts nearest to `start`, every servo's last command
    /// is 0. Until the first plan (plan id 0) every axis holds `start`.
    pub fn new(cfg: DriveConfig<T>, start: [T; AXES], now_us: u64) -> Result<Self, DriveError> {
        cfg.validate()?;
        if start.iter().any(|x| !x.is_finite()) {
            return Err(DriveError::Config("start position is not finite"));
        }
        let mut drivers = [Driver::Stepper(StepperState {
            cfg: StepperAxisConfig {
                scaling: AxisScaling::from_steps_per_unit(T::one()),
                timing: StepperConfig::default(),
            },
            ticks_per_us: 1,
            count: 0,
            window_end_us: now_us,
            last: None,
        }); AXES];
        for ((d, a), x) in drivers.iter_mut().zip(cfg.axes.iter()).zip(start.iter()) {
            *d = match a {
                AxisDriveConfig::Stepper(s) => Driver::Stepper(StepperState {
                    cfg: *s,
                    ticks_per_us: u64::from(s.timing.tick_hz / 1_000_000),
                    count: nearest_count(s.scaling.to_steps(*x))?,
                    window_end_us: now_us,
                    last: None,
                }),
                AxisDriveConfig::Servo(s) => Driver::Servo(ServoState {
                    axis: ServoAxis::new(s.servo)?,
                    lead_s: s.lead_s,
                }),
            };
        }
        Ok(Self {
            cfg,
            plan: StrikeTrajectory::default(),
            plan_t0_us: now_us,
            plan_id: 0,
            hold: start,
            last_now_us: None,
            drivers,
            stats: DriveStats::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &DriveConfig<T> {
        &self.cfg
    }

    /// The counters so far.
    pub fn stats(&self) -> DriveStats {
        self.stats
    }

    /// The plan id the drivers follow (0: none yet, holding the start position).
    pub fn plan_id(&self) -> u32 {
        self.plan_id
    }

    /// A stepper axis's motor count after the steps emitted so far; `None` for a servo.
    pub fn steps(&self, axis: Axis) -> Option<i64> {
        match self.drivers.get(axis.index()) {
            Some(Driver::Stepper(s)) => Some(s.count),
            _ => None,
        }
    }

    /// Where the followed plan (or the hold) puts every axis at `now_us`.
    pub fn reference(&self, now_us: u64) -> [AxisState<T>; AXES] {
        if self.plan_id == 0 {
            return self.hold.map(|pos| AxisState {
                pos,
                vel: T::zero(),
                acc: T::zero(),
            });
        }
        self.plan.at_time(plan_time(now_us, self.plan_t0_us))
    }

    /// [`Self::update`] with the controller's plan.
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

    /// One tick at `now_us`: loads `plan` (time 0 at tick `plan_t0_us`) when `plan_id`
    /// differs from the one followed, then returns every axis's output for the coming tick
    /// `[now_us, now_us + period]`. `measured` is the measured position of every axis (only
    /// the servo axes use it).
    pub fn update(
        &mut self,
        plan_id: u32,
        plan: &StrikeTrajectory<T>,
        plan_t0_us: u64,
        now_us: u64,
        measured: &[T; AXES],
    ) -> Result<[AxisOutput<T>; AXES], DriveError> {
        self.update_with(plan_id, plan, plan_t0_us, now_us, measured, &mut |_, _| {})
    }

    /// [`Self::update`], handing every emitted step to `on_step` (axis, event with its
    /// absolute timer tick: µs × `tick_hz` / 1 MHz), in time order per axis.
    pub fn update_with<F: FnMut(Axis, StepEvent)>(
        &mut self,
        plan_id: u32,
        plan: &StrikeTrajectory<T>,
        plan_t0_us: u64,
        now_us: u64,
        measured: &[T; AXES],
        on_step: &mut F,
    ) -> Result<[AxisOutput<T>; AXES], DriveError> {
        if self.last_now_us.is_some_and(|t| now_us < t) {
            return Err(DriveError::TimeReversed);
        }
        self.last_now_us = Some(now_us);
        if plan_id != self.plan_id {
            self.plan = *plan;
            self.plan_t0_us = plan_t0_us;
            self.plan_id = plan_id;
            self.stats.plans_loaded = self.stats.plans_loaded.saturating_add(1);
        }
        let window_end_us = now_us.saturating_add(u64::from(self.cfg.period_us));
        let period_s = lit::<T>(f64::from(self.cfg.period_us) * 1e-6);
        let mut out = [AxisOutput::Steps(0); AXES];
        for (i, (o, d)) in out.iter_mut().zip(self.drivers.iter_mut()).enumerate() {
            let axis = Axis::ALL.get(i).copied().unwrap_or(Axis::X);
            let traj = self.plan.axis(axis);
            let following = self.plan_id != 0;
            let hold = self.hold.get(i).copied().unwrap_or(T::zero());
            *o = match d {
                Driver::Stepper(s) => {
                    let mut sink = |ev: StepEvent| on_step(axis, ev);
                    if following {
                        stepper_window(
                            s,
                            traj,
                            self.plan_t0_us,
                            window_end_us,
                            &mut self.stats,
                            &mut sink,
                        )?;
                    } else {
                        s.window_end_us = s.window_end_us.max(window_end_us);
                    }
                    AxisOutput::Steps(s.count)
                }
                Driver::Servo(s) => {
                    let m = measured.get(i).copied().unwrap_or(T::zero());
                    let t = plan_time(now_us, self.plan_t0_us);
                    let cmd = if following {
                        let now = traj.at_time(t).pos;
                        let lead = traj.at_time(t + s.lead_s).pos;
                        let next = traj.at_time(t + s.lead_s + period_s).pos;
                        // err = lead − (m + lead − now) = now − m: the correction closes on
                        // the plan's position now, the feed-forward is the lead's.
                        s.axis.update(t, lead, next, m + (lead - now))
                    } else {
                        s.axis.update(t, hold, hold, m)
                    };
                    if cmd.saturation.any() {
                        self.stats.servo_saturated += 1;
                    }
                    if cmd.saturation.velocity {
                        self.stats.servo_velocity_limited += 1;
                    }
                    AxisOutput::Velocity(cmd)
                }
            };
        }
        Ok(out)
    }
}

/// Plan time (s) of tick time `now_us` for a plan whose time 0 is `t0_us` (negative before
/// it); computed as the controller does, so that both sample the same instants.
fn plan_time<T: Real>(now_us: u64, t0_us: u64) -> T {
    let us = if now_us >= t0_us {
        (now_us - t0_us) as f64
    } else {
        -((t0_us - now_us) as f64)
    };
    lit::<T>(us * 1e-6)
}

/// `round(x)` as a count, refusing values beyond ±2⁵².
fn nearest_count<T: Real>(x: T) -> Result<i64, DriveError> {
    let v = to_f64(x);
    if !(v.is_finite() && v.abs() < 4.5e15) {
        return Err(DriveError::Config("start position beyond the step counter"));
    }
    // `as` saturates; the bound above keeps it exact.
    let r = if v >= 0.0 {
        (v + 0.5) as i64
    } else {
        -((-v + 0.5) as i64)
    };
    Ok(r)
}

/// The part of `traj` in plan time `[ta, tb]`, as pieces in window time (0 = `ta`); after
/// the last piece the trajectory continues at its final velocity (as `at_time` does).
/// Returns the number of pieces written.
fn clip<T: Real>(
    traj: &AxisTrajectory<T, STRIKE_PIECES>,
    ta: T,
    tb: T,
    out: &mut [Piece<T>; STRIKE_PIECES + 1],
) -> usize {
    let mut n = 0usize;
    let mut push = |p: Piece<T>| {
        if let Some(slot) = out.get_mut(n) {
            *slot = p;
            n += 1;
        }
    };
    for p in traj.pieces() {
        let s = p.t0_s.max(ta);
        let e = p.t1_s().min(tb);
        if e > s {
            let st = p.state_local(s - p.t0_s);
            push(Piece::from_state(s - ta, e - s, st, p.jerk()));
        }
    }
    if let Some(last) = traj.last() {
        let end = last.end();
        let t1 = last.t1_s();
        if end.vel != T::zero() && tb > t1 {
            let s = t1.max(ta);
            let st = AxisState {
                pos: end.pos + end.vel * (s - t1),
                vel: end.vel,
                acc: T::zero(),
            };
            push(Piece::from_state(s - ta, tb - s, st, T::zero()));
        }
    }
    n
}

/// Generates one stepper window `[s.window_end_us, window_end_us]` of `traj` (time 0 at
/// `t0_us`) and advances the count.
fn stepper_window<T: Real, F: FnMut(StepEvent)>(
    s: &mut StepperState<T>,
    traj: &AxisTrajectory<T, STRIKE_PIECES>,
    t0_us: u64,
    window_end_us: u64,
    stats: &mut DriveStats,
    sink: &mut F,
) -> Result<(), DriveError> {
    let from_us = s.window_end_us;
    if window_end_us <= from_us {
        return Ok(());
    }
    s.window_end_us = window_end_us;
    stats.windows += 1;
    let ta = plan_time::<T>(from_us, t0_us);
    let tb = plan_time::<T>(window_end_us, t0_us);
    let mut pieces = [Piece::default(); STRIKE_PIECES + 1];
    let n = clip(traj, ta, tb, &mut pieces);
    let Some(pieces) = pieces.get(..n).filter(|p| !p.is_empty()) else {
        return Ok(());
    };
    let mut g = StepGenerator::from_pieces(pieces, &s.cfg.scaling, &s.cfg.timing)?;
    let base = from_us.saturating_mul(s.ticks_per_us);
    let start = g.position_steps();
    if start != s.count {
        // Not expected (see the module docs): move there at the window's start.
        stats.resync_steps += start.abs_diff(s.count);
        let dir = start > s.count;
        while s.count != start {
            let tick = next_allowed(s, base, dir);
            let ev = StepEvent { tick, dir };
            s.count += if dir { 1 } else { -1 };
            s.last = Some(ev);
            sink(ev);
        }
    }
    let interval = s.cfg.timing.step_interval_ticks();
    let reversal = s.cfg.timing.reversal_ticks();
    let mut buf = [StepEvent::default(); 32];
    // Each call emits ≥ 1 step or finishes the window (the generator's contract); the cap
    // bounds the loop whatever happens.
    let cap = 1 + (to_f64(tb - ta) * f64::from(s.cfg.timing.tick_hz)) as u64 / interval.max(1);
    let mut calls = 0u64;
    while !g.is_done() {
        if calls > cap {
            return Err(DriveError::Pulse(PulseError::InvalidTrajectory(
                "a step window did not finish",
            )));
        }
        calls += 1;
        let k = g.fill_step_times(&mut buf)?;
        for ev in buf.get(..k).unwrap_or(&[]) {
            let mut tick = base.saturating_add(ev.tick);
            if let Some(last) = s.last {
                let gap = if last.dir == ev.dir {
                    interval
                } else {
                    reversal
                };
                let earliest = last.tick.saturating_add(gap);
                if tick < earliest {
                    tick = earliest;
                    stats.delayed_steps += 1;
                }
            }
            let e = StepEvent { tick, dir: ev.dir };
            s.count += if ev.dir { 1 } else { -1 };
            s.last = Some(e);
            stats.steps += 1;
            sink(e);
        }
    }
    Ok(())
}

/// The earliest tick ≥ `base` at which a step in `dir` may follow the last one.
fn next_allowed<T: Real>(s: &StepperState<T>, base: u64, dir: bool) -> u64 {
    match s.last {
        Some(l) => {
            let gap = if l.dir == dir {
                s.cfg.timing.step_interval_ticks()
            } else {
                s.cfg.timing.reversal_ticks()
            };
            base.max(l.tick.saturating_add(gap))
        }
        None => base,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::{GantryLimits, StrikeInput, plan_strike};
    use std::vec::Vec;

    fn config() -> DriveConfig<f64> {
        let lim = GantryLimits::<f64>::default();
        let servo = |a: Axis| {
            let l = lim.axis(a);
            AxisDriveConfig::Servo(ServoAxisConfig {
                servo: ServoConfig::new(
                    l.vel_max,
                    1.5 * l.acc_max,
                    AxisScaling::from_steps_per_unit(1e6),
                ),
                lead_s: 0.005,
            })
        };
        let stepper = |scaling| {
            AxisDriveConfig::Stepper(StepperAxisConfig {
                scaling,
                timing: StepperConfig::default(),
            })
        };
        DriveConfig {
            axes: [
                servo(Axis::X),
                servo(Axis::Y),
                stepper(AxisScaling::linear(200, 8, 1.0, 0.04)),
                stepper(AxisScaling::rotary(200, 8, 5.0)),
                stepper(AxisScaling::rotary(200, 8, 5.0).with_invert(true)),
            ],
            period_us: 1000,
        }
    }

    fn strike_plan(start: [AxisState<f64>; AXES]) -> StrikeTrajectory<f64> {
        let input = StrikeInput::new(
            start,
            [0.3, 0.6, 0.25, 0.4, -0.3],
            [0.5, 2.0, 0.3, 0.0, 0.0],
            0.45,
        );
        plan_strike(&input, &GantryLimits::default()).expect("feasible")
    }

    fn rest(p: [f64; AXES]) -> [AxisState<f64>; AXES] {
        p.map(|pos| AxisState {
            pos,
            vel: 0.0,
            acc: 0.0,
        })
    }

    /// The counts follow round(s·p(t_end)) of the plan through a re-plan in mid-motion, the
    /// step events add up to the counts and keep the driver's spacing.
    #[test]
    fn stepper_counts_follow_the_plan_across_plans() {
        let cfg = config();
        let home = crate::plan::DEFAULT_HOME;
        let t0 = 1_000_000u64;
        let mut d = AxisDrivers::new(cfg, home, t0).expect("valid");
        let first = strike_plan(rest(home));
        let mut plan = first;
        let (mut id, mut plan_t0) = (1u32, t0);
        let mut events: [Vec<StepEvent>; AXES] = Default::default();
        let measured = home;
        for k in 0..1500u64 {
            let now = t0 + k * 1000;
            if k == 200 {
                // Re-plan from the current reference, as the controller does.
                let cur = plan.at_time(plan_time(now, plan_t0));
                let input = StrikeInput::new(
                    cur,
                    [0.1, 0.7, 0.3, -0.2, 0.2],
                    [0.0, 1.5, 0.2, 0.0, 0.0],
                    0.3,
                );
                plan = plan_strike(&input, &GantryLimits::default()).expect("feasible");
                id = 2;
                plan_t0 = now;
            }
            let out = d
                .update_with(id, &plan, plan_t0, now, &measured, &mut |a, e| {
                    events[a.index()].push(e);
                })
                .expect("update");
            let end = plan.at_time(plan_time(now + 1000, plan_t0));
            for a in [Axis::Z, Axis::S, Axis::P] {
                let AxisDriveConfig::Stepper(s) = cfg.axes[a.index()] else {
                    panic!("stepper");
                };
                let exact = s.scaling.to_steps(end[a.index()].pos);
                let n = out[a.index()].steps().expect("stepper output");
                assert!(
                    (n as f64 - exact).abs() <= 0.5 + 1e-6,
                    "tick {k} axis {a:?}: {n} vs {exact}"
                );
            }
        }
        let st = d.stats();
        assert_eq!(st.resync_steps, 0);
        assert_eq!(st.plans_loaded, 2);
        for a in [Axis::Z, Axis::S, Axis::P] {
            let ev = &events[a.index()];
            assert!(!ev.is_empty());
            let AxisDriveConfig::Stepper(s) = cfg.axes[a.index()] else {
                panic!("stepper");
            };
            let n0 = nearest_count(s.scaling.to_steps(home[a.index()])).expect("count");
            let net: i64 = ev.iter().map(|e| if e.dir { 1 } else { -1 }).sum();
            assert_eq!(n0 + net, d.steps(a).expect("stepper"));
            for w in ev.windows(2) {
                let gap = w[1].tick - w[0].tick;
                let min = if w[0].dir == w[1].dir {
                    s.timing.step_interval_ticks()
                } else {
                    s.timing.reversal_ticks()
                };
                assert!(gap >= min, "{a:?}: {w:?}");
            }
        }
        // Back home at the end: the counts of home.
        for a in [Axis::Z, Axis::S, Axis::P] {
            let AxisDriveConfig::Stepper(s) = cfg.axes[a.index()] else {
                panic!("stepper");
            };
            let n0 = nearest_count(s.scaling.to_steps(home[a.index()])).expect("count");
            assert_eq!(d.steps(a), Some(n0));
        }
    }

    /// A servo axis modelled as the drive (delay 1 tick, first-order lag 4 ms) tracks the
    /// plan with the lead, and the correction removes an initial offset.
    #[test]
    fn servo_with_lead_tracks_a_lagging_drive() {
        let cfg = config();
        let home = crate::plan::DEFAULT_HOME;
        let t0 = 0u64;
        let plan = strike_plan(rest(home));
        let run = |lead: f64| {
            let mut c = cfg;
            for a in &mut c.axes {
                if let AxisDriveConfig::Servo(s) = a {
                    s.lead_s = lead;
                }
            }
            let mut d = AxisDrivers::new(c, home, t0).expect("valid");
            let (tau, dt): (f64, f64) = (0.004, 0.001);
            let mut pos = home;
            let mut vel = [0.0; AXES];
            let mut queue = [[0.0; AXES]; 1];
            let mut worst = 0.0f64;
            for k in 0..1200u64 {
                let now = t0 + k * 1000;
                let out = d.update(1, &plan, t0, now, &pos).expect("update");
                let applied = queue[0];
                for i in [0usize, 1] {
                    queue[0][i] = out[i].velocity().expect("servo");
                    // Exact first-order step response over dt.
                    let a = (-dt / tau).exp();
                    let v1 = applied[i] + (vel[i] - applied[i]) * a;
                    pos[i] += applied[i] * dt + (vel[i] - applied[i]) * tau * (1.0 - a);
                    vel[i] = v1;
                }
                let r = plan.at_time((now + 1000) as f64 * 1e-6);
                for i in [0usize, 1] {
                    worst = worst.max((r[i].pos - pos[i]).abs());
                }
            }
            worst
        };
        let with = run(0.005);
        let without = run(0.0);
        assert!(with < 2e-3, "with lead: {with}");
        assert!(without > 3.0 * with, "lead {with} vs none {without}");
    }

    #[test]
    fn holds_before_the_first_plan_and_refuses_bad_input() {
        let cfg = config();
        let home = crate::plan::DEFAULT_HOME;
        let mut d = AxisDrivers::new(cfg, home, 0).expect("valid");
        let none = StrikeTrajectory::default();
        let out = d.update(0, &none, 0, 0, &home).expect("update");
        assert_eq!(out[2], AxisOutput::Steps(12_000));
        assert_eq!(out[0].velocity(), Some(0.0));
        assert_eq!(
            d.update(0, &none, 0, 0, &home).map(|_| ()),
            Ok(()),
            "same tick twice is fine"
        );
        let _ = d.update(0, &none, 0, 5_000, &home).expect("update");
        assert_eq!(
            d.update(0, &none, 0, 4_000, &home),
            Err(DriveError::TimeReversed)
        );
        let mut bad = cfg;
        bad.period_us = 0;
        assert!(AxisDrivers::new(bad, home, 0).is_err());
        let mut bad = cfg;
        if let AxisDriveConfig::Servo(s) = &mut bad.axes[0] {
            s.servo = s.servo.with_rate_hz(500);
        }
        assert!(matches!(
            AxisDrivers::new(bad, home, 0),
            Err(DriveError::Config(_))
        ));
        let mut bad = cfg;
        if let AxisDriveConfig::Stepper(s) = &mut bad.axes[2] {
            s.timing = s.timing.with_tick_hz(1_500_000);
        }
        assert!(AxisDrivers::new(bad, home, 0).is_err());
        assert!(AxisDrivers::new(cfg, [f64::NAN; AXES], 0).is_err());
    }

    #[test]
    fn f32_drivers_follow_the_plan() {
        let lim = GantryLimits::<f32>::default();
        let home = crate::plan::DEFAULT_HOME.map(|x| x as f32);
        let cfg = DriveConfig::<f32> {
            axes: [
                AxisDriveConfig::Servo(ServoAxisConfig {
                    servo: ServoConfig::new(3.5, 30.0, AxisScaling::from_steps_per_unit(1e5)),
                    lead_s: 0.005,
                }),
                AxisDriveConfig::Servo(ServoAxisConfig {
                    servo: ServoConfig::new(4.0, 30.0, AxisScaling::from_steps_per_unit(1e5)),
                    lead_s: 0.005,
                }),
                AxisDriveConfig::Stepper(StepperAxisConfig {
                    scaling: AxisScaling::linear(200, 8, 1.0, 0.04),
                    timing: StepperConfig::default(),
                }),
                AxisDriveConfig::Stepper(StepperAxisConfig {
                    scaling: AxisScaling::rotary(200, 8, 5.0),
                    timing: StepperConfig::default(),
                }),
                AxisDriveConfig::Stepper(StepperAxisConfig {
                    scaling: AxisScaling::rotary(200, 8, 5.0),
                    timing: StepperConfig::default(),
                }),
            ],
            period_us: 1000,
        };
        let start = home.map(|pos| AxisState {
            pos,
            vel: 0.0,
            acc: 0.0,
        });
        let input = StrikeInput::new(
            start,
            [0.3, 0.6, 0.25, 0.4, -0.3],
            [0.5, 2.0, 0.3, 0.0, 0.0],
            0.45,
        )
        .with_home(home);
        let plan = plan_strike(&input, &lim).expect("feasible");
        let t0 = 3_000_000u64;
        let mut d = AxisDrivers::new(cfg, home, t0).expect("valid");
        for k in 0..1200u64 {
            let now = t0 + k * 1000;
            let out = d.update(1, &plan, t0, now, &home).expect("update");
            let end = plan.at_time(((k + 1) as f64 * 1e-3) as f32);
            let AxisDriveConfig::Stepper(s) = cfg.axes[2] else {
                panic!("stepper");
            };
            let exact = f64::from(s.scaling.to_steps(end[2].pos));
            let n = out[2].steps().expect("stepper");
            assert!(
                (n as f64 - exact).abs() <= 0.5 + 0.01,
                "tick {k}: {n} vs {exact}"
            );
        }
        assert_eq!(d.stats().resync_steps, 0);
    }
}
