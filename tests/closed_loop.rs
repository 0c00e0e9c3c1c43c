//! End to end: the core's controller and axis drivers against the simulated world, on the
//! committed real ball states (`data/deepmind/rallies-1000.json`) — the closed loop of
//! issue 5 (`docs/simulator.md`, "Trials").
//!
//! The thresholds are the measured values minus a margin (stated at each assertion): on the
//! first 40 states with seed 2025 the fuzzy strategy, the margin strategy and the
//! fixed-height plane each return 32 of the 33 reachable balls (97.0 %); on all 1000 states
//! (seed 0) they return 99.0 %, 99.4 % and 96.2 % of 863 (session 6, `docs/strike.md`).

use pingpong::core::control::ControllerConfig;
use pingpong::core::strike::{MarginParams, Strategy};
use pingpong::sim::SimConfig;
use pingpong::sim::states::{RealState, load_states};
use pingpong::sim::trial::{
    Incoming, TrialRecord, TrialSetup, run_rally, run_trial, run_trials, summarise,
};

const SEED: u64 = 2025;
const TRIALS: usize = 40;

fn states() -> Vec<RealState> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/deepmind/rallies-1000.json"
    );
    load_states(path).expect("the committed real states")
}

fn setup(strategy: Strategy<f64>) -> TrialSetup {
    TrialSetup::new(SimConfig::default(), ControllerConfig::default())
        .expect("the default world and controller fit")
        .with_strategy(strategy)
}

fn run(strategy: Strategy<f64>, n: usize) -> Vec<TrialRecord> {
    let incoming: Vec<Incoming> = states().into_iter().take(n).map(Incoming::Real).collect();
    run_trials(&setup(strategy), SEED, &incoming, &|_| {})
        .into_iter()
        .map(|r| r.expect("a trial runs"))
        .collect()
}

/// Every trial within every limit, the drivers' counts continuous, no command of the wrong
/// kind.
fn assert_clean(records: &[TrialRecord]) {
    for r in records {
        assert_eq!(r.limit_violations, 0, "trial {}: {:?}", r.index, r.limits);
        assert_eq!(r.command_mismatches, 0, "trial {}", r.index);
        assert_eq!(r.drive.resync_steps, 0, "trial {}", r.index);
        assert!(
            r.controller.home_at_end,
            "trial {} did not end home",
            r.index
        );
    }
}

#[test]
fn fuzzy_returns_the_reachable_real_balls() {
    let records = run(Strategy::default(), TRIALS);
    assert_clean(&records);
    let s = summarise("fuzzy", SEED, &records, 0, 0.0, 1);
    assert_eq!(s.trials, TRIALS);
    assert!(s.reachable >= 30, "reachable: {}", s.reachable);
    // Measured 97.0 % (32/33); 90 % is two balls fewer.
    assert!(
        s.return_rate_reachable >= 0.90,
        "legal returns of the reachable balls: {:.3} ({} of {}); misses {:?}",
        s.return_rate_reachable,
        s.returned_reachable,
        s.reachable,
        s.misses_reachable
    );
    // Measured 35.0 mm and 4.5 mm.
    let landing = s.median_landing_error_m.expect("legal returns");
    assert!(landing < 0.06, "median landing error {landing} m");
    let strike = s.median_strike_error_m.expect("hits");
    assert!(strike < 0.012, "median strike prediction error {strike} m");
    // Every return the referee called legal landed on the opponent's half.
    for r in records.iter().filter(|r| r.legal) {
        let [x, y] = r.landing_xy.expect("a legal return has a landing");
        assert!(
            y > 0.0 && y < 1.37 && x.abs() < 0.7625,
            "trial {}: {x} {y}",
            r.index
        );
    }
}

#[test]
fn fixed_height_returns_too() {
    let records = run(Strategy::fixed_height(), TRIALS);
    assert_clean(&records);
    let s = summarise("fixed-height", SEED, &records, 0, 0.0, 1);
    // Measured 97.0 % (32/33; 88.6 % of 35 before the selection checked from the current
    // state); 90 % is two balls fewer.
    assert!(
        s.return_rate_reachable >= 0.90,
        "legal returns of the reachable balls: {:.3}; misses {:?}",
        s.return_rate_reachable,
        s.misses_reachable
    );
}

#[test]
fn margin_returns_too() {
    let records = run(Strategy::Margin(MarginParams::default()), TRIALS);
    assert_clean(&records);
    let s = summarise("margin", SEED, &records, 0, 0.0, 1);
    // Measured 97.0 % (32/33); 90 % is two balls fewer.
    assert!(
        s.return_rate_reachable >= 0.90,
        "legal returns of the reachable balls: {:.3}; misses {:?}",
        s.return_rate_reachable,
        s.misses_reachable
    );
    // Measured 35.4 mm.
    let landing = s.median_landing_error_m.expect("legal returns");
    assert!(landing < 0.06, "median landing error {landing} m");
}

#[test]
fn same_seed_gives_the_same_records() {
    let states = states();
    let setup = setup(Strategy::default());
    let incoming: Vec<Incoming> = states.iter().take(6).copied().map(Incoming::Real).collect();
    let strip = |mut r: TrialRecord| {
        r.wall_time_s = 0.0;
        r
    };
    // In parallel once, one after the other once.
    let a: Vec<TrialRecord> = run_trials(&setup, SEED, &incoming, &|_| {})
        .into_iter()
        .map(|r| strip(r.expect("runs")))
        .collect();
    let b: Vec<TrialRecord> = incoming
        .iter()
        .enumerate()
        .map(|(i, inc)| strip(run_trial(&setup, SEED, i as u64, inc).expect("runs")))
        .collect();
    assert_eq!(a, b);
    // Another seed: other drawn physics and camera noise.
    let c = strip(run_trial(&setup, SEED + 1, 0, &incoming[0]).expect("runs"));
    assert_ne!(c.physics, a[0].physics);
    assert_ne!(c.seed, a[0].seed);
    // The launcher's balls are seeded too.
    let l1 = strip(run_trial(&setup, SEED, 3, &Incoming::Launcher).expect("runs"));
    let l2 = strip(run_trial(&setup, SEED, 3, &Incoming::Launcher).expect("runs"));
    assert_eq!(l1, l2);
}

#[test]
fn rally_against_the_opponent() {
    let setup = setup(Strategy::default());
    let r = run_rally(&setup, 6, 4).expect("a rally runs");
    assert_eq!(r.limit_violations, 0);
    assert_eq!(r.strokes.len(), r.strokes_reachable.len());
    // Measured: 4 legal returns in a row with this seed (then `max_strokes`).
    assert!(r.legal_returns >= 3, "{r:?}");
    assert!(r.opponent_hits >= 2);
    let again = run_rally(&setup, 6, 4).expect("a rally runs");
    assert_eq!(r.strokes, again.strokes);
}
