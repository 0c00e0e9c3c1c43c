//! The step emitter: exact crossings → timer ticks, with the driver's timing enforced.
//!
//! One generator, two front ends (Klipper's split):
//! - batch: [`StepGenerator::fill_step_times`] fills a caller's buffer with
//!   [`StepEvent`]s and continues where it left off on the next call;
//! - per tick: [`StepEmitter::poll`] drives the step and direction lines from a timer ISR,
//!   pulling one event at a time from the same generator.
//!
//! The pipeline per crossing: exact crossing time (see [`super::step_times`]) → tick
//! `⌊t·f − guard⌋` (never late) → reversal filter (a step and the opposite step closer than
//! [`StepperConfig::reversal_ticks`] cancel out, as Klipper's step+dir+step filter does) →
//! spacing check against the previously emitted step ([`PulseError::StepRate`],
//! [`PulseError::DirectionSetup`]) → output.

use super::config::StepperConfig;
use super::error::PulseError;
use super::event::StepEvent;
use super::scaling::AxisScaling;
use super::step_times::{LocalPiece, Segment, TickMap, epsilon, max_piece_ticks};
use crate::math::{Real, lit, to_f64};
use crate::motion::{AxisTrajectory, Piece};

/// What a generator did, for [`StepGenerator::summary`] and [`StepGenerator::check`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct StepSummary {
    /// Emitted steps.
    pub steps: u64,
    /// Emitted steps whose direction differs from the previous one.
    pub reversals: u64,
    /// Step pairs cancelled by the reversal filter.
    pub cancelled_pairs: u64,
    /// Tick of the first emitted step.
    pub first_tick: Option<u64>,
    /// Tick of the last emitted step.
    pub last_tick: Option<u64>,
    /// Smallest tick distance between consecutive emitted steps.
    pub min_gap_ticks: Option<u64>,
    /// Motor count at the start (`round(s · p(t_start))`).
    pub start_steps: i64,
    /// Motor count after the emitted steps.
    pub end_steps: i64,
}

/// A crossing not yet emitted: the reversal filter may still cancel it.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Raw<T: Real> {
    tick: u64,
    base: u64,
    exact: T,
    dir: bool,
}

/// Guard of the tick floor, in ticks: `2⁻¹⁶ + 4ε(1 + duration·f)` (covers the rounding
/// error of the root and of `τ·f`).
fn guard<T: Real>(dur_ticks: f64) -> f64 {
    1.0 / 65536.0 + 4.0 * to_f64(epsilon::<T>()) * (1.0 + dur_ticks)
}

/// Largest trajectory end in ticks (`f64` keeps whole ticks exact below 2⁵²).
const MAX_END_TICKS: f64 = 4_503_599_627_370_496.0;

