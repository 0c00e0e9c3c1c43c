//! The predicted path after a bounce: sampled without allocation ([`path_after_bounce`]), or
//! walked step by step after the robot-half bounce, found ahead or behind the ball
//! ([`walk_after_bounce`], the path the strike candidates are placed on).

use super::bounce::{
    Bounce, BounceFound, BounceSearch, BounceSelector, RobotBounce, bounce_behind, next_bounce,
};
use super::error::PredictError;
use super::options::{PredictOptions, start};
use super::search::FlightPoint;
use crate::ball::{BallModel, BallState, Event, ModelError, Rollout, RolloutOptions, Sample};
use crate::math::{Real, Vec3};

/// An iterator over the ball's path after the selected bounce: first the touch (the state
/// right after the impact, carrying the [`Event::Bounce`]), then the rollout's grid samples
/// up to and including the terminal one. Empty when the bounce does not happen before the
/// rollout ends. Bounded by the rollout's `max_steps`; no allocation. Use
/// [`Iterator::step_by`] to thin it.
#[derive(Clone, Debug)]
pub struct PathAfterBounce<T: Real> {
    rollout: Rollout<T>,
    model: BallModel<T>,
    which: BounceSelector,
    t0_s: T,
    seen: u32,
    bounce: Option<Bounce<T>>,
    /// The grid sample that ends the bounce's step, yielded right after the touch.
    pending: Option<Sample<T>>,
}

impl<T: Real> PathAfterBounce<T> {
    /// The selected bounce, once the iterator has reached it.
    pub fn bounce(&self) -> Option<&Bounce<T>> {
        self.bounce.as_ref()
    }
}

impl<T: Real> Iterator for PathAfterBounce<T> {
    type Item = Sample<T>;

    fn next(&mut self) -> Option<Sample<T>> {
        if let Some(p) = self.pending.take() {
            return Some(p);
        }
        if self.bounce.is_some() {
            return self.rollout.next();
        }
        // Skip to the selected bounce (bounded by the rollout's step cap).
        let (bounce, end) = next_bounce(
            &mut self.rollout,
            self.which,
            self.t0_s,
            &self.model,
            &mut self.seen,
        )
        .ok()?;
        self.bounce = Some(bounce);
        // The event is reported once, on the touch sample.
        self.pending = Some(Sample { event: None, ..end });
        Some(Sample {
            t_s: bounce.t_s,
            state: bounce.after,
            event: end.event,
        })
    }
}

/// The path after the bounce `which` of the ball from `state` at time `t_s`.
///
/// # Errors
/// [`PredictError`] for non-finite inputs, invalid model or options, `Nth(0)`.
pub fn path_after_bounce<T: Real>(
    state: &BallState<T>,
    t_s: T,
    model: &BallModel<T>,
    which: BounceSelector,
    opts: PredictOptions<T>,
) -> Result<PathAfterBounce<T>, PredictError> {
    which.validate()?;
    let rollout = start(state, t_s, model, &opts)?;
    Ok(PathAfterBounce {
        rollout,
        model: *model,
        which,
        t0_s: t_s,
        seen: 0,
        bounce: None,
        pending: None,
    })
}

/// Fills `out` with every `stride`-th sample of [`path_after_bounce`] (the touch first);
/// returns how many were written (0: no such bounce before the rollout ends).
///
/// # Errors
/// As [`path_after_bounce`]; `stride = 0` is [`PredictError::InvalidInput`].
pub fn fill_path_after_bounce<T: Real>(
    state: &BallState<T>,
    t_s: T,
    model: &BallModel<T>,
    which: BounceSelector,
    opts: PredictOptions<T>,
    stride: usize,
    out: &mut [Sample<T>],
) -> Result<usize, PredictError> {
    if stride == 0 {
        return Err(PredictError::InvalidInput("stride (at least 1)"));
    }
    let path = path_after_bounce(state, t_s, model, which, opts)?;
    let mut n = 0;
    for (slot, s) in out.iter_mut().zip(path.step_by(stride)) {
        *slot = s;
        n += 1;
    }
    Ok(n)
}

/// Why a walked path ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum PathEnd {
    /// Everything searched for was found.
    Complete,
    /// A second bounce on the table (the ball must be struck before it).
    SecondBounce,
    /// The net.
    Net,
    /// An edge or a side of the table.
    Edge,
    /// The floor.
    Floor,
    /// The rollout's step cap.
    StepLimit,
    /// The ball passed behind `end_y_t_m`.
    BehindRobot,
    /// `horizon_s` after the bounce.
    Horizon,
}

