//! The gantry: per-axis travel, speed limit and drive, the links, the home pose
//! ([`GantryConfig`]).

use serde::{Deserialize, Serialize};

use super::{ConfigError, check, check3};

use pingpong_core::robot::Axis;

/// The gantry: per-axis travel, speed limit and drive; link masses; home pose.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GantryConfig {
    /// Per axis, in [`Axis`] order (X, Y, Z, S, P).
    pub axes: [AxisConfig; 5],
    /// The moving links, in [`Axis`] order: the link each axis moves (the chain is
    /// base → Y → X → Z → S → P, so Y carries every other link).
    pub links: [LinkConfig; 5],
    /// The pose at which the gantry starts, frame M, in [`Axis`] order.
    pub home: [f64; 5],
}

impl Default for GantryConfig {
    fn default() -> Self {
        // ±60°: the controller's default travel (`GantryLimits::su_table1`), bit for bit.
        let sixty = core::f64::consts::FRAC_PI_3;
        let gear_step = core::f64::consts::TAU / (200.0 * 8.0 * 5.0);
        let wrist = |lim: f64| AxisConfig {
            min: -lim,
            max: lim,
            max_speed: 12.0,
            travel_tolerance: 5e-3,
            end_stop_margin: 0.05,
            drive: Drive::Stepper(StepperDrive {
                units_per_step: gear_step,
                full_step: gear_step * 8.0,
                holding_force: 2.0,
                corner_speed: 4.0,
                damping_ratio: 0.7,
                stall_full_steps: 2.0,
                direction: 1,
            }),
        };
        Self {
            axes: [
                AxisConfig {
                    min: -0.8,
                    max: 0.8,
                    max_speed: 3.5,
                    travel_tolerance: 5e-4,
                    end_stop_margin: 0.02,
                    drive: Drive::Servo(ServoDrive {
                        time_constant_s: 0.004,
                        max_force: 250.0,
                        max_speed_command: 5.0,
                        delay_steps: 1,
                    }),
                },
                AxisConfig {
                    min: 0.0,
                    max: 1.5,
                    max_speed: 4.0,
                    travel_tolerance: 5e-4,
                    end_stop_margin: 0.02,
                    drive: Drive::Servo(ServoDrive {
                        time_constant_s: 0.004,
                        max_force: 500.0,
                        max_speed_command: 5.0,
                        delay_steps: 1,
                    }),
                },
                AxisConfig {
                    min: 0.2,
                    max: 0.4,
                    max_speed: 1.0,
                    travel_tolerance: 5e-4,
                    end_stop_margin: 0.02,
                    drive: Drive::Stepper(StepperDrive {
                        units_per_step: 25e-6,
                        full_step: 200e-6,
                        holding_force: 190.0,
                        corner_speed: 0.25,
                        damping_ratio: 0.7,
                        stall_full_steps: 2.0,
                        direction: 1,
                    }),
                },
                wrist(sixty),
                wrist(sixty),
            ],
            links: [
                // X carriage (carries Z, S, P): on the beam, 15 cm behind the paddle.
                LinkConfig {
                    mass_kg: 2.0,
                    inertia_kg_m2: [0.01, 0.01, 0.01],
                    occluder: LinkBox {
                        half_extents_m: [0.08, 0.06, 0.06],
                        centre_m: [0.0, -0.15, 2.0],
                    },
                },
                // Y: the beam across the table, 2 m above it (an overhead frame), and its two
                // carriages.
                LinkConfig {
                    mass_kg: 5.0,
                    inertia_kg_m2: [0.5, 0.5, 0.5],
                    occluder: LinkBox {
                        half_extents_m: [1.0, 0.04, 0.04],
                        centre_m: [0.0, -0.15, 2.0],
                    },
                },
                // Z slide: a 4 cm square mast from 5 cm above the paddle's centre up through
                // the carriage (1.75 m: it reaches the beam at the lowest Z).
                LinkConfig {
                    mass_kg: 1.0,
                    inertia_kg_m2: [0.005, 0.005, 0.005],
                    occluder: LinkBox {
                        half_extents_m: [0.02, 0.02, 0.875],
                        centre_m: [0.0, -0.15, 0.925],
                    },
                },
                // Wrist yaw body with the pitch stepper (the arm from the slide).
                LinkConfig {
                    mass_kg: 0.3,
                    inertia_kg_m2: [4e-4, 4e-4, 3e-4],
                    occluder: LinkBox {
                        half_extents_m: [0.02, 0.07, 0.02],
                        centre_m: [0.0, -0.08, 0.0],
                    },
                },
                // The paddle (0.2 kg disc, r = 75 mm): m r²/4 in its plane, m r²/2 about
                // its normal (local y). Its occluder is the disc itself (`PaddleConfig`).
                LinkConfig {
                    mass_kg: 0.2,
                    inertia_kg_m2: [2.8e-4, 5.6e-4, 2.8e-4],
                    occluder: LinkBox::NONE,
                },
            ],
            // The core planner's `DEFAULT_HOME`.
            home: [0.0, 0.3, 0.3, 0.0, 0.0],
        }
    }
}