/// Step times of one stepper axis over a planned trajectory.
///
/// Convention: the motor count is the planned position in steps rounded to the nearest
/// integer, `n(t) = round(s · p(t))`, ties broken in the direction of motion; step `k`
/// happens when `s · p` crosses the half-step boundary `k ± ½`. The generator starts at
/// `round(s · p(t_start))` and ends at the last piece's end (it does not extrapolate).
///
/// **Bound** (`f64`; proved in `docs/pulses.md`, checked by [`super::verify_steps`]): every
/// emitted step lies in `[t − (1 + 2g) tick, t]` of its exact crossing time `t` — never
/// late, at most one tick early — with the floor guard `g = 2⁻¹⁶ + 4ε(1 + piece ticks)`
/// (≈ 1.5·10⁻⁵ tick); hence at every time the emitted count is `round(s·p(t'))` for some
/// `t' ∈ [t, t + (1 + 2g) tick)`, and `|n_emitted(t) − s·p(t)| ≤ ½ + s·v·(1 + 2g) tick`:
/// half a step plus one tick's worth of motion at the local peak speed `v`. The one
/// exception is a cancelled reversal pair (a step and the step back closer than
/// [`StepperConfig::reversal_ticks`] `= W` ticks, which the driver cannot take): inside it
/// the error is `½ + ε`, the excursion `ε ≤ s·v·W/2` ticks' worth (`≤ s·v·W/4` for a
/// constant-acceleration reversal). Consecutive emitted steps are at least
/// [`StepperConfig::step_interval_ticks`] apart, or `W` across a direction change; a motion
/// that needs more is an error ([`PulseError::StepRate`], [`PulseError::DirectionSetup`]),
/// never a dropped or moved step.
///
/// `f32`: the same algorithm; it emits the exact steps of a motion within
/// `η ≈ 4ε(1 + |local steps|)` steps of the plan (ε = 2⁻²³), so positions carry `+η` and
/// times `±η/v` more (see the docs; keep `f32` trajectory times small, see
/// [`Self::with_epoch_tick`]).
#[derive(Clone, Debug)]
pub struct StepGenerator<'a, T: Real> {
    pieces: &'a [Piece<T>],
    spu: T,
    hz64: f64,
    /// Tick of trajectory time 0.
    epoch: u64,
    interval: u64,
    reversal: u64,
    reversal_t: T,
    next_piece: usize,
    lp: LocalPiece<T>,
    map: TickMap<T>,
    splits: [T; 5],
    n_splits: usize,
    next_split: usize,
    seg: Segment<T>,
    /// Raw count (after every crossing so far, cancelled ones included).
    count: i64,
    pending: Option<Raw<T>>,
    last: Option<StepEvent>,
    summary: StepSummary,
    error: Option<PulseError>,
    done: bool,
}

impl<'a, T: Real> StepGenerator<'a, T> {
    /// A generator over `trajectory` (times in s from tick 0; the first piece must start at
    /// `t ≥ 0`). Validates the scaling, the configuration and the trajectory's range.
    pub fn new<const N: usize>(
        trajectory: &'a AxisTrajectory<T, N>,
        scaling: &AxisScaling<T>,
        config: &StepperConfig,
    ) -> Result<Self, PulseError> {
        Self::from_pieces(trajectory.pieces(), scaling, config)
    }

    /// A generator over contiguous pieces (as in an [`AxisTrajectory`]).
    pub fn from_pieces(
        pieces: &'a [Piece<T>],
        scaling: &AxisScaling<T>,
        config: &StepperConfig,
    ) -> Result<Self, PulseError> {
        scaling.validate()?;
        config.validate()?;
        let hz64 = f64::from(config.tick_hz);
        for p in pieces {
            let (t0, dur) = (to_f64(p.t0_s), to_f64(p.duration_s));
            if !(t0.is_finite() && dur.is_finite() && p.c.iter().all(|c| c.is_finite())) {
                return Err(PulseError::NonFinite("trajectory piece"));
            }
            if t0 < 0.0 || dur < 0.0 {
                return Err(PulseError::InvalidTrajectory(
                    "piece before time 0 or of negative duration",
                ));
            }
            if dur * hz64 >= max_piece_ticks::<T>() {
                return Err(PulseError::InvalidTrajectory(
                    "piece longer than 2^31 ticks (2^21 in f32)",
                ));
            }
            if (t0 + dur) * hz64 >= MAX_END_TICKS {
                return Err(PulseError::InvalidTrajectory(
                    "trajectory ends beyond 2^52 ticks",
                ));
            }
        }
        let reversal = config.reversal_ticks();
        let mut g = Self {
            pieces,
            spu: scaling.signed_steps_per_unit(),
            hz64,
            epoch: 0,
            interval: config.step_interval_ticks(),
            reversal,
            reversal_t: lit(reversal as f64),
            next_piece: 0,
            lp: LocalPiece::default(),
            map: TickMap::default(),
            splits: [T::zero(); 5],
            n_splits: 0,
            next_split: 0,
            seg: Segment::default(),
            count: 0,
            pending: None,
            last: None,
            summary: StepSummary::default(),
            error: None,
            done: false,
        };
        if let Some(first) = pieces.first() {
            let lp = LocalPiece::new(first, g.spu)?;
            // round(a0) with ties up, by comparison (a0 + ½ may round in f32).
            let half = lit::<T>(0.5);
            let k = if lp.a[0] >= half {
                1
            } else if lp.a[0] < -half {
                -1
            } else {
                0
            };
            let n0 = lp.origin + k;
            g.count = n0;
            g.summary.start_steps = n0;
            g.summary.end_steps = n0;
        }
        Ok(g)
    }

