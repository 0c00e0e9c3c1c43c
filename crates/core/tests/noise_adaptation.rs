//! Issue 11: the estimator adapts its measurement noise to the camera it is fed.
//!
//! Simulated tracks (the core's own ball model, random incoming rally balls with spin, a
//! table bounce, the model error the estimator's process noise stands for, 100 Hz frames
//! with Gaussian noise per axis) are fed one after the other,
//! with `reset()` between flights as the controller does; exact timestamps, or the jitter
//! the estimator is configured for (±0.5 ms uniform). After a few flights the adapted σ
//! must be within 20 % of the true σ on every axis, at 1, 3, 5 and 10 mm and for an
//! anisotropic camera, and the mean NIS of the accepted frames near its expected 3.
//! Frames that carry their own covariance are used as given and leave the adaptation alone;
//! a covariance that is not one is refused and the track is kept.

use pingpong_core::ball::{BallModel, BallState, Event, Rollout, RolloutOptions};
use pingpong_core::estimate::{
    EstimateError, Estimator, EstimatorParams, Observation, UpdateOutcome,
};
use pingpong_core::math::{Mat3, Real, Vec3, lit, to_f64};
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;
use rand_xoshiro::Xoshiro256PlusPlus;

const T0_US: u64 = 3_000_000;

/// A ball over the net toward the robot (−y), drawn like a rally ball, whose flight of
/// 0.6 s (with its bounce on the robot's half) ends in no net, edge or floor event.
fn random_ball(rng: &mut Xoshiro256PlusPlus) -> BallState<f64> {
    let u = |rng: &mut Xoshiro256PlusPlus, lo: f64, hi: f64| lo + (hi - lo) * rng.random::<f64>();
    loop {
        let s = BallState::new(
            Vec3::new(u(rng, -0.4, 0.4), u(rng, 0.3, 0.6), u(rng, 0.3, 0.45)),
            Vec3::new(u(rng, -0.8, 0.8), u(rng, -6.0, -3.5), u(rng, -0.5, 1.0)),
            Vec3::new(
                u(rng, -60.0, 60.0),
                u(rng, -30.0, 30.0),
                u(rng, -30.0, 30.0),
            ),
        );
        if truth_frames(s, 0.6).len() >= 60 {
            return s;
        }
    }
}

/// 100 Hz frames (times in µs, true positions) of the model's flight from `s0` for `dur_s`.
fn truth_frames(s0: BallState<f64>, dur_s: f64) -> Vec<(u64, Vec3<f64>)> {
    let model = BallModel::<f64>::default();
    let n = (dur_s / 1e-3).round() as u32;
    let opts = RolloutOptions::default().with_dt_s(1e-3).with_max_steps(n);
    Rollout::new(s0, 0.0, &model, opts)
        .expect("valid")
        .take_while(|s| !s.event.is_some_and(|e| e.is_terminal()))
        .take_while(|s| !matches!(s.event, Some(Event::StepLimit)))
        .step_by(10)
        .map(|s| (T0_US + (s.t_s * 1e6).round() as u64, s.state.pos))
        .collect()
}

/// The frames of a flight that departs from the model as the estimator's process noise
/// says a real one does: an integrated white acceleration of PSD `accel_noise_psd` per axis
/// (a random-walk velocity offset, 1 ms steps) added to the model's path.
fn with_process_noise(
    frames: &[(u64, Vec3<f64>)],
    rng: &mut Xoshiro256PlusPlus,
) -> Vec<(u64, Vec3<f64>)> {
    let q = EstimatorParams::<f64>::default().accel_noise_psd;
    let dt = 1e-3;
    let (mut d, mut v) = (Vec3::zeros(), Vec3::<f64>::zeros());
    let mut out = Vec::with_capacity(frames.len());
    let mut t_prev = frames.first().map_or(0, |f| f.0);
    for &(t_us, p) in frames {
        for _ in 0..((t_us - t_prev) / 1000) {
            let w = Vec3::from_fn(|_, _| rng.sample::<f64, _>(StandardNormal));
            v += w * (q * dt).sqrt();
            d += v * dt;
        }
        t_prev = t_us;
        out.push((t_us, p + d));
    }
    out
}

