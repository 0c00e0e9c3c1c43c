//! A `check_line`-style verifier: re-simulates an emitted step sequence against the planned
//! motion and checks the stated bound.
//!
//! Independent of the generator's algorithm: it evaluates the plan in `f64` (the pieces'
//! coefficients widened exactly), locates each step's crossing by bisection, and bounds the
//! plan between steps by its exact extrema (velocity zeros). Usable in debug builds, tests
//! and tools; `O(steps · log pieces)`, no allocation.

use super::config::StepperConfig;
use super::error::PulseError;
use super::event::StepEvent;
use super::scaling::AxisScaling;
use super::step_times::epsilon;
use crate::math::{Real, to_f64};
use crate::motion::Piece;

/// Tolerances of [`verify_steps`] for the floating-point error of the generator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VerifyOptions {
    /// Allowed lateness of a step and allowed excess earliness beyond one tick, ticks.
    pub time_tol_ticks: f64,
    /// Allowed position error beyond the bound, steps.
    pub position_tol_steps: f64,
    /// The motor count before the first step; `None`: `round(s·p(t_start))` with ties up.
    /// (Set it to the generator's [`StepSummary::start_steps`](super::StepSummary) when the
    /// start lies on a half step to within the generator's resolution, as can happen in
    /// `f32`.)
    pub start_steps: Option<i64>,
    /// The tick of trajectory time 0 (as given to
    /// [`StepGenerator::with_epoch_tick`](super::StepGenerator::with_epoch_tick)).
    pub epoch_tick: u64,
}

impl VerifyOptions {
    /// Tolerances for a generator running on `T`: `f64`: 2⁻¹⁴ tick and 10⁻⁹ step (the
    /// generator's floor guard is 2⁻¹⁶ tick); `f32`: 1 tick and 2⁻⁸ step (the resolution
    /// of `f32` positions and times, see `docs/pulses.md`).
    pub fn for_scalar<T: Real>() -> Self {
        if to_f64(epsilon::<T>()) <= f64::EPSILON {
            Self {
                time_tol_ticks: 1.0 / 16384.0,
                position_tol_steps: 1e-9,
                start_steps: None,
                epoch_tick: 0,
            }
        } else {
            Self {
                time_tol_ticks: 1.0,
                position_tol_steps: 1.0 / 256.0,
                start_steps: None,
                epoch_tick: 0,
            }
        }
    }

    /// The same options with another time tolerance.
    #[must_use]
    pub fn with_time_tol_ticks(mut self, ticks: f64) -> Self {
        self.time_tol_ticks = ticks;
        self
    }

    /// The same options with a given start count.
    #[must_use]
    pub fn with_start_steps(mut self, steps: i64) -> Self {
        self.start_steps = Some(steps);
        self
    }

    /// The same options with another epoch tick.
    #[must_use]
    pub fn with_epoch_tick(mut self, epoch: u64) -> Self {
        self.epoch_tick = epoch;
        self
    }

    /// The same options with another position tolerance.
    #[must_use]
    pub fn with_position_tol_steps(mut self, steps: f64) -> Self {
        self.position_tol_steps = steps;
        self
    }
}

/// What [`verify_steps`] measured.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct VerifyReport {
    /// Steps checked.
    pub steps: usize,
    /// Steps whose direction differs from the previous one.
    pub reversals: usize,
    /// Smallest `(exact crossing − emitted tick)`, ticks (≥ 0: never late).
    pub min_early_ticks: f64,
    /// Largest `(exact crossing − emitted tick)`, ticks (≤ 1 + guard).
    pub max_early_ticks: f64,
    /// Largest `|emitted count − s·p(t)|` over the whole trajectory, steps.
    pub max_position_error_steps: f64,
    /// Largest `(|emitted count − s·p(t)| − ½) / (s·v·tick)`, the excess over half a step in
    /// units of one tick's worth of motion at the local peak speed `v` (≤ 1 outside
    /// cancelled reversals).
    pub max_excess_tick_motions: f64,
}

/// Bisection iterations for a crossing inside a window of about one tick (2⁻⁶⁰ of it).
const BISECT_ITERS: u32 = 60;

/// The plan in `f64` motor steps.
struct Plan<'a, T: Real> {
    pieces: &'a [Piece<T>],
    s: f64,
    t_start: f64,
    t_end: f64,
}

#[derive(Clone, Copy, Debug)]
struct Extrema {
    min: f64,
    t_min: f64,
    max: f64,
    t_max: f64,
    vmax: f64,
}

