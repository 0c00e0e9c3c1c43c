//! The camera system: timestamped ball positions in frame T at a fixed rate, with latency,
//! dropped frames, outliers and timestamp jitter, all seeded, measured by one of two models
//! (`docs/simulator.md`, "The camera"):
//! - [`isotropic`]: the true centre plus Gaussian noise per axis, inside a box;
//! - [`stereo`]: pinhole cameras ([`pinhole`]) with pixel noise, exposure and clock
//!   offsets, lost frames outside their views or behind the paddle, the gantry or the table
//!   ([`occlusion`]), the position triangulated, with its covariance.
//!
//! Frame `k` has the nominal time `t_k = phase + k · period` (world µs). Its exposure
//! happens at `t_k + δ_k` (δ Gaussian, clipped at ±3σ and a quarter period): the model
//! measures the ball there (the truth ball's sub-step path, interpolated), the frame is
//! stamped `t_k + clock_offset` and delivered `latency` after `t_k`. A frame without a
//! ball (no ball in play, out of view, occluded) delivers nothing — the detector found no
//! ball. Every frame consumes the same random numbers (jitter, drop, outlier, noise)
//! whatever happens to it, so changing one probability never reshuffles the others.

pub mod isotropic;
pub mod occlusion;
pub mod pinhole;
pub mod stereo;

use std::collections::VecDeque;

use nalgebra::Matrix3;
use pingpong_core::math::Vec3;

use crate::config::{VisionConfig, VisionModel};
use crate::rng::Rng;
use isotropic::Isotropic;
use stereo::StereoCamera;

/// One delivered frame: what the controller receives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation {
    /// Timestamp on the camera clock, µs (the nominal capture time plus the clock offset).
    pub t_us: u64,
    /// Triangulated ball centre, frame T, m.
    pub pos: Vec3<f64>,
    /// The measurement's covariance, frame T, m² (when the configuration's
    /// `provides_covariance`).
    pub cov: Option<Matrix3<f64>>,
}

/// The truth behind a delivered frame, for records and tests — never for the controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameTruth {
    /// The frame's timestamp (as in its [`Observation`]), µs.
    pub t_us: u64,
    /// True exposure time, world s.
    pub t_exposure_s: f64,
    /// True ball centre at the exposure, frame T, m.
    pub true_pos: Vec3<f64>,
    /// `true` when the position is an outlier rather than noise around the truth.
    pub outlier: bool,
}

/// Counters of the camera.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize)]
pub struct VisionStats {
    /// Frames exposed with a ball in view (stereo: seen by two cameras or more).
    pub frames_with_ball: u64,
    /// Of those, dropped.
    pub dropped: u64,
    /// Of those delivered, outliers.
    pub outliers: u64,
    /// Frames delivered.
    pub delivered: u64,
    /// Stereo: frames with a ball in play that fewer than two cameras saw, none of them
    /// because of an occlusion (outside the images).
    pub out_of_view: u64,
    /// Stereo: frames with a ball in play that fewer than two cameras saw, at least one of
    /// them because the ball was hidden.
    pub occluded: u64,
}

/// What a model made of one frame's exposure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Measured {
    /// No ball in play (isotropic: or outside the box).
    NoBall,
    /// A ball in play that fewer than two cameras saw.
    Lost {
        /// At least one camera did not see it because it was hidden.
        occluded: bool,
    },
    /// A measurement.
    Seen {
        /// The true centre at the exposure instant.
        true_pos: Vec3<f64>,
        /// The measured centre.
        pos: Vec3<f64>,
        /// Its covariance, when the frames carry one.
        cov: Option<Matrix3<f64>>,
    },
}

#[derive(Clone, Debug)]
enum Model {
    Isotropic(Isotropic),
    Stereo(StereoCamera),
}

/// The camera system.
#[derive(Clone, Debug)]
pub struct Vision {
    cfg: VisionConfig,
    model: Model,
    /// A frame is measured this long after its exposure instant, µs (stereo: when its last
    /// camera has stopped exposing; isotropic: 0).
    lookahead_us: f64,
    rng: Rng,
    next_frame: u64,
    /// The next frame's drawn jitter, µs (drawn when it is scheduled).
    next_jitter_us: f64,
    pending: VecDeque<(u64, Observation, FrameTruth)>,
    stats: VisionStats,
}

impl Vision {
    /// A camera system with its own random stream (`cfg` validated).
    pub fn new(cfg: &VisionConfig, rng: Rng) -> Self {
        let (model, lookahead_us) = match cfg.model {
            VisionModel::Isotropic => (Model::Isotropic(Isotropic::new(cfg)), 0.0),
            VisionModel::Stereo => {
                let s = StereoCamera::new(cfg);
                let ahead = s.lookahead_us();
                (Model::Stereo(s), ahead)
            }
        };
        let mut v = Self {
            cfg: cfg.clone(),
            model,
            lookahead_us,
            rng,
            next_frame: 0,
            next_jitter_us: 0.0,
            pending: VecDeque::new(),
            stats: VisionStats::default(),
        };
        v.next_jitter_us = v.draw_jitter();
        v
    }

