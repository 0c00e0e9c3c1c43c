//! One axis, jerk-limited: the closed forms and the solver of the strike planner for an
//! axis with `jerk_max = Some(j)`.
//!
//! The profile family is Ruckig's idea of building a time-fixed profile from time-optimal
//! pieces (Berscheid & Kröger 2021, "Jerk-limited real-time trajectory generation with
//! arbitrary target states"), specialised to a target with zero acceleration:
//!
//! - [`change`]: the time-optimal jerk-limited velocity change `(v0, a0) → (v1, 0)` with
//!   `|a| <= acc_max`, `|j| <= jerk_max` — a triangular or trapezoidal acceleration pulse
//!   (≤ 3 constant-jerk phases), including the case where `a0` overshoots `v1` and the
//!   acceleration must reverse;
//! - [`approach`]: from `(p0, v0, a0)` to `(p1, v1, 0)` in exactly `t` — change to a cruise
//!   velocity `vc`, cruise, change to `v1` (≤ 7 phases). With `g(vc) = t1 + t3` the time of
//!   the two changes, the domain `{vc : g(vc) <= t, |vc| <= vel_max}` is one or two
//!   intervals (`g` decreases below `min(vs, v1)`, increases above `max(vs, v1)`, `vs` the
//!   velocity at which `a0` settles, and is concave between, as a sum of square roots of
//!   affine functions and linear parts), found by bounded bisection; on each, the covered
//!   distance `f(vc) = vc·t − A1 − A3` is non-decreasing (`df/dvc >= t − g`), and
//!   `f(vc) = p1 − p0` is solved by bounded bisection;
//! - [`rest_to_rest`]: the time-optimal move between two points at rest (≤ 7 phases, closed
//!   form: the peak velocity is `vel_max`, `cbrt(d² j / 4)` or the root of a quadratic).
//!
//! Travel: the position extrema of every phase (the zeros of its quadratic velocity) are
//! checked against `[min, max]`. Unlike the acceleration-limited case this is a check of
//! the chosen profile, not a proof that no other profile fits (see `docs/planning.md` for
//! the measured refusal rate of reachable requests).
//!
//! Every loop is bounded by [`MAX_ITER`] iterations.

use super::axis_profile::{AxisFail, tol_pos};
use crate::math::{Real, lit};
use crate::robot::AxisLimits;

/// Iteration cap of every bisection.
pub(crate) const MAX_ITER: usize = 100;

/// One constant-jerk phase.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Phase<T: Real> {
    /// Duration, s (>= 0).
    pub dur: T,
    /// Jerk during the phase.
    pub jerk: T,
    /// Acceleration at the end of the phase, exact by construction (the builder snaps onto
    /// it, so that rounding in the durations does not leave a residual acceleration that a
    /// long cruise would integrate).
    pub a_end: T,
}

/// A time-optimal jerk-limited velocity change to a state with zero acceleration: jerk
/// `dir · j` (raise the acceleration to `dir · peak`), hold, jerk `−dir · j` back to 0.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Change<T: Real> {
    /// The three phases (some may have zero duration).
    pub phases: [Phase<T>; 3],
    /// Peak acceleration magnitude of the pulse (0 when there is none).
    pub peak: T,
    /// `+1` when the pulse is positive, `−1` when negative.
    pub dir: T,
    /// The target velocity.
    pub v_to: T,
}

impl<T: Real> Change<T> {
    /// Total duration, s.
    #[inline]
    pub fn duration(&self) -> T {
        self.phases.iter().fold(T::zero(), |acc, ph| acc + ph.dur)
    }

    /// Displacement of the change when started in `(v0, a0)`.
    #[inline]
    pub fn displacement(&self, v0: T, a0: T) -> T {
        let half = lit::<T>(0.5);
        let sixth = lit::<T>(1.0 / 6.0);
        let (mut x, mut v, mut a) = (T::zero(), v0, a0);
        for ph in &self.phases {
            let tau = ph.dur;
            x += tau * (v + tau * (half * a + tau * sixth * ph.jerk));
            v += tau * (a + half * ph.jerk * tau);
            a = ph.a_end;
        }
        x
    }
}

