//! Rally recordings cut into single flights, and the measured events of a flight.
//!
//! - A **paddle contact** is a reversal of vy: the frame-to-frame vy keeps one sign (outside
//!   a dead band of ±`min_speed_m_s`) for at least `min_run_frames` intervals, then the
//!   other. The frame at the turn is given to neither flight (the contact lies on one side
//!   of it, which side is not known).
//! - A gap longer than `max_gap_s` also ends a flight.
//! - A **table bounce** is a z minimum inside a flight: z falls into it and rises out of it
//!   faster than `min_bounce_vz_m_s` (a free flight's z has no minimum, only a maximum).
//!   Its sub-frame time and point ([`MeasuredBounce`]) are where the quadratic fits of the
//!   frames before and after the minimum meet; its velocities just before and after come
//!   from gravity-constrained fits (`z + g τ²/2` and x, y linear in τ) of up to
//!   [`BOUNCE_VEL_FRAMES`] frames on each side.

use pingpong_core::ball::BallParams;
use pingpong_core::math::Vec3;

use super::fit::Quadratic;

/// Frames on each side of a bounce in the fits of the velocities before and after it.
pub const BOUNCE_VEL_FRAMES: usize = 8;
use super::{RigidTransform, Track, Turn};

/// Options of [`split_flights`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SplitOptions {
    /// A gap between two frames longer than this ends a flight, s (default 0.1).
    pub max_gap_s: f64,
    /// Dead band of the frame-to-frame vy, m/s: slower intervals have no direction
    /// (default 0.5; at 125 Hz and 2 mm noise one interval's vy has σ ≈ 0.35 m/s).
    pub min_speed_m_s: f64,
    /// Intervals a direction must hold to count as a new flight (default 3).
    pub min_run_frames: usize,
    /// Flights with fewer frames are dropped and counted (default 8).
    pub min_flight_frames: usize,
    /// Mean |vz| into and out of a z minimum for a bounce, m/s (default 0.3).
    pub min_bounce_vz_m_s: f64,
    /// Frames on each side of a bounce in its sub-frame fit (default 5, at least 3).
    pub bounce_fit_frames: usize,
}

impl Default for SplitOptions {
    fn default() -> Self {
        Self {
            max_gap_s: 0.1,
            min_speed_m_s: 0.5,
            min_run_frames: 3,
            min_flight_frames: 8,
            min_bounce_vz_m_s: 0.3,
            bounce_fit_frames: 5,
        }
    }
}

/// A table bounce measured in a track.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasuredBounce {
    /// The frame with the lowest z (index in the flight's track).
    pub frame: usize,
    /// Touch time, s: where the fits before and after meet (the frame's time if not refined).
    pub t_s: f64,
    /// Ball centre at the touch, m (the mean of both fits there).
    pub pos_m: Vec3<f64>,
    /// Ball velocity just before and just after the touch, m/s: the slopes at the touch of
    /// gravity-constrained fits (z + g τ²/2 and x, y linear in τ) of up to
    /// [`BOUNCE_VEL_FRAMES`] frames on each side (drag is neglected: over 8 frames at 125 Hz
    /// it biases |v| low by ≈ 0.1 m/s at 6 m/s). Zero when not refined.
    pub vel_before_m_s: Vec3<f64>,
    /// See `vel_before_m_s`.
    pub vel_after_m_s: Vec3<f64>,
    /// `false` when fewer than 3 frames on a side or no meeting point: the raw frame then.
    pub refined: bool,
}

/// One flight: frames between two paddle contacts (or the recording's ends).
#[derive(Clone, Debug, PartialEq)]
pub struct Flight {
    /// The flight's frames. Its id is the source's, or `source#k` (k from 1) when the
    /// source held several flights.
    pub track: Track,
    /// The id of the track it was cut from.
    pub source_id: String,
    /// Index of its first frame in the source track.
    pub first_frame: usize,
    /// Its table bounces, in time order.
    pub bounces: Vec<MeasuredBounce>,
    /// `true` when [`apply_to_flights`] turned it by 180° about z.
    pub turned: bool,
}

/// The flights of a set of tracks and what the split left out.
#[derive(Clone, Debug, PartialEq)]
pub struct SplitResult {
    /// The flights, in the order of their tracks and in time.
    pub flights: Vec<Flight>,
    /// Paddle contacts found (vy reversals).
    pub contacts: usize,
    /// Gaps longer than `max_gap_s` that ended a flight.
    pub gap_splits: usize,
    /// Pieces dropped for having fewer than `min_flight_frames` frames.
    pub dropped_short: usize,
    /// Frames in the dropped pieces and at the turns.
    pub dropped_frames: usize,
}