impl GantryConfig {
    /// Order of the links in the kinematic chain from the base.
    pub const CHAIN: [Axis; 5] = [Axis::Y, Axis::X, Axis::Z, Axis::S, Axis::P];

    /// The axis's configuration.
    pub fn axis(&self, a: Axis) -> &AxisConfig {
        &self.axes[a.index()]
    }

    /// Mass moved by a prismatic axis (its link and every link after it in the chain), kg;
    /// for a revolute axis, the moment of inertia about it at home (its link and the
    /// links after it, principal values about the joint's axis), kg·m².
    pub fn carried(&self, a: Axis) -> f64 {
        let pos = Self::CHAIN.iter().position(|&c| c == a).unwrap_or(0);
        let after = &Self::CHAIN[pos..];
        match a {
            Axis::S => after
                .iter()
                .map(|&c| self.links[c.index()].inertia_kg_m2[2])
                .sum(),
            Axis::P => after
                .iter()
                .map(|&c| self.links[c.index()].inertia_kg_m2[0])
                .sum(),
            _ => after.iter().map(|&c| self.links[c.index()].mass_kg).sum(),
        }
    }

    pub(super) fn validate(&self) -> Result<(), ConfigError> {
        for a in Axis::ALL {
            let c = self.axis(a);
            c.validate(a)?;
            let h = self.home[a.index()];
            if !h.is_finite() {
                return Err(ConfigError::NonFinite("gantry.home"));
            }
            if h < c.min || h > c.max {
                return Err(ConfigError::Inconsistent("gantry.home outside the travel"));
            }
            let l = &self.links[a.index()];
            check(l.mass_kg, 1e-3, 100.0, "gantry.links.mass_kg")?;
            check3(&l.inertia_kg_m2, 1e-7, 100.0, "gantry.links.inertia_kg_m2")?;
            l.occluder.validate()?;
        }
        Ok(())
    }
}

/// One moving link.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LinkConfig {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Principal moments of inertia about the link's centre (local x, y, z), kg·m².
    pub inertia_kg_m2: [f64; 3],
    /// The link's outline for the stereo camera's occlusion test (it has no collider:
    /// nothing collides with the links).
    pub occluder: LinkBox,
}

impl Default for LinkConfig {
    fn default() -> Self {
        Self {
            mass_kg: 1.0,
            inertia_kg_m2: [0.01; 3],
            occluder: LinkBox::NONE,
        }
    }
}

/// A box fixed to a link, in the link's frame (its origin is the joint's anchor: the
/// paddle's centre for X, Z, S and P, `(0, Y − 1.37, 0)` of frame T for Y; axes of frame T
/// at S = P = 0), m. Zero half-extents: no box.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LinkBox {
    /// Half-extents along the link's x, y, z, m.
    pub half_extents_m: [f64; 3],
    /// Centre in the link's frame, m.
    pub centre_m: [f64; 3],
}

