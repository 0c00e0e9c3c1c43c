//! Exact step times: when does the planned motion cross the next half-step boundary?
//!
//! A [`Piece`] `p(τ) = c0 + c1 τ + c2 τ² + c3 τ³` becomes, in motor steps relative to an
//! integer origin `N0 = round(s · c0)`, `u(τ) = a0 + a1 τ + a2 τ² + a3 τ³` with
//! `a0 = s·c0 − N0 ∈ [−½, ½]` (the product taken exactly with a fused multiply-add) and
//! `ai = s·ci`. The piece is split at its velocity zeros (reversals, at most two) and, for a
//! cubic, at its inflection, into *monotone* segments on which `u` is also convex or
//! concave. On a segment the crossing of boundary `b` (a half-integer in local steps) is:
//!
//! - `a2 = a3 = 0` (constant velocity): `τ = (b − a0) / a1`;
//! - `a3 = 0`, vertex `τv = −a1/(2a2)` near the piece (`|τv| ≤ 4·duration`):
//!   `τ = τv ± √((b − uv)/a2)` with `uv = u(τv)` — no division per step and no cancellation
//!   beyond `ε·|τv|`;
//! - `a3 = 0`, vertex far away (nearly constant velocity): the cancellation-free
//!   `τ = 2(b − a0) / (a1 + sign·√(a1² + 4 a2 (b − a0)))` (`q = −½(B + sign(B)√disc)` form);
//! - `a3 ≠ 0`: safeguarded Newton on the segment's bracket, started from the previous
//!   crossing (quadratic convergence: 1–3 iterations per step), bisection whenever Newton
//!   leaves the bracket, at most [`NEWTON_MAX_ITERS`] iterations.
//!
//! Every root is clamped to its segment, so step times never go backwards within a segment.

use super::error::PulseError;
use super::event::StepEvent;
use crate::math::{Real, lit, to_f64};
use crate::motion::Piece;

/// Iteration cap of the cubic root finder (bisection alone shrinks the bracket by 2⁻⁶⁴).
pub const NEWTON_MAX_ITERS: u32 = 64;

/// The vertex form is used when the vertex lies within this many piece durations of the
/// piece start (its rounding error is `ε · |τv|`).
const VERTEX_SPAN: f64 = 4.0;

/// `ε` of the scalar type (`f32::EPSILON` or `f64::EPSILON`).
#[inline]
pub(crate) fn epsilon<T: Real>() -> T {
    if lit::<T>(1.0 + f64::EPSILON) > T::one() {
        lit(f64::EPSILON)
    } else {
        lit(f64::from(f32::EPSILON))
    }
}

/// One piece in motor steps relative to its integer origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct LocalPiece<T: Real> {
    /// `u(τ) = a[0] + a[1] τ + a[2] τ² + a[3] τ³`, steps relative to `origin`.
    pub a: [T; 4],
    /// The same coefficients in `f64` (exact products for `f32` input), for the per-segment
    /// constants of the closed forms.
    pub a64: [f64; 4],
    /// The integer step origin `N0`.
    pub origin: i64,
    /// Duration, s.
    pub dur: T,
}

impl<T: Real> Default for LocalPiece<T> {
    fn default() -> Self {
        Self {
            a: [T::zero(); 4],
            a64: [0.0; 4],
            origin: 0,
            dur: T::zero(),
        }
    }
}

impl<T: Real> LocalPiece<T> {
    /// Converts `piece` with `spu` signed steps per unit.
    pub fn new(piece: &Piece<T>, spu: T) -> Result<Self, PulseError> {
        let [c0, c1, c2, c3] = piece.c;
        let hi = spu * c0;
        // The exact rounding error of the product (fused multiply-add), so that a0 carries
        // the full precision of c0 even where s·c0 is large.
        let lo = spu.mul_add(c0, -hi);
        let limit = lit::<T>(0.25) / epsilon::<T>();
        let fits = hi.abs() <= limit;
        if !fits || !lo.is_finite() {
            return Err(PulseError::InvalidTrajectory(
                "position in steps too large for the scalar type's resolution",
            ));
        }
        let n0 = hi.round();
        let origin = to_f64(n0) as i64;
        let a = [(hi - n0) + lo, spu * c1, spu * c2, spu * c3];
        if !a.iter().all(|x| x.is_finite()) {
            return Err(PulseError::NonFinite("piece coefficient in steps"));
        }
        let s64 = to_f64(spu);
        let a64 = [
            to_f64(hi - n0) + to_f64(lo),
            s64 * to_f64(c1),
            s64 * to_f64(c2),
            s64 * to_f64(c3),
        ];
        Ok(Self {
            a,
            a64,
            origin,
            dur: piece.duration_s,
        })
    }

