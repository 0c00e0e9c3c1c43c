//! The product strike planner: from the gantry's current state to the strike state at
//! exactly `t_hit`, a follow-through, and the return home — within every axis limit.
//!
//! Ruckig's split: a [`StrikeInput`] (current state, target, time) and the
//! [`GantryLimits`] go into [`plan_strike`], which returns a [`StrikeTrajectory`], a `Copy`
//! value sampled at any time with [`StrikeTrajectory::at_time`]. Time 0 is "now", the
//! instant of `current`. Re-plan every frame as the prediction sharpens: the call is
//! closed-form and allocation-free (see `docs/planning.md` for the method and timings).
//!
//! Per axis without a jerk limit, the trajectory is (acceleration-limited profiles,
//! `|a| = acc_max` or 0):
//! 1. approach: accelerate to a cruise velocity, cruise, accelerate to the strike velocity,
//!    arriving at the strike pose at exactly `t_hit` (all five axes synchronised by time);
//! 2. follow-through: hold the strike velocity for `follow_through_s`, then brake at
//!    `acc_max` to rest;
//! 3. return: the time-optimal rest-to-rest move home (each axis on its own clock).
//!
//! An axis with `jerk_max = Some(j)` gets the same three parts as jerk-limited profiles
//! (module `strike_plan_jerk.rs`, per-axis closed forms in `jerk_profile.rs`): the approach
//! starts in the current position, velocity and acceleration, and every piece keeps
//! `|j| <= j` as well as the acceleration, velocity and travel limits.
//!
//! If `t_hit` cannot be met, [`PlanError::TimeInfeasible`] gives the earliest strike time
//! at which the same request succeeds; if no time can (the strike velocity cannot be
//! stopped, or needs a run-up, within the travel), [`PlanError::Infeasible`] names why.

use super::axis_profile::{self, AxisFail, eps, fmax, stop_point, tol_pos};
use super::error::PlanError;
use crate::math::{Real, lit, to_f64};
use crate::motion::{AxisState, AxisTrajectory, Piece};
use crate::robot::{AXES, Axis, AxisLimits, GantryLimits};

/// Pieces per axis of a [`StrikeTrajectory`]: enough for a jerk-limited axis (approach ≤ 13
/// — 7 for one profile, 13 for the blend of two —, follow-through 1 + brake 3, return 7);
/// an acceleration-limited axis uses at most 8 (approach 3, follow-through 2, return 3).
pub const STRIKE_PIECES: usize = 24;

/// Default home `[X, Y, Z, S, P]`: centred, 0.3 m in front of the end line, mid-height,
/// paddle square (an assumption of ours: the papers do not give one).
pub const DEFAULT_HOME: [f64; AXES] = [0.0, 0.3, 0.3, 0.0, 0.0];

/// Default follow-through at constant strike velocity, s: two camera periods (Su: 10 ms),
/// so that a late or early ball still meets the paddle at its strike velocity.
pub const DEFAULT_FOLLOW_THROUGH_S: f64 = 0.02;

/// Longest accepted `t_hit_s` (and follow-through), s.
const MAX_TIME_S: f64 = 60.0;

/// What the strike planner is asked: from `current`, be at `strike_pose` with
/// `strike_velocity` at `t_hit_s`, then follow through and go `home`.
///
/// Arrays are `[X, Y, Z, S, P]` in frame M (m, m/s for the rails; rad, rad/s for yaw and
/// pitch).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrikeInput<T: Real> {
    /// State of each axis now (position, velocity, acceleration). On an axis with a jerk
    /// limit the acceleration is honoured (the plan starts with it; `|acc| <= acc_max`);
    /// the acceleration-limited profiles of the other axes may step it at time 0.
    pub current: [AxisState<T>; AXES],
    /// Paddle pose at the hit.
    pub strike_pose: [T; AXES],
    /// Paddle velocity at the hit: X, Y, Z velocity and the S, P rates (usually 0).
    pub strike_velocity: [T; AXES],
    /// Strike time, s from now (> 0).
    pub t_hit_s: T,
    /// How long the strike velocity is held after the hit, s (>= 0).
    pub follow_through_s: T,
    /// Where the axes return to (at rest).
    pub home: [T; AXES],
}