impl LinkBox {
    /// No box.
    pub const NONE: LinkBox = LinkBox {
        half_extents_m: [0.0; 3],
        centre_m: [0.0; 3],
    };

    /// `true` when the box has a volume.
    pub fn is_some(&self) -> bool {
        self.half_extents_m.iter().all(|&h| h > 0.0)
    }

    fn validate(&self) -> Result<(), ConfigError> {
        check3(
            &self.half_extents_m,
            0.0,
            5.0,
            "gantry.links.occluder.half_extents_m",
        )?;
        check3(&self.centre_m, -5.0, 5.0, "gantry.links.occluder.centre_m")
    }
}

impl Default for LinkBox {
    fn default() -> Self {
        Self::NONE
    }
}

/// One axis: travel, speed limit, tolerance of the limit monitor, and its drive.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisConfig {
    /// Lower end of the travel, m or rad (frame M).
    pub min: f64,
    /// Upper end of the travel, m or rad.
    pub max: f64,
    /// Speed limit, m/s or rad/s.
    pub max_speed: f64,
    /// A position beyond the travel by more than this counts as a violation, m or rad.
    pub travel_tolerance: f64,
    /// The mechanical end stops (rapier joint limits) sit this far beyond the travel.
    pub end_stop_margin: f64,
    /// How the axis is driven.
    pub drive: Drive,
}

/// Speeds above `max_speed · (1 + SPEED_TOLERANCE)` count as violations.
pub const SPEED_TOLERANCE: f64 = 0.02;

impl AxisConfig {
    pub(crate) fn validate(&self, a: Axis) -> Result<(), ConfigError> {
        let span = if a.is_rotary() { 3.2 } else { 3.0 };
        check(self.min, -span, span, "gantry.axes.min")?;
        check(self.max, -span, span, "gantry.axes.max")?;
        if self.min >= self.max {
            return Err(ConfigError::Inconsistent("gantry.axes min >= max"));
        }
        check(self.max_speed, 1e-3, 50.0, "gantry.axes.max_speed")?;
        check(
            self.travel_tolerance,
            0.0,
            0.1,
            "gantry.axes.travel_tolerance",
        )?;
        check(
            self.end_stop_margin,
            1e-3,
            0.5,
            "gantry.axes.end_stop_margin",
        )?;
        self.drive.validate()
    }
}

/// An axis's drive.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Drive {
    /// Position by step count (open loop).
    Stepper(StepperDrive),
    /// Velocity command to a servo drive.
    Servo(ServoDrive),
}

impl Drive {
    fn validate(&self) -> Result<(), ConfigError> {
        match self {
            Drive::Stepper(s) => s.validate(),
            Drive::Servo(s) => s.validate(),
        }
    }
}

/// A stepper: the rotor follows the commanded microstep like a spring whose small-angle
/// stiffness is the detent slope `k = F_hold · (π/2) / full_step`, damped by the driver
/// (`d = 2 ζ √(k m)`), with the available force falling as `F_hold · v_c / |v|` above the
/// corner speed `v_c` (a constant-power torque curve).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepperDrive {
    /// Axis motion per (micro)step, m or rad: the command's scale.
    pub units_per_step: f64,
    /// Axis motion per full step of the motor, m or rad (the detent period / 4).
    pub full_step: f64,
    /// Holding force (N) or torque (N·m) at the axis.
    pub holding_force: f64,
    /// Speed above which the available force falls as 1/|v|, m/s or rad/s.
    pub corner_speed: f64,
    /// Damping ratio of the rotor's spring (the driver's damping).
    pub damping_ratio: f64,
    /// A lag beyond this many full steps is reported as a stall (a real stepper would
    /// lose steps there; the sim keeps following and reports it).
    pub stall_full_steps: f64,
    /// +1 or −1: the sign of the axis motion for a positive step count.
    pub direction: i8,
}

