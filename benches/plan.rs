//! Strike planner benches: `plan_strike` (5 axes, approach + follow-through + return) over a
//! fixed set of random requests, f64 and f32.
//!
//! Besides criterion's statistics of one call (cycling through the set), the bench prints
//! the per-request median and the worst request: each request is timed on its own (the
//! minimum over 15 runs of 32 calls, to drop interrupts), then the median and the maximum
//! over the requests are reported. Run: `cargo bench --bench plan`.
//!
//! Side by side, in the same run: `rsruckig` (the pure-Rust port of Ruckig) on the equivalent
//! target-state problem — same current state, target position and velocity, velocity and
//! acceleration limits, infinite jerk (Ruckig's second-order profiles, the same problem
//! class), `minimum_duration = t_hit`. Ruckig plans only the approach (no follow-through, no
//! return) and ignores the travel; the bench also counts how often it met t_hit and how often
//! its trajectory left the travel.
use criterion::{Criterion, criterion_group, criterion_main};
use pingpong::core::math::{Real, lit};
use pingpong::core::motion::AxisState;
use pingpong::core::plan::{
    AXES, GantryLimits, PlanError, StrikeInput, StrikeTrajectory, plan_strike, plan_strike_into,
};
use rsruckig::prelude::*;
use std::hint::black_box;
use std::time::Instant;

/// xorshift64*.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// A random strike request: moving current state, strike pose inside the travel, strike
/// velocity within the limits, t_hit in 0.2..0.8 s (as in the core's tests).
fn random_request(rng: &mut Rng, limits: &GantryLimits<f64>) -> StrikeInput<f64> {
    let stop = |p: f64, v: f64, a: f64| p + v * v.abs() / (2.0 * a);
    let mut current = [AxisState::<f64>::default(); AXES];
    let mut pose = [0.0; AXES];
    let mut vel = [0.0; AXES];
    for (i, lim) in limits.axes.iter().enumerate() {
        let p0 = rng.range(lim.min, lim.max);
        let mut v0 = rng.range(-0.8, 0.8) * lim.vel_max;
        if !lim.contains(stop(p0, v0, lim.acc_max), 0.0) {
            v0 = 0.0;
        }
        current[i] = AxisState {
            pos: p0,
            vel: v0,
            acc: 0.0,
        };
        pose[i] = rng.range(lim.min, lim.max);
        if i < 3 {
            let v = rng.range(-1.0, 1.0) * lim.vel_max;
            if lim.contains(stop(pose[i] + 0.02 * v, v, lim.acc_max), 0.0) {
                vel[i] = v;
            }
        }
    }
    StrikeInput::new(current, pose, vel, rng.range(0.2, 0.8))
}

fn cast<T: Real>(i: &StrikeInput<f64>) -> StrikeInput<T> {
    StrikeInput {
        current: i.current.map(|s| AxisState {
            pos: lit(s.pos),
            vel: lit(s.vel),
            acc: lit(s.acc),
        }),
        strike_pose: i.strike_pose.map(lit),
        strike_velocity: i.strike_velocity.map(lit),
        t_hit_s: lit(i.t_hit_s),
        follow_through_s: lit(i.follow_through_s),
        home: i.home.map(lit),
    }
}

/// The fixed request sets: `n` feasible ones and `n` refused with an earliest time.
fn request_sets(n: usize) -> (Vec<StrikeInput<f64>>, Vec<StrikeInput<f64>>) {
    let limits = GantryLimits::<f64>::default();
    let mut rng = Rng(0x00be_0c4d_2026_0004);
    let (mut ok, mut late) = (Vec::new(), Vec::new());
    while ok.len() < n || late.len() < n {
        let r = random_request(&mut rng, &limits);
        match plan_strike(&r, &limits) {
            Ok(_) if ok.len() < n => ok.push(r),
            Err(PlanError::TimeInfeasible { .. }) if late.len() < n => late.push(r),
            _ => {}
        }
    }
    (ok, late)
}