/// The velocity reached when the acceleration `a0` is brought to 0 at full jerk.
#[inline]
pub(crate) fn settle_velocity<T: Real>(v0: T, a0: T, jerk: T) -> T {
    v0 + a0 * a0.abs() / (lit::<T>(2.0) * jerk)
}

/// The time-optimal change `(v0, a0) → (v1, 0)` with `|a| <= acc`, `|j| <= jerk`
/// (`|a0| <= acc` is the caller's). The velocity between the ends stays in the hull of
/// `v0`, `v1` and [`settle_velocity`]`(v0, a0)`.
#[inline]
pub(crate) fn change<T: Real>(v0: T, a0: T, v1: T, acc: T, jerk: T) -> Change<T> {
    let half = lit::<T>(0.5);
    let two = lit::<T>(2.0);
    let dir = if v1 >= settle_velocity(v0, a0, jerk) {
        T::one()
    } else {
        -T::one()
    };
    let a = dir * a0;
    let dv = dir * (v1 - v0);
    let mut peak = (jerk * dv + half * a * a).max(T::zero()).sqrt();
    let mut hold = T::zero();
    if peak > acc {
        peak = acc;
        hold = ((dv - (two * acc * acc - a * a) / (two * jerk)) / acc).max(T::zero());
    }
    Change {
        phases: [
            Phase {
                dur: ((peak - a) / jerk).max(T::zero()),
                jerk: dir * jerk,
                a_end: dir * peak,
            },
            Phase {
                dur: hold,
                jerk: T::zero(),
                a_end: dir * peak,
            },
            Phase {
                dur: peak / jerk,
                jerk: -dir * jerk,
                a_end: T::zero(),
            },
        ],
        peak,
        dir,
        v_to: v1,
    }
}

/// Most phases of an approach profile: two members of 7 phases blended (≤ 13).
pub(crate) const PROFILE_PHASES: usize = 14;

/// An approach: constant-jerk phases from the start state, `len` of them used.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Profile<T: Real> {
    /// The phases (the first `len`).
    pub phases: [Phase<T>; PROFILE_PHASES],
    /// Number of phases used.
    pub len: usize,
}

impl<T: Real> Profile<T> {
    /// Appends a phase (skipped when `dur <= 0`; dropped beyond the capacity, which the
    /// constructions here never reach).
    #[inline]
    fn push(&mut self, dur: T, jerk: T, a_end: T) {
        if dur > T::zero()
            && let Some(slot) = self.phases.get_mut(self.len)
        {
            *slot = Phase { dur, jerk, a_end };
            self.len += 1;
        }
    }

    /// Appends the phases of a change.
    #[inline]
    fn push_change(&mut self, c: &Change<T>) {
        for ph in &c.phases {
            self.push(ph.dur, ph.jerk, ph.a_end);
        }
    }

    /// The phases used.
    pub fn used(&self) -> &[Phase<T>] {
        self.phases.get(..self.len).unwrap_or(&[])
    }

    /// `true` when the profile started in `(p0, v0, a0)` stays in `[lo, hi]`.
    fn inside(&self, p0: T, v0: T, a0: T, lo: T, hi: T) -> bool {
        let half = lit::<T>(0.5);
        let sixth = lit::<T>(1.0 / 6.0);
        let (mut p, mut v, mut a) = (p0, v0, a0);
        for ph in self.used() {
            if !phase_inside(p, v, a, ph.jerk, ph.dur, lo, hi) {
                return false;
            }
            let tau = ph.dur;
            p += tau * (v + tau * (half * a + tau * sixth * ph.jerk));
            v += tau * (a + half * ph.jerk * tau);
            a = ph.a_end;
        }
        true
    }
}