    /// Position, local steps.
    #[inline]
    pub fn pos(&self, tau: T) -> T {
        let [a0, a1, a2, a3] = self.a;
        a0 + tau * (a1 + tau * (a2 + tau * a3))
    }

    /// Position, velocity and acceleration, local steps, steps/s and steps/s².
    #[inline]
    pub fn pos_vel_acc(&self, tau: T) -> (T, T, T) {
        let [a0, a1, a2, a3] = self.a;
        let two = lit::<T>(2.0);
        let three = lit::<T>(3.0);
        let u = a0 + tau * (a1 + tau * (a2 + tau * a3));
        let du = a1 + tau * (two * a2 + tau * three * a3);
        let ddu = two * a2 + lit::<T>(6.0) * a3 * tau;
        (u, du, ddu)
    }

    /// The split points `0 = s[0] < … < s[n−1] = duration` (n ≤ 5): velocity zeros and, for
    /// a cubic, the inflection, inside the piece.
    pub fn splits(&self) -> ([T; 5], usize) {
        let [_, a1, a2, a3] = self.a;
        let zero = T::zero();
        let dur = self.dur;
        let mut inner = [zero; 3];
        let mut n_inner = 0usize;
        let mut push = |t: T| {
            if t > zero
                && t < dur
                && let Some(slot) = inner.get_mut(n_inner)
            {
                *slot = t;
                n_inner += 1;
            }
        };
        let two = lit::<T>(2.0);
        let three = lit::<T>(3.0);
        if a3 == zero {
            if a2 != zero {
                push(-a1 / (two * a2));
            }
        } else {
            // v(τ) = a1 + 2 a2 τ + 3 a3 τ²: roots q/(3 a3) and a1/q, q = −(a2 + sign(a2) √h).
            let h = a2 * a2 - three * a3 * a1;
            if h > zero {
                let r = h.sqrt();
                let q = -(a2 + if a2 >= zero { r } else { -r });
                if q != zero {
                    push(q / (three * a3));
                    push(a1 / q);
                }
            }
            push(-a2 / (three * a3));
        }
        // Sort the (at most three) inner points.
        let inner_sorted = inner.get_mut(..n_inner).unwrap_or(&mut []);
        inner_sorted
            .sort_unstable_by(|x, y| x.partial_cmp(y).unwrap_or(core::cmp::Ordering::Equal));
        let mut out = [zero; 5];
        let mut n = 1usize; // out[0] = 0
        for &t in inner_sorted.iter().chain(core::iter::once(&dur)) {
            let last = out.get(n - 1).copied().unwrap_or(zero);
            if t > last
                && let Some(slot) = out.get_mut(n)
            {
                *slot = t;
                n += 1;
            }
        }
        (out, n)
    }
}

/// Local time → timer tick for one piece: `tick = base + ⌊x − guard⌋` with the fractional
/// tick `x = frac + τ·hz`.
///
/// `base + frac` is the piece start in ticks (`frac ∈ [0, 1)`), computed once in `f64`;
/// `guard` (a small fraction of a tick) biases the floor so that rounding errors of the root
/// can never make a step late. The floor is the magic-number rounding
/// `bits(M + (x − guard − ½)) − bits(M)`, `M = 1.5·2⁵²` (`1.5·2²³` for `f32`):
/// round-to-nearest of `x − guard − ½`, exact for `|x| < 2⁵⁰` (`2²¹` in `f32`, hence the
/// `f32` piece limit of 2²¹ ticks); an exact tie may give one tick less (earlier, never
/// later). No float-to-integer conversion, so the batch loop stays short, and no `f64`
/// arithmetic per step for `f32`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub(crate) struct TickMap<T: Real> {
    pub base: u64,
    pub frac: T,
    pub hz: T,
    /// `frac` and `hz` in `f64` (exact).
    pub frac64: f64,
    pub hz64: f64,
    /// `guard + ½`, ticks.
    pub guard_half: T,
}

