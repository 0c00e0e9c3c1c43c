//! The world's configuration: plain serde-able values with defaults and validation.
//!
//! Every struct is `#[serde(default)]`, so a JSON file names only what it changes, and
//! `deny_unknown_fields`, so a misspelt key is an error rather than a silent default.
//! [`SimConfig::validate`] checks everything once, at [`crate::World::new`]; the stepping
//! loop then never fails. Units are SI (m, s, kg, N, rad) unless a name says otherwise
//! (`_us` = microseconds). Frames: T (table) for the ball, the camera and the referee; M
//! (robot, M = T shifted by (0, −1.37, 0)) for the gantry's axes.

use serde::{Deserialize, Serialize};

use pingpong_core::ball::{BallModel, BallParams, BounceParams, Table};

/// Why a configuration was refused: the offending field and what is wrong with it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ConfigError {
    /// The named value is NaN or infinite.
    NonFinite(&'static str),
    /// The named value is outside its accepted range.
    OutOfRange(&'static str),
    /// The named values contradict each other (e.g. min ≥ max).
    Inconsistent(&'static str),
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ConfigError::NonFinite(n) => write!(f, "{n} is not finite"),
            ConfigError::OutOfRange(n) => write!(f, "{n} is out of range"),
            ConfigError::Inconsistent(n) => write!(f, "{n} is inconsistent"),
        }
    }
}

impl std::error::Error for ConfigError {}

pub(crate) fn check(x: f64, lo: f64, hi: f64, name: &'static str) -> Result<(), ConfigError> {
    if !x.is_finite() {
        return Err(ConfigError::NonFinite(name));
    }
    if x < lo || x > hi {
        return Err(ConfigError::OutOfRange(name));
    }
    Ok(())
}

fn check3(v: &[f64; 3], lo: f64, hi: f64, name: &'static str) -> Result<(), ConfigError> {
    v.iter().try_for_each(|&x| check(x, lo, hi, name))
}

/// The five axes of the gantry, in the order of every per-axis array.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Axis {
    /// Prismatic, across the table (X_M = x_T), m.
    X = 0,
    /// Prismatic, along the table toward the opponent (Y_M = y_T + 1.37), m.
    Y = 1,
    /// Prismatic, up (Z_M = z_T), m.
    Z = 2,
    /// Revolute yaw about +Z_M, rad.
    S = 3,
    /// Revolute pitch about the yawed X axis, rad.
    P = 4,
}

impl Axis {
    /// All axes in array order.
    pub const ALL: [Axis; 5] = [Axis::X, Axis::Y, Axis::Z, Axis::S, Axis::P];

    /// Index into the per-axis arrays.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// `true` for the revolute axes S and P.
    pub const fn is_rotary(self) -> bool {
        matches!(self, Axis::S | Axis::P)
    }

    /// The axis's letter.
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

/// Everything the world needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    /// The world's fixed step, µs (gantry, ball and camera are scheduled on this grid).
    pub dt_us: u32,
    /// The truth ball: nominal physics and integration.
    pub ball: BallConfig,
    /// The paddle and its rubber.
    pub paddle: PaddleConfig,
    /// The rapier gantry.
    pub gantry: GantryConfig,
    /// The stereo camera.
    pub vision: VisionConfig,
    /// Per-trial draws of the ball's physics around the nominal values.
    pub randomise: Randomisation,
    /// The referee.
    pub referee: RefereeConfig,
    /// The parametric launcher.
    pub launcher: LauncherConfig,
    /// The opponent returning the robot's balls (rallies).
    pub opponent: OpponentConfig,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt_us: 1000,
            ball: BallConfig::default(),
            paddle: PaddleConfig::default(),
            gantry: GantryConfig::default(),
            vision: VisionConfig::default(),
            randomise: Randomisation::default(),
            referee: RefereeConfig::default(),
            launcher: LauncherConfig::default(),
            opponent: OpponentConfig::default(),
        }
    }
}