    /// The same generator with trajectory time 0 at tick `epoch` (default 0), so that an
    /// `f32` plan can keep its times small (recent origin) while the ticks are absolute.
    /// Call before the first [`Self::fill_step_times`].
    pub fn with_epoch_tick(mut self, epoch: u64) -> Result<Self, PulseError> {
        let end = self
            .pieces
            .last()
            .map_or(0.0, |p| to_f64(p.t0_s) + to_f64(p.duration_s));
        if epoch as f64 + end * self.hz64 >= MAX_END_TICKS {
            return Err(PulseError::InvalidTrajectory(
                "epoch + trajectory end beyond 2^52 ticks",
            ));
        }
        self.epoch = epoch;
        Ok(self)
    }

    /// Runs a generator over the whole trajectory without output and returns what it would
    /// emit, or the first error (the up-front validation of a trajectory against the axis).
    /// Costs one full generation (tens of ns per step on the host).
    pub fn check<const N: usize>(
        trajectory: &AxisTrajectory<T, N>,
        scaling: &AxisScaling<T>,
        config: &StepperConfig,
    ) -> Result<StepSummary, PulseError> {
        let mut g = StepGenerator::new(trajectory, scaling, config)?;
        let mut buf = [StepEvent::default(); 64];
        // Each call emits ≥ 1 step or finishes, so this is bounded by the step count.
        while !g.is_done() {
            g.fill_step_times(&mut buf)?;
        }
        Ok(g.summary())
    }

    /// `true` once every step has been emitted (or after an error).
    pub fn is_done(&self) -> bool {
        self.done || self.error.is_some()
    }

    /// The first error met, if any (the generator stops there).
    pub fn error(&self) -> Option<PulseError> {
        self.error
    }

    /// Counts and extremes of what was emitted so far.
    pub fn summary(&self) -> StepSummary {
        self.summary
    }

    /// The motor count after the steps emitted so far.
    pub fn position_steps(&self) -> i64 {
        self.summary.end_steps
    }

    /// Fills `buf` with the next step events, in time order, continuing where the previous
    /// call stopped. Returns how many were written: `buf.len()` unless the trajectory ends
    /// (then fewer, and [`Self::is_done`]); 0 once done.
    ///
    /// Each call loops at most once per written event, per cancelled crossing and per
    /// segment entered. After an error the generator stays failed and returns it again.
    pub fn fill_step_times(&mut self, buf: &mut [StepEvent]) -> Result<usize, PulseError> {
        if let Some(e) = self.error {
            return Err(e);
        }
        match self.fill_inner(buf) {
            Ok(n) => Ok(n),
            Err(e) => {
                self.error = Some(e);
                Err(e)
            }
        }
    }

    fn fill_inner(&mut self, buf: &mut [StepEvent]) -> Result<usize, PulseError> {
        let mut n = 0usize;
        while n < buf.len() && !self.done {
            if self.seg.remaining == 0 {
                if !self.next_segment()? {
                    if let Some(p) = self.pending.take() {
                        let ev = self.release(p)?;
                        if let Some(slot) = buf.get_mut(n) {
                            *slot = ev;
                            n += 1;
                        }
                    }
                    self.done = true;
                }
                continue;
            }
            // Fast path: the pending step goes the segment's way, so nothing can cancel it
            // or the segment's steps before its last one: emit them in one batch.
            if let Some(p) = self.pending
                && p.dir == self.seg.up
                && self.seg.remaining >= 2
                && buf.len() - n >= 2
            {
                let ev = self.release(p)?;
                self.pending = None;
                let (first, rest) = match buf.get_mut(n..).and_then(|s| s.split_first_mut()) {
                    Some(x) => x,
                    None => break,
                };
                *first = ev;
                n += 1;
                let q = (self.seg.remaining - 1).min(rest.len() as u64) as usize;
                let block = rest.get_mut(..q).unwrap_or(&mut []);
                let min_gap = self.seg.fill(&self.lp, &self.map, block, ev.tick);
                if min_gap < self.interval as i64 {
                    return Err(PulseError::StepRate(
                        "two steps closer than the minimum step interval",
                    ));
                }
                if let Some(&last) = block.last() {
                    self.note_block(q as u64, min_gap as u64, last);
                    self.count += if last.dir { q as i64 } else { -(q as i64) };
                }
                n += q;
                continue;
            }
            let r = self.raw_step();
            match self.pending {
                None => self.pending = Some(r),
                Some(p) => {
                    let gap = lit::<T>(r.base.wrapping_sub(p.base) as f64) + (r.exact - p.exact);
                    if p.dir != r.dir && gap < self.reversal_t {
                        // A step and the step back within the reversal window: cancel both.
                        self.pending = None;
                        self.summary.cancelled_pairs += 1;
                    } else {
                        let ev = self.release(p)?;
                        if let Some(slot) = buf.get_mut(n) {
                            *slot = ev;
                            n += 1;
                        }
                        self.pending = Some(r);
                    }
                }
            }
        }
        Ok(n)
    }