/// `λ·a + (1 − λ)·b`: the jerk of the blend is the blend of the jerks, on the union of the
/// phase boundaries. Both start in the same state and last the same time, so the blend is
/// admissible (the limits are convex and the motion is linear in the jerk) and ends in the
/// blend of the two end states.
fn blend<T: Real>(a: &Profile<T>, b: &Profile<T>, lam: T, a0: T) -> Profile<T> {
    let mut out = Profile::default();
    let (pa, pb) = (a.used(), b.used());
    let (mut i, mut j) = (0usize, 0usize);
    let dur = |p: &[Phase<T>], k: usize| p.get(k).map_or(T::zero(), |ph| ph.dur);
    let jerk = |p: &[Phase<T>], k: usize| p.get(k).map_or(T::zero(), |ph| ph.jerk);
    let a_end = |p: &[Phase<T>], k: usize, prev: T| p.get(k).map_or(prev, |ph| ph.a_end);
    // Remaining time in the current phase of each, and the acceleration at its start.
    let (mut ra, mut rb) = (dur(pa, 0), dur(pb, 0));
    let (mut sa, mut sb) = (a0, a0);
    let (mut ea, mut eb) = (T::zero(), T::zero());
    let mu = T::one() - lam;
    for _ in 0..(PROFILE_PHASES + 2) {
        if i >= pa.len() && j >= pb.len() {
            break;
        }
        let (ja, jb) = (jerk(pa, i), jerk(pb, j));
        let a_done = j >= pb.len() || (i < pa.len() && ra <= rb);
        let b_done = i >= pa.len() || (j < pb.len() && rb <= ra);
        let step = if a_done { ra } else { rb };
        let acc_a = if a_done {
            a_end(pa, i, sa)
        } else {
            sa + ja * (ea + step)
        };
        let acc_b = if b_done {
            a_end(pb, j, sb)
        } else {
            sb + jb * (eb + step)
        };
        out.push(step, lam * ja + mu * jb, lam * acc_a + mu * acc_b);
        if a_done {
            sa = acc_a;
            ea = T::zero();
            i += 1;
            ra = dur(pa, i);
        } else {
            ra -= step;
            ea += step;
        }
        if b_done {
            sb = acc_b;
            eb = T::zero();
            j += 1;
            rb = dur(pb, j);
        } else {
            rb -= step;
            eb += step;
        }
    }
    out
}

/// Bisection between `f_end` (where `pred` is false) and `t_end` (where it is true), in
/// either order, to width `tol` or at most [`MAX_ITER`] halvings. Returns `(false side,
/// true side)`.
#[inline]
pub(crate) fn bisect<T: Real>(
    mut f_end: T,
    mut t_end: T,
    tol: T,
    pred: impl Fn(T) -> bool,
) -> (T, T) {
    let half = lit::<T>(0.5);
    for _ in 0..MAX_ITER {
        if (t_end - f_end).abs() <= tol {
            break;
        }
        let mid = (f_end + t_end) * half;
        if mid == f_end || mid == t_end {
            break;
        }
        if pred(mid) {
            t_end = mid;
        } else {
            f_end = mid;
        }
    }
    (f_end, t_end)
}

/// Safeguarded regula falsi (the Illinois variant) between `x_f`, where `f > 0`, and `x_t`,
/// where `f <= 0`, in either order, to width `tol` or at most [`MAX_ITER`] steps; a step
/// that would leave the bracket is a bisection. Returns `(f > 0 side, f <= 0 side)`. Used
/// where `f` is continuous and piecewise smooth: it converges in ~10 steps instead of ~50.
pub(crate) fn root<T: Real>(mut x_f: T, mut x_t: T, tol: T, f: impl Fn(T) -> T) -> (T, T) {
    let half = lit::<T>(0.5);
    let mut ff = f(x_f);
    let mut ft = f(x_t);
    if !(ff > T::zero() && ft <= T::zero()) {
        return (x_f, x_t);
    }
    let mut side = 0i8;
    for _ in 0..MAX_ITER {
        if (x_t - x_f).abs() <= tol {
            break;
        }
        let (lo, hi) = (x_f.min(x_t), x_f.max(x_t));
        let mut x = x_t - ft * (x_t - x_f) / (ft - ff);
        if !(x > lo && x < hi) {
            x = (x_f + x_t) * half;
            if !(x > lo && x < hi) {
                break;
            }
        }
        let fx = f(x);
        if fx <= T::zero() {
            x_t = x;
            ft = fx;
            if side < 0 {
                ff *= half;
            }
            side = -1;
            if fx == T::zero() {
                break;
            }
        } else {
            x_f = x;
            ff = fx;
            if side > 0 {
                ft *= half;
            }
            side = 1;
        }
    }
    (x_f, x_t)
}

