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
//!
//! C++ Ruckig, on the same problem (`minimum_duration = t_hit`): the `ruckig` crate's own
//! wrapper has no `minimum_duration` setter, so `benches/ruckig_cpp` (a bench-only shim)
//! calls the same C++ library as `ruckig::Ruckig<5>` (compile-time DOFs, no allocation per
//! call), the form a C++ user writes. The time-optimal variant (no minimum duration) is
//! timed too, for C++, rsruckig and `plan_strike` at its own earliest strike time, as a
//! cross-check of the durations.
use criterion::{Criterion, criterion_group, criterion_main};
use pingpong::core::math::{Real, lit};
use pingpong::core::motion::AxisState;
use pingpong::core::plan::{
    PlanError, StrikeInput, StrikeTrajectory, check_strike, plan_strike, plan_strike_into,
};
use pingpong::core::robot::{AXES, GantryLimits};
use rsruckig::prelude::*;
use ruckig_cpp_bench::{CppRuckig, Problem};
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

/// Per-request time, ns: min over 15 runs of the mean of 32 calls; returns (median, worst)
/// of `plan_strike_into` (into one trajectory reused across calls, as Ruckig's
/// `calculate(input, trajectory)`) and of `plan_strike` (returns a new trajectory by value).
fn per_request<T: Real>(set: &[StrikeInput<f64>]) -> ((f64, f64), (f64, f64)) {
    let limits = GantryLimits::<T>::default();
    let mut out = StrikeTrajectory::<T>::default();
    let (mut into, mut by_value) = (Vec::new(), Vec::new());
    for r in set {
        let input = cast::<T>(r);
        into.push(best_of(|| {
            let _ = black_box(plan_strike_into(black_box(&input), &limits, &mut out));
        }));
        by_value.push(best_of(|| {
            let _ = black_box(plan_strike(black_box(&input), &limits));
        }));
    }
    (median_worst(into), median_worst(by_value))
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

/// The same request with t_hit moved to `plan_strike`'s earliest feasible strike time.
fn at_earliest(r: &StrikeInput<f64>, limits: &GantryLimits<f64>) -> Option<StrikeInput<f64>> {
    let mut probe = *r;
    probe.t_hit_s = 1e-3;
    match plan_strike(&probe, limits) {
        Err(PlanError::TimeInfeasible {
            earliest_t_hit_s, ..
        }) => {
            probe.t_hit_s = earliest_t_hit_s;
            plan_strike(&probe, limits).ok().map(|_| probe)
        }
        _ => None,
    }
}

/// The C++ Ruckig problem equivalent to a strike request's approach (as `ruckig_input`).
fn cpp_problem(r: &StrikeInput<f64>, limits: &GantryLimits<f64>, min_duration: bool) -> Problem {
    let mut p = Problem {
        minimum_duration_s: min_duration.then_some(r.t_hit_s),
        ..Problem::default()
    };
    for (d, lim) in limits.axes.iter().enumerate() {
        p.current[0][d] = r.current[d].pos;
        p.current[1][d] = r.current[d].vel;
        p.target[0][d] = r.strike_pose[d];
        p.target[1][d] = r.strike_velocity[d];
        p.vel_max[d] = lim.vel_max;
        p.acc_max[d] = lim.acc_max;
    }
    p
}

/// Min over 15 runs of the mean of 32 calls of `f`, ns.
fn best_of(mut f: impl FnMut()) -> f64 {
    (0..15)
        .map(|_| {
            let t0 = Instant::now();
            for _ in 0..32 {
                f();
            }
            t0.elapsed().as_nanos() as f64 / 32.0
        })
        .fold(f64::INFINITY, f64::min)
}

/// (median, worst) of a list of times.
fn median_worst(mut times: Vec<f64>) -> (f64, f64) {
    times.sort_by(f64::total_cmp);
    let median = times.get(times.len() / 2).copied().unwrap_or(f64::NAN);
    (median, times.last().copied().unwrap_or(f64::NAN))
}

/// Time-optimal variant, per request: C++ Ruckig, rsruckig (`minimum_duration = None`) and
/// `plan_strike` at its earliest t_hit, each (median, worst) in ns, plus the largest duration
/// difference C++ vs rsruckig and Ruckig vs plan_strike's earliest t_hit, s, and refusals.
struct TimeOptimal {
    cpp: (f64, f64),
    rs: (f64, f64),
    ours: (f64, f64),
    cpp_vs_rs: f64,
    ruckig_vs_ours: f64,
    refused: usize,
}

fn time_optimal_per_request(set: &[StrikeInput<f64>]) -> TimeOptimal {
    let limits = GantryLimits::<f64>::default();
    let mut cpp = CppRuckig::new();
    let mut otg = Ruckig::<AXES, IgnoreErrorHandler>::new(None, 0.001);
    let mut traj = Trajectory::new(None);
    let (mut tc, mut tr, mut to) = (Vec::new(), Vec::new(), Vec::new());
    let (mut cpp_vs_rs, mut ruckig_vs_ours, mut refused) = (0.0f64, 0.0f64, 0);
    let mut out = StrikeTrajectory::<f64>::default();
    for r in set {
        let Some(early) = at_earliest(r, &limits) else {
            refused += 1;
            continue;
        };
        cpp.set(&cpp_problem(r, &limits, false));
        let mut ri = ruckig_input(r, &limits);
        ri.minimum_duration = None;
        let (Ok(dc), Ok(_)) = (cpp.calculate(), otg.calculate(&ri, &mut traj)) else {
            refused += 1;
            continue;
        };
        let dr = traj.get_duration();
        cpp_vs_rs = cpp_vs_rs.max((dc - dr).abs());
        ruckig_vs_ours = ruckig_vs_ours.max((dc - early.t_hit_s).abs());
        tc.push(best_of(|| {
            let _ = black_box(black_box(&mut cpp).calculate());
        }));
        tr.push(best_of(|| {
            let _ = black_box(otg.calculate(black_box(&ri), &mut traj));
        }));
        to.push(best_of(|| {
            let _ = black_box(plan_strike_into(black_box(&early), &limits, &mut out));
        }));
    }
    TimeOptimal {
        cpp: median_worst(tc),
        rs: median_worst(tr),
        ours: median_worst(to),
        cpp_vs_rs,
        ruckig_vs_ours,
        refused,
    }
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

/// C++ Ruckig (`Ruckig<5>`, `minimum_duration = t_hit`) per request, as `ruckig_per_request`.
fn cpp_per_request(set: &[StrikeInput<f64>]) -> (f64, f64, usize, usize, usize) {
    let limits = GantryLimits::<f64>::default();
    let mut cpp = CppRuckig::new();
    let (mut met, mut left, mut refused) = (0, 0, 0);
    let mut times = Vec::with_capacity(set.len());
    for r in set {
        cpp.set(&cpp_problem(r, &limits, true));
        let Ok(duration) = cpp.calculate() else {
            refused += 1;
            continue;
        };
        if (duration - r.t_hit_s).abs() < 1e-6 {
            met += 1;
            let outside = (0..=(duration * 1000.0) as usize).any(|k| {
                let pos = cpp.position_at(k as f64 * 1e-3);
                limits
                    .axes
                    .iter()
                    .zip(pos)
                    .any(|(lim, p)| !lim.contains(p, 1e-9))
            });
            if outside {
                left += 1;
            }
        }
        times.push(best_of(|| {
            let _ = black_box(black_box(&mut cpp).calculate());
        }));
    }
    let (median, worst) = median_worst(times);
    (median, worst, met, left, refused)
}

fn bench(c: &mut Criterion) {
    let (ok, late) = request_sets(1000);
    for (name, set) in [("feasible", &ok), ("time-infeasible", &late)] {
        let ((i64m, i64w), (v64m, v64w)) = per_request::<f64>(set);
        let ((i32m, i32w), (v32m, v32w)) = per_request::<f32>(set);
        println!(
            "plan_strike_into {name} ({} requests): f64 median {i64m:.0} ns, worst {i64w:.0} ns; \
             f32 median {i32m:.0} ns, worst {i32w:.0} ns",
            set.len()
        );
        println!(
            "plan_strike (by value) {name}: f64 median {v64m:.0} ns, worst {v64w:.0} ns; \
             f32 median {v32m:.0} ns, worst {v32w:.0} ns"
        );
    }
    let ((ours, _), _) = per_request::<f64>(&ok);
    let limits = GantryLimits::<f64>::default();
    let (cm, cw) = median_worst(
        ok.iter()
            .map(|r| {
                best_of(|| {
                    let _ = black_box(check_strike(black_box(r), &limits));
                })
            })
            .collect(),
    );
    println!(
        "check_strike (the reach check: validation + approaches, no pieces), same {} requests: \
         median {cm:.0} ns, worst {cw:.0} ns",
        ok.len()
    );
    let (rm, rw, met, left, refused) = ruckig_per_request(&ok);
    println!(
        "rsruckig same {} requests (approach only, 2nd order): median {rm:.0} ns, worst {rw:.0} ns; \
         met t_hit {met}, of those left the travel {left}, refused {refused}; \
         median ratio rsruckig / plan_strike_into = {:.1}",
        ok.len(),
        rm / ours
    );
    let (cm, cw, met, left, refused) = cpp_per_request(&ok);
    println!(
        "C++ ruckig (Ruckig<5>) same {} requests (approach only, 2nd order, minimum_duration = \
         t_hit): median {cm:.0} ns, worst {cw:.0} ns; met t_hit {met}, of those left the travel \
         {left}, refused {refused}; median ratio C++ / plan_strike_into = {:.1}",
        ok.len(),
        cm / ours
    );
    let t = time_optimal_per_request(&ok);
    println!(
        "time-optimal variant, same {} requests (no minimum duration; {} refused): \
         C++ ruckig median {:.0} ns, worst {:.0} ns; rsruckig median {:.0} ns, worst {:.0} ns; \
         plan_strike_into at its earliest t_hit median {:.0} ns, worst {:.0} ns; \
         median ratios C++ / plan_strike_into = {:.1}, rsruckig / plan_strike_into = {:.1}, \
         C++ / rsruckig = {:.2}; max |duration C++ - rsruckig| = {:.1e} s, \
         max |duration C++ - plan_strike earliest t_hit| = {:.1e} s",
        ok.len(),
        t.refused,
        t.cpp.0,
        t.cpp.1,
        t.rs.0,
        t.rs.1,
        t.ours.0,
        t.ours.1,
        t.cpp.0 / t.ours.0,
        t.rs.0 / t.ours.0,
        t.cpp.0 / t.rs.0,
        t.cpp_vs_rs,
        t.ruckig_vs_ours,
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
    let cpp_same: Vec<Problem> = ok.iter().map(|r| cpp_problem(r, &l64, true)).collect();
    let mut cpp = CppRuckig::new();
    c.bench_function("ruckig_cpp_same_requests_f64", |b| {
        b.iter(|| {
            k = (k + 1) % cpp_same.len();
            cpp.set(black_box(&cpp_same[k]));
            let _ = cpp.calculate();
        })
    });
    let cpp_optimal: Vec<Problem> = ok.iter().map(|r| cpp_problem(r, &l64, false)).collect();
    c.bench_function("ruckig_cpp_time_optimal_f64", |b| {
        b.iter(|| {
            k = (k + 1) % cpp_optimal.len();
            cpp.set(black_box(&cpp_optimal[k]));
            let _ = cpp.calculate();
        })
    });
    let rs_optimal: Vec<InputParameter<AXES>> = ruckig_set
        .iter()
        .map(|i| {
            let mut i = i.clone();
            i.minimum_duration = None;
            i
        })
        .collect();
    c.bench_function("rsruckig_time_optimal_f64", |b| {
        b.iter(|| {
            k = (k + 1) % rs_optimal.len();
            let _ = otg.calculate(black_box(&rs_optimal[k]), &mut rtraj);
        })
    });
    let earliest: Vec<StrikeInput<f64>> = ok.iter().filter_map(|r| at_earliest(r, &l64)).collect();
    c.bench_function("plan_strike_earliest_f64", |b| {
        b.iter(|| {
            k = (k + 1) % earliest.len();
            plan_strike(black_box(&earliest[k]), &l64)
        })
    });
    c.bench_function("plan_strike_time_infeasible_f64", |b| {
        b.iter(|| {
            k = (k + 1) % late64.len();
            plan_strike(black_box(&late64[k]), &l64)
        })
    });
}

/// Jerk limits of the jerk-limited case (`A/J` = 20 ms on the rails, 10 ms on S, P).
const JERK_MAX: [f64; AXES] = [1000.0, 1000.0, 500.0, 2e4, 2e4];

/// `plan_strike` with a jerk limit on every axis (jerk-limited profiles, `jerk_profile.rs`):
/// 1 000 fixed random feasible requests (current accelerations up to ±30 % of `acc_max`)
/// and 1 000 time-infeasible ones (with the earliest-time scan), criterion cycling through
/// each set with `plan_strike_into`.
fn bench_jerk(c: &mut Criterion) {
    let limits = GantryLimits::<f64>::default().with_jerk_max(JERK_MAX.map(Some));
    let mut rng = Rng(0x00be_0c4d_2026_0a1e);
    let (mut ok, mut late) = (Vec::new(), Vec::new());
    for _ in 0..1_000_000 {
        if ok.len() >= 1000 && late.len() >= 1000 {
            break;
        }
        let mut r = random_request(&mut rng, &limits);
        for (s, lim) in r.current.iter_mut().zip(limits.axes.iter()) {
            s.acc = rng.range(-0.3, 0.3) * lim.acc_max;
        }
        match plan_strike(&r, &limits) {
            Ok(_) if ok.len() < 1000 => ok.push(r),
            Err(PlanError::TimeInfeasible { .. }) if late.len() < 1000 => late.push(r),
            _ => {}
        }
    }
    let mut out = StrikeTrajectory::default();
    let mut i = 0usize;
    c.bench_function("plan_strike_jerk_f64", |b| {
        b.iter(|| {
            i = (i + 1) % ok.len();
            black_box(plan_strike_into(black_box(&ok[i]), &limits, &mut out)).ok()
        })
    });
    let mut k = 0usize;
    c.bench_function("plan_strike_jerk_time_infeasible_f64", |b| {
        b.iter(|| {
            k = (k + 1) % late.len();
            black_box(plan_strike(black_box(&late[k]), &limits)).err()
        })
    });
}

criterion_group!(benches, bench, bench_jerk);
criterion_main!(benches);
