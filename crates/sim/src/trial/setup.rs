//! A trial's setup: the world, the controller and their drivers ([`TrialSetup`]), the
//! incoming ball ([`Incoming`]) and the trial's seed ([`trial_seed`]).

use pingpong_core::control::{Controller, ControllerConfig};

use pingpong_core::drive::DriveConfig;
use pingpong_core::strike::Strategy;

use super::{Oracle, TrialError};
use crate::config::SimConfig;
use crate::drive::{check_limits, drive_config};
use crate::states::RealState;

/// Everything a trial needs besides its seed and its ball.
#[derive(Clone, Debug)]
pub struct TrialSetup {
    /// The world.
    pub sim: SimConfig,
    /// The robot's controller (its strategy included).
    pub controller: ControllerConfig<f64>,
    /// The core's drivers, derived from `sim` ([`drive_config`]).
    pub drive: DriveConfig<f64>,
    /// A trial ends at this world time at the latest, s.
    pub max_time_s: f64,
    /// The reachability oracle.
    pub oracle: Oracle,
}

impl TrialSetup {
    /// Validates the world, the controller and their fit, derives the drivers, and sets the
    /// referee's landing target to the controller's (the landing error is measured from the
    /// point the robot aims at).
    pub fn new(mut sim: SimConfig, controller: ControllerConfig<f64>) -> Result<Self, TrialError> {
        let t = controller.target.point_xy_m;
        sim.referee.target_t = [t.x, t.y];
        sim.validate()?;
        Controller::new(controller).map_err(TrialError::Controller)?;
        check_limits(&sim, &controller.limits)?;
        if sim
            .gantry
            .home
            .iter()
            .zip(controller.home.iter())
            .any(|(a, b)| (a - b).abs() > 1e-9)
        {
            return Err(TrialError::Setup(
                "the world's home pose differs from the controller's",
            ));
        }
        let drive = drive_config(&sim, &controller.limits)?;
        let max_time_s = sim.referee.max_stroke_s + 1.0;
        Ok(Self {
            sim,
            controller,
            drive,
            max_time_s,
            oracle: Oracle::default(),
        })
    }

    /// The same setup with another strike strategy.
    #[must_use]
    pub fn with_strategy(mut self, strategy: Strategy<f64>) -> Self {
        self.controller.strategy = strategy;
        self
    }
}

/// The incoming ball of a trial.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Incoming {
    /// A real state of DeepMind's data set, as recorded.
    Real(RealState),
    /// A draw of the world's parametric launcher (from the trial's launcher stream).
    Launcher,
}

/// The seed of trial `index` of a run seeded `seed` (SplitMix64 of both).
pub fn trial_seed(seed: u64, index: u64) -> u64 {
    let mut z = seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The default world and controller (tests).
#[cfg(test)]
pub(crate) fn default_setup() -> TrialSetup {
    TrialSetup::new(SimConfig::default(), ControllerConfig::default()).expect("fits")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trial::run_rally;

    #[test]
    fn setups_that_do_not_fit_are_refused() {
        let mut c = ControllerConfig::<f64>::default();
        c.home[1] = 0.4;
        assert!(matches!(
            TrialSetup::new(SimConfig::default(), c),
            Err(TrialError::Setup(_))
        ));
        let mut sim = SimConfig::default();
        sim.gantry.axes[0].max_speed = 3.0;
        assert!(matches!(
            TrialSetup::new(sim, ControllerConfig::default()),
            Err(TrialError::Mismatch(_))
        ));
        let mut sim = SimConfig::default();
        sim.vision.drop_probability = 2.0;
        assert!(matches!(
            TrialSetup::new(sim, ControllerConfig::default()),
            Err(TrialError::Config(_))
        ));
        // The referee judges against the controller's target.
        let s = default_setup();
        let t = s.controller.target.point_xy_m;
        assert_eq!(s.sim.referee.target_t, [t.x, t.y]);
        assert!(matches!(run_rally(&s, 1, 0), Err(TrialError::Setup(_))));
    }

    #[test]
    fn trial_seeds_differ() {
        let seeds: std::collections::BTreeSet<u64> = (0..1000).map(|i| trial_seed(7, i)).collect();
        assert_eq!(seeds.len(), 1000);
        assert_ne!(trial_seed(7, 0), trial_seed(8, 0));
    }
}