/// Splits every track into flights (see the module docs).
pub fn split_flights(tracks: &[Track], opts: &SplitOptions) -> SplitResult {
    let mut out = SplitResult {
        flights: Vec::new(),
        contacts: 0,
        gap_splits: 0,
        dropped_short: 0,
        dropped_frames: 0,
    };
    for tr in tracks {
        let mut pieces: Vec<std::ops::Range<usize>> = Vec::new();
        let t = tr.t_s();
        let mut start = 0;
        for i in 1..=tr.len() {
            let gap = i < tr.len() && t[i] - t[i - 1] > opts.max_gap_s;
            if i == tr.len() || gap {
                let (cuts, turns) = contacts(tr, start..i, opts);
                out.contacts += turns;
                pieces.extend(cuts);
                out.gap_splits += usize::from(gap);
                start = i;
            }
        }
        let kept: Vec<_> = pieces
            .into_iter()
            .filter(|r| {
                let keep = r.len() >= opts.min_flight_frames.max(1);
                if !keep {
                    out.dropped_short += 1;
                }
                keep
            })
            .collect();
        let used: usize = kept.iter().map(|r| r.len()).sum();
        out.dropped_frames += tr.len() - used;
        let many = kept.len() > 1;
        for (k, r) in kept.into_iter().enumerate() {
            let id = if many {
                format!("{}#{}", tr.id(), k + 1)
            } else {
                tr.id().to_string()
            };
            let Ok(track) = tr.slice(id, r.clone()) else {
                continue; // unreachable: the ranges lie inside the track and are not empty
            };
            let bounces = find_bounces(&track, opts);
            out.flights.push(Flight {
                track,
                source_id: tr.id().to_string(),
                first_frame: r.start,
                bounces,
                turned: false,
            });
        }
    }
    out
}

/// Cuts `range` of `tr` at its vy reversals; returns the pieces and the number of reversals.
fn contacts(
    tr: &Track,
    range: std::ops::Range<usize>,
    opts: &SplitOptions,
) -> (Vec<std::ops::Range<usize>>, usize) {
    let (t, p) = (tr.t_s(), tr.pos_m());
    // Runs of one direction over the intervals i → i+1 (dead-band intervals join the run).
    let mut runs: Vec<(i8, usize, usize)> = Vec::new(); // (sign, first interval, last)
    for i in range.start..range.end.saturating_sub(1) {
        let vy = (p[i + 1].y - p[i].y) / (t[i + 1] - t[i]);
        let s: i8 = if vy > opts.min_speed_m_s {
            1
        } else if vy < -opts.min_speed_m_s {
            -1
        } else {
            0
        };
        if s == 0 {
            continue;
        }
        match runs.last_mut() {
            Some(r) if r.0 == s => r.2 = i,
            _ => runs.push((s, i, i)),
        }
    }
    // Short runs are noise: drop them and merge the neighbours of one sign.
    let min_run = opts.min_run_frames.max(1);
    let mut merged: Vec<(i8, usize, usize)> = Vec::new();
    for r in runs.into_iter().filter(|r| r.2 - r.1 + 1 >= min_run) {
        match merged.last_mut() {
            Some(m) if m.0 == r.0 => m.2 = r.2,
            _ => merged.push(r),
        }
    }
    if merged.len() <= 1 {
        return (vec![range], 0);
    }
    let mut pieces = Vec::with_capacity(merged.len());
    let mut start = range.start;
    for w in merged.windows(2) {
        // The last interval of one run ends at the turning frame `w[0].2 + 1`; the next
        // flight starts after it.
        let turn = w[0].2 + 1;
        pieces.push(start..turn);
        start = (turn + 1).min(range.end);
    }
    pieces.push(start..range.end);
    (pieces, merged.len() - 1)
}

fn mean_vz(tr: &Track, from: usize, to: usize) -> Option<f64> {
    let (t, p) = (tr.t_s(), tr.pos_m());
    let (a, b) = (p.get(from)?, p.get(to)?);
    (to > from).then(|| (b.z - a.z) / (t[to] - t[from]))
}

