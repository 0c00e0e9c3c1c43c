//! One cubic piece of an axis profile.

use crate::math::{Real, lit};

/// Position, velocity and acceleration of one axis at one instant (axis units, s).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct AxisState<T: Real> {
    /// Position (m or rad).
    pub pos: T,
    /// Velocity (per s).
    pub vel: T,
    /// Acceleration (per s²).
    pub acc: T,
}

/// `p(τ) = c[0] + c[1] τ + c[2] τ² + c[3] τ³` for `τ = t − t0_s ∈ [0, duration_s]`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Piece<T: Real> {
    /// Start time, s.
    pub t0_s: T,
    /// Length, s (≥ 0).
    pub duration_s: T,
    /// Polynomial coefficients in local time τ.
    pub c: [T; 4],
}

impl<T: Real> Piece<T> {
    /// The constant-jerk piece starting in `s` with jerk `jerk` for `duration_s`.
    pub fn from_state(t0_s: T, duration_s: T, s: AxisState<T>, jerk: T) -> Self {
        let half = lit::<T>(0.5);
        let sixth = lit::<T>(1.0 / 6.0);
        Self {
            t0_s,
            duration_s,
            c: [s.pos, s.vel, s.acc * half, jerk * sixth],
        }
    }

    /// End time, s.
    pub fn t1_s(&self) -> T {
        self.t0_s + self.duration_s
    }

    /// State at local time `tau` (not clamped: the polynomial is evaluated as is).
    #[inline]
    pub fn state_local(&self, tau: T) -> AxisState<T> {
        let [c0, c1, c2, c3] = self.c;
        let two = lit::<T>(2.0);
        let three = lit::<T>(3.0);
        AxisState {
            pos: c0 + tau * (c1 + tau * (c2 + tau * c3)),
            vel: c1 + tau * (two * c2 + tau * three * c3),
            acc: two * c2 + lit::<T>(6.0) * c3 * tau,
        }
    }

    /// Jerk of the piece (constant).
    pub fn jerk(&self) -> T {
        lit::<T>(6.0) * self.c[3]
    }

    /// State at the end of the piece.
    pub fn end(&self) -> AxisState<T> {
        self.state_local(self.duration_s)
    }
}