fn noisy(p: &Vec3<f64>, sigma: &Vec3<f64>, rng: &mut Xoshiro256PlusPlus) -> Vec3<f64> {
    let mut n = || rng.sample::<f64, _>(StandardNormal);
    p + Vec3::new(sigma.x * n(), sigma.y * n(), sigma.z * n())
}

/// Feeds `flights` random flights with noise `sigma` (m per axis); returns the estimator
/// and the mean NIS of the accepted frames of the second half of the flights.
fn run<T: Real>(sigma: Vec3<f64>, jitter: bool, flights: usize, seed: u64) -> (Estimator<T>, f64) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut params = EstimatorParams::default();
    if !jitter {
        params.time_jitter_sigma_s = T::zero();
    }
    let mut est = Estimator::<T>::new(params, BallModel::default()).expect("valid");
    let (mut nis_sum, mut nis_n) = (0.0, 0u32);
    for f in 0..flights {
        est.reset();
        let s0 = random_ball(&mut rng);
        for (t_us, p) in with_process_noise(&truth_frames(s0, 0.6), &mut rng) {
            let z = noisy(&p, &sigma, &mut rng);
            // With jitter, the stamp is off by U(−0.5, 0.5) ms: the estimator's default
            // jitter σ (0.3 ms); without, the camera is hardware-triggered and configured so.
            let t_us = if jitter {
                (t_us as f64 + rng.random_range(-500.0..500.0)).round() as u64
            } else {
                t_us
            };
            let obs =
                Observation::new(t_us, Vec3::new(lit(z.x), lit(z.y), lit(z.z))).expect("finite");
            if let Ok(UpdateOutcome::Accepted { nis }) = est.update(obs)
                && 2 * f >= flights
            {
                nis_sum += to_f64(nis);
                nis_n += 1;
            }
        }
    }
    (est, nis_sum / f64::from(nis_n.max(1)))
}

fn converges<T: Real>(sigma: Vec3<f64>, jitter: bool, seed: u64) {
    let (est, nis) = run::<T>(sigma, jitter, 12, seed);
    let got = est.noise().sigma_m();
    eprintln!(
        "true {:?} mm, adapted {:?} mm, NIS {nis:.2}",
        sigma * 1e3,
        got.map(|v| to_f64(v) * 1e3)
    );
    for i in 0..3 {
        let (g, want) = (to_f64(got[i]), sigma[i]);
        assert!(
            (g / want - 1.0).abs() <= 0.2,
            "axis {i}: adapted σ {:.3} mm, true {:.3} mm",
            g * 1e3,
            want * 1e3
        );
    }
    assert!(
        (2.0..=4.5).contains(&nis),
        "mean NIS {nis:.2} (expected ≈ 3)"
    );
}

#[test]
fn adapted_noise_converges_to_the_true_sigma_f64() {
    for (k, mm) in [1.0, 3.0, 5.0, 10.0].into_iter().enumerate() {
        converges::<f64>(Vec3::repeat(mm * 1e-3), false, 100 + k as u64);
    }
}

#[test]
fn adapted_noise_converges_to_the_true_sigma_f32() {
    for (k, mm) in [1.0, 3.0, 5.0, 10.0].into_iter().enumerate() {
        converges::<f32>(Vec3::repeat(mm * 1e-3), false, 200 + k as u64);
    }
}

#[test]
fn adapted_noise_follows_an_anisotropic_camera() {
    // Worst along y: a stereo rig behind the robot's end sees depth along the table.
    converges::<f64>(Vec3::new(0.002, 0.007, 0.003), false, 7);
}

#[test]
fn adapted_noise_converges_with_timestamp_jitter() {
    // The jitter's σ_t² v vᵀ is known and taken out of each sample; at 3 and 5 mm it is a
    // small part of the innovation (at 1 mm, 1.5 mm along v would dominate it).
    for (k, mm) in [3.0, 5.0].into_iter().enumerate() {
        converges::<f64>(Vec3::repeat(mm * 1e-3), true, 300 + k as u64);
    }
}

