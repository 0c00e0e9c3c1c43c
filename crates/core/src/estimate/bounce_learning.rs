//! The table's bounce, learned online from the bounces the estimator sees.
//!
//! A real table departs from the configured impact map (`ball/bounce.rs`): the real set of
//! `data/real-flights-125hz` keeps 0.89 of the vertical speed where the MuJoCo-matched map
//! keeps 0.97, and takes a larger tangential impulse (`docs/ball-physics.md`). Every bounce
//! the estimator goes through measures both: the incoming state at the touch comes from the
//! track, the take-off velocity from a fit of the frames after it
//! ([`fit_takeoff`]). Two numbers are learned, each as an information-weighted mean with
//! forgetting (memory `bounce_memory` bounces), starting from the configured map as a prior:
//!
//! - the restitution `e`, from `e_k = v'_z / (−v_z)`;
//! - a scale `κ` on the map's tangential impulse (μ and α_max both times κ, so
//!   `α = κ min(μ (1+e) |v_z| / |u|, α_max)`), from
//!   `κ_k = (Δv_T · Δ₁) / |Δ₁|²` with `Δ₁ = −α₁ u` the map's impulse at κ = 1 and `Δv_T` the
//!   measured change of the tangential velocity.
//!
//! Each sample's variance comes from the take-off fit, the track's velocity covariance and,
//! for κ, its spin covariance (the slip `u` depends on the spin). The learned map stays in the
//! physical range: `0.5 ≤ e ≤ 1`, `0.25 ≤ κ ≤ 4` and `κ α_max ≤ α_roll`, the impulse that
//! stops the contact point (`α_roll = 1 / (1 + m λ² r² / I)`): beyond it friction would
//! reverse the slip. `docs/estimation.md` ("The learned bounce") gives the measured effect.

use super::init::{Frames, MAX_FIT_FRAMES};
use super::observation::Observation;
use crate::ball::{BallParams, BallState, BounceParams, flight};
use crate::math::{Real, Vec2, Vec3, lit, secs_from_us};

/// Smallest incoming normal speed whose bounce teaches the restitution, m/s.
const MIN_VZ_IN_M_S: f64 = 0.8;
/// Smallest tangential impulse of the map (at κ = 1) that teaches κ, m/s.
const MIN_IMPULSE_M_S: f64 = 0.05;
/// Prior σ of the restitution (the configured map's value is its mean).
const PRIOR_SIGMA_E: f64 = 0.03;
/// Prior σ of κ (1 is its mean).
const PRIOR_SIGMA_KAPPA: f64 = 0.2;
/// Bounds of the learned values.
const E_RANGE: (f64, f64) = (0.5, 1.0);
const KAPPA_RANGE: (f64, f64) = (0.25, 4.0);
/// A residual over this many σ drops its frame from the take-off fit.
const OUTLIER_SIGMAS: f64 = 4.0;
/// A take-off fit whose χ² per degree of freedom exceeds this is not a free flight.
const MAX_CHI2_PER_DOF: f64 = 4.0;
/// Fewest frames of a take-off fit.
pub(crate) const MIN_TAKEOFF_FRAMES: usize = 5;

/// One bounce as the estimator saw it: the incoming state at the touch with its velocity
/// and spin variances (diagonal), and the measured take-off velocity with its variance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BounceSample<T: Real> {
    /// Incoming state at the touch, table frame T.
    pub before: BallState<T>,
    /// Variance of each incoming velocity component, (m/s)².
    pub before_vel_var: Vec3<T>,
    /// Variance of each incoming spin component, (rad/s)².
    pub before_spin_var: Vec3<T>,
    /// Measured take-off velocity, m/s.
    pub takeoff_vel: Vec3<T>,
    /// Its variance per component, (m/s)².
    pub takeoff_vel_var: Vec3<T>,
}

/// The learned bounce: the configured map and the weighted sums of the two learned numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BounceLearning<T: Real> {
    base: BounceParams<T>,
    /// Σ λᵏ e_k / var_k and Σ λᵏ / var_k (with the prior as the first sample).
    e_sum: T,
    e_info: T,
    kappa_sum: T,
    kappa_info: T,
    lambda: T,
    samples: u32,
    enabled: bool,
}

impl<T: Real> BounceLearning<T> {
    /// Learning from the configured map `base` with a memory of `memory` bounces (≥ 1);
    /// with `enabled` false the map stays `base`.
    pub fn new(base: BounceParams<T>, memory: u32, enabled: bool) -> Self {
        let (ie, ik) = prior_info::<T>();
        Self {
            base,
            e_sum: base.restitution * ie,
            e_info: ie,
            kappa_sum: ik,
            kappa_info: ik,
            lambda: T::one() - T::one() / lit::<T>(f64::from(memory.max(1))),
            samples: 0,
            enabled,
        }
    }

