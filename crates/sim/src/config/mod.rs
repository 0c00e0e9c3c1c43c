//! The world's configuration: plain serde-able values with defaults and validation.
//!
//! Every struct is `#[serde(default)]`, so a JSON file names only what it changes, and
//! `deny_unknown_fields`, so a misspelt key is an error rather than a silent default.
//! [`SimConfig::validate`] checks everything once, at [`crate::World::new`]; the stepping
//! loop then never fails. Units are SI (m, s, kg, N, rad) unless a name says otherwise
//! (`_us` = microseconds). Frames: T (table) for the ball, the camera and the referee; M
//! (robot, M = T shifted by (0, −1.37, 0)) for the gantry's axes.
//!
//! One file per part: `ball` (with the per-trial draws), `paddle`, `gantry`, `vision`, `play`
//! (the referee, the launcher, the opponent); here the errors, the axes and [`SimConfig`].

mod ball;
mod gantry;
mod paddle;
mod play;
mod vision;

pub use ball::{BallConfig, Randomisation};
pub use gantry::{
    AxisConfig, Drive, GantryConfig, LinkBox, LinkConfig, SPEED_TOLERANCE, ServoDrive, StepperDrive,
};
pub use paddle::{PaddleConfig, RubberParams};
pub use play::{LauncherConfig, OpponentConfig, RefereeConfig};
pub use vision::{CameraConfig, PATH_HISTORY_US, StereoConfig, VisionConfig, VisionModel};

use serde::{Deserialize, Serialize};

/// Why a configuration was refused: the offending field and what is wrong with it.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum ConfigError {
    /// The named value is NaN or infinite.
    NonFinite(&'static str),
    /// The named value is outside its accepted range.
    OutOfRange(&'static str),
    /// The named value is outside its closed range `[lo, hi]` (NaN and ±inf included).
    Range {
        /// The value's name (`paddle.radius_m`, `servo.max_force`).
        name: &'static str,
        /// Lower end of the range.
        lo: f64,
        /// Upper end of the range.
        hi: f64,
        /// The value given.
        value: f64,
    },
    /// The named values contradict each other (e.g. min ≥ max).
    Inconsistent(&'static str),
}

impl ConfigError {
    /// The offending value's name.
    pub fn name(&self) -> &'static str {
        match *self {
            ConfigError::NonFinite(n)
            | ConfigError::OutOfRange(n)
            | ConfigError::Inconsistent(n) => n,
            ConfigError::Range { name, .. } => name,
        }
    }
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ConfigError::NonFinite(n) => write!(f, "{n} is not finite"),
            ConfigError::OutOfRange(n) => write!(f, "{n} is out of range"),
            ConfigError::Range {
                name,
                lo,
                hi,
                value,
            } => write!(f, "{name} must be in [{lo}, {hi}], got {value}"),
            ConfigError::Inconsistent(n) => write!(f, "{n} is inconsistent"),
        }
    }
}

impl std::error::Error for ConfigError {}

/// `x` in `[lo, hi]` (false for NaN), or the error that names it with its range.
pub(crate) fn check(x: f64, lo: f64, hi: f64, name: &'static str) -> Result<(), ConfigError> {
    if (lo..=hi).contains(&x) {
        Ok(())
    } else {
        Err(ConfigError::Range {
            name,
            lo,
            hi,
            value: x,
        })
    }
}

fn check3(v: &[f64; 3], lo: f64, hi: f64, name: &'static str) -> Result<(), ConfigError> {
    v.iter().try_for_each(|&x| check(x, lo, hi, name))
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
        assert!(matches!(
            c.validate(),
            Err(ConfigError::Range {
                name: "paddle.rubber.restitution",
                ..
            })
        ));
        let mut c = SimConfig::default();
        c.ball.table_restitution = 1.2;
        assert!(c.validate().is_err());
    }
}
