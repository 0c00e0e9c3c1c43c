//! Issue 12: the estimator survives a real table's bounce.
//!
//! The truth ball bounces on a table that is not the model's (a real one: restitution
//! 0.82 instead of 0.97, more friction, as the real 125 Hz flights show,
//! `docs/estimation.md`); the estimator keeps its model. It must track through the bounce
//! without a re-initialisation, count the bounce, keep the spin's sign, and end with the
//! measured take-off. A table so different that the track is re-initialised anyway must
//! still count the bounce it went through.

use pingpong_core::ball::{BallModel, BallState, Event, Rollout, RolloutOptions};
use pingpong_core::estimate::{Estimator, EstimatorParams, Observation, UpdateOutcome};
use pingpong_core::math::Vec3;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_xoshiro::Xoshiro256PlusPlus;

fn incoming() -> BallState<f64> {
    // Toward the robot (−y), past the net, with topspin; bounces at y ≈ −0.8.
    BallState::new(
        Vec3::new(0.2, 0.6, 0.35),
        Vec3::new(-0.6, -4.5, 0.3),
        Vec3::new(50.0, -10.0, 5.0),
    )
}

fn table(restitution: f64, friction: f64) -> BallModel<f64> {
    let mut m = BallModel::<f64>::default();
    m.bounce.restitution = restitution;
    m.bounce.friction = friction;
    m
}

/// (t_us, true state) every 8 ms (125 Hz) for 0.5 s.
fn truth(model: &BallModel<f64>) -> Vec<(u64, BallState<f64>)> {
    let opts = RolloutOptions::default()
        .with_dt_s(1e-3)
        .with_max_steps(500);
    Rollout::new(incoming(), 0.0, model, opts)
        .expect("valid")
        .take_while(|s| !matches!(s.event, Some(Event::StepLimit)))
        .step_by(8)
        .map(|s| (1_000_000 + (s.t_s * 1e6).round() as u64, s.state))
        .collect()
}

/// Feeds the frames (σ = 2 mm); returns the re-initialisations and the estimator.
fn track(truth: &[(u64, BallState<f64>)], seed: u64) -> (usize, Estimator<f64>) {
    track_with(truth, seed, EstimatorParams::default())
}

fn track_with(
    truth: &[(u64, BallState<f64>)],
    seed: u64,
    params: EstimatorParams<f64>,
) -> (usize, Estimator<f64>) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let n = Normal::new(0.0, 0.002).expect("σ");
    let mut est = Estimator::<f64>::new(params, BallModel::default()).expect("valid");
    let mut reinits = 0;
    for (t_us, s) in truth {
        let z = s.pos + Vec3::from_fn(|_, _| n.sample(&mut rng));
        let o = est.update(Observation::new(*t_us, z).expect("finite"));
        if let Ok(UpdateOutcome::Reinitialized { .. }) = o {
            reinits += 1;
        }
    }
    (reinits, est)
}

#[test]
fn tracks_through_a_real_tables_bounce() {
    let real = table(0.82, 0.2);
    let path = truth(&real);
    for seed in 0..10 {
        let (reinits, est) = track(&path, seed);
        assert_eq!(reinits, 0, "seed {seed}: re-initialised");
        assert_eq!(est.bounces_seen(), 1, "seed {seed}");
        assert!(est.own_half_bounce_seen());
        let e = est.estimate().expect("tracking");
        let (_, s) = path.iter().find(|(t, _)| *t == e.t_us).expect("frame time");
        let dv = (e.state.vel - s.vel).norm();
        assert!(
            dv < 0.1,
            "seed {seed}: velocity off by {dv:.3} m/s after the bounce"
        );
        // The topspin (ω_x > 0 here) is kept through the bounce, not restarted from zero.
        assert!(
            e.state.spin.x > 10.0,
            "seed {seed}: spin {:?}",
            e.state.spin
        );
    }
}

/// 80 ms of a dead table (e = 0.25): up to its first bounce and 11 frames after it (on
/// this table the ball bounces again ~110 ms later).
fn dead_table_path() -> Vec<(u64, BallState<f64>)> {
    let dead = table(0.25, 0.4);
    let mut path = truth(&dead);
    let k = path
        .windows(2)
        .position(|w| w[0].1.vel.z < 0.0 && w[1].1.vel.z > 0.0)
        .expect("a bounce");
    path.truncate(k + 11);
    path
}

#[test]
fn a_reinitialisation_after_the_bounce_keeps_the_bounce() {
    // A dead table with the hard gate: the widened bounce covariance cannot hold it; the
    // track is re-initialised from the frames after the bounce and the bounce is still
    // counted.
    let path = dead_table_path();
    let mut with_reinit = 0;
    for seed in 0..10 {
        let params = EstimatorParams {
            soft_gate: false,
            ..EstimatorParams::default()
        };
        let (reinits, est) = track_with(&path, seed, params);
        with_reinit += usize::from(reinits > 0);
        assert_eq!(est.bounces_seen(), 1, "seed {seed}");
        assert!(est.own_half_bounce_seen(), "seed {seed}");
    }
    assert!(
        with_reinit >= 5,
        "only {with_reinit} of 10 re-initialised: the case is not tested"
    );
}

#[test]
fn the_soft_gate_follows_a_dead_table() {
    // The same dead table with the default soft gate: the frames after the bounce that the
    // hard gate rejects are used with an inflated covariance, and the filter follows the
    // table's bounce from its frames, without a restart.
    let path = dead_table_path();
    for seed in 0..10 {
        let (reinits, est) = track(&path, seed);
        assert_eq!(reinits, 0, "seed {seed}: re-initialised");
        assert_eq!(est.bounces_seen(), 1, "seed {seed}");
        let e = est.estimate().expect("tracking");
        let (_, s) = path.iter().find(|(t, _)| *t == e.t_us).expect("frame time");
        let dv = (e.state.vel - s.vel).norm();
        let dp = (e.state.pos - s.pos).norm();
        // Measured 0.046–0.094 m/s and 2.4–3.8 mm on these seeds.
        assert!(dv < 0.15, "seed {seed}: velocity off by {dv:.3} m/s");
        assert!(dp < 0.006, "seed {seed}: position off by {dp:.4} m");
    }
}
