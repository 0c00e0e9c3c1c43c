//! The incoming balls' spin learned as the next track's prior (`estimate/spin_prior.rs`).
//!
//! An opponent whose balls carry topspin 40 ± 15 rad/s (sidespin and the spin about the
//! velocity 0 ± 10): one estimator with `learn_spin_prior` sees thirty flights (2 mm noise,
//! 125 Hz), reset between them. It must learn the population, and a young track (its first
//! 20 frames, the bounce some 0.3 s ahead) must then predict its bounce better than a fresh
//! estimator with the configured zero-mean prior.

mod common;

use pingpong_core::ball::{BallModel, BallState};
use pingpong_core::estimate::spin_prior::ball_axes;
use pingpong_core::estimate::{Estimator, EstimatorParams, Observation};
use pingpong_core::math::Vec3;
use pingpong_core::predict::{BounceSelector, PredictOptions, predict_bounce};
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use rand_xoshiro::Xoshiro256PlusPlus;

const TOPSPIN_RAD_S: f64 = 40.0;

/// A ball from behind the opponent's end toward the robot (−y), rising to an apex over the
/// net and bouncing on the robot's half; its spin drawn in the ball's axes.
fn incoming(rng: &mut Xoshiro256PlusPlus) -> BallState<f64> {
    let v = Vec3::new(
        rng.random_range(-0.5..0.5),
        rng.random_range(-5.2..-4.4),
        rng.random_range(1.6..2.0),
    );
    let n = |s: f64, r: &mut Xoshiro256PlusPlus| Normal::new(0.0, s).expect("σ").sample(r);
    let spin_ball = Vec3::new(TOPSPIN_RAD_S + n(15.0, rng), n(10.0, rng), n(10.0, rng));
    let r = ball_axes(&v).expect("a level enough ball");
    BallState::new(
        Vec3::new(
            rng.random_range(-0.3..0.3),
            1.5,
            rng.random_range(0.25..0.35),
        ),
        v,
        r * spin_ball,
    )
}

/// (t_us, true state) every 8 ms for 0.6 s.
fn truth(s0: BallState<f64>, model: &BallModel<f64>) -> Vec<(u64, BallState<f64>)> {
    common::truth_125hz(s0, model, 600)
}

fn params(learn: bool) -> EstimatorParams<f64> {
    EstimatorParams {
        learn_spin_prior: learn,
        ..EstimatorParams::default()
    }
}

fn feed(
    est: &mut Estimator<f64>,
    path: &[(u64, BallState<f64>)],
    frames: usize,
    rng: &mut Xoshiro256PlusPlus,
) {
    let noise = Normal::new(0.0, 0.002).expect("σ");
    for (t_us, s) in path.iter().take(frames) {
        let z = s.pos + Vec3::from_fn(|_, _| noise.sample(rng));
        let _ = est.update(Observation::new(*t_us, z).expect("finite"));
    }
}

fn learned(flights: usize, seed: u64) -> Estimator<f64> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let model = BallModel::<f64>::default();
    let mut est = Estimator::<f64>::new(params(true), model).expect("valid");
    for _ in 0..flights {
        let path = truth(incoming(&mut rng), &model);
        feed(&mut est, &path, path.len(), &mut rng);
        est.reset();
    }
    est
}

#[test]
fn learns_the_opponents_spin() {
    for seed in 0..3 {
        let est = learned(30, seed);
        let p = est.spin_prior();
        // Some balls go into the net: no bounce to learn from.
        assert!(p.samples() >= 20, "seed {seed}: {} bounces", p.samples());
        let (m, s) = p.learned().expect("learned");
        assert!(
            (m.x - TOPSPIN_RAD_S).abs() < 12.0,
            "seed {seed}: topspin {m:?}"
        );
        assert!(m.y.abs() < 10.0, "seed {seed}: sidespin {m:?}");
        // The population's 15 rad/s plus what the tracks left unresolved.
        assert!(s.x > 10.0 && s.x < 35.0, "seed {seed}: σ {s:?}");
    }
}

#[test]
fn a_young_track_predicts_its_bounce_better_with_the_learned_prior() {
    let model = BallModel::<f64>::default();
    let teacher = learned(30, 11);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(12);
    let (mut err_learned, mut err_fresh, mut n) = (0.0, 0.0, 0);
    let (mut none_learned, mut none_fresh) = (0, 0);
    for _ in 0..30 {
        let s0 = incoming(&mut rng);
        let path = truth(s0, &model);
        let Some(bounce) = predict_bounce(
            &s0,
            0.0,
            &model,
            BounceSelector::OwnHalf,
            PredictOptions::default(),
        )
        .expect("valid") else {
            continue; // into the net or short: not a ball the robot plays
        };
        let predicted = |est: &mut Estimator<f64>, rng: &mut Xoshiro256PlusPlus| {
            est.reset();
            feed(est, &path, 20, rng);
            let e = est.estimate().expect("tracking after 20 frames");
            let opts = PredictOptions::default().with_contact_left_s(e.contact_left_s);
            predict_bounce(&e.state, 0.0, &model, BounceSelector::OwnHalf, opts)
                .expect("valid")
                .map(|b| (b.point - bounce.point).norm())
        };
        let mut with = teacher.clone();
        let mut fresh = Estimator::<f64>::new(params(false), model).expect("valid");
        let mut r2 = rng.clone();
        // A prediction that ends before the robot's half (on the net, off the table) counts.
        match (
            predicted(&mut with, &mut rng),
            predicted(&mut fresh, &mut r2),
        ) {
            (Some(l), Some(f)) => {
                err_learned += l;
                err_fresh += f;
                n += 1;
            }
            (None, Some(_)) => none_learned += 1,
            (Some(_), None) => none_fresh += 1,
            (None, None) => {}
        }
    }
    assert!(n >= 15, "{n} balls predicted by both");
    assert!(
        none_learned <= none_fresh,
        "no bounce predicted: learned {none_learned}, configured {none_fresh}"
    );
    let (l, f) = (err_learned / n as f64, err_fresh / n as f64);
    eprintln!(
        "{n} balls: mean bounce error from 20 frames, learned prior {:.1} mm, configured {:.1} mm; no bounce {none_learned} / {none_fresh}",
        l * 1e3,
        f * 1e3
    );
    assert!(
        l < 0.8 * f,
        "mean bounce error from 20 frames: learned prior {:.1} mm, configured {:.1} mm",
        l * 1e3,
        f * 1e3
    );
}

#[test]
fn on_by_default_nothing_learned_when_off_and_forgotten_on_request() {
    assert!(EstimatorParams::<f64>::default().learn_spin_prior);
    let model = BallModel::<f64>::default();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    let mut off = Estimator::<f64>::new(params(false), model).expect("valid");
    for _ in 0..8 {
        let path = truth(incoming(&mut rng), &model);
        feed(&mut off, &path, path.len(), &mut rng);
        off.reset();
    }
    assert_eq!(off.spin_prior().samples(), 0);
    let mut on = learned(12, 5);
    assert!(on.spin_prior().learned().is_some());
    on.reset_spin_prior();
    assert_eq!(on.spin_prior().samples(), 0);
    assert!(on.spin_prior().learned().is_none());
}