/// Per-request time, ns: min over 15 runs of the mean of 32 calls; returns (median, worst).
fn per_request<T: Real>(set: &[StrikeInput<f64>]) -> (f64, f64) {
    let limits = GantryLimits::<T>::default();
    let mut times: Vec<f64> = set
        .iter()
        .map(|r| {
            let input = cast::<T>(r);
            (0..15)
                .map(|_| {
                    let t0 = Instant::now();
                    for _ in 0..32 {
                        let _ = black_box(plan_strike(black_box(&input), &limits));
                    }
                    t0.elapsed().as_nanos() as f64 / 32.0
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2], times[times.len() - 1])
}

/// The Ruckig input equivalent to a strike request's approach.
fn ruckig_input(r: &StrikeInput<f64>, limits: &GantryLimits<f64>) -> InputParameter<AXES> {
    let mut input = InputParameter::new(None);
    for (d, lim) in limits.axes.iter().enumerate() {
        input.current_position[d] = r.current[d].pos;
        input.current_velocity[d] = r.current[d].vel;
        input.current_acceleration[d] = 0.0;
        input.target_position[d] = r.strike_pose[d];
        input.target_velocity[d] = r.strike_velocity[d];
        input.target_acceleration[d] = 0.0;
        input.max_velocity[d] = lim.vel_max;
        input.max_acceleration[d] = lim.acc_max;
        input.max_jerk[d] = f64::INFINITY;
    }
    input.minimum_duration = Some(r.t_hit_s);
    input
}

/// Ruckig per request (as `per_request`), plus: how many met t_hit (to 1 µs), how many of
/// those left the travel (1 ms sampling), how many were refused.
fn ruckig_per_request(set: &[StrikeInput<f64>]) -> (f64, f64, usize, usize, usize) {
    let limits = GantryLimits::<f64>::default();
    let mut otg = Ruckig::<AXES, IgnoreErrorHandler>::new(None, 0.001);
    let mut traj = Trajectory::new(None);
    let (mut met, mut left, mut refused) = (0, 0, 0);
    let mut times = Vec::with_capacity(set.len());
    for r in set {
        let input = ruckig_input(r, &limits);
        if otg.calculate(&input, &mut traj).is_err() {
            refused += 1;
            continue;
        }
        let duration = traj.get_duration();
        if (duration - r.t_hit_s).abs() < 1e-6 {
            met += 1;
            let mut pos = DataArrayOrVec::Stack([0.0; AXES]);
            let outside = (0..=(duration * 1000.0) as usize).any(|k| {
                let t = k as f64 * 1e-3;
                traj.at_time(
                    t,
                    &mut Some(&mut pos),
                    &mut None,
                    &mut None,
                    &mut None,
                    &mut None,
                );
                limits
                    .axes
                    .iter()
                    .enumerate()
                    .any(|(d, lim)| !lim.contains(pos[d], 1e-9))
            });
            if outside {
                left += 1;
            }
        }
        let best = (0..15)
            .map(|_| {
                let t0 = Instant::now();
                for _ in 0..32 {
                    let _ = black_box(otg.calculate(black_box(&input), &mut traj));
                }
                t0.elapsed().as_nanos() as f64 / 32.0
            })
            .fold(f64::INFINITY, f64::min);
        times.push(best);
    }
    times.sort_by(f64::total_cmp);
    let median = times.get(times.len() / 2).copied().unwrap_or(f64::NAN);
    let worst = times.last().copied().unwrap_or(f64::NAN);
    (median, worst, met, left, refused)
}

fn bench(c: &mut Criterion) {
    let (ok, late) = request_sets(1000);
    for (name, set) in [("feasible", &ok), ("time-infeasible", &late)] {
        let (m64, w64) = per_request::<f64>(set);
        let (m32, w32) = per_request::<f32>(set);
        println!(
            "plan_strike {name} ({} requests): f64 median {m64:.0} ns, worst {w64:.0} ns; \
             f32 median {m32:.0} ns, worst {w32:.0} ns",
            set.len()
        );
    }
    let (ours, _) = per_request::<f64>(&ok);
    let (rm, rw, met, left, refused) = ruckig_per_request(&ok);
    println!(
        "rsruckig same {} requests (approach only, 2nd order): median {rm:.0} ns, worst {rw:.0} ns; \
         met t_hit {met}, of those left the travel {left}, refused {refused}; \
         median ratio rsruckig / plan_strike = {:.1}",
        ok.len(),
        rm / ours
    );
    let l64 = GantryLimits::<f64>::default();
    let l32 = GantryLimits::<f32>::default();
    let ok32: Vec<StrikeInput<f32>> = ok.iter().map(cast).collect();
    let late64 = late.clone();
    let mut k = 0usize;
    c.bench_function("plan_strike_f64", |b| {
        b.iter(|| {
            k = (k + 1) % ok.len();
            plan_strike(black_box(&ok[k]), &l64)
        })
    });
    let mut out = StrikeTrajectory::<f64>::default();
    c.bench_function("plan_strike_into_f64", |b| {
        b.iter(|| {
            k = (k + 1) % ok.len();
            plan_strike_into(black_box(&ok[k]), &l64, &mut out)
        })
    });
    c.bench_function("plan_strike_f32", |b| {
        b.iter(|| {
            k = (k + 1) % ok32.len();
            plan_strike(black_box(&ok32[k]), &l32)
        })
    });
    let ruckig_set: Vec<InputParameter<AXES>> = ok.iter().map(|r| ruckig_input(r, &l64)).collect();
    let mut otg = Ruckig::<AXES, IgnoreErrorHandler>::new(None, 0.001);
    let mut rtraj = Trajectory::new(None);
    c.bench_function("rsruckig_same_requests_f64", |b| {
        b.iter(|| {
            k = (k + 1) % ruckig_set.len();
            let _ = otg.calculate(black_box(&ruckig_set[k]), &mut rtraj);
        })
    });
    c.bench_function("plan_strike_time_infeasible_f64", |b| {
        b.iter(|| {
            k = (k + 1) % late64.len();
            plan_strike(black_box(&late64[k]), &l64)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