    /// The next crossing of the current segment (which has one).
    fn raw_step(&mut self) -> Raw<T> {
        let exact = self.seg.next_exact(&self.lp, self.map.hz, self.map.frac);
        let dir = self.seg.up;
        self.count += if dir { 1 } else { -1 };
        Raw {
            tick: self.map.tick_of_exact(exact),
            base: self.map.base,
            exact,
            dir,
        }
    }

    /// Emits a raw step after checking its distance to the previously emitted one.
    fn release(&mut self, p: Raw<T>) -> Result<StepEvent, PulseError> {
        let ev = StepEvent {
            tick: p.tick,
            dir: p.dir,
        };
        let mut gap = None;
        if let Some(l) = self.last {
            let g = p.tick.wrapping_sub(l.tick) as i64;
            if l.dir == p.dir {
                if g < self.interval as i64 {
                    return Err(PulseError::StepRate(
                        "two steps closer than the minimum step interval",
                    ));
                }
            } else {
                if g < self.reversal as i64 {
                    return Err(PulseError::DirectionSetup(
                        "reversal sooner than pulse + direction set-up",
                    ));
                }
                self.summary.reversals += 1;
            }
            gap = Some(g as u64);
        }
        self.note_block(1, gap.unwrap_or(u64::MAX), ev);
        Ok(ev)
    }

    /// Book-keeping for `k` emitted steps ending with `last`, the smallest gap `min_gap`.
    fn note_block(&mut self, k: u64, min_gap: u64, last: StepEvent) {
        let s = &mut self.summary;
        if s.first_tick.is_none() {
            s.first_tick = Some(last.tick);
        }
        s.steps += k;
        s.last_tick = Some(last.tick);
        if min_gap != u64::MAX {
            s.min_gap_ticks = Some(s.min_gap_ticks.map_or(min_gap, |m| m.min(min_gap)));
        }
        let k = k as i64;
        s.end_steps += if last.dir { k } else { -k };
        self.last = Some(last);
    }

    /// Enters the next segment with crossings; `false` at the end of the trajectory.
    /// Bounded: at most 4 segments per piece.
    fn next_segment(&mut self) -> Result<bool, PulseError> {
        for _ in 0..(5 * self.pieces.len() + 1) {
            if self.next_split < self.n_splits {
                let ta = self
                    .splits
                    .get(self.next_split - 1)
                    .copied()
                    .unwrap_or(T::zero());
                let tb = self.splits.get(self.next_split).copied().unwrap_or(ta);
                self.next_split += 1;
                let n_local = self.count - self.lp.origin;
                self.seg = Segment::new(&self.lp, ta, tb, n_local, &self.map);
                if self.seg.remaining > 0 {
                    return Ok(true);
                }
                continue;
            }
            let Some(piece) = self.pieces.get(self.next_piece) else {
                return Ok(false);
            };
            self.next_piece += 1;
            self.lp = LocalPiece::new(piece, self.spu)?;
            let start = to_f64(piece.t0_s) * self.hz64 + self.epoch as f64;
            let dur_ticks = to_f64(piece.duration_s) * self.hz64;
            self.map = TickMap::new(start, self.hz64, guard::<T>(dur_ticks));
            (self.splits, self.n_splits) = self.lp.splits();
            self.next_split = 1;
        }
        Ok(false)
    }
}

