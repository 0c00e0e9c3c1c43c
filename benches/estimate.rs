//! Estimation and prediction benches (f32 and f64): one estimator update on a tracked
//! ball, and one full prediction from an estimate to the strike plane (the rising crossing
//! of z = 0.25 m after the robot's bounce).
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use pingpong::core::ball::BallModel;
use pingpong::core::estimate::{Estimator, EstimatorParams, Observation};
use pingpong::core::math::{Real, Vec3, lit};
use pingpong::core::predict::{Plane, PredictOptions, predict_crossing};
use std::hint::black_box;

/// A ball flying toward the robot, one frame every 10 ms.
fn frame<T: Real>(k: u64) -> Observation<T> {
    let t = k as f64 * 0.01;
    let p = Vec3::new(
        lit(0.1 - 0.3 * t),
        lit(1.2 - 5.0 * t),
        lit(0.40 + 0.8 * t - 4.9 * t * t),
    );
    Observation::new(1_000_000 + k * 10_000, p).expect("finite frame")
}

fn tracked<T: Real>() -> Estimator<T> {
    let mut est =
        Estimator::<T>::new(EstimatorParams::default(), BallModel::default()).expect("valid");
    for k in 0..15 {
        let _ = est.update(frame(k));
    }
    est
}

fn bench_for<T: Real>(c: &mut Criterion, name: &str) {
    let est = tracked::<T>();
    let next = frame::<T>(15);
    c.bench_function(&format!("estimator_update_{name}"), |b| {
        b.iter_batched_ref(
            || est.clone(),
            |e| black_box(e.update(black_box(next))),
            BatchSize::SmallInput,
        )
    });
    let model = BallModel::<T>::default();
    let e = est.estimate().expect("tracking");
    let opts = PredictOptions::default().with_contact_left_s(e.contact_left_s);
    let plane = Plane::height_rising_after_own_bounce(lit(0.25));
    c.bench_function(&format!("predict_strike_plane_{name}"), |b| {
        b.iter(|| predict_crossing(black_box(&e.state), T::zero(), &model, plane, opts))
    });
}

fn bench(c: &mut Criterion) {
    bench_for::<f64>(c, "f64");
    bench_for::<f32>(c, "f32");
}

criterion_group!(benches, bench);
criterion_main!(benches);
