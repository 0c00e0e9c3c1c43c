//! The strike planner with jerk limits (a child of `strike_plan`, which dispatches here when
//! any axis has `jerk_max = Some(_)`).
//!
//! Axes with `jerk_max = Some(j)` get the jerk-limited profiles of
//! [`jerk_profile`](super::super::jerk_profile): the approach starts in the current
//! position, velocity **and** acceleration, every phase has `|j| <= j`, `|a| <= acc_max`,
//! `|v| <= vel_max`; the follow-through brakes and the return home are jerk-limited too.
//! Axes with `jerk_max = None` get the acceleration-limited profiles of the parent, as
//! without jerk.
//!
//! The earliest strike time is found by a bounded scan over `t` from the requested time or
//! the largest per-axis minimum time (steps of `max(2 ms, 5 %)`, 25 % beyond 2 s) and a
//! bisection of the first feasible step to ~1e-9 s relative; the time returned is one at which the full planner succeeded. A feasible
//! window shorter than a scan step can be stepped over (then a later time is reported).

use super::super::jerk_profile::{self as jp, Change, Profile};
use super::*;

/// Longest scan of the earliest-time search (more than the ~160 steps to `MAX_TIME_S`).
const MAX_SCAN: usize = 1000;

const MSG_OVERSPEED: [&str; AXES] = [
    "X: the current acceleration carries the velocity beyond vel_max",
    "Y: the current acceleration carries the velocity beyond vel_max",
    "Z: the current acceleration carries the velocity beyond vel_max",
    "S: the current acceleration carries the velocity beyond vel_max",
    "P: the current acceleration carries the velocity beyond vel_max",
];

/// One axis's approach: acceleration- or jerk-limited.
#[derive(Clone, Copy, Debug)]
enum AxisApproach<T: Real> {
    Acc(axis_profile::Approach<T>),
    Jerk(Profile<T>),
}

impl<T: Real> Default for AxisApproach<T> {
    fn default() -> Self {
        AxisApproach::Jerk(Profile::default())
    }
}

/// The approach of one axis at strike time `t`.
fn axis_approach<T: Real>(
    r: &AxisRequest<T>,
    a0: T,
    lim: &AxisLimits<T>,
    t: T,
) -> Result<AxisApproach<T>, AxisFail> {
    match lim.jerk_max {
        None => axis_profile::approach(r.p0, r.v0, r.p1, r.v1, t, lim).map(AxisApproach::Acc),
        Some(j) => jp::approach(r.p0, r.v0, a0, r.p1, r.v1, t, lim, j).map(AxisApproach::Jerk),
    }
}

/// Every axis's approach at `t`, or the first axis that fails and why.
fn approaches_mixed<T: Real>(
    reqs: &[AxisRequest<T>; AXES],
    a0s: &[T; AXES],
    limits: &GantryLimits<T>,
    t: T,
) -> Result<[AxisApproach<T>; AXES], (Axis, AxisFail)> {
    let mut out = [AxisApproach::default(); AXES];
    let per_axis = out
        .iter_mut()
        .zip(reqs.iter().zip(a0s.iter()))
        .zip(limits.axes.iter());
    for (((o, (r, &a0)), lim), i) in per_axis.zip(Axis::ALL) {
        *o = axis_approach(r, a0, lim, t).map_err(|f| (i, f))?;
    }
    Ok(out)
}

/// `true` when every axis succeeds at `t`; tries the axis that failed last first.
fn feasible_at<T: Real>(
    reqs: &[AxisRequest<T>; AXES],
    a0s: &[T; AXES],
    limits: &GantryLimits<T>,
    t: T,
    hint: &mut usize,
) -> bool {
    let one = |i: usize| match (reqs.get(i), a0s.get(i), limits.axes.get(i)) {
        (Some(r), Some(&a0), Some(lim)) => axis_approach(r, a0, lim, t).is_ok(),
        _ => false,
    };
    if !one(*hint) {
        return false;
    }
    for i in (0..AXES).filter(|&i| i != *hint) {
        if !one(i) {
            *hint = i;
            return false;
        }
    }
    true
}