/// `1.5 · 2⁵²`: adding it rounds any `|t| < 2⁵¹` to an integer in the low mantissa bits.
const MAGIC: f64 = 6_755_399_441_055_744.0;
/// `1.5 · 2²³`, the same for `f32` (`|t| < 2²²`).
const MAGIC32: f32 = 12_582_912.0;

/// Longest piece, in ticks, for the scalar type (the exact range of [`TickMap`]'s floor).
pub(crate) fn max_piece_ticks<T: Real>() -> f64 {
    if is_f32::<T>() {
        2_097_152.0
    } else {
        2_147_483_648.0
    }
}

/// `true` when `T` is `f32` (folded at compile time).
#[inline(always)]
fn is_f32<T: Real>() -> bool {
    lit::<T>(1.0 + f64::EPSILON) <= T::one()
}

impl<T: Real> TickMap<T> {
    /// The piece starting at `start_ticks` (f64, ≥ 0), with a floor guard of `guard` ticks.
    pub fn new(start_ticks: f64, hz64: f64, guard: f64) -> Self {
        let base = start_ticks as u64;
        let frac64 = start_ticks - base as f64;
        Self {
            base,
            frac: lit(frac64),
            hz: lit(hz64),
            frac64,
            hz64,
            guard_half: lit(guard + 0.5),
        }
    }

    /// `⌊x − guard⌋` as a signed offset from `base`.
    #[inline(always)]
    pub fn offset(&self, x: T) -> i64 {
        let t = x - self.guard_half;
        if is_f32::<T>() {
            let t = nalgebra::try_convert::<T, f32>(t).unwrap_or(f32::NAN);
            i64::from(((MAGIC32 + t).to_bits() as i32).wrapping_sub(MAGIC32.to_bits() as i32))
        } else {
            ((MAGIC + to_f64(t)).to_bits() as i64).wrapping_sub(MAGIC.to_bits() as i64)
        }
    }

    /// The unbiased fractional tick of `tau` relative to `base`.
    #[inline(always)]
    pub fn exact(&self, tau: T) -> T {
        self.frac + tau * self.hz
    }

    /// The emitted tick of a fractional tick `x` (from [`TickMap::exact`]).
    #[inline(always)]
    pub fn tick_of_exact(&self, x: T) -> u64 {
        self.base.saturating_add_signed(self.offset(x))
    }
}

/// How the crossings of one monotone segment are computed, each giving the fractional tick
/// `x = frac + τ·hz` of the crossing of boundary `b` directly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Solver<T: Real> {
    /// Constant velocity: `τ = (b − a0)/a1`, i.e. `x = x0 + k·b`.
    Linear { x0: T, k: T },
    /// Constant acceleration near the vertex: `τ = tv ± √((b − uv)/a2)`, i.e.
    /// `x = x0 + k·√(b·inv + c)` (`x0 = frac + tv·hz`, `k = ±hz`, `inv = 1/a2`, `c = −uv/a2`).
    Vertex { x0: T, k: T, inv: T, c: T },
    /// Constant acceleration, vertex far away: `τ = 2e / (a1 + d √(a1² + 4 a2 e))`,
    /// `e = b − a0`.
    Stable {
        a0: T,
        a1: T,
        a1sq: T,
        four_a2: T,
        d: T,
        frac: T,
        two_hz: T,
    },
    /// Cubic: safeguarded Newton with tolerance `tol` (s).
    Cubic { tol: T },
}

