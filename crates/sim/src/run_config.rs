//! The run configuration: the TOML file shared by `pingpong-sim --config FILE` and
//! `python -m pingpong … --config FILE` (`pingpong._core.parse_config`); `docs/config.md`,
//! `config/default.toml` (every key at its default).
//!
//! Sections: `[sim]` (the seed), `[vision]` (the camera system: model, rate, latency,
//! jitter, drops, outliers, noise, the stereo cameras as `[[vision.cameras]]`),
//! `[estimator]` (every field of the core's `EstimatorParams`), `[randomise]` (the
//! per-trial draws of the truth ball's physics, with a `scale` on every width), `[ball]`
//! (the truth ball's nominal physics), `[paddle]`, `[gantry]` (the five axes' travel, speed
//! and acceleration limits and drives, and the home pose: the world's and the controller's),
//! `[referee]` (the landing target, the time-out), `[controller]` (its ball model),
//! `[strategy]` and `[demo]`.
//!
//! Every section and key is optional (missing ones take the defaults, which are the
//! world's and the controller's); an unknown section or key, a wrong type or an
//! out-of-range value is a [`RunConfigError`] that names the key (`vision.noise_mm`,
//! `gantry.x.drive.max_force`), and for a range its bounds and the value given. This
//! one parser and its validation serve both the Rust CLI and the Python package.

use serde::{Deserialize, Serialize};

use pingpong_core::control::ControllerConfig;
use pingpong_core::estimate::{EstimateError, EstimatorParams};
use pingpong_core::math::{Vec2, Vec3};
use pingpong_core::strike::{DEFAULT_STRIKE_HEIGHT_M, MarginParams, Strategy};

use crate::SimConfig;
use crate::config::{
    BallConfig, CameraConfig, ConfigError, PaddleConfig, Randomisation, RefereeConfig,
    StereoConfig, VisionModel,
};

#[path = "run_config_world.rs"]
mod world;
pub use world::{
    ACCEL_RANGE, AxisName, AxisP, AxisS, AxisSection, AxisX, AxisY, AxisZ, ControllerModel,
    ControllerSection, GantrySection,
};
use world::{BALL_KEYS, PADDLE_KEYS, REFEREE_KEYS};

/// Accepted isotropic camera noise σ per axis, mm (`vision.noise_mm`).
pub const NOISE_MM_RANGE: (f64, f64) = (0.0, 500.0);
/// Accepted probabilities (`vision.drop`, `vision.outliers`).
pub const PROBABILITY_RANGE: (f64, f64) = (0.0, 1.0);
/// Accepted frame rates, Hz (`vision.rate_hz`).
pub const RATE_HZ_RANGE: (f64, f64) = (1.0, 1000.0);
/// Accepted latencies, ms (`vision.latency_ms`).
pub const LATENCY_MS_RANGE: (f64, f64) = (0.0, 1000.0);
/// Accepted timestamp jitter σ, ms (`vision.jitter_ms`).
pub const JITTER_MS_RANGE: (f64, f64) = (0.0, 10.0);
/// Accepted outlier distances, m (`vision.outlier_min_m`, `vision.outlier_max_m`).
pub const OUTLIER_M_RANGE: (f64, f64) = (0.0, 10.0);
/// Accepted pixel noise σ, px (`vision.cameras[i].pixel_noise_px`, `--pixel-noise`).
pub const PIXEL_NOISE_PX_RANGE: (f64, f64) = (0.0, 50.0);
/// Accepted randomisation widths, relative (`randomise.*` and their scaled values).
pub const WIDTH_RANGE: (f64, f64) = (0.0, 0.9);
/// Accepted factors on every randomisation width (`randomise.scale`).
pub const SCALE_RANGE: (f64, f64) = (0.0, 10.0);
/// Accepted fixed-height planes, m, frame M (`strategy.height_m`).
pub const HEIGHT_M_RANGE: (f64, f64) = (0.05, 1.0);
/// Accepted virtual-plane Y, m, frame M (`strategy.plane_y_m`).
pub const PLANE_Y_M_RANGE: (f64, f64) = (-1.0, 3.0);
/// The virtual plane's default Y, m, frame M.
pub const DEFAULT_PLANE_Y_M: f64 = 0.2;
/// The Python demo's default number of real rally states.
pub const DEFAULT_DEMO_LIMIT: u64 = 300;

/// The sections and their keys, in file order (for messages and the Python side).
pub const SECTIONS: [(&str, &[&str]); 11] = [
    ("sim", &["seed"]),
    ("vision", VisionSection::KEYS),
    ("estimator", EstimatorSection::KEYS),
    ("randomise", RandomiseSection::KEYS),
    ("ball", BALL_KEYS),
    ("paddle", PADDLE_KEYS),
    ("gantry", GantrySection::KEYS),
    ("referee", REFEREE_KEYS),
    ("controller", ControllerSection::KEYS),
    ("strategy", &["name", "height_m", "plane_y_m"]),
    ("demo", &["limit"]),
];