    /// Forgets the learned bounces: back to the configured map.
    pub fn clear(&mut self) {
        let (ie, ik) = prior_info::<T>();
        self.e_sum = self.base.restitution * ie;
        self.e_info = ie;
        self.kappa_sum = ik;
        self.kappa_info = ik;
        self.samples = 0;
    }

    /// Bounces learned from so far (saturating).
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// The learned restitution.
    pub fn restitution(&self) -> T {
        clamp(self.e_sum / self.e_info, E_RANGE)
    }

    /// The learned scale on the map's tangential impulse (1: the configured map).
    pub fn kappa(&self, ball: &BallParams<T>) -> T {
        let k = clamp(self.kappa_sum / self.kappa_info, KAPPA_RANGE);
        let roll = alpha_roll(ball, &self.base);
        if self.base.alpha_max > T::zero() {
            k.min(roll / self.base.alpha_max)
        } else {
            k
        }
    }

    /// The bounce map to use now: the configured one with the learned `e` and `κ`.
    pub fn params(&self, ball: &BallParams<T>) -> BounceParams<T> {
        if !self.enabled {
            return self.base;
        }
        let k = self.kappa(ball);
        BounceParams {
            restitution: self.restitution(),
            friction: self.base.friction * k,
            alpha_max: self.base.alpha_max * k,
            ..self.base
        }
    }

    /// Takes one bounce; returns `true` when it taught something (a fast enough normal
    /// impact, or a large enough tangential impulse, with finite numbers).
    pub fn observe(&mut self, s: &BounceSample<T>, ball: &BallParams<T>) -> bool {
        if !self.enabled {
            return false;
        }
        let vz_in = -s.before.vel.z;
        let mut taught = false;
        let e_now = self.restitution();
        if vz_in >= lit(MIN_VZ_IN_M_S) {
            // Yang/Nakashima-style normal restitution, v_z' = −e v_z (ball/bounce.rs).
            let e_k = s.takeoff_vel.z / vz_in;
            let var = (s.takeoff_vel_var.z + e_now * e_now * s.before_vel_var.z) / (vz_in * vz_in);
            if e_k.is_finite() && var.is_finite() && var > T::zero() {
                let w = T::one() / var;
                self.e_sum = self.lambda * self.e_sum + w * e_k;
                self.e_info = self.lambda * self.e_info + w;
                taught = true;
            }
        }
        // The map's tangential impulse at κ = 1, with the learned restitution.
        let r = ball.radius_m;
        let lr = self.base.lever * r;
        let v = &s.before.vel;
        let w = &s.before.spin;
        let u = Vec2::new(v.x - lr * w.y, v.y + lr * w.x);
        let slip = u.norm();
        if slip > T::default_epsilon() && vz_in > T::zero() {
            let a1 =
                (self.base.friction * (T::one() + e_now) * vz_in / slip).min(self.base.alpha_max);
            let d1 = u * (-a1);
            let d1n2 = d1.norm_squared();
            if d1n2 >= lit::<T>(MIN_IMPULSE_M_S * MIN_IMPULSE_M_S) {
                let d_obs = Vec2::new(s.takeoff_vel.x - v.x, s.takeoff_vel.y - v.y);
                let k_k = d_obs.dot(&d1) / d1n2;
                let k_now = self.kappa(ball);
                let var_vt = (s.takeoff_vel_var.x
                    + s.before_vel_var.x
                    + s.takeoff_vel_var.y
                    + s.before_vel_var.y)
                    * lit::<T>(0.5);
                let var_u =
                    a1 * a1 * lr * lr * (s.before_spin_var.x + s.before_spin_var.y) * lit::<T>(0.5);
                let var = (var_vt + k_now * k_now * var_u) / d1n2;
                if k_k.is_finite() && var.is_finite() && var > T::zero() {
                    let wk = T::one() / var;
                    self.kappa_sum = self.lambda * self.kappa_sum + wk * k_k;
                    self.kappa_info = self.lambda * self.kappa_info + wk;
                    taught = true;
                }
            }
        }
        if taught {
            self.samples = self.samples.saturating_add(1);
        }
        taught
    }
}

fn prior_info<T: Real>() -> (T, T) {
    (
        lit::<T>(1.0 / (PRIOR_SIGMA_E * PRIOR_SIGMA_E)),
        lit::<T>(1.0 / (PRIOR_SIGMA_KAPPA * PRIOR_SIGMA_KAPPA)),
    )
}

fn clamp<T: Real>(x: T, (lo, hi): (f64, f64)) -> T {
    if x.is_finite() {
        x.max(lit(lo)).min(lit(hi))
    } else {
        lit(0.5 * (lo + hi))
    }
}

/// The tangential impulse ratio that brings the contact point to rest:
/// `α_roll = 1 / (1 + m λ² r² / I)` (the slip changes by `−α u (1 + m λ² r² / I)`,
/// `ball/bounce.rs`).
fn alpha_roll<T: Real>(ball: &BallParams<T>, b: &BounceParams<T>) -> T {
    let lr = b.lever * ball.radius_m;
    T::one() / (T::one() + ball.mass_kg * lr * lr / ball.inertia_kg_m2())
}

