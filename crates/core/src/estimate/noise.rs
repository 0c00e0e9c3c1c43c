//! The measurement noise the estimator adapts online from its own innovations.
//!
//! Covariance matching (Mehra 1972; Mohamed & Schwarz 1999): for a position measurement
//! `z = H x + n`, `n ~ N(0, R)`, the innovation `y = z − H x⁻` has `E[y yᵀ] = H P⁻ Hᵀ + R`.
//! So each frame gives, per axis `i`, an unbiased sample of the measurement variance
//!
//! ```text
//! r_i = y_i² − (P⁻)_ii − σ_t² v_i²          (σ_t² v vᵀ: the timestamp jitter's part of R)
//! ```
//!
//! and `R_ii` is their weighted mean with exponential forgetting (memory `noise_memory`
//! frames: a sample's weight decays by `1 − 1/memory` per frame; Sage & Husa 1969 form),
//! started from the configured σ with the weight of `PRIOR_WEIGHT` samples, bounded to
//! [`meas_sigma_min_m`, `meas_sigma_max_m`]². A sample weighs `w = (R_ii / S_ii)²`
//! (`S = H P⁻ Hᵀ + R` with the `R` of its frame): the Fisher information of `R` in one
//! normal innovation is `1 / (2 S²)`, so the frames just after an initial fit, whose
//! deliberately inflated `P⁻` dominates `S`, hardly count, and the frames of a converged
//! track count fully. Two guards keep it robust:
//! - a frame whose NIS (against the adapted covariance) is above `NOISE_GATE_FACTOR` ×
//!   the gate is an outlier or a re-hit, not noise: it gives no sample;
//! - each `y_i²` is capped at `SAMPLE_CAP` × its predicted variance `S_ii` (a winsorised
//!   mean: a lone large innovation moves `R` by a bounded amount; a normal sample is above
//!   the cap with probability 0.27 %).
//!
//! Frames the filter rejects still give samples (when they pass the looser noise gate):
//! when the true noise is larger than the adapted one, most frames fail the χ² gate, and
//! only they can tell. While no track runs, a failed initial fit gives its residual
//! variance as a sample (`RSS_i / (M − 3)`, the same cap), so a noise far above the prior
//! does not keep the track from ever starting.
//!
//! The estimate belongs to the camera, not to the ball: it survives the end of a track
//! and [`Estimator::reset`](super::Estimator::reset). It is O(1) per frame and holds six
//! numbers per axis pair, no window.

use crate::math::{Real, Vec3, lit};

/// Weight of the configured σ, in samples, in the adapted variance (it fades with the
/// memory like any sample).
const PRIOR_WEIGHT: f64 = 4.0;

/// A frame gives a noise sample only when its NIS is at most this factor times the gate.
pub(crate) const NOISE_GATE_FACTOR: f64 = 4.0;

/// Cap on a squared innovation, in units of its predicted variance.
const SAMPLE_CAP: f64 = 9.0;

/// The adapted per-axis measurement variance (frame T) and the weighted sums it comes from.
#[derive(Clone, Copy, Debug)]
pub struct MeasurementNoise<T: Real> {
    /// Σ λᵏ w_k r_k per axis.
    sum_r: Vec3<T>,
    /// Σ λᵏ w_k per axis.
    sum_w: Vec3<T>,
    /// Forgetting factor per sample, `1 − 1/memory`.
    lambda: T,
    samples: u32,
    prior_var: T,
    min_var: T,
    max_var: T,
    adapt: bool,
    var: Vec3<T>,
}

impl<T: Real> MeasurementNoise<T> {
    /// The noise at its prior `sigma_m` (per axis), adapted within `[min_m, max_m]` with a
    /// memory of `memory` samples (≥ 1), or fixed at the prior when `adapt` is false.
    pub(crate) fn new(sigma_m: T, min_m: T, max_m: T, memory: u32, adapt: bool) -> Self {
        let prior_var = sigma_m * sigma_m;
        let w0 = lit::<T>(PRIOR_WEIGHT);
        Self {
            sum_r: Vec3::repeat(prior_var * w0),
            sum_w: Vec3::repeat(w0),
            lambda: T::one() - T::one() / lit::<T>(f64::from(memory.max(1))),
            samples: 0,
            prior_var,
            min_var: min_m * min_m,
            max_var: max_m * max_m,
            adapt,
            var: Vec3::repeat(prior_var),
        }
    }

    /// The adapted variance per axis, m².
    pub fn variance(&self) -> Vec3<T> {
        self.var
    }

    /// The adapted standard deviation per axis, m.
    pub fn sigma_m(&self) -> Vec3<T> {
        self.var.map(|v| v.sqrt())
    }

    /// The largest per-axis σ over the configured one: how much noisier the camera is than
    /// configured (1 without adaptation).
    pub fn scale(&self) -> T {
        let m = self.var.x.max(self.var.y).max(self.var.z);
        (m / self.prior_var).sqrt()
    }

    /// Samples taken so far (saturating).
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// Forgets the samples: back to the prior.
    pub(crate) fn clear(&mut self) {
        let w0 = lit::<T>(PRIOR_WEIGHT);
        self.sum_r = Vec3::repeat(self.prior_var * w0);
        self.sum_w = Vec3::repeat(w0);
        self.samples = 0;
        self.var = Vec3::repeat(self.prior_var);
    }