/// The keys of an axis table (`[gantry.x]` …).
const AXIS_KEYS: &[&str] = &[
    "min",
    "max",
    "max_speed",
    "max_accel",
    "travel_tolerance",
    "end_stop_margin",
    "drive",
];

/// The keys of a drive table (`[gantry.x.drive]` …): `kind`, then a servo's, then a
/// stepper's.
const DRIVE_KEYS: &[&str] = &[
    "kind",
    "time_constant_s",
    "max_force",
    "max_speed_command",
    "delay_steps",
    "units_per_step",
    "full_step",
    "holding_force",
    "corner_speed",
    "damping_ratio",
    "stall_full_steps",
    "direction",
];

/// The tables below the sections and their keys (for messages).
const SUBTABLES: [(&str, &[&str]); 11] = [
    ("gantry.x", AXIS_KEYS),
    ("gantry.y", AXIS_KEYS),
    ("gantry.z", AXIS_KEYS),
    ("gantry.s", AXIS_KEYS),
    ("gantry.p", AXIS_KEYS),
    ("gantry.x.drive", DRIVE_KEYS),
    ("gantry.y.drive", DRIVE_KEYS),
    ("gantry.z.drive", DRIVE_KEYS),
    ("gantry.s.drive", DRIVE_KEYS),
    ("gantry.p.drive", DRIVE_KEYS),
    ("paddle.rubber", &["restitution", "friction", "alpha_max"]),
];

/// A whole run configuration; `RunConfig::default()` is what an empty file gives.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    /// `[sim]`: the run's seed.
    pub sim: SimSection,
    /// `[vision]`: the camera system.
    pub vision: VisionSection,
    /// `[estimator]`: the controller's ball estimator.
    pub estimator: EstimatorSection,
    /// `[randomise]`: the per-trial draws of the truth ball's physics.
    pub randomise: RandomiseSection,
    /// `[ball]`: the truth ball's nominal physics and integration.
    pub ball: BallConfig,
    /// `[paddle]`: the world's paddle and its rubber.
    pub paddle: PaddleConfig,
    /// `[gantry]`: the five axes and the home pose (the world's and the controller's).
    pub gantry: GantrySection,
    /// `[referee]`: the landing target (the controller's too) and the stroke time-out.
    pub referee: RefereeConfig,
    /// `[controller]`: the controller's ball model.
    pub controller: ControllerSection,
    /// `[strategy]`: the controller's strike strategy.
    pub strategy: StrategySection,
    /// `[demo]`: the Python demo (the Rust CLI does not use it).
    pub demo: DemoSection,
}

/// `[sim]`: the run's seed.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimSection {
    /// The run's seed (each trial's world is seeded from it and the trial's index).
    pub seed: u64,
}

/// `[vision]`: the camera system (`crate::config::VisionConfig`, `crate::vision`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VisionSection {
    /// `"isotropic"` (σ per axis of frame T) or `"stereo"` (the cameras, triangulated).
    pub model: VisionModel,
    /// Frame rate, Hz, in [1, 1000] (the period is rounded to the µs).
    pub rate_hz: f64,
    /// Capture-to-delivery latency, ms, in [0, 1000] (rounded to the µs).
    pub latency_ms: f64,
    /// σ of the true capture instant about the frame's timestamp, ms, in [0, 10] (clipped
    /// at ±3σ and a quarter period).
    pub jitter_ms: f64,
    /// Isotropic model: noise σ per axis, mm, in [0, 500].
    pub noise_mm: f64,
    /// Probability that a frame is dropped, in [0, 1].
    pub drop: f64,
    /// Probability that a delivered frame is an outlier, in [0, 1].
    pub outliers: f64,
    /// An outlier is the truth plus a random direction × U(min, max), m, in [0, 10].
    pub outlier_min_m: f64,
    /// See `outlier_min_m`; at least `outlier_min_m`.
    pub outlier_max_m: f64,
    /// Every frame carries its measurement covariance (stereo: the triangulation's).
    pub provides_covariance: bool,
    /// Stereo: the paddle, the gantry's links and the table hide the ball.
    pub occlusion: bool,
    /// Stereo: two to eight cameras (`[[vision.cameras]]`; a missing key of a camera takes
    /// the first default camera's value).
    pub cameras: Vec<CameraConfig>,
}

impl VisionSection {
    /// The keys, in file order.
    pub const KEYS: &'static [&'static str] = &[
        "model",
        "rate_hz",
        "latency_ms",
        "jitter_ms",
        "noise_mm",
        "drop",
        "outliers",
        "outlier_min_m",
        "outlier_max_m",
        "provides_covariance",
        "occlusion",
        "cameras",
    ];
}

