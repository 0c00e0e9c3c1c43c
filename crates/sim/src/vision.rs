//! The stereo camera: timestamped ball positions in frame T at a fixed rate, with latency,
//! Gaussian noise, dropped frames, outliers and timestamp jitter, all seeded.
//!
//! Frame `k` has the nominal time `t_k = phase + k · period` (world µs). Its exposure
//! happens at `t_k + δ_k` (δ Gaussian, clipped at ±3σ and a quarter period): the ball's
//! true position there, interpolated from the truth ball's sub-step trace, plus noise, is
//! stamped `t_k + clock_offset` and delivered `latency` after `t_k`. A frame without a
//! ball in the field of view (or with no ball in play) delivers nothing — the detector
//! found no ball. Every frame consumes the same random numbers (jitter, drop, outlier,
//! noise) whatever happens to it, so changing one probability never reshuffles the others.

use std::collections::VecDeque;

use pingpong_core::math::Vec3;

use crate::config::VisionConfig;
use crate::rng::Rng;

/// One delivered frame: what the controller receives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation {
    /// Timestamp on the camera clock, µs (the nominal capture time plus the clock offset).
    pub t_us: u64,
    /// Triangulated ball centre, frame T, m.
    pub pos: Vec3<f64>,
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
    /// Frames exposed with a ball in view.
    pub frames_with_ball: u64,
    /// Of those, dropped.
    pub dropped: u64,
    /// Of those delivered, outliers.
    pub outliers: u64,
    /// Frames delivered.
    pub delivered: u64,
}

/// The camera.
#[derive(Clone, Debug)]
pub struct Vision {
    cfg: VisionConfig,
    rng: Rng,
    next_frame: u64,
    /// The next frame's drawn jitter, µs (drawn when it is scheduled).
    next_jitter_us: f64,
    pending: VecDeque<(u64, Observation, FrameTruth)>,
    stats: VisionStats,
}

impl Vision {
    /// A camera with its own random stream.
    pub fn new(cfg: &VisionConfig, rng: Rng) -> Self {
        let mut v = Self {
            cfg: cfg.clone(),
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

    fn draw_jitter(&mut self) -> f64 {
        let s = self.cfg.jitter_sigma_us;
        let cap = (3.0 * s).min(f64::from(self.cfg.period_us) / 4.0);
        self.rng.gauss(s).clamp(-cap, cap)
    }

    fn nominal_us(&self, k: u64) -> u64 {
        u64::from(self.cfg.phase_us) + k * u64::from(self.cfg.period_us)
    }

    /// Exposes every frame whose exposure falls in `(t0_us, t1_us]` (world µs), with
    /// `ball_at(t_s)` the true ball centre at a time of the step (`None`: no ball), and
    /// appends the frames delivered in `(t0_us, t1_us]` to `out` / `truth`.
    pub fn step(
        &mut self,
        t0_us: u64,
        t1_us: u64,
        ball_at: impl Fn(f64) -> Option<Vec3<f64>>,
        out: &mut Vec<Observation>,
        truth: &mut Vec<FrameTruth>,
    ) {
        loop {
            let nominal = self.nominal_us(self.next_frame);
            let exposure_us = nominal as f64 + self.next_jitter_us;
            if exposure_us > t1_us as f64 {
                break;
            }
            // Draws of this frame, always in this order.
            let drop = self.rng.chance(self.cfg.drop_probability);
            let outlier = self.rng.chance(self.cfg.outlier_probability);
            let dir = self.rng.unit_vector();
            let dist = self
                .rng
                .range(self.cfg.outlier_min_m, self.cfg.outlier_max_m);
            let sigma = self.cfg.noise_sigma_m;
            let noise = Vec3::new(
                self.rng.gauss(sigma[0]),
                self.rng.gauss(sigma[1]),
                self.rng.gauss(sigma[2]),
            );
            let t_exposure_s = exposure_us * 1e-6;
            // Exposures are in time order and each falls in exactly one step (only frame 0
            // may be exposed before t = 0, by its jitter).
            let in_step = exposure_us > t0_us as f64 || self.next_frame == 0;
            if in_step && let Some(p) = ball_at(t_exposure_s).filter(|p| self.in_view(p)) {
                self.stats.frames_with_ball += 1;
                if drop {
                    self.stats.dropped += 1;
                } else {
                    let pos = if outlier { p + dir * dist } else { p + noise };
                    let t_us = nominal + self.cfg.clock_offset_us;
                    let deliver = nominal + u64::from(self.cfg.latency_us);
                    self.pending.push_back((
                        deliver,
                        Observation { t_us, pos },
                        FrameTruth {
                            t_us,
                            t_exposure_s,
                            true_pos: p,
                            outlier,
                        },
                    ));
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

    fn in_view(&self, p: &Vec3<f64>) -> bool {
        let [lo, hi] = &self.cfg.field_of_view_m;
        (0..3).all(|i| p[i] >= lo[i] && p[i] <= hi[i])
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
        for k in 0..steps {
            v.step(k * 1000, (k + 1) * 1000, ball, &mut out, &mut truth);
        }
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

    #[test]
    fn interpolation() {
        let tr = [(0.0, Vec3::zeros()), (1.0, Vec3::new(1.0, 2.0, 3.0))];
        assert_eq!(interpolate(&tr, 0.5), Some(Vec3::new(0.5, 1.0, 1.5)));
        assert_eq!(interpolate(&tr, -1.0), Some(Vec3::zeros()));
        assert_eq!(interpolate(&tr, 2.0), Some(Vec3::new(1.0, 2.0, 3.0)));
        assert_eq!(interpolate(&[], 0.0), None);
    }
}
