//! The predicted table bounce.

use super::error::PredictError;
use super::options::{PredictOptions, start};
use super::search::{FlightPoint, Level, Refine, Way, locate};
use crate::ball::{BallModel, BallState, Event, Rollout, RolloutOptions, Sample};
use crate::math::{Real, Vec3};

/// Which table bounce a query means. The robot stands at the −y end of the table, so
/// "the robot's bounce" — the one it returns — is [`BounceSelector::OwnHalf`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BounceSelector {
    /// The first bounce, on either half.
    Next,
    /// The first bounce on the robot's half (touch point `y < 0`).
    OwnHalf,
    /// The first bounce on the opponent's half (`y > 0`), e.g. the server's own bounce.
    OpponentHalf,
    /// The n-th bounce, counting from 1.
    Nth(u32),
}

impl BounceSelector {
    /// `true` when the `index`-th bounce (from 1), touching at `point`, is the one meant.
    pub fn matches<T: Real>(&self, index: u32, point: &Vec3<T>) -> bool {
        match self {
            BounceSelector::Next => true,
            BounceSelector::OwnHalf => point.y < T::zero(),
            BounceSelector::OpponentHalf => point.y > T::zero(),
            BounceSelector::Nth(n) => index == *n,
        }
    }

    pub(crate) fn validate(&self) -> Result<(), PredictError> {
        if matches!(self, BounceSelector::Nth(0)) {
            return Err(PredictError::InvalidInput(
                "BounceSelector::Nth counts from 1",
            ));
        }
        Ok(())
    }
}

/// A predicted table bounce.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounce<T: Real> {
    /// Touch time, s (same time base as the query's `t_s`).
    pub t_s: T,
    /// Time from the query's state to the touch, s.
    pub dt_s: T,
    /// Which bounce of the rollout this is, from 1.
    pub index: u32,
    /// Ball centre at the touch (z = r), table frame T, m.
    pub point: Vec3<T>,
    /// State at the touch, before the impact.
    pub before: BallState<T>,
    /// State right after the impact map (the ball then slides for the dwell).
    pub after: BallState<T>,
    /// Take-off time, s: `t_s` plus the contact dwell.
    pub takeoff_t_s: T,
}

/// The selected table bounce of the ball from `state` at time `t_s`.
///
/// `Ok(None)`: no such bounce before the rollout ends (the step cap
/// `opts.rollout.max_steps`, the net, a table edge or the floor).
///
/// # Errors
/// [`PredictError`] for a non-finite state or time, invalid model or options, or
/// `BounceSelector::Nth(0)`.
pub fn predict_bounce<T: Real>(
    state: &BallState<T>,
    t_s: T,
    model: &BallModel<T>,
    which: BounceSelector,
    opts: PredictOptions<T>,
) -> Result<Option<Bounce<T>>, PredictError> {
    which.validate()?;
    let mut ro = start(state, t_s, model, &opts)?;
    let mut seen = 0u32;
    Ok(next_bounce(&mut ro, which, t_s, model, &mut seen)
        .ok()
        .map(|(b, _)| b))
}

/// A bounce and the grid sample that ends its step.
pub(crate) type BounceStep<T> = (Bounce<T>, Sample<T>);

/// The one bounce search: rolls `rollout` (started at `t0_s`) on to the bounce `which`,
/// counting the bounces met in `seen`. Returns the bounce and the grid sample that ends its
/// step, or the terminal event that ended the rollout first (`None`: it had ended already).
/// Bounded by the rollout's step cap.
pub(crate) fn next_bounce<T: Real>(
    rollout: &mut Rollout<T>,
    which: BounceSelector,
    t0_s: T,
    model: &BallModel<T>,
    seen: &mut u32,
) -> Result<BounceStep<T>, Option<Event<T>>> {
    for smp in rollout.by_ref() {
        match smp.event {
            Some(Event::Bounce {
                t_s: tb,
                before,
                after,
            }) => {
                *seen = seen.saturating_add(1);
                if which.matches(*seen, &before.pos) {
                    let bounce = Bounce {
                        t_s: tb,
                        dt_s: tb - t0_s,
                        index: *seen,
                        point: before.pos,
                        before,
                        after,
                        takeoff_t_s: tb + model.bounce.dwell_s,
                    };
                    return Ok((bounce, smp));
                }
            }
            Some(e) => return Err(Some(e)),
            None => {}
        }
    }
    Err(None)
}

/// Where the robot-half bounce is relative to the state handed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub enum BounceSearch {
    /// Forward first; if the forward rollout finds no robot-half bounce and the ball is over
    /// the robot's half (y < 0), the bounce is taken to be behind it ([`Self::Behind`]).
    /// A ball that has bounced on the robot's half and will bounce there again (a short ball)
    /// is misread as "ahead": name the phase when it is known.
    #[default]
    Auto,
    /// The bounce is ahead: the forward rollout must find it.
    Ahead,
    /// The ball has bounced already: the bounce is found by integrating backwards to the
    /// table (its take-off point), and the touch point is the take-off point moved back by
    /// the table dwell at the take-off's horizontal velocity.
    Behind,
}

/// How the robot-half bounce was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum BounceFound {
    /// Ahead of the state, by the forward rollout.
    Ahead,
    /// Behind the state, by integrating backwards.
    Behind,
}