impl Default for VisionSection {
    /// The world's camera system ([`crate::config::VisionConfig::default`]).
    fn default() -> Self {
        let v = SimConfig::default().vision;
        Self {
            model: v.model,
            rate_hz: 1e6 / f64::from(v.period_us),
            latency_ms: f64::from(v.latency_us) * 1e-3,
            jitter_ms: v.jitter_sigma_us * 1e-3,
            noise_mm: v.noise_sigma_m[0] * 1e3,
            drop: v.drop_probability,
            outliers: v.outlier_probability,
            outlier_min_m: v.outlier_min_m,
            outlier_max_m: v.outlier_max_m,
            provides_covariance: v.provides_covariance,
            occlusion: v.stereo.occlusion,
            cameras: v.stereo.cameras,
        }
    }
}

/// Declares `[estimator]`: one line per field of [`EstimatorParams`] (name, type, what it
/// takes for messages). The conversions both ways name every field, so a field added to
/// `EstimatorParams` fails to compile here until its line is added.
macro_rules! estimator_section {
    ($($(#[$doc:meta])* $field:ident: $ty:ty => $expected:literal,)*) => {
        /// `[estimator]`: the controller's ball estimator, every field of the core's
        /// [`EstimatorParams`] under its own name (`docs/estimation.md`); validated by
        /// `EstimatorParams::validate`.
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct EstimatorSection {
            $($(#[$doc])* pub $field: $ty,)*
        }

        impl EstimatorSection {
            /// The keys, in file order.
            pub const KEYS: &'static [&'static str] = &[$(stringify!($field)),*];

            /// What each key takes, for messages.
            fn expected(key: &str) -> Option<&'static str> {
                match key {
                    $(stringify!($field) => Some($expected),)*
                    _ => None,
                }
            }

            /// The section of the core's parameters.
            pub fn from_params(p: &EstimatorParams<f64>) -> Self {
                let EstimatorParams { $($field),* } = *p;
                Self { $($field),* }
            }

            /// The core's parameters of this section.
            pub fn params(&self) -> EstimatorParams<f64> {
                EstimatorParams { $($field: self.$field),* }
            }
        }
    };
}

estimator_section! {
    /// Measurement σ per coordinate, m (the adapted noise's prior).
    meas_sigma_m: f64 => "a number",
    /// Adapt the measurement noise online from the innovations.
    adapt_noise: bool => "a boolean",
    /// Lower bound of the adapted σ per axis, m.
    meas_sigma_min_m: f64 => "a number",
    /// Upper bound of the adapted σ per axis, m.
    meas_sigma_max_m: f64 => "a number",
    /// Memory of the adaptation, frames.
    noise_memory: u32 => "an integer in [10, 100000]",
    /// Timestamp error σ, s.
    time_jitter_sigma_s: f64 => "a number",
    /// White acceleration noise PSD, m²/s³.
    accel_noise_psd: f64 => "a number",
    /// White spin-rate noise PSD, rad²/s³.
    spin_noise_psd: f64 => "a number",
    /// Prior σ of each spin component, rad/s.
    spin_prior_sigma_rad_s: f64 => "a number",
    /// Frames of the initial fit.
    init_frames: u8 => "an integer in [4, 32]",
    /// Factor on the initial fit's covariance.
    init_cov_scale: f64 => "a number",
    /// χ² gate on the NIS (3 degrees of freedom).
    gate_chi2: f64 => "a number",
    /// Frames within 4 × the gate used with an inflated covariance, not rejected.
    soft_gate: bool => "a boolean",
    /// Consecutive rejections that re-initialise.
    reinit_after: u8 => "an integer in [1, 255]",
    /// Largest time between frames, s.
    max_gap_s: f64 => "a number",
    /// Largest propagation sub-step, s.
    max_substep_s: f64 => "a number",
    /// Bounce process noise, position, m.
    bounce_pos_sigma_m: f64 => "a number",
    /// Bounce process noise, velocity, m/s.
    bounce_vel_sigma_m_s: f64 => "a number",
    /// Bounce process noise, spin, rad/s.
    bounce_spin_sigma_rad_s: f64 => "a number",
    /// A real table's bounce spread about the map, position, m (the widening).
    bounce_real_pos_sigma_m: f64 => "a number",
    /// A real table's bounce spread, velocity, m/s.
    bounce_real_vel_sigma_m_s: f64 => "a number",
    /// A real table's bounce spread, spin, rad/s.
    bounce_real_spin_sigma_rad_s: f64 => "a number",
    /// Learn the table's bounce online.
    learn_bounce: bool => "a boolean",
    /// Memory of the bounce learning, bounces.
    bounce_memory: u32 => "an integer in [1, 10000]",
    /// Learn the incoming balls' spin as the next track's prior.
    learn_spin_prior: bool => "a boolean",
    /// Memory of the spin prior, bounces.
    spin_prior_memory: u32 => "an integer in [1, 10000]",
    /// Usable: accepted frames needed.
    usable_min_frames: u32 => "an integer in [0, 2^32)",
    /// Usable: rejections in a row allowed.
    usable_max_rejections: u32 => "an integer in [0, 2^32)",
    /// Usable: largest position σ, m.
    usable_max_pos_sigma_m: f64 => "a number",
    /// Usable: largest velocity σ, m/s.
    usable_max_vel_sigma_m_s: f64 => "a number",
    /// Usable: largest running mean of the NIS.
    usable_max_nis: f64 => "a number",
}

impl Default for EstimatorSection {
    /// The core's defaults.
    fn default() -> Self {
        Self::from_params(&EstimatorParams::default())
    }
}

/// `[randomise]`: the per-trial uniform draws `nominal · (1 + U(−w, w))` of the truth
/// ball's physics (`crate::config::Randomisation`); every width is multiplied by `scale`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RandomiseSection {
    /// Off: every trial flies the nominal physics.
    pub enabled: bool,
    /// Factor on every width below, in [0, 10] (each scaled width must stay ≤ 0.9).
    pub scale: f64,
    /// Table restitution e, relative half-width in [0, 0.9].
    pub table_restitution: f64,
    /// Table friction μ.
    pub table_friction: f64,
    /// Quadratic drag k_d.
    pub drag: f64,
    /// Magnus coefficient k_m.
    pub magnus: f64,
    /// Rubber restitution ε.
    pub paddle_restitution: f64,
    /// Rubber friction μ.
    pub paddle_friction: f64,
}

impl RandomiseSection {
    /// The keys, in file order.
    pub const KEYS: &'static [&'static str] = &[
        "enabled",
        "scale",
        "table_restitution",
        "table_friction",
        "drag",
        "magnus",
        "paddle_restitution",
        "paddle_friction",
    ];

    /// The widths with their keys.
    fn widths(&self) -> [(f64, &'static str); 6] {
        [
            (self.table_restitution, "randomise.table_restitution"),
            (self.table_friction, "randomise.table_friction"),
            (self.drag, "randomise.drag"),
            (self.magnus, "randomise.magnus"),
            (self.paddle_restitution, "randomise.paddle_restitution"),
            (self.paddle_friction, "randomise.paddle_friction"),
        ]
    }

    /// The world's randomisation: every width times `scale`.
    pub fn randomisation(&self) -> Randomisation {
        let k = self.scale;
        Randomisation {
            enabled: self.enabled,
            table_restitution: self.table_restitution * k,
            table_friction: self.table_friction * k,
            drag: self.drag * k,
            magnus: self.magnus * k,
            paddle_restitution: self.paddle_restitution * k,
            paddle_friction: self.paddle_friction * k,
        }
    }
}

impl Default for RandomiseSection {
    /// The world's widths ([`Randomisation::default`]), scale 1.
    fn default() -> Self {
        let r = Randomisation::default();
        Self {
            enabled: r.enabled,
            scale: 1.0,
            table_restitution: r.table_restitution,
            table_friction: r.table_friction,
            drag: r.drag,
            magnus: r.magnus,
            paddle_restitution: r.paddle_restitution,
            paddle_friction: r.paddle_friction,
        }
    }
}

/// The strike strategies by their file (and CLI) names.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StrategyName {
    /// Su's two-stage fuzzy decision.
    #[default]
    Fuzzy,
    /// The candidate with the largest robustness margin (ours).
    Margin,
    /// The first rising crossing of a fixed height after the bounce.
    FixedHeight,
    /// The crossing of a vertical plane Y_M = const after the bounce.
    VirtualPlane,
}