/// Velocity resolution of the bisections on `vc`.
#[inline]
fn tol_vc<T: Real>(vmax: T) -> T {
    lit::<T>(4.0) * T::default_epsilon() * (T::one() + vmax)
}

/// The one or two intervals of cruise velocities whose two changes fit in `t` (to
/// rounding), within `±vel_max`.
fn domain<T: Real>(v0: T, a0: T, v1: T, t: T, lim: &AxisLimits<T>, jerk: T) -> [Option<(T, T)>; 2] {
    let acc = lim.acc_max;
    let vmax = lim.vel_max;
    // No tolerance: every cruise velocity of the domain leaves a cruise >= 0 (to rounding),
    // so that the profile ends at `t` (a tolerance here is an error in the hit, ~v·tol).
    let tt = t;
    let tol = tol_vc(vmax);
    let excess = |x: T| {
        change(v0, a0, x, acc, jerk).duration() + change(x, T::zero(), v1, acc, jerk).duration()
            - tt
    };
    let ok = |x: T| excess(x) <= T::zero();
    let vs = settle_velocity(v0, a0, jerk).max(-vmax).min(vmax);
    let (lo, hi) = (vs.min(v1), vs.max(v1));
    let left = || {
        if ok(-vmax) {
            -vmax
        } else {
            root(-vmax, lo, tol, excess).1
        }
    };
    let right = || {
        if ok(vmax) {
            vmax
        } else {
            root(vmax, hi, tol, excess).1
        }
    };
    match (ok(lo), ok(hi)) {
        (true, true) => {
            // g is concave on [lo, hi]: find its maximum by the sign of g'. With `p` the
            // peaks of the two pulses, g' = ±(1/p1 − 1/p3), `+` when vs <= v1 (both pulses
            // positive on [vs, v1]), `−` otherwise.
            let rising = vs <= v1;
            // > 0 before the maximum, <= 0 after it.
            let slope = |x: T| {
                let p1 = change(v0, a0, x, acc, jerk).peak;
                let p3 = change(x, T::zero(), v1, acc, jerk).peak;
                if rising { p3 - p1 } else { p1 - p3 }
            };
            let m = if slope(lo) <= T::zero() {
                lo
            } else if slope(hi) > T::zero() {
                hi
            } else {
                root(lo, hi, tol, slope).1
            };
            if ok(m) {
                [Some((left(), right())), None]
            } else {
                let x1 = root(m, lo, tol, excess).1;
                let x2 = root(m, hi, tol, excess).1;
                [Some((left(), x1)), Some((x2, right()))]
            }
        }
        (true, false) => [Some((left(), root(hi, lo, tol, excess).1)), None],
        (false, true) => [Some((root(lo, hi, tol, excess).1, right())), None],
        (false, false) => [None, None],
    }
}

/// `true` when the constant-jerk phase from `(p, v, a)` with jerk `j` for `dur` stays in
/// `[lo, hi]`: its ends and the zeros of its velocity.
pub(crate) fn phase_inside<T: Real>(p: T, v: T, a: T, j: T, dur: T, lo: T, hi: T) -> bool {
    let half = lit::<T>(0.5);
    let sixth = lit::<T>(1.0 / 6.0);
    let pos = |s: T| p + s * (v + s * (half * a + s * sixth * j));
    let inside = |s: T| {
        if s > T::zero() && s <= dur {
            let x = pos(s);
            x >= lo && x <= hi
        } else {
            true
        }
    };
    if !(p >= lo && p <= hi && inside(dur)) {
        return false;
    }
    // v + a s + (j/2) s² = 0.
    let (qa, qb, qc) = (half * j, a, v);
    if qa == T::zero() {
        return qb == T::zero() || inside(-qc / qb);
    }
    let disc = qb * qb - lit::<T>(4.0) * qa * qc;
    if disc < T::zero() {
        return true;
    }
    let sq = disc.sqrt();
    let q = -half * (qb + if qb >= T::zero() { sq } else { -sq });
    let r1 = q / qa;
    inside(r1) && (q == T::zero() || inside(qc / q))
}

