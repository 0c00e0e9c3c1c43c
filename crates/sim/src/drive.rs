//! The sim side of the axis drivers: one shared configuration and the mapping of the core's
//! outputs onto the world's commands.
//!
//! The core's [`AxisDrivers`](pingpong_core::drive::AxisDrivers) turn the controller's plan
//! into an absolute step count per stepper axis and a velocity command per servo axis, as the
//! firmware does. Here:
//! - [`drive_config`] builds the core's [`DriveConfig`] from the world's [`SimConfig`] — the
//!   one place the hardware is described — so that both sides count the same steps: a
//!   stepper's [`AxisScaling`] is "one step per `units_per_step`", inverted when the sim's
//!   `direction` is −1; a servo's transport delay and velocity-loop time constant are
//!   the drive's (the feed-forward inverts them), its limits the controller's;
//! - [`axis_commands`] maps the outputs onto [`AxisCommands`]: `Steps(n)` →
//!   `StepperSteps(n)`, a velocity → `ServoVelocity(v)`;
//! - [`check_limits`] refuses a controller whose axis limits are not inside the world's
//!   (travel, speed): the sim would count its plans as violations.

use pingpong_core::drive::{
    AxisDriveConfig, AxisOutput, DriveConfig, ServoAxisConfig, StepperAxisConfig,
};
use pingpong_core::pulse::{AxisScaling, ServoConfig, StepperConfig};
use pingpong_core::robot::GantryLimits;

use crate::config::{Drive, SimConfig};

use crate::gantry::{AxisCommand, AxisCommands};
use pingpong_core::robot::Axis;

/// The controller's tick, µs (1 kHz, one world step of the default configuration).
pub const TICK_US: u32 = 1000;

/// Servo command acceleration limit, as a multiple of the controller's `acc_max` (room for
/// the position correction on top of the planned acceleration).
pub const SERVO_ACCEL_FACTOR: f64 = 2.0;

/// Servo command counts per axis unit (the motion card's encoder scale; the world does not
/// quantise, so it only sets `counts_per_s`).
pub const SERVO_COUNTS_PER_UNIT: f64 = 1e6;

/// Why the world and the controller do not fit together.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum DriveMismatch {
    /// The world's step is not the controller's tick.
    Tick {
        /// The world's `dt_us`.
        dt_us: u32,
    },
    /// A controller axis limit is outside the world's.
    Limits {
        /// The axis.
        axis: Axis,
        /// What does not fit.
        what: &'static str,
    },
    /// The core refused the derived drive configuration.
    Core(String),
}

impl core::fmt::Display for DriveMismatch {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            DriveMismatch::Tick { dt_us } => write!(
                f,
                "the world steps every {dt_us} µs but the controller ticks every {TICK_US} µs"
            ),
            DriveMismatch::Limits { axis, what } => write!(
                f,
                "axis {}: the controller's {what} is outside the world's",
                axis.name()
            ),
            DriveMismatch::Core(e) => write!(f, "drive configuration: {e}"),
        }
    }
}

impl std::error::Error for DriveMismatch {}

/// The core's drive configuration for the world's gantry, with the controller's limits for
/// the servo commands.
pub fn drive_config(
    sim: &SimConfig,
    limits: &GantryLimits<f64>,
) -> Result<DriveConfig<f64>, DriveMismatch> {
    if sim.dt_us != TICK_US {
        return Err(DriveMismatch::Tick { dt_us: sim.dt_us });
    }
    let dt_s = sim.dt_s();
    let axes = Axis::ALL.map(|a| {
        let lim = limits.axes[a.index()];
        match sim.gantry.axis(a).drive {
            Drive::Stepper(s) => AxisDriveConfig::Stepper(StepperAxisConfig {
                scaling: AxisScaling {
                    full_steps_per_rev: 1,
                    microsteps: 1,
                    gear_ratio: 1.0,
                    units_per_rev: s.units_per_step,
                    invert: s.direction < 0,
                },
                timing: StepperConfig::default(),
            }),
            Drive::Servo(s) => AxisDriveConfig::Servo(ServoAxisConfig {
                servo: ServoConfig::new(
                    lim.vel_max,
                    SERVO_ACCEL_FACTOR * lim.acc_max,
                    AxisScaling::from_steps_per_unit(SERVO_COUNTS_PER_UNIT),
                ),
                delay_s: f64::from(s.delay_steps) * dt_s,
                time_constant_s: s.time_constant_s,
            }),
        }
    });
    let cfg = DriveConfig {
        axes,
        period_us: TICK_US,
    };
    cfg.validate()
        .map_err(|e| DriveMismatch::Core(e.to_string()))?;
    Ok(cfg)
}