impl StrategyName {
    /// All names, in the order of the docs and the summary tables.
    pub const ALL: [StrategyName; 4] = [
        StrategyName::Fuzzy,
        StrategyName::Margin,
        StrategyName::FixedHeight,
        StrategyName::VirtualPlane,
    ];

    /// The name as written in the file.
    pub const fn as_str(self) -> &'static str {
        match self {
            StrategyName::Fuzzy => "fuzzy",
            StrategyName::Margin => "margin",
            StrategyName::FixedHeight => "fixed-height",
            StrategyName::VirtualPlane => "virtual-plane",
        }
    }
}

/// `[strategy]`: which strategy and the parameters of the plane strategies.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StrategySection {
    /// The strategy.
    pub name: StrategyName,
    /// The fixed-height plane, m, frame M, in [0.05, 1].
    pub height_m: f64,
    /// The virtual plane's Y, m, frame M, in [-1, 3].
    pub plane_y_m: f64,
}

impl Default for StrategySection {
    fn default() -> Self {
        Self {
            name: StrategyName::Fuzzy,
            height_m: DEFAULT_STRIKE_HEIGHT_M,
            plane_y_m: DEFAULT_PLANE_Y_M,
        }
    }
}

impl StrategySection {
    /// The controller's strategy `name` with this section's plane parameters.
    pub fn strategy_named(&self, name: StrategyName) -> Strategy<f64> {
        match name {
            StrategyName::Fuzzy => Strategy::default(),
            StrategyName::Margin => Strategy::Margin(MarginParams::default()),
            StrategyName::FixedHeight => Strategy::FixedHeight { z_m: self.height_m },
            StrategyName::VirtualPlane => Strategy::VirtualPlane {
                y_m: self.plane_y_m,
            },
        }
    }
}

