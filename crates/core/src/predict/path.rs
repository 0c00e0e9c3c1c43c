//! The predicted path after a bounce, sampled without allocation.

use super::bounce::{Bounce, BounceSelector};
use super::error::PredictError;
use super::options::{PredictOptions, start};
use crate::ball::{BallModel, BallState, Event, Rollout, Sample};
use crate::math::Real;

/// An iterator over the ball's path after the selected bounce: first the touch (the state
/// right after the impact, carrying the [`Event::Bounce`]), then the rollout's grid samples
/// up to and including the terminal one. Empty when the bounce does not happen before the
/// rollout ends. Bounded by the rollout's `max_steps`; no allocation. Use
/// [`Iterator::step_by`] to thin it.
#[derive(Clone, Debug)]
pub struct PathAfterBounce<T: Real> {
    rollout: Rollout<T>,
    which: BounceSelector,
    t0_s: T,
    dwell_s: T,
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
        for s in self.rollout.by_ref() {
            if let Some(Event::Bounce { t_s, before, after }) = s.event {
                self.seen = self.seen.saturating_add(1);
                if self.which.matches(self.seen, &before.pos) {
                    self.bounce = Some(Bounce {
                        t_s,
                        dt_s: t_s - self.t0_s,
                        index: self.seen,
                        point: before.pos,
                        before,
                        after,
                        takeoff_t_s: t_s + self.dwell_s,
                    });
                    // The event is reported once, on the touch sample.
                    self.pending = Some(Sample { event: None, ..s });
                    return Some(Sample {
                        t_s,
                        state: after,
                        event: s.event,
                    });
                }
            }
        }
        None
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
        which,
        t0_s: t_s,
        dwell_s: model.bounce.dwell_s,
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
