//! The estimator's configuration: noise model, gating, initialisation and quality limits.

use super::error::EstimateError;
use crate::math::{Real, lit};

/// Smallest number of frames of the initial fit (a quadratic per axis has 3 unknowns; one
/// more frame gives the residual test something to test).
pub const MIN_INIT_FRAMES: u8 = 4;

/// Configuration of the [`Estimator`](super::Estimator). Plain data: [`Default`] gives the
/// values documented on each field (`docs/estimation.md` explains them), `validate()`
/// refuses non-finite and out-of-range values.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct EstimatorParams<T: Real> {
    /// Standard deviation of each coordinate of a measured position, m (default 2 mm):
    /// the prior of the adapted noise (`adapt_noise`), or the noise itself without it.
    /// A frame that carries its own covariance uses that instead.
    pub meas_sigma_m: T,
    /// Adapt the measurement noise online from the innovations (covariance matching with
    /// a memory of `noise_memory` frames, `estimate/noise.rs`; default true).
    pub adapt_noise: bool,
    /// Lower bound of the adapted σ per axis, m (default 0.5 mm).
    pub meas_sigma_min_m: T,
    /// Upper bound of the adapted σ per axis, m (default 30 mm).
    pub meas_sigma_max_m: T,
    /// Memory of the adaptation, frames: a sample's weight decays by `1 − 1/memory` per
    /// frame (default 150, about three rally balls at 100 Hz; 10..=100 000).
    pub noise_memory: u32,
    /// Standard deviation of a frame's timestamp error, s (default 0.3 ms: ±0.5 ms
    /// uniform). Enters the measurement covariance as `σ_t² v vᵀ`.
    pub time_jitter_sigma_s: T,
    /// Power spectral density of the white acceleration noise of the flight model,
    /// m²/s³ (default 0.005: ≈ 0.7 m/s² r.m.s. over a 10 ms frame, room for the model
    /// error of the flight law; the MuJoCo reference favours smaller values).
    pub accel_noise_psd: T,
    /// Power spectral density of the white spin-rate noise, rad²/s³ (default 1).
    pub spin_noise_psd: T,
    /// Prior standard deviation of each spin component at initialisation, rad/s
    /// (default 35, the prior mean is zero: a 3-D normal with σ = 35 per axis has a median
    /// norm of 54 rad/s, the median spin of real rally balls, `docs/physics.md`).
    pub spin_prior_sigma_rad_s: T,
    /// Frames of the initial quadratic fit (default 5, at least [`MIN_INIT_FRAMES`]).
    pub init_frames: u8,
    /// Factor on the initial fit's covariance (default 4, i.e. σ × 2: the quadratic is only
    /// an approximation of the flight).
    pub init_cov_scale: T,
    /// Gate on the normalised innovation squared (Mahalanobis distance², χ² with 3
    /// degrees of freedom); a frame above it is rejected (default 16.27: p = 0.999).
    pub gate_chi2: T,
    /// A frame above the gate but within 4 × the gate (the noise adaptation's own bound
    /// between noise and outlier) is used with its innovation covariance inflated onto the
    /// gate instead of being rejected (default true; `docs/estimation.md`, "Gating").
    pub soft_gate: bool,
    /// Consecutive rejections after which the estimator re-initialises from the rejected
    /// frames (default 4: a re-hit, a missed bounce or a lost track).
    pub reinit_after: u8,
    /// Largest time between frames, s; a longer gap drops the track (default 0.2 s).
    pub max_gap_s: T,
    /// Largest propagation sub-step, s (default 2 ms).
    pub max_substep_s: T,
    /// Extra process noise of a table bounce, position, m (default 1 mm).
    pub bounce_pos_sigma_m: T,
    /// Extra process noise of a table bounce, each velocity component, m/s (default
    /// 0.03: the impact map's error against the MuJoCo contact, `docs/physics.md`).
    pub bounce_vel_sigma_m_s: T,
    /// Extra process noise of a table bounce, each spin component, rad/s (default 3).
    pub bounce_spin_sigma_rad_s: T,
    /// The spread of a real table's bounce about the map, position, m (default 3 mm). When
    /// a frame within 60 ms after a bounce fails the gate, the bounce's covariance is
    /// widened once from the `bounce_*` σ to these and the frame is tried again (real bounces
    /// depart from the map by 0.1–0.5 m/s per axis, `docs/estimation.md`).
    pub bounce_real_pos_sigma_m: T,
    /// The spread of a real table's bounce, each velocity component, m/s (default 0.3).
    pub bounce_real_vel_sigma_m_s: T,
    /// The spread of a real table's bounce, each spin component, rad/s (default 30).
    pub bounce_real_spin_sigma_rad_s: T,
    /// Learn the table's bounce online: the restitution and a scale on the map's tangential
    /// impulse, from each bounce the estimator goes through (`estimate/bounce_learning.rs`;
    /// default false: on the real flights it learns the real restitution, but the model's
    /// too-high one was hiding the missing post-bounce drag, so the crossings got worse,
    /// `docs/estimation.md`). The learned map replaces the model's in the propagation and
    /// in [`Estimator::model`](super::Estimator::model), which the controller's strike
    /// selection uses.
    pub learn_bounce: bool,
    /// Memory of the bounce learning, bounces: a bounce's weight decays by `1 − 1/memory`
    /// per later bounce (default 30; 1..=10 000).
    pub bounce_memory: u32,
    /// Learn the incoming balls' spin as the prior of the next track's spin: mean and spread
    /// in the ball's own axes, from the spin each bounce's incoming track carries
    /// (`estimate/spin_prior.rs`, an empirical-Bayes prior; default true: a new flight
    /// starts from what the earlier ones taught, kept across `reset()` like the noise).
    pub learn_spin_prior: bool,
    /// Memory of the spin prior, bounces (default 30; 1..=10 000).
    pub spin_prior_memory: u32,
    /// Quality: accepted frames needed before the estimate is usable (default 6).
    pub usable_min_frames: u32,
    /// Quality: rejections in a row up to the newest frame that still leave the estimate
    /// usable (default 1: a lone outlier does not; a run does — a re-hit or a lost track).
    pub usable_max_rejections: u32,
    /// Quality: largest position σ (root of the largest variance) of a usable estimate, m
    /// (default 5 mm).
    pub usable_max_pos_sigma_m: T,
    /// Quality: largest velocity σ of a usable estimate, m/s (default 0.15).
    pub usable_max_vel_sigma_m_s: T,
    /// Quality: largest running mean of the NIS of a usable estimate (default 9; the
    /// expected value is 3).
    pub usable_max_nis: T,
}