/// `[demo]`: the Python demo.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DemoSection {
    /// Number of real rally states, ≥ 1.
    pub limit: u64,
}

impl Default for DemoSection {
    fn default() -> Self {
        Self {
            limit: DEFAULT_DEMO_LIMIT,
        }
    }
}

/// Why a run configuration was refused. Every variant but [`RunConfigError::Syntax`] names
/// the key (`section.key`, or the section alone).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum RunConfigError {
    /// Not valid TOML.
    Syntax {
        /// 1-based line and column of the error, when known.
        at: Option<(usize, usize)>,
        /// The parser's message.
        message: String,
    },
    /// A section or key that the configuration does not have (a typo).
    UnknownKey {
        /// `section` or `section.key`.
        key: String,
        /// Where it is, 1-based line and column.
        at: Option<(usize, usize)>,
    },
    /// A value of the wrong type (a string for a number, a float for an integer, a boolean,
    /// an array, an unknown strategy name, a negative seed…).
    InvalidValue {
        /// `section.key` (or `section` when the section is not a table).
        key: String,
        /// What the key takes, e.g. "a number".
        expected: &'static str,
        /// The deserializer's message.
        message: String,
        /// Where it is, 1-based line and column.
        at: Option<(usize, usize)>,
    },
    /// A number outside its range (NaN and ±inf are outside every range).
    OutOfRange {
        /// `section.key`.
        key: String,
        /// The range, e.g. "[0, 500]".
        range: String,
        /// The value given.
        value: f64,
    },
    /// A value refused by the world's or the estimator's own checks (values that contradict
    /// each other, a camera that cannot look there, …).
    Refused {
        /// `section.key` (`vision.cameras[1].focal_px`, `estimator.init_frames`).
        key: String,
        /// Why.
        message: String,
    },
}

impl RunConfigError {
    /// The offending key (`section.key` or `section`), `None` for a syntax error.
    pub fn key(&self) -> Option<&str> {
        match self {
            RunConfigError::Syntax { .. } => None,
            RunConfigError::UnknownKey { key, .. } | RunConfigError::InvalidValue { key, .. } => {
                Some(key)
            }
            RunConfigError::OutOfRange { key, .. } | RunConfigError::Refused { key, .. } => {
                Some(key)
            }
        }
    }
}

fn fmt_at(f: &mut core::fmt::Formatter<'_>, at: &Option<(usize, usize)>) -> core::fmt::Result {
    match at {
        Some((l, c)) => write!(f, " (line {l}, column {c})"),
        None => Ok(()),
    }
}

impl core::fmt::Display for RunConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RunConfigError::Syntax { at, message } => {
                write!(f, "invalid TOML")?;
                fmt_at(f, at)?;
                write!(f, ": {message}")
            }
            RunConfigError::UnknownKey { key, at } => {
                match key.split_once('.') {
                    None => write!(f, "unknown section {key}")?,
                    Some(_) => write!(f, "unknown key {key}")?,
                }
                fmt_at(f, at)?;
                match key.split_once('.') {
                    None => {
                        let names: Vec<&str> = SECTIONS.iter().map(|(s, _)| *s).collect();
                        write!(f, "; sections are {}", names.join(", "))
                    }
                    Some(_) => {
                        let table = key.rsplit_once('.').map_or("", |(t, _)| t);
                        match SECTIONS
                            .iter()
                            .chain(SUBTABLES.iter())
                            .find(|(s, _)| *s == table)
                        {
                            Some((s, keys)) => {
                                write!(f, "; keys of [{s}] are {}", keys.join(", "))
                            }
                            None => Ok(()),
                        }
                    }
                }
            }
            RunConfigError::InvalidValue {
                key,
                expected,
                message,
                at,
            } => {
                write!(f, "{key} must be {expected}")?;
                fmt_at(f, at)?;
                write!(f, ": {message}")
            }
            RunConfigError::OutOfRange { key, range, value } => {
                write!(f, "{key} must be in {range}, got {value}")
            }
            RunConfigError::Refused { key, message } => write!(f, "{key} is refused: {message}"),
        }
    }
}

impl std::error::Error for RunConfigError {}

