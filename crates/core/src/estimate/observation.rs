//! Timestamped ball observations and a fixed-capacity window of the latest ones.

use super::error::EstimateError;
use crate::linalg::positive_definite;
use crate::math::{Mat3, Real, Vec3, finite3, lit};

/// Smallest standard deviation a frame's own covariance may give along any direction, m
/// (10 µm: no stereo rig measures a flying ball better; a smaller value is a units error).
pub const MIN_FRAME_SIGMA_M: f64 = 1e-5;

/// Largest standard deviation a frame's own covariance may give along any direction, m
/// (0.1 m: a frame that uncertain carries no information about a 40 mm ball).
pub const MAX_FRAME_SIGMA_M: f64 = 0.1;

/// One measured ball position: a stereo frame's triangulated ball centre, optionally with
/// the covariance the vision system computed for it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation<T: Real> {
    /// Capture time of the frame, µs, on the camera clock (any epoch; only differences
    /// are used, so the first frame may be at any value).
    pub t_us: u64,
    /// Ball centre, table frame T, m.
    pub pos: Vec3<T>,
    /// The measurement covariance of `pos`, table frame T, m² (symmetric positive
    /// definite; e.g. a triangulation's first-order covariance). `None`: the estimator
    /// uses its own (adapted) measurement noise.
    pub cov: Option<Mat3<T>>,
}

impl<T: Real> Observation<T> {
    /// A validated observation without a covariance of its own.
    pub fn new(t_us: u64, pos: Vec3<T>) -> Result<Self, EstimateError> {
        let o = Self {
            t_us,
            pos,
            cov: None,
        };
        o.validate()?;
        Ok(o)
    }

    /// A validated observation that carries its measurement covariance `cov` (m², frame T).
    ///
    /// # Errors
    /// [`EstimateError::NonFinite`] for a non-finite position or covariance entry,
    /// [`EstimateError::InvalidInput`] for a covariance that is not symmetric, not
    /// positive definite, or whose σ along some direction is outside
    /// [[`MIN_FRAME_SIGMA_M`], [`MAX_FRAME_SIGMA_M`]].
    pub fn with_covariance(t_us: u64, pos: Vec3<T>, cov: Mat3<T>) -> Result<Self, EstimateError> {
        let o = Self {
            t_us,
            pos,
            cov: Some(cov),
        };
        o.validate()?;
        Ok(o)
    }

    /// Refuses NaN and infinite coordinates, and a covariance that is not a plausible
    /// measurement covariance (see [`with_covariance`](Self::with_covariance)).
    pub fn validate(&self) -> Result<(), EstimateError> {
        if !finite3(&self.pos) {
            return Err(EstimateError::NonFinite("observation position"));
        }
        match &self.cov {
            None => Ok(()),
            Some(c) => validate_covariance(c),
        }
    }
}

/// A measurement covariance: finite, symmetric (to a relative 1e-6, f32 round-off), positive
/// definite, with every eigenvalue in [`MIN_FRAME_SIGMA_M`]², [`MAX_FRAME_SIGMA_M`]².
fn validate_covariance<T: Real>(c: &Mat3<T>) -> Result<(), EstimateError> {
    if !c.iter().all(|v| v.is_finite()) {
        return Err(EstimateError::NonFinite("observation covariance"));
    }
    let scale = c.iter().fold(T::zero(), |m, v| m.max(v.abs()));
    let asym = (c - c.transpose())
        .iter()
        .fold(T::zero(), |m, v| m.max(v.abs()));
    if asym > scale * lit::<T>(1e-6) {
        return Err(EstimateError::InvalidInput(
            "observation covariance (not symmetric)",
        ));
    }
    // Symmetric 3×3: the eigenvalues are real. The smallest is above the floor σ²min when
    // C − σ²min·I is positive definite (which also makes C so), the largest below the
    // ceiling σ²max when σ²max·I − C is (Cholesky tests, `linalg`: no eigen-solver linked).
    let (min, max) = (lit::<T>(MIN_FRAME_SIGMA_M), lit::<T>(MAX_FRAME_SIGMA_M));
    let eye = Mat3::<T>::identity();
    if !positive_definite(&(c - eye * (min * min))) {
        return Err(EstimateError::InvalidInput(
            "observation covariance (not positive definite, or σ below 10 µm)",
        ));
    }
    if !positive_definite(&(eye * (max * max) - c)) {
        return Err(EstimateError::InvalidInput(
            "observation covariance (σ above 0.1 m)",
        ));
    }
    Ok(())
}

/// The latest `N` observations in time order, in a ring (no heap).
///
/// Policy: [`push`](Self::push) *refuses* an invalid observation (non-finite, or not
/// strictly later than the newest one) with a typed error and leaves the window unchanged;
/// a valid observation pushed into a full window *overwrites the oldest* one, which is
/// returned. A tracker wants the newest frames, so a full window is normal, not an error.
#[derive(Clone, Debug)]
pub struct ObservationWindow<T: Real, const N: usize> {
    buf: [Option<Observation<T>>; N],
    /// Slot of the oldest observation.
    head: usize,
    len: usize,
}

impl<T: Real, const N: usize> Default for ObservationWindow<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real, const N: usize> ObservationWindow<T, N> {
    /// An empty window. `N = 0` fails to compile.
    pub const fn new() -> Self {
        const { assert!(N > 0, "ObservationWindow needs a capacity N > 0") };
        Self {
            buf: [const { None }; N],
            head: 0,
            len: 0,
        }
    }