/// Walks the phases of `c` from `(p, v, a)`; `false` if one leaves `[lo, hi]`. Advances
/// the state.
fn change_inside<T: Real>(c: &Change<T>, st: &mut (T, T, T), lo: T, hi: T) -> bool {
    let half = lit::<T>(0.5);
    let sixth = lit::<T>(1.0 / 6.0);
    for ph in &c.phases {
        let (p, v, a) = *st;
        if !phase_inside(p, v, a, ph.jerk, ph.dur, lo, hi) {
            return false;
        }
        let tau = ph.dur;
        *st = (
            p + tau * (v + tau * (half * a + tau * sixth * ph.jerk)),
            v + tau * (a + half * ph.jerk * tau),
            ph.a_end,
        );
    }
    st.1 = c.v_to;
    st.2 = T::zero();
    true
}

/// `true` when the change `c` started in `(p0, v0, a0)` stays within the travel (to the
/// axis's tolerance).
pub(crate) fn change_in_travel<T: Real>(
    c: &Change<T>,
    p0: T,
    v0: T,
    a0: T,
    lim: &AxisLimits<T>,
) -> bool {
    let tol = tol_pos(lim);
    change_inside(c, &mut (p0, v0, a0), lim.min - tol, lim.max + tol)
}

/// The hesitation members: ramp the acceleration from `a0` towards 0 for `τ <= τ0 =
/// |a0|/j`, or all the way and then pause (cruise) at the settle velocity `vs` for
/// `τ − τ0`; then the time-optimal change to `(v1, 0)`; then a cruise at `v1` to exactly
/// `t`. `τ = 0` is the time-optimal change, the largest `τ` leaves no final cruise. They
/// reach what the cruise members cannot near the minimum time (a late or paused velocity
/// change, e.g. close to the end of the travel).
#[derive(Clone, Copy, Debug)]
struct Hesitation<T: Real> {
    v0: T,
    a0: T,
    v1: T,
    t: T,
    acc: T,
    /// Jerk of the ramp, `−sign(a0) · jerk_max`.
    j: T,
    jerk: T,
    /// `|a0| / jerk_max`.
    tau0: T,
    /// The largest `τ`.
    tau_max: T,
}

impl<T: Real> Hesitation<T> {
    fn new(v0: T, a0: T, v1: T, t: T, lim: &AxisLimits<T>, jerk: T) -> Option<Self> {
        let mut me = Self {
            v0,
            a0,
            v1,
            t,
            acc: lim.acc_max,
            j: if a0 > T::zero() { -jerk } else { jerk },
            jerk,
            tau0: a0.abs() / jerk,
            tau_max: T::zero(),
        };
        if me.duration(T::zero()) > t {
            return None;
        }
        let at_vs = me.duration(me.tau0);
        me.tau_max = if at_vs <= t {
            me.tau0 + (t - at_vs)
        } else {
            let tol = lit::<T>(4.0) * T::default_epsilon() * (T::one() + me.tau0);
            root(me.tau0, T::zero(), tol, |x| me.duration(x) - t).1
        };
        Some(me)
    }

    /// State after the ramp (and pause) of `tau`.
    #[inline]
    fn state(&self, tau: T) -> (T, T) {
        let half = lit::<T>(0.5);
        let r = tau.min(self.tau0);
        let a = if tau >= self.tau0 {
            T::zero()
        } else {
            self.a0 + self.j * r
        };
        (self.v0 + r * (self.a0 + half * self.j * r), a)
    }

    /// Time of ramp, pause and change (without the final cruise).
    #[inline]
    fn duration(&self, tau: T) -> T {
        let (v, a) = self.state(tau);
        tau + change(v, a, self.v1, self.acc, self.jerk).duration()
    }

    /// Displacement of the member `tau`.
    #[inline]
    fn displacement(&self, tau: T) -> T {
        let half = lit::<T>(0.5);
        let sixth = lit::<T>(1.0 / 6.0);
        let r = tau.min(self.tau0);
        let (v, a) = self.state(tau);
        let c = change(v, a, self.v1, self.acc, self.jerk);
        let x = r * (self.v0 + r * (half * self.a0 + r * sixth * self.j)) + v * (tau - r);
        x + c.displacement(v, a) + self.v1 * (self.t - tau - c.duration())
    }