/// A monotone segment `[ta, tb]` of a piece and the cursor over its crossings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Segment<T: Real> {
    pub ta: T,
    pub tb: T,
    /// Direction of motion: +1 or −1 (as `T`).
    pub d: T,
    /// `true` when moving up (motor count increasing).
    pub up: bool,
    pub solver: Solver<T>,
    /// Crossings left in this segment.
    pub remaining: u64,
    /// The next boundary, local steps (a half-integer).
    pub b: T,
    /// The solver sees `b − shift` (an integer shift, exact): the vertex form works
    /// relative to the integer nearest the vertex.
    shift: T,
    /// The fractional ticks of `ta` and `tb` (every crossing is clamped into them).
    xa: T,
    xb: T,
    /// The emitted tick offsets of `ta` and `tb`.
    off_a: i64,
    off_b: i64,
    /// The previous crossing (or `ta`) and the motion there (cubic solver state).
    prev: Cursor<T>,
}

/// Where the cubic solver stands: a time and the position, velocity and acceleration there.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
struct Cursor<T: Real> {
    tau: T,
    u: T,
    du: T,
    ddu: T,
}

impl<T: Real> Default for Segment<T> {
    fn default() -> Self {
        let z = T::zero();
        Self {
            ta: z,
            tb: z,
            d: T::one(),
            up: true,
            solver: Solver::Linear { x0: z, k: z },
            remaining: 0,
            b: z,
            shift: z,
            xa: z,
            xb: z,
            off_a: 0,
            off_b: 0,
            prev: Cursor::default(),
        }
    }
}

impl<T: Real> Segment<T> {
    /// The segment `[ta, tb]` of `lp` with the motor at local count `n_local`. The count is
    /// `round(u)`, ties broken in the direction of motion: moving up, the step to `n + 1`
    /// happens when `u` reaches `n + ½`; moving down, the step to `n − 1` when `u` reaches
    /// `n − ½`.
    pub fn new(lp: &LocalPiece<T>, ta: T, tb: T, n_local: i64, map: &TickMap<T>) -> Self {
        let half = lit::<T>(0.5);
        let (ua, dua, ddua) = lp.pos_vel_acc(ta);
        let ub = lp.pos(tb);
        let nl = lit::<T>(n_local as f64);
        let (xa, xb) = (map.exact(ta), map.exact(tb));
        let mut seg = Self {
            ta,
            tb,
            xa,
            xb,
            // Never before tick 0 (the floor guard may give base − 1 at a piece start).
            off_a: map.offset(xa).max(-(map.base.min(i64::MAX as u64) as i64)),
            off_b: map.offset(xb),
            prev: Cursor {
                tau: ta,
                u: ua,
                du: dua,
                ddu: ddua,
            },
            ..Self::default()
        };
        // The count at the segment end, by comparison with the exact half-integer
        // boundaries (`ub ± ½` itself may round across one).
        let steps = if ub > ua {
            seg.d = T::one();
            seg.up = true;
            seg.b = nl + half;
            let mut c = (ub + half).floor();
            if c - half > ub {
                c -= T::one();
            } else if c + half <= ub {
                c += T::one();
            }
            c - nl
        } else if ub < ua {
            seg.d = -T::one();
            seg.up = false;
            seg.b = nl - half;
            let mut c = (ub - half).ceil();
            if c + half < ub {
                c += T::one();
            } else if c - half >= ub {
                c -= T::one();
            }
            nl - c
        } else {
            T::zero()
        };
        let steps = to_f64(steps);
        seg.remaining = if steps >= 1.0 { steps as u64 } else { 0 };
        if seg.remaining > 0 {
            (seg.solver, seg.shift) = Self::pick_solver(lp, &seg, map);
        }
        seg
    }

