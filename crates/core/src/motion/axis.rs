//! One axis's profile: a fixed-capacity sequence of cubic pieces.

use super::piece::{AxisState, Piece};
use crate::math::{Real, lit};

/// Why a profile could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum MotionError {
    /// More pieces than the capacity `N`.
    #[error("too many pieces for the profile's capacity")]
    Capacity,
    /// A piece does not start where the previous one ends (time), or has a negative or
    /// non-finite duration or coefficient.
    #[error("piece is not contiguous in time or not finite")]
    Discontinuous,
}

/// A time-ordered, gap-free sequence of at most `N` cubic pieces.
///
/// [`AxisTrajectory::at_time`] is pure and defined everywhere: before the first piece it
/// gives the start state held still (velocity and acceleration of the start), after the
/// last one it extrapolates at the final velocity with zero acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisTrajectory<T: Real, const N: usize> {
    pieces: [Piece<T>; N],
    len: usize,
}

impl<T: Real, const N: usize> Default for AxisTrajectory<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real, const N: usize> AxisTrajectory<T, N> {
    /// An empty profile.
    pub fn new() -> Self {
        Self {
            pieces: [Piece::default(); N],
            len: 0,
        }
    }

    /// Appends a piece; it must start when the previous one ends (to within 1e-9 s
    /// relative) and have a finite, non-negative duration.
    pub fn push(&mut self, p: Piece<T>) -> Result<(), MotionError> {
        let finite = p.t0_s.is_finite()
            && p.duration_s.is_finite()
            && p.duration_s >= T::zero()
            && p.c.iter().all(|c| c.is_finite());
        if !finite {
            return Err(MotionError::Discontinuous);
        }
        if let Some(last) = self.last() {
            let gap = (p.t0_s - last.t1_s()).abs();
            let scale = T::one().max(last.t1_s().abs());
            if gap > lit::<T>(1e-9) * scale {
                return Err(MotionError::Discontinuous);
            }
        }
        let slot = self.pieces.get_mut(self.len).ok_or(MotionError::Capacity)?;
        *slot = p;
        self.len += 1;
        Ok(())
    }

    /// Appends a piece that the caller built to start where the last one ends, with a
    /// finite, non-negative duration (the planners, which build their profiles end to end
    /// from validated input): only the capacity is checked. Their tests check the
    /// contiguity after the fact.
    #[inline]
    pub(crate) fn push_joined(&mut self, p: Piece<T>) -> Result<(), MotionError> {
        let slot = self.pieces.get_mut(self.len).ok_or(MotionError::Capacity)?;
        *slot = p;
        self.len += 1;
        Ok(())
    }

    /// Removes every piece.
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// The pieces, in time order.
    pub fn pieces(&self) -> &[Piece<T>] {
        self.pieces.get(..self.len).unwrap_or(&[])
    }

    /// Number of pieces.
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` without pieces.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The last piece.
    pub fn last(&self) -> Option<&Piece<T>> {
        self.pieces().last()
    }

    /// Start time, s (0 when empty).
    pub fn t_start_s(&self) -> T {
        self.pieces().first().map_or(T::zero(), |p| p.t0_s)
    }

    /// End time, s (0 when empty).
    pub fn t_end_s(&self) -> T {
        self.last().map_or(T::zero(), |p| p.t1_s())
    }

    /// State at absolute time `t_s` (see the type's docs for times outside the profile).
    /// An empty profile is at rest at 0.
    pub fn at_time(&self, t_s: T) -> AxisState<T> {
        let pieces = self.pieces();
        let (Some(first), Some(last)) = (pieces.first(), pieces.last()) else {
            return AxisState::default();
        };
        if t_s <= first.t0_s {
            return first.state_local(T::zero());
        }
        if t_s >= last.t1_s() {
            let end = last.end();
            let dt = t_s - last.t1_s();
            return AxisState {
                pos: end.pos + end.vel * dt,
                vel: end.vel,
                acc: T::zero(),
            };
        }
        // Binary search for the piece holding t_s (bounded by log2 N + 1 iterations).
        let (mut lo, mut hi) = (0usize, pieces.len());
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            match pieces.get(mid) {
                Some(p) if p.t0_s <= t_s => lo = mid,
                _ => hi = mid,
            }
        }
        pieces
            .get(lo)
            .map_or(AxisState::default(), |p| p.state_local(t_s - p.t0_s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trapezoid<T: Real>() -> AxisTrajectory<T, 4> {
        // 1 m/s² for 1 s, cruise 1 s at 1 m/s, −1 m/s² for 1 s.
        let mut a = AxisTrajectory::<T, 4>::new();
        let mut s = AxisState {
            pos: T::zero(),
            vel: T::zero(),
            acc: T::one(),
        };
        for (i, acc) in [1.0, 0.0, -1.0].into_iter().enumerate() {
            s.acc = lit(acc);
            let p = Piece::from_state(lit(i as f64), T::one(), s, T::zero());
            a.push(p).expect("fits");
            s = p.end();
        }
        a
    }

    fn samples_are_continuous<T: Real>() {
        let a = trapezoid::<T>();
        assert_eq!(a.len(), 3);
        let end = a.at_time(lit(3.0));
        assert!((end.pos - lit(2.0)).abs() < lit(1e-6) && end.vel.abs() < lit(1e-6));
        let mid = a.at_time(lit(1.5));
        assert!((mid.pos - lit(1.0)).abs() < lit(1e-6) && (mid.vel - T::one()).abs() < lit(1e-6));
        assert_eq!(a.at_time(lit(-1.0)).pos, T::zero());
        assert!((a.at_time(lit(10.0)).pos - lit(2.0)).abs() < lit(1e-6));
    }

    #[test]
    fn trapezoid_f64() {
        samples_are_continuous::<f64>();
    }

    #[test]
    fn trapezoid_f32() {
        samples_are_continuous::<f32>();
    }

    #[test]
    fn capacity_and_gaps_are_errors() {
        let mut a = trapezoid::<f64>();
        let s = AxisState::default();
        assert_eq!(
            a.push(Piece::from_state(3.5, 1.0, s, 0.0)),
            Err(MotionError::Discontinuous)
        );
        a.push(Piece::from_state(3.0, 1.0, s, 0.0)).expect("fits");
        assert_eq!(
            a.push(Piece::from_state(4.0, 1.0, s, 0.0)),
            Err(MotionError::Capacity)
        );
        let mut b = AxisTrajectory::<f64, 2>::new();
        assert_eq!(
            b.push(Piece::from_state(0.0, -1.0, s, 0.0)),
            Err(MotionError::Discontinuous)
        );
        assert_eq!(
            b.push(Piece::from_state(0.0, f64::NAN, s, 0.0)),
            Err(MotionError::Discontinuous)
        );
    }
}
