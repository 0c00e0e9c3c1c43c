//! Issue 2 acceptance: the core's ball model (flight + table-bounce map) against DeepMind's
//! system-identified MuJoCo model, rolled out from real ball states
//! (`tests/data/mujoco_rollouts.json`, made by `scripts/make_mujoco_fixture.py`).
//!
//! Bounds (issue 2): ≤ 2 mm RMS position error over the pre-bounce flight, pooled and for
//! every trajectory (issue 12); ≤ 12 mm median
//! and ≤ 25 mm p95 at 0.3 s after the first bounce, predicting from the initial state.

mod common;

use common::fixture::{Fixture, Trajectory};
use pingpong::core::ball::{BallModel, BallState, Rollout, RolloutOptions};
use pingpong::core::math::{Real, Vec3, lit, to_f64};

struct Errors {
    /// Squared position errors over the pre-bounce samples, m².
    pre_bounce_sq: Vec<f64>,
    /// RMS position error over each trajectory's pre-bounce samples, m.
    pre_bounce_rms: Vec<f64>,
    /// Position error 0.3 s after the first bounce, one per trajectory, m.
    after_bounce: Vec<f64>,
}

/// Position of the core's rollout at each fixture sample time and at first bounce + 0.3 s.
fn errors_for<T: Real>(fix: &Fixture) -> Errors {
    let model = BallModel::<T>::default();
    let dt = 1e-3;
    let mut pre_bounce_sq = Vec::new();
    let mut pre_bounce_rms = Vec::new();
    let mut after_bounce = Vec::new();
    for tr in &fix.trajectories {
        let positions = rollout_positions::<T>(tr, &model, dt);
        let t_first = tr.first_bounce.t_touch_s;
        let first = pre_bounce_sq.len();
        for s in &tr.samples {
            let (t, truth) = (s[0], [s[1], s[2], s[3]]);
            if t >= t_first {
                break;
            }
            let k = (t / dt).round() as usize;
            let p = positions[k];
            pre_bounce_sq.push(dist_sq(p, truth));
        }
        let own = &pre_bounce_sq[first..];
        pre_bounce_rms.push((own.iter().sum::<f64>() / own.len().max(1) as f64).sqrt());
        let target = &tr.pos_at_first_bounce_plus_0_3;
        let k = (target.t / dt).round() as usize;
        after_bounce.push(dist_sq(positions[k], target.pos).sqrt());
    }
    Errors {
        pre_bounce_sq,
        pre_bounce_rms,
        after_bounce,
    }
}

fn rollout_positions<T: Real>(tr: &Trajectory, model: &BallModel<T>, dt: f64) -> Vec<[f64; 3]> {
    let s = &tr.state0;
    let v = |i: usize| Vec3::new(lit::<T>(s[i]), lit::<T>(s[i + 1]), lit::<T>(s[i + 2]));
    let state = BallState::new(v(0), v(3), v(6));
    let opts = RolloutOptions::default()
        .with_dt_s(lit::<T>(dt))
        .with_max_steps(3000);
    let rollout = Rollout::new(state, T::zero(), model, opts).expect("valid fixture state");
    let out: Vec<[f64; 3]> = rollout
        .map(|x| {
            [
                to_f64(x.state.pos.x),
                to_f64(x.state.pos.y),
                to_f64(x.state.pos.z),
            ]
        })
        .collect();
    let t_end = tr.pos_at_first_bounce_plus_0_3.t;
    assert!(
        out.len() as f64 * dt > t_end,
        "trajectory {} ended at {} s, before the comparison time {t_end} s",
        tr.id,
        out.len() as f64 * dt
    );
    out
}

fn dist_sq(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).powi(2)).sum()
}

fn check<T: Real>(name: &str) {
    let fix = Fixture::load();
    assert!(
        fix.trajectories.len() >= 200,
        "the fixture holds a few hundred trajectories"
    );
    let e = errors_for::<T>(&fix);
    let rms_mm = 1e3 * (e.pre_bounce_sq.iter().sum::<f64>() / e.pre_bounce_sq.len() as f64).sqrt();
    let max_mm = 1e3 * e.pre_bounce_sq.iter().cloned().fold(0.0, f64::max).sqrt();
    let worst_traj_mm = 1e3 * e.pre_bounce_rms.iter().cloned().fold(0.0, f64::max);
    let med_mm = 1e3 * common::percentile(&e.after_bounce, 50.0);
    let p95_mm = 1e3 * common::percentile(&e.after_bounce, 95.0);
    println!(
        "{name}: {} trajectories, {} pre-bounce samples: RMS {rms_mm:.3} mm (max {max_mm:.3} mm, \
         worst trajectory {worst_traj_mm:.3} mm RMS); \
         0.3 s after the first bounce: median {med_mm:.2} mm, p95 {p95_mm:.2} mm",
        fix.trajectories.len(),
        e.pre_bounce_sq.len()
    );
    assert!(
        rms_mm <= 2.0,
        "{name}: pre-bounce RMS {rms_mm:.3} mm > 2 mm"
    );
    assert!(
        worst_traj_mm <= 2.0,
        "{name}: a trajectory's pre-bounce RMS is {worst_traj_mm:.3} mm > 2 mm"
    );
    assert!(
        med_mm <= 12.0,
        "{name}: median after bounce {med_mm:.2} mm > 12 mm"
    );
    assert!(
        p95_mm <= 25.0,
        "{name}: p95 after bounce {p95_mm:.2} mm > 25 mm"
    );
}

#[test]
fn ball_model_matches_mujoco_f64() {
    check::<f64>("f64");
}

#[test]
fn ball_model_matches_mujoco_f32() {
    check::<f32>("f32");
}