    /// The solver of this segment and its boundary shift. The constants of the closed
    /// forms are computed in `f64` from the exact coefficients and rounded once, so that an
    /// `f32` generator loses nothing to them near a vertex (where a crossing time is most
    /// sensitive to position error).
    fn pick_solver(lp: &LocalPiece<T>, seg: &Self, map: &TickMap<T>) -> (Solver<T>, T) {
        let [a0, a1, a2, _] = lp.a;
        let [b0, b1, b2, b3] = lp.a64;
        let zero = T::zero();
        let two = lit::<T>(2.0);
        let (frac, hz) = (map.frac, map.hz);
        let (frac64, hz64) = (map.frac64, map.hz64);
        if b3 != 0.0 {
            let tick_s = T::one() / hz;
            let tol = (tick_s * lit(1.0 / 1_048_576.0))
                .max(lit::<T>(4.0) * epsilon::<T>() * seg.tb.abs());
            return (Solver::Cubic { tol }, zero);
        }
        if b2 == 0.0 {
            let k = hz64 / b1;
            return (
                Solver::Linear {
                    x0: lit(frac64 - k * b0),
                    k: lit(k),
                },
                zero,
            );
        }
        let tv = -b1 / (2.0 * b2);
        if tv.abs() <= VERTEX_SPAN * to_f64(lp.dur) {
            let uv = b0 - b1 * b1 / (4.0 * b2);
            let shift = <f64 as nalgebra::ComplexField>::round(uv);
            let inv = 1.0 / b2;
            let side = if to_f64(seg.ta + seg.tb) > 2.0 * tv {
                1.0
            } else {
                -1.0
            };
            let solver = Solver::Vertex {
                x0: lit(frac64 + tv * hz64),
                k: lit(side * hz64),
                inv: lit(inv),
                c: lit(-(uv - shift) * inv),
            };
            (solver, lit(shift))
        } else {
            let solver = Solver::Stable {
                a0,
                a1,
                a1sq: a1 * a1,
                four_a2: lit::<T>(4.0) * a2,
                d: seg.d,
                frac,
                two_hz: two * hz,
            };
            (solver, zero)
        }
    }

    /// The fractional tick of the crossing of the current boundary `b`, clamped to the
    /// segment; advances to the next boundary.
    #[inline]
    pub fn next_exact(&mut self, lp: &LocalPiece<T>, hz: T, frac: T) -> T {
        let b = self.b - self.shift;
        let x = match self.solver {
            Solver::Linear { x0, k } => linear(x0, k, b),
            Solver::Vertex { x0, k, inv, c } => vertex(x0, k, inv, c, b),
            Solver::Stable {
                a0,
                a1,
                a1sq,
                four_a2,
                d,
                frac,
                two_hz,
            } => stable(a0, a1, a1sq, four_a2, d, frac, two_hz, b),
            Solver::Cubic { tol } => frac + self.cubic(lp, self.b, tol) * hz,
        };
        let x = if x > self.xa { x } else { self.xa };
        let x = if x < self.xb { x } else { self.xb };
        self.b += self.d;
        self.remaining = self.remaining.saturating_sub(1);
        x
    }

    fn cubic(&mut self, lp: &LocalPiece<T>, b: T, tol: T) -> T {
        cubic_step(lp, &mut self.prev, b, self.d, self.tb, tol)
    }

    /// Fills `out` with the next `out.len()` crossings of this segment as step events in
    /// direction `self.up`, mapped through `map`. Returns the smallest tick distance between
    /// consecutive events, the first one measured from `prev_tick` (`i64::MAX` when `out`
    /// is empty). The caller keeps `out.len() ≤ remaining`.
    pub fn fill(
        &mut self,
        lp: &LocalPiece<T>,
        map: &TickMap<T>,
        out: &mut [StepEvent],
        prev_tick: u64,
    ) -> i64 {
        let run = Run {
            d: self.d,
            dir: self.up,
            b: self.b - self.shift,
            prev: prev_tick,
            off_a: self.off_a,
            off_b: self.off_b,
        };
        let (b, min_gap) = match self.solver {
            Solver::Linear { x0, k } => run.go(map, out, |b| linear(x0, k, b)),
            Solver::Vertex { x0, k, inv, c } => run.go(map, out, |b| vertex(x0, k, inv, c, b)),
            Solver::Stable {
                a0,
                a1,
                a1sq,
                four_a2,
                d,
                frac,
                two_hz,
            } => run.go(map, out, |b| {
                stable(a0, a1, a1sq, four_a2, d, frac, two_hz, b)
            }),
            Solver::Cubic { tol } => {
                let (d, tb, frac, hz) = (self.d, self.tb, map.frac, map.hz);
                let mut cur = self.prev;
                let r = run.go(map, out, |b| {
                    frac + cubic_step(lp, &mut cur, b, d, tb, tol) * hz
                });
                self.prev = cur;
                r
            }
        };
        self.b = b + self.shift;
        self.remaining = self.remaining.saturating_sub(out.len() as u64);
        min_gap
    }
}