impl SimConfig {
    /// The step, s.
    pub fn dt_s(&self) -> f64 {
        f64::from(self.dt_us) * 1e-6
    }

    /// Checks every part.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(100..=10_000).contains(&self.dt_us) {
            return Err(ConfigError::OutOfRange("dt_us (100…10000)"));
        }
        self.ball.validate()?;
        self.paddle.validate()?;
        self.gantry.validate()?;
        self.vision.validate()?;
        self.randomise.validate()?;
        self.referee.validate()?;
        self.launcher.validate()?;
        self.opponent.validate()
    }

    /// Reads a JSON configuration (missing keys take their defaults) and validates it.
    pub fn from_json(text: &str) -> Result<Self, String> {
        let c: SimConfig = serde_json::from_str(text).map_err(|e| e.to_string())?;
        c.validate().map_err(|e| e.to_string())?;
        Ok(c)
    }
}

/// The truth ball's nominal physics (the values that match the MuJoCo fixture) and its
/// integration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BallConfig {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Radius, m.
    pub radius_m: f64,
    /// Gravity, m/s² (along −z).
    pub gravity_m_s2: f64,
    /// Quadratic drag k_d, 1/m.
    pub drag_per_m: f64,
    /// Stokes drag c_v, 1/s.
    pub stokes_per_s: f64,
    /// Magnus coefficient k_m.
    pub magnus: f64,
    /// Spin decay c_w, 1/s.
    pub spin_decay_per_s: f64,
    /// Table restitution e.
    pub table_restitution: f64,
    /// Table friction μ.
    pub table_friction: f64,
    /// Cap of the tangential impulse ratio α.
    pub table_alpha_max: f64,
    /// Lever factor λ of the contact point.
    pub table_lever: f64,
    /// Contact dwell before take-off, s.
    pub table_dwell_s: f64,
    /// RK4 sub-steps per world step (4 → 0.25 ms at dt = 1 ms).
    pub substeps: u32,
    /// The ball is dead once its centre leaves `|x| ≤ a[0]`, `|y| ≤ a[1]`, `z ≤ a[2]`, m.
    pub arena_half_extent_m: [f64; 3],
}

impl Default for BallConfig {
    /// DeepMind's MuJoCo model reduced as in `physics.md`: the core's defaults.
    fn default() -> Self {
        let b = BallParams::<f64>::default();
        let t = BounceParams::<f64>::default();
        Self {
            mass_kg: b.mass_kg,
            radius_m: b.radius_m,
            gravity_m_s2: b.gravity_m_s2,
            drag_per_m: b.drag_per_m,
            stokes_per_s: b.stokes_per_s,
            magnus: b.magnus,
            spin_decay_per_s: b.spin_decay_per_s,
            table_restitution: t.restitution,
            table_friction: t.friction,
            table_alpha_max: t.alpha_max,
            table_lever: t.lever,
            table_dwell_s: t.dwell_s,
            substeps: 4,
            arena_half_extent_m: [4.0, 6.0, 6.0],
        }
    }
}

impl BallConfig {
    /// The nominal model in the core's types.
    pub fn model(&self) -> BallModel<f64> {
        BallModel {
            ball: BallParams {
                mass_kg: self.mass_kg,
                radius_m: self.radius_m,
                gravity_m_s2: self.gravity_m_s2,
                drag_per_m: self.drag_per_m,
                stokes_per_s: self.stokes_per_s,
                magnus: self.magnus,
                spin_decay_per_s: self.spin_decay_per_s,
            },
            bounce: BounceParams {
                restitution: self.table_restitution,
                friction: self.table_friction,
                alpha_max: self.table_alpha_max,
                lever: self.table_lever,
                dwell_s: self.table_dwell_s,
            },
            table: Table::default(),
        }
    }