impl<T: Real> Plan<'_, T> {
    fn coeffs(&self, i: usize) -> Option<(f64, f64, [f64; 4])> {
        let p = self.pieces.get(i)?;
        let c = p.c.map(|c| self.s * to_f64(c));
        Some((to_f64(p.t0_s), to_f64(p.duration_s), c))
    }

    /// The piece holding `t` (the last one starting at or before it).
    fn index(&self, t: f64) -> usize {
        let (mut lo, mut hi) = (0usize, self.pieces.len());
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            match self.pieces.get(mid) {
                Some(p) if to_f64(p.t0_s) <= t => lo = mid,
                _ => hi = mid,
            }
        }
        lo
    }

    /// `t` limited to `[t_start, t_end]` (no panic on NaN, unlike `f64::clamp`).
    fn clamp(&self, t: f64) -> f64 {
        t.max(self.t_start).min(self.t_end)
    }

    /// Position (steps) at `t`, held constant outside `[t_start, t_end]`.
    fn x(&self, t: f64) -> f64 {
        let t = self.clamp(t);
        match self.coeffs(self.index(t)) {
            Some((t0, _, c)) => poly(&c, t - t0),
            None => 0.0,
        }
    }

    /// Extrema of the position and the peak |velocity| over `[t0, t1]`.
    fn extrema(&self, t0: f64, t1: f64) -> Extrema {
        let (a, b) = (self.clamp(t0), self.clamp(t1));
        let xa = self.x(a);
        let mut e = Extrema {
            min: xa,
            t_min: a,
            max: xa,
            t_max: a,
            vmax: 0.0,
        };
        let mut i = self.index(a);
        // Bounded by the number of pieces.
        while let Some((p0, dur, c)) = self.coeffs(i) {
            if p0 > b {
                break;
            }
            let (lo, hi) = ((a - p0).max(0.0), (b - p0).min(dur));
            if lo <= hi {
                let visit = |tau: f64, e: &mut Extrema| {
                    if tau < lo || tau > hi {
                        return;
                    }
                    let x = poly(&c, tau);
                    let v = (c[1] + tau * (2.0 * c[2] + tau * 3.0 * c[3])).abs();
                    if x < e.min {
                        (e.min, e.t_min) = (x, p0 + tau);
                    }
                    if x > e.max {
                        (e.max, e.t_max) = (x, p0 + tau);
                    }
                    e.vmax = e.vmax.max(v);
                };
                visit(lo, &mut e);
                visit(hi, &mut e);
                let (q2, q1, q0) = (3.0 * c[3], 2.0 * c[2], c[1]);
                for r in quadratic_roots(q2, q1, q0).into_iter().flatten() {
                    visit(r, &mut e);
                }
                if c[3] != 0.0 {
                    visit(-c[2] / (3.0 * c[3]), &mut e);
                }
            }
            i += 1;
        }
        e
    }
}

fn poly(c: &[f64; 4], tau: f64) -> f64 {
    c[0] + tau * (c[1] + tau * (c[2] + tau * c[3]))
}

/// Real roots of `a τ² + b τ + c` (stable form).
fn quadratic_roots(a: f64, b: f64, c: f64) -> [Option<f64>; 2] {
    if a == 0.0 {
        return [if b != 0.0 { Some(-c / b) } else { None }, None];
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return [None, None];
    }
    let r = <f64 as nalgebra::ComplexField>::sqrt(disc);
    let q = -0.5 * (b + if b >= 0.0 { r } else { -r });
    if q == 0.0 {
        return [Some(0.0), None];
    }
    [Some(q / a), Some(c / q)]
}

