//! The filter's initial state: a weighted least-squares quadratic through the first frames,
//! with a χ² test on its residuals and a leave-one-out retry for a single bad frame.

use super::jacobian::{Mat9, set};
use super::observation::Observation;
use super::params::EstimatorParams;
use crate::ball::BallState;
use crate::math::{Real, Vec3, lit, secs_from_us};
use nalgebra::{Matrix3, Vector3};

/// Most frames an initial fit takes (the bound of [`EstimatorParams::init_frames`]).
pub(crate) const MAX_FIT_FRAMES: usize = 32;

/// Largest speed a fit may return, m/s (the fastest smashes are ~30 m/s).
const MAX_SPEED_M_S: f64 = 50.0;

/// The upper `p = 0.999` quantile of χ² with `k` degrees of freedom (Wilson–Hilferty).
pub(crate) fn chi2_999<T: Real>(k: usize) -> T {
    if k == 0 {
        return T::zero();
    }
    let k = T::of_u64(k as u64);
    let z = lit::<T>(3.0902); // standard normal quantile of 0.999
    let c = lit::<T>(2.0) / (lit::<T>(9.0) * k);
    let m = T::one() - c + z * c.sqrt();
    k * m * m * m
}

/// A fixed-capacity set of frames for a fit.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frames<T: Real> {
    buf: [Option<Observation<T>>; MAX_FIT_FRAMES],
    n: usize,
}

impl<T: Real> Frames<T> {
    pub(crate) fn new() -> Self {
        Self {
            buf: [None; MAX_FIT_FRAMES],
            n: 0,
        }
    }

    /// Appends a frame; ignored when full.
    pub(crate) fn push(&mut self, o: Observation<T>) {
        if let Some(slot) = self.buf.get_mut(self.n) {
            *slot = Some(o);
            self.n += 1;
        }
    }

    pub(crate) fn len(&self) -> usize {
        self.n
    }

    /// `true` when some frame carries its own covariance.
    pub(crate) fn any_covariance(&self) -> bool {
        self.iter_except(None).any(|o| o.cov.is_some())
    }

    pub(crate) fn get(&self, i: usize) -> Option<&Observation<T>> {
        self.buf.get(i).and_then(Option::as_ref)
    }

    fn iter_except(&self, skip: Option<usize>) -> impl Iterator<Item = &Observation<T>> + '_ {
        (0..self.n)
            .filter(move |i| Some(*i) != skip)
            .filter_map(move |i| self.get(i))
    }
}

/// An initial state: position and velocity from the fit, zero spin, and its covariance.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Fit<T: Real> {
    /// Time of the state: the newest frame the fit used, µs.
    pub t_us: u64,
    /// Index (in the [`Frames`]) of that frame.
    pub last: usize,
    /// Frames the fit used.
    pub used: usize,
    pub state: BallState<T>,
    pub cov: Mat9<T>,
    /// χ² of the residuals over its `p = 0.999` bound (≤ 1 passes).
    pub score: T,
}

/// The quadratic's time basis over the frames from `first` to `newest`:
/// `φ(o) = (1, τ, τ²/2)` with the normalised time `τ = (t_o − t_newest) / span ∈ [−1, 0]`
/// (it keeps the normal matrix well conditioned in f32).
struct Basis<T: Real> {
    /// From the first to the newest frame, s (> 0).
    span: T,
    t_newest_us: u64,
}

impl<T: Real> Basis<T> {
    /// `None` for a zero or negative span.
    fn new(first: &Observation<T>, newest: &Observation<T>) -> Option<Self> {
        let span_us = newest.t_us.checked_sub(first.t_us)?;
        (span_us > 0).then(|| Self {
            span: secs_from_us(span_us),
            t_newest_us: newest.t_us,
        })
    }

    fn phi(&self, o: &Observation<T>) -> Vector3<T> {
        let tau = -secs_from_us::<T>(self.t_newest_us.saturating_sub(o.t_us)) / self.span;
        Vector3::new(T::one(), tau, lit::<T>(0.5) * tau * tau)
    }
}

/// The measurement variance of frame `o` per axis: its own covariance's diagonal, or the
/// estimator's (adapted) `var`, plus the timestamp jitter's `σ_t² v_i²` at velocity `v`.
fn frame_var<T: Real>(o: &Observation<T>, var: &Vec3<T>, j2: T, v: &Vec3<T>) -> Vec3<T> {
    let base = o.cov.map_or(*var, |c| Vec3::new(c.m11, c.m22, c.m33));
    Vec3::new(
        base.x + j2 * v.x * v.x,
        base.y + j2 * v.y * v.y,
        base.z + j2 * v.z * v.z,
    )
}

