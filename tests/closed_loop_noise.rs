//! Issue 11: the closed loop at 5 mm camera noise (σ per axis, 2.5× the default). The
//! controller does not give up on an uncertain prediction: it keeps the track, pre-positions
//! toward the likely strike point and strikes once a selection succeeds
//! (`docs/control.md`, "Uncertain predictions").
//!
//! The default controller, whose estimator adapts its measurement noise online
//! (`docs/estimation.md`). Measured on the first 40 real states with seed 2025: the fuzzy
//! strategy and the fixed-height plane each return 32 of their 33 reachable balls (97.0 %);
//! on all 1000 states (seed 0) 97.8 % and 94.7 % of 863 (session 6), against 90.6 % and
//! 83.5 % of 859 for the controller that abandoned on the first refusals and reset its
//! estimator.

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
    let setup = TrialSetup::new(sim, ControllerConfig::default())
        .expect("the world and the controller fit")
        .with_strategy(strategy);
    run_trials(&setup, SEED, &incoming, &|_| {})
        .into_iter()
        .map(|r| r.expect("a trial runs"))
        .collect()
}

#[test]
fn returns_at_5_mm_camera_noise() {
    // Measured 97.0 % and 97.0 % (32 of 33); the bounds are two balls below (90 %, also the
    // issue's goal at 5 mm).
    for (name, strategy, bound) in [
        ("fuzzy", Strategy::default(), 0.90),
        ("fixed-height", Strategy::fixed_height(), 0.90),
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
        // Median strike prediction error: measured 7.4 mm (fuzzy) and 9.9 mm (fixed
        // height) here, 8.2 and 7.3 mm on the 1000 states; 4.5 / 3.6 mm at 2 mm noise.
        let strike = s.median_strike_error_m.expect("hits");
        assert!(
            strike < 0.02,
            "{name}: median strike prediction error {strike} m"
        );
    }
}