/// Refuses controller limits outside the world's travel or speed limits.
pub fn check_limits(sim: &SimConfig, limits: &GantryLimits<f64>) -> Result<(), DriveMismatch> {
    for a in Axis::ALL {
        let w = sim.gantry.axis(a);
        let c = &limits.axes[a.index()];
        let bad = |what| Err(DriveMismatch::Limits { axis: a, what });
        // Equal limits computed two ways (60° as π/3 or as a degree conversion) may differ
        // in the last bit.
        let tol = 1e-9;
        if c.min < w.min - tol || c.max > w.max + tol {
            return bad("travel");
        }
        if c.vel_max > w.max_speed + tol {
            return bad("speed limit");
        }
    }
    Ok(())
}

/// The world's commands for the core's outputs.
pub fn axis_commands(outputs: &[AxisOutput<f64>; 5]) -> AxisCommands {
    AxisCommands(outputs.map(|o| match o {
        AxisOutput::Steps(n) => AxisCommand::StepperSteps(n),
        AxisOutput::Velocity(c) => AxisCommand::ServoVelocity(c.velocity),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The core's scaling counts exactly the world's steps (0 steps = coordinate 0).
    #[test]
    fn both_sides_count_the_same_steps() {
        let sim = SimConfig::default();
        let cfg = drive_config(&sim, &GantryLimits::default()).expect("fits");
        for a in Axis::ALL {
            match (sim.gantry.axis(a).drive, cfg.axes[a.index()]) {
                (Drive::Stepper(w), AxisDriveConfig::Stepper(c)) => {
                    for k in [-20_000i64, -1, 0, 1, 7, 12_000, 16_000] {
                        let x = w.position_of(k);
                        assert!((c.scaling.to_steps(x) - k as f64).abs() < 1e-6, "{a:?} {k}");
                        assert_eq!(w.steps_for(x), k);
                    }
                }
                (Drive::Servo(w), AxisDriveConfig::Servo(c)) => {
                    assert!((c.delay_s - 0.001 * f64::from(w.delay_steps)).abs() < 1e-12);
                    assert_eq!(c.time_constant_s, w.time_constant_s);
                }
                _ => panic!("drive kinds differ on {a:?}"),
            }
        }
        let mut inv = sim.clone();
        if let Drive::Stepper(s) = &mut inv.gantry.axes[2].drive {
            s.direction = -1;
        }
        let c = drive_config(&inv, &GantryLimits::default()).expect("fits");
        let AxisDriveConfig::Stepper(z) = c.axes[2] else {
            panic!("Z is a stepper");
        };
        assert!((z.scaling.to_steps(0.3) + 12_000.0).abs() < 1e-6);
    }

    #[test]
    fn mismatches_are_refused() {
        let mut sim = SimConfig::default();
        assert!(check_limits(&sim, &GantryLimits::default()).is_ok());
        let mut lim = GantryLimits::<f64>::default();
        lim.axes[1].vel_max = 5.0;
        assert!(matches!(
            check_limits(&sim, &lim),
            Err(DriveMismatch::Limits { axis: Axis::Y, .. })
        ));
        sim.dt_us = 500;
        assert_eq!(
            drive_config(&sim, &GantryLimits::default()),
            Err(DriveMismatch::Tick { dt_us: 500 })
        );
    }
}