/// How far the path after the robot-half bounce is walked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Walk<T: Real> {
    /// The rollout's step and step cap (the bound of the whole walk, each way).
    pub rollout: RolloutOptions<T>,
    /// Where the robot-half bounce is.
    pub bounce: BounceSearch,
    /// The path is not followed longer than this after the bounce, s.
    pub horizon_s: T,
    /// … nor to y below this (frame T), m: the ball has passed the robot.
    pub end_y_t_m: T,
}

/// Why no robot-half bounce was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum NoBounce {
    /// The ball hits the net first.
    Net,
    /// It hits an edge or the floor first.
    EdgeOrFloor,
    /// The rollout's step cap comes first.
    StepLimit,
    /// No robot-half bounce behind the ball.
    NotBehind,
    /// The rollout from the take-off found behind was refused.
    Model(ModelError),
}

/// Walks the path after the robot-half bounce of the ball from `state` at `t_s` (inputs
/// validated by the caller), calling `visit(bounce, p0, p1)` on each stretch `p0 → p1` (on
/// which [`FlightPoint::advance`] from `p0` is exact: no bounce or obstacle inside) until it
/// returns `true` or the path ends. Bounded by the rollout's step cap, each way.
///
/// # Errors
/// [`NoBounce`] when the ball does not bounce on the robot's half ahead (net, edge, floor,
/// step cap first) and, when searched, no bounce is found behind it.
pub fn walk_after_bounce<T: Real, F>(
    state: &BallState<T>,
    t_s: T,
    model: &BallModel<T>,
    walk: &Walk<T>,
    visit: &mut F,
) -> Result<(RobotBounce<T>, PathEnd), NoBounce>
where
    F: FnMut(&RobotBounce<T>, &FlightPoint<T>, &FlightPoint<T>) -> bool,
{
    let start = FlightPoint {
        t_s,
        state: *state,
        dwell_left_s: T::zero(),
    };
    if walk.bounce != BounceSearch::Behind {
        match bounce_ahead(&start, model, walk) {
            Ok((bounce, first_end, rollout)) => {
                let touch = FlightPoint {
                    t_s: bounce.t_s,
                    state: bounce.after,
                    dwell_left_s: model.bounce.dwell_s,
                };
                if visit(&bounce, &touch, &first_end) {
                    return Ok((bounce, PathEnd::Complete));
                }
                return Ok(follow(bounce, first_end, rollout, model, walk, visit));
            }
            Err(e) => {
                let ahead_only = walk.bounce == BounceSearch::Ahead;
                if ahead_only || state.pos.y >= T::zero() {
                    return Err(e);
                }
            }
        }
    }
    let takeoff = bounce_behind(&start, model, &walk.rollout).ok_or(NoBounce::NotBehind)?;
    let dwell = model.bounce.dwell_s;
    let v = takeoff.state.vel;
    let bounce = RobotBounce {
        t_s: takeoff.t_s - dwell,
        touch: Vec3::new(
            takeoff.state.pos.x - v.x * dwell,
            takeoff.state.pos.y - v.y * dwell,
            model.ball.radius_m,
        ),
        after: takeoff.state,
        found: BounceFound::Behind,
    };
    let mut rollout =
        Rollout::new(takeoff.state, takeoff.t_s, model, walk.rollout).map_err(NoBounce::Model)?;
    // The first item is the start itself.
    let _ = rollout.next();
    Ok(follow(bounce, takeoff, rollout, model, walk, visit))
}

type Ahead<T> = (RobotBounce<T>, FlightPoint<T>, Rollout<T>);

/// Rolls forward to the robot-half bounce: the bounce, the end of its step, the rollout.
fn bounce_ahead<T: Real>(
    start: &FlightPoint<T>,
    model: &BallModel<T>,
    walk: &Walk<T>,
) -> Result<Ahead<T>, NoBounce> {
    let mut rollout =
        Rollout::new(start.state, start.t_s, model, walk.rollout).map_err(NoBounce::Model)?;
    let mut seen = 0;
    match next_bounce(
        &mut rollout,
        BounceSelector::OwnHalf,
        start.t_s,
        model,
        &mut seen,
    ) {
        Ok((b, end)) => {
            let bounce = RobotBounce {
                t_s: b.t_s,
                touch: b.point,
                after: b.after,
                found: BounceFound::Ahead,
            };
            let end = FlightPoint {
                t_s: end.t_s,
                state: end.state,
                dwell_left_s: (b.takeoff_t_s - end.t_s).max(T::zero()),
            };
            Ok((bounce, end, rollout))
        }
        Err(Some(Event::Net)) => Err(NoBounce::Net),
        Err(Some(Event::Edge | Event::Floor)) => Err(NoBounce::EdgeOrFloor),
        Err(_) => Err(NoBounce::StepLimit),
    }
}

