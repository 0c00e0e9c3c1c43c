//! Predicted crossings of the ball with planes `z = h` and `y = c`.
//!
//! The rollout finds the grid step in which the plane function changes sign; the crossing
//! inside it is then found by the one crossing search of [`super::search`] (a Hermite start,
//! then safeguarded Newton on exact sub-steps of the model from the step's start, with the
//! bounce and the contact dwell if they fall inside; at most `max_refine_iterations`
//! sub-steps, to `time_tol_s`). The crossing is thus exact up to the integrator, not an
//! interpolation between grid points.

use super::bounce::BounceSelector;
use super::error::PredictError;
use super::options::{PredictOptions, start};
use super::search::{FlightPoint, Level, Refine, Way, locate};
use crate::ball::{BallModel, BallState, Event};
use crate::math::{Real, ey, ez};

/// Which way through the plane counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// The coordinate increases through the plane (z: going up; y: toward +y).
    Rising,
    /// The coordinate decreases through the plane (z: coming down; y: toward the robot).
    Falling,
    /// Either way.
    Either,
}

/// A plane of the table frame T.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Plane<T: Real> {
    /// The horizontal plane `z = z_m`.
    Height {
        /// Height of the ball centre, m.
        z_m: T,
        /// Which way through it counts.
        direction: Direction,
        /// Count only crossings after this bounce (`None`: any crossing from the start).
        after: Option<BounceSelector>,
    },
    /// The vertical plane `y = y_m` (across the table).
    Y {
        /// Position along the table, m.
        y_m: T,
        /// Which way through it counts.
        direction: Direction,
        /// Count only crossings after this bounce (`None`: any crossing from the start).
        after: Option<BounceSelector>,
    },
}

impl<T: Real> Plane<T> {
    /// `z = z_m`, crossed going up, at any time.
    pub fn height_rising(z_m: T) -> Self {
        Plane::Height {
            z_m,
            direction: Direction::Rising,
            after: None,
        }
    }

    /// `z = z_m`, crossed going up after the robot's bounce (the first with `y < 0`):
    /// the rising post-bounce path the robot strikes.
    pub fn height_rising_after_own_bounce(z_m: T) -> Self {
        Plane::Height {
            z_m,
            direction: Direction::Rising,
            after: Some(BounceSelector::OwnHalf),
        }
    }

    /// `y = y_m`, crossed either way, at any time.
    pub fn y(y_m: T) -> Self {
        Plane::Y {
            y_m,
            direction: Direction::Either,
            after: None,
        }
    }

    /// The same plane, counting only crossings after the bounce `which`.
    #[must_use]
    pub fn after(self, which: BounceSelector) -> Self {
        match self {
            Plane::Height { z_m, direction, .. } => Plane::Height {
                z_m,
                direction,
                after: Some(which),
            },
            Plane::Y { y_m, direction, .. } => Plane::Y {
                y_m,
                direction,
                after: Some(which),
            },
        }
    }

    /// The same plane with another direction.
    #[must_use]
    pub fn with_direction(self, direction: Direction) -> Self {
        match self {
            Plane::Height { z_m, after, .. } => Plane::Height {
                z_m,
                direction,
                after,
            },
            Plane::Y { y_m, after, .. } => Plane::Y {
                y_m,
                direction,
                after,
            },
        }
    }

    fn parts(&self) -> (T, Direction, Option<BounceSelector>) {
        match *self {
            Plane::Height {
                z_m,
                direction,
                after,
            } => (z_m, direction, after),
            Plane::Y {
                y_m,
                direction,
                after,
            } => (y_m, direction, after),
        }
    }

    /// Signed distance of the ball centre past the plane (positive: above / at larger y).
    fn value(&self, s: &BallState<T>) -> T {
        match *self {
            Plane::Height { z_m, .. } => s.pos.z - z_m,
            Plane::Y { y_m, .. } => s.pos.y - y_m,
        }
    }

    /// The plane as a level `c·p − offset` (the same sign as [`Self::value`]).
    pub(crate) fn level(&self) -> Level<T> {
        match *self {
            Plane::Height { z_m, .. } => Level {
                c: ez(),
                target: z_m,
            },
            Plane::Y { y_m, .. } => Level {
                c: ey(),
                target: y_m,
            },
        }
    }

    /// The level that rises through 0 when the plane is crossed its way (a falling plane
    /// is [`Self::level`] flipped; `Either` is taken as rising).
    pub(crate) fn rising_level(&self) -> Level<T> {
        match self.parts().1 {
            Direction::Falling => self.level().flipped(),
            Direction::Rising | Direction::Either => self.level(),
        }
    }