impl<T: Real> Default for EstimatorParams<T> {
    fn default() -> Self {
        Self {
            meas_sigma_m: lit(0.002),
            adapt_noise: true,
            meas_sigma_min_m: lit(0.0005),
            meas_sigma_max_m: lit(0.03),
            noise_memory: 150,
            time_jitter_sigma_s: lit(0.0003),
            accel_noise_psd: lit(0.005),
            spin_noise_psd: lit(1.0),
            spin_prior_sigma_rad_s: lit(35.0),
            init_frames: 5,
            init_cov_scale: lit(4.0),
            gate_chi2: lit(16.27),
            soft_gate: true,
            reinit_after: 4,
            max_gap_s: lit(0.2),
            max_substep_s: lit(0.002),
            bounce_pos_sigma_m: lit(0.001),
            bounce_vel_sigma_m_s: lit(0.03),
            bounce_spin_sigma_rad_s: lit(3.0),
            bounce_real_pos_sigma_m: lit(0.003),
            bounce_real_vel_sigma_m_s: lit(0.3),
            bounce_real_spin_sigma_rad_s: lit(30.0),
            learn_bounce: false,
            bounce_memory: 30,
            learn_spin_prior: true,
            spin_prior_memory: 30,
            usable_min_frames: 6,
            usable_max_rejections: 1,
            usable_max_pos_sigma_m: lit(0.005),
            usable_max_vel_sigma_m_s: lit(0.15),
            usable_max_nis: lit(9.0),
        }
    }
}

fn range<T: Real>(x: T, lo: f64, hi: f64, name: &'static str) -> Result<(), EstimateError> {
    if !x.is_finite() {
        return Err(EstimateError::NonFinite(name));
    }
    if x < lit(lo) || x > lit(hi) {
        return Err(EstimateError::InvalidInput(name));
    }
    Ok(())
}

