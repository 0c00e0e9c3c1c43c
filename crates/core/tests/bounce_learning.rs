//! The table's bounce learned online (`estimate/bounce_learning.rs`).
//!
//! The truth balls bounce on a table that is not the model's: restitution 0.88 and a
//! tangential impulse 1.3 times the map's (μ and α_max × 1.3), like the real 125 Hz table.
//! One estimator with `learn_bounce` sees twenty flights (2 mm noise, 125 Hz), reset between
//! them. It must learn both numbers, its map must then predict a new flight's take-off better
//! than the configured one, and on the model's own table it must stay at the model.

mod common;

use pingpong_core::ball::{BallModel, BallState, BounceParams};
use pingpong_core::estimate::{Estimator, EstimatorParams, Observation};
use pingpong_core::math::Vec3;
use pingpong_core::predict::{BounceSelector, PredictOptions, predict_bounce};
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use rand_xoshiro::Xoshiro256PlusPlus;

const KAPPA: f64 = 1.3;

fn real_table() -> BallModel<f64> {
    let mut m = BallModel::<f64>::default();
    let b = BounceParams::<f64>::default();
    m.bounce.restitution = 0.88;
    m.bounce.friction = b.friction * KAPPA;
    m.bounce.alpha_max = b.alpha_max * KAPPA;
    m
}

/// A ball toward the robot (−y), rising over the net, bouncing on the robot's half, with a
/// random sideways speed and spin (top- and backspin).
fn incoming(rng: &mut Xoshiro256PlusPlus) -> BallState<f64> {
    BallState::new(
        Vec3::new(rng.random_range(-0.3..0.3), 0.6, rng.random_range(0.3..0.4)),
        Vec3::new(
            rng.random_range(-0.8..0.8),
            rng.random_range(-5.0..-3.5),
            rng.random_range(0.0..0.6),
        ),
        Vec3::new(
            rng.random_range(-80.0..80.0),
            rng.random_range(-20.0..20.0),
            rng.random_range(-20.0..20.0),
        ),
    )
}

/// (t_us, true state) every 8 ms for 0.45 s.
fn truth(s0: BallState<f64>, model: &BallModel<f64>) -> Vec<(u64, BallState<f64>)> {
    common::truth_125hz(s0, model, 450)
}

/// An estimator that has seen `flights` flights on `table` (σ = 2 mm), reset after each.
fn learned(table: &BallModel<f64>, flights: u64, seed: u64) -> Estimator<f64> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let noise = Normal::new(0.0, 0.002).expect("σ");
    let params = EstimatorParams {
        learn_bounce: true,
        ..EstimatorParams::default()
    };
    let mut est = Estimator::<f64>::new(params, BallModel::default()).expect("valid");
    for _ in 0..flights {
        let path = truth(incoming(&mut rng), table);
        for (t_us, s) in &path {
            let z = s.pos + Vec3::from_fn(|_, _| noise.sample(&mut rng));
            let _ = est.update(Observation::new(*t_us, z).expect("finite"));
        }
        est.reset();
    }
    est
}

#[test]
fn learns_a_real_tables_restitution_and_impulse() {
    let table = real_table();
    for seed in 0..3 {
        let est = learned(&table, 20, seed);
        let l = est.bounce_learning();
        let (e, k) = (l.restitution(), l.kappa(&est.model().ball));
        assert!(l.samples() >= 18, "seed {seed}: {} bounces", l.samples());
        assert!((e - 0.88).abs() < 0.02, "seed {seed}: e {e:.4}");
        assert!((k - KAPPA).abs() < 0.15, "seed {seed}: κ {k:.3}");
        assert_eq!(est.model().bounce.restitution, e);
    }
}

#[test]
fn the_learned_map_predicts_the_next_takeoff_better() {
    let table = real_table();
    let learned = learned(&table, 20, 7);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(99);
    let (mut err_learned, mut err_default) = (0.0, 0.0);
    for _ in 0..10 {
        let s0 = incoming(&mut rng);
        let opts = PredictOptions::default();
        let takeoff = |m: &BallModel<f64>| {
            predict_bounce(&s0, 0.0, m, BounceSelector::OwnHalf, opts)
                .expect("valid")
                .map(|b| b.after.vel)
        };
        let (Some(truth), Some(l), Some(d)) = (
            takeoff(&table),
            takeoff(learned.model()),
            takeoff(&BallModel::default()),
        ) else {
            panic!("every test ball bounces on the robot's half: {s0:?}");
        };
        err_learned += (l - truth).norm();
        err_default += (d - truth).norm();
    }
    assert!(
        err_learned < 0.3 * err_default,
        "mean take-off error: learned {:.3} m/s, default {:.3} m/s",
        err_learned / 10.0,
        err_default / 10.0
    );
}

#[test]
fn stays_at_the_model_on_the_models_own_table() {
    let est = learned(&BallModel::default(), 20, 3);
    let l = est.bounce_learning();
    let b = BounceParams::<f64>::default();
    assert!(l.samples() >= 18);
    assert!((l.restitution() - b.restitution).abs() < 0.015);
    assert!((l.kappa(&est.model().ball) - 1.0).abs() < 0.12);
}

#[test]
fn off_by_default_and_forgotten_on_request() {
    let table = real_table();
    let mut est = learned(&table, 5, 1);
    assert!(est.bounce_learning().samples() > 0);
    est.reset_bounce_learning();
    assert_eq!(est.bounce_learning().samples(), 0);
    assert_eq!(est.model().bounce, BounceParams::default());
    assert!(!EstimatorParams::<f64>::default().learn_bounce);
}