/// What each key takes, for messages (`vision.cameras[0].focal_px` is a camera's key).
fn expected_of(key: &str) -> &'static str {
    if let Some(k) = key.strip_prefix("estimator.")
        && let Some(e) = EstimatorSection::expected(k)
    {
        return e;
    }
    let camera = key
        .strip_prefix("vision.cameras[")
        .and_then(|k| k.split_once("]."))
        .map(|(_, field)| field);
    match camera {
        Some(f) if f.starts_with("resolution_px") => return "two integers in [16, 100000]",
        Some(f) if f.starts_with("position_m") || f.starts_with("look_at_m") => {
            return "three numbers";
        }
        Some(_) => return "a number",
        None => {}
    }
    if let Some((_, field)) = key.strip_prefix("gantry.").and_then(|k| k.split_once('.')) {
        return match field {
            "drive.kind" => "one of servo, stepper",
            f if f.starts_with("drive") => {
                "a drive table: kind = \"servo\" or \"stepper\" and every key of that kind"
            }
            _ => "a number",
        };
    }
    match key {
        "sim" | "vision" | "estimator" | "randomise" | "ball" | "paddle" | "gantry" | "referee"
        | "controller" | "strategy" | "demo" | "paddle.rubber" => "a table",
        "gantry.x" | "gantry.y" | "gantry.z" | "gantry.s" | "gantry.p" => "a table",
        "gantry.home" => "five numbers",
        "controller.ball_model" => ControllerModel::NAMES,
        "ball.substeps" => "an integer in [1, 64]",
        "ball.arena_half_extent_m" => "three numbers",
        "referee.target_t" => "two numbers",
        "sim.seed" => "an integer in [0, 2^64)",
        "demo.limit" => "an integer >= 1",
        "strategy.name" => "one of fuzzy, margin, fixed-height, virtual-plane",
        "vision.model" => "one of isotropic, stereo",
        "vision.provides_covariance" | "vision.occlusion" | "randomise.enabled" => "a boolean",
        k if k.starts_with("vision.cameras") => "an array of camera tables",
        _ => "a number",
    }
}

/// 1-based line and column of byte `offset` of `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

fn check_range(
    x: f64,
    (lo, hi): (f64, f64),
    key: &str,
    range: &'static str,
) -> Result<(), RunConfigError> {
    // `contains` is false for NaN.
    if (lo..=hi).contains(&x) {
        Ok(())
    } else {
        Err(RunConfigError::OutOfRange {
            key: key.to_string(),
            range: range.to_string(),
            value: x,
        })
    }
}

/// The `[[vision.cameras]]` key of a camera's refusal (`vision.stereo.cameras.focal_px
/// (10…100000)` of camera `i` → `vision.cameras[i].focal_px`).
fn camera_error(i: usize, e: ConfigError) -> RunConfigError {
    let field = e
        .name()
        .strip_prefix("vision.stereo.cameras.")
        .and_then(|f| f.split([' ', ':']).next())
        .unwrap_or("");
    RunConfigError::Refused {
        key: format!("vision.cameras[{i}].{field}"),
        message: e.to_string(),
    }
}

/// A refusal of the world's checks as the file's error under `key`: a value outside its
/// range is [`RunConfigError::OutOfRange`] with that range, anything else
/// [`RunConfigError::Refused`].
fn world_error(key: String, e: ConfigError) -> RunConfigError {
    match e {
        ConfigError::Range { lo, hi, value, .. } => RunConfigError::OutOfRange {
            key,
            range: format!("[{lo}, {hi}]"),
            value,
        },
        e => RunConfigError::Refused {
            key,
            message: e.to_string(),
        },
    }
}

/// The file's key of a refusal whose name is the key itself (`ball.drag_per_m`,
/// `paddle.rubber.friction`), `section` when it names none of them.
fn named_error(section: &str, e: ConfigError) -> RunConfigError {
    let name = e.name().split(' ').next().unwrap_or("");
    let key = if name.starts_with(section) && name.len() > section.len() {
        name.to_string()
    } else {
        section.to_string()
    };
    world_error(key, e)
}

/// The `[gantry.<axis>]` key of an axis's refusal (`gantry.axes.max_speed` →
/// `gantry.x.max_speed`; `servo.max_force` → `gantry.x.drive.max_force`).
fn axis_error(axis: &str, e: ConfigError) -> RunConfigError {
    let name = e.name();
    let (drive, rest) = match ["stepper.", "servo."]
        .iter()
        .find_map(|p| name.strip_prefix(p))
    {
        Some(rest) => (true, rest),
        None => (
            false,
            name.strip_prefix("gantry.axes")
                .unwrap_or(name)
                .trim_start_matches(['.', ' ']),
        ),
    };
    let field = rest.split(' ').next().unwrap_or("");
    let key = if drive {
        format!("gantry.{axis}.drive.{field}")
    } else {
        format!("gantry.{axis}.{field}")
    };
    world_error(key, e)
}

/// The `[estimator]` key of the estimator's refusal (`init_frames (4..=32)` →
/// `estimator.init_frames`).
fn estimator_error(e: EstimateError) -> RunConfigError {
    let name = match e {
        EstimateError::NonFinite(n) | EstimateError::InvalidInput(n) => n,
        _ => "",
    };
    let field = name.split(' ').next().unwrap_or("");
    RunConfigError::Refused {
        key: format!("estimator.{field}"),
        message: e.to_string(),
    }
}

