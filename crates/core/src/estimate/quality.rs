//! How much an estimate can be trusted.

use crate::math::Real;

/// The estimator's own account of its estimate (see `docs/estimation.md`, quality).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quality<T: Real> {
    /// `true` once there is an estimate.
    pub initialized: bool,
    /// Frames taken into the current track (the initial fit's included) since the last
    /// (re)initialisation.
    pub frames_used: u32,
    /// Frames rejected by the gate since the last (re)initialisation.
    pub frames_rejected: u32,
    /// Rejections in a row up to the newest frame.
    pub consecutive_rejections: u32,
    /// Running mean of the normalised innovation squared of accepted frames (expected 3
    /// for a consistent filter; much larger: the noise model is too optimistic).
    pub nis_mean: T,
    /// Largest per-axis position standard deviation from the covariance, m.
    pub pos_sigma_m: T,
    /// Largest per-axis velocity standard deviation, m/s.
    pub vel_sigma_m_s: T,
    /// Largest per-axis spin standard deviation, rad/s (the spin component along the
    /// velocity is not observable in flight: it stays near its prior).
    pub spin_sigma_rad_s: T,
    pub(crate) usable: bool,
}

impl<T: Real> Quality<T> {
    /// `true` when the estimate is good enough to act on: initialised, at least
    /// `usable_min_frames` frames taken, at most `usable_max_rejections` rejections in a
    /// row, position and velocity σ and the NIS mean under their limits ([`EstimatorParams`](super::EstimatorParams)).
    pub fn usable(&self) -> bool {
        self.usable
    }

    /// The quality of an estimator with no estimate.
    pub(crate) fn none() -> Self {
        Self {
            initialized: false,
            frames_used: 0,
            frames_rejected: 0,
            consecutive_rejections: 0,
            nis_mean: T::zero(),
            pos_sigma_m: T::zero(),
            vel_sigma_m_s: T::zero(),
            spin_sigma_rad_s: T::zero(),
            usable: false,
        }
    }
}