    /// The capacity `N`.
    pub const fn capacity(&self) -> usize {
        N
    }

    /// Number of observations held.
    pub const fn len(&self) -> usize {
        self.len
    }

    /// `true` when no observation is held.
    pub const fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// `true` when the next push will overwrite the oldest observation.
    pub const fn is_full(&self) -> bool {
        self.len == N
    }

    /// Forgets every observation.
    pub fn clear(&mut self) {
        self.buf = [const { None }; N];
        self.head = 0;
        self.len = 0;
    }

    /// Appends `obs`; returns the observation it overwrote when the window was full.
    ///
    /// # Errors
    /// [`EstimateError::NonFinite`] for a non-finite position, [`EstimateError::OutOfOrder`]
    /// when `obs.t_us` is not later than the newest observation's; the window is unchanged.
    pub fn push(&mut self, obs: Observation<T>) -> Result<Option<Observation<T>>, EstimateError> {
        obs.validate()?;
        if let Some(last) = self.newest()
            && obs.t_us <= last.t_us
        {
            return Err(EstimateError::OutOfOrder);
        }
        let slot = (self.head + self.len) % N;
        let evicted = if self.len == N {
            self.head = (self.head + 1) % N;
            self.buf.get_mut(slot).and_then(|s| s.replace(obs))
        } else {
            self.len += 1;
            if let Some(s) = self.buf.get_mut(slot) {
                *s = Some(obs);
            }
            None
        };
        Ok(evicted)
    }

    /// The `i`-th observation, oldest first (`None` past the end).
    pub fn get(&self, i: usize) -> Option<&Observation<T>> {
        if i >= self.len {
            return None;
        }
        self.buf.get((self.head + i) % N).and_then(Option::as_ref)
    }

    /// The newest observation.
    pub fn newest(&self) -> Option<&Observation<T>> {
        self.len.checked_sub(1).and_then(|i| self.get(i))
    }

    /// The oldest observation.
    pub fn oldest(&self) -> Option<&Observation<T>> {
        self.get(0)
    }

    /// The observations, oldest first.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = &Observation<T>> + '_ {
        (0..self.len).filter_map(move |i| self.get(i))
    }

    /// The observations strictly later than `t_us`, oldest first.
    pub fn since(&self, t_us: u64) -> impl DoubleEndedIterator<Item = &Observation<T>> + '_ {
        self.iter().filter(move |o| o.t_us > t_us)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::lit;

    fn obs<T: Real>(t_us: u64, x: f64) -> Observation<T> {
        Observation {
            t_us,
            pos: Vec3::new(lit(x), T::zero(), T::zero()),
            cov: None,
        }
    }

    fn capacity_and_order<T: Real>() {
        let mut w = ObservationWindow::<T, 3>::new();
        assert!(w.is_empty());
        assert_eq!(w.capacity(), 3);
        for k in 0..3u64 {
            assert_eq!(w.push(obs(k * 10, k as f64)), Ok(None));
        }
        assert!(w.is_full());
        let ev = w.push(obs(30, 3.0)).expect("valid");
        assert_eq!(ev.map(|o| o.t_us), Some(0));
        assert_eq!(w.len(), 3);
        let ts: std::vec::Vec<u64> = w.iter().map(|o| o.t_us).collect();
        assert_eq!(ts, [10, 20, 30]);
        assert_eq!(w.oldest().map(|o| o.t_us), Some(10));
        assert_eq!(w.newest().map(|o| o.t_us), Some(30));
        assert!(w.get(3).is_none());
        assert_eq!(w.since(15).count(), 2);
        // Wrap around several times.
        for k in 4..20u64 {
            w.push(obs(k * 10, 0.0)).expect("valid");
        }
        let ts: std::vec::Vec<u64> = w.iter().map(|o| o.t_us).collect();
        assert_eq!(ts, [170, 180, 190]);
        w.clear();
        assert!(w.is_empty() && w.newest().is_none());
    }

    fn refuses_bad<T: Real>() {
        let mut w = ObservationWindow::<T, 4>::new();
        w.push(obs(100, 0.0)).expect("valid");
        assert_eq!(w.push(obs(100, 0.0)), Err(EstimateError::OutOfOrder));
        assert_eq!(w.push(obs(50, 0.0)), Err(EstimateError::OutOfOrder));
        let mut bad = obs::<T>(200, 0.0);
        bad.pos.y = lit::<T>(f64::NAN);
        assert!(matches!(w.push(bad), Err(EstimateError::NonFinite(_))));
        let mut inf = obs::<T>(200, 0.0);
        inf.pos.z = T::one() / T::zero();
        assert!(matches!(w.push(inf), Err(EstimateError::NonFinite(_))));
        assert!(Observation::new(1, Vec3::new(lit::<T>(f64::NAN), T::zero(), T::zero())).is_err());
        assert_eq!(w.len(), 1);
    }

    #[test]
    fn window_capacity_and_order_f64() {
        capacity_and_order::<f64>();
    }

    #[test]
    fn window_capacity_and_order_f32() {
        capacity_and_order::<f32>();
    }

    #[test]
    fn window_refuses_nan_and_out_of_order_f64() {
        refuses_bad::<f64>();
    }

    #[test]
    fn window_refuses_nan_and_out_of_order_f32() {
        refuses_bad::<f32>();
    }
}