/// The batch loop of [`Segment::fill`], monomorphised per solver so that the closed form
/// inlines into it.
struct Run<T: Real> {
    d: T,
    dir: bool,
    b: T,
    prev: u64,
    off_a: i64,
    off_b: i64,
}

impl<T: Real> Run<T> {
    #[inline(always)]
    fn go<F: FnMut(T) -> T>(self, map: &TickMap<T>, out: &mut [StepEvent], mut f: F) -> (T, i64) {
        let Self {
            d,
            dir,
            mut b,
            mut prev,
            off_a,
            off_b,
        } = self;
        let mut min_gap = i64::MAX;
        for ev in out.iter_mut() {
            // Clamped to the segment's ticks (rounding never moves a step out of it).
            let off = map.offset(f(b)).max(off_a).min(off_b);
            let tick = map.base.wrapping_add_signed(off); // off ≥ −base: no wrap
            min_gap = min_gap.min(tick.wrapping_sub(prev) as i64);
            prev = tick;
            *ev = StepEvent { tick, dir };
            b += d;
        }
        (b, min_gap)
    }
}

#[inline(always)]
fn linear<T: Real>(x0: T, k: T, b: T) -> T {
    x0 + k * b
}

#[inline(always)]
fn vertex<T: Real>(x0: T, k: T, inv: T, c: T, b: T) -> T {
    let q = b * inv + c;
    let q = if q > T::zero() { q } else { T::zero() };
    x0 + k * q.sqrt()
}

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn stable<T: Real>(a0: T, a1: T, a1sq: T, four_a2: T, d: T, frac: T, two_hz: T, b: T) -> T {
    let e = b - a0;
    let disc = a1sq + four_a2 * e;
    let disc = if disc > T::zero() { disc } else { T::zero() };
    frac + two_hz * e / (a1 + d * disc.sqrt())
}