impl RunConfig {
    /// Parses TOML text (missing keys take their defaults) and validates it.
    pub fn from_toml(text: &str) -> Result<Self, RunConfigError> {
        let de = toml::Deserializer::parse(text).map_err(|e| RunConfigError::Syntax {
            at: e.span().map(|s| line_col(text, s.start)),
            message: e.message().trim().to_string(),
        })?;
        let c: RunConfig = serde_path_to_error::deserialize(de).map_err(|e| {
            let key = e.path().to_string();
            let inner = e.into_inner();
            let at = inner.span().map(|s| line_col(text, s.start));
            let message = inner.message().trim().to_string();
            if key.is_empty() || key == "." {
                RunConfigError::Syntax { at, message }
            } else if let Some(rest) = message.strip_prefix("unknown field `") {
                // Inside a drive (an internally tagged enum) the path stops at the table.
                let field = rest.split('`').next().unwrap_or("");
                let key = if key == field || key.ends_with(&format!(".{field}")) {
                    key
                } else {
                    format!("{key}.{field}")
                };
                RunConfigError::UnknownKey { key, at }
            } else {
                RunConfigError::InvalidValue {
                    expected: expected_of(&key),
                    key,
                    message,
                    at,
                }
            }
        })?;
        c.validate()?;
        Ok(c)
    }

    /// The configuration as TOML text (every key), which [`RunConfig::from_toml`] reads back.
    pub fn to_toml(&self) -> String {
        // Plain tables of numbers, strings and integers always serialize.
        toml::to_string(self).unwrap_or_default()
    }

    /// Checks every range; the first bad key is the error.
    pub fn validate(&self) -> Result<(), RunConfigError> {
        let v = &self.vision;
        check_range(v.rate_hz, RATE_HZ_RANGE, "vision.rate_hz", "[1, 1000]")?;
        check_range(
            v.latency_ms,
            LATENCY_MS_RANGE,
            "vision.latency_ms",
            "[0, 1000]",
        )?;
        check_range(v.jitter_ms, JITTER_MS_RANGE, "vision.jitter_ms", "[0, 10]")?;
        check_range(v.noise_mm, NOISE_MM_RANGE, "vision.noise_mm", "[0, 500]")?;
        check_range(v.drop, PROBABILITY_RANGE, "vision.drop", "[0, 1]")?;
        check_range(v.outliers, PROBABILITY_RANGE, "vision.outliers", "[0, 1]")?;
        check_range(
            v.outlier_min_m,
            OUTLIER_M_RANGE,
            "vision.outlier_min_m",
            "[0, 10]",
        )?;
        check_range(
            v.outlier_max_m,
            OUTLIER_M_RANGE,
            "vision.outlier_max_m",
            "[0, 10]",
        )?;
        if v.outlier_max_m < v.outlier_min_m {
            return Err(RunConfigError::Refused {
                key: "vision.outlier_max_m".into(),
                message: format!(
                    "it must be at least outlier_min_m ({} < {})",
                    v.outlier_max_m, v.outlier_min_m
                ),
            });
        }
        if !(2..=8).contains(&v.cameras.len()) {
            return Err(RunConfigError::Refused {
                key: "vision.cameras".into(),
                message: format!("2 to 8 cameras, got {}", v.cameras.len()),
            });
        }
        for (i, c) in v.cameras.iter().enumerate() {
            c.validate().map_err(|e| camera_error(i, e))?;
        }
        self.estimator
            .params()
            .validate()
            .map_err(estimator_error)?;
        let r = &self.randomise;
        check_range(r.scale, SCALE_RANGE, "randomise.scale", "[0, 10]")?;
        for (w, key) in r.widths() {
            check_range(w, WIDTH_RANGE, key, "[0, 0.9]")?;
            if w * r.scale > WIDTH_RANGE.1 {
                return Err(RunConfigError::Refused {
                    key: "randomise.scale".into(),
                    message: format!("{key} × scale = {} is above 0.9", w * r.scale),
                });
            }
        }
        self.validate_world()?;
        let t = &self.strategy;
        check_range(t.height_m, HEIGHT_M_RANGE, "strategy.height_m", "[0.05, 1]")?;
        check_range(
            t.plane_y_m,
            PLANE_Y_M_RANGE,
            "strategy.plane_y_m",
            "[-1, 3]",
        )?;
        if self.demo.limit == 0 {
            return Err(RunConfigError::OutOfRange {
                key: "demo.limit".into(),
                range: "[1, 2^64)".into(),
                value: 0.0,
            });
        }
        // The checks above cover what the world and the controller check; a refusal here
        // would be a gap in them, reported rather than hidden.
        self.sim_config()
            .validate()
            .map_err(|e| RunConfigError::Refused {
                key: "vision".into(),
                message: e.to_string(),
            })?;
        self.controller_config()
            .validate()
            .map_err(|e| RunConfigError::Refused {
                key: "gantry".into(),
                message: format!("the controller refuses it: {e}"),
            })
    }