    fn validate(&self) -> Result<(), ConfigError> {
        self.model()
            .validate()
            .map_err(|_| ConfigError::OutOfRange("ball physics (see BallModel::validate)"))?;
        if !(1..=64).contains(&self.substeps) {
            return Err(ConfigError::OutOfRange("ball.substeps (1…64)"));
        }
        check3(
            &self.arena_half_extent_m,
            1.0,
            100.0,
            "ball.arena_half_extent_m",
        )
    }
}

/// The paddle: a thin disc (a parry cylinder) with a rubber impact model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PaddleConfig {
    /// Radius of the disc, m (15 cm diameter).
    pub radius_m: f64,
    /// Half of the blade + rubbers thickness, m.
    pub half_thickness_m: f64,
    /// The rubber.
    pub rubber: RubberParams,
}

impl Default for PaddleConfig {
    fn default() -> Self {
        Self {
            radius_m: 0.075,
            half_thickness_m: 0.005,
            rubber: RubberParams::default(),
        }
    }
}

impl PaddleConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        check(self.radius_m, 0.02, 0.3, "paddle.radius_m")?;
        check(
            self.half_thickness_m,
            0.001,
            0.03,
            "paddle.half_thickness_m",
        )?;
        self.rubber.validate()
    }
}

/// The rubber's impact model (see [`crate::paddle`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RubberParams {
    /// Normal restitution ε of the ball on the rubber (relative normal velocity reversed
    /// and scaled by ε).
    pub restitution: f64,
    /// Coulomb friction μ of the ball on the rubber.
    pub friction: f64,
    /// Cap of the tangential impulse ratio α (2/5: a hollow shell leaves rolling).
    pub alpha_max: f64,
}

impl Default for RubberParams {
    /// ε = 0.80 (between MPI's 0.78 and the ~0.85 of modern rubbers at moderate speed);
    /// μ = 0.6 (inverted rubber grips: most strokes reach the rolling limit); α_max = 2/5.
    fn default() -> Self {
        Self {
            restitution: 0.80,
            friction: 0.6,
            alpha_max: 0.4,
        }
    }
}

impl RubberParams {
    fn validate(&self) -> Result<(), ConfigError> {
        check(self.restitution, 0.0, 1.0, "paddle.rubber.restitution")?;
        check(self.friction, 0.0, 3.0, "paddle.rubber.friction")?;
        check(self.alpha_max, 0.0, 1.0, "paddle.rubber.alpha_max")
    }
}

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
        let sixty = 60f64.to_radians();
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

    fn validate(&self) -> Result<(), ConfigError> {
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
    fn validate(&self, a: Axis) -> Result<(), ConfigError> {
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

/// Which camera model turns the true ball into measured positions ([`crate::vision`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VisionModel {
    /// Gaussian noise of σ `noise_sigma_m` per axis of frame T on the true centre.
    #[default]
    Isotropic,
    /// Pinhole cameras ([`StereoConfig`]): pixel noise, exposure, per-camera clock
    /// offsets, field of view and occlusion; the position is triangulated.
    Stereo,
}

impl VisionModel {
    /// The name as written in configurations.
    pub const fn as_str(self) -> &'static str {
        match self {
            VisionModel::Isotropic => "isotropic",
            VisionModel::Stereo => "stereo",
        }
    }
}

/// The camera system: the frame schedule, faults and latency shared by both models, and
/// the model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VisionConfig {
    /// The camera model.
    pub model: VisionModel,
    /// Frame period, µs (10 000 = 100 Hz).
    pub period_us: u32,
    /// Time of the first frame after the world's start, µs.
    pub phase_us: u32,
    /// Capture-to-delivery latency, µs.
    pub latency_us: u32,
    /// Isotropic model: Gaussian position noise per axis of frame T, m.
    pub noise_sigma_m: [f64; 3],
    /// Probability that a frame is lost.
    pub drop_probability: f64,
    /// Probability that a delivered frame is an outlier (a wrong blob).
    pub outlier_probability: f64,
    /// An outlier is off the truth by a random direction times U(min, max), m.
    pub outlier_min_m: f64,
    /// See `outlier_min_m`.
    pub outlier_max_m: f64,
    /// Gaussian jitter of the true capture instant about the frame's timestamp, µs
    /// (clipped at ±3σ and at a quarter period).
    pub jitter_sigma_us: f64,
    /// Added to every timestamp: the camera clock's epoch, µs.
    pub clock_offset_us: u64,
    /// Isotropic model: the ball is seen only inside this box of frame T: `[min, max]`, m
    /// (the stereo model sees what its cameras see).
    pub field_of_view_m: [[f64; 3]; 2],
    /// Every delivered frame carries its measurement covariance (stereo: the
    /// triangulation's, first order; isotropic: `diag(σ²)` when every σ > 0).
    pub provides_covariance: bool,
    /// The stereo model's cameras.
    pub stereo: StereoConfig,
}