impl StepperDrive {
    /// The small-angle stiffness, N/m or N·m/rad.
    pub fn stiffness(&self) -> f64 {
        self.holding_force * core::f64::consts::FRAC_PI_2 / self.full_step
    }

    /// The force available at speed `v`.
    pub fn force_at(&self, v: f64) -> f64 {
        let v = v.abs();
        if v <= self.corner_speed {
            self.holding_force
        } else {
            self.holding_force * self.corner_speed / v
        }
    }

    /// The axis position of a step count.
    pub fn position_of(&self, steps: i64) -> f64 {
        steps as f64 * self.units_per_step * f64::from(self.direction)
    }

    /// The step count nearest to an axis position.
    pub fn steps_for(&self, pos: f64) -> i64 {
        (pos / (self.units_per_step * f64::from(self.direction))).round() as i64
    }

    fn validate(&self) -> Result<(), ConfigError> {
        check(self.units_per_step, 1e-9, 0.1, "stepper.units_per_step")?;
        check(self.full_step, 1e-8, 1.0, "stepper.full_step")?;
        if self.full_step < self.units_per_step {
            return Err(ConfigError::Inconsistent(
                "stepper.full_step < units_per_step",
            ));
        }
        check(self.holding_force, 1e-3, 1e5, "stepper.holding_force")?;
        check(self.corner_speed, 1e-3, 100.0, "stepper.corner_speed")?;
        check(self.damping_ratio, 0.0, 10.0, "stepper.damping_ratio")?;
        check(
            self.stall_full_steps,
            0.5,
            100.0,
            "stepper.stall_full_steps",
        )?;
        if self.direction != 1 && self.direction != -1 {
            return Err(ConfigError::OutOfRange("stepper.direction (+1 or -1)"));
        }
        Ok(())
    }
}

/// A servo drive in velocity mode: the command reaches the drive `delay_steps` world
/// steps later (the motion card's cycle) and is clamped to `max_speed_command`; the
/// velocity loop is a first-order response with time constant τ (`d = m_carried / τ`)
/// whose force saturates at `max_force`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoDrive {
    /// Time constant of the velocity loop, s.
    pub time_constant_s: f64,
    /// Peak force (N) or torque (N·m) of the drive.
    pub max_force: f64,
    /// The drive clamps velocity commands to ±this, m/s or rad/s.
    pub max_speed_command: f64,
    /// Transport delay of a command, world steps.
    pub delay_steps: u32,
}

impl ServoDrive {
    fn validate(&self) -> Result<(), ConfigError> {
        check(self.time_constant_s, 1e-4, 1.0, "servo.time_constant_s")?;
        check(self.max_force, 1e-3, 1e5, "servo.max_force")?;
        check(
            self.max_speed_command,
            1e-3,
            100.0,
            "servo.max_speed_command",
        )?;
        if self.delay_steps > 100 {
            return Err(ConfigError::OutOfRange("servo.delay_steps (≤ 100)"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::SimConfig;

    #[test]
    fn carried_masses_follow_the_chain() {
        let g = GantryConfig::default();
        assert!((g.carried(Axis::Y) - 8.5).abs() < 1e-12);
        assert!((g.carried(Axis::X) - 3.5).abs() < 1e-12);
        assert!((g.carried(Axis::Z) - 1.5).abs() < 1e-12);
        assert!((g.carried(Axis::S) - (3e-4 + 2.8e-4)).abs() < 1e-12);
        assert!((g.carried(Axis::P) - 2.8e-4).abs() < 1e-12);
    }

    #[test]
    fn stepper_scaling() {
        let Drive::Stepper(z) = SimConfig::default().gantry.axes[2].drive else {
            panic!("Z is a stepper by default");
        };
        assert_eq!(z.steps_for(0.3), 12_000);
        assert!((z.position_of(12_000) - 0.3).abs() < 1e-12);
        assert!((z.stiffness() - 190.0 * core::f64::consts::FRAC_PI_2 / 2e-4).abs() < 1e-6);
        assert_eq!(z.force_at(0.5), 95.0);
    }
}