/// Follows the rollout from `base` (a point after the bounce) to the end of the path.
fn follow<T: Real, F>(
    bounce: RobotBounce<T>,
    mut base: FlightPoint<T>,
    rollout: Rollout<T>,
    model: &BallModel<T>,
    walk: &Walk<T>,
    visit: &mut F,
) -> (RobotBounce<T>, PathEnd)
where
    F: FnMut(&RobotBounce<T>, &FlightPoint<T>, &FlightPoint<T>) -> bool,
{
    let dwell_end = bounce.t_s + model.bounce.dwell_s;
    let t_end = bounce.t_s + walk.horizon_s;
    // Bounded by the rollout's step cap.
    for sample in rollout {
        let end = FlightPoint {
            t_s: sample.t_s,
            state: sample.state,
            dwell_left_s: (dwell_end - sample.t_s).max(T::zero()),
        };
        match sample.event {
            Some(Event::Bounce { t_s, before, .. }) => {
                // The flight up to the second touch is valid: visit it, then end.
                let touch = FlightPoint {
                    t_s,
                    state: before,
                    dwell_left_s: (dwell_end - t_s).max(T::zero()),
                };
                if touch.t_s > base.t_s && visit(&bounce, &base, &touch) {
                    return (bounce, PathEnd::Complete);
                }
                return (bounce, PathEnd::SecondBounce);
            }
            Some(Event::Net) => return (bounce, PathEnd::Net),
            Some(Event::Edge) => return (bounce, PathEnd::Edge),
            Some(Event::StepLimit) => return (bounce, PathEnd::StepLimit),
            Some(Event::Floor) => {
                if visit(&bounce, &base, &end) {
                    return (bounce, PathEnd::Complete);
                }
                return (bounce, PathEnd::Floor);
            }
            None => {}
        }
        if visit(&bounce, &base, &end) {
            return (bounce, PathEnd::Complete);
        }
        if end.state.pos.y < walk.end_y_t_m {
            return (bounce, PathEnd::BehindRobot);
        }
        if end.t_s > t_end {
            return (bounce, PathEnd::Horizon);
        }
        base = end;
    }
    (bounce, PathEnd::StepLimit)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Vec3, lit, to_f64};

    fn ball<T: Real>() -> BallState<T> {
        BallState::new(
            Vec3::new(lit(0.1), lit(-0.05), lit(0.3)),
            Vec3::new(lit(-0.5), lit(-4.0), lit(-1.0)),
            Vec3::new(lit(40.0), lit(-10.0), lit(5.0)),
        )
    }

    fn path<T: Real>() {
        let m = BallModel::<T>::default();
        let o = PredictOptions::default().with_max_steps(1500);
        let s = ball::<T>();
        let b = super::super::bounce::predict_bounce(&s, T::zero(), &m, BounceSelector::OwnHalf, o)
            .expect("ok")
            .expect("bounces");
        let mut it = path_after_bounce(&s, T::zero(), &m, BounceSelector::OwnHalf, o).expect("ok");
        let first = it.next().expect("touch");
        assert_eq!(first.t_s, b.t_s);
        assert_eq!(first.state, b.after);
        assert!(matches!(first.event, Some(Event::Bounce { .. })));
        assert_eq!(it.bounce().map(|x| x.t_s), Some(b.t_s));
        let second = it.next().expect("grid");
        assert!(second.t_s > first.t_s && second.event.is_none());
        let rest = it.count();
        assert!(rest > 10);

        let mut buf = [Sample {
            t_s: T::zero(),
            state: BallState::default(),
            event: None,
        }; 16];
        let n = fill_path_after_bounce(&s, T::zero(), &m, BounceSelector::OwnHalf, o, 10, &mut buf)
            .expect("ok");
        assert_eq!(n, 16);
        let (a, c) = (buf.first().expect("0"), buf.get(2).expect("2"));
        assert_eq!(a.t_s, b.t_s);
        // Grid samples 10 apart: 20 ms between the 2nd and the 3rd written sample's steps.
        let d = to_f64(
            buf.get(2).map_or(T::zero(), |x| x.t_s) - buf.get(1).map_or(T::zero(), |x| x.t_s),
        );
        assert!((d - 0.01).abs() < 1e-5, "stride spacing {d}");
        assert!(c.t_s > a.t_s);
        assert!(
            fill_path_after_bounce(&s, T::zero(), &m, BounceSelector::OwnHalf, o, 0, &mut buf)
                .is_err()
        );
        // A bounce that never comes: nothing.
        let none = path_after_bounce(
            &s,
            T::zero(),
            &m,
            BounceSelector::Nth(5),
            o.with_max_steps(50),
        )
        .expect("ok");
        assert_eq!(none.count(), 0);
    }

    #[test]
    fn path_after_bounce_f64() {
        path::<f64>();
    }

    #[test]
    fn path_after_bounce_f32() {
        path::<f32>();
    }
}
