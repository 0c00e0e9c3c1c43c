//! One axis, acceleration-limited (jerk-unlimited): the closed forms of the strike planner.
//!
//! Every profile here is made of constant-acceleration phases with `|a| = acc_max` or
//! `a = 0` and `|v| <= vel_max`:
//!
//! - [`approach`]: from `(p0, v0)` to `(p1, v1)` in exactly `t` — accelerate to a cruise
//!   velocity `vc`, cruise, accelerate to `v1` (3 phases). The end position is a
//!   non-decreasing function of `vc` (its derivative is the cruise time), so `vc` is the
//!   unique root of a piecewise quadratic, solved in closed form;
//! - [`window_starts`]: the times at which a feasible window of [`approach`] can open (the
//!   minimum-time problem with a final velocity, and the end of a blocked interval);
//! - [`rest_to_rest`]: the time-optimal move between two points at rest (return home).
//!
//! The position extrema of such a profile are its end points, the stopping point of the
//! start state (`p0 + v0|v0|/2a`, when the first phase reverses) and the run-up point of
//! the end state (`p1 − v1|v1|/2a`, when the last phase reverses). No profile of any shape
//! with `|a| <= acc_max` avoids them in those cases, so rejecting a profile for them never
//! rejects a feasible request.

use crate::math::{Real, lit};
use crate::robot::AxisLimits;

/// Why one axis cannot do its part at the requested time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum AxisFail {
    /// The velocity change `|v1 − v0|` needs more than `t` at `acc_max`.
    TooShort,
    /// The displacement cannot be covered in `t` within the velocity and acceleration
    /// limits (too far, or too close for the speeds involved).
    Unreachable,
    /// The end state needs a run-up (a reversal before it) that leaves the travel.
    RunUp,
    /// The start state cannot stop within the travel.
    CannotStop,
}

/// The three phases of an approach: `(duration, acceleration)` each.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub(crate) struct Approach<T: Real> {
    /// Cruise velocity.
    pub vc: T,
    /// First phase: `v0 → vc`.
    pub first: (T, T),
    /// Cruise at `vc` (acceleration 0).
    pub cruise: T,
    /// Last phase: `vc → v1`.
    pub last: (T, T),
}

/// Relative tolerance of the closed forms: 64 ulp.
#[inline]
pub(crate) fn eps<T: Real>() -> T {
    lit::<T>(64.0) * T::default_epsilon()
}

/// Position tolerance of an axis: 64 ulp of its travel's scale.
#[inline]
pub(crate) fn tol_pos<T: Real>(lim: &AxisLimits<T>) -> T {
    eps::<T>() * (T::one() + lim.min.abs().max(lim.max.abs()))
}

/// `max(a, b)` for finite values (no NaN handling: plain comparison).
#[inline]
pub(crate) fn fmax<T: Real>(a: T, b: T) -> T {
    if a > b { a } else { b }
}

/// `min(a, b)` for finite values (no NaN handling: plain comparison).
#[inline]
pub(crate) fn fmin<T: Real>(a: T, b: T) -> T {
    if a < b { a } else { b }
}

/// `x · |x|`.
#[inline]
fn sq_signed<T: Real>(x: T) -> T {
    x * x.abs()
}

/// `+acc` for `to >= from`, `−acc` otherwise.
#[inline]
fn toward<T: Real>(from: T, to: T, acc: T) -> T {
    if to >= from { acc } else { -acc }
}

/// The stopping point of `(p, v)` at full deceleration `acc`. (Multiplied by the reciprocal,
/// which depends on the limit only, so that the division is off the dependency chain.)
#[inline]
pub(crate) fn stop_point<T: Real>(p: T, v: T, acc: T) -> T {
    stop_point_h(p, v, lit::<T>(0.5) / acc)
}

/// [`stop_point`] with `half_inv_acc = 1 / (2 acc)` precomputed.
#[inline]
fn stop_point_h<T: Real>(p: T, v: T, half_inv_acc: T) -> T {
    p + sq_signed(v) * half_inv_acc
}

