//! An extended Kalman filter on the 9-D ball state `[p, v, ω]` through the flight model,
//! with the table bounce inside the propagation (see `docs/estimation.md`).
//!
//! - Mean: the ball model's own [`Rollout`] (RK4, touch-time search, impact map, contact
//!   dwell) over the interval between frames, in sub-steps of at most `max_substep_s`.
//! - Covariance: `P ← F P Fᵀ + Q` per sub-step with `F ≈ I + A h + A² h²/2`; across a bounce
//!   `P ← Ξ P Ξᵀ + Q_b` with the saltation matrix `Ξ` of [`saltation`].
//! - Update: position measurement, `R = σ² I + σ_t² v vᵀ` (timestamp jitter), Joseph form;
//!   gate on the NIS; re-initialisation after `reinit_after` rejections in a row.

use super::bounce_learning::{BounceLearning, BounceSample, fit_takeoff};
use super::error::EstimateError;
use super::init::{Frames, residual_variance, robust_fit};
use super::jacobian::{Mat9, at, process_noise, saltation, set, transition};
use super::noise::{MeasurementNoise, NOISE_GATE_FACTOR};
use super::observation::{Observation, ObservationWindow};
use super::params::{EstimatorParams, MIN_INIT_FRAMES};
use super::quality::Quality;
use super::spin_prior::SpinPrior;
use crate::ball::{BallModel, BallState, Event, Rollout, RolloutOptions};
use crate::math::{Real, Vec3, finite3, lit, to_f64};
use nalgebra::{Matrix3, SMatrix};

/// Cap on the propagation sub-steps between two frames (or of one [`Estimator::predict`]).
pub const MAX_SUBSTEPS: u64 = 1024;

/// A rejection this soon after a bounce in the propagation widens the bounce's covariance
/// to the real-table spread, µs (60 ms: the frames that see the take-off).
const WIDEN_WITHIN_US: u64 = 60_000;

/// A bounce traced back from a re-initialisation this close to one the propagation went
/// through is the same bounce, µs.
const SAME_BOUNCE_US: u64 = 50_000;

/// A bounce is learned from the frames of this long after its take-off, µs (50 ms: six
/// frames at 125 Hz, five at 100 Hz).
const LEARN_AFTER_US: u64 = 50_000;

/// The longest [`Estimator::predict`] horizon, µs.
pub const MAX_PREDICT_US: u64 = 1_000_000;

/// The state estimate at a frame time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate<T: Real> {
    /// Time of the estimate (a frame's timestamp), µs.
    pub t_us: u64,
    /// Position, velocity and spin, table frame T.
    pub state: BallState<T>,
    /// Table contact left, s: `> 0` while the ball slides on the top just after a bounce
    /// (pass it to `PredictOptions::with_contact_left_s`).
    pub contact_left_s: T,
    /// Largest per-axis position σ, m.
    pub pos_sigma_m: T,
    /// Largest per-axis velocity σ, m/s.
    pub vel_sigma_m_s: T,
    /// Largest per-axis spin σ, rad/s.
    pub spin_sigma_rad_s: T,
}

/// A table bounce the estimator has seen in the measurements.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BounceSeen<T: Real> {
    /// Touch time, µs.
    pub t_us: u64,
    /// Ball centre at the touch, table frame T, m (`y < 0`: the robot's half).
    pub pos: Vec3<T>,
}

/// What one [`Estimator::update`] did with its frame.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum UpdateOutcome<T: Real> {
    /// Not enough consistent frames yet: no estimate.
    Buffering,
    /// The first estimate of a track, from the initial fit.
    Initialized,
    /// The frame passed the gate and updated the estimate.
    Accepted {
        /// Its normalised innovation squared.
        nis: T,
    },
    /// The frame failed the gate (an outlier, a re-hit, a missed bounce).
    Rejected {
        /// Its normalised innovation squared.
        nis: T,
    },
    /// After `reinit_after` rejections in a row the filter restarted from the rejected
    /// frames.
    Reinitialized {
        /// What the jump looked like.
        kind: ReinitKind,
    },
}

/// What a re-initialisation found between the old track and the new one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReinitKind {
    /// A table bounce the model did not predict: the ball came down, now goes up from
    /// table height, in the same direction along the table. Counted in
    /// [`Estimator::bounces_seen`].
    Bounce,
    /// A new flight: the ball's direction along the table reversed (a re-hit). The bounce
    /// record restarts.
    NewFlight,
    /// Neither: the same flight, re-acquired (e.g. after a run of bad frames).
    SameFlight,
}

#[derive(Clone, Copy, Debug)]
struct Track<T: Real> {
    t_us: u64,
    x: BallState<T>,
    p: Mat9<T>,
    contact_left_s: T,
    /// Time and state right after the newest accepted frame.
    last_good: (u64, BallState<T>),
    frames_used: u32,
    frames_rejected: u32,
    consecutive_rejections: u32,
    nis_mean: T,
    nis_count: u32,
    /// A bounce in the propagation, waiting for an accepted frame to confirm it.
    pending_bounce: Option<BounceSeen<T>>,
    /// The newest bounce in the propagation (pending or confirmed) and whether its
    /// covariance has been widened to the real-table spread (see [`widen_for_bounce`]).
    bounce: Option<(BounceSeen<T>, bool)>,
}

/// The propagated mean and covariance.
struct Propagated<T: Real> {
    x: BallState<T>,
    p: Mat9<T>,
    contact_left_s: T,
    bounce: Option<BounceSeen<T>>,
    /// The first bounce's incoming state, to learn from (its take-off time relative to the
    /// start of the propagation).
    bounce_in: Option<LearnPending<T>>,
}

/// A bounce in the propagation waiting for the frames after its take-off, to learn from.
#[derive(Clone, Copy, Debug)]
struct LearnPending<T: Real> {
    takeoff_us: u64,
    before: BallState<T>,
    vel_var: Vec3<T>,
    /// The incoming spin's covariance block, (rad/s)².
    spin_cov: nalgebra::Matrix3<T>,
}

/// The ball-state estimator: an EKF through the [`BallModel`], fed with timestamped
/// observations, keeping the newest `N` of them (`N ≥ init_frames`).
#[derive(Clone, Debug)]
pub struct Estimator<T: Real, const N: usize = 16> {
    params: EstimatorParams<T>,
    model: BallModel<T>,
    window: ObservationWindow<T, N>,
    track: Option<Track<T>>,
    /// Only frames later than this start a new track.
    init_since_us: Option<u64>,
    bounces_seen: u32,
    last_bounce: Option<BounceSeen<T>>,
    /// The camera's measurement noise, adapted across tracks.
    noise: MeasurementNoise<T>,
    /// The table's bounce, learned across tracks.
    learning: BounceLearning<T>,
    learn_pending: Option<LearnPending<T>>,
    /// The incoming balls' spin, learned across tracks as the next track's prior.
    spin_prior: SpinPrior<T>,
}