impl Default for VisionConfig {
    fn default() -> Self {
        Self {
            model: VisionModel::Isotropic,
            period_us: 10_000,
            phase_us: 0,
            latency_us: 20_000,
            noise_sigma_m: [0.002; 3],
            drop_probability: 0.01,
            outlier_probability: 0.005,
            outlier_min_m: 0.05,
            outlier_max_m: 0.5,
            jitter_sigma_us: 50.0,
            clock_offset_us: 0,
            field_of_view_m: [[-1.5, -2.6, -0.1], [1.5, 2.6, 2.5]],
            provides_covariance: false,
            stereo: StereoConfig::default(),
        }
    }
}

impl VisionConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        if !(1000..=1_000_000).contains(&self.period_us) {
            return Err(ConfigError::OutOfRange("vision.period_us (1000…1000000)"));
        }
        if self.phase_us >= self.period_us {
            return Err(ConfigError::Inconsistent("vision.phase_us >= period_us"));
        }
        if self.latency_us > 1_000_000 {
            return Err(ConfigError::OutOfRange("vision.latency_us (≤ 1 s)"));
        }
        check3(&self.noise_sigma_m, 0.0, 0.5, "vision.noise_sigma_m")?;
        check(self.drop_probability, 0.0, 1.0, "vision.drop_probability")?;
        check(
            self.outlier_probability,
            0.0,
            1.0,
            "vision.outlier_probability",
        )?;
        check(self.outlier_min_m, 0.0, 10.0, "vision.outlier_min_m")?;
        check(self.outlier_max_m, 0.0, 10.0, "vision.outlier_max_m")?;
        if self.outlier_min_m > self.outlier_max_m {
            return Err(ConfigError::Inconsistent(
                "vision.outlier_min_m > outlier_max_m",
            ));
        }
        check(
            self.jitter_sigma_us,
            0.0,
            10_000.0,
            "vision.jitter_sigma_us",
        )?;
        let [lo, hi] = &self.field_of_view_m;
        check3(lo, -100.0, 100.0, "vision.field_of_view_m")?;
        check3(hi, -100.0, 100.0, "vision.field_of_view_m")?;
        if (0..3).any(|i| lo[i] >= hi[i]) {
            return Err(ConfigError::Inconsistent(
                "vision.field_of_view_m min >= max",
            ));
        }
        self.stereo.validate()
    }
}

/// The stereo model's rig (`docs/simulator.md`, "The camera").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StereoConfig {
    /// Two or more pinhole cameras.
    pub cameras: Vec<CameraConfig>,
    /// A camera whose line of sight to the ball's centre crosses the table top, a gantry
    /// link's box or the paddle does not see the ball (parry ray casts).
    pub occlusion: bool,
}

/// How much of the ball's path the world keeps for the stereo cameras' exposures, µs:
/// more than the longest reach of an exposure from its frame's exposure instant (clock
/// offset ≤ 5 ms plus half an exposure ≤ 2.5 ms) and a world step.
pub const PATH_HISTORY_US: u64 = 20_000;

