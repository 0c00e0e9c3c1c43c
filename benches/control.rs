//! Controller benches (issue 7): one `Controller::tick` with and without a new frame, on a
//! tracked ball mid-approach (a strike planned, before the commit), `f64` and `f32`.
//!
//! The scenario is the controller tests' incoming ball (frame T, from (0.1, 1.2, 0.40) m at
//! (−0.3, −5.0, 0.8) m/s with topspin), frames at 100 Hz, ticks at 1 kHz, the default
//! configuration (fuzzy strategy). The warm-up runs until the controller has been in
//! `Approach` for a few frames; each measured tick starts from a clone of that state. With a
//! frame the tick re-estimates, re-predicts, re-selects and re-plans; without one it samples
//! the plan.
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use pingpong::core::ball::{BallModel, BallState, Rollout, RolloutOptions};
use pingpong::core::control::{Controller, ControllerConfig, Phase};
use pingpong::core::estimate::Observation;
use pingpong::core::math::{Real, Vec3, lit};
use std::hint::black_box;

const T0_US: u64 = 5_000_000;

/// The truth path at 1 ms (frame T).
fn truth() -> Vec<Vec3<f64>> {
    let s = BallState::new(
        Vec3::new(0.1, 1.2, 0.40),
        Vec3::new(-0.3, -5.0, 0.8),
        Vec3::new(-20.0, 0.0, 5.0),
    );
    let opts = RolloutOptions::default().with_max_steps(1500);
    Rollout::new(s, 0.0, &BallModel::<f64>::default(), opts)
        .expect("valid")
        .map(|x| x.state.pos)
        .collect()
}

fn frame<T: Real>(tr: &[Vec3<f64>], k: usize) -> Observation<T> {
    let p = tr[k];
    let now = T0_US + k as u64 * 1000;
    Observation::new(now, Vec3::new(lit(p.x), lit(p.y), lit(p.z))).expect("finite")
}

/// The controller after tick `k` (the next tick, `k + 1`, has a frame) and `k`.
fn mid_approach<T: Real>(tr: &[Vec3<f64>]) -> (Controller<T>, usize) {
    let mut c = Controller::new(ControllerConfig::<T>::default()).expect("valid");
    let mut approach_frames = 0;
    for k in 0..tr.len() - 1 {
        let now = T0_US + k as u64 * 1000;
        let f = k.is_multiple_of(10).then(|| frame::<T>(tr, k));
        let cmd = c.tick(now, f, false);
        if cmd.phase == Phase::Approach && f.is_some() {
            approach_frames += 1;
        }
        if approach_frames >= 3 && (k + 1).is_multiple_of(10) {
            let hit = cmd.strike.expect("a strike").t_hit_us;
            assert!(hit > now + 60_000, "too close to the hit: {} µs", hit - now);
            return (c, k);
        }
    }
    panic!("the controller never reached the approach");
}

fn bench_scalar<T: Real>(c: &mut Criterion, name: &str) {
    let tr = truth();
    let (ctl, k) = mid_approach::<T>(&tr);
    let now = T0_US + (k as u64 + 1) * 1000;
    let f = frame::<T>(&tr, k + 1);
    let mut g = c.benchmark_group(format!("control_tick_{name}"));
    g.bench_function("with_frame", |b| {
        b.iter_batched_ref(
            || ctl.clone(),
            |x| black_box(x.tick(black_box(now), black_box(Some(f)), false)),
            BatchSize::SmallInput,
        );
    });
    g.bench_function("without_frame", |b| {
        b.iter_batched_ref(
            || ctl.clone(),
            |x| black_box(x.tick(black_box(now), None, false)),
            BatchSize::SmallInput,
        );
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    bench_scalar::<f64>(c, "f64");
    bench_scalar::<f32>(c, "f32");
}

criterion_group!(control, benches);
criterion_main!(control);
