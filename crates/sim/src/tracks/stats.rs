//! Per-track statistics: frame rate, gaps, and the measurement noise.
//!
//! The noise comes from the residuals of local quadratic fits: for each window of `window`
//! frames whose span holds no bounce, the centre frame's residual `r` against the quadratic
//! through the window (per axis) has variance `σ² (1 − h)`, `h` the centre's leverage (1/3
//! for 7 evenly spaced frames), so `σ² = mean(r² / (1 − h))`. Over 7 frames at 125 Hz a real
//! flight departs from a quadratic by ~0.01 mm (drag's jerk), far below camera noise.

use pingpong_core::math::Vec3;

use super::fit::{Quadratic, median};
use super::split::Flight;

/// Options of [`track_stats`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StatsOptions {
    /// Frames in each local fit, odd, 5..=15 (default 7).
    pub window: usize,
    /// An interval longer than this many median intervals is a gap (default 1.5).
    pub gap_factor: f64,
}

impl Default for StatsOptions {
    fn default() -> Self {
        Self {
            window: 7,
            gap_factor: 1.5,
        }
    }
}

/// The statistics of one flight.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackStats {
    /// The flight's id.
    pub id: String,
    /// Frames.
    pub frames: usize,
    /// Last minus first frame time, s.
    pub duration_s: f64,
    /// 1 / median interval, Hz (NaN with one frame).
    pub rate_hz: f64,
    /// Intervals longer than `gap_factor` median intervals.
    pub gaps: usize,
    /// Frames missing in those gaps (each gap's length in median intervals, rounded, − 1).
    pub missing_frames: usize,
    /// Longest interval, s (0 with one frame).
    pub max_gap_s: f64,
    /// Noise σ per axis, m, from the local fits (NaN when no window fits).
    pub noise_m: Vec3<f64>,
    /// Windows that entered the noise estimate.
    pub noise_windows: usize,
    /// Table bounces found in the flight.
    pub bounces: usize,
}

/// The statistics of `flight` (see the module docs). `opts.window` is clamped into 5..=15
/// and made odd.
pub fn track_stats(flight: &Flight, opts: &StatsOptions) -> TrackStats {
    let tr = &flight.track;
    let (t, p) = (tr.t_s(), tr.pos_m());
    let n = tr.len();
    let mut dts: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let max_gap_s = dts.iter().copied().fold(0.0, f64::max);
    let med = median(&mut dts.clone()).unwrap_or(f64::NAN);
    let (mut gaps, mut missing) = (0, 0);
    for dt in &dts {
        if *dt > opts.gap_factor * med {
            gaps += 1;
            missing += ((dt / med).round() as usize).saturating_sub(1);
        }
    }
    dts.clear();
    let w = opts.window.clamp(5, 15) | 1;
    let half = w / 2;
    let mut sum = Vec3::zeros();
    let mut count = 0;
    for c in half..n.saturating_sub(half) {
        let (a, b) = (c - half, c + half);
        // No bounce strictly inside the window's span (its frames straddle no kink).
        if flight
            .bounces
            .iter()
            .any(|bo| bo.t_s >= t[a] - 1e-9 && bo.t_s <= t[b] + 1e-9)
        {
            continue;
        }
        let ts = &t[a..=b];
        let mut r2 = Vec3::zeros();
        let mut ok = true;
        for k in 0..3 {
            let y: Vec<f64> = p[a..=b].iter().map(|v| v[k]).collect();
            match Quadratic::fit(ts, &y, t[c]) {
                Some(q) if q.leverage0 < 1.0 => {
                    let r = p[c][k] - q.c[0];
                    r2[k] = r * r / (1.0 - q.leverage0);
                }
                _ => ok = false,
            }
        }
        if ok {
            sum += r2;
            count += 1;
        }
    }
    let noise_m = if count > 0 {
        (sum / count as f64).map(f64::sqrt)
    } else {
        Vec3::repeat(f64::NAN)
    };
    TrackStats {
        id: tr.id().to_string(),
        frames: n,
        duration_s: t.last().copied().unwrap_or(0.0) - t.first().copied().unwrap_or(0.0),
        rate_hz: 1.0 / med,
        gaps,
        missing_frames: missing,
        max_gap_s,
        noise_m,
        noise_windows: count,
        bounces: flight.bounces.len(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tracks::test_util::bouncing_track;
    use crate::tracks::{SplitOptions, Track, split_flights};

    #[test]
    fn measures_rate_gaps_and_noise() {
        let clean = bouncing_track(
            "n",
            Vec3::new(0.0, 1.3, 0.3),
            Vec3::new(0.2, -5.0, 0.8),
            90,
            0.008,
        );
        // Deterministic noise of known σ: a fixed pseudo-random sequence, then drop frames.
        let sigma = 0.002;
        let mut state = 12345u64;
        let mut normal = || {
            // Box–Muller on a 64-bit LCG.
            let mut u = || {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
            };
            let (a, b) = (u(), u());
            (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
        };
        let mut t = Vec::new();
        let mut p = Vec::new();
        for (i, (ti, pi)) in clean.t_s().iter().zip(clean.pos_m()).enumerate() {
            if i == 20 || i == 21 || i == 50 {
                continue;
            }
            t.push(*ti);
            p.push(pi + Vec3::new(normal(), normal(), normal()) * sigma);
        }
        let noisy = Track::new("n", t, p, None).unwrap();
        let s = split_flights(&[noisy], &SplitOptions::default());
        assert_eq!(s.flights.len(), 1);
        let st = track_stats(&s.flights[0], &StatsOptions::default());
        assert_eq!(
            (st.frames, st.gaps, st.missing_frames, st.bounces),
            (87, 2, 3, 1)
        );
        assert!((st.rate_hz - 125.0).abs() < 1e-6, "{}", st.rate_hz);
        assert!((st.max_gap_s - 0.024).abs() < 1e-9);
        for k in 0..3 {
            let e = st.noise_m[k] / sigma;
            assert!(
                (0.8..1.2).contains(&e),
                "axis {k}: {} mm",
                st.noise_m[k] * 1e3
            );
        }
        // Noise-free frames: no noise (the bounce's kink is kept out of the fits).
        let s = split_flights(&[clean], &SplitOptions::default());
        let st = track_stats(&s.flights[0], &StatsOptions::default());
        assert!(st.noise_m.max() < 2e-5, "{:?}", st.noise_m);
    }
}