/// Re-simulates `events` (the complete output of a generator over `pieces`, from its
/// start) and checks, with `opts`' floating-point tolerances:
///
/// 1. spacing: consecutive steps at least [`StepperConfig::step_interval_ticks`] apart, or
///    [`StepperConfig::reversal_ticks`] across a direction change;
/// 2. timing: each step's exact crossing of its half-step boundary lies in
///    `[tick, tick + 1]` ticks (never late, at most one tick early), to `time_tol_ticks`
///    — the crossing is located by bisection and reported in [`VerifyReport`];
/// 3. position: between steps, `|emitted count − s·p(t)| ≤ ½ + s·v·tick·max(1 + tol, W/2)`
///    (`v` the local peak speed, `W` the reversal window in ticks — the `W/2` only matters
///    inside cancelled reversal pairs), and the final count is `round(s·p(t_end))`.
///
/// Returns the first violation as [`PulseError::Verify`].
pub fn verify_steps<T: Real>(
    pieces: &[Piece<T>],
    scaling: &AxisScaling<T>,
    config: &StepperConfig,
    events: &[StepEvent],
    opts: &VerifyOptions,
) -> Result<VerifyReport, PulseError> {
    scaling.validate()?;
    config.validate()?;
    let (Some(first), Some(last)) = (pieces.first(), pieces.last()) else {
        return if events.is_empty() {
            Ok(VerifyReport::default())
        } else {
            Err(PulseError::Verify("steps without a trajectory"))
        };
    };
    let plan = Plan {
        pieces,
        s: to_f64(scaling.signed_steps_per_unit()),
        t_start: to_f64(first.t0_s),
        t_end: to_f64(last.t0_s) + to_f64(last.duration_s),
    };
    let hz = f64::from(config.tick_hz);
    let tick = 1.0 / hz;
    let (interval, reversal) = (config.step_interval_ticks(), config.reversal_ticks());
    let (ttol, ptol) = (opts.time_tol_ticks, opts.position_tol_steps);
    // A step may lead its crossing by up to 1 + ttol ticks; inside a cancelled pair the
    // excursion is at most W/2 ticks' worth.
    let window_factor = (reversal as f64 / 2.0).max(1.0 + ttol);

    let mut report = VerifyReport {
        steps: events.len(),
        min_early_ticks: f64::INFINITY,
        max_early_ticks: f64::NEG_INFINITY,
        ..VerifyReport::default()
    };
    // The start count, round(s·c0) with ties up (x = n + ½ → n + 1), from the exact
    // product s·c0 = hi + lo.
    let c0 = to_f64(first.c[0]);
    let hi = plan.s * c0;
    let lo = <f64 as nalgebra::ComplexField>::mul_add(plan.s, c0, -hi);
    let r = <f64 as nalgebra::ComplexField>::round(hi);
    let frac = (hi - r) + lo;
    let rounded = r + if frac >= 0.5 {
        1.0
    } else if frac < -0.5 {
        -1.0
    } else {
        0.0
    };
    let mut n = match opts.start_steps {
        Some(k) => {
            let k = k as f64;
            if (hi - k + lo).abs() > 0.5 + ptol {
                return Err(PulseError::Verify(
                    "start count is not the rounded start position",
                ));
            }
            k
        }
        None => rounded,
    };
    let mut t_prev = plan.t_start;
    let mut prev: Option<StepEvent> = None;

    // The envelope of the interval [ta, tb] at constant emitted count `n`.
    let envelope =
        |report: &mut VerifyReport, n: f64, ta: f64, tb: f64| -> Result<(), PulseError> {
            let e = plan.extrema(ta, tb);
            let lag = plan.extrema(ta, tb + tick).vmax * tick * window_factor;
            let err = (e.max - n).max(n - e.min);
            report.max_position_error_steps = report.max_position_error_steps.max(err);
            if err > 0.5 {
                let unit = (plan.extrema(ta, tb + tick).vmax * tick).max(f64::MIN_POSITIVE);
                report.max_excess_tick_motions =
                    report.max_excess_tick_motions.max((err - 0.5) / unit);
            }
            if err > 0.5 + lag + ptol {
                return Err(PulseError::Verify(
                    "emitted position off the plan by more than the bound",
                ));
            }
            Ok(())
        };

    for ev in events {
        if let Some(p) = prev {
            let gap = ev
                .tick
                .checked_sub(p.tick)
                .ok_or(PulseError::Verify("steps out of order"))?;
            if p.dir == ev.dir {
                if gap < interval {
                    return Err(PulseError::Verify(
                        "steps closer than the minimum step interval",
                    ));
                }
            } else {
                if gap < reversal {
                    return Err(PulseError::Verify(
                        "reversal sooner than pulse + direction set-up",
                    ));
                }
                report.reversals += 1;
            }
        }
        let t_ev = ev.tick.wrapping_sub(opts.epoch_tick) as i64 as f64 * tick;
        envelope(&mut report, n, t_prev, t_ev)?;

        // The crossing of the boundary between n and n ± 1 inside the step's window.
        let d = if ev.dir { 1.0 } else { -1.0 };
        let boundary = n + 0.5 * d;
        let g = |t: f64| d * (plan.x(t) - boundary);
        let (w0, w1) = (t_ev - ttol * tick, t_ev + (1.0 + ttol) * tick);
        let lo = plan.extrema(w0, w1);
        let (g_a, t_a) = if d > 0.0 {
            (lo.min - boundary, lo.t_min)
        } else {
            (boundary - lo.max, lo.t_max)
        };
        if g_a > ptol {
            return Err(PulseError::Verify(
                "step late: the plan crossed its boundary before the step's tick",
            ));
        }
        let hi = plan.extrema(t_a, w1);
        let (g_b, t_b) = if d > 0.0 {
            (hi.max - boundary, hi.t_max)
        } else {
            (boundary - hi.min, hi.t_min)
        };
        if g_b < -ptol {
            return Err(PulseError::Verify(
                "step early: the plan does not cross its boundary within a tick",
            ));
        }
        // Bisection for g = 0 on [t_a, t_b] (g(t_a) ≤ 0 ≤ g(t_b) up to the tolerance).
        let (mut a, mut b) = (t_a, t_b);
        if g(a) < 0.0 && g(b) > 0.0 {
            for _ in 0..BISECT_ITERS {
                let m = 0.5 * (a + b);
                if g(m) < 0.0 {
                    a = m;
                } else {
                    b = m;
                }
            }
        } else if g(a) >= 0.0 {
            b = a;
        }
        let early = (0.5 * (a + b) - t_ev) * hz;
        report.min_early_ticks = report.min_early_ticks.min(early);
        report.max_early_ticks = report.max_early_ticks.max(early);

        n += d;
        t_prev = t_ev;
        prev = Some(*ev);
    }
    envelope(&mut report, n, t_prev, plan.t_end)?;
    let x_end = plan.x(plan.t_end);
    if (x_end - n).abs() > 0.5 + ptol {
        return Err(PulseError::Verify(
            "final count is not the rounded final position",
        ));
    }
    if events.is_empty() {
        report.min_early_ticks = 0.0;
        report.max_early_ticks = 0.0;
    }
    Ok(report)
}