impl Default for StereoConfig {
    /// Two cameras 1.03 m behind the robot's end line, 2.5 m above the table, 1.8 m
    /// apart, both aimed at (0, −0.2, 0.2) of frame T: 2.8 m from the strike region, 3.4 m
    /// from the table's centre, 4.5 m from the far end. 1280 × 1024 px, f = 900 px
    /// (71° × 59°: the table, 0.6 m above it and 4 cm beyond its sides are on both images),
    /// σ 0.5 px, exposure 1 ms, in sync.
    fn default() -> Self {
        let cam = |x: f64| CameraConfig {
            position_m: [x, -2.4, 2.5],
            look_at_m: [0.0, -0.2, 0.2],
            focal_px: 900.0,
            resolution_px: [1280, 1024],
            pixel_noise_px: 0.5,
            clock_offset_us: 0.0,
            exposure_us: 1000.0,
        };
        Self {
            cameras: vec![cam(-0.9), cam(0.9)],
            occlusion: true,
        }
    }
}

impl StereoConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        if !(2..=8).contains(&self.cameras.len()) {
            return Err(ConfigError::OutOfRange("vision.stereo.cameras (2…8)"));
        }
        self.cameras.iter().try_for_each(CameraConfig::validate)
    }
}

/// One pinhole camera: no distortion, square pixels, the principal point at the image's
/// centre, no roll (its image x axis is horizontal).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraConfig {
    /// Optical centre, frame T, m.
    pub position_m: [f64; 3],
    /// The point on the optical axis at the image's centre, frame T, m.
    pub look_at_m: [f64; 3],
    /// Focal length, px.
    pub focal_px: f64,
    /// Image width and height, px.
    pub resolution_px: [u32; 2],
    /// Gaussian noise σ of each coordinate of the ball's measured centroid, px.
    pub pixel_noise_px: f64,
    /// This camera exposes this long after the frame's exposure instant, µs (a sync
    /// error between the cameras; the frame keeps the shared timestamp).
    pub clock_offset_us: f64,
    /// Exposure time, µs: the measured centroid is the mean of the ball's image over it.
    pub exposure_us: f64,
}

impl Default for CameraConfig {
    fn default() -> Self {
        StereoConfig::default().cameras[0]
    }
}

impl CameraConfig {
    /// Checks the camera (the error names `vision.stereo.cameras.<field> (range)`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        check3(
            &self.position_m,
            -50.0,
            50.0,
            "vision.stereo.cameras.position_m (-50…50)",
        )?;
        check3(
            &self.look_at_m,
            -50.0,
            50.0,
            "vision.stereo.cameras.look_at_m (-50…50)",
        )?;
        let d: f64 = (0..3)
            .map(|i| (self.look_at_m[i] - self.position_m[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        let horizontal =
            (self.look_at_m[0] - self.position_m[0]).hypot(self.look_at_m[1] - self.position_m[1]);
        // The image's x axis is horizontal: the optical axis may not be vertical.
        if d < 0.1 || horizontal < 1e-3 * d {
            return Err(ConfigError::Inconsistent(
                "vision.stereo.cameras.look_at_m (at least 0.1 m away, not straight down or up)",
            ));
        }
        check(
            self.focal_px,
            10.0,
            1e5,
            "vision.stereo.cameras.focal_px (10…100000)",
        )?;
        if self
            .resolution_px
            .iter()
            .any(|&r| !(16..=100_000).contains(&r))
        {
            return Err(ConfigError::OutOfRange(
                "vision.stereo.cameras.resolution_px (16…100000)",
            ));
        }
        check(
            self.pixel_noise_px,
            0.0,
            50.0,
            "vision.stereo.cameras.pixel_noise_px (0…50)",
        )?;
        check(
            self.clock_offset_us,
            -5000.0,
            5000.0,
            "vision.stereo.cameras.clock_offset_us (-5000…5000)",
        )?;
        check(
            self.exposure_us,
            0.0,
            5000.0,
            "vision.stereo.cameras.exposure_us (0…5000)",
        )?;
        Ok(())
    }
}

/// Relative half-widths of the per-trial uniform draws around the nominal values
/// (`x = nominal · (1 + U(−w, w))`; restitutions are capped at 1). The drawn values are
/// recorded with the trial and never shown to the core.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Randomisation {
    /// Off: every trial uses the nominal values.
    pub enabled: bool,
    /// Table restitution e (±1 %: MuJoCo's effective e varies 0.963–0.985 with where the
    /// impact falls in its step, `physics.md`).
    pub table_restitution: f64,
    /// Table friction μ.
    pub table_friction: f64,
    /// Quadratic drag k_d (±5 %: air density and temperature of a hall, ball wear).
    pub drag: f64,
    /// Magnus coefficient k_m.
    pub magnus: f64,
    /// Rubber restitution ε.
    pub paddle_restitution: f64,
    /// Rubber friction μ.
    pub paddle_friction: f64,
}

