//! The play around the robot: the referee, the parametric launcher and the opponent.

use serde::{Deserialize, Serialize};

use super::{ConfigError, check, check3};

/// The referee.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RefereeConfig {
    /// Landing target on the opponent's half, frame T (x, y), m: the landing error is
    /// measured from it (a trial's setup sets it to the controller's target).
    pub target_t: [f64; 2],
    /// A stroke still undecided this long after the ball came into play is a time-out, s.
    pub max_stroke_s: f64,
}

impl Default for RefereeConfig {
    /// The controller's default landing target, a 4 s time-out.
    fn default() -> Self {
        let t = pingpong_core::control::ControllerConfig::<f64>::default()
            .target
            .point_xy_m;
        Self {
            target_t: [t.x, t.y],
            max_stroke_s: 4.0,
        }
    }
}

impl RefereeConfig {
    pub(crate) fn validate(&self) -> Result<(), ConfigError> {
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
    pub(crate) fn validate(&self) -> Result<(), ConfigError> {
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
    pub(crate) fn validate(&self) -> Result<(), ConfigError> {
        check(self.hit_height_m, 0.05, 2.0, "opponent.hit_height_m")?;
        check(self.hit_y_m, 0.5, 4.0, "opponent.hit_y_m")?;
        check(self.miss_probability, 0.0, 1.0, "opponent.miss_probability")
    }
}
