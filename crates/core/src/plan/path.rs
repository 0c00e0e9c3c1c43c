//! A planar paddle path made of line and circular-arc segments, and a piecewise speed
//! profile along it.
//!
//! The path lies in a plane Z = const of the robot frame M; positions are `(X_M, Y_M)` in
//! metres and headings are the tangent direction in radians, measured from +X_M toward +Y_M.
//! Capacities are fixed ([`PATH_CAPACITY`] segments, [`PROFILE_CAPACITY`] phases), so
//! nothing allocates and every loop is bounded by a capacity.

use crate::math::{Real, Vec2, lit};

/// The most segments a [`Path`] holds (Yang 2010's curved path has six).
pub const PATH_CAPACITY: usize = 6;

/// The most phases a [`SpeedProfile`] holds (approach, hit, two returns).
pub const PROFILE_CAPACITY: usize = 4;

/// The turning direction of an arc, seen from +Z.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Turn {
    /// Counter-clockwise: the heading is the radius angle + π/2.
    Ccw,
    /// Clockwise: the heading is the radius angle − π/2.
    Cw,
}

impl Turn {
    /// `+1` for [`Turn::Ccw`], `−1` for [`Turn::Cw`].
    pub fn sign<T: Real>(self) -> T {
        match self {
            Turn::Ccw => T::one(),
            Turn::Cw => -T::one(),
        }
    }

    /// The other direction (the mirror image x → −x).
    #[must_use]
    pub fn reversed(self) -> Self {
        match self {
            Turn::Ccw => Turn::Cw,
            Turn::Cw => Turn::Ccw,
        }
    }
}

/// The shape of one segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SegmentGeom<T: Real> {
    /// The straight line from `from` to `to`.
    Line {
        /// Start point, m.
        from: Vec2<T>,
        /// End point, m.
        to: Vec2<T>,
    },
    /// The arc of the circle (`centre`, `radius_m`) from the radius angle `start_rad` to
    /// `end_rad`, turning `turn`. The angles are not wrapped: `end_rad − start_rad` is the
    /// signed sweep (positive for [`Turn::Ccw`]).
    Arc {
        /// Centre of the circle, m.
        centre: Vec2<T>,
        /// Radius, m (> 0).
        radius_m: T,
        /// Angle of the start point seen from the centre, rad from +X.
        start_rad: T,
        /// Angle of the end point seen from the centre, rad from +X.
        end_rad: T,
        /// Turning direction.
        turn: Turn,
    },
}

/// A point on a path: position and tangent heading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathPoint<T: Real> {
    /// Position `(X_M, Y_M)`, m.
    pub position: Vec2<T>,
    /// Direction of travel, rad from +X_M toward +Y_M.
    pub heading_rad: T,
}

/// One named segment of a path with its length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment<T: Real> {
    /// The paper's name for the segment, e.g. `"P1-P2"`.
    pub name: &'static str,
    /// The shape.
    pub geom: SegmentGeom<T>,
    /// Arc length, m.
    pub length_m: T,
}

impl<T: Real> Segment<T> {
    /// The straight line `from` → `to`.
    pub fn line(name: &'static str, from: Vec2<T>, to: Vec2<T>) -> Self {
        Self {
            name,
            geom: SegmentGeom::Line { from, to },
            length_m: (to - from).norm(),
        }
    }

    /// The arc of circle (`centre`, `radius_m`) starting at the radius angle `start_rad` and
    /// sweeping `sweep_rad` (positive: counter-clockwise). `radius_m` must be ≥ 0.
    pub fn arc(
        name: &'static str,
        centre: Vec2<T>,
        radius_m: T,
        start_rad: T,
        sweep_rad: T,
    ) -> Self {
        let turn = if sweep_rad >= T::zero() {
            Turn::Ccw
        } else {
            Turn::Cw
        };
        Self {
            name,
            geom: SegmentGeom::Arc {
                centre,
                radius_m,
                start_rad,
                end_rad: start_rad + sweep_rad,
                turn,
            },
            length_m: radius_m * sweep_rad.abs(),
        }
    }

    /// The start point and the heading there.
    pub fn start(&self) -> PathPoint<T> {
        match self.geom {
            SegmentGeom::Line { from, to } => PathPoint {
                position: from,
                heading_rad: line_heading(from, to),
            },
            SegmentGeom::Arc {
                centre,
                radius_m,
                start_rad,
                turn,
                ..
            } => arc_point(centre, radius_m, start_rad, turn),
        }
    }