/// Root of the upper branch: the cruise velocity `vc >= max(v0, v1)` at which the profile
/// covers `d` in `t` (before the velocity limit), or `None` if even the bang-bang profile
/// (no cruise) falls short of `d` by more than `tol`.
#[allow(clippy::too_many_arguments)]
#[inline]
fn upper_vc<T: Real>(d: T, v0: T, v1: T, t: T, acc: T, half_inv: T, vmax: T, tol: T) -> Option<T> {
    let half = lit::<T>(0.5);
    let b = half * (v0 + v1 + acc * t);
    let c = half * (v0 * v0 + v1 * v1) + acc * d;
    let mut disc = b * b - c;
    if disc < T::zero() {
        // f(b) = (b² − (v0² + v1²)/2)/acc = d + disc/acc.
        if disc < -acc * tol {
            return None;
        }
        disc = T::zero();
    }
    let sq = disc.sqrt();
    // The smaller root, without cancellation.
    let vc = if b > T::zero() { c / (b + sq) } else { b - sq };
    let m = fmax(v0, v1);
    let vc = fmin(fmax(vc, m), fmax(b, m));
    if vc <= vmax {
        return Some(vc);
    }
    // Beyond the velocity limit: acceptable only within the tolerance (f is monotone).
    let f_vmax = vmax * t - ((vmax - v0) * (vmax - v0) + (vmax - v1) * (vmax - v1)) * half_inv;
    (d <= f_vmax + tol).then_some(vmax)
}

/// From `(p0, v0)` to `(p1, v1)` in exactly `t` with `|a| <= acc_max`, `|v| <= vel_max`
/// and the travel `[min, max]` (see the module docs). `v0`, `v1` must be within the
/// velocity limit and `p0`, `p1` within the travel (the caller checks).
#[inline]
pub(crate) fn approach<T: Real>(
    p0: T,
    v0: T,
    p1: T,
    v1: T,
    t: T,
    lim: &AxisLimits<T>,
) -> Result<Approach<T>, AxisFail> {
    let acc = lim.acc_max;
    // One division per axis: the closed forms multiply by the reciprocals.
    let inv = T::one() / acc;
    let half_inv = lit::<T>(0.5) * inv;
    let vmax = lim.vel_max;
    let e = eps::<T>();
    let tol_t = e * (T::one() + t.abs());
    // Independent of `t`, so that feasibility does not change with `t` through rounding.
    let tol_p = tol_pos(lim);
    let (lo, hi) = if v0 <= v1 { (v0, v1) } else { (v1, v0) };
    let t0 = (hi - lo) * inv;
    // (Also refuses a non-finite `t`.)
    if !t.is_finite() || t < t0 - tol_t {
        return Err(AxisFail::TooShort);
    }
    let dt = if t > t0 { t - t0 } else { T::zero() };
    let d = p1 - p0;
    let w = (hi - lo) * (hi - lo) * half_inv;
    let f_hi = hi * t - w;
    let f_lo = lo * t + w;
    let vc = if d > f_hi {
        upper_vc(d, v0, v1, t, acc, half_inv, vmax, tol_p).ok_or(AxisFail::Unreachable)?
    } else if d < f_lo {
        -upper_vc(-d, -v0, -v1, t, acc, half_inv, vmax, tol_p).ok_or(AxisFail::Unreachable)?
    } else if dt > T::zero() {
        // Between v0 and v1 the end position is linear in vc.
        fmin(fmax((d - (hi * hi - lo * lo) * half_inv) / dt, lo), hi)
    } else {
        lo
    };
    if !vc.is_finite() {
        return Err(AxisFail::Unreachable);
    }
    // Reversals: the stopping point of the start, the run-up point of the end.
    if v0 * vc < T::zero() && !lim.contains(stop_point_h(p0, v0, half_inv), tol_p) {
        return Err(AxisFail::CannotStop);
    }
    if vc * v1 < T::zero() && !lim.contains(stop_point_h(p1, -v1, half_inv), tol_p) {
        return Err(AxisFail::RunUp);
    }
    let t_first = (vc - v0).abs() * inv;
    let t_last = (v1 - vc).abs() * inv;
    let cruise = t - t_first - t_last;
    if cruise < -tol_t {
        return Err(AxisFail::Unreachable);
    }
    Ok(Approach {
        vc,
        first: (t_first, toward(v0, vc, acc)),
        cruise: if cruise > T::zero() {
            cruise
        } else {
            T::zero()
        },
        last: (t_last, toward(vc, v1, acc)),
    })
}

/// The times `>= 0` at which a feasible window of [`approach`] can open for this axis:
/// the shortest time of the velocity change, and the first time the reachable interval
/// covers `p1` from above and from below. Any feasible time is at or after one of them, and
/// the earliest feasible time at or after a given instant is that instant or one of these.
pub(crate) fn window_starts<T: Real>(p0: T, v0: T, p1: T, v1: T, lim: &AxisLimits<T>) -> [T; 3] {
    let acc = lim.acc_max;
    let d = p1 - p0;
    let t0 = (v1 - v0).abs() / acc;
    [
        t0,
        reach_time(d, v0, v1, lim),
        reach_time(-d, -v0, -v1, lim),
    ]
}

