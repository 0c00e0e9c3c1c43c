//! The drivers' configuration: how each axis is driven, and the controller's tick.

use super::error::DriveError;
use crate::math::Real;
use crate::pulse::{AxisScaling, ServoConfig, StepperConfig};
use crate::robot::AXES;

/// A stepper axis: its steps per unit and the driver's timing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepperAxisConfig<T: Real> {
    /// Axis units → motor steps (microsteps, gear, direction).
    pub scaling: AxisScaling<T>,
    /// Timer tick and driver timing; `tick_hz` must be a whole multiple of 1 MHz (the
    /// controller's clock is in µs).
    pub timing: StepperConfig,
}

/// A servo axis in velocity mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoAxisConfig<T: Real> {
    /// Gain, clamps and limits of the velocity command; its `rate_hz` must be the tick rate.
    pub servo: ServoConfig<T>,
    /// The drive's transport delay, s: a tick's command acts from `now + delay_s` for one
    /// period (the motion card's cycle).
    pub delay_s: T,
    /// Time constant τ of the drive's velocity loop (a first-order lag), s; 0: the drive
    /// follows its command at once. With both 0 the feed-forward is the plan's velocity over
    /// the coming period.
    pub time_constant_s: T,
}

/// How one axis is driven.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AxisDriveConfig<T: Real> {
    /// Step/direction pulses, open loop.
    Stepper(StepperAxisConfig<T>),
    /// Velocity commands closed on the measured position.
    Servo(ServoAxisConfig<T>),
}

/// The drivers of the five axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveConfig<T: Real> {
    /// `[X, Y, Z, S, P]`.
    pub axes: [AxisDriveConfig<T>; AXES],
    /// The controller's tick, µs (1000: 1 kHz).
    pub period_us: u32,
}

impl<T: Real> DriveConfig<T> {
    /// Checks every axis and the tick.
    pub fn validate(&self) -> Result<(), DriveError> {
        if self.period_us == 0 {
            return Err(DriveError::Config("period_us must be >= 1"));
        }
        for a in &self.axes {
            match a {
                AxisDriveConfig::Stepper(s) => {
                    s.scaling.validate()?;
                    s.timing.validate()?;
                    if s.timing.tick_hz % 1_000_000 != 0 {
                        return Err(DriveError::Config(
                            "stepper tick_hz must be a whole multiple of 1 MHz",
                        ));
                    }
                }
                AxisDriveConfig::Servo(s) => {
                    s.servo.validate()?;
                    let rate_period = 1_000_000u64.checked_div(u64::from(s.servo.rate_hz));
                    if rate_period != Some(u64::from(self.period_us))
                        || 1_000_000 % s.servo.rate_hz != 0
                    {
                        return Err(DriveError::Config(
                            "servo rate_hz must be the tick rate (1e6 / period_us)",
                        ));
                    }
                    let in_unit = |x: T| x.is_finite() && x >= T::zero() && x <= T::one();
                    if !in_unit(s.delay_s) {
                        return Err(DriveError::Config("servo delay_s must be in [0, 1] s"));
                    }
                    if !in_unit(s.time_constant_s) {
                        return Err(DriveError::Config(
                            "servo time_constant_s must be in [0, 1] s",
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}
