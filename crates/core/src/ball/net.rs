//! The net as an obstacle: exact distances from a point and from a segment to its box.
//!
//! The net is the box `|x| ≤ net_half_span_m`, `|y| ≤ net_half_thickness_m`,
//! `0 ≤ z ≤ net_height_m` of frame T. A ball of radius r touches it when its centre comes
//! within r of the box: the Minkowski sum of the box and the ball is the box grown by r with
//! **rounded** edges and corners, not a larger box. A ball whose centre passes within r of
//! the planes of two faces but more than r from their common edge (a ball skimming the top
//! edge of the net) clears it.

use super::params::Table;
use crate::math::{Real, Vec3, lit};

impl<T: Real> Table<T> {
    /// The net box as `(centre, half extents)` per axis x, y, z.
    fn net_axes(&self) -> [(T, T); 3] {
        let half_h = self.net_height_m * lit::<T>(0.5);
        [
            (T::zero(), self.net_half_span_m),
            (T::zero(), self.net_half_thickness_m),
            (half_h, half_h),
        ]
    }

    /// Squared distance from `p` to the net box (0 inside it), m².
    pub fn net_distance_sq(&self, p: &Vec3<T>) -> T {
        let q = [p.x, p.y, p.z];
        let mut d2 = T::zero();
        for (qi, (c, e)) in q.iter().zip(self.net_axes().iter()) {
            let o = outside(*qi - *c, *e);
            d2 += o * o;
        }
        d2
    }

    /// Smallest squared distance from the segment `a → b` to the net box, m² (exact).
    ///
    /// The squared distance `f(s)` from `a + s (b − a)` to a box is convex and C¹ in s, and
    /// quadratic between the (at most six) parameters where the point crosses a face plane;
    /// `f′` is continuous, non-decreasing and piecewise linear. The breakpoint `s_lo` with the
    /// largest `f′ ≤ 0` and the one `s_hi` with the smallest `f′ ≥ 0` (0 and 1 included) hold
    /// no breakpoint between them, so `f′` is linear there and its root is the minimum.
    pub fn net_segment_distance_sq(&self, a: &Vec3<T>, b: &Vec3<T>) -> T {
        let axes = self.net_axes();
        let q0 = [a.x - axes[0].0, a.y - axes[1].0, a.z - axes[2].0];
        let d = [b.x - a.x, b.y - a.y, b.z - a.z];
        // ½ f′(s) = Σ (q_i − clamp(q_i, ±e_i)) d_i.
        let slope = |s: T| {
            let mut g = T::zero();
            for ((q, di), (_, e)) in q0.iter().zip(d.iter()).zip(axes.iter()) {
                g += outside_signed(*q + s * *di, *e) * *di;
            }
            g
        };
        let at = |s: T| {
            let mut f = T::zero();
            for ((q, di), (_, e)) in q0.iter().zip(d.iter()).zip(axes.iter()) {
                let o = outside_signed(*q + s * *di, *e);
                f += o * o;
            }
            f
        };
        let (g0, g1) = (slope(T::zero()), slope(T::one()));
        if g0 >= T::zero() {
            return at(T::zero());
        }
        if g1 <= T::zero() {
            return at(T::one());
        }
        let (mut s_lo, mut g_lo, mut s_hi, mut g_hi) = (T::zero(), g0, T::one(), g1);
        for ((q, di), (_, e)) in q0.iter().zip(d.iter()).zip(axes.iter()) {
            if *di == T::zero() {
                continue;
            }
            for plane in [*e, -*e] {
                let s = (plane - *q) / *di;
                if !(s > T::zero() && s < T::one()) {
                    continue;
                }
                let g = slope(s);
                if g <= T::zero() && s > s_lo {
                    (s_lo, g_lo) = (s, g);
                }
                if g >= T::zero() && s < s_hi {
                    (s_hi, g_hi) = (s, g);
                }
            }
        }
        let span = g_hi - g_lo;
        let s = if span > T::zero() {
            (s_lo - g_lo * (s_hi - s_lo) / span).max(s_lo).min(s_hi)
        } else {
            s_lo
        };
        at(s)
    }
}

/// How far `q` lies outside `[−e, e]` (0 inside).
#[inline]
fn outside<T: Real>(q: T, e: T) -> T {
    (q.abs() - e).max(T::zero())
}

/// `q − clamp(q, −e, e)`: signed excess beyond the nearer face (0 inside).
#[inline]
fn outside_signed<T: Real>(q: T, e: T) -> T {
    q - q.max(-e).min(e)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::to_f64;

    fn v<T: Real>(x: f64, y: f64, z: f64) -> Vec3<T> {
        Vec3::new(lit(x), lit(y), lit(z))
    }

    /// Brute force: the smallest point distance over a fine sampling of the segment.
    fn sampled<T: Real>(tb: &Table<T>, a: &Vec3<T>, b: &Vec3<T>) -> f64 {
        (0..=20_000)
            .map(|k| {
                let s = lit::<T>(f64::from(k) / 20_000.0);
                to_f64(tb.net_distance_sq(&(a + (b - a) * s))).sqrt()
            })
            .fold(f64::INFINITY, f64::min)
    }

    fn segment_distance_is_exact<T: Real>(tol: f64) {
        let tb = Table::<T>::default();
        let h = 0.1525;
        let cases = [
            // Flat over the top face, 1 mm above it.
            (v(0.1, 0.3, h + 0.001), v(0.1, -0.3, h + 0.001), 0.001),
            // Descending across the far top edge (y = −5 mm, z = h): the closest point is
            // the edge, at distance √(0.01² + 0.01²).
            (v(0.0, 0.005, h + 0.02), v(0.0, -0.025, h - 0.01), f64::NAN),
            // Beside the end of the net, above its top corner.
            (
                v(0.915 + 0.012, 0.2, h + 0.009),
                v(0.915 + 0.012, -0.2, h + 0.009),
                0.015,
            ),
            // Through the net: 0.
            (v(0.0, 0.2, 0.05), v(0.0, -0.2, 0.07), 0.0),
            // Short segment far away: its end point.
            (v(0.0, 0.5, 0.3), v(0.0, 0.45, 0.3), f64::NAN),
            // Not moving.
            (v(0.3, 0.02, 0.1), v(0.3, 0.02, 0.1), 0.015),
        ];
        for (a, b, expect) in cases {
            let exact = to_f64(tb.net_segment_distance_sq(&a, &b)).sqrt();
            let brute = sampled(&tb, &a, &b);
            assert!(exact <= brute + tol, "{exact} vs sampled {brute}");
            assert!(brute - exact < 1e-5 + tol, "{exact} vs sampled {brute}");
            if expect.is_finite() {
                assert!((exact - expect).abs() < tol + 1e-9, "{exact} vs {expect}");
            }
        }
    }

    #[test]
    fn segment_distance_f64() {
        segment_distance_is_exact::<f64>(1e-12);
    }

    #[test]
    fn segment_distance_f32() {
        segment_distance_is_exact::<f32>(2e-6);
    }

    #[test]
    fn point_distance_is_rounded_at_the_edges() {
        let tb = Table::<f64>::default();
        // 14 mm out along y from the top edge and 14 mm above it: 19.8 mm from the box,
        // although within 20 mm of both the top plane and the face plane.
        let p = Vec3::new(0.0, 0.005 + 0.014, 0.1525 + 0.014);
        assert!((tb.net_distance_sq(&p).sqrt() - 0.014f64.hypot(0.014)).abs() < 1e-12);
        assert_eq!(tb.net_distance_sq(&Vec3::new(0.5, 0.0, 0.1)), 0.0);
    }
}