/// A lower bound of the feasible strike times of one axis: the shortest velocity change
/// (jerk-limited: `min(g(vs), g(v1))`, the minimum of the two changes' time over `vc`, which
/// is concave between `vs` and `v1` and monotone outside).
fn min_time<T: Real>(r: &AxisRequest<T>, a0: T, lim: &AxisLimits<T>) -> T {
    match lim.jerk_max {
        None => (r.v1 - r.v0).abs() / lim.acc_max,
        Some(j) => {
            let acc = lim.acc_max;
            let vs = jp::settle_velocity(r.v0, a0, j);
            let via_vs = jp::change(r.v0, a0, vs, acc, j).duration()
                + jp::change(vs, T::zero(), r.v1, acc, j).duration();
            let direct = jp::change(r.v0, a0, r.v1, acc, j).duration();
            via_vs.min(direct)
        }
    }
}

/// The earliest strike time after `t_req` (known to fail) found by the scan, if any: from
/// the largest per-axis lower bound, steps of `max(2 ms, 5 %)` up to 2 s and 25 % beyond,
/// then a bisection of the first feasible step.
fn earliest_time_jerk<T: Real>(
    reqs: &[AxisRequest<T>; AXES],
    a0s: &[T; AXES],
    limits: &GantryLimits<T>,
    t_req: T,
) -> Option<T> {
    let max_t = lit::<T>(MAX_TIME_S);
    let min_step = lit::<T>(0.002);
    let mut hint = 0usize;
    let t_lo = reqs
        .iter()
        .zip(a0s.iter())
        .zip(limits.axes.iter())
        .fold(T::zero(), |m, ((r, &a0), lim)| m.max(min_time(r, a0, lim)));
    let mut prev = t_req;
    if t_lo > t_req && t_lo <= max_t {
        // Nothing below t_lo is feasible.
        if feasible_at(reqs, a0s, limits, t_lo, &mut hint) {
            return Some(t_lo);
        }
        prev = t_lo;
    }
    for _ in 0..MAX_SCAN {
        if prev >= max_t {
            return None;
        }
        let rel = lit::<T>(if to_f64(prev) < 2.0 { 0.05 } else { 0.25 });
        let next = (prev + min_step.max(rel * prev)).min(max_t);
        if feasible_at(reqs, a0s, limits, next, &mut hint) {
            let tol = lit::<T>(1e-9).max(eps::<T>()) * (T::one() + next);
            let (_, t) = jp::bisect(prev, next, tol, |t| {
                let mut h = hint;
                feasible_at(reqs, a0s, limits, t, &mut h)
            });
            return Some(t);
        }
        prev = next;
    }
    None
}

/// The jerk-specific checks independent of `t_hit`, and the start accelerations (0 on
/// acceleration-limited axes, clamped onto `±acc_max` within rounding on jerk-limited ones).
fn jerk_requests<T: Real>(
    input: &StrikeInput<T>,
    reqs: &[AxisRequest<T>; AXES],
    limits: &GantryLimits<T>,
) -> Result<[T; AXES], PlanError> {
    let e = eps::<T>();
    let mut a0s = [T::zero(); AXES];
    let per_axis = a0s
        .iter_mut()
        .zip(reqs.iter())
        .zip(limits.axes.iter().zip(input.current.iter()));
    for (((a0, r), (lim, cur)), i) in per_axis.zip(Axis::ALL) {
        let Some(j) = lim.jerk_max else {
            continue;
        };
        let acc = lim.acc_max;
        if cur.acc.abs() > acc + e * (T::one() + acc) {
            return Err(PlanError::InvalidInput(
                "current acceleration exceeds acc_max",
            ));
        }
        *a0 = cur.acc.max(-acc).min(acc);
        let vs = jp::settle_velocity(r.v0, *a0, j);
        if vs.abs() > lim.vel_max + e * (T::one() + lim.vel_max) {
            return Err(PlanError::Infeasible(msg(&MSG_OVERSPEED, i)));
        }
        let brake = jp::change(r.v0, *a0, T::zero(), acc, j);
        if !jp::change_in_travel(&brake, r.p0, r.v0, *a0, lim) {
            return Err(PlanError::Infeasible(msg(&MSG_CANNOT_STOP, i)));
        }
        let follow = jp::change(r.v1, T::zero(), T::zero(), acc, j);
        let p_follow = r.p1 + r.v1 * input.follow_through_s;
        if !jp::change_in_travel(&follow, p_follow, r.v1, T::zero(), lim) {
            return Err(PlanError::Infeasible(msg(&MSG_FOLLOW, i)));
        }
    }
    Ok(a0s)
}

