//! Compiled only under `#[cfg(test)]` (the parent declares this module so).
//!
//! Step generation: hand cases and the random-motion proof of the bound (issue 7).
//!
//! The property tests build random trapezoids and random cubics (with reversals, wiggles
//! around half-step boundaries and motions beyond the step rate), generate their steps
//! through the batch API with random buffer sizes, and check them three ways:
//! 1. [`verify_steps`] (the library's own re-simulation);
//! 2. an independent reference written here — every crossing located by 200-step `f64`
//!    bisection on the monotone intervals of each piece, the reversal filter applied to the
//!    exact times — against which each emitted tick must lie in `[t − 1 tick − g, t]`;
//! 3. errors only when the motion demands them: a `StepRate`/`DirectionSetup` error needs a
//!    peak speed that can put two steps closer than the limits, and below it none is allowed.
//!
//! Counts: `PINGPONG_PULSE_CASES` (default 100 000 motions in `f64`, plus a quarter of that
//! in `f32`) — sized so that the debug run stays within seconds.

extern crate std;

use super::*;
use crate::math::{Real, lit, to_f64};
use crate::motion::{AxisState, AxisTrajectory, Piece};
use std::vec::Vec;

use crate::testing::Rng;

fn cases() -> usize {
    std::env::var("PINGPONG_PULSE_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000)
}

// ---------------------------------------------------------------------------------------
// The independent reference (f64, bisection only).

/// All half-step crossings of `pieces` (motor steps = `s · p`), in time order, by bisection
/// on the monotone intervals between the velocity's real roots. Each crossing is
/// `(t, up)`. Returns the start count too.
fn reference_crossings(pieces: &[Piece<f64>], s: f64) -> (i64, Vec<(f64, bool)>) {
    let mut out = Vec::new();
    let Some(first) = pieces.first() else {
        return (0, out);
    };
    // The exact product s·c0 (hi + lo) decides a start exactly on a half step.
    let hi = s * first.c[0];
    let lo = s.mul_add(first.c[0], -hi);
    let frac = (hi - hi.round()) + lo;
    let mut n = hi.round()
        + if frac >= 0.5 {
            1.0
        } else if frac < -0.5 {
            -1.0
        } else {
            0.0
        };
    let n0 = n as i64;
    for p in pieces {
        let c = p.c.map(|c| c * s);
        let x = |tau: f64| c[0] + tau * (c[1] + tau * (c[2] + tau * c[3]));
        // Velocity roots (plain quadratic formula: a different code path from the generator).
        let (qa, qb, qc) = (3.0 * c[3], 2.0 * c[2], c[1]);
        let mut cuts = std::vec![0.0, p.duration_s];
        if qa != 0.0 {
            let disc = qb * qb - 4.0 * qa * qc;
            if disc > 0.0 {
                cuts.push((-qb + disc.sqrt()) / (2.0 * qa));
                cuts.push((-qb - disc.sqrt()) / (2.0 * qa));
            }
        } else if qb != 0.0 {
            cuts.push(-qc / qb);
        }
        cuts.retain(|t| *t >= 0.0 && *t <= p.duration_s);
        cuts.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
        for w in cuts.windows(2) {
            let (ta, tb) = (w[0], w[1]);
            if tb <= ta {
                continue;
            }
            let up = x(tb) > x(ta);
            let down = x(tb) < x(ta);
            for _ in 0..1_000_000 {
                let b = if up { n + 0.5 } else { n - 0.5 };
                let reached = if up {
                    x(tb) >= b
                } else if down {
                    x(tb) <= b
                } else {
                    false
                };
                if !reached {
                    break;
                }
                // Bisection for x = b on [ta, tb] (x monotone there).
                let (mut lo, mut hi) = (ta, tb);
                let past = |t: f64| if up { x(t) >= b } else { x(t) <= b };
                if past(lo) {
                    hi = lo;
                }
                for _ in 0..200 {
                    let m = 0.5 * (lo + hi);
                    if m <= lo || m >= hi {
                        break;
                    }
                    if past(m) {
                        hi = m;
                    } else {
                        lo = m;
                    }
                }
                out.push((p.t0_s + hi, up));
                n += if up { 1.0 } else { -1.0 };
            }
        }
    }
    (n0, out)
}

/// The reversal filter on exact times: a crossing and the next one in the opposite
/// direction closer than `w_ticks` cancel (the generator's rule, one step of look-ahead).
fn reference_filter(raw: &[(f64, bool)], w_ticks: f64, hz: f64) -> Vec<(f64, bool)> {
    let mut out: Vec<(f64, bool)> = Vec::new();
    let mut pending: Option<(f64, bool)> = None;
    for &r in raw {
        match pending {
            None => pending = Some(r),
            Some(p) => {
                if p.1 != r.1 && (r.0 - p.0) * hz < w_ticks {
                    pending = None;
                } else {
                    out.push(p);
                    pending = Some(r);
                }
            }
        }
    }
    out.extend(pending);
    out
}

/// Peak |velocity| in steps/s (endpoints and acceleration zeros).
fn peak_speed<T: Real>(pieces: &[Piece<T>], s: f64) -> f64 {
    let mut v = 0.0f64;
    for p in pieces {
        let c = p.c.map(|c| to_f64(c) * s);
        let dur = to_f64(p.duration_s);
        let vel = |t: f64| (c[1] + t * (2.0 * c[2] + t * 3.0 * c[3])).abs();
        v = v.max(vel(0.0)).max(vel(dur));
        if c[3] != 0.0 {
            let ti = -c[2] / (3.0 * c[3]);
            if ti > 0.0 && ti < dur {
                v = v.max(vel(ti));
            }
        }
    }
    v
}

// ---------------------------------------------------------------------------------------
// Random motions (built in motor steps, then scaled to axis units).

#[derive(Clone, Debug)]
struct Case {
    pieces: Vec<Piece<f64>>,
    scaling: AxisScaling<f64>,
    config: StepperConfig,
}

fn random_config(rng: &mut Rng) -> StepperConfig {
    let tick_hz = match rng.int(0, 5) {
        0 => 250_000,
        1 => 4_000_000,
        _ => 1_000_000,
    };
    let pulse = rng.int(1, 3);
    let min_interval = 2 * pulse + rng.int(0, 3);
    let dir_setup = rng.int(0, 4);
    let max_rate = if rng.chance(0.5) {
        tick_hz
    } else {
        (tick_hz / rng.int(min_interval, min_interval + 6)).max(1)
    };
    StepperConfig {
        tick_hz,
        pulse_ticks: pulse,
        min_interval_ticks: min_interval,
        dir_setup_ticks: dir_setup,
        max_step_rate_hz: max_rate,
    }
}

/// Pieces chained from `state` (motor steps), each `(duration, acc at start, jerk)`.
fn chain(t0: f64, mut s: AxisState<f64>, parts: &[(f64, Option<f64>, f64)]) -> Vec<Piece<f64>> {
    let mut t = t0;
    let mut out = Vec::new();
    for &(dur, acc, jerk) in parts {
        if let Some(a) = acc {
            s.acc = a;
        }
        let p = Piece::from_state(t, dur, s, jerk);
        s = p.end();
        t = p.t1_s();
        out.push(p);
    }
    out
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Trapezoid,
    Cubic,
    /// A reversal whose vertex lies within ±100 × the reversal window's excursion of a
    /// half-step boundary: crossing pairs closer and farther than the window.
    Wiggle,
}

fn random_case(rng: &mut Rng, kind: Kind) -> Case {
    let config = random_config(rng);
    let hz = f64::from(config.tick_hz);
    let r = config.step_interval_ticks() as f64;
    let w = config.reversal_ticks() as f64;
    // Peak speed relative to what the driver allows; ~10 % of the cases beyond it.
    let vlim = (1.0 / r).min(2.0 / w) * hz;
    let v = vlim * rng.log_range(0.01, 1.2);
    let steps = rng.log_range(2.0, 50.0);
    let tu = steps / v; // time unit: `steps` at the peak speed
    let t0 = if rng.chance(0.2) {
        0.0
    } else {
        rng.range(0.0, 3.0)
    };
    let p0 = rng.range(-2000.0, 2000.0).round() + if rng.chance(0.1) { 0.5 } else { rng.unit() };
    let mut pieces = match kind {
        Kind::Trapezoid => {
            // v0 → ±v (accelerate), cruise, → v2 (decelerate); reversals when signs differ.
            let sign = if rng.chance(0.5) { 1.0 } else { -1.0 };
            let v0 = if rng.chance(0.4) {
                0.0
            } else {
                v * rng.range(-1.0, 1.0)
            };
            let v1 = sign * v;
            let v2 = if rng.chance(0.5) {
                0.0
            } else {
                v * rng.range(-1.0, 1.0)
            };
            let (t1, t2, t3) = (
                tu * rng.range(0.05, 1.0),
                tu * rng.range(0.0, 1.0),
                tu * rng.range(0.05, 1.0),
            );
            let s = AxisState {
                pos: p0,
                vel: v0,
                acc: 0.0,
            };
            let mut parts = std::vec![(t1, Some((v1 - v0) / t1), 0.0)];
            if rng.chance(0.7) {
                parts.push((t2, Some(0.0), 0.0));
            }
            parts.push((t3, Some((v2 - v1) / t3), 0.0));
            chain(t0, s, &parts)
        }
        Kind::Cubic => {
            // Random jerk-limited pieces from a random state: velocity zeros (reversals),
            // inflections, near-tangent touches of boundaries.
            let n = rng.int(1, 5);
            let s = AxisState {
                pos: p0,
                vel: v * rng.range(-1.0, 1.0),
                acc: v / tu * rng.range(-2.0, 2.0),
            };
            let mut parts = Vec::new();
            for _ in 0..n {
                let dur = tu * rng.range(0.05, 1.0);
                let jerk = v / (tu * tu) * rng.range(-8.0, 8.0);
                let acc = if rng.chance(0.3) {
                    Some(v / tu * rng.range(-2.0, 2.0))
                } else {
                    None
                };
                parts.push((dur, acc, if rng.chance(0.15) { 0.0 } else { jerk }));
            }
            chain(t0, s, &parts)
        }
        Kind::Wiggle => {
            let a = v / tu;
            let w_s = w / hz;
            let side = if rng.chance(0.5) { 1.0 } else { -1.0 };
            let eps = side * a * w_s * w_s / 8.0 * rng.log_range(0.01, 100.0);
            let vertex = p0.round() + 0.5 + eps;
            let t_cross = (2.0 * eps.abs() / a).sqrt();
            let (t1, t2) = (
                t_cross + w_s * rng.range(0.5, 4.0),
                t_cross + w_s * rng.range(0.5, 4.0),
            );
            let acc = if rng.chance(0.5) { -a } else { a };
            let s = AxisState {
                pos: vertex + 0.5 * acc * t1 * t1,
                vel: -acc * t1,
                acc,
            };
            let mut parts = std::vec![(t1 + t2, None, 0.0)];
            if rng.chance(0.5) {
                parts.push((
                    tu * rng.range(0.05, 1.0),
                    None,
                    v / (tu * tu) * rng.range(-8.0, 8.0),
                ));
            }
            chain(t0, s, &parts)
        }
    };
    // Axis units: divide by steps per unit.
    let spu = rng.log_range(100.0, 200_000.0);
    let invert = rng.chance(0.3);
    let sign = if invert { -1.0 } else { 1.0 };
    for p in &mut pieces {
        p.c = p.c.map(|c| sign * c / spu);
    }
    Case {
        pieces,
        scaling: AxisScaling::from_steps_per_unit(spu).with_invert(invert),
        config,
    }
}

/// The motion in `f32`, its times relative to the first piece plus a small offset: `f32`
/// resolves absolute times only to `2⁻²⁴ t` (0.24 µs at 2 s), so an `f32` plan keeps its
/// time origin recent and the generator places it with [`StepGenerator::with_epoch_tick`].
fn to_f32(pieces: &[Piece<f64>], offset_s: f64) -> Vec<Piece<f32>> {
    let t_first = pieces.first().map_or(0.0, |p| p.t0_s);
    let mut out: Vec<Piece<f32>> = Vec::new();
    for p in pieces {
        let t0 = match out.last() {
            Some(q) => q.t1_s(),
            None => (p.t0_s - t_first + offset_s) as f32,
        };
        out.push(Piece {
            t0_s: t0,
            duration_s: p.duration_s as f32,
            c: p.c.map(|c| c as f32),
        });
    }
    out
}

/// Runs the batch API with random buffer sizes.
fn run_batch<T: Real>(
    pieces: &[Piece<T>],
    scaling: &AxisScaling<T>,
    config: &StepperConfig,
    rng: &mut Rng,
    epoch: u64,
) -> (Result<StepSummary, PulseError>, Vec<StepEvent>) {
    let mut g = match StepGenerator::from_pieces(pieces, scaling, config)
        .and_then(|g| g.with_epoch_tick(epoch))
    {
        Ok(g) => g,
        Err(e) => return (Err(e), Vec::new()),
    };
    let mut events = Vec::new();
    let mut buf = [StepEvent::default(); 70];
    for _ in 0..10_000_000 {
        if g.is_done() {
            break;
        }
        let k = rng.int(1, 70) as usize;
        match g.fill_step_times(&mut buf[..k]) {
            Ok(n) => events.extend_from_slice(&buf[..n]),
            Err(e) => return (Err(e), events),
        }
    }
    (Ok(g.summary()), events)
}

#[derive(Default, Debug)]
struct Stats {
    cases: usize,
    ok: usize,
    rate_errors: usize,
    steps: usize,
    reversals: usize,
    cancelled: u64,
    min_early: f64,
    max_early: f64,
    max_err_steps: f64,
    max_excess: f64,
    /// `max_excess` over the cases without a cancelled pair (the plain one-tick bound).
    max_excess_no_cancel: f64,
    ref_max_late: f64,
    ref_max_early: f64,
}

/// The error must be justified by the motion, and a slow enough motion must not fail.
fn check_error_consistency(e: PulseError, v_peak: f64, config: &StepperConfig, what: &str) {
    let hz = f64::from(config.tick_hz);
    let r = config.step_interval_ticks() as f64;
    let w = config.reversal_ticks() as f64;
    let need = (1.0 / (r + 1.01)).min(2.0 / (w + 1.01)) * hz;
    match e {
        PulseError::StepRate(_) | PulseError::DirectionSetup(_) => {
            assert!(
                v_peak >= need,
                "{what}: {e:?} at peak {v_peak} steps/s < {need} ({config:?})"
            );
        }
        _ => panic!("{what}: unexpected error {e:?}"),
    }
}

fn property_f64(seed: u64, n_cases: usize, kinds: &[Kind]) -> Stats {
    let mut rng = Rng::new(seed);
    let mut st = Stats {
        min_early: f64::INFINITY,
        ..Stats::default()
    };
    for case_i in 0..n_cases {
        let kind = kinds[case_i % kinds.len()];
        let case = random_case(&mut rng, kind);
        let Case {
            pieces,
            scaling,
            config,
        } = &case;
        let s = scaling.signed_steps_per_unit();
        let hz = f64::from(config.tick_hz);
        let v_peak = peak_speed(pieces, s);
        let w = config.reversal_ticks() as f64;
        st.cases += 1;
        let (res, events) = run_batch(pieces, scaling, config, &mut rng, 0);
        let summary = match res {
            Err(e) => {
                check_error_consistency(e, v_peak, config, "f64");
                st.rate_errors += 1;
                // check() agrees with the batch run.
                let mut traj = AxisTrajectory::<f64, 8>::new();
                for p in pieces {
                    traj.push(*p).expect("contiguous");
                }
                assert_eq!(StepGenerator::check(&traj, scaling, config), Err(e));
                continue;
            }
            Ok(sm) => sm,
        };
        st.ok += 1;
        st.steps += events.len();
        st.cancelled += summary.cancelled_pairs;
        // 1. The library verifier.
        let rep = match verify_steps(
            pieces,
            scaling,
            config,
            &events,
            &VerifyOptions::for_scalar::<f64>(),
        ) {
            Ok(r) => r,
            Err(e) => {
                let (n0, raw) = reference_crossings(pieces, s);
                std::eprintln!("n0 gen {} ref {n0}", summary.start_steps);
                for (i, r) in raw.iter().enumerate() {
                    std::eprintln!("raw {i}: t={:.9} ticks={:.4} up={}", r.0, r.0 * hz, r.1);
                }
                for (i, ev) in events.iter().enumerate() {
                    std::eprintln!("ev {i}: {ev:?}");
                }
                panic!("case {case_i}: {e:?}\n{case:?}");
            }
        };
        st.reversals += rep.reversals;
        if !events.is_empty() {
            st.min_early = st.min_early.min(rep.min_early_ticks);
            st.max_early = st.max_early.max(rep.max_early_ticks);
        }
        st.max_err_steps = st.max_err_steps.max(rep.max_position_error_steps);
        st.max_excess = st.max_excess.max(rep.max_excess_tick_motions);
        if summary.cancelled_pairs == 0 {
            st.max_excess_no_cancel = st.max_excess_no_cancel.max(rep.max_excess_tick_motions);
        }
        // 2. The independent bisection reference.
        let (n0, raw) = reference_crossings(pieces, s);
        assert_eq!(summary.start_steps, n0, "case {case_i}: start count");
        let expect = reference_filter(&raw, w, hz);
        assert_eq!(
            events.len(),
            expect.len(),
            "case {case_i}: step count vs reference\n{case:?}"
        );
        for (ev, (t, up)) in events.iter().zip(&expect) {
            assert_eq!(ev.dir, *up, "case {case_i}: direction");
            let early = t * hz - ev.tick as f64; // ticks by which the step precedes its crossing
            st.ref_max_early = st.ref_max_early.max(early);
            st.ref_max_late = st.ref_max_late.max(-early);
            assert!(
                early >= -1e-6,
                "case {case_i}: step late by {} ticks",
                -early
            );
            assert!(
                early < 1.0 + 1e-4,
                "case {case_i}: step early by {early} ticks"
            );
        }
        let net: i64 = events.iter().map(|e| if e.dir { 1 } else { -1 }).sum();
        assert_eq!(summary.end_steps, n0 + net);
        // 3. The per-tick API gives the same edges (on short motions).
        if case_i % 64 == 0 {
            poll_matches_batch(pieces, scaling, config, &events);
        }
    }
    st
}

fn property_f32(seed: u64, n_cases: usize, kinds: &[Kind]) -> Stats {
    let mut rng = Rng::new(seed);
    let mut st = Stats {
        min_early: f64::INFINITY,
        ..Stats::default()
    };
    for case_i in 0..n_cases {
        let kind = kinds[case_i % kinds.len()];
        let case = random_case(&mut rng, kind);
        let pieces = to_f32(&case.pieces, rng.range(0.0, 0.01));
        let scaling = AxisScaling::<f32>::from_steps_per_unit(case.scaling.steps_per_unit() as f32)
            .with_invert(case.scaling.invert);
        let config = case.config;
        let v_peak = peak_speed(&pieces, to_f64(scaling.signed_steps_per_unit()));
        st.cases += 1;
        let epoch = rng.next_u64() >> 32;
        let (res, events) = run_batch(&pieces, &scaling, &config, &mut rng, epoch);
        let summary = match res {
            Err(e) => {
                check_error_consistency(e, v_peak * 1.001, &config, "f32");
                st.rate_errors += 1;
                continue;
            }
            Ok(sm) => sm,
        };
        st.cancelled += summary.cancelled_pairs;
        let opts = VerifyOptions::for_scalar::<f32>()
            .with_start_steps(summary.start_steps)
            .with_epoch_tick(epoch);
        st.ok += 1;
        st.steps += events.len();
        let rep = match verify_steps(&pieces, &scaling, &config, &events, &opts) {
            Ok(r) => r,
            Err(e) => {
                // The same motion (widened exactly) through the f64 generator, for comparison.
                let p64: Vec<Piece<f64>> = pieces
                    .iter()
                    .map(|p| Piece {
                        t0_s: f64::from(p.t0_s),
                        duration_s: f64::from(p.duration_s),
                        c: p.c.map(f64::from),
                    })
                    .collect();
                let sc64 =
                    AxisScaling::<f64>::from_steps_per_unit(f64::from(scaling.steps_per_unit()))
                        .with_invert(scaling.invert);
                let (r64, e64) = run_batch(&p64, &sc64, &config, &mut Rng::new(1), epoch);
                std::eprintln!("f64 on the same motion: {r64:?}");
                for i in 0..events.len().max(e64.len()) {
                    std::eprintln!("{i}: f32 {:?} f64 {:?}", events.get(i), e64.get(i));
                }
                panic!("f32 case {case_i}: {e:?}\n{pieces:?}\n{scaling:?}\n{config:?}");
            }
        };
        st.reversals += rep.reversals;
        if !events.is_empty() {
            st.min_early = st.min_early.min(rep.min_early_ticks);
            st.max_early = st.max_early.max(rep.max_early_ticks);
        }
        st.max_err_steps = st.max_err_steps.max(rep.max_position_error_steps);
        st.max_excess = st.max_excess.max(rep.max_excess_tick_motions);
        if summary.cancelled_pairs == 0 {
            st.max_excess_no_cancel = st.max_excess_no_cancel.max(rep.max_excess_tick_motions);
        }
    }
    st
}

/// Drives a [`StepEmitter`] tick by tick and compares its rising edges with `events`;
/// checks pulse width and direction set-up on the lines.
fn poll_matches_batch<T: Real>(
    pieces: &[Piece<T>],
    scaling: &AxisScaling<T>,
    config: &StepperConfig,
    events: &[StepEvent],
) {
    let (Some(first), Some(last)) = (events.first(), events.last()) else {
        return;
    };
    if last.tick - first.tick > 50_000 {
        return;
    }
    let g = StepGenerator::from_pieces(pieces, scaling, config).expect("valid");
    let mut em = StepEmitter::new(g, config);
    let mut edges = Vec::new();
    let mut prev = em.lines();
    let (mut rise, mut dir_change) = (0u64, 0u64);
    let start = first
        .tick
        .saturating_sub(u64::from(config.dir_setup_ticks) + 2);
    let mut now = start;
    while now <= last.tick + u64::from(config.pulse_ticks) + 2 {
        let l = em.poll(now);
        if l.dir != prev.dir {
            // The direction changes with (or after) the falling edge, never while high.
            assert!(!l.step, "direction changed during a pulse at {now}");
            dir_change = now;
        }
        if l.step && !prev.step {
            assert!(now >= dir_change + u64::from(config.dir_setup_ticks) || dir_change == 0);
            edges.push(StepEvent {
                tick: now,
                dir: l.dir,
            });
            rise = now;
        }
        if !l.step && prev.step {
            assert_eq!(now - rise, u64::from(config.pulse_ticks), "pulse width");
        }
        prev = l;
        now += 1;
    }
    assert_eq!(em.max_late_ticks(), 0);
    assert!(em.error().is_none());
    assert_eq!(edges.as_slice(), events, "poll edges vs batch events");
}

#[test]
fn property_trapezoids_f64() {
    let st = property_f64(
        0x9e37_79b9_7f4a_7c15,
        cases() / 2,
        &[Kind::Trapezoid, Kind::Trapezoid, Kind::Wiggle],
    );
    std::println!("trapezoids f64: {st:?}");
    assert!(st.ok > st.cases / 2 && st.rate_errors > 0);
    assert!(st.min_early >= -1.0 / 16384.0 && st.max_early <= 1.0 + 1.0 / 16384.0);
}

#[test]
fn property_cubics_f64() {
    let st = property_f64(
        0xd1b5_4a32_d192_ed03,
        cases() / 2,
        &[Kind::Cubic, Kind::Cubic, Kind::Wiggle],
    );
    std::println!("cubics f64: {st:?}");
    assert!(st.ok > st.cases / 2 && st.rate_errors > 0 && st.cancelled > 0 && st.reversals > 0);
    assert!(st.min_early >= -1.0 / 16384.0 && st.max_early <= 1.0 + 1.0 / 16384.0);
}

#[test]
fn property_trapezoids_f32() {
    let st = property_f32(
        0x2545_f491_4f6c_dd1d,
        cases() / 8,
        &[Kind::Trapezoid, Kind::Trapezoid, Kind::Wiggle],
    );
    std::println!("trapezoids f32: {st:?}");
    assert!(st.ok > st.cases / 2);
}

#[test]
fn property_cubics_f32() {
    let st = property_f32(
        0x6a09_e667_f3bc_c909,
        cases() / 8,
        &[Kind::Cubic, Kind::Cubic, Kind::Wiggle],
    );
    std::println!("cubics f32: {st:?}");
    assert!(st.ok > st.cases / 2);
}

// ---------------------------------------------------------------------------------------
// Hand cases.

fn trapezoid<T: Real>(v: f64, a: f64, len: f64) -> AxisTrajectory<T, 4> {
    let ta = v / a;
    let tc = (len - v * ta) / v;
    let mut traj = AxisTrajectory::new();
    let mut s = AxisState {
        pos: T::zero(),
        vel: T::zero(),
        acc: lit(a),
    };
    let mut t = T::zero();
    for (dur, acc) in [(ta, a), (tc, 0.0), (ta, -a)] {
        s.acc = lit(acc);
        let p = Piece::from_state(t, lit(dur), s, T::zero());
        traj.push(p).expect("fits");
        s = p.end();
        t = p.t1_s();
    }
    traj
}

fn belt<T: Real>() -> AxisScaling<T> {
    AxisScaling::linear(200, 16, T::one(), lit(0.04)) // 12.5 µm per step
}

fn all_steps<T: Real, const N: usize>(
    traj: &AxisTrajectory<T, N>,
    cfg: &StepperConfig,
) -> Vec<StepEvent> {
    let mut g = StepGenerator::new(traj, &belt(), cfg).expect("valid");
    let mut out = Vec::new();
    let mut buf = [StepEvent::default(); 256];
    while !g.is_done() {
        let n = g.fill_step_times(&mut buf).expect("feasible");
        out.extend_from_slice(&buf[..n]);
    }
    out
}

#[test]
fn constant_velocity_steps_are_the_floor_of_the_exact_times() {
    // 0.1 m/s for 10 ms at 80 000 steps/m: a crossing every 125 µs at (k + ½)·125 µs + t0.
    let mut traj = AxisTrajectory::<f64, 1>::new();
    let t0 = 0.123_456_789;
    traj.push(Piece {
        t0_s: t0,
        duration_s: 0.01,
        c: [0.0, 0.1, 0.0, 0.0],
    })
    .expect("fits");
    let ev = all_steps(&traj, &StepperConfig::default());
    assert_eq!(ev.len(), 80);
    for (k, e) in ev.iter().enumerate() {
        let t = t0 + (k as f64 + 0.5) * 125e-6;
        assert_eq!(e.tick, (t * 1e6).floor() as u64, "step {k}");
        assert!(e.dir);
    }
}

#[test]
fn one_metre_per_second_trapezoid_verifies_in_f64_and_f32() {
    let cfg = StepperConfig::default();
    let t64 = trapezoid::<f64>(1.0, 10.0, 0.3);
    let e64 = all_steps(&t64, &cfg);
    assert_eq!(e64.len(), 24_000);
    let rep = verify_steps(
        t64.pieces(),
        &belt(),
        &cfg,
        &e64,
        &VerifyOptions::for_scalar::<f64>(),
    )
    .expect("bound");
    assert!(
        rep.min_early_ticks >= 0.0 && rep.max_early_ticks < 1.0 + 1e-4,
        "{rep:?}"
    );
    assert!(rep.max_position_error_steps <= 0.5 + 0.08 + 1e-9, "{rep:?}"); // ½ + 1 µs · 80 000 steps/s
    let t32 = trapezoid::<f32>(1.0, 10.0, 0.3);
    let e32 = all_steps(&t32, &cfg);
    assert_eq!(e32.len(), 24_000);
    let rep32 = verify_steps(
        t32.pieces(),
        &belt(),
        &cfg,
        &e32,
        &VerifyOptions::for_scalar::<f32>(),
    )
    .expect("bound");
    std::println!("f64 {rep:?}\nf32 {rep32:?}");
    // f32 and f64 agree to a tick on most steps.
    let off = e64
        .iter()
        .zip(&e32)
        .filter(|(a, b)| a.tick.abs_diff(b.tick) > 1)
        .count();
    assert_eq!(off, 0);
}

#[test]
fn tangent_reversal_on_a_boundary_is_cancelled_not_an_error() {
    // Up to exactly 10.5 steps and back: the crossing up and the crossing down coincide.
    let s = 80_000.0;
    let peak = 10.5 / s;
    let a: f64 = 2.0; // m/s²
    let v0 = (2.0 * a * peak).sqrt();
    let mut traj = AxisTrajectory::<f64, 2>::new();
    let p = Piece::from_state(
        0.001,
        v0 / a,
        AxisState {
            pos: 0.0,
            vel: v0,
            acc: -a,
        },
        0.0,
    );
    traj.push(p).expect("fits");
    traj.push(Piece::from_state(p.t1_s(), v0 / a, p.end(), 0.0))
        .expect("fits");
    let cfg = StepperConfig::default();
    let sum = StepGenerator::check(&traj, &belt(), &cfg).expect("feasible");
    let ev = all_steps(&traj, &cfg);
    assert_eq!(sum.steps as usize, ev.len());
    assert_eq!(ev.iter().filter(|e| e.dir).count(), 10);
    assert_eq!(ev.iter().filter(|e| !e.dir).count(), 10);
    assert!(sum.cancelled_pairs <= 1);
    verify_steps(
        traj.pieces(),
        &belt(),
        &cfg,
        &ev,
        &VerifyOptions::for_scalar::<f64>(),
    )
    .expect("bound");
}

#[test]
fn too_fast_is_a_step_rate_error_up_front_and_in_batch() {
    // 3 m/s at 80 000 steps/m = 240 kHz > 200 kHz.
    let traj = trapezoid::<f64>(3.0, 100.0, 0.2);
    let cfg = StepperConfig::default();
    let e = StepGenerator::check(&traj, &belt(), &cfg).expect_err("too fast");
    assert!(matches!(e, PulseError::StepRate(_)));
    let mut g = StepGenerator::new(&traj, &belt(), &cfg).expect("valid");
    let mut buf = [StepEvent::default(); 1000];
    let mut got = None;
    for _ in 0..100 {
        if let Err(e) = g.fill_step_times(&mut buf) {
            got = Some(e);
            break;
        }
    }
    assert_eq!(got, Some(e));
    assert_eq!(g.fill_step_times(&mut buf), Err(e), "stays failed");
    // With a faster driver it is fine.
    let fast = cfg.with_max_step_rate_hz(250_000);
    StepGenerator::check(&traj, &belt(), &fast).expect("feasible");
}

#[test]
fn position_jump_is_an_error() {
    let mut traj = AxisTrajectory::<f64, 2>::new();
    traj.push(Piece {
        t0_s: 0.0,
        duration_s: 0.01,
        c: [0.0, 0.01, 0.0, 0.0],
    })
    .expect("fits");
    traj.push(Piece {
        t0_s: 0.01,
        duration_s: 0.01,
        c: [0.001, 0.01, 0.0, 0.0],
    })
    .expect("fits");
    assert!(matches!(
        StepGenerator::check(&traj, &belt(), &StepperConfig::default()),
        Err(PulseError::StepRate(_))
    ));
}

#[test]
fn invalid_inputs_are_named() {
    let cfg = StepperConfig::default();
    let mut traj = AxisTrajectory::<f64, 1>::new();
    traj.push(Piece {
        t0_s: -1.0,
        duration_s: 0.5,
        c: [0.0; 4],
    })
    .expect("fits");
    assert!(matches!(
        StepGenerator::new(&traj, &belt(), &cfg),
        Err(PulseError::InvalidTrajectory(_))
    ));
    let empty = AxisTrajectory::<f64, 1>::new();
    let sum = StepGenerator::check(&empty, &belt(), &cfg).expect("nothing to do");
    assert_eq!(sum.steps, 0);
    assert!(matches!(
        StepGenerator::new(&empty, &belt(), &cfg.with_pulse_ticks(0)),
        Err(PulseError::OutOfRange(_))
    ));
    let mut bad = belt::<f64>();
    bad.gear_ratio = 0.0;
    assert!(matches!(
        StepGenerator::new(&empty, &bad, &cfg),
        Err(PulseError::OutOfRange(_))
    ));
}

#[test]
fn buffer_size_does_not_change_the_steps() {
    let traj = trapezoid::<f64>(0.5, 20.0, 0.05);
    let cfg = StepperConfig::default();
    let whole = all_steps(&traj, &cfg);
    let mut rng = Rng::new(7);
    let (res, parts) = run_batch(traj.pieces(), &belt(), &cfg, &mut rng, 0);
    res.expect("feasible");
    assert_eq!(whole, parts);
}

#[test]
fn poll_matches_batch_on_a_reversing_cubic() {
    // Out and back with a reversal inside a cubic piece.
    let mut traj = AxisTrajectory::<f64, 2>::new();
    let p = Piece::from_state(
        0.0005,
        0.004,
        AxisState {
            pos: 0.0,
            vel: 0.2,
            acc: -50.0,
        },
        -2000.0,
    );
    traj.push(p).expect("fits");
    traj.push(Piece::from_state(p.t1_s(), 0.003, p.end(), 30_000.0))
        .expect("fits");
    let cfg = StepperConfig::default();
    let ev = all_steps(&traj, &cfg);
    assert!(ev.iter().any(|e| e.dir) && ev.iter().any(|e| !e.dir));
    verify_steps(
        traj.pieces(),
        &belt(),
        &cfg,
        &ev,
        &VerifyOptions::for_scalar::<f64>(),
    )
    .expect("bound");
    poll_matches_batch(traj.pieces(), &belt(), &cfg, &ev);
    let t32: Vec<Piece<f32>> = to_f32(traj.pieces(), 0.0005);
    let g = StepGenerator::from_pieces(&t32, &belt(), &cfg).expect("valid");
    let mut em = StepEmitter::new(g, &cfg);
    let mut rises = 0;
    let mut prev = false;
    for now in 0..10_000 {
        let l = em.poll(now);
        rises += usize::from(l.step && !prev);
        prev = l.step;
    }
    assert!(em.is_done() && rises == ev.len(), "{rises} vs {}", ev.len());
}

#[test]
fn verifier_rejects_late_early_missing_and_crowded_steps() {
    let traj = trapezoid::<f64>(0.5, 20.0, 0.02);
    let cfg = StepperConfig::default();
    let ev = all_steps(&traj, &cfg);
    let opts = VerifyOptions::for_scalar::<f64>();
    let v = |e: &[StepEvent]| verify_steps(traj.pieces(), &belt(), &cfg, e, &opts);
    v(&ev).expect("the generator's output passes");
    let mut late = ev.clone();
    late[100].tick += 2;
    assert!(matches!(v(&late), Err(PulseError::Verify(_))));
    let mut early = ev.clone();
    early[100].tick -= 2;
    assert!(matches!(v(&early), Err(PulseError::Verify(_))));
    let mut missing = ev.clone();
    missing.remove(100);
    assert!(matches!(v(&missing), Err(PulseError::Verify(_))));
    let mut crowded = ev.clone();
    crowded[1].tick = crowded[0].tick + 1;
    assert!(matches!(v(&crowded), Err(PulseError::Verify(_))));
}
