//! The incoming balls' spin, learned across tracks: an empirical-Bayes prior for the next
//! track's spin.
//!
//! A new track starts from a zero-mean spin prior (σ `spin_prior_sigma_rad_s` per axis): over
//! its first frames the spin is barely observable (only the Magnus term acts, about
//! `k_m |ω| |v|` ≈ 1 m/s² for 35 rad/s at 4 m/s), so a long prediction from a young track
//! (a bounce 0.3 s ahead) carries the prior's spread. The balls of one opponent are not spread
//! around zero spin, though: on the real flights of `data/real-flights-125hz` the spin
//! estimated at the end of each flight's first half has a median topspin of 48 rad/s
//! (`docs/estimation.md`, "The learned spin prior").
//!
//! With `learn_spin_prior` on, every bounce the estimator goes through adds a sample: the
//! track's incoming spin at the touch, `ŝ_k`, and its covariance `P_k`, both expressed in the
//! ball's own axes (below) so that balls flying in different directions share one prior. The
//! prior is a Gaussian `N(m, diag(σ²))` fitted by the EM update of a hierarchical Gaussian
//! model, with forgetting (memory `spin_prior_memory` samples):
//!
//! `m = Σ w_k ŝ_k / Σ w_k`, `σ_i² = Σ w_k ((ŝ_k,i − m_i)² + P_k,ii) / Σ w_k`.
//!
//! The `P_k` term is what keeps the prior honest: a posterior mean is shrunk toward its prior,
//! so the spread of the `ŝ_k` alone underestimates the population's; an unobservable
//! component (the spin about the velocity, which does not act in flight) has `ŝ_k ≈ m` and
//! `P_k ≈ σ²`, so its prior stays where it was instead of collapsing. `σ` is bounded to
//! [`SIGMA_RANGE_RAD_S`] and `|m|` to [`MAX_MEAN_RAD_S`]; the prior is used once
//! [`MIN_SAMPLES`] bounces have taught it.
//!
//! **The ball's axes**, from its velocity `v` (frame T, z up):
//! `e_top = (ẑ × v) / |ẑ × v|` (a spin along it is topspin: the Magnus force `k_m ω × v`
//! points down for a level flight), `e_along = v / |v|`, `e_side = e_along × e_top` (about
//! upward for a level flight: sidespin). A nearly vertical velocity (`|ẑ × v| < 0.1 |v|`)
//! has no such axes: it neither teaches nor uses the prior.

use super::jacobian::{Mat9, set};
use crate::ball::BallState;
use crate::math::{Real, Vec3, lit};
use nalgebra::Matrix3;

/// Bounces needed before the learned prior replaces the configured one.
pub const MIN_SAMPLES: u32 = 5;
/// Bounds of the learned σ per axis, rad/s.
pub const SIGMA_RANGE_RAD_S: (f64, f64) = (5.0, 300.0);
/// Bound of each learned mean component, rad/s.
pub const MAX_MEAN_RAD_S: f64 = 500.0;
/// Smallest horizontal part of the velocity, as a fraction of the speed, for the ball's axes.
const MIN_LEVEL_FRACTION: f64 = 0.1;

/// The rotation whose columns are the ball's axes `(e_top, e_side, e_along)` in frame T, for
/// velocity `v`; `None` for a nearly vertical or zero velocity.
pub fn ball_axes<T: Real>(v: &Vec3<T>) -> Option<Matrix3<T>> {
    let speed = v.norm();
    let top = Vec3::new(-v.y, v.x, T::zero());
    let level = top.norm();
    let level_enough = speed > T::zero() && level >= lit::<T>(MIN_LEVEL_FRACTION) * speed;
    if !level_enough {
        return None;
    }
    let e_top = top / level;
    let e_along = v / speed;
    let e_side = e_along.cross(&e_top);
    Some(Matrix3::from_columns(&[e_top, e_side, e_along]))
}

