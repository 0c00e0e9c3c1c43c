//! The one crossing search on the predicted flight: where a linear functional of the ball's
//! position, `g(p) = c·p − target`, reaches 0 inside one integration step.
//!
//! The start is the root of the cubic Hermite interpolant of `g` over the step (its values
//! and rates at both ends, [`hermite_root`]); then safeguarded Newton on the sub-step length
//! τ ∈ [0, h]: each iterate is an exact sub-step of the model from the step's start (the
//! rollout's own step: slide for the contact dwell left, RK4, a table bounce when one falls
//! inside), the slope is the velocity along `c`, and a step leaving the bracket is replaced
//! by bisection. So a crossing lies on the same path the rollout integrates, not on an
//! interpolation between grid points. The backward flight (a ball that has bounced already,
//! integrated back to its take-off) runs the same search with τ counted backwards.

use crate::ball::{BallModel, BallState, Rollout, RolloutOptions, rk4_step};
use crate::math::{Real, Vec3, hermite_root, lit};

/// Iteration cap of the Hermite start inside a step.
const HERMITE_ITERATIONS: u32 = 6;

/// Iteration cap of the exact search (the strike candidates: typically one or two
/// sub-steps).
pub const LOCATE_ITERATIONS: u32 = 24;

/// A point of the predicted flight: the time, the state (frame T) and the table contact time
/// left (after a bounce the ball slides on the top for the dwell before it takes off).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct FlightPoint<T: Real> {
    /// Time, s (the clock of the state handed in).
    pub t_s: T,
    /// Ball state, frame T.
    pub state: BallState<T>,
    /// Table contact left, s (0 in flight).
    pub dwell_left_s: T,
}

impl<T: Real> FlightPoint<T> {
    /// The point `h_s` later (`h_s ≥ 0`): one step of the [`Rollout`] of length `h_s` from
    /// here (slides for what is left of the dwell, centre at z = r, velocity kept, then RK4;
    /// a table touch inside the step bounces).
    pub fn advance(&self, h_s: T, model: &BallModel<T>) -> Self {
        if h_s <= T::zero() {
            return *self;
        }
        let opts = RolloutOptions {
            dt_s: h_s,
            max_steps: 1,
        };
        let mut ro = Rollout::new_unchecked(self.state, self.t_s, model, opts)
            .with_dwell_left_s(self.dwell_left_s);
        let state = ro.nth(1).map_or(self.state, |s| s.state);
        Self {
            t_s: self.t_s + h_s,
            state,
            dwell_left_s: ro.dwell_left_s(),
        }
    }

    /// The point `h_s` earlier (`h_s ≥ 0`), by one backward RK4 step (in flight: no dwell,
    /// no bounce).
    pub fn back(&self, h_s: T, model: &BallModel<T>) -> Self {
        Self {
            t_s: self.t_s - h_s,
            state: rk4_step(&self.state, -h_s, &model.ball),
            dwell_left_s: T::zero(),
        }
    }
}

/// A linear functional of the position, `g(p) = c·p − target`, whose zero is searched.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Level<T: Real> {
    /// The direction `c`.
    pub c: Vec3<T>,
    /// The value of `c·p` searched.
    pub target: T,
}

impl<T: Real> Level<T> {
    /// `c·p − target`.
    #[inline]
    pub fn value(&self, p: &FlightPoint<T>) -> T {
        self.c.dot(&p.state.pos) - self.target
    }

    /// The same zero with the opposite sign (`g → −g`).
    #[must_use]
    pub fn flipped(&self) -> Self {
        Self {
            c: -self.c,
            target: -self.target,
        }
    }

    /// dg/dt along the flight.
    #[inline]
    fn rate(&self, p: &FlightPoint<T>) -> T {
        if p.dwell_left_s > T::zero() {
            // Sliding: z is held at r, x and y move with the velocity.
            let mut v = p.state.vel;
            v.z = T::zero();
            self.c.dot(&v)
        } else {
            self.c.dot(&p.state.vel)
        }
    }
}