/// The weighted least-squares quadratic of one axis: its normal matrix and coefficients.
struct AxisFit<T: Real> {
    ninv: Matrix3<T>,
    c: Vector3<T>,
}

/// Fits `p(t) = p₀ + v₀ t + a t²/2` per axis to the frames (all, or all but `skip`),
/// weighting each frame's axis `i` by the inverse of its measurement variance
/// ([`frame_var`]: its own covariance or the adapted `var`, plus the jitter at the
/// velocity of an unweighted first pass). `None` when there are too few frames, a normal
/// matrix is singular, the residuals fail the χ² test or the speed is absurd.
pub(crate) fn fit<T: Real>(
    frames: &Frames<T>,
    skip: Option<usize>,
    params: &EstimatorParams<T>,
    var: &Vec3<T>,
) -> Option<Fit<T>> {
    let used = frames.iter_except(skip).count();
    if used < usize::from(super::params::MIN_INIT_FRAMES) {
        return None;
    }
    let (last, newest) = (0..frames.len())
        .rev()
        .filter(|i| Some(*i) != skip)
        .find_map(|i| frames.get(i).map(|o| (i, *o)))?;
    let first = frames.iter_except(skip).next()?;
    let basis = Basis::new(first, &newest)?;
    let (span, phi) = (basis.span, |o: &Observation<T>| basis.phi(o));
    let j2 = params.time_jitter_sigma_s * params.time_jitter_sigma_s;
    let solve = |v: &Vec3<T>, axis: usize| -> Option<AxisFit<T>> {
        let mut n = Matrix3::zeros();
        let mut b = Vector3::zeros();
        for o in frames.iter_except(skip) {
            let w = T::one() / *frame_var(o, var, j2, v).get(axis)?;
            let f = phi(o);
            n += f * f.transpose() * w;
            b += f * (*o.pos.get(axis)? * w);
        }
        let ninv = crate::linalg::cholesky(&n)?.inverse();
        Some(AxisFit { c: ninv * b, ninv })
    };
    // Two passes: the jitter term needs the velocity.
    let mut v0 = Vec3::zeros();
    let mut axes = [solve(&v0, 0)?, solve(&v0, 1)?, solve(&v0, 2)?];
    for _ in 0..2 {
        v0 = Vec3::new(axes[0].c.y, axes[1].c.y, axes[2].c.y) / span;
        if !crate::math::finite3(&v0) {
            return None;
        }
        axes = [solve(&v0, 0)?, solve(&v0, 1)?, solve(&v0, 2)?];
    }
    let p0 = Vec3::new(axes[0].c.x, axes[1].c.x, axes[2].c.x);
    v0 = Vec3::new(axes[0].c.y, axes[1].c.y, axes[2].c.y) / span;
    let speed = v0.norm();
    if !speed.is_finite() || speed > lit(MAX_SPEED_M_S) || !crate::math::finite3(&p0) {
        return None;
    }
    let mut chi2 = T::zero();
    for o in frames.iter_except(skip) {
        let f = phi(o);
        let fv = frame_var(o, var, j2, &v0);
        for (i, a) in axes.iter().enumerate() {
            let r = *o.pos.get(i)? - a.c.dot(&f);
            chi2 += r * r / *fv.get(i)?;
        }
    }
    let bound = chi2_999::<T>(3 * (used - 3));
    let score = chi2 / bound;
    if !score.is_finite() || score > T::one() {
        return None;
    }
    let mut cov = Mat9::zeros();
    let k = params.init_cov_scale;
    for (i, a) in axes.iter().enumerate() {
        // The 3 × 3 storage is column-major: [column][row].
        let [[n00, _, _], [n01, n11, _], _] = a.ninv.data.0;
        set(&mut cov, i, i, k * n00);
        set(&mut cov, i, i + 3, k * n01 / span);
        set(&mut cov, i + 3, i, k * n01 / span);
        set(&mut cov, i + 3, i + 3, k * n11 / (span * span));
        let w = params.spin_prior_sigma_rad_s;
        set(&mut cov, i + 6, i + 6, w * w);
    }
    Some(Fit {
        t_us: newest.t_us,
        last,
        used,
        state: BallState::new(p0, v0, Vec3::zeros()),
        cov,
        score,
    })
}

