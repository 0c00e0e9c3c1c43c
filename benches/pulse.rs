//! Step generation benches (issue 7): step times per second through the batch API.
//!
//! The anchor move: a 1 m/s trapezoid at 12.5 µm per step (80 000 steps/m) — 10 m/s² up to
//! 1 m/s, cruise, 10 m/s² down, 0.3 m: 24 000 steps (4 000 + 16 000 + 4 000), 1 µs ticks.
//! Also the constant-acceleration part alone (every step a square root) and a jerk-limited
//! S-curve (cubic pieces: safeguarded Newton per step). Throughput is in steps (elements).
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use pingpong::core::math::{Real, lit};
use pingpong::core::motion::{AxisState, AxisTrajectory, Piece};
use pingpong::core::pulse::{AxisScaling, StepEvent, StepGenerator, StepperConfig};
use std::hint::black_box;

/// Constant-acceleration phases `(duration, acceleration)` chained from rest at 0.
fn profile<T: Real>(phases: &[(f64, f64, f64)]) -> AxisTrajectory<T, 8> {
    let mut traj = AxisTrajectory::new();
    let mut s = AxisState::<T>::default();
    let mut t = T::zero();
    for &(dur, acc, jerk) in phases {
        s.acc = lit(acc);
        let p = Piece::from_state(t, lit(dur), s, lit(jerk));
        traj.push(p).expect("fits");
        s = p.end();
        t = p.t1_s();
    }
    traj
}

fn trapezoid<T: Real>() -> AxisTrajectory<T, 8> {
    profile(&[(0.1, 10.0, 0.0), (0.2, 0.0, 0.0), (0.1, -10.0, 0.0)])
}

fn accel_only<T: Real>() -> AxisTrajectory<T, 8> {
    profile(&[(0.1, 10.0, 0.0)])
}

/// Jerk 500 m/s³: 0.02 s ramps to 10 m/s², 0.08 s at 10 m/s², ramp down to 1 m/s.
fn s_curve<T: Real>() -> AxisTrajectory<T, 8> {
    profile(&[(0.02, 0.0, 500.0), (0.08, 10.0, 0.0), (0.02, 10.0, -500.0)])
}

/// All steps of `traj` through a 4096-event buffer; returns a checksum.
fn run<T: Real>(traj: &AxisTrajectory<T, 8>, buf: &mut [StepEvent]) -> u64 {
    let scaling = AxisScaling::<T>::linear(200, 16, T::one(), lit(0.04));
    let cfg = StepperConfig::default();
    let mut g = StepGenerator::new(black_box(traj), &scaling, &cfg).expect("valid");
    let mut sum = 0u64;
    while let Ok(n) = g.fill_step_times(buf) {
        if n == 0 {
            break;
        }
        sum = sum.wrapping_add(buf.get(n - 1).map_or(0, |e| e.tick));
    }
    sum
}

fn steps<T: Real>(traj: &AxisTrajectory<T, 8>) -> u64 {
    let scaling = AxisScaling::<T>::linear(200, 16, T::one(), lit(0.04));
    StepGenerator::check(traj, &scaling, &StepperConfig::default())
        .expect("feasible")
        .steps
}

fn bench(c: &mut Criterion) {
    let mut buf = vec![StepEvent::default(); 4096];
    let mut group = c.benchmark_group("pulse");
    macro_rules! case {
        ($name:literal, $traj:expr) => {{
            let traj = $traj;
            group.throughput(Throughput::Elements(steps(&traj)));
            group.bench_function($name, |b| b.iter(|| run(&traj, &mut buf)));
        }};
    }
    case!("trapezoid_1mps_12.5um_f64", trapezoid::<f64>());
    case!("trapezoid_1mps_12.5um_f32", trapezoid::<f32>());
    case!("accel_only_f64", accel_only::<f64>());
    case!("accel_only_f32", accel_only::<f32>());
    case!("s_curve_cubic_f64", s_curve::<f64>());
    case!("s_curve_cubic_f32", s_curve::<f32>());
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