    /// The counters so far.
    pub fn stats(&self) -> &VisionStats {
        &self.stats
    }

    /// The stereo model's camera (`None` for the isotropic model).
    pub fn stereo(&self) -> Option<&StereoCamera> {
        match &self.model {
            Model::Stereo(s) => Some(s),
            Model::Isotropic(_) => None,
        }
    }

    fn draw_jitter(&mut self) -> f64 {
        let s = self.cfg.jitter_sigma_us;
        let cap = (3.0 * s).min(f64::from(self.cfg.period_us) / 4.0);
        self.rng.gauss(s).clamp(-cap, cap)
    }

    fn nominal_us(&self, k: u64) -> u64 {
        u64::from(self.cfg.phase_us) + k * u64::from(self.cfg.period_us)
    }

    /// Measures every frame whose exposure (stereo: whose last camera's exposure) ends in
    /// `(t0_us, t1_us]` (world µs), with `ball_at(t_s)` the true ball centre at a time of
    /// the step or shortly before it (`None`: no ball) and `clear(a, b)` whether the
    /// segment from `a` to `b` is unobstructed, and appends the frames delivered in
    /// `(t0_us, t1_us]` to `out` / `truth`.
    pub fn step(
        &mut self,
        t0_us: u64,
        t1_us: u64,
        ball_at: impl Fn(f64) -> Option<Vec3<f64>>,
        clear: impl Fn(&Vec3<f64>, &Vec3<f64>) -> bool,
        out: &mut Vec<Observation>,
        truth: &mut Vec<FrameTruth>,
    ) {
        loop {
            let nominal = self.nominal_us(self.next_frame);
            let exposure_us = nominal as f64 + self.next_jitter_us;
            let ready_us = exposure_us + self.lookahead_us;
            if ready_us > t1_us as f64 {
                break;
            }
            // Draws of this frame, always in this order.
            let drop = self.rng.chance(self.cfg.drop_probability);
            let outlier = self.rng.chance(self.cfg.outlier_probability);
            let dir = self.rng.unit_vector();
            let dist = self
                .rng
                .range(self.cfg.outlier_min_m, self.cfg.outlier_max_m);
            let t_exposure_s = exposure_us * 1e-6;
            let offset = outlier.then(|| dir * dist);
            let measured = match &self.model {
                Model::Isotropic(m) => m.measure(&mut self.rng, t_exposure_s, offset, &ball_at),
                Model::Stereo(m) => {
                    m.measure(&mut self.rng, t_exposure_s, offset, &ball_at, &clear)
                }
            };
            // Frames are measured in time order and each in exactly one step (only frame 0
            // may be exposed before t = 0, by its jitter).
            let in_step = ready_us > t0_us as f64 || self.next_frame == 0;
            if in_step {
                match measured {
                    Measured::NoBall => {}
                    Measured::Lost { occluded: true } => self.stats.occluded += 1,
                    Measured::Lost { occluded: false } => self.stats.out_of_view += 1,
                    Measured::Seen { true_pos, pos, cov } => {
                        self.stats.frames_with_ball += 1;
                        if drop {
                            self.stats.dropped += 1;
                        } else {
                            let t_us = nominal + self.cfg.clock_offset_us;
                            let deliver = nominal + u64::from(self.cfg.latency_us);
                            self.pending.push_back((
                                deliver,
                                Observation { t_us, pos, cov },
                                FrameTruth {
                                    t_us,
                                    t_exposure_s,
                                    true_pos,
                                    outlier,
                                },
                            ));
                        }
                    }
                }
            }
            self.next_frame += 1;
            self.next_jitter_us = self.draw_jitter();
        }
        while let Some(&(deliver, obs, tr)) = self.pending.front() {
            if deliver > t1_us {
                break;
            }
            self.pending.pop_front();
            self.stats.delivered += 1;
            if tr.outlier {
                self.stats.outliers += 1;
            }
            out.push(obs);
            truth.push(tr);
        }
    }
}