impl<T: Real, const N: usize> Estimator<T, N> {
    /// An estimator with validated parameters and its own copy of the ball model.
    pub fn new(params: EstimatorParams<T>, model: BallModel<T>) -> Result<Self, EstimateError> {
        params.validate()?;
        model.validate()?;
        if usize::from(params.init_frames) > N || usize::from(MIN_INIT_FRAMES) > N {
            return Err(EstimateError::InvalidInput(
                "init_frames exceeds the window capacity N",
            ));
        }
        Ok(Self {
            params,
            model,
            window: ObservationWindow::new(),
            track: None,
            init_since_us: None,
            bounces_seen: 0,
            last_bounce: None,
            noise: MeasurementNoise::new(
                params.meas_sigma_m,
                params.meas_sigma_min_m,
                params.meas_sigma_max_m,
                params.noise_memory,
                params.adapt_noise,
            ),
            learning: BounceLearning::new(model.bounce, params.bounce_memory, params.learn_bounce),
            learn_pending: None,
            spin_prior: SpinPrior::new(params.spin_prior_memory, params.learn_spin_prior),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &EstimatorParams<T> {
        &self.params
    }

    /// The ball model, with the learned bounce map when `learn_bounce` is on.
    pub fn model(&self) -> &BallModel<T> {
        &self.model
    }

    /// The newest observations.
    pub fn window(&self) -> &ObservationWindow<T, N> {
        &self.window
    }

    /// Forgets everything: the next frames start a new track.
    pub fn reset(&mut self) {
        self.window.clear();
        self.track = None;
        self.init_since_us = None;
        self.bounces_seen = 0;
        self.last_bounce = None;
        self.learn_pending = None;
    }

    /// The learned bounce (kept across [`reset`](Self::reset), like the noise).
    pub fn bounce_learning(&self) -> &BounceLearning<T> {
        &self.learning
    }

    /// Forgets the learned bounce: back to the configured map (a new table).
    pub fn reset_bounce_learning(&mut self) {
        self.learning.clear();
        self.model.bounce = self.learning.params(&self.model.ball);
    }

    /// The learned spin prior (kept across [`reset`](Self::reset), like the noise).
    pub fn spin_prior(&self) -> &SpinPrior<T> {
        &self.spin_prior
    }

    /// Forgets the learned spin prior: back to the configured zero-mean one (another
    /// opponent).
    pub fn reset_spin_prior(&mut self) {
        self.spin_prior.clear();
    }

    /// Table bounces seen since the flight began (the track started or the last
    /// re-initialisation that was not a bounce): bounces in the propagation confirmed by
    /// an accepted frame after them, plus unpredicted bounces found by a re-initialisation.
    pub fn bounces_seen(&self) -> u32 {
        self.bounces_seen
    }

    /// The measurement noise as adapted so far (the configured σ without adaptation).
    /// It belongs to the camera, not to a flight: [`reset`](Self::reset) keeps it.
    pub fn noise(&self) -> &MeasurementNoise<T> {
        &self.noise
    }

    /// Forgets the adapted noise: back to the configured σ (a different camera).
    pub fn reset_noise(&mut self) {
        self.noise.clear();
    }

    /// The newest bounce counted by [`bounces_seen`](Self::bounces_seen).
    pub fn last_bounce(&self) -> Option<BounceSeen<T>> {
        self.last_bounce
    }

    /// `true` when a bounce on the robot's half (`y < 0`) has been seen in this flight.
    pub fn own_half_bounce_seen(&self) -> bool {
        self.last_bounce.is_some_and(|b| b.pos.y < T::zero())
    }

    /// The current estimate (at the newest frame taken into the track).
    pub fn estimate(&self) -> Option<Estimate<T>> {
        self.track
            .as_ref()
            .map(|t| make_estimate(t.t_us, &t.x, &t.p, t.contact_left_s))
    }

    /// The covariance of the current estimate, state order `[p, v, ω]`.
    pub fn covariance(&self) -> Option<&Mat9<T>> {
        self.track.as_ref().map(|t| &t.p)
    }

    /// The estimate propagated to `t_us` (no frame taken), with its covariance grown.
    ///
    /// # Errors
    /// [`EstimateError::NotInitialized`] without an estimate, [`EstimateError::OutOfOrder`]
    /// for a time before it, [`EstimateError::InvalidInput`] beyond [`MAX_PREDICT_US`].
    pub fn predict(&self, t_us: u64) -> Result<Estimate<T>, EstimateError> {
        self.predict_with_covariance(t_us).map(|(e, _)| e)
    }

    /// [`predict`](Self::predict) with the full covariance of the predicted state (order
    /// `[p, v, ω]`, frame T): e.g. the ellipsoid `(p − p̂)ᵀ P_pp⁻¹ (p − p̂) ≤ 4` of the ball's
    /// position at a strike time.
    ///
    /// # Errors
    /// As [`predict`](Self::predict).
    pub fn predict_with_covariance(
        &self,
        t_us: u64,
    ) -> Result<(Estimate<T>, Mat9<T>), EstimateError> {
        let t = self.track.as_ref().ok_or(EstimateError::NotInitialized)?;
        let dt_us = t_us.checked_sub(t.t_us).ok_or(EstimateError::OutOfOrder)?;
        if dt_us > MAX_PREDICT_US {
            return Err(EstimateError::InvalidInput("predict horizon (at most 1 s)"));
        }
        let pr = propagate(
            &self.model,
            &self.params,
            &t.x,
            &t.p,
            t.contact_left_s,
            dt_us,
        );
        Ok((make_estimate(t_us, &pr.x, &pr.p, pr.contact_left_s), pr.p))
    }

    /// The estimator's account of its estimate.
    pub fn quality(&self) -> Quality<T> {
        let Some(t) = self.track.as_ref() else {
            return Quality::none();
        };
        let e = make_estimate(t.t_us, &t.x, &t.p, t.contact_left_s);
        let pr = &self.params;
        // The σ limits are set for the configured noise; the estimate's σ grow with the
        // camera's, so the limits follow the adapted noise (never below the configured).
        let k = self.noise.scale().max(T::one());
        let usable = t.frames_used >= pr.usable_min_frames
            && t.consecutive_rejections <= pr.usable_max_rejections
            && e.pos_sigma_m <= pr.usable_max_pos_sigma_m * k
            && e.vel_sigma_m_s <= pr.usable_max_vel_sigma_m_s * k
            && t.nis_mean <= pr.usable_max_nis;
        Quality {
            initialized: true,
            frames_used: t.frames_used,
            frames_rejected: t.frames_rejected,
            consecutive_rejections: t.consecutive_rejections,
            nis_mean: t.nis_mean,
            pos_sigma_m: e.pos_sigma_m,
            vel_sigma_m_s: e.vel_sigma_m_s,
            spin_sigma_rad_s: e.spin_sigma_rad_s,
            usable,
        }
    }

    /// Takes one frame.
    ///
    /// # Errors
    /// [`EstimateError::NonFinite`] for a NaN/inf position and [`EstimateError::OutOfOrder`]
    /// for a timestamp not after the newest frame's: the estimator is unchanged.
    /// [`EstimateError::Diverged`] if the filter's numbers broke down: it has reset itself.
    pub fn update(&mut self, obs: Observation<T>) -> Result<UpdateOutcome<T>, EstimateError> {
        obs.validate()?;
        let prev_newest = self.window.newest().map(|o| o.t_us);
        if prev_newest.is_some_and(|t| obs.t_us <= t) {
            return Err(EstimateError::OutOfOrder);
        }
        let gap_us = self.max_gap_us();
        // A long gap since the newest frame: the track (or the frames buffered to start
        // one) is stale.
        if let Some(t_prev) = prev_newest
            && obs.t_us - t_prev > gap_us
        {
            self.drop_track(Some(t_prev));
        }
        self.window.push(obs)?;
        let Some(mut track) = self.track else {
            return self.try_start();
        };
        let outcome = self.step(&mut track, &obs);
        match outcome {
            Ok(UpdateOutcome::Rejected { nis }) => {
                self.track = Some(track);
                if track.consecutive_rejections >= u32::from(self.params.reinit_after) {
                    if let Some(o) = self.try_reinit(&track) {
                        return Ok(o);
                    }
                    if obs.t_us.saturating_sub(track.last_good.0) > gap_us {
                        self.drop_track(Some(track.last_good.0));
                        return self.try_start();
                    }
                }
                Ok(UpdateOutcome::Rejected { nis })
            }
            Ok(o) => {
                self.track = Some(track);
                Ok(o)
            }
            Err(e) => {
                self.drop_track(prev_newest);
                Err(e)
            }
        }
    }

    fn max_gap_us(&self) -> u64 {
        to_us(self.params.max_gap_s)
    }

    /// Ends the track; only frames after `since_us` may start the next one. The flight's
    /// bounce record goes with it.
    fn drop_track(&mut self, since_us: Option<u64>) {
        self.track = None;
        self.init_since_us = since_us;
        self.bounces_seen = 0;
        self.last_bounce = None;
        self.learn_pending = None;
    }

    /// The newest `init_frames` frames after `since_us`.
    fn candidates(&self, since_us: Option<u64>) -> Frames<T> {
        let n = usize::from(self.params.init_frames);
        let newer = self
            .window
            .iter()
            .filter(|o| since_us.is_none_or(|s| o.t_us > s))
            .count();
        let mut f = Frames::new();
        let gap = self.max_gap_us();
        let mut prev: Option<u64> = None;
        for o in self
            .window
            .iter()
            .filter(|o| since_us.is_none_or(|s| o.t_us > s))
            .skip(newer.saturating_sub(n))
        {
            // Frames separated by a long gap do not fit together: restart the set.
            if prev.is_some_and(|p| o.t_us - p > gap) {
                f = Frames::new();
            }
            f.push(*o);
            prev = Some(o.t_us);
        }
        f
    }

    /// Tries to start a track from the buffered frames.
    fn try_start(&mut self) -> Result<UpdateOutcome<T>, EstimateError> {
        let frames = self.candidates(self.init_since_us);
        if frames.len() < usize::from(self.params.init_frames) {
            return Ok(UpdateOutcome::Buffering);
        }
        let Some(fit) = robust_fit(&frames, &self.params, &self.noise.variance()) else {
            // No flight fits the frames at the adapted noise: their residual tells how
            // noisy the camera may be (a noise far above the prior would otherwise keep
            // every track from starting). Frames that carry a covariance say it themselves.
            if !frames.any_covariance()
                && let Some((rss, jitter)) = residual_variance(&frames, &self.params)
            {
                self.noise.add_fit_residual(&rss, &jitter);
            }
            return Ok(UpdateOutcome::Buffering);
        };
        let (mut state, mut cov) = (fit.state, fit.cov);
        self.spin_prior.apply(&mut state, &mut cov);
        let mut track = new_track(fit.t_us, state, cov, used_frames(&fit));
        for i in fit.last + 1..frames.len() {
            if let Some(o) = frames.get(i) {
                // The frame the fit left out: taken (or gated) by the filter.
                let _ = self.step(&mut track, o)?;
            }
        }
        self.track = Some(track);
        Ok(UpdateOutcome::Initialized)
    }

    /// After a run of rejections: restart from the rejected frames when they fit together.
    fn try_reinit(&mut self, old: &Track<T>) -> Option<UpdateOutcome<T>> {
        let frames = self.candidates(Some(old.last_good.0));
        if frames.len() < usize::from(MIN_INIT_FRAMES) {
            return None;
        }
        let fit = robust_fit(&frames, &self.params, &self.noise.variance())?;
        let kind = self.classify(old, fit.t_us, &fit.state);
        let (mut state, mut cov) = (fit.state, fit.cov);
        if kind.0 == ReinitKind::NewFlight {
            self.spin_prior.apply(&mut state, &mut cov);
        } else {
            // The same ball: the fit sees no spin, the old track does (carried through
            // any bounce by the map). Keep it, with its covariance widened by a real
            // table's bounce spread when a bounce lies between.
            state.spin = old.x.spin;
            let widen = old.bounce.is_some() || kind.0 == ReinitKind::Bounce;
            let w = self.params.bounce_real_spin_sigma_rad_s;
            for i in 6..9 {
                for j in 6..9 {
                    let extra = if widen && i == j { w * w } else { T::zero() };
                    set(&mut cov, i, j, at(&old.p, i, j) + extra);
                }
            }
        }
        let mut track = new_track(fit.t_us, state, cov, used_frames(&fit));
        for i in fit.last + 1..frames.len() {
            if let Some(o) = frames.get(i) {
                let _ = self.step(&mut track, o).ok()?;
            }
        }
        let kind = match kind {
            (ReinitKind::Bounce, Some(b)) => {
                // The propagation may have gone through this very bounce already (the
                // model's touch near the traced-back one): count it once.
                let same = old
                    .bounce
                    .is_some_and(|(ob, _)| ob.t_us.abs_diff(b.t_us) <= SAME_BOUNCE_US);
                let counted = same && old.pending_bounce.is_none();
                if !counted {
                    self.bounces_seen = self.bounces_seen.saturating_add(1);
                }
                self.last_bounce = Some(b);
                ReinitKind::Bounce
            }
            (ReinitKind::NewFlight, _) => {
                self.bounces_seen = 0;
                self.last_bounce = None;
                self.learn_pending = None;
                ReinitKind::NewFlight
            }
            _ => {
                // A bounce the propagation went through that no accepted frame confirmed
                // (the frames after it were rejected): the ball did bounce, count it.
                if let Some(b) = old.pending_bounce {
                    self.bounces_seen = self.bounces_seen.saturating_add(1);
                    self.last_bounce = Some(b);
                }
                ReinitKind::SameFlight
            }
        };
        self.track = Some(track);
        Some(UpdateOutcome::Reinitialized { kind })
    }

    /// Compares the old track's last good state with a new fit: a reversal of the motion
    /// along the table (|v_y| > 0.5 m/s both, opposite signs) is a new flight; otherwise
    /// [`Self::unpredicted_bounce`] decides between a bounce and the same flight.
    fn classify(
        &self,
        old: &Track<T>,
        t_us: u64,
        new: &BallState<T>,
    ) -> (ReinitKind, Option<BounceSeen<T>>) {
        let vy_old = old.last_good.1.vel.y;
        let half = lit::<T>(0.5);
        let reversed = vy_old.abs() > half
            && new.vel.y.abs() > half
            && (vy_old > T::zero()) != (new.vel.y > T::zero());
        if reversed {
            return (ReinitKind::NewFlight, None);
        }
        match self.unpredicted_bounce(old, t_us, new) {
            Some(b) => (ReinitKind::Bounce, Some(b)),
            None => (ReinitKind::SameFlight, None),
        }
    }

    /// The bounce between the old track's last good state (coming down) and a new fit
    /// (going up from below 0.5 m): the new flight traced back ballistically to z = r,
    /// after the old track's last good frame.
    fn unpredicted_bounce(
        &self,
        old: &Track<T>,
        t_us: u64,
        new: &BallState<T>,
    ) -> Option<BounceSeen<T>> {
        let (t_old, s_old) = old.last_good;
        let r = self.model.ball.radius_m;
        let g = self.model.ball.gravity_m_s2;
        let low = lit::<T>(0.5);
        if !(s_old.vel.z < T::zero()
            && new.vel.z > T::zero()
            && new.pos.z < low
            && s_old.pos.z < low)
        {
            return None;
        }
        // z(τ) = z₀ + v_z τ − g τ²/2 = r for τ ≤ 0.
        let vz = new.vel.z;
        let disc = vz * vz + lit::<T>(2.0) * g * (new.pos.z - r).max(T::zero());
        let tau = if g > T::zero() {
            (vz - disc.sqrt()) / g
        } else {
            -(new.pos.z - r) / vz
        };
        let t_touch = t_us.checked_sub(to_us(-tau))?;
        if t_touch <= t_old {
            return None;
        }
        let pos = Vec3::new(new.pos.x + new.vel.x * tau, new.pos.y + new.vel.y * tau, r);
        Some(BounceSeen { t_us: t_touch, pos })
    }

    /// Propagates the track to the frame and updates it (or gates the frame out).
    fn step(
        &mut self,
        track: &mut Track<T>,
        obs: &Observation<T>,
    ) -> Result<UpdateOutcome<T>, EstimateError> {
        let dt_us = obs
            .t_us
            .checked_sub(track.t_us)
            .ok_or(EstimateError::OutOfOrder)?;
        let pr = propagate(
            &self.model,
            &self.params,
            &track.x,
            &track.p,
            track.contact_left_s,
            dt_us,
        );
        if !state_ok(&pr.x, &pr.p) {
            return Err(EstimateError::Diverged);
        }
        if let Some(b) = pr.bounce {
            // The bounce time is relative to the start of the propagation.
            let b = BounceSeen {
                t_us: track.t_us.saturating_add(b.t_us),
                pos: b.pos,
            };
            track.pending_bounce = Some(b);
            track.bounce = Some((b, false));
        }
        if let Some(lp) = pr.bounce_in {
            self.spin_prior
                .observe(&lp.before.vel, &lp.before.spin, &lp.spin_cov);
            self.learn_pending = Some(LearnPending {
                takeoff_us: track.t_us.saturating_add(lp.takeoff_us),
                ..lp
            });
        }
        track.t_us = obs.t_us;
        track.x = pr.x;
        track.p = pr.p;
        track.contact_left_s = pr.contact_left_s;
        // The frames just after a bounce measure the bounce map's error, not the camera's:
        // they give the noise adaptation no sample.
        let sample = track.pending_bounce.is_none();
        let (mut accepted, mut nis) =
            ekf_update(track, obs, &self.params, &mut self.noise, sample)?;
        if !accepted
            && let Some((b, false)) = track.bounce
            && obs.t_us.saturating_sub(b.t_us) <= WIDEN_WITHIN_US
        {
            // A real table departs from the bounce map by more than the map's error against
            // MuJoCo: on the first rejection soon after the bounce, widen the covariance to
            // the real-table spread (once per bounce) and try the frame again.
            track.bounce = Some((b, true));
            let dt = lit::<T>(obs.t_us.saturating_sub(b.t_us) as f64 * 1e-6);
            track.p += widen_for_bounce(&self.params, dt);
            (accepted, nis) = ekf_update(track, obs, &self.params, &mut self.noise, false)?;
        }
        if !state_ok(&track.x, &track.p) {
            return Err(EstimateError::Diverged);
        }
        if accepted {
            track.frames_used = track.frames_used.saturating_add(1);
            track.consecutive_rejections = 0;
            track.last_good = (obs.t_us, track.x);
            let n = track.nis_count.min(15);
            track.nis_mean += (nis - track.nis_mean) / lit::<T>(f64::from(n + 1));
            track.nis_count = track.nis_count.saturating_add(1);
            if let Some(b) = track.pending_bounce.take() {
                self.bounces_seen = self.bounces_seen.saturating_add(1);
                self.last_bounce = Some(b);
            }
            self.learn_from_takeoff(&track.x, obs.t_us);
            Ok(UpdateOutcome::Accepted { nis })
        } else {
            track.frames_rejected = track.frames_rejected.saturating_add(1);
            track.consecutive_rejections = track.consecutive_rejections.saturating_add(1);
            Ok(UpdateOutcome::Rejected { nis })
        }
    }
}

impl<T: Real, const N: usize> Estimator<T, N> {
    /// Learns the pending bounce once its take-off is [`LEARN_AFTER_US`] old at `now_us`:
    /// the take-off velocity from the frames after it ([`fit_takeoff`]), the incoming state
    /// from the propagation. One try per bounce.
    fn learn_from_takeoff(&mut self, state: &BallState<T>, now_us: u64) {
        let Some(lp) = self.learn_pending else { return };
        if now_us < lp.takeoff_us.saturating_add(LEARN_AFTER_US) {
            return;
        }
        self.learn_pending = None;
        let mut frames = Frames::new();
        for o in self.window.iter().filter(|o| o.t_us > lp.takeoff_us) {
            frames.push(*o);
        }
        let Some((vel, vel_var)) = fit_takeoff(
            &frames,
            lp.takeoff_us,
            state,
            &self.model.ball,
            &self.noise.variance(),
        ) else {
            return;
        };
        let sample = BounceSample {
            before: lp.before,
            before_vel_var: lp.vel_var,
            before_spin_var: lp.spin_cov.diagonal(),
            takeoff_vel: vel,
            takeoff_vel_var: vel_var,
        };
        if self.learning.observe(&sample, &self.model.ball) {
            let learned = self.learning.params(&self.model.ball);
            if learned.validate().is_ok() {
                self.model.bounce = learned;
            }
        }
    }
}

/// Frames a fit used.
fn used_frames<T: Real>(fit: &super::init::Fit<T>) -> u32 {
    u32::try_from(fit.used).unwrap_or(u32::MAX)
}

fn new_track<T: Real>(t_us: u64, x: BallState<T>, p: Mat9<T>, frames_used: u32) -> Track<T> {
    Track {
        t_us,
        x,
        p,
        contact_left_s: T::zero(),
        last_good: (t_us, x),
        frames_used,
        frames_rejected: 0,
        consecutive_rejections: 0,
        nis_mean: lit(3.0),
        nis_count: 0,
        pending_bounce: None,
        bounce: None,
    }
}

/// Seconds to whole microseconds (saturating; NaN and negatives give 0).
fn to_us<T: Real>(s: T) -> u64 {
    let us = to_f64(s) * 1e6 + 0.5;
    if us.is_finite() && us > 0.0 {
        us as u64
    } else {
        0
    }
}

fn make_estimate<T: Real>(
    t_us: u64,
    x: &BallState<T>,
    p: &Mat9<T>,
    contact_left_s: T,
) -> Estimate<T> {
    let sig = |k: usize| {
        let m =
            at(p, 3 * k, 3 * k)
                .max(at(p, 3 * k + 1, 3 * k + 1))
                .max(at(p, 3 * k + 2, 3 * k + 2));
        m.max(T::zero()).sqrt()
    };
    Estimate {
        t_us,
        state: *x,
        contact_left_s,
        pos_sigma_m: sig(0),
        vel_sigma_m_s: sig(1),
        spin_sigma_rad_s: sig(2),
    }
}

/// Finite state and a covariance with a finite, positive diagonal.
fn state_ok<T: Real>(x: &BallState<T>, p: &Mat9<T>) -> bool {
    finite3(&x.pos)
        && finite3(&x.vel)
        && finite3(&x.spin)
        && p.iter().all(|v| v.is_finite())
        && (0..9).all(|i| at(p, i, i) > T::zero())
}

/// Mean and covariance over `dt_us` from `x`: the model's rollout for the mean, the
/// linearisation for the covariance, a bounce's saltation when the rollout bounces.
fn propagate<T: Real>(
    model: &BallModel<T>,
    params: &EstimatorParams<T>,
    x: &BallState<T>,
    p: &Mat9<T>,
    contact_left_s: T,
    dt_us: u64,
) -> Propagated<T> {
    let mut out = Propagated {
        x: *x,
        p: *p,
        contact_left_s,
        bounce: None,
        bounce_in: None,
    };
    if dt_us == 0 {
        return out;
    }
    let sub_us = to_us(params.max_substep_s).max(1);
    let n = dt_us.div_ceil(sub_us).clamp(1, MAX_SUBSTEPS);
    let h = lit::<T>(dt_us as f64 * 1e-6) / lit::<T>(n as f64);
    let q = process_noise(h, params.accel_noise_psd, params.spin_noise_psd);
    let ball = &model.ball;
    let dwell = model.bounce.dwell_s;
    // n ≤ MAX_SUBSTEPS fits in u32.
    let n32 = u32::try_from(n).unwrap_or(u32::MAX);
    let opts = |left: u32| RolloutOptions {
        dt_s: h,
        max_steps: left,
    };
    let mut done: u32 = 0;
    let mut ro =
        Rollout::new_unchecked(*x, T::zero(), model, opts(n32)).with_dwell_left_s(contact_left_s);
    let _ = ro.next(); // the initial sample
    let mut prev = *x;
    let mut pm = *p;
    // At most n steps; each iteration takes one (a terminal event restarts the rollout).
    while done < n32 {
        let t_start = lit::<T>(f64::from(done)) * h;
        let dwell_before = ro.dwell_left_s();
        let Some(smp) = ro.next() else { break };
        if matches!(smp.event, Some(Event::StepLimit)) {
            break;
        }
        done += 1;
        match smp.event {
            Some(Event::Bounce { t_s, before, after }) => {
                let pre = (t_s - t_start).max(T::zero()).min(h);
                let f_pre = transition(&prev, ball, pre);
                pm = f_pre * pm * f_pre.transpose();
                if out.bounce_in.is_none() {
                    let diag = |k: usize| {
                        Vec3::new(at(&pm, k, k), at(&pm, k + 1, k + 1), at(&pm, k + 2, k + 2))
                    };
                    out.bounce_in = Some(LearnPending {
                        takeoff_us: to_us(t_s + dwell),
                        before,
                        vel_var: diag(3),
                        spin_cov: pm.fixed_view::<3, 3>(6, 6).into_owned(),
                    });
                }
                let mut takeoff = after;
                takeoff.pos.x += after.vel.x * dwell;
                takeoff.pos.y += after.vel.y * dwell;
                let xi = saltation(&before, &takeoff, ball, &model.bounce, dwell);
                pm = xi * pm * xi.transpose() + bounce_noise(params);
                let post = (h - pre - dwell).max(T::zero());
                let f_post = transition(&takeoff, ball, post);
                pm = f_post * pm * f_post.transpose() + q;
                if out.bounce.is_none() {
                    // Relative to the start of the propagation.
                    let t_us = to_us(t_s);
                    out.bounce = Some(BounceSeen {
                        t_us,
                        pos: before.pos,
                    });
                }
            }
            _ => {
                let fly = h - dwell_before.min(h);
                let f = transition(&prev, ball, fly);
                pm = f * pm * f.transpose() + q;
            }
        }
        pm = (pm + pm.transpose()) * lit::<T>(0.5);
        prev = smp.state;
        if smp.event.is_some_and(|e| e.is_terminal()) && done < n32 {
            // Net, edge or floor in the model: the filter keeps flying (the measurements
            // decide); restart the rollout from here.
            let left = ro.dwell_left_s();
            ro = Rollout::new_unchecked(
                prev,
                lit::<T>(f64::from(done)) * h,
                model,
                opts(n32 - done),
            )
            .with_dwell_left_s(left);
            let _ = ro.next();
        }
    }
    out.x = prev;
    out.p = pm;
    out.contact_left_s = ro.dwell_left_s();
    out
}

/// The covariance to add, `dt` after a bounce, to carry the real-table spread of the bounce
/// (`bounce_real_*` σ) instead of the map's own (`bounce_*` σ): the difference of the two
/// per-axis variances at the bounce, carried to now by the ballistic transition
/// `[[I, dt I, 0], [0, I, 0], [0, 0, I]]`.
fn widen_for_bounce<T: Real>(params: &EstimatorParams<T>, dt: T) -> Mat9<T> {
    let extra = |wide: T, narrow: T| (wide * wide - narrow * narrow).max(T::zero());
    let qp = extra(params.bounce_real_pos_sigma_m, params.bounce_pos_sigma_m);
    let qv = extra(
        params.bounce_real_vel_sigma_m_s,
        params.bounce_vel_sigma_m_s,
    );
    let qw = extra(
        params.bounce_real_spin_sigma_rad_s,
        params.bounce_spin_sigma_rad_s,
    );
    let mut q = Mat9::zeros();
    for i in 0..3 {
        set(&mut q, i, i, qp + qv * dt * dt);
        set(&mut q, i, i + 3, qv * dt);
        set(&mut q, i + 3, i, qv * dt);
        set(&mut q, i + 3, i + 3, qv);
        set(&mut q, i + 6, i + 6, qw);
    }
    q
}

/// The extra process noise of one bounce.
fn bounce_noise<T: Real>(params: &EstimatorParams<T>) -> Mat9<T> {
    let mut q = Mat9::zeros();
    let (sp, sv, sw) = (
        params.bounce_pos_sigma_m,
        params.bounce_vel_sigma_m_s,
        params.bounce_spin_sigma_rad_s,
    );
    for i in 0..3 {
        set(&mut q, i, i, sp * sp);
        set(&mut q, i + 3, i + 3, sv * sv);
        set(&mut q, i + 6, i + 6, sw * sw);
    }
    q
}

/// The measurement update with the gate; returns (accepted, NIS). The measurement
/// covariance is the frame's own, or the adapted noise; the timestamp jitter adds
/// `σ_t² v vᵀ` to either. A frame without its own covariance whose NIS passes the
/// noise gate gives the adaptation a sample when `sample` (accepted or not: see
/// `estimate/noise.rs`).
fn ekf_update<T: Real>(
    track: &mut Track<T>,
    obs: &Observation<T>,
    params: &EstimatorParams<T>,
    noise: &mut MeasurementNoise<T>,
    sample: bool,
) -> Result<(bool, T), EstimateError> {
    let p = track.p;
    let v = track.x.vel;
    let j2 = params.time_jitter_sigma_s * params.time_jitter_sigma_s;
    let jitter = v * v.transpose() * j2;
    let r = obs
        .cov
        .unwrap_or_else(|| Matrix3::from_diagonal(&noise.variance()))
        + jitter;
    let ppos = Matrix3::from_fn(|i, j| at(&p, i, j));
    let s = ppos + r;
    let sinv = crate::linalg::cholesky(&s)
        .ok_or(EstimateError::Diverged)?
        .inverse();
    let y = obs.pos - track.x.pos;
    let nis = (y.transpose() * sinv * y).x;
    if !nis.is_finite() {
        return Err(EstimateError::Diverged);
    }
    if sample && obs.cov.is_none() && nis <= params.gate_chi2 * lit::<T>(NOISE_GATE_FACTOR) {
        let other = ppos.diagonal() + jitter.diagonal();
        noise.add_innovation(&y, &s.diagonal(), &other);
    }
    if nis > params.gate_chi2 {
        return Ok((false, nis));
    }
    // K = P Hᵀ S⁻¹ with H = [I 0 0].
    let pht: SMatrix<T, 9, 3> = SMatrix::from_fn(|i, j| at(&p, i, j));
    let k = pht * sinv;
    let dx = k * y;
    let g = |i: usize| dx.get(i).copied().unwrap_or_else(T::zero);
    track.x.pos += Vec3::new(g(0), g(1), g(2));
    track.x.vel += Vec3::new(g(3), g(4), g(5));
    track.x.spin += Vec3::new(g(6), g(7), g(8));
    // Joseph form: (I − K H) P (I − K H)ᵀ + K R Kᵀ.
    let kh: Mat9<T> = Mat9::from_fn(|i, j| {
        if j < 3 {
            k.get((i, j)).copied().unwrap_or_else(T::zero)
        } else {
            T::zero()
        }
    });
    let ikh = Mat9::identity() - kh;
    let pn = ikh * p * ikh.transpose() + k * r * k.transpose();
    track.p = (pn + pn.transpose()) * lit::<T>(0.5);
    Ok((true, nis))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ball::Table;
    use std::vec::Vec;

    /// xorshift64* with Box–Muller normals.
    struct Rng(u64);

    impl Rng {
        fn uniform(&mut self) -> f64 {
            let mut x = self.0;
            x ^= x >> 12;
            x ^= x << 25;
            x ^= x >> 27;
            self.0 = x;
            ((x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }

        fn normal(&mut self) -> f64 {
            let (a, b) = (self.uniform(), self.uniform());
            (-2.0 * a.ln()).sqrt() * (2.0 * core::f64::consts::PI * b).cos()
        }
    }

    const T0_US: u64 = 5_000_000;

    /// The true path on a 1 ms grid by the model (`truth` may differ from the
    /// estimator's), with the table bounce: (t_s, state) per ms.
    fn truth_path(
        s0: BallState<f64>,
        model: &BallModel<f64>,
        dur_s: f64,
    ) -> Vec<(f64, BallState<f64>)> {
        let n = (dur_s / 1e-3).round() as u32;
        let opts = RolloutOptions::default().with_dt_s(1e-3).with_max_steps(n);
        Rollout::new(s0, 0.0, model, opts)
            .expect("valid")
            .take_while(|s| !matches!(s.event, Some(Event::StepLimit)))
            .map(|s| (s.t_s, s.state))
            .collect()
    }

    /// 100 Hz frames of a path with σ = 2 mm noise; `keep(k)` drops frame k when false.
    fn frames_of<T: Real>(
        path: &[(f64, BallState<f64>)],
        rng: &mut Rng,
        keep: impl Fn(usize) -> bool,
    ) -> Vec<Observation<T>> {
        path.iter()
            .step_by(10)
            .enumerate()
            .filter(|(k, _)| keep(*k))
            .map(|(_, (t, s))| {
                let p = s.pos;
                let pos = Vec3::new(
                    lit(p.x + 0.002 * rng.normal()),
                    lit(p.y + 0.002 * rng.normal()),
                    lit(p.z + 0.002 * rng.normal()),
                );
                Observation {
                    t_us: T0_US + (t * 1e6).round() as u64,
                    pos,
                    cov: None,
                }
            })
            .collect()
    }

    fn incoming() -> BallState<f64> {
        // Toward the robot (−y), past the net, with topspin; bounces at y ≈ −0.8.
        BallState::new(
            Vec3::new(0.2, 0.6, 0.35),
            Vec3::new(-0.6, -4.5, 0.3),
            Vec3::new(50.0, -10.0, 5.0),
        )
    }

    fn state_at(path: &[(f64, BallState<f64>)], t_us: u64) -> BallState<f64> {
        let k = ((t_us - T0_US) as f64 / 1e3).round() as usize;
        path[k].1
    }

    fn close<T: Real>(e: &Estimate<T>, truth: &BallState<f64>, pos_m: f64, vel_m_s: f64) {
        let p = Vec3::new(
            to_f64(e.state.pos.x),
            to_f64(e.state.pos.y),
            to_f64(e.state.pos.z),
        );
        let v = Vec3::new(
            to_f64(e.state.vel.x),
            to_f64(e.state.vel.y),
            to_f64(e.state.vel.z),
        );
        assert!(
            (p - truth.pos).norm() < pos_m,
            "pos error {} m",
            (p - truth.pos).norm()
        );
        assert!(
            (v - truth.vel).norm() < vel_m_s,
            "vel error {} m/s",
            (v - truth.vel).norm()
        );
    }

    fn estimator<T: Real>() -> Estimator<T> {
        Estimator::new(EstimatorParams::default(), BallModel::default()).expect("valid")
    }

    fn tracks_and_sees_the_bounce<T: Real>() {
        let model = BallModel::<f64>::default();
        let path = truth_path(incoming(), &model, 0.45);
        let mut rng = Rng(7);
        let frames = frames_of::<T>(&path, &mut rng, |_| true);
        let mut est = estimator::<T>();
        let mut outcomes = Vec::new();
        for o in &frames {
            outcomes.push(est.update(*o).expect("update"));
        }
        assert_eq!(outcomes[0], UpdateOutcome::Buffering);
        assert!(outcomes.contains(&UpdateOutcome::Initialized));
        let accepted = outcomes
            .iter()
            .filter(|o| matches!(o, UpdateOutcome::Accepted { .. }))
            .count();
        assert!(
            accepted + 5 >= frames.len() - 1,
            "accepted {accepted} of {}",
            frames.len()
        );
        let e = est.estimate().expect("estimate");
        close(&e, &state_at(&path, e.t_us), 0.005, 0.05);
        // The bounce: exactly one, on the robot's half, at the model's touch time.
        let touch = path
            .windows(2)
            .find(|w| w[0].1.vel.z < 0.0 && w[1].1.vel.z > 0.0)
            .map(|w| w[0].0)
            .expect("the path bounces");
        assert_eq!(est.bounces_seen(), 1);
        assert!(est.own_half_bounce_seen());
        let b = est.last_bounce().expect("bounce");
        let dt_ms = (b.t_us as f64 - T0_US as f64) / 1e3 - touch * 1e3;
        assert!(dt_ms.abs() < 2.0, "bounce time off by {dt_ms} ms");
        let q = est.quality();
        assert!(q.initialized && q.usable(), "{q:?}");
        assert!(to_f64(q.pos_sigma_m) < 0.002, "{q:?}");
        assert!(to_f64(q.nis_mean) < 9.0);
    }

    #[test]
    fn tracks_and_sees_the_bounce_f64() {
        tracks_and_sees_the_bounce::<f64>();
    }

    #[test]
    fn tracks_and_sees_the_bounce_f32() {
        tracks_and_sees_the_bounce::<f32>();
    }

    fn gates_an_outlier<T: Real>() {
        let model = BallModel::<f64>::default();
        let path = truth_path(incoming(), &model, 0.2);
        let mut rng = Rng(11);
        let mut frames = frames_of::<T>(&path, &mut rng, |_| true);
        frames[12].pos.y += lit(0.3);
        let mut est = estimator::<T>();
        for (k, o) in frames.iter().enumerate() {
            let before = est.estimate();
            let out = est.update(*o).expect("update");
            if k == 12 {
                assert!(
                    matches!(out, UpdateOutcome::Rejected { nis } if to_f64(nis) > 100.0),
                    "{out:?}"
                );
                // Rejected: the state is only propagated, not pulled toward the outlier.
                let e = est.estimate().expect("estimate");
                close(&e, &state_at(&path, e.t_us), 0.004, 0.1);
                assert!(before.is_some());
                assert_eq!(est.quality().consecutive_rejections, 1);
                assert!(
                    est.quality().usable(),
                    "a lone outlier leaves the estimate usable"
                );
            } else if k > 12 {
                assert!(
                    matches!(out, UpdateOutcome::Accepted { .. }),
                    "frame {k}: {out:?}"
                );
            }
        }
        assert_eq!(est.quality().frames_rejected, 1);
        assert!(est.quality().usable());
    }

    #[test]
    fn gates_an_outlier_f64() {
        gates_an_outlier::<f64>();
    }

    #[test]
    fn gates_an_outlier_f32() {
        gates_an_outlier::<f32>();
    }

    fn outlier_in_the_first_frames<T: Real>() {
        let model = BallModel::<f64>::default();
        let path = truth_path(incoming(), &model, 0.2);
        let mut rng = Rng(5);
        let mut frames = frames_of::<T>(&path, &mut rng, |_| true);
        frames[2].pos.z -= lit(0.3);
        let mut est = estimator::<T>();
        let outs: Vec<_> = frames
            .iter()
            .map(|o| est.update(*o).expect("update"))
            .collect();
        // Five frames, one bad: the leave-one-out fit starts the track at the fifth.
        assert_eq!(outs[4], UpdateOutcome::Initialized);
        let e = est.estimate().expect("estimate");
        close(&e, &state_at(&path, e.t_us), 0.003, 0.06);
    }

    #[test]
    fn outlier_in_the_first_frames_f64() {
        outlier_in_the_first_frames::<f64>();
    }

    #[test]
    fn outlier_in_the_first_frames_f32() {
        outlier_in_the_first_frames::<f32>();
    }

    fn reinit_after_a_rehit<T: Real>() {
        let model = BallModel::<f64>::default();
        let path = truth_path(incoming(), &model, 0.15);
        let (t_hit, s_hit) = *path.last().expect("path");
        // The robot hits it back: a new flight toward +y.
        let back = BallState::new(
            s_hit.pos,
            Vec3::new(0.3, 5.0, 1.5),
            Vec3::new(-40.0, 0.0, 0.0),
        );
        let path2 = truth_path(back, &model, 0.2);
        let mut rng = Rng(3);
        let mut frames = frames_of::<T>(&path, &mut rng, |k| k < 15);
        let t_hit_us = T0_US + (t_hit * 1e6).round() as u64;
        for mut o in frames_of::<T>(&path2, &mut rng, |k| k > 0) {
            o.t_us += t_hit_us - T0_US;
            frames.push(o);
        }
        let mut est = estimator::<T>();
        let mut reinit = None;
        let mut rejected = 0;
        for o in &frames {
            match est.update(*o).expect("update") {
                UpdateOutcome::Rejected { .. } => rejected += 1,
                UpdateOutcome::Reinitialized { kind } => reinit = Some((o.t_us, kind)),
                _ => {}
            }
        }
        let (t_re, kind) = reinit.expect("re-initialised");
        assert_eq!(kind, ReinitKind::NewFlight);
        assert_eq!(rejected, 3, "reinit_after − 1 rejections, then the re-init");
        assert!(t_re > t_hit_us && t_re < t_hit_us + 60_000);
        assert_eq!(est.bounces_seen(), 0);
        let e = est.estimate().expect("estimate");
        let truth = {
            let k = ((e.t_us - t_hit_us) as f64 / 1e3).round() as usize;
            path2[k].1
        };
        close(&e, &truth, 0.004, 0.1);
        assert!(est.quality().usable());
    }

    #[test]
    fn reinit_after_a_rehit_f64() {
        reinit_after_a_rehit::<f64>();
    }

    #[test]
    fn reinit_after_a_rehit_f32() {
        reinit_after_a_rehit::<f32>();
    }

    fn dropped_frames_and_jitter<T: Real>() {
        let model = BallModel::<f64>::default();
        let path = truth_path(incoming(), &model, 0.4);
        let mut rng = Rng(13);
        // Drop 1 frame in 3 and a run of 4 (a 50 ms hole across the bounce); ±0.5 ms jitter.
        let mut frames = frames_of::<T>(&path, &mut rng, |k| k % 3 != 1 && !(18..22).contains(&k));
        for o in frames.iter_mut() {
            let j = ((rng.uniform() - 0.5) * 1000.0).round() as i64;
            o.t_us = o.t_us.saturating_add_signed(j);
        }
        let mut est = estimator::<T>();
        for o in &frames {
            let out = est.update(*o).expect("update");
            assert!(
                !matches!(out, UpdateOutcome::Reinitialized { .. }),
                "{out:?}"
            );
        }
        let e = est.estimate().expect("estimate");
        close(&e, &state_at(&path, e.t_us), 0.004, 0.08);
        assert_eq!(est.bounces_seen(), 1);
        assert!(est.quality().frames_rejected <= 1);
    }

    #[test]
    fn dropped_frames_and_jitter_f64() {
        dropped_frames_and_jitter::<f64>();
    }

    #[test]
    fn dropped_frames_and_jitter_f32() {
        dropped_frames_and_jitter::<f32>();
    }

    fn refuses_bad_frames<T: Real>() {
        let model = BallModel::<f64>::default();
        let path = truth_path(incoming(), &model, 0.2);
        let mut rng = Rng(17);
        let frames = frames_of::<T>(&path, &mut rng, |_| true);
        let mut est = estimator::<T>();
        for o in &frames[..8] {
            est.update(*o).expect("update");
        }
        let before = est.estimate();
        let q = est.quality();
        let mut nan = frames[8];
        nan.pos.x = lit(f64::NAN);
        assert!(matches!(est.update(nan), Err(EstimateError::NonFinite(_))));
        let mut inf = frames[8];
        inf.pos.z = lit(f64::INFINITY);
        assert!(matches!(est.update(inf), Err(EstimateError::NonFinite(_))));
        assert_eq!(est.update(frames[3]), Err(EstimateError::OutOfOrder));
        assert_eq!(est.update(frames[7]), Err(EstimateError::OutOfOrder));
        assert_eq!(est.estimate(), before, "refused frames change nothing");
        assert_eq!(est.quality(), q);
        assert_eq!(est.window().len(), 8);
        assert!(matches!(
            est.update(frames[8]),
            Ok(UpdateOutcome::Accepted { .. })
        ));
        // Queries.
        let e = est.estimate().expect("estimate");
        assert_eq!(est.predict(e.t_us - 1), Err(EstimateError::OutOfOrder));
        assert!(matches!(
            est.predict(e.t_us + 2_000_000),
            Err(EstimateError::InvalidInput(_))
        ));
        let ahead = est.predict(e.t_us + 50_000).expect("predict");
        assert!(ahead.pos_sigma_m > e.pos_sigma_m);
        // Consistent with its own σ (largest axis, ×√3 for 3-D, 4σ).
        let tol = 4.0 * 3f64.sqrt() * to_f64(ahead.pos_sigma_m);
        close(&ahead, &state_at(&path, e.t_us + 50_000), tol, 0.3);
        let fresh = estimator::<T>();
        assert_eq!(fresh.predict(0), Err(EstimateError::NotInitialized));
        assert!(fresh.estimate().is_none() && !fresh.quality().initialized);
    }

    #[test]
    fn refuses_bad_frames_f64() {
        refuses_bad_frames::<f64>();
    }

    #[test]
    fn refuses_bad_frames_f32() {
        refuses_bad_frames::<f32>();
    }

    fn long_gap_drops_the_track<T: Real>() {
        let model = BallModel::<f64>::default();
        let path = truth_path(incoming(), &model, 0.1);
        let mut rng = Rng(19);
        let frames = frames_of::<T>(&path, &mut rng, |_| true);
        let mut est = estimator::<T>();
        for o in &frames {
            est.update(*o).expect("update");
        }
        assert!(est.estimate().is_some());
        let mut late = frames[frames.len() - 1];
        late.t_us += 500_000;
        assert_eq!(est.update(late), Ok(UpdateOutcome::Buffering));
        assert!(est.estimate().is_none());
        est.reset();
        assert!(est.window().is_empty());
    }

    #[test]
    fn long_gap_drops_the_track_f64() {
        long_gap_drops_the_track::<f64>();
    }

    #[test]
    fn long_gap_drops_the_track_f32() {
        long_gap_drops_the_track::<f32>();
    }

    /// A bounce the estimator's model does not predict (its table is too narrow to reach
    /// the touch point) is found by the re-initialisation and counted.
    fn unpredicted_bounce<T: Real>() {
        let truth_model = BallModel::<f64>::default();
        let s0 = BallState::new(
            Vec3::new(0.55, 0.3, 0.35),
            Vec3::new(0.0, -4.0, 0.0),
            Vec3::zeros(),
        );
        let path = truth_path(s0, &truth_model, 0.4);
        let mut rng = Rng(23);
        let frames = frames_of::<T>(&path, &mut rng, |_| true);
        let narrow = BallModel {
            table: Table {
                half_width_m: lit(0.3),
                ..Table::default()
            },
            ..BallModel::default()
        };
        let mut est = Estimator::<T>::new(EstimatorParams::default(), narrow).expect("valid");
        let mut kinds = Vec::new();
        for o in &frames {
            if let UpdateOutcome::Reinitialized { kind } = est.update(*o).expect("update") {
                kinds.push(kind);
            }
        }
        assert_eq!(kinds, [ReinitKind::Bounce]);
        assert_eq!(est.bounces_seen(), 1);
        let touch = path
            .windows(2)
            .find(|w| w[0].1.vel.z < 0.0 && w[1].1.vel.z > 0.0)
            .map(|w| w[0].0)
            .expect("bounces");
        let b = est.last_bounce().expect("bounce");
        let dt_ms = (b.t_us as f64 - T0_US as f64) / 1e3 - touch * 1e3;
        assert!(dt_ms.abs() < 6.0, "touch time off by {dt_ms} ms");
        assert!(est.own_half_bounce_seen());
    }

    #[test]
    fn unpredicted_bounce_f64() {
        unpredicted_bounce::<f64>();
    }

    #[test]
    fn unpredicted_bounce_f32() {
        unpredicted_bounce::<f32>();
    }

    #[test]
    fn capacity_checked() {
        let p = EstimatorParams::<f64>::default();
        assert!(Estimator::<f64, 4>::new(p, BallModel::default()).is_err());
        assert!(Estimator::<f64, 5>::new(p, BallModel::default()).is_ok());
        let bad = BallModel::<f64> {
            ball: crate::ball::BallParams {
                mass_kg: f64::NAN,
                ..Default::default()
            },
            ..Default::default()
        };
        assert!(matches!(
            Estimator::<f64>::new(p, bad),
            Err(EstimateError::Model(_))
        ));
    }
}