/// The stopping rule of a search: the time resolution (at least a few ulps of the step)
/// and the iteration cap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Refine<T: Real> {
    /// The search stops when the bracket or the Newton step is below this, s (0: the
    /// step's float resolution).
    pub time_tol_s: T,
    /// Largest number of sub-steps.
    pub max_iterations: u32,
}

impl<T: Real> Refine<T> {
    /// To the float resolution, at most [`LOCATE_ITERATIONS`] sub-steps.
    pub fn exact() -> Self {
        Self {
            time_tol_s: T::zero(),
            max_iterations: LOCATE_ITERATIONS,
        }
    }
}

/// Where a search ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Located<T: Real> {
    /// The point.
    pub point: FlightPoint<T>,
    /// Sub-steps used.
    pub iterations: u32,
    /// `false` when the iteration cap was reached first.
    pub converged: bool,
}

/// Which way the flight is searched from the step's start.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Way {
    /// Forward in time: `p1 = p0.advance(h)`.
    Forward,
    /// Backward in time (a flight integrated back to its take-off): `p1 = p0.back(h)`.
    Backward,
}

/// The point of the step `p0 → p1` (`h` long, run the `way`) where `level` reaches 0, given
/// `level(p0) < 0 ≤ level(p1)` (returns `p0` when `level(p0) ≥ 0`, `p1` when
/// `level(p1) ≤ 0`).
pub fn locate<T: Real>(
    p0: &FlightPoint<T>,
    p1: &FlightPoint<T>,
    h: T,
    level: &Level<T>,
    model: &BallModel<T>,
    refine: Refine<T>,
    way: Way,
) -> Located<T> {
    let done = |point: FlightPoint<T>, iterations: u32| Located {
        point,
        iterations,
        converged: true,
    };
    let g0 = level.value(p0);
    if g0 >= T::zero() || h <= T::zero() {
        return done(*p0, 0);
    }
    let g1 = level.value(p1);
    if g1 <= T::zero() {
        return done(*p1, 0);
    }
    // dg/dτ: backwards, d(pos)/dτ = −v.
    let rate = |p: &FlightPoint<T>| match way {
        Way::Forward => level.rate(p),
        Way::Backward => -level.rate(p),
    };
    let at = |tau: T| match way {
        Way::Forward => p0.advance(tau, model),
        Way::Backward => p0.back(tau, model),
    };
    let (mut lo, mut hi) = (T::zero(), h);
    let tol_g = T::default_epsilon() * lit::<T>(8.0) * (T::one() + level.target.abs());
    let tol_t = refine
        .time_tol_s
        .max(T::default_epsilon() * lit::<T>(4.0) * (T::one() + h));
    let mut tau = if p0.dwell_left_s > T::zero() {
        // Sliding then flying: not smooth, start from the secant.
        h * (-g0 / (g1 - g0))
    } else {
        h * hermite_root(
            g0,
            g1,
            rate(p0) * h,
            rate(p1) * h,
            T::zero(),
            HERMITE_ITERATIONS,
        )
    };
    let mut best = *p1;
    for it in 1..=refine.max_iterations {
        if !(tau > lo && tau < hi) {
            tau = (lo + hi) * lit::<T>(0.5);
        }
        let p = at(tau);
        let g = level.value(&p);
        best = p;
        if g.abs() <= tol_g {
            return done(p, it);
        }
        if g < T::zero() {
            lo = tau;
        } else {
            hi = tau;
        }
        if hi - lo <= tol_t {
            return done(p, it);
        }
        let r = rate(&p);
        if r.abs() > T::default_epsilon() {
            let step = g / r;
            if step.abs() <= tol_t {
                // The Newton step is below the time resolution: `p` is the root.
                return done(p, it);
            }
            tau -= step;
        } else {
            tau = (lo + hi) * lit::<T>(0.5);
        }
    }
    Located {
        point: best,
        iterations: refine.max_iterations,
        converged: false,
    }
}