/// The residual variance per axis of the unweighted quadratic through all the frames
/// (`RSS_i / (M − 3)`, an unbiased estimate of the measurement variance when the frames
/// are one flight), and the jitter's part of it (`σ_t² v_i²`). `None` with too few frames.
pub(crate) fn residual_variance<T: Real>(
    frames: &Frames<T>,
    params: &EstimatorParams<T>,
) -> Option<(Vec3<T>, Vec3<T>)> {
    let used = frames.len();
    if used < usize::from(super::params::MIN_INIT_FRAMES) {
        return None;
    }
    let basis = Basis::new(frames.get(0)?, frames.get(used - 1)?)?;
    let (span, phi) = (basis.span, |o: &Observation<T>| basis.phi(o));
    let mut n = Matrix3::zeros();
    let mut b = Matrix3::zeros();
    for o in frames.iter_except(None) {
        let f = phi(o);
        n += f * f.transpose();
        b += f * o.pos.transpose();
    }
    let c = crate::linalg::cholesky(&n)?.inverse() * b;
    let mut rss = Vec3::zeros();
    for o in frames.iter_except(None) {
        let r = o.pos - c.transpose() * phi(o);
        rss += r.component_mul(&r);
    }
    let dof = lit::<T>((used - 3) as f64);
    let v0 = Vec3::new(
        c.get((1, 0)).copied()?,
        c.get((1, 1)).copied()?,
        c.get((1, 2)).copied()?,
    ) / span;
    let j2 = params.time_jitter_sigma_s * params.time_jitter_sigma_s;
    Some((rss / dof, v0.component_mul(&v0) * j2))
}

/// The fit of all frames, or — when it fails and there are at least 5 — the best passing
/// leave-one-out fit (one outlier among the frames).
pub(crate) fn robust_fit<T: Real>(
    frames: &Frames<T>,
    params: &EstimatorParams<T>,
    var: &Vec3<T>,
) -> Option<Fit<T>> {
    if let Some(f) = fit(frames, None, params, var) {
        return Some(f);
    }
    if frames.len() < usize::from(super::params::MIN_INIT_FRAMES) + 1 {
        return None;
    }
    (0..frames.len())
        .filter_map(|i| fit(frames, Some(i), params, var))
        .min_by(|a, b| {
            a.score
                .partial_cmp(&b.score)
                .unwrap_or(core::cmp::Ordering::Equal)
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::to_f64;

    fn frames<T: Real>(outlier: Option<usize>) -> Frames<T> {
        let mut f = Frames::new();
        for k in 0..6u64 {
            let t = k as f64 * 0.01;
            let mut p = [0.1 - 1.0 * t, 1.0 - 5.0 * t, 0.3 + 1.0 * t - 4.9 * t * t];
            // A little deterministic noise (< 1 mm).
            p[0] += 0.0007 * ((k * 7 % 5) as f64 - 2.0) / 2.0;
            p[2] -= 0.0005 * ((k * 3 % 4) as f64 - 1.5) / 1.5;
            if outlier == Some(k as usize) {
                p[1] += 0.3;
            }
            let pos = Vec3::new(lit(p[0]), lit(p[1]), lit(p[2]));
            f.push(Observation {
                t_us: 1_000_000 + k * 10_000,
                pos,
                cov: None,
            });
        }
        f
    }

    fn fit_recovers<T: Real>() {
        let p = EstimatorParams::<T>::default();
        let var = Vec3::repeat(p.meas_sigma_m * p.meas_sigma_m);
        let f = robust_fit(&frames::<T>(None), &p, &var).expect("fits");
        assert_eq!(f.t_us, 1_050_000);
        let v = f.state.vel;
        assert!((to_f64(v.y) + 5.0).abs() < 0.1, "vy {}", to_f64(v.y));
        // z velocity at t = 0.05: 1 − 9.8·0.05 = 0.51.
        assert!((to_f64(v.z) - 0.51).abs() < 0.2, "vz {}", to_f64(v.z));
        assert!(
            fit(&frames::<T>(Some(3)), None, &p, &var).is_none(),
            "outlier fails the χ² test"
        );
        let f = robust_fit(&frames::<T>(Some(3)), &p, &var).expect("leave one out");
        assert!((to_f64(f.state.vel.y) + 5.0).abs() < 0.1);
        assert_eq!(f.last, 5);
        let f = robust_fit(&frames::<T>(Some(5)), &p, &var).expect("leave the newest out");
        assert_eq!(f.last, 4);
        assert_eq!(f.t_us, 1_040_000);
    }

    #[test]
    fn init_fit_f64() {
        fit_recovers::<f64>();
    }

    #[test]
    fn init_fit_f32() {
        fit_recovers::<f32>();
    }

    #[test]
    fn chi2_quantiles() {
        // Tabulated: χ²₀.₉₉₉(3) = 16.27, (6) = 22.46, (30) = 59.70.
        assert!((chi2_999::<f64>(3) - 16.27).abs() < 0.3);
        assert!((chi2_999::<f64>(6) - 22.46).abs() < 0.3);
        assert!((chi2_999::<f64>(30) - 59.70).abs() < 0.3);
    }
}