/// The bounce on the robot's half, found ahead of the state or behind it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotBounce<T: Real> {
    /// Time of the touch, s.
    pub t_s: T,
    /// The ball's centre at the touch, frame T (z = r): the origin of "along".
    pub touch: Vec3<T>,
    /// The state right after the impact map (frame T).
    pub after: BallState<T>,
    /// How it was found.
    pub found: BounceFound,
}

/// The take-off of the robot-half bounce behind `start` (a ball that has bounced already):
/// integrates backwards (steps of `opts.dt_s`, at most `opts.max_steps`) to the table top,
/// with the exact crossing search. `None` when the ball does not reach the top within the
/// cap, or reaches it off the robot's half or going down.
pub(crate) fn bounce_behind<T: Real>(
    start: &FlightPoint<T>,
    model: &BallModel<T>,
    opts: &RolloutOptions<T>,
) -> Option<FlightPoint<T>> {
    let r = model.ball.radius_m;
    let dt = opts.dt_s;
    let mut p = *start;
    // z(τ) backwards: the level r − z is < 0 above the table and reaches 0 at the take-off.
    let level = Level {
        c: -crate::math::ez(),
        target: -r,
    };
    let mut hit = None;
    if level.value(&p) >= T::zero() {
        hit = Some(p);
    } else {
        for _ in 0..opts.max_steps {
            let q = p.back(dt, model);
            if level.value(&q) >= T::zero() {
                let found = locate(&p, &q, dt, &level, model, Refine::exact(), Way::Backward);
                hit = Some(found.point);
                break;
            }
            p = q;
        }
    }
    let mut takeoff = hit?;
    let s = takeoff.state;
    if !(s.pos.y < T::zero() && model.table.over_top(s.pos.x, s.pos.y) && s.vel.z > T::zero()) {
        return None;
    }
    takeoff.state.pos.z = r;
    Some(takeoff)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{lit, to_f64};

    fn serve<T: Real>() -> BallState<T> {
        // From the server's end (y > 0) toward the robot: bounces on y > 0, then on y < 0.
        BallState::new(
            Vec3::new(lit(0.3), lit(1.48), lit(0.175)),
            Vec3::new(lit(-1.79), lit(-5.19), lit(-1.9)),
            Vec3::new(lit(14.5), lit(-5.1), lit(3.3)),
        )
    }

    fn bounces<T: Real>() {
        let m = BallModel::<T>::default();
        let o = PredictOptions::default();
        let s = serve::<T>();
        let first = predict_bounce(&s, T::zero(), &m, BounceSelector::Next, o)
            .expect("ok")
            .expect("bounces");
        assert_eq!(first.index, 1);
        assert!(first.point.y > T::zero());
        assert!(
            (to_f64(first.t_s) - 0.0703).abs() < 0.002,
            "t {}",
            to_f64(first.t_s)
        );
        assert!((to_f64(first.point.z) - 0.02).abs() < 1e-6);
        assert!(first.after.vel.z > T::zero());
        let own = predict_bounce(&s, T::zero(), &m, BounceSelector::OwnHalf, o)
            .expect("ok")
            .expect("own");
        assert_eq!(own.index, 2);
        assert!(own.point.y < T::zero());
        let nth = predict_bounce(&s, T::zero(), &m, BounceSelector::Nth(2), o)
            .expect("ok")
            .expect("2nd");
        assert_eq!(nth.t_s, own.t_s);
        let opp = predict_bounce(&s, T::zero(), &m, BounceSelector::OpponentHalf, o)
            .expect("ok")
            .expect("opp");
        assert_eq!(opp.t_s, first.t_s);
        // The time base follows t_s.
        let later = predict_bounce(&s, lit(10.0), &m, BounceSelector::Next, o)
            .expect("ok")
            .expect("b");
        assert!((to_f64(later.t_s) - 10.0 - to_f64(first.t_s)).abs() < 1e-4);
        assert!((to_f64(later.dt_s) - to_f64(first.dt_s)).abs() < 1e-4);
        // Beyond the horizon: None.
        let short = o.with_max_steps(20);
        assert_eq!(
            predict_bounce(&s, T::zero(), &m, BounceSelector::Next, short),
            Ok(None)
        );
    }

    fn refuses<T: Real>() {
        let m = BallModel::<T>::default();
        let o = PredictOptions::default();
        let mut s = serve::<T>();
        assert!(matches!(
            predict_bounce(&s, lit::<T>(f64::NAN), &m, BounceSelector::Next, o),
            Err(PredictError::NonFinite(_))
        ));
        assert!(matches!(
            predict_bounce(&s, T::zero(), &m, BounceSelector::Nth(0), o),
            Err(PredictError::InvalidInput(_))
        ));
        s.vel.x = T::one() / T::zero();
        assert!(matches!(
            predict_bounce(&s, T::zero(), &m, BounceSelector::Next, o),
            Err(PredictError::NonFinite(_))
        ));
        let bad = o.with_dt_s(-T::one());
        assert!(predict_bounce(&serve(), T::zero(), &m, BounceSelector::Next, bad).is_err());
    }

    #[test]
    fn predict_bounce_f64() {
        bounces::<f64>();
    }

    #[test]
    fn predict_bounce_f32() {
        bounces::<f32>();
    }

    #[test]
    fn predict_bounce_refuses_bad_input_f64() {
        refuses::<f64>();
    }

    #[test]
    fn predict_bounce_refuses_bad_input_f32() {
        refuses::<f32>();
    }
}
