//! Issue 11: the closed loop at 5 mm camera noise (σ per axis, 2.5× the default). The
//! controller does not give up on an uncertain prediction: it keeps the track, pre-positions
//! toward the likely strike point and strikes once a selection succeeds
//! (`docs/control.md`, "Uncertain predictions").
//!
//! The estimator is told the camera's noise (`meas_sigma_m` = 5 mm), as a configured robot
//! would be. Measured on the first 40 real states with seed 2025: both strategies return all
//! 35 reachable balls; on all 1000 states (seed 0) 96.9 % (fuzzy) and 93.2 % (fixed
//! height), against 89.1 % and 83.4 % for the controller that abandoned on the first
//! refusals and reset its estimator.

use pingpong::core::control::ControllerConfig;
use pingpong::core::strike::Strategy;
use pingpong::sim::SimConfig;
use pingpong::sim::states::load_states;
use pingpong::sim::trial::{Incoming, TrialRecord, TrialSetup, run_trials, summarise};

const SEED: u64 = 2025;
const TRIALS: usize = 40;
const NOISE_M: f64 = 0.005;

fn run(strategy: Strategy<f64>) -> Vec<TrialRecord> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/deepmind/rallies-1000.json"
    );
    let states = load_states(path).expect("the committed real states");
    let incoming: Vec<Incoming> = states
        .into_iter()
        .take(TRIALS)
        .map(Incoming::Real)
        .collect();
    let mut sim = SimConfig::default();
    sim.vision.noise_sigma_m = [NOISE_M; 3];
    let mut controller = ControllerConfig::default();
    controller.estimator.meas_sigma_m = NOISE_M;
    let setup = TrialSetup::new(sim, controller)
        .expect("the world and the controller fit")
        .with_strategy(strategy);
    run_trials(&setup, SEED, &incoming, &|_| {})
        .into_iter()
        .map(|r| r.expect("a trial runs"))
        .collect()
}

#[test]
fn returns_at_5_mm_camera_noise() {
    // Measured 35 of 35 for both; the bounds are 3 and 8 points below the 1000-state rates.
    for (name, strategy, bound) in [
        ("fixed-height", Strategy::fixed_height(), 0.85),
        ("fuzzy", Strategy::default(), 0.94),
    ] {
        let records = run(strategy);
        for r in &records {
            assert_eq!(r.limit_violations, 0, "trial {}: {:?}", r.index, r.limits);
            assert_eq!(r.command_mismatches, 0, "trial {}", r.index);
            assert!(
                r.controller.home_at_end,
                "trial {} did not end home",
                r.index
            );
        }
        let s = summarise(name, SEED, &records, 0, 0.0, 1);
        assert!(s.reachable >= 30, "{name}: reachable {}", s.reachable);
        assert!(
            s.return_rate_reachable >= bound,
            "{name}: legal returns of the reachable balls {:.3} ({} of {}); misses {:?}",
            s.return_rate_reachable,
            s.returned_reachable,
            s.reachable,
            s.misses_reachable
        );
        // Median strike prediction error: measured 9.0 mm (fuzzy) and 15.2 mm (fixed height)
        // here, 8.0 and 8.9 mm on the 1000 states; 5.1 / 4.4 mm at 2 mm camera noise.
        let strike = s.median_strike_error_m.expect("hits");
        assert!(
            strike < 0.02,
            "{name}: median strike prediction error {strike} m"
        );
    }
}