    fn validate(&self) -> Result<(), PredictError> {
        let (c, _, after) = self.parts();
        if !c.is_finite() {
            return Err(PredictError::NonFinite("plane offset"));
        }
        if let Some(w) = after {
            w.validate()?;
        }
        Ok(())
    }
}

/// How the refinement of a crossing time ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RefineStatus {
    /// The bracket shrank below `time_tol_s` (or the plane was hit exactly).
    Converged,
    /// The iteration cap was reached first; the time is the best one found.
    OutOfIterations,
}

/// A predicted crossing of a plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing<T: Real> {
    /// Time of the crossing, s (same time base as the query's `t_s`).
    pub t_s: T,
    /// Time from the query's state to the crossing, s.
    pub dt_s: T,
    /// The ball's state at the crossing.
    pub state: BallState<T>,
    /// Table bounces between the query's state and the crossing.
    pub bounces: u32,
    /// How the time refinement ended.
    pub status: RefineStatus,
    /// Refinement iterations used.
    pub iterations: u32,
}

impl<T: Real> Crossing<T> {
    /// Time left from `now_s` until the crossing, s (negative once it is past).
    pub fn time_left_s(&self, now_s: T) -> T {
        self.t_s - now_s
    }
}

/// `true` when going from `f0` to `f1` crosses zero the way `direction` asks.
fn counts<T: Real>(direction: Direction, f0: T, f1: T) -> bool {
    let z = T::zero();
    match direction {
        Direction::Rising => f0 < z && f1 >= z,
        Direction::Falling => f0 > z && f1 <= z,
        Direction::Either => (f0 < z && f1 >= z) || (f0 > z && f1 <= z),
    }
}

