//! Units → motor steps: steps per metre or radian, with microstepping, gearing and the
//! direction of the motor.

use super::error::PulseError;
use crate::math::{Real, lit};

/// How an axis coordinate (m for X, Y, Z; rad for S, P) maps to motor steps (or, for a servo
/// axis, to encoder counts).
///
/// `steps_per_unit = full_steps_per_rev · microsteps · gear_ratio / units_per_rev`, and the
/// motor step count is `±steps_per_unit · position` (minus when `invert`). The step
/// generators work in motor steps: a step with `dir = true` increases the motor count.
///
/// The fields are public (Ruckig style); call [`AxisScaling::validate`] once after editing
/// them. The generators validate on construction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisScaling<T: Real> {
    /// Full steps (or encoder counts) per motor revolution, e.g. 200 for a 1.8° motor.
    pub full_steps_per_rev: u32,
    /// Microsteps per full step (1 for encoder counts), e.g. 16.
    pub microsteps: u32,
    /// Motor revolutions per output revolution (gearbox or belt reduction), > 0.
    pub gear_ratio: T,
    /// Axis travel per output revolution, > 0: the lead or pulley circumference in m for a
    /// linear axis, 2π for a rotary axis in rad.
    pub units_per_rev: T,
    /// The motor count decreases when the axis coordinate increases.
    pub invert: bool,
}

impl<T: Real> AxisScaling<T> {
    /// A linear axis: `travel_per_rev_m` metres per output revolution (lead screw lead,
    /// belt pulley circumference).
    pub fn linear(
        full_steps_per_rev: u32,
        microsteps: u32,
        gear_ratio: T,
        travel_per_rev_m: T,
    ) -> Self {
        Self {
            full_steps_per_rev,
            microsteps,
            gear_ratio,
            units_per_rev: travel_per_rev_m,
            invert: false,
        }
    }

    /// A rotary axis in radians (2π per output revolution).
    pub fn rotary(full_steps_per_rev: u32, microsteps: u32, gear_ratio: T) -> Self {
        Self {
            full_steps_per_rev,
            microsteps,
            gear_ratio,
            units_per_rev: lit(core::f64::consts::TAU),
            invert: false,
        }
    }

    /// A scaling given directly in steps per unit (one "full step" of `steps_per_unit`
    /// steps per unit of travel, no microstepping, no gear).
    pub fn from_steps_per_unit(steps_per_unit: T) -> Self {
        Self {
            full_steps_per_rev: 1,
            microsteps: 1,
            gear_ratio: T::one(),
            units_per_rev: T::one() / steps_per_unit,
            invert: false,
        }
    }

    /// The same scaling with the motor direction reversed (or not).
    #[must_use]
    pub fn with_invert(mut self, invert: bool) -> Self {
        self.invert = invert;
        self
    }

    /// Motor steps per axis unit (> 0 when valid).
    pub fn steps_per_unit(&self) -> T {
        let steps = lit::<T>(f64::from(self.full_steps_per_rev) * f64::from(self.microsteps));
        steps * self.gear_ratio / self.units_per_rev
    }

    /// Motor steps per axis unit, negative when `invert`.
    pub fn signed_steps_per_unit(&self) -> T {
        let s = self.steps_per_unit();
        if self.invert { -s } else { s }
    }

    /// Axis position (or velocity) → motor steps (or steps/s), with the direction applied.
    pub fn to_steps(&self, x: T) -> T {
        x * self.signed_steps_per_unit()
    }

    /// Motor steps (or steps/s) → axis position (or velocity).
    pub fn to_units(&self, steps: T) -> T {
        steps / self.signed_steps_per_unit()
    }

    /// Axis distance of one motor step.
    pub fn step_size(&self) -> T {
        T::one() / self.steps_per_unit()
    }

    /// Checks the counts, that the ratios are finite and positive, and that steps per unit
    /// is in `[1e-6, 1e12]`.
    pub fn validate(&self) -> Result<(), PulseError> {
        if self.full_steps_per_rev == 0 {
            return Err(PulseError::OutOfRange(
                "scaling full_steps_per_rev must be >= 1",
            ));
        }
        if self.microsteps == 0 {
            return Err(PulseError::OutOfRange("scaling microsteps must be >= 1"));
        }
        if !self.gear_ratio.is_finite() {
            return Err(PulseError::NonFinite("scaling gear_ratio"));
        }
        if !self.units_per_rev.is_finite() {
            return Err(PulseError::NonFinite("scaling units_per_rev"));
        }
        if self.gear_ratio <= T::zero() {
            return Err(PulseError::OutOfRange("scaling gear_ratio must be > 0"));
        }
        if self.units_per_rev <= T::zero() {
            return Err(PulseError::OutOfRange("scaling units_per_rev must be > 0"));
        }
        let s = self.steps_per_unit();
        if !(s >= lit(1e-6) && s <= lit(1e12)) {
            return Err(PulseError::OutOfRange(
                "scaling steps_per_unit must be in [1e-6, 1e12]",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn belt_axis_is_12_5_um_per_step() {
        // 200 full steps × 16 microsteps on a 40 mm pulley: 80 000 steps/m.
        let s = AxisScaling::<f64>::linear(200, 16, 1.0, 0.04);
        s.validate().expect("valid");
        assert!((s.steps_per_unit() - 80_000.0).abs() < 1e-9);
        assert!((s.step_size() - 12.5e-6).abs() < 1e-15);
        let inv = s.with_invert(true);
        assert!((inv.to_steps(0.5) + 40_000.0).abs() < 1e-9);
        assert!((inv.to_units(-40_000.0) - 0.5).abs() < 1e-12);
        let r = AxisScaling::<f32>::rotary(200, 8, 5.0);
        r.validate().expect("valid");
        assert!((r.steps_per_unit() - 8000.0 / core::f32::consts::TAU).abs() < 1e-2);
        let d = AxisScaling::<f64>::from_steps_per_unit(1234.5);
        assert!((d.steps_per_unit() - 1234.5).abs() < 1e-9);
    }

    #[test]
    fn invalid_scalings_are_named() {
        let ok = AxisScaling::<f64>::linear(200, 16, 1.0, 0.04);
        let mut s = ok;
        s.microsteps = 0;
        assert!(matches!(s.validate(), Err(PulseError::OutOfRange(_))));
        s = ok;
        s.gear_ratio = f64::NAN;
        assert_eq!(
            s.validate(),
            Err(PulseError::NonFinite("scaling gear_ratio"))
        );
        s = ok;
        s.units_per_rev = -1.0;
        assert!(matches!(s.validate(), Err(PulseError::OutOfRange(_))));
        s = ok;
        s.units_per_rev = 1e-12;
        assert!(matches!(s.validate(), Err(PulseError::OutOfRange(_))));
    }
}
