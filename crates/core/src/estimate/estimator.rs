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
use super::ekf::{Gate, LearnPending, Track, ekf_update, propagate, state_ok, widen_for_bounce};
use super::error::EstimateError;
use super::init::{Frames, residual_variance, robust_fit};
use super::jacobian::{Mat9, at, set};
use super::noise::MeasurementNoise;
use super::observation::{Observation, ObservationWindow};
use super::params::{EstimatorParams, MIN_INIT_FRAMES};
use super::quality::Quality;
use super::spin_prior::SpinPrior;
use crate::ball::{BallModel, BallState};
use crate::math::{Real, Vec3, lit, secs_from_us, us_from_secs};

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
        us_from_secs(self.params.max_gap_s)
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
        let t_touch = t_us.checked_sub(us_from_secs(-tau))?;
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
        let (mut accepted, mut nis) = ekf_update(
            track,
            obs,
            &self.params,
            &mut self.noise,
            sample,
            Gate::Hard,
        )?;
        if !accepted
            && let Some((b, false)) = track.bounce
            && obs.t_us.saturating_sub(b.t_us) <= WIDEN_WITHIN_US
        {
            // A real table departs from the bounce map by more than the map's error against
            // MuJoCo: on the first rejection soon after the bounce, widen the covariance to
            // the real-table spread (once per bounce) and try the frame again.
            track.bounce = Some((b, true));
            let dt = secs_from_us::<T>(obs.t_us.saturating_sub(b.t_us));
            track.p += widen_for_bounce(&self.params, dt);
            (accepted, nis) =
                ekf_update(track, obs, &self.params, &mut self.noise, false, Gate::Hard)?;
        }
        // A frame used through the soft gate does not enter the NIS mean (a rejected one
        // does not either): the mean tells whether the filter fits its gated frames.
        let mut soft = false;
        if !accepted && self.params.soft_gate {
            // Above the gate but within the noise gate: a frame of a heavier-tailed camera
            // than the Gaussian one, used with its covariance inflated onto the gate.
            (accepted, nis) =
                ekf_update(track, obs, &self.params, &mut self.noise, false, Gate::Soft)?;
            soft = accepted;
        }
        if !state_ok(&track.x, &track.p) {
            return Err(EstimateError::Diverged);
        }
        if accepted {
            track.frames_used = track.frames_used.saturating_add(1);
            track.consecutive_rejections = 0;
            track.last_good = (obs.t_us, track.x);
            if !soft {
                let n = track.nis_count.min(15);
                track.nis_mean += (nis - track.nis_mean) / lit::<T>(f64::from(n + 1));
                track.nis_count = track.nis_count.saturating_add(1);
            }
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

#[cfg(test)]
#[path = "estimator_tests.rs"]
mod tests;