impl<T: Real> StrikeInput<T> {
    /// A request with the [`DEFAULT_HOME`] and [`DEFAULT_FOLLOW_THROUGH_S`].
    pub fn new(
        current: [AxisState<T>; AXES],
        strike_pose: [T; AXES],
        strike_velocity: [T; AXES],
        t_hit_s: T,
    ) -> Self {
        Self {
            current,
            strike_pose,
            strike_velocity,
            t_hit_s,
            follow_through_s: lit(DEFAULT_FOLLOW_THROUGH_S),
            home: DEFAULT_HOME.map(lit),
        }
    }

    /// The same request with another home.
    #[must_use]
    pub fn with_home(mut self, home: [T; AXES]) -> Self {
        self.home = home;
        self
    }

    /// The same request with another follow-through time, s.
    #[must_use]
    pub fn with_follow_through_s(mut self, follow_through_s: T) -> Self {
        self.follow_through_s = follow_through_s;
        self
    }

    /// The same request with another strike time, s.
    #[must_use]
    pub fn with_t_hit_s(mut self, t_hit_s: T) -> Self {
        self.t_hit_s = t_hit_s;
        self
    }
}

/// The planned motion of the five axes: approach, hit at `t_hit_s`, follow-through,
/// return home. A `Copy` value; [`at_time`](Self::at_time) is pure and defined at any time
/// (before 0: the start state; after [`duration_s`](Self::duration_s): at rest at home).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrikeTrajectory<T: Real> {
    axes: [AxisTrajectory<T, STRIKE_PIECES>; AXES],
    t_hit_s: T,
    t_stopped_s: T,
    duration_s: T,
}

impl<T: Real> Default for StrikeTrajectory<T> {
    /// No pieces: every axis at rest at 0, all times 0.
    fn default() -> Self {
        Self {
            axes: [AxisTrajectory::new(); AXES],
            t_hit_s: T::zero(),
            t_stopped_s: T::zero(),
            duration_s: T::zero(),
        }
    }
}

impl<T: Real> StrikeTrajectory<T> {
    /// Position, velocity and acceleration of every axis at time `t_s` (s from now).
    pub fn at_time(&self, t_s: T) -> [AxisState<T>; AXES] {
        let [x, y, z, s, p] = &self.axes;
        [
            x.at_time(t_s),
            y.at_time(t_s),
            z.at_time(t_s),
            s.at_time(t_s),
            p.at_time(t_s),
        ]
    }

    /// Positions only, `[X, Y, Z, S, P]`.
    pub fn pose_at(&self, t_s: T) -> [T; AXES] {
        self.at_time(t_s).map(|s| s.pos)
    }

    /// The profile of one axis: the piecewise-cubic pieces the pulse generators consume.
    pub fn axis(&self, axis: Axis) -> &AxisTrajectory<T, STRIKE_PIECES> {
        axis.of(&self.axes)
    }

    /// All five profiles, `[X, Y, Z, S, P]`.
    pub fn axes(&self) -> &[AxisTrajectory<T, STRIKE_PIECES>; AXES] {
        &self.axes
    }

    /// The strike time, s from now.
    pub fn t_hit_s(&self) -> T {
        self.t_hit_s
    }

    /// When every axis has finished its follow-through (is at rest), s from now.
    pub fn t_stopped_s(&self) -> T {
        self.t_stopped_s
    }

    /// When every axis is home at rest, s from now.
    pub fn duration_s(&self) -> T {
        self.duration_s
    }
}

/// One axis's share of the request, validated.
#[derive(Clone, Copy, Debug, Default)]
struct AxisRequest<T: Real> {
    p0: T,
    v0: T,
    p1: T,
    v1: T,
    home: T,
}