    /// Checks `[ball]`, `[paddle]`, `[gantry]` and `[referee]`, each key with its own error.
    fn validate_world(&self) -> Result<(), RunConfigError> {
        self.ball.validate().map_err(|e| named_error("ball", e))?;
        self.paddle
            .validate()
            .map_err(|e| named_error("paddle", e))?;
        let g = &self.gantry;
        for (a, name, v) in g.axes() {
            v.world.validate(a).map_err(|e| axis_error(name, e))?;
            let key = format!("gantry.{name}.max_accel");
            check_range(v.max_accel, ACCEL_RANGE, &key, "[0.001, 10000]")?;
        }
        for (a, _, v) in g.axes() {
            let h = g.home[a.index()];
            if !(v.world.min..=v.world.max).contains(&h) {
                return Err(RunConfigError::OutOfRange {
                    key: "gantry.home".into(),
                    range: format!(
                        "[{}, {}] for {} (its travel)",
                        v.world.min,
                        v.world.max,
                        a.name()
                    ),
                    value: h,
                });
            }
        }
        self.referee
            .validate()
            .map_err(|e| named_error("referee", e))?;
        let c = self.controller_config();
        c.target
            .validate(&c.model.table)
            .map_err(|e| RunConfigError::Refused {
                key: "referee.target_t".into(),
                message: e.to_string(),
            })?;
        if c.paddle_offset_m > 0.2 {
            return Err(RunConfigError::Refused {
                key: "ball.radius_m".into(),
                message: format!(
                    "the controller's paddle offset ball.radius_m + paddle.half_thickness_m = \
                     {} m is above 0.2 m",
                    c.paddle_offset_m
                ),
            });
        }
        Ok(())
    }

    /// The world's configuration: [`SimConfig::default`] with this file's camera system,
    /// randomisation, truth ball, paddle, gantry (the links stay the default's) and referee.
    pub fn sim_config(&self) -> SimConfig {
        let mut sim = SimConfig {
            ball: self.ball.clone(),
            paddle: self.paddle.clone(),
            ..SimConfig::default()
        };
        for (a, _, v) in self.gantry.axes() {
            sim.gantry.axes[a.index()] = v.world;
        }
        sim.gantry.home = self.gantry.home;
        sim.referee = self.referee.clone();
        let (s, v) = (&self.vision, &mut sim.vision);
        v.model = s.model;
        v.period_us = (1e6 / s.rate_hz).round() as u32;
        v.latency_us = (s.latency_ms * 1e3).round() as u32;
        v.jitter_sigma_us = s.jitter_ms * 1e3;
        v.noise_sigma_m = [s.noise_mm * 1e-3; 3];
        v.drop_probability = s.drop;
        v.outlier_probability = s.outliers;
        v.outlier_min_m = s.outlier_min_m;
        v.outlier_max_m = s.outlier_max_m;
        v.provides_covariance = s.provides_covariance;
        v.stereo = StereoConfig {
            cameras: s.cameras.clone(),
            occlusion: s.occlusion,
        };
        sim.randomise = self.randomise.randomisation();
        sim
    }

    /// The controller's configuration: [`ControllerConfig::default`] with this file's
    /// estimator, the strategy named in `[strategy]`, the ball model of
    /// `controller.ball_model`, the gantry's limits and home (also the racket model's wrist
    /// and rail-speed limits), the referee's landing target, the paddle's radius and the
    /// paddle offset `ball.radius_m + paddle.half_thickness_m`.
    pub fn controller_config(&self) -> ControllerConfig<f64> {
        let mut d = ControllerConfig::default();
        let g = &self.gantry;
        let r = &mut d.select.racket.limits;
        r.yaw_max_rad = (-g.s.min).min(g.s.max);
        r.pitch_max_rad = (-g.p.min).min(g.p.max);
        r.axis_speed_max_mps = Vec3::new(g.x.max_speed, g.y.max_speed, g.z.max_speed);
        let [tx, ty] = self.referee.target_t;
        ControllerConfig {
            model: self.controller.model(&self.ball),
            estimator: self.estimator.params(),
            limits: self.gantry.limits(),
            home: self.gantry.home,
            strategy: self.strategy(),
            target: pingpong_core::strike::LandingTarget {
                point_xy_m: Vec2::new(tx, ty),
                ..d.target
            },
            paddle_offset_m: self.ball.radius_m + self.paddle.half_thickness_m,
            paddle_radius_m: self.paddle.radius_m,
            ..d
        }
    }

    /// The controller's strategy named in `[strategy]`.
    pub fn strategy(&self) -> Strategy<f64> {
        self.strategy.strategy_named(self.strategy.name)
    }
}

#[cfg(test)]
#[path = "run_config_tests.rs"]
mod tests;