/// The take-off velocity (at `t_takeoff_us`) from the frames after it: per axis a weighted
/// least-squares line `p(τ) = p₀ + v τ + a τ²/2` with the flight law's acceleration `a`
/// (taken at `state`, a state of the flight after the take-off), weights from `var` (the
/// frame's own covariance's diagonal when it has one), the worst frame over 4σ dropped and
/// the fit repeated. `None` with fewer than [`MIN_TAKEOFF_FRAMES`] frames left, or a χ² per
/// degree of freedom over 4 (not a free flight: a second bounce, a hit).
pub(crate) fn fit_takeoff<T: Real>(
    frames: &Frames<T>,
    t_takeoff_us: u64,
    state: &BallState<T>,
    ball: &BallParams<T>,
    var: &Vec3<T>,
) -> Option<(Vec3<T>, Vec3<T>)> {
    let (_, acc, _) = flight::derivative(state, ball);
    let mut skip = [false; MAX_FIT_FRAMES];
    // At most two frames dropped: three passes.
    for _ in 0..3 {
        let fit = line_fit(frames, t_takeoff_us, &acc, var, &skip)?;
        let (worst, worst_z2, n) = (fit.worst, fit.worst_z2, fit.n);
        if worst_z2 > lit(OUTLIER_SIGMAS * OUTLIER_SIGMAS) && n > MIN_TAKEOFF_FRAMES {
            if let Some(s) = skip.get_mut(worst) {
                *s = true;
            }
            continue;
        }
        let dof = lit::<T>((3 * (n - 2)) as f64);
        if fit.chi2 > dof * lit(MAX_CHI2_PER_DOF) {
            return None;
        }
        return Some((fit.vel, fit.vel_var));
    }
    None
}

struct LineFit<T: Real> {
    vel: Vec3<T>,
    vel_var: Vec3<T>,
    chi2: T,
    worst: usize,
    worst_z2: T,
    n: usize,
}

fn line_fit<T: Real>(
    frames: &Frames<T>,
    t0_us: u64,
    acc: &Vec3<T>,
    var: &Vec3<T>,
    skip: &[bool],
) -> Option<LineFit<T>> {
    let t0 = secs_from_us::<T>(t0_us);
    let used = || {
        (0..frames.len())
            .filter(|&i| !skip.get(i).copied().unwrap_or(true))
            .filter_map(|i| frames.get(i).map(|o| (i, o)))
    };
    let frame_var = |o: &Observation<T>| o.cov.map_or(*var, |c| Vec3::new(c.m11, c.m22, c.m33));
    let n = used().count();
    if n < MIN_TAKEOFF_FRAMES {
        return None;
    }
    // Per axis: (v, p₀, var v) of the weighted line through p − a τ²/2.
    let axis = |pick: fn(&Vec3<T>) -> T| -> Option<(T, T, T)> {
        let (mut sw, mut st, mut stt, mut sy, mut sty) =
            (T::zero(), T::zero(), T::zero(), T::zero(), T::zero());
        for (_, o) in used() {
            let t = secs_from_us::<T>(o.t_us) - t0;
            let w = T::one() / pick(&frame_var(o));
            let y = pick(&o.pos) - lit::<T>(0.5) * pick(acc) * t * t;
            sw += w;
            st += w * t;
            stt += w * t * t;
            sy += w * y;
            sty += w * t * y;
        }
        let det = sw * stt - st * st;
        (det > T::zero()).then(|| {
            (
                (sw * sty - st * sy) / det,
                (stt * sy - st * sty) / det,
                sw / det,
            )
        })
    };
    let (fx, fy, fz) = (axis(|v| v.x)?, axis(|v| v.y)?, axis(|v| v.z)?);
    let vel = Vec3::new(fx.0, fy.0, fz.0);
    let p0 = Vec3::new(fx.1, fy.1, fz.1);
    let vel_var = Vec3::new(fx.2, fy.2, fz.2);
    let (mut chi2, mut worst, mut worst_z2) = (T::zero(), 0usize, T::zero());
    for (i, o) in used() {
        let t = secs_from_us::<T>(o.t_us) - t0;
        let r = o.pos - (p0 + vel * t + acc * (lit::<T>(0.5) * t * t));
        let fv = frame_var(o);
        let z2 = r.x * r.x / fv.x + r.y * r.y / fv.y + r.z * r.z / fv.z;
        chi2 += z2;
        if z2 > worst_z2 {
            worst_z2 = z2;
            worst = i;
        }
    }
    // `worst_z2` sums three axes: per axis for the outlier test.
    let worst_z2 = worst_z2 / lit(3.0);
    (vel.iter().all(|v| v.is_finite()) && vel_var.iter().all(|v| v.is_finite())).then_some(
        LineFit {
            vel,
            vel_var,
            chi2,
            worst,
            worst_z2,
            n,
        },
    )
}