    /// The member `tau`.
    fn profile(&self, tau: T) -> Profile<T> {
        let r = tau.min(self.tau0);
        let (v, a) = self.state(tau);
        let c = change(v, a, self.v1, self.acc, self.jerk);
        let mut p = Profile::default();
        p.push(r, self.j, a);
        p.push(tau - r, T::zero(), T::zero());
        p.push_change(&c);
        p.push(self.t - tau - c.duration(), T::zero(), T::zero());
        p
    }
}

/// The displacement of the cruise member `vc` (see [`member`]).
#[inline]
fn member_f<T: Real>(v0: T, a0: T, vc: T, v1: T, t: T, acc: T, jerk: T) -> T {
    let first = change(v0, a0, vc, acc, jerk);
    let last = change(vc, T::zero(), v1, acc, jerk);
    let cruise = t - first.duration() - last.duration();
    first.displacement(v0, a0) + last.displacement(vc, T::zero()) + vc * cruise
}

/// A cruise member: change to `vc`, cruise, change to `v1`, and its displacement.
#[inline]
fn member<T: Real>(v0: T, a0: T, vc: T, v1: T, t: T, acc: T, jerk: T) -> (Profile<T>, T) {
    let first = change(v0, a0, vc, acc, jerk);
    let last = change(vc, T::zero(), v1, acc, jerk);
    let cruise = t - first.duration() - last.duration();
    let f = first.displacement(v0, a0) + last.displacement(vc, T::zero()) + vc * cruise;
    let mut p = Profile::default();
    p.push_change(&first);
    p.push(cruise, T::zero(), T::zero());
    p.push_change(&last);
    (p, f)
}