/// The learned spin prior (see the module docs). Plain data; `Copy`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpinPrior<T: Real> {
    enabled: bool,
    memory: u32,
    samples: u32,
    /// Weighted first moment of the samples, ball axes, rad/s.
    mean: Vec3<T>,
    /// Weighted second moment `E[ŝ² + P]` per ball axis, (rad/s)².
    second: Vec3<T>,
}

impl<T: Real> SpinPrior<T> {
    /// An empty prior: it learns only when `enabled`; `memory` ≥ 1 samples.
    pub fn new(memory: u32, enabled: bool) -> Self {
        Self {
            enabled,
            memory: memory.max(1),
            samples: 0,
            mean: Vec3::zeros(),
            second: Vec3::zeros(),
        }
    }

    /// Bounces that taught the prior.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// Forgets what was learned (another opponent).
    pub fn clear(&mut self) {
        *self = Self::new(self.memory, self.enabled);
    }

    /// Adds one bounce's incoming spin `spin` (frame T, rad/s) with its covariance `cov`
    /// ((rad/s)², frame T) for a ball of velocity `vel`. Returns whether it was taken (learning
    /// on, finite input, a velocity with the ball's axes).
    pub fn observe(&mut self, vel: &Vec3<T>, spin: &Vec3<T>, cov: &Matrix3<T>) -> bool {
        if !self.enabled || !crate::math::finite3(spin) || !cov.iter().all(|c| c.is_finite()) {
            return false;
        }
        let Some(r) = ball_axes(vel) else {
            return false;
        };
        let s = r.transpose() * spin;
        let p = r.transpose() * cov * r;
        let p_diag = Vec3::new(p.m11, p.m22, p.m33).map(|x| x.max(T::zero()));
        let n = self.samples.saturating_add(1).min(self.memory);
        let w = T::one() / lit::<T>(f64::from(n));
        self.mean += (s - self.mean) * w;
        self.second += (s.component_mul(&s) + p_diag - self.second) * w;
        self.samples = self.samples.saturating_add(1);
        true
    }

    /// The prior's mean and σ per ball axis (`e_top`, `e_side`, `e_along`), bounded, once
    /// [`MIN_SAMPLES`] bounces taught it and learning is on; `None` before.
    pub fn learned(&self) -> Option<(Vec3<T>, Vec3<T>)> {
        if !self.enabled || self.samples < MIN_SAMPLES {
            return None;
        }
        let (lo, hi) = (lit::<T>(SIGMA_RANGE_RAD_S.0), lit::<T>(SIGMA_RANGE_RAD_S.1));
        let m_max = lit::<T>(MAX_MEAN_RAD_S);
        let mean = self.mean.map(|m| m.max(-m_max).min(m_max));
        let sigma = (self.second - self.mean.component_mul(&self.mean))
            .map(|v| v.max(T::zero()).sqrt().max(lo).min(hi));
        Some((mean, sigma))
    }

    /// The prior for a new track of velocity `vel`: its spin mean and covariance in frame T,
    /// or `None` (not learned yet, or a velocity without the ball's axes): the configured
    /// zero-mean prior then.
    pub fn for_velocity(&self, vel: &Vec3<T>) -> Option<(Vec3<T>, Matrix3<T>)> {
        let (mean, sigma) = self.learned()?;
        let r = ball_axes(vel)?;
        let var = Matrix3::from_diagonal(&sigma.component_mul(&sigma));
        Some((r * mean, r * var * r.transpose()))
    }

