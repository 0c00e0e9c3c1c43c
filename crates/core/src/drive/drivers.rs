//! [`AxisDrivers`]: the five axis drivers, their copy of the plan, and the per-tick outputs
//! (see the stage's docs, [`crate::drive`]).

use super::config::{AxisDriveConfig, DriveConfig, StepperAxisConfig};
use super::error::DriveError;
use crate::math::{Real, lit, to_f64};
use crate::motion::{AxisState, AxisTrajectory, Piece};
use crate::plan::{STRIKE_PIECES, StrikeTrajectory};
use crate::pulse::{
    AxisScaling, PulseError, ServoAxis, ServoCommand, StepEvent, StepGenerator, StepperConfig,
};
use crate::robot::{AXES, Axis};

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
    delay_s: T,
    time_constant_s: T,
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
                    delay_s: s.delay_s,
                    time_constant_s: s.time_constant_s,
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
        let per_axis = out
            .iter_mut()
            .zip(self.drivers.iter_mut())
            .zip(Axis::ALL)
            .zip(self.hold.iter().zip(measured.iter()));
        for (((o, d), axis), (&hold, &m)) in per_axis {
            let traj = self.plan.axis(axis);
            let following = self.plan_id != 0;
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
                    let t = plan_time(now_us, self.plan_t0_us);
                    let cmd = if following {
                        // The command acts over w = [t + d, t + d + T]. The inverse of the
                        // drive's lag τ dv/dt = u − v, backward differences over periods:
                        // u = v̄_w + τ (v̄_w − v̄_{w−T}) / T, v̄ the plan's mean velocity
                        // (`servo_feed_forward`).
                        let now = traj.at_time(t).pos;
                        let w0 = t + s.delay_s;
                        let start = traj.at_time(w0).pos;
                        let next = servo_feed_forward(
                            traj.at_time(w0 - period_s).pos,
                            start,
                            traj.at_time(w0 + period_s).pos,
                            s.time_constant_s / period_s,
                        );
                        // err = start − (m + start − now) = now − m: the correction closes
                        // on the plan's position now.
                        s.axis.update(t, start, next, m + (start - now))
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

/// The servo's feed-forward as the end point `start + u T` of its command period, from the
/// plan's positions one period before the period (`before`), at its start and at its end:
/// `u = v̄ + (τ/T)(v̄ − v̄₋)`, v̄ = (end − start)/T and v̄₋ = (start − before)/T the plan's mean
/// velocities over the period and the one before. This inverts a velocity loop
/// `τ dv/dt = u − v` discretised backward over the period (exact, while the command is not
/// rate-limited, for the simulator's implicit motor, whose mean velocity over the period is
/// then v̄), so the axis leaves an acceleration with the plan's velocity; a feed-forward sampled τ ahead is the same on a
/// constant acceleration but lags by ≈ a τ / e where the acceleration stops (at a strike's
/// hit: `docs/control.md`).
fn servo_feed_forward<T: Real>(before: T, start: T, end: T, tau_over_period: T) -> T {
    end + (end - start - (start - before)) * tau_over_period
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
        for ev in buf.iter().take(k) {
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
#[path = "drivers_tests.rs"]
mod tests;