/// `[X…P]` messages, one array per reason.
const MSG_CANNOT_STOP: [&str; AXES] = [
    "X: the current state cannot stop within the travel",
    "Y: the current state cannot stop within the travel",
    "Z: the current state cannot stop within the travel",
    "S: the current state cannot stop within the travel",
    "P: the current state cannot stop within the travel",
];
const MSG_FOLLOW: [&str; AXES] = [
    "X: the follow-through leaves the travel",
    "Y: the follow-through leaves the travel",
    "Z: the follow-through leaves the travel",
    "S: the follow-through leaves the travel",
    "P: the follow-through leaves the travel",
];
const MSG_RUN_UP: [&str; AXES] = [
    "X: the strike velocity needs a run-up beyond the travel",
    "Y: the strike velocity needs a run-up beyond the travel",
    "Z: the strike velocity needs a run-up beyond the travel",
    "S: the strike velocity needs a run-up beyond the travel",
    "P: the strike velocity needs a run-up beyond the travel",
];
const MSG_TOO_SHORT: [&str; AXES] = [
    "X: the velocity change needs more time",
    "Y: the velocity change needs more time",
    "Z: the velocity change needs more time",
    "S: the velocity change needs more time",
    "P: the velocity change needs more time",
];
const MSG_UNREACHABLE: [&str; AXES] = [
    "X: the strike state cannot be reached at t_hit",
    "Y: the strike state cannot be reached at t_hit",
    "Z: the strike state cannot be reached at t_hit",
    "S: the strike state cannot be reached at t_hit",
    "P: the strike state cannot be reached at t_hit",
];
const MSG_POSE: [&str; AXES] = [
    "X: the strike pose is outside the travel",
    "Y: the strike pose is outside the travel",
    "Z: the strike pose is outside the travel",
    "S: the strike pose is outside the travel",
    "P: the strike pose is outside the travel",
];
const MSG_SPEED: [&str; AXES] = [
    "X: the strike velocity exceeds vel_max",
    "Y: the strike velocity exceeds vel_max",
    "Z: the strike velocity exceeds vel_max",
    "S: the strike velocity exceeds vel_max",
    "P: the strike velocity exceeds vel_max",
];