    /// One frame's innovation `y` with its predicted variance `s` (diagonal of
    /// `H P⁻ Hᵀ + R`) and the part of it that is not measurement noise, `other`
    /// (`(P⁻)_ii + σ_t² v_i²`).
    pub(crate) fn add_innovation(&mut self, y: &Vec3<T>, s: &Vec3<T>, other: &Vec3<T>) {
        let cap = lit::<T>(SAMPLE_CAP);
        let r = y.zip_zip_map(s, other, |yi, si, oi| (yi * yi).min(cap * si) - oi);
        let w = s.zip_map(other, |si, oi| {
            let f = (si - oi) / si;
            f * f
        });
        self.push(r, w);
    }

    /// A failed initial fit's residual variance per axis (`RSS_i / dof`), capped at
    /// `SAMPLE_CAP` × the adapted variance plus `other` (the fit's non-noise variance).
    pub(crate) fn add_fit_residual(&mut self, rss_per_dof: &Vec3<T>, other: &Vec3<T>) {
        let cap = lit::<T>(SAMPLE_CAP);
        let r = rss_per_dof.zip_zip_map(&self.var, other, |r, v, o| r.min(cap * (v + o)) - o);
        self.push(r, Vec3::repeat(T::one()));
    }

    fn push(&mut self, r: Vec3<T>, w: Vec3<T>) {
        let ok = |v: &Vec3<T>| v.iter().all(|x| x.is_finite());
        if !self.adapt || !ok(&r) || !ok(&w) || w.iter().any(|x| *x < T::zero()) {
            return;
        }
        self.sum_r = self.sum_r * self.lambda + r.component_mul(&w);
        self.sum_w = self.sum_w * self.lambda + w;
        self.samples = self.samples.saturating_add(1);
        self.var = self
            .sum_r
            .component_div(&self.sum_w)
            .map(|v| v.max(self.min_var).min(self.max_var));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prior_then_the_forgetting_mean_bounded() {
        let mut n = MeasurementNoise::<f64>::new(0.002, 0.0005, 0.03, 1_000_000, true);
        assert!((n.sigma_m().x - 0.002).abs() < 1e-12);
        assert!((n.scale() - 1.0).abs() < 1e-12);
        // Eight samples of exactly (5 mm)², nothing else, an endless memory: (4·4 + 8·25)/12.
        for _ in 0..8 {
            n.add_innovation(&Vec3::repeat(0.005), &Vec3::repeat(1.0), &Vec3::zeros());
        }
        let want = (4.0 * 4e-6 + 8.0 * 25e-6) / 12.0;
        assert!((n.variance().y / want - 1.0).abs() < 1e-5);
        assert_eq!(n.samples(), 8);
        // A short memory forgets: after many samples of (1 mm)² the variance is theirs.
        let mut m = MeasurementNoise::<f64>::new(0.002, 0.0005, 0.03, 10, true);
        for _ in 0..400 {
            m.add_innovation(&Vec3::repeat(0.001), &Vec3::repeat(1.0), &Vec3::zeros());
        }
        assert!((m.sigma_m().z - 0.001).abs() < 1e-9);
        // Bounded below and above (samples of 0 − 0.5 with weight ¼, then of 1 m²).
        for _ in 0..400 {
            m.add_innovation(&Vec3::zeros(), &Vec3::repeat(1.0), &Vec3::repeat(0.5));
        }
        assert!((m.sigma_m().x - 0.0005).abs() < 1e-12);
        for _ in 0..400 {
            m.add_innovation(&Vec3::repeat(1.0), &Vec3::repeat(1.0), &Vec3::zeros());
        }
        assert!((m.sigma_m().x - 0.03).abs() < 1e-12);
        m.clear();
        assert_eq!(m.samples(), 0);
        assert!((m.sigma_m().x - 0.002).abs() < 1e-12);
        // A sample whose predicted variance is mostly the state's (P⁻ = 3 R) weighs 1/16.
        let mut k = MeasurementNoise::<f64>::new(0.002, 0.0005, 0.03, 1_000_000, true);
        k.add_innovation(&Vec3::zeros(), &Vec3::repeat(16e-6), &Vec3::repeat(12e-6));
        let want = (4.0 * 4e-6 - 12e-6 / 16.0) / (4.0 + 1.0 / 16.0);
        assert!((k.variance().x / want - 1.0).abs() < 1e-5);
    }

    #[test]
    fn a_large_innovation_is_capped() {
        let mut n = MeasurementNoise::<f64>::new(0.002, 0.0005, 0.1, 1_000_000, true);
        // S = (2 mm)² and no other variance: a 1 m innovation counts as 9 S.
        n.add_innovation(&Vec3::repeat(1.0), &Vec3::repeat(4e-6), &Vec3::zeros());
        let want = (4.0 * 4e-6 + 36e-6) / 5.0;
        assert!((n.variance().x / want - 1.0).abs() < 1e-5);
    }

    #[test]
    fn fixed_without_adaptation() {
        let mut n = MeasurementNoise::<f32>::new(0.002, 0.0005, 0.03, 100, false);
        n.add_innovation(&Vec3::repeat(0.01), &Vec3::repeat(1.0), &Vec3::zeros());
        assert_eq!(n.samples(), 0);
        assert!((n.sigma_m().x - 0.002).abs() < 1e-9);
    }
}