impl Default for Randomisation {
    fn default() -> Self {
        Self {
            enabled: true,
            table_restitution: 0.01,
            table_friction: 0.2,
            drag: 0.05,
            magnus: 0.1,
            paddle_restitution: 0.04,
            paddle_friction: 0.2,
        }
    }
}

impl Randomisation {
    /// No randomisation: the nominal world.
    pub fn off() -> Self {
        Self {
            enabled: false,
            ..Self::default()
        }
    }

    fn validate(&self) -> Result<(), ConfigError> {
        for (w, n) in [
            (self.table_restitution, "randomise.table_restitution"),
            (self.table_friction, "randomise.table_friction"),
            (self.drag, "randomise.drag"),
            (self.magnus, "randomise.magnus"),
            (self.paddle_restitution, "randomise.paddle_restitution"),
            (self.paddle_friction, "randomise.paddle_friction"),
        ] {
            check(w, 0.0, 0.9, n)?;
        }
        Ok(())
    }
}

/// The referee.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RefereeConfig {
    /// Landing target on the opponent's half, frame T (x, y), m: the landing error is
    /// measured from it.
    pub target_t: [f64; 2],
    /// A stroke still undecided this long after the ball came into play is a time-out, s.
    pub max_stroke_s: f64,
}

impl Default for RefereeConfig {
    fn default() -> Self {
        Self {
            target_t: [0.0, 0.9],
            max_stroke_s: 4.0,
        }
    }
}

impl RefereeConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        check(self.target_t[0], -2.0, 2.0, "referee.target_t")?;
        check(self.target_t[1], -3.0, 3.0, "referee.target_t")?;
        check(self.max_stroke_s, 0.1, 60.0, "referee.max_stroke_s")
    }
}

/// The parametric launcher: balls from the opponent's end aimed at a bounce point on the
/// robot's half with a given speed and spin (all drawn uniformly from the ranges).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LauncherConfig {
    /// Launch position ranges, frame T: `[[x_lo, y_lo, z_lo], [x_hi, y_hi, z_hi]]`, m.
    pub origin_m: [[f64; 3]; 2],
    /// Bounce-point ranges on the robot's half, frame T: `[[x_lo, y_lo], [x_hi, y_hi]]`.
    pub bounce_m: [[f64; 2]; 2],
    /// Launch speed range, m/s.
    pub speed_m_s: [f64; 2],
    /// Spin ranges (ω_x, ω_y, ω_z), rad/s: `[[lo; 3], [hi; 3]]` (ω_x > 0 is topspin for a
    /// ball travelling to −y).
    pub spin_rad_s: [[f64; 3]; 2],
}

impl Default for LauncherConfig {
    fn default() -> Self {
        Self {
            origin_m: [[-0.5, 1.5, 0.15], [0.5, 1.9, 0.4]],
            bounce_m: [[-0.5, -1.1], [0.5, -0.35]],
            speed_m_s: [4.0, 7.0],
            spin_rad_s: [[-60.0, -20.0, -20.0], [100.0, 20.0, 20.0]],
        }
    }
}