/// The next crossing of a cubic segment: the root of `u(τ) = b` in `[cur.tau, hi]`, where
/// `d·(u − b)` increases (`d = ±1`) and is convex or concave. Starts from a second-order
/// prediction off the previous crossing (`Δ₁ = (b − u)/u'`, `Δ = Δ₁ (1 − u''Δ₁ / 2u')`),
/// or `√(2|b − u|/|u''|)` after a reversal (`u' = 0`), then safeguarded Newton: a step that
/// leaves the bracket is replaced by bisection, and iteration stops when Newton's own error
/// estimate `|u''/2u'|·step²` (or the step, or the bracket) is below `tol`. At most
/// [`NEWTON_MAX_ITERS`] evaluations. Moves `cur` to the root.
fn cubic_step<T: Real>(lp: &LocalPiece<T>, cur: &mut Cursor<T>, b: T, d: T, hi: T, tol: T) -> T {
    let zero = T::zero();
    let half = lit::<T>(0.5);
    let (mut lo, mut hi) = (cur.tau, hi);
    let e = b - cur.u;
    let d1 = e / cur.du;
    let mut x = cur.tau + d1 * (T::one() - half * cur.ddu * d1 / cur.du);
    if !(x > lo && x < hi) {
        x = cur.tau + (lit::<T>(2.0) * e.abs() / cur.ddu.abs()).sqrt();
    }
    if !(x > lo && x < hi) {
        x = lo + half * (hi - lo);
    }
    let mut at = *cur;
    for _ in 0..NEWTON_MAX_ITERS {
        let (u, du, ddu) = lp.pos_vel_acc(x);
        at = Cursor { tau: x, u, du, ddu };
        let f = u - b;
        let g = d * f;
        if g == zero {
            break;
        }
        if g < zero {
            lo = x;
        } else {
            hi = x;
        }
        let step = f / du;
        let nx = x - step;
        if nx > lo && nx < hi {
            let est = (half * ddu / du).abs() * step * step;
            if est <= tol || step.abs() <= tol {
                at.tau = nx;
                break;
            }
            x = nx;
        } else {
            let mid = lo + half * (hi - lo);
            if hi - lo <= tol || mid == x {
                at.tau = mid;
                break;
            }
            x = mid;
        }
    }
    // The root's position is b (to the tolerance); keep the last evaluated slopes.
    *cur = Cursor {
        tau: at.tau,
        u: b,
        du: at.du,
        ddu: at.ddu,
    };
    at.tau
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::AxisState;

    fn piece<T: Real>(pos: f64, vel: f64, acc: f64, jerk: f64, dur: f64) -> Piece<T> {
        let s = AxisState {
            pos: lit(pos),
            vel: lit(vel),
            acc: lit(acc),
        };
        Piece::from_state(T::zero(), lit(dur), s, lit(jerk))
    }

    #[test]
    fn origin_is_the_rounded_start_and_a0_is_exact() {
        let lp = LocalPiece::new(&piece::<f32>(0.123_456_7, 1.0, 0.0, 0.0, 1.0), 80_000.0)
            .expect("fits");
        let exact = f64::from(0.123_456_7f32) * 80_000.0;
        assert_eq!(lp.origin, exact.round() as i64);
        assert!((f64::from(lp.a[0]) - (exact - exact.round())).abs() < 1e-7);
    }

    #[test]
    fn splits_at_reversals_and_inflection() {
        // v = 1 − 4τ + 3τ² = (1 − τ)(1 − 3τ): zeros 1/3 and 1; inflection 2/3.
        let lp = LocalPiece::<f64> {
            a: [0.0, 1.0, -2.0, 1.0],
            a64: [0.0, 1.0, -2.0, 1.0],
            origin: 0,
            dur: 2.0,
        };
        let (s, n) = lp.splits();
        assert_eq!(n, 5);
        let want = [0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0, 2.0];
        for (a, b) in s.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{s:?}");
        }
        let lp = LocalPiece::<f64> {
            a: [0.0, 1.0, 0.0, 0.0],
            a64: [0.0, 1.0, 0.0, 0.0],
            origin: 0,
            dur: 2.0,
        };
        assert_eq!(lp.splits().1, 2);
    }

    #[test]
    fn closed_forms_hit_the_boundaries() {
        // Each solver's crossings satisfy u(τ) = b to rounding.
        for (a, dur) in [
            ([0.2, 100.0, 0.0, 0.0], 1.0),    // linear
            ([0.0, 0.0, 500.0, 0.0], 1.0),    // vertex at 0
            ([0.1, 300.0, -150.0, 0.0], 1.0), // vertex at the end
            ([-0.3, 200.0, 1e-3, 0.0], 1.0),  // vertex far away: stable form
            ([0.0, 10.0, 40.0, -30.0], 1.0),  // cubic
        ] {
            let lp = LocalPiece::<f64> {
                a,
                a64: a,
                origin: 0,
                dur,
            };
            let (s, n) = lp.splits();
            let mut count = 0i64;
            for w in s.get(..n).expect("n <= 5").windows(2) {
                let map = TickMap::<f64>::new(0.0, 1e6, 0.0);
                let mut seg = Segment::new(&lp, w[0], w[1], count, &map);
                while seg.remaining > 0 {
                    let b = seg.b;
                    let tau = seg.next_exact(&lp, map.hz, map.frac) / map.hz;
                    assert!(
                        (lp.pos(tau) - b).abs() < 1e-9,
                        "{a:?}: u({tau}) = {} ≠ {b}",
                        lp.pos(tau)
                    );
                    count += if seg.up { 1 } else { -1 };
                }
            }
            assert_eq!(count, lp.pos(dur).round() as i64, "{a:?}");
        }
    }
}
