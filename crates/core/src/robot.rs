//! The robot: its five axes (X, Y, Z rails, yaw S, pitch P) and their kinematic limits.
//!
//! Positions are in frame M ([`crate::frames`]): origin on the robot's end line at its
//! centre, on the table surface; X_M across the table, Y_M toward the opponent, Z up. S (yaw)
//! and P (pitch) are the paddle's two rotary axes, in rad. Every per-axis array of the core
//! (`[_; AXES]`) is in [`Axis`] order. The default limits are Su et al.'s table 1 for travel
//! and speed, with the accelerations chosen in `docs/planning.md` (the papers give none
//! beyond Yang's 4.5 m/s²).

use crate::error::{InputError, check_finite, check_positive};
use crate::math::{Real, lit};

/// Number of axes of the gantry.
pub const AXES: usize = 5;

/// One of the five axes, in the order of every `[_; 5]` array of the planner.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Axis {
    /// X rail, prismatic, across the table (X_M = x_T), m.
    X = 0,
    /// Y rail, prismatic, along the table toward the opponent (Y_M = y_T + 1.37), m.
    Y = 1,
    /// Z rail, prismatic, up (Z_M = z_T), m.
    Z = 2,
    /// Yaw S of the paddle, revolute about +Z_M, rad.
    S = 3,
    /// Pitch P of the paddle, revolute about the yawed X axis, rad.
    P = 4,
}

impl Axis {
    /// All axes, in array order.
    pub const ALL: [Axis; AXES] = [Axis::X, Axis::Y, Axis::Z, Axis::S, Axis::P];

    /// Index into the `[_; 5]` arrays.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// This axis's entry of a per-axis array.
    pub fn of<U>(self, per_axis: &[U; AXES]) -> &U {
        let [x, y, z, s, p] = per_axis;
        match self {
            Axis::X => x,
            Axis::Y => y,
            Axis::Z => z,
            Axis::S => s,
            Axis::P => p,
        }
    }

    /// This axis's entry of a per-axis array, mutable.
    pub fn of_mut<U>(self, per_axis: &mut [U; AXES]) -> &mut U {
        let [x, y, z, s, p] = per_axis;
        match self {
            Axis::X => x,
            Axis::Y => y,
            Axis::Z => z,
            Axis::S => s,
            Axis::P => p,
        }
    }

    /// `true` for the revolute axes S and P.
    pub const fn is_rotary(self) -> bool {
        matches!(self, Axis::S | Axis::P)
    }

    /// One-letter name.
    pub const fn name(self) -> &'static str {
        match self {
            Axis::X => "X",
            Axis::Y => "Y",
            Axis::Z => "Z",
            Axis::S => "S",
            Axis::P => "P",
        }
    }
}

/// Limits of one axis, in the axis's own units (m or rad, per s, per s², per s³).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct AxisLimits<T: Real> {
    /// Lower end of the travel.
    pub min: T,
    /// Upper end of the travel.
    pub max: T,
    /// Largest speed (> 0).
    pub vel_max: T,
    /// Largest acceleration magnitude (> 0).
    pub acc_max: T,
    /// Largest jerk magnitude (> 0), or `None` for acceleration-limited (jerk-unlimited)
    /// profiles.
    pub jerk_max: Option<T>,
}

impl<T: Real> AxisLimits<T> {
    /// Limits without a jerk limit.
    pub fn new(min: T, max: T, vel_max: T, acc_max: T) -> Self {
        Self {
            min,
            max,
            vel_max,
            acc_max,
            jerk_max: None,
        }
    }

    /// The same limits with a jerk limit (`None` removes it).
    #[must_use]
    pub fn with_jerk_max(mut self, jerk_max: Option<T>) -> Self {
        self.jerk_max = jerk_max;
        self
    }

    /// The same limits with another acceleration limit.
    #[must_use]
    pub fn with_acc_max(mut self, acc_max: T) -> Self {
        self.acc_max = acc_max;
        self
    }

    /// Checks: every value finite, `min < max`, `vel_max`, `acc_max` (and `jerk_max` when
    /// set) strictly positive. `name` is the error's payload. Without the `jerk` feature a
    /// `jerk_max` is refused (`OutOfRange`).
    pub fn validate(&self, name: &'static str) -> Result<(), InputError> {
        check_finite(self.min, name)?;
        check_finite(self.max, name)?;
        if self.min >= self.max {
            return Err(InputError::OutOfRange(name));
        }
        check_positive(self.vel_max, name)?;
        check_positive(self.acc_max, name)?;
        if let Some(j) = self.jerk_max {
            if cfg!(not(feature = "jerk")) {
                return Err(InputError::OutOfRange(
                    "jerk_max (this build has no `jerk` feature)",
                ));
            }
            check_positive(j, name)?;
        }
        // The planner squares velocities and divides by accelerations: keep it far from
        // overflow in f32.
        let big = lit::<T>(1.0e6);
        if self.min.abs() > big || self.max.abs() > big || self.vel_max > big {
            return Err(InputError::OutOfRange(name));
        }
        let tiny = lit::<T>(1.0e-6);
        if self.acc_max < tiny || self.jerk_max.is_some_and(|j| j < tiny) {
            return Err(InputError::OutOfRange(name));
        }
        Ok(())
    }

    /// `true` when `x` lies in `[min − tol, max + tol]`.
    pub fn contains(&self, x: T, tol: T) -> bool {
        x >= self.min - tol && x <= self.max + tol
    }
}

