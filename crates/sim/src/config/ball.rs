//! The truth ball's nominal physics and integration ([`BallConfig`]), and the per-trial
//! draws of the physics around the nominal values ([`Randomisation`]).

use serde::{Deserialize, Serialize};

use pingpong_core::ball::{BallModel, BallParams, BounceParams, Table};

use super::{ConfigError, check, check3};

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

    /// Checks every value against its range (the error names the key of the run
    /// configuration's `[ball]`, `ball.drag_per_m`); the core's `BallModel::validate`, whose
    /// ranges these are, stays the backstop.
    pub(crate) fn validate(&self) -> Result<(), ConfigError> {
        for (x, lo, hi, name) in [
            (self.mass_kg, 1e-4, 1.0, "ball.mass_kg"),
            (self.radius_m, 1e-3, 0.5, "ball.radius_m"),
            (self.gravity_m_s2, 0.0, 100.0, "ball.gravity_m_s2"),
            (self.drag_per_m, 0.0, 10.0, "ball.drag_per_m"),
            (self.stokes_per_s, 0.0, 10.0, "ball.stokes_per_s"),
            (self.magnus, -1.0, 1.0, "ball.magnus"),
            (self.spin_decay_per_s, 0.0, 100.0, "ball.spin_decay_per_s"),
            (self.table_restitution, 0.0, 1.0, "ball.table_restitution"),
            (self.table_friction, 0.0, 2.0, "ball.table_friction"),
            (self.table_alpha_max, 0.0, 1.0, "ball.table_alpha_max"),
            (self.table_lever, 0.0, 2.0, "ball.table_lever"),
            (self.table_dwell_s, 0.0, 0.05, "ball.table_dwell_s"),
        ] {
            check(x, lo, hi, name)?;
        }
        self.model()
            .validate()
            .map_err(|_| ConfigError::OutOfRange("ball physics (see BallModel::validate)"))?;
        if !(1..=64).contains(&self.substeps) {
            return Err(ConfigError::Range {
                name: "ball.substeps",
                lo: 1.0,
                hi: 64.0,
                value: f64::from(self.substeps),
            });
        }
        check3(
            &self.arena_half_extent_m,
            1.0,
            100.0,
            "ball.arena_half_extent_m",
        )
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

    pub(crate) fn validate(&self) -> Result<(), ConfigError> {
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
