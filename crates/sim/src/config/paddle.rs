//! The paddle and its rubber ([`PaddleConfig`], [`RubberParams`]).

use serde::{Deserialize, Serialize};

use super::{ConfigError, check};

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
    pub(crate) fn validate(&self) -> Result<(), ConfigError> {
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
