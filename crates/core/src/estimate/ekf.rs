//! The EKF's two steps on a track: the propagation of the mean and covariance through the
//! ball model between frames (flight, the bounce's saltation, the widening to the real
//! table's spread), and the gated measurement update (see `docs/estimation.md`).

use super::error::EstimateError;
use super::estimator::BounceSeen;
use super::jacobian::{Mat9, at, process_noise, saltation, set, transition};
use super::noise::{MeasurementNoise, NOISE_GATE_FACTOR};
use super::observation::Observation;
use super::params::EstimatorParams;
use crate::ball::{BallModel, BallState, Event, Rollout, RolloutOptions};
use crate::math::{Real, Vec3, finite3, lit, secs_from_us, us_from_secs};
use nalgebra::{Matrix3, SMatrix};

/// Cap on the propagation sub-steps between two frames (or of one
/// [`Estimator::predict`](super::Estimator::predict)).
pub const MAX_SUBSTEPS: u64 = 1024;

#[derive(Clone, Copy, Debug)]
pub(super) struct Track<T: Real> {
    pub(super) t_us: u64,
    pub(super) x: BallState<T>,
    pub(super) p: Mat9<T>,
    pub(super) contact_left_s: T,
    /// Time and state right after the newest accepted frame.
    pub(super) last_good: (u64, BallState<T>),
    pub(super) frames_used: u32,
    pub(super) frames_rejected: u32,
    pub(super) consecutive_rejections: u32,
    pub(super) nis_mean: T,
    pub(super) nis_count: u32,
    /// A bounce in the propagation, waiting for an accepted frame to confirm it.
    pub(super) pending_bounce: Option<BounceSeen<T>>,
    /// The newest bounce in the propagation (pending or confirmed) and whether its
    /// covariance has been widened to the real-table spread (see [`widen_for_bounce`]).
    pub(super) bounce: Option<(BounceSeen<T>, bool)>,
}

/// The propagated mean and covariance.
pub(super) struct Propagated<T: Real> {
    pub(super) x: BallState<T>,
    pub(super) p: Mat9<T>,
    pub(super) contact_left_s: T,
    pub(super) bounce: Option<BounceSeen<T>>,
    /// The first bounce's incoming state, to learn from (its take-off time relative to the
    /// start of the propagation).
    pub(super) bounce_in: Option<LearnPending<T>>,
}

/// A bounce in the propagation waiting for the frames after its take-off, to learn from.
#[derive(Clone, Copy, Debug)]
pub(super) struct LearnPending<T: Real> {
    pub(super) takeoff_us: u64,
    pub(super) before: BallState<T>,
    pub(super) vel_var: Vec3<T>,
    /// The incoming spin's covariance block, (rad/s)².
    pub(super) spin_cov: nalgebra::Matrix3<T>,
}

/// Finite state and a covariance with a finite, positive diagonal.
pub(super) fn state_ok<T: Real>(x: &BallState<T>, p: &Mat9<T>) -> bool {
    finite3(&x.pos)
        && finite3(&x.vel)
        && finite3(&x.spin)
        && p.iter().all(|v| v.is_finite())
        && (0..9).all(|i| at(p, i, i) > T::zero())
}