    /// The end point and the heading there.
    pub fn end(&self) -> PathPoint<T> {
        match self.geom {
            SegmentGeom::Line { from, to } => PathPoint {
                position: to,
                heading_rad: line_heading(from, to),
            },
            SegmentGeom::Arc {
                centre,
                radius_m,
                end_rad,
                turn,
                ..
            } => arc_point(centre, radius_m, end_rad, turn),
        }
    }

    /// The point at arc length `s_m` from the start (clamped to `[0, length_m]`; NaN → 0).
    pub fn at_length(&self, s_m: T) -> PathPoint<T> {
        if !is_positive(s_m) {
            return self.start();
        }
        if s_m >= self.length_m {
            return self.end();
        }
        match self.geom {
            SegmentGeom::Line { from, to } => {
                // 0 < s_m < length_m, so length_m > 0.
                let f = s_m / self.length_m;
                PathPoint {
                    position: from + (to - from) * f,
                    heading_rad: line_heading(from, to),
                }
            }
            SegmentGeom::Arc {
                centre,
                radius_m,
                start_rad,
                turn,
                ..
            } => {
                // 0 < s_m < length_m = radius_m·|sweep|, so radius_m > 0.
                let angle = start_rad + turn.sign::<T>() * s_m / radius_m;
                arc_point(centre, radius_m, angle, turn)
            }
        }
    }

    /// `true` when every number in the segment is finite.
    pub fn is_finite(&self) -> bool {
        let geom_ok = match self.geom {
            SegmentGeom::Line { from, to } => finite2(&from) && finite2(&to),
            SegmentGeom::Arc {
                centre,
                radius_m,
                start_rad,
                end_rad,
                ..
            } => {
                finite2(&centre)
                    && radius_m.is_finite()
                    && start_rad.is_finite()
                    && end_rad.is_finite()
            }
        };
        geom_ok && self.length_m.is_finite()
    }
}

/// Heading of the line `from` → `to` (0 for a zero-length line).
fn line_heading<T: Real>(from: Vec2<T>, to: Vec2<T>) -> T {
    let d = to - from;
    d.y.atan2(d.x)
}

/// The point of circle (`centre`, `r`) at radius angle `angle_rad` and the tangent heading
/// for travel direction `turn`.
fn arc_point<T: Real>(centre: Vec2<T>, r: T, angle_rad: T, turn: Turn) -> PathPoint<T> {
    let (s, c) = angle_rad.sin_cos();
    PathPoint {
        position: centre + Vec2::new(c, s) * r,
        heading_rad: angle_rad + turn.sign::<T>() * T::frac_pi_2(),
    }
}

/// `x > 0` (false for NaN).
fn is_positive<T: Real>(x: T) -> bool {
    x > T::zero()
}

/// `x >= 0` (false for NaN).
fn is_non_negative<T: Real>(x: T) -> bool {
    x >= T::zero()
}

fn finite2<T: Real>(v: &Vec2<T>) -> bool {
    v.x.is_finite() && v.y.is_finite()
}

/// Wraps an angle into `[−π, π)`.
pub fn wrap_angle<T: Real>(a_rad: T) -> T {
    let two_pi = T::two_pi();
    a_rad - two_pi * ((a_rad + T::pi()) / two_pi).floor()
}

/// A path of at most [`PATH_CAPACITY`] segments, traversed in order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Path<T: Real> {
    segs: [Segment<T>; PATH_CAPACITY],
    len: usize,
}

impl<T: Real> Default for Path<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real> Path<T> {
    /// The empty path.
    pub fn new() -> Self {
        let placeholder = Segment::line("", Vec2::zeros(), Vec2::zeros());
        Self {
            segs: [placeholder; PATH_CAPACITY],
            len: 0,
        }
    }

    /// Appends a segment; gives it back when the path is full.
    pub fn push(&mut self, seg: Segment<T>) -> Result<(), Segment<T>> {
        match self.segs.get_mut(self.len) {
            Some(slot) => {
                *slot = seg;
                self.len += 1;
                Ok(())
            }
            None => Err(seg),
        }
    }