/// Line levels returned by [`StepEmitter::poll`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct StepDir {
    /// Step line: high during a pulse.
    pub step: bool,
    /// Direction line: `true` while stepping the motor count up.
    pub dir: bool,
}

/// The per-tick front end of a [`StepGenerator`], for a timer ISR: call [`Self::poll`] once
/// per tick and write the returned levels to the pins.
///
/// The step line rises at each event's tick and falls `pulse_ticks` later; the direction
/// line changes only while the step line is low, as soon as the previous pulse has ended,
/// and a step waits until it has been stable `dir_setup_ticks` (the generator's spacing
/// guarantees that this never delays a step when `poll` runs every tick).
#[derive(Clone, Debug)]
pub struct StepEmitter<'a, T: Real> {
    generator: StepGenerator<'a, T>,
    next: Option<StepEvent>,
    pulse_ticks: u64,
    dir_setup_ticks: u64,
    pulse_end: u64,
    /// Earliest tick of the next rising edge after the last direction change.
    dir_ready: u64,
    lines: StepDir,
    max_late_ticks: u64,
}

impl<'a, T: Real> StepEmitter<'a, T> {
    /// Wraps `generator` (fresh or partly consumed); the direction line starts at the
    /// first step's direction. `config` must be the generator's.
    pub fn new(mut generator: StepGenerator<'a, T>, config: &StepperConfig) -> Self {
        let next = Self::pull(&mut generator);
        let dir = next.is_some_and(|e| e.dir);
        Self {
            generator,
            next,
            pulse_ticks: u64::from(config.pulse_ticks),
            dir_setup_ticks: u64::from(config.dir_setup_ticks),
            pulse_end: 0,
            dir_ready: 0,
            lines: StepDir { step: false, dir },
            max_late_ticks: 0,
        }
    }

    fn pull(generator: &mut StepGenerator<'a, T>) -> Option<StepEvent> {
        let mut ev = StepEvent::default();
        match generator.fill_step_times(core::slice::from_mut(&mut ev)) {
            Ok(1) => Some(ev),
            _ => None,
        }
    }

    /// Advances to tick `now` (non-decreasing between calls) and returns the line levels.
    pub fn poll(&mut self, now: u64) -> StepDir {
        if self.lines.step && now >= self.pulse_end {
            self.lines.step = false;
        }
        if !self.lines.step
            && let Some(ev) = self.next
        {
            if ev.dir != self.lines.dir {
                self.lines.dir = ev.dir;
                self.dir_ready = now + self.dir_setup_ticks;
            }
            if now >= ev.tick && now >= self.dir_ready {
                self.lines.step = true;
                self.pulse_end = now + self.pulse_ticks;
                self.max_late_ticks = self.max_late_ticks.max(now - ev.tick);
                self.next = Self::pull(&mut self.generator);
            }
        }
        self.lines
    }

    /// The current line levels (as returned by the last [`Self::poll`]).
    pub fn lines(&self) -> StepDir {
        self.lines
    }

    /// The next step to be emitted.
    pub fn next_event(&self) -> Option<StepEvent> {
        self.next
    }

    /// `true` when every step has been emitted and the last pulse has ended.
    pub fn is_done(&self) -> bool {
        self.next.is_none() && !self.lines.step
    }

    /// The generator's error, if it stopped on one (the lines then stay idle).
    pub fn error(&self) -> Option<PulseError> {
        self.generator.error()
    }

    /// The largest delay of a rising edge behind its tick so far (0 when `poll` runs every
    /// tick).
    pub fn max_late_ticks(&self) -> u64 {
        self.max_late_ticks
    }

    /// The underlying generator (its summary and position).
    pub fn generator(&self) -> &StepGenerator<'a, T> {
        &self.generator
    }
}