/// Mean and covariance over `dt_us` from `x`: the model's rollout for the mean, the
/// linearisation for the covariance, a bounce's saltation when the rollout bounces.
pub(super) fn propagate<T: Real>(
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
    let sub_us = us_from_secs(params.max_substep_s).max(1);
    let n = dt_us.div_ceil(sub_us).clamp(1, MAX_SUBSTEPS);
    let h = secs_from_us::<T>(dt_us) / T::of_u64(n);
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
        let t_start = T::of_u64(u64::from(done)) * h;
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
                        takeoff_us: us_from_secs(t_s + dwell),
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
                    let t_us = us_from_secs(t_s);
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
                T::of_u64(u64::from(done)) * h,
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
pub(super) fn widen_for_bounce<T: Real>(params: &EstimatorParams<T>, dt: T) -> Mat9<T> {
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

/// How [`ekf_update`] treats a frame whose NIS is above the gate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Gate {
    /// Rejected.
    Hard,
    /// Used with its innovation covariance inflated onto the gate (`S ← S · NIS / gate`),
    /// when the NIS is at most `NOISE_GATE_FACTOR` × the gate: a frame the noise adaptation
    /// counts as noise, not as an outlier (Huber-type robust update).
    Soft,
}

/// The measurement update with the gate; returns (accepted, NIS). The measurement
/// covariance is the frame's own, or the adapted noise; the timestamp jitter adds
/// `σ_t² v vᵀ` to either. A frame without its own covariance whose NIS passes the
/// noise gate gives the adaptation a sample when `sample` (accepted or not: see
/// `estimate/noise.rs`). Above the gate, `gate` decides.
pub(super) fn ekf_update<T: Real>(
    track: &mut Track<T>,
    obs: &Observation<T>,
    params: &EstimatorParams<T>,
    noise: &mut MeasurementNoise<T>,
    sample: bool,
    gate: Gate,
) -> Result<(bool, T), EstimateError> {
    let p = track.p;
    let v = track.x.vel;
    let j2 = params.time_jitter_sigma_s * params.time_jitter_sigma_s;
    let jitter = v * v.transpose() * j2;
    let mut r = obs
        .cov
        .unwrap_or_else(|| Matrix3::from_diagonal(&noise.variance()))
        + jitter;
    let ppos = Matrix3::from_fn(|i, j| at(&p, i, j));
    let s = ppos + r;
    let mut sinv = crate::linalg::cholesky(&s)
        .ok_or(EstimateError::Diverged)?
        .inverse();
    let y = obs.pos - track.x.pos;
    let nis = (y.transpose() * sinv * y).x;
    if !nis.is_finite() {
        return Err(EstimateError::Diverged);
    }
    let noise_gate = params.gate_chi2 * lit::<T>(NOISE_GATE_FACTOR);
    if sample && obs.cov.is_none() && nis <= noise_gate {
        let other = ppos.diagonal() + jitter.diagonal();
        noise.add_innovation(&y, &s.diagonal(), &other);
    }
    if nis > params.gate_chi2 {
        if gate == Gate::Hard || nis > noise_gate {
            return Ok((false, nis));
        }
        // S' = κ S with κ = NIS / gate puts the frame on the gate; the measurement part of
        // S' is R' = κ S − P_pos = κ R + (κ − 1) P_pos (used by the Joseph form below).
        let kappa = nis / params.gate_chi2;
        r = r * kappa + ppos * (kappa - T::one());
        sinv /= kappa;
    }
    // K = P Hᵀ S⁻¹ with H = [I 0 0].
    let pht: SMatrix<T, 9, 3> = SMatrix::from_fn(|i, j| at(&p, i, j));
    let k = pht * sinv;
    let dx = k * y;
    // The 9-vector's one column, destructured: no index to check.
    let [[d0, d1, d2, d3, d4, d5, d6, d7, d8]] = dx.data.0;
    track.x.pos += Vec3::new(d0, d1, d2);
    track.x.vel += Vec3::new(d3, d4, d5);
    track.x.spin += Vec3::new(d6, d7, d8);
    // Joseph form: (I − K H) P (I − K H)ᵀ + K R Kᵀ. K H is K's three columns, then zeros.
    let mut kh_cols = [[T::zero(); 9]; 9];
    for (dst, src) in kh_cols.iter_mut().zip(k.data.0.iter()) {
        *dst = *src;
    }
    let kh: Mat9<T> = Mat9::from_data(nalgebra::ArrayStorage(kh_cols));
    let ikh = Mat9::identity() - kh;
    let pn = ikh * p * ikh.transpose() + k * r * k.transpose();
    track.p = (pn + pn.transpose()) * lit::<T>(0.5);
    Ok((true, nis))
}
