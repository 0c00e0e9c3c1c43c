//! Scalar and vector aliases shared by every stage of the core.
//!
//! The core is written once, generic over [`Real`], and instantiated for `f32`
//! (firmware, Cortex-M4F FPU) and `f64` (analysis, simulation).

use nalgebra::{Matrix3, RealField, Vector2, Vector3};

/// A floating-point scalar the core can run on: `f32` or `f64`.
///
/// The integer conversions are direct (`as`), never through `f64`: the Cortex-M4F has a
/// single-precision FPU only, and an `f64` step links the soft-float routines into the
/// firmware (docs/firmware.md).
pub trait Real: RealField + Copy + Default + core::fmt::Debug {
    /// `n` rounded to the nearest scalar (exact below 2²⁴ in `f32`, 2⁵³ in `f64`).
    fn of_u64(n: u64) -> Self;
    /// Truncated toward zero, saturating; NaN gives 0 (`as`).
    fn as_i64(self) -> i64;
    /// Truncated toward zero, saturating; NaN and negatives give 0 (`as`).
    fn as_u64(self) -> u64;
}

macro_rules! real_impl {
    ($t:ty) => {
        impl Real for $t {
            #[inline(always)]
            fn of_u64(n: u64) -> Self {
                n as $t
            }
            #[inline(always)]
            fn as_i64(self) -> i64 {
                self as i64
            }
            #[inline(always)]
            fn as_u64(self) -> u64 {
                self as u64
            }
        }
    };
}
real_impl!(f32);
real_impl!(f64);

/// Microseconds to seconds, `us · 10⁻⁶` in `T` (in `f64` the same operations as
/// `us as f64 * 1e-6`).
#[inline]
pub fn secs_from_us<T: Real>(us: u64) -> T {
    T::of_u64(us) * lit(1e-6)
}

/// Seconds to whole microseconds, rounded half up; NaN, negatives and zero give 0, and a
/// value beyond `u64` saturates.
#[inline]
pub fn us_from_secs<T: Real>(s: T) -> u64 {
    let us = s * lit(1e6) + lit(0.5);
    if us.is_finite() && us > T::zero() {
        us.as_u64()
    } else {
        0
    }
}

/// A 3-vector in SI units; the frame is named where it is used (table frame T or robot frame M).
pub type Vec3<T> = Vector3<T>;
/// A 2-vector in SI units.
pub type Vec2<T> = Vector2<T>;
/// A 3×3 matrix (a covariance of a 3-vector, a rotation); the frame is named where it is used.
pub type Mat3<T> = Matrix3<T>;

/// Converts an `f64` constant into the scalar type `T` (rounding for `f32`).
#[inline(always)]
pub fn lit<T: Real>(x: f64) -> T {
    nalgebra::convert::<f64, T>(x)
}

/// Converts a scalar to `f64` (exact for `f32` and `f64`).
#[inline]
pub fn to_f64<T: Real>(x: T) -> f64 {
    nalgebra::try_convert::<T, f64>(x).unwrap_or(f64::NAN)
}

/// The unit vector along x, from its components: nalgebra's `Vector3::x()` writes through a
/// bounds-checked index, which at `opt-level = "z"` links a panic path into the firmware.
#[inline]
pub fn ex<T: Real>() -> Vec3<T> {
    Vec3::new(T::one(), T::zero(), T::zero())
}

/// The unit vector along y (see [`ex`]).
#[inline]
pub fn ey<T: Real>() -> Vec3<T> {
    Vec3::new(T::zero(), T::one(), T::zero())
}

/// The unit vector along z (see [`ex`]).
#[inline]
pub fn ez<T: Real>() -> Vec3<T> {
    Vec3::new(T::zero(), T::zero(), T::one())
}

/// `true` when `x` is neither NaN nor infinite.
#[inline]
pub fn finite<T: Real>(x: T) -> bool {
    x.is_finite()
}

/// `true` when every component of `v` is finite.
#[inline]
pub fn finite3<T: Real>(v: &Vec3<T>) -> bool {
    v.x.is_finite() && v.y.is_finite() && v.z.is_finite()
}

/// The root s ∈ [0, 1] of `x(s) = target`, `x` the cubic Hermite interpolant through
/// (0, x0) and (1, x1) with end slopes d0, d1 (per unit of s; x0 and x1 on either side of
/// the target): Newton from the secant root, kept in [0, 1], at most `max_iterations`
/// iterations. The one cubic-Hermite root of the core: the rollout's table touch, the
/// crossing search of `predict`, the landing and net crossings of the outgoing solver.
pub fn hermite_root<T: Real>(x0: T, x1: T, d0: T, d1: T, target: T, max_iterations: u32) -> T {
    let (g0, g1) = (x0 - target, x1 - target);
    let (two, three) = (lit::<T>(2.0), lit::<T>(3.0));
    // g(s) = g0 + d0 s + c2 s² + c3 s³
    let c2 = three * (g1 - g0) - two * d0 - d1;
    let c3 = two * (g0 - g1) + d0 + d1;
    let den = g1 - g0;
    let mut s = if den != T::zero() {
        (-g0 / den).clamp(T::zero(), T::one())
    } else {
        T::one()
    };
    for _ in 0..max_iterations {
        let f = g0 + s * (d0 + s * (c2 + s * c3));
        let df = d0 + s * (two * c2 + s * three * c3);
        if df.abs() <= T::default_epsilon() {
            break;
        }
        let next = (s - f / df).clamp(T::zero(), T::one());
        if (next - s).abs() <= T::default_epsilon() {
            return next;
        }
        s = next;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn microsecond_conversions_round_and_refuse() {
        assert_eq!(secs_from_us::<f64>(1_500_000), 1.5);
        // In f64 the same operations as `us as f64 * 1e-6`.
        for us in [0u64, 1, 999, 123_456_789, 1 << 40] {
            assert_eq!(secs_from_us::<f64>(us), us as f64 * 1e-6);
        }
        assert_eq!(secs_from_us::<f32>(250_000), 0.25);
        assert_eq!(us_from_secs(1.5e-6_f64), 2);
        assert_eq!(us_from_secs(1.4e-6_f64), 1);
        assert_eq!(us_from_secs(0.25_f32), 250_000);
        assert_eq!(us_from_secs(-1.0_f64), 0);
        assert_eq!(us_from_secs(f64::NAN), 0);
        assert_eq!(us_from_secs(f32::INFINITY), 0);
        assert_eq!(us_from_secs(1e30_f64), u64::MAX);
    }
}
