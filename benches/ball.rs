//! Ball physics benches: 1 s of flight (1 ms RK4 steps, bounce included), f32 and f64.
use criterion::{Criterion, criterion_group, criterion_main};
use pingpong::core::ball::{BallModel, BallState, Rollout, RolloutOptions};
use pingpong::core::math::{Real, Vec3, lit};
use std::hint::black_box;

fn one_second<T: Real>() -> T {
    let model = BallModel::<T>::default();
    let s = BallState::new(
        Vec3::new(lit(0.1), lit(1.3), lit(0.35)),
        Vec3::new(lit(-0.4), lit(-5.2), lit(0.6)),
        Vec3::new(lit(40.0), lit(-10.0), lit(5.0)),
    );
    let opts = RolloutOptions::default().with_max_steps(1000);
    let mut acc = T::zero();
    if let Ok(r) = Rollout::new(black_box(s), T::zero(), &model, opts) {
        for x in r {
            acc += x.state.pos.z;
        }
    }
    acc
}

fn bench(c: &mut Criterion) {
    c.bench_function("flight_1s_rk4_1ms_f64", |b| b.iter(one_second::<f64>));
    c.bench_function("flight_1s_rk4_1ms_f32", |b| b.iter(one_second::<f32>));
}

criterion_group!(benches, bench);
criterion_main!(benches);