/// Appends a constant-jerk piece of `duration` (skipped when 0) and advances the running
/// state and time.
fn push_jerk_phase<T: Real>(
    traj: &mut AxisTrajectory<T, STRIKE_PIECES>,
    state: &mut AxisState<T>,
    t: &mut T,
    duration: T,
    jerk: T,
) -> Result<(), PlanError> {
    if duration <= T::zero() {
        return Ok(());
    }
    let piece = Piece::from_state(*t, duration, *state, jerk);
    traj.push(piece)
        .map_err(|_| PlanError::Infeasible("piece capacity of the strike trajectory"))?;
    *state = piece.end();
    *t = piece.t1_s();
    Ok(())
}

/// Appends the phases of a change; its end state is exact (target velocity, acceleration 0).
fn push_change<T: Real>(
    traj: &mut AxisTrajectory<T, STRIKE_PIECES>,
    state: &mut AxisState<T>,
    t: &mut T,
    c: &Change<T>,
) -> Result<(), PlanError> {
    for ph in &c.phases {
        push_jerk_phase(traj, state, t, ph.dur, ph.jerk)?;
        state.acc = ph.a_end;
    }
    state.vel = c.v_to;
    state.acc = T::zero();
    Ok(())
}

/// The jerk-limited rest-to-rest move from `state` (at rest) to `home`.
pub(super) fn push_home<T: Real>(
    traj: &mut AxisTrajectory<T, STRIKE_PIECES>,
    state: &mut AxisState<T>,
    t: &mut T,
    home: T,
    lim: &AxisLimits<T>,
    jerk: T,
) -> Result<(), PlanError> {
    let (up, cruise, down) = jp::rest_to_rest(state.pos, home, lim, jerk);
    push_change(traj, state, t, &up)?;
    push_jerk_phase(traj, state, t, cruise, T::zero())?;
    push_change(traj, state, t, &down)
}

/// Builds one jerk-limited axis into `traj` (cleared first): approach, follow-through,
/// return. Returns the time at which the follow-through ends.
fn build_axis_jerk<T: Real>(
    traj: &mut AxisTrajectory<T, STRIKE_PIECES>,
    r: &AxisRequest<T>,
    a0: T,
    app: &Profile<T>,
    lim: &AxisLimits<T>,
    jerk: T,
    follow_through_s: T,
) -> Result<T, PlanError> {
    traj.clear();
    let mut s = AxisState {
        pos: r.p0,
        vel: r.v0,
        acc: a0,
    };
    let mut t = T::zero();
    for ph in app.used() {
        push_jerk_phase(traj, &mut s, &mut t, ph.dur, ph.jerk)?;
        s.acc = ph.a_end;
    }
    // The approach ends at the strike velocity with zero acceleration up to rounding.
    s.vel = r.v1;
    s.acc = T::zero();
    if r.v1 != T::zero() {
        push_jerk_phase(traj, &mut s, &mut t, follow_through_s, T::zero())?;
        let brake = jp::change(r.v1, T::zero(), T::zero(), lim.acc_max, jerk);
        push_change(traj, &mut s, &mut t, &brake)?;
    }
    let t_stopped = t;
    s.pos = s.pos.max(lim.min).min(lim.max);
    push_home(traj, &mut s, &mut t, r.home, lim, jerk)?;
    if traj.is_empty() {
        push_hold(traj, s.pos)?;
    }
    Ok(t_stopped)
}

