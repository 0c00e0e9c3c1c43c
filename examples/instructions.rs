//! Workload for instruction counts (`scripts/instructions.sh` runs it under callgrind):
//! `instructions N` tracks one ball through 15 frames, then performs N extra estimator
//! updates (f64) on copies of the tracked estimator, and N predictions to the strike plane.
//! The difference between two runs with different N divided by the difference in N gives
//! the instructions of one update plus one prediction; `update`/`predict` alone with a
//! second argument; `plan` times N strike plans; `tick` N frame ticks of the control bench's
//! controller mid-approach (`benches/control.rs`: the same ball, frames and state).
use pingpong::core::ball::BallModel;
use pingpong::core::estimate::{Estimator, EstimatorParams, Observation};
use pingpong::core::math::Vec3;
use pingpong::core::predict::{Plane, PredictOptions, predict_crossing};
use std::hint::black_box;

fn frame(k: u64) -> Observation<f64> {
    let t = k as f64 * 0.01;
    let p = Vec3::new(0.1 - 0.3 * t, 1.2 - 5.0 * t, 0.40 + 0.8 * t - 4.9 * t * t);
    Observation::new(1_000_000 + k * 10_000, p).expect("finite frame")
}

fn main() {
    let mut args = std::env::args().skip(1);
    let n: u32 = args.next().and_then(|a| a.parse().ok()).unwrap_or(0);
    let what = args.next().unwrap_or_else(|| "both".into());
    if what == "replay" {
        // The firmware's replay on the host (f32): n times.
        let frames = include_bytes!("../crates/firmware/frames.bin");
        for _ in 0..n {
            let mut sink = String::new();
            let cfg = pingpong::core::control::ControllerConfig::<f32>::default();
            let _ = black_box(pingpong::core::control::replay::replay(
                cfg, frames, 1000, &mut sink,
            ));
        }
        return;
    }
    if what == "tick" {
        // The control bench's frame tick (benches/control.rs, f64): n ticks with a frame,
        // each on a copy of the controller mid-approach.
        let (ctl, now, f) = mid_approach();
        for _ in 0..n {
            let mut c = black_box(ctl.clone());
            let _ = black_box(c.tick(black_box(now), black_box(Some(f)), false));
        }
        return;
    }
    if what == "plan" {
        // The strike planner (f64), n times on one moving request.
        use pingpong::core::motion::AxisState;
        use pingpong::core::plan::{StrikeInput, StrikeTrajectory, plan_strike_into};
        use pingpong::core::robot::GantryLimits;
        let s = |pos, vel| AxisState { pos, vel, acc: 0.0 };
        let input = StrikeInput::new(
            [
                s(-0.2, 1.0),
                s(0.4, -0.5),
                s(0.3, 0.2),
                s(0.1, 0.0),
                s(0.0, 0.0),
            ],
            [0.35, 0.45, 0.28, 0.3, -0.2],
            [1.2, 2.0, 0.3, 0.0, 0.0],
            0.35,
        );
        let limits = GantryLimits::<f64>::default();
        let mut out = StrikeTrajectory::default();
        for _ in 0..n {
            let _ = black_box(plan_strike_into(black_box(&input), &limits, &mut out));
        }
        return;
    }
    let model = BallModel::<f64>::default();
    let mut est = Estimator::<f64>::new(EstimatorParams::default(), model).expect("valid");
    for k in 0..15 {
        let _ = est.update(frame(k));
    }
    let next = frame(15);
    let e = est.estimate().expect("tracking");
    let opts = PredictOptions::default().with_contact_left_s(e.contact_left_s);
    let plane = Plane::height_rising_after_own_bounce(0.25);
    for _ in 0..n {
        if what != "predict" {
            let mut copy = black_box(est.clone());
            let _ = black_box(copy.update(black_box(next)));
        }
        if what != "update" {
            let _ = black_box(predict_crossing(
                black_box(&e.state),
                0.0,
                &model,
                plane,
                opts,
            ));
        }
    }
}

/// The control bench's controller (f64, default configuration) mid-approach: the tick time
/// and frame of its next frame tick (`benches/control.rs`, `mid_approach`).
fn mid_approach() -> (
    pingpong::core::control::Controller<f64>,
    u64,
    Observation<f64>,
) {
    use pingpong::core::ball::{BallState, Rollout, RolloutOptions};
    use pingpong::core::control::{Controller, ControllerConfig, Phase};
    let s = BallState::new(
        Vec3::new(0.1, 1.2, 0.40),
        Vec3::new(-0.3, -5.0, 0.8),
        Vec3::new(-20.0, 0.0, 5.0),
    );
    let opts = RolloutOptions::default().with_max_steps(1500);
    let tr: Vec<Vec3<f64>> = Rollout::new(s, 0.0, &BallModel::<f64>::default(), opts)
        .expect("valid")
        .map(|x| x.state.pos)
        .collect();
    let t0_us = 5_000_000;
    let frame = |k: usize| Observation::new(t0_us + k as u64 * 1000, tr[k]).expect("finite");
    let mut c = Controller::new(ControllerConfig::<f64>::default()).expect("valid");
    let mut approach_frames = 0;
    for k in 0..tr.len() - 1 {
        let f = k.is_multiple_of(10).then(|| frame(k));
        let cmd = c.tick(t0_us + k as u64 * 1000, f, false);
        if cmd.phase == Phase::Approach && f.is_some() {
            approach_frames += 1;
        }
        if approach_frames >= 3 && (k + 1).is_multiple_of(10) {
            return (c, t0_us + (k as u64 + 1) * 1000, frame(k + 1));
        }
    }
    panic!("the controller never reached the approach");
}