/// Limits of the five axes, indexed by [`Axis`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct GantryLimits<T: Real> {
    /// `[X, Y, Z, S, P]`.
    pub axes: [AxisLimits<T>; AXES],
}

impl<T: Real> Default for GantryLimits<T> {
    fn default() -> Self {
        Self::su_table1()
    }
}

impl<T: Real> GantryLimits<T> {
    /// Su et al.'s table 1 for the travel and the rail speeds, with the accelerations and
    /// rotary limits chosen in `docs/planning.md`:
    ///
    /// | axis | travel | speed | acceleration |
    /// |---|---|---|---|
    /// | X | −0.8 … 0.8 m | 3.5 m/s | 20 m/s² |
    /// | Y | 0 … 1.5 m | 4 m/s | 20 m/s² |
    /// | Z | 0.2 … 0.4 m | 1 m/s | 10 m/s² |
    /// | S | ±60° | 12 rad/s | 200 rad/s² |
    /// | P | ±60° | 12 rad/s | 200 rad/s² |
    ///
    /// No jerk limit (acceleration-limited profiles).
    pub fn su_table1() -> Self {
        let deg60 = lit::<T>(core::f64::consts::FRAC_PI_3);
        Self {
            axes: [
                AxisLimits::new(lit(-0.8), lit(0.8), lit(3.5), lit(20.0)),
                AxisLimits::new(lit(0.0), lit(1.5), lit(4.0), lit(20.0)),
                AxisLimits::new(lit(0.2), lit(0.4), lit(1.0), lit(10.0)),
                AxisLimits::new(-deg60, deg60, lit(12.0), lit(200.0)),
                AxisLimits::new(-deg60, deg60, lit(12.0), lit(200.0)),
            ],
        }
    }

    /// The limits of one axis.
    pub fn axis(&self, axis: Axis) -> &AxisLimits<T> {
        axis.of(&self.axes)
    }

    /// The limits of one axis, mutable.
    pub fn axis_mut(&mut self, axis: Axis) -> &mut AxisLimits<T> {
        axis.of_mut(&mut self.axes)
    }

    /// The same limits with one axis replaced.
    #[must_use]
    pub fn with_axis(mut self, axis: Axis, limits: AxisLimits<T>) -> Self {
        *self.axis_mut(axis) = limits;
        self
    }

    /// The same limits with the jerk limit of every axis set to `jerk_max[i]`.
    #[must_use]
    pub fn with_jerk_max(mut self, jerk_max: [Option<T>; AXES]) -> Self {
        for (a, j) in self.axes.iter_mut().zip(jerk_max) {
            a.jerk_max = j;
        }
        self
    }

    /// X rail.
    pub fn x(&self) -> &AxisLimits<T> {
        self.axis(Axis::X)
    }

    /// Y rail.
    pub fn y(&self) -> &AxisLimits<T> {
        self.axis(Axis::Y)
    }

    /// Z rail.
    pub fn z(&self) -> &AxisLimits<T> {
        self.axis(Axis::Z)
    }

    /// Yaw S.
    pub fn s(&self) -> &AxisLimits<T> {
        self.axis(Axis::S)
    }

    /// Pitch P.
    pub fn p(&self) -> &AxisLimits<T> {
        self.axis(Axis::P)
    }

    /// Validates every axis ([`AxisLimits::validate`]); the error names the axis.
    pub fn validate(&self) -> Result<(), InputError> {
        const NAMES: [&str; AXES] = [
            "limits of axis X",
            "limits of axis Y",
            "limits of axis Z",
            "limits of axis S",
            "limits of axis P",
        ];
        for (a, name) in self.axes.iter().zip(NAMES) {
            a.validate(name)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_su_table1_and_valid() {
        let l = GantryLimits::<f64>::default();
        assert!(l.validate().is_ok());
        assert_eq!(l.x().min, -0.8);
        assert_eq!(l.y().max, 1.5);
        assert_eq!(l.z().vel_max, 1.0);
        assert!((l.s().max - 60f64.to_radians()).abs() < 1e-12);
        assert!(GantryLimits::<f32>::default().validate().is_ok());
    }

    #[test]
    fn of_picks_the_axis_entry() {
        let mut a = [10, 11, 12, 13, 14];
        for (i, ax) in Axis::ALL.into_iter().enumerate() {
            assert_eq!(*ax.of(&a), 10 + i);
            *ax.of_mut(&mut a) += 10;
        }
        assert_eq!(a, [20, 21, 22, 23, 24]);
        assert!(Axis::S.is_rotary() && !Axis::Z.is_rotary());
    }

    #[test]
    fn validate_rejects_bad_limits() {
        let l = GantryLimits::<f64>::default();
        let bad = l.with_axis(Axis::Y, AxisLimits::new(1.0, 0.0, 1.0, 1.0));
        assert_eq!(
            bad.validate(),
            Err(InputError::OutOfRange("limits of axis Y"))
        );
        let bad = l.with_axis(Axis::Z, AxisLimits::new(0.0, 1.0, f64::NAN, 1.0));
        assert_eq!(
            bad.validate(),
            Err(InputError::NonFinite("limits of axis Z"))
        );
        let bad = l.with_axis(Axis::S, AxisLimits::new(0.0, 1.0, 1.0, -1.0));
        assert_eq!(
            bad.validate(),
            Err(InputError::NonPositive("limits of axis S"))
        );
        let bad = l.with_jerk_max([None, None, None, None, Some(0.0)]);
        assert_eq!(
            bad.validate(),
            Err(InputError::NonPositive("limits of axis P"))
        );
    }
}