fn find_bounces(tr: &Track, opts: &SplitOptions) -> Vec<MeasuredBounce> {
    let p = tr.pos_m();
    let n = tr.len();
    let mut frames: Vec<usize> = Vec::new();
    for i in 1..n.saturating_sub(1) {
        if !(p[i].z <= p[i - 1].z && p[i].z <= p[i + 1].z) {
            continue;
        }
        let into = mean_vz(tr, i.saturating_sub(3), i);
        let out = mean_vz(tr, i, (i + 3).min(n - 1));
        let (Some(vin), Some(vout)) = (into, out) else {
            continue;
        };
        if vin < -opts.min_bounce_vz_m_s && vout > opts.min_bounce_vz_m_s {
            match frames.last_mut() {
                Some(last) if i - *last <= 3 => {
                    if p[i].z < p[*last].z {
                        *last = i;
                    }
                }
                _ => frames.push(i),
            }
        }
    }
    frames
        .into_iter()
        .map(|i| measured_bounce(tr, i, opts.bounce_fit_frames))
        .collect()
}

/// The bounce at the z-minimum frame `frame` of `tr`, refined where the quadratic fits of
/// up to `fit_frames` frames before it and after it (the minimum frame itself in neither)
/// meet in z between its neighbours. x and y there are the mean of both sides' fits.
pub fn measured_bounce(tr: &Track, frame: usize, fit_frames: usize) -> MeasuredBounce {
    let (t, p) = (tr.t_s(), tr.pos_m());
    let raw = MeasuredBounce {
        frame,
        t_s: t.get(frame).copied().unwrap_or(f64::NAN),
        pos_m: p.get(frame).copied().unwrap_or_else(Vec3::zeros),
        vel_before_m_s: Vec3::zeros(),
        vel_after_m_s: Vec3::zeros(),
        refined: false,
    };
    let n = fit_frames.max(3);
    if frame < 3 || frame + 3 >= tr.len() {
        return raw;
    }
    let pre = frame.saturating_sub(n)..frame;
    let post = frame + 1..(frame + 1 + n).min(tr.len());
    let t0 = t[frame];
    let fits = |r: std::ops::Range<usize>| -> Option<[Quadratic; 3]> {
        let ts = &t[r.clone()];
        let f = |k: usize| {
            let y: Vec<f64> = p[r.clone()].iter().map(|v| v[k]).collect();
            Quadratic::fit(ts, &y, t0)
        };
        Some([f(0)?, f(1)?, f(2)?])
    };
    let (Some(a), Some(b)) = (fits(pre), fits(post)) else {
        return raw;
    };
    // z_a(τ) = z_b(τ): dc0 + dc1 τ + dc2 τ² = 0, a root between the neighbouring frames.
    let d: [f64; 3] = [0, 1, 2].map(|k| a[2].c[k] - b[2].c[k]);
    let (lo, hi) = (t[frame - 1] - t0, t[frame + 1] - t0);
    let mut roots = Vec::new();
    if d[2].abs() < 1e-12 {
        if d[1].abs() > 1e-12 {
            roots.push(-d[0] / d[1]);
        }
    } else {
        let disc = d[1] * d[1] - 4.0 * d[2] * d[0];
        if disc >= 0.0 {
            let s = disc.sqrt();
            roots.push((-d[1] + s) / (2.0 * d[2]));
            roots.push((-d[1] - s) / (2.0 * d[2]));
        }
    }
    let Some(tau) = roots
        .into_iter()
        .filter(|r| r.is_finite() && (lo..=hi).contains(r))
        .min_by(|x, y| x.abs().total_cmp(&y.abs()))
    else {
        return raw;
    };
    let tb = t0 + tau;
    let at = |q: &[Quadratic; 3]| Vec3::new(q[0].at(tb), q[1].at(tb), q[2].at(tb));
    let before: Vec<usize> = (0..tr.len()).filter(|i| t[*i] < tb).collect();
    let before = &before[before.len().saturating_sub(BOUNCE_VEL_FRAMES)..];
    let after: Vec<usize> = (0..tr.len())
        .filter(|i| t[*i] > tb)
        .take(BOUNCE_VEL_FRAMES)
        .collect();
    let (Some(vb), Some(va)) = (gravity_slope(tr, before, tb), gravity_slope(tr, &after, tb))
    else {
        return raw;
    };
    MeasuredBounce {
        frame,
        t_s: tb,
        pos_m: 0.5 * (at(&a) + at(&b)),
        vel_before_m_s: vb,
        vel_after_m_s: va,
        refined: true,
    }
}

