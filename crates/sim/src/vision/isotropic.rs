//! The isotropic camera model: the true centre plus Gaussian noise of σ per axis of frame
//! T, seen inside a box of frame T (`VisionConfig::noise_sigma_m`, `field_of_view_m`).

use nalgebra::Matrix3;
use pingpong_core::math::Vec3;

use super::Measured;
use crate::config::VisionConfig;
use crate::rng::Rng;

/// The model of a validated configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Isotropic {
    sigma_m: [f64; 3],
    field_of_view_m: [[f64; 3]; 2],
    /// `diag(σ²)` when the frames carry a covariance and every σ > 0.
    cov: Option<Matrix3<f64>>,
}

impl Isotropic {
    /// The model of `cfg`.
    pub fn new(cfg: &VisionConfig) -> Self {
        let s = cfg.noise_sigma_m;
        Self {
            sigma_m: s,
            field_of_view_m: cfg.field_of_view_m,
            cov: (cfg.provides_covariance && s.iter().all(|&x| x > 0.0))
                .then(|| Matrix3::from_diagonal(&Vec3::new(s[0] * s[0], s[1] * s[1], s[2] * s[2]))),
        }
    }

    /// One frame exposed at `t_s`: three noise draws (always), then the measurement of the
    /// ball if it is in play and in the box; `outlier` replaces the noise.
    pub fn measure(
        &self,
        rng: &mut Rng,
        t_s: f64,
        outlier: Option<Vec3<f64>>,
        ball_at: &impl Fn(f64) -> Option<Vec3<f64>>,
    ) -> Measured {
        let s = self.sigma_m;
        let noise = Vec3::new(rng.gauss(s[0]), rng.gauss(s[1]), rng.gauss(s[2]));
        match ball_at(t_s).filter(|p| self.in_view(p)) {
            None => Measured::NoBall,
            Some(p) => Measured::Seen {
                true_pos: p,
                pos: p + outlier.unwrap_or(noise),
                cov: self.cov,
            },
        }
    }

    fn in_view(&self, p: &Vec3<f64>) -> bool {
        let [lo, hi] = &self.field_of_view_m;
        (0..3).all(|i| p[i] >= lo[i] && p[i] <= hi[i])
    }
}
