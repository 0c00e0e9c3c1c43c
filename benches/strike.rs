//! Strike-point selection benches over 1,000 real rally states (`data/deepmind/`), f64 (and
//! the fuzzy decision in f32): the full fuzzy selection — candidates on the predicted path,
//! stage 1, stage 2 with the exact outgoing velocity at every point, the racket, the limits
//! and the strike planner — and the two plane strategies.
//!
//! Criterion times a pass over all 1,000 states (divide by 1,000 for the mean per state).
//! Before that, each state is timed on its own (the fastest of `REPEATS` runs, to remove the
//! machine's noise) and the median, p95 and worst over the states are printed.
//! `cargo bench --bench strike`.
use criterion::{Criterion, criterion_group, criterion_main};
use pingpong::core::ball::{BallModel, BallState};
use pingpong::core::control::PoseReach;
use pingpong::core::math::{Real, Vec2, Vec3, lit};
use pingpong::core::robot::GantryLimits;
use pingpong::core::strike::{
    CandidateOptions, LandingTarget, MarginParams, OutgoingMethod, ReachCheck, Robot, SelectParams,
    Strategy, post_bounce_candidates, select_strike,
};
use pingpong::sim::states::load_states;
use std::hint::black_box;
use std::time::Instant;

/// Runs per state for the per-state timing (the fastest is kept).
const REPEATS: usize = 15;

fn states<T: Real>() -> Vec<BallState<T>> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/deepmind/rallies-1000.json"
    );
    let f = |v: Vec3<f64>| Vec3::new(lit::<T>(v.x), lit(v.y), lit(v.z));
    load_states(path)
        .expect("real states")
        .iter()
        .map(|s| BallState::new(f(s.state.pos), f(s.state.vel), f(s.state.spin)))
        .collect()
}

struct Setup<T: Real> {
    model: BallModel<T>,
    robot: Robot<T>,
    target: LandingTarget<T>,
}

fn setup<T: Real>() -> Setup<T> {
    Setup {
        model: BallModel::default(),
        robot: Robot::at_home(GantryLimits::default()),
        target: LandingTarget::new(Vec2::new(T::zero(), lit(0.9)), lit(5.0)),
    }
}

fn run<T: Real>(
    st: &Setup<T>,
    strategy: &Strategy<T>,
    p: &SelectParams<T>,
    s: &BallState<T>,
) -> bool {
    select_strike(
        black_box(strategy),
        black_box(s),
        T::zero(),
        &st.model,
        &st.robot,
        &st.target,
        p,
        &PoseReach,
    )
    .is_ok()
}

fn pct(v: &[f64], q: f64) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let i = ((v.len() - 1) as f64 * q).round() as usize;
    v[i]
}

/// Per-state timing: (µs per state, did it return a strike).
fn per_state<F: Fn(&BallState<f64>) -> bool>(states: &[BallState<f64>], f: F) -> Vec<(f64, bool)> {
    states
        .iter()
        .map(|s| {
            let mut best = f64::INFINITY;
            let mut ok = false;
            for _ in 0..REPEATS {
                let t = Instant::now();
                ok = black_box(f(s));
                best = best.min(t.elapsed().as_secs_f64() * 1e6);
            }
            (best, ok)
        })
        .collect()
}

fn report(name: &str, r: &[(f64, bool)]) {
    let all: Vec<f64> = r.iter().map(|x| x.0).collect();
    let ok: Vec<f64> = r.iter().filter(|x| x.1).map(|x| x.0).collect();
    println!(
        "| {name} | {:.1} | {:.1} | {:.1} | {:.1} | {} of {} |",
        pct(&all, 0.5),
        pct(&all, 0.95),
        pct(&all, 1.0),
        if ok.is_empty() {
            f64::NAN
        } else {
            pct(&ok, 0.5)
        },
        ok.len(),
        r.len()
    );
}

fn bench(c: &mut Criterion) {
    let s64 = states::<f64>();
    let s32 = states::<f32>();
    let st = setup::<f64>();
    let st32 = setup::<f32>();
    let fuzzy = Strategy::<f64>::default();
    let fixed = Strategy::<f64>::fixed_height();
    let margin = Strategy::<f64>::Margin(MarginParams::default());
    let plane = Strategy::VirtualPlane { y_m: 0.2 };
    let p = SelectParams::<f64>::default();
    let bound = p.with_reach(ReachCheck::Bound);
    let paper = p.with_outgoing(OutgoingMethod::Paper);
    let one_ms = p.with_candidates(
        CandidateOptions::default().with_rollout(
            pingpong::core::ball::RolloutOptions::default()
                .with_dt_s(0.001)
                .with_max_steps(3000),
        ),
    );

    println!(
        "\nper state over {} real rally states, f64, fastest of {REPEATS} runs each (µs):",
        s64.len()
    );
    println!("| selection | median | p95 | worst | median when a strike is found | strikes |");
    println!("|---|---|---|---|---|---|");
    report(
        "fuzzy (default: exact, planner)",
        &per_state(&s64, |s| run(&st, &fuzzy, &p, s)),
    );
    report(
        "fuzzy, bound only (no planner)",
        &per_state(&s64, |s| run(&st, &fuzzy, &bound, s)),
    );
    report(
        "fuzzy, paper outgoing velocity",
        &per_state(&s64, |s| run(&st, &fuzzy, &paper, s)),
    );
    report(
        "fuzzy, 1 ms rollout",
        &per_state(&s64, |s| run(&st, &fuzzy, &one_ms, s)),
    );
    report(
        "margin (exact at every candidate, planner)",
        &per_state(&s64, |s| run(&st, &margin, &p, s)),
    );
    report(
        "fixed-height 0.22 m",
        &per_state(&s64, |s| run(&st, &fixed, &p, s)),
    );
    report(
        "virtual-plane Y_M 0.2 m",
        &per_state(&s64, |s| run(&st, &plane, &p, s)),
    );
    report(
        "candidates only (path to the bounce and 12 points)",
        &per_state(&s64, |s| {
            post_bounce_candidates(s, 0.0, &st.model, &p.candidates).is_ok()
        }),
    );

    c.bench_function("strike_fuzzy_1000_rallies_f64", |b| {
        b.iter(|| s64.iter().filter(|s| run(&st, &fuzzy, &p, s)).count())
    });
    c.bench_function("strike_margin_1000_rallies_f64", |b| {
        b.iter(|| s64.iter().filter(|s| run(&st, &margin, &p, s)).count())
    });
    c.bench_function("strike_fixed_height_1000_rallies_f64", |b| {
        b.iter(|| s64.iter().filter(|s| run(&st, &fixed, &p, s)).count())
    });
    c.bench_function("strike_virtual_plane_1000_rallies_f64", |b| {
        b.iter(|| s64.iter().filter(|s| run(&st, &plane, &p, s)).count())
    });
    let fuzzy32 = Strategy::<f32>::default();
    let p32 = SelectParams::<f32>::default();
    c.bench_function("strike_fuzzy_1000_rallies_f32", |b| {
        b.iter(|| s32.iter().filter(|s| run(&st32, &fuzzy32, &p32, s)).count())
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