/// [`plan_strike_into`] when at least one axis has a jerk limit.
pub(super) fn plan_strike_jerk_into<T: Real>(
    input: &StrikeInput<T>,
    limits: &GantryLimits<T>,
    out: &mut StrikeTrajectory<T>,
) -> Result<(), PlanError> {
    let mut reqs = [AxisRequest::default(); AXES];
    axis_requests(input, limits, &mut reqs)?;
    let a0s = jerk_requests(input, &reqs, limits)?;
    let t_hit = input.t_hit_s;
    let apps = match approaches_mixed(&reqs, &a0s, limits, t_hit) {
        Ok(a) => a,
        Err((axis, fail)) => {
            return Err(refusal(
                fail,
                axis,
                earliest_time_jerk(&reqs, &a0s, limits, t_hit),
            ));
        }
    };
    let mut t_stopped = T::zero();
    let mut duration = T::zero();
    let per_axis = out
        .axes
        .iter_mut()
        .zip(reqs.iter().zip(apps.iter().zip(a0s.iter())))
        .zip(limits.axes.iter());
    for ((traj, (r, (app, &a0))), lim) in per_axis {
        let built = match (app, lim.jerk_max) {
            (AxisApproach::Jerk(a), Some(j)) => {
                build_axis_jerk(traj, r, a0, a, lim, j, input.follow_through_s)
            }
            (AxisApproach::Acc(a), None) => build_axis(traj, r, a, lim, input.follow_through_s),
            _ => Err(PlanError::Infeasible("axis profile kind")),
        };
        match built {
            Ok(stopped) => t_stopped = t_stopped.max(stopped),
            Err(e) => {
                // Unreachable with STRIKE_PIECES = 24; never leave a half-built plan.
                *out = StrikeTrajectory::default();
                return Err(e);
            }
        }
        duration = duration.max(traj.t_end_s());
    }
    out.t_hit_s = t_hit;
    out.t_stopped_s = t_stopped;
    out.duration_s = duration;
    Ok(())
}

/// The e-stop brake of a jerk-limited axis ([`plan_stop`]): the time-optimal jerk-limited
/// change from `(state.vel, acc0)` to rest; refused when `|acc0| > acc_max`, or when the
/// brake passes `vel_max` or leaves the travel.
pub(super) fn push_brake_jerk<T: Real>(
    traj: &mut AxisTrajectory<T, STRIKE_PIECES>,
    state: &mut AxisState<T>,
    t: &mut T,
    acc0: T,
    lim: &AxisLimits<T>,
    jerk: T,
) -> Result<(), PlanError> {
    let e = eps::<T>();
    let acc = lim.acc_max;
    if acc0.abs() > acc + e * (T::one() + acc) {
        return Err(PlanError::InvalidInput(
            "current acceleration exceeds acc_max",
        ));
    }
    let a0 = acc0.max(-acc).min(acc);
    let vs = jp::settle_velocity(state.vel, a0, jerk);
    if vs.abs() > lim.vel_max + e * (T::one() + lim.vel_max) {
        return Err(PlanError::Infeasible(
            "an axis cannot stop within its velocity limit",
        ));
    }
    let brake = jp::change(state.vel, a0, T::zero(), acc, jerk);
    if !jp::change_in_travel(&brake, state.pos, state.vel, a0, lim) {
        return Err(PlanError::Infeasible(
            "an axis cannot stop within its travel",
        ));
    }
    state.acc = a0;
    push_change(traj, state, t, &brake)
}

#[cfg(test)]
#[path = "strike_plan_jerk_tests.rs"]
mod tests;