/// From `(p0, v0, a0)` to `(p1, v1, 0)` in exactly `t` within the axis's limits and jerk
/// `jerk` (see the module docs). `|v0|, |v1| <= vel_max`, `|a0| <= acc_max`, `p0, p1` in the
/// travel and `|settle_velocity(v0, a0)| <= vel_max` are the caller's.
///
/// First a single cruise member whose displacement is `p1 − p0`; else the blend of the two
/// members (interval ends of the domain, or the hesitation member) whose displacements
/// bracket it most tightly and that stay in the travel.
#[allow(clippy::too_many_arguments)]
pub(crate) fn approach<T: Real>(
    p0: T,
    v0: T,
    a0: T,
    p1: T,
    v1: T,
    t: T,
    lim: &AxisLimits<T>,
    jerk: T,
) -> Result<Profile<T>, AxisFail> {
    if !(t.is_finite() && t > T::zero()) {
        return Err(AxisFail::TooShort);
    }
    let acc = lim.acc_max;
    let tol_p = tol_pos(lim);
    let d = p1 - p0;
    let f_of = |vc: T| member_f(v0, a0, vc, v1, t, acc, jerk);
    let doms = domain(v0, a0, v1, t, lim, jerk);
    if doms.iter().all(Option::is_none) {
        return Err(AxisFail::TooShort);
    }
    let lo = lim.min - tol_p;
    let hi = lim.max + tol_p;
    let tol = tol_vc(lim.vel_max);
    let mut fail = AxisFail::Unreachable;
    // Cruise velocities at the interval ends and their displacements.
    let mut ends: [Option<(T, T)>; 4] = [None; 4];
    for (k, (a, b)) in doms.into_iter().flatten().enumerate() {
        let fa = f_of(a);
        let fb = f_of(b);
        if let Some(slot) = ends.get_mut(2 * k) {
            *slot = Some((a, fa));
        }
        if let Some(slot) = ends.get_mut(2 * k + 1) {
            *slot = Some((b, fb));
        }
        if !(d >= fa.min(fb) - tol_p && d <= fa.max(fb) + tol_p) {
            continue;
        }
        let up = fb >= fa;
        let vc = if (d <= fa) == up {
            a
        } else if (d >= fb) == up {
            b
        } else {
            let sgn = if up { T::one() } else { -T::one() };
            let (x0, x1) = root(a, b, tol, |x| sgn * (d - f_of(x)));
            // The end closer to d.
            if (f_of(x0) - d).abs() <= (f_of(x1) - d).abs() {
                x0
            } else {
                x1
            }
        };
        let first = change(v0, a0, vc, acc, jerk);
        if !change_inside(&first, &mut (p0, v0, a0), lo, hi) {
            fail = AxisFail::CannotStop;
            continue;
        }
        let (prof, _) = member(v0, a0, vc, v1, t, acc, jerk);
        if !prof.inside(p0, v0, a0, lo, hi) {
            fail = AxisFail::RunUp;
            continue;
        }
        return Ok(prof);
    }
    let hes = Hesitation::new(v0, a0, v1, t, lim, jerk);
    if let Some(h) = &hes {
        let (f0, f1) = (h.displacement(T::zero()), h.displacement(h.tau_max));
        if d >= f0.min(f1) - tol_p && d <= f0.max(f1) + tol_p {
            let up = f1 >= f0;
            let tol_t = lit::<T>(4.0) * T::default_epsilon() * (T::one() + h.tau_max);
            let sgn = if up { T::one() } else { -T::one() };
            let (x0, x1) = root(T::zero(), h.tau_max, tol_t, |x| {
                sgn * (d - h.displacement(x))
            });
            let tau = if (h.displacement(x0) - d).abs() <= (h.displacement(x1) - d).abs() {
                x0
            } else {
                x1
            };
            let prof = h.profile(tau);
            if prof.inside(p0, v0, a0, lo, hi) {
                return Ok(prof);
            }
        }
    }
    // Blends of a member below d and one above it: the tightest pair whose blend stays in
    // the travel (a blend can stay inside although one of its members leaves it).
    let mut cands: [Option<(Profile<T>, T)>; 5] = [None; 5];
    for (slot, (vc, f)) in cands.iter_mut().zip(ends.into_iter().flatten()) {
        *slot = Some((member(v0, a0, vc, v1, t, acc, jerk).0, f));
    }
    if let (Some(slot), Some(h)) = (cands.get_mut(4), &hes) {
        *slot = Some((h.profile(h.tau_max), h.displacement(h.tau_max)));
    }
    let mut best: Option<(Profile<T>, T)> = None;
    for (pb, fb) in cands.iter().flatten().filter(|(_, f)| *f <= d) {
        for (pa, fa) in cands.iter().flatten().filter(|(_, f)| *f >= d) {
            let gap = *fa - *fb;
            if best.is_some_and(|(_, g)| gap >= g) {
                continue;
            }
            let lam = if gap > T::zero() {
                (*fa - d) / gap
            } else {
                T::one()
            };
            let bl = blend(pb, pa, lam.max(T::zero()).min(T::one()), a0);
            if bl.inside(p0, v0, a0, lo, hi) {
                best = Some((bl, gap));
            }
        }
    }
    best.map(|(p, _)| p).ok_or(fail)
}

/// The time-optimal jerk-limited move from rest at `from` to rest at `to`:
/// `(up, cruise_s, down)`, the change to the peak velocity, the cruise, the change to rest.
pub(crate) fn rest_to_rest<T: Real>(
    from: T,
    to: T,
    lim: &AxisLimits<T>,
    jerk: T,
) -> (Change<T>, T, Change<T>) {
    let two = lit::<T>(2.0);
    let four = lit::<T>(4.0);
    let acc = lim.acc_max;
    let vmax = lim.vel_max;
    let d = (to - from).abs();
    let s = if to >= from { T::one() } else { -T::one() };
    // Rest to rest with peak vp and no cruise covers vp · t(vp).
    let t_of = |vp: T| change(T::zero(), T::zero(), vp, acc, jerk).duration();
    let (vp, cruise) = if vmax * t_of(vmax) <= d {
        (vmax, (d - vmax * t_of(vmax)) / vmax)
    } else {
        let ta = acc / jerk;
        let vp = if two * acc * ta * ta >= d {
            (d * d * jerk / four).cbrt()
        } else {
            two * d / (ta + (ta * ta + four * d / acc).sqrt())
        };
        (vp.min(vmax), T::zero())
    };
    let up = change(T::zero(), T::zero(), s * vp, acc, jerk);
    let down = change(s * vp, T::zero(), T::zero(), acc, jerk);
    (up, cruise.max(T::zero()), down)
}

#[cfg(test)]
#[path = "jerk_profile_tests.rs"]
mod tests;