/// The velocity at `tb` of the frames `idx` of `tr`: least-squares lines in τ = t − tb of
/// x, y and z + g τ²/2 (at least 2 frames).
fn gravity_slope(tr: &Track, idx: &[usize], tb: f64) -> Option<Vec3<f64>> {
    if idx.len() < 2 {
        return None;
    }
    let g = BallParams::<f64>::default().gravity_m_s2;
    let (t, p) = (tr.t_s(), tr.pos_m());
    let n = idx.len() as f64;
    let taus: Vec<f64> = idx.iter().map(|i| t[*i] - tb).collect();
    let mean_tau = taus.iter().sum::<f64>() / n;
    let stt: f64 = taus.iter().map(|x| (x - mean_tau).powi(2)).sum();
    if stt <= 0.0 {
        return None;
    }
    let mut v = Vec3::zeros();
    for k in 0..3 {
        let ys: Vec<f64> = idx
            .iter()
            .zip(&taus)
            .map(|(i, tau)| p[*i][k] + if k == 2 { 0.5 * g * tau * tau } else { 0.0 })
            .collect();
        let mean_y = ys.iter().sum::<f64>() / n;
        let sty: f64 = taus
            .iter()
            .zip(&ys)
            .map(|(x, y)| (x - mean_tau) * (y - mean_y))
            .sum();
        v[k] = sty / stt;
    }
    Some(v)
}

/// The first crossing of `z = z_m` by the measured track after `after_t_s`, rising
/// (`rising`) or falling: the time and the point linearly interpolated between the two
/// frames around it (at 125 Hz the chord of a parabola departs from it by at most
/// g·dt²/8 ≈ 0.08 mm). None when the track never crosses there.
pub fn crossing_z(tr: &Track, z_m: f64, after_t_s: f64, rising: bool) -> Option<(f64, Vec3<f64>)> {
    let (t, p) = (tr.t_s(), tr.pos_m());
    for i in 0..tr.len().saturating_sub(1) {
        if t[i + 1] <= after_t_s {
            continue;
        }
        let (za, zb) = (p[i].z, p[i + 1].z);
        let crosses = if rising {
            za < z_m && zb >= z_m
        } else {
            za > z_m && zb <= z_m
        };
        if crosses {
            let s = (z_m - za) / (zb - za);
            let tc = t[i] + s * (t[i + 1] - t[i]);
            if tc > after_t_s {
                return Some((tc, p[i] + s * (p[i + 1] - p[i])));
            }
        }
    }
    None
}