#[test]
fn without_adaptation_the_noise_stays_at_its_configured_sigma() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let params = EstimatorParams::default().with_adapt_noise(false);
    let mut est = Estimator::<f64>::new(params, BallModel::default()).expect("valid");
    for (t_us, p) in truth_frames(random_ball(&mut rng), 0.6) {
        let z = noisy(&p, &Vec3::repeat(0.005), &mut rng);
        let _ = est.update(Observation::new(t_us, z).expect("finite"));
    }
    assert_eq!(est.noise().samples(), 0);
    assert!((est.noise().sigma_m().x - 0.002).abs() < 1e-12);
}

#[test]
fn a_frame_covariance_is_used_as_given() {
    // The camera says 8 mm per axis, and it is right: the track is usable, the NIS is
    // consistent, and the adaptation takes no sample from those frames.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    let sigma = 0.008;
    let cov = Mat3::<f64>::identity() * (sigma * sigma);
    let mut est =
        Estimator::<f64>::new(EstimatorParams::default(), BallModel::default()).expect("valid");
    let (mut nis_sum, mut n) = (0.0, 0);
    let mut rejected = 0;
    for _ in 0..6 {
        est.reset();
        for (t_us, p) in truth_frames(random_ball(&mut rng), 0.6) {
            let z = noisy(&p, &Vec3::repeat(sigma), &mut rng);
            match est.update(Observation::with_covariance(t_us, z, cov).expect("valid")) {
                Ok(UpdateOutcome::Accepted { nis }) => {
                    nis_sum += nis;
                    n += 1;
                }
                Ok(UpdateOutcome::Rejected { nis }) => {
                    eprintln!("rejected at {t_us} nis {nis} frames {:?}", est.quality());
                    rejected += 1
                }
                _ => {}
            }
        }
    }
    assert_eq!(est.noise().samples(), 0);
    let nis = nis_sum / f64::from(n);
    assert!((2.0..=4.5).contains(&nis), "mean NIS {nis:.2}");
    assert!(rejected * 100 <= n, "{rejected} rejected of {n} accepted");
}

#[test]
fn a_bad_covariance_is_refused_and_the_track_kept() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
    let frames = truth_frames(random_ball(&mut rng), 0.4);
    let mut est =
        Estimator::<f64>::new(EstimatorParams::default(), BallModel::default()).expect("valid");
    let (head, tail) = frames.split_at(20);
    for (t_us, p) in head {
        est.update(Observation::new(*t_us, noisy(p, &Vec3::repeat(0.002), &mut rng)).expect("ok"))
            .expect("update");
    }
    let before = est.estimate().expect("tracking");
    let q = est.quality();
    let (t_us, p) = tail[0];
    let s2 = 4e-6;
    let bad = [
        // Not symmetric.
        Mat3::new(s2, 1e-6, 0.0, 0.0, s2, 0.0, 0.0, 0.0, s2),
        // Not positive definite.
        Mat3::new(s2, 0.0, 0.0, 0.0, -s2, 0.0, 0.0, 0.0, s2),
        // Singular.
        Mat3::new(s2, s2, 0.0, s2, s2, 0.0, 0.0, 0.0, s2),
        // σ of 1 m.
        Mat3::identity(),
        // σ of 1 µm: a units error.
        Mat3::identity() * 1e-12,
    ];
    for c in bad {
        assert!(
            matches!(
                Observation::with_covariance(t_us, p, c),
                Err(EstimateError::InvalidInput(_))
            ),
            "{c}"
        );
        // Built by hand, the estimator refuses it too and keeps its track.
        let o = Observation {
            t_us,
            pos: p,
            cov: Some(c),
        };
        assert!(matches!(est.update(o), Err(EstimateError::InvalidInput(_))));
    }
    let mut nan = Mat3::identity() * s2;
    nan.m22 = f64::NAN;
    assert!(matches!(
        Observation::with_covariance(t_us, p, nan),
        Err(EstimateError::NonFinite(_))
    ));
    assert_eq!(est.estimate(), Some(before));
    assert_eq!(est.quality(), q);
    // The next good frame is taken.
    let out = est
        .update(Observation::with_covariance(t_us, p, Mat3::identity() * s2).expect("valid"))
        .expect("update");
    assert!(matches!(out, UpdateOutcome::Accepted { .. }), "{out:?}");
}