impl LauncherConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        let [lo, hi] = &self.origin_m;
        check3(lo, -5.0, 5.0, "launcher.origin_m")?;
        check3(hi, -5.0, 5.0, "launcher.origin_m")?;
        if (0..3).any(|i| lo[i] > hi[i]) || lo[1] <= 0.0 {
            return Err(ConfigError::Inconsistent(
                "launcher.origin_m (lo ≤ hi, on the opponent's side y > 0)",
            ));
        }
        let [bl, bh] = &self.bounce_m;
        if (0..2).any(|i| !bl[i].is_finite() || !bh[i].is_finite() || bl[i] > bh[i])
            || bh[1] >= 0.0
            || bl[1] < -1.37
            || bl[0] < -0.7625
            || bh[0] > 0.7625
        {
            return Err(ConfigError::Inconsistent(
                "launcher.bounce_m (lo ≤ hi, on the robot's half of the table)",
            ));
        }
        check(self.speed_m_s[0], 0.5, 30.0, "launcher.speed_m_s")?;
        check(self.speed_m_s[1], 0.5, 30.0, "launcher.speed_m_s")?;
        if self.speed_m_s[0] > self.speed_m_s[1] {
            return Err(ConfigError::Inconsistent("launcher.speed_m_s lo > hi"));
        }
        let [sl, sh] = &self.spin_rad_s;
        check3(sl, -1000.0, 1000.0, "launcher.spin_rad_s")?;
        check3(sh, -1000.0, 1000.0, "launcher.spin_rad_s")?;
        if (0..3).any(|i| sl[i] > sh[i]) {
            return Err(ConfigError::Inconsistent("launcher.spin_rad_s lo > hi"));
        }
        Ok(())
    }
}

/// The opponent: it returns a ball that landed on its half, hitting it when it comes down
/// to `hit_height_m` (or reaches `hit_y_m`), toward the launcher's bounce region.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OpponentConfig {
    /// Off: balls on the opponent's half are not returned (trials of single strokes).
    pub enabled: bool,
    /// The opponent hits a descending ball at this height above the table, m.
    pub hit_height_m: f64,
    /// …or as soon as it is this far along +y (behind its end line), m.
    pub hit_y_m: f64,
    /// Probability that the opponent misses (the rally ends in its favour of the robot).
    pub miss_probability: f64,
}

impl Default for OpponentConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            hit_height_m: 0.25,
            hit_y_m: 1.7,
            miss_probability: 0.05,
        }
    }
}

impl OpponentConfig {
    fn validate(&self) -> Result<(), ConfigError> {
        check(self.hit_height_m, 0.05, 2.0, "opponent.hit_height_m")?;
        check(self.hit_y_m, 0.5, 4.0, "opponent.hit_y_m")?;
        check(self.miss_probability, 0.0, 1.0, "opponent.miss_probability")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_round_trip() {
        let c = SimConfig::default();
        c.validate().expect("defaults are valid");
        let text = serde_json::to_string(&c).expect("serialise");
        let back = SimConfig::from_json(&text).expect("parse");
        assert_eq!(back, c);
        assert_eq!(SimConfig::from_json("{}").expect("empty = defaults"), c);
    }

    #[test]
    fn refuses_bad_values() {
        assert!(SimConfig::from_json(r#"{"dt_us": 0}"#).is_err());
        assert!(SimConfig::from_json(r#"{"vision": {"drop_probability": 1.5}}"#).is_err());
        assert!(SimConfig::from_json(r#"{"vision": {"nosie_sigma_m": [0,0,0]}}"#).is_err());
        let mut c = SimConfig::default();
        c.gantry.home[2] = 0.1;
        assert_eq!(
            c.validate(),
            Err(ConfigError::Inconsistent("gantry.home outside the travel"))
        );
        let mut c = SimConfig::default();
        c.paddle.rubber.restitution = f64::NAN;
        assert!(matches!(c.validate(), Err(ConfigError::NonFinite(_))));
        let mut c = SimConfig::default();
        c.ball.table_restitution = 1.2;
        assert!(c.validate().is_err());
    }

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