    /// Gives a new flight's fit (`state`, its 9-D covariance `cov`) this prior
    /// ([`for_velocity`](Self::for_velocity)); unchanged without one (the fit's zero mean and
    /// configured σ stay).
    pub fn apply(&self, state: &mut BallState<T>, cov: &mut Mat9<T>) {
        let Some((mean, c)) = self.for_velocity(&state.vel) else {
            return;
        };
        state.spin = mean;
        // nalgebra stores column-major: entry k is row k % 3, column k / 3.
        for (k, v) in c.iter().enumerate() {
            set(cov, 6 + k % 3, 6 + k / 3, *v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_are_orthonormal_and_topspin_presses_a_level_ball_down() {
        for v in [
            Vec3::<f64>::new(0.0, -4.0, 0.0),
            Vec3::new(0.5, -3.6, -3.0),
            Vec3::new(-1.0, 5.0, 1.0),
        ] {
            let r = ball_axes(&v).expect("axes");
            assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-12);
            assert!((r.determinant() - 1.0).abs() < 1e-12);
            // Magnus ω × v of a pure topspin has a downward part.
            let magnus = r.column(0).into_owned().cross(&v);
            assert!(magnus.z < 0.0, "{v:?}");
        }
        assert!(ball_axes(&Vec3::new(0.0, 0.01, -3.0)).is_none());
        assert!(ball_axes(&Vec3::<f64>::zeros()).is_none());
    }

    #[test]
    fn learns_the_population_and_keeps_an_unobserved_axis_wide() {
        let mut prior = SpinPrior::<f64>::new(100, true);
        let mut rng = crate::testing::Rng::new(7);
        // Topspin 50 ± 20, sidespin 0 ± 10, well observed (posterior σ 5); the spin about the
        // velocity unobserved (estimate = the old prior mean 0, posterior σ 35).
        for _ in 0..400 {
            let v = Vec3::new(rng.range(-0.5, 0.5), rng.range(-5.0, -3.0), -2.5);
            let r = ball_axes(&v).expect("axes");
            let top = 50.0 + 20.0 * rng.normal() + 5.0 * rng.normal();
            let side = 10.0 * rng.normal() + 5.0 * rng.normal();
            let s = r * Vec3::new(top, side, 0.0);
            let p = r * Matrix3::from_diagonal(&Vec3::new(25.0, 25.0, 35.0 * 35.0)) * r.transpose();
            assert!(prior.observe(&v, &s, &p));
        }
        let (m, sig) = prior.learned().expect("learned");
        assert!((m.x - 50.0).abs() < 6.0, "{m:?}");
        assert!(m.y.abs() < 4.0 && m.z.abs() < 1e-9, "{m:?}");
        // Population σ plus the posterior σ: sqrt(20² + 5² + 5²) ≈ 21.2, sqrt(10² + 5² + 5²) ≈ 12.2.
        assert!(
            (sig.x - 21.2).abs() < 3.0 && (sig.y - 12.2).abs() < 2.0,
            "{sig:?}"
        );
        assert!((sig.z - 35.0).abs() < 1e-6, "{sig:?}");
    }

    #[test]
    fn off_or_young_gives_nothing_and_bad_samples_are_refused() {
        let v = Vec3::new(0.0, -4.0, -1.0);
        let s = Vec3::new(40.0, 0.0, 0.0);
        let p = Matrix3::identity() * 100.0;
        let mut off = SpinPrior::<f64>::new(30, false);
        assert!(!off.observe(&v, &s, &p));
        let mut on = SpinPrior::<f64>::new(30, true);
        for _ in 0..MIN_SAMPLES - 1 {
            assert!(on.observe(&v, &s, &p));
        }
        assert!(on.for_velocity(&v).is_none());
        assert!(!on.observe(&v, &Vec3::new(f64::NAN, 0.0, 0.0), &p));
        assert!(!on.observe(&Vec3::new(0.0, 0.0, -3.0), &s, &p));
        assert!(on.observe(&v, &s, &p));
        let (mean, cov) = on.for_velocity(&v).expect("learned");
        assert!((mean - s).norm() < 1e-9, "{mean:?}");
        assert!(cov.iter().all(|c| c.is_finite()));
        on.clear();
        assert_eq!(on.samples(), 0);
        assert!(on.learned().is_none());
    }
}