    /// The segments in travel order.
    pub fn segments(&self) -> &[Segment<T>] {
        self.segs.get(..self.len).unwrap_or(&[])
    }

    /// The segment called `name`, if any.
    pub fn segment(&self, name: &str) -> Option<&Segment<T>> {
        self.segments().iter().find(|s| s.name == name)
    }

    /// Number of segments.
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` when the path has no segment.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Total arc length, m.
    pub fn length(&self) -> T {
        self.segments()
            .iter()
            .fold(T::zero(), |acc, s| acc + s.length_m)
    }

    /// The start of the first segment (`None` for the empty path).
    pub fn start(&self) -> Option<PathPoint<T>> {
        self.segments().first().map(Segment::start)
    }

    /// The end of the last segment (`None` for the empty path).
    pub fn end(&self) -> Option<PathPoint<T>> {
        self.segments().last().map(Segment::end)
    }

    /// The point at arc length `s_m` from the start, clamped to `[0, length()]` (NaN → 0).
    ///
    /// At a joint the later segment is used (segment i covers `[s_i, s_{i+1})`, the last
    /// one also its end). `None` only for the empty path.
    pub fn sample_at_length(&self, s_m: T) -> Option<PathPoint<T>> {
        let segs = self.segments();
        let last = segs.last()?;
        let mut rest = if s_m > T::zero() { s_m } else { T::zero() };
        for seg in segs {
            if rest < seg.length_m {
                return Some(seg.at_length(rest));
            }
            rest -= seg.length_m;
        }
        Some(last.end())
    }

    /// Samples the path traversed with `profile` at time `t_s` after the start: position,
    /// velocity and the arc length reached. Before 0 (or NaN) the start at rest; past
    /// `profile.duration_s()` the end of the path at rest. `None` only for the empty path.
    pub fn sample_at_time(&self, profile: &SpeedProfile<T>, t_s: T) -> Option<TimeSample<T>> {
        let (s_m, speed_mps) = profile.at_time(t_s);
        let p = self.sample_at_length(s_m)?;
        let (sin_h, cos_h) = p.heading_rad.sin_cos();
        Some(TimeSample {
            position: p.position,
            velocity: Vec2::new(cos_h, sin_h) * speed_mps,
            heading_rad: p.heading_rad,
            s_m,
        })
    }

    /// `true` when every number in every segment is finite.
    pub fn is_finite(&self) -> bool {
        self.segments().iter().all(Segment::is_finite)
    }
}

/// A path sampled by time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeSample<T: Real> {
    /// Position `(X_M, Y_M)`, m.
    pub position: Vec2<T>,
    /// Velocity, m/s (zero before the start and after the end).
    pub velocity: Vec2<T>,
    /// Heading of the path at `position`, rad.
    pub heading_rad: T,
    /// Arc length travelled, m.
    pub s_m: T,
}

/// One phase of a speed profile over `length_m` of path: the speed starts at `v0_mps`,
/// grows at `acc_mps2` (≥ 0) until `v_max_mps`, then stays there. Constant speed is
/// `acc_mps2 = 0`, `v_max_mps = v0_mps`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedPhase<T: Real> {
    /// Path length covered by the phase, m (≥ 0).
    pub length_m: T,
    /// Speed at the start of the phase, m/s (≥ 0).
    pub v0_mps: T,
    /// Acceleration until `v_max_mps` is reached, m/s² (≥ 0).
    pub acc_mps2: T,
    /// Cruise speed, m/s (≥ `v0_mps`).
    pub v_max_mps: T,
}

impl<T: Real> SpeedPhase<T> {
    /// Constant speed `v_mps` over `length_m`.
    pub fn constant(length_m: T, v_mps: T) -> Self {
        Self {
            length_m,
            v0_mps: v_mps,
            acc_mps2: T::zero(),
            v_max_mps: v_mps,
        }
    }

    /// From `v0_mps`, accelerate at `acc_mps2` up to `v_max_mps`, then cruise.
    pub fn accelerate(length_m: T, v0_mps: T, acc_mps2: T, v_max_mps: T) -> Self {
        Self {
            length_m,
            v0_mps,
            acc_mps2,
            v_max_mps,
        }
    }

    /// `true` when the phase is finite, non-negative and ends in finite time.
    pub fn is_valid(&self) -> bool {
        let z = T::zero();
        let finite = self.length_m.is_finite()
            && self.v0_mps.is_finite()
            && self.acc_mps2.is_finite()
            && self.v_max_mps.is_finite();
        let signs = self.length_m >= z
            && self.v0_mps >= z
            && self.acc_mps2 >= z
            && self.v_max_mps >= self.v0_mps;
        // A phase of positive length needs a positive cruise speed and a way to reach it.
        let moves =
            self.length_m == z || (self.v_max_mps > z && (self.v0_mps > z || self.acc_mps2 > z));
        finite && signs && moves
    }

    /// Time and length of the acceleration part: `(t_acc_s, s_acc_m)`; zero if constant.
    fn ramp(&self) -> (T, T) {
        if self.acc_mps2 > T::zero() && self.v_max_mps > self.v0_mps {
            let t = (self.v_max_mps - self.v0_mps) / self.acc_mps2;
            (t, (self.v0_mps + self.v_max_mps) * t * lit::<T>(0.5))
        } else {
            (T::zero(), T::zero())
        }
    }

    /// Time to cover the phase, s (valid phases only; an invalid one gives 0).
    pub fn duration_s(&self) -> T {
        if !self.is_valid() || self.length_m == T::zero() {
            return T::zero();
        }
        let (t_acc, s_acc) = self.ramp();
        if s_acc >= self.length_m {
            // Still accelerating at the end: s = v0 t + a t²/2 = length (acc > 0 here).
            let v_end = (self.v0_mps * self.v0_mps
                + (self.acc_mps2 + self.acc_mps2) * self.length_m)
                .sqrt();
            (v_end - self.v0_mps) / self.acc_mps2
        } else {
            t_acc + (self.length_m - s_acc) / self.v_max_mps
        }
    }

    /// `(s_m, v_mps)` at time `t_s` into the phase, `t_s` clamped to `[0, duration_s()]`.
    pub fn at_time(&self, t_s: T) -> (T, T) {
        let dur = self.duration_s();
        let t = if t_s > T::zero() {
            if t_s < dur { t_s } else { dur }
        } else {
            T::zero()
        };
        let (t_acc, s_acc) = self.ramp();
        let (s, v) = if t < t_acc {
            (
                self.v0_mps * t + self.acc_mps2 * t * t * lit::<T>(0.5),
                self.v0_mps + self.acc_mps2 * t,
            )
        } else {
            (s_acc + self.v_max_mps * (t - t_acc), self.v_max_mps)
        };
        (if s < self.length_m { s } else { self.length_m }, v)
    }
}

/// A speed profile: phases of at most [`PROFILE_CAPACITY`], traversed in order along a
/// path whose length is the sum of the phase lengths.
///
/// The speed may jump at a phase boundary (an idealisation, see `docs/planning-yang.md`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedProfile<T: Real> {
    phases: [SpeedPhase<T>; PROFILE_CAPACITY],
    len: usize,
}

impl<T: Real> Default for SpeedProfile<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real> SpeedProfile<T> {
    /// The empty profile.
    pub fn new() -> Self {
        Self {
            phases: [SpeedPhase::constant(T::zero(), T::zero()); PROFILE_CAPACITY],
            len: 0,
        }
    }

    /// Appends a phase; gives it back when the profile is full or the phase is invalid
    /// (see [`SpeedPhase::is_valid`]).
    pub fn push(&mut self, phase: SpeedPhase<T>) -> Result<(), SpeedPhase<T>> {
        if !phase.is_valid() {
            return Err(phase);
        }
        match self.phases.get_mut(self.len) {
            Some(slot) => {
                *slot = phase;
                self.len += 1;
                Ok(())
            }
            None => Err(phase),
        }
    }

    /// The phases in order.
    pub fn phases(&self) -> &[SpeedPhase<T>] {
        self.phases.get(..self.len).unwrap_or(&[])
    }

    /// Total length, m.
    pub fn length(&self) -> T {
        self.phases()
            .iter()
            .fold(T::zero(), |acc, p| acc + p.length_m)
    }

    /// Total time, s.
    pub fn duration_s(&self) -> T {
        self.phases()
            .iter()
            .fold(T::zero(), |acc, p| acc + p.duration_s())
    }

    /// Time at which the arc length `s_m` is reached, s (clamped to the profile).
    pub fn time_at_length(&self, s_m: T) -> T {
        let mut t = T::zero();
        let mut rest = s_m;
        for p in self.phases() {
            if rest <= p.length_m {
                return t + p.time_at_length(rest);
            }
            rest -= p.length_m;
            t += p.duration_s();
        }
        t
    }

    /// `(s_m, v_mps)` at time `t_s`: 0 and at rest before the start (or for NaN), the
    /// full length at rest after the end. At a boundary the later phase's speed is used.
    pub fn at_time(&self, t_s: T) -> (T, T) {
        if !is_non_negative(t_s) {
            return (T::zero(), T::zero());
        }
        let mut s0 = T::zero();
        let mut rest = t_s;
        for p in self.phases() {
            let d = p.duration_s();
            if rest < d {
                let (s, v) = p.at_time(rest);
                return (s0 + s, v);
            }
            rest -= d;
            s0 += p.length_m;
        }
        (s0, T::zero())
    }
}

impl<T: Real> SpeedPhase<T> {
    /// Time at which the phase has covered `s_m` (clamped to `[0, length_m]`), s.
    pub fn time_at_length(&self, s_m: T) -> T {
        if !is_positive(s_m) || !self.is_valid() || self.length_m == T::zero() {
            return T::zero();
        }
        let s = if s_m < self.length_m {
            s_m
        } else {
            self.length_m
        };
        let (t_acc, s_acc) = self.ramp();
        if s < s_acc {
            // v0 t + a t²/2 = s with a > 0 (s_acc > 0 only when accelerating).
            let v = (self.v0_mps * self.v0_mps + (self.acc_mps2 + self.acc_mps2) * s).sqrt();
            (v - self.v0_mps) / self.acc_mps2
        } else {
            t_acc + (s - s_acc) / self.v_max_mps
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::to_f64;

    fn v2<T: Real>(x: f64, y: f64) -> Vec2<T> {
        Vec2::new(lit(x), lit(y))
    }

    fn line_and_arc<T: Real>(tol: f64) {
        let l = Segment::line("L", v2::<T>(0.0, 0.0), v2(3.0, 4.0));
        assert!((to_f64(l.length_m) - 5.0).abs() < tol);
        let m = l.at_length(lit(2.5));
        assert!(
            (to_f64(m.position.x) - 1.5).abs() < tol && (to_f64(m.position.y) - 2.0).abs() < tol
        );
        assert!((to_f64(m.heading_rad) - 4.0f64.atan2(3.0)).abs() < tol);

        // Quarter circle, centre (1, 0), from angle π (point (0,0)) clockwise to π/2 (point (1,1)).
        let a = Segment::arc("A", v2::<T>(1.0, 0.0), lit(1.0), T::pi(), -T::frac_pi_2());
        assert_eq!(
            a.geom,
            SegmentGeom::Arc {
                centre: v2(1.0, 0.0),
                radius_m: lit(1.0),
                start_rad: T::pi(),
                end_rad: T::pi() - T::frac_pi_2(),
                turn: Turn::Cw
            }
        );
        assert!((to_f64(a.length_m) - core::f64::consts::FRAC_PI_2).abs() < tol);
        let s = a.start();
        assert!(to_f64(s.position.norm()) < tol);
        // Travelling clockwise from the leftmost point: heading +Y.
        assert!((to_f64(wrap_angle(s.heading_rad)) - core::f64::consts::FRAC_PI_2).abs() < tol);
        let e = a.end();
        assert!(
            (to_f64(e.position.x) - 1.0).abs() < tol && (to_f64(e.position.y) - 1.0).abs() < tol
        );
        assert!(to_f64(wrap_angle(e.heading_rad)).abs() < tol);
        // Clamping and NaN.
        assert_eq!(a.at_length(lit(-1.0)), a.start());
        assert_eq!(a.at_length(T::zero() / T::zero()), a.start());
        assert_eq!(a.at_length(lit(10.0)), a.end());
    }

    #[test]
    fn line_and_arc_f64() {
        line_and_arc::<f64>(1e-12);
    }

    #[test]
    fn line_and_arc_f32() {
        line_and_arc::<f32>(1e-6);
    }

    #[test]
    fn path_capacity_and_sampling() {
        let mut p = Path::<f64>::new();
        assert!(p.is_empty());
        assert_eq!(p.sample_at_length(1.0), None);
        assert_eq!(p.start(), None);
        for _ in 0..PATH_CAPACITY {
            assert!(
                p.push(Segment::line("x", Vec2::zeros(), Vec2::new(1.0, 0.0)))
                    .is_ok()
            );
        }
        let extra = Segment::line("extra", Vec2::zeros(), Vec2::new(1.0, 0.0));
        assert_eq!(p.push(extra), Err(extra));
        assert_eq!(p.len(), PATH_CAPACITY);
        assert!((p.length() - PATH_CAPACITY as f64).abs() < 1e-12);
        let q = p.sample_at_length(100.0).map(|q| q.position);
        assert_eq!(q, Some(Vec2::new(1.0, 0.0)));
        assert_eq!(p.segment("x").map(|s| s.name), Some("x"));
        assert_eq!(p.segment("nope"), None);
    }

    #[test]
    fn joints_use_the_later_segment() {
        let mut p = Path::<f64>::new();
        assert!(
            p.push(Segment::line("a", Vec2::zeros(), Vec2::new(1.0, 0.0)))
                .is_ok()
        );
        assert!(
            p.push(Segment::line("b", Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0)))
                .is_ok()
        );
        let j = p.sample_at_length(1.0).map(|q| q.heading_rad);
        assert_eq!(j, Some(core::f64::consts::FRAC_PI_2));
    }

    #[test]
    fn phases_and_profile() {
        // Accelerate from rest at 2 m/s² to 2 m/s (1 s, 1 m), then cruise 1 m (0.5 s).
        let ph = SpeedPhase::<f64>::accelerate(2.0, 0.0, 2.0, 2.0);
        assert!((ph.duration_s() - 1.5).abs() < 1e-12);
        let (s, v) = ph.at_time(0.5);
        assert!((s - 0.25).abs() < 1e-12 && (v - 1.0).abs() < 1e-12);
        assert!((ph.time_at_length(0.25) - 0.5).abs() < 1e-12);
        assert!((ph.time_at_length(1.5) - 1.25).abs() < 1e-12);
        // Too short to reach v_max: s = t² → t = sqrt(0.5).
        let short = SpeedPhase::<f64>::accelerate(0.5, 0.0, 2.0, 2.0);
        assert!((short.duration_s() - 0.5f64.sqrt()).abs() < 1e-12);

        let mut prof = SpeedProfile::<f64>::new();
        assert!(prof.push(ph).is_ok());
        assert!(prof.push(SpeedPhase::constant(1.0, 4.0)).is_ok());
        assert!((prof.duration_s() - 1.75).abs() < 1e-12);
        assert!((prof.length() - 3.0).abs() < 1e-12);
        assert_eq!(prof.at_time(-1.0), (0.0, 0.0));
        assert_eq!(prof.at_time(f64::NAN), (0.0, 0.0));
        assert_eq!(prof.at_time(10.0), (3.0, 0.0));
        // At the boundary the later phase's speed.
        let (s, v) = prof.at_time(1.5);
        assert!((s - 2.0).abs() < 1e-12 && v == 4.0);
        assert!((prof.time_at_length(2.5) - 1.625).abs() < 1e-12);

        // Invalid phases are refused.
        assert!(prof.push(SpeedPhase::constant(1.0, 0.0)).is_err());
        assert!(prof.push(SpeedPhase::constant(f64::NAN, 1.0)).is_err());
        assert!(
            prof.push(SpeedPhase::accelerate(1.0, 2.0, 1.0, 1.0))
                .is_err()
        );
        assert!(prof.push(SpeedPhase::constant(0.0, 0.0)).is_ok());
        assert_eq!(SpeedPhase::constant(0.0, 0.0).time_at_length(1.0), 0.0);
        assert_eq!(SpeedPhase::constant(0.0, 0.0).duration_s(), 0.0);
        assert!(prof.push(SpeedPhase::constant(1.0, 1.0)).is_ok());
        assert!(prof.push(SpeedPhase::constant(1.0, 1.0)).is_err());
    }

    #[test]
    fn wrap() {
        assert!((wrap_angle(3.0 * core::f64::consts::PI) + core::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_angle(-0.5f64) + 0.5).abs() < 1e-15);
        assert!((wrap_angle(7.0f64) - (7.0 - core::f64::consts::TAU)).abs() < 1e-12);
    }
}