/// The time at which the largest displacement reachable with end velocity `v1`
/// (accelerate, cruise at most at `vel_max`, decelerate) grows through `d`, on its
/// increasing branch; 0 if it is always at least `d`.
fn reach_time<T: Real>(d: T, v0: T, v1: T, lim: &AxisLimits<T>) -> T {
    let two = lit::<T>(2.0);
    let acc = lim.acc_max;
    let vmax = lim.vel_max;
    let c = lit::<T>(0.5) * (v0 * v0 + v1 * v1) + acc * d;
    if c < T::zero() {
        return T::zero();
    }
    let vp = c.sqrt();
    let t = if vp <= vmax {
        (two * vp - v0 - v1) / acc
    } else {
        (d + ((vmax - v0) * (vmax - v0) + (vmax - v1) * (vmax - v1)) / (two * acc)) / vmax
    };
    t.max(T::zero())
}

/// The time-optimal move from rest at `from` to rest at `to`: `(t_acc, t_cruise, acc)`,
/// accelerate for `t_acc` at `acc`, cruise for `t_cruise` at `acc · t_acc`, decelerate.
pub(crate) fn rest_to_rest<T: Real>(from: T, to: T, lim: &AxisLimits<T>) -> (T, T, T) {
    let acc = lim.acc_max;
    let vmax = lim.vel_max;
    let inv = T::one() / acc;
    let d = (to - from).abs();
    let a = toward(from, to, acc);
    if d * acc <= vmax * vmax {
        ((d * inv).sqrt(), T::zero(), a)
    } else {
        (vmax * inv, d / vmax - vmax * inv, a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn end_of(p0: f64, v0: f64, a: &Approach<f64>) -> (f64, f64) {
        let (mut p, mut v) = (p0, v0);
        for (dt, acc) in [a.first, (a.cruise, 0.0), a.last] {
            p += v * dt + 0.5 * acc * dt * dt;
            v += acc * dt;
        }
        (p, v)
    }

    #[test]
    fn approach_hits_in_every_region() {
        let lim = AxisLimits::<f64>::new(-10.0, 10.0, 4.0, 20.0);
        // (p0, v0, p1, v1, t): upper branch, lower branch, between v0 and v1, velocity limit.
        for (p0, v0, p1, v1, t) in [
            (0.0, 0.0, 1.0, 2.0, 0.8),
            (0.0, 1.0, -0.5, -1.0, 0.6),
            (0.0, -1.0, 0.1, 2.0, 0.5),
            (0.0, 0.0, 2.0, 0.0, 0.7),
            (0.0, 3.0, 0.3, 3.0, 0.5),
        ] {
            let a = approach(p0, v0, p1, v1, t, &lim).expect("feasible");
            let (p, v) = end_of(p0, v0, &a);
            assert!(
                (p - p1).abs() < 1e-12 && (v - v1).abs() < 1e-12,
                "{p} {v} {a:?}"
            );
            let total = a.first.0 + a.cruise + a.last.0;
            assert!((total - t).abs() < 1e-12 && a.vc.abs() <= 4.0);
        }
        // 2 m in 0.5 s at 4 m/s is out of reach.
        assert_eq!(
            approach(0.0, 0.0, 2.0, 0.0, 0.5, &lim),
            Err(AxisFail::Unreachable)
        );
        assert_eq!(
            approach(0.0, -2.0, 0.0, 2.0, 0.1, &lim),
            Err(AxisFail::TooShort)
        );
    }

    #[test]
    fn run_up_outside_the_travel_is_refused() {
        let lim = AxisLimits::<f64>::new(0.0, 1.5, 4.0, 20.0);
        // Reach y = 0.05 m at 2 m/s from rest at 0: needs a run-up of 0.1 m behind 0.05.
        assert_eq!(
            approach(0.0, 0.0, 0.05, 2.0, 0.5, &lim),
            Err(AxisFail::RunUp)
        );
    }

    #[test]
    fn window_starts_match_the_rest_to_rest_minimum() {
        let lim = AxisLimits::<f64>::new(-10.0, 10.0, 4.0, 20.0);
        // 0.2 m rest to rest: 2 sqrt(0.2/20) = 0.2 s.
        let w = window_starts(0.0, 0.0, 0.2, 0.0, &lim);
        assert!((w[1] - 0.2).abs() < 1e-12);
        let (ta, tc, a) = rest_to_rest(0.0, 0.2, &lim);
        assert!((ta - 0.1).abs() < 1e-12 && tc == 0.0 && a == 20.0);
        // 2 m: 0.2 s ramps + 0.3 s cruise.
        let (ta, tc, _) = rest_to_rest(0.0, -2.0, &lim);
        assert!((ta - 0.2).abs() < 1e-12 && (tc - 0.3).abs() < 1e-12);
        let w = window_starts(0.0, 0.0, 2.0, 0.0, &lim);
        assert!((w[1] - 0.7).abs() < 1e-12);
    }
}