/// The first crossing of `plane` by the ball from `state` at time `t_s`.
///
/// Crossings strictly after the start count (a ball starting on the plane has not crossed
/// it). With `after: Some(which)`, only crossings after the touch of that bounce count.
/// Two crossings inside one rollout step (a plane within millimetres of the apex or of the
/// table) may be missed: the step is `opts.rollout.dt_s`.
///
/// `Ok(None)`: no crossing before the rollout ends (the step cap, the net, a table edge or
/// the floor), or the selected bounce does not happen.
///
/// # Errors
/// [`PredictError`] for non-finite inputs, invalid model or options.
pub fn predict_crossing<T: Real>(
    state: &BallState<T>,
    t_s: T,
    model: &BallModel<T>,
    plane: Plane<T>,
    opts: PredictOptions<T>,
) -> Result<Option<Crossing<T>>, PredictError> {
    plane.validate()?;
    let mut ro = start(state, t_s, model, &opts)?;
    let (_, direction, after) = plane.parts();
    let _ = ro.next(); // the initial sample
    let mut seg = FlightPoint {
        t_s,
        state: *state,
        dwell_left_s: opts.contact_left_s,
    };
    let refine = Refine {
        time_tol_s: opts.time_tol_s,
        max_iterations: opts.max_refine_iterations,
    };
    let mut armed = after.is_none();
    let mut bounces = 0u32;
    // Bounded: the rollout ends after `max_steps` steps.
    while let Some(smp) = ro.next() {
        if let Some(Event::Bounce {
            t_s: tb,
            before,
            after: post,
        }) = smp.event
        {
            bounces = bounces.saturating_add(1);
            if !armed && after.is_some_and(|w| w.matches(bounces, &before.pos)) {
                armed = true;
                // Search only after the touch of the selected bounce.
                seg = FlightPoint {
                    t_s: tb,
                    state: post,
                    dwell_left_s: model.bounce.dwell_s,
                };
            }
        }
        let end = FlightPoint {
            t_s: smp.t_s,
            state: smp.state,
            dwell_left_s: ro.dwell_left_s(),
        };
        if armed {
            let f0 = plane.value(&seg.state);
            let f1 = plane.value(&smp.state);
            if counts(direction, f0, f1) {
                // The search wants the level rising through 0 over the step.
                let level = if f0 < T::zero() {
                    plane.level()
                } else {
                    plane.level().flipped()
                };
                let h = end.t_s - seg.t_s;
                let found = locate(&seg, &end, h, &level, model, refine, Way::Forward);
                let (t_c, st) = (found.point.t_s, found.point.state);
                let status = if found.converged {
                    RefineStatus::Converged
                } else {
                    RefineStatus::OutOfIterations
                };
                let iterations = found.iterations;
                // A bounce of this step that comes after the crossing does not count.
                let bounces_at = match smp.event {
                    Some(Event::Bounce { t_s: tb, .. }) if tb >= t_c => bounces.saturating_sub(1),
                    _ => bounces,
                };
                return Ok(Some(Crossing {
                    t_s: t_c,
                    dt_s: t_c - t_s,
                    state: st,
                    bounces: bounces_at,
                    status,
                    iterations,
                }));
            }
        }
        if smp.event.is_some_and(|e| e.is_terminal()) {
            return Ok(None);
        }
        seg = end;
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ball::{Rollout, RolloutOptions};
    use crate::math::{Vec3, lit, to_f64};

    /// A real serve (fixture id 1501): bounces at y ≈ 0.81, then at y ≈ −0.67, and rises
    /// through z = 0.25 at t ≈ 0.81 s.
    fn serve<T: Real>() -> BallState<T> {
        BallState::new(
            Vec3::new(lit(0.297127), lit(1.451854), lit(0.37007)),
            Vec3::new(lit(-1.041862), lit(-4.204408), lit(-1.553619)),
            Vec3::new(lit(-8.439029), lit(22.238169), lit(-2.332015)),
        )
    }

    /// The reference: a fine-step (10 µs) rollout in f64, linearly interpolated at the first
    /// qualifying sign change. Returns (t, pos).
    fn fine_reference(s: &BallState<f64>, plane: &Plane<f64>) -> (f64, Vec3<f64>) {
        let m = BallModel::<f64>::default();
        let opts = RolloutOptions::default()
            .with_dt_s(1e-5)
            .with_max_steps(300_000);
        let (_, direction, after) = plane.parts();
        let mut armed = after.is_none();
        let mut bounces = 0;
        let mut prev: Option<(f64, BallState<f64>)> = None;
        for smp in Rollout::new(*s, 0.0, &m, opts).expect("valid") {
            if let Some(Event::Bounce { before, .. }) = smp.event {
                bounces += 1;
                if !armed && after.is_some_and(|w| w.matches(bounces, &before.pos)) {
                    armed = true;
                    prev = None;
                }
            }
            if let (true, Some((t0, s0))) = (armed, prev) {
                let (f0, f1) = (plane.value(&s0), plane.value(&smp.state));
                if counts(direction, f0, f1) {
                    let a = f0 / (f0 - f1);
                    return (
                        t0 + a * (smp.t_s - t0),
                        s0.pos + (smp.state.pos - s0.pos) * a,
                    );
                }
            }
            prev = Some((smp.t_s, smp.state));
        }
        panic!("no reference crossing");
    }

    fn exact<T: Real>(tol_t: f64, tol_p: f64) {
        let m = BallModel::<T>::default();
        let o = PredictOptions::default();
        let s = serve::<T>();
        let s64 = serve::<f64>();
        let planes = [
            Plane::height_rising_after_own_bounce(0.25),
            Plane::height_rising(0.1),
            Plane::Height {
                z_m: 0.12,
                direction: Direction::Falling,
                after: Some(BounceSelector::OpponentHalf),
            },
            Plane::y(-1.0),
            Plane::Y {
                y_m: 0.5,
                direction: Direction::Falling,
                after: None,
            },
        ];
        for p in planes {
            let (t_ref, p_ref) = fine_reference(&s64, &p);
            let pt = match p {
                Plane::Height {
                    z_m,
                    direction,
                    after,
                } => Plane::Height {
                    z_m: lit::<T>(z_m),
                    direction,
                    after,
                },
                Plane::Y {
                    y_m,
                    direction,
                    after,
                } => Plane::Y {
                    y_m: lit::<T>(y_m),
                    direction,
                    after,
                },
            };
            let c = predict_crossing(&s, T::zero(), &m, pt, o)
                .expect("ok")
                .expect("crosses");
            assert_eq!(c.status, RefineStatus::Converged, "{p:?}");
            let dt = (to_f64(c.t_s) - t_ref).abs();
            let pos = Vec3::new(
                to_f64(c.state.pos.x),
                to_f64(c.state.pos.y),
                to_f64(c.state.pos.z),
            );
            let dp = (pos - p_ref).norm();
            assert!(dt < tol_t, "{p:?}: time off by {dt} s");
            assert!(dp < tol_p, "{p:?}: position off by {dp} m");
            assert!(
                to_f64(plane_residual(&pt, &c.state)).abs() < tol_p,
                "on the plane"
            );
        }
    }

    fn plane_residual<T: Real>(p: &Plane<T>, s: &BallState<T>) -> T {
        p.value(s)
    }

    #[test]
    fn crossing_matches_a_fine_rollout_f64() {
        exact::<f64>(2e-6, 1e-5);
    }

    #[test]
    fn crossing_matches_a_fine_rollout_f32() {
        exact::<f32>(2e-5, 1e-4);
    }

    fn selectors_and_horizon<T: Real>() {
        let m = BallModel::<T>::default();
        let o = PredictOptions::default();
        let s = serve::<T>();
        let z = lit::<T>(0.25);
        let any = predict_crossing(&s, T::zero(), &m, Plane::height_rising(lit(0.1)), o)
            .expect("ok")
            .expect("c");
        assert_eq!(any.bounces, 1, "after the server's own bounce");
        let own = predict_crossing(
            &s,
            T::zero(),
            &m,
            Plane::height_rising_after_own_bounce(z),
            o,
        )
        .expect("ok")
        .expect("c");
        assert_eq!(own.bounces, 2);
        assert!(own.state.pos.y < T::zero() && own.state.vel.z > T::zero());
        let b = super::super::bounce::predict_bounce(&s, T::zero(), &m, BounceSelector::OwnHalf, o)
            .expect("ok")
            .expect("b");
        assert!(own.t_s > b.takeoff_t_s);
        // Time base and time left.
        let later = predict_crossing(
            &s,
            lit(2.0),
            &m,
            Plane::height_rising_after_own_bounce(z),
            o,
        )
        .expect("ok")
        .expect("c");
        assert!((to_f64(later.dt_s) - to_f64(own.dt_s)).abs() < 1e-5);
        assert!((to_f64(later.time_left_s(lit(2.1))) - (to_f64(own.dt_s) - 0.1)).abs() < 1e-5);
        // Beyond the horizon, or never: None.
        let short = o.with_max_steps(100);
        assert_eq!(
            predict_crossing(
                &s,
                T::zero(),
                &m,
                Plane::height_rising_after_own_bounce(z),
                short
            ),
            Ok(None)
        );
        assert_eq!(
            predict_crossing(&s, T::zero(), &m, Plane::height_rising(lit(3.0)), o),
            Ok(None)
        );
        // Bad inputs.
        assert!(matches!(
            predict_crossing(&s, T::zero(), &m, Plane::height_rising(lit(f64::NAN)), o),
            Err(PredictError::NonFinite(_))
        ));
        assert!(
            predict_crossing(
                &s,
                T::zero(),
                &m,
                Plane::y(T::zero()).after(BounceSelector::Nth(0)),
                o
            )
            .is_err()
        );
        let mut bad = s;
        bad.spin.y = lit(f64::NAN);
        assert!(matches!(
            predict_crossing(&bad, T::zero(), &m, Plane::y(T::zero()), o),
            Err(PredictError::NonFinite(_))
        ));
        assert!(
            predict_crossing(
                &s,
                T::zero(),
                &m,
                Plane::y(T::zero()),
                o.with_contact_left_s(T::one())
            )
            .is_err()
        );
        assert!(
            predict_crossing(
                &s,
                T::zero(),
                &m,
                Plane::y(T::zero()),
                o.with_time_tol_s(T::zero())
            )
            .is_err()
        );
    }

    #[test]
    fn crossing_selectors_and_horizon_f64() {
        selectors_and_horizon::<f64>();
    }

    #[test]
    fn crossing_selectors_and_horizon_f32() {
        selectors_and_horizon::<f32>();
    }

    /// A query made during the contact dwell: the ball slides first, then flies.
    #[test]
    fn crossing_from_inside_the_contact() {
        let m = BallModel::<f64>::default();
        let o = PredictOptions::default();
        let s = serve::<f64>();
        let b = super::super::bounce::predict_bounce(&s, 0.0, &m, BounceSelector::OwnHalf, o)
            .expect("ok")
            .expect("b");
        let full = predict_crossing(&s, 0.0, &m, Plane::height_rising_after_own_bounce(0.25), o)
            .expect("ok")
            .expect("c");
        let from_touch = predict_crossing(
            &b.after,
            b.t_s,
            &m,
            Plane::height_rising(0.25),
            o.with_contact_left_s(m.bounce.dwell_s),
        )
        .expect("ok")
        .expect("c");
        assert!(
            (from_touch.t_s - full.t_s).abs() < 2e-6,
            "{} vs {}",
            from_touch.t_s,
            full.t_s
        );
        let no_dwell = predict_crossing(&b.after, b.t_s, &m, Plane::height_rising(0.25), o)
            .expect("ok")
            .expect("c");
        assert!(
            (full.t_s - no_dwell.t_s - m.bounce.dwell_s).abs() < 1e-4,
            "the dwell delays by its length"
        );
    }
}