/// The flights under `transform`, then turned by 180° about z where `turn` says; the
/// bounces are measured again in the new frame.
pub fn apply_to_flights(flights: &[Flight], transform: &RigidTransform, turn: Turn) -> Vec<Flight> {
    flights
        .iter()
        .map(|f| {
            let mut track = f.track.transformed(transform);
            let turned = turn.applies_to(&track);
            if turned {
                track = track.transformed(&RigidTransform::turn_z_180());
            }
            let bounces = f
                .bounces
                .iter()
                .map(|b| {
                    let n = if b.refined { 5 } else { 3 };
                    measured_bounce(&track, b.frame, n)
                })
                .collect();
            Flight {
                track,
                source_id: f.source_id.clone(),
                first_frame: f.first_frame,
                bounces,
                turned: f.turned != turned,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tracks::test_util::bouncing_track;

    /// Two flights joined at a paddle contact (vy reversed), then a gap and a third.
    fn rally() -> Track {
        let a = bouncing_track(
            "r",
            Vec3::new(0.1, 1.3, 0.3),
            Vec3::new(-0.2, -5.0, 1.0),
            60,
            0.008,
        );
        let last = *a.pos_m().last().unwrap();
        let b = bouncing_track(
            "r",
            last + Vec3::new(0.0, 0.03, 0.0),
            Vec3::new(0.3, 6.0, 0.5),
            50,
            0.008,
        );
        let c = bouncing_track(
            "r",
            Vec3::new(0.0, 1.2, 0.3),
            Vec3::new(0.0, -6.0, 0.8),
            60,
            0.008,
        );
        let mut t = a.t_s().to_vec();
        let t_end = *t.last().unwrap();
        t.extend(b.t_s().iter().map(|x| x - 1.0 + t_end + 0.008));
        let t_end = *t.last().unwrap();
        t.extend(c.t_s().iter().map(|x| x - 1.0 + t_end + 0.3));
        let mut p = a.pos_m().to_vec();
        p.extend(b.pos_m());
        p.extend(c.pos_m());
        Track::new("r", t, p, None).unwrap()
    }

    #[test]
    fn splits_at_contacts_and_gaps() {
        let r = rally();
        let s = split_flights(std::slice::from_ref(&r), &SplitOptions::default());
        assert_eq!(s.flights.len(), 3, "{s:?}");
        assert_eq!((s.contacts, s.gap_splits, s.dropped_short), (1, 1, 0));
        let ids: Vec<_> = s.flights.iter().map(|f| f.track.id().to_string()).collect();
        assert_eq!(ids, ["r#1", "r#2", "r#3"]);
        // The turning frame (the last of the first flight's recording) is in neither.
        assert_eq!(s.flights[0].track.len(), 59);
        assert_eq!(s.flights[1].first_frame, 60);
        assert_eq!(s.flights[2].first_frame, 110);
        assert_eq!(s.dropped_frames, 1);
        for f in &s.flights {
            let p = f.track.pos_m();
            let dir = (p.last().unwrap().y - p[0].y).signum();
            assert!(
                p.windows(2).all(|w| (w[1].y - w[0].y) * dir > 0.0),
                "{}",
                f.track.id()
            );
        }
        // Each flight has its one table bounce.
        for f in &s.flights {
            assert_eq!(f.bounces.len(), 1, "{}: {:?}", f.track.id(), f.bounces);
        }
        // One flight alone keeps its id; too short a piece is dropped and counted.
        let one = bouncing_track(
            "solo",
            Vec3::new(0.0, 1.2, 0.3),
            Vec3::new(0.0, -5.0, 1.0),
            60,
            0.008,
        );
        let s = split_flights(std::slice::from_ref(&one), &SplitOptions::default());
        assert_eq!(s.flights[0].track.id(), "solo");
        let short = one.slice("tiny", 0..5).unwrap();
        let s = split_flights(&[short], &SplitOptions::default());
        assert_eq!(
            (s.flights.len(), s.dropped_short, s.dropped_frames),
            (0, 1, 5)
        );
    }

    #[test]
    fn bounce_is_measured_between_frames() {
        let tr = bouncing_track(
            "b",
            Vec3::new(0.0, 1.2, 0.3),
            Vec3::new(0.1, -5.0, 0.5),
            70,
            0.008,
        );
        let s = split_flights(std::slice::from_ref(&tr), &SplitOptions::default());
        let b = s.flights[0].bounces[0];
        assert!(b.refined);
        // The truth: the parabola from z0 = 0.3 with vz0 = 0.5 reaches z = 0.02 at
        let g = 9.81;
        let tau = (0.5 + (0.25 + 2.0 * g * 0.28f64).sqrt()) / g;
        assert!(
            (b.t_s - (1.0 + tau)).abs() < 2e-4,
            "{} vs {}",
            b.t_s,
            1.0 + tau
        );
        assert!((b.pos_m.z - 0.02).abs() < 1e-3, "{}", b.pos_m.z);
        assert!(
            (b.pos_m.y - (1.2 - 5.0 * tau)).abs() < 2e-3,
            "{}",
            b.pos_m.y
        );
        // Drag-free flight: the gravity-constrained fits give the velocities exactly.
        let vz_in = 0.5 - g * tau;
        let want_before = Vec3::new(0.1, -5.0, vz_in);
        let want_after = Vec3::new(0.085, -4.25, -0.9 * vz_in);
        assert!(
            (b.vel_before_m_s - want_before).norm() < 0.02,
            "{}",
            b.vel_before_m_s
        );
        assert!(
            (b.vel_after_m_s - want_after).norm() < 0.02,
            "{}",
            b.vel_after_m_s
        );
        // The crossing of z = 0.25 after the bounce, against the parabola after it.
        let (tc, pc) = crossing_z(&tr, 0.25, b.t_s, true).unwrap();
        assert!((pc.z - 0.25).abs() < 1e-12 && tc > b.t_s);
        let vz_up = 0.9 * (0.25 + 2.0 * g * 0.28f64).sqrt();
        let dt_up = (vz_up - (vz_up * vz_up - 2.0 * g * 0.23).sqrt()) / g;
        assert!((tc - (1.0 + tau + dt_up)).abs() < 1e-3, "{tc}");
        assert!(crossing_z(&tr, 5.0, 0.0, true).is_none());
    }

    #[test]
    fn turns_flights_toward_the_robot() {
        let r = rally();
        let s = split_flights(std::slice::from_ref(&r), &SplitOptions::default());
        let up = RigidTransform::from_offset(Vec3::new(0.0, 0.0, 0.01));
        let f = apply_to_flights(&s.flights, &up, Turn::Auto);
        assert_eq!(
            f.iter().map(|f| f.turned).collect::<Vec<_>>(),
            [false, true, false]
        );
        for f in &f {
            let p = f.track.pos_m();
            assert!(p.last().unwrap().y < p[0].y);
            assert!((f.bounces[0].pos_m.z - 0.03).abs() < 1e-3);
        }
        assert_eq!(f[1].track.pos_m()[0].x, -s.flights[1].track.pos_m()[0].x);
    }
}