/// The position at `t` on a piecewise-linear trace of `(t, position)` points (clamped
/// to its ends); `None` for an empty trace.
pub fn interpolate(trace: &[(f64, Vec3<f64>)], t: f64) -> Option<Vec3<f64>> {
    let first = trace.first()?;
    if t <= first.0 {
        return Some(first.1);
    }
    for w in trace.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if t <= b.0 {
            let span = b.0 - a.0;
            if span <= 0.0 {
                return Some(b.1);
            }
            let f = (t - a.0) / span;
            return Some(a.1 + (b.1 - a.1) * f);
        }
    }
    trace.last().map(|x| x.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Steps `v` over the 1 ms world steps `ms` (step k: k ms to k + 1 ms).
    fn step_ms(
        v: &mut Vision,
        ms: core::ops::Range<u64>,
        ball_at: impl Fn(f64) -> Option<Vec3<f64>> + Copy,
        clear: impl Fn(&Vec3<f64>, &Vec3<f64>) -> bool + Copy,
        out: &mut Vec<Observation>,
        truth: &mut Vec<FrameTruth>,
    ) {
        for k in ms {
            v.step(k * 1000, (k + 1) * 1000, ball_at, clear, out, truth);
        }
    }

    fn run(
        cfg: &VisionConfig,
        seconds: f64,
        seed: u64,
    ) -> (Vec<Observation>, Vec<FrameTruth>, VisionStats) {
        let mut v = Vision::new(cfg, Rng::new(seed));
        let (mut out, mut truth) = (Vec::new(), Vec::new());
        let steps = (seconds * 1000.0) as u64;
        // A ball moving to and fro in the view.
        let ball = |t: f64| Some(Vec3::new(0.5 * t.sin(), -0.5, 0.3 + 0.1 * t.cos()));
        step_ms(&mut v, 0..steps, ball, |_, _| true, &mut out, &mut truth);
        (out, truth, *v.stats())
    }

    #[test]
    fn rate_latency_and_timestamps() {
        let cfg = VisionConfig {
            drop_probability: 0.0,
            outlier_probability: 0.0,
            ..VisionConfig::default()
        };
        let (out, truth, stats) = run(&cfg, 1.0, 1);
        // Frames at 0, 10, …, 990 ms exposed; delivered 20 ms later: 0 … 980 ms.
        assert_eq!(stats.frames_with_ball, 100);
        assert_eq!(out.len(), 99);
        for (k, o) in out.iter().enumerate() {
            assert_eq!(o.t_us, k as u64 * 10_000);
        }
        for t in &truth {
            assert!((t.t_exposure_s * 1e6 - t.t_us as f64).abs() <= 150.0 + 1e-6);
        }
    }

    #[test]
    fn noise_sigma_drops_and_outliers() {
        let cfg = VisionConfig::default();
        let (out, truth, stats) = run(&cfg, 300.0, 2);
        let n = stats.frames_with_ball as f64;
        assert!(n > 29_000.0);
        // Noise σ per axis within 10 % of 2 mm over the inliers.
        let inliers: Vec<_> = out.iter().zip(&truth).filter(|(_, t)| !t.outlier).collect();
        for i in 0..3 {
            let var: f64 = inliers
                .iter()
                .map(|(o, t)| (o.pos[i] - t.true_pos[i]).powi(2))
                .sum::<f64>()
                / inliers.len() as f64;
            let sigma = var.sqrt();
            assert!((sigma / 0.002 - 1.0).abs() < 0.1, "axis {i}: σ {sigma}");
        }
        let drop_rate = stats.dropped as f64 / n;
        let outlier_rate = stats.outliers as f64 / stats.delivered as f64;
        // Binomial 3σ bands around 1 % and 0.5 % at n ≈ 30 000.
        assert!((drop_rate - 0.01).abs() < 0.0018, "drop rate {drop_rate}");
        assert!(
            (outlier_rate - 0.005).abs() < 0.0013,
            "outlier rate {outlier_rate}"
        );
        for (o, t) in out.iter().zip(&truth).filter(|(_, t)| t.outlier) {
            let d = (o.pos - t.true_pos).norm();
            assert!((0.05..=0.5).contains(&d), "outlier at {d} m");
        }
    }

    #[test]
    fn same_seed_same_frames() {
        let cfg = VisionConfig::default();
        let a = run(&cfg, 5.0, 9);
        let b = run(&cfg, 5.0, 9);
        assert_eq!(a.0, b.0);
        let c = run(&cfg, 5.0, 10);
        assert_ne!(a.0, c.0);
    }

    fn stereo() -> VisionConfig {
        VisionConfig {
            model: VisionModel::Stereo,
            drop_probability: 0.0,
            outlier_probability: 0.0,
            provides_covariance: true,
            ..VisionConfig::default()
        }
    }

    /// Stereo frames: on time, near the truth with the triangulation's covariance, lost
    /// outside the views and when hidden, and seeded.
    #[test]
    fn stereo_frames_follow_the_rig() {
        let cfg = stereo();
        let (out, truth, stats) = run(&cfg, 20.0, 4);
        // The ball of `run` stays in both views (x ±0.5, y −0.5, z 0.2…0.4).
        assert_eq!(stats.frames_with_ball, 2000);
        assert_eq!((stats.out_of_view, stats.occluded), (0, 0));
        assert_eq!(out.len(), 1999);
        let mut nis = 0.0;
        for (o, t) in out.iter().zip(&truth) {
            assert_eq!(o.t_us, t.t_us);
            let cov = o.cov.expect("provides_covariance");
            let e = o.pos - t.true_pos;
            let inv = cov.try_inverse().expect("SPD");
            nis += (e.transpose() * inv * e)[(0, 0)];
        }
        // The NIS of the triangulated points against their own covariance: 3 on average
        // (the 1 ms exposure of a ball moving ≤ 0.5 m/s adds nothing measurable).
        let mean = nis / out.len() as f64;
        assert!((mean - 3.0).abs() < 0.3, "mean NIS {mean}");
        // Without provides_covariance the frames carry none; the positions are the same.
        let plain = VisionConfig {
            provides_covariance: false,
            ..cfg.clone()
        };
        let (out2, _, _) = run(&plain, 20.0, 4);
        assert!(
            out2.iter()
                .zip(&out)
                .all(|(a, b)| a.cov.is_none() && a.pos == b.pos)
        );
        let again = run(&cfg, 20.0, 4);
        assert_eq!(again.0, out);
    }

    #[test]
    fn stereo_frames_are_lost_when_hidden_or_out_of_view() {
        let cfg = stereo();
        let mut v = Vision::new(&cfg, Rng::new(1));
        let (mut out, mut truth) = (Vec::new(), Vec::new());
        // Behind the cameras: out of view.
        let behind = |_: f64| Some(Vec3::new(0.0, -3.5, 1.0));
        step_ms(&mut v, 0..100, behind, |_, _| true, &mut out, &mut truth);
        assert_eq!((v.stats().out_of_view, v.stats().occluded), (10, 0));
        // In view, but every line of sight blocked: occluded.
        let seen = |_: f64| Some(Vec3::new(0.0, -0.5, 0.3));
        step_ms(&mut v, 100..200, seen, |_, _| false, &mut out, &mut truth);
        assert_eq!((v.stats().out_of_view, v.stats().occluded), (10, 10));
        // One camera blocked: one view is not enough.
        let left = Vec3::from(cfg.stereo.cameras[0].position_m);
        step_ms(
            &mut v,
            200..300,
            seen,
            |a: &Vec3<f64>, _: &Vec3<f64>| *a != left,
            &mut out,
            &mut truth,
        );
        assert_eq!(v.stats().occluded, 20);
        assert_eq!(v.stats().frames_with_ball, 0);
        assert!(out.is_empty());
    }

    /// A camera exposing late measures the ball later; the frame waits for it.
    #[test]
    fn clock_offsets_and_exposure_shift_the_measurement() {
        let mut cfg = stereo();
        cfg.jitter_sigma_us = 0.0;
        for c in &mut cfg.stereo.cameras {
            c.pixel_noise_px = 0.0;
            c.clock_offset_us = 2000.0;
            c.exposure_us = 2000.0;
        }
        let mut v = Vision::new(&cfg, Rng::new(1));
        assert_eq!(v.lookahead_us, 3000.0);
        let (mut out, mut truth) = (Vec::new(), Vec::new());
        // 1 m/s along x: both cameras see the ball 2 ms late, i.e. 2 mm further.
        let ball = |t: f64| Some(Vec3::new(-0.3 + t, -0.5, 0.3));
        step_ms(&mut v, 0..25, ball, |_, _| true, &mut out, &mut truth);
        // Frame 0 is delivered at 20 ms; the frames exposed at 10 and 20 ms are measured
        // (at 13 and 23 ms) but not delivered yet.
        assert_eq!(out.len(), 1);
        assert_eq!(v.stats().frames_with_ball, 3);
        let e = out[0].pos - truth[0].true_pos;
        assert!(
            (e.x - 0.002).abs() < 2e-5 && e.y.abs() < 2e-5 && e.z.abs() < 2e-5,
            "{e}"
        );
    }

    #[test]
    fn interpolation() {
        let tr = [(0.0, Vec3::zeros()), (1.0, Vec3::new(1.0, 2.0, 3.0))];
        assert_eq!(interpolate(&tr, 0.5), Some(Vec3::new(0.5, 1.0, 1.5)));
        assert_eq!(interpolate(&tr, -1.0), Some(Vec3::zeros()));
        assert_eq!(interpolate(&tr, 2.0), Some(Vec3::new(1.0, 2.0, 3.0)));
        assert_eq!(interpolate(&[], 0.0), None);
    }
}