fn msg(table: &[&'static str; AXES], axis: Axis) -> &'static str {
    axis.of::<&'static str>(table)
}

fn fail_msg(fail: AxisFail, axis: Axis) -> &'static str {
    match fail {
        AxisFail::TooShort => msg(&MSG_TOO_SHORT, axis),
        AxisFail::Unreachable => msg(&MSG_UNREACHABLE, axis),
        AxisFail::RunUp => msg(&MSG_RUN_UP, axis),
        AxisFail::CannotStop => msg(&MSG_CANNOT_STOP, axis),
    }
}

/// Validates the request against the limits and returns it per axis, with values within
/// rounding of a limit clamped onto it.
fn axis_requests<T: Real>(
    input: &StrikeInput<T>,
    limits: &GantryLimits<T>,
    out: &mut [AxisRequest<T>; AXES],
) -> Result<(), PlanError> {
    let max_t = lit::<T>(MAX_TIME_S);
    let t = input.t_hit_s;
    if !t.is_finite() {
        return Err(PlanError::InvalidInput("t_hit_s is not finite"));
    }
    if !(t > T::zero() && t <= max_t) {
        return Err(PlanError::InvalidInput("t_hit_s must be in (0, 60] s"));
    }
    let tf = input.follow_through_s;
    if !(tf >= T::zero() && tf <= max_t) {
        return Err(PlanError::InvalidInput(
            "follow_through_s must be in [0, 60] s",
        ));
    }
    let e = eps::<T>();
    let per_axis = out
        .iter_mut()
        .zip(limits.axes.iter())
        .zip(input.current.iter())
        .zip(input.strike_pose.iter().zip(input.strike_velocity.iter()))
        .zip(input.home.iter());
    for (((((r, lim), cur), (&p1, &v1)), &home), i) in per_axis.zip(Axis::ALL) {
        let all_finite = cur.pos.is_finite()
            && cur.vel.is_finite()
            && cur.acc.is_finite()
            && p1.is_finite()
            && v1.is_finite()
            && home.is_finite();
        if !all_finite {
            return Err(PlanError::InvalidInput(
                "a state, pose, velocity or home is not finite",
            ));
        }
        let tol_p = tol_pos(lim);
        let tol_v = e * (T::one() + lim.vel_max);
        if !lim.contains(cur.pos, tol_p) {
            return Err(PlanError::InvalidInput(
                "current position outside the travel",
            ));
        }
        if cur.vel.abs() > lim.vel_max + tol_v {
            return Err(PlanError::InvalidInput("current velocity exceeds vel_max"));
        }
        if !lim.contains(home, tol_p) {
            return Err(PlanError::InvalidInput("home outside the travel"));
        }
        if !lim.contains(p1, tol_p) {
            return Err(PlanError::Infeasible(msg(&MSG_POSE, i)));
        }
        if v1.abs() > lim.vel_max + tol_v {
            return Err(PlanError::Infeasible(msg(&MSG_SPEED, i)));
        }
        // (Finite values: plain comparisons, no NaN handling needed.)
        let clamp = |x: T, lo: T, hi: T| {
            if x < lo {
                lo
            } else if x > hi {
                hi
            } else {
                x
            }
        };
        let clamp_p = |x: T| clamp(x, lim.min, lim.max);
        let clamp_v = |x: T| clamp(x, -lim.vel_max, lim.vel_max);
        *r = AxisRequest {
            p0: clamp_p(cur.pos),
            v0: clamp_v(cur.vel),
            p1: clamp_p(p1),
            v1: clamp_v(v1),
            home: clamp_p(home),
        };
        // Independent of t_hit: the current motion and the follow-through must stop inside.
        if !lim.contains(stop_point(r.p0, r.v0, lim.acc_max), tol_p) {
            return Err(PlanError::Infeasible(msg(&MSG_CANNOT_STOP, i)));
        }
        let stop = stop_point(r.p1 + r.v1 * tf, r.v1, lim.acc_max);
        if !lim.contains(stop, tol_p) {
            return Err(PlanError::Infeasible(msg(&MSG_FOLLOW, i)));
        }
    }
    Ok(())
}

/// Every axis's approach at strike time `t` into `out`, or the first axis that fails and
/// why.
fn approaches<T: Real>(
    reqs: &[AxisRequest<T>; AXES],
    limits: &GantryLimits<T>,
    t: T,
    out: &mut [axis_profile::Approach<T>; AXES],
) -> Result<(), (Axis, AxisFail)> {
    for (((o, r), lim), i) in out
        .iter_mut()
        .zip(reqs.iter())
        .zip(limits.axes.iter())
        .zip(Axis::ALL)
    {
        *o = axis_profile::approach(r.p0, r.v0, r.p1, r.v1, t, lim).map_err(|f| (i, f))?;
    }
    Ok(())
}

/// The earliest strike time after `t_req` at which every axis succeeds, if any.
fn earliest_time<T: Real>(
    reqs: &[AxisRequest<T>; AXES],
    limits: &GantryLimits<T>,
    t_req: T,
) -> Option<T> {
    let max_t = lit::<T>(MAX_TIME_S);
    let pad = lit::<T>(2.0) * eps::<T>();
    let mut best: Option<T> = None;
    let mut scratch = [axis_profile::Approach::default(); AXES];
    for (r, lim) in reqs.iter().zip(limits.axes.iter()) {
        for c in axis_profile::window_starts(r.p0, r.v0, r.p1, r.v1, lim) {
            if !(c > t_req && c <= max_t) || best.is_some_and(|b| c >= b) {
                continue;
            }
            // The window opens at `c` up to rounding: try it, then just after it.
            for candidate in [c, c + pad * (T::one() + c)] {
                if approaches(reqs, limits, candidate, &mut scratch).is_ok() {
                    best = Some(candidate);
                    break;
                }
            }
        }
    }
    best
}

/// Appends a constant-acceleration piece of `duration` (skipped when 0) and advances
/// the running state and time.
#[inline]
fn push_phase<T: Real>(
    traj: &mut AxisTrajectory<T, STRIKE_PIECES>,
    state: &mut AxisState<T>,
    t: &mut T,
    duration: T,
    acc: T,
) -> Result<(), PlanError> {
    if duration <= T::zero() {
        return Ok(());
    }
    let start = AxisState {
        pos: state.pos,
        vel: state.vel,
        acc,
    };
    // Contiguous by construction (`t` is the previous piece's end), finite (validated
    // input, positive limits).
    traj.push_joined(Piece::from_state(*t, duration, start, T::zero()))
        .map_err(|_| PlanError::Infeasible("piece capacity of the strike trajectory"))?;
    let half = lit::<T>(0.5);
    state.pos += duration * (state.vel + half * acc * duration);
    state.vel += acc * duration;
    state.acc = acc;
    *t += duration;
    Ok(())
}

/// Builds one axis into `traj` (cleared first): approach, follow-through, return. Returns
/// the time at which the follow-through ends.
fn build_axis<T: Real>(
    traj: &mut AxisTrajectory<T, STRIKE_PIECES>,
    r: &AxisRequest<T>,
    a: &axis_profile::Approach<T>,
    lim: &AxisLimits<T>,
    follow_through_s: T,
) -> Result<T, PlanError> {
    traj.clear();
    let mut s = AxisState {
        pos: r.p0,
        vel: r.v0,
        acc: T::zero(),
    };
    let mut t = T::zero();
    push_phase(traj, &mut s, &mut t, a.first.0, a.first.1)?;
    push_phase(traj, &mut s, &mut t, a.cruise, T::zero())?;
    push_phase(traj, &mut s, &mut t, a.last.0, a.last.1)?;
    // Follow-through: hold the strike velocity, then brake at full deceleration.
    if r.v1 != T::zero() {
        push_phase(traj, &mut s, &mut t, follow_through_s, T::zero())?;
        let brake = -r.v1.signum() * lim.acc_max;
        push_phase(traj, &mut s, &mut t, r.v1.abs() / lim.acc_max, brake)?;
    }
    // The braking piece ends at rest up to rounding: make the rest exact.
    s.vel = T::zero();
    let t_stopped = t;
    push_rest_to_rest(traj, &mut s, &mut t, r.home, lim)?;
    Ok(t_stopped)
}

/// Appends the time-optimal rest-to-rest move from `state` (at rest) to `target`.
fn push_rest_to_rest<T: Real>(
    traj: &mut AxisTrajectory<T, STRIKE_PIECES>,
    state: &mut AxisState<T>,
    t: &mut T,
    target: T,
    lim: &AxisLimits<T>,
) -> Result<(), PlanError> {
    let (t_acc, t_cruise, acc) = axis_profile::rest_to_rest(state.pos, target, lim);
    push_phase(traj, state, t, t_acc, acc)?;
    push_phase(traj, state, t, t_cruise, T::zero())?;
    push_phase(traj, state, t, t_acc, -acc)
}

/// The acceleration-limited approach of every axis at `t_hit` into `apps`, with the
/// validated request into `reqs`; or why not, with the earliest feasible strike time.
/// (Out-parameters: returning the 480-byte pair by value cost ≈ 10 % in copies.)
fn solve<T: Real>(
    input: &StrikeInput<T>,
    limits: &GantryLimits<T>,
    reqs: &mut [AxisRequest<T>; AXES],
    apps: &mut [axis_profile::Approach<T>; AXES],
) -> Result<(), PlanError> {
    axis_requests(input, limits, reqs)?;
    let t_hit = input.t_hit_s;
    match approaches(reqs, limits, t_hit, apps) {
        Ok(()) => Ok(()),
        Err((axis, fail)) => Err(refusal(fail, axis, earliest_time(reqs, limits, t_hit))),
    }
}

/// The error for an approach that `fail`s on `axis`: `TimeInfeasible` with the earliest
/// strike time that works, or `Infeasible` when none does.
fn refusal<T: Real>(fail: AxisFail, axis: Axis, earliest: Option<T>) -> PlanError {
    let reason = fail_msg(fail, axis);
    match earliest {
        Some(t) => PlanError::TimeInfeasible {
            reason,
            earliest_t_hit_s: to_f64(t),
        },
        None => PlanError::Infeasible(reason),
    }
}

/// Whether [`plan_strike`] would succeed on this request, and the same error if not,
/// without building the trajectory: the strategies' reach check, run on every candidate.
/// On acceleration-limited axes it solves only the approaches (no pieces, nothing
/// copied); with a jerk limit on any axis it plans into a scratch trajectory.
pub fn check_strike<T: Real>(
    input: &StrikeInput<T>,
    limits: &GantryLimits<T>,
) -> Result<(), PlanError> {
    limits.validate()?;
    #[cfg(feature = "jerk")]
    if limits.axes.iter().any(|a| a.jerk_max.is_some()) {
        let mut scratch = StrikeTrajectory::default();
        return jerk::plan_strike_jerk_into(input, limits, &mut scratch);
    }
    let mut reqs = [AxisRequest::default(); AXES];
    let mut apps = [axis_profile::Approach::default(); AXES];
    solve(input, limits, &mut reqs, &mut apps)
}

/// Plans the strike: approach to `input.strike_pose` with `input.strike_velocity` at
/// exactly `input.t_hit_s`, follow-through, return home, within `limits`.
///
/// Errors:
/// - [`PlanError::TimeInfeasible`]: `t_hit_s` cannot be met; `earliest_t_hit_s` can (the
///   earliest such time after `t_hit_s`);
/// - [`PlanError::Infeasible`]: no strike time can (strike pose outside the travel, strike
///   velocity beyond `vel_max`, follow-through or run-up leaving the travel, current state
///   unable to stop within the travel);
/// - [`PlanError::InvalidInput`]: a non-finite value, a time out of range, a current state
///   or home outside the limits (on a jerk-limited axis also `|acc| > acc_max`);
/// - the errors of [`GantryLimits::validate`].
///
/// Axes with `jerk_max = Some(_)` get jerk-limited profiles (see the module docs); with a
/// jerk limit a current acceleration that carries the velocity beyond `vel_max`, or whose
/// jerk-limited stop leaves the travel, is `Infeasible`.
pub fn plan_strike<T: Real>(
    input: &StrikeInput<T>,
    limits: &GantryLimits<T>,
) -> Result<StrikeTrajectory<T>, PlanError> {
    let mut out = StrikeTrajectory::default();
    plan_strike_into(input, limits, &mut out)?;
    Ok(out)
}

/// [`plan_strike`] writing into an existing trajectory (Ruckig's
/// `calculate(input, &mut trajectory)`): saves the copy of the result in a control loop.
/// On error, `out` is left unchanged (cleared in the one case that cannot happen with
/// these capacities: a full profile).
pub fn plan_strike_into<T: Real>(
    input: &StrikeInput<T>,
    limits: &GantryLimits<T>,
    out: &mut StrikeTrajectory<T>,
) -> Result<(), PlanError> {
    limits.validate()?;
    #[cfg(feature = "jerk")]
    if limits.axes.iter().any(|a| a.jerk_max.is_some()) {
        return jerk::plan_strike_jerk_into(input, limits, out);
    }
    let mut reqs = [AxisRequest::default(); AXES];
    let mut apps = [axis_profile::Approach::default(); AXES];
    solve(input, limits, &mut reqs, &mut apps)?;
    let t_hit = input.t_hit_s;
    let mut t_stopped = T::zero();
    let mut duration = T::zero();
    let per_axis = out
        .axes
        .iter_mut()
        .zip(reqs.iter().zip(apps.iter()))
        .zip(limits.axes.iter());
    for ((traj, (r, a)), lim) in per_axis {
        match build_axis(traj, r, a, lim, input.follow_through_s) {
            Ok(stopped) => t_stopped = fmax(t_stopped, stopped),
            Err(e) => {
                // Unreachable with STRIKE_PIECES = 24; never leave a half-built plan.
                *out = StrikeTrajectory::default();
                return Err(e);
            }
        }
        duration = fmax(duration, traj.t_end_s());
    }
    out.t_hit_s = t_hit;
    out.t_stopped_s = t_stopped;
    out.duration_s = duration;
    Ok(())
}

/// Brakes every axis from `current` at its full deceleration to rest, then (with
/// `home = Some`) returns it home time-optimally: the e-stop ramp and the abandon path.
/// Braking at full deceleration stops an axis sooner than any other motion within its
/// limits, so from any state of a valid plan it stays within the travel; a current state
/// that cannot stop within the travel is refused.
///
/// The result's `t_hit_s` is 0 (there is no strike), `t_stopped_s` is when every axis is at
/// rest after braking, `duration_s` when every axis is home (equal to `t_stopped_s` without
/// `home`).
///
/// Axes with a jerk limit brake with the time-optimal jerk-limited change from their
/// current velocity and acceleration to rest, and return home with the jerk-limited
/// rest-to-rest profile (≤ 7 pieces).
///
/// Errors: [`PlanError::InvalidInput`] for non-finite states (and, with a jerk limit,
/// `|acc| > acc_max`), [`PlanError::Infeasible`] when an axis cannot stop within its travel
/// (or, with a jerk limit, its velocity limit) or home is outside it, and the errors of
/// [`GantryLimits::validate`].
pub fn plan_stop<T: Real>(
    current: &[AxisState<T>; AXES],
    home: Option<[T; AXES]>,
    limits: &GantryLimits<T>,
) -> Result<StrikeTrajectory<T>, PlanError> {
    limits.validate()?;
    // With a jerk limit on any axis the current accelerations matter: all must be finite.
    let any_jerk = limits.axes.iter().any(|a| a.jerk_max.is_some());
    let mut out = StrikeTrajectory::default();
    let mut t_stopped = T::zero();
    let mut duration = T::zero();
    for (((traj, cur), lim), axis) in out
        .axes
        .iter_mut()
        .zip(current.iter())
        .zip(limits.axes.iter())
        .zip(Axis::ALL)
    {
        if !(cur.pos.is_finite() && cur.vel.is_finite() && (!any_jerk || cur.acc.is_finite())) {
            return Err(PlanError::InvalidInput("current axis state is not finite"));
        }
        let mut s = AxisState {
            pos: cur.pos,
            vel: cur.vel,
            acc: T::zero(),
        };
        let mut t = T::zero();
        match lim.jerk_max {
            None => push_brake(traj, &mut s, &mut t, lim)?,
            #[cfg(feature = "jerk")]
            Some(j) => jerk::push_brake_jerk(traj, &mut s, &mut t, cur.acc, lim, j)?,
            #[cfg(not(feature = "jerk"))]
            Some(_) => return Err(NO_JERK),
        }
        s.vel = T::zero();
        s.acc = T::zero();
        s.pos = s.pos.max(lim.min).min(lim.max);
        t_stopped = t_stopped.max(t);
        if let Some(target) = home.as_ref().map(|h| axis.of(h)) {
            if !target.is_finite() || *target < lim.min || *target > lim.max {
                return Err(PlanError::Infeasible("home is outside the travel"));
            }
            match lim.jerk_max {
                None => push_rest_to_rest(traj, &mut s, &mut t, *target, lim)?,
                #[cfg(feature = "jerk")]
                Some(j) => jerk::push_home(traj, &mut s, &mut t, *target, lim, j)?,
                #[cfg(not(feature = "jerk"))]
                Some(_) => return Err(NO_JERK),
            }
        }
        if traj.is_empty() {
            // Already at rest (and home): one zero-length piece holds the position.
            push_hold(traj, s.pos)?;
        }
        duration = duration.max(traj.t_end_s());
    }
    out.t_stopped_s = t_stopped;
    out.duration_s = duration;
    Ok(out)
}

/// Brakes `state` (position, velocity) at full deceleration to rest; refused when the
/// stopping point leaves the travel.
fn push_brake<T: Real>(
    traj: &mut AxisTrajectory<T, STRIKE_PIECES>,
    state: &mut AxisState<T>,
    t: &mut T,
    lim: &AxisLimits<T>,
) -> Result<(), PlanError> {
    let stop = axis_profile::stop_point(state.pos, state.vel, lim.acc_max);
    let tol = axis_profile::tol_pos(lim);
    if stop < lim.min - tol || stop > lim.max + tol {
        return Err(PlanError::Infeasible(
            "an axis cannot stop within its travel",
        ));
    }
    if state.vel != T::zero() {
        let brake = -state.vel.signum() * lim.acc_max;
        push_phase(traj, state, t, state.vel.abs() / lim.acc_max, brake)?;
    }
    Ok(())
}

/// A zero-length piece at rest at `pos`.
fn push_hold<T: Real>(
    traj: &mut AxisTrajectory<T, STRIKE_PIECES>,
    pos: T,
) -> Result<(), PlanError> {
    let rest = AxisState {
        pos,
        vel: T::zero(),
        acc: T::zero(),
    };
    traj.push(Piece::from_state(T::zero(), T::zero(), rest, T::zero()))
        .map_err(|_| PlanError::Infeasible("piece capacity of the strike trajectory"))
}

#[cfg(feature = "jerk")]
#[path = "strike_plan_jerk.rs"]
mod jerk;

/// A jerk limit in a build without the `jerk` feature (refused before: by
/// [`GantryLimits::validate`]).
#[cfg(not(feature = "jerk"))]
const NO_JERK: PlanError = PlanError::InvalidInput("jerk limits need the `jerk` feature");

#[cfg(test)]
#[path = "strike_plan_tests.rs"]
mod tests;