impl<T: Real> EstimatorParams<T> {
    /// Refuses non-finite values and values outside their physical range.
    pub fn validate(&self) -> Result<(), EstimateError> {
        range(self.meas_sigma_m, 1e-5, 0.1, "meas_sigma_m")?;
        range(self.meas_sigma_min_m, 1e-5, 0.1, "meas_sigma_min_m")?;
        range(self.meas_sigma_max_m, 1e-5, 0.1, "meas_sigma_max_m")?;
        if !(self.meas_sigma_min_m <= self.meas_sigma_m
            && self.meas_sigma_m <= self.meas_sigma_max_m)
        {
            return Err(EstimateError::InvalidInput(
                "meas_sigma_m (meas_sigma_min_m <= meas_sigma_m <= meas_sigma_max_m)",
            ));
        }
        if !(10..=100_000).contains(&self.noise_memory) {
            return Err(EstimateError::InvalidInput("noise_memory (10..=100000)"));
        }
        if !(1..=10_000).contains(&self.bounce_memory) {
            return Err(EstimateError::InvalidInput("bounce_memory (1..=10000)"));
        }
        if !(1..=10_000).contains(&self.spin_prior_memory) {
            return Err(EstimateError::InvalidInput("spin_prior_memory (1..=10000)"));
        }
        range(self.time_jitter_sigma_s, 0.0, 0.01, "time_jitter_sigma_s")?;
        range(self.accel_noise_psd, 0.0, 1e3, "accel_noise_psd")?;
        range(self.spin_noise_psd, 0.0, 1e6, "spin_noise_psd")?;
        range(
            self.spin_prior_sigma_rad_s,
            1e-3,
            1e3,
            "spin_prior_sigma_rad_s",
        )?;
        if self.init_frames < MIN_INIT_FRAMES || self.init_frames > 32 {
            return Err(EstimateError::InvalidInput("init_frames (4..=32)"));
        }
        range(self.init_cov_scale, 1.0, 1e4, "init_cov_scale")?;
        range(self.gate_chi2, 1.0, 1e6, "gate_chi2")?;
        if self.reinit_after == 0 {
            return Err(EstimateError::InvalidInput("reinit_after (at least 1)"));
        }
        range(self.max_gap_s, 1e-3, 1.0, "max_gap_s")?;
        range(self.max_substep_s, 1e-4, 0.01, "max_substep_s")?;
        range(self.bounce_pos_sigma_m, 0.0, 0.1, "bounce_pos_sigma_m")?;
        range(self.bounce_vel_sigma_m_s, 0.0, 10.0, "bounce_vel_sigma_m_s")?;
        range(
            self.bounce_spin_sigma_rad_s,
            0.0,
            1e3,
            "bounce_spin_sigma_rad_s",
        )?;
        range(
            self.bounce_real_pos_sigma_m,
            0.0,
            0.1,
            "bounce_real_pos_sigma_m",
        )?;
        range(
            self.bounce_real_vel_sigma_m_s,
            0.0,
            10.0,
            "bounce_real_vel_sigma_m_s",
        )?;
        range(
            self.bounce_real_spin_sigma_rad_s,
            0.0,
            1e3,
            "bounce_real_spin_sigma_rad_s",
        )?;
        range(
            self.usable_max_pos_sigma_m,
            0.0,
            10.0,
            "usable_max_pos_sigma_m",
        )?;
        range(
            self.usable_max_vel_sigma_m_s,
            0.0,
            100.0,
            "usable_max_vel_sigma_m_s",
        )?;
        range(self.usable_max_nis, 0.0, 1e6, "usable_max_nis")?;
        Ok(())
    }

    /// Sets the measurement noise σ, m.
    #[must_use]
    pub fn with_meas_sigma_m(mut self, s: T) -> Self {
        self.meas_sigma_m = s;
        self
    }

    /// Turns the online adaptation of the measurement noise on or off.
    #[must_use]
    pub fn with_adapt_noise(mut self, on: bool) -> Self {
        self.adapt_noise = on;
        self
    }

    /// Sets the bounds of the adapted measurement σ, m.
    #[must_use]
    pub fn with_meas_sigma_bounds_m(mut self, min: T, max: T) -> Self {
        self.meas_sigma_min_m = min;
        self.meas_sigma_max_m = max;
        self
    }

    /// Sets the timestamp jitter σ, s.
    #[must_use]
    pub fn with_time_jitter_sigma_s(mut self, s: T) -> Self {
        self.time_jitter_sigma_s = s;
        self
    }

    /// Sets the acceleration noise PSD, m²/s³.
    #[must_use]
    pub fn with_accel_noise_psd(mut self, q: T) -> Self {
        self.accel_noise_psd = q;
        self
    }

    /// Sets the spin prior σ, rad/s.
    #[must_use]
    pub fn with_spin_prior_sigma_rad_s(mut self, s: T) -> Self {
        self.spin_prior_sigma_rad_s = s;
        self
    }

    /// Sets the NIS gate.
    #[must_use]
    pub fn with_gate_chi2(mut self, g: T) -> Self {
        self.gate_chi2 = g;
        self
    }

    /// Sets the number of frames of the initial fit.
    #[must_use]
    pub fn with_init_frames(mut self, n: u8) -> Self {
        self.init_frames = n;
        self
    }

    /// Sets the number of consecutive rejections that trigger a re-initialisation.
    #[must_use]
    pub fn with_reinit_after(mut self, n: u8) -> Self {
        self.reinit_after = n;
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn defaults_validate<T: Real>() {
        assert_eq!(EstimatorParams::<T>::default().validate(), Ok(()));
        let p = EstimatorParams::<T>::default().with_meas_sigma_m(lit::<T>(f64::NAN));
        assert!(matches!(p.validate(), Err(EstimateError::NonFinite(_))));
        let p = EstimatorParams::<T>::default().with_init_frames(3);
        assert!(matches!(p.validate(), Err(EstimateError::InvalidInput(_))));
        let p = EstimatorParams::<T>::default().with_gate_chi2(lit(-1.0));
        assert!(matches!(p.validate(), Err(EstimateError::InvalidInput(_))));
        let p = EstimatorParams::<T>::default().with_reinit_after(0);
        assert!(p.validate().is_err());
        // The prior σ must lie within the adaptation's bounds.
        let p = EstimatorParams::<T>::default().with_meas_sigma_bounds_m(lit(0.003), lit(0.01));
        assert!(matches!(p.validate(), Err(EstimateError::InvalidInput(_))));
        let p = EstimatorParams::<T> {
            noise_memory: 5,
            ..Default::default()
        };
        assert!(matches!(p.validate(), Err(EstimateError::InvalidInput(_))));
    }

    #[test]
    fn params_validate_f64() {
        defaults_validate::<f64>();
    }

    #[test]
    fn params_validate_f32() {
        defaults_validate::<f32>();
    }
}
